"""Mutation adequacy (issue 11): the shipped catalogue, kills, gaps, constant metrics, the CLI."""
from __future__ import annotations

import json

import pytest

from thsa_verify.verification import cli
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.evidence.evaluate import CaseOutcome
from thsa_verify.verification.mutation.catalogue import Mutant, load_catalogue
from thsa_verify.verification.mutation.run import NOMINAL, kill_matrix
from thsa_verify.verification.requirements.integrity import check

ISSUE_FAULTS = ("gearbox.T_tl", "brake.t_engage_backup", "noback.F_p", "noback.mu_s", "noback.clearance",
                "monitor.jam_speed_threshold", "monitor.lvdt_time_threshold", "control.speed_gain_scale",
                "motor.I_max", "load_path.k_ds")


def test_the_shipped_catalogue_holds_the_issue_faults_each_with_a_physical_reason():
    mutants = load_catalogue()
    changed = {k for m in mutants for k in (*m.scale, *m.add, *m.set)}
    assert set(ISSUE_FAULTS) <= changed
    assert any(w.startswith("gear_backlash:backlash_deg=3") for m in mutants for w in m.withs)
    assert len({m.id for m in mutants}) == len(mutants) >= 11
    assert all(len(m.fault) > 60 for m in mutants)  # a physical reason, not a label


def test_overrides_are_computed_from_the_case_configuration():
    from thsa_verify.model.params import resolve

    cfg = resolve("full", sets=["gearbox.T_tl=100"])
    m = Mutant("x", "x", "x", scale={"gearbox.T_tl": 1.3}, add={"brake.t_engage_backup": 0.05})
    sets, withs = m.overrides(cfg)
    assert sets == ["gearbox.T_tl=130.0", "brake.t_engage_backup=0.07"] and withs == []


