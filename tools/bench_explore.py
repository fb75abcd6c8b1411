"""Benchmark of verify explore: mutation checks (ARCH-COMP style) and scenario throughput.

Mutation checks weaken the model in ways that must break a requirement and count how often the
search finds it: falsification rate over 10 seeds and the median number of simulated scenarios to
the first falsification, for the Hypothesis search (ci profile settings, one seed per trial) next
to a uniform random sampler drawing from the same domain with the same budget.

Throughput: scenarios simulated per minute across all cores (one requirement per worker) for
typical 5-10 s tracking and nominal scenarios, Hypothesis overhead and metrics included.

    python tools/bench_explore.py                  # everything (several minutes on 2 cores)
    python tools/bench_explore.py --only throughput
    python tools/bench_explore.py --seeds 3 --budget 20 --json
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path


from thsa_verify.verification.exploration.explore import explore_task, run_tasks, tasks_for  # noqa: E402
from thsa_verify.verification.requirements.items import load_requirements  # noqa: E402

# (name, requirement, model overrides, what the mutation breaks)
MUTANTS = [
    ("weak-noback", "THSA-SAF-003", ("noback.mu_s=0.0005", "noback.mu_c=0.0004"),
     "no-back stick friction far below the screw-lead torque: back-driven at any load"),
    ("weak-noback-subtle", "THSA-SAF-003", ("noback.mu_s=0.0021", "noback.mu_c=0.00168"),
     "no-back friction just above the limit: drifts only with a low tolerance draw under light load"),
    ("blind-jam-speed", "THSA-SAF-012", ("monitor.jam_speed_threshold=2000",),
     "jam speed threshold above any jam discrepancy (the position discrepancy monitor still watches)"),
    ("blind-jam-monitor", "THSA-SAF-012", ("monitor.jam_speed_threshold=2000", "monitor.jam_angle_threshold=10000"),
     "both jam monitor thresholds above what a jam produces"),
    ("blind-jam-speed-ext", "THSA-SAF-011", ("monitor.jam_speed_threshold=2000",),
     "as blind-jam-speed, external jams"),
    ("blind-jam-monitor-ext", "THSA-SAF-011", ("monitor.jam_speed_threshold=2000", "monitor.jam_angle_threshold=10000"),
     "as blind-jam-monitor, external jams"),
    ("slow-speed-loop", "THSA-PER-001", ("control.omega_c=8",), "speed-loop crossover 8 rad/s instead of 115"),
    ("slow-speed-loop-subtle", "THSA-PER-001", ("control.omega_c=22",),
     "speed-loop crossover 22 rad/s: E_vmax near 40 % only in the aiding quadrants at speed"),
]


def _tasks_for_trials(reqs, name, rid, sets, seeds, budget):
    base = tasks_for([reqs[rid]], "ci", budget, 0, sets, out_dir=None)[0]
    out = []
    for s in range(seeds):
        for sampler in ("hypothesis", "uniform"):
            out.append((name, sampler, s, replace(base, seed=1000 + s, sampler=sampler, examples=budget,
                                                          continue_after_failure=False)))
    return out


def _trial(item):
    name, sampler, s, task = item
    r = explore_task(task)
    return name, sampler, s, r


def mutation_checks(seeds: int, budget: int, jobs: int, only=None) -> list[dict]:
    reqs = {r.id: r for r in load_requirements().requirements}
    mutants = [m for m in MUTANTS if not only or m[0] in only]
    items = [it for name, rid, sets, _why in mutants for it in _tasks_for_trials(reqs, name, rid, sets, seeds, budget)]
    results: dict[tuple, list] = {}
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for name, sampler, _s, r in pool.map(_trial, items):
            results.setdefault((name, sampler), []).append(r)
    rows = []
    for name, rid, sets, why in mutants:
        for sampler in ("hypothesis", "uniform"):
            rs = results[(name, sampler)]
            hits = [r for r in rs if r["falsified"]]
            to_falsify = [r["examples_to_falsify"] for r in hits]
            rows.append({
                "mutant": name, "requirement": rid, "sets": list(sets), "why": why, "sampler": sampler,
                "trials": len(rs), "falsified": len(hits), "rate": len(hits) / len(rs),
                "median_examples_to_falsify": statistics.median(to_falsify) if to_falsify else None,
                "median_shrunk_margin": statistics.median([r["counterexample_margin"] for r in hits]) if hits else None,
                "median_worst_margin": statistics.median([r["worst_margin"] for r in rs if r["worst_margin"] is not None]),
                "median_wall_s": statistics.median([r["wall_s"] for r in rs]),
            })
    return rows


def throughput(examples: int, jobs: int) -> dict:
    reqs = [r for r in load_requirements().requirements if r.id in ("THSA-PER-001", "THSA-SAF-004")]
    tasks = tasks_for(reqs, "ci", examples, 0, (), out_dir=None)
    start = time.perf_counter()
    res = run_tasks(tasks, jobs)
    wall = time.perf_counter() - start
    n = sum(r["examples"] + r["invalid"] for r in res)
    return {"scenarios": n, "wall_s": round(wall, 2), "per_minute": round(n / wall * 60.0), "jobs": jobs,
            "requirements": [r["id"] for r in res], "scenario_length_s": "5-10 (tracking, nominal domains)",
            "falsified": [r["id"] for r in res if r["falsified"]]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budget", type=int, default=40, help="examples per trial (both samplers)")
    ap.add_argument("--throughput-examples", type=int, default=200, help="scenarios per requirement for the throughput run")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--only", choices=("mutants", "throughput"), default=None)
    ap.add_argument("--mutants", default=None, metavar="NAME,...", help="run only these mutants (names above)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    out = {"machine": {"cores": os.cpu_count(), "load_average": list(os.getloadavg())}}
    if args.only in (None, "mutants"):
        t0 = time.perf_counter()
        only = set(args.mutants.split(",")) if args.mutants else None
        unknown = (only or set()) - {m[0] for m in MUTANTS}
        if unknown:
            ap.error(f"unknown mutant(s): {', '.join(sorted(unknown))}; mutants: {', '.join(m[0] for m in MUTANTS)}")
        out["mutants"] = mutation_checks(args.seeds, args.budget, args.jobs, only)
        out["mutants_wall_s"] = round(time.perf_counter() - t0, 1)
    if args.only in (None, "throughput"):
        out["throughput"] = throughput(args.throughput_examples, args.jobs)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    if "mutants" in out:
        print(f"Mutation checks: {args.seeds} seeds x budget {args.budget} examples ({out['mutants_wall_s']} s)")
        print(f"{'mutant':<24}{'requirement':<14}{'sampler':<12}{'falsified':>10}{'median ex.':>12}{'shrunk m.':>12}{'worst m.':>12}")
        for r in out["mutants"]:
            med = "-" if r["median_examples_to_falsify"] is None else f"{r['median_examples_to_falsify']:g}"
            sm = "-" if r["median_shrunk_margin"] is None else f"{r['median_shrunk_margin']:+.3g}"
            print(f"{r['mutant']:<24}{r['requirement']:<14}{r['sampler']:<12}{r['falsified']:>4}/{r['trials']:<5}{med:>12}"
                  f"{sm:>12}{r['median_worst_margin']:>+12.3g}")
    if "throughput" in out:
        t = out["throughput"]
        print(f"Throughput: {t['scenarios']} scenarios ({t['scenario_length_s']} s) in {t['wall_s']} s on {t['jobs']} "
              f"workers = {t['per_minute']} scenarios/min (load average at start {out['machine']['load_average'][0]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
