"""`verify check | run | review | diff | export`: the requirement side of the command line."""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help, exit_statuses
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.model_under_test.cli import activate_from, add_export_options, add_model_options
from thsa_verify.verification.requirements.items import suggest



def _common(p: argparse.ArgumentParser, cases: bool = True) -> None:
    p.add_argument("--requirements", type=Path, default=None, metavar="DIR",
                   help="requirement items directory (default: requirements/ of the source tree)")
    if cases:
        p.add_argument("--cases", type=Path, default=None, metavar="DIR",
                       help="test case directory (default: verification/cases/)")


def register(sub) -> None:
    p = sub.add_parser("check", help="check requirement items and test cases (schema, links, cycles, suspect items)",
                       description="Read every requirement item and test case and report every problem at once, each "
                                   "with file, line and field: schema errors, unknown metrics or units, links to missing "
                                   "items or cases, derivation cycles, and suspect items (changed since their review "
                                   "stamp). Exit status 2 when there is an error, 0 otherwise (suspect items are warnings).",
                       epilog="examples:\n  verify check\n  verify check --requirements my/requirements --cases my/cases\n"
                              "  verify check --results build/reports/results.json   also flag verdicts made from older files",
                       formatter_class=Help)
    _common(p)
    p.add_argument("--results", type=Path, default=None, metavar="FILE",
                   help="also flag verdicts of this results.json that are stale against the current files")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("run", help="verify every requirement against simulation evidence; write the reports",
                       description="Run every test case linked to the (selected) requirements, judge every criterion "
                                   "with its margin, roll parents up from their children, and write OUT/traceability.html "
                                   "(open this first: the matrix, then each requirement's evidence), OUT/coverage.html "
                                   "(what the cases did not reach), OUT/results.json and OUT/junit.xml. The first run "
                                   "compiles the simulator (about 20-60 s, cached afterwards). " + exit_statuses(
                                       suspect=" (or every requirement passes but some item is suspect: changed "
                                               "since its review)"),
                       epilog="examples:\n  verify run                                   everything, reports in build/reports/\n"
                              "  verify run --only THSA-SAF-001 --no-explore  one requirement and its children, no exploration\n"
                              "  verify run --out build/new --jobs 2\n"
                              "  verify run --campaigns --campaign-samples 200  add the statistical verdicts of the campaigns",
                       formatter_class=Help)
    _common(p)
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="output directory (default: the project's reports folder, build/reports/)")
    p.add_argument("--only", nargs="+", default=None, metavar="ID", help="verify only these requirements (and their children)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="parallel processes (default: the core count)")
    p.add_argument("--config", default=None, metavar="FILE",
                   help="run every case on this model configuration (name or YAML file, e.g. the extended-config.yaml "
                        "of `verify diagnose --out`) instead of each case's own; compare with `verify diff`")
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
    add_model_options(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("review", help="record a review: re-stamp items (only their 'reviewed:' line) and log reviewer and date",
                       description="After reviewing an item (typically a suspect one), record it: the item's 'reviewed:' "
                                   "line gets the stamp of its current normative content (text, criteria, links, "
                                   "justification, depends_on parameters, exploration domain, scope decisions and the "
                                   "linked cases' scenarios); every other byte of the file stays. The reviewer, the UTC date and "
                                   "the reviewed content go to reviews/ID.json beside the item, so a later change shows "
                                   "as a diff against what was reviewed.",
                       epilog="example: verify review THSA-SAF-011 --by 'A. Reviewer'", formatter_class=Help)
    p.add_argument("ids", nargs="+", metavar="ID", help="the reviewed items")
    p.add_argument("--by", default=None, metavar="NAME",
                   help="who reviewed (default: git config user.name, else $USER)")
    _common(p, cases=True)
    p.set_defaults(func=cmd_review)

    p = sub.add_parser("diff", help="status and margin changes between two results.json files",
                       description="Compare two results.json files requirement by requirement: status changes and margin "
                                   "changes, shrinking margins first. Exit status 1 when a status got worse, a margin went "
                                   "negative or a positive margin fell by more than --threshold, else 0. Keep a copy of the "
                                   "old results before re-running, e.g. cp build/reports/results.json old-results.json.",
                       epilog="examples:\n  cp build/reports/results.json old-results.json && verify run\n"
                              "  verify diff old-results.json build/reports/results.json\n"
                              "  verify diff old-results.json build/reports/results.json --threshold 0.1 --json",
                       formatter_class=Help)
    p.add_argument("old", type=Path, metavar="OLD", help="the earlier results.json (a copy kept before re-running)")
    p.add_argument("new", type=Path, metavar="NEW", help="the new results.json")
    p.add_argument("--threshold", type=float, default=0.25, metavar="F",
                   help="flag a still-positive margin that fell by more than this fraction (default 0.25)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=cmd_diff)

    p = sub.add_parser("export", help="export the requirement items and links as ReqIF and/or CSV",
                       description="Write the requirement items, their derivation links and their 'verified by' links to "
                                   "test cases as ReqIF 1.2 (imports into DOORS, Polarion, StrictDoc) and/or as CSV (one row "
                                   "per item).",
                       epilog="examples:\n  verify export --reqif thsa.reqif\n  verify export --reqif thsa.reqif --csv thsa.csv\n"
                              "  strictdoc convert thsa.reqif sdoc/     (read it back with StrictDoc)",
                       formatter_class=Help)
    _common(p, cases=True)
    p.add_argument("--reqif", type=Path, default=None, metavar="FILE", help="write ReqIF 1.2 XML to FILE")
    p.add_argument("--csv", type=Path, default=None, metavar="FILE", help="write CSV to FILE")
    add_export_options(p)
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
    config = getattr(args, "config", None)
    if config is not None:
        from thsa_verify.model.params import ConfigError, load_config

        try:
            load_config(config)
        except ConfigError as exc:
            raise InputError(str(exc), field="--config") from None
    if args.out is None:
        from thsa_verify.verification import project

        args.out = project.current().reports
    ensure_writable(args.out)
    model = activate_from(args)  # the model under test, checked before any case runs (verification/model_under_test)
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
            return run_mutation(checked, catalogue, only=ids, jobs=args.jobs, nominal=outcomes, progress=show)
    ev = run_requirements(checked, jobs=args.jobs, only=args.only, progress=show, explore=explore, campaigns=campaigns,
                          mutation=mutation, config=config)
    if tty:
        print()
    results = write_artifacts(args.out, ev, checked)
    if model.kind != "native":
        print(f"model under test: {model.describe()} ({model.identity().get('generation_tool')}, "
              f"FMI {model.identity().get('fmi_version')}, GUID {model.identity().get('guid')})")
    for r in results["requirements"]:
        m = "—" if r["margin"] is None else "0.000" if r["margin"] == 0 else f"{r['margin']:+.3f}"
        flag = " [suspect]" if r["suspect"] else ""
        if r.get("model_evidence"):   # the model run reads a stand-in back: a pass that says little about the design
            flag += f" [model evidence: {r['model_evidence']['kind']}]"
        why = f"  ({r['reason']})" if r["status"] != "pass" and r["reason"] else ""
        print(f"{r['status']:>9}  {m:>8}  {r['id']}  {r['title']}{flag}{why}")
    s = results["summary"]
    na = f"{s['not_applicable']} not applicable, " if s.get("not_applicable") else ""
    print(f"{s['passed']} passed, {s['failed']} failed, {s['justified']} justified, {s['inconclusive']} inconclusive, "
          f"{s['errors']} error(s), {s['not_run']} not run, {na}"
          f"{s['suspect']} suspect; {s['cases']} cases in {time.perf_counter() - start:.1f} s; reports in {args.out}/")
    if not getattr(args, "mutants", False):
        print("mutation adequacy not assessed in this run (verify run --mutants, or verify mutate)")
    print(f"open {Path(args.out) / 'traceability.html'} (the matrix and each requirement's evidence), "
          f"then {Path(args.out) / 'coverage.html'} (what no case reached)")
    status = ev.exit_status()
    if status == 0 and s["suspect"]:
        # Passing evidence on items that changed since their review is not signed off: not a clean exit.
        from thsa_verify.verification.evidence.evaluate import EXIT, INCONCLUSIVE

        print(f"{s['suspect']} suspect item(s): the evidence passes, but not as reviewed; check the change and "
              f"`verify review ID` (exit {EXIT[INCONCLUSIVE]})")
        return EXIT[INCONCLUSIVE]
    return status


REVIEWED_LINE = re.compile(r"^reviewed\s*:.*$", re.MULTILINE)


def restamp_text(text: str, stamp: str) -> str:
    """Replace the top-level ``reviewed:`` line (or append one); every other byte stays as it was.

    The stamp is written quoted: a hex stamp such as ``1234567890123456`` or ``12e4...`` would
    otherwise read back as a number."""
    line = f'reviewed: "{stamp}"'
    if REVIEWED_LINE.search(text):
        return REVIEWED_LINE.sub(line, text, count=1)
    if text and not text.endswith("\n"):
        text += "\n"
    return text + line + "\n"


def cmd_review(args) -> int:
    from thsa_verify.verification.requirements.fingerprint import record_review, review_stamp
    from thsa_verify.verification.requirements.items import load_requirements

    reviewer = _reviewer(args.by)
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
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d")
    for rid in args.ids:
        req = by_id[rid]
        stamp = review_stamp(req)
        text = req.path.read_text(encoding="utf-8")
        req.path.write_text(restamp_text(text, stamp), encoding="utf-8")
        was = "" if req.reviewed == stamp else f" (was {req.reviewed or 'unreviewed'})"
        print(f"{rid}: reviewed {stamp} by {reviewer} on {when}{was}  {req.path}")
    again = {r.id: r for r in load_requirements(args.requirements).requirements}
    bad = [rid for rid in args.ids if again.get(rid) is None or again[rid].reviewed != review_stamp(again[rid])]
    if bad:
        raise InputError(f"re-stamping did not take for {', '.join(bad)}")
    for rid in args.ids:
        record_review(again[rid], reviewer, when)
    return 0


def _reviewer(name: str | None) -> str:
    import os
    import subprocess

    if name is not None:
        if not name.strip():
            raise InputError("must name the reviewer", field="--by")
        return name.strip()
    try:
        proc = subprocess.run(["git", "config", "user.name"], capture_output=True, text=True, timeout=10)
        if proc.returncode == 0 and proc.stdout.strip():
            return proc.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return os.environ.get("USER") or os.environ.get("USERNAME") or "unknown"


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

    if args.fmu is not None:
        from thsa_verify.verification.model_under_test.cli import export_fmu_command

        export_fmu_command(args)
        if args.reqif is None and args.csv is None:
            return 0
    if args.reqif is None and args.csv is None:
        raise InputError("give --reqif FILE, --csv FILE and/or --fmu FILE")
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
