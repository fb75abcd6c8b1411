"""verification/stl/vectorised.py gives every node of a formula the robustness RTAMT's own offline evaluation
gives it, sample for sample: on random formulas over random traces (with ties), on every shipped STL criterion
on its cases, and it hands RTAMT what it does not take (timed until/since, sqrt, NaN)."""
from __future__ import annotations

import numpy as np
import pytest

from thsa_verify.verification.evidence.case_run import run_case
from thsa_verify.verification.evidence.cases import load_case
from thsa_verify.verification.requirements.items import load_requirements
from thsa_verify.verification.stl import vectorised
from thsa_verify.verification.stl.criterion import is_stl_criterion
from thsa_verify.verification.stl.formula import monitor_spec
from thsa_verify.verification.stl.monitor import monitor, period_us, signals

NAMES = ("a", "b", "c")


def _rtamt(spec, t, arrays):
    """RTAMT's robustness per node (its results dict, first n samples: a timed operator pads its child's list)."""
    spec.evaluate({"time": [round(float(x), 9) for x in t], **{k: v.tolist() for k, v in arrays.items()}})
    return {node: np.asarray(v[:len(t)], dtype=float) for node, v in spec.ast.offline_results.items() if node != "time"}


def _same(ours, theirs):
    """Every node's robustness equal, bit for bit (a zero's sign too: record() writes -0.0 and 0.0 apart)."""
    assert ours is not None
    for node, v in ours.items():
        w = theirs[node]
        assert np.array_equal(v, w) and np.array_equal(np.signbit(v), np.signbit(w)), (type(node).__name__, v, w)
    assert set(theirs) == set(ours)


def _formula(rng, depth=0) -> str:
    atoms = ["a <= {k}", "a >= b", "b < {k}", "c > 0.5", "a == b", "a !== {k}", "abs(a - b) <= {k}",
             "a + b >= {k}", "a * c <= {k}", "a - {k} >= b", "a <= 0", "b >= 0"]
    if depth >= 3 or rng.random() < 0.25:
        return "(" + rng.choice(atoms).format(k=float(rng.integers(-3, 4)) / 2) + ")"
    lo = int(rng.integers(0, 6))
    win = f"[{lo / 1000:g}:{(lo + int(rng.integers(0, 8))) / 1000:g}]"
    unary = ["not", "always", "eventually", "historically", "once", "prev", "next", "rise", "fall",
             "always" + win, "eventually" + win, "historically" + win, "once" + win]
    binary = ["and", "or", "implies", "iff", "xor", "until", "since"]
    if rng.random() < 0.5:
        return f"{rng.choice(unary)}({_formula(rng, depth + 1)})"
    return f"({_formula(rng, depth + 1)} {rng.choice(binary)} {_formula(rng, depth + 1)})"


def _trace(rng, n):
    """Few distinct values, so that ties are everywhere, 0.0 and -0.0 among them."""
    t = np.arange(n) * 1e-3
    signed = lambda v: np.where(rng.random(n) < 0.5, -v, v)   # noqa: E731  (-0.0 where v is 0)
    return t, {"a": signed(rng.integers(0, 4, n) / 2.0), "b": signed(rng.integers(0, 4, n) / 2.0),
               "c": rng.integers(0, 2, n).astype(float)}


def test_random_formulas_on_random_traces_match_rtamt_node_by_node():
    rng = np.random.default_rng(20261224)
    checked = declined = 0
    for _ in range(400):
        text = _formula(rng)
        spec = monitor_spec(text, NAMES, 1000)
        t, arrays = _trace(rng, int(rng.integers(2, 40)))   # RTAMT fails on one sample (UnboundLocalError)
        ours, theirs = vectorised.evaluate(spec, arrays, len(t)), _rtamt(spec, t, arrays)
        if ours is None:   # declined only where a sub-formula is NaN (inf - inf), which RTAMT's order decides
            assert any(np.isnan(v).any() for v in theirs.values()), text
            declined += 1
            continue
        _same(ours, theirs)
        checked += 1
    assert checked >= 300 and declined >= 1, (checked, declined)


def test_a_bound_off_the_sampling_grid_raises_as_rtamt_does():
    from rtamt.exception.exception import RTAMTException

    spec = monitor_spec("always[0:0.0015](a <= 1)", NAMES, 1000)
    t, arrays = _trace(np.random.default_rng(1), 10)
    with pytest.raises(RTAMTException, match="multiple of the sampling period"):
        vectorised.evaluate(spec, arrays, len(t))
    with pytest.raises(RTAMTException, match="multiple of the sampling period"):
        _rtamt(spec, t, arrays)


@pytest.mark.parametrize("text", ["((a <= 1) until[0:0.003] (b >= 0))", "((a <= 1) since[0:0.003] (b >= 0))",
                                  "sqrt(abs(a)) <= 1"])
def test_what_it_does_not_evaluate_goes_to_rtamt(text):
    spec = monitor_spec(text, NAMES, 1000)
    t, arrays = _trace(np.random.default_rng(2), 12)
    assert vectorised.evaluate(spec, arrays, len(t)) is None


def test_a_signal_with_nan_goes_to_rtamt():
    spec = monitor_spec("always(a <= 1)", NAMES, 1000)
    t, arrays = _trace(np.random.default_rng(3), 12)
    arrays["a"][4] = np.nan
    assert vectorised.evaluate(spec, arrays, len(t)) is None


def _shipped_pairs():
    pairs = []
    for req in load_requirements().requirements:
        for c in req.criteria:
            if is_stl_criterion(c):
                for cid in (c.cases or req.verified_by):
                    pairs.append((req.id, c, cid))
    return pairs


def test_every_shipped_criterion_on_its_cases_matches_rtamt():
    pairs = _shipped_pairs()
    assert len(pairs) >= 10
    runs = {}
    for rid, c, cid in pairs:
        if cid not in runs:
            case = load_case(cid)
            runs[cid] = (run_case(case).result, case)
        res, case = runs[cid]
        arrays = signals(c, res, case)
        spec = monitor_spec(c.compiled.normalised, tuple(b.name for b in c.bindings), period_us(np.asarray(res.t)))
        _same(vectorised.evaluate(spec, arrays, len(res.t)), _rtamt(spec, res.t, arrays))
        assert monitor(c, res, case).record() == monitor(c, res, case, engine="rtamt").record(), (rid, c.name, cid)
