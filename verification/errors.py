"""User-facing errors: one clear message, exit status 2, never a traceback."""
from __future__ import annotations


class InputError(Exception):
    """Bad user input (file, line, field). The CLI prints the message and exits with status 2."""

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None, field: str | None = None):
        self.path, self.line, self.field = path, line, field
        where = ""
        if path:
            where = str(path)
            if line is not None:
                where += f":{line}"
            where += ": "
        if field:
            where += f"field '{field}': "
        super().__init__(where + message)

    @classmethod
    def from_problems(cls, problems) -> "InputError":
        """Every problem of a file (thsa_verify.schema.Problem, located each), one per line; the
        attributes name the first."""
        first = problems[0]
        err = cls("\n".join(str(p) for p in problems))
        err.path, err.line, err.field, err.problems = first.path, first.line, first.field, list(problems)
        return err


class SimulationDiverged(Exception):
    """A simulation left the physical range (NaN or runaway state): an error, never a verdict."""


class EvidenceError(Exception):
    """The evidence of a case could not be computed (a metric it needs is missing, the kernel lost
    events): an error status, never a verdict."""
