"""Torque-limiter breakout hysteresis (effect torque_limiter_breakout, paper sections 2 and 5.3).

A stuck limiter lets through its breakaway torque breakout_ratio x T_tl before it slips; slipping,
it transmits T_tl; with the effect off the two are the same.
"""
import numpy as np
import pytest

from thsa_verify.model.params import resolve
from thsa_verify.model.scenario import Fault, Scenario
from thsa_verify.model.simulator import simulate

# Trim up at 15 mm/s into an external jam at 1.0 s under 10 kN tension; monitors off, so the drive
# keeps pushing and the limiter slips.
JAM = Scenario(duration_s=2.0, command={"shape": "trapezoid", "amplitude": 15.0, "accel": 30.0, "start_s": 0.1},
               load={"shape": "constant", "value": 10000.0}, faults=(Fault("external_jam", 1.0),), monitors=False)
RATIO = 1.15


@pytest.fixture(scope="module")
def runs():
    off = resolve("full")
    on = resolve("full", withs=[f"torque_limiter_breakout:breakout_ratio={RATIO}"])
    return off, simulate(off, JAM, dt=5e-5), simulate(on, JAM, dt=5e-5)


def test_a_stuck_limiter_transmits_up_to_its_breakaway_torque_then_slips_at_its_setting(runs):
    cfg, off, on = runs
    T_tl = cfg.params["gearbox.T_tl"].value
    assert off.summary["peak_T_tl"] == pytest.approx(T_tl, rel=1e-9)                # no hysteresis: saturates at T_tl
    # breakaway before the slip (the mesh torque rises ~11 N*m per 50 us step into the jam)
    assert RATIO * T_tl - 15.0 < on.summary["peak_T_tl"] <= RATIO * T_tl + 1e-9
    assert off.summary["slip_total"] > 0 and on.summary["slip_total"] > 0
    moved = np.abs(np.diff(on["torque_limiter_slip_deg"])) > 1e-6
    slipping = moved[:-1] & moved[1:]                      # slipping before and after the sample
    torque = np.abs(on["screw_torque_Nm"][1:-1][slipping])
    assert torque.size > 0 and np.allclose(torque, T_tl, rtol=1e-9)                  # sliding: T_tl
    assert on.first_event("fault") == off.first_event("fault")


def test_the_default_comes_from_the_registry_and_off_is_the_files_model():
    cfg = resolve("full")
    p = cfg.params["gearbox.breakout_ratio"]
    assert p.value == 1.25 and p.source.startswith("assumed")
    assert cfg.effective("gearbox.breakout_ratio") == 1.0                          # effect off
    assert resolve("full", withs=["torque_limiter_breakout"]).effective("gearbox.breakout_ratio") == 1.25
