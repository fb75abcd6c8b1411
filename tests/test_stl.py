"""STL criteria (issue 15): parsing and checks, patterns, RTAMT monitoring, verdicts, the shipped items."""
from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from thsa_verify.model.result import SimResult
from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.evidence.evaluate import FAIL, PASS, CaseOutcome, evaluate
from thsa_verify.verification.requirements.integrity import check
from thsa_verify.verification.requirements.items import load_requirements
from thsa_verify.verification.stl.criterion import parse_stl_criterion
from thsa_verify.verification.stl.hooks import judge_stl
from thsa_verify.verification.stl.monitor import monitor
from thsa_verify.verification.stl.patterns import compile_pattern

ROOT = Path(__file__).resolve().parents[1]
DT = 1e-3


def stl(raw, index=0):
    c, probs = parse_stl_criterion(raw, index, 7, "R.yaml", "R")
    assert not probs, probs
    return c


def fake(duration=5.0, fault=3.0, brakes=(3.2, 3.2), x=None, detected=None, drive=True, hold=None, rvdt=None, lead=0.012):
    """A SimResult with the channels the derived signals read: a fault, the two brakes, a position, the RVDT."""
    t = np.round(np.arange(int(round(duration / DT)) + 1) * DT, 9)
    b = np.zeros_like(t) + sum((t >= tb).astype(float) for tb in brakes if tb is not None)
    ch = {"t": t, "brake_engaged": b, "nut_position_mm": np.zeros_like(t) if x is None else x(t),
          "frozen": (b >= 2).astype(float), "speed_cmd_mm_s": np.zeros_like(t), "trim_speed_mm_s": np.zeros_like(t),
          "rvdt_speed_rpm": np.zeros_like(t) if rvdt is None else rvdt(t)}
    events = [(float(detected), "detected", 1.0)] if detected is not None else []
    events += [(tb, f"brake{i + 1}", 1.0) for i, tb in enumerate(brakes) if tb is not None]
    res = SimResult(t=t, channels=ch, events=events, summary={}, sim_time_s=duration, wall_s=0.0, dt=2e-5,
                    config_name="fake", config_fingerprint="", faults=[] if fault is None else [{"kind": "external_jam", "time_s": fault}],
                    screw_lead_m=lead)
    case = SimpleNamespace(id="fake", raw={"hold_window_s": hold} if hold else {}, amplitude_mm_s=15.0,
                           scenario=SimpleNamespace(drive=drive), duration_s=duration)
    return res, case


FROZEN = {"pattern": "response", "trigger": "rise(fault_active)", "response": "brakes_both", "within_s": 0.4}


# ---------------------------------------------------------------- parsing and checks
def test_pattern_compiles_to_the_stl_it_reads_as():
    assert compile_pattern("response", {"trigger": "rise(a)", "response": "b", "within_s": 0.4, "hold_s": 1}) == \
        "always((rise(a)) implies eventually[0:0.4](always[0:1.0](b)))"
    assert compile_pattern("precedence", {"trigger": "f", "event": "m"}) == "always((m) implies (once(f)))"
    assert compile_pattern("absence", {"trigger": "f", "event": "m", "within_s": 2}) == "always((f) implies always[0:2.0](not(m)))"
    c = stl({"pattern": "settling", "trigger": "cruising", "signal": "speed_error_pct", "band": 2.0, "within_s": 0.3})
    assert c.compiled.horizon_s == 0.0  # the settling pattern looks back only: never inconclusive at the end


