"""Criteria -> verdicts with margins, roll-up over parents, justification (fake evidence)."""
from __future__ import annotations

import math

import pytest
from test_requirements_support import crit, fake_case, write_item

from thsa_verify.verification.evidence.evaluate import CaseOutcome, evaluate, judge
from thsa_verify.verification.requirements.integrity import check
from thsa_verify.verification.requirements.items import Criterion
from thsa_verify.verification.evidence.runner import outcome_from_run, run_cases, run_requirements
from test_requirements_support import fake_evidence

from thsa_verify.verification.cli.requirements import restamp_text
from thsa_verify.verification.requirements.fingerprint import review_stamp
from thsa_verify.verification.requirements.items import load_requirements


def c(metric, op, threshold, unit="", scale=None):
    return Criterion(metric, op, threshold, unit, (), scale)


def test_upper_bound_margin_is_threshold_minus_value_normalised_by_threshold():
    assert judge(c("max_hold_drift_um", "<=", 10.0, "um"), 2.5) == ("pass", 7.5, 0.75, "")
    status, m, n, why = judge(c("max_hold_drift_um", "<=", 10.0, "um"), 12.0)
    assert (status, m, n) == ("fail", -2.0, -0.2) and "max_hold_drift_um = 12 um, required <= 10" in why


def test_lower_bound_margin_and_declared_scale():
    assert judge(c("phase_margin_deg", ">=", 45.0, "deg"), 60.0)[:3] == ("pass", 15.0, 15.0 / 45.0)
    assert judge(c("false_alarms", "<", 1), 0)[:3] == ("pass", 1.0, 1.0)
    assert judge(c("false_alarms", "<", 1), 1)[0] == "fail"  # strict: equal is not satisfied
    assert judge(c("torque_limiter_slip_deg", ">", 0.0, "deg", scale=2.0), 3.0)[:3] == ("pass", 3.0, 1.5)


def test_bool_and_string_criteria_score_plus_or_minus_one():
    assert judge(c("detected", "==", True), True)[:3] == ("pass", 1.0, 1.0)
    assert judge(c("detected", "==", True), False)[:3] == ("fail", -1.0, -1.0)
    assert judge(c("monitor", "==", "jam"), "load_path")[:3] == ("fail", -1.0, -1.0)
    assert judge(c("monitor", "!=", "none"), "jam")[0] == "pass"


def test_missing_event_fails_with_a_reason():
    status, m, n, why = judge(c("detection_time_s", "<=", 0.2, "s"), None)
    assert (status, m, n) == ("fail", None, -1.0) and "did not occur" in why
    assert judge(c("detection_time_s", "<=", 0.2, "s"), float("nan"))[0] == "fail"


def test_infinite_gain_margin_passes():
    status, m, n, _ = judge(c("gain_margin_db", ">=", 6.0, "dB"), math.inf)
    assert status == "pass" and n == math.inf


def tree(d, child_metrics, *, justify_child=None, extra_parent=False, review=True):
    write_item(d, "THSA-SAF-001")
    write_item(d, "THSA-SAF-002")
    write_item(d, "THSA-SAF-011", parents=["THSA-SAF-001"] + (["THSA-SAF-002"] if extra_parent else []),
               criteria=[crit("detection_time_s", "<=", 0.2, "s"), crit("detected", "==", True, "")],
               verified_by=["jam-a", "jam-b"], justification=justify_child)
    write_item(d, "THSA-SAF-012", parents=["THSA-SAF-001"], criteria=[crit("detected", "==", True, "")], verified_by=["ijam"])
    write_item(d, "THSA-SAF-021", parents=["THSA-SAF-002"], criteria=[crit("detected", "==", True, "")], verified_by=["lpf"])
    ids = ["THSA-SAF-011"]
    cases = {cid: fake_case(cid, ids, m) for cid, m in child_metrics.items()}
    cases["ijam"] = fake_case("ijam", ["THSA-SAF-012"], {"detected": True})
    cases["lpf"] = fake_case("lpf", ["THSA-SAF-021"], {"detected": True})
    if review:
        for r in load_requirements(d).requirements:
            r.path.write_text(restamp_text(r.path.read_text(), review_stamp(r)))
    checked = check(d, cases=cases)
    assert not checked.errors, [str(p) for p in checked.errors]
    return run_requirements(checked, evidence=fake_evidence, jobs=1)


