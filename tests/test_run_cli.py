"""`verify check` and `verify run` through the command line, with fake cases and evidence injected."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from test_requirements_support import crit, fake_case, fake_evidence, write_item

from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.requirements import integrity
from thsa_verify.verification.evidence import runner
from thsa_verify.verification.cli.requirements import restamp_text
from thsa_verify.verification.requirements.fingerprint import review_stamp
from thsa_verify.verification.requirements.items import load_requirements


@pytest.fixture
def fake_world(tmp_path, monkeypatch):
    d = tmp_path / "req"
    d.mkdir()
    write_item(d, "THSA-SAF-003", criteria=[crit()], verified_by=["hold"])
    write_item(d, "THSA-PER-001", type="performance", criteria=[crit("E_vmax_pct", "<=", 40.0, "%")], verified_by=["trk"])
    for r in load_requirements(d).requirements:
        r.path.write_text(restamp_text(r.path.read_text(), review_stamp(r)))
    cases = {"hold": fake_case("hold", ["THSA-SAF-003"], {"max_hold_drift_um": 0.5}),
             "trk": fake_case("trk", ["THSA-PER-001"], {"E_vmax_pct": 31.0}, series=True)}
    monkeypatch.setattr(integrity, "load_cases_checked", lambda cases_dir: (cases, []))
    monkeypatch.setattr(runner, "default_evidence", lambda: fake_evidence)
    return d, cases


def test_check_is_clean_and_exits_0(fake_world, capsys):
    d, _ = fake_world
    assert cli.main(["check", "--requirements", str(d)]) == 0
    assert "2 requirements, 2 cases: 0 error(s)" in capsys.readouterr().out


def test_check_lists_every_error_and_exits_2(fake_world, capsys):
    d, cases = fake_world
    cases["extra"] = fake_case("extra", [])
    (d / "THSA-PER-001.yaml").write_text((d / "THSA-PER-001.yaml").read_text().replace("E_vmax_pct", "E_vmax"))
    assert cli.main(["check", "--requirements", str(d)]) == 2
    err = capsys.readouterr().err
    assert "unknown metric 'E_vmax'" in err and "case 'extra' verifies no requirement" in err
    assert "Traceback" not in err and "2 error(s)" in err


def test_run_passes_with_exit_0_and_plain_progress_lines(fake_world, tmp_path, capsys):
    d, _ = fake_world
    out = tmp_path / "out"
    assert cli.main(["run", "--requirements", str(d), "--out", str(out), "--jobs", "2"]) == 0
    text = capsys.readouterr().out
    assert "[1/2]" in text and "[2/2]" in text and "\r" not in text
    assert "2 passed, 0 failed" in text
    res = json.loads((out / "results.json").read_text())
    assert res["summary"]["passed"] == 2 and res["generated_at"]
    ET.parse(out / "junit.xml")


def test_run_with_a_failing_requirement_exits_1(fake_world, tmp_path):
    d, _ = fake_world
    p = d / "THSA-PER-001.yaml"
    p.write_text(p.read_text().replace("threshold: 40.0", "threshold: 30.0"))
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o")]) == 1
    res = json.loads((tmp_path / "o" / "results.json").read_text())
    r = {x["id"]: x for x in res["requirements"]}["THSA-PER-001"]
    assert r["status"] == "fail" and r["margin"] == pytest.approx(-1 / 30) and r["suspect"] is True
    assert {x["id"]: x for x in res["requirements"]}["THSA-SAF-003"]["suspect"] is False


def test_run_refuses_integrity_errors_and_unknown_ids_with_exit_2(fake_world, tmp_path, capsys):
    d, cases = fake_world
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o"), "--only", "THSA-SAF-033"]) == 2
    assert "did you mean 'THSA-SAF-003'" in capsys.readouterr().err
    cases.pop("hold")
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "verified_by names case 'hold', which does not exist" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_run_only_writes_the_selected_requirement(fake_world, tmp_path):
    d, _ = fake_world
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o"), "--only", "THSA-SAF-003"]) == 0
    res = json.loads((tmp_path / "o" / "results.json").read_text())
    assert [r["id"] for r in res["requirements"]] == ["THSA-SAF-003"] and [c["id"] for c in res["cases"]] == ["hold"]


def test_check_flags_stale_results(fake_world, tmp_path, capsys):
    d, _ = fake_world
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o")]) == 0
    p = d / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("threshold: 10.0", "threshold: 5.0"))
    capsys.readouterr()
    assert cli.main(["check", "--requirements", str(d), "--results", str(tmp_path / "o" / "results.json")]) == 0
    assert "stale: THSA-SAF-003: text, criteria or links changed" in capsys.readouterr().err


def test_progress_on_a_terminal_rewrites_one_line(fake_world, tmp_path, capsys, monkeypatch):
    d, _ = fake_world
    monkeypatch.setattr("sys.stdout.isatty", lambda: True)
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o"), "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "\r\033[K[1/2]" in out and "\r\033[K[2/2]" in out


def test_a_suspect_item_runs_and_is_flagged_in_every_report(fake_world, tmp_path):
    d, _ = fake_world
    p = d / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("The THSA shall do THSA-SAF-003.", "The THSA shall hold."))
    # passing evidence on an item changed since its review is not signed off: exit 3, not 0
    assert cli.main(["run", "--requirements", str(d), "--out", str(tmp_path / "o")]) == 3
    res = json.loads((tmp_path / "o" / "results.json").read_text())
    r = {x["id"]: x for x in res["requirements"]}["THSA-SAF-003"]
    assert r["suspect"] and r["status"] == "pass" and res["summary"]["suspect"] == 1
    suite = [s for s in ET.parse(tmp_path / "o" / "junit.xml").getroot() if s.get("name") == "THSA-SAF-003"][0]
    assert suite.find("properties/property[@name='suspect']").get("value") == "true"
    for name in ("traceability.html", "coverage.html"):
        html = (tmp_path / "o" / name).read_text()
        row = html[html.index("THSA-SAF-003"):][:600]
        assert "suspect" in row, name


def test_an_unwritable_out_dir_is_a_clean_input_error(fake_world, tmp_path, capsys):
    d, _ = fake_world
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert cli.main(["run", "--requirements", str(d), "--out", str(blocker / "reports")]) == 2
    captured = capsys.readouterr()
    assert "cannot write the reports there" in captured.err and "Traceback" not in captured.err
    assert "[1/2]" not in captured.out  # refused before running any case


@pytest.mark.parametrize("command", ["run", "explore", "campaign"])
def test_help_states_the_exit_statuses_the_command_returns(command, capsys):
    """The help is built from evaluate.EXIT, the mapping the commands return by: 3 and 4 are in it."""
    from thsa_verify.verification.evidence.evaluate import ERROR, EXIT, FAIL, INCONCLUSIVE

    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert f"{EXIT[FAIL]} when one fails, 2 on bad input, {EXIT[INCONCLUSIVE]} when nothing fails but some evidence is " \
           f"inconclusive" in text and f"{EXIT[ERROR]} when nothing fails but some evidence is an error" in text
    assert "1 otherwise" not in text
