"""Offline monitoring of one STL criterion on one simulation trace with RTAMT (discrete time).

The log is sampled at a fixed step (``solver.log_dt``, 1 ms), which is RTAMT's sampling period;
bounds must be multiples of it. The signals are computed from the log (:mod:`.signals`); the normalised
formula (:mod:`.formula`, parsed by RTAMT) is evaluated with RTAMT's discrete-time offline semantics,
which give the robustness signal of every sub-formula, from which the verdict, the time of the worst
robustness and the failing sub-formula are read. :mod:`.vectorised` evaluates RTAMT's tree with the same
operations on whole arrays (bit-identical; monitor() as a whole 7-67x faster on the shipped criteria); a
formula or trace it does not take (a timed until or since, NaN, ...) is fed to RTAMT itself as lists
(``engine="rtamt"`` forces that).

Finite trace, bounded horizons: a formula ``always(phi)`` is judged on the times ``t`` at which the
whole obligation of ``phi`` lies inside the trace (``t + horizon(phi) <= end``); its robustness is
the smallest robustness of ``phi`` there. Where an obligation runs past the end of the trace and is
open there (``phi = A implies B`` triggered, A true, in that tail; or the truncated ``phi`` not
met), or when no time at all can be judged, the verdict is *inconclusive* (a not-run, never a pass).
So is a *vacuous* ``always(A implies B)``: when ``A`` never holds at a judged time (robustness > 0), the
formula is true and checked nothing (a jam case in which the jam never came). Any other formula is
judged at t = 0 and is inconclusive when its horizon exceeds the trace.
"""
from __future__ import annotations

import math
from functools import lru_cache
from dataclasses import dataclass, field

import numpy as np

from thsa_verify.verification.stl import vectorised
from thsa_verify.verification.stl.formula import kind, monitor_spec, parse_tree, render
from thsa_verify.verification.stl.signals import compute

PASS, FAIL, INCONCLUSIVE = "pass", "fail", "inconclusive"
SERIES_BUCKETS = 300
CLIP = 1e3  # robustness beyond +-CLIP (e.g. +-inf of empty windows) is plotted at the clip


@dataclass
class Outcome:
    """What one criterion's monitor says about one trace (JSON-able via :meth:`record`)."""

    name: str
    formula: str
    status: str
    robustness: float | None
    t_worst: float | None
    horizon_s: float
    trace_end_s: float
    checked_until_s: float | None
    reason: str = ""
    explanation: list = field(default_factory=list)  # [{formula, t, robustness, note}], outermost first
    series: dict = field(default_factory=dict)       # {"t": [...], "robustness": [...]} (decimated)

    def record(self) -> dict:
        r = lambda x: None if x is None or not math.isfinite(x) else round(float(x), 6)  # noqa: E731
        return {"name": self.name, "formula": self.formula, "status": self.status, "robustness": r(self.robustness),
                "t_worst": r(self.t_worst), "horizon_s": r(self.horizon_s), "trace_end_s": r(self.trace_end_s),
                "checked_until_s": r(self.checked_until_s), "reason": self.reason, "explanation": self.explanation,
                "series": self.series}


def period_us(t: np.ndarray) -> int:
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1e-3
    return max(1, int(round(dt * 1e6)))


def signals(criterion, result, case) -> dict[str, np.ndarray]:
    return {b.name: np.asarray(compute(b.signal, result, case), dtype=float) for b in criterion.bindings}


def dataset(result, arrays: dict[str, np.ndarray]) -> dict:
    """RTAMT's offline input: the time and every signal as lists."""
    data = {"time": [round(float(x), 9) for x in result.t]}
    data.update({name: v.tolist() for name, v in arrays.items()})
    return data


def _decimate(t: np.ndarray, y: np.ndarray, buckets: int = SERIES_BUCKETS) -> dict:
    """Minimum per bucket (the worst robustness survives the downsampling), rounded for determinism."""
    y = np.clip(np.nan_to_num(y, nan=-CLIP, posinf=CLIP, neginf=-CLIP), -CLIP, CLIP)
    n = len(t)
    if n > buckets:
        edges = np.linspace(0, n, buckets + 1).astype(int)
        idx = np.array([a + int(np.argmin(y[a:b])) for a, b in zip(edges[:-1], edges[1:]) if b > a])
        t, y = t[idx], y[idx]
    return {"t": [round(float(x), 6) for x in t], "robustness": [round(float(x), 6) for x in y]}


@lru_cache(maxsize=256)
def _source_tree(source: str, names: tuple[str, ...]):
    return parse_tree(source, list(names))[1]


