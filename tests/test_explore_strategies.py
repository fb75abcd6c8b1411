"""Scenario strategies: bounded by the actuator and the envelope, valid as cases, exact in YAML."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from thsa_verify.model.profiles import sample
from thsa_verify.verification.evidence.cases import parse_case
from thsa_verify.verification.exploration.domain import Domain
from thsa_verify.verification.exploration.strategies import (UniformDraw, fault_lists, hold_loads, load_profiles, scenario, speed_profiles,
                                     tolerance_sets)

FAST = settings(max_examples=60, deadline=None, derandomize=True)
T = np.arange(0.0, 12.0, 1e-3)


def slope(y, t=T):
    return np.max(np.abs(np.diff(y) / np.diff(t)))


@FAST
@given(speed_profiles(duration=10.0))
def test_speed_commands_stay_within_15_mm_s_and_30_mm_s2(profile):
    v = sample(profile, T, 1.0, 10.0)
    assert np.max(np.abs(v)) <= 15.0 + 1e-9
    assert slope(v) <= 30.0 * 1.001
    assert np.max(np.abs(v)) >= 5.0 * 0.99  # the amplitude band's floor (sampled at 1 ms): the trim really moves


@FAST
@given(load_profiles(duration=10.0, envelope=(-29000.0, 29000.0), rate_max=8000.0))
def test_loads_stay_in_the_envelope_and_under_the_rate_limit(profile):
    f = sample(profile, T, 1.0, 10.0)
    assert np.all(f >= -29000.0 - 1e-6) and np.all(f <= 29000.0 + 1e-6)
    assert slope(f) <= 8000.0 * 1.01


@FAST
@given(hold_loads(duration=5.0, envelope=(-40000.0, 40000.0), rate_max=80000.0, settle_s=0.5))
def test_hold_load_is_constant_over_its_drift_window(drawn):
    profile, (t0, t1) = drawn
    t = np.arange(t0, t1, 1e-3)
    f = sample(profile, t, 1.0, 5.0)
    assert t1 - t0 >= 1.0 - 1e-9 and np.ptp(f) == 0.0 and abs(f[0]) <= 40000.0


@FAST
@given(hold_loads(duration=5.0, envelope=(-40000.0, 40000.0), rate_max=80000.0, settle_s=0.5, reversals=False))
def test_a_hold_load_without_reversals_keeps_the_final_loads_sign(drawn):
    """THSA-SAF-003's domain (load_reversals: false): no level of the history is across zero from the held load."""
    profile, _window = drawn
    levels = [f for _t, f in profile["points"]]
    assert all(f >= 0.0 for f in levels) or all(f <= 0.0 for f in levels)


@FAST
@given(hold_loads(duration=3.0, envelope=(-40000.0, 40000.0), rate_max=80000.0, settle_s=0.5, reversals=False,
                  min_abs=3000.0))
def test_a_hold_load_with_a_floor_holds_at_least_that_much(drawn):
    """THSA-SAF-003's domain (min_abs_load_N: 3000): the held load, over the whole drift window, is >= 3 kN in
    magnitude, also when the final change does not fit in a short run; the history keeps one sign."""
    profile, (t0, t1) = drawn
    f = sample(profile, np.arange(t0, t1, 1e-3), 1.0, 3.0)
    assert np.ptp(f) == 0.0 and 3000.0 <= abs(f[0]) <= 40000.0
    levels = [v for _t, v in profile["points"]]
    assert all(v >= 0.0 for v in levels) or all(v <= 0.0 for v in levels)


def test_a_hold_floor_still_draws_light_earlier_levels_and_both_signs():
    from thsa_verify.verification.exploration.strategies import UniformDraw, hold_load

    light = signs = 0
    for seed in range(200):
        profile, _w = hold_load(UniformDraw(seed), 3.0, (-40000.0, 40000.0), 80000.0, 0.5, reversals=False, min_abs=3000.0)
        levels = [v for _t, v in profile["points"]]
        light += any(abs(v) < 3000.0 for v in levels[:-1])
        signs += levels[-1] > 0
    assert light > 0 and 0 < signs < 200


