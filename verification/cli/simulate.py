"""`verify simulate`: run one case and print its indexes (with the paper's values), write its time series or its figure."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from thsa_verify.verification.cli.helpfmt import Help, positive_seconds
from thsa_verify.model.effects import help_text
from thsa_verify.model.params import SOLVER_METHODS
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.case_run import run_case
from thsa_verify.verification.evidence.cases import load_case
from thsa_verify.verification.model_under_test.cli import activate_from, add_model_options

INDEX_KEYS = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
FAULT_KEYS = ("detected", "monitor", "detection_time_s", "frozen", "post_freeze_drift_mm")

# The paper's values of the section 5 indexes (Tables 3 and 4): (case, fidelity switches) -> [(row, values)].
# 'full model' is the paper's simulation of the full model, 'experiment' its test-rig measurement; the
# "without" rows are the full model with that one effect at zero (the brief's reading of the tables).
PAPER = {
    ("paper-5.1-triangular-load", ()): [
        ("paper sim", {"t_bf_l_s": 9.360, "t_fb_l_s": 1.116, "I_mo_A": 3.41, "I_ma_A": 4.35, "E_vmax_pct": 31.8, "E_vmean_pct": 0.00}),
        ("paper exp", {"I_mo_A": 2.75, "I_ma_A": 3.75, "E_vmax_pct": 29.9, "E_vmean_pct": 0.19})],
    ("paper-5.1-triangular-load", ("load_path_backlash:b_pb_mm=0",)): [
        ("paper sim", {"E_vmax_pct": 14.8, "E_vmean_pct": 0.00})],
    ("paper-5.2-triangular-speed", ()): [
        ("paper sim", {"t_bf_l_s": 0.688, "t_fb_l_s": 12.818, "I_mo_A": -4.98, "I_ma_A": 6.23, "E_vmax_pct": 8.08, "E_vmean_pct": 0.02}),
        ("paper exp", {"I_mo_A": -4.5, "I_ma_A": 7.01, "E_vmax_pct": 7.85, "E_vmean_pct": 0.01})],
    ("paper-5.2-triangular-speed", ("noback_rotary_backlash:clearance_deg=0",)): [
        ("paper sim", {"t_bf_l_s": 0.688, "t_fb_l_s": 12.414, "I_mo_A": -4.98, "I_ma_A": 6.38, "E_vmax_pct": 4.81, "E_vmean_pct": 0.02})],
}
PAPER_TABLE = {"paper-5.1-triangular-load": "Table 3", "paper-5.2-triangular-speed": "Table 4"}

DESCRIPTION = """Run one test case through the THSA model and print the paper's section 5 performance
indexes, each with its unit and meaning, next to the paper's values (Tables 3-4) where the case is
one of the paper's scenarios. --json prints one object instead; --csv writes the time series in the
measured-data format (what `verify diagnose` reads); --plot draws the paper-style figure."""

EPILOG = """examples:
  verify simulate --list                                   the cases there are
  verify simulate paper-5.2-triangular-speed               section 5.2 (Table 4) with the paper's values
  verify simulate paper-5.1-triangular-load --with load_path_backlash:b_pb_mm=0   Table 3 "without" row
  verify simulate paper-5.3-jam --json                     fault injection, detection and freeze as JSON
  verify simulate track-up-tension --set noback.mu_s=0.006 --plot fig.png --csv run.csv
  verify simulate --case build/campaigns/tolerances/worst/FILE.yaml --dt 5e-5   replay a campaign sample"""


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run one test case and report the paper's performance indexes",
                       description=DESCRIPTION, epilog=EPILOG + "\n\n" + help_text(), formatter_class=Help)
    p.add_argument("case", nargs="?", help="case id (see --list)")
    p.add_argument("--list", action="store_true", help="list the project's cases (id, kind, title) and exit")
    p.add_argument("--case", dest="case_file", metavar="FILE", help="a case YAML file")
    p.add_argument("--config", default=None, help="full | baseline | FILE (default: the case's)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="group.param=value",
                   help="override a parameter in the unit its file states; repeatable")
    p.add_argument("--with", dest="withs", action="append", default=[], metavar="EFFECT[:name=value,...]",
                   help="switch a fidelity effect on, optionally with its parameters (listed below); repeatable")
    p.add_argument("--dt", type=positive_seconds, default=None,
                   help="override solver.dt (s): the fixed kernel's step; the adaptive solver's log and switch-location grid")
    p.add_argument("--solver", choices=SOLVER_METHODS, default=None,
                   help="integrator: fixed (the reference kernel, fixed step solver.dt) or adaptive (error-controlled "
                        "steps, model/adaptive.py); default: the configuration's solver.method, else adaptive")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", metavar="FILE", help="write the time series in the measured-data format")
    p.add_argument("--plot", metavar="FILE.png", help="draw the paper-style panels")
    add_model_options(p)
    p.set_defaults(func=run)


def list_cases() -> int:
    from thsa_verify.verification.evidence.cases import load_cases

    cases = load_cases()
    width = max((len(c) for c in cases), default=10)
    for cid, case in sorted(cases.items()):
        paper = f"  [{PAPER_TABLE[cid]}]" if cid in PAPER_TABLE else ""
        print(f"{cid:<{width}}  {case.kind:<10}  {case.title}{paper}")
    print(f"{len(cases)} cases; run one with `verify simulate ID`", file=sys.stderr)
    return 0


def _prepare(quiet: bool) -> None:
    """Compile the simulator before the timed run, saying so (the first run only; numba caches it)."""
    from thsa_verify.verification.evidence.case_run import COMPILE_ESTIMATE_S, simulator_cached, warm_up

    if simulator_cached():
        return
    if not quiet:
        print(f"compiling the simulator (first run only, about {COMPILE_ESTIMATE_S[0]}-{COMPILE_ESTIMATE_S[1]} s; "
              "cached on disk afterwards) ...", file=sys.stderr, flush=True)
    took = warm_up()
    if not quiet:
        print(f"compiled in {took:.1f} s", file=sys.stderr, flush=True)


def _paper_rows(case_id: str, config_name: str, sets, withs) -> list[tuple[str, dict]]:
    if sets or config_name != "full":
        return []
    return PAPER.get((case_id, tuple(withs)), [])


def _legend() -> dict:
    from thsa_verify.verification.evidence.metric_registry import METRICS

    return {k: (METRICS[k].unit, METRICS[k].description) for k in INDEX_KEYS + FAULT_KEYS if k in METRICS}


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, (int, float)):
        return f"{v:.4g}"
    return str(v)


def run(args) -> int:
    if args.list:
        return list_cases()
    if bool(args.case) == bool(args.case_file):
        raise InputError("give a case id or --case FILE (one of them); `verify simulate --list` lists the cases")
    case = load_case(args.case_file or args.case)
    model = activate_from(args)  # the model under test (verification/model_under_test)
    if case.kind != "simulation":
        raise InputError(f"case '{case.id}' is an analysis, not a simulation; `verify run` evaluates it")
    _prepare(args.json)
    start = time.perf_counter()
    config = args.config
    if args.solver is not None:
        from thsa_verify.model.params import resolve
        from thsa_verify.model.params import ConfigError

        try:
            config = resolve(args.config if args.config is not None else case.config).with_solver(args.solver)
        except ConfigError as exc:
            raise InputError(str(exc), path=case.path) from None
    cr = run_case(case, config=config, sets=args.sets, withs=args.withs, dt=args.dt)
    res = cr.result
    out = {
        "case": case.id,
        "config": cr.config_name,
        "indexes": {k: cr.metrics.get(k) for k in INDEX_KEYS},
        "sim_time_s": res.sim_time_s,
        "wall_s": round(res.wall_s, 6),
        "metrics": cr.metrics,
        "fingerprint": cr.fingerprint,
        "solver": res.solver,
    }
    if model.kind != "native":
        out["model_under_test"] = model.identity()
        out["not_applicable"] = cr.not_applicable
    paper = _paper_rows(case.id, cr.config_name, args.sets, args.withs)
    if paper:
        out["paper"] = {label: values for label, values in paper}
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
        return 0
    on = f" on {model.describe()}" if model.kind != "native" else ""
    print(f"{case.id} [{cr.config_name}]{on}  {res.sim_time_s:g} s simulated in {res.wall_s:.3f} s "
          f"(x{res.sim_time_s / max(res.wall_s, 1e-9):.0f} real time; total {time.perf_counter() - start:.2f} s)")
    legend = _legend()
    labels = [label for label, _ in paper]
    head = f"  {'index':<12} {'this run':>10}" + "".join(f" {lab:>10}" for lab in labels) + "  unit  meaning"
    print(head + (f"  ({PAPER_TABLE[case.id]} of the paper)" if paper else ""))
    for k in INDEX_KEYS:
        unit, meaning = legend.get(k, ("", ""))
        cols = "".join(f" {_fmt(values.get(k)):>10}" for _, values in paper)
        print(f"  {k:<12} {_fmt(cr.metrics.get(k)):>10}{cols}  {unit:<4}  {meaning}")
    if case.scenario.faults:
        for k in FAULT_KEYS:
            unit, meaning = legend.get(k, ("", ""))
            print(f"  {k:<20} {_fmt(cr.metrics.get(k)):>10}  {unit:<4}  {meaning}")
    if not paper and case.id in PAPER_TABLE:
        print(f"  (the paper's {PAPER_TABLE[case.id]} values apply to the shipped 'full' model without --set, "
              "and to its documented --with rows)")
    print("  '-': the event did not occur in this run (e.g. the upper ratchet never switches under tension)")
    for k, why in sorted(cr.not_applicable.items()):
        print(f"  {k}: not applicable ({why})")
    return 0


def _writable(path: str) -> None:
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise InputError("output folder does not exist", path=str(parent))
