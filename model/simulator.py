"""Run the compiled drive train for one configuration and scenario.

``simulate(config, scenario)`` builds the flat SI parameter vector (disabled effects at their
neutral value), designs the speed loop, computes a static initial equilibrium under the initial
load, samples the inputs at the EMCU period, runs the solver (``solver_of``: the adaptive one of
model.adaptive by default, or the fixed-step reference kernel model.drivetrain.run_kernel) and returns a
:class:`model.result.SimResult`. A diverging run raises :class:`SimulationDiverged`.
"""
from __future__ import annotations

import math
import time

import numpy as np

from thsa_verify.model import adaptive, layout as L
from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.control_design import design_speed_pi, reflected_inertia, scaled_speed_pi
from thsa_verify.model.drivetrain import run_kernel
from thsa_verify.model.params import DEFAULT_SOLVER, SOLVER_METHODS, Config
from thsa_verify.model.profiles import sample
from thsa_verify.model.result import SimResult
from thsa_verify.model.scenario import Scenario

FAIL_STATES = {1: "motor speed", 2: "nut position", 3: "motor current", 4: "screw / ratchet state",
               5: "the adaptive solver's step control (stalled)"}


class SimulationDiverged(RuntimeError):
    """The run left the physical range: the message names the state and the time."""


def speed_loop(cfg: Config):
    e = cfg.effective
    J_M = e("motor.n_rotors") * e("motor.J_m")
    J_eq = reflected_inertia(J_M, e("screw.J_s"), e("noback.J_rw"), e("ths.m_hs"), e("screw.l_s"), e("gearbox.i"))
    b_eq = e("motor.n_rotors") * e("motor.f_v")
    design = design_speed_pi(J_eq, b_eq, e("motor.k_t"), e("control.omega_i"), e("control.dt_ctrl"),
                             e("control.omega_c"), cfg.params["control.pm_target"].value)
    scale = cfg.params["control.speed_gain_scale"].value if "control.speed_gain_scale" in cfg.params else 1.0
    ki_scale = cfg.params["control.speed_integral_scale"].value if "control.speed_integral_scale" in cfg.params else 1.0
    if scale == 1.0 and ki_scale == 1.0:
        return design
    return scaled_speed_pi(design, scale, e("motor.k_t"), e("control.omega_i"), e("control.dt_ctrl"), ki_scale)


def derived_values(p, dt: float, dt_ctrl: float, design) -> dict[str, float]:
    """The ``derived`` group of the parameter record (model.layout.DERIVED), from its YAML fields."""
    lead, R_e = p["screw"]["l_s"], p["screw"]["R_e"]
    alpha = math.atan(lead / (2 * math.pi * R_e))
    sa, ca, sb = math.sin(alpha), math.cos(alpha), math.sin(p["screw"]["beta"])
    l2pi = lead / (2.0 * math.pi)
    J_M = p["motor"]["n_rotors"] * p["motor"]["J_m"]
    return {
        "J_M": J_M, "fv_total": p["motor"]["n_rotors"] * p["motor"]["f_v"],
        "sin_alpha": sa, "cos_alpha": ca, "a_th": R_e * sa * sb, "a_x": ca * sb,
        "l2pi": l2pi, "w_per_v": p["gearbox"]["i"] / l2pi, "half_backlash_g": 0.5 * p["gearbox"]["backlash"],
        "c_disk": 2.0 * math.sqrt(p["noback"]["k_stick"] * p["noback"]["J_rw"]),
        "c_br": 2.0 * math.sqrt(p["brake"]["k_stick"] * J_M),
        "Kp_i": p["motor"]["L_s"] * p["control"]["omega_i"], "Ki_i": p["motor"]["R_s"] * p["control"]["omega_i"],
        "Kp_w": design.Kp, "Ki_w": design.Ki, "ctrl_every": max(1, int(round(dt_ctrl / dt))),
        # per-sample gains of the EMCU's two first-order filters (model/drivetrain.py speed_and_current_loops,
        # monitors), the same doubles the EMCU computed at every sample before
        "a_cmd_filter": 1.0 - math.exp(-dt_ctrl / p["control"]["tau_cmd"]) if p["control"]["tau_cmd"] > 0.0 else 0.0,
        "a_speed_filter": dt_ctrl / (p["monitor"]["speed_filter_tau"] + dt_ctrl),
    }