def test_a_hold_load_with_reversals_can_cross_zero():
    from thsa_verify.verification.exploration.strategies import UniformDraw, hold_load

    crossed = 0
    for seed in range(40):
        profile, _w = hold_load(UniformDraw(seed), 5.0, (-40000.0, 40000.0), 80000.0, 0.5)
        levels = [f for _t, f in profile["points"]]
        crossed += min(levels) < 0.0 < max(levels)
        profile, _w = hold_load(UniformDraw(seed), 5.0, (-40000.0, 40000.0), 80000.0, 0.5, reversals=False)
        levels = [f for _t, f in profile["points"]]
        assert not min(levels) < 0.0 < max(levels)
    assert crossed > 0  # the default domain does draw the reversals SAF-003's scope decision took out


@FAST
@given(tolerance_sets([("noback.mu_s", 0.0056, 0.007, 0.0084), ("noback.F_p", 400.0, 500.0, 600.0)]))
def test_tolerances_stay_in_their_bands(values):
    assert 0.0056 <= values["noback.mu_s"] <= 0.0084 and 400.0 <= values["noback.F_p"] <= 600.0


@FAST
@given(fault_lists(kinds=("external_jam", "internal_jam"), time_band=(1.5, 3.5),
                   magnitudes=(("internal_jam", "friction_force_N", 20000.0, 40000.0),), max_faults=2))
def test_fault_lists_are_sorted_records_with_magnitudes_in_band(faults):
    assert 1 <= len(faults) <= 2 and [f["time_s"] for f in faults] == sorted(f["time_s"] for f in faults)
    for f in faults:
        assert 1.5 <= f["time_s"] <= 3.5
        if f["kind"] == "internal_jam":
            assert 20000.0 <= f["friction_force_N"] <= 40000.0


def domain(strategy, **kw):
    base = dict(requirement="THSA-X-1", path="x.yaml", line=1, strategy=strategy, load_N=(-29000.0, 29000.0))
    if strategy == "fault":
        base.update(faults=("external_jam", "internal_jam"), fault_time_s=(1.5, 3.5), duration_s=(5.0, 5.0),
                    fault_magnitudes=(("internal_jam", "friction_factor", 0.2, 0.5),), command_shapes=("trapezoid",),
                    load_shapes=("constant",))
    if strategy == "hold":
        base.update(duration_s=(3.0, 5.0), command_shapes=("hold",), load_shapes=("steps",), load_rate_N_s=80000.0)
    base.update(kw)
    return Domain(**base)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.sampled_from(["hold", "tracking", "nominal", "fault"]), st.integers(0, 10**6))
def test_every_generated_scenario_is_a_valid_case_that_survives_a_yaml_round_trip(strategy, seed):
    body = scenario(UniformDraw(seed), domain(strategy), [("noback.mu_s", 0.0056, 0.007, 0.0084)])
    raw = {"id": "g", "title": "g", "kind": "simulation", "verifies": [], **body}
    again = yaml.safe_load(yaml.safe_dump(raw, default_flow_style=None))
    assert again == raw
    case = parse_case(again, Path("g.yaml"))
    assert case.scenario.duration_s == body["duration_s"]
    if strategy == "hold":
        assert not case.scenario.drive and not case.scenario.brakes_engaged
    if strategy == "fault":
        faults = case.scenario.faults
        assert faults and all(1.5 <= f.time_s <= 3.5 for f in faults)
        v = sample(body["command"], np.array([f.time_s for f in faults]), 1.0, body["duration_s"])
        assert np.all(np.abs(v) >= 5.0 - 1e-9)  # every fault strikes while the trim is moving at speed


def test_load_reversals_are_generated_independently_of_speed_reversals():
    seen = set()
    for seed in range(300):
        body = scenario(UniformDraw(seed), domain("nominal", command_shapes=("trapezoid",)))
        f = sample(body["load"], T[T < body["duration_s"]], 1.0, body["duration_s"])
        seen.add(bool(np.any(f > 500) and np.any(f < -500)))
    assert seen == {True, False}  # loads that reverse while the command never does, and loads that do not


def test_constant_loads_keep_out_of_the_preload_band_when_asked():
    d = domain("tracking", load_N=(-20000.0, 20000.0), load_shapes=("constant",), min_abs_load_N=1000.0)
    values = [scenario(UniformDraw(s), d)["load"]["value"] for s in range(200)]
    assert all(1000.0 <= abs(v) <= 20000.0 for v in values) and min(values) < 0 < max(values)


def test_uniform_draws_are_reproducible_from_their_seed():
    d = domain("tracking")
    assert scenario(UniformDraw(7), d) == scenario(UniformDraw(7), d) != scenario(UniformDraw(8), d)
