"""Sensor-noise model of a measured record and the whitening every likelihood here uses.

The white level comes from the residual's high-frequency content (sample-to-sample differences,
robust MAD scale); the correlated part is an AR(p) model fitted to the residual of the best model
found, so that sample counts are not overstated when the noise is coloured. In whitened
coordinates the sensor noise is independent and of unit variance: a sum of squares there is a
chi-square statistic and the replicates of a null distribution are standard normal draws.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.signal import lfilter, savgol_filter

from thsa_verify.verification.diagnosis.replay import FIT_CHANNELS

AR_ORDER = 10      # long enough to follow the low-frequency plateau of 10-50 ms correlated sensor noise
HIGH_PASS_S = 0.15      # the AR model is fitted to what a 0.15 s quadratic smoother leaves: noise, not model error
FLOOR_FRACTION = 1e-3   # noise never taken below 0.1 % of the channel's RMS (numerical / quantisation floor)


def robust_sigma(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=float)
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def high_frequency_sigma(r: np.ndarray) -> float:
    """White-noise level from first differences: var(diff) = 2 sigma^2 for white noise."""
    return robust_sigma(np.diff(r)) / np.sqrt(2.0)


@dataclass
class NoiseModel:
    """Per fitted channel: AR coefficients ``a`` (e_t = sum a_i e_{t-i} + w_t) and innovation std."""

    sigma: dict[str, float]
    ar: dict[str, tuple[float, ...]] = field(default_factory=dict)
    white_sigma: dict[str, float] = field(default_factory=dict)
    floor: dict[str, float] = field(default_factory=dict)

    def whiten(self, ch: str, r: np.ndarray) -> np.ndarray:
        a = self.ar.get(ch, ())
        w = lfilter(np.concatenate([[1.0], -np.asarray(a, dtype=float)]), [1.0], r) if a else np.asarray(r, float)
        return w / self.sigma[ch]

    def unwhiten(self, ch: str, w: np.ndarray) -> np.ndarray:
        """Inverse of ``whiten``: a whitened residual back in the channel's unit."""
        a = self.ar.get(ch, ())
        r = np.asarray(w, float) * self.sigma[ch]
        return lfilter([1.0], np.concatenate([[1.0], -np.asarray(a, dtype=float)]), r) if a else r

    def stack(self, Y: np.ndarray) -> np.ndarray:
        """(n_channels, n) array in FIT_CHANNELS order -> one whitened vector (channel after channel)."""
        return np.concatenate([self.whiten(ch, Y[i]) for i, ch in enumerate(FIT_CHANNELS)])

    def as_dict(self) -> dict:
        return {ch: {"white_sigma": round(self.white_sigma.get(ch, self.sigma[ch]), 6),
                     "innovation_sigma": round(self.sigma[ch], 6),
                     "ar": [round(float(a), 4) for a in self.ar.get(ch, ())],
                     "marginal_sigma": round(self.marginal_sigma(ch), 6)} for ch in self.sigma}

    def marginal_sigma(self, ch: str) -> float:
        """Standard deviation of the noise itself (not of its innovations)."""
        a = self.ar.get(ch, ())
        if not a:
            return self.sigma[ch]
        imp = lfilter([1.0], np.concatenate([[1.0], -np.asarray(a)]), np.r_[1.0, np.zeros(4999)])
        return float(self.sigma[ch] * np.sqrt(np.sum(imp ** 2)))


def floors(meas: np.ndarray) -> dict[str, float]:
    return {ch: max(FLOOR_FRACTION * float(np.sqrt(np.mean(meas[i] ** 2))), 1e-9) for i, ch in enumerate(FIT_CHANNELS)}


def white_model(residual: np.ndarray, meas: np.ndarray) -> NoiseModel:
    """First-pass model: white noise at the high-frequency level of ``residual`` (n_channels, n)."""
    fl = floors(meas)
    s = {ch: max(high_frequency_sigma(residual[i]), fl[ch]) for i, ch in enumerate(FIT_CHANNELS)}
    return NoiseModel(sigma=dict(s), white_sigma=dict(s), floor=fl)


def _fit_ar(r: np.ndarray, order: int) -> tuple[np.ndarray, float]:
    s = robust_sigma(r)
    x = np.clip(r - np.median(r), -4 * s, 4 * s) if s > 0 else r - np.median(r)
    X = np.column_stack([x[order - i - 1:len(x) - i - 1] for i in range(order)])
    y = x[order:]
    a, *_ = np.linalg.lstsq(X, y, rcond=None)
    # keep the AR polynomial stable (roots inside the unit circle), else fall back to white
    roots = np.roots(np.concatenate([[1.0], -a]))
    if roots.size and np.max(np.abs(roots)) >= 0.999:
        return np.zeros(0), s
    innov = lfilter(np.concatenate([[1.0], -a]), [1.0], r)[order:]
    return a, robust_sigma(innov)


def high_pass(r: np.ndarray, dt: float) -> np.ndarray:
    w = max(int(round(HIGH_PASS_S / dt)) | 1, 7)
    if r.size <= w:
        return r - np.mean(r)
    return r - savgol_filter(r, w, 2)


def coloured_model(residual: np.ndarray, meas: np.ndarray, dt: float = 1e-3, order: int = AR_ORDER,
                   high_pass_first: bool = True) -> NoiseModel:
    """Noise model from the high-frequency content of the residual of the best model found.

    A model error slower than HIGH_PASS_S is removed before the AR fit, so a discrepancy the
    candidates have not yet explained is not mistaken for coloured noise (which would whiten it
    away); the robust scale keeps short, sharp model errors out of the innovation level. With
    ``high_pass_first=False`` (the residual of a final model, which should be noise alone) the AR
    model also sees the slow part of the noise, which an offset or a gain would otherwise absorb."""
    fl = floors(meas)
    sig, ar, white = {}, {}, {}
    for i, ch in enumerate(FIT_CHANNELS):
        r = high_pass(residual[i], dt) if high_pass_first else residual[i] - np.median(residual[i])
        white[ch] = max(high_frequency_sigma(r), fl[ch])
        a, s = _fit_ar(r, order)
        if s < fl[ch]:
            a, s = np.zeros(0), fl[ch]
        ar[ch] = tuple(float(v) for v in a)
        sig[ch] = s
    return NoiseModel(sigma=sig, ar=ar, white_sigma=white, floor=fl)
