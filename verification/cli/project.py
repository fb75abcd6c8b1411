"""`verify init`: create a verification project from the shipped THSA example."""
from __future__ import annotations

import argparse
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help


def register(sub) -> None:
    p = sub.add_parser("init", help="create a verification project (requirements, cases, configurations) from the shipped THSA example",
                       description="Create DIR with thsa-verify.toml and copies of the shipped example's requirements, cases, "
                                   "campaign specs and parameter files, to edit as your own verification project.",
                       epilog="examples:\n  verify init my-thsa && cd my-thsa && verify check && verify run\n"
                              "  verify --project my-thsa run        run it from elsewhere",
                       formatter_class=Help)
    p.add_argument("directory", type=Path, metavar="DIR", help="the new project's directory (created if missing)")
    p.set_defaults(func=cmd_init)


def cmd_init(args) -> int:
    from thsa_verify.verification import project

    made = project.init(args.directory)
    n = len(list(made.requirements.glob("*.yaml")))
    print(f"created {made.config_file} with {n} requirement items; next: cd {args.directory} && verify check && verify run")
    return 0
