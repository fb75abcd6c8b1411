"""What each metric reads from a simulation result, and the run-wide figures rebuilt from channels.

The compiled kernel computes run-wide figures (peaks, detection and brake clocks, freeze drift) at
its full step and logs switching events; a model built elsewhere gives time series at its
communication points and, perhaps, some figures of its own. ``METRIC_NEEDS`` says which channels
and figures each metric of :mod:`verification.evidence.metric_registry` reads;
:func:`figures_from_channels` rebuilds the figures a model does not give from its channels (at the
communication step's resolution) and :func:`events_from_channels` the ratchet, detection and brake
events. A metric whose needs the model cannot meet is "not applicable" (never a pass).
"""
from __future__ import annotations

import math

import numpy as np

# Public channels (model/result.py) and their units (the name's suffix).
CHANNEL_UNITS: dict[str, str] = {
    "speed_cmd_mm_s": "mm/s", "trim_speed_mm_s": "mm/s", "load_force_N": "N", "motor_current_A": "A",
    "motor_speed_rpm": "r/min", "rvdt_speed_rpm": "r/min", "nut_position_mm": "mm", "lvdt_secondary_mm": "mm",
    "lvdt_nut_mm": "mm", "ratchet_upper_blocked": "-", "ratchet_lower_blocked": "-",
    "noback_upper_torque_Nm": "N*m", "noback_lower_torque_Nm": "N*m", "motor_torque_Nm": "N*m",
    "torque_limiter_slip_deg": "deg", "primary_path_force_N": "N", "secondary_path_force_N": "N",
    "brake_engaged": "-", "screw_torque_Nm": "N*m", "noback_axial_mm": "mm", "noback_upper_normal_N": "N",
    "noback_lower_normal_N": "N", "frozen": "-", "speed_discrepancy_rpm": "r/min", "screw_axial_mm": "mm",
    "speed_ref_mm_s": "mm/s",
}
INPUT_CHANNELS = ("speed_cmd_mm_s", "load_force_N")  # the master knows what it applied

# Run-wide figures (SimResult.summary keys the metrics read) and their SI units.
FIGURE_UNITS: dict[str, str] = {
    "peak_cur": "A", "peak_T_em": "N*m", "peak_T_tl": "N*m", "peak_T_bs": "N*m", "slip_total": "rad", "peak_F_sec": "N",
    "peak_F_prim": "N", "max_lvdt": "m", "max_disc": "rad/s", "det_time": "s", "monitor": "-", "frozen": "-",
    "brake1_time": "s", "brake2_time": "s", "x_freeze": "m", "x_detect": "m", "post_freeze_drift": "m",
}

# Channels from which each figure can be rebuilt (None: it cannot; the model must give it).
FIGURE_FROM: dict[str, tuple[str, ...] | None] = {
    "peak_cur": ("motor_current_A",), "peak_T_em": ("motor_torque_Nm",), "peak_T_tl": ("screw_torque_Nm",),
    "peak_T_bs": None,  # the ball contact torque is not logged: the model must give the figure
    "slip_total": ("torque_limiter_slip_deg",), "peak_F_sec": ("secondary_path_force_N",),
    "peak_F_prim": ("primary_path_force_N",), "max_lvdt": ("lvdt_secondary_mm", "lvdt_nut_mm", "frozen"),
    "max_disc": ("speed_discrepancy_rpm", "frozen"), "det_time": ("frozen",),
    "monitor": None,  # which monitor fired is not in any channel
    "frozen": ("frozen", "brake_engaged"), "brake1_time": ("brake_engaged",), "brake2_time": ("brake_engaged",),
    "x_detect": ("frozen", "nut_position_mm"),
    "x_freeze": ("frozen", "brake_engaged", "motor_speed_rpm", "nut_position_mm"),
    "post_freeze_drift": ("frozen", "brake_engaged", "motor_speed_rpm", "nut_position_mm"),
}

_TRACK = ("speed_cmd_mm_s", "trim_speed_mm_s", "frozen")
_CURRENT = ("speed_cmd_mm_s", "load_force_N", "motor_current_A", "frozen")

