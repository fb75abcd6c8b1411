"""The drive train's mechanics step with every spring and damper implicit (issue 14, model/adaptive.py).

The fixed kernel (model/drivetrain.py) takes every force from the state at the step's start and only each
body's *own* damping implicitly; its springs are explicit, so its step is bound by the stiffest lightly
damped mode (the upper gimbal on its attachment, 4080 rad/s) and, long before that, by the accuracy of the
stiff contacts it couples explicitly (model/adaptive.py's explicit steps were set by the ball-screw
deflection's error, 40-65 us). This step is the linearly implicit (Rosenbrock-Euler) step of the same
equations in the discrete mode the step starts in:

    (M - h G) dv = h F,    G = h dF/dq + dF/dv,    F = the forces at the start (+ h dF/dq v),
    q+ = q + h (v + dv)

over the eight bodies of Fig. 2 (motor shaft, screw rotation, the two ratchet wheels, screw axial, upper
gimbal, nut/THS, the recirculating balls of eq. 2). Within a mode every force element of the model is affine
in positions and speeds (the mesh, eq. 1's ball contacts, eq. 7's load path, the secondary paths, the pawls of
eq. 8-9, the jam stop; a stuck friction contact is a bristle, F+ = F + k h v_rel+), so G is their exact
Jacobian and the step is exact for the linear spring-damper network up to its first-order time discretisation.
Taken at the step's start, as in the kernel: the sliding friction's level (eq. 10's Stribeck disks, the
freewheels, the POBs), the torque limiter's stick-slip decision (massless hub, model/components/gearbox.py)
and the pawls' ratcheting. Taken implicitly beyond the kernel: the screw-nut friction's regularised slope (as
the kernel's own-damping does) and its Coulomb level's dependence on the ball loads (below); while the limiter
slips, the mesh deflection's relaxation to T_tl / k_g (backward Euler: the start's slip rate set the jam's
steps); the Stribeck slope dT/dv of a disk sliding on a wheel its pawl holds (its low slip speeds at a
reversal set the steps otherwise; on a free wheel the negative slope would take the wheel's row negative, so
it stays explicit there); and a sliding disk's dependence on its normal load (eq. 7 via Fig. 6, a function of
the screw-gimbal deflection), so its level follows a load ramp within the step (held at the step's start it
set 5.1's steps; it couples the screw and wheel rows to the axial and gimbal columns, so the gimbal is
eliminated first). The screw-nut friction's dependence on the ball loads was tried the same way (stamped into
the hub) in session 16 and made the jam's lower freewheel toggle (18 000 switch rejections); since a
freewheel's stick-slip is not located (model/adaptive.py) it is implicit too (session 18): the level follows
the ball loads within the step, as the disks' follows their normal loads.

The screw rotation, the screw axial motion, the nut and the balls are coupled all to all (the hub: a dense
4x4 block); the motor, the wheels and the gimbal are leaves eliminated onto it first (the motor and the
gimbal touch one hub body each, a wheel the screw and, through its disk's normal load, the axial motion
and the gimbal; the gimbal goes first); 0.28 us a step. The efficiency's sliding mode at w_m = 0
(model/adaptive.py) is found by solving with the other power-flow branch when the start's would end the
step in it.

``implicit_step`` reports the same mode bits (the power-flow bit with the same T_FLOW_EPS), pawl torques and
run-wide figures as model/adaptive.py plant_step; ``state_mode`` the bits the state alone decides, for the
switch search at a step's end.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from thsa_verify.model.components.contact import backlash_contact
from thsa_verify.model.components.gearbox import mesh_and_limiter
from thsa_verify.model.components.load_path import load_path_forces
from thsa_verify.model.components.noback import pawl_lower, pawl_upper
from thsa_verify.model.drivetrain import (
    disk_friction, freewheel_friction, jam_stop, power_off_brakes, run_wide_figures, store_step,
)

# Bodies and their coordinates (STATE names). The screw rotation, the screw axial motion, the nut and the
# balls are coupled all to all (eq. 1-6: ball contacts, helix friction, secondary nut): the hub, solved as
# a dense 4 x 4 block; the motor shaft, the two ratchet wheels and the upper gimbal are leaves (mesh, disks,
# load path), eliminated onto it first (_solve).
HUB: tuple[tuple[str, str], ...] = (("th_s", "w_s"), ("x_s", "v_s"), ("x_n", "v_n"), ("d_b", "v_b"))
LEAVES: tuple[tuple[str, str], ...] = (("th_m", "w_m"), ("th_u", "w_u"), ("th_l", "w_l"), ("x_g", "v_g"))
SCREW, AXIAL, NUT, BALL = range(len(HUB))
N_HUB = len(HUB)

# The power-flow direction is reported as a mode (a switch to locate) only while the mesh carries more than
# this: below it the efficiency's jump of the motor-side torque, |T| (1/(i eta) - eta/i), is < 3e-8 N*m, and an
# idle mesh's round-off (1e-12 N*m, the motor at 1e-10 rpm on hold-tension-limit-load) would otherwise flip it
# at every step and have each flip located. The step itself still takes the branch of the sign.
T_FLOW_EPS = 1e-6   # N*m


@njit(cache=True, inline="always")
def _bit(flag, k):
    return (1 << k) if flag else 0


@njit(cache=True, inline="always")
def _hub_element(H, r, h, a, F, k, c, v):
    """Stamp a hub element acting as ``-a F`` (a restoring element of the coordinate ``a . q``, stiffness
    ``k`` and damping ``c`` positive): ``r -= h a (F + h k a.v)``, ``H += h (h k + c) a a^T``."""
    av = a[0] * v[0] + a[1] * v[1] + a[2] * v[2] + a[3] * v[3]
    f = h * (F + h * k * av)
    g = h * (h * k + c)
    for i in range(N_HUB):
        if a[i] != 0.0:
            r[i] -= a[i] * f
            if g != 0.0:
                for j in range(N_HUB):
                    H[i, j] += g * a[i] * a[j]


@njit(cache=True, inline="always")
def _hub_coupling(H, r, h, a, K, e0, e1, e2, e3, hk, g, v):
    """Stamp a force ``-a F`` whose level moves by ``K`` per unit change of an element force ``k e + c e'``
    (``e = (e0..e3) . q``; ``hk`` = h k, ``g`` = h k + c): ``r -= h a K hk e.v``, ``H += h K g a e^T``
    (not symmetric)."""
    ev = e0 * v[0] + e1 * v[1] + e2 * v[2] + e3 * v[3]
    f = h * K * hk * ev
    gg = h * K * g
    for i in range(N_HUB):
        if a[i] != 0.0:
            r[i] -= a[i] * f
            H[i, 0] += gg * a[i] * e0
            H[i, 1] += gg * a[i] * e1
            H[i, 2] += gg * a[i] * e2
            H[i, 3] += gg * a[i] * e3


@njit(cache=True, inline="always")
def _solve_hub(H, r, x):
    """x = H^-1 r for the 4 x 4 hub (Gaussian elimination without pivoting: the masses plus h G of passive
    elements is symmetric positive definite, for which that is stable; the disks' normal-load terms and the
    screw-nut friction's ball-load coupling (_hub_coupling), not symmetric, and a held wheel's negative
    Stribeck slope perturb it a little). H and r are overwritten."""
    for c in range(N_HUB):
        inv = 1.0 / H[c, c]
        for i in range(c + 1, N_HUB):
            f = H[i, c] * inv
            if f != 0.0:
                for j in range(c + 1, N_HUB):
                    H[i, j] -= f * H[c, j]
                r[i] -= f * r[c]
    for c in range(N_HUB - 1, -1, -1):
        acc = r[c]
        for j in range(c + 1, N_HUB):
            acc -= H[c, j] * x[j]
        x[c] = acc / H[c, c]


@njit(cache=True, inline="always")
def _solve(H, r, x, Am, Ams, Asm, rm, Au, Aus, Aua, Aug, ru, Al, Als, Ala, Alg, rl, Ag, Aga, rg, Asg, fixed_motor,
           w_m):
    """Eliminate the leaves onto the hub, solve it, back-substitute; returns (dw_m, dw_u, dw_l, dv_g).

    Leaf rows: motor ``Am dw_m + Ams dw_s = rm`` (``Asm dw_m`` in the screw row); wheel ``Au dw_u + Aus dw_s
    + Aua dv_s + Aug dv_g = ru`` (``Aus dw_u`` in the screw row: the disk is symmetric); gimbal ``Ag dv_g +
    Aga dv_s = rg`` (``Aga dv_g`` in the axial row, ``Asg dv_g`` in the screw row). The gimbal is
    eliminated first (its row has no other leaf), then the wheels, then the motor. With ``fixed_motor``
    the motor row is ``dw_m = -w_m``."""
    f = 1.0 / Ag
    H[AXIAL, AXIAL] -= Aga * Aga * f
    r[AXIAL] -= Aga * rg * f
    H[SCREW, AXIAL] -= Asg * Aga * f
    r[SCREW] -= Asg * rg * f
    Aua2 = Aua - Aug * Aga * f
    Ala2 = Ala - Alg * Aga * f
    ru2 = ru - Aug * rg * f
    rl2 = rl - Alg * rg * f
    H[SCREW, SCREW] -= Aus * Aus / Au + Als * Als / Al
    H[SCREW, AXIAL] -= Aus * Aua2 / Au + Als * Ala2 / Al
    r[SCREW] -= Aus * ru2 / Au + Als * rl2 / Al
    if fixed_motor:
        r[SCREW] += Asm * w_m
    else:
        H[SCREW, SCREW] -= Asm * Ams / Am
        r[SCREW] -= Asm * rm / Am
    _solve_hub(H, r, x)
    dw_m = -w_m if fixed_motor else (rm - Ams * x[SCREW]) / Am
    return (dw_m, (ru2 - Aus * x[SCREW] - Aua2 * x[AXIAL]) / Au, (rl2 - Als * x[SCREW] - Ala2 * x[AXIAL]) / Al,
            (rg - Aga * x[AXIAL]) / Ag)


@njit(cache=True, inline="always")
def _stribeck_slope(nb, v, normal):
    """d/dv of eq. (10)'s sliding torque sign(v) [mu_c + (mu_s - mu_c) exp(-(v/v_st)^2)] |N| (N*m*s/rad)."""
    r = v / nb.omega_st
    return -2.0 * (nb.mu_s - nb.mu_c) * abs(normal) * abs(r) * math.exp(-r * r) / nb.omega_st


