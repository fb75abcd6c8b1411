"""The one result object a simulation returns; metrics, reports and diagnosis all read it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Kernel channel -> public channel name (units in the name; signs as in the brief:
# speeds positive = trim upward, load positive = tensile, motor current with the paper's sign:
# positive current drives the trim downward, as in Tables 3-4).
PUBLIC_CHANNELS = {
    "t": "t",
    "v_cmd": "speed_cmd_mm_s",
    "v_trim": "trim_speed_mm_s",
    "F_L": "load_force_N",
    "cur_paper": "motor_current_A",
    "w_m_rpm": "motor_speed_rpm",
    "w_s_rpm": "rvdt_speed_rpm",
    "x_n_mm": "nut_position_mm",
    "lvdt_tb_mm": "lvdt_secondary_mm",
    "lvdt_rn_mm": "lvdt_nut_mm",
    "blk_u": "ratchet_upper_blocked",
    "blk_l": "ratchet_lower_blocked",
    "T_du": "noback_upper_torque_Nm",
    "T_dl": "noback_lower_torque_Nm",
    "T_em": "motor_torque_Nm",
    "phi_deg": "torque_limiter_slip_deg",
    "F_prim": "primary_path_force_N",
    "F_sec": "secondary_path_force_N",
    "brakes": "brake_engaged",
    "T_tl": "screw_torque_Nm",
    "x_rel_mm": "noback_axial_mm",
    "N_u": "noback_upper_normal_N",
    "N_l": "noback_lower_normal_N",
    "frozen": "frozen",
    "disc_rpm": "speed_discrepancy_rpm",
    "x_s_mm": "screw_axial_mm",
}


@dataclass
class SimResult:
    """Time series (numpy arrays by channel name), switching events and run-wide figures.

    ``t`` is the sample time (s). ``events`` is a list of ``(time_s, name, value)`` with names
    upper_blocked, upper_free, lower_blocked, lower_free, detected, brake1, brake2, fault.
    ``summary`` holds full-rate figures (peaks, detection, brake times) in SI units.
    """

    t: np.ndarray
    channels: dict[str, np.ndarray]
    events: list[tuple[float, str, float]]
    summary: dict[str, float]
    sim_time_s: float
    wall_s: float
    dt: float
    config_name: str
    config_fingerprint: str
    gear_ratio: float = 1.0
    speed_loop: dict = field(default_factory=dict)
    faults: list[dict] = field(default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def first_event(self, name: str, after: float = -1.0) -> float | None:
        for t, n, _v in self.events:
            if n == name and t > after:
                return t
        return None
