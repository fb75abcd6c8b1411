"""Diagnosis must find what the test hid: an effect at a value drawn here, under sensor noise.

Each test simulates a generated excitation case (reversals with dwells, a load crossing zero, all
four quadrants) with the baseline model plus hidden effects, adds white and correlated sensor
noise, writes the measured CSV and hands only that file to ``verify diagnose``. The values and
the scenario come from a seeded generator, not from constants the code could be tuned to.
Records are 8 s at 1 kHz to keep the suite fast; the null case runs 3 seeds here, the 10-seed
sweep is ``tools/diagnose_null_sweep.py``.
"""
from __future__ import annotations

import json
import zlib

import numpy as np
import pytest

from thsa_verify.model.params import load_config
from thsa_verify.verification.cli.app import main
from thsa_verify.verification.diagnosis.excitation import excitation_case, write_record

DURATION_S = 8.0
WHITE = {"trim_speed_mm_s": 0.05, "motor_current_A": 0.05, "load_force_N": 20.0}
CORRELATED = {"trim_speed_mm_s": (0.03, 0.95), "motor_current_A": (0.03, 0.95)}
# Ranges in which each effect is identifiable from an 8 s excitation record under this noise.
HIDDEN_RANGES = {
    "noback_rotary_backlash": {"clearance_deg": (2.5, 9.0)},
    "load_path_backlash": {"b_pb_mm": (0.2, 1.2)},
    "gear_backlash": {"backlash_deg": (0.3, 2.0)},
    "screw_nut_friction": {"f_c": (0.004, 0.02)},
    "motor_viscous_friction": {"f_v_Nms_rad": (2e-4, 1.5e-3)},
    # up to ~2 x mu_c: a stronger Stribeck rise makes the model stick-slip, and the phase of a stick-slip
    # cycle is not recoverable by output-error fitting (known limit, see the issue notes)
    "noback_stribeck": {"mu_s_m": (0.006, 0.0095), "omega_st_rpm": (10.0, 40.0)},
}


def rng_for(name: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(name.encode()))


def draw(rng: np.random.Generator, effect: str) -> dict[str, float]:
    return {k: float(f"{rng.uniform(lo, hi):.4g}") for k, (lo, hi) in HIDDEN_RANGES[effect].items()}


def with_arg(effect: str, values: dict[str, float]) -> str:
    return effect + ":" + ",".join(f"{k}={v}" for k, v in values.items())


def measured(tmp_path, rng, withs=(), transform=None):
    case = excitation_case(int(rng.integers(1_000_000)), DURATION_S)
    path = tmp_path / "measured.csv"
    write_record(case, path, withs=withs, seed=int(rng.integers(1_000_000)), sigma=WHITE, correlated=CORRELATED)
    if transform is not None:
        transform(path)
    return path


def diagnose(capsys, path, *extra) -> dict:
    status = main(["diagnose", str(path), "--json", "--seed", "3", *extra])
    out = capsys.readouterr()
    assert status == 0, out.err
    return json.loads(out.out)


def assert_found(result: dict, effect: str, values: dict[str, float]) -> None:
    causes = result["causes"]
    assert causes, f"nothing named; candidates: {result['candidates']}"
    top = causes[0]
    assert top["effect"] == effect, [c["effect"] for c in causes]
    for k, v in values.items():
        assert top["parameters"][k] == pytest.approx(v, rel=0.2), (k, top["parameters"][k], v)
        lo, hi = top["intervals"][k]
        assert lo < top["parameters"][k] < hi


