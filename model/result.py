"""The one result object a simulation returns; metrics, reports and diagnosis all read it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

@dataclass
class SimResult:
    """Time series (numpy arrays by channel name, model.layout.CHANNELS), switching events and run-wide figures.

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
    screw_lead_m: float | None = None   # screw lead l_s (m/rev, Table 2): screw turns from the RVDT as nut-equivalent travel
    speed_loop: dict = field(default_factory=dict)
    faults: list[dict] = field(default_factory=list)
    solver: dict = field(default_factory=dict)   # which integrator ran and its counts (model.simulator.simulate)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def first_event(self, name: str, after: float = -1.0) -> float | None:
        for t, n, _v in self.events:
            if n == name and t > after:
                return t
        return None
