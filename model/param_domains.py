"""Physical domains of the model's parameters: what a value must satisfy before the kernel sees it.

Every parameter of the THSA model is a physical magnitude that cannot be negative (masses, inertias,
stiffnesses, dampings, friction coefficients and radii, clearances, times, thresholds, electrical
constants). Those the equations divide by or that set a time constant must be strictly positive
(a gear ratio of 0 divides by zero in eq. 6's reflection of the load to the motor; a zero inertia or
stiffness has no dynamics). A few are bounded above by their physics: an efficiency is at most 1, the
ball screw's contact angle and a phase margin lie below 90 deg, a breakout ratio is at least 1.

A value outside its domain is bad input (one message naming the key and the domain, exit 2), never a
run: the review found ``gearbox.i=-78`` and ``noback.mu_s=-0.01`` simulated to a result, ``gearbox.i=0``
a ZeroDivisionError traceback and ``motor.J_m=-1`` a misleading control-design message.
"""
from __future__ import annotations

import math

# Units whose quantities are strictly positive wherever the model uses them (inertia, mass, stiffness,
# inductance, resistance, motor constants, supply voltage, bandwidth).
POSITIVE_UNITS = {"kg", "kg*m^2", "N/m", "N*m/deg", "N*m/rad", "mH", "H", "ohm", "N*m/A", "V*s/rad", "V", "rad/s"}
# Strictly positive although their unit admits zero elsewhere: ratios, limits, geometry, sample times.
POSITIVE_KEYS = {
    "gearbox.i", "gearbox.T_tl", "gearbox.eta", "motor.I_max", "motor.T_n", "screw.l_s", "screw.R_e", "screw.beta",
    "screw.v_slide", "noback.omega_st", "noback.T_block", "control.dt_ctrl", "control.pm_target", "control.a_cmd",
    "control.ccdl_period", "monitor.speed_filter_tau", "brake.T_POB", "dt", "log_dt",
}
# key -> (bound, whether the bound itself is admitted, why)
UPPER = {"gearbox.eta": (1.0, True, "an efficiency is at most 1"),
         "screw.beta": (90.0, False, "a contact angle is below 90 deg"),
         "control.pm_target": (90.0, False, "a PI loop's phase margin is below 90 deg")}
LOWER = {"gearbox.breakout_ratio": (1.0, "the breakout torque is at least the slip torque"),
         "motor.n_rotors": (1.0, "at least one rotor")}


def domain_problem(key: str, value: float, unit: str) -> str | None:
    """Why ``value`` (in ``unit``) is outside the physical domain of parameter ``key``; None when inside."""
    if not math.isfinite(value):
        return "must be a finite number"
    positive = key in POSITIVE_KEYS or unit in POSITIVE_UNITS
    if positive and not value > 0:
        return f"must be > 0 ({unit}); got {value:g}"
    if value < 0:
        return f"must be >= 0 ({unit}); got {value:g}"
    if key in UPPER:
        bound, closed, why = UPPER[key]
        if value > bound or (value == bound and not closed):
            return f"must be {'<=' if closed else '<'} {bound:g} ({why}); got {value:g}"
    if key in LOWER and value < LOWER[key][0]:
        bound, why = LOWER[key]
        return f"must be >= {bound:g} ({why}); got {value:g}"
    return None
