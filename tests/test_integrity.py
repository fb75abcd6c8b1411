"""Integrity checks: every problem at once, with file, line and field; suspect links; review stamps."""
from __future__ import annotations

from pathlib import Path

import yaml
from test_requirements_support import crit, fake_case, write_item

from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.cli.requirements import restamp_text
from thsa_verify.verification.requirements.fingerprint import review_stamp
from thsa_verify.verification.requirements.integrity import check
from thsa_verify.verification.requirements.items import load_requirements


def msgs(checked, level="error"):
    return [str(p) for p in checked.problems if p.level == level]


def stamp_all(directory: Path) -> None:
    for r in load_requirements(directory).requirements:
        r.path.write_text(restamp_text(r.path.read_text(), review_stamp(r)))


def small_tree(d: Path):
    write_item(d, "THSA-SAF-001", criteria=None)
    write_item(d, "THSA-SAF-011", parents=["THSA-SAF-001"], criteria=[crit("detected", "==", True, "")], verified_by=["jam"])
    write_item(d, "THSA-SAF-003", criteria=[crit()], verified_by=["hold"])
    stamp_all(d)
    return {"jam": fake_case("jam", ["THSA-SAF-011"]), "hold": fake_case("hold", ["THSA-SAF-003"])}


def test_a_consistent_tree_is_clean(tmp_path):
    checked = check(tmp_path, cases=small_tree(tmp_path))
    assert checked.problems == [] and checked.suspects == {}


def test_duplicate_id_names_both_files(tmp_path):
    cases = small_tree(tmp_path)
    (tmp_path / "zz-copy.yaml").write_text((tmp_path / "THSA-SAF-003.yaml").read_text())
    (m,) = msgs(check(tmp_path, cases=cases))
    assert "zz-copy.yaml" in m and "duplicate id 'THSA-SAF-003'" in m and "THSA-SAF-003.yaml:1" in m


def test_broken_links_are_reported_both_ways_and_all_at_once(tmp_path):
    cases = small_tree(tmp_path)
    write_item(tmp_path, "THSA-SAF-003", criteria=[crit()], verified_by=["hold", "no-such-case-xyz"], parents=["THSA-SAF-00"])
    cases["orphan"] = fake_case("orphan", ["THSA-SAF-999"])
    cases["quiet"] = fake_case("quiet", [])
    found = msgs(check(tmp_path, cases=cases))
    assert any("no-such-case-xyz" in m and "field 'verified_by'" in m and "THSA-SAF-003.yaml:" in m for m in found)
    assert any("parent 'THSA-SAF-00'" in m and "did you mean" in m for m in found)
    assert any("'orphan' verifies 'THSA-SAF-999'" in m and "/cases/orphan.yaml:7" in m for m in found)
    assert any("case 'quiet' verifies no requirement" in m for m in found)
    assert len(found) == 4


def test_links_must_agree_in_both_directions(tmp_path):
    cases = small_tree(tmp_path)
    cases["hold"] = fake_case("hold", [])
    cases["jam"] = fake_case("jam", ["THSA-SAF-011", "THSA-SAF-003"])
    found = msgs(check(tmp_path, cases=cases))
    assert any("verified_by case 'hold', but that case's verifies does not list" in m for m in found)
    assert any("case 'jam' verifies 'THSA-SAF-003', but 'THSA-SAF-003' does not list 'jam'" in m for m in found)


def test_derivation_cycle_is_reported_once_with_its_path(tmp_path):
    cases = small_tree(tmp_path)
    write_item(tmp_path, "THSA-SAF-001", parents=["THSA-SAF-011"])
    found = [m for m in msgs(check(tmp_path, cases=cases)) if "cycle" in m]
    assert found == [f"{tmp_path / 'THSA-SAF-001.yaml'}:{_line(tmp_path / 'THSA-SAF-001.yaml', 'parents')}: error: field 'parents': "
                     "derivation cycle: THSA-SAF-001 -> THSA-SAF-011 -> THSA-SAF-001 [cycle]"]


def _line(path: Path, key: str) -> int:
    return [n for n, t in enumerate(path.read_text().splitlines(), 1) if t.startswith(key + ":")][0]


