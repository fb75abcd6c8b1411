"""RTAMT's discrete-time offline STL semantics over numpy arrays: the same robustness, sample for sample.

RTAMT (rtamt/semantics/stl/discrete_time/offline/ast_visitor.py) evaluates a formula sample by sample in
Python: on the 5-10 s traces of an exploration (5 000-10 000 rows at 1 ms) it took 67 % of each scenario's
time (31 of 47 ms; tools/bench_explore.py --only throughput), six times the simulation's. This module walks
the *same* syntax tree RTAMT parsed (``formula.monitor_spec``) and gives every node the robustness array
RTAMT's visitor gives it, with the same floating-point operation per sample (a difference, an absolute
value, a negation, a min or a max: each exact, so the results are bit-identical), but as whole-array
operations:

- predicates ``L <= R`` / ``L >= R`` (and ``<``, ``>``): ``R - L`` / ``L - R``; ``==``: ``-|L - R|``;
  ``!==``: ``|L - R|``; ``not``: ``-x``; ``and``/``or``: min/max; ``implies``: ``max(-L, R)``; ``iff``:
  ``-|L - R|``; ``xor``: ``|L - R|``; ``abs``, ``+``, ``-``, ``*``;
- ``always``/``eventually`` (to the end of the trace): the running min/max from the end; ``historically``/
  ``once``: from the start; ``until``/``since``: RTAMT's recurrence itself (max(min(l, next), r)), compiled
  (since: on the reversed arrays); ``prev``/``next`` (weak: +inf at the edge; strong: -inf), ``rise``/``fall``;
- ``always[a:b]``/``eventually[a:b]``: the min/max of samples ``i+a .. min(i+b, n-1)`` (+inf/-inf when
  ``i+a`` is past the end), ``historically[a:b]``/``once[a:b]``: of ``max(i-b, 0) .. i-a`` (+inf/-inf
  before the start), by scipy.ndimage's running min/max filters (O(n) whatever the window);
  bounds in samples from RTAMT's own ``time_unit_transformer`` (which raises for a bound that is not a
  multiple of the sampling period, as RTAMT's evaluation does).

Anything else (the timed ``until``/``since``; ``sqrt``, ``exp``, ``pow`` and a division by zero, where
RTAMT's ``math`` calls raise; a signal or a sub-formula holding NaN (``iff`` of two infinite robustness
values), whose min/max RTAMT's argument order decides; a variable's field access) returns None, and the
caller runs RTAMT itself. tests/test_stl_vectorised.py compares every node of every shipped criterion on
its cases, and random formulas on random traces, with RTAMT.

Equal also in a zero's sign: Python's min(l, r)/max(l, r) return ``l`` on a tie and numpy's the second
argument, so the binary nodes pass their arguments swapped, and a window's zero takes the sign of its first
zero (Python's min over a list keeps the earliest of equal values). One divergence is RTAMT's: its timed
always/eventually pad their child's sample list in place when the trace is no longer than the bound, and
when that child is a bare variable the padding lands in the dataset's shared list, which later nodes then
read (wrong values, or an IndexError); this module does not. Such a trace is shorter than the formula's
horizon, so the monitor's verdict is inconclusive either way.
"""
from __future__ import annotations

import numba
import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d

INF = float("inf")


@numba.njit(cache=True)
def _until(left, right):   # RTAMT visitUntil: from the end, out = max(min(l, next), r), next = -inf past it
    n = len(left)
    out = np.empty(n)
    nxt = -np.inf
    for i in range(n - 1, -1, -1):
        o = nxt if nxt < left[i] else left[i]     # Python's min(l, next)
        o = right[i] if right[i] > o else o       # Python's max(o, r)
        out[i] = o
        nxt = o
    return out


class Unsupported(Exception):
    """A node this module does not evaluate: the caller falls back to RTAMT."""


