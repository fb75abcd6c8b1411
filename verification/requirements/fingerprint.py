"""Fingerprints: review stamps of requirement items and evidence fingerprints of verdicts.

A review stamp hashes an item's *normative* content only: its text, criteria, links (parents and
verified_by), justification, the parameters its thresholds rest on (depends_on), its exploration domain
and scope decisions, and the definitions of the cases it is verified on. Editing the title or the
rationale does not make an item suspect; changing what it demands, what it is traced to, or what that
evidence runs, does.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from thsa_verify.verification.requirements.items import Requirement

STAMP_LENGTH = 16


def canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str)


def digest(obj: Any, length: int | None = None) -> str:
    h = hashlib.sha256(canonical(obj).encode("ascii")).hexdigest()
    return h[:length] if length else h


def parameter_values(keys: tuple[str, ...]) -> dict:
    """{key: [value, unit]} of the model parameters an item's criteria rest on (its ``depends_on``), in
    every configuration of the model (None where a configuration lacks the key): a change of the
    parameter file there changes the item's stamp, so the item turns suspect until it is reviewed."""
    try:
        from thsa_verify.model.params import ConfigError, config_dirs, load_config
    except ImportError:  # the verification side without the model: the item text alone
        return {}
    names = sorted({p.stem for d in config_dirs() for p in Path(d).glob("*.yaml")})
    out: dict = {}
    for name in names:
        try:
            cfg = load_config(name)
        except ConfigError:
            continue
        for k in keys:
            p = cfg.params.get(k)
            out.setdefault(k, {})[name] = None if p is None else [p.value, p.unit]
    return out


UNSTAMPED_CASE_KEYS = ("title", "description")   # what a case says about itself, not what it runs


_CASE_FP: dict = {}   # (path, mtime) -> fingerprint: items share cases, and the stamp is checked often


def case_definitions(ids) -> dict:
    """{case id: fingerprint of what the case runs (its definition less its title), None when it cannot be
    read}: a change of the scenario an item is verified on (a lighter load, a later fault, a shorter run)
    changes the item's stamp, so weakened evidence turns the item suspect until it is reviewed."""
    try:
        from thsa_verify.verification.errors import InputError
        from thsa_verify.verification.evidence.cases import project_cases_dir, read_case_file
    except ImportError:  # the requirement side without the case loader: the item alone
        return {}
    out: dict = {}
    d = project_cases_dir()
    for cid in sorted(set(ids)):
        path = d / f"{cid}.yaml"
        try:
            key = (str(path), path.stat().st_mtime_ns)
        except OSError:
            out[cid] = None
            continue
        if key not in _CASE_FP:
            try:
                raw = read_case_file(path).raw
                _CASE_FP[key] = case_definition_fingerprint({k: v for k, v in raw.items() if k not in UNSTAMPED_CASE_KEYS})
            except InputError:
                _CASE_FP[key] = None
        out[cid] = _CASE_FP[key]
    return out


def normative_content(req: Requirement) -> dict:
    j = req.justification
    out = {
        "text": " ".join(req.text.split()),
        "criteria": [c.normative() for c in req.criteria],
        "parents": sorted(req.parents),
        "verified_by": sorted(req.verified_by),
        "justification": None if j is None else {"reason": j.reason, "approved_by": j.approved_by, "reference": j.reference},
    }
    # Issue 11 (additive: items without these fields keep their stamps): the parameters the criteria's
    # thresholds rest on, and the waiver of evidence that no mutant fails.
    if getattr(req, "depends_on", ()):
        out["depends_on"] = parameter_values(tuple(sorted(req.depends_on)))
    if getattr(req, "mutation_justification", None):
        out["mutation_justification"] = req.mutation_justification
    if getattr(req, "model_evidence", None):
        out["model_evidence"] = req.model_evidence
    # What the evidence is run on, and where it is explored: a narrowed exploration domain, a scope decision
    # or a case's changed scenario is a change of the verification, reviewed like one of the item's text.
    out["cases"] = case_definitions(list(req.verified_by) + [cid for c in req.criteria for cid in (c.cases or ())])
    if getattr(req, "explore", None):
        out["exploration"] = req.explore
    if getattr(req, "scope_decisions", ()):
        out["scope_decisions"] = [dict(d) if isinstance(d, dict) else d for d in req.scope_decisions]
    return out


def review_stamp(req: Requirement) -> str:
    """The value ``verify review`` writes to the item's ``reviewed:`` field."""
    return digest(normative_content(req), STAMP_LENGTH)


def case_definition_fingerprint(raw: dict) -> str:
    """Fingerprint of a case definition (its YAML mapping), independent of key order."""
    return digest(raw, STAMP_LENGTH)


def verdict_fingerprint(requirement_stamp: str, case_fp: str, evidence_fp: str) -> str:
    """What one requirement x case verdict was computed from."""
    return digest({"requirement": requirement_stamp, "case": case_fp, "evidence": evidence_fp}, STAMP_LENGTH)