def test_hidden_pawl_clearance_is_named_first_recovered_and_cuts_the_heldout_error(tmp_path, capsys):
    rng = rng_for("pawl clearance")
    values = draw(rng, "noback_rotary_backlash")
    out_dir = tmp_path / "out"
    result = diagnose(capsys, measured(tmp_path, rng, [with_arg("noback_rotary_backlash", values)]), "--out", str(out_dir))
    assert_found(result, "noback_rotary_backlash", values)
    gain = result["gain"]
    assert gain["extended"]["heldout_error"] <= 0.7 * gain["baseline"]["heldout_error"]
    assert gain["extended"]["channels"]["motor_current_A"]["fit_pct"] > gain["baseline"]["channels"]["motor_current_A"]["fit_pct"]
    # The outputs: JSON shape, the extended configuration and the self-contained report.
    assert set(result) == {"causes", "candidates", "gain"}
    assert set(result["causes"][0]) == {"effect", "parameters", "intervals", "evidence"}
    assert {"effect", "delta_bic", "null_threshold", "cv_gain", "accepted"} <= set(result["candidates"][0])
    assert set(gain) == {"baseline", "extended", "measured"}
    cfg = load_config(out_dir / "extended-config.yaml")
    assert cfg.effects["noback_rotary_backlash"] is True
    assert cfg.params["noback.clearance"].value == pytest.approx(result["causes"][0]["parameters"]["clearance_deg"], rel=1e-4)
    assert "fitted by verify diagnose" in cfg.params["noback.clearance"].source
    html = (out_dir / "diagnosis.html").read_text()
    assert "noback_rotary_backlash" in html and "<svg" in html
    assert "src=" not in html and "<link" not in html and 'href="http' not in html  # self-contained
    # verify simulate accepts the extended configuration
    case = tmp_path / "case.yaml"
    case.write_text(json.dumps(excitation_case(5, DURATION_S)))
    assert main(["simulate", "--case", str(case), "--config", str(out_dir / "extended-config.yaml"), "--dt", "5e-5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["config"].startswith("extended-")


# The confusable pairs of the brief: backlash vs compliance (gear mesh backlash vs the load path's
# nonlinear compliance), Stribeck vs viscous friction. One member is hidden, drawn here.
CONFUSABLE = {"backlash-vs-compliance": ("gear_backlash", "load_path_backlash"),
              "stribeck-vs-viscous": ("noback_stribeck", "motor_viscous_friction")}


@pytest.mark.parametrize("pair", sorted(CONFUSABLE))
def test_confusable_effect_is_told_apart_or_reported_ambiguous_never_confidently_wrong(tmp_path, capsys, pair):
    rng = rng_for(f"confusable {pair}")
    effect = CONFUSABLE[pair][int(rng.integers(2))]
    values = draw(rng, effect)
    result = diagnose(capsys, measured(tmp_path, rng, [with_arg(effect, values)]))
    causes = result["causes"]
    assert causes, "nothing named"
    top = causes[0]
    if top["effect"] != effect:  # allowed only as an explicit ambiguity that lists the hidden effect
        assert effect in top["evidence"]["ambiguous_with"], [(c["effect"], c["evidence"]["ambiguous_with"]) for c in causes]
        return
    assert_found(result, effect, values)
    gain = result["gain"]
    assert gain["extended"]["heldout_error"] <= 0.7 * gain["baseline"]["heldout_error"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noise_only_record_names_nothing(tmp_path, capsys, seed):
    result = diagnose(capsys, measured(tmp_path, rng_for(f"null {seed}")))
    assert result["causes"] == [], [(c["effect"], c["parameters"]) for c in result["causes"]]
    assert not any(c["accepted"] for c in result["candidates"])


def test_two_hidden_effects_are_both_named(tmp_path, capsys):
    rng = rng_for("two effects")
    clearance = draw(rng, "noback_rotary_backlash")
    friction = draw(rng, "screw_nut_friction")
    result = diagnose(capsys, measured(tmp_path, rng, [with_arg("noback_rotary_backlash", clearance),
                                                       with_arg("screw_nut_friction", friction)]))
    named = {c["effect"]: c for c in result["causes"]}
    assert {"noback_rotary_backlash", "screw_nut_friction"} <= set(named), list(named)
    assert named["noback_rotary_backlash"]["parameters"]["clearance_deg"] == pytest.approx(clearance["clearance_deg"], rel=0.2)
    assert named["screw_nut_friction"]["parameters"]["f_c"] == pytest.approx(friction["f_c"], rel=0.2)
    assert not named["noback_rotary_backlash"]["evidence"]["ambiguous_with"]


def test_current_sensor_gain_error_is_not_mislabelled_as_load_dependent_friction(tmp_path, capsys):
    rng = rng_for("current gain error")
    gain = float(rng.uniform(1.04, 1.10))
    offset = float(rng.uniform(-0.1, 0.1))

    def miscalibrate(path):
        lines = path.read_text().splitlines()
        head = next(i for i, line in enumerate(lines) if not line.startswith("#"))
        col = lines[head].split(",").index("motor_current_A")
        for i in range(head + 1, len(lines)):
            cells = lines[i].split(",")
            cells[col] = f"{float(cells[col]) * gain + offset:.6g}"
            lines[i] = ",".join(cells)
        path.write_text("\n".join(lines) + "\n")

    result = diagnose(capsys, measured(tmp_path, rng, transform=miscalibrate))
    causes = result["causes"]
    assert causes and causes[0]["effect"] == "current_sensor", [c["effect"] for c in causes]
    assert causes[0]["parameters"]["gain"] == pytest.approx(gain, abs=0.01)
    for c in causes[1:]:  # anything else listed must be flagged as not told apart from the sensor
        if c["effect"] == "screw_nut_friction":
            assert "current_sensor" in c["evidence"]["ambiguous_with"]
