"""Figures of one simulation in the paper's style (matplotlib, no display needed).

``scenario_figure`` draws Fig. 14 / 15-style panels (trim speed vs command, motor current, no-back
friction torques, ratchet states, load-path clearances); ``fault_figure`` draws Fig. 16 / 17-style
panels (motor torque, torque-limiter slip, RVDT vs motor speed, load shared by the two paths, LVDT
clearances, trim speed with the freeze marked).
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams["svg.hashsalt"] = "thsa"


def _freeze_time(result):
    return result.summary.get("det_time", -1.0) if result.summary.get("det_time", -1.0) >= 0 else None


def scenario_figure(result, title: str = ""):
    t, c = result.t, result.channels
    fig, ax = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    ax[0].plot(t, c["speed_cmd_mm_s"], "k--", lw=1, label="command")
    ax[0].plot(t, c["trim_speed_mm_s"], lw=1, label="trim speed")
    ax[0].set_ylabel("speed (mm/s)"); ax[0].legend(loc="best", fontsize=8)
    ax[1].plot(t, c["motor_current_A"], lw=1)
    ax[1].set_ylabel("motor current (A)\n+ drives trim down")
    ax[2].plot(t, c["noback_upper_torque_Nm"], lw=1, label="upper disk")
    ax[2].plot(t, c["noback_lower_torque_Nm"], lw=1, label="lower disk")
    ax[2].set_ylabel("no-back friction (N*m)"); ax[2].legend(loc="best", fontsize=8)
    ax[3].step(t, c["ratchet_upper_blocked"] + 0.02, where="post", lw=1, label="upper")
    ax[3].step(t, c["ratchet_lower_blocked"] - 0.02, where="post", lw=1, label="lower")
    ax[3].set_yticks([0, 1], ["freewheeling", "blocked"]); ax[3].legend(loc="best", fontsize=8)
    ax[4].plot(t, c["noback_axial_mm"], lw=1, label="no-back axial x_st")
    ax[4].plot(t, c["lvdt_secondary_mm"], lw=1, label="LVDT secondary (tie bar)")
    ax[4].set_ylabel("clearance (mm)"); ax[4].set_xlabel("time (s)"); ax[4].legend(loc="best", fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def fault_figure(result, title: str = ""):
    t, c = result.t, result.channels
    tf = _freeze_time(result)
    fig, ax = plt.subplots(6, 1, figsize=(9, 13), sharex=True)
    ax[0].plot(t, c["motor_torque_Nm"], lw=1); ax[0].set_ylabel("motor torque (N*m)")
    ax[1].plot(t, c["torque_limiter_slip_deg"], lw=1); ax[1].set_ylabel("torque limiter\nslip (deg)")
    ax[2].plot(t, c["rvdt_speed_rpm"], lw=1, label="RVDT (screw)")
    ax[2].plot(t, c["motor_speed_rpm"] / result.gear_ratio, lw=1, label="motor / i")
    ax[2].set_ylabel("speed (r/min)"); ax[2].legend(loc="best", fontsize=8)
    ax[3].plot(t, c["primary_path_force_N"], lw=1, label="primary path")
    ax[3].plot(t, c["secondary_path_force_N"], lw=1, label="secondary path")
    ax[3].set_ylabel("load (N)"); ax[3].legend(loc="best", fontsize=8)
    ax[4].plot(t, c["lvdt_secondary_mm"], lw=1, label="tie bar (b_tb)")
    ax[4].plot(t, c["lvdt_nut_mm"], lw=1, label="secondary nut (b_rn)")
    ax[4].set_ylabel("LVDT (mm)"); ax[4].legend(loc="best", fontsize=8)
    ax[5].plot(t, c["speed_cmd_mm_s"], "k--", lw=1, label="command")
    ax[5].plot(t, c["trim_speed_mm_s"], lw=1, label="trim speed")
    ax[5].set_ylabel("speed (mm/s)"); ax[5].set_xlabel("time (s)"); ax[5].legend(loc="best", fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
        if tf is not None:
            a.axvline(tf, color="r", lw=0.8, ls=":")
    if tf is not None:
        ax[5].annotate("frozen", (tf, 0), color="r", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save(fig, path) -> None:
    fig.savefig(path, dpi=100, metadata={"Date": None} if str(path).endswith(".svg") else None)
    plt.close(fig)
