"""Motor and drive electronics (MCE + EMCU loops), paper section 2; MCE/EM detail per its ref. 21.

Equivalent DC (q-axis) model of the PMSM: L_s di/dt = u - R_s i - k_e omega_m, torque k_t i, with the
inverter voltage bounded by the DC bus U_dc and the current command bounded by I_max. The current
loop is a PI by pole cancellation (Kp = L_s omega_i, Ki = R_s omega_i); the speed loop a PI on the
motor speed (gains designed in model/control_design.py). Both loops run at the EMCU sample rate with
conditional-integration anti-windup.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def pi_step(err, integ, kp, ki, dt, lo, hi):
    """Discrete PI with clamping anti-windup; returns (output, new integrator)."""
    out = kp * err + integ
    if out > hi:
        if err < 0.0:
            integ += ki * err * dt
        return hi, integ
    if out < lo:
        if err > 0.0:
            integ += ki * err * dt
        return lo, integ
    integ += ki * err * dt
    return out, integ


@njit(cache=True, inline="always")
def current_step(cur, u, omega_m, R, L, k_e, dt):
    """Advance the phase current one step (implicit in the resistive term)."""
    return (cur + dt / L * (u - k_e * omega_m)) / (1.0 + dt * R / L)
