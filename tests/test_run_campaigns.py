"""`verify run --campaigns`: a campaign's statistical verdict as one more verdict of the requirements
it names (pseudo-case column campaign:<id>), in results.json, the matrix and the roll-up.

The campaign runs for real (Dask, one local worker) on a tiny spec: one 1.5 s scenario, 6 samples.
The requirement items and their cases are fakes, so only the campaign simulates."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from test_requirements_support import crit, fake_case, fake_evidence, write_item

from thsa_verify.verification.campaign.stats import clopper_pearson_upper
from thsa_verify.verification.cli.app import main
from thsa_verify.verification.evidence.evaluate import evaluate
from thsa_verify.verification.requirements.integrity import check
from thsa_verify.verification.evidence.runner import run_cases, run_requirements, write_artifacts

SAMPLES = 6
CASE = {
    "id": "short-track-up-tension", "title": "1.5 s trim up at 15 mm/s under 20 kN tension (test)",
    "kind": "simulation", "config": "full", "duration_s": 1.5,
    "command": {"shape": "trapezoid", "amplitude": 15.0, "accel": 30.0, "start_s": 0.2, "hold_s": 0.6},
    "load": {"shape": "constant", "value": 20000.0}, "faults": [], "verifies": ["THSA-PER-001", "THSA-SAF-004"],
}
# No monitor trips in 6 failure-free samples (upper bound 0.39 <= 0.6: met); the speed-tracking criteria
# fail on every sample of this short run (violation shown: not met).
SPEC = {
    "id": "tiny", "title": "tiny test campaign", "samples": SAMPLES, "seed": 3, "design": "lhs", "dt_s": 5e-5,
    "requirements": {"THSA-SAF-004": {"target": 0.6}, "THSA-PER-001": {"target": 0.5}},
    "parameters": {"noback.mu_c": {"distribution": "normal", "tolerance": "20%"},
                   "screw.f_c": {"distribution": "uniform", "tolerance": "20%"}},
}
STAMP = "2026-01-01T00:00:00+00:00"


@pytest.fixture(scope="module")
def specs(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("campaign")
    (d / "short-up.yaml").write_text(yaml.safe_dump(CASE))
    (d / "specs").mkdir()
    (d / "specs" / "tiny.yaml").write_text(yaml.safe_dump(dict(SPEC, scenarios=[str(d / "short-up.yaml")])))
    return d / "specs"


def build(d: Path):
    """THSA-SAF-000 derives THSA-SAF-004 (no false alarm); THSA-PER-001 stands alone; fake cases all pass."""
    d.mkdir(parents=True, exist_ok=True)
    write_item(d, "THSA-SAF-000")
    write_item(d, "THSA-SAF-004", parents=["THSA-SAF-000"], criteria=[crit()], verified_by=["hold"])
    write_item(d, "THSA-PER-001", type="performance", criteria=[crit()], verified_by=["track"])
    cases = {"hold": fake_case("hold", ["THSA-SAF-004"], {"max_hold_drift_um": 2.0}),
             "track": fake_case("track", ["THSA-PER-001"], {"max_hold_drift_um": 1.0})}
    checked = check(d, cases=cases)
    assert not checked.errors, [str(p) for p in checked.errors]
    return checked


def run(tmp: Path, specs: Path, out: Path, samples=None):
    from thsa_verify.verification.cli.campaign import run_hook

    checked = build(tmp / "req")
    hook = run_hook(out, jobs=1, samples=samples, specs_dir=specs)
    ev = run_requirements(checked, evidence=fake_evidence, jobs=1, campaigns=hook)
    res = write_artifacts(out, ev, checked, generated_at=STAMP)
    return ev, {r["id"]: r for r in res["requirements"]}


@pytest.fixture(scope="module")
def six(specs, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("six")
    return (tmp / "out",) + run(tmp, specs, tmp / "out")


def test_a_demonstrated_target_passes_with_a_positive_margin_and_rolls_up(six):
    out, ev, r = six
    (cv,) = r["THSA-SAF-004"]["campaigns"]
    upper = clopper_pearson_upper(0, SAMPLES)
    assert cv["campaign"] == "tiny" and cv["status"] == "pass" and cv["failures"] == 0 and cv["samples"] == SAMPLES
    assert cv["p_upper"] == pytest.approx(upper)
    crit_ = next(c for c in r["THSA-SAF-004"]["criteria"] if c["case"] == "campaign:tiny")
    assert crit_["status"] == "pass" and crit_["normalised_margin"] == pytest.approx((0.6 - upper) / 0.6)
    # the fake case's margin is 0.8, the campaign's 0.34: the requirement takes the smaller, so does its parent
    assert r["THSA-SAF-004"]["status"] == "pass" and r["THSA-SAF-004"]["margin"] == pytest.approx((0.6 - upper) / 0.6)
    assert r["THSA-SAF-000"]["status"] == "pass" and r["THSA-SAF-000"]["margin"] == pytest.approx((0.6 - upper) / 0.6)
    cell = next(c for c in r["THSA-SAF-004"]["cases"] if c["id"] == "campaign:tiny")
    assert cell["status"] == "pass"
    assert (out / cv["report"]).is_file() and cv["report"].startswith("campaigns/tiny-")


def test_a_violated_target_fails_the_requirement_and_the_matrix_shows_the_campaign_column(six):
    out, ev, r = six
    (cv,) = r["THSA-PER-001"]["campaigns"]
    assert cv["status"] == "fail" and cv["failures"] == SAMPLES
    assert r["THSA-PER-001"]["status"] == "fail" and r["THSA-PER-001"]["margin"] == pytest.approx((0.5 - 1.0) / 0.5)
    assert f"upper bound 1 at 95 % with {SAMPLES} samples" in r["THSA-PER-001"]["reason"]
    assert ev.exit_status() == 1
    html = (out / "traceability.html").read_text()
    assert f'<a href="{cv["report"]}" title="campaign:tiny">campaign:<wbr>tiny</a>' in html  # the column, linked to the campaign report
    assert f'<td class="cell fail" title="P(violation) &lt;= 1 (95 %) with {SAMPLES}/{SAMPLES} failures' in html
    assert f'<td class="cell pass" title="P(violation) &lt;= {clopper_pearson_upper(0, SAMPLES):.4g} (95 %)' in html
    junit = (out / "junit.xml").read_text()
    assert 'classname="THSA-PER-001" name="campaign:tiny"' in junit and "not demonstrated" in junit


def test_a_target_the_sample_count_cannot_demonstrate_is_inconclusive_and_an_unchanged_campaign_is_not_rerun(six, specs, tmp_path):
    out, _, _ = six
    folder = next((out / "campaigns").iterdir())
    before = (folder / "samples.jsonl").read_text()
    _, r = run(tmp_path, specs, out, samples=3)  # 3 failure-free samples bound P at 0.63 > 0.6
    (cv,) = r["THSA-SAF-004"]["campaigns"]
    assert cv["status"] == "inconclusive" and cv["failures"] == 0 and cv["samples"] == 3
    # not yet demonstrated is inconclusive, with the samples that would demonstrate it; no negative margin
    assert r["THSA-SAF-004"]["status"] == "inconclusive" and r["THSA-SAF-000"]["status"] == "inconclusive"
    crit_ = next(c for c in r["THSA-SAF-004"]["criteria"] if c["case"].startswith("campaign:"))
    assert crit_["margin"] is None and crit_["normalised_margin"] is None
    assert r["THSA-SAF-004"]["margin"] == pytest.approx(0.8)  # the case's margin only
    assert ("P(violation) <= 0.6 not yet demonstrated: upper bound 0.632 at 95 % with 3 samples and 0 failure(s); "
            "4 samples with no more failures would demonstrate it") in r["THSA-SAF-004"]["reason"]
    assert (folder / "samples.jsonl").read_text() == before  # the 6-sample campaign is left as it was
    assert len(list((out / "campaigns").iterdir())) == 2


def test_without_campaigns_the_results_have_no_campaign_verdict(tmp_path):
    checked = build(tmp_path / "req")
    ev = run_requirements(checked, evidence=fake_evidence, jobs=1)
    res = write_artifacts(tmp_path / "out", ev, checked, generated_at=STAMP)
    for r in res["requirements"]:
        assert r["campaigns"] == [] and not any(c["id"].startswith("campaign:") for c in r["cases"])
    assert "campaign:" not in (tmp_path / "out" / "traceability.html").read_text()
    assert not (tmp_path / "out" / "campaigns").exists()
    again = evaluate(checked, run_cases(list(checked.cases.values()), fake_evidence, jobs=1), None, None, {})
    assert [(v.id, v.status, v.margin) for v in again.requirements] == [(v.id, v.status, v.margin) for v in ev.requirements]


@pytest.mark.parametrize("argv, field", [
    (["--campaign-samples", "5"], "--campaign-samples"),
    (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
    (["--campaigns", "--campaign-samples", "0"], "--campaign-samples"),
])
def test_campaign_options_are_checked_before_anything_runs(argv, field, tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path / "out"), "--no-explore", *argv]) == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