@njit(cache=True, inline="always")
def _copy_block(H_a, r_a, H_b, r_b):
    """The hub's matrix and right-hand side a -> b, element by element (a slice assignment would allocate a
    temporary for a possible overlap; implicit_step runs without the runtime's reference counting)."""
    for i in range(H_a.shape[0]):
        r_b[i] = r_a[i]
        for j in range(H_a.shape[1]):
            H_b[i, j] = H_a[i, j]


@njit(cache=True, error_model="numpy", _nrt=False)
def implicit_step(p, ctl, fx, s, m, fig, T_em, F_L, W):
    """One linearly implicit step of length p.run.dt from state record ``s`` (advanced in place).

    ``m`` holds the stick flags (MEMO_DTYPE), ``fig`` the run-wide figures (SUMMARY_DTYPE); ``T_em`` is
    the step's mean electromagnetic torque and ``F_L`` the load on the nut (model/adaptive.py's EMCU
    pass gives both; the current ``s.cur`` is left alone). ``W`` is a work array (``work_array()``).
    Compiled without the runtime's reference counting (_nrt=False): its seven views of ``W`` cost an atomic
    increment and decrement each, three steps an attempt; it allocates nothing.
    Returns (mode bits as model/adaptive.py MODES, upper pawl torque, lower pawl torque).
    """
    h = p.run.dt
    d = p.derived
    gb = p.gearbox
    sn = p.screw
    lp = p.load_path
    nb = p.noback
    i_g = gb.i
    H = W[0:N_HUB, :]
    H0 = W[N_HUB:2 * N_HUB, :]
    r = W[2 * N_HUB, :]
    r0 = W[2 * N_HUB + 1, :]
    a = W[2 * N_HUB + 2, :]
    v = W[2 * N_HUB + 3, :]
    x = W[2 * N_HUB + 4, :]
    v[SCREW] = s.w_s; v[AXIAL] = s.v_s; v[NUT] = s.v_n; v[BALL] = s.v_b
    H[:, :] = 0.0
    r[:] = 0.0
    H[SCREW, SCREW] = sn.J_s; H[AXIAL, AXIAL] = lp.m_st; H[NUT, NUT] = p.ths.m_hs; H[BALL, BALL] = sn.m_b
    r[NUT] = -h * F_L

    # ---------------------------------------------------------------- ball contacts (eq. 1-3, 6)
    ds = d.a_th * s.th_s + d.a_x * s.x_s
    vds = d.a_th * s.w_s + d.a_x * s.v_s
    dn = d.a_x * s.x_n
    vdn = d.a_x * s.v_n
    gap = sn.b_sn
    e1 = s.d_b - ds
    e2 = dn - s.d_b
    s1 = 0.0 if gap == 0.0 else (gap if e1 > 0.0 else -gap)
    s2 = 0.0 if gap == 0.0 else (gap if e2 > 0.0 else -gap)
    F_bs = 0.0
    F_nb = 0.0
    if gap == 0.0 or abs(e1) > gap:
        F_bs = sn.k_sn * (e1 - s1) + sn.d_sn * (s.v_b - vds)
        if gap > 0.0 and F_bs * s1 < 0.0:            # no pulling across a clearance
            F_bs = 0.0
        else:                                         # on the ball -F_bs, on the screw a_th F_bs, a_x F_bs
            a[SCREW] = -d.a_th; a[AXIAL] = -d.a_x; a[NUT] = 0.0; a[BALL] = 1.0
            _hub_element(H, r, h, a, F_bs, sn.k_sn, sn.d_sn, v)
    if gap == 0.0 or abs(e2) > gap:
        F_nb = sn.k_sn * (e2 - s2) + sn.d_sn * (vdn - s.v_b)
        if gap > 0.0 and F_nb * s2 < 0.0:
            F_nb = 0.0
        else:                                         # on the ball +F_nb, on the nut -a_x F_nb
            a[SCREW] = 0.0; a[AXIAL] = 0.0; a[NUT] = d.a_x; a[BALL] = -1.0
            _hub_element(H, r, h, a, F_nb, sn.k_sn, sn.d_sn, v)

    # ---------------------------------------------------------------- screw-nut friction along the helix (eq. 4-5)
    v_t = sn.R_e * d.cos_alpha * s.w_s + d.sin_alpha * (s.v_n - s.v_s)
    n_ball = 0.5 * (abs(F_bs) + abs(F_nb))
    lim_sn = (sn.f_c + fx.f_extra) * n_ball + fx.F_extra
    th_sn = math.tanh(v_t / sn.v_slide)
    F_snt = lim_sn * th_sn
    c_snf = lim_sn * (1.0 - th_sn * th_sn) / sn.v_slide
    a[SCREW] = sn.R_e * d.cos_alpha; a[AXIAL] = -d.sin_alpha; a[NUT] = d.sin_alpha; a[BALL] = 0.0
    _hub_element(H, r, h, a, F_snt, 0.0, c_snf, v)
    # Its level follows the ball loads within the step (eq. 5: lim = f_c (|F_bs| + |F_nb|) / 2): F_snt+ =
    # F_snt + K sign(F) (F+ - F) for each loaded contact, F+ - F = h k_sn e.v + (h k_sn + d_sn) e.dv. Held at
    # the step's start it set the jam's steps (w_s's error, ~400 us) while the jam stop's force builds up.
    K_f = 0.5 * (sn.f_c + fx.f_extra) * th_sn
    if K_f != 0.0:
        g_c = h * sn.k_sn + sn.d_sn
        if F_bs != 0.0:                               # e1 = d_b - a_th th_s - a_x x_s
            kb = K_f if F_bs > 0.0 else -K_f
            _hub_coupling(H, r, h, a, kb, -d.a_th, -d.a_x, 0.0, 1.0, h * sn.k_sn, g_c, v)
        if F_nb != 0.0:                               # e2 = a_x x_n - d_b
            kn = K_f if F_nb > 0.0 else -K_f
            _hub_coupling(H, r, h, a, kn, 0.0, 0.0, d.a_x, -1.0, h * sn.k_sn, g_c, v)

    # ---------------------------------------------------------------- secondary (ACME) nut behind b_rn
    e_rn = s.x_n - s.x_s - s.th_s * d.l2pi
    de_rn = s.v_n - s.v_s - s.w_s * d.l2pi
    F_rn, rn_closed = backlash_contact(e_rn, de_rn, lp.b_rn, lp.k_sec, lp.d_sec)
    if F_rn != 0.0:                                   # on the nut -F_rn, the screw +F_rn, l2pi F_rn
        a[SCREW] = -d.l2pi; a[AXIAL] = -1.0; a[NUT] = 1.0; a[BALL] = 0.0
        _hub_element(H, r, h, a, F_rn, lp.k_sec, lp.d_sec, v)

    # ---------------------------------------------------------------- leaf: motor shaft (mesh, torque limiter, POBs)
    delta = s.th_m / i_g - (s.th_s + s.phi)
    rate = s.w_m / i_g - s.w_s
    T_tl, phidot = mesh_and_limiter(delta, rate, d.half_backlash_g, gb.k_g, gb.d_g, gb.T_tl, gb.breakout_ratio,
                                    m.tl_stuck)
    tl_stuck = phidot == 0.0
    motor_drives = T_tl * s.w_m > 0.0
    # The mesh's stiffness acts while the limiter sticks and the teeth touch: T_tl = k_g delta + d_g rate, on
    # the screw +T_tl, on the motor -e T_tl (efficiency on the power flow, gearbox.py motor_side_torque).
    g_mesh = h * (h * gb.k_g + gb.d_g) if (tl_stuck and T_tl != 0.0) else 0.0
    f_mesh = h * (T_tl + (h * gb.k_g * (s.w_m / i_g - s.w_s) if g_mesh != 0.0 else 0.0))
    H[SCREW, SCREW] += g_mesh
    r[SCREW] += f_mesh
    Asm = -g_mesh / i_g
    F_br, st_br, T_br, br_holding = power_off_brakes(p, ctl, s.F_br, m.st_br, s.w_m)
    # a stuck contact is a bristle: F+ = F + k h v_rel+ (the kernel's trial takes v_rel at the start)
    g_br = h * (p.brake.k_stick * h + d.c_br) if br_holding else 0.0
    Am_base = d.J_M + h * d.fv_total + g_br
    rm_base = h * (T_em - d.fv_total * s.w_m - T_br)
    e_fwd = 1.0 / (i_g * gb.eta)
    e_bwd = gb.eta / i_g

    # ---------------------------------------------------------------- leaf: upper gimbal; axial load path (eq. 7)
    x_rel = s.x_s - s.x_g
    v_rel = s.v_s - s.v_g
    F_lp, N_u, N_l, C_u, C_l = load_path_forces(x_rel, v_rel, nb.F_p, lp.k_ds, lp.d_ds, lp.k_p_u, lp.k_p_l, lp.b_pb,
                                                lp.d_pb)
    lp_contact = C_u > 0.0 or C_l > 0.0
    k_lp = 0.0                                        # restoring stiffness and damping of F_lp (on the screw +F_lp)
    c_lp = 0.0
    k_u = 0.0                                         # stiffness and damping of each disk's normal load in x_rel
    k_l = 0.0
    c_u = 0.0
    c_l = 0.0
    if nb.F_p - lp.k_ds * x_rel > 0.0 and N_l - C_l > 0.0:       # lower stack loaded
        k_lp += lp.k_ds; c_lp += lp.d_ds; k_l += lp.k_ds; c_l += lp.d_ds
    if nb.F_p + lp.k_ds * x_rel > 0.0 and N_u - C_u > 0.0:       # upper stack loaded
        k_lp += lp.k_ds; c_lp += lp.d_ds; k_u += lp.k_ds; c_u += lp.d_ds
    if C_l > 0.0:
        k_lp += lp.k_p_l; c_lp += lp.d_pb; k_l += lp.k_p_l; c_l += lp.d_pb
    if C_u > 0.0:
        k_lp += lp.k_p_u; c_lp += lp.d_pb; k_u += lp.k_p_u; c_u += lp.d_pb
    g_lp = h * (h * k_lp + c_lp)
    f_lp = h * (F_lp - h * k_lp * v_rel)
    H[AXIAL, AXIAL] += g_lp
    r[AXIAL] += f_lp
    Aga = -g_lp
    Ag = lp.m_ug + g_lp
    rg = -f_lp
    F_tb, tb_closed = backlash_contact(s.x_s, s.v_s, lp.b_tb, lp.k_sec, lp.d_sec)
    if F_tb != 0.0:                                   # on the screw -F_tb
        H[AXIAL, AXIAL] += h * (h * lp.k_sec + lp.d_sec)
        r[AXIAL] -= h * (F_tb + h * lp.k_sec * s.v_s)
    if fx.att_gap > 0.0:
        F_att, att_closed = backlash_contact(s.x_g, s.v_g, fx.att_gap, lp.k_att, lp.d_att)
        g_att = h * (h * lp.k_att + lp.d_att) if F_att != 0.0 else 0.0
    else:
        F_att = lp.k_att * s.x_g + lp.d_att * s.v_g
        att_closed = True
        g_att = h * (h * lp.k_att + lp.d_att)
    Ag += g_att                                       # on the gimbal -F_att
    rg -= h * (F_att + (h * lp.k_att * s.v_g if g_att != 0.0 else 0.0))

    # ---------------------------------------------------------------- leaves: ratchet wheels (eq. 8-10)
    # A stuck contact is a bristle: F+ = F + k h v_rel+ (the kernel's trial takes v_rel at the start), so it
    # acts as a damper k h + c on the step's velocity change.
    k_st = nb.k_stick
    g_st = h * (k_st * h + d.c_disk)
    F_du, st_du, T_du = disk_friction(p, s.F_du, m.st_du, s.w_s - s.w_u, N_u)
    F_dl, st_dl, T_dl = disk_friction(p, s.F_dl, m.st_dl, s.w_s - s.w_l, N_l)
    F_ru, st_ru, T_ru = freewheel_friction(p, s.F_ru, m.st_ru, s.w_u)
    F_rl, st_rl, T_rl = freewheel_friction(p, s.F_rl, m.st_rl, s.w_l)
    clearance = nb.clearance
    T_cu, ref_u = pawl_upper(s.th_u, s.w_u, s.ref_u, clearance, nb.k_p, nb.d_p)
    T_cl, ref_l = pawl_lower(s.th_l, s.w_l, s.ref_l, clearance, nb.k_p, nb.d_p)
    # A sliding disk on a wheel its pawl holds: eq. (10)'s Stribeck slope dT/dv_rel taken implicitly (negative:
    # the friction falls as the slip speed rises; the pawl's stiffness and damping keep the wheel's row
    # positive). On a free wheel the slope stays explicit, as in the kernel (stick-slip of the wheel alone).
    g_du = g_st if st_du else (h * _stribeck_slope(nb, s.w_s - s.w_u, N_u) if T_cu != 0.0 else 0.0)
    g_dl = g_st if st_dl else (h * _stribeck_slope(nb, s.w_s - s.w_l, N_l) if T_cl != 0.0 else 0.0)
    # A sliding disk's torque follows its normal load (eq. 7 via Fig. 6), a function of the screw-gimbal
    # deflection x_rel = x_s - x_g: dT/dx_rel = (T/N) dN/dx_rel (and the same for the speed through the
    # stacks' and contact's damping), taken implicitly: a level held at the step's start lags a load ramp.
    # On the screw -T, on the wheel +T: the screw and wheel rows get axial and gimbal columns.
    gx_u = 0.0
    if not st_du and N_u > 0.0:
        gx_u = h * (h * k_u + c_u) * T_du / N_u          # T_du's rise with x_rel (N_u rises with it)
    gx_l = 0.0
    if not st_dl and N_l > 0.0:
        gx_l = -h * (h * k_l + c_l) * T_dl / N_l         # N_l falls as x_rel rises
    fx_u = h * h * k_u * v_rel * T_du / N_u if gx_u != 0.0 else 0.0
    fx_l = -h * h * k_l * v_rel * T_dl / N_l if gx_l != 0.0 else 0.0
    H[SCREW, SCREW] += g_du + g_dl                    # on the screw -T_d, on the wheel +T_d
    r[SCREW] -= h * (T_du + T_dl) + fx_u + fx_l
    H[SCREW, AXIAL] += gx_u + gx_l                    # (the x_rel dependence: axial +, gimbal -)
    Asg = -(gx_u + gx_l)
    Aua = -gx_u
    Aug = gx_u
    Ala = -gx_l
    Alg = gx_l
    Aus = -g_du
    Als = -g_dl
    Au = nb.J_rw + g_du + (g_st if st_ru else 0.0)
    Al = nb.J_rw + g_dl + (g_st if st_rl else 0.0)
    ru = h * (T_du - T_ru) + fx_u
    rl = h * (T_dl - T_rl) + fx_l
    if T_cu != 0.0:                                   # pawl (eq. 8): T_c = -(k_p pen + d_p w) on the wheel
        Au += h * (h * nb.k_p + nb.d_p)
        ru += h * (T_cu - h * nb.k_p * s.w_u)
    if T_cl != 0.0:
        Al += h * (h * nb.k_p + nb.d_p)
        rl += h * (T_cl - h * nb.k_p * s.w_l)

    # ---------------------------------------------------------------- jam stop on the nut
    F_stop, c_stop = jam_stop(p, fx, s.x_n, s.v_n)
    if c_stop != 0.0:                                 # on the nut +F_stop = -(k_stop e + d_stop v_n)
        H[NUT, NUT] += h * (h * fx.k_stop + c_stop)
        r[NUT] += h * (F_stop - h * fx.k_stop * s.v_n)

    # ---------------------------------------------------------------- the solve
    # The motor row: the mesh on the motor with the power-flow branch of the step's start (T/(i eta) while
    # the motor drives, T eta/i while the gear drives it: gearbox.py motor_side_torque). Where that branch
    # would end the step in the other one and the other branch would end it in the first, neither is
    # consistent: the shaft is in the sliding mode of the efficiency's switch at w_m = 0 (its Filippov limit:
    # w_m = 0, the motor-side torque between the two branches), held there by the POBs or by the speed loop
    # standing still under load. The fixed kernel chatters about it (w_m flips sign step by step, its mean
    # motion zero); here the shaft row becomes w_m+ = 0, so the chatter does not set the steps.
    _copy_block(H, r, H0, r0)
    e = e_fwd if motor_drives else e_bwd
    dw_m, dw_u, dw_l, dv_g = _solve(H, r, x, Am_base + g_mesh * e / i_g, -g_mesh * e, Asm, rm_base - e * f_mesh,
                                    Au, Aus, Aua, Aug, ru, Al, Als, Ala, Alg, rl, Ag, Aga, rg, Asg, False, s.w_m)
    if T_tl != 0.0 and (T_tl * (s.w_m + dw_m) > 0.0) != motor_drives:
        _copy_block(H0, r0, H, r)
        e_o = e_bwd if motor_drives else e_fwd
        dw_o, _u, _l, _g = _solve(H, r, x, Am_base + g_mesh * e_o / i_g, -g_mesh * e_o, Asm, rm_base - e_o * f_mesh,
                                  Au, Aus, Aua, Aug, ru, Al, Als, Ala, Alg, rl, Ag, Aga, rg, Asg, False, s.w_m)
        _copy_block(H0, r0, H, r)
        if (T_tl * (s.w_m + dw_o) > 0.0) == motor_drives:      # the other branch flips back: sliding
            dw_m, dw_u, dw_l, dv_g = _solve(H, r, x, 1.0, 0.0, Asm, -s.w_m, Au, Aus, Aua, Aug, ru, Al, Als, Ala, Alg,
                                            rl, Ag, Aga, rg, Asg, True, s.w_m)
        else:                                                  # a real reversal: the start's branch, as the kernel
            dw_m, dw_u, dw_l, dv_g = _solve(H, r, x, Am_base + g_mesh * e / i_g, -g_mesh * e, Asm,
                                            rm_base - e * f_mesh, Au, Aus, Aua, Aug, ru, Al, Als, Ala, Alg, rl, Ag,
                                            Aga, rg, Asg, False, s.w_m)

    # ---------------------------------------------------------------- mode, figures, update
    mode = (_bit(st_du, 0) | _bit(st_dl, 1) | _bit(st_ru, 2) | _bit(st_rl, 3) | _bit(br_holding, 4) | _bit(tl_stuck, 5)
            | _bit(tb_closed, 6) | _bit(rn_closed, 7) | _bit(att_closed, 8) | _bit(lp_contact, 9) | _bit(N_u > 0.0, 10)
            | _bit(N_l > 0.0, 11) | _bit(T_cu != 0.0, 12) | _bit(T_cl != 0.0, 13) | _bit(ref_u != s.ref_u, 14)
            | _bit(ref_l != s.ref_l, 15) | _bit(motor_drives and abs(T_tl) > T_FLOW_EPS, 16) | _bit(c_stop != 0.0, 17)
            | _bit(br_holding, 18))
    if phidot != 0.0:
        # The limiter slips: the massless hub transmits T_tl, and the mesh deflection relaxes towards its
        # backlash side plus T_tl / k_g with the time constant d_g / k_g (gearbox.py: k (delta - c) + d (rate -
        # slip rate) = T_tl). Backward Euler on that relaxation, whose rate+ cancels: (1 + h k/d) delta+ =
        # delta + h (k c + T_tl) / d. The start's slip rate (the kernel's explicit phi) erred by h (rate+ -
        # rate), first order in the motor's acceleration while the limiter lets it run: on the jam it set
        # 70-110 us steps over the whole slip.
        c_bl = math.copysign(d.half_backlash_g, T_tl) if d.half_backlash_g > 0.0 else 0.0
        delta_e = (delta + h * (gb.k_g * c_bl + T_tl) / gb.d_g) / (1.0 + h * gb.k_g / gb.d_g)
        phidot = ((s.w_m + dw_m) / i_g - (s.w_s + x[SCREW])) + (delta - delta_e) / h
    run_wide_figures(fig, ctl, s.cur, T_em, T_tl, phidot, h, F_tb, F_rn, F_lp, st_br, s.w_m, s.x_n)
    if abs(F_bs * d.a_th) > fig.peak_T_bs:
        fig.peak_T_bs = abs(F_bs * d.a_th)
    dw_s = x[SCREW]
    w_m = s.w_m + dw_m
    w_s = s.w_s + dw_s
    w_u = s.w_u + dw_u
    w_l = s.w_l + dw_l
    v_s = s.v_s + x[AXIAL]
    v_g = s.v_g + dv_g
    v_n = s.v_n + x[NUT]
    v_b = s.v_b + x[BALL]
    # the bristles of the stuck contacts take the step's relative motion at its end
    if st_du:
        F_du += k_st * h * (dw_s - dw_u)
    if st_dl:
        F_dl += k_st * h * (dw_s - dw_l)
    if st_ru:
        F_ru += k_st * h * dw_u
    if st_rl:
        F_rl += k_st * h * dw_l
    if br_holding:
        F_br += p.brake.k_stick * h * dw_m
    store_step(s, m, h, phidot, w_m, w_s, w_u, w_l, v_s, v_g, v_n, ref_u, ref_l, F_du, F_dl, F_ru, F_rl, F_br, st_du,
               st_dl, st_ru, st_rl, st_br, tl_stuck)
    s.d_b += h * v_b
    s.v_b = v_b
    return mode, T_cu, T_cl


