"""Performance indexes and requirement metrics computed from one simulation result.

Every metric reads the :class:`model.result.SimResult`; nothing re-runs a simulation.
Definitions follow the paper's section 5 wording where it has one.
"""
from __future__ import annotations

import numpy as np

from thsa_verify.model.result import SimResult

MIN_SPEED_FRACTION = 0.05   # of the command amplitude: below it the trim is "stopped"
MIN_LOAD_N = 1000.0         # = 2 F_p: below it the no-back is in its preload regime, the load neither aids nor opposes
LOG_TIME_EPS_S = 1e-9       # log sample times are i * log_dt in floating point (3000 * 1e-3 = 3.0000000000000004)


def in_window(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Samples of the closed window [t0, t1] s, the edges taken to the log's floating-point sample times
    (a strict ``t <= t1`` would drop the last sample of a window that ends with the trace)."""
    return (t >= t0 - LOG_TIME_EPS_S) & (t <= t1 + LOG_TIME_EPS_S)


def screw_travel_since_mm(result: SimResult, t0: float, lead_m: float) -> np.ndarray:
    """Screw travel from ``t0`` on, nut-equivalent (mm), 0 before it: lead l_s (Table 2) x the sum of
    |RVDT speed| / 60 x the log step. With the nut locked by a jam this is the screw's axial walk through the
    compliant load path (eq. 7) that THSA-SAF-011 bounds; the scalar ``detection_travel_mm`` and the STL
    signal ``fault_travel_mm`` are both read from it."""
    t = result.t
    if len(t) < 2:
        return np.zeros_like(t, dtype=float)
    rev_per_s = np.where(t >= t0 - LOG_TIME_EPS_S, np.abs(result["rvdt_speed_rpm"]) / 60.0, 0.0)
    return np.cumsum(rev_per_s) * float(t[1] - t[0]) * float(lead_m) * 1e3


def _active(result: SimResult) -> np.ndarray:
    """Samples before any freeze (after it the actuator is not tracking)."""
    return result["frozen"] < 0.5


def operating_phases(result: SimResult, amplitude: float):
    """Boolean masks (aiding, opposing) over the samples.

    The load is aiding when it pushes in the direction of the commanded motion (it would back-drive
    the actuator that way): F_L * v_cmd < 0 with F_L tensile positive; opposing when F_L * v_cmd > 0.
    Samples with |v_cmd| under 5 % of the amplitude or |F_L| under 2 F_p count as neither.
    """
    v, f = result["speed_cmd_mm_s"], result["load_force_N"]
    moving = np.abs(v) >= MIN_SPEED_FRACTION * amplitude
    loaded = np.abs(f) >= MIN_LOAD_N
    base = moving & loaded & _active(result)
    return base & (f * v < 0), base & (f * v > 0)


def mean_current(result: SimResult, mask: np.ndarray) -> float | None:
    """Mean motor phase current over the masked samples (A, paper sign), None if the phase never occurs."""
    if not mask.any():
        return None
    return float(np.mean(result["motor_current_A"][mask]))


def I_mo(result: SimResult, amplitude: float) -> float | None:
    """"Mean motor current under opposing conditions" (I_mo, Tables 3-4)."""
    return mean_current(result, operating_phases(result, amplitude)[1])


def I_ma(result: SimResult, amplitude: float) -> float | None:
    """"Mean motor current under aiding conditions" (I_ma, Tables 3-4)."""
    return mean_current(result, operating_phases(result, amplitude)[0])


def tracking_error(result: SimResult) -> np.ndarray:
    return result["speed_cmd_mm_s"] - result["trim_speed_mm_s"]


def E_vmax(result: SimResult, amplitude: float) -> float | None:
    """"Maximum tracking error of trim speed" (E_vmax): max |v_cmd - v_trim| in % of the command amplitude."""
    if amplitude <= 0:
        return None
    e = tracking_error(result)[_active(result)]
    return float(np.max(np.abs(e)) / amplitude * 100.0) if e.size else None


def E_vmean(result: SimResult, amplitude: float) -> float | None:
    """"Mean tracking error of trim speed" (E_vmean): |mean(v_cmd - v_trim)| in % of the command amplitude."""
    if amplitude <= 0:
        return None
    e = tracking_error(result)[_active(result)]
    return float(abs(np.mean(e)) / amplitude * 100.0) if e.size else None


def shaper_split(result: SimResult, amplitude: float) -> dict[str, float | None]:
    """E_vmax split into the command shaper's lag (command vs the shaped reference the speed loop follows)
    and the drive's own tracking (shaped reference vs trim speed), both in % of the amplitude."""
    if amplitude <= 0 or "speed_ref_mm_s" not in result.channels:
        return {"E_shaper_max_pct": None, "E_drive_max_pct": None}
    act = _active(result)
    ref = result["speed_ref_mm_s"][act]
    if not ref.size:
        return {"E_shaper_max_pct": None, "E_drive_max_pct": None}
    lag = np.max(np.abs(result["speed_cmd_mm_s"][act] - ref)) / amplitude * 100.0
    drive = np.max(np.abs(ref - result["trim_speed_mm_s"][act])) / amplitude * 100.0
    return {"E_shaper_max_pct": round(float(lag), 6), "E_drive_max_pct": round(float(drive), 6)}


def switching_clocks(result: SimResult) -> dict[str, float | None]:
    """t_bf,l / t_bf,u: first switch of the lower / upper ratchet-pawl from 'blocked' to 'freewheeling';
    t_fb,l / t_fb,u: the opposite switch (section 5). None when the switch never happens."""
    return {
        "t_bf_l_s": result.first_event("lower_free"),
        "t_bf_u_s": result.first_event("upper_free"),
        "t_fb_l_s": result.first_event("lower_blocked"),
        "t_fb_u_s": result.first_event("upper_blocked"),
    }


def paper_indexes(result: SimResult, amplitude: float) -> dict[str, float | None]:
    out = {"I_mo_A": I_mo(result, amplitude), "I_ma_A": I_ma(result, amplitude),
           "E_vmax_pct": E_vmax(result, amplitude), "E_vmean_pct": E_vmean(result, amplitude)}
    out.update(switching_clocks(result))
    return {k: (None if v is None else round(float(v), 6)) for k, v in out.items()}

