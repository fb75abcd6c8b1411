"""Run the compiled drive-train kernel for one configuration and scenario.

``simulate(config, scenario)`` builds the flat SI parameter vector (disabled effects at their
neutral value), designs the speed loop, computes a static initial equilibrium under the initial
load, samples the inputs at the EMCU period, runs model.drivetrain.run_kernel and returns a
:class:`model.result.SimResult`. A diverging run raises :class:`SimulationDiverged`.
"""
from __future__ import annotations

import math
import time

import numpy as np

from thsa_verify.model import layout as L
from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.control_design import design_speed_pi, reflected_inertia, scaled_speed_pi
from thsa_verify.model.drivetrain import run_kernel
from thsa_verify.model.params import Config
from thsa_verify.model.profiles import sample
from thsa_verify.model.result import PUBLIC_CHANNELS, SimResult
from thsa_verify.model.scenario import Scenario

EVENT_NAMES = {L.E_UPPER_BLOCKED: "upper_blocked", L.E_UPPER_FREE: "upper_free", L.E_LOWER_BLOCKED: "lower_blocked",
               L.E_LOWER_FREE: "lower_free", L.E_DETECTED: "detected", L.E_BRAKE1: "brake1", L.E_BRAKE2: "brake2",
               L.E_FAULT: "fault"}
FAIL_STATES = {1: "motor speed", 2: "nut position", 3: "motor current", 4: "screw / ratchet state"}
FAULT_CODES = {"external_jam": L.F_EXTERNAL_JAM, "internal_jam": L.F_INTERNAL_JAM, "load_path_failure": L.F_LOAD_PATH}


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
    if scale == 1.0:
        return design
    return scaled_speed_pi(design, scale, e("motor.k_t"), e("control.omega_i"), e("control.dt_ctrl"))


def build_parameters(cfg: Config, dt: float | None = None, drive: bool = True, brakes: bool = False,
                     monitors: bool = True):
    e = cfg.effective
    p = np.zeros(L.N_PARAMS)
    design = speed_loop(cfg)
    dt = float(dt if dt is not None else cfg.solver["dt"].si)
    dt_ctrl = e("control.dt_ctrl")
    ratio = dt_ctrl / dt
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        raise ValueError(f"solver.dt = {dt:g} s must divide control.dt_ctrl = {dt_ctrl:g} s")
    log_dt = cfg.solver["log_dt"].si
    lead = e("screw.l_s")
    values = {
        "J_M": e("motor.n_rotors") * e("motor.J_m"), "fv_tot": e("motor.n_rotors") * e("motor.f_v"),
        "k_t": e("motor.k_t"), "k_e": e("motor.k_e"), "R_s": e("motor.R_s"), "L_s": e("motor.L_s"),
        "U_dc": e("motor.U_dc"), "I_max": e("motor.I_max"),
        "T_pob": e("brake.T_POB"), "k_br": e("brake.k_stick"), "t_eng1": e("brake.t_engage"), "t_eng2": e("brake.t_engage_backup"),
        "i_g": e("gearbox.i"), "k_g": e("gearbox.k_g"), "d_g": e("gearbox.d_g"), "eta": e("gearbox.eta"),
        "T_tl": e("gearbox.T_tl"), "half_backlash_g": 0.5 * e("gearbox.backlash"),
        "F_p": e("noback.F_p"), "J_rw": e("noback.J_rw"), "T_rw": e("noback.T_rw"), "k_p": e("noback.k_p"),
        "d_p": e("noback.d_p"), "w_st": e("noback.omega_st"), "mu_s": e("noback.mu_s"), "mu_c": e("noback.mu_c"),
        "clearance": e("noback.clearance"), "T_block": e("noback.T_block"), "k_disk": e("noback.k_stick"),
        "lead": lead, "R_e": e("screw.R_e"), "f_c": e("screw.f_c"),
        "alpha": math.atan(lead / (2 * math.pi * e("screw.R_e"))), "beta": e("screw.beta"),
        "m_b": e("screw.m_b"), "J_s": e("screw.J_s"), "k_sn": e("screw.k_sn"), "d_sn": e("screw.d_sn"),
        "b_sn": e("screw.b_sn"), "v_sn_band": e("screw.v_slide"),
        "k_ds": e("load_path.k_ds"), "d_ds": e("load_path.d_ds"), "d_pb": e("load_path.d_pb"), "k_pu": e("load_path.k_p_u"),
        "k_pl": e("load_path.k_p_l"), "b_pb": e("load_path.b_pb"), "b_rn": e("load_path.b_rn"),
        "b_tb": e("load_path.b_tb"), "m_st": e("load_path.m_st"), "m_ug": e("load_path.m_ug"),
        "k_att": e("load_path.k_att"), "d_att": e("load_path.d_att"), "k_sec": e("load_path.k_sec"),
        "d_sec": e("load_path.d_sec"),
        "m_hs": e("ths.m_hs"), "k_stop": e("ths.k_stop"), "d_stop": e("ths.d_stop"),
        "Kp_i": e("motor.L_s") * e("control.omega_i"), "Ki_i": e("motor.R_s") * e("control.omega_i"),
        "Kp_w": design.Kp, "Ki_w": design.Ki, "tau_cmd": e("control.tau_cmd"), "a_cmd": e("control.a_cmd"), "dt_ctrl": dt_ctrl,
        "jam_w_thr": e("monitor.jam_speed_threshold"), "jam_t_thr": e("monitor.jam_time_threshold"), "jam_a_thr": e("monitor.jam_angle_threshold"),
        "lvdt_thr": e("monitor.lvdt_threshold"), "lvdt_t_thr": e("monitor.lvdt_time_threshold"),
        "tau_f": e("monitor.speed_filter_tau"),
        "dt": dt, "log_every": max(1, round(log_dt / dt)), "drive_on": 1.0 if drive else 0.0,
        "brakes_initial": 1.0 if brakes else 0.0, "monitors_on": 1.0 if monitors else 0.0,
    }
    for name, v in values.items():
        p[getattr(L, "K_" + name)] = v
    return p, design