@pytest.mark.parametrize("raw, code, field, text", [
    ({"stl": "always(fault_active implies eventually[0:0.4 brakes_both)"}, "stl-syntax", "criteria[0].stl", "syntax error"),
    ({"stl": "always(fault_activ implies brakes_both)"}, "unknown-signal", "criteria[0].stl", "did you mean 'fault_active'"),
    ({"stl": "always(abs(freeze_drift_mm) <= hold_drift_um)"}, "unit-mismatch", "criteria[0].stl", "different units"),
    ({"stl": "always(abs(d) <= 0.1)", "signals": {"d": {"channel": "freeze_drift_mm", "unit": "um"}}},
     "unit-mismatch", "criteria[0].signals.d", "'mm'"),
    ({"stl": "always(d <= 1)", "signals": {"d": "no_such_channel"}}, "unknown-signal", "criteria[0].signals.d", "not a signal"),
    ({"stl": "always(hold_drift_um >= 0)"}, "stl-scale", "criteria[0].stl", "declare a scale"),
    ({"pattern": "response", "trigger": "rise(fault_active)", "response": "brakes_both"}, "stl-pattern", "criteria[0].within_s", "needs"),
    ({"pattern": "respons", "trigger": "a"}, "stl-pattern", "criteria[0].pattern", "did you mean 'response'"),
])
def test_bad_criteria_name_the_field_and_the_problem(raw, code, field, text):
    c, probs = parse_stl_criterion(raw, 0, 7, "R.yaml", "R")
    assert c is None and len(probs) == 1
    p = probs[0]
    assert (p.code, p.field, p.path, p.line) == (code, field, "R.yaml", 7) and text in p.message


def test_verify_check_reports_a_bad_formula_with_file_line_field_and_exits_2(tmp_path, capsys):
    reqs = tmp_path / "requirements"
    shutil.copytree(ROOT / "requirements", reqs)
    shutil.copytree(ROOT / "verification" / "cases", tmp_path / "cases")
    f = reqs / "THSA-SAF-001.yaml"
    text = f.read_text().replace("eventually[0:0.45](always(", "eventually[0:0.45(always(")
    f.write_text(text)
    line = [i for i, ln in enumerate(text.splitlines(), 1) if ln.strip() == "stl: >-"][1]  # fail-frozen-after-jam
    assert cli.main(["check", "--requirements", str(reqs), "--cases", str(tmp_path / "cases")]) == 2
    err = capsys.readouterr().err
    errors = [ln for ln in err.splitlines() if ": error:" in ln]
    assert len(errors) == 1, err
    assert f"THSA-SAF-001.yaml:{line}: error: field 'criteria[1].stl': STL syntax error" in errors[0]
    assert "Traceback" not in err


def test_a_horizon_longer_than_a_case_is_flagged_by_check(tmp_path):
    reqs = tmp_path / "requirements"
    shutil.copytree(ROOT / "requirements", reqs)
    f = reqs / "THSA-SAF-001.yaml"
    f.write_text(f.read_text().replace("eventually[0:0.45](always(", "eventually[0:0.45](always[0:5](", 1))
    checked = check(reqs)
    warns = [p for p in checked.problems if p.code == "stl-horizon"]
    assert warns and all("5.45 s" in p.message for p in warns)
    flagged = {p.message.split("case '")[1].split("'")[0] for p in warns}
    assert flagged == {"jam-up-tension", "jam-down-tension", "jam-up-compression", "jam-down-compression"}  # 5 s; the 6 s cases fit


# ---------------------------------------------------------------- monitoring
def test_response_in_time_passes_and_late_fails_with_the_time_and_the_failing_sub_formula():
    c = stl(FROZEN)
    res, case = fake(brakes=(3.2, 3.3))
    ok = monitor(c, res, case)
    assert ok.status == PASS and ok.robustness == 1.0
    res, case = fake(brakes=(3.2, 3.5))  # the second brake 0.1 s past the 0.4 s bound
    bad = monitor(c, res, case)
    assert bad.status == FAIL and bad.robustness == -1.0 and bad.t_worst == pytest.approx(3.0)
    assert bad.explanation[-1]["formula"] == "brakes_both" and bad.explanation[-1]["t"] == pytest.approx(3.4)
    assert "failing sub-formula `brakes_both` at t = 3.4000 s" in bad.reason


