"""Candidate explanations of a discrepancy: the model's switchable effects and sensor nuisances.

Each physical candidate is one effect of ``model.params.EFFECTS`` with its 1-2 parameters, their
physical bounds (``EFFECT_BOUNDS``), the value meaning "no effect", a profile grid used to start
the fits and to build null distributions, and the residual windows where its signature should
show. The nuisance candidate ``current_sensor`` (gain and offset of the current measurement) acts
on the output only and is fitted in closed form, so a calibration error is not mislabelled as
physics (a gain error looks like load-dependent friction).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from thsa_verify.model.params import EFFECT_BOUNDS, EFFECTS, Config
from thsa_verify.model import units

SENSOR = "current_sensor"


@dataclass(frozen=True)
class ParamSpec:
    effect: str
    name: str            # as in EFFECTS, unit in the name
    unit: str
    lo: float
    hi: float
    neutral: float | None  # value at which the effect vanishes (None: the parameter alone has no neutral value)
    grid: tuple[float, ...]

    @property
    def span(self) -> float:
        return self.hi - self.lo


@dataclass(frozen=True)
class Candidate:
    id: str
    params: tuple[ParamSpec, ...]
    signature: tuple[str, ...]   # residual window classes (residuals.WINDOW_CLASSES) where it should act
    physics: str                 # one line for the report
    sensor: bool = False

    @property
    def n_params(self) -> int:
        return 2 if self.sensor else len(self.params)

    def grid_points(self) -> list[dict[str, dict[str, float]]]:
        """Profile grid as assignments {effect: {param: value}} (the sensor candidate has none)."""
        if self.sensor:
            return []
        combos = itertools.product(*[p.grid for p in self.params])
        return [{self.id: {p.name: float(v) for p, v in zip(self.params, combo)}} for combo in combos]


GRIDS = {  # the smallest values are at the noise level of a typical record: they make the null informative
    "clearance_deg": (0.05, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.5, 8.0, 10.0, 13.0, 16.0, 20.0),
    "b_pb_mm": (0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.25, 0.35, 0.5, 0.65, 0.8, 1.0, 1.3, 1.6, 2.0),
    "backlash_deg": (0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2, 3.0, 4.0, 5.0),
    "f_c": (0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.003, 0.0045, 0.006, 0.008, 0.01, 0.013, 0.017, 0.022, 0.03, 0.04, 0.05),
    "f_v_Nms_rad": (5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 1.5e-4, 2.2e-4, 3e-4, 4e-4, 5.5e-4, 7.5e-4, 1e-3, 1.4e-3, 2e-3, 3e-3),
    "mu_s_m": (2.5e-3, 4.0e-3, 5.0e-3, 6.5e-3, 8.5e-3, 1.1e-2, 1.5e-2, 2.0e-2),
    "omega_st_rpm": (3.0, 10.0, 30.0, 100.0),
}
SIGNATURES = {
    "noback_rotary_backlash": ("speed_reversal", "load_reversal"),
    "gear_backlash": ("speed_reversal", "load_reversal"),
    "load_path_backlash": ("load_reversal",),
    "noback_stribeck": ("low_speed", "speed_reversal"),
    "screw_nut_friction": ("aiding_high_load", "opposing_high_load"),
    "motor_viscous_friction": ("steady", "aiding_high_load", "opposing_high_load"),
    SENSOR: ("steady", "aiding_high_load", "opposing_high_load"),
}
PHYSICS = {
    "noback_rotary_backlash": "circumferential clearance of the no-back ratchet pawls (eq. 8-9): delayed engagement after reversals",
    "gear_backlash": "gear mesh backlash: motor turns without moving the screw while the torque reverses",
    "load_path_backlash": "load-path backlash b_pb (eq. 7): nonlinear compliance where the load crosses zero",
    "noback_stribeck": "Stribeck rise of the no-back disk friction at low sliding speed (eq. 10)",
    "screw_nut_friction": "ball screw-nut Coulomb friction proportional to the axial load (eq. 5)",
    "motor_viscous_friction": "motor viscous friction: current proportional to motor speed",
    SENSOR: "current-sensor calibration (gain and offset of the measured current), not physics",
}
# Pairs an engineer could mistake for one another: told apart by the data or reported as ambiguous.
CONFUSABLE = [
    {"noback_rotary_backlash", "gear_backlash"},
    {"noback_rotary_backlash", "load_path_backlash"},
    {"gear_backlash", "load_path_backlash"},
    {"noback_stribeck", "motor_viscous_friction"},
    {"screw_nut_friction", SENSOR},
    {"motor_viscous_friction", SENSOR},
]


def neutral(effect: str, name: str, base: Config) -> float | None:
    if effect == "noback_stribeck":
        if name == "mu_s_m":   # no Stribeck rise: static = kinetic friction
            return base.si("noback.mu_c") / units.TO_SI["m"]
        return None
    return 0.0


def candidates(base: Config, only: list[str] | None = None) -> list[Candidate]:
    out = []
    for effect, names in EFFECTS.items():
        if only and effect not in only:
            continue
        specs = []
        for name, (_pkey, unit) in names.items():
            lo, hi = EFFECT_BOUNDS[effect][name]
            grid = tuple(v for v in GRIDS[name] if lo <= v <= hi)
            specs.append(ParamSpec(effect, name, unit, lo, hi, neutral(effect, name, base), grid))
        out.append(Candidate(effect, tuple(specs), SIGNATURES[effect], PHYSICS[effect]))
    if not only or SENSOR in only:
        out.append(Candidate(SENSOR, (), SIGNATURES[SENSOR], PHYSICS[SENSOR], sensor=True))
    return out


def known_ids() -> list[str]:
    return list(EFFECTS) + [SENSOR]


def free_params(model: list[Candidate]) -> list[ParamSpec]:
    return [p for c in model for p in c.params]


def assignment_from(specs: list[ParamSpec], theta) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for p, v in zip(specs, theta):
        out.setdefault(p.effect, {})[p.name] = float(v)
    return out


def merge(*assignments: dict) -> dict:
    out: dict[str, dict[str, float]] = {}
    for a in assignments:
        for e, vals in a.items():
            out.setdefault(e, {}).update(vals)
    return out


def key(assignment: dict) -> tuple:
    return tuple(sorted((e, tuple(sorted((n, round(v, 12)) for n, v in vals.items()))) for e, vals in assignment.items()))


def grid_neighbours(points: list[dict], ssr: np.ndarray, specs: list[ParamSpec], n_starts: int = 2,
                    ssr0: float | None = None) -> list[list[float]]:
    """Starting points for the refinement: the best grid point, and the best one of another basin
    when it comes within 10 % of the best one's gain (a second minimum worth refining)."""
    order = np.argsort(ssr)
    best = float(ssr[order[0]])
    starts: list[list[float]] = []
    idx_of = []
    for k in order:
        vals = [points[k][p.effect][p.name] for p in specs]
        ij = [p.grid.index(v) if v in p.grid else -10 for p, v in zip(specs, vals)]
        if any(max(abs(a - b) for a, b in zip(ij, prev)) <= 2 for prev in idx_of):
            continue
        if starts and ssr0 is not None and float(ssr[k]) - best > 0.1 * max(ssr0 - best, 0.0):
            break
        starts.append(vals)
        idx_of.append(ij)
        if len(starts) >= n_starts:
            break
    return starts
