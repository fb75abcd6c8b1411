"""Fingerprints: review stamps of requirement items and evidence fingerprints of verdicts.

A review stamp hashes an item's *normative* content only: its text, criteria, links (parents and
verified_by) and justification. Editing the title or the rationale does not make an item suspect;
changing what it demands, or what it is traced to, does.
"""
from __future__ import annotations

import hashlib
import json
from typing import Any

from thsa_verify.verification.requirements.items import Requirement

STAMP_LENGTH = 16


def canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str)


def digest(obj: Any, length: int | None = None) -> str:
    h = hashlib.sha256(canonical(obj).encode("ascii")).hexdigest()
    return h[:length] if length else h


def normative_content(req: Requirement) -> dict:
    j = req.justification
    return {
        "text": " ".join(req.text.split()),
        "criteria": [c.normative() for c in req.criteria],
        "parents": sorted(req.parents),
        "verified_by": sorted(req.verified_by),
        "justification": None if j is None else {"reason": j.reason, "approved_by": j.approved_by, "reference": j.reference},
    }


def review_stamp(req: Requirement) -> str:
    """The value ``verify review`` writes to the item's ``reviewed:`` field."""
    return digest(normative_content(req), STAMP_LENGTH)


def case_definition_fingerprint(raw: dict) -> str:
    """Fingerprint of a case definition (its YAML mapping), independent of key order."""
    return digest(raw, STAMP_LENGTH)


def verdict_fingerprint(requirement_stamp: str, case_fp: str, evidence_fp: str) -> str:
    """What one requirement x case verdict was computed from."""
    return digest({"requirement": requirement_stamp, "case": case_fp, "evidence": evidence_fp}, STAMP_LENGTH)