def test_robustness_is_normalised_by_the_scale_like_a_threshold_margin():
    c = stl({"stl": "always(rise(fault_active) implies eventually[0:0.4](always(brakes_both and abs(d) <= 0.1)))",
             "signals": {"d": {"channel": "freeze_drift_mm", "unit": "mm", "scale": 0.1}}})
    res, case = fake(brakes=(3.2, 3.2), x=lambda t: np.where(t > 3.5, 0.03 * (t - 3.5), 0.0))  # creeps 0.045 mm
    o = monitor(c, res, case)
    assert o.status == PASS and o.robustness == pytest.approx((0.1 - 0.045) / 0.1, abs=1e-6)
    res, case = fake(brakes=(3.2, 3.2), x=lambda t: np.where(t > 3.5, 0.1 * (t - 3.5), 0.0))    # 0.15 mm: too far
    o = monitor(c, res, case)
    assert o.status == FAIL and o.robustness == pytest.approx(-0.5, abs=1e-6)
    assert o.explanation[-1]["formula"] == "abs(d) <= 0.1" and o.explanation[-1]["t"] == pytest.approx(5.0)


def test_a_horizon_past_the_trace_end_is_inconclusive_not_a_pass():
    c = stl({**FROZEN, "hold_s": 1.0})
    res, case = fake(duration=5.0, fault=4.5, brakes=(4.6, 4.6))  # the 1 s hold cannot be seen to its end
    o = monitor(c, res, case)
    assert o.status == "inconclusive" and "runs past the end" in o.reason
    assert judge_stl(c, o.record())[0] == "inconclusive"
    res, case = fake(duration=1.0, fault=0.5, brakes=(0.6, 0.6))
    c = stl({"stl": "always[0:2](brakes_both or not fault_active)"})
    o = monitor(c, res, case)
    assert o.status == "inconclusive" and "exceeds" in o.reason


TRAVEL = {"stl": "always(rise(jam) implies ((travel <= 5.5) until (always(brakes_both and abs(drift) <= 0.1))))",
          "signals": {"jam": "fault_active", "travel": {"channel": "fault_travel_mm", "unit": "mm", "scale": 5.5},
                      "drift": {"channel": "freeze_drift_mm", "unit": "mm", "scale": 0.1}}}


def walk(t):
    """The RVDT of a screw turning at 75 r/min (15 mm/s of nut-equivalent travel at the 12 mm lead) from 3 s on."""
    return np.where(t >= 3.0, -75.0, 300.0)  # before the fault it turns too (the trim): not counted


def test_fault_travel_is_the_screw_travel_since_the_fault_from_the_rvdt_and_the_lead():
    from thsa_verify.verification.stl.signals import compute

    res, case = fake(rvdt=walk)
    x = compute("fault_travel_mm", res, case)
    assert x[res.t < 3.0 - 1e-9].max() == 0.0
    assert x[np.searchsorted(res.t, 3.2)] == pytest.approx(15.0 * 0.2, abs=0.016)   # within one 1 ms sample at 15 mm/s
    res, case = fake(rvdt=walk, lead=0.006)
    assert compute("fault_travel_mm", res, case)[-1] == pytest.approx(7.5 * 2.0, abs=0.01)  # half the lead, half the travel


