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


def _draw(rng: np.random.Generator, duration_s: float) -> tuple[list, list, float]:
    pts = [[0.0, 0.0], [0.3, 0.0]]
    t = 0.3
    sign = 1.0 if rng.random() < 0.5 else -1.0
    while t < duration_s - 1.5:
        v = sign * rng.uniform(8.0, 15.0)
        dwell_v = sign * rng.uniform(0.4, 1.5)
        ramp = abs(v) / rng.uniform(25.0, 45.0)
        hold = rng.uniform(0.2, 0.5)
        dwell = rng.uniform(0.3, 0.5)
        for dt, val in ((ramp, v), (hold, v), (ramp, dwell_v), (dwell, dwell_v)):
            t += dt
            pts.append([round(t, 4), round(float(val), 4)])
        sign = -sign
    pts.append([round(t + 0.3, 4), 0.0])
    t_end = round(max(t + 0.5, duration_s), 3)
    # load: hold one sign, cross zero on a ramp, hold the other sign (and back if there is time)
    amp = float(rng.uniform(15000.0, 29000.0))
    lsign = 1.0 if rng.random() < 0.5 else -1.0
    ramp = float(rng.uniform(0.8, 2.0))
    t1 = float(rng.uniform(0.35, 0.5)) * t_end
    load = [[0.0, lsign * amp], [round(t1, 4), lsign * amp], [round(t1 + ramp, 4), -lsign * amp],
            [t_end, -lsign * amp]]
    return pts, load, t_end


def _complete(pts: list, load: list, t_end: float) -> bool:
    from thsa_verify.model.profiles import sample
    from thsa_verify.verification.diagnosis.data import Measured
    from thsa_verify.verification.diagnosis.residuals import windows

    t = np.arange(0.0, t_end, 0.001)
    v = sample({"shape": "points", "points": pts}, t)
    f = sample({"shape": "points", "points": load}, t)
    w = windows(Measured("excitation", t, {"speed_cmd_mm_s": v, "load_force_N": f}))
    if not all(np.count_nonzero(m) >= 200 for m in w.values()):
        return False
    # both kinds of reversal (opposing -> aiding and aiding -> opposing) under each load sign: two
    # speed reversals while the load holds high, for tension and for compression
    fmax = float(np.max(np.abs(f)))
    rev = np.flatnonzero(np.sign(v[1:]) * np.sign(v[:-1]) < 0) + 1
    for sgn in (1.0, -1.0):
        if np.count_nonzero(sgn * f[rev] > 0.5 * fmax) < 2:
            return False
    return all(np.count_nonzero(up & tens) >= 300 for up in (v > 2, v < -2) for tens in (f > 5000, f < -5000))


def excitation_case(seed: int, duration_s: float = 10.0, case_id: str | None = None) -> dict:
    """A generated case (seeded) in which every window class and all four quadrants occur."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        pts, load, t_end = _draw(rng, duration_s)
        if _complete(pts, load, t_end):
            break
    else:  # pragma: no cover - the draw succeeds within a few tries for any duration >= 8 s
        raise ValueError(f"no complete excitation found for seed {seed} and {duration_s} s")
    return {
        "id": case_id or f"excitation-{seed}",
        "title": "Diagnosis excitation: reversals with dwells under a load crossing zero",
        "kind": "simulation",
        "source": "thsa_verify.verification.diagnosis.excitation (generated)",
        "generated_by": "verification.diagnosis.excitation.excitation_case",
        "seed": int(seed),
        "config": "baseline",
        "duration_s": t_end,
        "command": {"shape": "points", "points": pts},
        "load": {"shape": "points", "points": load},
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
    """Simulate a case with hidden effects and write it, with sensor noise, as a measured CSV.

    The record is made by the fixed kernel (at ``dt``, default its own step), as were the records the
    diagnosis's null-level limit and the benches' figures were derived on (tools/diagnose_null_sweep.py,
    tools/bench_diagnose.py), before the adaptive solver became the default. (`verify simulate --csv`, the
    acceptance checks' way, writes the default solver's records; the diagnosis takes both.)"""
    from thsa_verify.model.params import resolve
    from thsa_verify.verification.evidence.cases import parse_case
    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.measured import write_csv

    case = parse_case(case_raw, Path(path).with_suffix(".yaml"))
    run = run_case(case, config=resolve(config).with_solver("fixed"), withs=list(withs), dt=dt)
    res = run.result
    noisy = add_sensor_noise({ch: res[ch] for ch in res.channels}, sigma or {}, np.random.default_rng(seed), correlated)
    res.channels.update(noisy)
    write_csv(res, Path(path), {"source": "thsa_verify.verification.diagnosis.excitation", "case": case.id})
    return Path(path)
