"""What each metric reads (verification/model_under_test/needs.py): complete, so a model lacking it is 'not applicable'."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from thsa_verify.model.params import resolve
from thsa_verify.model.simulator import simulate
from thsa_verify.verification.evidence.case_run import simulation_metrics
from thsa_verify.verification.evidence.cases import parse_case
from thsa_verify.verification.evidence.metric_registry import METRICS
from thsa_verify.verification.model_under_test.mapping import load_map
from thsa_verify.verification.model_under_test.needs import (FIGURE_FROM, FIGURE_UNITS, METRIC_NEEDS, events_from_channels,
                                                figures_from_channels)

RAW = {"id": "t", "title": "t", "kind": "simulation", "verifies": [], "duration_s": 0.7,
       "command": {"shape": "trapezoid", "amplitude": 15.0, "accel": 60.0, "start_s": 0.05},
       "load": {"shape": "constant", "value": 15000.0}, "faults": [{"kind": "external_jam", "time_s": 0.25}]}


@pytest.fixture(scope="module")
def jam():
    case = parse_case(dict(RAW), Path("<test>"))
    cfg = resolve("full")
    return case, cfg, simulate(cfg, case.scenario)


def test_every_simulation_metric_declares_what_it_reads():
    analysis_only = {"internal_jam_boundary_N", "largest_harmless_jam_N", "undetected_harmful_jams",
                     "phase_margin_deg", "gain_margin_db", "crossover_rad_s"}
    assert set(METRICS) - analysis_only == set(METRIC_NEEDS)


def test_a_metric_reads_nothing_but_its_declared_channels_and_figures(jam):
    """Scramble everything a metric does not declare: its value must not move (else its needs are
    incomplete and a model lacking the undeclared channel would get a made-up value, not 'not applicable')."""
    case, cfg, res = jam
    ref = simulation_metrics(case, cfg, res)
    rng = np.random.default_rng(1)
    for metric, (chans, figs) in METRIC_NEEDS.items():
        channels = {k: (v if k in chans or k in ("t", "speed_cmd_mm_s", "load_force_N")
                        else rng.normal(size=v.shape) * 1e3) for k, v in res.channels.items()}
        summary = {k: (v if k in figs else float(rng.integers(1, 3)) if k == "monitor" else float(rng.normal()) * 10)
                   for k, v in res.summary.items()}
        keep = ("blocked", "free") if any("ratchet" in c for c in chans) else ()
        events = [e for e in res.events if e[1].endswith(keep)] if keep else []
        scrambled = replace(res, channels=channels, summary=summary, events=events)
        got = simulation_metrics(case, cfg, scrambled)[metric]
        assert got == ref[metric], metric


def test_figures_rebuilt_from_the_channels_match_the_kernel_to_the_log_resolution(jam):
    _case, _cfg, res = jam
    got = figures_from_channels(res.t, res.channels, {k for k, v in FIGURE_FROM.items() if v is not None})
    s = res.summary
    assert s["det_time"] > 0 and got["det_time"] == pytest.approx(s["det_time"], abs=1e-3)
    assert got["brake2_time"] == pytest.approx(s["brake2_time"], abs=1e-3)
    assert got["frozen"] == s["frozen"] == 1.0
    assert got["peak_cur"] <= s["peak_cur"] and got["peak_cur"] == pytest.approx(s["peak_cur"], rel=0.05)
    # positions are in the channel's frame (from the start), the kernel's absolute: compare the stopping distance
    assert abs(got["x_freeze"] - got["x_detect"]) == pytest.approx(abs(s["x_freeze"] - s["x_detect"]), abs=2e-5)
    ratchet = [e for e in res.events if e[1].endswith(("blocked", "free"))]
    assert [e[:2] for e in events_from_channels(res.t, res.channels) if e[1].endswith(("blocked", "free"))] == \
           [e[:2] for e in ratchet]
    assert set(FIGURE_FROM) == set(FIGURE_UNITS)


def test_a_map_converts_units_and_signs_both_ways(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("fmu: x.fmu\ncommunication_step_s: 0.001\ninputs:\n"
                 "  speed_cmd_mm_s: {variable: v, unit: m/s}\n  load_force_N: {variable: F, unit: kN, sign: -1}\n"
                 "channels:\n  motor_speed_rpm: {variable: w, unit: rad/s}\n  torque_limiter_slip_deg: {variable: phi, unit: rad}\n")
    m = load_map(p)
    assert m.inputs["load_force_N"].to_fmu(29000.0) == pytest.approx(-29.0)       # compressive-positive kN
    assert m.inputs["speed_cmd_mm_s"].to_fmu(15.0) == pytest.approx(0.015)
    assert m.channels["motor_speed_rpm"].to_ours(2 * math.pi) == pytest.approx(60.0)
    assert m.channels["torque_limiter_slip_deg"].to_ours(math.pi) == pytest.approx(180.0)


@pytest.mark.parametrize("body, message", [
    ("communication_step_s: 0.001\ninputs: {}\n", "field 'fmu': required"),
    ("fmu: x.fmu\ncommunication_step_s: 0.001\ninputs:\n  speed_cmd_mm_s: {variable: v, unit: N}\n",
     "unit mismatch: 'N' cannot express speed_cmd_mm_s (unit mm/s)"),
    ("fmu: x.fmu\ncommunication_step_s: 0.001\nchanels: {}\n", "field 'chanels': unknown field (did you mean 'channels'?)"),
    ("fmu: x.fmu\ncommunication_step_s: 0.001\ninputs:\n  speed_cmd_mm_s: {variable: v, unit: mm/s}\n"
     "  load_force_N: {variable: F, unit: N}\nfaults:\n  external_jam: {time_s: {variable: t, unit: s}, backlash_m: {variable: b, unit: m}}\n",
     "field 'faults.external_jam.backlash_m': unknown field of a external_jam fault"),
])
def test_a_bad_map_names_its_file_line_and_field(tmp_path, body, message):
    from thsa_verify.verification.errors import InputError

    p = tmp_path / "m.yaml"
    p.write_text(body)
    with pytest.raises(InputError, match=None) as exc:
        load_map(p)
    assert str(p) in str(exc.value) and message in str(exc.value)
