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
    C_F_L, C_F_prim, C_F_sec, C_N_l, C_N_u, C_T_dl, C_T_du, C_T_em, C_T_tl, C_blk_l, C_blk_u, C_brakes,
    C_cur_paper, C_disc_rpm, C_frozen, C_lvdt_rn_mm, C_lvdt_tb_mm, C_phi_deg, C_t, C_v_cmd, C_v_trim,
    C_w_m_rpm, C_w_s_rpm, C_x_n_mm, C_x_rel_mm, C_x_s_mm, E_BRAKE1, E_BRAKE2, E_DETECTED, E_FAULT,
    E_LOWER_BLOCKED, E_LOWER_FREE, E_UPPER_BLOCKED, E_UPPER_FREE, F_EXTERNAL_JAM, F_INTERNAL_JAM,
    F_LOAD_PATH, K_F_p, K_I_max, K_J_M, K_J_rw, K_J_s, K_Ki_i, K_Ki_w, K_Kp_i, K_Kp_w, K_L_s, K_R_e,
    K_R_s, K_T_block, K_T_pob, K_T_rw, K_T_tl, K_U_dc, K_alpha, K_b_pb, K_b_rn, K_b_sn, K_b_tb, K_beta,
    K_brakes_initial, K_clearance, K_d_att, K_d_g, K_d_p, K_d_ds, K_d_pb, K_d_sec, K_d_sn, K_d_stop, K_drive_on,
    K_dt, K_dt_ctrl, K_eta, K_f_c, K_fv_tot, K_half_backlash_g, K_i_g, K_jam_a_thr, K_jam_t_thr, K_jam_w_thr,
    K_k_att, K_k_br, K_k_disk, K_k_ds, K_k_e, K_k_g, K_k_p, K_k_pl, K_k_pu, K_k_sec, K_k_sn, K_v_sn_band, K_k_stop,
    K_k_t, K_lead, K_log_every, K_lvdt_t_thr, K_lvdt_thr, K_m_b, K_m_hs, K_m_st, K_m_ug, K_monitors_on,
    K_mu_c, K_mu_s, K_a_cmd, K_tau_cmd, K_tau_f, K_t_eng1, K_t_eng2, K_w_st, MAX_EVENTS, N_CHANNELS, S_brake1_time,
    S_brake2_time, S_det_time, S_fail_code, S_fail_time, S_frozen, S_max_disc, S_max_lvdt, S_monitor,
    S_n_events, S_overflow, S_peak_F_prim, S_peak_F_sec, S_peak_T_em, S_peak_T_tl, S_peak_cur,
    S_post_freeze_drift, S_slip_total, S_status, S_steps, S_x_detect, S_x_freeze, X_F_br, X_F_dl, X_F_du, X_F_rl,
    X_F_ru, X_cur, X_d_b, X_phi, X_ref_l, X_ref_u, X_th_l, X_th_m, X_th_s, X_th_u, X_v_b, X_v_g,
    X_v_n, X_v_s, X_w_l, X_w_m, X_w_s, X_w_u, X_x_g, X_x_n, X_x_s,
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
    n = int(summary[S_n_events])
    if n < MAX_EVENTS:
        events[n, 0] = t
        events[n, 1] = code
        events[n, 2] = value
        summary[S_n_events] = n + 1
    else:
        summary[S_overflow] = 1.0


