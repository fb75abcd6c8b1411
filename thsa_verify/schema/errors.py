"""Problems of a file, each with file:line:field, reported all at once."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Problem:
    path: Path | str | None
    line: int | None
    field: str | None
    message: str

    def __str__(self) -> str:
        where = ""
        if self.path:
            where = f"{self.path}" + (f":{self.line}" if self.line is not None else "") + ": "
        if self.field:
            where += f"field '{self.field}': "
        return where + self.message


class FileErrors(Exception):
    """Every problem found in one or more files; ``str()`` lists them one per line."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    @property
    def first(self) -> Problem:
        return self.problems[0]


def field_name(loc) -> str:
    """``('faults', 0, 'time_s')`` -> ``faults[0].time_s``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _message(err: dict) -> str:
    kind, msg = err.get("type", ""), err.get("msg", "")
    ctx = err.get("ctx") or {}
    if kind == "extra_forbidden":
        return "unknown field" + str(ctx.get("hint", ""))
    if kind == "missing":
        return "required field is missing"
    if kind in ("float_type", "float_parsing", "int_type", "int_parsing", "finite_number"):
        return f"expected a number, got {err.get('input')!r}"
    if msg.startswith("Value error, "):
        return msg[len("Value error, "):]
    return msg


def problems_from_validation(exc, doc, prefix: tuple = (), hints: dict | None = None) -> list[Problem]:
    """A pydantic ``ValidationError`` as problems located in ``doc`` (a :class:`Document`).

    ``hints`` maps a field location's parent to the allowed names, for did-you-mean on unknown fields.
    """
    from thsa_verify.schema.hints import did_you_mean

    out = []
    for err in exc.errors(include_url=False):
        loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith(("function-", "union["))))
        loc = prefix + loc
        msg = _message(err)
        if err.get("type") == "extra_forbidden" and hints is not None:
            allowed = hints.get(tuple(str(x) for x in loc[:-1] if not isinstance(x, int)), ())
            msg += did_you_mean(loc[-1], allowed)
        out.append(Problem(doc.path, doc.line(loc), field_name(loc) or None, msg))
    return out


def collect(problems: list[Problem]) -> None:
    """Raise :class:`FileErrors` if there is any problem."""
    if problems:
        raise FileErrors(problems)
