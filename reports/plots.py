"""Evidence plots of one case as deterministic inline SVG (matplotlib, no pyplot state)."""
from __future__ import annotations

import io
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

# (panel title, y label, [(channel, legend, scale)]). A panel whose channels are all constant is left out.
PANELS: Sequence[tuple[str, str, Sequence[tuple[str, str, float]]]] = (
    ("Trim speed", "mm/s", (("speed_cmd_mm_s", "command", 1.0), ("trim_speed_mm_s", "trim speed", 1.0))),
    ("Load force and load paths", "kN", (("load_force_N", "F_L", 1e-3), ("primary_path_force_N", "primary path", 1e-3),
                                         ("secondary_path_force_N", "secondary path", 1e-3))),
    ("Motor phase current", "A", (("motor_current_A", "phase current", 1.0),)),
    ("Nut position and secondary-path LVDT", "mm", (("nut_position_mm", "nut", 1.0), ("lvdt_secondary_mm", "LVDT secondary", 1.0))),
    ("Motor speed", "rpm", (("motor_speed_rpm", "motor", 1.0),)),
    ("RVDT speed and jam-monitor discrepancy", "rpm", (("rvdt_speed_rpm", "RVDT (gearbox output)", 1.0),
                                                      ("speed_discrepancy_rpm", "|RVDT - motor / i|", 1.0))),
    ("Motor torque", "N*m", (("motor_torque_Nm", "electromagnetic", 1.0),)),
    ("Torque limiter", "N*m | deg", (("screw_torque_Nm", "transmitted torque (N*m)", 1.0),
                                     ("torque_limiter_slip_deg", "slip (deg)", 1.0))),
    ("No-back ratchets and brakes", "state", (("ratchet_upper_blocked", "upper ratchet blocked", 1.0),
                                              ("ratchet_lower_blocked", "lower ratchet blocked", 1.0),
                                              ("brake_engaged", "POBs engaged", 1.0))),
)


def _varies(y: Sequence[float]) -> bool:
    return len(y) > 1 and max(y) != min(y)


def case_svg(title: str, series: Mapping[str, tuple[Sequence[float], Sequence[float]]],
             fault_times: Sequence[float] = ()) -> str:
    """Stacked panels of the channels present in ``series``; fault injections drawn as dashed lines."""
    panels = [(t, u, [c for c in chans if c[0] in series]) for t, u, chans in PANELS]
    panels = [p for p in panels if p[2] and any(_varies(series[c[0]][1]) for c in p[2])]
    if not panels:
        return ""
    with matplotlib.rc_context({"svg.hashsalt": "thsa-verify", "svg.fonttype": "none", "font.size": 8,
                                "path.simplify": True}):
        fig = Figure(figsize=(7.0, 1.55 * len(panels) + 0.4))
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, (ptitle, unit, chans) in zip(axes, panels):
            for name, label, scale in chans:
                t, y = series[name]
                ax.plot(t, [v * scale for v in y], linewidth=0.9, label=label)
            for ft in fault_times:
                ax.axvline(ft, color="#b00", linestyle="--", linewidth=0.8)
            ax.set_ylabel(unit)
            ax.set_title(ptitle, loc="left", fontsize=8)
            ax.grid(True, linewidth=0.3)
            ax.legend(loc="upper right", fontsize=6, frameon=False)
        axes[-1].set_xlabel("time (s)")
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    svg = buf.getvalue()
    return svg[svg.index("<svg"):]  # drop the XML prolog and DOCTYPE for inline use
