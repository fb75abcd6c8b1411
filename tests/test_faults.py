"""Fault injection (section 3.4) and the EMCU monitors: detect, freeze, hold; stay silent otherwise."""
import pytest

from thsa_verify.verification.evidence.cases import load_case, parse_case
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.case_run import run_case


def scenario(direction, load, faults, duration=5.0):
    raw = {"id": "t", "title": "t", "kind": "simulation", "verifies": [], "duration_s": duration,
           "command": {"shape": "trapezoid", "amplitude": 15.0 * direction, "accel": 30.0, "start_s": 0.5},
           "load": {"shape": "constant", "value": load}, "faults": faults}
    return parse_case(raw, path=__import__("pathlib").Path("generated.yaml"))


@pytest.mark.parametrize("direction", [+1, -1])
@pytest.mark.parametrize("load", [20000.0, -20000.0])
@pytest.mark.parametrize("t_jam", [1.5, 3.0])
def test_external_jam_is_detected_by_the_jam_monitor_and_the_surface_frozen(direction, load, t_jam):
    m = run_case(scenario(direction, load, [{"kind": "external_jam", "time_s": t_jam}]), dt=5e-5).metrics
    assert m["detected"] and m["monitor"] == "jam" and m["frozen"]
    assert m["detection_time_s"] <= 0.4
    assert m["post_freeze_drift_mm"] < 0.1
    assert m["torque_limiter_slip_deg"] > 1.0                      # the limiter slipped, protecting the motor
    assert m["peak_screw_torque_Nm"] <= m["torque_limiter_setting_Nm"] + 1e-6
    assert m["peak_motor_current_A"] <= m["current_limit_A"] * 1.05
    # the backup channel drops its POB at the next CCDL frame after the detection: a skew within one frame
    assert 0.0 < m["brake_engage_skew_s"] <= 0.5e-3 + 1e-9
    assert m["brake_engage_skew_worst_s"] == pytest.approx(m["brake_engage_skew_s"] + 0.4e-3)


@pytest.mark.parametrize("t_fail", [2.0, 3.5])
@pytest.mark.parametrize("direction", [+1, -1])
def test_primary_load_path_failure_closes_the_secondary_path_which_then_holds(t_fail, direction):
    m = run_case(scenario(direction, 29000.0, [{"kind": "load_path_failure", "time_s": t_fail, "backlash_mm": 10.0}]),
                 dt=5e-5).metrics
    assert m["detected"] and m["monitor"] == "load_path" and m["frozen"]
    assert m["detection_time_s"] <= 0.1
    assert m["secondary_path_peak_force_N"] > 29000.0               # the secondary path carries the load
    assert m["post_freeze_drift_mm"] < 0.1


def test_internal_jam_above_the_limiter_capacity_is_detected():
    m = run_case(load_case("internal-jam-screw-nut"), dt=5e-5).metrics
    assert m["detected"] and m["monitor"] == "jam" and m["frozen"]
    assert m["torque_limiter_slip_deg"] > 1.0


def test_a_small_internal_friction_step_is_harmless_and_raises_no_alarm():
    # +0.005 on f_c: the drive absorbs it within the current limit, tracking continues
    m = run_case(scenario(-1, 15000.0, [{"kind": "internal_jam", "time_s": 2.0, "friction_factor": 0.005}]), dt=5e-5).metrics
    assert not m["detected"] and m["torque_limiter_slip_deg"] == 0.0
    assert m["E_vmax_pct"] < 40.0


@pytest.mark.parametrize("case_id", ["paper-5.1-triangular-load", "paper-5.2-triangular-speed", "track-up-tension",
                                     "track-down-tension", "track-up-compression", "track-down-compression",
                                     "hold-tension-limit-load", "hold-compression-limit-load"])
def test_monitors_stay_silent_in_nominal_cases(case_id):
    m = run_case(load_case(case_id), dt=5e-5).metrics
    assert not m["detected"] and m["false_alarms"] == 0 and m["monitor"] == "none"
    assert m["torque_limiter_slip_deg"] == 0.0


@pytest.mark.parametrize("record,field", [
    ({"kind": "externel_jam", "time_s": 1.0}, "faults[0].kind"),
    ({"kind": "external_jam"}, "faults[0].time_s"),
    ({"kind": "external_jam", "time_s": 99.0}, "faults[0].time_s"),
    ({"kind": "internal_jam", "time_s": 1.0}, "faults[0]"),
    ({"kind": "load_path_failure", "time_s": 1.0, "backlash": 3}, "faults[0].backlash"),
    ({"kind": "load_path_failure", "time_s": "soon"}, "faults[0].time_s"),
    ("jam", "faults[0]"),
])
def test_a_malformed_fault_record_gets_one_clear_error_naming_the_field(record, field):
    with pytest.raises(InputError) as exc:
        scenario(1, 0.0, [record])
    assert f"field '{field}'" in str(exc.value)
    assert "generated.yaml" in str(exc.value)


def test_did_you_mean_for_a_misspelt_fault_kind():
    with pytest.raises(InputError, match="did you mean 'external_jam'"):
        scenario(1, 0.0, [{"kind": "externel_jam", "time_s": 1.0}])


def test_the_secondary_path_held_force_is_the_load_it_carries_not_the_impact_of_closing():
    """After the primary path fails, the secondary path holds the surface: the force it carries while held is the
    applied load (statics), whatever the impact when its clearance closed. With a tenth of the load, the peak
    stays an impact figure; the held force drops with the load, so a weakened case cannot pass for one at 29 kN."""
    case = load_case("paper-5.3-load-path-failure")
    full = run_case(case).metrics
    raw = {**case.raw, "load": {**case.raw["load"], "value": 2900.0}}
    light = run_case(parse_case(raw, path=case.path)).metrics
    assert full["secondary_path_held_force_N"] == pytest.approx(29000.0, rel=1e-3)
    assert light["secondary_path_held_force_N"] == pytest.approx(2900.0, rel=1e-3)
    assert full["secondary_path_peak_force_N"] > 29000.0 and light["secondary_path_peak_force_N"] > 2900.0
    assert run_case(load_case("paper-5.2-triangular-speed")).metrics["secondary_path_held_force_N"] is None  # never frozen