def test_a_requirement_verified_by_nothing_is_an_error(tmp_path):
    cases = small_tree(tmp_path)
    write_item(tmp_path, "THSA-FUN-009")
    (m,) = msgs(check(tmp_path, cases=cases))
    assert "THSA-FUN-009.yaml" in m and "verified by nothing" in m


def test_editing_normative_content_makes_the_item_and_its_links_suspect(tmp_path):
    cases = small_tree(tmp_path)
    p = tmp_path / "THSA-SAF-001.yaml"
    p.write_text(p.read_text().replace("The THSA shall do THSA-SAF-001.", "The THSA shall freeze."))
    checked = check(tmp_path, cases=cases)
    assert msgs(checked) == []
    assert set(checked.suspects) == {"THSA-SAF-001", "THSA-SAF-011"}
    assert "changed (text, criteria, links" in checked.suspects["THSA-SAF-001"][0]
    assert "link to parent 'THSA-SAF-001' is suspect" in checked.suspects["THSA-SAF-011"][0]
    assert any("suspect" in m for m in msgs(checked, "warning"))


def test_editing_only_title_or_rationale_is_not_suspect(tmp_path):
    cases = small_tree(tmp_path)
    p = tmp_path / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("title: THSA-SAF-003 title", "title: Better title").replace("rationale: because", "rationale: why"))
    assert check(tmp_path, cases=cases).suspects == {}


def test_changing_a_threshold_is_suspect(tmp_path):
    cases = small_tree(tmp_path)
    p = tmp_path / "THSA-SAF-003.yaml"
    p.write_text(p.read_text().replace("threshold: 10.0", "threshold: 12.0"))
    assert list(check(tmp_path, cases=cases).suspects) == ["THSA-SAF-003"]


def test_review_restamps_only_the_reviewed_line(tmp_path, capsys):
    write_item(tmp_path, "THSA-SAF-003", justification={"reason": "waived for test", "approved_by": "me"})
    p = tmp_path / "THSA-SAF-003.yaml"
    p.write_text("# keep this comment\n" + p.read_text() + "reviewed: 0123456789abcdef   \n")
    before = p.read_text()
    (tmp_path / "cases").mkdir()
    assert cli.main(["review", "THSA-SAF-003", "--requirements", str(tmp_path), "--cases", str(tmp_path / "cases")]) == 0
    after = p.read_text()
    diff = [(a, b) for a, b in zip(before.splitlines(), after.splitlines()) if a != b]
    (req,) = load_requirements(tmp_path).requirements
    assert diff == [("reviewed: 0123456789abcdef   ", f'reviewed: "{review_stamp(req)}"')]
    assert len(before.splitlines()) == len(after.splitlines())
    assert "THSA-SAF-003: reviewed" in capsys.readouterr().out


def test_restamp_appends_a_reviewed_line_when_absent():
    assert restamp_text("id: X\ntitle: t", "0" * 16) == "id: X\ntitle: t\nreviewed: \"" + "0" * 16 + "\"\n"


def test_review_of_an_unknown_id_is_a_clean_input_error(tmp_path, capsys):
    write_item(tmp_path, "THSA-SAF-003", justification={"reason": "w", "approved_by": "me"})
    (tmp_path / "cases").mkdir()
    assert cli.main(["review", "THSA-SAF-033", "--requirements", str(tmp_path), "--cases", str(tmp_path / "cases")]) == 2
    assert "did you mean 'THSA-SAF-003'" in capsys.readouterr().err


def test_shipped_requirements_are_reviewed():
    loaded = load_requirements()
    stale = [r.id for r in loaded.requirements if r.reviewed != review_stamp(r)]
    assert stale == []


def test_syntax_error_in_shipped_copy_exits_2_with_the_file_name(tmp_path, capsys):
    d = tmp_path / "reqs"
    d.mkdir()
    write_item(d, "THSA-SAF-003", criteria=[crit()], verified_by=["hold"])
    (d / "THSA-SAF-003.yaml").write_text((d / "THSA-SAF-003.yaml").read_text() + "\n  : : [\n")
    (tmp_path / "cases").mkdir()
    assert cli.main(["check", "--requirements", str(d), "--cases", str(tmp_path / "cases")]) == 2
    err = capsys.readouterr().err
    assert "THSA-SAF-003.yaml" in err and "Traceback" not in err