def build_parameters(cfg: Config, dt: float | None = None, drive: bool = True, brakes: bool = False,
                     monitors: bool = True):
    """The kernel's parameter record (model.layout.PARAMETER_DTYPE) and the speed-loop design.

    Each YAML parameter of model.layout.PARAMETERS goes in under its own name (``p.noback.k_stick``),
    in SI with disabled effects at their "off" value; then the derived quantities and this run's mode.
    """
    e = cfg.effective
    p = L.new_parameters()
    missing = [key for key in L.PARAMETER_KEYS if key not in cfg.params]
    if missing:
        raise ValueError(f"configuration '{cfg.name}' lacks kernel parameter(s) {', '.join(missing)}")
    for key in L.PARAMETER_KEYS:
        group, sym = key.split(".")
        p[group][sym] = e(key)
    design = speed_loop(cfg)
    dt = float(dt if dt is not None else cfg.solver["dt"].si)
    dt_ctrl = p["control"]["dt_ctrl"]
    ratio = dt_ctrl / dt
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        raise ValueError(f"solver.dt = {dt:g} s must divide control.dt_ctrl = {dt_ctrl:g} s")
    for name, v in derived_values(p, dt, dt_ctrl, design).items():
        p["derived"][name] = v
    run = {"dt": dt, "log_every": max(1, round(cfg.solver["log_dt"].si / dt)), "drive_on": 1.0 if drive else 0.0,
           "brakes_initial": 1.0 if brakes else 0.0, "monitors_on": 1.0 if monitors else 0.0}
    for name, v in run.items():
        p["run"][name] = v
    return p, design


def initial_state(p: np.ndarray, F0: float, gap_fraction=None, mesh: float = 0.0) -> np.ndarray:
    """Static equilibrium under the initial load F0 (N, tensile positive), everything at rest.

    The load path (eq. 7) carries F0; the balls carry it in their normal contacts; the screw torque
    F0 * l_s / (2 pi) is held by the no-back: the lower ratchet for a tensile load, the upper for a
    compressive one, its pawl deflected by that torque. The other pawl sits at its full clearance
    (or at ``gap_fraction`` of it).
    """
    x = np.zeros(1, L.STATE_DTYPE)[0]
    lp = p["load_path"]
    F_p, k_ds, k_pu, k_pl, b_pb = p["noback"]["F_p"], lp["k_ds"], lp["k_p_u"], lp["k_p_l"], lp["b_pb"]
    lo, hi = -0.05, 0.05
    for _ in range(200):  # F_lp is monotonic decreasing in x_rel
        mid = 0.5 * (lo + hi)
        f = load_path_forces(mid, 0.0, F_p, k_ds, 0.0, k_pu, k_pl, b_pb, 0.0)[0]
        lo_was, hi_was = lo, hi
        if f > F0:
            lo = mid
        else:
            hi = mid
        if lo == lo_was and hi == hi_was:     # a fixed point: every further pass repeats this one
            break
    x_rel = 0.5 * (lo + hi)
    x_g = -F0 / lp["k_att"]
    x_s = x_g + x_rel
    a_x = p["derived"]["a_x"]
    k_sn, gap = p["screw"]["k_sn"], p["screw"]["b_sn"]
    F_nb = -F0 / a_x
    F_bs = F_nb
    e1 = F_bs / k_sn + (math.copysign(gap, F_bs) if F_bs != 0 else 0.0)
    e2 = F_nb / k_sn + (math.copysign(gap, F_nb) if F_nb != 0 else 0.0)
    d_b = a_x * x_s + e1
    x_n = (d_b + e2) / a_x
    x["x_s"], x["x_g"], x["x_n"], x["d_b"] = x_s, x_g, x_n, d_b
    l2pi = p["screw"]["l_s"] / (2 * math.pi)
    tau = F0 * l2pi                     # torque the no-back must hold (N*m)
    c = p["noback"]["clearance"]
    fu, fl = gap_fraction if gap_fraction is not None else (1.0, 1.0)
    x["ref_u"] = fu * c
    x["ref_l"] = -fl * c
    # The gear mesh at ``mesh`` x half its backlash (0: centred; +1: the flank that drives the screw positive), set
    # through the motor angle: delta = th_m / i - th_s (drivetrain.gear_train) starts at that flank, unloaded.
    x["th_m"] = p["gearbox"]["i"] * mesh * p["derived"]["half_backlash_g"]
    if tau > 0:                         # tension: the lower ratchet holds
        x["F_dl"] = -tau
        x["ref_l"] = tau / p["noback"]["k_p"]
    elif tau < 0:                       # compression: the upper ratchet holds
        x["F_du"] = -tau
        x["ref_u"] = tau / p["noback"]["k_p"]
    return x


