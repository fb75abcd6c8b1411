"""Evidence plots as deterministic inline SVG (matplotlib, no pyplot state).

Two kinds:

- ``case_svg``: the case overview, one panel per physical quantity (one unit per axis), fault
  injections as dashed lines named in the legend;
- ``criterion_svg``: what one criterion checked on one case: the channel the metric is computed
  from, the criterion's threshold as a line (a band for two-sided limits on a signed channel), the
  window the metric was taken over, the point that set the value, and the failing region shaded
  when the criterion failed. Metrics that are not read off one channel (booleans, analysis
  results, integrals) get no plot: their value row is the evidence.

Legends sit outside the axes (never on the data), there is no figure title above the panel titles,
and every figure's SVG ids carry the figure's own prefix (see :mod:`reports.svg`).
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from thsa_verify.reports.svg import RC, inline_svg  # noqa: E402

FAULT_COLOR = "#b00"
THRESHOLD_COLOR = "#c0392b"
WINDOW_COLOR = "#4a7fb0"
POINT_COLOR = "#111"

# (panel title, y label with unit, [(channel, legend, scale)]). A panel whose channels are all constant is left out.
PANELS: Sequence[tuple[str, str, Sequence[tuple[str, str, float]]]] = (
    ("Trim speed", "speed (mm/s)", (("speed_cmd_mm_s", "command", 1.0), ("trim_speed_mm_s", "trim speed", 1.0))),
    ("Load force and load paths", "force (kN)", (("load_force_N", "F_L", 1e-3), ("primary_path_force_N", "primary path", 1e-3),
                                                 ("secondary_path_force_N", "secondary path", 1e-3))),
    ("Motor phase current", "current (A)", (("motor_current_A", "phase current", 1.0),)),
    ("Nut position and secondary-path LVDT", "position (mm)", (("nut_position_mm", "nut", 1.0),
                                                                ("lvdt_secondary_mm", "LVDT secondary", 1.0))),
    ("Motor speed", "speed (rpm)", (("motor_speed_rpm", "motor", 1.0),)),
    ("RVDT speed and jam-monitor discrepancy", "speed (rpm)", (("rvdt_speed_rpm", "RVDT (gearbox output)", 1.0),
                                                              ("speed_discrepancy_rpm", "|RVDT - motor / i|", 1.0))),
    ("Motor torque", "torque (N*m)", (("motor_torque_Nm", "electromagnetic", 1.0),)),
    ("Torque transmitted by the torque limiter", "torque (N*m)", (("screw_torque_Nm", "transmitted torque", 1.0),)),
    ("Torque-limiter slip", "slip (deg)", (("torque_limiter_slip_deg", "slip", 1.0),)),
    ("No-back ratchets and brakes", "state (1 = on)", (("ratchet_upper_blocked", "upper ratchet blocked", 1.0),
                                                       ("ratchet_lower_blocked", "lower ratchet blocked", 1.0),
                                                       ("brake_engaged", "POBs engaged", 1.0))),
)

# metric -> (channel, scale to the plotted unit, y label, what the metric takes of the channel)
#   peak:  max |channel| over the run (threshold drawn at +-threshold)
#   hold:  max |x - x(t0)| over the case's hold window, x in um
#   detection: time from the first fault to detection, on the monitor's channel
#   tracking: max |command - trim speed| in % of the command amplitude
VIEWS: dict[str, tuple[str, float, float, str, str]] = {
    # metric: (channel, channel -> plotted unit, metric unit -> plotted unit, y label, kind)
    "peak_motor_current_A": ("motor_current_A", 1.0, 1.0, "motor phase current (A)", "peak"),
    "peak_motor_torque_Nm": ("motor_torque_Nm", 1.0, 1.0, "motor torque (N*m)", "peak"),
    "peak_screw_torque_Nm": ("screw_torque_Nm", 1.0, 1.0, "limiter torque (N*m)", "peak"),
    "secondary_path_peak_force_N": ("secondary_path_force_N", 1e-3, 1e-3, "secondary path (kN)", "peak"),
    "primary_path_peak_force_N": ("primary_path_force_N", 1e-3, 1e-3, "primary path (kN)", "peak"),
    "max_speed_discrepancy_rpm": ("speed_discrepancy_rpm", 1.0, 1.0, "|RVDT - motor / i| (rpm)", "peak"),
    "max_lvdt_variation_mm": ("lvdt_secondary_mm", 1.0, 1.0, "LVDT secondary (mm)", "peak"),
    "max_hold_drift_um": ("nut_position_mm", 1e3, 1.0, "nut drift (um)", "hold"),
    "detection_time_s": ("speed_discrepancy_rpm", 1.0, 1.0, "monitored signal", "detection"),
    "E_vmax_pct": ("tracking_error_mm_s", 1.0, 1.0, "tracking error (%)", "tracking"),
}
MONITOR_CHANNEL = {"jam": ("speed_discrepancy_rpm", "|RVDT - motor / i| (rpm)"),
                   "load_path": ("lvdt_secondary_mm", "LVDT secondary (mm)")}


def _varies(y: Sequence[float]) -> bool:
    return len(y) > 1 and max(y) != min(y)


def _legend_outside(ax) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, borderaxespad=0.0, handlelength=1.6)


def case_svg(prefix: str, series: Mapping[str, tuple[Sequence[float], Sequence[float]]],
             faults: Sequence[Mapping] | Sequence[float] = ()) -> str:
    """Stacked panels of the channels present in ``series``; fault injections drawn as dashed lines."""
    panels = [(t, u, [c for c in chans if c[0] in series]) for t, u, chans in PANELS]
    panels = [p for p in panels if p[2] and any(_varies(series[c[0]][1]) for c in p[2])]
    if not panels:
        return ""
    marks = [(f, "fault injected") if isinstance(f, (int, float)) else
             (f.get("time_s"), f"{f.get('kind', 'fault')} injected".replace("_", " ")) for f in faults]
    marks = [(t, label) for t, label in marks if isinstance(t, (int, float))]
    with matplotlib.rc_context(RC):
        height = 1.45 * len(panels) + 0.6
        fig = Figure(figsize=(9.0, height))  # fixed margins in inches: constrained layout costs seconds per figure
        fig.subplots_adjust(left=0.8 / 9.0, right=1 - 2.1 / 9.0, top=1 - 0.3 / height, bottom=0.5 / height, hspace=0.55)
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, (ptitle, unit, chans) in zip(axes, panels):
            for name, label, scale in chans:
                t, y = series[name]
                ax.plot(t, [v * scale for v in y], linewidth=0.9, label=label)
            for ft, label in marks:
                ax.axvline(ft, color=FAULT_COLOR, linestyle="--", linewidth=0.8, label=label)
            ax.set_ylabel(unit)
            ax.set_title(ptitle, loc="left")
            ax.grid(True, linewidth=0.3)
            _legend_outside(ax)
        axes[-1].set_xlabel("time (s)")
        return inline_svg(fig, prefix)


def _signal(kind: str, channel: str, scale: float, series: Mapping, case: Mapping, crit: Mapping):
    """(t, y, window (t0, t1) or None, y label override) of what the metric was computed from."""
    if kind == "tracking":
        amp = case.get("amplitude_mm_s") or 0.0
        if channel not in series or not amp:
            return None
        t, y = series[channel]
        return np.asarray(t, float), np.asarray(y, float) / amp * 100.0, None, None
    if kind == "detection":
        monitor = (case.get("indexes") or {}).get("monitor")
        channel, label = MONITOR_CHANNEL.get(monitor, MONITOR_CHANNEL["jam"])
        if channel not in series:
            return None
        t, y = series[channel]
        return np.asarray(t, float), np.asarray(y, float), None, label
    if channel not in series:
        return None
    t, y = (np.asarray(v, float) for v in series[channel])
    if kind == "hold":
        t0, t1 = case.get("hold_window_s") or [min(1.0, t[-1] / 2), t[-1]]
        w = (t >= t0) & (t <= t1)
        if not w.any():
            return None
        return t, (y - y[w][0]) * scale, (float(t0), float(t1)), None
    return t, y * scale, None, None


def criterion_svg(prefix: str, case: Mapping, crit: Mapping, series: Mapping[str, Any]) -> str:
    """What ``crit`` checked on ``case`` (see module docstring); '' when the metric has no channel view."""
    view = VIEWS.get(crit.get("metric"))
    thr = crit.get("threshold")
    if view is None or not series or isinstance(thr, bool) or not isinstance(thr, (int, float)):
        return ""
    channel, scale, thr_scale, ylabel, kind = view
    got = _signal(kind, channel, scale, series, case, crit)
    if got is None:
        return ""
    t, y, window, label = got
    ylabel = label or ylabel
    op, failed = crit.get("op"), crit.get("status") == "fail"
    value = crit.get("value")
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(7.5, 2.4))
        fig.subplots_adjust(left=0.75 / 7.5, right=1 - 2.5 / 7.5, top=1 - 0.3 / 2.4, bottom=0.5 / 2.4)
        ax = fig.subplots()
        ax.plot(t, y, linewidth=0.9, color="#333", label=ylabel.split(" (")[0])
        ax.set_xlim(float(t[0]), float(t[-1]))
        if kind == "detection":
            faults = [f.get("time_s") for f in case.get("faults") or [] if isinstance(f.get("time_s"), (int, float))]
            if faults:
                tf = min(faults)
                ax.axvline(tf, color=FAULT_COLOR, linestyle="--", linewidth=0.8, label="fault injected")
                ax.axvspan(tf, tf + thr, color=WINDOW_COLOR, alpha=0.12, label=f"allowed: detection within {thr:g} s")
                ax.axvline(tf + thr, color=THRESHOLD_COLOR, linewidth=1.0, label=f"threshold {op} {thr:g} s")
                if failed:
                    ax.axvspan(tf + thr, float(t[-1]), color=THRESHOLD_COLOR, alpha=0.15, label="failing region")
                if isinstance(value, (int, float)):
                    td = tf + value
                    yd = float(np.interp(td, t, y))
                    ax.plot([td], [yd], "o", color=POINT_COLOR, markersize=4, label=f"detected after {value:.4g} s")
                lo, hi = tf - 0.5, min(float(t[-1]), tf + max(thr, value if isinstance(value, (int, float)) else 0) + 0.6)
                ax.set_xlim(max(float(t[0]), lo), hi)
        else:
            for k, f in enumerate(f for f in case.get("faults") or [] if isinstance(f.get("time_s"), (int, float))):
                ax.axvline(f["time_s"], color=FAULT_COLOR, linestyle="--", linewidth=0.8,
                           label=f"{f.get('kind', 'fault')} injected".replace("_", " ") if k == 0 else None)
            th = thr * thr_scale
            if window is not None:
                ax.axvspan(window[0], window[1], color=WINDOW_COLOR, alpha=0.10, label="metric window")
                sel = (t >= window[0]) & (t <= window[1])
            else:
                sel = np.ones_like(t, dtype=bool)
            ax.axhline(th, color=THRESHOLD_COLOR, linewidth=1.0, label=f"threshold {op} {thr:g} {crit.get('unit', '')}".rstrip())
            if kind in ("peak", "hold", "tracking"):
                ax.axhline(-th, color=THRESHOLD_COLOR, linewidth=1.0)
            i = int(np.argmax(np.where(sel, np.abs(y), -np.inf)))
            ax.plot([t[i]], [y[i]], "o", color=POINT_COLOR, markersize=4,
                    label=f"sets the value: {_fmt(value)} {crit.get('unit', '')}".rstrip())
            # the axis shows the metric window's data and the threshold, whatever the run did outside it
            span = 1.25 * max(float(np.max(np.abs(y[sel]))) if sel.any() else 0.0, abs(th)) or 1.0
            ax.set_ylim(-span, span)
            if failed:
                if op in ("<=", "<"):
                    ax.axhspan(th, span, color=THRESHOLD_COLOR, alpha=0.15, label="failing region")
                    ax.axhspan(-span, -th, color=THRESHOLD_COLOR, alpha=0.15)
                elif op in (">=", ">"):
                    ax.axhspan(-th, th, color=THRESHOLD_COLOR, alpha=0.15, label="failing region")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{crit.get('metric')} {op} {thr:g} {crit.get('unit', '')} on {case.get('id')}".rstrip(), loc="left")
        ax.grid(True, linewidth=0.3)
        _legend_outside(ax)
        return inline_svg(fig, prefix)


def _fmt(x: Any) -> str:
    return f"{x:.4g}" if isinstance(x, (int, float)) and not isinstance(x, bool) else str(x)