def test_parent_passes_only_when_all_children_pass_and_takes_their_smallest_margin(tmp_path):
    ev = tree(tmp_path, {"jam-a": {"detected": True, "detection_time_s": 0.05}, "jam-b": {"detected": True, "detection_time_s": 0.15}})
    v = ev.by_id
    assert v["THSA-SAF-011"].status == "pass" and v["THSA-SAF-011"].margin == pytest.approx(0.25)
    assert v["THSA-SAF-001"].status == "pass" and v["THSA-SAF-001"].margin == pytest.approx(0.25)
    assert v["THSA-SAF-011"].cell("jam-a") == ("pass", pytest.approx(0.75))


def test_a_failing_child_fails_every_parent(tmp_path):
    ev = tree(tmp_path, {"jam-a": {"detected": True, "detection_time_s": 0.05}, "jam-b": {"detected": True, "detection_time_s": 0.3}},
              extra_parent=True)
    v = ev.by_id
    assert v["THSA-SAF-011"].status == "fail" and v["THSA-SAF-011"].margin == pytest.approx(-0.5)
    assert v["THSA-SAF-001"].status == "fail" and v["THSA-SAF-002"].status == "fail"
    assert "child THSA-SAF-011 fail" in v["THSA-SAF-001"].reason
    assert v["THSA-SAF-012"].status == "pass" and v["THSA-SAF-021"].status == "pass"
    assert ev.exit_status() == 1


def test_missing_metric_is_an_error_with_the_reason_and_the_parent_is_not_a_pass(tmp_path):
    ev = tree(tmp_path, {"jam-a": {"detected": True}, "jam-b": {"detected": True, "detection_time_s": 0.1}})
    v = ev.by_id
    assert v["THSA-SAF-011"].status == "error" and v["THSA-SAF-011"].margin is not None  # jam-b's margin still counts
    assert "does not report metric 'detection_time_s'" in v["THSA-SAF-011"].reason
    assert v["THSA-SAF-001"].status == "error" and ev.exit_status() == 4


def test_evidence_not_built_yet_gives_not_run_never_pass(tmp_path):
    write_item(tmp_path, "THSA-SAF-002", criteria=[crit("detected", "==", True, "")], verified_by=["lpf"])
    cases = {"lpf": fake_case("lpf", ["THSA-SAF-002"], {"detected": True}, not_implemented=True)}
    ev = run_requirements(check(tmp_path, cases=cases), evidence=fake_evidence, jobs=1)
    (v,) = ev.requirements
    assert v.status == "not-run" and "fault injection is not built yet" in v.reason and v.margin is None
    assert ev.exit_status() == 3  # nothing failed, but the evidence is missing: not a pass


def test_justified_item_shows_justified_never_passed_and_its_parent_too(tmp_path):
    ev = tree(tmp_path, {"jam-a": {"detected": True, "detection_time_s": 0.5}, "jam-b": {"detected": True, "detection_time_s": 0.1}},
              justify_child={"reason": "jam-a stop stiffness is unrepresentative", "approved_by": "CVE"})
    v = ev.by_id
    assert v["THSA-SAF-011"].status == "justified" and v["THSA-SAF-011"].evidence_status == "fail"
    assert v["THSA-SAF-001"].status == "justified"
    assert ev.summary()["passed"] == 3 and ev.summary()["justified"] == 2 and ev.exit_status() == 0


