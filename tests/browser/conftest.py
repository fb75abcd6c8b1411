"""Reports for the browser tests, made once per session from a short real run, and a Chromium page.

The run: a copy of the shipped requirement set restricted to four cheap simulation cases (a track,
a hold, a jam and a load-path failure, ~2 s of simulation), with one planted failure (THSA-FUN-001's
current limit tightened below what the jam case draws) and one suspect item (THSA-SAF-003 reviewed,
then its text edited). The campaign page is rendered from synthetic campaign records (the same as
tests/test_campaign_report.py), the diagnosis page from the same inputs as its own test.

Chromium is Debian's (``.ci/run`` installs it); Playwright's own browser download is not used.
Without Chromium or Playwright the tests skip with the reason, except under CI, where they fail.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "build" / "test-artifacts"
CASES = ("track-up-tension", "hold-tension-limit-load", "jam-up-tension", "paper-5.3-load-path-failure")
FAIL_ID, SUSPECT_ID = "THSA-FUN-001", "THSA-SAF-003"
PLANTED_LIMIT_A = 5.0


def _restricted_project(d: Path) -> tuple[Path, Path]:
    """Copy the shipped items and CASES, keeping only links between them; every item re-stamped."""
    from thsa_verify.verification.cli.requirements import restamp_text
    from thsa_verify.verification.evidence.cases import project_cases_dir
    from thsa_verify.verification.requirements.fingerprint import review_stamp
    from thsa_verify.verification.requirements.items import default_requirements_dir, load_requirements

    req_dir, case_dir = d / "requirements", d / "cases"
    req_dir.mkdir(parents=True)
    case_dir.mkdir(parents=True)
    items = {}
    for p in sorted(default_requirements_dir().glob("THSA-*.yaml")):
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
        data["verified_by"] = [c for c in data.get("verified_by") or [] if c in CASES]
        crits = []
        for c in data.get("criteria") or []:
            if "cases" in c:
                c["cases"] = [x for x in c["cases"] if x in CASES]
                if not c["cases"]:
                    continue
            crits.append(c)
        data["criteria"] = crits
        data.pop("exploration", None)
        items[data["id"]] = data
    keep = {i for i, x in items.items() if x["verified_by"]}
    keep |= {p for i in keep for p in items[i].get("parents") or [] if p in items}
    for rid in sorted(keep):
        data = items[rid]
        data["parents"] = [p for p in data.get("parents") or [] if p in keep]
        if not data["parents"]:
            data.pop("parents")
        if not data["verified_by"]:
            data.pop("verified_by")
            data.pop("criteria", None)
        if rid == FAIL_ID:
            for c in data["criteria"]:
                if c["metric"] == "peak_motor_current_A":
                    c["threshold"] = PLANTED_LIMIT_A
        (req_dir / f"{rid}.yaml").write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    for cid in CASES:
        raw = yaml.safe_load((project_cases_dir() / f"{cid}.yaml").read_text(encoding="utf-8"))
        raw["verifies"] = sorted(r for r in raw.get("verifies") or [] if r in keep)
        (case_dir / f"{cid}.yaml").write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
    for r in load_requirements(req_dir).requirements:
        r.path.write_text(restamp_text(r.path.read_text(encoding="utf-8"), review_stamp(r)), encoding="utf-8")
    return req_dir, case_dir


def _plant_suspect(req_dir: Path) -> None:
    """Review SUSPECT_ID (record with reviewer and date), then change what it demands."""
    from thsa_verify.verification.requirements.fingerprint import record_review
    from thsa_verify.verification.requirements.items import load_requirements

    (req,) = [r for r in load_requirements(req_dir).requirements if r.id == SUSPECT_ID]
    record_review(req, "Test Reviewer", "2026-01-02")
    text = req.path.read_text(encoding="utf-8")
    assert "40 kN" in text
    req.path.write_text(text.replace("40 kN", "45 kN", 1), encoding="utf-8")


def _campaign_page(out: Path) -> Path:
    from test_campaign_report import results

    from thsa_verify.reports.campaign_report import write_campaign_report

    res = results()
    st = res["statistics"]["requirements"]["R-1"]
    folder = out / "campaigns" / "c"
    (folder / "worst").mkdir(parents=True)
    names = [f"worst/R-1-s{w['index']}-x.yaml" for w in st["worst"]]
    for n in names:
        (folder / n).write_text("id: x\n")
    return write_campaign_report(folder, res, {"R-1": names})


def _diagnosis_page(out: Path) -> Path:
    import numpy as np

    from thsa_verify.reports.diagnosis_report import write_diagnosis

    t = np.arange(0, 2.0, 0.001)
    ch = {"trim_speed_mm_s": np.sin(t), "motor_current_A": np.cos(t), "speed_cmd_mm_s": np.sin(t), "load_force_N": 1e3 * t}
    wins = ("speed_reversal", "load_reversal", "aiding_high_load", "opposing_high_load", "low_speed", "steady")
    sig = {c: {w: {"time_share": 0.1, "energy_share": 0.2, "enrichment": 2.0} for w in wins}
           for c in ("trim_speed_mm_s", "motor_current_A")}
    white = {c: {"lags_s": [0.0, 0.001], "acf": [1.0, 0.1], "bound_99": 0.05, "acf_outside_fraction": 0.5,
                 "ccf_speed_cmd_mm_s": {"max_abs": 0.1, "at_lag_s": 0.0}, "ccf_load_force_N": {"max_abs": 0.2, "at_lag_s": 0.01}}
             for c in ("trim_speed_mm_s", "motor_current_A")}
    disc = {"signature": sig, "signature_extended": sig, "whiteness": white, "whiteness_extended": white,
            "concentration": {"peak_window_s": [0.5, 0.6], "peak_share": 0.4, "window_s": 0.1},
            "noise": {"motor_current_A": {"marginal_sigma": 0.05, "white_sigma": 0.05, "ar": [0.1]}}}
    keys = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
    entry = {"channels": {"motor_current_A": {"fit_pct": 90.0, "nrmse": 0.1, "max_error": 1.0, "fit_flag": None}},
             "heldout_noise_units": {"motor_current_A": 1.1}, "heldout_error": 2.0, "indexes": {k: None for k in keys}}
    result = {"causes": [{"effect": "noback_stribeck", "parameters": {"x": 1.0}, "intervals": {"x": [0.9, 1.1]},
                          "evidence": {"physics": "friction", "delta_bic": 50.0, "null_threshold": 1.0, "cv_gain": 0.5,
                                       "signature": {"share_in_expected": 0.9, "expected_windows": ["steady"], "enrichment": 2.0},
                                       "ambiguous_with": [], "kind": "physical effect"}}],
              "headline": "Cause: noback_stribeck", "dropped": [],
              "unexplained": None,
              "calibration": [{"key": "gearbox.eta", "file_value": 0.625, "value": 0.7, "interval": [0.69, 0.71], "unit": "-",
                               "bounds": [0.5, 0.85], "reason": "efficiency", "at_bound": False},
                              {"key": "sensor.current_drift", "file_value": 0.0, "value": [-0.12, -0.3], "interval": None,
                               "unit": "A", "bounds": [-0.3, 0.3], "reason": "drift", "at_bound": True}],
              "calibration_at_bounds": [{"key": "sensor.current_drift", "value": [-0.12, -0.3], "bounds": [-0.3, 0.3],
                                         "unit": "A"}],
              "candidates": [], "gain": {"baseline": entry, "calibrated": entry, "extended": {**entry, "heldout_reduction_pct": 50.0},
                                         "measured": {"indexes": {k: None for k in keys}}}}
    meta = {"data": "rig.csv", "base": "baseline", "duration_s": 2.0, "rate_hz": 1000.0, "seed": 0, "wall_s": 1.0,
            "jobs": 1, "when": "2026-01-01 00:00 UTC"}
    path = out / "diagnosis.html"
    # No fallback: if the diagnosis report's inputs change shape, this fixture must fail, not skip the page.
    write_diagnosis(path, result, {"t": t, "measured": ch, "baseline": ch, "extended": ch}, disc, meta)
    return path


@pytest.fixture(scope="session")
def reports(tmp_path_factory) -> dict:
    """Paths of the four reports and the results."""
    from thsa_verify.verification.evidence.runner import run_requirements, write_artifacts
    from thsa_verify.verification.requirements.integrity import check

    d = tmp_path_factory.mktemp("browser-run")
    req_dir, case_dir = _restricted_project(d)
    _plant_suspect(req_dir)
    checked = check(req_dir, case_dir)
    assert not checked.errors, [str(p) for p in checked.errors]
    out = d / "reports"
    ev = run_requirements(checked, jobs=1)
    results = write_artifacts(out, ev, checked, generated_at="2026-01-01T00:00:00+00:00")
    return {"traceability": out / "traceability.html", "coverage": out / "coverage.html",
            "campaign": _campaign_page(out), "diagnosis": _diagnosis_page(out), "results": results}


@pytest.fixture(scope="session")
def chromium():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed (pip install -e '.[test]')")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        _unavailable("Debian's chromium is not installed (apt-get install chromium; .ci/run does it)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        yield b
        b.close()


def _unavailable(reason: str):
    if os.environ.get("CI"):
        pytest.fail(f"browser tests cannot run in CI: {reason}")
    pytest.skip(reason)


@pytest.fixture
def page_at(chromium):
    """``page_at(path, width=1400)`` -> (page, console errors list); pages are closed after the test."""
    pages = []

    def open_page(path: Path, width: int = 1400, height: int = 900):
        pg = chromium.new_page(viewport={"width": width, "height": height})
        errors: list[str] = []
        pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        pg.on("pageerror", lambda e: errors.append(str(e)))
        pg.goto(Path(path).resolve().as_uri())
        pages.append(pg)
        return pg, errors

    yield open_page
    for pg in pages:
        pg.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
