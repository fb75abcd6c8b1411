"""What the simulation gets wrong, and where: fit figures, paper indexes, residual signatures.

- ``channel_errors``: NRMSE, fit % (System Identification Toolbox ``compare``:
  100 (1 - |y - y_hat| / |y - mean y|)), RMSE and max error per channel;
- ``windows``: masks of the operating phases where physical effects show (speed reversals, load
  zero-crossings, high-load aiding / opposing phases, low-speed dwells, steady phases);
- ``signature``: share of residual energy in each window class divided by its share of time
  (1 = spread evenly; > 1 = concentrated there);
- ``whiteness``: residual autocorrelation and cross-correlation with the inputs (``resid``).
"""
from __future__ import annotations

import math

import numpy as np

from thsa_verify.verification.evidence import metrics as M

from thsa_verify.verification.diagnosis.data import Measured

WINDOW_CLASSES = ("speed_reversal", "load_reversal", "aiding_high_load", "opposing_high_load", "low_speed", "steady")
REVERSAL_BEFORE_S, REVERSAL_AFTER_S = 0.1, 1.0
LOAD_CROSS_HALF_S = 0.5
HIGH_LOAD_FRACTION = 0.5
LOW_SPEED_FRACTION = 0.2
MAX_LAG_S = 0.2
MEANINGFUL_NRMSE = 10.0   # beyond this (fit % below -900 %) the fit figure is flagged, not printed


BINARY_CHANNELS = ("ratchet_upper_blocked", "ratchet_lower_blocked")


def channel_errors(meas: np.ndarray, sim: np.ndarray, t: np.ndarray | None = None, binary: bool = False) -> dict:
    """NRMSE, fit %, RMSE, max error (and when) of one channel; 0/1 state channels: agreement %."""
    if binary:
        agree = float(np.mean((meas > 0.5) == (sim > 0.5)))
        return {"nrmse": None, "fit_pct": None, "agreement_pct": round(100.0 * agree, 3), "rmse": None,
                "max_error": float(np.max(np.abs((meas > 0.5).astype(float) - (sim > 0.5)))), "t_max_error_s": None}
    e = meas - sim
    dev = float(np.linalg.norm(meas - np.mean(meas)))
    nrmse = float(np.linalg.norm(e)) / dev if dev > 0 else None
    k = int(np.argmax(np.abs(e)))
    flag = None
    if nrmse is None or nrmse > MEANINGFUL_NRMSE:
        # the channel barely varies against the error: a fit % relative to its variation means nothing
        flag = (f"the channel varies by {float(np.std(meas)):.3g} (std) against an error of "
                f"{float(np.sqrt(np.mean(e ** 2))):.3g} RMS")
    return {"nrmse": None if nrmse is None else round(nrmse, 6),
            "fit_pct": None if (nrmse is None or flag) else round(100.0 * (1.0 - nrmse), 3), "fit_flag": flag,
            "rmse": round(float(np.sqrt(np.mean(e ** 2))), 6), "max_error": round(float(abs(e[k])), 6),
            "t_max_error_s": None if t is None else round(float(t[k]), 4)}