class _Trees:
    """The normalised tree RTAMT evaluated (robustness per node) and the source tree (text per node),
    walked in step: their structure is the same above the predicates."""

    def __init__(self, spec, criterion, results):
        self.spec = spec
        self.norm = spec.ast.specs[0]
        self.src = _source_tree(criterion.compiled.source, tuple(b.name for b in criterion.bindings))
        self.results = results

    def rho(self, node) -> np.ndarray:
        return np.asarray(self.results[node], dtype=float)


def _explain(trees: _Trees, norm, src, i: int, t: np.ndarray, end: int, depth: int = 0) -> list[dict]:
    """Why ``norm`` is violated at sample ``i``: the chain of sub-formulas down to an atom."""
    rho = trees.rho(norm)
    step = {"formula": render(src), "t": round(float(t[i]), 6), "robustness": round(float(rho[i]), 6) if math.isfinite(rho[i]) else None}
    out = [step]
    if depth > 12:
        return out
    k = kind(norm)
    nk, sk = getattr(norm, "children", []) or [], getattr(src, "children", []) or []
    if k == "Implies":
        step["note"] = "the antecedent held and the consequent failed"
        return out + _explain(trees, nk[1], sk[1], i, t, end, depth + 1)
    if k in ("Conjunction",):
        j = int(np.argmin([trees.rho(c)[i] for c in nk]))
        return out + _explain(trees, nk[j], sk[j], i, t, end, depth + 1)
    if k in ("Disjunction",):
        step["note"] = "no alternative held"
        j = int(np.argmax([trees.rho(c)[i] for c in nk]))
        return out + _explain(trees, nk[j], sk[j], i, t, end, depth + 1)
    if k in ("TimedAlways", "Always", "TimedEventually", "Eventually"):
        period = float(t[1] - t[0]) if len(t) > 1 else 1.0
        if k.startswith("Timed"):
            a = i + int(round(float(norm.begin) * _unit(norm.begin_unit or norm.end_unit) / period))
            b = i + int(round(float(norm.end) * _unit(norm.end_unit) / period))
        else:
            a, b = i, end
        a, b = min(a, end), min(b, end)
        child = trees.rho(nk[0])[a:b + 1]
        if not child.size:
            step["note"] = "its window lies past the end of the trace"
            return out
        if "Always" in k:
            j = a + int(np.argmin(child))
            step["note"] = f"violated at t = {t[j]:.4f} s inside its window [{t[a]:.4f}, {t[b]:.4f}] s"
        else:
            j = a + len(child) - 1 - int(np.argmax(child[::-1]))  # the latest of the best: the deadline on ties
            step["note"] = f"never held in [{t[a]:.4f}, {t[b]:.4f}] s (closest at t = {t[j]:.4f} s)"
        return out + _explain(trees, nk[0], sk[0], j, t, end, depth + 1)
    if k == "Until":  # A until B (strong, finite trace): B must come, A hold at every sample before it
        a_rho, b_rho = trees.rho(nk[0]), trees.rho(nk[1])
        held = np.flatnonzero(b_rho[i:end + 1] >= 0)
        if not held.size:
            j = i + int(np.argmax(b_rho[i:end + 1]))
            step["note"] = f"`{render(sk[1])}` never held in [{t[i]:.4f}, {t[end]:.4f}] s (closest at t = {t[j]:.4f} s)"
            return out + _explain(trees, nk[1], sk[1], j, t, end, depth + 1)
        jb = i + int(held[0])
        j = i + int(np.argmin(a_rho[i:max(jb, i + 1)]))  # A need not hold where B does
        step["note"] = f"`{render(sk[0])}` was violated at t = {t[j]:.4f} s, before `{render(sk[1])}` held at t = {t[jb]:.4f} s"
        return out + _explain(trees, nk[0], sk[0], j, t, end, depth + 1)
    if k == "Neg":
        step["note"] = "the negated formula held"
    return out


def _unit(u: str) -> float:
    return {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}[u or "s"]