def work_array() -> np.ndarray:
    """The work array ``implicit_step`` takes (matrix, right-hand side, element vectors, a saved matrix)."""
    return np.zeros((2 * N_HUB + 5, N_HUB))


# Mode bits (model/adaptive.py MODES) that the state alone decides: the contacts closed or open, the disk
# springs loaded, the pawls engaged, the efficiency's power-flow direction, the jam stop in contact. The
# stick flags are decided by each step at its start and are compared between the steps' starts instead.
STATE_MODE_BITS = sum(1 << b for b in (6, 7, 8, 9, 10, 11, 12, 13, 16, 17))


@njit(cache=True, error_model="numpy")
def state_mode(p, fx, s, m):
    """The STATE_MODE_BITS of state ``s`` as ``implicit_step`` would report them from it (``m``: stick flags)."""
    d = p.derived
    lp = p.load_path
    nb = p.noback
    gb = p.gearbox
    e_rn = s.x_n - s.x_s - s.th_s * d.l2pi
    de_rn = s.v_n - s.v_s - s.w_s * d.l2pi
    _F_rn, rn_closed = backlash_contact(e_rn, de_rn, lp.b_rn, lp.k_sec, lp.d_sec)
    _F_tb, tb_closed = backlash_contact(s.x_s, s.v_s, lp.b_tb, lp.k_sec, lp.d_sec)
    att_closed = True
    if fx.att_gap > 0.0:
        _F_att, att_closed = backlash_contact(s.x_g, s.v_g, fx.att_gap, lp.k_att, lp.d_att)
    _F_lp, N_u, N_l, C_u, C_l = load_path_forces(s.x_s - s.x_g, s.v_s - s.v_g, nb.F_p, lp.k_ds, lp.d_ds, lp.k_p_u,
                                                 lp.k_p_l, lp.b_pb, lp.d_pb)
    T_cu, _ru = pawl_upper(s.th_u, s.w_u, s.ref_u, nb.clearance, nb.k_p, nb.d_p)
    T_cl, _rl = pawl_lower(s.th_l, s.w_l, s.ref_l, nb.clearance, nb.k_p, nb.d_p)
    T_tl, _phidot = mesh_and_limiter(s.th_m / gb.i - (s.th_s + s.phi), s.w_m / gb.i - s.w_s, d.half_backlash_g, gb.k_g,
                                     gb.d_g, gb.T_tl, gb.breakout_ratio, m.tl_stuck)
    _F_stop, c_stop = jam_stop(p, fx, s.x_n, s.v_n)
    return (_bit(tb_closed, 6) | _bit(rn_closed, 7) | _bit(att_closed, 8) | _bit(C_u > 0.0 or C_l > 0.0, 9)
            | _bit(N_u > 0.0, 10) | _bit(N_l > 0.0, 11) | _bit(T_cu != 0.0, 12) | _bit(T_cl != 0.0, 13)
            | _bit(T_tl * s.w_m > 0.0 and abs(T_tl) > T_FLOW_EPS, 16) | _bit(c_stop != 0.0, 17))
