"""Composable Hypothesis strategies for THSA scenarios, bounded by the actuator and the load envelope.

Each generator is written once against a small :class:`Draw` interface (a float in a band, a choice,
an integer, a list length), so the same code runs under Hypothesis (:class:`HypothesisDraw`:
shrinkable, targetable), from a vector of unit genes (:class:`VectorDraw`: the genotype the guided
search of :mod:`.guided` mutates) and under a uniform random sampler (:class:`UniformDraw`: uniform
genes, the ARCH-COMP baseline of ``tools/bench_explore.py`` and ``tools/bench_falsify.py``). The
public strategies wrap them:

- :func:`speed_profiles`: trim speed commands (hold, trapezoid, triangle, sine, steps) with
  ``|v| <= 15 mm/s`` and ``|dv/dt| <= 30 mm/s^2`` (model/profiles.py shapes, mm/s);
- :func:`load_profiles`: loads of any sign in the envelope (constant, ramp, triangle, sine, steps),
  ``|dF/dt|`` bounded, their reversals timed independently of the speed reversals (N);
- :func:`hold_loads`: a load history ending on a constant value, and the drift window after it;
- :func:`tolerance_sets`: parameter values within declared bands (shrinking toward nominal);
- :func:`fault_lists`: lists of fault records (kind, time, magnitude) as a case file writes them;
- :func:`scenarios`: a whole generated case body for an exploration domain.

Values are rounded to readable quanta when drawn, so a generated case written to YAML and read
back is exactly the scenario that ran.
"""
from __future__ import annotations

import math
import random
from typing import Sequence

from hypothesis import strategies as st

from thsa_verify.verification.exploration.domain import ACTUATOR_ACCEL_MM_S2, ACTUATOR_SPEED_MM_S, Domain

SPEED_Q, TIME_Q, LOAD_Q, ACCEL_Q = 0.01, 0.01, 10.0, 0.1
MIN_ACCEL_MM_S2 = 5.0      # a slower ramp is not a trim manoeuvre
MIN_DWELL_S = 0.3          # shortest plateau of a 'steps' profile


class Draw:
    """Source of choices; subclasses decide how (Hypothesis or uniform random)."""

    def float(self, lo: float, hi: float, q: float = 0.0) -> float:
        raise NotImplementedError

    def choice(self, options: Sequence):
        raise NotImplementedError

    def integer(self, lo: int, hi: int) -> int:
        raise NotImplementedError

    def quantise(self, x: float, lo: float, hi: float, q: float) -> float:
        if q > 0:
            x = round(round(x / q) * q, 10)
        return float(min(max(x, lo), hi))


class HypothesisDraw(Draw):
    """Choices from Hypothesis ``draw``: they shrink toward the simplest value (small, first option)."""

    def __init__(self, draw):
        self._draw = draw

    def float(self, lo, hi, q=0.0):
        if hi <= lo:
            return float(lo)
        return self.quantise(self._draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False,
                                                  allow_subnormal=False)), lo, hi, q)

    def choice(self, options):
        return self._draw(st.sampled_from(list(options)))

    def integer(self, lo, hi):
        return self._draw(st.integers(lo, hi))


class VectorDraw(Draw):
    """Choices read in order from a vector of unit genes ``u in [0, 1)``: a float in [lo, hi] is
    ``lo + u (hi - lo)``, one of n options is option ``floor(u n)``, an integer in [lo, hi] is
    ``lo + floor(u (hi - lo + 1))``. When the vector runs out (a mutated gene changed a shape and the
    generator asks for more), further genes come from ``fresh`` (default: ``rng.random``). ``genes`` holds the genes read, so
    a scenario can be rebuilt, or mutated, from them (:mod:`.guided`); ``kinds`` says which genes
    pick a shape (a choice, a count) and which a value."""

    def __init__(self, genes=(), rng: random.Random | None = None, fresh=None):
        self.source = list(genes)
        self.rng = rng if rng is not None else random.Random(0)
        self.fresh = fresh or self.rng.random   # () -> a new gene
        self.genes: list[float] = []
        self.kinds: list[str] = []              # per gene: 'f' a value in a range, 'c' a choice or a count (a shape)
        self.simplest: list[float] = []         # per gene: the gene of the simplest value (see :meth:`_u`)

    def _u(self, kind: str, simplest: float = 0.0) -> float:
        """The next gene. ``simplest`` is the gene of the value a shrink moves toward (Hypothesis' order):
        for a value, the point of its range nearest zero (a tolerance's nominal, no load, the low end of a
        positive range); for a choice or a count, the first option."""
        i = len(self.genes)
        u = self.source[i] if i < len(self.source) else self.fresh()
        self.genes.append(u)
        self.kinds.append(kind)
        self.simplest.append(simplest)
        return u

    def float(self, lo, hi, q=0.0):
        if hi <= lo:
            return float(lo)
        return self.quantise(lo + self._u("f", min(max(-lo / (hi - lo), 0.0), 1.0)) * (hi - lo), lo, hi, q)

    def choice(self, options):
        options = list(options)
        return options[min(int(self._u("c") * len(options)), len(options) - 1)]

    def integer(self, lo, hi):
        return lo + min(int(self._u("c") * (hi - lo + 1)), hi - lo)