def initial_state(p: np.ndarray, F0: float, gap_fraction=None) -> np.ndarray:
    """Static equilibrium under the initial load F0 (N, tensile positive), everything at rest.

    The load path (eq. 7) carries F0; the balls carry it in their normal contacts; the screw torque
    F0 * l_s / (2 pi) is held by the no-back: the lower ratchet for a tensile load, the upper for a
    compressive one, its pawl deflected by that torque. The other pawl sits at its full clearance
    (or at ``gap_fraction`` of it).
    """
    x = np.zeros(L.N_STATE)
    F_p, k_ds, k_pu, k_pl, b_pb = (p[L.K_F_p], p[L.K_k_ds], p[L.K_k_pu], p[L.K_k_pl], p[L.K_b_pb])
    lo, hi = -0.05, 0.05
    for _ in range(200):  # F_lp is monotonic decreasing in x_rel
        mid = 0.5 * (lo + hi)
        f = load_path_forces(mid, 0.0, F_p, k_ds, 0.0, k_pu, k_pl, b_pb, 0.0)[0]
        if f > F0:
            lo = mid
        else:
            hi = mid
    x_rel = 0.5 * (lo + hi)
    x_g = -F0 / p[L.K_k_att]
    x_s = x_g + x_rel
    alpha, beta = p[L.K_alpha], p[L.K_beta]
    a_x = math.cos(alpha) * math.sin(beta)
    k_sn, gap = p[L.K_k_sn], p[L.K_b_sn]
    F_nb = -F0 / a_x
    F_bs = F_nb
    e1 = F_bs / k_sn + (math.copysign(gap, F_bs) if F_bs != 0 else 0.0)
    e2 = F_nb / k_sn + (math.copysign(gap, F_nb) if F_nb != 0 else 0.0)
    d_b = a_x * x_s + e1
    x_n = (d_b + e2) / a_x
    x[L.X_x_s], x[L.X_x_g], x[L.X_x_n], x[L.X_d_b] = x_s, x_g, x_n, d_b
    l2pi = p[L.K_lead] / (2 * math.pi)
    tau = F0 * l2pi                     # torque the no-back must hold (N*m)
    c = p[L.K_clearance]
    fu, fl = gap_fraction if gap_fraction is not None else (1.0, 1.0)
    x[L.X_ref_u] = fu * c
    x[L.X_ref_l] = -fl * c
    if tau > 0:                         # tension: the lower ratchet holds
        x[L.X_F_dl] = -tau
        x[L.X_ref_l] = tau / p[L.K_k_p]
    elif tau < 0:                       # compression: the upper ratchet holds
        x[L.X_F_du] = -tau
        x[L.X_ref_u] = tau / p[L.K_k_p]
    return x


