"""Campaign statistics per requirement, from the sample records ordered by sample index.

- failures / samples and the probability of violation with exact (Clopper-Pearson) bounds: the
  one-sided upper bound at the stated confidence is the number a certification statement quotes
  ("P(violation) <= p_u with 95 % confidence"); with zero failures in N it is 1 - (1 - C)^(1/N),
  about 3/N at 95 %, never zero;
- the distribution of the normalised margin (quantiles, histogram);
- the sensitivity of the margin to each parameter: Spearman rank correlation, largest |rho| first,
  and with a Saltelli design the first-order and total Sobol indices, largest total first;
- the worst samples (smallest margin first).

The numbers depend only on the records (read back from the campaign file, sorted by index), so a
campaign gives bit-identical statistics however many workers or machines ran it.
"""
from __future__ import annotations

import math
from typing import Iterable, Mapping

import numpy as np

QUANTILES = (0.0, 0.001, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0)
HISTOGRAM_BINS = 30
WORST = 5


def clopper_pearson_upper(failures: int, n: int, confidence: float = 0.95) -> float:
    """One-sided exact upper confidence bound of a binomial proportion."""
    from scipy.stats import beta

    if n <= 0:
        return 1.0
    if failures >= n:
        return 1.0
    return float(beta.ppf(confidence, failures + 1, n - failures))


