"""Write the README's effect table from the effect registry (model/effects.py).

    python tools/effects_table.py           # rewrite the table in README.md
    python tools/effects_table.py --check   # exit 1 if README.md is out of step with the registry
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

from thsa_verify.model.effects import table_markdown

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"(<!-- effects table: [^\n]*-->\n)(.*?)(<!-- end of effects table -->)", re.S)


def updated(text: str) -> str:
    if not BLOCK.search(text):
        raise SystemExit(f"{README}: no effects table markers")
    return BLOCK.sub(lambda m: m.group(1) + table_markdown() + "\n" + m.group(3), text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="only check that README.md is up to date")
    args = ap.parse_args(argv)
    text = README.read_text()
    new = updated(text)
    if args.check:
        return 0 if new == text else 1
    README.write_text(new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
