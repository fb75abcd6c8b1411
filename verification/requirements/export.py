"""Export requirement items and their links for requirement tools: ReqIF (DOORS, Polarion, StrictDoc) and CSV.

An attribute with nothing to say (no review stamp yet, no justification) is left out of the spec
object rather than written as an empty ``THE-VALUE=""``: ReqIF allows a missing value, and real
importers (StrictDoc) reject empty fields.
"""
from __future__ import annotations

import csv
import html
import io
from datetime import datetime, timezone
from pathlib import Path
from typing import Mapping

from thsa_verify.verification.requirements.fingerprint import digest
from thsa_verify.verification.requirements.items import Requirement

COLUMNS = ("id", "title", "type", "level", "method", "source", "text", "rationale", "parents", "verified_by",
           "criteria", "reviewed", "suspect", "justification")
# ReqIF attribute -> how to read it from an item. ReqIF.* are the standard names tools map on import.
REQIF_ATTRIBUTES = (
    ("ReqIF.ForeignID", lambda r: r.id),
    ("ReqIF.Name", lambda r: r.title),
    ("ReqIF.Text", lambda r: r.text),
    ("Rationale", lambda r: r.rationale),
    ("Type", lambda r: r.type),
    ("Level", lambda r: r.level),
    ("VerificationMethod", lambda r: r.method),
    ("Source", lambda r: r.source),
    ("AcceptanceCriteria", lambda r: "; ".join(c.describe() for c in r.criteria)),
    ("VerifiedBy", lambda r: ", ".join(r.verified_by)),
    ("ReviewStamp", lambda r: r.reviewed or ""),
    ("Justification", lambda r: "" if r.justification is None else f"{r.justification.reason} (approved by {r.justification.approved_by})"),
)

CASE_ATTRIBUTES = (
    ("ReqIF.ForeignID", lambda c: c.id),
    ("ReqIF.Name", lambda c: str(getattr(c, "title", ""))),
    ("Kind", lambda c: str(getattr(c, "kind", ""))),
    ("Configuration", lambda c: str(getattr(c, "config", ""))),
    ("File", lambda c: Path(getattr(c, "path", "")).name),
)


def _row(r: Requirement, suspects: dict) -> dict:
    return {
        "id": r.id, "title": r.title, "type": r.type, "level": r.level, "method": r.method, "source": r.source,
        "text": r.text, "rationale": r.rationale, "parents": ";".join(r.parents), "verified_by": ";".join(r.verified_by),
        "criteria": "; ".join(c.describe() for c in r.criteria), "reviewed": r.reviewed or "",
        "suspect": "yes" if r.id in suspects else "no",
        "justification": "" if r.justification is None else r.justification.reason,
    }


def to_csv(reqs: list[Requirement], suspects: dict | None = None) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in sorted(reqs, key=lambda r: r.id):
        w.writerow(_row(r, suspects or {}))
    return buf.getvalue()


def _ident(kind: str, key: str) -> str:
    return f"_{kind}-{digest(key, 12)}"


