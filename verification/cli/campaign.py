"""`verify campaign SPEC`: a tolerance / Monte Carlo campaign on Dask, its statistics and its report."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help, exit_statuses

DEFAULT_OUT = Path("build/campaigns")


def register(sub) -> None:
    p = sub.add_parser("campaign", help="Monte Carlo campaign over parameter tolerances on Dask: P(violation), margins, drivers",
                       description="Draw the spec's parameter (and operating-condition) distributions, run every sample's "
                                   "scenarios on a Dask cluster, and write DIR/results.json (failures / samples with "
                                   "Clopper-Pearson bounds, margin quantiles, Spearman sensitivity with significance), "
                                   "DIR/campaign.html and DIR/worst/*.yaml (replayable worst samples). " + exit_statuses(
                                       "declared P(violation) target", "is demonstrated (a target shown violated fails; "
                                       "one not yet demonstrated is inconclusive; diverged samples are an error)"),
                       epilog="examples:\n  verify campaign tolerances --samples 200 --jobs 2\n"
                              "  verify campaign tolerances --out build/campaigns/tol --resume\n"
                              "  verify campaign tolerances --scheduler tcp://host:8786 --samples 100000",
                       formatter_class=Help)
    p.add_argument("spec", metavar="SPEC.yaml", help="campaign spec (a file, or a name in verification/campaigns/)")
    p.add_argument("--samples", type=int, default=None, metavar="N", help="number of samples (default: the spec's)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="design seed (default: the spec's)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786 (default: a local cluster of --jobs processes)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="local cluster worker processes (default: the core count)")
    p.add_argument("--batch", type=int, default=None, metavar="N", help="samples per task (default: sized from the measured time per sample)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help=f"output directory (default: {DEFAULT_OUT}/<spec id>/)")
    p.add_argument("--json", action="store_true", help="print the results (statistics) as JSON on stdout")
    p.add_argument("--resume", action="store_true", help="continue a stopped campaign in DIR without recomputing its finished samples")
    from thsa_verify.verification.model_under_test.cli import add_model_options

    add_model_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from thsa_verify.verification.campaign.spec import load_spec
    from thsa_verify.verification.campaign.run import run_campaign, write_replays
    from thsa_verify.verification.errors import InputError

    if args.seed is not None and args.seed < 0:
        raise InputError("must not be negative", field="--seed")
    spec = load_spec(args.spec).with_overrides(args.samples, args.seed)
    from thsa_verify.verification.model_under_test.cli import activate_from

    activate_from(args)  # the model under test of the campaign's workers too (exported in the environment)
    from thsa_verify.verification import project

    out = args.out or project.current().root / DEFAULT_OUT / spec.id
    try:
        results = run_campaign(spec, out, scheduler=args.scheduler, jobs=args.jobs, resume=args.resume, batch=args.batch)
    except KeyboardInterrupt:
        print(f"verify: campaign stopped; finished samples are in {out}/samples.jsonl; "
              f"continue with `verify campaign {args.spec} --out {out} --resume` (same --samples/--seed)", file=sys.stderr)
        return 130
    replays = write_replays(spec, results, out)
    from thsa_verify.reports.campaign_report import write_campaign_report  # rendering lives in reports/, called from this layer

    write_campaign_report(out, results, replays)
    if args.json:
        print(json.dumps(results, indent=2, sort_keys=True))
        return _status(results)
    stats = results["statistics"]["requirements"]
    for rid, st in stats.items():
        v = st["verdict"]
        top = next((s for s in st["sensitivity"] if s["rho"] is not None), None)
        drv = f"; top driver {top['parameter']} (rho {top['rho']:+.2f})" if top else ""
        q = st["margin"]["quantiles"]
        verdict = f"{v['status']}: {v['reason']}" if v else f"P(violation) <= {st['p_upper_95']:.3g} (95 %)"
        print(f"{rid}: {st['failures']}/{st['samples']} failed, min margin {q.get('0', float('nan')):+.3f}, "
              f"median {q.get('0.5', float('nan')):+.3f}{drv}; {verdict}")
    r = results["run"]
    share = "" if r["overhead_share"] is None else f", {100 * r['overhead_share']:.1f} % outside sample compute"
    print(f"{spec.samples} samples ({r['computed']} computed, {r['resumed_from']} resumed) on {r['workers']} worker(s) "
          f"in {r['wall_s']:.1f} s{share}; report in {out}/campaign.html")
    return _status(results)


def _status(results) -> int:
    """`verify run`'s exit scheme (evaluate.EXIT) over the declared targets: 1 a target shown violated (even the
    lower confidence bound is above it), 4 none violated but samples diverged (more samples would not fix that),
    3 some target not yet demonstrated, 0 every one demonstrated."""
    return exit_status(results["statistics"]["requirements"].values())


def exit_status(per_requirement) -> int:
    """Exit status from each requirement's campaign statistics (``verdict`` and ``errors``, stats.py)."""
    from thsa_verify.verification.evidence.evaluate import ERROR, EXIT, FAIL, PASS, worst

    statuses = [ERROR if st.get("errors") and st["verdict"]["status"] != FAIL else st["verdict"]["status"]
                for st in per_requirement if st["verdict"]]
    return EXIT[worst(statuses)] if statuses else EXIT[PASS]


