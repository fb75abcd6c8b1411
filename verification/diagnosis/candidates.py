"""Candidate explanations of a discrepancy: the model's switchable effects and sensor nuisances.

Each physical candidate is one effect of ``model.params.EFFECTS`` with its 1-2 parameters, their
physical bounds (``EFFECT_BOUNDS``), the value meaning "no effect", a profile grid used to start
the fits and to build null distributions, and the residual windows where its signature should
show. Sensor gain, offset and drift are not candidates: they are calibration (calibration.py),
fitted with every candidate, so a calibration error is not mislabelled as physics.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from thsa_verify.model.effects import BY_ID, REGISTRY
from thsa_verify.model.params import EFFECT_BOUNDS, EFFECTS, Config
from thsa_verify.model import units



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
    calibrated_up_to: float | None = None  # the calibration covers this effect's parameter up to here
    calibration_key: str | None = None     # ... under this calibration key (dropped from joint fits)

    @property
    def n_params(self) -> int:
        return len(self.params)

    def grid_points(self) -> list[dict[str, dict[str, float]]]:
        """Profile grid as assignments {effect: {param: value}}: every other grid value of a one-parameter
        effect (the line search then works between the neighbours of the best)."""
        grids = [p.grid[::2] if len(self.params) == 1 and len(p.grid) > 8 else p.grid for p in self.params]
        combos = itertools.product(*grids)
        return [{self.id: {p.name: float(v) for p, v in zip(self.params, combo)}} for combo in combos]


# Grids, signatures and physics lines of the model's effects come from the effect registry
# (model/effects.py: an effect with ``diagnose=None`` cannot show in the records and is no candidate).
GRIDS = {p.name: p.grid for e in REGISTRY if e.diagnose is not None for p in e.parameters}
SIGNATURES = {e.id: tuple(e.diagnose) for e in REGISTRY if e.diagnose is not None}
PHYSICS = {e.id: e.doc for e in REGISTRY if e.diagnose is not None}
# Pairs an engineer could mistake for one another: told apart by the data or reported as ambiguous.
CONFUSABLE = [
    {"noback_rotary_backlash", "gear_backlash"},
    {"noback_rotary_backlash", "load_path_backlash"},
    {"gear_backlash", "load_path_backlash"},
    {"noback_stribeck", "motor_viscous_friction"},
]


def neutral(effect: str, name: str, base: Config) -> float | None:
    """The parameter's "off" value in the unit of its name (model/effects.py), None if it has none."""
    p = BY_ID[effect].parameter(name)
    if isinstance(p.off, str):   # another parameter's value, e.g. Stribeck off: static = kinetic friction
        return base.si(p.off) / units.TO_SI[p.unit]
    return p.off


def candidates(base: Config, only: list[str] | None = None, calibration=None) -> list[Candidate]:
    """The structural candidates; an effect whose (one) parameter the calibration also fits is a
    discovery only beyond the calibration's upper bound (its grid starts there)."""
    cal_hi = {e.key: (e.hi, e.unit) for e in (calibration.fitted if calibration is not None else [])}
    out = []
    for effect, names in EFFECTS.items():
        if effect not in SIGNATURES or (only and effect not in only):
            continue
        specs = []
        up_to = cal_key = None
        for name, (pkey, unit) in names.items():
            lo, hi = EFFECT_BOUNDS[effect][name]
            grid = tuple(v for v in GRIDS[name] if lo <= v <= hi)
            if pkey in cal_hi and len(names) == 1:
                top, cal_unit = cal_hi[pkey]
                up_to = units.from_si(units.to_si(top, cal_unit), unit)
                cal_key = pkey
                grid = tuple(v for v in grid if v > up_to)
            specs.append(ParamSpec(effect, name, unit, lo, hi, neutral(effect, name, base), grid))
        out.append(Candidate(effect, tuple(specs), SIGNATURES[effect], PHYSICS[effect], up_to, cal_key))
    return out


def known_ids() -> list[str]:
    return list(SIGNATURES)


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
