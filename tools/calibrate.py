#!/usr/bin/env python3
"""How the `assumed, calibrated` parameters were chosen: one-at-a-time sweeps around the shipped
values, each printing the indexes it moves next to the paper's targets.

    python tools/calibrate.py            # all knobs (~1 min)
    python tools/calibrate.py eta        # one knob

Knobs (and the paper figure each one is pinned to):
  gearbox.eta        mean currents I_mo, I_ma of Tables 3-4 (friction-proportional gear loss)
  noback.clearance   the t_fb,l shift between the Table 4 rows (0.404 s), and t_fb,l of Table 3
  control.a_cmd      E_vmax of the Table 3 row without load-path compliance (14.8 %)
  control.omega_c    E_vmax of both Table 4 rows and their t_fb,l
  load_path.d_ds     E_vmax of the Table 3 full row (ringing of the THS on the disk springs)
  load delay_s       t_bf,l of Table 3 (realised load of the rig's generator lags its demand)
Each sweep varies one knob with the others at their shipped values; the shipped value is marked *.
"""
from __future__ import annotations

import copy
import sys
from pathlib import Path


from thsa_verify.model.paper_reference import row, value as paper_value
from thsa_verify.verification.evidence.cases import load_case, parse_case  # noqa: E402
from thsa_verify.verification.evidence.case_run import run_case  # noqa: E402

DT = 5e-5  # within 0.5 % of the default step on every index (tools/bench_sim.py)
C51, C52 = "paper-5.1-triangular-load", "paper-5.2-triangular-speed"
NO_LP, NO_RB = row(C51, "without").withs, row(C52, "without").withs
P = paper_value   # the paper's printed figure (model/paper_reference.py)

KNOBS = {
    "eta": ("gearbox.eta", [0.58, 0.6, 0.625, 0.65, 0.7], 0.625,
            [(C51, (), "I_mo_A", P(C51, "full", "I_mo_A")), (C51, (), "I_ma_A", P(C51, "full", "I_ma_A")), (C52, (), "I_mo_A", P(C52, "full", "I_mo_A")), (C52, (), "I_ma_A", P(C52, "full", "I_ma_A"))]),
    "clearance": ("noback.clearance", [0.0, 3.0, 5.0, 6.1, 7.0], 6.1,
                  [(C52, (), "t_fb_l_s", P(C52, "full", "t_fb_l_s")), (C51, (), "t_fb_l_s", P(C51, "full", "t_fb_l_s"))]),
    "a_cmd": ("control.a_cmd", [20.0, 24.0, 26.0, 28.0, 0.0], 26.0,
              [(C51, NO_LP, "E_vmax_pct", P(C51, "without", "E_vmax_pct")), (C51, (), "E_vmax_pct", P(C51, "full", "E_vmax_pct")), (C52, (), "E_vmax_pct", P(C52, "full", "E_vmax_pct"))]),
    "omega_c": ("control.omega_c", [60.0, 90.0, 115.0, 150.0, 200.0], 115.0,
                [(C52, NO_RB, "E_vmax_pct", P(C52, "without", "E_vmax_pct")), (C52, (), "E_vmax_pct", P(C52, "full", "E_vmax_pct")), (C52, NO_RB, "t_fb_l_s", P(C52, "without", "t_fb_l_s")),
                 (C52, (), "t_fb_l_s", P(C52, "full", "t_fb_l_s"))]),
    "d_ds": ("load_path.d_ds", [0.0, 2.0e4, 4.0e4, 8.0e4], 4.0e4, [(C51, (), "E_vmax_pct", P(C51, "full", "E_vmax_pct"))]),
    "delay": ("load.delay_s", [0.0, 0.5, 0.75, 1.0], 0.75, [(C51, (), "t_bf_l_s", P(C51, "full", "t_bf_l_s")), (C51, (), "I_ma_A", P(C51, "full", "I_ma_A"))]),
}


def evaluate(case_id, withs, key, value):
    case = load_case(case_id)
    if key == "load.delay_s":
        raw = copy.deepcopy(case.raw)
        raw["load"]["delay_s"] = value
        case = parse_case(raw, case.path, case.lines)
        return run_case(case, withs=withs, dt=DT).metrics
    return run_case(case, withs=withs, sets=[f"{key}={value}"], dt=DT).metrics


def sweep(name: str) -> None:
    key, values, shipped, targets = KNOBS[name]
    print(f"\n{key} (shipped {shipped:g})")
    head = " | ".join(f"{c.split('-')[1]}{'/no-LP' if w == NO_LP else '/no-RB' if w == NO_RB else ''} {k} (paper {ref:g})"
                      for c, w, k, ref in targets)
    print(f"  {'value':>9} | {head}")
    for v in values:
        cells = []
        for case_id, withs, k, _ref in targets:
            m = evaluate(case_id, withs, key, v)
            cells.append(f"{m[k]:.3f}" if m[k] is not None else "-")
        mark = "*" if v == shipped else " "
        print(f"  {v:>8g}{mark} | " + " | ".join(f"{c:>{len(h)}}" for c, h in zip(cells, head.split(" | "))))


def main(argv) -> int:
    names = argv or list(KNOBS)
    for n in names:
        if n not in KNOBS:
            print(f"unknown knob {n!r}; knobs: {', '.join(KNOBS)}", file=sys.stderr)
            return 2
        sweep(n)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