def test_the_travel_deadline_gives_the_travel_margin_and_names_the_travel_when_the_brakes_come_too_late():
    c = stl(TRAVEL)
    ok = monitor(c, *fake(rvdt=walk, brakes=(3.2, 3.2)))  # both brakes after 3.0 mm of travel
    assert ok.status == PASS and ok.robustness == pytest.approx((5.5 - 3.0) / 5.5, abs=0.005)
    late = monitor(c, *fake(rvdt=walk, brakes=(3.2, 3.5)))  # the second after 7.5 mm: past 5.5 mm at t = 3.366 s
    assert late.status == FAIL and late.robustness == pytest.approx((5.5 - 7.5) / 5.5, abs=0.005)
    assert late.t_worst == pytest.approx(3.0) and late.explanation[-1]["formula"] == "travel <= 5.5"
    assert late.explanation[-1]["t"] == pytest.approx(3.5, abs=2e-3)   # the worst travel before both brakes held
    assert "before `always(brakes_both and (abs(drift) <= 0.1))` held at t = 3.5000 s" in late.reason
    never = monitor(c, *fake(rvdt=lambda t: np.zeros_like(t), brakes=(3.2, None)))   # no travel, one brake only
    assert never.status == FAIL and never.explanation[-1]["formula"] == "brakes_both"   # strong until: B must come
    assert "never held" in never.reason


def test_a_model_that_gives_no_screw_lead_cannot_give_the_travel_signal():
    from thsa_verify.verification.stl.hooks import monitor_run

    c = stl(TRAVEL)
    res, case = fake(rvdt=walk, lead=None)
    rec = monitor_run([c], case, SimpleNamespace(result=res))[c.key]
    assert rec["status"] == "not-applicable" and "screw_lead_m" in rec["reason"]


def test_precedence_catches_a_monitor_that_fires_before_the_failure():
    c = stl({"pattern": "precedence", "trigger": "fault_active", "event": "monitor_fired"})
    assert monitor(c, *fake(detected=3.05)).status == PASS
    early = monitor(c, *fake(detected=1.25))
    assert early.status == FAIL and early.t_worst == pytest.approx(1.25)


def test_hold_invariance_uses_the_case_hold_window():
    c = stl({"pattern": "invariance", "assume": "drive_off and brakes_released and hold_window",
             "condition": "abs(hold_drift_um) <= 10"})
    creep = lambda t: -0.004 * t  # noqa: E731  4 um/s: 16 um over the 4 s window
    o = monitor(c, *fake(fault=None, brakes=(None, None), x=creep, drive=False, hold=[1.0, 5.0]))
    assert o.status == FAIL and o.t_worst == pytest.approx(5.0) and o.robustness == pytest.approx(-0.6, abs=1e-6)
    driven = monitor(c, *fake(fault=None, brakes=(None, None), x=creep, drive=True, hold=[1.0, 5.0]))
    assert driven.status == "inconclusive" and "vacuous" in driven.reason   # never held: nothing was checked


def test_an_implication_whose_trigger_never_comes_is_inconclusive_not_a_pass():
    """A jam case in which the jam never came (its fault removed) checked nothing: robustness +1 would be a
    pass on no evidence. Same formula, same trace with the jam: a real pass."""
    c = stl(FROZEN)
    assert monitor(c, *fake(fault=3.0, brakes=(3.2, 3.3))).status == PASS
    o = monitor(c, *fake(fault=None, brakes=(None, None)))
    assert o.status == "inconclusive" and "`rise(fault_active)` never held" in o.reason
    assert judge_stl(c, o.record())[0] == "inconclusive"
    plain = stl({"stl": "always(abs(freeze_drift_mm) <= 0.1)"})    # no antecedent: an invariant is never vacuous
    assert monitor(plain, *fake(fault=None, brakes=(None, None))).status == PASS


def test_hold_drift_margin_equals_the_scalar_one_when_the_window_ends_on_an_inexact_sample_time():
    """The kernel's log times are sums of float steps (a 3 s case ends at t = 3.0000000000000004): the
    last sample of a window ending at 3.0 belongs to it in the STL signal and in the scalar
    max_hold_drift_um alike (the scalar once dropped it: 4e-4 of margin on a drifting hold)."""
    from thsa_verify.verification.evidence.metrics import in_window

    c = stl({"pattern": "invariance", "assume": "drive_off and brakes_released and hold_window",
             "condition": "abs(hold_drift_um) <= 10"})
    res, case = fake(duration=3.0, fault=None, brakes=(None, None), x=lambda t: -0.004 * t, drive=False, hold=[0.53, 3.0])
    res.t[-1] = 3.0000000000000004
    w = in_window(res.t, 0.53, 3.0)
    x = res["nut_position_mm"][w]
    scalar = (10.0 - float(np.max(np.abs(x - x[0]))) * 1e3) / 10.0
    assert w[-1] and monitor(c, res, case).robustness == pytest.approx(scalar, abs=1e-9)
    assert scalar == pytest.approx((10.0 - 4.0 * 2.47) / 10.0, abs=1e-9)

