"""Simulation evidence for one case: run it once, compute every metric from the one result.

``run_case(case)`` resolves the model configuration (the case's ``config``, its ``withs`` and
``sets``, then the caller's overrides), runs the simulator (or the analysis), and returns a
:class:`CaseRun` with the metric values of :mod:`verification.metric_registry`, the operating
quadrants and no-back modes the run reached, the injected faults and a fingerprint of everything
the evidence was computed from.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, field

import numpy as np

from thsa_verify.model.params import Config, ConfigError, resolve
from thsa_verify.model.result import SimResult
from thsa_verify.model.simulator import SimulationDiverged as _ModelDiverged, simulate, solver_of

from thsa_verify.verification.evidence import metrics as M
from thsa_verify.verification.evidence.analyses import ANALYSES
from thsa_verify.verification.evidence.metric_registry import METRICS
from thsa_verify.verification.evidence.cases import Case
from thsa_verify.verification.errors import EvidenceError, InputError, SimulationDiverged
from thsa_verify.verification.model_under_test.model import NotApplicable, current as model_under_test, drop_not_applicable

QUADRANTS = ("up-tension", "up-compression", "down-tension", "down-compression")
MONITOR_NAMES = {0: "none", 1: "jam", 2: "load_path"}
# The numerics' version of each integrator, in every evidence fingerprint (cfg.fingerprint names the one a run
# uses): bump one when its numbers change for the same inputs, so evidence made before reads as stale.
SOLVER_VERSIONS = {"fixed": "semi-implicit-euler/1", "adaptive": "implicit-multirate/1"}
EQUATION_ANALYSES = ("speed_loop_margins",)  # analyses of the built-in model's equations (the others simulate)


@dataclass
class CaseRun:
    case_id: str
    metrics: dict[str, float | int | bool | str | None]
    wall_s: float
    fingerprint: str
    config_name: str
    result: SimResult | None = None
    quadrants: dict[str, float] = field(default_factory=dict)
    noback_modes: set = field(default_factory=set)
    faults: list[dict] = field(default_factory=list)
    details: dict = field(default_factory=dict)   # analysis detail (e.g. the jam sweep), shown with the evidence
    not_applicable: dict = field(default_factory=dict)  # metric -> why the model under test cannot give it


def case_config(case: Case, config: str | Config | None = None, sets=(), withs=()) -> Config:
    try:
        return resolve(config if config is not None else case.config,
                       sets=list(case.sets) + list(sets), withs=list(case.withs) + list(withs))
    except ConfigError as exc:
        raise InputError(str(exc), path=case.path) from None


def fingerprint(case: Case, cfg: Config, dt: float | None) -> str:
    model = model_under_test()
    data = {"case": case.definition_fingerprint(), "config": cfg.fingerprint(), "dt": dt,
            "solver": SOLVER_VERSIONS[solver_of(cfg)] if model.kind == "native" else "the model's own"}
    if model.kind != "native":  # evidence from a model built elsewhere (verification/model_under_test) is another evidence
        data["model"] = model.fingerprint()
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def quadrant_labels(result: SimResult, amplitude: float) -> np.ndarray:
    """Operating quadrant of each sample: (trim up/down) x (load tensile/compressive), or 'stop'."""
    v, f = result["speed_cmd_mm_s"], result["load_force_N"]
    moving = np.abs(v) >= M.MIN_SPEED_FRACTION * max(amplitude, 1e-9)
    up = np.where(v > 0, "up", "down")
    load = np.where(f >= 0, "tension", "compression")
    lab = np.char.add(np.char.add(up, "-"), load)
    return np.where(moving, lab, "stop")


def _r(v, nd=6):
    if v is None:
        return None
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    v = float(v)
    return round(v, nd) if math.isfinite(v) else None


def lost_motion_mm(res: SimResult, lead_m: float) -> float | None:
    """Peak-to-peak screw rotation over a run with no trim commanded, as nut travel (mm).

    The screw angle is the RVDT's (its speed integrated, trapezoidal): lead x angle / 2 pi is the nut
    travel the rotation alone gives, without the axial deflection of the load path and the balls. With
    no trim commanded every turn of the screw is lost motion of the drive train as the load reverses
    (no-back pawl clearance, gear backlash, mesh and brake compliance). None when a trim is commanded.
    """
    cmd = res["speed_cmd_mm_s"]
    if len(res.t) < 2 or np.any(cmd != 0.0):
        return None
    rev_s = res["rvdt_speed_rpm"] / 60.0
    turns = np.concatenate(([0.0], np.cumsum(0.5 * (rev_s[1:] + rev_s[:-1]) * np.diff(res.t))))
    return float(np.ptp(turns)) * lead_m * 1e3


def load_path_damping(res: SimResult, load: dict, skip_cycles: int = 3) -> float | None:
    """Equivalent viscous damping of the primary load path (N*s/m) from a sinusoidal load test.

    The hysteresis-loop measurement of a spring-damper element: over whole load cycles in steady
    state, the energy the path dissipates per cycle E_d = |closed integral of F dx| (primary-path
    force against the screw's axial deflection relative to the upper gimbal, eq. 7's x_st) equals
    pi c omega X^2 for a viscous damper c at amplitude X, so c_eq = E_d / (pi omega X^2). For a
    hysteretic (friction) element c_eq depends on amplitude and frequency, which is why the test
    fixes both. None unless the run is a sine load with no trim commanded and at least one whole
    cycle after ``skip_cycles`` of settling.
    """
    if load.get("shape") != "sine" or len(res.t) < 2 or np.any(res["speed_cmd_mm_s"] != 0.0):
        return None
    period = float(load["period_s"])
    t = res.t
    start = float(load.get("start_s", 0.0)) + float(load.get("delay_s", 0.0)) + skip_cycles * period
    end = t[-1]
    if "cycles" in load:
        end = min(end, float(load.get("start_s", 0.0)) + float(load.get("delay_s", 0.0)) + float(load["cycles"]) * period)
    n = int(np.floor((end - start) / period + 1e-9))
    if n < 1:
        return None
    w = (t >= end - n * period - 1e-12) & (t <= end + 1e-12)
    x = res["noback_axial_mm"][w] * 1e-3
    f = res["primary_path_force_N"][w]
    amp = 0.5 * float(np.ptp(x))
    if amp <= 0.0:
        return None
    energy = abs(float(np.trapezoid(f, x))) / n
    return energy / (math.pi * (2.0 * math.pi / period) * amp * amp)


HOLD_SETTLE_S = 0.1  # the freeze's own transient (brakes engaged, clearance closed) left out of the held force


def held_force(res: SimResult, channel: str) -> float | None:
    """Smallest |force| in ``channel`` (N) while the surface is held frozen, from ``HOLD_SETTLE_S`` after
    both brakes engaged to the end of the run: the load that path carries in the held state, which its
    peak (the impact as a clearance closes) does not tell. None when the run never froze, or froze less
    than ``HOLD_SETTLE_S`` before its end."""
    frozen = np.flatnonzero(res["frozen"] > 0.5)
    if not frozen.size:
        return None
    w = res.t >= res.t[frozen[0]] + HOLD_SETTLE_S - M.LOG_TIME_EPS_S
    return float(np.min(np.abs(res[channel][w]))) if w.any() else None


def simulation_metrics(case: Case, cfg: Config, res: SimResult) -> dict:
    amp = case.amplitude_mm_s
    s = res.summary
    out = dict(M.paper_indexes(res, amp))
    out["peak_motor_current_A"] = _r(s["peak_cur"])
    out["current_limit_A"] = _r(cfg.si("motor.I_max"))
    out["peak_motor_torque_Nm"] = _r(s["peak_T_em"])
    out["peak_screw_torque_Nm"] = _r(s["peak_T_tl"])
    out["peak_ball_torque_Nm"] = _r(s.get("peak_T_bs"))
    out["torque_limiter_setting_Nm"] = _r(cfg.si("gearbox.T_tl"))
    out["torque_limiter_slip_deg"] = _r(math.degrees(s["slip_total"]))
    out["secondary_path_peak_force_N"] = _r(s["peak_F_sec"])
    out["secondary_path_held_force_N"] = _r(held_force(res, "secondary_path_force_N"))
    out["primary_path_peak_force_N"] = _r(s["peak_F_prim"])
    out["max_lvdt_variation_mm"] = _r(s["max_lvdt"] * 1e3)
    out["max_speed_discrepancy_rpm"] = _r(s["max_disc"] * 60.0 / (2 * math.pi))
    # Hold drift: surface displacement from its position at the start of the hold window.
    t0, t1 = case.raw.get("hold_window_s") or [min(1.0, case.duration_s / 2), case.duration_s]
    w = M.in_window(res.t, t0, t1)
    x = res["nut_position_mm"][w]
    out["max_hold_drift_um"] = _r(float(np.max(np.abs(x - x[0]))) * 1e3) if x.size else None
    out["reversal_lost_motion_mm"] = _r(lost_motion_mm(res, cfg.si("screw.l_s")))
    out["load_path_damping_Ns_m"] = _r(load_path_damping(res, case.raw.get("load") or {}), 1)
    # Faults and monitoring.
    detected = s["det_time"] >= 0
    t_fault = min((f.time_s for f in case.scenario.faults), default=None)
    out["detected"] = bool(detected)
    out["monitor"] = MONITOR_NAMES[int(s["monitor"])] if detected else "none"
    out["detection_time_s"] = _r(s["det_time"] - t_fault) if (detected and t_fault is not None) else None
    out["frozen"] = bool(s["frozen"] > 0.5)
    out["post_freeze_drift_mm"] = _r(s["post_freeze_drift"] * 1e3) if out["frozen"] else None
    out["freeze_stopping_distance_mm"] = (_r(abs(s["x_freeze"] - s["x_detect"]) * 1e3)
                                          if (out["frozen"] and detected and math.isfinite(s["x_freeze"])) else None)
    # Screw travel (nut-equivalent, from the RVDT) between the fault and its detection: with the nut
    # locked, the screw walks axially through the compliant load path until its thrust makes the
    # torque limiter slip; the tie-bar clearance bounds that walk at 2 b_tb.
    if detected and t_fault is not None and s["det_time"] >= t_fault:
        travel = M.screw_travel_since_mm(res, t_fault, cfg.si("screw.l_s"))
        k = int(np.searchsorted(res.t, s["det_time"] + M.LOG_TIME_EPS_S, side="right")) - 1
        out["detection_travel_mm"] = _r(float(travel[k]))
    else:
        out["detection_travel_mm"] = None
    early = detected and (t_fault is None or s["det_time"] < t_fault)
    out["false_alarms"] = 1 if early else 0
    b1, b2 = s["brake1_time"], s["brake2_time"]
    out["brake_engage_skew_s"] = _r(abs(b1 - b2)) if (b1 >= 0 and b2 >= 0) else None
    tol = 2.0 * cfg.si("brake.t_engage_tol") if "brake.t_engage_tol" in cfg.params else 0.0
    out["brake_engage_skew_worst_s"] = _r(abs(b1 - b2) + tol) if (b1 >= 0 and b2 >= 0) else None
    out.update(M.shaper_split(res, amp))
    return out


def run_case(case: Case, *, config: str | Config | None = None, sets=(), withs=(), dt: float | None = None) -> CaseRun:
    """Run one case and compute its metrics (see module docstring)."""
    cfg = case_config(case, config, sets, withs)
    fp = fingerprint(case, cfg, dt)
    start = time.perf_counter()
    model = model_under_test()
    if case.kind == "analysis" and model.kind != "native" and case.raw["analysis"] in EQUATION_ANALYSES:
        raise NotApplicable(f"analysis '{case.raw['analysis']}' studies the built-in model's equations, not {model.describe()}")
    if case.kind == "analysis":
        values = ANALYSES[case.raw["analysis"]](cfg)
        metrics = {k: (_r(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v) for k, v in values.items()
                   if k in METRICS}
        run = CaseRun(case.id, metrics, time.perf_counter() - start, fp, cfg.name)
        run.details = {k: v for k, v in values.items() if k not in METRICS}
        return run
    try:
        model.check_case(cfg, case.scenario)
        res = model.simulate(cfg, case.scenario, dt=dt)
    except _ModelDiverged as exc:
        raise SimulationDiverged(f"case '{case.id}': {exc}") from None
    except ValueError as exc:
        raise InputError(str(exc), path=case.path) from None
    if res.summary.get("overflow", 0.0) > 0.5:
        raise EvidenceError(f"case '{case.id}': the kernel's event buffer overflowed: switching clocks, detections "
                            "and brake events after the buffer filled were lost, so the event metrics cannot be trusted")
    metrics = simulation_metrics(case, cfg, res)
    not_applicable = drop_not_applicable(model, metrics)
    labels = quadrant_labels(res, case.amplitude_mm_s)
    n = max(len(labels), 1)
    quadrants = {q: round(float(np.count_nonzero(labels == q)) / n, 6) for q in QUADRANTS + ("stop",)}
    modes = set()
    for q in QUADRANTS + ("stop",):
        sel = labels == q
        if not sel.any() or not {"ratchet_upper_blocked", "ratchet_lower_blocked"} <= model.channels:
            continue
        for ratchet, ch in (("upper", "ratchet_upper_blocked"), ("lower", "ratchet_lower_blocked")):
            states = res[ch][sel]
            if (states > 0.5).any():
                modes.add((q, ratchet, "blocked"))
            if (states < 0.5).any():
                modes.add((q, ratchet, "freewheeling"))
    faults = []
    for f in case.scenario.faults:
        k = int(np.clip(np.searchsorted(res.t, f.time_s), 0, len(labels) - 1))
        rec = f.as_dict()
        rec["phase"] = str(labels[k])
        faults.append(rec)
    return CaseRun(case.id, metrics, res.wall_s, fp, cfg.name, res, quadrants, modes, faults,
                   not_applicable=not_applicable)


# ---------------------------------------------------------------- first call: compile before timing
COMPILE_ESTIMATE_S = (20, 60)  # numba compile of the default solver: ~20 s on a free core (adaptive: 19.6 s measured), up to ~60 s on 2 busy cores


def simulator_cached() -> bool:
    """Whether numba's on-disk cache already holds the default solver's compiled loop (else the first call
    compiles it): model.adaptive.run_multirate, or the fixed kernel's run_chunk if that is the default."""
    from pathlib import Path

    from thsa_verify.model.params import DEFAULT_SOLVER

    if DEFAULT_SOLVER == "adaptive":
        from thsa_verify.model.adaptive import run_multirate as loop
    else:
        from thsa_verify.model.drivetrain import run_chunk as loop  # the compiled kernel (run_kernel calls it)

    try:  # numba's index is keyed by the source file's stamp: an index of an older source is empty
        return bool(loop._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - a probe of numba internals; if they moved, judge by the files
        path = getattr(getattr(loop, "stats", None), "cache_path", None)
        return bool(path) and any(Path(path).glob(f"*.{loop.__name__}-*.nbi"))


def warm_up() -> float:
    """Compile (or load from the cache) the default solver and the speed-loop design with a 10 ms run,
    so that neither lands in the first case's run time. Returns the seconds it took."""
    from thsa_verify.model.params import load_config
    from thsa_verify.model.scenario import Scenario

    start = time.perf_counter()
    simulate(load_config("baseline"), Scenario(duration_s=0.01, command={"shape": "constant", "value": 0.0},
                                               load={"shape": "constant", "value": 0.0}))
    return time.perf_counter() - start
