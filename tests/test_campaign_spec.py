"""Campaign specs, parameter distributions and the sample design (no simulation, no cluster)."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from thsa_verify.verification.campaign.spec import campaigns_dir, load_spec, sample_values, unit_design
from thsa_verify.verification.cli.app import main
from thsa_verify.verification.errors import InputError

GOOD = """\
id: t
title: test campaign
samples: 64
seed: 7
design: lhs
dt_s: 5.0e-5
requirements:
  THSA-PER-001: {target: 1.0e-2}
  THSA-SAF-004: {}
scenarios: [track-up-tension, paper-5.2-triangular-speed]
parameters:
  noback.mu_c: {distribution: normal, tolerance: 20%}
  noback.F_p: {distribution: uniform, tolerance: 10%}
  load_path.b_pb: {distribution: uniform, bounds: [0.65, 0.85]}
  load_path.k_p_u: {distribution: triangular, tolerance: 15%}
  screw.f_c: {distribution: normal, tolerance: 0.001, sigma: 0.0005}
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "spec.yaml"
    p.write_text(textwrap.dedent(text))
    return p


def error_of(tmp_path: Path, old: str, new: str) -> InputError:
    text = GOOD.replace(old, new)
    assert text != GOOD, old
    with pytest.raises(InputError) as exc:
        load_spec(write(tmp_path, text))
    return exc.value


def test_shipped_specs_load_and_name_the_mission_requirements():
    specs = sorted(campaigns_dir().glob("*.yaml"))
    assert specs
    spec = load_spec("tolerances")
    assert {ch.requirement for ch in spec.checks} >= {"THSA-PER-001", "THSA-SAF-003", "THSA-SAF-004"}
    assert {"noback.mu_s", "noback.mu_c", "noback.F_p", "load_path.b_pb", "load_path.k_p_u", "load_path.k_p_l",
            "screw.f_c"} <= set(spec.keys)
    assert all(ch.target is not None for ch in spec.checks)


def test_relative_and_absolute_tolerances_are_in_the_parameter_file_units(tmp_path):
    spec = load_spec(write(tmp_path, GOOD))
    d = {x.key: x for x in spec.parameters}
    assert d["noback.mu_c"].low == pytest.approx(0.0045 * 0.8) and d["noback.mu_c"].high == pytest.approx(0.0045 * 1.2)
    assert d["noback.mu_c"].sigma == pytest.approx(0.0045 * 0.4 / 6)  # 3 sigma = the tolerance
    assert (d["load_path.b_pb"].low, d["load_path.b_pb"].high, d["load_path.b_pb"].unit) == (0.65, 0.85, "mm")
    assert d["screw.f_c"].low == pytest.approx(0.006) and d["screw.f_c"].sigma == pytest.approx(0.0005)
    assert d["load_path.k_p_u"].mode == 5.3e7


def test_samples_stay_within_bounds_and_follow_their_law(tmp_path):
    spec = load_spec(write(tmp_path, GOOD)).with_overrides(samples=4000)
    v = sample_values(spec)
    for j, d in enumerate(spec.parameters):
        assert v[:, j].min() >= d.low and v[:, j].max() <= d.high
    normal = v[:, 0]
    assert abs(np.mean(normal) - 0.0045) < 0.01 * 0.0045
    assert np.std(normal) == pytest.approx(0.0045 * 0.4 / 6, rel=0.08)  # truncation at 3 sigma barely narrows it
    uniform = v[:, 1]
    assert np.histogram(uniform, bins=10, range=(450, 550))[0].min() >= 380  # LHS: each decile equally filled
    tri = v[:, 3]
    assert np.mean(np.abs(tri - 5.3e7) < 0.25 * 0.15 * 5.3e7) > 0.4  # peaked at the mode (uniform would give 0.25)


