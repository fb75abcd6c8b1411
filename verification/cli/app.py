"""`verify` command line: one subcommand per module, each exposing ``register(subparsers)``.

Each subcommand module adds its parser and sets ``func``; ``func(args)`` returns the exit status.
Input errors (:class:`verification.errors.InputError`) print one line and exit with status 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help
from thsa_verify.verification.errors import InputError, SimulationDiverged

# Subcommand modules, in the order they appear in --help. A module that is absent is skipped,
# so the CLI keeps working while a capability is being built.
SUBCOMMANDS = [
    "thsa_verify.verification.cli.project",
    "thsa_verify.verification.cli.simulate",
    "thsa_verify.verification.cli.requirements",
    "thsa_verify.verification.cli.explore",
    "thsa_verify.verification.cli.diagnose",
    "thsa_verify.verification.cli.campaign",
    "thsa_verify.verification.cli.mutate",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's usage errors exit 2 already; keep one clear line
        self.print_usage(sys.stderr)
        print(f"verify: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    from thsa_verify import __version__

    parser = _Parser(prog="verify", description="Requirements-traced verification of an electro-mechanical THSA.",
                     epilog="start with:\n  verify simulate --list            the test cases\n"
                            "  verify run                        verify every requirement; open build/reports/traceability.html\n"
                            "  verify COMMAND --help             what a command does, with examples",
                     formatter_class=Help)
    parser.add_argument("--version", action="version", version=f"thsa-verify {__version__}")
    parser.add_argument("--project", type=Path, default=None, metavar="DIR",
                        help="the verification project (default: the nearest thsa-verify.toml at or above the working directory)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.project is not None:
            from thsa_verify.verification import project

            project.activate(args.project)
        status = args.func(args)
    except InputError as exc:
        print(f"verify: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"verify: simulation diverged: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("verify: interrupted", file=sys.stderr)
        return 130
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
