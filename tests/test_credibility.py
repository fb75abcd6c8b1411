"""Issue 11: honest statuses, review stamps over the parameters an item depends on, scope decisions,
calibrated parameters with their provenance."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from thsa_verify.verification.evidence.evaluate import ERROR, INCONCLUSIVE, PASS, FAIL, exploration_status, samples_needed

ROOT = Path(__file__).resolve().parent.parent


def test_exploration_statuses_say_what_is_missing():
    assert exploration_status({"falsified": True, "counterexample": "x.yaml"})[0] == FAIL
    st, why = exploration_status({"falsified": False, "search_examples": 0, "invalid": 40, "budget": 40,
                                  "invalid_reasons": ["motor speed left its physical range"]})
    assert st == ERROR and "all 40 generated scenarios diverged" in why and "motor speed" in why
    st, why = exploration_status({"falsified": False, "search_examples": 12, "invalid": 28, "budget": 40})
    assert st == INCONCLUSIVE and "12 valid examples" in why and "needs at least 20" in why
    assert exploration_status({"falsified": False, "search_examples": 39, "invalid": 1, "budget": 40})[0] == PASS


def test_samples_needed_to_demonstrate_a_target():
    assert samples_needed(1e-3, 0.95) == 2995  # the campaign spec's own comment
    assert samples_needed(0.6, 0.95) == 4
    assert samples_needed(0.1, 0.95, failures=2) > samples_needed(0.1, 0.95)


def test_a_kernel_event_overflow_is_an_error_not_a_verdict(monkeypatch):
    from thsa_verify.model import simulator
    from thsa_verify.verification.evidence import case_run
    from thsa_verify.verification.evidence.cases import load_case
    from thsa_verify.verification.evidence.runner import run_one

    real = simulator.simulate

    def overflowing(*a, **kw):
        res = real(*a, **kw)
        res.summary["overflow"] = 1.0
        return res

    monkeypatch.setattr(simulator, "simulate", overflowing)  # the built-in model under test calls it
    oc = run_one(case_run.run_case, load_case("track-up-tension"))
    assert oc.status == "error" and "event buffer overflowed" in oc.reason


def _item(d: Path, extra: str) -> Path:
    f = d / "THSA-TST-001.yaml"
    f.write_text("id: THSA-TST-001\ntitle: t\ntext: The THSA shall hold.\nrationale: r\ntype: safety\nlevel: system\n"
                 "method: inspection\nsource: s\n" + extra)
    return f


def test_a_review_stamp_covers_the_parameters_the_item_depends_on(tmp_path, monkeypatch):
    from thsa_verify.verification.requirements.fingerprint import review_stamp
    from thsa_verify.verification.requirements.items import load_requirements

    (tmp_path / "req").mkdir()
    _item(tmp_path / "req", "depends_on: [gearbox.T_tl]\n")
    (r,) = load_requirements(tmp_path / "req").requirements
    before = review_stamp(r)
    conf = tmp_path / "conf"
    conf.mkdir()
    text = (ROOT / "model" / "parameters" / "full.yaml").read_text()
    old = "T_tl:     {value: 192.0,"
    assert old in text
    (conf / "full.yaml").write_text(text.replace(old, "T_tl:     {value: 200.0,"))
    monkeypatch.setenv("THSA_VERIFY_CONFIG_DIRS", str(conf))
    assert review_stamp(r) != before  # the limiter re-set: the item is suspect until reviewed
    (conf / "full.yaml").write_text(text)
    assert review_stamp(r) == before


def test_scope_decisions_are_parsed_and_checked(tmp_path):
    from thsa_verify.verification.requirements.items import load_requirements

    (tmp_path / "a").mkdir()
    _item(tmp_path / "a", "scope_decision:\n  counterexample: found.yaml\n  old: o\n  new: n\n  reason: why\n")
    (r,) = load_requirements(tmp_path / "a").requirements
    assert r.scope_decisions == ({"counterexample": "found.yaml", "old": "o", "new": "n", "reason": "why"},)
    (tmp_path / "b").mkdir()
    _item(tmp_path / "b", "scope_decision:\n  - counterexample: found.yaml\n    old: o\n")
    probs = [str(p) for p in load_requirements(tmp_path / "b").problems if p.level == "error"]
    for key in ("new", "reason"):
        assert any(f"field 'scope_decision[0].{key}': missing required field" in p and "THSA-TST-001.yaml" in p for p in probs), probs


def test_the_shipped_narrowed_items_carry_their_scope_decisions():
    from thsa_verify.verification.requirements.items import load_requirements

    reqs = {r.id: r for r in load_requirements(ROOT / "requirements").requirements}
    for rid in ("THSA-PER-001", "THSA-SAF-011"):
        (d,) = reqs[rid].scope_decisions
        assert (ROOT / d["counterexample"]).is_file() and d["old"] != d["new"]


def test_every_fitted_parameter_declares_what_it_was_fitted_against_and_its_uncertainty():
    from thsa_verify.verification.evidence.credibility import calibrated_parameters

    rows = {r["key"]: r for r in calibrated_parameters("full")}
    assert {"gearbox.eta", "noback.clearance", "control.a_cmd", "control.omega_c", "load_path.d_ds"} <= set(rows)
    for r in rows.values():
        assert r["against"] and r["method"] and r["uncertainty"], r["key"]
    import yaml

    raw = yaml.safe_load((ROOT / "model" / "parameters" / "full.yaml").read_text())["parameters"]
    said = {f"{g}.{k}" for g, entries in raw.items() for k, spec in entries.items() if "calibrated" in spec["source"]}
    assert said <= set(rows)  # none says "calibrated" in its prose only


def test_a_readback_is_labelled_as_such_and_the_label_is_reviewed(tmp_path):
    # THSA-PER-003's model run reads its stand-in back (c_eq = 2 d_ds): the item says so in model_evidence, which
    # the review stamp covers, results.json carries and a kind outside the list is an error at its line.
    from thsa_verify.verification.requirements.fingerprint import review_stamp
    from thsa_verify.verification.requirements.items import load_requirements

    reqs = {r.id: r for r in load_requirements(ROOT / "requirements").requirements}
    assert reqs["THSA-PER-003"].model_evidence["kind"] == "readback"
    assert "c_eq = 2 load_path.d_ds" in reqs["THSA-PER-003"].model_evidence["reason"]
    assert all(r.model_evidence is None for rid, r in reqs.items() if rid != "THSA-PER-003")
    (tmp_path / "a").mkdir()
    _item(tmp_path / "a", "model_evidence: {kind: readback, reason: the run reads the stand-in back}\n")
    (r,) = load_requirements(tmp_path / "a").requirements
    stamped = review_stamp(r)
    _item(tmp_path / "a", "")
    (plain,) = load_requirements(tmp_path / "a").requirements
    assert review_stamp(plain) != stamped
    (tmp_path / "b").mkdir()
    _item(tmp_path / "b", "model_evidence: {kind: guess, reason: r}\n")
    probs = [str(p) for p in load_requirements(tmp_path / "b").problems if p.level == "error"]
    assert any("model_evidence.kind" in p and "readback" in p for p in probs), probs


def test_per_003s_text_states_the_pair_the_criterion_judges():
    import yaml

    item = yaml.safe_load((ROOT / "requirements" / "THSA-PER-003.yaml").read_text())
    (crit,) = item["criteria"]
    assert crit["metric"] == "load_path_damping_Ns_m" and "6.0e4 N*s/m" in item["text"] and crit["threshold"] == 6.0e4
    assert "each" not in item["text"].lower()   # the per-stack figure is the stack's component allocation (rationale)


def test_a_case_field_fitted_to_a_table_is_listed_with_the_fitted_parameters():
    """Trust review finding 5: the 5.1 load generator's lag (0.75 s) is fitted to Table 3's t_bf,l."""
    from thsa_verify.verification.evidence.credibility import credibility

    rows = {r["key"]: r for r in credibility()["calibrated"]}
    row = rows["paper-5.1-triangular-load: load.delay_s"]
    assert row["value"] == 0.75 and "t_bf,l" in row["against"] and row["method"] and row["uncertainty"]


def test_a_stale_cross_table_is_suspect_in_the_results(tmp_path, monkeypatch):
    """A cross-prediction table computed on another configuration is not this model's out-of-sample evidence:
    results.json's credibility and summary count it as suspect (and the shipped table is current)."""
    import json

    from thsa_verify.verification.evidence import credibility as cred

    assert cred.credibility()["suspect"] is False, "regenerate: python tools/calibrate.py --cross --write"
    data = json.loads(cred.CROSS_FILE.read_text())
    data["config_fingerprint"] = "0" * 16
    stale = tmp_path / "cross.json"
    stale.write_text(json.dumps(data))
    monkeypatch.setattr(cred, "CROSS_FILE", stale)
    c = cred.credibility()
    assert c["suspect"] and "stale" in c["suspect_reasons"][0]
    from thsa_verify.verification.evidence.evaluate import Evaluation
    from thsa_verify.verification.evidence.runner import results_dict
    from thsa_verify.verification.requirements.integrity import check

    out = results_dict(Evaluation([], {}), check())
    assert out["credibility"]["suspect"] and out["summary"]["suspect"] == 1
    assert "stale" in out["summary"]["suspect_reasons"][0]
