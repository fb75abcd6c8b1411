"""Gearbox with friction torque limiter (paper sections 2 and 3).

Mesh: ratio i, contact stiffness k_g and damping d_g (Table 2) on the output side, optional backlash
(dead zone, ElastoBacklash clamping). Losses: efficiency eta on the transmitted torque, applied in
the direction of the power flow (motor -> screw: the motor supplies T/(i eta); screw -> motor: T eta/i).

Torque limiter: friction disks between the mesh output hub (massless) and the screw, slip torque
T_tl. While the mesh torque stays within T_tl the hub sticks to the screw; beyond, it slips and the
transmitted torque saturates at T_tl ("can saturate the transmitted torque to the torque amplitude
produced from friction disks"). With a massless hub the slip rate follows from the mesh balance
k_g*delta + d_g*(rate - slip rate) = T_tl, an elasto-plastic element that sticks exactly.

Breakout hysteresis (effect ``torque_limiter_breakout``): the disks' static friction exceeds their
sliding friction, so a stuck limiter lets through up to the breakaway torque ``breakout_ratio * T_tl``
before it slips ("the breakaway friction torque of the torque limiter is eventually overridden",
section 5.3), then transmits T_tl while slipping and sticks again once the mesh torque falls back
within T_tl (the same rule as the elasto-plastic friction of model/components/friction.py).
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def mesh_and_limiter(delta, rate, half_backlash, k_g, d_g, T_tl, breakout_ratio=1.0, stuck=True):
    """Return (torque transmitted to the screw, slip rate of the torque limiter).

    ``delta`` = theta_m / i - (theta_s + slip); ``rate`` = omega_m / i - omega_s (rad, rad/s);
    ``stuck``: the limiter did not slip at the previous step (its breakaway torque is then
    ``breakout_ratio * T_tl``; 1 = no hysteresis).
    """
    if half_backlash > 0.0:
        if delta > half_backlash:
            t = k_g * (delta - half_backlash) + d_g * rate
            if t < 0.0:
                t = 0.0
        elif delta < -half_backlash:
            t = k_g * (delta + half_backlash) + d_g * rate
            if t > 0.0:
                t = 0.0
        else:
            t = 0.0
    else:
        t = k_g * delta + d_g * rate
    if abs(t) <= (T_tl * breakout_ratio if stuck else T_tl):
        return t, 0.0
    t_out = math.copysign(T_tl, t)
    return t_out, (t - t_out) / d_g


@njit(cache=True, inline="always")
def motor_side_torque(t_out, omega_m, i, eta):
    """Torque the mesh opposes to the motor shaft, with the efficiency on the power-flow direction."""
    if t_out * omega_m > 0.0:
        return t_out / (i * eta)
    return t_out * eta / i
