"""False-alarm sweep: diagnosis of noise-only records must name nothing, seed after seed.

    python tools/diagnose_null_sweep.py              # 10 seeds, 8 s excitation records (issue 6)
    python tools/diagnose_null_sweep.py --seeds 20 --duration 12

Each seed draws its own excitation case (verification.diagnosis.excitation) and its own white plus
correlated sensor noise, simulates the baseline model (nothing hidden) and diagnoses the record
against the baseline. The test suite runs a null record of the drawn rig (tests/test_diagnosis_rig.py); this
is the 10-seed sweep on our own model. It also prints the held-out error (noise units) of each null record, the figure
that NOISE_LEVEL_LIMIT (pipeline.py) must stay above. Exit status 1 if any seed names a cause.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from thsa_verify.model.params import resolve
from thsa_verify.verification.diagnosis.data import read_measured
from thsa_verify.verification.diagnosis.excitation import excitation_case, write_record
from thsa_verify.verification.diagnosis.pipeline import NOISE_LEVEL_LIMIT, diagnose


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--duration", type=float, default=8.0)
    args = ap.parse_args(argv)
    false_alarms = 0
    held = []
    for seed in range(args.seeds):
        with tempfile.TemporaryDirectory() as tmp:
            path = write_record(excitation_case(1000 + seed, args.duration), Path(tmp) / "null.csv", seed=seed,
                                sigma={"trim_speed_mm_s": 0.05, "motor_current_A": 0.05, "load_force_N": 20.0},
                                correlated={"trim_speed_mm_s": (0.03, 0.95), "motor_current_A": (0.03, 0.95)})
            measured = read_measured(path)
        t0 = time.perf_counter()
        d = diagnose(measured, resolve("baseline"), seed=seed)
        named = [v.candidate.id for v in d.causes]
        false_alarms += bool(named)
        best = max(d.verdicts, key=lambda v: v.delta_bic)
        held.append(d.gain["extended"]["heldout_error"])
        print(f"seed {seed:2d}: named {named or 'nothing'}; largest BIC gain {best.delta_bic:.1f} "
              f"({best.candidate.id}, threshold {best.null_threshold:.1f}); held-out error {held[-1]:.3f} noise units "
              f"(unexplained above {NOISE_LEVEL_LIMIT:g}); {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"{false_alarms} false alarm(s) in {args.seeds} seeds; held-out error of the calibrated model "
          f"max {max(held):.3f}, mean {sum(held) / len(held):.3f} noise units (the limit NOISE_LEVEL_LIMIT is {NOISE_LEVEL_LIMIT:g})")
    return 1 if false_alarms else 0


if __name__ == "__main__":
    sys.exit(main())
