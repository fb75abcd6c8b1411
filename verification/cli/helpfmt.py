"""Help layout shared by every subcommand: descriptions wrapped to the terminal, examples kept as written."""
from __future__ import annotations

import argparse
import math
import textwrap


class Help(argparse.HelpFormatter):
    """A paragraph written on one line is wrapped; a paragraph of several lines (examples) is kept as is."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in text.split("\n\n"):
            if "\n" in para.strip("\n"):
                out.append("\n".join(indent + line for line in para.splitlines()))
            else:
                out.append(textwrap.fill(" ".join(para.split()), width, initial_indent=indent, subsequent_indent=indent))
        return "\n\n".join(out)


def exit_statuses(what: str = "requirement", passed: str = "passes or is justified", suspect: str = "") -> str:
    """The exit-status sentence of ``verify run`` / ``explore`` / ``campaign`` help, from the one mapping the
    commands return by (evaluate.EXIT), so the help cannot drift from the behaviour (or from the README)."""
    from thsa_verify.verification.evidence.evaluate import ERROR, EXIT, FAIL, INCONCLUSIVE, PASS

    return (f"Exit status {EXIT[PASS]} when every {what} {passed}, {EXIT[FAIL]} when one fails, 2 on bad input, "
            f"{EXIT[INCONCLUSIVE]} when nothing fails but some evidence is inconclusive or not run{suspect}, "
            f"{EXIT[ERROR]} when nothing fails but some evidence is an error (a diverged run, a metric that could not "
            f"be computed).")


def positive_seconds(text: str) -> float:
    """argparse type of a step or period in seconds: a finite number > 0 (``--dt 0`` divided by zero)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds > 0, got '{text}'")
    return value
