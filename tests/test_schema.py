"""One loading layer for every YAML file (thsa_verify/schema): YAML 1.2 numbers, file:line:field on
every problem, every problem of a file at once."""
from pathlib import Path

import pytest

from thsa_verify.model.params import ConfigError, load_config
from thsa_verify.schema import FileErrors, loads_yaml, parse_number
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.cases import read_case_file

CASE = """id: numbers
title: numbers in every spelling
kind: simulation
verifies: []
duration_s: 2.0e0
command: {shape: constant, value: 1.0e1}
load: {shape: constant, value: 1.0e4}
"""


@pytest.mark.parametrize("text,value", [("1.0e6", 1e6), ("1e6", 1e6), ("5.0e8", 5e8), ("-2.5E-3", -2.5e-3),
                                        (".5", 0.5), ("1.0e+6", 1e6), ("12", 12)])
def test_yaml_numbers_are_numbers_in_every_spelling(text, value):
    v = loads_yaml(f"x: {text}\n").data["x"]
    assert v == value and not isinstance(v, str)
    assert parse_number(text) == value


def test_strings_stay_strings():
    data = loads_yaml("a: '1e6'\nb: 1.2.3\nc: e6\nd: 20%\n").data
    assert data == {"a": "1e6", "b": "1.2.3", "c": "e6", "d": "20%"}


def test_a_case_file_with_an_exponent_without_sign_loads(tmp_path):
    path = tmp_path / "numbers.yaml"
    path.write_text(CASE.replace("{shape: constant, value: 1.0e1}", "{shape: trapezoid, amplitude: 1.0e1, accel: 3e1, start_s: 1e-1}"))
    case = read_case_file(path)
    assert case.duration_s == 2.0 and case.raw["load"]["value"] == 1e4 and case.raw["command"]["accel"] == 30.0


def test_every_problem_of_a_case_file_is_reported_at_once_with_its_line_and_field(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(CASE.replace("kind: simulation", "kind: simulation\nbrakes: clamped\nmonitors: maybe")
                    .replace("duration_s: 2.0e0", "duration_s: 2.0e0\nduraton_s: 3\nfaults: [{kind: external_jam, time_s: soon}]"))
    with pytest.raises(InputError) as exc:
        read_case_file(path)
    text = str(exc.value)
    for where in (":4: field 'brakes'", ":5: field 'monitors'", ":8: field 'duraton_s': unknown field (did you mean 'duration_s'?)",
                  ":9: field 'faults[0].time_s': expected a number, got 'soon'"):
        assert where in text, text
    assert len(exc.value.problems) == 4 and exc.value.field == "brakes"


def test_a_key_given_twice_is_a_problem_not_a_silent_overwrite(tmp_path):
    path = tmp_path / "twice.yaml"
    path.write_text(CASE + "duration_s: 3\n")
    with pytest.raises(InputError, match=r"twice.yaml:8: field 'duration_s': given twice"):
        read_case_file(path)


def test_every_problem_of_a_parameter_file_is_reported_with_its_line(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("inherits: full\nparameters:\n  motor:\n    k_t: {value: 0.4, unit: N*m/amp, source: mine}\n"
                    "    R_s: {value: 1e0, unit: ohm}\neffects:\n  gear_backlahs: true\n")
    with pytest.raises(ConfigError) as exc:
        load_config(path)
    text = str(exc.value)
    assert "mine.yaml:4: field 'parameters.motor.k_t.unit': unknown unit 'N*m/amp'" in text
    assert "mine.yaml:5: field 'parameters.motor.R_s.source': required field is missing" in text
    assert "mine.yaml:7: field 'effects.gear_backlahs': unknown effect 'gear_backlahs' (did you mean 'gear_backlash'?)" in text


def test_invalid_yaml_names_the_file_and_line():
    with pytest.raises(FileErrors) as exc:
        loads_yaml("a: [1, 2\nb: 3\n", Path("x.yaml"))
    assert str(exc.value).startswith("x.yaml:") and "invalid YAML" in str(exc.value)


def test_hex_stamps_and_fingerprints_stay_strings_or_keep_their_source_text():
    doc = loads_yaml("a: 8123e45678901234\nb: 1e05c8d6cafe1a06\nc: 1234567890123456\n")
    assert doc.data["a"] == "8123e45678901234" and doc.data["b"] == "1e05c8d6cafe1a06"
    assert doc.data["c"] == 1234567890123456 and doc.text[("c",)] == "1234567890123456"


def test_every_problem_of_an_exploration_domain_is_reported_at_once():
    from thsa_verify.verification.exploration.domain import STRATEGIES, parse_domain

    raw = {"strategy": STRATEGIES[0], "load_N": [0.0, 1e4], "speed_mm_s": [5.0, 99.0], "accel_mm_s2": 1e3, "bogus": 1}
    with pytest.raises(InputError) as exc:
        parse_domain(raw, "THSA-X-001", "r.yaml", {"bogus": 9, "speed_mm_s": 7, "accel_mm_s2": 8}, 5)
    fields = [p.field for p in exc.value.problems]
    assert fields == ["exploration.bogus", "exploration.speed_mm_s", "exploration.accel_mm_s2"], str(exc.value)
    assert "r.yaml:7: field 'exploration.speed_mm_s': above the actuator's speed limit" in str(exc.value)
