#!/usr/bin/env python3
"""Side-by-side Tables 3 and 4: this model vs the paper's simulation rows vs the experiment.

    python tools/paper_tables.py                           # the default solver (adaptive)
    python tools/paper_tables.py --solver fixed --dt 1e-5  # step convergence of the table (the fixed kernel)

The paper's "without" rows are the `full` model with that one effect at zero (the brief):
Table 3 `--with load_path_backlash:b_pb_mm=0`, Table 4 `--with noback_rotary_backlash:clearance_deg=0`.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from thsa_verify.model.paper_reference import TABLES
from thsa_verify.model.params import SOLVER_METHODS, resolve
from thsa_verify.verification.evidence.cases import load_case  # noqa: E402
from thsa_verify.verification.evidence.case_run import run_case  # noqa: E402

KEYS = ("t_bf_l_s", "t_fb_l_s", "I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct")
ROWS = [(title, case_id, [(r.label, r.withs, r.values) for r in rows.values()])
        for case_id, (title, rows) in TABLES.items()]


def fmt(v, nd=3):
    return "-" if v is None else f"{v:.{nd}f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=None, help="solver.dt (s): the fixed kernel's step")
    ap.add_argument("--solver", choices=SOLVER_METHODS, default=None, help="default: the configuration's (adaptive)")
    args = ap.parse_args()
    config = resolve("full") if args.solver is None else resolve("full").with_solver(args.solver)
    for table, case_id, rows in ROWS:
        case = load_case(case_id)
        print(f"\n{table}: {case.title}")
        print(f"| {'row':<40} | {'source':<10} | " + " | ".join(f"{k:>10}" for k in KEYS) + " |")
        print("|" + "-" * 42 + "|" + "-" * 12 + "|" + "|".join("-" * 12 for _ in KEYS) + "|")
        for label, withs, paper in rows:
            if withs is not None:
                m = run_case(case, config=config, withs=withs, dt=args.dt).metrics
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