def test_case_file_yaml_is_plain_data():
    # the fake cases used above are data only: guard against a helper that mutates shared state
    assert yaml.safe_load(yaml.safe_dump(fake_case("a", ["X"]).raw)) == {"id": "a", "verifies": ["X"], "fake_metrics": {}}


def test_an_unparsable_file_gives_one_error_not_a_cascade_of_broken_links(tmp_path):
    cases = small_tree(tmp_path)
    p = tmp_path / "THSA-SAF-001.yaml"
    p.write_text(p.read_text() + "\n  : : [\n")
    found = msgs(check(tmp_path, cases=cases))
    assert len(found) == 1 and "THSA-SAF-001.yaml" in found[0] and "YAML syntax error" in found[0]


def test_one_bad_case_file_is_one_error_and_the_other_cases_still_load(tmp_path):
    """A YAML typo in one case file used to make every case unloadable: 0 cases and a broken-link error on
    every item naming any case. Now it is one error at its file and line; the rest is checked as usual."""
    import shutil

    root = Path(__file__).resolve().parents[1]
    req, cases = tmp_path / "requirements", tmp_path / "cases"
    shutil.copytree(root / "requirements", req)
    shutil.copytree(root / "verification" / "cases", cases, ignore=shutil.ignore_patterns("found"))
    bad = cases / "paper-5.3-jam.yaml"
    bad.write_text(bad.read_text() + "duration_s: [\n")
    checked = check(req, cases)
    errors = [p for p in checked.problems if p.level == "error"]
    assert [(p.code, Path(p.path).name) for p in errors] == [("bad-case", "paper-5.3-jam.yaml")]
    assert errors[0].line is not None and str(bad) not in errors[0].message   # the location is printed once
    assert len(checked.cases) == len(list(cases.glob("*.yaml"))) - 1


def test_weakening_a_linked_case_or_the_exploration_makes_the_item_suspect(tmp_path, monkeypatch):
    """The review found the load-path failure case cut from 29 kN to 2.9 kN with SAF-002 still reviewed and
    green. A stamp covers what the evidence runs: a case's scenario and the item's exploration domain; a
    case's title is not normative."""
    import shutil

    root = Path(__file__).resolve().parents[1]
    shutil.copytree(root / "requirements", tmp_path / "requirements")
    shutil.copytree(root / "verification" / "cases", tmp_path / "cases")
    (tmp_path / "thsa-verify.toml").write_text('[project]\nname = "t"\nrequirements = "requirements"\ncases = "cases"\n')
    monkeypatch.setenv("THSA_VERIFY_PROJECT", str(tmp_path))
    req = tmp_path / "requirements"
    stamp_all(req)
    assert check(req, tmp_path / "cases").suspects == {}
    case = tmp_path / "cases" / "paper-5.3-load-path-failure.yaml"
    text = case.read_text()
    case.write_text(text.replace("title:", "title: (retitled)", 1))
    assert check(req, tmp_path / "cases").suspects == {}                       # a title says nothing of the run
    assert "value: 29000.0" in text
    case.write_text(text.replace("value: 29000.0", "value: 2900.0", 1))
    suspects = check(req, tmp_path / "cases").suspects
    assert "THSA-SAF-002" in suspects and "linked case's scenario" in suspects["THSA-SAF-002"][0]
    case.write_text(text)
    assert check(req, tmp_path / "cases").suspects == {}
    item = req / "THSA-SAF-003.yaml"
    y = item.read_text()
    assert "examples: {ci: 30, deep: 2000}" in y
    item.write_text(y.replace("examples: {ci: 30, deep: 2000}", "examples: {ci: 3, deep: 20}"))
    assert "THSA-SAF-003" in check(req, tmp_path / "cases").suspects          # a thinner exploration is reviewed
