"""The effect registry (model/effects.py) is the one place an effect is declared; everything else follows it."""
import subprocess
import sys
from pathlib import Path

import pytest

from thsa_verify.model import units
from thsa_verify.model.effects import REGISTRY, help_text
from thsa_verify.model.layout import PARAMETER_KEYS
from thsa_verify.model.params import EFFECT_BOUNDS, EFFECTS, load_config, resolve
from thsa_verify.verification.diagnosis import candidates
from thsa_verify.verification.diagnosis.residuals import WINDOW_CLASSES

ROOT = Path(__file__).resolve().parents[1]


def test_every_effect_parameter_is_a_parameter_of_each_shipped_configuration_and_of_the_kernel_record():
    for name in ("full", "baseline"):
        cfg = load_config(name)
        for e in REGISTRY:
            for p in e.parameters:
                assert p.key in cfg.params, (name, p.key)
                assert p.key in PARAMETER_KEYS, p.key
                assert units.to_si(1.0, p.unit) > 0        # a unit the model knows


def test_off_values_bounds_and_grids_are_consistent():
    for e in REGISTRY:
        assert e.id in EFFECTS and e.id in EFFECT_BOUNDS
        for p in e.parameters:
            lo, hi = p.bounds
            assert lo < hi
            assert p.off is None or isinstance(p.off, str) or lo <= p.off <= hi, (e.id, p.name)
            assert all(lo <= v <= hi for v in p.grid), (e.id, p.name)
            assert (not p.grid) == (e.diagnose is None), (e.id, p.name)   # a candidate needs a grid


def test_a_switched_off_effect_gives_the_kernel_its_off_value_and_a_switched_on_one_the_files():
    cfg = load_config("baseline")
    assert cfg.effective("noback.clearance") == 0.0
    assert cfg.effective("noback.mu_s") == cfg.si("noback.mu_c")           # Stribeck off: Coulomb
    assert cfg.effective("noback.omega_st") == cfg.si("noback.omega_st")   # irrelevant once mu_s = mu_c
    on = resolve("baseline", withs=["noback_rotary_backlash"])
    assert on.effective("noback.clearance") == on.si("noback.clearance") > 0.0


def test_diagnosis_candidates_are_the_registry_effects_that_can_show_plus_the_sensor():
    # (sensor gain and offset are calibration now, verification/diagnosis/calibration.py, not a candidate)
    diagnosable = [e.id for e in REGISTRY if e.diagnose is not None]
    assert candidates.known_ids() == diagnosable
    for e in REGISTRY:
        if e.diagnose is None:
            continue
        assert set(e.diagnose) <= set(WINDOW_CLASSES), e.id
        # diagnosis may add windows (screw-nut friction: speed reversals), never drop the registry's
        assert set(e.diagnose) <= set(candidates.SIGNATURES[e.id]) and candidates.PHYSICS[e.id] == e.doc
        for p in e.parameters:
            assert candidates.GRIDS[p.name] == p.grid


def test_readme_table_and_help_list_every_effect():
    check = subprocess.run([sys.executable, str(ROOT / "tools" / "effects_table.py"), "--check"])
    assert check.returncode == 0, "README.md effect table is out of step: run python tools/effects_table.py"
    text = help_text()
    for e in REGISTRY:
        assert e.usage() in text and e.doc in text


@pytest.mark.parametrize("item", ["gear_backlash:backlash_deg=6", "gear_backlash:backlash=1"])
def test_with_checks_bounds_and_names_from_the_registry(item):
    from thsa_verify.model.params import ConfigError
    with pytest.raises(ConfigError):
        resolve("full", withs=[item])
