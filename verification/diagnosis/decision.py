"""Statistics that decide whether a candidate explains the discrepancy, without crying wolf.

All sums of squares are of whitened residuals (unit-variance noise, see ``noise``). A candidate is
accepted only if every test passes:

1. information criterion: its grid-profile BIC gain ``SSR_0 - min_k SSR_k - p ln n`` beats the
   ``1 - alpha / m`` quantile of the same statistic over replicates of the fitted current model
   with the measured noise (a fixed BIC threshold flags effects on clean, long records);
2. blocked cross-validation: refitted on the other folds (time segments dealt in turn), it lowers
   the error on the held-out fold, summed over folds (``cv_gain > 0``); candidates not refined are
   cross-validated on their grid (the grid point chosen on the training folds);
3. its fitted parameters are away from their physical bounds and their 95 % intervals exclude the
   value meaning "no effect";
4. its residual signature matches: the error it removes lies where its physics acts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from thsa_verify.verification.diagnosis.candidates import Candidate, ParamSpec

ALPHA = 0.05
N_REPLICATES = 400
CHUNK = 50
N_FOLDS = 5
SEGMENT_S = 0.25             # cross-validation time segments, dealt to the folds in turn
AMBIGUITY_BIC = 10.0         # BIC difference under which two candidates are not told apart ("strong" evidence)
BOUND_MARGIN = 0.01          # of the parameter range
Z95 = 1.959964
SIGNATURE_MIN_SHARE = 0.33
SIGNATURE_MIN_ENRICHMENT = 1.0
SIGNATURE_SLACK = 0.15
# Windows that cover more of the record than this cannot localise a gain: the signature test still runs (a
# gain in the rest still fails it), but the report says the candidate was not localised on this record,
# and its naming rests on the statistical tests (significance, cross-validation, bounds, no-effect value).
LOCALISABLE_MAX_SHARE = 0.75
CV_MIN = 0.005               # held-out SSR must fall by at least 0.5 %


@dataclass
class GridStats:
    """Whitened predictions of the current model and of a candidate's grid points."""

    d: np.ndarray               # (K, N) m_k - m0_hat
    Q: list[np.ndarray] | None  # per k orthonormal sensor basis (N, 2), or None
    Q0: np.ndarray | None       # sensor basis of the current model, or None
    ssr: np.ndarray             # measured SSR of each grid point
    ssr0: float                 # measured SSR of the current model


def orthonormal(B: np.ndarray) -> np.ndarray:
    q, _ = np.linalg.qr(B)
    return q


def null_statistics(grids: list[GridStats], ps: list[int], n_eff: int, rng: np.random.Generator,
                    n_rep: int = N_REPLICATES) -> list[np.ndarray]:
    """BIC gain of each grid's best point over replicates z_r = m0_hat + eps_r, eps_r ~ N(0, I).

    In whitened coordinates the measured noise is unit white noise, so a replicate of the fitted
    current model is a standard normal draw around it; the same draws serve every candidate of a
    step. The current model itself is a point of every grid (gain 0), as for the measured statistic."""
    N = grids[0].d.shape[1]
    prep = []
    for gs in grids:
        dd = np.einsum("ij,ij->i", gs.d, gs.d)
        Qd = None if gs.Q is None else np.array([q.T @ gs.d[k] for k, q in enumerate(gs.Q)])
        prep.append((dd, Qd))
    outs: list[list[np.ndarray]] = [[] for _ in grids]
    done = 0
    while done < n_rep:
        r = min(CHUNK, n_rep - done)
        E = rng.standard_normal((r, N))
        ee = np.einsum("ij,ij->i", E, E)
        for g, (gs, p, (dd, Qd)) in enumerate(zip(grids, ps, prep)):
            ssr0 = ee - (np.sum((E @ gs.Q0) ** 2, axis=1) if gs.Q0 is not None else 0.0)
            ssrk = ee[:, None] - 2.0 * (E @ gs.d.T) + dd[None, :]
            if gs.Q is not None:
                for k, q in enumerate(gs.Q):
                    proj = E @ q - Qd[k][None, :]
                    ssrk[:, k] -= np.sum(proj ** 2, axis=1)
            outs[g].append(np.maximum(np.max(ssr0[:, None] - ssrk, axis=1), 0.0) - p * math.log(n_eff))
        done += r
    return [np.concatenate(o) for o in outs]


def threshold(null: np.ndarray, m: int) -> float:
    return float(np.quantile(null, 1.0 - ALPHA / max(m, 1)))