def test_an_unreviewed_justification_is_not_applied(tmp_path):
    ev = tree(tmp_path, {"jam-a": {"detected": True, "detection_time_s": 0.5}, "jam-b": {"detected": True, "detection_time_s": 0.1}},
              justify_child={"reason": "waiver nobody reviewed", "approved_by": "CVE"}, review=False)
    v = ev.by_id["THSA-SAF-011"]
    assert v.status == "fail" and v.suspect and "justification not applied" in v.reason


def test_only_runs_the_selected_requirements_and_their_children(tmp_path):
    write_item(tmp_path, "THSA-SAF-001")
    write_item(tmp_path, "THSA-SAF-011", parents=["THSA-SAF-001"], criteria=[crit("detected", "==", True, "")], verified_by=["jam"])
    write_item(tmp_path, "THSA-SAF-003", criteria=[crit()], verified_by=["hold"])
    cases = {"jam": fake_case("jam", ["THSA-SAF-011"], {"detected": True}),
             "hold": fake_case("hold", ["THSA-SAF-003"], {"max_hold_drift_um": 0.1})}
    ev = run_requirements(check(tmp_path, cases=cases), evidence=fake_evidence, jobs=1, only=["THSA-SAF-001"])
    assert [v.id for v in ev.requirements] == ["THSA-SAF-001", "THSA-SAF-011"] and list(ev.outcomes) == ["jam"]


def test_exploration_hook_can_fail_a_requirement(tmp_path):
    write_item(tmp_path, "THSA-SAF-003", criteria=[crit()], verified_by=["hold"])
    cases = {"hold": fake_case("hold", ["THSA-SAF-003"], {"max_hold_drift_um": 0.1})}

    def explore(reqs, cases):
        return {r.id: {"falsified": True, "worst_margin": -0.3, "counterexample": "found/x.yaml"} for r in reqs}

    (v,) = run_requirements(check(tmp_path, cases=cases), evidence=fake_evidence, jobs=1, explore=explore).requirements
    assert v.status == "fail" and v.margin == pytest.approx(-0.3) and "found/x.yaml" in v.reason


def test_outcome_keeps_metrics_coverage_facts_and_a_decimated_series():
    case = fake_case("x", ["R"], {"E_vmax_pct": 3.0}, series=True, quadrants={"up-tension": 0.5},
                     noback_modes=[["up-tension", "lower", "freewheeling"]], faults=[{"kind": "external_jam", "time_s": 1.0, "phase": "up-tension"}])
    oc = outcome_from_run(case, fake_evidence(case))
    assert oc.metrics == {"E_vmax_pct": 3.0} and oc.noback_modes == [["up-tension", "lower", "freewheeling"]]
    assert set(oc.series) == {"speed_cmd_mm_s", "trim_speed_mm_s", "load_force_N", "motor_current_A",
                              "tracking_error_mm_s"}  # command - trim speed: what E_vmax is taken of, for its plot
    assert sum(oc.bands.values()) == pytest.approx(1.0, abs=0.01)
    assert set(k.split("|")[0] for k in oc.bands) == {"up-tension", "up-compression", "down-tension", "down-compression"}


def test_parallel_and_serial_runs_give_the_same_outcomes():
    cases = [fake_case(f"c{i}", ["R"], {"E_vmax_pct": float(i)}) for i in range(5)]
    serial = run_cases(cases, fake_evidence, jobs=1)
    parallel = run_cases(cases, fake_evidence, jobs=2)
    strip = lambda d: {k: (v.metrics, v.status) for k, v in d.items()}  # noqa: E731
    assert list(serial) == list(parallel) == sorted(serial) and strip(serial) == strip(parallel)


def test_case_outcome_is_picklable():
    import pickle

    oc = CaseOutcome("a", "ran", metrics={"x": 1.0}, series={"t": ([0.0], [1.0])})
    assert pickle.loads(pickle.dumps(oc)) == oc
