"""Ball screw-nut, paper section 3.1, eq. (1)-(6).

Normal-direction displacements (eq. 3): delta_s = theta_s R_e sin(alpha) sin(beta) + x_st cos(alpha) sin(beta),
delta_n = x_n cos(alpha) sin(beta). The recirculating balls (mass m_b, eq. 2) sit between two normal
contacts (eq. 1) of stiffness k_sn and damping d_sn, with backlash b_sn on each.

The ball's own mode (sqrt(2 k_sn / m_b) ~ 2.6e4 rad/s, damping ratio ~18) is integrated by backward
Euler within each step, so the fixed step of the drive train is not bound by it; the forces it
passes to screw and nut follow eq. (6) by virtual work:
  torque on screw  = F_bs * R_e sin(alpha) sin(beta),   axial on screw = F_bs * cos(alpha) sin(beta),
  axial on nut     = -F_nb * cos(alpha) sin(beta).
Friction (eq. 5) acts along the helix tangent with the sliding speed of eq. (4); see drivetrain.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def ball_step(d_b, v_b, ds, vs, dn, vn, m_b, k, d, gap, dt):
    """Advance the ball's normal displacement one step (backward Euler); return new state and forces.

    ``ds, vs`` / ``dn, vn``: normal displacement and velocity of the screw / nut contact points.
    Returns (d_b, v_b, F_bs, F_nb): F_bs is the force the ball exerts on the screw along the normal,
    F_nb the force the nut exerts on the ball (eq. 1 with the paper's f_1, f_2 switches).
    """
    e1 = d_b - ds
    e2 = dn - d_b
    a1 = 1.0 if (gap == 0.0 or abs(e1) > gap) else 0.0
    a2 = 1.0 if (gap == 0.0 or abs(e2) > gap) else 0.0
    s1 = 0.0 if gap == 0.0 else (gap if e1 > 0.0 else -gap)
    s2 = 0.0 if gap == 0.0 else (gap if e2 > 0.0 else -gap)
    rhs = a2 * (k * (dn - d_b - s2) + d * vn) - a1 * (k * (d_b - ds - s1) - d * vs)
    v_new = (m_b * v_b + dt * rhs) / (m_b + dt * (a1 + a2) * (k * dt + d))
    d_new = d_b + dt * v_new
    f_bs = a1 * (k * (d_new - ds - s1) + d * (v_new - vs))
    f_nb = a2 * (k * (dn - d_new - s2) + d * (vn - v_new))
    if gap > 0.0:  # no pulling across a clearance
        if f_bs * s1 < 0.0:
            f_bs = 0.0
        if f_nb * s2 < 0.0:
            f_nb = 0.0
    return d_new, v_new, f_bs, f_nb
