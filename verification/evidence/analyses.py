"""Analyses that verify a requirement by computation rather than by one scenario.

- ``speed_loop_margins``: gain / phase margins of the linearised speed loop (python-control).
- ``internal_jam_boundary``: sweeps the magnitude of an internal jam (a step of load-independent
  screw-nut friction, paper section 3.4) and classifies each magnitude as *detected* (a monitor fires
  and the surface freezes), *harmless* (no monitor fires, but the torque limiter does not keep slipping,
  the current stays within I_max and the trim keeps tracking within the speed-tracking limit) or
  *slow-slip* (a slow sustained limiter slip the position criterion of the jam monitor catches
  within 10 s) or *undetected-harmful* (none of these). The boundary between harmless and detected is refined by
  bisection. The requirement is that no magnitude is undetected-harmful.
- ``braked_free_play_worn``: the braked limit-load reversal (case freeplay-braked-reversal) with the gear
  train at its wear limit (``gearbox.backlash_wear_limit``) and the mesh starting on either flank; the worse
  flank's lost motion (THSA-SAF-013).
"""
from __future__ import annotations

import numpy as np

from thsa_verify.model.params import Config
from thsa_verify.model.scenario import Fault, Scenario
from thsa_verify.model.simulator import simulate, speed_loop

from thsa_verify.verification.errors import EvidenceError
from thsa_verify.verification.evidence.metrics import E_vmax

JAM_SCENARIO = dict(duration_s=6.0, command={"shape": "trapezoid", "amplitude": -15.0, "accel": 30.0, "start_s": 0.5},
                    load={"shape": "constant", "value": 15000.0})
JAM_TIME_S = 2.0
TRACKING_LIMIT_PCT = 40.0   # THSA-PER-001's maximum tracking error
SUSTAINED_WINDOW_S = 0.5    # slip over the last 0.5 s of the run counts as sustained
MAX_LATE_DETECTION_S = 10.0 # a sustained slow slip must reach the angle threshold within this of the jam


def speed_loop_margins(cfg: Config) -> dict:
    d = speed_loop(cfg)
    return {"phase_margin_deg": d.phase_margin_deg, "gain_margin_db": d.gain_margin_db, "crossover_rad_s": d.omega_c}


def classify_internal_jam(cfg: Config, force_N: float, dt: float = 5e-5) -> str:
    """One magnitude: 'detected', 'harmless', 'slow-slip' or 'undetected-harmful'.

    'slow-slip': the limiter keeps slipping slowly, the trim keeps tracking within its limit and
    the current within I_max, and the slip rate at the end of the run brings the position
    discrepancy to the jam monitor's angle threshold within MAX_LATE_DETECTION_S of the jam.
    """
    sc = Scenario(faults=(Fault("internal_jam", JAM_TIME_S, friction_force_N=force_N),), **JAM_SCENARIO)
    from thsa_verify.verification.model_under_test.model import current as model_under_test

    model = model_under_test()  # the sweep runs on the model under test (an FMU too, verification/model_under_test)
    model.check_case(cfg, sc)
    r = model.simulate(cfg, sc, dt=dt)
    s = r.summary
    if s["det_time"] >= 0:
        return "detected" if s["frozen"] > 0.5 else "undetected-harmful"
    over_current = s["peak_cur"] > cfg.si("motor.I_max") * 1.05
    err = E_vmax(r, abs(JAM_SCENARIO["command"]["amplitude"]))
    if err is None:  # no sample before a freeze: nothing says the trim kept tracking
        raise EvidenceError(f"internal jam of {force_N:.0f} N: no tracking error could be computed (no active sample)")
    if over_current or err > TRACKING_LIMIT_PCT:
        return "undetected-harmful"
    # A transient slip at the friction step is the limiter doing its job (the RVDT sits after it, so
    # no position is lost); a slip still going on at the end means the limiter is heating.
    slip = np.abs(r["torque_limiter_slip_deg"])
    tail = r.t >= r.t[-1] - SUSTAINED_WINDOW_S
    rate = float(slip[tail][-1] - slip[tail][0]) / SUSTAINED_WINDOW_S     # deg/s
    if rate * SUSTAINED_WINDOW_S <= 0.1:
        return "harmless"
    threshold = np.degrees(cfg.si("monitor.jam_angle_threshold"))
    t_detect = r.t[-1] + (threshold - slip[-1]) / rate
    return "slow-slip" if t_detect - JAM_TIME_S <= MAX_LATE_DETECTION_S else "undetected-harmful"


