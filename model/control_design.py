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
def scaled_speed_pi(design: SpeedLoopDesign, scale: float, k_t, omega_i, T_s) -> SpeedLoopDesign:
    """The loop as implemented when the gains loaded into the EMCU are ``scale`` x the designed ones
    (a gain scaling error): the same plant, Kp and Ki scaled, margins and crossover recomputed."""
    import control

    P = plant(design.J_eq, design.b_eq, k_t, omega_i, T_s)
    Kp, Ki = design.Kp * scale, design.Ki * scale
    L = control.tf([Kp, Ki], [1.0, 0.0]) * P
    gm, pm, _wcg, wcp = control.margin(L)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return SpeedLoopDesign(Kp=float(Kp), Ki=float(Ki), omega_c=float(wcp), phase_margin_deg=float(pm),
                           gain_margin_db=float(gm_db), J_eq=design.J_eq, b_eq=design.b_eq)