def monitor(criterion, result, case, engine: str = "auto") -> Outcome:
    """Evaluate ``criterion`` (a :class:`~.criterion.StlCriterion`) on one simulation result; ``engine``
    auto (:mod:`.vectorised`, RTAMT where it declines) or rtamt (RTAMT's own evaluation)."""
    from rtamt.exception.exception import RTAMTException

    comp = criterion.compiled
    t = np.asarray(result.t, dtype=float)
    t_end = float(t[-1] - t[0]) if len(t) else 0.0
    names = tuple(b.name for b in criterion.bindings)
    base = dict(name=criterion.name, formula=criterion.stl, horizon_s=comp.horizon_s, trace_end_s=t_end)
    try:
        spec = monitor_spec(comp.normalised, names, period_us(t))
        arrays = signals(criterion, result, case)
        results = vectorised.evaluate(spec, arrays, len(t)) if engine == "auto" else None
        if results is None:
            if len(t) < 2:   # RTAMT's offline evaluation fails on one sample (an UnboundLocalError, not its own)
                return Outcome(status=INCONCLUSIVE, robustness=None, t_worst=None, checked_until_s=None,
                               reason="cannot monitor a trace of one sample", **base)
            spec.evaluate(dataset(result, arrays))
            results = spec.ast.offline_results
    except RTAMTException as exc:
        return Outcome(status=INCONCLUSIVE, robustness=None, t_worst=None, checked_until_s=None,
                       reason=f"cannot monitor on this trace: {str(exc).replace('RTAMT Exception:', '').strip()}", **base)
    trees = _Trees(spec, criterion, results)
    top, src = trees.norm, trees.src
    n = len(t)
    if kind(top) == "Always":  # always(phi): judge phi wherever its whole obligation lies inside the trace
        inner, inner_src = top.children[0], src.children[0]
        rho = trees.rho(inner)
        h = comp.horizon_s
        limit = t[-1] - h + 1e-9
        ok = t <= limit
        series = _decimate(t, rho)
        if not ok.any():
            return Outcome(status=INCONCLUSIVE, robustness=None, t_worst=None, checked_until_s=None, series=series,
                           reason=f"horizon {h:g} s exceeds the {t_end:g} s trace: nothing can be judged", **base)
        w = np.flatnonzero(ok)
        j = int(w[np.argmin(rho[w])])
        robust = float(rho[j])
        tail = np.flatnonzero(~ok)
        checked = float(t[w[-1]])
        if robust < 0:
            expl = _explain(trees, inner, inner_src, j, t, n - 1)
            last = expl[-1]
            why = (f"violated at t = {t[j]:.4f} s (robustness {robust:+.4g}): " + "; ".join(
                f"{e['formula']}" + (f" ({e['note']})" if e.get("note") else "") for e in expl[1:] or expl)
                   + f" -- failing sub-formula `{last['formula']}` at t = {last['t']:.4f} s")
            return Outcome(status=FAIL, robustness=robust, t_worst=float(t[j]), checked_until_s=checked,
                           reason=why, explanation=expl, series=series, **base)
        # An obligation in the tail is open when it was triggered there (the antecedent of an
        # implication held) or when its truncated value is not met: it cannot be seen to its end.
        open_ = rho[tail] < 0
        if kind(inner) == "Implies":
            open_ |= trees.rho(inner.children[0])[tail] > 0
        if tail.size and open_.any():
            k = int(tail[np.flatnonzero(open_)[0]])
            return Outcome(status=INCONCLUSIVE, robustness=robust, t_worst=float(t[k]), checked_until_s=checked, series=series,
                           reason=(f"an obligation starting at t = {t[k]:.4f} s runs past the end of the trace "
                                   f"({t_end:g} s, horizon {h:g} s) and is not met inside it"), **base)
        # Vacuity: an implication whose antecedent never held checked nothing (a jam case whose jam never
        # came, an ``assume`` window that never opened). That is no evidence, so it cannot be a pass.
        if kind(inner) == "Implies" and not (trees.rho(inner.children[0])[w] > 0).any():
            trigger = render(inner_src.children[0])
            return Outcome(status=INCONCLUSIVE, robustness=robust, t_worst=None, checked_until_s=checked, series=series,
                           reason=(f"vacuous: the antecedent `{trigger}` never held on this trace (judged until "
                                   f"{checked:g} s), so nothing was checked"), **base)
        return Outcome(status=PASS, robustness=robust, t_worst=float(t[j]), checked_until_s=checked, series=series, **base)
    rho = trees.rho(top)
    series = _decimate(t, rho)
    if comp.horizon_s > t_end + 1e-9:
        return Outcome(status=INCONCLUSIVE, robustness=None, t_worst=None, checked_until_s=None, series=series,
                       reason=f"horizon {comp.horizon_s:g} s exceeds the {t_end:g} s trace", **base)
    robust = float(rho[0])
    if robust < 0:
        expl = _explain(trees, top, src, 0, t, n - 1)
        last = expl[-1]
        return Outcome(status=FAIL, robustness=robust, t_worst=last["t"], checked_until_s=0.0, explanation=expl, series=series,
                       reason=f"violated (robustness {robust:+.4g}): failing sub-formula `{last['formula']}` at t = {last['t']:.4f} s",
                       **base)
    return Outcome(status=PASS, robustness=robust, t_worst=0.0, checked_until_s=0.0, series=series, **base)
