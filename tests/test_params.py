"""Parameter files: units to SI, sources required, overrides and effects with clear errors."""
import math

import pytest

from thsa_verify.model.params import ConfigError, EFFECTS, load_config, resolve


def test_table2_values_convert_to_si_once():
    cfg = load_config("full")
    assert cfg.si("gearbox.k_g") == pytest.approx(500.0 * 180.0 / math.pi)     # N*m/deg -> N*m/rad
    assert cfg.si("motor.L_s") == pytest.approx(2.25e-3)
    assert cfg.si("noback.omega_st") == pytest.approx(15.0 * 2 * math.pi / 60)
    assert cfg.si("screw.l_s") == pytest.approx(0.012)


def test_every_parameter_names_its_source_and_assumed_ones_say_why():
    cfg = load_config("full")
    for key, p in cfg.params.items():
        assert p.source.strip(), key
        if "assumed" in p.source:
            assert len(p.source.split(":", 1)[-1].strip()) > 10, key


def test_baseline_inherits_the_values_with_every_effect_off():
    full, base = load_config("full"), load_config("baseline")
    assert base.params == full.params
    assert not any(base.effects.values())
    assert base.effective("noback.clearance") == 0.0
    assert base.effective("load_path.b_pb") == 0.0
    assert base.effective("noback.mu_s") == base.si("noback.mu_c")           # Coulomb
    assert full.effective("noback.clearance") == pytest.approx(full.si("noback.clearance"))


def test_with_switches_an_effect_on_and_sets_its_parameters_in_the_unit_of_the_name():
    cfg = resolve("baseline", withs=["noback_rotary_backlash:clearance_deg=4"])
    assert cfg.effects["noback_rotary_backlash"]
    assert cfg.effective("noback.clearance") == pytest.approx(math.radians(4.0))
    cfg = resolve("full", withs=["load_path_backlash:b_pb_mm=0"])
    assert cfg.effective("load_path.b_pb") == 0.0
    assert cfg.fingerprint() != load_config("full").fingerprint()


@pytest.mark.parametrize("sets,withs,message", [
    (["noback.no_such_param=1"], [], "unknown parameter 'noback.no_such_param'"),
    (["noback.mu_z=1"], [], "did you mean 'noback.mu_s'"),
    (["noback.mu_s=abc"], [], "'abc' is not a number"),
    (["noback.mu_s"], [], "expected KEY=VALUE"),
    (["noback.mu_s=nan"], [], "not a finite number"),
    ([], ["no_effect"], "unknown effect 'no_effect'"),
    ([], ["noback_stribeck:mu_x=1"], "has no parameter 'mu_x'"),
    ([], ["noback_rotary_backlash:clearance_deg=90"], "outside its physical range"),
])
def test_bad_overrides_get_one_clear_error(sets, withs, message):
    with pytest.raises(ConfigError, match=message):
        resolve("full", sets=sets, withs=withs)


def test_every_effect_maps_to_a_parameter_of_the_file():
    cfg = load_config("full")
    for effect, names in EFFECTS.items():
        for name, (key, unit) in names.items():
            assert key in cfg.params, (effect, key)


def test_unknown_configuration_names_the_known_ones():
    with pytest.raises(ConfigError, match="known: baseline, full"):
        load_config("fulll")


@pytest.mark.parametrize("setting,message", [
    ("gearbox.i=0", "'gearbox.i' must be > 0"),            # divided by in the load's reflection: was a ZeroDivisionError
    ("gearbox.i=-78", "'gearbox.i' must be > 0"),          # simulated to a result before
    ("noback.mu_s=-0.01", "'noback.mu_s' must be >= 0"),   # simulated to E_vmax 107 % and 18 mm of hold drift
    ("motor.J_m=-1", "'motor.J_m' must be > 0"),           # was 'phase margin not reachable'
    ("gearbox.eta=1.2", "an efficiency is at most 1"),
    ("screw.beta=90", "a contact angle is below 90 deg"),
])
def test_a_value_outside_its_physical_domain_is_a_config_error_naming_the_key(setting, message):
    with pytest.raises(ConfigError, match=message):
        resolve("full", sets=[setting])


def test_the_domains_admit_the_shipped_files_and_the_values_the_mutants_and_effects_use():
    for name in ("full", "baseline"):
        load_config(name)                                   # every shipped value lies inside its domain
    for ok in ("load_path.d_ds=0", "noback.clearance=0", "screw.f_c=0", "motor.f_v=0", "gearbox.eta=1"):
        resolve("full", sets=[ok])                          # zero damping, clearance, friction: physical


def test_a_parameter_file_with_a_value_outside_its_domain_names_file_line_and_field(tmp_path):
    f = tmp_path / "neg.yaml"
    f.write_text("name: neg\ninherits: full\nparameters:\n  noback:\n"
                 "    mu_s: {value: -0.007, unit: m, source: assumed}\n")
    with pytest.raises(ConfigError) as exc:
        load_config(f)
    assert f"{f}:5" in str(exc.value) and "parameters.noback.mu_s.value" in str(exc.value)
    assert "noback.mu_s must be >= 0 (m)" in str(exc.value)


@pytest.mark.parametrize("dt", ["0", "-1e-5", "nan"])
def test_simulate_refuses_a_step_that_is_not_positive_with_exit_2(dt, capsys):
    from thsa_verify.verification.cli import app as cli

    with pytest.raises(SystemExit) as exc:
        cli.main(["simulate", "paper-5.3-jam", f"--dt={dt}"])
    assert exc.value.code == 2 and "--dt: must be a finite number of seconds > 0" in capsys.readouterr().err
