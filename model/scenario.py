"""What a simulation is asked to do: inputs, duration, faults and operating mode (SI inside)."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Fault:
    """One injected fault (paper section 3.4). ``kind``: external_jam | internal_jam | load_path_failure.

    external_jam: ``position_m`` (None = lock where the surface is), ``stiffness_N_m`` (None = ths.k_stop).
    internal_jam: ``friction_factor`` added to f_c, ``friction_force_N`` load-independent friction.
    load_path_failure: ``backlash_m`` inserted between the upper gimbal and the airframe.
    """

    kind: str
    time_s: float
    position_m: float | None = None
    stiffness_N_m: float | None = None
    friction_factor: float = 0.0
    friction_force_N: float = 0.0
    backlash_m: float = 0.01

    def as_dict(self) -> dict:
        d = {"kind": self.kind, "time_s": self.time_s}
        if self.kind == "external_jam":
            d.update(position_m=self.position_m, stiffness_N_m=self.stiffness_N_m)
        elif self.kind == "internal_jam":
            d.update(friction_factor=self.friction_factor, friction_force_N=self.friction_force_N)
        else:
            d.update(backlash_m=self.backlash_m)
        return d


@dataclass(frozen=True)
class Scenario:
    duration_s: float
    command: dict                 # profile, trim speed in mm/s (model/profiles.py)
    load: dict                    # profile, load force in N (tensile positive)
    faults: tuple[Fault, ...] = ()
    drive: bool = True            # False: motor unpowered (inverter off)
    brakes_engaged: bool = False  # True: both POBs engaged from t = 0
    monitors: bool = True
    initial_gap_fraction: tuple[float, float] | None = None  # (upper, lower) pawl free play / clearance
    # Gear mesh start in its backlash, a fraction of half the backlash: 0 centred, +1 / -1 on the flank that drives
    # the screw positive / negative (where a trim in that direction leaves it when the brakes engage).
    initial_mesh: float = 0.0
    extras: dict = field(default_factory=dict)