def test_evaluate_turns_a_record_into_a_verdict_with_its_margin(tmp_path):
    checked = check()
    req = checked.by_id["THSA-SAF-003"]
    c = next(c for c in req.criteria if c.metric == "stl:no-back-holds")
    res, case = fake(fault=None, brakes=(None, None), x=lambda t: -0.004 * t, drive=False, hold=[1.0, 5.0])
    rec = monitor(c, res, case).record()
    outcomes = {cid: CaseOutcome(cid, "ran", metrics={"max_hold_drift_um": 16.0}, stl={c.key: rec}) for cid in req.verified_by}
    v = evaluate(checked, outcomes, only={"THSA-SAF-003"}).by_id["THSA-SAF-003"]
    stl_vs = [x for x in v.criteria if x.criterion is c]
    assert [x.status for x in stl_vs] == [FAIL, FAIL] and stl_vs[0].normalised == pytest.approx(-0.6, abs=1e-6)
    assert stl_vs[0].stl["t_worst"] == pytest.approx(5.0) and "t = 5.0000 s" in stl_vs[0].reason
    assert v.status == FAIL


# ---------------------------------------------------------------- the shipped items on the model
def test_shipped_stl_criteria_green_on_the_model_and_red_on_a_late_brake():
    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.evidence.cases import load_cases
    from thsa_verify.verification.stl.hooks import monitor_run

    reqs = {r.id: r for r in load_requirements().requirements}
    for rid in ("THSA-SAF-001", "THSA-SAF-002", "THSA-SAF-003", "THSA-PER-001"):
        assert any(getattr(c, "compiled", None) for c in reqs[rid].criteria), rid
    cases = load_cases()
    crit = next(c for c in reqs["THSA-SAF-001"].criteria if c.metric == "stl:fail-frozen-after-jam")
    case = cases["jam-up-tension"]
    good = monitor_run([crit], case, run_case(case))[crit.key]
    assert good["status"] == PASS and good["robustness"] > 0.9
    late = monitor_run([crit], case, run_case(case, sets=["brake.t_engage_backup=0.5"]))[crit.key]
    assert late["status"] == FAIL and late["t_worst"] == pytest.approx(3.0, abs=1e-3)
    assert "brakes_both" in late["explanation"][-1]["formula"] and late["explanation"][-1]["t"] == pytest.approx(3.45, abs=2e-3)


def test_saf001_counterexample_broke_only_the_old_deadline_and_passes_the_travel_bound_of_saf011():
    """The scope decision of THSA-SAF-001: a jam at -10 mm/s against +20 kN is detected after 0.437 s, within
    SAF-011's 5.5 mm of travel; the old 0.45 s deadline at every speed failed on it, the travel bound passes it
    with the travel margin, and the travel signal at the detection is the scalar detection_travel_mm."""
    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.evidence.cases import load_cases
    from thsa_verify.verification.stl.signals import compute

    req = check().by_id["THSA-SAF-001"]
    by = {c.name: c for c in req.criteria if getattr(c, "compiled", None) is not None}
    case = load_cases()["found-thsa-saf-001-91bd4005"]
    assert "found-thsa-saf-001-91bd4005" not in by["fail-frozen-after-jam"].cases   # judged on the travel bound only
    run = run_case(case)
    travel = monitor(by["fail-frozen-within-travel"], run.result, case)
    # 4.32 mm when the scope was decided (limiter 185 N*m); 4.40 mm with the 192 N*m of THSA-SAF-004's third round
    assert travel.status == PASS and travel.robustness == pytest.approx((5.5 - 4.40) / 5.5, abs=0.01)
    old = monitor(by["fail-frozen-after-jam"], run.result, case)   # the former deadline, applied at 10 mm/s
    assert old.status == FAIL and old.explanation[-1]["formula"] == "brakes_both"
    assert old.explanation[-1]["t"] == pytest.approx(2.55, abs=2e-3)
    x = compute("fault_travel_mm", run.result, case)
    k = int(np.searchsorted(run.result.t, 2.1 + run.metrics["detection_time_s"] - 1e-9))
    assert x[k] == pytest.approx(run.metrics["detection_travel_mm"], abs=0.02) and x[k] < 5.5


