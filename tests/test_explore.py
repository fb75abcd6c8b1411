"""verify explore: finds real failures (mutants), shrinks, writes replayable cases, promotes, feeds verify run."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.exploration.explore import promote, replay_margin, run_tasks, tasks_for
from thsa_verify.verification.requirements.items import load_requirements

ROOT = Path(__file__).resolve().parent.parent
WEAK_NOBACK = ("noback.mu_s=0.0005", "noback.mu_c=0.0004")
BLIND_JAM_MONITOR = ("monitor.jam_speed_threshold=2000", "monitor.jam_angle_threshold=10000")


def verify(*args):
    return subprocess.run([sys.executable, "-m", "thsa_verify.verification.cli.app", *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


def req(rid):
    return next(r for r in load_requirements().requirements if r.id == rid)


def explore(rid, examples, sets=(), out=None, seed=None):
    (res,) = run_tasks(tasks_for([req(rid)], "ci", examples, seed, sets, out), jobs=1)
    return res


@pytest.fixture(scope="module")
def weak_noback(tmp_path_factory):
    out = tmp_path_factory.mktemp("found")
    return explore("THSA-SAF-003", 12, WEAK_NOBACK, out), out


def test_a_noback_too_weak_for_the_screw_lead_breaks_irreversibility(weak_noback):
    res, out = weak_noback
    assert res["falsified"] and res["examples_to_falsify"] is not None
    assert res["counterexample_margin"] < 0 and res["worst_margin"] <= res["counterexample_margin"]
    assert "max_hold_drift_um" in res["reasons"][0]
    assert Path(res["counterexample"]).parent == out
    # both forms of the requirement judge the scenarios: the scalar index and the STL invariance, which agree
    assert res["criteria"][0] == "max_hold_drift_um" and res["criteria"][1].startswith("stl:no-back-holds")
    assert any("failing sub-formula `abs(hold_drift_um) <= 10.0`" in r for r in res["reasons"])


def test_the_counterexample_file_carries_its_provenance_and_replays_to_the_same_margin(weak_noback):
    res, _ = weak_noback
    raw = yaml.safe_load(Path(res["counterexample"]).read_text())
    gen = raw["generated_by"]
    assert raw["seed"] == 0 and gen["requirement"] == "THSA-SAF-003" and gen["hypothesis"]
    assert gen["model_sets"] == list(WEAK_NOBACK) and len(gen["config_fingerprint"]) == 16
    assert raw["drive"] == "off" and raw["brakes"] == "released"
    falsified, margin, _ = replay_margin(res["counterexample"], tasks_for([req("THSA-SAF-003")])[0].criteria)
    assert falsified and margin == pytest.approx(res["counterexample_margin"], abs=1e-6)
    proc = verify("simulate", "--case", res["counterexample"], "--json")
    assert proc.returncode == 0, proc.stderr
    drift = json.loads(proc.stdout)["metrics"]["max_hold_drift_um"]
    assert (10.0 - drift) / 10.0 == pytest.approx(res["counterexample_margin"], abs=1e-5)
    assert json.loads(proc.stdout)["fingerprint"]  # evidence fingerprint of the replay


def test_irreversibility_holds_on_the_shipped_model_and_quadrants_are_counted():
    res = explore("THSA-SAF-003", 8, out=None)
    assert not res["falsified"] and res["counterexample"] is None and res["worst_margin"] > 0.5
    assert res["examples"] == 8 and res["quadrants"]["stop-tension"] + res["quadrants"]["stop-compression"] >= 8


def test_a_blind_jam_monitor_breaks_fail_frozen_on_internal_jams():
    res = explore("THSA-SAF-012", 6, BLIND_JAM_MONITOR)
    assert res["falsified"] and any("detected" in r or "monitor" in r for r in res["reasons"])
    assert sum(res["fault_phases"].values()) >= 1 and all(k.startswith("internal_jam|") for k in res["fault_phases"])


def test_a_speed_loop_crossover_too_low_breaks_tracking():
    res = explore("THSA-PER-001", 6, ("control.omega_c=8",))
    assert res["falsified"] and any("E_v" in r for r in res["reasons"])


def test_the_same_seed_gives_the_same_exploration():
    a = explore("THSA-SAF-004", 4, seed=3)
    b = explore("THSA-SAF-004", 4, seed=3)
    strip = lambda r: {k: v for k, v in r.items() if k != "wall_s"}  # noqa: E731
    assert strip(a) == strip(b) and a["seed"] == 3 and not a["falsified"]


def test_cli_json_shape_and_exit_statuses(tmp_path, capsys):
    status = cli.main(["explore", "THSA-SAF-003", "--examples", "3", "--json", "--jobs", "1", "--out", str(tmp_path)])
    data = json.loads(capsys.readouterr().out)
    assert status == 0
    (r,) = data["requirements"]
    assert set(data) == {"requirements"}
    assert set(r) == {"id", "sampler", "examples", "falsified", "worst_margin", "counterexample", "quadrants", "status",
                      "status_reason"}
    assert r["sampler"] == "hypothesis"
    assert r["status"] == "pass" and r["status_reason"] == ""
    assert r["id"] == "THSA-SAF-003" and r["falsified"] is False and r["counterexample"] is None
    assert cli.main(["explore", "THSA-SAF-003X"]) == 2
    assert "did you mean 'THSA-SAF-003'" in capsys.readouterr().err
    assert cli.main(["explore", "THSA-SAF-003", "--set", "noback.mu_q=1"]) == 2
    assert "unknown parameter 'noback.mu_q'" in capsys.readouterr().err
    assert cli.main(["explore", "THSA-SAF-001"]) == 2  # a parent with no exploration block
    assert "no 'exploration:' block" in capsys.readouterr().err


def test_cli_exits_1_when_falsified(tmp_path, capsys):
    status = cli.main(["explore", "THSA-PER-001", "--examples", "3", "--jobs", "1", "--out", str(tmp_path),
                       "--set", "control.omega_c=8"])
    text = capsys.readouterr().out
    assert status == 1 and "FALSIFIED  THSA-PER-001" in text and "replay: verify simulate --case" in text


def test_cli_sampler_guided_falsifies_a_weak_noback_and_shrinks_its_counterexample(tmp_path, capsys):
    status = cli.main(["explore", "THSA-SAF-003", "--sampler", "guided", "--examples", "8", "--jobs", "1",
                       "--out", str(tmp_path), *[a for s in WEAK_NOBACK for a in ("--set", s)]])
    text = capsys.readouterr().out
    assert status == 1 and "FALSIFIED  THSA-SAF-003" in text and "guided, seed" in text, text
    assert "shrunk counterexample" in text
    (found,) = tmp_path.glob("*.yaml")
    assert yaml.safe_load(found.read_text())["description"].startswith("Shrunk scenario that breaks THSA-SAF-003")
    with pytest.raises(SystemExit) as exc:   # argparse: one line naming the choices, exit 2
        cli.main(["explore", "THSA-SAF-003", "--sampler", "annealing"])
    assert exc.value.code == 2 and "invalid choice: 'annealing'" in capsys.readouterr().err


def test_promote_links_the_case_both_ways_and_drops_the_mutation(weak_noback, tmp_path):
    res, _ = weak_noback
    reqs, cases = tmp_path / "requirements", tmp_path / "cases"
    shutil.copytree(ROOT / "requirements", reqs)
    cases.mkdir()
    before = (reqs / "THSA-SAF-003.yaml").read_text()
    out = promote(res["counterexample"], cases_dir=cases, requirements_dir=reqs)
    promoted = yaml.safe_load(Path(out["case"]).read_text())
    assert promoted["verifies"] == ["THSA-SAF-003"]
    assert not set(promoted.get("sets") or {}) & {"noback.mu_s", "noback.mu_c"}
    after = (reqs / "THSA-SAF-003.yaml").read_text()
    added = [ln for ln in after.splitlines() if ln not in before.splitlines()]
    assert added == [f"  - {promoted['id']}"]  # one line appended to verified_by, nothing else touched
    assert promoted["id"] in next(r for r in load_requirements(reqs).requirements if r.id == "THSA-SAF-003").verified_by
    with pytest.raises(Exception, match="already a regression case"):
        promote(res["counterexample"], cases_dir=cases, requirements_dir=reqs)


def test_promote_into_a_requirement_whose_criteria_name_their_cases_keeps_the_tree_consistent(tmp_path):
    from thsa_verify.verification.requirements.integrity import check

    found = tmp_path / "found"
    res = explore("THSA-SAF-012", 2, BLIND_JAM_MONITOR, found)
    reqs, cases = tmp_path / "requirements", tmp_path / "cases"
    shutil.copytree(ROOT / "requirements", reqs)
    shutil.copytree(ROOT / "verification" / "cases", cases, ignore=shutil.ignore_patterns("found"))
    out = promote(res["counterexample"], cases_dir=cases, requirements_dir=reqs)
    assert out["criteria_extended"] == ["detected", "monitor", "detection_time_s", "frozen", "post_freeze_drift_mm"]
    item = next(r for r in load_requirements(reqs).requirements if r.id == "THSA-SAF-012")
    cid = Path(out["case"]).stem
    judged = [c.metric for c in item.criteria if cid in c.cases]
    assert judged == out["criteria_extended"]  # the harmless-jam sweep criterion stays on its analysis case
    checked = check(reqs, cases)
    assert not checked.errors, checked.errors
    assert "THSA-SAF-012" in checked.suspects  # its links changed: it needs `verify review`


def test_verify_run_fails_a_requirement_whose_exploration_is_falsified_and_links_the_scenario(tmp_path):
    reqs = tmp_path / "requirements"
    shutil.copytree(ROOT / "requirements", reqs)
    weak = tmp_path / "weak-noback.yaml"
    weak.write_text("name: weak-noback\ninherits: full\nparameters:\n  noback:\n"
                    "    mu_s: {value: 0.0005, unit: m, source: 'mutant: stick friction below the screw lead'}\n"
                    "    mu_c: {value: 0.0004, unit: m, source: 'mutant'}\n")
    p = reqs / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("  strategy: hold\n", f"  strategy: hold\n  config: {weak}\n").replace(
        "examples: {ci: 30, deep: 2000}", "examples: {ci: 6, deep: 2000}"))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "thsa_verify.verification.cli.app", "run", "--requirements", str(reqs), "--out", str(out),
                           "--only", "THSA-SAF-003"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 1, proc.stderr[-2000:]
    (r,) = json.loads((out / "results.json").read_text())["requirements"]
    ex = r["exploration"]
    assert r["status"] == "fail" and ex["falsified"] and ex["counterexample"].startswith("found/")
    assert (out / ex["counterexample"]).exists()
    assert any(c["id"] == "exploration" and c["status"] == "fail" for c in r["cases"])
    assert all(c["status"] == "pass" for c in r["criteria"] if c["case"] != "exploration")  # the shipped cases still pass
    assert f'href="{ex["counterexample"]}"' in (out / "traceability.html").read_text()
    cov = (out / "coverage.html").read_text()
    assert "Exploration: what the generated scenarios reached" in cov and f'href="{ex["counterexample"]}"' in cov


def test_deep_profile_keeps_failures_in_the_example_database_and_replays_them_first(tmp_path, monkeypatch):
    from dataclasses import replace

    from thsa_verify.verification.exploration import explore as E

    monkeypatch.chdir(tmp_path)  # the database lives in ./.hypothesis/examples
    monkeypatch.setitem(E.PROFILES, "deep", replace(E.PROFILES["deep"], max_shrinks=5))  # keep the test short
    tasks = tasks_for([req("THSA-SAF-003")], "deep", 8, None, WEAK_NOBACK, None)
    # without SAF-003's 3 kN floor on the held load, so that the simplest scenario (no load) holds and the first
    # run needs more than one example (with the floor its simplest, 3 kN, already fails the weak no-back)
    tasks = [replace(t, domain=replace(t.domain, min_abs_load_N=0.0)) for t in tasks]
    first = run_tasks(tasks, jobs=1)[0]
    assert first["falsified"] and first["examples_to_falsify"] > 1  # Hypothesis opens with the simplest scenario: no load
    assert (tmp_path / ".hypothesis" / "examples").is_dir()
    again = run_tasks(tasks, jobs=1)[0]
    assert again["falsified"] and again["examples_to_falsify"] == 1  # the saved counterexample runs before any new one
    assert first["seed"] != again["seed"]  # deep draws a fresh seed each run (and records it)


def test_the_guided_sampler_falsifies_the_weak_noback_counting_every_simulation():
    from dataclasses import replace

    from thsa_verify.verification.exploration.explore import explore_task

    base = replace(tasks_for([req("THSA-SAF-003")], "ci", 8, 3, WEAK_NOBACK)[0], continue_after_failure=False)
    g, u = explore_task(replace(base, sampler="guided")), explore_task(replace(base, sampler="uniform"))
    assert g["falsified"] and g["sampler"] == "guided" and g["counterexample"] is None  # no out_dir: nothing written
    # within its start the guided search is the uniform sampler, draw for draw, and stops at its first failure
    assert g["simulations_to_falsify"] == u["simulations_to_falsify"] == g["simulations"] <= 5
    assert g["steps"] == ["uniform"] * g["simulations"]
    # then the guided counterexample is shrunk (not counted in the search) and says why it fails and when
    assert g["shrunk"] and not u["shrunk"] and 0 < g["shrink_examples"] <= 40 and g["shrink"]["moves_kept"] >= 1
    assert g["reasons"] and all("violated at t = " in r or "required" in r for r in g["reasons"]), g["reasons"]
