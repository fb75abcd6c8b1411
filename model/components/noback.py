"""No-back ratchet-pawl contacts, paper section 3.3.2, eq. (8)-(9).

Each ratchet wheel (inertia J_rw) is bonded to the screw flange by its friction disk (eq. 10, in
model/components/friction.py) and blocked against the housing by its pawl in one direction: the
upper pawl blocks positive (trim-up) rotation, the lower pawl negative rotation. So a compressive
load (which back-drives the screw upward) is held by the upper ratchet and a tensile load by the
lower one, as section 3.3.1 describes.

The pawl meets a tooth only after the circumferential clearance is taken up. ``ref`` is the wheel
angle at which the pawl touches the next tooth: contact when the wheel passes it in the blocking
direction (eq. 9). Moving in the free direction the pawl ratchets over the teeth, so the free play
ahead of the wheel never exceeds the clearance (the reference follows the wheel).
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def pawl_upper(theta, omega, ref, clearance, k_p, d_p):
    """Upper pawl: blocks positive rotation. Returns (contact torque on the wheel, new ref).

    Eq. (8): T_c,u = k_p (penetration) + d_p * rate, active when the penetration is positive (eq. 9);
    the damping is clamped so the pawl never pulls.
    """
    if ref - theta > clearance:       # wheel moved the free (negative) way: pawl ratchets
        ref = theta + clearance
    pen = theta - ref
    if pen <= 0.0:
        return 0.0, ref
    t = k_p * pen + d_p * omega
    if t < 0.0:
        t = 0.0
    return -t, ref


@njit(cache=True, inline="always")
def pawl_lower(theta, omega, ref, clearance, k_p, d_p):
    """Lower pawl: blocks negative rotation. Returns (contact torque on the wheel, new ref)."""
    if theta - ref > clearance:       # wheel moved the free (positive) way: pawl ratchets
        ref = theta - clearance
    pen = ref - theta
    if pen <= 0.0:
        return 0.0, ref
    t = k_p * pen - d_p * omega
    if t < 0.0:
        t = 0.0
    return t, ref
