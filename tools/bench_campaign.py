"""Campaign throughput: one process vs the local Dask cluster, and the scheduling overhead share.

    python tools/bench_campaign.py                       # 2,000 samples of a 10 s scenario (issue 7)
    python tools/bench_campaign.py --samples 200 --jobs 2

The scenario is a 10 s trim down at 15 mm/s under a triangular 29 kN load (the paper's 5.1 inputs,
cut to 10 s), at the shipped `tolerances` campaign's dt_s (none since the adaptive solver became the
default: the configuration's own step and solver; the fixed kernel at 5e-5 s before), with its seven tolerances.
Both runs compute the same samples; the script checks that their statistics are identical.

- one process: the campaign's batches run one after the other in this process (simulator warm);
- local cluster: `run_campaign` on a LocalCluster of --jobs worker processes (default: the cores).
  Its wall time counts from the first batch sent to the last record stored; the cluster start and
  the workers' one-off warm-up (imports, numba cache) are reported apart.
- overhead share = 1 - (sum of in-task compute) / (workers x wall): the share of the workers' time
  not spent computing samples (scheduling, serialisation, the idle tail of the last batches).

The machine is shared: timings measured while others work are pessimistic.
"""
from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import yaml

CASE = {
    "id": "bench-10s-triangular-load", "title": "10 s trim down at 15 mm/s under a triangular 29 kN load (benchmark)",
    "kind": "simulation", "config": "full", "duration_s": 10.0,
    "command": {"shape": "trapezoid", "amplitude": -15.0, "accel": 30.0, "start_s": 1.0, "hold_s": 8.0},
    "load": {"shape": "triangle", "amplitude": 29000.0, "period_s": 15.0, "start_s": 1.0, "delay_s": 0.75},
    "faults": [], "verifies": ["THSA-PER-001", "THSA-SAF-004"],
}


def bench_spec(folder: Path, samples: int) -> Path:
    shipped = yaml.safe_load((Path(__file__).resolve().parent.parent / "verification/campaigns/tolerances.yaml").read_text())
    (folder / "bench-case.yaml").write_text(yaml.safe_dump(CASE))
    spec = {"id": "bench", "title": "campaign benchmark", "samples": samples, "seed": 1, "design": "lhs", "dt_s": shipped.get("dt_s"),
            "requirements": {"THSA-PER-001": {"target": 1e-3}, "THSA-SAF-004": {"target": 1e-3}},
            "scenarios": ["bench-case.yaml"], "parameters": shipped["parameters"]}
    path = folder / "bench.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from thsa_verify.verification.campaign.spec import load_spec
    from thsa_verify.verification.campaign.run import run_campaign
    from thsa_verify.verification.campaign.work import warm_up

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = load_spec(bench_spec(tmp, args.samples))
        warm_up()
        one = run_campaign(spec, tmp / "one", here=True, progress=False)
        t0 = time.perf_counter()
        many = run_campaign(spec, tmp / "cluster", jobs=args.jobs, progress=False)
        end_to_end = time.perf_counter() - t0
        identical = one["statistics"] == many["statistics"]
    r1, rn = one["run"], many["run"]
    out = {
        "samples": args.samples, "scenario_s": CASE["duration_s"], "dt_s": spec.dt_s,
        "one_process": {"wall_s": r1["wall_s"], "samples_per_s": r1["samples_per_s"], "batches": r1["batches"],
                        "compute_per_sample_s": round(r1["compute_s"] / args.samples, 5)},
        "local_cluster": {"workers": rn["workers"], "wall_s": rn["wall_s"], "samples_per_s": rn["samples_per_s"],
                          "batches": rn["batches"], "samples_per_batch": round(args.samples / rn["batches"], 1),
                          "overhead_share": rn["overhead_share"],
                          "compute_per_sample_s": round(rn["compute_s"] / args.samples, 5),
                          "end_to_end_s": round(end_to_end, 2),
                          "startup_and_warm_up_s": round(end_to_end - rn["wall_s"], 2)},
        "speedup": round(rn["samples_per_s"] / r1["samples_per_s"], 3),
        "statistics_identical": identical,
        "load_average": os.getloadavg()[0],
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        lc = out["local_cluster"]
        step = f"dt = {spec.dt_s:g} s" if spec.dt_s is not None else "the configuration's own step and solver"
        print(f"{args.samples} samples of a {CASE['duration_s']:g} s scenario at {step} "
              f"(load average {out['load_average']:.1f} on {os.cpu_count()} cores: shared machine, pessimistic)")
        print(f"  one process:   {r1['samples_per_s']:7.2f} samples/s  ({r1['wall_s']:.1f} s, "
              f"{1e3 * out['one_process']['compute_per_sample_s']:.1f} ms per sample)")
        print(f"  local cluster: {rn['samples_per_s']:7.2f} samples/s  ({rn['wall_s']:.1f} s on {lc['workers']} workers, "
              f"{lc['batches']} batches of ~{lc['samples_per_batch']:g}, "
              f"{1e3 * lc['compute_per_sample_s']:.1f} ms per sample in a worker)")
        print(f"  speed-up {out['speedup']:.2f}x; scheduling overhead share {100 * lc['overhead_share']:.2f} % of the "
              f"workers' time; cluster start + warm-up {lc['startup_and_warm_up_s']:.1f} s (once per campaign)")
        print(f"  statistics identical: {identical}")
    return 0 if identical else 1


if __name__ == "__main__":
    raise SystemExit(main())
