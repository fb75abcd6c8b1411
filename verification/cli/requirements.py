"""`verify check | run | review | diff | export`: the requirement side of the command line."""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

from thsa_verify.verification.errors import InputError
from thsa_verify.verification.requirements.items import suggest



def _common(p: argparse.ArgumentParser, cases: bool = True) -> None:
    p.add_argument("--requirements", type=Path, default=None, metavar="DIR",
                   help="requirement items directory (default: requirements/ of the source tree)")
    if cases:
        p.add_argument("--cases", type=Path, default=None, metavar="DIR",
                       help="test case directory (default: verification/cases/)")


def register(sub) -> None:
    p = sub.add_parser("check", help="check requirement items and test cases (schema, links, cycles, suspect items)")
    _common(p)
    p.add_argument("--results", type=Path, default=None, metavar="FILE",
                   help="also flag verdicts of this results.json that are stale against the current files")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("run", help="verify every requirement against simulation evidence; write the reports")
    _common(p)
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="output directory (default: the project's reports folder, build/reports/)")
    p.add_argument("--only", nargs="+", default=None, metavar="ID", help="verify only these requirements (and their children)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel processes (default: the core count)")
    p.add_argument("--no-explore", action="store_true",
                   help="skip the ci exploration profile of requirements with an 'exploration:' block")
    p.add_argument("--campaigns", action="store_true",
                   help="also run (or resume) every campaign spec that declares a P(violation) target, into OUT/campaigns/")
    p.add_argument("--campaign-samples", type=int, default=None, metavar="N",
                   help="samples per campaign (default: each spec's own count); with --campaigns")
    p.add_argument("--campaign-specs", type=Path, default=None, metavar="DIR",
                   help="campaign spec directory (default: verification/campaigns/); with --campaigns")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the campaigns on an existing Dask cluster, e.g. tcp://host:8786; with --campaigns")
    p.add_argument("--mutants", action="store_true",
                   help="also run every requirement's evidence against the design-fault mutants (verify mutate): "
                        "evidence no mutant fails is 'evidence cannot fail' (a fail unless the item justifies it)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("review", help="re-stamp reviewed items: rewrites only their 'reviewed:' line")
    p.add_argument("ids", nargs="+", metavar="ID")
    _common(p, cases=True)
    p.set_defaults(func=cmd_review)

    p = sub.add_parser("diff", help="status and margin changes between two results.json files")
    p.add_argument("old", type=Path, metavar="OLD")
    p.add_argument("new", type=Path, metavar="NEW")
    p.add_argument("--threshold", type=float, default=0.25, metavar="F",
                   help="flag a still-positive margin that fell by more than this fraction (default 0.25)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=cmd_diff)

    p = sub.add_parser("export", help="export the requirement items and links as ReqIF and/or CSV")
    _common(p, cases=True)
    p.add_argument("--reqif", type=Path, default=None, metavar="FILE")
    p.add_argument("--csv", type=Path, default=None, metavar="FILE")
    p.set_defaults(func=cmd_export)


def _print_problems(problems, stream=None) -> None:
    for p in problems:
        print(str(p), file=stream or sys.stderr)


def _checked(args):
    from thsa_verify.verification.requirements.integrity import check

    checked = check(args.requirements, getattr(args, "cases", None))
    return checked


def _current_evidence_fingerprints(cases) -> dict[str, str]:
    """What each case's evidence fingerprint would be now (model configuration, parameters, solver)."""
    try:
        from thsa_verify.verification.evidence.case_run import case_config, fingerprint
    except ImportError:
        return {}
    out = {}
    for cid, case in cases.items():
        try:
            out[cid] = fingerprint(case, case_config(case), None)
        except (InputError, TypeError, AttributeError):
            continue  # a case the evidence cannot fingerprint yet: its definition fingerprint still counts
    return out


def cmd_check(args) -> int:
    checked = _checked(args)
    _print_problems(checked.problems)
    errors = len(checked.errors)
    warnings = len(checked.problems) - errors
    stale = []
    if args.results is not None:
        from thsa_verify.verification.evidence.diff import load_results
        from thsa_verify.verification.evidence.evaluate import find_stale

        stale = find_stale(load_results(args.results), checked, _current_evidence_fingerprints(checked.cases))
        for s in stale:
            print(f"{args.results}: stale: {s}", file=sys.stderr)
    line = (f"{len(checked.requirements)} requirements, {len(checked.cases)} cases: "
            f"{errors} error(s), {warnings} warning(s), {len(checked.suspects)} suspect item(s)")
    if stale:
        line += f", {len(stale)} stale verdict(s)"
    print(line, file=sys.stderr if errors else sys.stdout)
    return 2 if errors else 0


def _progress():
    if sys.stdout.isatty():
        def show(msg: str) -> None:
            sys.stdout.write("\r\033[K" + msg)
            sys.stdout.flush()
        return show, True
    return (lambda msg: print(msg, flush=True)), False


def cmd_run(args) -> int:
    from thsa_verify.verification.evidence.runner import ensure_writable, run_requirements, write_artifacts

    start = time.perf_counter()
    checked = _checked(args)
    if checked.errors:
        _print_problems(checked.problems)
        raise InputError(f"{len(checked.errors)} integrity error(s); fix them (see `verify check`) before `verify run`")
    for p in checked.problems:
        print(str(p), file=sys.stderr)
    if args.only:
        known = checked.by_id
        for rid in args.only:
            if rid not in known:
                raise InputError(f"unknown requirement '{rid}'{suggest(rid, known)}", field="--only")
    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs must be at least 1", field="--jobs")
    for flag, value in (("--campaign-samples", args.campaign_samples), ("--campaign-specs", args.campaign_specs),
                        ("--scheduler", args.scheduler)):
        if value is not None and not args.campaigns:
            raise InputError("needs --campaigns", field=flag)
    if args.campaign_samples is not None and args.campaign_samples < 1:
        raise InputError("must be at least 1", field="--campaign-samples")
    if args.campaign_specs is not None and not args.campaign_specs.is_dir():
        raise InputError("not a directory", path=str(args.campaign_specs), field="--campaign-specs")
    if args.out is None:
        from thsa_verify.verification import project

        args.out = project.current().reports
    ensure_writable(args.out)
    show, tty = _progress()
    from thsa_verify.verification.exploration.explore import run_hook  # issue 5: the ci exploration profile, counterexamples under OUT/found/

    explore = None if args.no_explore else run_hook(args.out, jobs=args.jobs, progress=show)
    campaigns = None
    if args.campaigns:
        from thsa_verify.verification.cli.campaign import run_hook as campaign_hook  # issue 7: statistical verdicts, under OUT/campaigns/

        campaigns = campaign_hook(args.out, jobs=args.jobs, scheduler=args.scheduler, samples=args.campaign_samples,
                                  specs_dir=args.campaign_specs, progress=True)
    mutation = None
    if getattr(args, "mutants", False):
        from thsa_verify.verification.mutation.catalogue import load_catalogue
        from thsa_verify.verification.mutation.run import mutation as run_mutation

        catalogue = load_catalogue()

        def mutation(ids, outcomes):  # issue 11: the kill matrix of the selected requirements, reusing the shipped runs
            return run_mutation(checked, catalogue, only=ids, jobs=args.jobs, nominal=outcomes, progress=show)["requirements"]
    ev = run_requirements(checked, jobs=args.jobs, only=args.only, progress=show, explore=explore, campaigns=campaigns,
                          mutation=mutation)
    if tty:
        print()
    results = write_artifacts(args.out, ev, checked)
    for r in results["requirements"]:
        m = "—" if r["margin"] is None else "0.000" if r["margin"] == 0 else f"{r['margin']:+.3f}"
        flag = " [suspect]" if r["suspect"] else ""
        why = f"  ({r['reason']})" if r["status"] != "pass" and r["reason"] else ""
        print(f"{r['status']:>9}  {m:>8}  {r['id']}  {r['title']}{flag}{why}")
    s = results["summary"]
    print(f"{s['passed']} passed, {s['failed']} failed, {s['justified']} justified, {s['inconclusive']} inconclusive, "
          f"{s['errors']} error(s), {s['not_run']} not run, "
          f"{s['suspect']} suspect; {s['cases']} cases in {time.perf_counter() - start:.1f} s; reports in {args.out}/")
    if not getattr(args, "mutants", False):
        print("mutation adequacy not assessed in this run (verify run --mutants, or verify mutate)")
    return ev.exit_status()


REVIEWED_LINE = re.compile(r"^reviewed\s*:.*$", re.MULTILINE)


def restamp_text(text: str, stamp: str) -> str:
    """Replace the top-level ``reviewed:`` line (or append one); every other byte stays as it was."""
    if REVIEWED_LINE.search(text):
        return REVIEWED_LINE.sub(f"reviewed: {stamp}", text, count=1)
    if text and not text.endswith("\n"):
        text += "\n"
    return text + f"reviewed: {stamp}\n"


def cmd_review(args) -> int:
    from thsa_verify.verification.requirements.fingerprint import review_stamp
    from thsa_verify.verification.requirements.items import load_requirements

    checked = _checked(args)
    by_id = checked.by_id
    for rid in args.ids:
        if rid not in by_id:
            raise InputError(f"unknown requirement '{rid}'{suggest(rid, by_id)}")
    for rid in args.ids:
        req = by_id[rid]
        own = [p for p in checked.errors if p.path == str(req.path)]
        if own:
            _print_problems(own)
            raise InputError(f"'{rid}' has {len(own)} error(s); fix them before reviewing it", path=str(req.path))
    for rid in args.ids:
        req = by_id[rid]
        stamp = review_stamp(req)
        text = req.path.read_text(encoding="utf-8")
        req.path.write_text(restamp_text(text, stamp), encoding="utf-8")
        was = "" if req.reviewed == stamp else f" (was {req.reviewed or 'unreviewed'})"
        print(f"{rid}: reviewed {stamp}{was}  {req.path}")
    again = {r.id: r for r in load_requirements(args.requirements).requirements}
    bad = [rid for rid in args.ids if again.get(rid) is None or again[rid].reviewed != review_stamp(again[rid])]
    if bad:
        raise InputError(f"re-stamping did not take for {', '.join(bad)}")
    return 0


def cmd_diff(args) -> int:
    from thsa_verify.verification.evidence.diff import diff_results, format_rows, load_results, regressions

    if not 0 < args.threshold < 1:
        raise InputError("--threshold must be a fraction between 0 and 1", field="--threshold")
    rows = diff_results(load_results(args.old), load_results(args.new), args.threshold)
    if args.json:
        print(json.dumps({"threshold": args.threshold, "requirements": rows}, indent=2, sort_keys=True))
    else:
        print(format_rows(rows))
    return 1 if regressions(rows) else 0


def cmd_export(args) -> int:
    from thsa_verify.verification.requirements.export import to_csv, to_reqif, write
    from thsa_verify.verification.requirements.integrity import check_all, load_cases_checked
    from thsa_verify.verification.requirements.items import load_requirements

    if args.reqif is None and args.csv is None:
        raise InputError("give --reqif FILE and/or --csv FILE")
    loaded = load_requirements(args.requirements)
    errors = [p for p in loaded.problems if p.level == "error"]
    if errors:
        _print_problems(errors)
        raise InputError(f"{len(errors)} error(s) in the requirement items; fix them before exporting")
    suspects = check_all(loaded, {}, []).suspects
    if args.reqif is not None:
        cases, case_problems = load_cases_checked(args.cases)
        for p in case_problems:
            print(f"{p} (test cases left out of the ReqIF export)", file=sys.stderr)
        write(args.reqif, to_reqif(loaded.requirements, cases))
        linked = {c for r in loaded.requirements for c in r.verified_by if c in cases}
        print(f"wrote {len(loaded.requirements)} requirements and {len(linked)} linked test cases to {args.reqif} (ReqIF)")
    if args.csv is not None:
        write(args.csv, to_csv(loaded.requirements, suspects))
        print(f"wrote {len(loaded.requirements)} requirements to {args.csv} (CSV)")
    return 0