def test_a_bad_catalogue_is_one_clear_error_naming_file_line_and_field(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("mutants:\n  - id: a\n    title: t\n    fault: f\n    change: {scael: {gearbox.T_tl: 2}}\n")
    with pytest.raises(InputError) as exc:
        load_catalogue(f)
    assert f"{f}:2" in str(exc.value) and "change.scael" in str(exc.value)


def _outcome(cid, stl=None, **metrics):
    return CaseOutcome(cid, "ran", metrics=metrics, stl=dict(stl or {}))


def _saf002_world():
    """The checked shipped items, SAF-002's and SAF-006's cases, passing SAF-002 metrics and STL records (SAF-002's
    STL criteria, issue 15, are judged on monitor records), and the nominal outcomes built from them."""
    checked = check()
    cases = ["paper-5.3-load-path-failure"] + [c for c in checked.by_id["THSA-SAF-006"].verified_by if c != "paper-5.3-load-path-failure"]
    good = {"detected": True, "monitor": "load_path", "detection_time_s": 0.05, "frozen": True, "post_freeze_drift_mm": 0.01,
            "secondary_path_peak_force_N": 30000.0, "secondary_path_held_force_N": 29000.0}
    stl = {c.key: {"status": "pass", "robustness": 1.0} for c in checked.by_id["THSA-SAF-002"].criteria
           if getattr(c, "compiled", None) is not None}
    nominal = {c: _outcome(c, stl, brake_engage_skew_worst_s=0.0008, **good) for c in cases}
    return checked, cases, good, stl, nominal


def test_kills_gaps_and_constant_metrics_on_fake_outcomes():
    checked, cases, good, stl, nominal = _saf002_world()
    late = {c: _outcome(c, stl, brake_engage_skew_worst_s=0.0504, **good) for c in cases}
    m_late, m_none = Mutant("late", "t", "f"), Mutant("none", "t", "f")
    res = kill_matrix(checked, [m_late, m_none], {NOMINAL: nominal, "late": late, "none": dict(nominal)},
                      only={"THSA-SAF-006", "THSA-SAF-002"})
    assert res["requirements"]["THSA-SAF-006"]["killed_by"] == ["late"]
    assert res["requirements"]["THSA-SAF-002"]["killed_by"] == ["late"]  # through its child SAF-006
    assert res["mutants"]["late"]["kills"] == ["THSA-SAF-002", "THSA-SAF-006"] and not res["mutants"]["late"]["gap"]
    assert res["mutants"]["none"]["kills"] == [] and res["mutants"]["none"]["gap"]
    # a metric that never moves, shipped model and mutants alike, is flagged and the requirement cannot fail
    res = kill_matrix(checked, [m_none], {NOMINAL: nominal, "none": dict(nominal)}, only={"THSA-SAF-006"})
    r = res["requirements"]["THSA-SAF-006"]
    assert r["constant_metrics"] == ["brake_engage_skew_worst_s"] and r["verdict"] == "evidence cannot fail"
    assert res["summary"]["exit_status"] == 1


def test_a_parents_own_criteria_need_their_own_kills(tmp_path):
    """Finding 3 of the trust review: SAF-002 killed only through its child SAF-006 still has own criteria no
    mutant fails; they are listed per criterion and the run is not adequate until each is killed or justified."""
    checked, cases, good, stl, nominal = _saf002_world()
    moved = dict(good, detection_time_s=0.06, post_freeze_drift_mm=0.02, secondary_path_peak_force_N=31000.0,
                 secondary_path_held_force_N=29500.0)
    late = {c: _outcome(c, stl, brake_engage_skew_worst_s=0.0504, **moved) for c in cases}  # moves, fails nothing of its own
    blind = {c: _outcome(c, stl, brake_engage_skew_worst_s=0.0008, **dict(good, detected=False)) for c in cases}
    m_late, m_blind = Mutant("late", "t", "f"), Mutant("blind", "t", "f")
    only = {"THSA-SAF-006", "THSA-SAF-002"}
    res = kill_matrix(checked, [m_late], {NOMINAL: nominal, "late": late}, only=only)
    r = res["requirements"]["THSA-SAF-002"]
    assert r["killed_by"] == ["late"] and r["verdict"] == "criterion cannot fail"
    assert r["criteria"]["detected"] == {"killed_by": [], "justification": None, "verdict": "criterion cannot fail"}
    assert "THSA-SAF-002 detected" in res["summary"]["criteria_cannot_fail"] and res["summary"]["exit_status"] == 1
    assert res["requirements"]["THSA-SAF-006"]["criteria"]["brake_engage_skew_worst_s"]["killed_by"] == ["late"]
    # a mutant that fails the criterion kills it; a catalogue justification covers one criterion, not the others
    res = kill_matrix(checked, [m_late, m_blind], {NOMINAL: nominal, "late": late, "blind": blind}, only=only,
                      justified={"THSA-SAF-002 monitor": "because"})
    r = res["requirements"]["THSA-SAF-002"]
    assert r["criteria"]["detected"]["killed_by"] == ["blind"] and r["criteria"]["monitor"]["verdict"] == "justified"
    assert "THSA-SAF-002 detected" not in res["summary"]["criteria_cannot_fail"]
    assert "frozen" in r["criteria_cannot_fail"] and "THSA-SAF-002 frozen" in res["summary"]["criteria_cannot_fail"]


def test_criterion_justifications_are_read_from_the_catalogue(tmp_path):
    from thsa_verify.verification.mutation.catalogue import load_justified

    f = tmp_path / "m.yaml"
    f.write_text("mutants:\n  - {id: a, title: t, fault: f, change: {scale: {gearbox.T_tl: 2}}}\n"
                 "justified_criteria:\n  THSA-PER-002 gain_margin_db: >-\n    no gain error\n    reaches it\n")
    assert load_justified(f) == {"THSA-PER-002 gain_margin_db": "no gain error reaches it"}
    f.write_text("mutants:\n  - {id: a, title: t, fault: f, change: {scale: {gearbox.T_tl: 2}}}\n"
                 "justified_criteria:\n  THSA-PER-002: because\n")
    with pytest.raises(InputError):
        load_justified(f)


def test_verify_mutate_kills_the_brake_skew_requirement_with_the_late_brake(capsys):
    status = cli.main(["mutate", "--only", "THSA-SAF-006", "--mutants", "backup-brake-late", "noback-preload-low",
                       "--json", "--jobs", "2"])
    data = json.loads(capsys.readouterr().out)
    assert data["requirements"]["THSA-SAF-006"]["killed_by"] == ["backup-brake-late"]
    assert data["mutants"]["backup-brake-late"]["kills"] == ["THSA-SAF-006"]
    assert data["mutants"]["noback-preload-low"]["kills"] == []
    # a preload mutant does not touch the brakes: on this selection it is a gap, and the exit status says so
    assert data["mutants"]["noback-preload-low"]["gap"] is (data["mutants"]["noback-preload-low"]["equivalent"] is None)
    assert status == data["summary"]["exit_status"]


def test_the_free_play_requirement_is_killed_by_the_worn_pawls_and_the_gear_backlash(capsys):
    """The two former gaps (issue 11): worn pawls fail the no-back-alone limit, a 3 deg gear backlash the braked one."""
    status = cli.main(["mutate", "--only", "THSA-SAF-013", "--mutants", "pawl-clearance-x3", "gear-backlash-3deg",
                       "--json", "--jobs", "2"])
    data = json.loads(capsys.readouterr().out)
    r = data["requirements"]["THSA-SAF-013"]
    assert r["nominal"] == "pass" and r["killed_by"] == ["gear-backlash-3deg", "pawl-clearance-x3"]
    assert not data["mutants"]["pawl-clearance-x3"]["gap"] and not data["mutants"]["gear-backlash-3deg"]["gap"]
    assert status == data["summary"]["exit_status"] == 0


def test_verify_mutate_bad_input_is_exit_2(capsys):
    assert cli.main(["mutate", "--mutants", "no-such-mutant"]) == 2
    assert "unknown mutant 'no-such-mutant'" in capsys.readouterr().err