def _crossings(x: np.ndarray, level: float) -> np.ndarray:
    """Indices where x changes sign, counting only swings that exceed ``level`` on both sides."""
    s = np.where(x > level, 1, np.where(x < -level, -1, 0))
    idx = np.flatnonzero(s)
    if idx.size < 2:
        return np.zeros(0, dtype=int)
    change = np.flatnonzero(s[idx[1:]] != s[idx[:-1]])
    out = []
    for c in change:
        a, b = idx[c], idx[c + 1]
        seg = x[a:b + 1]
        z = np.flatnonzero(np.sign(seg[1:]) != np.sign(seg[:-1]))
        out.append(a + (int(z[0]) + 1 if z.size else (b - a) // 2))
    return np.array(out, dtype=int)


def windows(measured: Measured) -> dict[str, np.ndarray]:
    t = measured.t
    v = measured["speed_cmd_mm_s"]
    f = measured["load_force_N"]
    amp = max(float(np.max(np.abs(v))), 1e-9)
    fmax = max(float(np.max(np.abs(f))), 1e-9)
    out = {}
    rev = np.zeros(t.size, bool)
    for i in _crossings(v, M.MIN_SPEED_FRACTION * amp):
        rev |= (t >= t[i] - REVERSAL_BEFORE_S) & (t <= t[i] + REVERSAL_AFTER_S)
    out["speed_reversal"] = rev
    lrev = np.zeros(t.size, bool)
    for i in _crossings(f, M.MIN_LOAD_N):
        lrev |= np.abs(t - t[i]) <= LOAD_CROSS_HALF_S
    out["load_reversal"] = lrev
    moving = np.abs(v) >= LOW_SPEED_FRACTION * amp
    high = np.abs(f) >= HIGH_LOAD_FRACTION * fmax
    out["aiding_high_load"] = moving & high & (f * v < 0)
    out["opposing_high_load"] = moving & high & (f * v > 0)
    out["low_speed"] = (~moving) & ~rev
    dv = np.abs(np.gradient(v, t))
    out["steady"] = (np.abs(v) >= 0.5 * amp) & (dv <= 0.1 * amp) & ~rev & ~lrev
    return out


def signature(energy: np.ndarray, wins: dict[str, np.ndarray]) -> dict[str, dict[str, float]]:
    """Per window class: share of ``energy`` (per-sample, >= 0) and enrichment = share / time share."""
    total = float(np.sum(energy))
    n = energy.size
    out = {}
    for name in WINDOW_CLASSES:
        m = wins[name]
        tshare = float(np.count_nonzero(m)) / n
        share = float(np.sum(energy[m])) / total if total > 0 else 0.0
        out[name] = {"time_share": round(tshare, 4), "energy_share": round(share, 4),
                     "enrichment": round(share / tshare, 3) if tshare > 0 else None}
    return out


def _acf(x: np.ndarray, max_lag: int) -> np.ndarray:
    x = x - np.mean(x)
    d = float(x @ x)
    if d <= 0:
        return np.zeros(max_lag + 1)
    return np.array([float(x[: x.size - k] @ x[k:]) / d for k in range(max_lag + 1)])


def _ccf(x: np.ndarray, u: np.ndarray, max_lag: int) -> np.ndarray:
    """Cross-correlation r_xu(k) = corr(x_t, u_{t-k}) for k = -max_lag..max_lag."""
    x = x - np.mean(x)
    u = u - np.mean(u)
    d = float(np.sqrt((x @ x) * (u @ u)))
    if d <= 0:
        return np.zeros(2 * max_lag + 1)
    out = []
    for k in range(-max_lag, max_lag + 1):
        out.append(float(x[k:] @ u[: u.size - k]) / d if k >= 0 else float(x[: x.size + k] @ u[-k:]) / d)
    return np.array(out)


def whiteness(res: np.ndarray, measured: Measured, decimate: int = 1) -> dict:
    """Autocorrelation of a residual and its cross-correlation with the inputs (resid-style tests).

    ``bound_99`` is the 99 % band 2.58/sqrt(n) of a white residual uncorrelated with the inputs;
    the fractions count the lags outside it."""
    r = res[::decimate]
    dt = measured.dt * decimate
    L = max(1, int(round(MAX_LAG_S / dt)))
    bound = 2.58 / math.sqrt(r.size)
    acf = _acf(r, L)
    out = {"lags_s": [round(k * dt, 6) for k in range(L + 1)], "acf": [round(float(a), 4) for a in acf],
           "bound_99": round(bound, 5), "acf_outside_fraction": round(float(np.mean(np.abs(acf[1:]) > bound)), 4)}
    for name in ("speed_cmd_mm_s", "load_force_N"):
        u = measured[name][::decimate]
        c = _ccf(r, u, L)
        k = int(np.argmax(np.abs(c)))
        out[f"ccf_{name}"] = {"max_abs": round(float(abs(c[k])), 4), "at_lag_s": round((k - L) * dt, 6),
                              "outside_fraction": round(float(np.mean(np.abs(c) > bound)), 4)}
    return out


class RecordView:
    """A measured record seen through the SimResult interface the paper indexes read."""

    def __init__(self, measured: Measured):
        self.t = measured.t
        self.channels = dict(measured.channels)
        self.channels.setdefault("frozen", np.zeros_like(measured.t))
        self.events = []
        for side in ("upper", "lower"):
            col = f"ratchet_{side}_blocked"
            if col in self.channels:
                s = self.channels[col] > 0.5
                for i in np.flatnonzero(s[1:] != s[:-1]) + 1:
                    self.events.append((float(self.t[i]), f"{side}_{'blocked' if s[i] else 'free'}", 1.0))
        self.events.sort()

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def first_event(self, name: str, after: float = -1.0):
        for t, n, _v in self.events:
            if n == name and t > after:
                return t
        return None


def indexes(result, amplitude: float, has_ratchets: bool = True) -> dict:
    out = M.paper_indexes(result, amplitude)
    if not has_ratchets:
        for k in ("t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s"):
            out[k] = None
    return out