class UniformDraw(VectorDraw):
    """Independent uniform choices: genes from a :class:`random.Random` seeded with ``seed`` (no
    shrinking, no targeting); ``genes`` keeps them for the guided search's start (:mod:`.guided`)."""

    def __init__(self, seed: int):
        super().__init__((), random.Random(seed))


# ---------------------------------------------------------------- building blocks
def _signed(d: Draw, lo: float, hi: float, q: float) -> float:
    """A value of either sign with magnitude in [lo, hi] (shrinks to +lo)."""
    sign = d.choice((1.0, -1.0))
    return sign * d.float(lo, hi, q)


def _ramped_points(d: Draw, levels: list[float], t0: float, duration: float, rate_max: float,
                   rate_min: float, q: float) -> list[list[float]]:
    """Piecewise-linear 'steps': plateaus joined by ramps no steeper than ``rate_max``."""
    pts = [[0.0, levels[0]], [t0, levels[0]]]
    t = t0
    for level in levels[1:]:
        prev = pts[-1][1]
        rate = d.float(rate_min, rate_max)
        t_ramp = max(abs(level - prev) / rate, TIME_Q)
        t_ramp = round(math.ceil(t_ramp / TIME_Q) * TIME_Q, 6)
        if t + t_ramp >= duration:
            break
        t = round(t + t_ramp, 6)
        pts.append([t, level])
        dwell = d.float(MIN_DWELL_S, max(MIN_DWELL_S, (duration - t) / 2), TIME_Q)
        if t + dwell >= duration:
            break
        t = round(t + dwell, 6)
        pts.append([t, level])
    return [[round(a, 6), b] for a, b in pts]


def speed_profile(d: Draw, duration: float, amplitude=(5.0, ACTUATOR_SPEED_MM_S), accel_max=ACTUATOR_ACCEL_MM_S2,
                  shapes=("trapezoid", "triangle", "sine", "steps"), hold_to_end: bool = False,
                  ramp_done_by: float | None = None) -> dict:
    """One speed command profile (mm/s) within |v| <= amplitude[1] and |dv/dt| <= accel_max."""
    shape = d.choice(shapes)
    if shape == "hold":
        return {"shape": "constant", "value": 0.0}
    v = _signed(d, amplitude[0], amplitude[1], SPEED_Q)
    mag = abs(v)
    start = d.float(0.2, min(1.0, duration / 4), TIME_Q)
    if shape == "trapezoid":
        room = (ramp_done_by - start) if ramp_done_by is not None else (duration - start - 1.0) / 2
        a_lo = min(accel_max, max(MIN_ACCEL_MM_S2, mag / max(room, 0.05)))
        acc = d.float(a_lo, accel_max, ACCEL_Q)
        acc = max(acc, a_lo)
        t_ramp = mag / acc
        if hold_to_end:
            hold = round(duration, 2)
        else:
            hold = d.float(0.5, max(0.5, duration - start - 2 * t_ramp - 0.2), TIME_Q)
        return {"shape": "trapezoid", "amplitude": v, "accel": acc, "start_s": start, "hold_s": hold}
    if shape in ("triangle", "sine"):
        factor = 4.0 if shape == "triangle" else 2 * math.pi  # peak slope = factor * A / period
        p_min = max(factor * mag / accel_max, 1.0)
        p_min = round(math.ceil(p_min / TIME_Q - 1e-9) * TIME_Q, 6)
        period = d.float(p_min, max(p_min, 2 * duration), TIME_Q)
        return {"shape": shape, "amplitude": v, "period_s": period, "start_s": start}
    n = d.integer(1, 3)  # steps: plateau levels, the first at the drawn amplitude
    levels = [0.0, v] + [d.float(-amplitude[1], amplitude[1], SPEED_Q) for _ in range(n - 1)]
    return {"shape": "points", "points": _ramped_points(d, levels, start, duration, accel_max,
                                                        min(MIN_ACCEL_MM_S2, accel_max), SPEED_Q)}


