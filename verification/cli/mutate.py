"""`verify mutate`: mutation adequacy of the evidence (issue 11).

Runs every requirement's evidence against every design-fault mutant of the catalogue
(verification/mutation/catalogue.yaml) and prints, per requirement, the mutants that kill it, and per
mutant, the requirements it kills. Exit 0 when every requirement is killed (or its item justifies why
not) and every mutant kills one (or is declared equivalent); 1 otherwise; 2 on bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.requirements.items import suggest


def register(sub) -> None:
    p = sub.add_parser("mutate", help="run each requirement's evidence against the design-fault mutants: which evidence can fail",
                       description="Run every requirement's evidence against each design-fault mutant of the catalogue (a "
                                   "model with one plausible design fault, each with its physical reason) and print the kill "
                                   "matrix: per requirement the mutants its evidence catches, per mutant the requirements that "
                                   "catch it. Evidence no mutant can fail shows nothing. Exit status 0 when every requirement "
                                   "is killed (or justified) and every mutant is killed (or declared equivalent), 1 otherwise.",
                       epilog="examples:\n  verify mutate\n  verify mutate --only THSA-SAF-011 --json\n"
                              "  verify run --mutants                 the same verdicts as a 'mutation' column of the matrix",
                       formatter_class=Help)
    p.add_argument("--only", nargs="+", default=None, metavar="ID", help="these requirements (and their children) only")
    p.add_argument("--mutants", nargs="+", default=None, metavar="MUTANT", help="these mutants only (default: the whole catalogue)")
    p.add_argument("--catalogue", type=Path, default=None, metavar="FILE",
                   help="mutant catalogue (default: the shipped verification/mutation/catalogue.yaml)")
    p.add_argument("--requirements", type=Path, default=None, metavar="DIR", help="requirement items directory")
    p.add_argument("--cases", type=Path, default=None, metavar="DIR", help="test case directory")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel processes (default: the core count)")
    p.add_argument("--json", action="store_true", help="print the kill matrix as JSON")
    p.add_argument("--out", type=Path, default=None, metavar="FILE", help="also write the JSON to this file")
    p.set_defaults(func=cmd_mutate)


def select(args, checked):
    from thsa_verify.model.params import ConfigError, resolve
    from thsa_verify.verification.mutation.catalogue import check_against, load_catalogue

    mutants = load_catalogue(args.catalogue)
    if args.mutants:
        known = {m.id: m for m in mutants}
        for mid in args.mutants:
            if mid not in known:
                raise InputError(f"unknown mutant '{mid}'{suggest(mid, known)}", field="--mutants")
        mutants = [m for m in mutants if m.id in set(args.mutants)]
    configs = sorted({c.config for c in checked.cases.values()})
    for name in configs:
        try:
            check_against(mutants, resolve(name))
        except ConfigError as exc:
            raise InputError(str(exc)) from None
    return mutants


def format_text(res: dict) -> str:
    lines = ["Requirements (killed by):"]
    for rid, r in res["requirements"].items():
        what = ", ".join(r["killed_by"]) or "-"
        flag = "" if r["verdict"] == "killed" else f"  [{r['verdict']}]"
        const = f"  constant: {', '.join(r['constant_metrics'])}" if r["constant_metrics"] else ""
        lines.append(f"  {rid:<14} {what}{flag}{const}")
        for key, c in (r.get("criteria") or {}).items():
            if c["verdict"] != "killed" or len(r["criteria"]) > 1:
                cflag = "" if c["verdict"] == "killed" else f"  [{c['verdict']}]"
                lines.append(f"    {key:<34} {', '.join(c['killed_by']) or '-'}{cflag}")
    lines.append("Mutants (kills):")
    for mid, m in res["mutants"].items():
        what = ", ".join(m["kills"]) or "-"
        flag = "  [equivalent]" if m["equivalent"] else "  [GAP: kills nothing]" if m["gap"] else ""
        err = f"  ({len(m['errors'])} case error(s))" if m["errors"] else ""
        lines.append(f"  {mid:<24} {what}{flag}{err}")
    s = res["summary"]
    lines.append(f"{s['killed']} killed, {s['justified']} justified, {len(s['cannot_fail'])} whose evidence cannot fail"
                 f" {s['cannot_fail'] or ''}; {s['mutants']} mutants, {len(s['gaps'])} gap(s) {s['gaps'] or ''}".rstrip())
    if "criteria" in s:
        lines.append(f"criteria: {s['criteria_killed']} of {s['criteria']} killed, {s['criteria_justified']} justified,"
                     f" {len(s['criteria_cannot_fail'])} that cannot fail {s['criteria_cannot_fail'] or ''}".rstrip())
    return "\n".join(lines)


def cmd_mutate(args) -> int:
    from thsa_verify.verification.requirements.integrity import check
    from thsa_verify.verification.mutation.run import mutation

    checked = check(args.requirements, args.cases)
    if checked.errors:
        for p in checked.errors:
            print(str(p), file=sys.stderr)
        raise InputError(f"{len(checked.errors)} integrity error(s); fix them (see `verify check`) before `verify mutate`")
    if args.only:
        for rid in args.only:
            if rid not in checked.by_id:
                raise InputError(f"unknown requirement '{rid}'{suggest(rid, checked.by_id)}", field="--only")
    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs must be at least 1", field="--jobs")
    mutants = select(args, checked)
    progress = None if args.json else (lambda msg: print(msg, file=sys.stderr, flush=True))
    from thsa_verify.verification.mutation.catalogue import load_justified

    res = mutation(checked, mutants, only=args.only, jobs=args.jobs, progress=progress,
                   justified=load_justified(args.catalogue))
    text = json.dumps(res, indent=2, sort_keys=True) + "\n"
    if args.out is not None:
        try:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            args.out.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise InputError(f"cannot write: {exc.strerror or exc}", path=str(args.out), field="--out") from None
    print(text if args.json else format_text(res), end="" if args.json else "\n")
    return int(res["summary"]["exit_status"])
