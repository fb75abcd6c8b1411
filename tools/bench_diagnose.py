"""Diagnosis wall time: a 25 s record at 1 kHz, every single candidate and the top pairs, both cores.

    python tools/bench_diagnose.py            # 2 processes (issue 6 target: under 3 minutes)
    python tools/bench_diagnose.py --jobs 1   # the same in one process, for comparison

The record is a generated excitation case (verification.diagnosis.excitation, 25 s) simulated with
two hidden effects (pawl clearance 4 deg and screw-nut friction 0.012), so the pair step runs, and
white plus correlated sensor noise. The kernel is compiled (numba cache) before the clock starts.
The machine is shared by several engineers: timings measured while others work are pessimistic.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from thsa_verify.model.params import resolve
from thsa_verify.verification.diagnosis.data import read_measured
from thsa_verify.verification.diagnosis.excitation import excitation_case, write_record
from thsa_verify.verification.diagnosis.pipeline import diagnose

HIDDEN = ["noback_rotary_backlash:clearance_deg=4", "screw_nut_friction:f_c=0.012"]
TARGET_S = 180.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = write_record(excitation_case(args.seed, 25.0), Path(tmp) / "bench.csv", withs=HIDDEN, seed=args.seed,
                            sigma={"trim_speed_mm_s": 0.05, "motor_current_A": 0.05, "load_force_N": 20.0},
                            correlated={"trim_speed_mm_s": (0.03, 0.95), "motor_current_A": (0.03, 0.95)})
        measured = read_measured(path)
    print(f"record: {measured.duration_s:g} s at {1 / measured.dt:g} Hz ({measured.t.size} samples); "
          f"hidden {', '.join(HIDDEN)}; {args.jobs} processes; load average {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    d = diagnose(measured, resolve("baseline"), seed=0, jobs=args.jobs)
    wall = time.perf_counter() - t0
    steps = {}
    for v in d.verdicts:
        steps.setdefault(v.step, []).append(v.candidate.id)
    print(f"candidates: step 1 {len(steps.get(1, []))} singles; step 2 pairs with {steps.get(2, [])}")
    print(f"named: {[(v.candidate.id, {k: round(x, 5) for k, x in v.parameters.items()}) for v in d.causes]}")
    print(f"wall {wall:.1f} s (calibration {d.timing['calibration_s']:.1f} s, selection {d.timing['selection_s']:.1f} s); "
          f"target < {TARGET_S:.0f} s: {'met' if wall < TARGET_S else 'MISSED'}")
    return 0 if wall < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