def internal_jam_boundary(cfg: Config, max_force_N: float = 40000.0, grid: int = 9, refine: int = 7) -> dict:
    forces = [max_force_N * k / (grid - 1) for k in range(1, grid)]
    labels = {f: classify_internal_jam(cfg, f) for f in forces}
    harmless = [f for f in forces if labels[f] in ("harmless", "slow-slip")]
    detected = [f for f in forces if labels[f] == "detected"]
    lo = max(harmless, default=0.0)
    hi = min((f for f in detected if f > lo), default=None)
    if hi is not None:
        for _ in range(refine):
            mid = 0.5 * (lo + hi)
            labels[mid] = classify_internal_jam(cfg, mid)
            if labels[mid] in ("harmless", "slow-slip"):
                lo = mid
            elif labels[mid] == "detected":
                hi = mid
            else:
                break
    bad = sorted(f for f, lab in labels.items() if lab == "undetected-harmful")
    return {
        "internal_jam_boundary_N": hi,
        "largest_harmless_jam_N": lo,
        "undetected_harmful_jams": len(bad),
        "slow_slip_jams": sum(1 for lab in labels.values() if lab == "slow-slip"),
        "jam_sweep": {f"{f:.0f}": labels[f] for f in sorted(labels)},
    }


BRAKED_REVERSAL_CASE = "freeplay-braked-reversal"   # the braked limit-load reversal this analysis runs worn


def braked_free_play_worn(cfg: Config) -> dict:
    """Lost motion of the braked actuator at a limit-load reversal with the gear train at its wear limit.

    The scenario is the case ``freeplay-braked-reversal`` (motor off, both POBs engaged, +40 kN to -40 kN and
    back). The gear mesh backlash is the larger of the wear limit ``gearbox.backlash_wear_limit`` and the
    configuration's own backlash when its ``gear_backlash`` effect is on (a worse gear train stays worse), and
    the run is made with the mesh starting on either flank (``Scenario.initial_mesh`` = +1, -1: where a trim in
    either direction leaves it when the brakes engage); the worse flank is the figure, since the shipped case
    starts the mesh centred and so crosses half the backlash only.
    """
    import dataclasses

    from thsa_verify.verification.evidence.case_run import lost_motion_mm
    from thsa_verify.verification.evidence.cases import load_case
    from thsa_verify.verification.model_under_test.model import current as model_under_test

    limit, own = cfg.params["gearbox.backlash_wear_limit"], cfg.params["gearbox.backlash"]
    if limit.unit != own.unit:
        raise EvidenceError(f"gearbox.backlash_wear_limit is in {limit.unit}, gearbox.backlash in {own.unit}: give both in deg")
    backlash = max(limit.value, own.value if cfg.effects.get("gear_backlash", False) else 0.0)
    worn = cfg.copy()
    worn.effects["gear_backlash"] = True
    worn.set("gearbox.backlash", backlash, origin="gearbox.backlash_wear_limit")
    base = load_case(BRAKED_REVERSAL_CASE).scenario
    model = model_under_test()
    by_flank = {}
    for mesh in (1.0, -1.0):
        sc = dataclasses.replace(base, initial_mesh=mesh)
        model.check_case(worn, sc)
        r = model.simulate(worn, sc)
        lm = lost_motion_mm(r, worn.si("screw.l_s"))
        if lm is None:
            raise EvidenceError(f"braked reversal with the mesh on flank {mesh:+.0f}: no lost motion could be computed")
        by_flank[f"{mesh:+.0f}"] = round(lm, 6)
    return {"reversal_lost_motion_mm": max(by_flank.values()), "gear_backlash_deg": backlash,
            "lost_motion_by_flank_mm": by_flank}


ANALYSES = {"speed_loop_margins": speed_loop_margins, "internal_jam_boundary": internal_jam_boundary,
            "braked_free_play_worn": braked_free_play_worn}
