"""The signal catalogue: every name an STL criterion may bind a formula variable to.

A signal is one array over the simulation log's sample times (``SimResult.t``, the fixed log
step, ``solver.log_dt``), with a unit and a kind. Logged channels are taken as they are; derived
signals (fault onset, brake and monitor states, drifts, tracking error) are computed from logged
channels and switching events only, so monitoring needs nothing from the kernel that ``verify run``
does not already record.

Booleans are encoded as +1 (true) / -1 (false): a bare boolean in a formula then has robustness
+-1, the score boolean scalar criteria get (:func:`verification.evidence.evaluate.judge`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from thsa_verify.verification.evidence.metrics import LOG_TIME_EPS_S, MIN_SPEED_FRACTION, in_window, screw_travel_since_mm

BOOL, FLOAT = "bool", "float"
STEADY_ACCEL_MM_S2 = 0.5  # |d v_cmd / dt| below this (mm/s^2) counts as a constant command ('cruising')


@dataclass(frozen=True)
class Signal:
    name: str
    unit: str
    kind: str
    description: str
    compute: Callable  # (SimResult, Case) -> np.ndarray over result.t


def _b(mask) -> np.ndarray:
    return np.where(np.asarray(mask, dtype=bool), 1.0, -1.0)


def _after(t: np.ndarray, t0: float | None) -> np.ndarray:
    return _b(np.zeros_like(t, dtype=bool) if t0 is None else t >= t0 - LOG_TIME_EPS_S)


def _first_fault(res) -> float | None:
    times = [float(f["time_s"]) for f in (res.faults or []) if isinstance(f.get("time_s"), (int, float))]
    return min(times) if times else None


def _detected(res, code: float | None = None) -> float | None:
    for t, name, value in res.events:
        if name == "detected" and (code is None or int(round(value)) == code):
            return t
    return None


def hold_window(case, duration: float) -> tuple[float, float]:
    """The hold window of a case: ``hold_window_s`` or the default of the scalar ``max_hold_drift_um``."""
    raw = getattr(case, "raw", {}) or {}
    t0, t1 = raw.get("hold_window_s") or [min(1.0, duration / 2), duration]
    return float(t0), float(t1)


def _hold_drift_um(res, case) -> np.ndarray:
    t0, _t1 = hold_window(case, float(res.t[-1]))
    x = res["nut_position_mm"]
    k = int(np.clip(np.searchsorted(res.t, t0 - LOG_TIME_EPS_S), 0, len(x) - 1))
    return np.where(res.t >= res.t[k], (x - x[k]) * 1e3, 0.0)


def _in_hold(res, case) -> np.ndarray:
    t0, t1 = hold_window(case, float(res.t[-1]))
    return _b(in_window(res.t, t0, t1))  # the samples the scalar max_hold_drift_um reads


def _freeze_drift_mm(res, _case) -> np.ndarray:
    both = res["brake_engaged"] >= 1.5
    x = res["nut_position_mm"]
    if not both.any():
        return np.zeros_like(x)
    k = int(np.argmax(both))
    return np.where(np.arange(len(x)) >= k, x - x[k], 0.0)


def _fault_travel_mm(res, _case) -> np.ndarray:
    """Screw travel since the first fault's onset, nut-equivalent (mm), 0 before it.

    The screw's turns are the RVDT's: lead l_s (Table 2, ``SimResult.screw_lead_m``) x the sum of
    |RVDT speed| / 60 x the log step from the onset on; the same sum as the scalar
    ``detection_travel_mm`` (case_run.py), so at the detection sample the two agree. With the nut locked
    by a jam this is the axial walk of the screw through the compliant load path (eq. 7) that THSA-SAF-011
    bounds at 5.5 mm. A model that does not give the lead cannot give the signal (KeyError: not applicable).
    """
    if getattr(res, "screw_lead_m", None) is None:
        raise KeyError("screw_lead_m")
    t0 = _first_fault(res)
    if t0 is None:
        return np.zeros_like(res.t, dtype=float)
    return screw_travel_since_mm(res, t0, res.screw_lead_m)


def _amplitude(case) -> float:
    return max(float(getattr(case, "amplitude_mm_s", 0.0) or 0.0), 1e-9)


def _speed_error_pct(res, case) -> np.ndarray:
    return (res["speed_cmd_mm_s"] - res["trim_speed_mm_s"]) / _amplitude(case) * 100.0


def _moving(res, case) -> np.ndarray:
    return np.abs(res["speed_cmd_mm_s"]) >= MIN_SPEED_FRACTION * _amplitude(case)


def _cruising(res, case) -> np.ndarray:
    v = res["speed_cmd_mm_s"]
    acc = np.gradient(v, res.t) if len(v) > 1 else np.zeros_like(v)
    return _b(_moving(res, case) & (np.abs(acc) <= STEADY_ACCEL_MM_S2) & (res["frozen"] < 0.5))


def _drive_off(res, case) -> np.ndarray:
    scen = getattr(case, "scenario", None)
    off = not bool(getattr(scen, "drive", True))
    return _b(np.full(len(res.t), off) | (res["frozen"] > 0.5))


_CHANNEL_UNITS = {
    "speed_cmd_mm_s": ("mm/s", "FCC trim speed command (positive = trim up)"),
    "trim_speed_mm_s": ("mm/s", "trim (nut) speed"),
    "load_force_N": ("N", "aerodynamic load on the surface (positive = tensile)"),
    "motor_current_A": ("A", "motor phase current (paper sign)"),
    "motor_speed_rpm": ("rpm", "motor speed"),
    "rvdt_speed_rpm": ("rpm", "screw speed measured by the RVDT"),
    "nut_position_mm": ("mm", "surface (nut) position"),
    "lvdt_secondary_mm": ("mm", "secondary path clearance seen by the tie-bar LVDT"),
    "lvdt_nut_mm": ("mm", "secondary path clearance seen by the nut LVDT"),
    "motor_torque_Nm": ("N*m", "electromagnetic motor torque"),
    "screw_torque_Nm": ("N*m", "torque transmitted by the torque limiter to the screw"),
    "torque_limiter_slip_deg": ("deg", "torque limiter slip angle"),
    "primary_path_force_N": ("N", "force through the primary load path"),
    "secondary_path_force_N": ("N", "force through the secondary load path"),
    "speed_discrepancy_rpm": ("rpm", "|RVDT speed - motor speed / i| seen by the jam monitor"),
    "brake_engaged": ("", "number of power-off brakes engaged (0, 1 or 2)"),
}
_CHANNEL_BOOLS = {
    "frozen": "both channels in fail/frozen state",
    "ratchet_upper_blocked": "upper no-back ratchet blocked",
    "ratchet_lower_blocked": "lower no-back ratchet blocked",
}


def _channel(name: str):
    return lambda res, _case: np.asarray(res[name], dtype=float)


def _channel_bool(name: str):
    return lambda res, _case: _b(np.asarray(res[name]) > 0.5)


def _catalogue() -> dict[str, Signal]:
    out = {n: Signal(n, u, FLOAT, d, _channel(n)) for n, (u, d) in _CHANNEL_UNITS.items()}
    out.update({n: Signal(n, "", BOOL, d, _channel_bool(n)) for n, d in _CHANNEL_BOOLS.items()})
    derived = [
        Signal("fault_active", "", BOOL, "an injected fault has occurred (from the first fault's onset on)",
               lambda r, c: _after(r.t, _first_fault(r))),
        Signal("brakes_both", "", BOOL, "both power-off brakes engaged (brake_engaged = 2)",
               lambda r, c: _b(r["brake_engaged"] >= 1.5)),
        Signal("brakes_released", "", BOOL, "no power-off brake engaged", lambda r, c: _b(r["brake_engaged"] < 0.5)),
        Signal("brake1_engaged", "", BOOL, "the first power-off brake has engaged (event brake1, latched)",
               lambda r, c: _after(r.t, r.first_event("brake1"))),
        Signal("brake2_engaged", "", BOOL, "the second power-off brake has engaged (event brake2, latched)",
               lambda r, c: _after(r.t, r.first_event("brake2"))),
        Signal("monitor_fired", "", BOOL, "a monitor has detected a fault (event detected, latched)",
               lambda r, c: _after(r.t, _detected(r))),
        Signal("jam_monitor_fired", "", BOOL, "the jam monitor has fired", lambda r, c: _after(r.t, _detected(r, 1))),
        Signal("load_path_monitor_fired", "", BOOL, "the load path (LVDT) monitor has fired",
               lambda r, c: _after(r.t, _detected(r, 2))),
        Signal("drive_off", "", BOOL, "the drive is off: the case runs unpowered, or the actuator is fail/frozen", _drive_off),
        Signal("hold_window", "", BOOL, "inside the case's hold window (hold_window_s)", _in_hold),
        Signal("hold_drift_um", "um", FLOAT, "surface displacement from its position at the start of the hold window",
               _hold_drift_um),
        Signal("freeze_drift_mm", "mm", FLOAT, "surface displacement since both brakes engaged (0 before)", _freeze_drift_mm),
        Signal("fault_travel_mm", "mm", FLOAT, "screw travel (nut-equivalent, from the RVDT and the screw lead) since the "
               "first fault's onset (0 before)", _fault_travel_mm),
        Signal("speed_error_pct", "%", FLOAT, "trim speed tracking error v_cmd - v_trim, % of the command amplitude",
               _speed_error_pct),
        Signal("tracking", "", BOOL, "commanded to move (|v_cmd| >= 5 % of the amplitude) and not frozen",
               lambda r, c: _b(_moving(r, c) & (r["frozen"] < 0.5))),
        Signal("cruising", "", BOOL, f"tracking a constant command (|dv_cmd/dt| <= {STEADY_ACCEL_MM_S2} mm/s^2)", _cruising),
    ]
    out.update({s.name: s for s in derived})
    return out


SIGNALS: dict[str, Signal] = _catalogue()


def compute(name: str, result, case) -> np.ndarray:
    """One catalogue signal over the result's sample times."""
    return np.asarray(SIGNALS[name].compute(result, case), dtype=float)
