"""Analyses that verify a requirement by computation rather than by one scenario.

- ``speed_loop_margins``: gain / phase margins of the linearised speed loop (python-control).
- ``internal_jam_boundary``: sweeps the magnitude of an internal jam (a step of load-independent
  screw-nut friction, paper section 3.4) and classifies each magnitude as *detected* (a monitor fires
  and the surface freezes), *harmless* (no monitor fires, but the torque limiter does not slip, the
  current stays within I_max and the trim keeps tracking within the speed-tracking limit),
  *stop-slip* (as harmless while the trim runs, but the limiter slips once when the command stops and
  then holds: THSA-SAF-012's scope decision), *slow-slip* (a sustained limiter slip while the trim runs
  that the jam monitor's position criterion does catch, within 10 s of the jam, in a run made long enough
  to see it) or *undetected-harmful* (none of these). Every label is decided by simulation, never by
  projecting a slip rate: the sustained-slip window is the last 0.5 s of the constant-speed command,
  before it ramps down, and the run goes on 1.5 s after the command has stopped, so the stop's own slip
  is measured apart and seen to end. The boundary between harmless and detected is refined by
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

# Trapezoid: up from 0.5 s, 4.0 s at 15 mm/s (cruise 1.0-5.0 s), down to 0 at 5.5 s, then 1.5 s at rest.
JAM_SCENARIO = dict(duration_s=7.0, command={"shape": "trapezoid", "amplitude": -15.0, "accel": 30.0, "start_s": 0.5,
                                             "hold_s": 4.0},
                    load={"shape": "constant", "value": 15000.0})
JAM_TIME_S = 2.0
TRACKING_LIMIT_PCT = 40.0   # THSA-PER-001's maximum tracking error
SUSTAINED_WINDOW_S = 0.5    # slip over the last 0.5 s of the cruise (or of the rest after the stop) counts as sustained
SLIP_TOLERANCE_DEG = 0.1    # limiter slip below this over a window is no slip (mesh and contact regularisation)
STOP_SLIP_LIMIT_DEG = 2.0   # THSA-SAF-012: a single slip at the stop must stay below this (monitor.jam_angle_threshold as shipped)
MAX_LATE_DETECTION_S = 10.0 # a sustained slow slip must be detected within this of the jam (simulated, not projected)


def speed_loop_margins(cfg: Config) -> dict:
    """Margins of the speed loop (THSA-PER-002). ``design_*``: on the rigid plant the PI is placed on (the
    phase margin there is the design target read back, a design value, not evidence); the evidence is the
    loop with those gains frozen on the compliant plant (model.control_design.compliant_plant: the gear
    mesh k_g, the screw-nut k_sn and the disk springs k_ds, whose axial mode is near 15 Hz)."""
    from thsa_verify.model.control_design import compliant_margins
    from thsa_verify.model.params import resolve

    d = speed_loop(cfg)
    # The gains are frozen: designed once on the shipped parameters of this configuration (what is loaded
    # into the EMCU), then run on this configuration's plant, so a plant parameter that differs from the
    # one designed for moves the margins (speed_loop would re-design the PI for it and read 60 deg back).
    shipped = speed_loop(resolve(cfg.path or cfg.name)) if (cfg.path or cfg.name) else d
    scale = cfg.params["control.speed_gain_scale"].value if "control.speed_gain_scale" in cfg.params else 1.0
    ki_scale = cfg.params["control.speed_integral_scale"].value if "control.speed_integral_scale" in cfg.params else 1.0
    Kp, Ki = shipped.Kp * scale, shipped.Ki * scale * ki_scale
    e = cfg.effective
    n = e("motor.n_rotors")
    c = compliant_margins(Kp, Ki, J_M=n * e("motor.J_m"), b_m=n * e("motor.f_v"), k_t=e("motor.k_t"),
                          omega_i=e("control.omega_i"), T_s=e("control.dt_ctrl"), i_g=e("gearbox.i"),
                          k_g=e("gearbox.k_g"), d_g=e("gearbox.d_g"), J_sc=e("screw.J_s") + e("noback.J_rw"),
                          l2pi=e("screw.l_s") / (2.0 * np.pi), k_sn=e("screw.k_sn"), d_sn=e("screw.d_sn"),
                          m_hs=e("ths.m_hs"), m_st=e("load_path.m_st"), k_lp=2.0 * e("load_path.k_ds"),
                          d_lp=2.0 * e("load_path.d_ds"))
    return {"phase_margin_deg": c.phase_margin_deg, "gain_margin_db": c.gain_margin_db, "crossover_rad_s": c.omega_c,
            "design_phase_margin_deg": d.phase_margin_deg, "design_gain_margin_db": d.gain_margin_db,
            "design_crossover_rad_s": d.omega_c, "axial_mode_hz": c.axial_mode_hz}


def _simulate_jam(cfg: Config, force_N: float, dt: float, hold_s: float | None = None):
    kw = dict(JAM_SCENARIO)
    if hold_s is not None:  # a longer cruise, the rest after the stop unchanged
        kw["command"] = dict(kw["command"], hold_s=hold_s)
        kw["duration_s"] = JAM_SCENARIO["duration_s"] + hold_s - JAM_SCENARIO["command"]["hold_s"]
    sc = Scenario(faults=(Fault("internal_jam", JAM_TIME_S, friction_force_N=force_N),), **kw)
    from thsa_verify.verification.model_under_test.model import current as model_under_test

    model = model_under_test()  # the sweep runs on the model under test (an FMU too, verification/model_under_test)
    model.check_case(cfg, sc)
    return model.simulate(cfg, sc, dt=dt)


def _cruise_end_s(hold_s: float) -> float:
    c = JAM_SCENARIO["command"]
    return c["start_s"] + abs(c["amplitude"]) / c["accel"] + hold_s


def _slip_over(r, t0: float, t1: float) -> float:
    slip = np.abs(r["torque_limiter_slip_deg"])
    return float(np.interp(t1, r.t, slip) - np.interp(t0, r.t, slip))


STOP_SETTLE_S = 0.1         # THSA-SAF-012: the slip at the stop must have ended this long after the command reaches 0


def jam_slips(r, hold_s: float) -> dict:
    """Limiter slip (deg) over the last SUSTAINED_WINDOW_S of the cruise, from the end of the cruise to the
    end of the run (the stop), and at rest: from STOP_SETTLE_S after the command reaches 0 to the end."""
    end = _cruise_end_s(hold_s)
    c = JAM_SCENARIO["command"]
    stopped = end + abs(c["amplitude"]) / c["accel"] + STOP_SETTLE_S
    return {"cruise": _slip_over(r, end - SUSTAINED_WINDOW_S, end), "stop": _slip_over(r, end, r.t[-1]),
            "rest": _slip_over(r, stopped, r.t[-1])}


def classify_internal_jam(cfg: Config, force_N: float, dt: float = 5e-5, detail: dict | None = None) -> str:
    """One magnitude: 'detected', 'harmless', 'stop-slip', 'slow-slip' or 'undetected-harmful' (module
    docstring). ``detail``, when given, receives the slips (deg) the label rests on."""
    hold = JAM_SCENARIO["command"]["hold_s"]
    r = _simulate_jam(cfg, force_N, dt)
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
    # no position is lost); a slip still going on at the end of the cruise means the limiter is heating.
    slips = jam_slips(r, hold)
    if detail is not None:
        detail.update({k: round(v, 4) for k, v in slips.items()})
    if slips["rest"] > SLIP_TOLERANCE_DEG:
        return "undetected-harmful"  # slipping at rest, undetected: the limiter heats with the surface standing
    if slips["cruise"] > SLIP_TOLERANCE_DEG:
        # Sustained slip while the trim runs: cruise long enough to see whether the position criterion
        # catches it within MAX_LATE_DETECTION_S of the jam, rather than projecting the rate.
        long_hold = hold + (JAM_TIME_S + MAX_LATE_DETECTION_S - _cruise_end_s(hold))
        rl = _simulate_jam(cfg, force_N, dt, hold_s=long_hold)
        det = rl.summary["det_time"]
        if detail is not None:
            detail["late_detection_s"] = round(det - JAM_TIME_S, 4) if det >= 0 else None
        ok = 0 <= det - JAM_TIME_S <= MAX_LATE_DETECTION_S and rl.summary["frozen"] > 0.5
        return "slow-slip" if ok else "undetected-harmful"
    if slips["stop"] <= SLIP_TOLERANCE_DEG:
        return "harmless"
    # THSA-SAF-012's scope decision admits one slip at the stop only below 2 deg, the shipped jam monitor's
    # position threshold (the discrepancy it leaves is then caught when the trim starts again). The item's
    # number, not the mutated configuration's, so an inhibited monitor does not widen it.
    return "stop-slip" if slips["stop"] < STOP_SLIP_LIMIT_DEG else "undetected-harmful"


def internal_jam_boundary(cfg: Config, max_force_N: float = 40000.0, grid: int = 9, refine: int = 7) -> dict:
    forces = [max_force_N * k / (grid - 1) for k in range(1, grid)]
    slips: dict = {}

    def label(f):
        slips[f] = {}
        return classify_internal_jam(cfg, f, detail=slips[f])

    quiet = ("harmless", "stop-slip", "slow-slip")
    labels = {f: label(f) for f in forces}
    harmless = [f for f in forces if labels[f] in quiet]
    detected = [f for f in forces if labels[f] == "detected"]
    lo = max(harmless, default=0.0)
    hi = min((f for f in detected if f > lo), default=None)
    if hi is not None:
        for _ in range(refine):
            mid = 0.5 * (lo + hi)
            labels[mid] = label(mid)
            if labels[mid] in quiet:
                lo = mid
            elif labels[mid] == "detected":
                hi = mid
            else:
                break
    bad = sorted(f for f, lab in labels.items() if lab == "undetected-harmful")
    stop = [f for f, lab in labels.items() if lab == "stop-slip"]
    return {
        "internal_jam_boundary_N": hi,
        "largest_harmless_jam_N": lo,
        "undetected_harmful_jams": len(bad),
        "slow_slip_jams": sum(1 for lab in labels.values() if lab == "slow-slip"),
        "stop_slip_jams": len(stop),
        "max_stop_slip_deg": round(max((slips[f].get("stop", 0.0) for f in stop), default=0.0), 4),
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
