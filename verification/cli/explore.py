"""`verify explore`: hypothesis-driven search for scenarios that break requirements.

    verify explore [ID ...] [--profile ci|deep] [--examples N] [--seed S] [--set param=value ...]
                   [--jobs N] [--out DIR] [--json]
    verify explore --promote FILE

Exit 0 when nothing was falsified, 1 when a requirement was, 2 on bad input, 3 when an exploration had
too few valid examples to conclude (inconclusive), 4 when it had none (every scenario diverged: an error).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help, exit_statuses
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.model_under_test.cli import activate_from, add_model_options
from thsa_verify.verification.requirements.items import suggest


def register(sub) -> None:
    p = sub.add_parser("explore", help="search each requirement's exploration domain for a counterexample (Hypothesis)",
                       description="Generate scenarios inside each requirement's 'exploration:' domain (loads, speeds, "
                                   "fault times) with Hypothesis, run them through the model and judge them by the "
                                   "requirement's criteria. A falsifying scenario is shrunk and written as a replayable case "
                                   "file. " + exit_statuses(passed="holds (a falsified one fails)"),
                       epilog="examples:\n  verify explore                          every requirement with an exploration block (ci profile)\n"
                              "  verify explore THSA-SAF-011 --profile deep --examples 2000\n"
                              "  verify explore THSA-PER-001 --set noback.mu_s=0.01   explore a mutated model\n"
                              "  verify simulate --case verification/cases/found/FILE.yaml   replay a counterexample\n"
                              "  verify explore --promote verification/cases/found/FILE.yaml  keep it as a regression case",
                       formatter_class=Help)
    p.add_argument("ids", nargs="*", metavar="ID", help="requirements to explore (default: every one with an exploration block)")
    p.add_argument("--profile", default="ci", choices=("ci", "deep"),
                   help="ci: fixed seed, derandomised, bounded; deep: thousands of examples, example database in .hypothesis/")
    p.add_argument("--examples", type=int, default=None, metavar="N", help="examples per requirement (default: the profile's)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="Hypothesis seed (default: ci 0, deep random)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="group.param=value",
                   help="model parameter override for every scenario (e.g. a mutation); repeatable")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes, one requirement each (default: core count)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="where counterexample cases go (default: verification/cases/found/)")
    p.add_argument("--requirements", type=Path, default=None, metavar="DIR", help="requirement items (default: requirements/)")
    p.add_argument("--sampler", default="hypothesis", choices=("hypothesis", "guided", "uniform"),
                   help="how scenarios are drawn: hypothesis (targets the margin, shrinks the counterexample; default), "
                        "guided (robustness-guided search, S-TaLiRo/Breach style: uniform start, then mutation of the "
                        "lowest-margin scenarios, then a shrink toward the simplest values), uniform (random baseline, no shrinking)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--promote", type=Path, default=None, metavar="FILE",
                   help="copy a found case into verification/cases/ as a regression case linked to its requirement")
    add_model_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    if args.promote is not None:
        return _promote(args)
    activate_from(args)
    from thsa_verify.verification.exploration.explore import found_dir, merge_scoped, run_tasks, tasks_for
    from thsa_verify.verification.evidence.evaluate import EXIT, exploration_status, worst
    from thsa_verify.verification.requirements.integrity import load_cases_checked
    from thsa_verify.verification.requirements.items import load_requirements

    if args.examples is not None and args.examples < 1:
        raise InputError("must be at least 1", field="--examples")
    if args.jobs is not None and args.jobs < 1:
        raise InputError("must be at least 1", field="--jobs")
    loaded = load_requirements(args.requirements)
    errors = [p for p in loaded.problems if p.level == "error"]
    if errors:
        for p in errors:
            print(str(p), file=sys.stderr)
        raise InputError(f"{len(errors)} error(s) in the requirement items; fix them (see `verify check`) first")
    by_id = {r.id: r for r in loaded.requirements}
    for rid in args.ids:
        if rid not in by_id:
            raise InputError(f"unknown requirement '{rid}'{suggest(rid, by_id)}")
    reqs = [by_id[r] for r in args.ids] if args.ids else loaded.requirements
    cases, _case_problems = load_cases_checked(None)  # criteria restricted to named cases explore those cases' scope
    tasks = tasks_for(reqs, args.profile, args.examples, args.seed, args.sets, args.out or found_dir(), cases=cases,
                      sampler=args.sampler)
    missing = [rid for rid in args.ids if rid not in {t.requirement for t in tasks}]
    if missing:
        raise InputError(f"{', '.join(missing)} declare(s) no 'exploration:' block: nothing to explore",
                         path=str(by_id[missing[0]].path))
    if not tasks:
        raise InputError("no requirement declares an 'exploration:' block")
    progress = None if args.json else (lambda msg: print(msg, flush=True))
    results = list(merge_scoped(run_tasks(tasks, args.jobs, progress)).values())
    for r in results:
        r["status"], r["status_reason"] = exploration_status(r)
    if args.json:
        keys = ("id", "sampler", "examples", "falsified", "worst_margin", "counterexample", "quadrants", "status", "status_reason")
        print(json.dumps({"requirements": [{k: r[k] for k in keys} for r in results]}, indent=2))
    else:
        for r in results:
            print(_describe(r))
            if r["status"] not in ("pass", "fail"):
                print(f"  {r['status']}: {r['status_reason']}")
    # 0 holds, 1 falsified, 3 too few valid examples (inconclusive), 4 no valid example at all (error)
    return EXIT[worst(r["status"] for r in results)]


def _describe(r: dict) -> str:
    sampler = r.get("sampler", "hypothesis")
    head = (f"{'FALSIFIED' if r['falsified'] else 'holds':>9}  {r['id']}  [{r['strategy']}, {r['profile']}, "
            f"{sampler + ', ' if sampler != 'hypothesis' else ''}seed {r['seed']}]  "
            f"{r['examples']} examples, {r['invalid']} invalid, {r['wall_s']:.1f} s")
    lines = [head, f"           margin: worst {r['worst_margin']}, best {r['best_margin']}"
                   + (f", {'shrunk ' if r.get('shrunk') else ''}counterexample {r['counterexample_margin']:+.6g}"
                      if r["falsified"] else "")]
    q = ", ".join(f"{k} {v}" for k, v in r["quadrants"].items() if v)
    lines.append(f"           reached: {q or 'no quadrant'}")
    if r["fault_phases"]:
        lines.append("           faults: " + ", ".join(f"{k} {v}" for k, v in r["fault_phases"].items()))
    if r["falsified"]:
        lines.append(f"           why: {'; '.join(r['reasons'])}")
        if r["counterexample"]:
            lines.append(f"           case: {r['counterexample']}  (replay: verify simulate --case {r['counterexample']})")
    if r["invalid_reasons"]:
        lines.append(f"           invalid: {r['invalid_reasons'][0]}")
    return "\n".join(lines)


def _promote(args) -> int:
    from thsa_verify.verification.exploration.explore import promote

    if args.ids:
        raise InputError("--promote takes a case file, not requirement ids", field="--promote")
    out = promote(args.promote, requirements_dir=args.requirements)
    print(f"promoted {args.promote} -> {out['case']} (verifies {out['requirement']})")
    if out["dropped_model_sets"]:
        print(f"  dropped the explore-time model overrides: {', '.join(out['dropped_model_sets'])}")
    if out["criteria_extended"]:
        print(f"  the criteria on {', '.join(out['criteria_extended'])} now also judge the promoted case")
    if out["linked"]:
        print(f"  appended the case to verified_by in {out['requirement_file']}; the item is now suspect: "
              f"review it with `verify review {out['requirement']}`")
    return 0
