"""The free-play evidence of THSA-SAF-013 (issue 11): the lost-motion metric on synthetic logs."""
from __future__ import annotations

import numpy as np

from thsa_verify.model.result import SimResult
from thsa_verify.verification.evidence.case_run import lost_motion_mm

LEAD_M = 0.012  # Table 2 screw lead


def _result(rvdt_rpm: np.ndarray, cmd: np.ndarray, t: np.ndarray) -> SimResult:
    return SimResult(t=t, channels={"t": t, "rvdt_speed_rpm": rvdt_rpm, "speed_cmd_mm_s": cmd}, events=[], summary={},
                     sim_time_s=float(t[-1]), wall_s=0.0, dt=1e-3, config_name="x", config_fingerprint="x")


def test_lost_motion_is_the_peak_to_peak_screw_rotation_as_nut_travel():
    t = np.arange(0.0, 3.0, 1e-3)
    rpm = np.where((t >= 1.0) & (t < 1.5), 1.0, 0.0) - np.where((t >= 2.0) & (t < 2.25), 1.0, 0.0)
    # +1 r/min for 0.5 s (1/120 turn = 0.1 mm), then back 0.05 mm: the excursion is 0.1 mm, not the net 0.05 mm
    assert abs(lost_motion_mm(_result(rpm, np.zeros_like(t), t), LEAD_M) - 0.1) < 2e-4


def test_lost_motion_does_not_apply_to_a_run_that_trims():
    t = np.arange(0.0, 1.0, 1e-3)
    cmd = np.where(t > 0.5, 1.0, 0.0)
    assert lost_motion_mm(_result(np.zeros_like(t), cmd, t), LEAD_M) is None


def test_the_initial_mesh_field_is_parsed_and_bounded(tmp_path):
    import pytest

    from thsa_verify.verification.errors import InputError
    from thsa_verify.verification.evidence.cases import load_case, parse_case

    base = load_case("freeplay-braked-reversal")
    raw = dict(base.raw, initial={"mesh": 1.0})
    assert parse_case(raw, base.path).scenario.initial_mesh == 1.0
    assert base.scenario.initial_mesh == 0.0
    with pytest.raises(InputError) as exc:
        parse_case(dict(base.raw, initial={"mesh": 1.5}), base.path)
    assert "initial.mesh" in str(exc.value)


def test_the_braked_free_play_at_the_wear_limit_crosses_the_whole_backlash_on_the_worse_flank():
    # SAF-013's braked allocation (0.05 mm) rests on the build-up at the gear wear limit (gearbox.backlash_wear_limit,
    # 1.0 deg: 0.033 mm flank to flank + 0.006 mm compliance). The analysis runs it: the mesh on the flank the reversal
    # pushes away from crosses it all, the other flank almost nothing; a wear limit of 1.5 deg would break 0.05 mm.
    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.evidence.cases import load_case

    case = load_case("analysis-braked-free-play-worn")
    run = run_case(case)
    flanks = run.details["lost_motion_by_flank_mm"]
    assert run.details["gear_backlash_deg"] == 1.0
    assert abs(max(flanks.values()) - (1.0 / 360 * 12.0 + 0.006)) < 0.002 and min(flanks.values()) < 0.01
    assert run.metrics["reversal_lost_motion_mm"] == max(flanks.values()) < 0.05
    worse = run_case(case, sets=("gearbox.backlash_wear_limit=1.5",))
    assert worse.metrics["reversal_lost_motion_mm"] > 0.05
    centred = run_case(load_case("freeplay-braked-reversal"), withs=("gear_backlash:backlash_deg=1.0",))
    assert centred.metrics["reversal_lost_motion_mm"] < 0.7 * run.metrics["reversal_lost_motion_mm"]  # half the backlash
