"""`verify review ID --by NAME`: reviewer and date recorded; a suspect item shows what changed since its review."""
from __future__ import annotations

import json
import shutil
import subprocess

import pytest

from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.requirements.fingerprint import content_diff, review_info, review_record_path
from thsa_verify.verification.requirements.items import default_requirements_dir, load_requirements


def _copy(tmp_path):
    d = tmp_path / "req"
    shutil.copytree(default_requirements_dir(), d, ignore=shutil.ignore_patterns("__init__.py", "__pycache__"))
    return d


def _item(d, rid):
    return next(r for r in load_requirements(d).requirements if r.id == rid)


def test_review_records_the_reviewer_and_the_date_and_the_report_shows_the_change(tmp_path, capsys):
    d = _copy(tmp_path)
    args = ["--requirements", str(d)]
    assert cli.main(["review", "THSA-SAF-003", "--by", "A. Reviewer", *args]) == 0
    assert "by A. Reviewer on " in capsys.readouterr().out
    req = _item(d, "THSA-SAF-003")
    record = json.loads(review_record_path(req).read_text())["reviews"][-1]
    assert record["by"] == "A. Reviewer" and record["stamp"] == req.reviewed and len(record["date"]) == 10
    info = review_info(req)
    assert info["by"] == "A. Reviewer" and not info["changed"] and info["diff"] is None
    req.path.write_text(req.path.read_text().replace("threshold: 10.0", "threshold: 12.0"))
    info = review_info(_item(d, "THSA-SAF-003"))
    assert info["changed"] and info["by"] == "A. Reviewer" and "review record" in info["diff_source"]
    (row,) = info["diff"]
    assert row["field"] == "criteria" and "12.0" in row["added"][0] and "10.0" in row["removed"][0]


def test_review_refuses_an_empty_reviewer(tmp_path, capsys):
    d = _copy(tmp_path)
    assert cli.main(["review", "THSA-SAF-003", "--by", " ", "--requirements", str(d)]) == 2
    assert "--by" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_without_a_record_the_reviewed_version_comes_from_git_history(tmp_path):
    d = _copy(tmp_path)
    (d / "reviews" / "THSA-SAF-011.json").unlink(missing_ok=True)  # the shipped item may carry a record: this test is without
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(d)]
    subprocess.run(git[:5] + ["init", "-q", str(d)], check=True)
    subprocess.run(git + ["add", "."], check=True)
    subprocess.run(git + ["commit", "-q", "-m", "reviewed items"], check=True)
    req = _item(d, "THSA-SAF-011")
    req.path.write_text(req.path.read_text().replace("within 0.4 s", "within 0.5 s", 1))  # the text, not the scope decision
    info = review_info(_item(d, "THSA-SAF-011"))
    assert info["changed"] and info["by"] is None and info["diff_source"].startswith("git commit ")
    (row,) = info["diff"]
    assert row["field"] == "text" and ["-", "0.4"] in [list(w) for w in row["words"]] and ["+", "0.5"] in [list(w) for w in row["words"]]


def test_content_diff_walks_whatever_the_stamp_covers():
    old = {"text": "a b c", "parents": ["X"], "parameters": {"k": 1}}
    new = {"text": "a B c", "parents": ["X", "Y"], "parameters": {"k": 2}}
    rows = {r["field"]: r for r in content_diff(old, new)}
    assert rows["text"]["words"] == [("=", "a"), ("-", "b"), ("+", "B"), ("=", "c")]
    assert rows["parents"]["added"] == ["Y"] and rows["parents"]["removed"] == []
    assert rows["parameters"]["removed"] == ['{"k":1}'] and rows["parameters"]["added"] == ['{"k":2}']


def test_the_stamp_is_written_quoted_so_an_all_digit_stamp_reads_back_as_text():
    import yaml

    from thsa_verify.verification.cli.requirements import restamp_text

    for stamp in ("1234567890123456", "0000000000000e10"):
        text = restamp_text("id: THSA-SAF-003\nreviewed: 0123456789abcdef\ntitle: t\n", stamp)
        assert text.splitlines()[1] == f'reviewed: "{stamp}"' and text.splitlines()[2] == "title: t"
        assert yaml.safe_load(text)["reviewed"] == stamp
        assert yaml.safe_load(restamp_text("id: X\n", stamp))["reviewed"] == stamp
