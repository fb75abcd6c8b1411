"""The plain-Python solve_ivp reference (tools/ivp_reference.py) and the compiled kernel agree.

Two independent integrations of the same equations: the kernel's fixed-step semi-implicit Euler
with elasto-plastic friction and sampled EMCU loops, and LSODA on a continuous transcription. On
short scenarios that cross the mechanism's switching points they must agree within these
tolerances (amplitude 15 mm/s):

- trim speed: rms difference <= 0.5 % of the amplitude; max difference <= 2 % (reversal under
  tension) or 6 % (load through zero: the kernel's step error at the load-path backlash impact,
  which shrinks with its step);
- motor current: rms difference <= 0.05 A (reversal) / 0.02 A (load through zero), mean over the
  moving samples within 1 %;
- nut travel at the end within 0.05 mm; ratchet switching events of the same kinds in the same
  order, each within 2 ms.

The last tests show the tolerances are tight enough to catch a wrong model on either side.
"""
from dataclasses import replace

import numpy as np
import pytest

from thsa_verify.model.params import resolve
from thsa_verify.model.scenario import Fault, Scenario
from thsa_verify.model.simulator import simulate
from thsa_verify.model.ivp_reference import Reference, integrate

AMP = 15.0
# Trim up then down through a reversal under a constant 29 kN tension: the lower ratchet frees,
# then re-engages after the pawl clearance; the command's 30 mm/s^2 exceeds the EMCU's limit.
REVERSAL = Scenario(duration_s=1.6, command={"shape": "triangle", "amplitude": AMP, "period_s": 2.0, "start_s": 0.1},
                    load={"shape": "constant", "value": 29000.0})
# Trim down while the load ramps from 8 kN tension to 8 kN compression: both no-back sides, the
# preload regime and the load-path backlash b_pb are crossed.
LOAD_REVERSAL = Scenario(duration_s=1.8,
                         command={"shape": "trapezoid", "amplitude": -AMP, "accel": 30.0, "start_s": 0.1},
                         load={"shape": "ramp", "from": 8000.0, "to": -8000.0, "start_s": 0.3, "end_s": 1.7})


def agreement(k, r):
    n = min(len(k.t), len(r.t))
    dv = k["trim_speed_mm_s"][:n] - r["trim_speed_mm_s"][:n]
    di = k["motor_current_A"][:n] - r["motor_current_A"][:n]
    moving = np.abs(k["speed_cmd_mm_s"][:n]) >= 0.05 * AMP
    ik, ir = np.mean(k["motor_current_A"][:n][moving]), np.mean(r["motor_current_A"][:n][moving])
    return {
        "speed_rms": float(np.sqrt(np.mean(dv ** 2))), "speed_max": float(np.max(np.abs(dv))),
        "current_rms": float(np.sqrt(np.mean(di ** 2))), "current_mean_rel": float(abs(ik - ir) / abs(ik)),
        "travel_end": float(abs(k["nut_position_mm"][n - 1] - r["nut_position_mm"][n - 1])),
    }


def events_match(k, r, tol_s=0.002):
    ek = [(t, name) for t, name, _ in k.events if name.startswith(("upper", "lower"))]
    er = [(t, name) for t, name, _ in r.events]
    return [n for _, n in ek] == [n for _, n in er] and all(abs(a[0] - b[0]) <= tol_s for a, b in zip(ek, er))


@pytest.fixture(scope="module")
def full():
    return resolve("full")


@pytest.fixture(scope="module")
def reversal_runs(full):
    return simulate(full, REVERSAL), integrate(full, REVERSAL)


@pytest.fixture(scope="module")
def load_reversal_runs(full):
    return simulate(full, LOAD_REVERSAL), integrate(full, LOAD_REVERSAL)


def test_reference_and_kernel_agree_through_a_trim_reversal_under_tension(reversal_runs):
    k, r = reversal_runs
    a = agreement(k, r)
    assert a["speed_rms"] <= 0.005 * AMP, a
    assert a["speed_max"] <= 0.02 * AMP, a
    assert a["current_rms"] <= 0.05, a
    assert a["current_mean_rel"] <= 0.01, a
    assert a["travel_end"] <= 0.05, a
    # the lower ratchet frees at the start and re-engages after the reversal, in both
    assert [e[1] for e in r.events] == ["lower_free", "lower_blocked"]
    assert events_match(k, r)


def test_reference_and_kernel_agree_while_the_load_crosses_zero(load_reversal_runs):
    k, r = load_reversal_runs
    a = agreement(k, r)
    assert a["speed_rms"] <= 0.005 * AMP, a
    assert a["speed_max"] <= 0.06 * AMP, a
    assert a["current_rms"] <= 0.02, a
    assert a["current_mean_rel"] <= 0.01, a
    assert a["travel_end"] <= 0.05, a
    # the load path's backlash is crossed: the screw moves from the lower to the upper contact
    assert r["noback_axial_mm"].min() < -0.75 < 0.75 < r["noback_axial_mm"].max()
    assert events_match(k, r)


def test_a_ten_percent_gear_efficiency_error_in_the_reference_breaks_the_current_agreement(reversal_runs):
    k, _ = reversal_runs
    wrong = integrate(resolve("full", sets=["gearbox.eta=0.5625"]), REVERSAL)
    a = agreement(k, wrong)
    assert a["current_rms"] > 0.05 and a["current_mean_rel"] > 0.01, a


def test_a_ten_percent_larger_pawl_clearance_in_the_kernel_breaks_the_event_agreement(reversal_runs, full):
    _, r = reversal_runs
    wrong = simulate(resolve("full", sets=["noback.clearance=6.71"]), REVERSAL)
    assert not events_match(wrong, r)


def test_the_reference_holds_a_constant_aiding_load_with_the_motor_unpowered(full):
    # 29 kN tension, inverter off, brakes released: the no-back's bristle friction holds the surface.
    hold = Scenario(duration_s=1.0, command={"shape": "constant", "value": 0.0},
                    load={"shape": "constant", "value": 29000.0}, drive=False)
    r = integrate(full, hold)
    assert np.ptp(r["nut_position_mm"]) * 1e3 < 1.0           # micrometres
    assert r["ratchet_lower_blocked"].min() == 1.0


def test_the_reference_refuses_fault_injection(full):
    with pytest.raises(ValueError, match="nominal runs only"):
        Reference(full, replace(REVERSAL, faults=(Fault("external_jam", 0.5),)))
