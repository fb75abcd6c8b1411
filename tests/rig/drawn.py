"""A drawn test rig: our kernel, but every quantity in which a real rig differs from its model is drawn
here and never told to the diagnosis.

- calibration quantities drawn from their ranges (issue 10): gear efficiency +-15 %, speed-loop gain
  (crossover) +-30 % and integral time (design phase margin), disk-spring damping x0.2-5, gear-mesh damping x0.5-2, viscous
  losses, delays of the recorded command and load 0-5 ms, current and speed sensor gain +-10 % and
  offsets;
- other numerics: the fixed kernel's own step (12.5 us; the diagnosis replays at 50 us and takes 20 us as
  its finer-step model-form variant, so the rig's step is neither; the rig runs the fixed kernel, not the
  default adaptive solver, as when the diagnosis figures were measured) and other contact
  regularisation (screw-nut sliding band, no-back and brake presliding stiffness x0.5-2);
- coloured sensor noise (white + AR(1)) and a slow drift (a sinusoid longer than the record);
- then at most one hidden effect at a drawn value.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

from thsa_verify.model.params import load_config
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import simulate
from thsa_verify.model import units
from thsa_verify.model.params import EFFECTS

RIG_DT = 1.25e-5   # s: divides dt_ctrl (1e-4 s) and the log period; not a step the diagnosis replays at
WHITE = {"trim_speed_mm_s": 0.05, "motor_current_A": 0.05}
AR1 = {"trim_speed_mm_s": (0.03, 0.95), "motor_current_A": (0.03, 0.95)}
DRIFT = {"trim_speed_mm_s": 0.05, "motor_current_A": 0.08}   # amplitude of the slow drift
# Ranges of the hidden effects: identifiable from an 8-25 s excitation under this noise; the viscous
# friction above the calibration's viscous range (5e-4 N m s/rad), which is calibration, not discovery.
HIDDEN_RANGES = {
    "noback_rotary_backlash": {"clearance_deg": (2.5, 9.0)},
    "load_path_backlash": {"b_pb_mm": (0.25, 1.2)},
    "gear_backlash": {"backlash_deg": (0.5, 2.5)},
    "screw_nut_friction": {"f_c": (0.006, 0.02)},
    "motor_viscous_friction": {"f_v_Nms_rad": (9e-4, 2.0e-3)},
    "noback_stribeck": {"mu_s_m": (0.0065, 0.0095), "omega_st_rpm": (10.0, 40.0)},
}


@dataclass
class RigDraw:
    sets: dict[str, float]            # model parameters of the rig (file units)
    delays: dict[str, float]          # s
    sensor: dict[str, tuple[float, float]]   # channel -> (gain, offset)
    hidden: tuple[str, dict[str, float]] | None = None
    notes: dict = field(default_factory=dict)


def draw_rig(rng: np.random.Generator, hidden: str | None = None) -> RigDraw:
    eta = 0.625 * rng.uniform(0.85, 1.15)
    sets = {
        "gearbox.eta": eta,
        "control.omega_c": 115.0 * rng.uniform(0.75, 1.3),
        "control.pm_target": rng.uniform(50.0, 70.0),
        "load_path.d_ds": 4.0e4 * math.exp(rng.uniform(math.log(0.2), math.log(5.0))),   # issue 10: x0.2-5
        "screw.v_slide": 1.0 * math.exp(rng.uniform(math.log(0.5), math.log(2.0))),
        "noback.k_stick": 2.0e5 * math.exp(rng.uniform(math.log(0.5), math.log(2.0))),
        "brake.k_stick": 500.0 * math.exp(rng.uniform(math.log(0.5), math.log(2.0))),
    }
    fv = rng.uniform(0.0, 3.0e-4)
    delays = {"delay_command": rng.uniform(0.0, 0.005), "delay_load": rng.uniform(0.0, 0.005)}
    sensor = {"motor_current_A": (rng.uniform(0.9, 1.1), rng.uniform(-0.15, 0.15)),
              "trim_speed_mm_s": (rng.uniform(0.9, 1.1), rng.uniform(-0.05, 0.05))}   # issue 10: gains +-10 %
    h = None
    if hidden is not None:
        h = (hidden, {k: float(f"{rng.uniform(lo, hi):.4g}") for k, (lo, hi) in HIDDEN_RANGES[hidden].items()})
    # drawn last, so that a seed's other rig quantities are what they were before the mesh damping was calibrated
    # (its noise is not: record() draws it from the same generator, after this)
    # Table 2's 50 x0.5-2: the calibration's declared range (model/parameters/full.yaml says why not x0.2-5)
    sets["gearbox.d_g"] = 50.0 * math.exp(rng.uniform(math.log(0.5), math.log(2.0)))
    return RigDraw(sets, delays, sensor, h, {"f_v": fv})


def rig_config(d: RigDraw):
    cfg = load_config("baseline")
    for k, v in d.sets.items():
        cfg.set(k, float(v), origin="rig")
    cfg.effects["motor_viscous_friction"] = True          # every rig has some viscous loss
    cfg.set("motor.f_v", float(d.notes["f_v"]), origin="rig")
    if d.hidden is not None:
        effect, values = d.hidden
        cfg.effects[effect] = True
        for name, v in values.items():
            pkey, unit = EFFECTS[effect][name]
            cfg.set(pkey, units.from_si(units.to_si(v, unit), cfg.params[pkey].unit), origin="hidden")
    return cfg


def record(case: dict, d: RigDraw, rng: np.random.Generator, path: Path, dt: float = RIG_DT) -> Path:
    """Simulate ``case`` (a case mapping with points/shape profiles) on the drawn rig and write the CSV
    a data-acquisition system would have recorded."""
    cfg = rig_config(d)
    sc = Scenario(duration_s=float(case["duration_s"]), command=case["command"], load=case["load"], monitors=False)
    res = simulate(cfg, sc, dt=dt, solver="fixed")
    t = res.t
    # recorded inputs lead the realised ones by the delays (the rig's command and load lag the records)
    cmd = np.interp(t + d.delays["delay_command"], t, res["speed_cmd_mm_s"])
    load = np.interp(t + d.delays["delay_load"], t, res["load_force_N"])
    out = {"time_s": t, "speed_cmd_mm_s": cmd, "load_force_N": load + rng.normal(0.0, 20.0, t.size)}
    T = float(t[-1])
    for ch in ("trim_speed_mm_s", "motor_current_A"):
        g, o = d.sensor[ch]
        s, phi = AR1[ch]
        w = rng.normal(0.0, s * math.sqrt(1 - phi ** 2), t.size)
        col = lfilter([1.0], [1.0, -phi], w)
        period = T * rng.uniform(1.5, 3.0)
        drift = DRIFT[ch] * np.sin(2 * math.pi * t / period + rng.uniform(0, 2 * math.pi))
        out[ch] = g * res[ch] + o + rng.normal(0.0, WHITE[ch], t.size) + col + drift
        d.notes.setdefault("drift_mean", {})[ch] = float(np.mean(drift))   # what a record-long offset takes up
    for ch in ("nut_position_mm", "motor_speed_rpm", "lvdt_secondary_mm", "ratchet_upper_blocked", "ratchet_lower_blocked"):
        out[ch] = res[ch]
    cols = list(out)
    with open(path, "w") as fh:
        fh.write("# source: tests/rig/drawn.py (a rig the diagnosis is not told about)\n")
        fh.write(",".join(cols) + "\n")
        data = np.column_stack([out[c] for c in cols])
        for row in data:
            fh.write(",".join(f"{x:.7g}" for x in row) + "\n")
    return Path(path)
