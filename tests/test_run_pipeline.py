"""The `verify run` pipeline on fake evidence: artifacts, results.json schema, JUnit, determinism."""
from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from test_requirements_support import crit, fake_case, fake_evidence, write_item

from thsa_verify.verification.evidence.evaluate import find_stale
from thsa_verify.verification.requirements.integrity import check
from thsa_verify.verification.evidence.runner import run_requirements, write_artifacts

ARTIFACTS = ["coverage.html", "junit.xml", "results.json", "traceability.html"]


def build(d: Path, *, drift_threshold=10.0, title=None):
    d.mkdir(parents=True, exist_ok=True)
    write_item(d, "THSA-SAF-001", **({"title": title} if title else {}))
    write_item(d, "THSA-SAF-011", parents=["THSA-SAF-001"], verified_by=["jam-a", "jam-b"],
               criteria=[crit("detection_time_s", "<=", 0.2, "s"), crit("monitor", "==", "jam", "")])
    write_item(d, "THSA-SAF-003", criteria=[crit(threshold=drift_threshold)], verified_by=["hold"])
    write_item(d, "THSA-SAF-002", criteria=[crit("detected", "==", True, "")], verified_by=["lpf"])
    jam = {"kind": "external_jam", "time_s": 1.0, "phase": "up-tension"}
    return {
        "jam-a": fake_case("jam-a", ["THSA-SAF-011"], {"detection_time_s": 0.05, "monitor": "jam"}, series=True, faults=[jam],
                           quadrants={"up-tension": 0.7, "stop": 0.3}, noback_modes=[["up-tension", "lower", "freewheeling"]]),
        "jam-b": fake_case("jam-b", ["THSA-SAF-011"], {"detection_time_s": 0.1, "monitor": "jam"}),
        "hold": fake_case("hold", ["THSA-SAF-003"], {"max_hold_drift_um": 2.0}),
        "lpf": fake_case("lpf", ["THSA-SAF-002"], {}, not_implemented=True),
    }


def run(d: Path, out: Path, jobs=1, **kw):
    cases = build(d, **kw)
    checked = check(d, cases=cases)
    assert not checked.errors
    ev = run_requirements(checked, evidence=fake_evidence, jobs=jobs)
    return ev, write_artifacts(out, ev, checked, generated_at="2026-01-01T00:00:00+00:00"), checked


def test_run_writes_the_four_artifacts_with_the_results_schema(tmp_path):
    ev, res, _ = run(tmp_path / "req", tmp_path / "out")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ARTIFACTS
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    assert data == res
    assert {"passed", "failed", "not_run", "suspect"} <= set(data["summary"])
    assert data["summary"]["passed"] == 3 and data["summary"]["not_run"] == 1 and data["summary"]["suspect"] == 4
    r = {x["id"]: x for x in data["requirements"]}
    for x in data["requirements"]:
        assert {"id", "title", "status", "suspect", "margin", "criteria", "cases"} <= set(x)
        assert x["status"] in ("pass", "fail", "not-run", "justified", "inconclusive", "error")
        for c in x["criteria"]:
            assert {"metric", "op", "threshold", "value", "margin", "case"} <= set(c)
    assert r["THSA-SAF-003"]["status"] == "pass" and r["THSA-SAF-003"]["margin"] == pytest.approx(0.8)
    assert r["THSA-SAF-002"]["status"] == "not-run" and "fault injection is not built yet" in r["THSA-SAF-002"]["reason"]
    assert [c["id"] for c in data["cases"]] == ["hold", "jam-a", "jam-b", "lpf"]
    for c in data["cases"]:
        assert {"id", "status", "wall_s", "indexes"} <= set(c)
    assert ev.exit_status() == 3  # a not-run requirement is not a pass: inconclusive (exit 3), not a fail