def _window(x: np.ndarray, lo: int, hi: int, fn, pad: float) -> np.ndarray:
    """``out[i] = fn(x[i+lo .. i+hi] within the trace)``, ``pad`` where that range holds no sample (lo <= hi).

    Python's min()/max() over the window keep the earliest of equal values; the filters may not, which
    matters only between 0.0 and -0.0: a zero result takes the sign of the window's first zero."""
    n = len(x)
    w = hi - lo + 1
    z = np.full(n + w - 1, pad)                   # z[k] = x[k + lo] where that is a sample
    src_a, src_b = max(lo, 0), min(n + hi, n)     # the samples some window reaches
    if src_b > src_a:
        z[src_a - lo:src_b - lo] = x[src_a:src_b]
    # the filter's window at index j covers z[j - w//2 - origin .. ] : origin -(w//2) puts it at z[j .. j+w-1]
    out = fn(z, size=w, mode="constant", cval=pad, origin=-(w // 2))[:n]
    zero = np.flatnonzero(out == 0)
    if zero.size:
        idx = np.where(x == 0, np.arange(n), n)
        first = np.minimum.accumulate(idx[::-1])[::-1]          # the first zero at or after each sample
        out[zero] = x[first[np.maximum(zero + lo, 0)]]
    return out


def _shift_back(x: np.ndarray, pad: float) -> np.ndarray:   # out[i] = x[i-1], pad at i = 0
    return np.concatenate(([pad], x[:-1])) if len(x) else x.copy()


def _shift_on(x: np.ndarray, pad: float) -> np.ndarray:     # out[i] = x[i+1], pad at the end
    return np.concatenate((x[1:], [pad])) if len(x) else x.copy()


class _Evaluator:
    def __init__(self, spec, data: dict[str, np.ndarray], n: int):
        self.data, self.n = data, n
        self.results: dict = {}
        self.interp = spec.offline_interpreter
        if getattr(spec, "set_ast_flag", False) is not True:   # as AbstractOfflineSpecification.evaluate
            self.interp.set_ast(spec.ast)
            spec.set_ast_flag = True

    def visit(self, node) -> np.ndarray:
        k = type(node).__name__
        f = getattr(self, "_" + k, None)
        if f is None:
            raise Unsupported(k)
        out = f(node)
        if np.isnan(out).any():   # inf - inf of an iff, xor or predicate: RTAMT's min/max then depend on order
            raise Unsupported("NaN")
        self.results[node] = out
        return out

    def one(self, node) -> np.ndarray:
        return self.visit(node.children[0])

    def two(self, node) -> tuple[np.ndarray, np.ndarray]:
        # children[0] and [1], as RTAMT's visitor reads them (an arithmetic node's list can hold more: RTAMT's
        # tree builder appends its operands twice)
        return self.visit(node.children[0]), self.visit(node.children[1])

    def bounds(self, node) -> tuple[int, int]:
        return self.interp.time_unit_transformer(node)   # RTAMTException for a bound off the sampling grid

    # leaves and arithmetic
    def _Variable(self, node):
        if node.field:
            raise Unsupported("field access")
        return self.data[node.var]

    def _Constant(self, node):
        return np.full(self.n, float(node.val))

    def _Abs(self, node):
        return np.abs(self.one(node))

    def _Addition(self, node):
        a, b = self.two(node)
        return a + b

    def _Subtraction(self, node):
        a, b = self.two(node)
        return a - b

    def _Multiplication(self, node):
        a, b = self.two(node)
        return a * b

    def _Division(self, node):
        a, b = self.two(node)
        if not np.all(b != 0):
            raise Unsupported("division by zero")
        return a / b

    def _Predicate(self, node):
        from rtamt.semantics.enumerations.comp_oper import StlComparisonOperator as Op

        a, b = self.two(node)
        v = node.operator.value
        if v in (Op.LEQ.value, Op.LESS.value):
            return b - a
        if v in (Op.GEQ.value, Op.GREATER.value):
            return a - b
        if v == Op.EQ.value:
            return -np.abs(a - b)
        if v == Op.NEQ.value:
            return np.abs(a - b)
        raise Unsupported(f"predicate operator {node.operator}")

    # Boolean
    def _Neg(self, node):
        return -self.one(node)

    # RTAMT's min(l, r) / max(l, r) return l on a tie, numpy's minimum / maximum their second argument: the
    # arguments are swapped so that a tie between 0.0 and -0.0 gives RTAMT's zero
    def _Conjunction(self, node):
        a, b = self.two(node)
        return np.minimum(b, a)

    def _Disjunction(self, node):
        a, b = self.two(node)
        return np.maximum(b, a)

    def _Implies(self, node):
        a, b = self.two(node)
        return np.maximum(b, -a)

    def _Iff(self, node):
        a, b = self.two(node)
        return -np.abs(a - b)

    def _Xor(self, node):
        a, b = self.two(node)
        return np.abs(a - b)

    # untimed temporal
    # accumulate's minimum(acc, x) returns x on a tie, as RTAMT's min(x, prev_out)
    def _Always(self, node):
        x = self.one(node)
        return np.minimum.accumulate(x[::-1])[::-1].copy()

    def _Eventually(self, node):
        x = self.one(node)
        return np.maximum.accumulate(x[::-1])[::-1].copy()

    def _Until(self, node):
        a, b = self.two(node)
        return _until(a, b)

    def _Since(self, node):   # RTAMT visitSince: _until's recurrence run from the start (the same operations)
        a, b = self.two(node)
        return _until(np.ascontiguousarray(a[::-1]), np.ascontiguousarray(b[::-1]))[::-1].copy()

    def _Historically(self, node):
        return np.minimum.accumulate(self.one(node))

    def _Once(self, node):
        return np.maximum.accumulate(self.one(node))

    def _Previous(self, node):
        return _shift_back(self.one(node), INF)

    def _StrongPrevious(self, node):
        return _shift_back(self.one(node), -INF)

    def _Next(self, node):
        return _shift_on(self.one(node), INF)

    def _StrongNext(self, node):
        return _shift_on(self.one(node), -INF)

    def _Rise(self, node):   # min(-prev, x)
        x = self.one(node)
        return np.minimum(x, -_shift_back(x, -INF))

    def _Fall(self, node):   # min(prev, -x)
        x = self.one(node)
        return np.minimum(-x, _shift_back(x, INF))

    # timed temporal
    def _TimedAlways(self, node):
        x = self.one(node)
        a, b = self.bounds(node)
        return _window(x, a, b, minimum_filter1d, INF)

    def _TimedEventually(self, node):
        x = self.one(node)
        a, b = self.bounds(node)
        return _window(x, a, b, maximum_filter1d, -INF)

    def _TimedHistorically(self, node):
        x = self.one(node)
        a, b = self.bounds(node)
        return _window(x, -b, -a, minimum_filter1d, INF)

    def _TimedOnce(self, node):
        x = self.one(node)
        a, b = self.bounds(node)
        return _window(x, -b, -a, maximum_filter1d, -INF)


def evaluate(spec, data: dict[str, np.ndarray], n: int) -> dict | None:
    """Robustness of every node of ``spec``'s formula on ``data`` (signal name -> float array, one sample per
    log row, ``n`` rows), keyed by node like RTAMT's ``ast.offline_results``; None when RTAMT must evaluate it (see the
    module docstring). Raises what RTAMT raises for a bound that is not a multiple of the sampling period."""
    arrays = {k: np.asarray(v, dtype=float) for k, v in data.items()}
    if any(np.isnan(v).any() for v in arrays.values()):
        return None
    ev = _Evaluator(spec, arrays, n)
    try:
        for root in spec.ast.specs:
            ev.visit(root)
    except Unsupported:
        return None
    return ev.results
