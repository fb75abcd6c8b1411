"""Excitation records for diagnosis experiments: cases rich enough to identify every candidate effect.

``excitation_case(seed)`` draws a test case (the YAML mapping of verification/cases) whose speed
command crosses zero several times with low-speed dwells before each reversal, and whose load is a
triangle that crosses zero, so all four quadrants, speed reversals, load reversals, high aiding and
opposing loads and dwells all occur. ``add_sensor_noise`` makes "measured" data of a simulated
record: white plus correlated (AR(1)) noise on the measured outputs.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.signal import lfilter


def excitation_case(seed: int, duration_s: float = 10.0, case_id: str | None = None) -> dict:
    rng = np.random.default_rng(seed)
    pts = [[0.0, 0.0], [0.3, 0.0]]
    t = 0.3
    sign = 1.0 if rng.random() < 0.5 else -1.0
    while t < duration_s - 1.5:
        v = sign * rng.uniform(8.0, 15.0)
        dwell_v = sign * rng.uniform(0.4, 1.5)
        ramp = abs(v) / rng.uniform(10.0, 30.0)
        hold = rng.uniform(0.6, 1.4)
        dwell = rng.uniform(0.4, 0.9)
        for dt, val in ((ramp, v), (hold, v), (ramp, dwell_v), (dwell, dwell_v)):
            t += dt
            pts.append([round(t, 4), round(float(val), 4)])
        sign = -sign
    t_end = max(t + 0.5, duration_s)
    pts.append([round(t + 0.3, 4), 0.0])
    amp = float(rng.uniform(15000.0, 29000.0))
    period = float(rng.uniform(0.45, 0.8) * duration_s)
    phase = float(rng.uniform(0.0, period))
    return {
        "id": case_id or f"excitation-{seed}",
        "title": "Diagnosis excitation: reversals with dwells under a load crossing zero",
        "kind": "simulation",
        "source": "verification.diagnosis.excitation (generated)",
        "generated_by": "verification.diagnosis.excitation.excitation_case",
        "seed": int(seed),
        "config": "baseline",
        "duration_s": round(float(t_end), 3),
        "command": {"shape": "points", "points": pts},
        "load": {"shape": "triangle", "amplitude": round(amp, 1), "period_s": round(period, 3),
                 "delay_s": round(-phase, 3)},
        "faults": [],
        "verifies": [],
    }


def add_sensor_noise(columns: dict[str, np.ndarray], sigma: dict[str, float], rng: np.random.Generator,
                     correlated: dict[str, tuple[float, float]] | None = None) -> dict[str, np.ndarray]:
    """White noise ``sigma[ch]`` plus AR(1) noise ``(sigma, phi)`` per channel (new arrays)."""
    out = {k: np.array(v, dtype=float) for k, v in columns.items()}
    for ch, s in sigma.items():
        out[ch] = out[ch] + rng.normal(0.0, s, out[ch].size)
    for ch, (s, phi) in (correlated or {}).items():
        w = rng.normal(0.0, s * np.sqrt(1.0 - phi ** 2), out[ch].size)
        out[ch] = out[ch] + lfilter([1.0], [1.0, -phi], w, zi=[phi * rng.normal(0.0, s)])[0]
    return out


def write_record(case_raw: dict, path: Path, config: str = "baseline", withs=(), seed: int = 0,
                 sigma: dict[str, float] | None = None, correlated: dict[str, tuple[float, float]] | None = None,
                 dt: float | None = None) -> Path:
    """Simulate a case with hidden effects and write it, with sensor noise, as a measured CSV."""
    from verification.cases import parse_case
    from verification.evidence import run_case
    from verification.measured import write_csv

    case = parse_case(case_raw, Path(path).with_suffix(".yaml"))
    run = run_case(case, config=config, withs=list(withs), dt=dt)
    res = run.result
    noisy = add_sensor_noise({ch: res[ch] for ch in res.channels}, sigma or {}, np.random.default_rng(seed), correlated)
    res.channels.update(noisy)
    write_csv(res, Path(path), {"source": "verification.diagnosis.excitation", "case": case.id})
    return Path(path)
