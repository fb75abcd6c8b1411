"""`verify simulate`: run one case and print its indexes, write its time series or its figure."""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from thsa_verify.model.effects import help_text
from thsa_verify.verification.evidence.cases import load_case
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.case_run import run_case

INDEX_KEYS = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
FAULT_KEYS = ("detected", "monitor", "detection_time_s", "frozen", "post_freeze_drift_mm")


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run one test case and report the paper's performance indexes",
                       epilog=help_text(), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", nargs="?", help="case id (in verification/cases/)")
    p.add_argument("--case", dest="case_file", metavar="FILE", help="a case YAML file")
    p.add_argument("--config", default=None, help="full | baseline | FILE (default: the case's)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="group.param=value")
    p.add_argument("--with", dest="withs", action="append", default=[], metavar="EFFECT[:name=value,...]",
                   help="switch a fidelity effect on, optionally with its parameters (listed below)")
    p.add_argument("--dt", type=float, default=None, help="override the solver step (s)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", metavar="FILE", help="write the time series in the measured-data format")
    p.add_argument("--plot", metavar="FILE.png", help="draw the paper-style panels")
    p.set_defaults(func=run)


def run(args) -> int:
    if bool(args.case) == bool(args.case_file):
        raise InputError("give a case id or --case FILE (one of them)")
    case = load_case(args.case_file or args.case)
    if case.kind != "simulation":
        raise InputError(f"case '{case.id}' is an analysis, not a simulation; `verify run` evaluates it")
    start = time.perf_counter()
    cr = run_case(case, config=args.config, sets=args.sets, withs=args.withs, dt=args.dt)
    res = cr.result
    out = {
        "case": case.id,
        "config": cr.config_name,
        "indexes": {k: cr.metrics.get(k) for k in INDEX_KEYS},
        "sim_time_s": res.sim_time_s,
        "wall_s": round(res.wall_s, 6),
        "metrics": cr.metrics,
        "fingerprint": cr.fingerprint,
    }
    if case.scenario.faults:
        out["faults"] = {"injected": cr.faults, **{k: cr.metrics.get(k) for k in FAULT_KEYS}}
    if args.csv:
        from thsa_verify.verification.measured import write_csv
        meta = {"source": "verify simulate", "case": case.id, "config": cr.config_name, "fingerprint": cr.fingerprint,
                "overrides": "; ".join(args.sets + [f"with {w}" for w in args.withs]) or "none"}
        _writable(args.csv)
        write_csv(res, Path(args.csv), meta)
    if args.plot:
        from thsa_verify.reports.figures import fault_figure, save, scenario_figure
        _writable(args.plot)
        fig = (fault_figure if case.scenario.faults else scenario_figure)(res, f"{case.id} [{cr.config_name}]")
        save(fig, args.plot)
    if args.json:
        print(json.dumps(out, indent=None, sort_keys=False))
    else:
        print(f"{case.id} [{cr.config_name}]  {res.sim_time_s:g} s simulated in {res.wall_s:.3f} s "
              f"(x{res.sim_time_s / max(res.wall_s, 1e-9):.0f} real time; total {time.perf_counter() - start:.2f} s)")
        for k in INDEX_KEYS:
            v = cr.metrics.get(k)
            print(f"  {k:<12} {'-' if v is None else f'{v:.4g}'}")
        if case.scenario.faults:
            for k in FAULT_KEYS:
                print(f"  {k:<20} {cr.metrics.get(k)}")
    return 0


def _writable(path: str) -> None:
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise InputError("output folder does not exist", path=str(parent))
