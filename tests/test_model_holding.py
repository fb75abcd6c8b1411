"""Static friction really holds: irreversibility with the motor unpowered and brakes released."""
import math

import numpy as np
import pytest

from thsa_verify.model.components.friction import elastoplastic, stribeck
from thsa_verify.model.params import resolve
from thsa_verify.model.scenario import Scenario
from thsa_verify.model.simulator import simulate


@pytest.mark.parametrize("load", [29000.0, -29000.0])
def test_constant_aiding_load_with_no_actuation_holds_the_surface(load):
    sc = Scenario(duration_s=10.5, command={"shape": "constant", "value": 0.0}, load={"shape": "constant", "value": load},
                  drive=False, brakes_engaged=False)
    r = simulate(resolve("full"), sc)
    x = r["nut_position_mm"][r.t >= 0.5]
    drift_um = float(np.max(np.abs(x - x[0]))) * 1e3
    assert drift_um < 1.0
    assert r.summary["peak_cur"] == 0.0            # motor unpowered
    assert r.summary["brake1_time"] < 0            # brakes never engaged


def test_a_no_back_too_weak_for_the_screw_lead_lets_the_load_back_drive():
    # mu * F below the back-driving torque F * l / 2pi (less the screw friction): the surface runs away
    sc = Scenario(duration_s=2.0, command={"shape": "constant", "value": 0.0}, load={"shape": "constant", "value": 29000.0},
                  drive=False)
    r = simulate(resolve("full", sets=["noback.mu_s=0.0005", "noback.mu_c=0.0004"]), sc, dt=5e-5)
    assert r["nut_position_mm"][-1] < -5.0          # tensile load pulls the surface down


def test_elastoplastic_contact_sticks_below_breakaway_and_slides_above():
    f, stuck = 0.0, True
    for _ in range(1000):                           # loading inside the static limit: purely elastic
        f, stuck = elastoplastic(f, stuck, 1e-4, 1e5, 1e-4, 10.0, 8.0)
    assert stuck and f == pytest.approx(1e5 * 1e-4 * 1e-4 * 1000)
    f, stuck = elastoplastic(f, stuck, 1.0, 1e5, 1e-4, 10.0, 8.0)
    assert not stuck and f == pytest.approx(8.0)    # breakaway: kinetic friction
    f, stuck = elastoplastic(f, stuck, -1e-3, 1e5, 1e-4, 10.0, 8.0)
    assert stuck and f < 8.0                        # velocity reversal: sticks again


def test_stribeck_curve_falls_from_static_to_coulomb_friction():
    n = 1000.0
    assert stribeck(0.0, n, 7e-3, 4.5e-3, 1.0) == pytest.approx(7.0)
    assert stribeck(1.0, n, 7e-3, 4.5e-3, 1.0) == pytest.approx(4.5 + 2.5 * math.exp(-1.0))
    assert stribeck(10.0, n, 7e-3, 4.5e-3, 1.0) == pytest.approx(4.5, rel=1e-6)
    assert stribeck(10.0, -n, 7e-3, 4.5e-3, 1.0) == pytest.approx(4.5, rel=1e-6)
