"""The THSA drive train assembled as in the paper's Fig. 2, and its fixed-step compiled kernel.

Power flows (Fig. 2): DC bus -> MCE -> motor (primary active, backup passive, torque summing, one
shaft with both POBs) -> gearbox mesh -> torque limiter -> screw shaft -> ball screw-nut -> nut / THS
(load F_L). Axially, the screw thrust goes through the no-back and its disk springs (eq. 7) to the
upper gimbal and the airframe (primary load path); the tie bar and the secondary nut stand behind
clearances b_tb, b_rn (secondary path). The screw flange drives the upper and lower ratchet wheels
through friction disks; pawls block them against the housing (section 3.3).

Degrees of freedom: motor angle, torque-limiter slip, screw angle and axial position, two ratchet
wheels, upper gimbal, nut/THS, recirculating balls (normal), motor current, plus the bristle states
of the friction contacts and the pawl tooth references.

Integration: semi-implicit (symplectic) Euler at a fixed step ``dt``. Every force is evaluated from
the current state; each body's own damping (the dampers acting on its velocity) is taken implicitly
(velocity update divided by m + dt*c), which keeps the heavily over-damped contacts of Table 2
(d_p / J_rw ~ 3e5 1/s, d_sn) stable; the balls are integrated by backward Euler
(model/components/screw_nut.py). Friction uses elasto-plastic stick-slip (components/friction.py),
so a load below breakaway is held with no creep. The EMCU (speed loop, current loop, monitors)
runs at its own sample period ``dt_ctrl``; the inputs (speed command, load force) are sampled there.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from thsa_verify.model.components.contact import backlash_contact
from thsa_verify.model.components.friction import elastoplastic, stribeck
from thsa_verify.model.components.gearbox import mesh_and_limiter, motor_side_torque
from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.components.motor import current_step, pi_step
from thsa_verify.model.components.noback import pawl_lower, pawl_upper
from thsa_verify.model.components.screw_nut import ball_step
from thsa_verify.model.layout import (
    CONTROLLER_DTYPE, MEMO_DTYPE, STATE_DTYPE, E_BRAKE1, E_BRAKE2, E_DETECTED, E_FAULT, E_LOWER_BLOCKED, E_LOWER_FREE,
    E_UPPER_BLOCKED, E_UPPER_FREE, F_EXTERNAL_JAM, F_INTERNAL_JAM, F_LOAD_PATH, FAULT_EFFECTS_DTYPE, MAX_EVENTS,
)

# Divergence guards: far outside anything the actuator can do.
MAX_MOTOR_SPEED = 3000.0  # rad/s (~29000 rpm; nominal peak ~520 rad/s)
MAX_TRAVEL = 0.5          # m of nut travel
MAX_CURRENT = 200.0       # A

TINY = 1e-200  # below this a decaying state is flushed to zero: subnormal floats cost ~100x per operation


@njit(cache=True, inline="always")
def _ftz(x):
    return 0.0 if abs(x) < TINY else x


@njit(cache=True)
def _event(events, summary, t, code, value):
    n = int(summary.n_events)
    if n < MAX_EVENTS:
        events[n, 0] = t
        events[n, 1] = code
        events[n, 2] = value
        summary.n_events = n + 1
    else:
        summary.overflow = 1.0


# ==================================================================== EMCU (sampled every dt_ctrl)
@njit(cache=True, inline="always")
def fault_schedule(faults, active, fx, t, x_n, events, summary):
    """Activate the faults whose time has come (section 3.4); their effects go into ``fx``."""
    for j in range(faults.shape[0]):
        if (not active[j]) and t >= faults[j, 1]:
            active[j] = True
            kind = int(faults[j, 0])
            if kind == F_EXTERNAL_JAM:
                fx.jam_ext = True
                if math.isnan(faults[j, 2]):
                    fx.x_lock = x_n
                    fx.wall = 0.0
                else:
                    fx.x_lock = faults[j, 2]
                    fx.wall = 1.0 if fx.x_lock >= x_n else -1.0
                if not math.isnan(faults[j, 3]):
                    fx.k_stop = faults[j, 3]
            elif kind == F_INTERNAL_JAM:
                fx.f_extra += faults[j, 2]
                fx.F_extra += faults[j, 3]
            elif kind == F_LOAD_PATH:
                fx.att_gap = faults[j, 2]
            _event(events, summary, t, E_FAULT, j)


@njit(cache=True, inline="always")
def monitors(p, ctl, t, th_m, w_m, th_s, w_s, x_s, x_n, events, summary):
    """Jam monitor (RVDT vs motor speed and angle) and load-path monitor (LVDTs), section 3.4.

    A detection freezes the drive and commands both POBs.
    """
    dt_c = p.control.dt_ctrl
    i_g = p.gearbox.i
    a_f = p.derived.a_speed_filter
    ctl.wf_rvdt += a_f * (w_s - ctl.wf_rvdt)
    ctl.wf_mot += a_f * (w_m / i_g - ctl.wf_mot)
    disc = abs(ctl.wf_rvdt - ctl.wf_mot)
    e_rn_now = x_n - x_s - th_s * p.derived.l2pi
    lvdt = max(abs(x_s), abs(e_rn_now))
    if not ctl.frozen:
        if disc > summary.max_disc:
            summary.max_disc = disc
        if lvdt > summary.max_lvdt:
            summary.max_lvdt = lvdt
    if p.run.monitors_on > 0.5 and not ctl.detected:
        ctl.jam_timer = ctl.jam_timer + dt_c if disc > p.monitor.jam_speed_threshold else 0.0
        ctl.lp_timer = ctl.lp_timer + dt_c if lvdt > p.monitor.lvdt_threshold else 0.0
        mon = 0
        # Jam: the speed discrepancy held for jam_time_threshold (section 3.4), or the position
        # discrepancy of the same two sensors beyond jam_angle_threshold (a slow, sustained slip).
        if ctl.jam_timer >= p.monitor.jam_time_threshold or abs(th_m / i_g - th_s) > p.monitor.jam_angle_threshold:
            mon = 1
        elif ctl.lp_timer >= p.monitor.lvdt_time_threshold:
            mon = 2
        if mon > 0:
            ctl.detected = True
            ctl.frozen = True
            summary.det_time = t
            summary.x_detect = x_n
            summary.monitor = mon
            ctl.t_cmd_brake = t
            # The detecting (primary) channel drops its own POB at once; the backup channel drops its POB
            # when the detection reaches it over the cross-channel data link, at the next CCDL frame.
            ccdl = p.control.ccdl_period
            ctl.t_cmd_brake2 = (math.floor(t / ccdl + 1e-9) + 1.0) * ccdl if ccdl > 0.0 else t
            _event(events, summary, t, E_DETECTED, mon)


@njit(cache=True, inline="always")
def brake_engagement(p, ctl, t, events, summary):
    """Both POBs engage together when either is commanded (section 2), each after its response time."""
    if ctl.t_cmd_brake >= 0.0:
        if (not ctl.b1) and t >= ctl.t_cmd_brake + p.brake.t_engage:
            ctl.b1 = True
            summary.brake1_time = t
            _event(events, summary, t, E_BRAKE1, 1.0)
        if (not ctl.b2) and ctl.t_cmd_brake2 >= 0.0 and t >= ctl.t_cmd_brake2 + p.brake.t_engage_backup - 1e-12:
            ctl.b2 = True
            summary.brake2_time = t
            _event(events, summary, t, E_BRAKE2, 1.0)


@njit(cache=True, inline="always")
def speed_and_current_loops(p, ctl, w_m, cur):
    """Command shaping, speed PI on the motor speed, current PI (section 2; model/components/motor.py)."""
    if p.run.drive_on > 0.5 and not ctl.frozen:
        dt_c = p.control.dt_ctrl
        # Command shaping: acceleration limit a_cmd (nut side), then first-order filter tau_cmd.
        a_cmd = p.control.a_cmd
        tau_cmd = p.control.tau_cmd
        dv = ctl.v_cmd - ctl.v_r
        if a_cmd > 0.0:
            lim = a_cmd * dt_c
            if dv > lim:
                dv = lim
            elif dv < -lim:
                dv = -lim
        ctl.v_r += dv
        if tau_cmd > 0.0:
            ctl.v_f += p.derived.a_cmd_filter * (ctl.v_r - ctl.v_f)
        else:
            ctl.v_f = ctl.v_r
        w_ref = ctl.v_f * p.derived.w_per_v
        I_max = p.motor.I_max
        U_dc = p.motor.U_dc
        ctl.i_ref, ctl.w_int = pi_step(w_ref - w_m, ctl.w_int, p.derived.Kp_w, p.derived.Ki_w, dt_c, -I_max, I_max)
        ctl.u, ctl.i_int = pi_step(ctl.i_ref - cur, ctl.i_int, p.derived.Kp_i, p.derived.Ki_i, dt_c, -U_dc, U_dc)
    else:
        ctl.u = 0.0
        ctl.i_int = 0.0
        ctl.w_int = 0.0
        ctl.i_ref = 0.0



@njit(cache=True, inline="always")
def emcu_tick(p, ctl, fx, active, faults, cmd, load, k, t, th_m, w_m, th_s, w_s, x_s, x_n, cur, events, summary):
    """One EMCU sample at time ``t`` (section 3.4 and section 2), the one call sequence of every solver.

    Reads sample ``k`` of the command and load (clipped to the last), then the fault schedule, the
    monitors, the brake engagement and the speed and current loops, in that order, from the sensor
    values given (motor angle and speed, screw angle and speed, screw axial and nut positions, current).
    """
    kk = min(k, cmd.shape[0] - 1)
    ctl.v_cmd = cmd[kk]
    ctl.F_L = load[kk]
    fault_schedule(faults, active, fx, t, x_n, events, summary)
    monitors(p, ctl, t, th_m, w_m, th_s, w_s, x_s, x_n, events, summary)
    brake_engagement(p, ctl, t, events, summary)
    speed_and_current_loops(p, ctl, w_m, cur)

# ==================================================================== forces from the current state
@njit(cache=True, inline="always")
def motor_electrical(p, ctl, cur, w_m):
    """Phase current (inverter on) and electromagnetic torque; returns (cur, T_em)."""
    if p.run.drive_on > 0.5 and not ctl.frozen:
        cur = current_step(cur, ctl.u, w_m, p.motor.R_s, p.motor.L_s, p.motor.k_e, p.run.dt)
    else:
        cur = 0.0                       # inverter off: no phase current
    return cur, p.motor.k_t * cur


@njit(cache=True, inline="always")
def gear_train(p, th_m, w_m, th_s, w_s, phi, tl_stuck):
    """Gearbox mesh and torque limiter; returns (torque to the screw, slip rate, torque on the motor)."""
    i_g = p.gearbox.i
    delta = th_m / i_g - (th_s + phi)
    rate = w_m / i_g - w_s
    T_tl, phidot = mesh_and_limiter(delta, rate, p.derived.half_backlash_g, p.gearbox.k_g, p.gearbox.d_g,
                                    p.gearbox.T_tl, p.gearbox.breakout_ratio, tl_stuck)
    return T_tl, phidot, motor_side_torque(T_tl, w_m, i_g, p.gearbox.eta)


@njit(cache=True, inline="always")
def axial_paths(p, fx, x_s, v_s, x_g, v_g):
    """Primary load path (eq. 7), tie bar behind b_tb, gimbal attachment (a backlash after a failure)."""
    lp = p.load_path
    F_lp, N_u, N_l, C_u, C_l = load_path_forces(x_s - x_g, v_s - v_g, p.noback.F_p, lp.k_ds, lp.d_ds, lp.k_p_u,
                                                lp.k_p_l, lp.b_pb, lp.d_pb)
    F_tb, tb_closed = backlash_contact(x_s, v_s, lp.b_tb, lp.k_sec, lp.d_sec)
    if fx.att_gap > 0.0:
        F_att, att_closed = backlash_contact(x_g, v_g, fx.att_gap, lp.k_att, lp.d_att)
    else:
        F_att = lp.k_att * x_g + lp.d_att * v_g
        att_closed = True
    return F_lp, N_u, N_l, C_u > 0.0 or C_l > 0.0, F_tb, tb_closed, F_att, att_closed


@njit(cache=True, inline="always")
def screw_nut(p, fx, th_s, w_s, x_s, v_s, x_n, v_n, d_b, v_b):
    """Ball screw-nut (eq. 1-6) and the secondary (ACME) nut behind b_rn.

    Returns (d_b, v_b, F_bs, F_nb, F_snt, c_snf, e_rn, F_rn, rn_closed).
    """
    d = p.derived
    sn = p.screw
    ds = d.a_th * th_s + d.a_x * x_s
    vds = d.a_th * w_s + d.a_x * v_s
    dn = d.a_x * x_n
    vdn = d.a_x * v_n
    d_b, v_b, F_bs, F_nb = ball_step(d_b, v_b, ds, vds, dn, vdn, sn.m_b, sn.k_sn, sn.d_sn, sn.b_sn, p.run.dt)
    # Friction along the helix (eq. 5) with the sliding speed of eq. (4).
    v_t = sn.R_e * d.cos_alpha * w_s + d.sin_alpha * (v_n - v_s)
    # Rolling balls do not stick: Coulomb friction regularised over a sliding-speed band v_slide
    # (its slope c_snf is taken implicitly by the bodies, so the band can be narrow).
    n_ball = 0.5 * (abs(F_bs) + abs(F_nb))
    lim_sn = (sn.f_c + fx.f_extra) * n_ball + fx.F_extra
    th_sn = math.tanh(v_t / sn.v_slide)
    F_snt = lim_sn * th_sn
    c_snf = lim_sn * (1.0 - th_sn * th_sn) / sn.v_slide
    # Secondary (ACME) nut behind clearance b_rn.
    e_rn = x_n - x_s - th_s * d.l2pi
    de_rn = v_n - v_s - w_s * d.l2pi
    F_rn, rn_closed = backlash_contact(e_rn, de_rn, p.load_path.b_rn, p.load_path.k_sec, p.load_path.d_sec)
    return d_b, v_b, F_bs, F_nb, F_snt, c_snf, e_rn, F_rn, rn_closed


@njit(cache=True, inline="always")
def disk_friction(p, F, stuck, v, normal):
    """No-back friction disk (eq. 10) between the screw flange and a ratchet wheel.

    Returns (bristle torque, stuck, torque transmitted: bristle plus its damping while stuck).
    """
    nb = p.noback
    F, stuck = elastoplastic(F, stuck, v, nb.k_stick, p.run.dt, nb.mu_s * normal,
                             stribeck(v, normal, nb.mu_s, nb.mu_c, nb.omega_st))
    return F, stuck, (F + p.derived.c_disk * v if stuck else F)


@njit(cache=True, inline="always")
def freewheel_friction(p, F, stuck, w):
    """Freewheel friction T_rw of a ratchet wheel against the housing (Table 2)."""
    F, stuck = elastoplastic(F, stuck, w, p.noback.k_stick, p.run.dt, p.noback.T_rw, p.noback.T_rw)
    return F, stuck, (F + p.derived.c_disk * w if stuck else F)


@njit(cache=True, inline="always")
def power_off_brakes(p, ctl, F_br, st_br, w_m):
    """Both POBs on the motor shaft (section 2); returns (bristle torque, stuck, torque, holding)."""
    lim_br = p.brake.T_POB * ((1.0 if ctl.b1 else 0.0) + (1.0 if ctl.b2 else 0.0))
    F_br, st_br = elastoplastic(F_br, st_br, w_m, p.brake.k_stick, p.run.dt, lim_br, lim_br)
    holding = st_br and lim_br > 0.0
    return F_br, st_br, (F_br + p.derived.c_br * w_m if holding else F_br), holding


@njit(cache=True, inline="always")
def jam_stop(p, fx, x_n, v_n):
    """External jam (section 3.4): a stiff stop on the nut; returns (force on the nut, its damping)."""
    if fx.jam_ext:
        e_stop = x_n - fx.x_lock
        if fx.wall == 0 or e_stop * fx.wall > 0.0:
            return -(fx.k_stop * e_stop + p.ths.d_stop * v_n), p.ths.d_stop
    return 0.0, 0.0


# ==================================================================== bodies (implicit own damping)
@njit(cache=True, inline="always")
def motor_shaft(p, w_m, T_em, T_mot, T_br, tl_stuck, br_holding):
    """Both rotors on one shaft: electromagnetic torque, viscous loss, mesh, brakes."""
    d = p.derived
    c_m = d.fv_total + (p.gearbox.d_g / (p.gearbox.i * p.gearbox.i) if tl_stuck else 0.0) \
        + (d.c_br if br_holding else 0.0)
    f_m = T_em - d.fv_total * w_m - T_mot - T_br
    return w_m + p.run.dt * f_m / (d.J_M + p.run.dt * c_m)


@njit(cache=True, inline="always")
def screw_rotation(p, w_s, T_tl, F_bs, T_du, T_dl, F_snt, F_rn, tl_stuck, st_du, st_dl, c_snf, rn_closed):
    """Screw rotation: torque limiter output, ball contact, no-back disks, screw-nut friction, secondary nut."""
    d = p.derived
    R_e = p.screw.R_e
    c_s = (p.gearbox.d_g if tl_stuck else 0.0) + p.screw.d_sn * d.a_th * d.a_th + (d.c_disk if st_du else 0.0) \
        + (d.c_disk if st_dl else 0.0) + c_snf * (R_e * d.cos_alpha) ** 2 \
        + (p.load_path.d_sec * d.l2pi * d.l2pi if rn_closed else 0.0)
    f_s = T_tl + F_bs * d.a_th - T_du - T_dl - F_snt * R_e * d.cos_alpha + F_rn * d.l2pi
    return w_s + p.run.dt * f_s / (p.screw.J_s + p.run.dt * c_s)


@njit(cache=True, inline="always")
def ratchet_wheel(p, w, T_d, T_r, T_c, st_d, st_r):
    """A ratchet wheel (eq. 8-9): disk drive, freewheel friction T_rw, pawl contact."""
    c_disk = p.derived.c_disk
    c = (c_disk if st_d else 0.0) + (c_disk if st_r else 0.0) + (p.noback.d_p if T_c != 0.0 else 0.0)
    return w + p.run.dt * (T_d - T_r + T_c) / (p.noback.J_rw + p.run.dt * c)


@njit(cache=True, inline="always")
def load_path_damping(p, contact, N_u, N_l):
    """Damping of the primary path on the screw-gimbal motion: contact d_pb, disk-spring stacks d_ds."""
    return (p.load_path.d_pb if contact else 0.0) \
        + p.load_path.d_ds * ((1.0 if N_u > 0.0 else 0.0) + (1.0 if N_l > 0.0 else 0.0))


@njit(cache=True, inline="always")
def screw_axial(p, v_s, F_lp, F_bs, F_snt, F_tb, F_rn, c_lp, tb_closed, rn_closed, c_snf):
    """Screw + tie bar axially (m_st): primary path, ball contact, friction, secondary paths."""
    d = p.derived
    d_sec = p.load_path.d_sec
    c_x = c_lp + p.screw.d_sn * d.a_x * d.a_x \
        + (d_sec if tb_closed else 0.0) + (d_sec if rn_closed else 0.0) + c_snf * d.sin_alpha * d.sin_alpha
    f_x = F_lp + F_bs * d.a_x + F_snt * d.sin_alpha - F_tb + F_rn
    return v_s + p.run.dt * f_x / (p.load_path.m_st + p.run.dt * c_x)


@njit(cache=True, inline="always")
def upper_gimbal(p, v_g, F_lp, F_att, c_lp, att_closed):
    """Upper gimbal: primary path reaction, attachment to the airframe."""
    c_g = c_lp + (p.load_path.d_att if att_closed else 0.0)
    return v_g + p.run.dt * (-F_lp - F_att) / (p.load_path.m_ug + p.run.dt * c_g)


@njit(cache=True, inline="always")
def nut_and_ths(p, v_n, F_nb, F_snt, F_rn, F_L, F_stop, c_stop, rn_closed, c_snf):
    """Nut + THS (m_hs at the nut): ball contact, friction, secondary nut, aerodynamic load, jam stop."""
    d = p.derived
    c_n = p.screw.d_sn * d.a_x * d.a_x + (p.load_path.d_sec if rn_closed else 0.0) + c_stop \
        + c_snf * d.sin_alpha * d.sin_alpha
    f_n = -F_nb * d.a_x - F_snt * d.sin_alpha - F_rn - F_L + F_stop
    return v_n + p.run.dt * f_n / (p.ths.m_hs + p.run.dt * c_n)


@njit(cache=True, inline="always")
def store_step(s, m, h, phidot, w_m, w_s, w_u, w_l, v_s, v_g, v_n, ref_u, ref_l, F_du, F_dl, F_ru, F_rl, F_br, st_du,
               st_dl, st_ru, st_rl, st_br, tl_stuck):
    """The end of a mechanics step on a state record ``s`` and its stick flags ``m`` (model/adaptive.py's plant
    step and model/linear_implicit.py's implicit one; the kernel keeps the same in locals): resting wheels and
    unloaded bristles flushed to zero as in run_chunk, positions advanced by ``h`` times the new speeds, the
    speeds, pawl references, bristles and stick flags stored. The balls and the current are the caller's."""
    w_u = _ftz(w_u); w_l = _ftz(w_l); F_ru = _ftz(F_ru); F_rl = _ftz(F_rl)
    F_du = _ftz(F_du); F_dl = _ftz(F_dl); F_br = _ftz(F_br); w_m = _ftz(w_m); w_s = _ftz(w_s)
    s.th_m += h * w_m
    s.phi += h * phidot
    s.th_s += h * w_s
    s.th_u += h * w_u
    s.th_l += h * w_l
    s.x_s += h * v_s
    s.x_g += h * v_g
    s.x_n += h * v_n
    s.w_m = w_m; s.w_s = w_s; s.w_u = w_u; s.w_l = w_l; s.v_s = v_s; s.v_g = v_g; s.v_n = v_n
    s.ref_u = ref_u; s.ref_l = ref_l
    s.F_du = F_du; s.F_dl = F_dl; s.F_ru = F_ru; s.F_rl = F_rl; s.F_br = F_br
    m.st_du = st_du; m.st_dl = st_dl; m.st_ru = st_ru; m.st_rl = st_rl; m.st_br = st_br; m.tl_stuck = tl_stuck


# ==================================================================== observation
@njit(cache=True, inline="always")
def diverged(w_m, x_n, x_n0, cur, w_s, x_s, w_l, w_u):
    """Divergence guards: the code of the state that left its physical range, 0 if none."""
    if not (math.isfinite(w_m) and abs(w_m) < MAX_MOTOR_SPEED):
        return 1
    if not (math.isfinite(x_n) and abs(x_n - x_n0) < MAX_TRAVEL):
        return 2
    if not (math.isfinite(cur) and abs(cur) < MAX_CURRENT):
        return 3
    if not (math.isfinite(w_s) and math.isfinite(x_s) and math.isfinite(w_l) and math.isfinite(w_u)):
        return 4
    return 0


@njit(cache=True, inline="always")
def ratchet_observation(T_cu, T_cl, T_block, blk_u, blk_l, first, events, summary, t):
    """Ratchet states as the log reports them (section 3.3: a ratchet is blocked while its pawl carries more
    than T_block), with an event at each change; ``first`` sets the states without events. Returns
    (blk_u, blk_l). Shared by the fixed kernel and model/adaptive.py."""
    new_u = abs(T_cu) > T_block
    new_l = abs(T_cl) > T_block
    if not first:
        if new_u != blk_u:
            _event(events, summary, t, E_UPPER_BLOCKED if new_u else E_UPPER_FREE, 0.0)
        if new_l != blk_l:
            _event(events, summary, t, E_LOWER_BLOCKED if new_l else E_LOWER_FREE, 0.0)
    return new_u, new_l


@njit(cache=True, inline="always")
def run_wide_figures(summary, ctl, cur, T_em, T_tl, phidot, dt, F_tb, F_rn, F_lp, st_br, w_m, x_n):
    """Peaks, limiter slip and the post-freeze drift at the full step rate."""
    if abs(cur) > summary.peak_cur:
        summary.peak_cur = abs(cur)
    if abs(T_em) > summary.peak_T_em:
        summary.peak_T_em = abs(T_em)
    if abs(T_tl) > summary.peak_T_tl:
        summary.peak_T_tl = abs(T_tl)
    summary.slip_total += abs(phidot) * dt
    f_sec = abs(F_tb) + abs(F_rn)
    if f_sec > summary.peak_F_sec:
        summary.peak_F_sec = f_sec
    if abs(F_lp) > summary.peak_F_prim:
        summary.peak_F_prim = abs(F_lp)
    # Frozen = both POBs engaged and holding the stopped drive; drift is measured from there.
    if ctl.b1 and ctl.b2 and ctl.t_cmd_brake >= 0.0 and ((st_br and abs(w_m) < 0.5) or not math.isnan(summary.x_freeze)):
        if math.isnan(summary.x_freeze):
            summary.x_freeze = x_n
        drift = abs(x_n - summary.x_freeze)
        if drift > summary.post_freeze_drift:
            summary.post_freeze_drift = drift


@njit(cache=True, inline="always")
def write_row(row, ctl, t, v_n, cur, w_m, w_s, x_n, x_n0, x_s, e_rn, blk_u, blk_l, T_du, T_dl, T_em, phi, F_lp, F_tb,
              F_rn, T_tl, x_g, N_u, N_l):
    """One logged row (model.layout.CHANNELS) from the quantities of the step that starts at ``t``."""
    row.t = t
    row.speed_cmd_mm_s = ctl.v_cmd * 1e3
    row.trim_speed_mm_s = v_n * 1e3
    row.load_force_N = ctl.F_L
    row.motor_current_A = -cur          # paper sign: positive current drives trim downward
    row.motor_speed_rpm = w_m * 60.0 / (2.0 * math.pi)
    row.rvdt_speed_rpm = w_s * 60.0 / (2.0 * math.pi)
    row.nut_position_mm = (x_n - x_n0) * 1e3
    row.lvdt_secondary_mm = x_s * 1e3
    row.lvdt_nut_mm = e_rn * 1e3
    row.ratchet_upper_blocked = 1.0 if blk_u else 0.0
    row.ratchet_lower_blocked = 1.0 if blk_l else 0.0
    row.noback_upper_torque_Nm = T_du
    row.noback_lower_torque_Nm = T_dl
    row.motor_torque_Nm = T_em
    row.torque_limiter_slip_deg = phi * 180.0 / math.pi
    row.primary_path_force_N = F_lp
    row.secondary_path_force_N = -F_tb + F_rn
    row.brake_engaged = (1.0 if ctl.b1 else 0.0) + (1.0 if ctl.b2 else 0.0)
    row.screw_torque_Nm = T_tl
    row.noback_axial_mm = (x_s - x_g) * 1e3
    row.noback_upper_normal_N = N_u
    row.noback_lower_normal_N = N_l
    row.frozen = 1.0 if ctl.frozen else 0.0
    row.speed_discrepancy_rpm = abs(ctl.wf_rvdt - ctl.wf_mot) * 60.0 / (2.0 * math.pi)
    row.screw_axial_mm = x_s * 1e3
    row.speed_ref_mm_s = ctl.v_f * 1e3   # the shaped reference the speed loop follows


# ==================================================================== the kernel
# error_model="numpy": a float division by zero gives inf/NaN (which the divergence guards report,
# naming the state) instead of a ZeroDivisionError check on every division; this buys back the cost
# of reading the parameter record in the loop (tools/bench_sim.py section 1b).
def run_kernel(p, x0, cmd, load, faults, n_steps, log, events, summary):
    """Integrate ``n_steps`` fixed steps from state ``x0``.

    ``p`` is a parameter record (model.layout.PARAMETER_DTYPE), ``x0`` a state record (STATE_DTYPE).
    ``cmd`` (trim speed command, m/s) and ``load`` (F_L, N, tensile positive) are sampled every
    ``dt_ctrl``; ``faults`` rows are (kind, time_s, a, b, c). Writes the time series into ``log``
    (CHANNEL_DTYPE rows, one every ``run.log_every`` steps), switching events into ``events`` and
    run-wide figures into ``summary`` (SUMMARY_DTYPE). Returns 0, or 1 if the run diverged
    (``summary`` then holds the time and the code of the offending state). ``x0`` is not changed.
    """
    state = np.array([x0], dtype=STATE_DTYPE)[0]  # run_chunk leaves the final state in the record it is given
    ctl = np.zeros(1, CONTROLLER_DTYPE)[0]
    fx = np.zeros(1, FAULT_EFFECTS_DTYPE)[0]
    memo = np.zeros(1, MEMO_DTYPE)[0]
    active = np.zeros(faults.shape[0], dtype=np.bool_)
    return run_chunk(p, state, ctl, fx, active, memo, False, cmd, load, faults, 0, n_steps, True, log, events, summary)


@njit(cache=True, error_model="numpy")
def run_chunk(p, state, ctl, fx, active, memo, resume, cmd, load, faults, step0, n_steps, final, log, events, summary):
    """The same integration in pieces: steps ``step0 .. step0 + n_steps - 1`` (global step numbers).

    The run's whole state lives in the records it is given and is left there for the next call:
    ``state`` (STATE_DTYPE), ``ctl`` (CONTROLLER_DTYPE), ``fx`` (FAULT_EFFECTS_DTYPE), ``active`` (one
    flag per fault), ``memo`` (MEMO_DTYPE). ``resume`` False starts a run from ``state``, as
    run_kernel does; True continues one. ``final`` also evaluates and logs step ``step0 + n_steps``
    (run_kernel's last, observation-only step) without integrating past it. ``cmd`` and ``load`` hold
    the samples from the EMCU tick of ``step0`` on. Same equations in the same order: a run in chunks
    is the whole run bit for bit (the co-simulation slave of verification/model_under_test steps it so).
    """
    dt = p.run.dt
    log_every = int(p.run.log_every)
    ctrl_every = int(p.derived.ctrl_every)
    i_g = p.gearbox.i
    T_block = p.noback.T_block
    clearance = p.noback.clearance

    # ---------------------------------------------------------------- state
    th_m = state.th_m; w_m = state.w_m; phi = state.phi; th_s = state.th_s; w_s = state.w_s
    th_u = state.th_u; w_u = state.w_u; th_l = state.th_l; w_l = state.w_l
    ref_u = state.ref_u; ref_l = state.ref_l
    x_s = state.x_s; v_s = state.v_s; x_g = state.x_g; v_g = state.v_g; x_n = state.x_n; v_n = state.v_n
    d_b = state.d_b; v_b = state.v_b; cur = state.cur
    F_du = state.F_du; F_dl = state.F_dl; F_ru = state.F_ru; F_rl = state.F_rl; F_br = state.F_br
    if resume:
        st_du = memo.st_du; st_dl = memo.st_dl; st_ru = memo.st_ru; st_rl = memo.st_rl; st_br = memo.st_br
        tl_stuck = memo.tl_stuck
        x_n0 = memo.x_n0
        blk_u = memo.blk_u; blk_l = memo.blk_l
        first_step = memo.first_step
    else:
        st_du = True; st_dl = True; st_ru = True; st_rl = True; st_br = True; tl_stuck = True
        x_n0 = x_n

        ctl.v_cmd = cmd[0]; ctl.F_L = load[0]; ctl.v_f = cmd[0]; ctl.v_r = cmd[0]
        ctl.wf_rvdt = w_s; ctl.wf_mot = w_m / i_g
        ctl.t_cmd_brake = -1.0
        ctl.t_cmd_brake2 = -1.0
        ctl.b1 = p.run.brakes_initial > 0.5; ctl.b2 = ctl.b1
        fx.k_stop = p.ths.k_stop
        active[:] = False

        blk_u = False; blk_l = False
        first_step = True
        summary.brake1_time = 0.0 if ctl.b1 else -1.0
        summary.brake2_time = 0.0 if ctl.b2 else -1.0
        summary.det_time = -1.0
        summary.x_freeze = math.nan
    n_log = log.shape[0]
    i_log = 0
    status = 0
    k0 = step0 // ctrl_every
    step_end = step0 + n_steps

    for step in range(step0, step_end + 1):
        if step == step_end and not final:
            break
        t = step * dt
        # ------------------------------------------------------------ EMCU tick
        if step % ctrl_every == 0:
            emcu_tick(p, ctl, fx, active, faults, cmd, load, step // ctrl_every - k0, t, th_m, w_m, th_s, w_s, x_s, x_n,
                      cur, events, summary)

        # ------------------------------------------------------------ forces (Fig. 2, motor to THS)
        cur, T_em = motor_electrical(p, ctl, cur, w_m)
        T_tl, phidot, T_mot = gear_train(p, th_m, w_m, th_s, w_s, phi, tl_stuck)
        tl_stuck = phidot == 0.0
        F_lp, N_u, N_l, lp_contact, F_tb, tb_closed, F_att, att_closed = axial_paths(p, fx, x_s, v_s, x_g, v_g)
        d_b, v_b, F_bs, F_nb, F_snt, c_snf, e_rn, F_rn, rn_closed = screw_nut(p, fx, th_s, w_s, x_s, v_s, x_n, v_n,
                                                                             d_b, v_b)
        # No-back (eq. 8-10): friction disks, freewheel friction, pawls.
        F_du, st_du, T_du = disk_friction(p, F_du, st_du, w_s - w_u, N_u)
        F_dl, st_dl, T_dl = disk_friction(p, F_dl, st_dl, w_s - w_l, N_l)
        F_ru, st_ru, T_ru = freewheel_friction(p, F_ru, st_ru, w_u)
        F_rl, st_rl, T_rl = freewheel_friction(p, F_rl, st_rl, w_l)
        T_cu, ref_u = pawl_upper(th_u, w_u, ref_u, clearance, p.noback.k_p, p.noback.d_p)
        T_cl, ref_l = pawl_lower(th_l, w_l, ref_l, clearance, p.noback.k_p, p.noback.d_p)
        F_br, st_br, T_br, br_holding = power_off_brakes(p, ctl, F_br, st_br, w_m)
        F_stop, c_stop = jam_stop(p, fx, x_n, v_n)

        # ------------------------------------------------------------ observations (before the update)
        if step % log_every == 0 or first_step:
            blk_u, blk_l = ratchet_observation(T_cu, T_cl, T_block, blk_u, blk_l, first_step, events, summary, t)
        if step % log_every == 0 or (final and step == step_end):  # a chunk's last row: the slave's outputs
            if i_log < n_log:
                write_row(log[i_log], ctl, t, v_n, cur, w_m, w_s, x_n, x_n0, x_s, e_rn, blk_u, blk_l, T_du, T_dl,
                          T_em, phi, F_lp, F_tb, F_rn, T_tl, x_g, N_u, N_l)
                i_log += 1
            # Divergence guards: an error naming the state, never a verdict.
            code = diverged(w_m, x_n, x_n0, cur, w_s, x_s, w_l, w_u)
            if code != 0:
                summary.fail_time = t
                summary.fail_code = code
                status = 1
                break
        first_step = False
        if step == step_end:
            break
        run_wide_figures(summary, ctl, cur, T_em, T_tl, phidot, dt, F_tb, F_rn, F_lp, st_br, w_m, x_n)
        # Torque of the ball contacts on the screw (eq. 3 projection of the normal force): the thread load
        # of the ball screw, whose thrust goes into the load path. It differs from the limiter output by the
        # screw's inertia (it adds when the nut stops at once), the screw-nut friction and the no-back drag.
        if abs(F_bs * p.derived.a_th) > summary.peak_T_bs:
            summary.peak_T_bs = abs(F_bs * p.derived.a_th)

        # ------------------------------------------------------------ velocity update, body by body
        c_lp = load_path_damping(p, lp_contact, N_u, N_l)
        w_m = motor_shaft(p, w_m, T_em, T_mot, T_br, tl_stuck, br_holding)
        w_s = screw_rotation(p, w_s, T_tl, F_bs, T_du, T_dl, F_snt, F_rn, tl_stuck, st_du, st_dl, c_snf, rn_closed)
        w_u = ratchet_wheel(p, w_u, T_du, T_ru, T_cu, st_du, st_ru)
        w_l = ratchet_wheel(p, w_l, T_dl, T_rl, T_cl, st_dl, st_rl)
        v_s = screw_axial(p, v_s, F_lp, F_bs, F_snt, F_tb, F_rn, c_lp, tb_closed, rn_closed, c_snf)
        v_g = upper_gimbal(p, v_g, F_lp, F_att, c_lp, att_closed)
        v_n = nut_and_ths(p, v_n, F_nb, F_snt, F_rn, ctl.F_L, F_stop, c_stop, rn_closed, c_snf)

        # Resting wheels and unloaded bristles decay geometrically under the implicit damping:
        # flush them to zero before they reach the (slow) subnormal range.
        w_u = _ftz(w_u); w_l = _ftz(w_l); F_ru = _ftz(F_ru); F_rl = _ftz(F_rl)
        F_du = _ftz(F_du); F_dl = _ftz(F_dl); F_br = _ftz(F_br); w_m = _ftz(w_m); w_s = _ftz(w_s)

        # ------------------------------------------------------------ position update
        th_m += dt * w_m
        phi += dt * phidot
        th_s += dt * w_s
        th_u += dt * w_u
        th_l += dt * w_l
        x_s += dt * v_s
        x_g += dt * v_g
        x_n += dt * v_n

    summary.status = status
    summary.frozen = 1.0 if (ctl.frozen and ctl.b1 and ctl.b2) else 0.0
    summary.steps = step
    # ---------------------------------------------------------------- left for the next chunk
    state.th_m = th_m; state.w_m = w_m; state.phi = phi; state.th_s = th_s; state.w_s = w_s
    state.th_u = th_u; state.w_u = w_u; state.th_l = th_l; state.w_l = w_l
    state.ref_u = ref_u; state.ref_l = ref_l
    state.x_s = x_s; state.v_s = v_s; state.x_g = x_g; state.v_g = v_g; state.x_n = x_n; state.v_n = v_n
    state.d_b = d_b; state.v_b = v_b; state.cur = cur
    state.F_du = F_du; state.F_dl = F_dl; state.F_ru = F_ru; state.F_rl = F_rl; state.F_br = F_br
    memo.st_du = st_du; memo.st_dl = st_dl; memo.st_ru = st_ru; memo.st_rl = st_rl; memo.st_br = st_br
    memo.tl_stuck = tl_stuck
    memo.x_n0 = x_n0
    memo.blk_u = blk_u; memo.blk_l = blk_l
    memo.first_step = first_step
    return status
