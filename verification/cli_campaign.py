"""`verify campaign SPEC`: a tolerance / Monte Carlo campaign on Dask, its statistics and its report."""
from __future__ import annotations

import json
import sys
from pathlib import Path

DEFAULT_OUT = Path("build/campaigns")


def register(sub) -> None:
    p = sub.add_parser("campaign", help="Monte Carlo campaign over parameter tolerances on Dask: P(violation), margins, drivers")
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
    p.set_defaults(func=run)


def run(args) -> int:
    from .campaign import load_spec
    from .campaign_run import run_campaign, write_replays
    from .errors import InputError

    spec = load_spec(args.spec).with_overrides(args.samples, args.seed)
    if args.seed is not None and args.seed < 0:
        raise InputError("must not be negative", field="--seed")
    out = args.out or DEFAULT_OUT / spec.id
    try:
        results = run_campaign(spec, out, scheduler=args.scheduler, jobs=args.jobs, resume=args.resume, batch=args.batch)
    except KeyboardInterrupt:
        print(f"verify: campaign stopped; finished samples are in {out}/samples.jsonl; "
              f"continue with `verify campaign {args.spec} --out {out} --resume` (same --samples/--seed)", file=sys.stderr)
        return 130
    replays = write_replays(spec, results, out)
    from reports.campaign_report import write_campaign_report  # rendering lives in reports/, called from this layer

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
    """1 when a declared statistical target is not demonstrated, 0 otherwise."""
    verdicts = [st["verdict"] for st in results["statistics"]["requirements"].values() if st["verdict"]]
    return 0 if all(v["status"] == "pass" for v in verdicts) else 1
