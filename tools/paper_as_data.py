"""The paper's own comparisons (Tables 3-4) as diagnoses: the `full` model's output is the "measured"
data, the model under diagnosis is the full model with the one effect at zero.

    python tools/paper_as_data.py            # both tables
    python tools/paper_as_data.py --table 4  # Table 4 only

Table 3: case paper-5.1-triangular-load, base `--config full --with load_path_backlash:b_pb_mm=0`;
Table 4: case paper-5.2-triangular-speed, base `--config full --with noback_rotary_backlash:clearance_deg=0`.
The data are simulated by the default solver (the adaptive one) with white sensor noise (0.05 mm/s, 0.05 A,
as the acceptance check uses); diagnosis fits with the fixed kernel at 5e-5 s. Printed per table: the named cause with its
fitted value against the full model's, and the paper's indexes of the model without the effect (the
paper's "without" row), of the extended model diagnosis builds, and of the data (the full model).
Timings on this shared 2-core machine are pessimistic.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from thsa_verify.model.params import EFFECTS, resolve
from thsa_verify.verification.evidence.cases import load_case
from thsa_verify.verification.diagnosis.data import read_measured
from thsa_verify.verification.diagnosis.excitation import add_sensor_noise
from thsa_verify.verification.diagnosis.pipeline import diagnose
from thsa_verify.verification.evidence.case_run import run_case
from thsa_verify.verification.measured import write_csv

TABLES = {
    3: ("paper-5.1-triangular-load", "load_path_backlash", "b_pb_mm"),
    4: ("paper-5.2-triangular-speed", "noback_rotary_backlash", "clearance_deg"),
}
KEYS = ("t_bf_l_s", "t_fb_l_s", "I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct")
NOISE = {"trim_speed_mm_s": 0.05, "motor_current_A": 0.05}


def run_table(no: int, seed: int) -> bool:
    case_id, effect, name = TABLES[no]
    case = load_case(case_id)
    full = resolve("full")
    pkey, unit = EFFECTS[effect][name]
    truth = full.params[pkey].value  # file unit == the name's unit for these two effects
    res = run_case(case, config="full").result
    res.channels.update(add_sensor_noise({ch: res[ch] for ch in NOISE}, NOISE, np.random.default_rng(seed)))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{case_id}-full.csv"
        write_csv(res, path, {"source": "tools/paper_as_data.py", "case": case_id, "config": "full"})
        measured = read_measured(path)
    base = resolve("full", withs=[f"{effect}:{name}=0"])
    t0 = time.perf_counter()
    d = diagnose(measured, base, seed=seed)
    wall = time.perf_counter() - t0
    g = d.gain
    print(f"\nTable {no}: {case_id}; data = full model, base = full with {effect}:{name}=0 "
          f"(diagnosis {wall:.1f} s, {d.timing['simulations']} simulations in this process, {d.timing['jobs']} processes)")
    named = [(v.candidate.id, v.parameters, v.ambiguous_with) for v in d.causes]
    print(f"  named: {named if named else 'nothing'}")
    top = d.causes[0] if d.causes else None
    ok = top is not None and top.candidate.id == effect
    if ok:
        got = top.parameters[name]
        lo, hi = top.intervals[name]
        print(f"  {name}: fitted {got:.4g} [{lo:.4g}, {hi:.4g}] vs full model {truth:g} ({100 * (got / truth - 1):+.1f} %)")
        ok = abs(got / truth - 1) <= 0.2
    print(f"  {'model':<34}" + "".join(f"{k:>12}" for k in KEYS))
    for label, idx in ((f"without {effect} (base)", g["baseline"]["indexes"]),
                       ("extended by diagnosis", g["extended"]["indexes"]),
                       ("full model (the data)", g["measured"]["indexes"])):
        print(f"  {label:<34}" + "".join(f"{'-' if idx.get(k) is None else format(idx[k], '.4g'):>12}" for k in KEYS))
    for ch in ("trim_speed_mm_s", "motor_current_A"):
        b, x = g["baseline"]["channels"][ch], g["extended"]["channels"][ch]
        print(f"  fit % {ch:<28}{b['fit_pct']:>12.3f}{x['fit_pct']:>12.3f}")
    print(f"  held-out error (noise units)      {g['baseline']['heldout_error']:>12.3f}{g['extended']['heldout_error']:>12.3f}"
          f"   ({g['extended']['heldout_reduction_pct']:+.1f} %)")
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table", type=int, choices=sorted(TABLES), action="append")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    oks = [run_table(no, args.seed) for no in (args.table or sorted(TABLES))]
    print("\nresult:", "every removed effect named and recovered within 20 %" if all(oks) else "NOT all recovered")
    return 0 if all(oks) else 1


if __name__ == "__main__":
    sys.exit(main())
