"""One number grammar for YAML values and command-line strings.

PyYAML reads YAML 1.1, where ``1.0e6`` and ``1e6`` are strings (its float pattern needs a dot and
a signed exponent) while ``1.0e+6`` is a float. The suite reads YAML 1.2 numbers everywhere:
``1e6``, ``1.0e6``, ``5.0e8``, ``-2.5E-3``, ``.5``, ``.inf``; integers stay integers. An exponent
has at most three digits (no double needs more), so hex stamps such as ``1e05c8d6cafe1a06`` or
``8123e45678901234`` stay strings.
"""
from __future__ import annotations

import math
import re

FLOAT_PATTERN = re.compile(r"""^(?:
    [-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]{1,3}   # with an exponent
  | [-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9_]+)                        # with a decimal point
  | [-+]?\.(?:inf|Inf|INF)
  | \.(?:nan|NaN|NAN)
)$""", re.X)
FLOAT_FIRST_CHARS = list("-+0123456789.")


class NumberError(ValueError):
    """Not a finite number; the message says what was given."""


def parse_number(text: str) -> float:
    """A finite number from a command-line string (``--set k=1e6``): every YAML 1.2 number, and
    Python's spellings (``1e6``, ``1_000``); ``nan`` and ``inf`` are refused as not finite."""
    s = str(text).strip()
    try:
        v = float(s)
    except ValueError:
        raise NumberError(f"'{text}' is not a number") from None
    if not math.isfinite(v):
        raise NumberError(f"'{text}' is not a finite number")
    return v