def fault_array(scenario: Scenario, x0: np.ndarray) -> np.ndarray:
    rows = []
    for f in scenario.faults:
        nan = math.nan
        if f.kind == "external_jam":
            a = nan if f.position_m is None else x0[L.X_x_n] + f.position_m
            b = nan if f.stiffness_N_m is None else f.stiffness_N_m
            rows.append((L.F_EXTERNAL_JAM, f.time_s, a, b, 0.0))
        elif f.kind == "internal_jam":
            rows.append((L.F_INTERNAL_JAM, f.time_s, f.friction_factor, f.friction_force_N, 0.0))
        elif f.kind == "load_path_failure":
            rows.append((L.F_LOAD_PATH, f.time_s, f.backlash_m, 0.0, 0.0))
        else:
            raise ValueError(f"unknown fault kind {f.kind!r}")
    return np.array(rows, dtype=float).reshape(len(rows), 5)


def simulate(cfg: Config, scenario: Scenario, dt: float | None = None) -> SimResult:
    p, design = build_parameters(cfg, dt, scenario.drive, scenario.brakes_engaged, scenario.monitors)
    dt = p[L.K_dt]
    dt_ctrl = p[L.K_dt_ctrl]
    n_steps = int(round(scenario.duration_s / dt))
    n_ctrl = int(round(scenario.duration_s / dt_ctrl)) + 1
    t_ctrl = np.arange(n_ctrl) * dt_ctrl
    cmd = sample(scenario.command, t_ctrl, 1e-3, scenario.duration_s)
    load = sample(scenario.load, t_ctrl, 1.0, scenario.duration_s)
    x0 = initial_state(p, float(load[0]), scenario.initial_gap_fraction)
    faults = fault_array(scenario, x0)
    log_every = int(p[L.K_log_every])
    n_log = n_steps // log_every + 1
    log = np.zeros((n_log, L.N_CHANNELS))
    events = np.zeros((L.MAX_EVENTS, 3))
    summary = np.zeros(L.N_SUMMARY)
    start = time.perf_counter()
    status = run_kernel(p, x0, cmd, load, faults, n_steps, log, events, summary)
    wall = time.perf_counter() - start
    if status != 0:
        what = FAIL_STATES.get(int(summary[L.S_fail_code]), "state")
        raise SimulationDiverged(f"{what} left its physical range at t = {summary[L.S_fail_time]:.4f} s "
                                 f"(configuration '{cfg.name}'; NaN or runaway)")
    n_ev = int(summary[L.S_n_events])
    ev = [(float(events[k, 0]), EVENT_NAMES[int(events[k, 1])], float(events[k, 2])) for k in range(n_ev)]
    channels = {PUBLIC_CHANNELS[name]: log[:, j].copy() for j, name in enumerate(L.CHANNELS)}
    summ = {name: float(summary[j]) for j, name in enumerate(L.SUMMARY)}
    return SimResult(t=channels["t"], channels=channels, events=ev, summary=summ, sim_time_s=float(scenario.duration_s),
                     wall_s=wall, dt=float(dt), gear_ratio=float(p[L.K_i_g]), config_name=cfg.name, config_fingerprint=cfg.fingerprint(),
                     speed_loop=design.as_dict(), faults=[f.as_dict() for f in scenario.faults])
