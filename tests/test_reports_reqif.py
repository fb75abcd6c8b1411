"""`verify export --reqif` as real ReqIF consumers read it: the reqif library and StrictDoc."""
from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from thsa_verify.verification.cli import app as cli
from thsa_verify.verification.requirements.items import load_requirements


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    path = tmp_path_factory.mktemp("reqif") / "thsa.reqif"
    assert cli.main(["export", "--reqif", str(path)]) == 0
    return path


def test_export_writes_no_empty_attribute_value(exported):
    text = exported.read_text(encoding="utf-8")
    assert 'THE-VALUE=""' not in text
    unreviewed = [r for r in load_requirements().requirements if not r.reviewed or r.justification is None]
    assert unreviewed, "the shipped set has items without a justification: the case the empty values came from"


def test_export_round_trips_through_the_reqif_library(exported):
    from reqif.parser import ReqIFParser
    from reqif.unparser import ReqIFUnparser

    reqs = {r.id: r for r in load_requirements().requirements}
    bundle = ReqIFParser.parse(str(exported))
    content = bundle.core_content.req_if_content
    names = {a.identifier: a.long_name for t in content.spec_types for a in (getattr(t, "attribute_definitions", None) or [])}
    by_id = {}
    for o in content.spec_objects:
        values = {names[a.definition_ref]: a.value for a in o.attributes}
        by_id[values["ReqIF.ForeignID"]] = values
    assert set(reqs) <= set(by_id)
    for rid, r in reqs.items():
        assert by_id[rid]["ReqIF.Text"] == r.text and by_id[rid]["ReqIF.Name"] == r.title
        assert by_id[rid].get("ReviewStamp") == r.reviewed
        assert ("Justification" in by_id[rid]) == (r.justification is not None)
    again = ReqIFUnparser.unparse(bundle)
    assert ReqIFParser.parse_from_string(again).core_content.req_if_content.spec_objects.__len__() == len(content.spec_objects)


@pytest.mark.skipif(shutil.which("strictdoc") is None, reason="StrictDoc is not installed (pip install strictdoc)")
def test_strictdoc_imports_every_requirement(exported, tmp_path):
    out = tmp_path / "sdoc"
    proc = subprocess.run(["strictdoc", "convert", str(exported), str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    docs = list(out.rglob("*.sdoc"))
    assert docs, "StrictDoc wrote no document"
    uids = set(re.findall(r"^UID: (\S+)$", "\n".join(d.read_text(encoding="utf-8") for d in docs), re.MULTILINE))
    assert uids == {r.id for r in load_requirements().requirements}