# metric -> (channels, figures) it reads (verification/evidence/case_run.py, metrics.py).
METRIC_NEEDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "I_mo_A": (_CURRENT, ()), "I_ma_A": (_CURRENT, ()),
    "E_vmax_pct": (_TRACK, ()), "E_vmean_pct": (_TRACK, ()),
    "t_bf_l_s": (("ratchet_lower_blocked",), ()), "t_fb_l_s": (("ratchet_lower_blocked",), ()),
    "t_bf_u_s": (("ratchet_upper_blocked",), ()), "t_fb_u_s": (("ratchet_upper_blocked",), ()),
    "peak_motor_current_A": ((), ("peak_cur",)), "current_limit_A": ((), ()),
    "peak_motor_torque_Nm": ((), ("peak_T_em",)), "peak_screw_torque_Nm": ((), ("peak_T_tl",)),
    "torque_limiter_setting_Nm": ((), ()), "torque_limiter_slip_deg": ((), ("slip_total",)),
    "secondary_path_peak_force_N": ((), ("peak_F_sec",)), "primary_path_peak_force_N": ((), ("peak_F_prim",)),
    "secondary_path_held_force_N": (("frozen", "secondary_path_force_N"), ()),
    "max_lvdt_variation_mm": ((), ("max_lvdt",)), "max_speed_discrepancy_rpm": ((), ("max_disc",)),
    "max_hold_drift_um": (("nut_position_mm",), ()),
    "reversal_lost_motion_mm": (("speed_cmd_mm_s", "rvdt_speed_rpm"), ()),
    "load_path_damping_Ns_m": (("speed_cmd_mm_s", "noback_axial_mm", "primary_path_force_N"), ()),
    "detected": ((), ("det_time",)), "monitor": ((), ("det_time", "monitor")),
    "detection_time_s": ((), ("det_time",)), "frozen": ((), ("frozen",)),
    "post_freeze_drift_mm": ((), ("frozen", "post_freeze_drift")),
    "freeze_stopping_distance_mm": ((), ("frozen", "det_time", "x_freeze", "x_detect")),
    "detection_travel_mm": (("rvdt_speed_rpm",), ("det_time",)),
    "false_alarms": ((), ("det_time",)), "brake_engage_skew_s": ((), ("brake1_time", "brake2_time")),
    "brake_engage_skew_worst_s": ((), ("brake1_time", "brake2_time")), "peak_ball_torque_Nm": ((), ("peak_T_bs",)),
    "E_shaper_max_pct": (_TRACK + ("speed_ref_mm_s",), ()), "E_drive_max_pct": (_TRACK + ("speed_ref_mm_s",), ()),
}

FROZEN_SPEED_RAD_S = 0.5  # the kernel's "drive stopped" test for the freeze position (model/drivetrain.py)


def available_figures(channels: set[str], given: set[str]) -> set[str]:
    """Figures the model gives itself, plus those its channels rebuild."""
    out = set(given)
    for name, src in FIGURE_FROM.items():
        if src is not None and set(src) <= channels:
            out.add(name)
    return out


def missing_needs(metric: str, channels: set[str], figures: set[str]) -> list[str]:
    """What a metric needs that the model cannot give ([] when the metric is applicable)."""
    if metric not in METRIC_NEEDS:
        return []
    chans, figs = METRIC_NEEDS[metric]
    return [f"channel '{c}'" for c in chans if c not in channels] + [f"figure '{f}'" for f in figs if f not in figures]


def _first_time(t: np.ndarray, mask: np.ndarray) -> float:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else -1.0


