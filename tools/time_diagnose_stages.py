"""Wall time per diagnosis stage on one record of tools/bench_diagnose_rig.py (same plan and draw).

    python tools/time_diagnose_stages.py --seed 7000 --record 16     # seed 7000's record 16 (a Stribeck record)

Prints the whole wall time and the named causes, each pipeline stage's total (stages nest: ``select``
contains the ``evaluate_step`` calls of steps 1-2, ``confirm`` that of the final re-test), and the sequence
of the engine's parallel maps with their task counts and times: where a slow record's time goes, and which
maps leave a core idle (a map of one task on two processes). Run it on a quiet machine.
"""
from __future__ import annotations

import argparse
import functools
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tools"))
import bench_diagnose_rig as bench  # noqa: E402

from thsa_verify.model.params import resolve  # noqa: E402
from thsa_verify.verification.diagnosis import fitting, pipeline  # noqa: E402
from thsa_verify.verification.diagnosis.data import read_measured  # noqa: E402

STAGES = ("calibrate", "polish", "select", "evaluate_step", "refine_selected", "without_refitted", "grid_profile",
          "confirm", "centre_on_profile",
          "profile_interval", "model_form_shifts", "_heldout_many", "_calibration_table")
MAPS = ("gn_many", "refit_many", "refine_many", "profile_many", "candidates_many", "simulated_cv_many",
        "simulated_folds_many", "jacobian_many", "predict_many")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, required=True, help="the bench's --seed")
    ap.add_argument("--record", type=int, required=True, help="the record's number in the bench's output (1-based)")
    ap.add_argument("--duration", type=float, default=25.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--per-effect", type=int, default=5, help="the bench's --per-effect (its plan numbers the records)")
    ap.add_argument("--nulls", type=int, default=20, help="the bench's --nulls")
    args = ap.parse_args(argv)
    todo = bench.plan(args.per_effect, args.nulls)
    if not 1 <= args.record <= len(todo):
        ap.error(f"--record: 1..{len(todo)}")
    i = args.record - 1
    rng = np.random.default_rng(args.seed + i)          # the bench's draw for record i
    case = bench.excitation_case(int(rng.integers(1_000_000)), args.duration)
    with tempfile.TemporaryDirectory() as tmp:
        d = bench.draw_rig(rng, todo[i])
        measured = read_measured(bench.record(case, d, rng, Path(tmp) / "rig.csv"))

    totals: dict[str, list[float]] = {}
    sequence: list[tuple[str, int, float]] = []

    def timed_stage(name):
        f = getattr(pipeline, name)

        @functools.wraps(f)
        def g(*a, **kw):
            t = time.perf_counter()
            out = f(*a, **kw)
            totals.setdefault(name, []).append(time.perf_counter() - t)
            return out
        setattr(pipeline, name, g)

    def timed_map(name):
        f = getattr(fitting.Engine, name)

        def g(self, tasks, *a, **kw):
            t = time.perf_counter()
            out = f(self, tasks, *a, **kw)
            sequence.append((name, len(tasks), time.perf_counter() - t))
            return out
        setattr(fitting.Engine, name, g)

    for name in STAGES:
        timed_stage(name)
    for name in MAPS:
        timed_map(name)
    t0 = time.perf_counter()
    dg = pipeline.diagnose(measured, resolve("baseline"), seed=i, jobs=args.jobs)
    wall = time.perf_counter() - t0
    print(f"record {args.record} of seed {args.seed}: hidden {d.hidden}; {wall:.1f} s; named "
          f"{[(c.candidate.id, c.parameters) for c in dg.causes] or 'nothing'}")
    for name in STAGES:
        if name in totals:
            v = totals[name]
            print(f"  {name:20s} {sum(v):7.1f} s  ({len(v)} call(s): {', '.join(f'{x:.1f}' for x in v)})")
    print("parallel maps in order (name, tasks, s):")
    for name, n, t in sequence:
        print(f"  {name:22s} {n:4d} {t:7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