def clopper_pearson_interval(failures: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided exact interval of a binomial proportion."""
    from scipy.stats import beta

    if n <= 0:
        return 0.0, 1.0
    a = 1.0 - confidence
    lo = 0.0 if failures == 0 else float(beta.ppf(a / 2, failures, n - failures + 1))
    hi = 1.0 if failures == n else float(beta.ppf(1 - a / 2, failures + 1, n - failures))
    return lo, hi


def samples_needed(target: float, confidence: float) -> int:
    """Failure-free samples needed for the one-sided upper bound to reach ``target``."""
    return int(math.ceil(math.log(1.0 - confidence) / math.log1p(-target)))


def statistical_verdict(failures: int, n: int, target: float, confidence: float) -> dict:
    """'pass' when the upper bound is within the target, 'fail' when even the lower bound exceeds it
    (violation shown at that confidence), 'inconclusive' otherwise (more samples needed)."""
    from scipy.stats import beta

    upper = clopper_pearson_upper(failures, n, confidence)
    lower = 0.0 if failures == 0 else float(beta.ppf(1.0 - confidence, failures, n - failures + 1))
    if upper <= target:
        status, why = "pass", f"P(violation) <= {upper:.3g} with {confidence:.0%} confidence (target {target:g})"
    elif lower > target:
        status, why = "fail", f"P(violation) >= {lower:.3g} with {confidence:.0%} confidence (target {target:g})"
    else:
        more = samples_needed(target, confidence) if failures == 0 else None
        why = (f"upper bound {upper:.3g} > target {target:g}; not demonstrated with {n} samples"
               + (f" ({more} failure-free samples would be)" if more else ""))
        status = "inconclusive"
    return {"status": status, "target": target, "confidence": confidence, "upper": upper, "lower": lower, "reason": why}


def spearman(x: np.ndarray, y: np.ndarray) -> float | None:
    from scipy.stats import spearmanr

    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    rho = spearmanr(x, y).statistic
    return None if not math.isfinite(rho) else float(rho)


def sensitivity(values: np.ndarray, keys: list[str], margins: np.ndarray) -> list[dict]:
    """Spearman rank correlation of the margin with each parameter, top drivers (largest |rho|) first.
    A negative rho: raising the parameter lowers the margin."""
    out = []
    for j, k in enumerate(keys):
        rho = spearman(values[:, j], margins)
        out.append({"parameter": k, "rho": rho})
    return sorted(out, key=lambda r: (-(abs(r["rho"]) if r["rho"] is not None else -1.0), r["parameter"]))


def histogram(margins: np.ndarray, bins: int = HISTOGRAM_BINS) -> dict:
    if margins.size == 0:
        return {"edges": [], "counts": []}
    lo, hi = float(margins.min()), float(margins.max())
    if lo == hi:
        lo, hi = lo - 0.5, hi + 0.5
    counts, edges = np.histogram(margins, bins=bins, range=(lo, hi))
    return {"edges": [float(e) for e in edges], "counts": [int(c) for c in counts]}


def sobol(margins: np.ndarray, n: int, keys: list[str]) -> list[dict] | None:
    """First-order and total Sobol indices from a Saltelli design's margins (rows A, B, AB_0..AB_d-1)."""
    from scipy.stats import sobol_indices

    d = len(keys)
    if margins.size != n * (d + 2) or not np.all(np.isfinite(margins)) or np.ptp(margins) == 0:
        return None
    f_a, f_b = margins[:n][None, :], margins[n:2 * n][None, :]
    f_ab = margins[2 * n:].reshape(d, 1, n)
    res = sobol_indices(func={"f_A": f_a, "f_B": f_b, "f_AB": f_ab}, n=n)
    first, total = np.reshape(res.first_order, (-1, d))[0], np.reshape(res.total_order, (-1, d))[0]
    rows = [{"parameter": k, "first_order": float(first[j]), "total": float(total[j])} for j, k in enumerate(keys)]
    return sorted(rows, key=lambda r: (-r["total"], r["parameter"]))


def requirement_statistics(rid: str, records: list[Mapping], keys: list[str], target=None,
                           sobol_base: int | None = None) -> dict:
    ok = [r for r in records if not r.get("error")]
    n = len(ok)
    margins = np.array([r["requirements"][rid]["margin"] for r in ok], dtype=float)
    failed = [r for r in ok if r["requirements"][rid]["failed"]]
    k = len(failed)
    conf = target.confidence if target is not None else 0.95
    lo, hi = clopper_pearson_interval(k, n, 0.95)
    values = np.array([[r["params"][key] for key in keys] for r in ok], dtype=float).reshape(n, len(keys))
    order = sorted(ok, key=lambda r: (r["requirements"][rid]["margin"], r["index"]))[:WORST]
    out = {
        "requirement": rid, "samples": n, "failures": k, "errors": len(records) - n,
        "p_violation": (k / n) if n else None,
        "p_upper_95": clopper_pearson_upper(k, n, 0.95),
        "p_interval_95": [lo, hi],
        "margin": {
            "quantiles": {f"{q:g}": float(np.quantile(margins, q)) for q in QUANTILES} if n else {},
            "mean": float(margins.mean()) if n else None,
            "std": float(margins.std(ddof=1)) if n > 1 else None,
            "histogram": histogram(margins),
        },
        "sensitivity": sensitivity(values, keys, margins) if n else [],
        "sobol": sobol(margins, sobol_base, keys) if sobol_base and n == len(records) else None,
        "worst": [{"index": r["index"], "margin": r["requirements"][rid]["margin"], "failed": r["requirements"][rid]["failed"],
                   "case": r["requirements"][rid]["case"],
                   "metric": r["requirements"][rid]["metric"], "params": r["params"]} for r in order],
        "first_failures": [r["index"] for r in failed[:20]],
        "verdict": None,
    }
    if target is not None:
        v = statistical_verdict(k, n, target.probability, conf)
        if out["errors"] and v["status"] == "pass":  # a diverged run is an error, never a pass
            v["status"] = "inconclusive"
            v["reason"] += f"; but {out['errors']} sample(s) diverged and were not judged"
        out["verdict"] = v
    return out


def campaign_statistics(records: Iterable[Mapping], keys: list[str], checks, sobol_base: int | None = None) -> dict:
    """Statistics of every requirement of the campaign; records are sorted by index first.
    ``sobol_base``: n of a Saltelli design, for Sobol indices (None: no indices)."""
    recs = sorted(records, key=lambda r: r["index"])
    return {
        "samples": len(recs),
        "errors": [{"index": r["index"], "error": r["error"]} for r in recs if r.get("error")][:50],
        "requirements": {ch.requirement: requirement_statistics(ch.requirement, recs, keys, ch.target, sobol_base)
                         for ch in checks},
    }
