#!/usr/bin/env python3
"""How the `assumed, calibrated` parameters were chosen: one-at-a-time sweeps around the shipped
values, each printing the indexes it moves next to the paper's targets.

    python tools/calibrate.py            # all knobs (~1 min)
    python tools/calibrate.py eta        # one knob
    python tools/calibrate.py --cross    # calibration kept apart from validation (issue 11)
    python tools/calibrate.py --cross --write   # ... and store the table for the report's credibility section

--cross fits the gear efficiency (the one fitted parameter both tables move) on one experiment's paper
simulation row and predicts the other's: fit on 5.1 -> predict 5.2, fit on 5.2 -> predict 5.1, each
predicted row printed beside the paper's simulation and rig rows. The spread of the two fits is the
calibration uncertainty the parameter file declares for gearbox.eta.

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

DT = None  # the configuration's own step and solver (the adaptive one: within 0.2 % of the kernel at dt/8 on every index)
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


CROSS_KEYS = ("I_mo_A", "I_ma_A", "E_vmax_pct", "t_bf_l_s", "t_fb_l_s")
PAPER_ROWS = {  # Tables 3-4: the paper's full-model simulation row and its rig (experiment) row
    C51: ({"I_mo_A": 3.41, "I_ma_A": 4.35, "E_vmax_pct": 31.8, "t_bf_l_s": 9.360, "t_fb_l_s": 1.116},
          {"I_mo_A": 2.75, "I_ma_A": 3.75, "E_vmax_pct": 29.9}),
    C52: ({"I_mo_A": -4.98, "I_ma_A": 6.23, "E_vmax_pct": 8.08, "t_bf_l_s": 0.688, "t_fb_l_s": 12.818},
          {"I_mo_A": -4.5, "I_ma_A": 7.01, "E_vmax_pct": 7.85}),
}


def current_misfit(case_id: str, eta: float) -> float:
    """RMS relative error of the mean currents against the paper's simulation row of that table."""
    m = evaluate(case_id, (), "gearbox.eta", eta)
    ref = PAPER_ROWS[case_id][0]
    errs = [(m[k] - ref[k]) / abs(ref[k]) for k in ("I_mo_A", "I_ma_A")]
    return (sum(e * e for e in errs) / len(errs)) ** 0.5


def fit_eta(case_id: str) -> float:
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda eta: current_misfit(case_id, eta), bounds=(0.45, 0.95), method="bounded",
                          options={"xatol": 2e-3})
    return float(res.x)


def cross(write: bool = False) -> int:
    fits = {}
    table = []
    for fit_on, predict in ((C51, C52), (C52, C51)):
        eta = fits[fit_on] = fit_eta(fit_on)
        print(f"\nfit gearbox.eta on {fit_on} (mean currents of its paper row): eta = {eta:.3f}; predict {predict}")
        print(f"| {'row':<34} | " + " | ".join(f"{k:>10}" for k in CROSS_KEYS) + " |")
        print("|" + "-" * 36 + "|" + "|".join("-" * 12 for _ in CROSS_KEYS) + "|")
        rows = [(f"predicted (eta fitted on {fit_on.split('-')[1]})", evaluate(predict, (), "gearbox.eta", eta)),
                (f"this model, shipped eta {0.625}", evaluate(predict, (), "gearbox.eta", 0.625)),
                ("paper simulation", PAPER_ROWS[predict][0]), ("paper rig (experiment)", PAPER_ROWS[predict][1])]
        table.append({"fit_on": fit_on, "predict": predict, "eta": round(eta, 4),
                      "rows": [{"row": label, **{k: (None if m.get(k) is None else round(float(m[k]), 4)) for k in CROSS_KEYS}}
                               for label, m in rows]})
        for label, m in rows:
            print(f"| {label:<34} | " + " | ".join(f"{m[k]:>10.3f}" if m.get(k) is not None else f"{'-':>10}"
                                                   for k in CROSS_KEYS) + " |")
        fitted = evaluate(fit_on, (), "gearbox.eta", eta)
        print(f"  on {fit_on} itself: " + ", ".join(f"{k} {fitted[k]:.3f} (paper {PAPER_ROWS[fit_on][0][k]})"
                                                     for k in ("I_mo_A", "I_ma_A")))
    lo, hi = sorted(fits.values())
    print(f"\ngearbox.eta fitted {fits[C51]:.3f} on 5.1 and {fits[C52]:.3f} on 5.2: one efficiency cannot fit both; "
          f"the parameter file carries eta with the uncertainty +/-{(hi - lo) / 2:.3f} that spread implies")
    if write:
        import json

        from thsa_verify.model.params import load_config
        from thsa_verify.verification.evidence.credibility import CROSS_FILE

        data = {"parameter": "gearbox.eta", "fitted_to": "mean currents I_mo, I_ma of the paper's full-model row",
                "keys": list(CROSS_KEYS), "config_fingerprint": load_config("full").fingerprint(), "dt_s": DT,
                "directions": table, "command": "python tools/calibrate.py --cross --write"}
        CROSS_FILE.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        print(f"wrote {CROSS_FILE}")
    return 0


def main(argv) -> int:
    if argv[:1] == ["--cross"]:
        return cross(write="--write" in argv)
    names = argv or list(KNOBS)
    for n in names:
        if n not in KNOBS:
            print(f"unknown knob {n!r}; knobs: {', '.join(KNOBS)}", file=sys.stderr)
            return 2
        sweep(n)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