def block_ids(n_time: int, n_channels: int, dt: float, folds: int = N_FOLDS) -> np.ndarray:
    """Fold of each sample: contiguous time segments of SEGMENT_S dealt to the folds in turn.

    Segments far longer than the noise correlation keep held-out samples independent of the
    training ones; dealing them in turn puts part of every event (a record may hold one single
    reversal) in the training set of each fold, so an effect can be learnt and then predicted.
    The fold is the same for every channel of the stacked vector."""
    seg = max(int(round(SEGMENT_S / dt)), 50)
    b = (np.arange(n_time) // seg) % folds
    return np.tile(b, n_channels)


def linear_cv(e: np.ndarray, J: np.ndarray, blocks: np.ndarray, folds: int = N_FOLDS) -> np.ndarray:
    """Held-out SSR of each fold, the model refitted without it by one Gauss-Newton step from the
    full-record optimum (residual ``e``, Jacobian ``J`` of the whitened residual there)."""
    out = np.zeros(folds)
    # the step the whole record itself would still take at this linearisation (0 at a converged optimum) is
    # not what leaving a fold out changes: only the difference of each fold's step to it is applied
    d_all = gn_step(J, e, CV_DAMPING) if J.shape[1] else None
    for j in range(folds):
        ho = blocks == j
        r = e[ho] + J[ho] @ (gn_step(J[~ho], e[~ho], CV_DAMPING) - d_all) if J.shape[1] else e[ho]
        out[j] = float(r @ r)
    return out


LM_DAMPING = 0.05
# The fold refits are one step heavily damped: a contact parameter's Jacobian is local (narrow valleys) and
# near-collinear calibration terms would otherwise swing the held-out prediction far beyond what a real
# refit from the full-record optimum does.
CV_DAMPING = 1.0


def gn_step(J: np.ndarray, e: np.ndarray, damping: float = LM_DAMPING) -> np.ndarray:
    """Damped Gauss-Newton (Levenberg-Marquardt) step minimising |e + J d|: poorly determined parameter
    directions (near-collinear calibration terms) are not allowed to swing the held-out prediction."""
    A = J.T @ J
    A = A + damping * np.diag(np.diag(A)) + 1e-12 * np.eye(A.shape[0])
    return np.linalg.solve(A, -J.T @ e)


def block_sandwich(J: np.ndarray, e: np.ndarray, seg_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(naive covariance s^2 (J'J)^-1, time-block sandwich (J'J)^-1 (sum_b J_b' e_b e_b' J_b) (J'J)^-1).

    The sandwich over time blocks is what a block bootstrap converges to: it holds when the noise is
    coloured and the model not exactly right (the residual then correlates within a block)."""
    k = J.shape[1]
    A = J.T @ J
    try:
        Ai = np.linalg.inv(A + 1e-12 * np.trace(A) / max(k, 1) * np.eye(k))
    except np.linalg.LinAlgError:
        return np.full((k, k), np.inf), np.full((k, k), np.inf)
    s2 = float(e @ e) / max(len(e) - k, 1)
    g = J * e[:, None]
    S = np.zeros((k, k))
    for b in np.unique(seg_ids):
        gb = g[seg_ids == b].sum(axis=0)
        S += np.outer(gb, gb)
    return s2 * Ai, Ai @ S @ Ai


def segment_ids(n_time: int, n_channels: int, dt: float) -> np.ndarray:
    """Time segment (SEGMENT_S long) of each stacked sample: the blocks of the sandwich."""
    seg = max(int(round(SEGMENT_S / dt)), 50)
    return np.tile(np.arange(n_time) // seg, n_channels)


def parameter_checks(cand: Candidate, specs: list[ParamSpec], theta: list[float], ivals: dict) -> tuple[bool, bool, list[str]]:
    """(away from bounds, intervals exclude 'no effect', reasons) for the candidate's own parameters."""
    reasons = []
    away = True
    excludes = False
    for p, v in zip(specs, theta):
        if p.effect != cand.id:
            continue
        if v - p.lo < BOUND_MARGIN * p.span or p.hi - v < BOUND_MARGIN * p.span:
            away = False
            reasons.append(f"{p.name} = {v:.4g} at its bound [{p.lo:g}, {p.hi:g}]")
        lo, hi = ivals[p.name]
        if p.neutral is not None:
            # an effect parameter that calibration also covers (a viscous loss) must leave that range
            nv = cand.calibrated_up_to if cand.calibrated_up_to is not None else p.neutral
            if lo > nv:
                excludes = True
            else:
                what = "the no-effect value" if cand.calibrated_up_to is None else "the calibration range's top"
                reasons.append(f"{p.name} interval [{lo:.4g}, {hi:.4g}] contains {what} {nv:g}")
    if not any(p.neutral is not None for p in specs if p.effect == cand.id):
        excludes = True
    return away, excludes, reasons


def signature_match(improvement: np.ndarray, wins: dict[str, np.ndarray], expected: tuple[str, ...]) -> dict:
    """Share of the removed error (per time sample) that lies in the candidate's expected windows."""
    m = np.zeros(improvement.size, bool)
    for name in expected:
        m |= wins[name]
    total = float(np.sum(improvement))
    tshare = float(np.mean(m))
    share = float(np.sum(improvement[m])) / total if total > 0 else 0.0
    enrich = share / tshare if tshare > 0 else 0.0
    # at least a third of the gain in its own windows, and no less than their share of time (less 15 points:
    # windows that cover most of the record, as those of friction do, cannot be enriched much)
    ok = total > 0 and share >= SIGNATURE_MIN_SHARE and share >= tshare * SIGNATURE_MIN_ENRICHMENT - SIGNATURE_SLACK
    per, gain_by = {}, {}
    for name, w in wins.items():
        ts = float(np.mean(w))
        sh = float(np.sum(improvement[w])) / total if total > 0 else 0.0
        per[name] = round(sh / ts, 3) if ts > 0 else None
        gain_by[name] = round(float(np.sum(improvement[w])), 2)
    outside = float(np.sum(improvement[~m]))
    return {"expected_windows": list(expected), "share_in_expected": round(share, 4), "time_share": round(tshare, 4),
            "enrichment": round(enrich, 3), "matches": bool(ok), "localisable": bool(tshare <= LOCALISABLE_MAX_SHARE), "enrichment_by_window": per,
            "gain_by_window": gain_by, "gain_outside_expected": round(outside, 2)}


@dataclass
class Verdict:
    candidate: Candidate
    step: int
    delta_bic: float
    delta_bic_grid: float
    null_threshold: float
    cv_gain: float
    parameters: dict
    intervals: dict
    away_from_bounds: bool
    excludes_no_effect: bool
    signature: dict
    reasons: list[str] = field(default_factory=list)
    fit: object = None
    specs: list = field(default_factory=list)
    ambiguous_with: list[str] = field(default_factory=list)
    confirmation: "Verdict | None" = None   # the final re-test against the rest of the model
    dispersion: float = 1.0                 # residual SSR / N after the fit (1 = at the noise level)
    dropped_because: str = ""               # why a cause accepted earlier left the final model
    interval_parts: dict = field(default_factory=dict)  # final causes: how the intervals were built (method, parts)
    cv_method: str = "linearised"           # or "simulated": folds re-fitted by simulation (fitting.simulated_cv)
    cv_linear: float | None = None          # the linearised cv gain, when the simulated one replaced it
    rescue: bool = False                    # from a rescue's second selection (pipeline.rescues: near misses, collapsed)

    @property
    def significant(self) -> bool:
        return self.delta_bic > self.null_threshold and self.delta_bic > 0

    @property
    def accepted(self) -> bool:
        return (self.significant and self.cv_gain > CV_MIN and self.away_from_bounds and self.excludes_no_effect
                and self.signature.get("matches", False))

    @property
    def suspect(self) -> bool:
        """Passes the statistics, but its gain lies outside its own signature windows."""
        return (self.significant and self.cv_gain > CV_MIN and self.away_from_bounds and self.excludes_no_effect
                and not self.signature.get("matches", False))

    def failed_tests(self) -> list[str]:
        out = []
        if not self.significant:
            out.append(f"BIC gain {self.delta_bic:.1f} (misfit-scaled) under the null threshold {self.null_threshold:.1f}")
        if not self.cv_gain > CV_MIN:
            how = "" if self.cv_method == "linearised" else f", {self.cv_method} fold refits; linearised {self.cv_linear:+.4f}"
            out.append(f"held-out blocks not improved enough (cv gain {self.cv_gain:+.4f}{how}, needs > {CV_MIN:g})")
        if not self.away_from_bounds or not self.excludes_no_effect:
            out.extend(self.reasons)
        if not self.signature.get("matches", False):
            out.append(f"{'SUSPECT: ' if self.suspect else ''}signature: {self.signature.get('share_in_expected', 0):.0%} "
                       f"of the removed error in its own {'/'.join(self.candidate.signature)} windows")
        return out


def told_apart(best: Verdict, other: Verdict) -> bool:
    """The best candidate explains the data clearly better than the other (BIC difference beyond noise)."""
    return best.delta_bic - other.delta_bic >= max(AMBIGUITY_BIC, other.null_threshold, best.null_threshold)