def load_profile(d: Draw, duration: float, envelope: tuple[float, float], rate_max: float,
                 shapes=("constant", "ramp", "triangle", "sine", "steps"), min_abs: float = 0.0) -> dict:
    """One load profile (N) inside ``envelope`` with |dF/dt| <= rate_max (sign free, reversals free).

    ``min_abs`` keeps a constant load out of the band |F| < min_abs (e.g. the no-back's preload regime).
    """
    lo, hi = envelope
    shape = d.choice(shapes)
    if shape == "constant":
        if min_abs <= 0:
            return {"shape": "constant", "value": d.float(lo, hi, LOAD_Q)}
        sides = [s for s, ok in ((1.0, hi >= min_abs), (-1.0, lo <= -min_abs)) if ok]
        side = d.choice(sides)
        top = hi if side > 0 else -lo
        return {"shape": "constant", "value": side * d.float(min_abs, top, LOAD_Q)}
    if shape == "ramp":
        a, b = d.float(lo, hi, LOAD_Q), d.float(lo, hi, LOAD_Q)
        t0 = d.float(0.0, duration / 2, TIME_Q)
        t_min = max(abs(b - a) / rate_max, TIME_Q)
        t1 = t0 + math.ceil(d.float(t_min, max(t_min, duration - t0)) / TIME_Q - 1e-9) * TIME_Q
        return {"shape": "ramp", "from": a, "to": b, "start_s": t0, "end_s": round(t1, 6)}
    if shape in ("triangle", "sine"):
        offset = d.float(lo, hi, LOAD_Q)
        amp = d.float(0.0, max(0.0, min(hi - offset, offset - lo)), LOAD_Q) * d.choice((1.0, -1.0))
        factor = 4.0 if shape == "triangle" else 2 * math.pi
        p_min = max(factor * abs(amp) / rate_max, 0.5)
        p_min = round(math.ceil(p_min / TIME_Q - 1e-9) * TIME_Q, 6)
        period = d.float(p_min, max(p_min, 2 * duration), TIME_Q)
        start = d.float(0.0, duration / 2, TIME_Q)
        out = {"shape": shape, "amplitude": amp, "period_s": period, "start_s": start}
        if offset:
            out["offset"] = offset
        return out
    n = d.integer(1, 3)
    levels = [d.float(lo, hi, LOAD_Q) for _ in range(n + 1)]
    return {"shape": "points", "points": _ramped_points(d, levels, d.float(0.0, duration / 3, TIME_Q), duration,
                                                        rate_max, rate_max / 10, LOAD_Q)}


def hold_load(d: Draw, duration: float, envelope: tuple[float, float], rate_max: float, settle_s: float,
              reversals: bool = True, min_abs: float = 0.0) -> tuple[dict, list[float]]:
    """Load history ending on a constant value (any sign, after 0-2 earlier levels) and the drift window.

    With ``reversals`` False the sign is drawn first and every level keeps it (the envelope's part on
    that side of zero), so the load never reverses through zero before the hold. ``min_abs`` > 0 keeps
    the held load's magnitude at or above it (the final level's sign drawn first; earlier levels are
    free; when the final change does not fit in the run the final level is held from the start).
    Returns (profile, [window_start_s, duration]): the window opens ``settle_s`` after the last load
    change and lasts at least 1 s.
    """
    lo, hi = envelope
    if not reversals and lo < 0.0 < hi:
        lo, hi = (0.0, hi) if d.choice((1, -1)) > 0 else (lo, 0.0)
    latest = duration - settle_s - 1.0
    n = d.integer(0, 2)
    levels = [d.float(lo, hi, LOAD_Q) for _ in range(n + 1)]
    f_lo, f_hi = lo, hi
    if min_abs > 0.0:
        sides = [s for s in ((max(lo, min_abs), hi), (lo, min(hi, -min_abs))) if s[0] <= s[1]]
        f_lo, f_hi = sides[0] if len(sides) == 1 else d.choice(sides)
    final = d.float(f_lo, f_hi, LOAD_Q)
    pts = [[0.0, levels[0]]]
    t = d.float(0.0, min(0.5, latest / 2), TIME_Q)
    pts.append([t, levels[0]])
    for level in levels[1:] + [final]:
        if level == pts[-1][1]:
            continue
        rate = d.float(rate_max / 10, rate_max)
        t_new = round(t + math.ceil(max(abs(level - pts[-1][1]) / rate, TIME_Q) / TIME_Q) * TIME_Q, 6)
        if t_new > latest:  # no room for this change: end on the level reached so far
            break
        t = t_new
        pts.append([t, level])
    if abs(pts[-1][1]) < min_abs:   # the final level did not fit: hold it from the start instead
        t = pts[1][0]
        pts = [[0.0, final], [t, final]]
    window = [round(t + settle_s, 6), duration]
    return {"shape": "points", "points": pts}, window