def test_a_screened_normal_is_the_process_law_times_the_acceptance_probability(tmp_path):
    # An acceptance screen (THSA-SAF-004's breakaway screen): units measured above the limit are rejected, and the
    # measurement's own error lets a few through above it. The drawn law must be the process law times
    # P(x + e <= limit): above the limit it must fall off with the measurement's sigma, not stop.
    from scipy import stats

    text = GOOD.replace("noback.mu_c: {distribution: normal, tolerance: 20%}",
                        "noback.mu_c: {distribution: normal, sigma: 1.5e-4, bounds: [3.6e-3, 4.8e-3], "
                        "screen: {limit: 4.65e-3, sigma: 1%}}")
    spec = load_spec(write(tmp_path, text)).with_overrides(samples=4000)
    d = spec.parameters[0]
    assert (d.screen_limit, d.screen_sigma) == (pytest.approx(4.65e-3), pytest.approx(4.5e-5))
    assert "screened" in d.describe() and d.as_dict()["screen_limit"] == pytest.approx(4.65e-3)
    v = sample_values(spec)[:, 0]
    assert v.min() >= d.low and v.max() <= d.high
    # Expected fractions from the density integrated directly (not from the module's own grid).
    x = np.linspace(d.low, d.high, 200001)
    pdf = stats.norm.pdf(x, 4.5e-3, 1.5e-4) * stats.norm.cdf((4.65e-3 - x) / 4.5e-5)
    above = pdf[x > 4.65e-3].sum() / pdf.sum()
    assert 0.005 < above < 0.05  # a few above the limit ...
    assert np.mean(v > 4.65e-3) == pytest.approx(above, abs=0.006)
    assert np.mean(v > 4.65e-3 + 3 * 4.5e-5) < 0.002  # ... and almost none 3 measurement sigma above it
    unscreened = stats.truncnorm.sf(4.65e-3, (3.6e-3 - 4.5e-3) / 1.5e-4, (4.8e-3 - 4.5e-3) / 1.5e-4, 4.5e-3, 1.5e-4)
    assert unscreened > 0.13 and np.mean(v > 4.65e-3) < unscreened / 3  # the screen takes most of the tail


def test_a_screen_belongs_to_a_normal_law_with_room_above_its_limit(tmp_path):
    err = error_of(tmp_path, "noback.F_p: {distribution: uniform, tolerance: 10%}",
                   "noback.F_p: {distribution: uniform, tolerance: 10%, screen: {limit: 520, sigma: 1%}}")
    assert err.field == "parameters.noback.F_p.screen" and "normal" in str(err)
    err = error_of(tmp_path, "noback.mu_c: {distribution: normal, tolerance: 20%}",
                   "noback.mu_c: {distribution: normal, tolerance: 20%, screen: {limit: 6.0e-3, sigma: 1%}}")
    assert err.field == "parameters.noback.mu_c.screen.limit" and "outside" in str(err)
    err = error_of(tmp_path, "noback.mu_c: {distribution: normal, tolerance: 20%}",
                   "noback.mu_c: {distribution: normal, tolerance: 20%, screen: {limit: 4.6e-3}}")
    assert "sigma" in err.field, str(err)


def test_design_is_reproducible_from_the_seed_and_changes_with_it():
    a = unit_design("lhs", 3, 50, seed=1)
    assert np.array_equal(a, unit_design("lhs", 3, 50, seed=1))
    assert not np.array_equal(a, unit_design("lhs", 3, 50, seed=2))
    s = unit_design("sobol", 3, 64, seed=1)
    assert np.array_equal(s, unit_design("sobol", 3, 64, seed=1))
    # Latin hypercube: every one of the 50 strata of every dimension holds exactly one point.
    assert all(sorted(np.floor(a[:, j] * 50).astype(int)) == list(range(50)) for j in range(3))


@pytest.mark.parametrize("old,new,line,fld,words", [
    ("design: lhs", "design: lhx", 5, "design", "did you mean 'lhs'"),
    ("  noback.F_p: {distribution: uniform", "  noback.F_q: {distribution: uniform", 13, "parameters.noback.F_q", "unknown parameter"),
    ("{distribution: uniform, tolerance: 10%}", "{distribution: uniform, tolerance: ten}", 13, "parameters.noback.F_p.tolerance", "percentage"),
    ("{distribution: uniform, tolerance: 10%}", "{distribution: gaussian, tolerance: 10%}", 13, "parameters.noback.F_p.distribution", "normal"),
    ("bounds: [0.65, 0.85]", "bounds: [0.85, 0.65]", 14, "parameters.load_path.b_pb.bounds", "empty interval"),
    ("bounds: [0.65, 0.85]", "bounds: [-0.1, 0.85]", 14, "parameters.load_path.b_pb.bounds", "crosses zero"),
    ("THSA-SAF-004: {}", "THSA-SAF-044: {}", 9, "requirements.THSA-SAF-044", "unknown requirement"),
    ("{target: 1.0e-2}", "{target: 2}", 8, "requirements.THSA-PER-001.target", "probability"),
    ("[track-up-tension, paper", "[track-up-tensoin, paper", 10, "scenarios[0]", "did you mean 'track-up-tension'"),
    ("samples: 64", "samples: many", 3, "samples", "whole number"),
    ("dt_s: 5.0e-5", "dt_s: 1.0e-3", 6, "dt_s", "unstable"),
    ("tolerance: 0.001, sigma", "tolerance: 0.001, mode: 0.007, sigma", 16, "parameters.screw.f_c.mode", "triangular"),
])
def test_spec_errors_name_file_line_and_field(tmp_path, old, new, line, fld, words):
    err = error_of(tmp_path, old, new)
    assert err.line == line and err.field == fld, str(err)
    assert words in str(err) and str(tmp_path / "spec.yaml") in str(err)