def test_junit_has_one_testcase_per_requirement_and_case_with_right_counts(tmp_path):
    _, res, _ = run(tmp_path / "req", tmp_path / "out", drift_threshold=1.0)
    root = ET.parse(tmp_path / "out" / "junit.xml").getroot()
    cases = root.findall(".//testcase")
    assert sorted((t.get("classname"), t.get("name")) for t in cases) == [
        ("THSA-SAF-002", "lpf"), ("THSA-SAF-003", "hold"), ("THSA-SAF-011", "jam-a"), ("THSA-SAF-011", "jam-b")]
    assert root.get("tests") == "4" and root.get("failures") == "1" and root.get("skipped") == "1"
    (failure,) = root.findall(".//failure")
    assert "max_hold_drift_um = 2 um, required <= 1" in failure.get("message")
    for suite in root.findall("testsuite"):
        assert int(suite.get("tests")) == len(suite.findall("testcase"))


def test_a_tightened_threshold_turns_the_matrix_red_with_a_negative_margin(tmp_path):
    _, res, _ = run(tmp_path / "req", tmp_path / "out", drift_threshold=1.0)
    r = {x["id"]: x for x in res["requirements"]}["THSA-SAF-003"]
    assert r["status"] == "fail" and r["margin"] == pytest.approx(-1.0)
    html = (tmp_path / "out" / "traceability.html").read_text()
    assert '<td class="cell fail">-1.000</td>' in html
    assert 'data-status="fail"' in html


def strip(res):
    res = json.loads(json.dumps(res))
    res.pop("generated_at")
    res["summary"].pop("wall_s")
    for c in res["cases"]:
        c.pop("wall_s")
    return res


def test_results_do_not_depend_on_the_number_of_jobs(tmp_path):
    _, a, _ = run(tmp_path / "a", tmp_path / "oa", jobs=1)
    _, b, _ = run(tmp_path / "b", tmp_path / "ob", jobs=3)
    for x in (a, b):
        for r in x["requirements"]:
            r.pop("file")
    assert strip(a) == strip(b)
    def timeless(name, sub):
        text = (tmp_path / sub / name).read_text()
        return re.sub(r'time="[0-9.]+"|ran in [0-9.]+ s', "", text)

    assert timeless("junit.xml", "oa") == timeless("junit.xml", "ob")
    assert timeless("traceability.html", "oa") == timeless("traceability.html", "ob")


def test_stale_results_are_flagged_after_an_edit(tmp_path):
    d = tmp_path / "req"
    _, res, checked = run(d, tmp_path / "out")
    assert find_stale(res, checked) == []
    p = d / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("threshold: 10.0", "threshold: 9.0"))
    stale = find_stale(res, check(d, cases=checked.cases))
    assert stale == ["THSA-SAF-003: text, criteria or links changed since the results were computed"]
    assert find_stale(res, checked, {"hold": "different"}) == ["case hold: model configuration, parameters or solver settings changed"]


def test_coverage_lists_uncovered_items_first_and_fills_the_tables(tmp_path):
    _, res, _ = run(tmp_path / "req", tmp_path / "out")
    cov = res["coverage"]
    assert {"area": "requirement", "item": "THSA-SAF-002", "why": "not verified (no evidence)"} in cov["uncovered"]
    rows = {(r["quadrant"], r["ratchet"], r["state"]): r["cases"] for r in cov["noback"]["rows"]}
    assert len({(q, r) for q, r, _ in rows}) == 8
    assert rows[("up-tension", "lower", "freewheeling")] == ["jam-a"]
    assert rows[("down-tension", "lower", "blocked")] == []
    assert cov["counts"]["noback_ratchet_quadrant_pairs"] == [1, 8]  # only (up-tension, lower) reached
    assert cov["faults"]["cells"]["external_jam"]["up-tension"] == ["jam-a"]
    assert cov["faults"]["cells"]["internal_jam"]["up-tension"] == []
    q = {r["quadrant"]: r for r in cov["quadrants"]["rows"]}
    assert q["up-tension"]["cases"] == ["jam-a"] and q["down-compression"]["cases"] == []
    assert q["up-tension"]["bands"]["heavy >=20 kN"]["cases"] == ["jam-a"]
    assert q["up-tension"]["bands"]["heavy >=20 kN"]["requirements"] == ["THSA-SAF-011"]
    html = (tmp_path / "out" / "coverage.html").read_text()
    assert html.index("Uncovered") < html.index("Requirement coverage") < html.index("No-back modes")