# ---------------------------------------------------------------- `verify run` side
def statistical_targets(specs_dir: Path | None = None) -> dict[str, list]:
    """Requirement id -> the shipped campaign specs that declare a P(violation) target for it."""
    from thsa_verify.verification.campaign.spec import campaigns_dir, load_spec

    out: dict[str, list] = {}
    for path in sorted(Path(specs_dir or campaigns_dir()).glob("*.yaml")):
        spec = load_spec(path)
        for ch in spec.checks:
            if ch.target is not None:
                out.setdefault(ch.requirement, []).append(spec)
    return out


def run_hook(report_dir: str | Path, *, jobs: int | None = None, scheduler: str | None = None, samples: int | None = None,
             specs_dir: Path | None = None, progress=None):
    """A callable ``(requirements, cases) -> {id: [verdict, ...]}`` for `verify run`.

    Runs (or resumes: the folder is named after the spec's fingerprint, so an unchanged campaign is
    never recomputed) every shipped campaign that declares a target for a selected requirement,
    into ``REPORT_DIR/campaigns/<id>-<fingerprint>/``, and returns one statistical verdict per
    (requirement, campaign): ``{"campaign", "status" (pass | fail | inconclusive), "target",
    "confidence", "p_upper", "failures", "samples", "errors", "worst_margin", "reason", "report"}``,
    the report path relative to ``REPORT_DIR``.
    """
    from thsa_verify.verification.campaign.run import run_campaign, write_replays
    from thsa_verify.reports.campaign_report import write_campaign_report

    def statistical(reqs, _cases) -> dict[str, list[dict]]:
        wanted = {r.id if hasattr(r, "id") else str(r) for r in reqs}
        by_spec: dict[str, object] = {}
        for rid, specs in statistical_targets(specs_dir).items():
            if rid in wanted:
                for spec in specs:
                    by_spec[str(spec.path)] = spec
        out: dict[str, list[dict]] = {}
        for _path, spec in sorted(by_spec.items()):
            spec = spec.with_overrides(samples)
            folder = Path(report_dir) / "campaigns" / f"{spec.id}-{spec.fingerprint()}"
            bar = progress if progress is not None else False
            results = run_campaign(spec, folder, scheduler=scheduler, jobs=None if scheduler else jobs, resume=True,
                                   progress=bar)
            write_campaign_report(folder, results, write_replays(spec, results, folder))
            for rid, st in results["statistics"]["requirements"].items():
                v = st["verdict"]
                if v is None or rid not in wanted:
                    continue
                out.setdefault(rid, []).append({
                    "campaign": spec.id, "status": v["status"], "target": v["target"], "confidence": v["confidence"],
                    "p_upper": v["upper"], "failures": st["failures"], "samples": st["samples"], "errors": st["errors"],
                    "worst_margin": st["margin"]["quantiles"].get("0"), "reason": v["reason"],
                    "report": (folder / "campaign.html").relative_to(Path(report_dir)).as_posix()})
        return out

    return statistical