def figures_from_channels(t: np.ndarray, ch: dict[str, np.ndarray], wanted: set[str]) -> dict[str, float]:
    """Run-wide figures (SI, as SimResult.summary) rebuilt from the time series, for ``wanted`` names.

    Same definitions as the kernel's, sampled at the rows instead of every step: peaks of |x|; the
    slip as the total variation of the limiter angle; LVDT and discrepancy maxima before the freeze;
    detection at the first frozen row; brake clocks where ``brake_engaged`` reaches 1 and 2; the freeze
    position where both brakes hold and the motor has stopped after a detection.
    """
    out: dict[str, float] = {}
    frozen = ch["frozen"] > 0.5 if "frozen" in ch else np.zeros(len(t), bool)
    live = ~frozen

    def peak(name, scale=1.0):
        return float(np.max(np.abs(ch[name]))) * scale if len(t) else 0.0

    for name in sorted(wanted):
        if name == "peak_cur":
            out[name] = peak("motor_current_A")
        elif name == "peak_T_em":
            out[name] = peak("motor_torque_Nm")
        elif name == "peak_T_tl":
            out[name] = peak("screw_torque_Nm")
        elif name == "slip_total":
            out[name] = float(np.sum(np.abs(np.diff(ch["torque_limiter_slip_deg"])))) * math.pi / 180.0
        elif name == "peak_F_sec":
            out[name] = peak("secondary_path_force_N")
        elif name == "peak_F_prim":
            out[name] = peak("primary_path_force_N")
        elif name == "max_lvdt":
            lv = np.maximum(np.abs(ch["lvdt_secondary_mm"]), np.abs(ch["lvdt_nut_mm"]))[live]
            out[name] = float(np.max(lv)) * 1e-3 if lv.size else 0.0
        elif name == "max_disc":
            d = np.abs(ch["speed_discrepancy_rpm"])[live]
            out[name] = float(np.max(d)) * 2 * math.pi / 60.0 if d.size else 0.0
        elif name == "det_time":
            out[name] = _first_time(t, frozen)
        elif name == "brake1_time":
            out[name] = _first_time(t, ch["brake_engaged"] >= 0.5)
        elif name == "brake2_time":
            out[name] = _first_time(t, ch["brake_engaged"] >= 1.5)
        elif name == "frozen":
            out[name] = 1.0 if (len(t) and frozen[-1] and ch["brake_engaged"][-1] >= 1.5) else 0.0
        elif name == "x_detect":
            k = np.flatnonzero(frozen)
            out[name] = float(ch["nut_position_mm"][k[0]]) * 1e-3 if k.size else 0.0
        elif name in ("x_freeze", "post_freeze_drift"):
            w = np.abs(ch["motor_speed_rpm"]) * 2 * math.pi / 60.0
            hold = frozen & (ch["brake_engaged"] >= 1.5) & (w < FROZEN_SPEED_RAD_S)
            k = np.flatnonzero(hold)
            if k.size:
                x = ch["nut_position_mm"] * 1e-3
                xf = float(x[k[0]])
                out["x_freeze"] = xf
                out["post_freeze_drift"] = float(np.max(np.abs(x[k[0]:] - xf)))
            else:
                out["x_freeze"], out["post_freeze_drift"] = math.nan, 0.0
    return {k: v for k, v in out.items() if k in wanted}


def events_from_channels(t: np.ndarray, ch: dict[str, np.ndarray]) -> list[tuple[float, str, float]]:
    """Ratchet switching events at the rows where a blocked state changes (the kernel samples them at
    its log rows too), detection at the first frozen row, brake engagements; sorted by time."""
    ev: list[tuple[float, str, float]] = []
    for side in ("upper", "lower"):
        name = f"ratchet_{side}_blocked"
        if name not in ch or len(t) < 2:
            continue
        s = ch[name] > 0.5
        for i in np.flatnonzero(s[1:] != s[:-1]) + 1:
            ev.append((float(t[i]), f"{side}_{'blocked' if s[i] else 'free'}", 0.0))
    if "frozen" in ch:
        td = _first_time(t, ch["frozen"] > 0.5)
        if td >= 0:
            ev.append((td, "detected", 0.0))
    if "brake_engaged" in ch:
        for level, name in ((0.5, "brake1"), (1.5, "brake2")):
            tb = _first_time(t, ch["brake_engaged"] >= level)
            if tb > 0:
                ev.append((tb, name, 1.0))
    return sorted(ev)
