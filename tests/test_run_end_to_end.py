"""The real `verify check` and `verify run` on the shipped requirements, cases and model (run once)."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MISSION_IDS = ["THSA-SAF-001", "THSA-SAF-002", "THSA-SAF-003", "THSA-PER-001"]


def verify(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "thsa_verify.verification.cli.app", *args], capture_output=True, text=True, cwd=cwd, timeout=900)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    proc = verify("run", "--out", str(out))
    return proc, out


def test_check_is_clean_on_the_shipped_tree():
    proc = verify("check")
    assert proc.returncode == 0, proc.stderr


def test_the_shipped_suite_passes(full_run):
    """The shipped requirements, cases and model: every requirement passes, exit status 0."""
    proc, out = full_run
    res = json.loads((out / "results.json").read_text())
    bad = {r["id"]: (r["status"], r["reason"]) for r in res["requirements"] if r["status"] != "pass"}
    assert proc.returncode == 0 and not bad, (bad, proc.stdout[-1500:])


def test_a_planted_design_defect_fails_the_suite(tmp_path):
    """The same suite on a model whose backup brake engages 50 ms late: THSA-SAF-006 (and the parents it
    rolls up into) fail, exit status 1."""
    text = (ROOT / "model" / "parameters" / "full.yaml").read_text()
    old = 't_engage_backup: {value: 0.02, unit: s'
    assert old in text
    # a project with the shipped requirements and cases, whose configurations folder holds the defective full.yaml
    (tmp_path / "configurations").mkdir()
    (tmp_path / "configurations" / "full.yaml").write_text(text.replace(old, 't_engage_backup: {value: 0.07, unit: s'))
    (tmp_path / "thsa-verify.toml").write_text(
        f'[project]\nname = "planted"\nrequirements = "{ROOT / "requirements"}"\ncases = "{ROOT / "verification" / "cases"}"\n'
        'configurations = "configurations"\nreports = "out"\n')
    proc = subprocess.run([sys.executable, "-m", "thsa_verify.verification.cli.app", "--project", str(tmp_path), "run",
                           "--out", str(tmp_path / "out"), "--only", "THSA-SAF-006", "--no-explore"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert proc.returncode == 1, proc.stdout[-1500:] + proc.stderr[-1500:]
    reqs = {r["id"]: r for r in json.loads((tmp_path / "out" / "results.json").read_text())["requirements"]}
    assert reqs["THSA-SAF-006"]["status"] == "fail" and "brake_engage_skew_worst_s = 0.05" in reqs["THSA-SAF-006"]["reason"]


def test_run_writes_every_artifact_and_verdicts_with_margins(full_run):
    proc, out = full_run
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]   # the shipped suite passes, unreviewed nothing
    assert "Traceback" not in proc.stderr
    res = json.loads((out / "results.json").read_text())
    reqs = {r["id"]: r for r in res["requirements"]}
    assert set(MISSION_IDS) <= set(reqs)
    for r in reqs.values():
        if r["status"] in ("pass", "fail"):
            assert r["margin"] is not None, r["id"]
        if r["status"] == "not-run":
            assert r["reason"], r["id"]
    assert (proc.returncode == 0) == all(r["status"] in ("pass", "justified") for r in reqs.values())
    root = ET.parse(out / "junit.xml").getroot()
    expected = sum(len(r["cases"]) for r in reqs.values())
    assert len(root.findall(".//testcase")) == expected == int(root.get("tests"))
    assert int(root.get("failures")) == sum(c["status"] == "fail" for r in reqs.values() for c in r["cases"]
                                            if r["status"] != "justified")
    html = (out / "traceability.html").read_text()
    assert all(f'id="req-{i}"' in html for i in MISSION_IDS)
    assert "<svg" in html and (out / "coverage.html").stat().st_size > 1000


def test_a_single_job_rerun_gives_the_same_verdicts(full_run, tmp_path):
    _, out = full_run
    full = {r["id"]: r for r in json.loads((out / "results.json").read_text())["requirements"]}
    proc = verify("run", "--out", str(tmp_path), "--only", "THSA-SAF-003", "--jobs", "1")
    assert proc.returncode == 0, proc.stdout[-1500:] + proc.stderr[-2000:]  # the shipped SAF-003 passes
    (again,) = json.loads((tmp_path / "results.json").read_text())["requirements"]
    assert again["criteria"] == full["THSA-SAF-003"]["criteria"] and again["margin"] == full["THSA-SAF-003"]["margin"]


def test_script_title_is_escaped_in_the_real_report(tmp_path):
    reqs = tmp_path / "requirements"
    shutil.copytree(ROOT / "requirements", reqs)
    p = reqs / "THSA-PER-002.yaml"  # the analysis-only item: the cheapest real run
    p.write_text("\n".join('title: "<script>alert(1)</script> escaped title"' if line.startswith("title:") else line
                           for line in p.read_text().splitlines()) + "\n")
    proc = verify("run", "--requirements", str(reqs), "--out", str(tmp_path / "out"), "--only", "THSA-PER-002")
    assert proc.returncode == 0, proc.stdout[-1500:] + proc.stderr[-2000:]  # a title is not a verdict
    html = (tmp_path / "out" / "traceability.html").read_text()
    assert "<script>alert(1)</script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt; escaped title" in html