def test_verify_run_on_a_late_brake_turns_the_stl_verdict_red_with_the_time_in_the_report(tmp_path):
    import functools
    import json

    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.evidence.runner import run_requirements, write_artifacts

    checked = check()
    late = functools.partial(run_case, sets=("brake.t_engage_backup=0.5",))
    ev = run_requirements(checked, evidence=late, jobs=1, only=["THSA-SAF-001"])
    results = write_artifacts(tmp_path, ev, checked, generated_at="fixed")
    saf1 = next(r for r in results["requirements"] if r["id"] == "THSA-SAF-001")
    rows = [c for c in saf1["criteria"] if c["metric"] == "stl:fail-frozen-after-jam"]
    assert len(rows) == 5 and {c["status"] for c in rows} == {FAIL}   # the 15 mm/s cases it is judged on
    # The travel bound passes: the screw has stopped turning when the late brake engages (THSA-SAF-001's scope decision).
    travel = [c for c in saf1["criteria"] if c["metric"] == "stl:fail-frozen-within-travel"]
    assert len(travel) == 7 and {c["status"] for c in travel} == {PASS}
    # ... and the bound from the jam monitor's decision catches it on every case, the slow-trim counterexample too.
    after = {c["case"]: c for c in saf1["criteria"] if c["metric"] == "stl:fail-frozen-after-detection"}
    assert len(after) == 7 and {c["status"] for c in after.values()} == {FAIL}
    # the jam monitor's decision: 2.538 s with the 185 N*m limiter, 2.546 s with 192 N*m (THSA-SAF-004, third round)
    assert after["found-thsa-saf-001-91bd4005"]["stl"]["t_worst"] == pytest.approx(2.546, abs=2e-3)
    jam = next(c for c in rows if c["case"] == "jam-up-tension")
    assert jam["stl"]["t_worst"] == pytest.approx(3.0, abs=1e-3) and jam["normalised_margin"] == -1.0
    assert len(jam["stl"]["series"]["t"]) <= 300 and min(jam["stl"]["series"]["robustness"]) == -1.0
    html = (tmp_path / "traceability.html").read_text()
    assert "Temporal criteria (STL" in html and "worst at t = 3.0000 s" in html and "failing sub-formula" in html
    assert json.loads((tmp_path / "results.json").read_text())["summary"]["failed"] >= 1


def test_both_brakes_late_pass_the_skew_and_the_15_mm_s_bound_but_not_the_bound_from_detection(tmp_path):
    """Both POBs 50 ms slower than their 20 ms: no skew (THSA-SAF-006 passes), and at 15 mm/s the jam is
    detected early enough for the 0.45 s bound, so only the 50 ms from the monitor's decision can see it."""
    import functools

    from thsa_verify.verification.evidence.case_run import run_case
    from thsa_verify.verification.evidence.runner import run_requirements, write_artifacts

    checked = check()
    slow = functools.partial(run_case, sets=("brake.t_engage=0.07", "brake.t_engage_backup=0.07"))
    ev = run_requirements(checked, evidence=slow, jobs=1, only=["THSA-SAF-001"])
    results = {r["id"]: r for r in write_artifacts(tmp_path, ev, checked, generated_at="fixed")["requirements"]}
    by = lambda name: {c["status"] for c in results["THSA-SAF-001"]["criteria"] if c["metric"] == f"stl:{name}"}
    assert results["THSA-SAF-006"]["status"] == PASS
    assert by("fail-frozen-after-jam") == by("fail-frozen-within-travel") == {PASS}
    assert by("fail-frozen-after-detection") == {FAIL} and results["THSA-SAF-001"]["status"] == FAIL


