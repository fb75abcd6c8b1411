"""EMCU loop design on the linearised drive (python-control), and the margins it achieves.

The speed loop regulates motor speed (section 2: "based on the motor speed feedback and trim speed
command"). Linearised plant from current command to motor speed, all inertias rigidly reflected to
the motor shaft and the current loop closed (first order at omega_i), with the EMCU sample delay
(1.5 sample periods: zero-order hold plus one period of computation) as a Pade approximant:

    P(s) = k_t / (J_eq s + b_eq) * omega_i / (s + omega_i) * exp(-1.5 T_s s)

The PI ``C(s) = Kp (s + omega_z) / s`` is placed so the loop crosses over at ``omega_c`` with the
target phase margin. The gains are `assumed` parameters of the model (the paper does not give them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np


@dataclass(frozen=True)
class SpeedLoopDesign:
    Kp: float            # A per rad/s of motor speed error
    Ki: float            # A per rad of motor angle error
    omega_c: float       # rad/s, achieved gain crossover
    phase_margin_deg: float
    gain_margin_db: float
    J_eq: float          # kg*m^2 at the motor shaft
    b_eq: float          # N*m*s/rad

    def as_dict(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items()}


def reflected_inertia(J_M, J_s, J_rw, m_hs, lead, i_g):
    """Inertia seen by the motor: rotors + (screw + one bonded ratchet wheel)/i^2 + THS mass via the lead."""
    l2pi = lead / (2.0 * math.pi)
    return J_M + (J_s + J_rw) / i_g**2 + m_hs * l2pi**2 / i_g**2


def plant(J_eq, b_eq, k_t, omega_i, T_s):
    import control  # imported on first design: it pulls in scipy.signal (~2 s per process)

    s = control.tf("s")
    num, den = control.pade(1.5 * T_s, 3)
    delay = control.tf(num, den)
    return k_t / (J_eq * s + b_eq) * omega_i / (s + omega_i) * delay


@lru_cache(maxsize=256)
def design_speed_pi(J_eq, b_eq, k_t, omega_i, T_s, omega_c, pm_deg) -> SpeedLoopDesign:
    """PI gains for crossover ``omega_c`` (rad/s) and phase margin ``pm_deg``; cached per argument set."""
    import control

    P = plant(J_eq, b_eq, k_t, omega_i, T_s)
    Pj = complex(control.evalfr(P, 1j * omega_c))
    phi_p = math.degrees(np.angle(Pj))
    phi_c = -180.0 + pm_deg - phi_p          # phase the PI must contribute at omega_c (deg)
    if not -89.0 < phi_c < 0.0:
        raise ValueError(f"speed loop: phase margin {pm_deg} deg is not reachable at {omega_c} rad/s with a PI")
    omega_z = omega_c * math.tan(math.radians(-phi_c))
    Kp = 1.0 / abs(Pj * (1j * omega_c + omega_z) / (1j * omega_c))
    Ki = Kp * omega_z
    L = control.tf([Kp, Ki], [1.0, 0.0]) * P
    gm, pm, _wcg, wcp = control.margin(L)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return SpeedLoopDesign(Kp=float(Kp), Ki=float(Ki), omega_c=float(wcp), phase_margin_deg=float(pm),
                           gain_margin_db=float(gm_db), J_eq=float(J_eq), b_eq=float(b_eq))


@lru_cache(maxsize=256)
def scaled_speed_pi(design: SpeedLoopDesign, scale: float, k_t, omega_i, T_s, ki_scale: float = 1.0) -> SpeedLoopDesign:
    """The loop as implemented when the gains loaded into the EMCU are ``scale`` x the designed ones
    (a gain scaling error), the integral gain a further ``ki_scale`` x (0: the integrator lost, e.g. clamped
    by a wrong anti-windup limit): the same plant, margins and crossover recomputed."""
    import control

    P = plant(design.J_eq, design.b_eq, k_t, omega_i, T_s)
    Kp, Ki = design.Kp * scale, design.Ki * scale * ki_scale
    L = control.tf([Kp, Ki], [1.0, 0.0]) * P
    gm, pm, _wcg, wcp = control.margin(L)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return SpeedLoopDesign(Kp=float(Kp), Ki=float(Ki), omega_c=float(wcp), phase_margin_deg=float(pm),
                           gain_margin_db=float(gm_db), J_eq=design.J_eq, b_eq=design.b_eq)


@dataclass(frozen=True)
class CompliantMargins:
    phase_margin_deg: float
    gain_margin_db: float
    omega_c: float        # rad/s, gain crossover on the compliant plant
    axial_mode_hz: float  # the THS mass on the preload disk springs (the lowest lightly damped mode)

    def as_dict(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items()}


def compliant_plant(J_M, b_m, k_t, omega_i, T_s, i_g, k_g, d_g, J_sc, l2pi, k_sn, d_sn, m_hs, m_st, k_lp, d_lp):
    """Current command -> motor speed with the drive's compliances, an independent check of a design made on
    the rigid plant (THSA-PER-002). Small-signal, in the preload zone of the load path (both disk-spring
    stacks act: k_lp = 2 k_ds, d_lp = 2 d_ds, eq. 7), no-back free, no friction, no backlash:

        J_M th_m'' = k_t i - b_m w_m - T_g / i_g,         T_g = k_g (th_m / i_g - th_s) + d_g (w_m / i_g - w_s)
        J_sc th_s'' = T_g - l2pi F_sn,                    F_sn = k_sn (x_s + l2pi th_s - x_n) + d_sn (...)'
        m_hs x_n'' = F_sn                                 (nut and THS, eq. 5's screw-nut contact, Table 2)
        m_st x_s'' = -F_sn - k_lp x_s - d_lp x_s'         (screw axially on the disk springs, eq. 7)

    with the current loop (first order at omega_i) and the 1.5-sample EMCU delay as in :func:`plant`."""
    import control

    A = np.zeros((8, 8))
    # states: th_m, w_m, th_s, w_s, x_n, v_n, x_s, v_s
    kg, dg = k_g, d_g
    A[0, 1] = A[2, 3] = A[4, 5] = A[6, 7] = 1.0
    # T_g = kg*(th_m/i - th_s) + dg*(w_m/i - w_s)
    Tg = np.zeros(8)
    Tg[0], Tg[2], Tg[1], Tg[3] = kg / i_g, -kg, dg / i_g, -dg
    # F_sn = k_sn*(x_s + l2pi*th_s - x_n) + d_sn*(v_s + l2pi*w_s - v_n)
    Fsn = np.zeros(8)
    Fsn[6], Fsn[2], Fsn[4] = k_sn, k_sn * l2pi, -k_sn
    Fsn[7], Fsn[3], Fsn[5] = d_sn, d_sn * l2pi, -d_sn
    A[1] = -Tg / (i_g * J_M)
    A[1, 1] -= b_m / J_M
    A[3] = (Tg - l2pi * Fsn) / J_sc
    A[5] = Fsn / m_hs
    A[7] = -Fsn / m_st
    A[7, 6] -= k_lp / m_st
    A[7, 7] -= d_lp / m_st
    B = np.zeros((8, 1))
    B[1, 0] = k_t / J_M
    C = np.zeros((1, 8))
    C[0, 1] = 1.0
    mech = control.ss(A, B, C, np.zeros((1, 1)))
    s = control.tf("s")
    num, den = control.pade(1.5 * T_s, 3)
    return control.tf(mech) * omega_i / (s + omega_i) * control.tf(num, den)


def compliant_margins(Kp, Ki, **plant_args) -> CompliantMargins:
    """Margins of the speed loop with its gains frozen (as designed on the rigid plant and loaded into the
    EMCU) on :func:`compliant_plant`; the smallest margins over every crossing (python-control
    ``stability_margins``), so a resonance that crosses 0 dB again counts."""
    import control

    P = compliant_plant(**plant_args)
    L = control.tf([Kp, Ki], [1.0, 0.0]) * P
    gm, pm, _sm, _wpc, wgc, _wms = control.stability_margins(L)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    f_ax = math.sqrt(plant_args["k_lp"] / (plant_args["m_hs"] + plant_args["m_st"])) / (2.0 * math.pi)
    return CompliantMargins(float(pm), float(gm_db), float(wgc), f_ax)