@njit(cache=True)
def run_kernel(p, x0, cmd, load, faults, n_steps, log, events, summary):
    """Integrate ``n_steps`` fixed steps from state ``x0``.

    ``cmd`` (trim speed command, m/s) and ``load`` (F_L, N, tensile positive) are sampled every
    ``dt_ctrl``; ``faults`` rows are (kind, time_s, a, b, c). Writes the time series into ``log``
    (one row every ``log_every`` steps, columns of model.layout.CHANNELS), switching events into
    ``events`` and run-wide figures into ``summary``. Returns 0, or 1 if the run diverged
    (``summary`` then holds the time and the code of the offending state).
    """
    # ---------------------------------------------------------------- parameters (SI)
    J_M = p[K_J_M]; fv = p[K_fv_tot]; k_t = p[K_k_t]; k_e = p[K_k_e]; R_s = p[K_R_s]; L_s = p[K_L_s]
    U_dc = p[K_U_dc]; I_max = p[K_I_max]
    T_pob = p[K_T_pob]; k_br = p[K_k_br]; t_eng1 = p[K_t_eng1]; t_eng2 = p[K_t_eng2]
    i_g = p[K_i_g]; k_g = p[K_k_g]; d_g = p[K_d_g]; eta = p[K_eta]; T_tl = p[K_T_tl]; hb_g = p[K_half_backlash_g]
    F_p = p[K_F_p]; J_rw = p[K_J_rw]; T_rw = p[K_T_rw]; k_p = p[K_k_p]; d_p = p[K_d_p]; w_st = p[K_w_st]
    mu_s = p[K_mu_s]; mu_c = p[K_mu_c]; clearance = p[K_clearance]; T_block = p[K_T_block]; k_disk = p[K_k_disk]
    lead = p[K_lead]; R_e = p[K_R_e]; f_c = p[K_f_c]; alpha = p[K_alpha]; beta = p[K_beta]; m_b = p[K_m_b]
    J_s = p[K_J_s]; k_sn = p[K_k_sn]; d_sn = p[K_d_sn]; b_sn = p[K_b_sn]; v_sn_band = p[K_v_sn_band]
    k_ds = p[K_k_ds]; d_ds = p[K_d_ds]; d_pb = p[K_d_pb]; k_pu = p[K_k_pu]; k_pl = p[K_k_pl]; b_pb = p[K_b_pb]
    b_rn = p[K_b_rn]; b_tb = p[K_b_tb]; m_st = p[K_m_st]; m_ug = p[K_m_ug]; k_att = p[K_k_att]
    d_att = p[K_d_att]; k_sec = p[K_k_sec]; d_sec = p[K_d_sec]
    m_hs = p[K_m_hs]; k_stop = p[K_k_stop]; d_stop = p[K_d_stop]
    Kp_i = p[K_Kp_i]; Ki_i = p[K_Ki_i]; Kp_w = p[K_Kp_w]; Ki_w = p[K_Ki_w]; tau_cmd = p[K_tau_cmd]; a_cmd = p[K_a_cmd]
    dt_c = p[K_dt_ctrl]
    jam_w_thr = p[K_jam_w_thr]; jam_t_thr = p[K_jam_t_thr]; jam_a_thr = p[K_jam_a_thr]; lvdt_thr = p[K_lvdt_thr]
    lvdt_t_thr = p[K_lvdt_t_thr]; tau_f = p[K_tau_f]
    dt = p[K_dt]; log_every = int(p[K_log_every]); drive_on = p[K_drive_on] > 0.5
    monitors_on = p[K_monitors_on] > 0.5

    # Geometry of the screw-nut (eq. 3): normal projections of screw rotation / axial motion.
    sa = math.sin(alpha); ca = math.cos(alpha); sb = math.sin(beta)
    a_th = R_e * sa * sb
    a_x = ca * sb
    l2pi = lead / (2.0 * math.pi)
    ctrl_every = int(round(dt_c / dt))
    if ctrl_every < 1:
        ctrl_every = 1
    w_per_v = i_g / l2pi                 # motor rad/s per nut m/s
    # Bristle damping (critical on the light side of each contact).
    c_disk = 2.0 * math.sqrt(k_disk * J_rw)
    c_br = 2.0 * math.sqrt(k_br * J_M)
    v_sn = v_sn_band                     # m/s, sliding-speed band of the screw-nut friction

    # ---------------------------------------------------------------- state
    th_m = x0[X_th_m]; w_m = x0[X_w_m]; phi = x0[X_phi]; th_s = x0[X_th_s]; w_s = x0[X_w_s]
    th_u = x0[X_th_u]; w_u = x0[X_w_u]; th_l = x0[X_th_l]; w_l = x0[X_w_l]
    ref_u = x0[X_ref_u]; ref_l = x0[X_ref_l]
    x_s = x0[X_x_s]; v_s = x0[X_v_s]; x_g = x0[X_x_g]; v_g = x0[X_v_g]; x_n = x0[X_x_n]; v_n = x0[X_v_n]
    d_b = x0[X_d_b]; v_b = x0[X_v_b]; cur = x0[X_cur]
    F_du = x0[X_F_du]; F_dl = x0[X_F_dl]; F_ru = x0[X_F_ru]; F_rl = x0[X_F_rl]; F_br = x0[X_F_br]
    st_du = True; st_dl = True; st_ru = True; st_rl = True; st_br = True
    x_n0 = x_n

    # EMCU
    u = 0.0; i_int = 0.0; w_int = 0.0; v_f = cmd[0]; v_r = cmd[0]; i_ref = 0.0
    wf_rvdt = w_s; wf_mot = w_m / i_g; jam_timer = 0.0; lp_timer = 0.0
    detected = False; t_cmd_brake = -1.0
    b1 = p[K_brakes_initial] > 0.5; b2 = b1
    frozen = False
    v_cmd = cmd[0]; F_L = load[0]

    # Faults
    n_faults = faults.shape[0]
    active = np.zeros(n_faults, dtype=np.bool_)
    jam_ext = False; x_lock = 0.0; wall = 0; k_stop_eff = k_stop
    f_extra = 0.0; F_extra = 0.0; att_gap = 0.0

    blk_u = False; blk_l = False
    first_step = True
    n_log = log.shape[0]
    i_log = 0
    summary[S_brake1_time] = 0.0 if b1 else -1.0
    summary[S_brake2_time] = 0.0 if b2 else -1.0
    summary[S_det_time] = -1.0
    summary[S_x_freeze] = math.nan
    status = 0

    for step in range(n_steps + 1):
        t = step * dt
        # ------------------------------------------------------------ EMCU tick
        if step % ctrl_every == 0:
            k = step // ctrl_every
            if k >= cmd.shape[0]:
                k = cmd.shape[0] - 1
            v_cmd = cmd[k]
            F_L = load[k]
            for j in range(n_faults):
                if (not active[j]) and t >= faults[j, 1]:
                    active[j] = True
                    kind = int(faults[j, 0])
                    if kind == F_EXTERNAL_JAM:
                        jam_ext = True
                        if math.isnan(faults[j, 2]):
                            x_lock = x_n; wall = 0
                        else:
                            x_lock = faults[j, 2]
                            wall = 1 if x_lock >= x_n else -1
                        if not math.isnan(faults[j, 3]):
                            k_stop_eff = faults[j, 3]
                    elif kind == F_INTERNAL_JAM:
                        f_extra += faults[j, 2]
                        F_extra += faults[j, 3]
                    elif kind == F_LOAD_PATH:
                        att_gap = faults[j, 2]
                    _event(events, summary, t, E_FAULT, j)
            # Monitors (section 3.4): jam = RVDT vs motor speed; load path = LVDT clearance variation.
            a_f = dt_c / (tau_f + dt_c)
            wf_rvdt += a_f * (w_s - wf_rvdt)
            wf_mot += a_f * (w_m / i_g - wf_mot)
            disc = abs(wf_rvdt - wf_mot)
            e_rn_now = x_n - x_s - th_s * l2pi
            lvdt = max(abs(x_s), abs(e_rn_now))
            if not frozen:
                if disc > summary[S_max_disc]:
                    summary[S_max_disc] = disc
                if lvdt > summary[S_max_lvdt]:
                    summary[S_max_lvdt] = lvdt
            if monitors_on and not detected:
                jam_timer = jam_timer + dt_c if disc > jam_w_thr else 0.0
                lp_timer = lp_timer + dt_c if lvdt > lvdt_thr else 0.0
                mon = 0
                # Jam: the speed discrepancy held for jam_t_thr (section 3.4), or the position
                # discrepancy of the same two sensors beyond jam_a_thr (a slow, sustained slip).
                if jam_timer >= jam_t_thr or abs(th_m / i_g - th_s) > jam_a_thr:
                    mon = 1
                elif lp_timer >= lvdt_t_thr:
                    mon = 2
                if mon > 0:
                    detected = True
                    frozen = True
                    summary[S_det_time] = t
                    summary[S_x_detect] = x_n
                    summary[S_monitor] = mon
                    t_cmd_brake = t
                    _event(events, summary, t, E_DETECTED, mon)
            # Both POBs engage together when either is commanded (section 2).
            if t_cmd_brake >= 0.0:
                if (not b1) and t >= t_cmd_brake + t_eng1:
                    b1 = True
                    summary[S_brake1_time] = t
                    _event(events, summary, t, E_BRAKE1, 1.0)
                if (not b2) and t >= t_cmd_brake + t_eng2:
                    b2 = True
                    summary[S_brake2_time] = t
                    _event(events, summary, t, E_BRAKE2, 1.0)
            # Speed loop (motor speed) and current loop.
            if drive_on and not frozen:
                # Command shaping: acceleration limit a_cmd (nut side), then first-order filter tau_cmd.
                dv = v_cmd - v_r
                if a_cmd > 0.0:
                    lim = a_cmd * dt_c
                    if dv > lim:
                        dv = lim
                    elif dv < -lim:
                        dv = -lim
                v_r += dv
                if tau_cmd > 0.0:
                    v_f += (1.0 - math.exp(-dt_c / tau_cmd)) * (v_r - v_f)
                else:
                    v_f = v_r
                w_ref = v_f * w_per_v
                i_ref, w_int = pi_step(w_ref - w_m, w_int, Kp_w, Ki_w, dt_c, -I_max, I_max)
                u, i_int = pi_step(i_ref - cur, i_int, Kp_i, Ki_i, dt_c, -U_dc, U_dc)
            else:
                u = 0.0; i_int = 0.0; w_int = 0.0; i_ref = 0.0

        # ------------------------------------------------------------ motor electrical
        if drive_on and not frozen:
            cur = current_step(cur, u, w_m, R_s, L_s, k_e, dt)
        else:
            cur = 0.0                       # inverter off: no phase current
        T_em = k_t * cur

        # ------------------------------------------------------------ gearbox + torque limiter
        delta = th_m / i_g - (th_s + phi)
        rate = w_m / i_g - w_s
        T_tl_out, phidot = mesh_and_limiter(delta, rate, hb_g, k_g, d_g, T_tl)
        T_mot = motor_side_torque(T_tl_out, w_m, i_g, eta)
        tl_stuck = phidot == 0.0

        # ------------------------------------------------------------ load paths (eq. 7)
        x_rel = x_s - x_g
        v_rel = v_s - v_g
        F_lp, N_u, N_l, C_u, C_l = load_path_forces(x_rel, v_rel, F_p, k_ds, d_ds, k_pu, k_pl, b_pb, d_pb)
        F_tb, tb_closed = backlash_contact(x_s, v_s, b_tb, k_sec, d_sec)
        if att_gap > 0.0:
            F_att, att_closed = backlash_contact(x_g, v_g, att_gap, k_att, d_att)
        else:
            F_att = k_att * x_g + d_att * v_g
            att_closed = True

        # ------------------------------------------------------------ ball screw-nut (eq. 1-6)
        ds = a_th * th_s + a_x * x_s
        vds = a_th * w_s + a_x * v_s
        dn = a_x * x_n
        vdn = a_x * v_n
        d_b, v_b, F_bs, F_nb = ball_step(d_b, v_b, ds, vds, dn, vdn, m_b, k_sn, d_sn, b_sn, dt)
        # Friction along the helix (eq. 5) with the sliding speed of eq. (4).
        v_t = R_e * ca * w_s + sa * (v_n - v_s)
        # Rolling balls do not stick: Coulomb friction regularised over a sliding-speed band v_sn
        # (its slope is taken implicitly below, so the band can be narrow).
        n_ball = 0.5 * (abs(F_bs) + abs(F_nb))
        lim_sn = (f_c + f_extra) * n_ball + F_extra
        th_sn = math.tanh(v_t / v_sn)
        F_snt = lim_sn * th_sn
        c_snf = lim_sn * (1.0 - th_sn * th_sn) / v_sn
        # Secondary (ACME) nut behind clearance b_rn.
        e_rn = x_n - x_s - th_s * l2pi
        de_rn = v_n - v_s - w_s * l2pi
        F_rn, rn_closed = backlash_contact(e_rn, de_rn, b_rn, k_sec, d_sec)

        # ------------------------------------------------------------ no-back (eq. 8-10)
        v_du = w_s - w_u
        F_du, st_du = elastoplastic(F_du, st_du, v_du, k_disk, dt, mu_s * N_u, stribeck(v_du, N_u, mu_s, mu_c, w_st))
        T_du = F_du + c_disk * v_du if st_du else F_du
        v_dl = w_s - w_l
        F_dl, st_dl = elastoplastic(F_dl, st_dl, v_dl, k_disk, dt, mu_s * N_l, stribeck(v_dl, N_l, mu_s, mu_c, w_st))
        T_dl = F_dl + c_disk * v_dl if st_dl else F_dl
        F_ru, st_ru = elastoplastic(F_ru, st_ru, w_u, k_disk, dt, T_rw, T_rw)
        T_ru = F_ru + c_disk * w_u if st_ru else F_ru
        F_rl, st_rl = elastoplastic(F_rl, st_rl, w_l, k_disk, dt, T_rw, T_rw)
        T_rl = F_rl + c_disk * w_l if st_rl else F_rl
        T_cu, ref_u = pawl_upper(th_u, w_u, ref_u, clearance, k_p, d_p)
        T_cl, ref_l = pawl_lower(th_l, w_l, ref_l, clearance, k_p, d_p)

        # ------------------------------------------------------------ power-off brakes
        lim_br = T_pob * ((1.0 if b1 else 0.0) + (1.0 if b2 else 0.0))
        F_br, st_br = elastoplastic(F_br, st_br, w_m, k_br, dt, lim_br, lim_br)
        T_br = F_br + c_br * w_m if (st_br and lim_br > 0.0) else F_br

        # ------------------------------------------------------------ external jam stop
        F_stop = 0.0
        c_stop = 0.0
        if jam_ext:
            e_stop = x_n - x_lock
            if wall == 0 or e_stop * wall > 0.0:
                F_stop = -(k_stop_eff * e_stop + d_stop * v_n)
                c_stop = d_stop

        # ------------------------------------------------------------ observations (before the update)
        if step % log_every == 0 or first_step:
            new_blk_u = abs(T_cu) > T_block
            new_blk_l = abs(T_cl) > T_block
            if first_step:
                blk_u = new_blk_u; blk_l = new_blk_l
            else:
                if new_blk_u != blk_u:
                    _event(events, summary, t, E_UPPER_BLOCKED if new_blk_u else E_UPPER_FREE, 0.0)
                    blk_u = new_blk_u
                if new_blk_l != blk_l:
                    _event(events, summary, t, E_LOWER_BLOCKED if new_blk_l else E_LOWER_FREE, 0.0)
                    blk_l = new_blk_l
        if step % log_every == 0:
            if i_log < n_log:
                row = log[i_log]
                row[C_t] = t
                row[C_v_cmd] = v_cmd * 1e3
                row[C_v_trim] = v_n * 1e3
                row[C_F_L] = F_L
                row[C_cur_paper] = -cur          # paper sign: positive current drives trim downward
                row[C_w_m_rpm] = w_m * 60.0 / (2.0 * math.pi)
                row[C_w_s_rpm] = w_s * 60.0 / (2.0 * math.pi)
                row[C_x_n_mm] = (x_n - x_n0) * 1e3
                row[C_lvdt_tb_mm] = x_s * 1e3
                row[C_lvdt_rn_mm] = e_rn * 1e3
                row[C_blk_u] = 1.0 if blk_u else 0.0
                row[C_blk_l] = 1.0 if blk_l else 0.0
                row[C_T_du] = T_du
                row[C_T_dl] = T_dl
                row[C_T_em] = T_em
                row[C_phi_deg] = phi * 180.0 / math.pi
                row[C_F_prim] = F_lp
                row[C_F_sec] = -F_tb + F_rn
                row[C_brakes] = (1.0 if b1 else 0.0) + (1.0 if b2 else 0.0)
                row[C_T_tl] = T_tl_out
                row[C_x_rel_mm] = x_rel * 1e3
                row[C_N_u] = N_u
                row[C_N_l] = N_l
                row[C_frozen] = 1.0 if frozen else 0.0
                row[C_disc_rpm] = abs(wf_rvdt - wf_mot) * 60.0 / (2.0 * math.pi)
                row[C_x_s_mm] = x_s * 1e3
                i_log += 1
            # Divergence guards: an error naming the state, never a verdict.
            code = 0
            if not (math.isfinite(w_m) and abs(w_m) < MAX_MOTOR_SPEED):
                code = 1
            elif not (math.isfinite(x_n) and abs(x_n - x_n0) < MAX_TRAVEL):
                code = 2
            elif not (math.isfinite(cur) and abs(cur) < MAX_CURRENT):
                code = 3
            elif not (math.isfinite(w_s) and math.isfinite(x_s) and math.isfinite(w_l) and math.isfinite(w_u)):
                code = 4
            if code != 0:
                summary[S_fail_time] = t
                summary[S_fail_code] = code
                status = 1
                break
        first_step = False
        if step == n_steps:
            break

        # ------------------------------------------------------------ run-wide figures
        if abs(cur) > summary[S_peak_cur]:
            summary[S_peak_cur] = abs(cur)
        if abs(T_em) > summary[S_peak_T_em]:
            summary[S_peak_T_em] = abs(T_em)
        if abs(T_tl_out) > summary[S_peak_T_tl]:
            summary[S_peak_T_tl] = abs(T_tl_out)
        summary[S_slip_total] += abs(phidot) * dt
        f_sec = abs(F_tb) + abs(F_rn)
        if f_sec > summary[S_peak_F_sec]:
            summary[S_peak_F_sec] = f_sec
        if abs(F_lp) > summary[S_peak_F_prim]:
            summary[S_peak_F_prim] = abs(F_lp)
        # Frozen = both POBs engaged and holding the stopped drive; drift is measured from there.
        if b1 and b2 and t_cmd_brake >= 0.0 and ((st_br and abs(w_m) < 0.5) or not math.isnan(summary[S_x_freeze])):
            if math.isnan(summary[S_x_freeze]):
                summary[S_x_freeze] = x_n
            drift = abs(x_n - summary[S_x_freeze])
            if drift > summary[S_post_freeze_drift]:
                summary[S_post_freeze_drift] = drift

        # ------------------------------------------------------------ velocity update (implicit own damping)
        # Motor shaft: electromagnetic torque, viscous loss of both rotors, mesh, brakes.
        c_m = fv + (d_g / (i_g * i_g) if tl_stuck else 0.0) + (c_br if (st_br and lim_br > 0.0) else 0.0)
        f_m = T_em - fv * w_m - T_mot - T_br
        w_m += dt * f_m / (J_M + dt * c_m)
        # Screw rotation: torque limiter output, ball contact, disks, screw-nut friction, secondary nut.
        c_s = (d_g if tl_stuck else 0.0) + d_sn * a_th * a_th + (c_disk if st_du else 0.0) \
            + (c_disk if st_dl else 0.0) + c_snf * (R_e * ca) ** 2 \
            + (d_sec * l2pi * l2pi if rn_closed else 0.0)
        f_s = T_tl_out + F_bs * a_th - T_du - T_dl - F_snt * R_e * ca + F_rn * l2pi
        w_s += dt * f_s / (J_s + dt * c_s)
        # Ratchet wheels: disk drive, freewheel friction T_rw, pawl contact.
        c_u = (c_disk if st_du else 0.0) + (c_disk if st_ru else 0.0) + (d_p if T_cu != 0.0 else 0.0)
        w_u += dt * (T_du - T_ru + T_cu) / (J_rw + dt * c_u)
        c_l = (c_disk if st_dl else 0.0) + (c_disk if st_rl else 0.0) + (d_p if T_cl != 0.0 else 0.0)
        w_l += dt * (T_dl - T_rl + T_cl) / (J_rw + dt * c_l)
        # Screw axial (screw + tie bar, m_st): no-back load path, ball contact, friction, secondary paths.
        c_x = (d_pb if (C_u > 0.0 or C_l > 0.0) else 0.0) + d_ds * ((1.0 if N_u > 0.0 else 0.0) + (1.0 if N_l > 0.0 else 0.0)) + d_sn * a_x * a_x \
            + (d_sec if tb_closed else 0.0) + (d_sec if rn_closed else 0.0) + c_snf * sa * sa
        f_x = F_lp + F_bs * a_x + F_snt * sa - F_tb + F_rn
        v_s += dt * f_x / (m_st + dt * c_x)
        # Upper gimbal: load path reaction, attachment to the airframe.
        c_g = (d_pb if (C_u > 0.0 or C_l > 0.0) else 0.0) + d_ds * ((1.0 if N_u > 0.0 else 0.0) + (1.0 if N_l > 0.0 else 0.0)) + (d_att if att_closed else 0.0)
        v_g += dt * (-F_lp - F_att) / (m_ug + dt * c_g)
        # Nut + THS (m_hs at the nut): ball contact, friction, secondary nut, load, jam stop.
        c_n = d_sn * a_x * a_x + (d_sec if rn_closed else 0.0) + c_stop + c_snf * sa * sa
        f_n = -F_nb * a_x - F_snt * sa - F_rn - F_L + F_stop
        v_n += dt * f_n / (m_hs + dt * c_n)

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

    summary[S_status] = status
    summary[S_frozen] = 1.0 if (frozen and b1 and b2) else 0.0
    summary[S_steps] = step
    return status
