"""Help layout shared by every subcommand: descriptions wrapped to the terminal, examples kept as written."""
from __future__ import annotations

import argparse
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