def to_reqif(reqs: list[Requirement], cases: Mapping | None = None, title: str = "THSA requirements") -> str:
    """ReqIF 1.2 XML: one SPEC-OBJECT per item and per linked test case, a 'derives from'
    SPEC-RELATION per parent link and a 'verified by' one per case link, and one SPECIFICATION
    whose hierarchy follows the derivation tree."""
    from reqif.models.reqif_core_content import ReqIFCoreContent
    from reqif.models.reqif_data_type import ReqIFDataTypeDefinitionString
    from reqif.models.reqif_namespace_info import ReqIFNamespaceInfo
    from reqif.models.reqif_req_if_content import ReqIFReqIFContent
    from reqif.models.reqif_reqif_header import ReqIFReqIFHeader
    from reqif.models.reqif_spec_hierarchy import ReqIFSpecHierarchy
    from reqif.models.reqif_spec_object import ReqIFSpecObject, SpecObjectAttribute
    from reqif.models.reqif_spec_object_type import ReqIFSpecObjectType, SpecAttributeDefinition
    from reqif.models.reqif_spec_relation import ReqIFSpecRelation
    from reqif.models.reqif_spec_relation_type import ReqIFSpecRelationType
    from reqif.models.reqif_specification import ReqIFSpecification
    from reqif.models.reqif_specification_type import ReqIFSpecificationType
    from reqif.models.reqif_types import SpecObjectAttributeType
    from reqif.object_lookup import ReqIFObjectLookup
    from reqif.reqif_bundle import ReqIFBundle
    from reqif.unparser import ReqIFUnparser

    now = datetime.now(timezone.utc).replace(microsecond=0).isoformat()
    string_type = ReqIFDataTypeDefinitionString(identifier="_DT-STRING", long_name="String", max_length="100000", last_change=now)
    attr_defs = [SpecAttributeDefinition.create(SpecObjectAttributeType.STRING, _ident("AD", name), string_type.identifier, name)
                 for name, _ in REQIF_ATTRIBUTES]
    for a in attr_defs:
        a.last_change = now
    obj_type = ReqIFSpecObjectType(identifier="_SOT-REQUIREMENT", long_name="Requirement", last_change=now,
                                   attribute_definitions=attr_defs)
    rel_type = ReqIFSpecRelationType(identifier="_SRT-DERIVES", long_name="derives from (child -> parent)", last_change=now)
    ver_type = ReqIFSpecRelationType(identifier="_SRT-VERIFIED-BY", long_name="verified by (requirement -> test case)", last_change=now)
    case_defs = [SpecAttributeDefinition.create(SpecObjectAttributeType.STRING, _ident("AD", "case." + name), string_type.identifier, name)
                 for name, _ in CASE_ATTRIBUTES]
    for a in case_defs:
        a.last_change = now
    case_type = ReqIFSpecObjectType(identifier="_SOT-TESTCASE", long_name="Test case", last_change=now,
                                    attribute_definitions=case_defs)
    spec_type = ReqIFSpecificationType(identifier="_ST-SPEC", long_name="Requirements specification", last_change=now)

    by_id = {r.id: r for r in reqs}
    objects = []
    for r in sorted(reqs, key=lambda r: r.id):
        attrs = [SpecObjectAttribute(SpecObjectAttributeType.STRING, d.identifier, value)
                 for d, (_, get) in zip(attr_defs, REQIF_ATTRIBUTES) if (value := get(r))]  # no empty THE-VALUE
        objects.append(ReqIFSpecObject(identifier=_ident("SO", r.id), attributes=attrs, spec_object_type=obj_type.identifier,
                                       long_name=html.escape(r.id), last_change=now))
    relations = [ReqIFSpecRelation(identifier=_ident("SR", f"{r.id}->{p}"), relation_type_ref=rel_type.identifier,
                                   source=_ident("SO", r.id), target=_ident("SO", p), last_change=now)
                 for r in sorted(reqs, key=lambda r: r.id) for p in sorted(r.parents) if p in by_id]

    cases = cases or {}
    linked = sorted({cid for r in reqs for cid in r.verified_by if cid in cases})
    for cid in linked:
        attrs = [SpecObjectAttribute(SpecObjectAttributeType.STRING, d.identifier, value)
                 for d, (_, get) in zip(case_defs, CASE_ATTRIBUTES) if (value := get(cases[cid]))]
        objects.append(ReqIFSpecObject(identifier=_ident("TC", cid), attributes=attrs, spec_object_type=case_type.identifier,
                                       long_name=html.escape(cid), last_change=now))
    relations += [ReqIFSpecRelation(identifier=_ident("SV", f"{r.id}->{cid}"), relation_type_ref=ver_type.identifier,
                                    source=_ident("SO", r.id), target=_ident("TC", cid), last_change=now)
                  for r in sorted(reqs, key=lambda r: r.id) for cid in sorted(r.verified_by) if cid in cases]

    kids: dict[str, list[str]] = {}
    for r in reqs:
        for p in r.parents:
            kids.setdefault(p, []).append(r.id)

    def node(rid: str, level: int, trail: tuple) -> ReqIFSpecHierarchy:
        children = [node(k, level + 1, trail + (k,)) for k in sorted(set(kids.get(rid, []))) if k not in trail]
        return ReqIFSpecHierarchy(identifier=_ident("SH", "/".join(trail)), spec_object=_ident("SO", rid), level=level,
                                  children=children or None, last_change=now)

    roots = sorted(r.id for r in reqs if not any(p in by_id for p in r.parents))
    spec = ReqIFSpecification(identifier="_SPEC-THSA", long_name=html.escape(title), specification_type=spec_type.identifier,
                              children=[node(rid, 1, (rid,)) for rid in roots], last_change=now)
    content = ReqIFReqIFContent(data_types=[string_type], spec_types=[obj_type, case_type, rel_type, ver_type, spec_type], spec_objects=objects,
                                spec_relations=relations, specifications=[spec], spec_relation_groups=[])
    header = ReqIFReqIFHeader(identifier="_HEADER-THSA", creation_time=now, req_if_tool_id="thsa-verify",
                              req_if_version="1.0", source_tool_id="thsa-verify", title=html.escape(title))
    bundle = ReqIFBundle(namespace_info=ReqIFNamespaceInfo.create_default(), req_if_header=header,
                         core_content=ReqIFCoreContent(content), tool_extensions_tag_exists=False,
                         lookup=ReqIFObjectLookup.empty(), exceptions=[])
    return ReqIFUnparser.unparse(bundle)


def write(path: Path, text: str) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text, encoding="utf-8")
