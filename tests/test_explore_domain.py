"""Exploration domains (the `exploration:` block of a requirement): parsing and error locations."""
from __future__ import annotations

import textwrap

import pytest

from thsa_verify.model.params import resolve
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.exploration.domain import check_tolerances, domain_of
from thsa_verify.verification.requirements.items import load_requirements

EXPLORED = ("THSA-PER-001", "THSA-SAF-003", "THSA-SAF-004", "THSA-SAF-011", "THSA-SAF-012")

ITEM = """\
id: THSA-TST-001
title: A test item
text: The THSA shall hold.
rationale: Test.
type: safety
level: system
method: test
source: test
"""


def item_with(tmp_path, block: str):
    d = tmp_path / "reqs"
    d.mkdir(exist_ok=True)
    p = d / "THSA-TST-001.yaml"
    p.write_text(ITEM + textwrap.dedent(block))
    loaded = load_requirements(d)
    assert not [x for x in loaded.problems if x.level == "error"], loaded.problems
    return loaded.requirements[0]


def test_every_shipped_exploration_block_parses_and_its_tolerances_resolve():
    reqs = {r.id: r for r in load_requirements().requirements}
    for rid in EXPLORED:
        dom = domain_of(reqs[rid])
        assert dom is not None and dom.requirement == rid
        bands = check_tolerances(dom, resolve(dom.config))
        assert all(lo <= nom <= hi for _k, lo, nom, hi in bands)
    saf3 = domain_of(reqs["THSA-SAF-003"])
    assert saf3.strategy == "hold" and saf3.load_N == (-40000.0, 40000.0)
    assert dict((k, (lo, hi)) for k, _kind, lo, hi in saf3.tolerances)["noback.mu_s"] == (-20.0, 20.0)


def test_a_requirement_without_a_block_has_no_domain(tmp_path):
    assert domain_of(item_with(tmp_path, "")) is None


def test_unknown_field_names_file_line_and_field(tmp_path):
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-1000, 1000]
          tolerence: {noback.mu_s: [-10%, 10%]}
        """)
    with pytest.raises(InputError) as exc:
        domain_of(req)
    msg = str(exc.value)
    assert "THSA-TST-001.yaml:12:" in msg and "exploration.tolerence" in msg and "did you mean 'tolerances'" in msg


def test_speed_band_above_the_actuator_limit_is_refused(tmp_path):
    req = item_with(tmp_path, """\
        exploration:
          strategy: tracking
          load_N: [-1000, 1000]
          speed_mm_s: [5, 20]
        """)
    with pytest.raises(InputError, match=r":12: field 'exploration.speed_mm_s': above the actuator's speed limit of 15"):
        domain_of(req)


def test_mixed_tolerance_band_and_unknown_parameter_are_located(tmp_path):
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-1000, 1000]
          tolerances:
            noback.mu_s: [-10%, 0.008]
        """)
    with pytest.raises(InputError, match=r":13: field 'exploration.tolerances.noback.mu_s': give both bounds as percentages"):
        domain_of(req)
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-1000, 1000]
          tolerances:
            noback.mu_z: [-10%, 10%]
        """)
    dom = domain_of(req)
    with pytest.raises(InputError, match=r"unknown parameter 'noback.mu_z' \(did you mean 'noback.mu_"):
        check_tolerances(dom, resolve("full"))


def test_relative_tolerance_band_is_taken_around_the_nominal_value(tmp_path):
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-1000, 1000]
          tolerances: {noback.F_p: [-20%, +10%]}
        """)
    ((key, lo, nom, hi),) = check_tolerances(domain_of(req), resolve("full"))
    assert key == "noback.F_p" and nom == 500.0 and lo == pytest.approx(400.0) and hi == pytest.approx(550.0)


def test_fault_strategy_needs_kinds_and_a_time_band_that_leaves_room_to_freeze(tmp_path):
    req = item_with(tmp_path, """\
        exploration:
          strategy: fault
          load_N: [-1000, 1000]
          fault_time_s: [1, 2]
        """)
    with pytest.raises(InputError, match="exploration.faults': required for the fault strategy"):
        domain_of(req)
    req = item_with(tmp_path, """\
        exploration:
          strategy: fault
          duration_s: 3
          load_N: [-1000, 1000]
          faults: [external_jam]
          fault_time_s: [1, 2.5]
        """)
    with pytest.raises(InputError, match="leaves less than 1 s"):
        domain_of(req)
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-1000, 1000]
          faults: [external_jam]
        """)
    with pytest.raises(InputError, match="only the fault strategy injects faults"):
        domain_of(req)


def test_an_exploration_block_is_normative_content_so_dropping_it_makes_the_item_suspect(tmp_path):
    """Where an item is explored is part of its verification: removing (or thinning) the exploration is a
    narrowing of the evidence that must be reviewed, so it changes the stamp (it used to leave it)."""
    from thsa_verify.verification.requirements.fingerprint import review_stamp

    shipped = next(r for r in load_requirements().requirements if r.id == "THSA-SAF-003")
    d = tmp_path / "reqs"
    d.mkdir()
    text = shipped.path.read_text()
    assert "\nexploration:\n" in text
    (d / "THSA-SAF-003.yaml").write_text(text.split("\nexploration:\n")[0] + "\n")
    (bare,) = load_requirements(d).requirements
    assert bare.explore is None and shipped.explore is not None
    assert review_stamp(shipped) == shipped.reviewed and review_stamp(bare) != shipped.reviewed


def test_a_hold_floor_is_the_held_loads_and_each_side_must_reach_it_without_reversals(tmp_path):
    ok = domain_of(item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-40000, 40000]
          load_reversals: false
          min_abs_load_N: 3000
        """))
    assert ok.strategy == "hold" and ok.min_abs_load_N == 3000.0   # no load_shapes: [constant] needed for a hold
    req = item_with(tmp_path, """\
        exploration:
          strategy: hold
          load_N: [-40000, 2000]
          load_reversals: false
          min_abs_load_N: 3000
        """)
    with pytest.raises(InputError, match=r":13: field 'exploration.min_abs_load_N': one side of the envelope "
                                         r"\[-40000, 2000\] N does not reach 3000 N"):
        domain_of(req)
