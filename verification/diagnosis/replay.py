"""Replay a measured record's inputs through a model configuration.

The measured speed command and load force become ``points`` profiles (piecewise linear between
the samples), the run lasts as long as the record, and the simulated outputs are read back on the
measured time base. The EMCU monitors are off during a replay: diagnosis compares tracking
behaviour, and a monitor tripping on a model mismatch would freeze the replay and hide it.
"""
from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from thsa_verify.model import units
from thsa_verify.model.params import EFFECTS, Config
from thsa_verify.model.result import SimResult
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import SimulationDiverged, simulate

from thsa_verify.verification.errors import SimulationDiverged as VerifyDiverged
from thsa_verify.verification.diagnosis.data import Measured

FIT_CHANNELS = ("trim_speed_mm_s", "motor_current_A")      # compared in every fit (required columns)
REPORT_CHANNELS = ("nut_position_mm", "motor_speed_rpm", "lvdt_secondary_mm",
                   "ratchet_upper_blocked", "ratchet_lower_blocked")  # compared when the record has them
FIT_DT = 5e-5  # s: within 0.5 % of the default step on every index, 2.5x faster (model/simulator.py)


POINT_TOL = 1e-5  # of the signal's peak: inputs are replayed to within this (linear stretches need no points)


def breakpoints(t: np.ndarray, y: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the samples a piecewise-linear replay needs (Ramer-Douglas-Peucker, max error tol).

    A commanded triangle or a constant load collapses to its corners; a noisy signal keeps its samples."""
    keep = np.zeros(t.size, bool)
    keep[0] = keep[-1] = True
    stack = [(0, t.size - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        seg = slice(a + 1, b)
        line = y[a] + (y[b] - y[a]) * (t[seg] - t[a]) / (t[b] - t[a])
        dev = np.abs(y[seg] - line)
        k = int(np.argmax(dev))
        if dev[k] > tol:
            m = a + 1 + k
            keep[m] = True
            stack.append((a, m))
            stack.append((m, b))
    return np.flatnonzero(keep)


_POINTS: OrderedDict = OrderedDict()   # (digest of t and y) -> points: a fit replays one record hundreds of times
_POINTS_KEPT = 16


def _points(t: np.ndarray, y: np.ndarray) -> list[list[float]]:
    k = hashlib.blake2b(np.ascontiguousarray(t).tobytes() + np.ascontiguousarray(y).tobytes(), digest_size=16).digest()
    if k in _POINTS:
        _POINTS.move_to_end(k)
        return _POINTS[k]   # shared, read only: profiles.validate and sample read the rows, never write them
    idx = breakpoints(t, y, POINT_TOL * max(float(np.max(np.abs(y))), 1e-12))
    pts = np.column_stack([t[idx], y[idx]]).tolist()
    _POINTS[k] = pts
    while len(_POINTS) > _POINTS_KEPT:
        _POINTS.popitem(last=False)
    return pts


def scenario_for(measured: Measured, delays: dict[str, float] | None = None) -> Scenario:
    """The record's inputs as a replay scenario; ``delays`` (s): the rig's realised command and load lag
    the recorded ones by ``delay_command`` and ``delay_load`` (calibration, see calibration.py)."""
    t = measured.t
    cmd = {"shape": "points", "points": _points(t, measured["speed_cmd_mm_s"])}
    load = {"shape": "points", "points": _points(t, measured["load_force_N"])}
    for prof, name in ((cmd, "delay_command"), (load, "delay_load")):
        d = float((delays or {}).get(name, 0.0))
        if d > 0.0:
            prof["delay_s"] = d
    return Scenario(duration_s=float(t[-1]), command=cmd, load=load, monitors=False)


CAL = "calibration"


def delays_of(assignment: dict) -> dict[str, float]:
    """Input delays (s) of an assignment's calibration entry (``replay.delay_*`` keys, in s)."""
    cal = assignment.get(CAL, {})
    return {k.split(".", 1)[1]: float(v) for k, v in cal.items() if k.startswith("replay.")}


def configure(base: Config, assignment: dict[str, dict[str, float]]) -> Config:
    """``base`` with the calibrated parameters of ``assignment`` set (file units), then each effect of
    ``assignment`` switched on at its parameters (units of the names): an effect parameter that is also
    calibrated takes the effect's value."""
    cfg = base.copy()
    for key, value in assignment.get(CAL, {}).items():
        if "." not in key or key.split(".", 1)[0] in ("replay", "sensor"):
            continue  # input delays act on the replay, sensor terms on the outputs
        for effect, names in EFFECTS.items():  # a calibrated loss of an effect the base has off
            if any(pkey == key for pkey, _u in names.values()):
                cfg.effects[effect] = True
        cfg.set(key, float(value), origin="diagnosis calibration")
    for effect, values in assignment.items():
        if effect not in EFFECTS:
            continue  # calibration is applied above
        cfg.effects[effect] = True
        for name, value in values.items():
            pkey, unit = EFFECTS[effect][name]
            p = cfg.params[pkey]
            cfg.set(pkey, units.from_si(units.to_si(float(value), unit), p.unit), origin=f"diagnosis {effect}")
    return cfg


@dataclass
class Replay:
    outputs: dict[str, np.ndarray]   # simulated channel on the measured time base
    result: SimResult


def replay(cfg: Config, measured: Measured, scenario: Scenario | None = None, dt: float = FIT_DT,
           channels=FIT_CHANNELS) -> Replay:
    scenario = scenario or scenario_for(measured)
    try:
        res = simulate(cfg, scenario, dt=dt)
    except SimulationDiverged as exc:
        raise VerifyDiverged(f"replay of {measured.path}: {exc}") from None
    out = {ch: np.interp(measured.t, res.t, res[ch]) for ch in channels if ch in res.channels}
    return Replay(out, res)
