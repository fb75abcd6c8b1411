"""Replay a measured record's inputs through a model configuration.

The measured speed command and load force become ``points`` profiles (piecewise linear between
the samples), the run lasts as long as the record, and the simulated outputs are read back on the
measured time base. The EMCU monitors are off during a replay: diagnosis compares tracking
behaviour, and a monitor tripping on a model mismatch would freeze the replay and hide it.

The recorded load is replayed through a zero-phase low-pass (``replayed_load``): the load cell's noise
is in the record, not in the force the rig's actuator felt, and replayed raw it drives the model with a
force the rig never applied (an errors-in-variables bias, measured in ``replayed_load``'s note).

A replay runs the fixed-step kernel (``REPLAY_SOLVER``), whatever the configuration's ``solver.method``:
the fits differentiate the replayed outputs with respect to the parameters by finite differences, which
needs outputs smooth in the parameters. An error-controlled step sequence changes with the parameters
(a step accepted for one value is cut for the next), so its outputs are piecewise in them at the size of
its local error; and the solver step is itself a candidate cause (pipeline.py: the kernel's step error at
``FIT_DT`` against ``FINE_DT``), defined for the fixed step. The diagnosis figures
(tools/bench_diagnose_rig.py) were measured so.
"""
from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt

from thsa_verify.model import units
from thsa_verify.model.params import EFFECTS, Config
from thsa_verify.model.result import SimResult
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import SimulationDiverged, simulate

from thsa_verify.verification.errors import SimulationDiverged as VerifyDiverged
from thsa_verify.verification.diagnosis.data import Measured

REPLAY_SOLVER = "fixed"          # see the module's docstring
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


# The force the rig applied, as the model is to feel it. A load cell's record is the applied force plus the
# cell's noise (20 N white at 1 kHz on the drawn rig, tests/rig/drawn.py); replayed raw, that noise is a force
# of +-20 kN/s in slope at every sample which the rig never felt, and the fit takes up the model's response
# to it: the disk-spring damping goes up to damp it and the load delay's residual turns rough at every
# replay step (the fit leaves the delay at its start). Measured on seed 9900's null records 8 and 9 of
# tools/bench_diagnose_rig.py, the calibration alone (rig values d_ds 141.9 k / 15.1 k N s/m, load delay
# 4.16 / 4.76 ms): raw 197.8 k / 135.3 k and 2.03 / 0.02 ms; the noise-free applied load 145.6 k / 30.1 k and
# 3.87 / 3.91 ms; filtered at 10 Hz 148.5 k / 37.8 k and 3.74 / 3.50 ms (with padding instead of Gustafsson's
# start: at 5 Hz 149.4 k / 9.1 k, 3.74 / 4.77 ms, but 424 N off the applied load at the ramps' corners; at
# 20 Hz 154.6 k / 40.5 k, 3.51 / 3.50 ms). A 10 ms moving average (4 N of noise left, through a sinc's side
# lobes) gave 164.7 k / 112.7 k.
LOAD_BANDWIDTH_HZ = 10.0   # assumed: a THSA rig's load actuator follows its demand within a few Hz, the excitation's
#                            load holds and 0.8-2 s ramps lie well below it; uncertain by 2 either way
#                            (pipeline.model_form_shifts replays half and twice the bandwidth used)
# The default since the mesh damping is calibrated (calibration.parameters gearbox.d_g in the parameter file). With
# the load replayed raw, its noise went into the trim speed's residual and from there into the re-test's noise
# model (first AR coefficient 0.55 instead of 0.28, innovation 0.070 instead of 0.056 mm/s on the lumped rig's
# clearance record),
# which hid a misfit the filtered replay exposes: when a pawl catches after its clearance, the model's screw rings
# on the gear mesh (k_g, d_g of Table 2: a +1.8 mm/s spike of 8 ms in the trim speed) and the lumped rig, whose
# train is rigid, does not. That misfit cost the clearance its re-test (BIC gain 189, CV gain -0.002; the trim
# channel alone 3.2 k worse with the clearance). With d_g calibrated the clearance is named in both replays (within
# 10-250 N m s/rad: 4.90 deg for 5, re-test BIC gain 2438; within the declared 25-100: 4.85 deg, 1965);
# `verify diagnose --load-bandwidth 0` replays the record as it is.
DEFAULT_LOAD_BANDWIDTH_HZ: float | None = LOAD_BANDWIDTH_HZ
LOAD_FILTER_ORDER = 4      # Butterworth, run forward and back (zero phase, no delay: the delay is fitted apart);
#                            4: the noise above the bandwidth falls by 80 dB a decade each way, and forward
#                            and back the ramps' corners ring by under 1 % of the step in slope
LOAD_BANDWIDTH_MIN_HZ = 1.0   # below it the filter would round off the load's own ramps (0.8-2 s here), and its
#                               transfer-function coefficients lose precision (Wn < 2e-3 at 1 kHz)


_FILTERED: OrderedDict = OrderedDict()   # (digest of the load, dt, bandwidth) -> the filtered load (read only)


def replayed_load(measured: Measured, bandwidth_hz: float | None = DEFAULT_LOAD_BANDWIDTH_HZ) -> np.ndarray:
    """The recorded load low-passed at ``bandwidth_hz`` (zero phase, Gustafsson's initial conditions so the
    record's ends are not pulled to a padded value); the raw record for ``None`` or a bandwidth at or above
    the record's Nyquist frequency (the CLI refuses those: ``verify diagnose --load-bandwidth``). The
    record's rate is its median sample interval (read_measured accepts a few per cent of jitter)."""
    y = np.asarray(measured["load_force_N"], dtype=float)
    nyq = 0.5 / measured.dt
    if bandwidth_hz is None or bandwidth_hz >= nyq or y.size <= 3 * (LOAD_FILTER_ORDER + 1):
        return y
    k = hashlib.blake2b(y.tobytes() + np.float64([measured.dt, bandwidth_hz]).tobytes(), digest_size=16).digest()
    if k in _FILTERED:   # every replay with a load delay re-builds the scenario: filter once per record
        _FILTERED.move_to_end(k)
        return _FILTERED[k]
    b, a = butter(LOAD_FILTER_ORDER, bandwidth_hz / nyq)
    out = filtfilt(b, a, y, method="gust")
    out.setflags(write=False)
    _FILTERED[k] = out
    while len(_FILTERED) > _POINTS_KEPT:
        _FILTERED.popitem(last=False)
    return out


def scenario_for(measured: Measured, delays: dict[str, float] | None = None,
                 load_bandwidth_hz: float | None = DEFAULT_LOAD_BANDWIDTH_HZ) -> Scenario:
    """The record's inputs as a replay scenario; ``delays`` (s): the rig's realised command and load lag
    the recorded ones by ``delay_command`` and ``delay_load`` (calibration, see calibration.py); the load
    low-passed at ``load_bandwidth_hz`` (replayed_load)."""
    t = measured.t
    cmd = {"shape": "points", "points": _points(t, measured["speed_cmd_mm_s"])}
    load = {"shape": "points", "points": _points(t, replayed_load(measured, load_bandwidth_hz))}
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
        res = simulate(cfg, scenario, dt=dt, solver=REPLAY_SOLVER)
    except SimulationDiverged as exc:
        raise VerifyDiverged(f"replay of {measured.path}: {exc}") from None
    out = {ch: np.interp(measured.t, res.t, res[ch]) for ch in channels if ch in res.channels}
    return Replay(out, res)