def fault_array(scenario: Scenario, x0) -> np.ndarray:
    rows = []
    for f in scenario.faults:
        nan = math.nan
        if f.kind == "external_jam":
            a = nan if f.position_m is None else x0["x_n"] + f.position_m
            b = nan if f.stiffness_N_m is None else f.stiffness_N_m
            rows.append((L.F_EXTERNAL_JAM, f.time_s, a, b, 0.0))
        elif f.kind == "internal_jam":
            rows.append((L.F_INTERNAL_JAM, f.time_s, f.friction_factor, f.friction_force_N, 0.0))
        elif f.kind == "load_path_failure":
            rows.append((L.F_LOAD_PATH, f.time_s, f.backlash_m, 0.0, 0.0))
        else:
            raise ValueError(f"unknown fault kind {f.kind!r}")
    return np.array(rows, dtype=float).reshape(len(rows), L.FAULT_COLUMNS)


SOLVERS = SOLVER_METHODS


def solver_of(cfg: Config, solver: str | None = None) -> str:
    """The integrator a run uses: ``solver`` if given, else the configuration's ``solver.method``, else
    model.params.DEFAULT_SOLVER."""
    name = solver if solver is not None else getattr(cfg, "solver_method", None) or DEFAULT_SOLVER
    if name not in SOLVERS:
        raise ValueError(f"unknown solver '{name}' (known: {', '.join(SOLVERS)})")
    return name


def simulate(cfg: Config, scenario: Scenario, dt: float | None = None, solver: str | None = None,
             tol: float | None = None) -> SimResult:
    """Run ``scenario``; ``solver`` fixed (model.drivetrain.run_kernel, the reference) or adaptive
    (model.adaptive: error-controlled steps, ``tol`` scales its error weights; ``dt`` is then the step
    the log rows and the switch location (dt/8) refer to)."""
    solver = solver_of(cfg, solver)
    fingerprint = cfg.with_solver(solver).fingerprint()   # the numbers are the solver's that ran, named or not
    p, design = build_parameters(cfg, dt, scenario.drive, scenario.brakes_engaged, scenario.monitors)
    dt = p["run"]["dt"]
    dt_ctrl = p["control"]["dt_ctrl"]
    n_steps = int(round(scenario.duration_s / dt))
    n_ctrl = int(round(scenario.duration_s / dt_ctrl)) + 1
    t_ctrl = np.arange(n_ctrl) * dt_ctrl
    cmd = sample(scenario.command, t_ctrl, 1e-3, scenario.duration_s)
    load = sample(scenario.load, t_ctrl, 1.0, scenario.duration_s)
    x0 = initial_state(p, float(load[0]), scenario.initial_gap_fraction, scenario.initial_mesh)
    faults = fault_array(scenario, x0)
    log_every = int(p["run"]["log_every"])
    n_log = n_steps // log_every + 1
    log = np.zeros(n_log, L.CHANNEL_DTYPE)
    events = np.zeros((L.MAX_EVENTS, 3))
    summary = np.zeros(1, L.SUMMARY_DTYPE)[0]
    start = time.perf_counter()
    if solver == "fixed":
        status = run_kernel(p, x0, cmd, load, faults, n_steps, log, events, summary)
        stats = {}
    else:
        if tol is None:
            tol = cfg.solver["tol"].si if "tol" in cfg.solver else adaptive.DEFAULT_TOL
        status, stats, by_mode = adaptive.integrate(p, x0, cmd, load, faults, n_steps, log, events, summary, tol=tol)
        stats = {"solver": "adaptive", "tol": float(tol), **stats, "rejections_by_mode": by_mode}
    wall = time.perf_counter() - start
    if status != 0:
        what = FAIL_STATES.get(int(summary["fail_code"]), "state")
        raise SimulationDiverged(f"{what} left its physical range at t = {summary['fail_time']:.4f} s "
                                 f"(configuration '{cfg.name}'; NaN or runaway)")
    n_ev = int(summary["n_events"])
    ev = [(float(events[k, 0]), L.EVENTS[int(events[k, 1])], float(events[k, 2])) for k in range(n_ev)]
    channels = {name: log[name].copy() for name in L.CHANNELS}
    summ = {name: float(summary[name]) for name in L.SUMMARY}
    return SimResult(t=channels["t"], channels=channels, events=ev, summary=summ, sim_time_s=float(scenario.duration_s),
                     wall_s=wall, dt=float(dt), gear_ratio=float(p["gearbox"]["i"]), screw_lead_m=float(p["screw"]["l_s"]),
                     config_name=cfg.name, config_fingerprint=fingerprint,
                     speed_loop=design.as_dict(), faults=[f.as_dict() for f in scenario.faults],
                     solver=stats or {"solver": "fixed", "steps": float(n_steps)})
