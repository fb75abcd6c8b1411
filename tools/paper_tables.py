#!/usr/bin/env python3
"""Side-by-side Tables 3 and 4: this model vs the paper's simulation rows vs the experiment.

    python tools/paper_tables.py            # default solver step
    python tools/paper_tables.py --dt 1e-5  # check step convergence of the table

The paper's "without" rows are the `full` model with that one effect at zero (the brief):
Table 3 `--with load_path_backlash:b_pb_mm=0`, Table 4 `--with noback_rotary_backlash:clearance_deg=0`.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from thsa_verify.verification.evidence.cases import load_case  # noqa: E402
from thsa_verify.verification.evidence.case_run import run_case  # noqa: E402

KEYS = ("t_bf_l_s", "t_fb_l_s", "I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct")
ROWS = [
    ("Table 3 (5.1)", "paper-5.1-triangular-load", [
        ("without load-path nonlinear compliance", ("load_path_backlash:b_pb_mm=0",),
         {"E_vmax_pct": 14.8, "E_vmean_pct": 0.00}),
        ("full model", (), {"t_bf_l_s": 9.360, "t_fb_l_s": 1.116, "I_mo_A": 3.41, "I_ma_A": 4.35, "E_vmax_pct": 31.8, "E_vmean_pct": 0.00}),
        ("experiment", None, {"I_mo_A": 2.75, "I_ma_A": 3.75, "E_vmax_pct": 29.9, "E_vmean_pct": 0.19}),
    ]),
    ("Table 4 (5.2)", "paper-5.2-triangular-speed", [
        ("without no-back rotary backlash", ("noback_rotary_backlash:clearance_deg=0",),
         {"t_bf_l_s": 0.688, "t_fb_l_s": 12.414, "I_mo_A": -4.98, "I_ma_A": 6.38, "E_vmax_pct": 4.81, "E_vmean_pct": 0.02}),
        ("full model", (), {"t_bf_l_s": 0.688, "t_fb_l_s": 12.818, "I_mo_A": -4.98, "I_ma_A": 6.23, "E_vmax_pct": 8.08, "E_vmean_pct": 0.02}),
        ("experiment", None, {"I_mo_A": -4.5, "I_ma_A": 7.01, "E_vmax_pct": 7.85, "E_vmean_pct": 0.01}),
    ]),
]


def fmt(v, nd=3):
    return "-" if v is None else f"{v:.{nd}f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=None)
    args = ap.parse_args()
    for table, case_id, rows in ROWS:
        case = load_case(case_id)
        print(f"\n{table}: {case.title}")
        print(f"| {'row':<40} | {'source':<10} | " + " | ".join(f"{k:>10}" for k in KEYS) + " |")
        print("|" + "-" * 42 + "|" + "-" * 12 + "|" + "|".join("-" * 12 for _ in KEYS) + "|")
        for label, withs, paper in rows:
            if withs is not None:
                m = run_case(case, config="full", withs=withs, dt=args.dt).metrics
                print(f"| {label:<40} | {'ours':<10} | " + " | ".join(f"{fmt(m.get(k)):>10}" for k in KEYS) + " |")
                dev = []
                for k in KEYS:
                    if k in paper and m.get(k) is not None:
                        ref = paper[k]
                        dev.append(f"{m[k] - ref:+.3f} s" if k.startswith("t_") else (f"{(m[k] - ref) / abs(ref) * 100:+.1f} %" if ref else "n/a"))
                    else:
                        dev.append("")
                print(f"| {'':<40} | {'paper':<10} | " + " | ".join(f"{fmt(paper.get(k)):>10}" for k in KEYS) + " |")
                print(f"| {'':<40} | {'deviation':<10} | " + " | ".join(f"{d:>10}" for d in dev) + " |")
            else:
                print(f"| {label:<40} | {'rig':<10} | " + " | ".join(f"{fmt(paper.get(k)):>10}" for k in KEYS) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
