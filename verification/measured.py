"""The measured-data CSV format of the brief: ``# key: value`` metadata lines, one header row.

Required columns: time_s, speed_cmd_mm_s, load_force_N, trim_speed_mm_s, motor_current_A.
Optional: nut_position_mm, motor_speed_rpm, lvdt_secondary_mm, ratchet_upper_blocked,
ratchet_lower_blocked. Signs as in the brief (trim up positive, tensile load positive, motor
current positive when it drives the trim downward).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from thsa_verify.model.result import SimResult

REQUIRED = ("time_s", "speed_cmd_mm_s", "load_force_N", "trim_speed_mm_s", "motor_current_A")
OPTIONAL = ("nut_position_mm", "motor_speed_rpm", "lvdt_secondary_mm", "ratchet_upper_blocked", "ratchet_lower_blocked")
SOURCE = {"time_s": "t"}


def write_csv(result: SimResult, path: Path, metadata: dict[str, str]) -> None:
    cols = REQUIRED + OPTIONAL
    data = np.column_stack([result[SOURCE.get(c, c)] for c in cols])
    with open(path, "w") as fh:
        for k, v in metadata.items():
            fh.write(f"# {k}: {v}\n")
        fh.write(",".join(cols) + "\n")
        for row in data:
            fh.write(",".join(f"{x:.9g}" for x in row) + "\n")
