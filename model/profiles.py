"""Time profiles of the scenario inputs: trim speed command and load force.

A profile is a small mapping (``shape`` plus its parameters, values in the case file's units);
``sample(profile, t, scale)`` evaluates it on a time grid and returns SI values (``scale`` converts
the file's unit: 1e-3 for mm/s, 1 for N). Shapes: constant, trapezoid, triangle, sine, steps, ramp,
points (piecewise linear). Every shape accepts ``start_s`` (before it the profile holds 0, or its
``offset``) and ``delay_s`` (a transport delay: e.g. a load generator whose realised force lags
its demand).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

SHAPES = {
    "constant": {"required": ("value",), "optional": ()},
    "trapezoid": {"required": ("amplitude", "accel"), "optional": ("start_s", "hold_s", "delay_s")},
    "triangle": {"required": ("amplitude", "period_s"), "optional": ("start_s", "delay_s", "cycles", "offset")},
    "sine": {"required": ("amplitude", "period_s"), "optional": ("start_s", "delay_s", "cycles", "offset")},
    "steps": {"required": ("steps",), "optional": ("delay_s",)},
    "ramp": {"required": ("to",), "optional": ("from", "start_s", "end_s", "delay_s")},
    "points": {"required": ("points",), "optional": ("delay_s",)},
}


class ProfileError(ValueError):
    pass


def validate(profile, where: str) -> None:
    if not isinstance(profile, dict):
        raise ProfileError(f"{where}: a profile must be a mapping with a 'shape'")
    shape = profile.get("shape")
    if shape not in SHAPES:
        raise ProfileError(f"{where}.shape: unknown shape {shape!r} (shapes: {', '.join(SHAPES)})")
    spec = SHAPES[shape]
    allowed = set(spec["required"]) | set(spec["optional"]) | {"shape"}
    for key in profile:
        if key not in allowed:
            raise ProfileError(f"{where}.{key}: unknown field for shape '{shape}' (fields: {', '.join(sorted(allowed - {'shape'}))})")
    for key in spec["required"]:
        if key not in profile:
            raise ProfileError(f"{where}.{key}: required for shape '{shape}'")
    for key, val in profile.items():
        if key in ("shape", "steps", "points"):
            continue
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(float(val)):
            raise ProfileError(f"{where}.{key}: expected a number, got {val!r}")
    if shape == "trapezoid" and float(profile["accel"]) <= 0:
        raise ProfileError(f"{where}.accel: must be positive")
    if shape in ("triangle", "sine") and float(profile["period_s"]) <= 0:
        raise ProfileError(f"{where}.period_s: must be positive")
    if shape in ("steps", "points"):
        rows = profile[shape]
        if not isinstance(rows, list) or not rows or not all(isinstance(r, list) and len(r) == 2 for r in rows):
            raise ProfileError(f"{where}.{shape}: expected a list of [time_s, value] pairs")
        try:
            times = [float(r[0]) for r in rows]
            [float(r[1]) for r in rows]
        except (TypeError, ValueError):
            raise ProfileError(f"{where}.{shape}: times and values must be numbers") from None
        if any(b < a for a, b in zip(times, times[1:])):
            raise ProfileError(f"{where}.{shape}: times must not decrease")


@njit(cache=True, inline="always")
def _triangle_at(phase):
    """Triangle wave of unit amplitude: 0 at phase 0, +1 at 0.25, 0 at 0.5, -1 at 0.75."""
    ph = phase % 1.0                      # Python's (and np.mod's) floor modulo: in [0, 1)
    return 4.0 * ph if ph < 0.25 else (2.0 - 4.0 * ph if ph < 0.75 else 4.0 * ph - 4.0)


@njit(cache=True)
def _triangle_fill(t, delay, t0, per, amp, offset, limited, cycles, scale, out):
    """``out`` = the triangle profile on the grid ``t`` (``cycles`` of it if ``limited``), in one compiled pass
    with the doubles of numpy's expression (np.where over np.mod built about ten temporaries of the whole grid:
    12 ms of 5.2's 245 001 EMCU samples, more than the adaptive solver's whole run)."""
    for i in range(t.shape[0]):
        tau = (t[i] - delay) - t0
        y = offset + amp * _triangle_at(tau / per)
        if not (tau >= 0.0 and (not limited or tau <= cycles * per)):
            y = offset
        out[i] = y * scale


@njit(cache=True, inline="always")
def _clip01(x):
    """np.clip(x, 0, 1), NaN kept."""
    if x < 0.0:
        return 0.0
    if x > 1.0:
        return 1.0
    return x


@njit(cache=True, error_model="numpy")
def _trapezoid_fill(t, delay, t0, t_ramp, hold, amp, scale, out):
    """``out`` = the trapezoid profile on the grid ``t``, one compiled pass with the doubles of numpy's
    clip expression (an amplitude of 0 divides by a zero ramp time as numpy does: inf, NaN at tau = 0)."""
    for i in range(t.shape[0]):
        tau = (t[i] - delay) - t0
        up = _clip01(tau / t_ramp)
        down = _clip01((tau - t_ramp - hold) / t_ramp)
        out[i] = (amp * (up - down)) * scale


def _on_grid(fill, t, *args):
    """A compiled ``fill(grid, *args, out)`` on the time grid ``t`` (any shape, a scalar too)."""
    tt = np.asarray(t, dtype=float)
    out = np.empty(tt.shape)
    fill(np.ascontiguousarray(tt).reshape(-1), *args, out.reshape(-1))
    return out


def sample(profile: dict, t: np.ndarray, scale: float = 1.0, duration: float | None = None) -> np.ndarray:
    shape = profile["shape"]
    g = lambda k, d=0.0: float(profile.get(k, d))  # noqa: E731
    if shape == "triangle":
        return _on_grid(_triangle_fill, t, g("delay_s"), g("start_s"), g("period_s"), g("amplitude"), g("offset"),
                        "cycles" in profile, g("cycles"), float(scale))
    if shape == "constant":               # the same doubles as the grid of value times scale, one array
        return np.full(np.shape(t), g("value") * float(scale))
    if shape == "trapezoid":
        amp, acc, t0 = g("amplitude"), g("accel"), g("start_s")
        t_ramp = abs(amp) / acc
        hold = g("hold_s", math.inf) if "hold_s" in profile else math.inf
        if not math.isfinite(hold) and duration is not None:
            hold = max(duration - t0 - 2 * t_ramp - 0.5, 0.0)
        return _on_grid(_trapezoid_fill, t, g("delay_s"), t0, t_ramp, hold, amp, float(scale))
    t = np.asarray(t, dtype=float) - float(profile.get("delay_s", 0.0))
    if shape == "sine":
        amp, per, t0 = g("amplitude"), g("period_s"), g("start_s")
        tau = t - t0
        w = np.sin(2 * np.pi * tau / per)
        y = g("offset") + amp * w
        active = tau >= 0
        if "cycles" in profile:
            active &= tau <= g("cycles") * per
        y = np.where(active, y, g("offset"))
    elif shape == "steps":
        rows = sorted(profile["steps"], key=lambda r: float(r[0]))
        times = np.array([float(r[0]) for r in rows])
        vals = np.array([float(r[1]) for r in rows])
        idx = np.searchsorted(times, t, side="right") - 1
        y = np.where(idx >= 0, vals[np.clip(idx, 0, None)], 0.0)
    elif shape == "ramp":
        a, b = g("from"), g("to")
        t0, t1 = g("start_s"), g("end_s", g("start_s") + 1.0)
        frac = np.clip((t - t0) / max(t1 - t0, 1e-9), 0.0, 1.0)
        y = a + (b - a) * frac
    elif shape == "points":
        rows = profile["points"]
        times = np.array([float(r[0]) for r in rows])
        vals = np.array([float(r[1]) for r in rows])
        y = np.interp(t, times, vals)
    else:  # pragma: no cover - validate() rejects it
        raise ProfileError(f"unknown shape {shape!r}")
    return y * scale


def amplitude(profile: dict) -> float:
    """Command amplitude used to normalise tracking errors (file units)."""
    shape = profile["shape"]
    if shape in ("trapezoid", "triangle", "sine"):
        return abs(float(profile["amplitude"]))
    if shape == "constant":
        return abs(float(profile["value"]))
    if shape == "steps":
        return max(abs(float(r[1])) for r in profile["steps"])
    if shape == "points":
        return max(abs(float(r[1])) for r in profile["points"])
    if shape == "ramp":
        return max(abs(float(profile.get("from", 0.0))), abs(float(profile["to"])))
    return 0.0
