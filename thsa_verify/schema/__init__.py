"""One loading and validation layer for every YAML file of the suite.

Requirements, cases, campaign specs, exploration domains and parameter files are all read by
:func:`load_yaml` (positions kept, YAML 1.2 numbers) and checked by pydantic v2 models; every
problem of a file is reported at once as file:line:field (:class:`FileErrors`). The model and the
verification layers both use it, so it sits beside them and depends on neither.
"""
from thsa_verify.schema.document import Document, load_yaml, loads_yaml
from thsa_verify.schema.errors import FileErrors, Problem, collect, problems_from_validation
from thsa_verify.schema.hints import did_you_mean
from thsa_verify.schema.numbers import NumberError, parse_number

__all__ = ["Document", "FileErrors", "NumberError", "Problem", "collect", "did_you_mean", "load_yaml", "loads_yaml",
           "parse_number", "problems_from_validation"]
