"""Stick-slip friction that holds exactly at a fixed step: an elasto-plastic (reset-integrator) element.

The element carries an elastic presliding force ``f_el`` (a stiff bristle of stiffness ``k``). Each
step the bristle is loaded by the relative motion; while its force stays within the static limit the
contact sticks and the force is purely elastic, so a constant load below breakaway produces a
constant deflection and no creep. Past the limit the contact slides and the force is the kinetic
friction. Sliding sticks again when the trial force falls back inside the kinetic limit (velocity
reversal). This is the Karnopp idea expressed with a bristle (Haessig & Friedland 1991; Dupont et
al. 2002, elasto-plastic models), which the brief recommends for exact holding at a fixed step.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def elastoplastic(f_el, stuck, v, k, dt, f_static, f_kinetic):
    """Advance one friction contact.

    Parameters: ``f_el`` bristle force (N or N*m) and ``stuck`` flag from the previous step; ``v``
    relative velocity (positive loads the bristle positively); ``k`` presliding stiffness; ``dt``
    step; ``f_static`` breakaway limit; ``f_kinetic`` sliding friction magnitude at ``|v|``.
    Returns the new ``(f_el, stuck)``. The friction acting on the moving side is ``-f_el``.
    """
    trial = f_el + k * v * dt
    limit = f_static if stuck else f_kinetic
    if abs(trial) <= limit:
        return trial, True
    return math.copysign(f_kinetic, trial), False


@njit(cache=True, inline="always")
def stribeck(v, normal, mu_s, mu_c, v_st):
    """Eq. (10): T_f = [mu_c + (mu_s - mu_c) exp(-(v/v_st)^2)] |F| (magnitude; sign from the element).

    ``mu_s``, ``mu_c`` in metres (friction coefficient times effective disk radius, Table 2), so the
    result is a torque in N*m; ``v`` and ``v_st`` in rad/s. With mu_s == mu_c this is Coulomb friction.
    """
    r = v / v_st
    return (mu_c + (mu_s - mu_c) * math.exp(-r * r)) * abs(normal)