# ---------------------------------------------------------------- review records: who reviewed what, and what changed since
# ``verify review ID --by NAME`` writes the stamp into the item's ``reviewed:`` line and appends a record
# to ``<requirements dir>/reviews/<ID>.json``: the stamp, the reviewer, the UTC date and the normative
# content that was reviewed. A suspect item (content no longer matches its stamp) is shown with the
# difference between that reviewed content and the current one. Items stamped before records existed
# fall back to the item file's git history: the newest committed version whose content has the stamp.
# The diff walks whatever keys ``normative_content`` holds, so content added to the stamp later
# (e.g. parameter coverage) is diffed without changes here.
REVIEWS_DIR = "reviews"


def review_record_path(req: Requirement) -> Path:
    return Path(req.path).parent / REVIEWS_DIR / f"{req.id}.json"


def read_review_records(req: Requirement) -> list[dict]:
    """Every review record of the item, oldest first ([] when there is none or it is unreadable)."""
    p = review_record_path(req)
    if not p.is_file():
        return []
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    recs = data.get("reviews") if isinstance(data, dict) else None
    return [r for r in recs or [] if isinstance(r, dict)]


def record_review(req: Requirement, by: str, when: str) -> dict:
    """Append a review record for ``req`` as it is now (call after the stamp was written)."""
    rec = {"stamp": review_stamp(req), "by": by, "date": when, "content": normative_content(req)}
    path = review_record_path(req)
    path.parent.mkdir(parents=True, exist_ok=True)
    records = read_review_records(req)
    records.append(rec)
    path.write_text(json.dumps({"id": req.id, "reviews": records}, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return rec


def _git(cwd: Path, *args: str) -> str | None:
    import subprocess

    try:
        proc = subprocess.run(["git", *args], cwd=str(cwd), capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout if proc.returncode == 0 else None


def reviewed_content_from_git(req: Requirement, max_commits: int = 40) -> tuple[dict, str] | None:
    """(normative content, short commit) of the newest committed version of the item's file whose
    content hashes to its ``reviewed:`` stamp; None outside git or when no version matches."""
    import yaml

    from thsa_verify.verification.requirements.items import parse_requirement

    path = Path(req.path).resolve()
    log = _git(path.parent, "log", f"-n{max_commits}", "--format=%H", "--", path.name)
    if not log:
        return None
    top = (_git(path.parent, "rev-parse", "--show-toplevel") or "").strip()
    if not top:
        return None
    rel = path.relative_to(Path(top).resolve()).as_posix()
    for commit in log.split():
        text = _git(path.parent, "show", f"{commit}:{rel}")
        if text is None:
            continue
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError:
            continue
        old, _ = parse_requirement(data, None, path)
        if old is not None and review_stamp(old) == req.reviewed:
            return normative_content(old), commit[:12]
    return None


def _words(old: str, new: str) -> list[tuple[str, str]]:
    """Word-level diff: [(op, text)] with op '=', '-' or '+'."""
    import difflib

    a, b = old.split(), new.split()
    out: list[tuple[str, str]] = []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(a=a, b=b, autojunk=False).get_opcodes():
        if tag == "equal":
            out.append(("=", " ".join(a[i1:i2])))
        else:
            if i2 > i1:
                out.append(("-", " ".join(a[i1:i2])))
            if j2 > j1:
                out.append(("+", " ".join(b[j1:j2])))
    return out


def _show(value: Any) -> str:
    return value if isinstance(value, str) else canonical(value)


def content_diff(old: dict, new: dict) -> list[dict]:
    """Per changed key of the normative content: ``{"field", "removed", "added", "words"}``; list
    values are compared item by item, text word by word."""
    out = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if a == b:
            continue
        row: dict = {"field": key, "removed": [], "added": [], "words": None}
        if isinstance(a, list) and isinstance(b, list):
            sa, sb = [_show(x) for x in a], [_show(x) for x in b]
            row["removed"] = [x for x in sa if x not in sb]
            row["added"] = [x for x in sb if x not in sa]
        elif isinstance(a, str) and isinstance(b, str):
            row["words"] = _words(a, b)
        else:
            row["removed"] = [] if a is None else [_show(a)]
            row["added"] = [] if b is None else [_show(b)]
        out.append(row)
    return out


def review_info(req: Requirement) -> dict:
    """What the reports show about an item's review: stamp, reviewer, date, and for an item changed
    since its review (suspect) the diff against the reviewed content and where that came from."""
    current = review_stamp(req)
    info: dict = {"stamp": req.reviewed, "current": current, "by": None, "date": None,
                  "changed": bool(req.reviewed) and req.reviewed != current, "diff": None, "diff_source": None}
    records = read_review_records(req)
    match = next((r for r in reversed(records) if r.get("stamp") == req.reviewed), None)
    if match is not None:
        info["by"], info["date"] = match.get("by"), match.get("date")
    if info["changed"]:
        if match is not None and isinstance(match.get("content"), dict):
            old, source = match["content"], f"review record of {match.get('date')} by {match.get('by')}"
        else:
            found = reviewed_content_from_git(req)
            old, source = (found[0], f"git commit {found[1]}") if found else (None, None)
        if old is not None:
            info["diff"], info["diff_source"] = content_diff(old, normative_content(req)), source
    return info
