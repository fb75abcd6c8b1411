"""95 % intervals of the calibrated sensor terms (gain, offset) of the diagnosis' calibration table.

The sensor terms are solved in closed form for each model prediction (fitting.project: bounded linear
least squares on their whitened columns), so the fit's Jacobian, which is that of the projected
residual, carries no column for them. Their uncertainty has two parts:

- conditional on the model parameters: the time-block sandwich of their own whitened columns
  (decision.block_sandwich, as for every other interval here; never below the naive s^2 (B'B)^-1);
- what the model parameters' own uncertainty moves them by: the current-sensor gain and the gear
  efficiency trade off on one load sign, so a gain known to 0.1 % for a fixed efficiency is known only as
  well as the efficiency is. dc/dtheta by one-sided finite differences (one simulation per parameter),
  propagated through the parameters' sandwich covariance (its diagonal raised to the naive one where
  that is larger, its correlations kept).

The two variances add (the parts are uncorrelated to first order: the conditional fit is orthogonal to
the projected Jacobian's columns).
"""
from __future__ import annotations

import math

import numpy as np

from thsa_verify.verification.diagnosis import decision as D
from thsa_verify.verification.diagnosis.candidates import assignment_from
from thsa_verify.verification.diagnosis.fitting import residual, sensor_columns
from thsa_verify.verification.diagnosis.replay import FIT_CHANNELS

FD_STEP = 1e-3   # of each parameter's span: the finite-difference step of dc/dtheta


def parameter_covariance(naive: np.ndarray | None, sand: np.ndarray | None) -> np.ndarray | None:
    """The parameters' sandwich covariance with each variance at least the naive one (correlations kept);
    ``naive, sand`` as decision.block_sandwich gives them for the fit's Jacobian (None: no parameters)."""
    if naive is None or sand is None:
        return None
    if not np.all(np.isfinite(sand)):
        return naive if np.all(np.isfinite(naive)) else None
    d_s = np.sqrt(np.maximum(np.diag(sand), 1e-300))
    d = np.sqrt(np.maximum(np.diag(sand), np.diag(naive)))
    corr = sand / np.outer(d_s, d_s)
    return corr * np.outer(d, d)


def sensor_sd(eng, noise, state, e: np.ndarray, beta: dict, seg: np.ndarray, naive, sand) -> dict[str, dict[str, float]]:
    """{channel: {kind: standard deviation}} of the fitted sensor terms at ``state`` (see the module doc);
    ``naive, sand``: the parameters' covariances from the fit's Jacobian (decision.block_sandwich)."""
    P = eng.problem
    n = P.n
    Y = P.predict(state.assign)
    S = parameter_covariance(naive, sand)
    G: dict[str, dict[str, np.ndarray]] = {}
    if S is not None:
        steps = [FD_STEP * max(p.span, 1e-12) for p in state.specs]
        moved = []
        for j, h in enumerate(steps):
            theta = list(state.theta)
            theta[j] = theta[j] + h if theta[j] + h <= state.specs[j].hi else theta[j] - h
            moved.append((theta[j] - state.theta[j], assignment_from(state.specs, theta)))
        eng.predict_many([a for _h, a in moved])
        rows = []
        for h, a in moved:
            _e, b = residual(P, noise, a)
            rows.append({ch: {k: (b.get(ch, {}).get(k, 0.0) - v) / h for k, v in terms.items()}
                         for ch, terms in beta.items()})
        G = {ch: {k: np.array([r[ch][k] for r in rows]) for k in terms} for ch, terms in beta.items()}
    out: dict[str, dict[str, float]] = {}
    for i, ch in enumerate(FIT_CHANNELS):
        spec = P.sensor_bounds.get(ch, [])
        if not spec or ch not in beta:
            continue
        sl = slice(i * n, (i + 1) * n)
        B = np.column_stack([noise.whiten(ch, c) for c in sensor_columns(P, ch, Y[i])])
        naive, sand = D.block_sandwich(B, e[sl], seg[sl])
        out[ch] = {}
        for k, (kind, _lo, _hi) in enumerate(spec):
            var = max(sand[k, k], naive[k, k]) if np.isfinite(sand[k, k]) else math.inf
            if S is not None and kind in G.get(ch, {}):
                g = G[ch][kind]
                var += float(g @ S @ g)
            out[ch][kind] = math.sqrt(max(var, 0.0))
    return out