def test_a_requirement_no_scenario_verifies_is_an_error(tmp_path):
    err = error_of(tmp_path, "THSA-SAF-004: {}", "THSA-SAF-003: {}")
    assert "none of the campaign's scenarios verifies 'THSA-SAF-003'" in str(err) and err.line == 9


def test_cli_prints_one_line_and_exits_2_on_a_bad_spec(tmp_path, capsys):
    p = write(tmp_path, GOOD.replace("design: lhs", "desing: lhs"))
    assert main(["campaign", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ":5: field 'desing': unknown field (did you mean 'design'?)" in err[0]
    assert not (tmp_path / "out").exists()


def test_resume_refuses_a_campaign_started_with_another_seed(tmp_path):
    from thsa_verify.verification.campaign.run import manifest
    from thsa_verify.verification.campaign.store import SampleStore

    spec = load_spec(write(tmp_path, GOOD))
    store = SampleStore(tmp_path / "c", manifest(spec), resume=False)
    store.append([{"index": 3, "params": {}, "requirements": {}, "metrics": {}, "error": None}])
    with pytest.raises(InputError, match="--resume"):
        SampleStore(tmp_path / "c", manifest(spec), resume=False)
    with pytest.raises(InputError, match="seed = 7, now 8"):
        SampleStore(tmp_path / "c", manifest(spec.with_overrides(seed=8)), resume=True)
    again = SampleStore(tmp_path / "c", manifest(spec), resume=True)
    assert list(again.done) == [3] and 3 not in again.missing() and len(again.missing()) == 63


def test_a_line_torn_by_a_crash_is_dropped_and_cut_on_resume(tmp_path):
    from thsa_verify.verification.campaign.run import manifest
    from thsa_verify.verification.campaign.store import SampleStore

    spec = load_spec(write(tmp_path, GOOD))
    store = SampleStore(tmp_path / "c", manifest(spec), resume=False)
    store.append([{"index": i, "params": {}, "requirements": {}, "metrics": {}, "error": None} for i in (0, 1)])
    with open(store.path, "a") as fh:
        fh.write('{"index": 2, "params": {"noback.')
    again = SampleStore(tmp_path / "c", manifest(spec), resume=True)
    assert sorted(again.done) == [0, 1]
    assert store.path.read_text().endswith("}\n")
    again.append([{"index": 2, "params": {}, "requirements": {}, "metrics": {}, "error": None}])
    assert [line[:12] for line in store.path.read_text().splitlines()] == ['{"error": nu'] * 3


def test_conditions_generate_scenarios_from_the_cases_profiles(tmp_path):
    from thsa_verify.verification.campaign.spec import vary_case
    from thsa_verify.verification.campaign.run import replay_case

    text = GOOD.replace("scenarios: [track-up-tension, paper-5.2-triangular-speed]",
                        "scenarios: [track-up-tension, paper-5.2-triangular-speed]\n"
                        "conditions:\n  load.value: {distribution: uniform, bounds: [10000, 29000]}")
    spec = load_spec(write(tmp_path, text))
    assert spec.keys[-1] == "load.value" and spec.conditions[0].unit == "N"
    v = sample_values(spec)
    assert v.shape == (64, 6) and 10000 <= v[:, 5].min() and v[:, 5].max() <= 29000
    case = vary_case(spec.cases[0], {"load.value": 12345.0})
    assert case.scenario.load == {"shape": "constant", "value": 12345.0} and spec.cases[0].raw["load"]["value"] == 20000.0
    rec = {"index": 3, "params": dict(zip(spec.keys, [0.0045, 500.0, 0.7, 5.3e7, 0.007, 12345.0]))}
    raw = replay_case(spec, rec, "track-up-tension", "THSA-PER-001")
    assert raw["load"]["value"] == 12345.0 and "load.value" not in raw["sets"] and raw["sets"]["noback.F_p"] == 500.0


def test_a_condition_every_scenario_lacks_is_an_error(tmp_path):
    text = GOOD.replace("scenarios: [track-up-tension, paper-5.2-triangular-speed]",
                        "scenarios: [track-up-tension, paper-5.1-triangular-load]\n"
                        "conditions:\n  load.value: {distribution: uniform, bounds: [10000, 29000]}")
    with pytest.raises(InputError) as exc:
        load_spec(write(tmp_path, text))
    assert "scenario 'paper-5.1-triangular-load' has no numeric load field 'value'" in str(exc.value)
    assert exc.value.field == "conditions.load.value" and exc.value.line == 12


def test_a_condition_scoped_to_one_scenario_varies_that_scenario_alone(tmp_path):
    """The 5.1 load delay is a stand-in of that case only: drawn for it, the other scenarios run as written."""
    from thsa_verify.verification.campaign.spec import vary_case
    from thsa_verify.verification.campaign.run import replay_case

    key = "paper-5.1-triangular-load:load.delay_s"
    text = GOOD.replace("scenarios: [track-up-tension, paper-5.2-triangular-speed]",
                        "scenarios: [track-up-tension, paper-5.1-triangular-load]\n"
                        f"conditions:\n  {key}: {{distribution: uniform, bounds: [0.0, 1.5]}}")
    spec = load_spec(write(tmp_path, text))
    assert spec.keys[-1] == key and spec.conditions[0].unit == "s"
    track, paper = spec.cases
    assert vary_case(track, {key: 0.2}) is track or vary_case(track, {key: 0.2}).raw == track.raw
    assert vary_case(paper, {key: 0.2}).scenario.load["delay_s"] == 0.2 and paper.raw["load"]["delay_s"] == 0.75
    rec = {"index": 1, "params": dict(zip(spec.keys, [0.0045, 500.0, 0.7, 5.3e7, 0.007, 1.25]))}
    raw = replay_case(spec, rec, "paper-5.1-triangular-load", "THSA-PER-001")
    assert raw["load"]["delay_s"] == 1.25 and key not in raw["sets"]
    bad = text.replace(key, "paper-5.9-nowhere:load.delay_s")
    with pytest.raises(InputError) as exc:
        load_spec(write(tmp_path, bad))
    assert "'paper-5.9-nowhere' is not one of the campaign's scenarios" in str(exc.value)


def test_a_saltelli_design_needs_n_times_variables_plus_two_samples(tmp_path):
    err = error_of(tmp_path, "design: lhs", "design: saltelli")  # 5 variables: 7 x 2^m samples
    assert err.field == "samples" and "n x 7" in str(err) and "224" in str(err)
    spec = load_spec(write(tmp_path, GOOD.replace("design: lhs", "design: saltelli").replace("samples: 64", "samples: 224")))
    assert spec.sobol_base == 32 and sample_values(spec).shape == (224, 5)
    with pytest.raises(InputError, match="power of two"):
        spec.with_overrides(samples=230)


def test_every_problem_of_a_spec_is_reported_at_once_even_with_a_required_field_missing(tmp_path):
    # One entry with two problems, a missing required field and a bad top-level value: one run shows all four.
    text = (GOOD.replace("{distribution: uniform, tolerance: 10%}", "{distribution: gaussian, tolerence: 10%}")
            .replace("scenarios:", "scenaros:").replace("samples: 64", "samples: -3"))
    with pytest.raises(InputError) as exc:
        load_spec(write(tmp_path, text))
    found = {(p.field, p.line) for p in exc.value.problems}
    assert {("parameters.noback.F_p.distribution", 13), ("parameters.noback.F_p.tolerence", 13),
            ("scenaros", 10), ("scenarios", 1), ("samples", 3)} <= found, found   # a missing field: the file's first line
    assert "did you mean 'tolerance'" in str(exc.value) and "did you mean 'normal'" not in str(exc.value)