def tolerance_values(d: Draw, bands: Sequence[tuple[str, float, float, float]]) -> dict[str, float]:
    """{parameter key: value} with each value in its (low, nominal, high) band; u = 0 is nominal."""
    out = {}
    for key, lo, nom, hi in bands:
        u = d.float(-1.0, 1.0)
        x = nom + u * ((hi - nom) if u > 0 else (nom - lo))
        out[key] = float(f"{min(max(x, lo), hi):.6g}")
    return out


def fault_records(d: Draw, kinds: Sequence[str], time_band: tuple[float, float], magnitudes, max_faults: int = 1) -> list[dict]:
    """1..max_faults fault records as a case file writes them (mm, N, N/m), sorted by time."""
    n = d.integer(1, max_faults)
    out = []
    for _ in range(n):
        kind = d.choice(kinds)
        rec = {"kind": kind, "time_s": d.float(time_band[0], time_band[1], TIME_Q)}
        for k, name, lo, hi in magnitudes:
            if k == kind:
                q = 1e-3 if name == "friction_factor" or name.endswith("_mm") else 0.0
                v = d.float(lo, hi, q)
                rec[name] = float(f"{v:.6g}")
        out.append(rec)
    return sorted(out, key=lambda r: r["time_s"])


def scenario(d: Draw, domain: Domain, tolerance_bands=()) -> dict:
    """A generated case body for ``domain`` (duration, command, load, faults, mode, sets)."""
    dur = d.float(domain.duration_s[0], domain.duration_s[1], 0.1)
    body: dict = {"duration_s": dur}
    if domain.strategy == "hold":
        load, window = hold_load(d, dur, domain.load_N, domain.load_rate_N_s, domain.settle_s, domain.load_reversals,
                                 domain.min_abs_load_N)
        body.update(drive="off", brakes="released", command={"shape": "constant", "value": 0.0}, load=load,
                    hold_window_s=window)
    elif domain.strategy == "fault":
        t_first = domain.fault_time_s[0]
        body["command"] = speed_profile(d, dur, domain.speed_mm_s, domain.accel_mm_s2, ("trapezoid",),
                                        hold_to_end=True, ramp_done_by=t_first - 0.2)
        body["load"] = load_profile(d, dur, domain.load_N, domain.load_rate_N_s, domain.load_shapes, domain.min_abs_load_N)
        body["faults"] = fault_records(d, domain.faults, domain.fault_time_s, domain.fault_magnitudes, domain.max_faults)
    else:
        body["command"] = speed_profile(d, dur, domain.speed_mm_s, domain.accel_mm_s2, domain.command_shapes)
        body["load"] = load_profile(d, dur, domain.load_N, domain.load_rate_N_s, domain.load_shapes, domain.min_abs_load_N)
    sets = tolerance_values(d, tolerance_bands)
    if sets:
        body["sets"] = sets
    return body


# ---------------------------------------------------------------- public strategies
def speed_profiles(duration: float = 6.0, amplitude=(5.0, ACTUATOR_SPEED_MM_S), accel_max: float = ACTUATOR_ACCEL_MM_S2,
                   shapes=("trapezoid", "triangle", "sine", "steps")) -> st.SearchStrategy[dict]:
    return st.composite(lambda draw: speed_profile(HypothesisDraw(draw), duration, amplitude, accel_max, shapes))()


def load_profiles(duration: float = 6.0, envelope=(-29000.0, 29000.0), rate_max: float = 10000.0,
                  shapes=("constant", "ramp", "triangle", "sine", "steps")) -> st.SearchStrategy[dict]:
    return st.composite(lambda draw: load_profile(HypothesisDraw(draw), duration, envelope, rate_max, shapes))()


def hold_loads(duration: float = 5.0, envelope=(-40000.0, 40000.0), rate_max: float = 80000.0,
               settle_s: float = 0.5, reversals: bool = True, min_abs: float = 0.0) -> st.SearchStrategy[tuple[dict, list[float]]]:
    return st.composite(lambda draw: hold_load(HypothesisDraw(draw), duration, envelope, rate_max, settle_s, reversals,
                                               min_abs))()


def tolerance_sets(bands: Sequence[tuple[str, float, float, float]]) -> st.SearchStrategy[dict]:
    return st.composite(lambda draw: tolerance_values(HypothesisDraw(draw), bands))()


def fault_lists(kinds=("external_jam",), time_band=(2.0, 3.5), magnitudes=(), max_faults: int = 1) -> st.SearchStrategy[list]:
    return st.composite(lambda draw: fault_records(HypothesisDraw(draw), kinds, time_band, magnitudes, max_faults))()


def scenarios(domain: Domain, tolerance_bands=()) -> st.SearchStrategy[dict]:
    return st.composite(lambda draw: scenario(HypothesisDraw(draw), domain, tolerance_bands))()