def test_exploration_targets_stl_robustness_and_the_shrunk_counterexample_names_the_failing_sub_formula(tmp_path):
    from thsa_verify.verification.exploration.domain import parse_domain
    from thsa_verify.verification.exploration.explore import PROFILES, Task, explore_task, replay_margin

    from thsa_verify.verification.evidence.cases import load_cases
    from thsa_verify.verification.exploration.explore import scoped_criteria

    req = check().by_id["THSA-SAF-001"]
    dom = parse_domain({"strategy": "fault", "duration_s": 5, "load_N": [-20000, 20000], "speed_mm_s": [10, 15],
                        "faults": ["external_jam"], "fault_time_s": [1.5, 3.5]}, req.id, "test")
    [(_label, dom, crit)] = scoped_criteria(req, dom, load_cases())   # the time bound, on its cases' 15 mm/s scope
    assert dom.speed_mm_s == (15.0, 15.0) and [c.name for c in crit] == ["fail-frozen-after-jam"]
    task = Task(req.id, req.title, dom, crit, PROFILES["ci"], 4, 0, ("brake.t_engage_backup=0.5",), str(tmp_path),
                "hypothesis", False)
    r = explore_task(task)
    assert r["falsified"] and r["counterexample_margin"] == -1.0
    why = r["reasons"][0]
    assert why.startswith("stl:fail-frozen-after-jam: violated at t = ") and "failing sub-formula `brakes_both` at t = " in why
    failed, margin, reasons = replay_margin(r["counterexample"], crit, sets=("brake.t_engage_backup=0.5",))
    assert failed and margin == -1.0 and reasons == r["reasons"]


def test_a_model_that_does_not_log_a_needed_channel_gives_not_applicable_not_a_crash():
    from thsa_verify.verification.stl.hooks import monitor_run

    c = stl(FROZEN)
    res, case = fake()
    del res.channels["brake_engaged"]
    rec = monitor_run([c], case, SimpleNamespace(result=res))[c.key]
    assert rec["status"] == "not-applicable" and "brake_engaged" in rec["reason"]
    assert judge_stl(c, rec)[0] == "not-applicable"


@pytest.mark.parametrize("window", [[20.0, 30.0], [-1.0, 3.0], [4.0, 5.5]])
def test_a_hold_window_outside_the_run_is_an_input_error_naming_the_field(window):
    """A window past the end of the run judged an empty stretch of trace: a drift of 0 that nothing measured."""
    from thsa_verify.verification.errors import InputError
    from thsa_verify.verification.evidence.cases import parse_case

    raw = {"id": "t", "title": "t", "kind": "simulation", "verifies": [], "duration_s": 5.0, "drive": "off",
           "command": {"shape": "constant", "value": 0.0}, "load": {"shape": "constant", "value": 4e4},
           "hold_window_s": window}
    with pytest.raises(InputError) as exc:
        parse_case(raw, path=Path("hold.yaml"))
    assert "field 'hold_window_s'" in str(exc.value) and "hold.yaml" in str(exc.value)
    assert "not inside the run [0, 5] s" in str(exc.value)
    ok = parse_case({**raw, "hold_window_s": [1.0, 5.0]}, path=Path("hold.yaml"))
    assert ok.raw["hold_window_s"] == [1.0, 5.0]
