"""Spring-damper contacts behind a clearance (ElastoBacklash-style, no pulling)."""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def backlash_contact(e, de, half_gap, k, d):
    """Force of a bilateral contact with free play ``half_gap`` on each side.

    Returns the force along ``e`` (positive when ``e`` exceeds ``+half_gap``) and whether the
    contact is closed. As in Modelica's ElastoBacklash, the damping force is clamped so the contact
    force never changes sign while in contact (the contact pushes, it does not pull).
    """
    if e > half_gap:
        f = k * (e - half_gap) + d * de
        return (f if f > 0.0 else 0.0), True
    if e < -half_gap:
        f = k * (e + half_gap) + d * de
        return (f if f < 0.0 else 0.0), True
    return 0.0, False

