"""Requirement items: one YAML file per item, loaded with a safe loader and checked against the schema.

Loading never stops at the first problem: :func:`load_requirements` returns every item it could
read together with every :class:`Problem` it found (file, line, field, message), so that
``verify check`` can list them all at once.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from thsa_verify.schema import Document, FileErrors, did_you_mean, load_yaml
from thsa_verify.verification.evidence.metric_registry import METRICS

TYPES = ("safety", "performance", "function", "interface")
LEVELS = ("system", "subsystem")
METHODS = ("test", "analysis", "inspection", "demonstration")  # ARP4754A verification methods
OPS = ("<=", "<", ">=", ">", "==", "!=")
ID_PATTERN = re.compile(r"^[A-Z][A-Z0-9]*(-[A-Z0-9]+)+$")

REQUIRED = ("id", "title", "text", "rationale", "type", "level", "method", "source")
OPTIONAL = ("parents", "criteria", "verified_by", "reviewed", "justification", "exploration",
            "mutation_justification", "scope_decision", "depends_on")
FIELDS = REQUIRED + OPTIONAL
CRITERION_REQUIRED = ("metric", "op", "threshold")
CRITERION_OPTIONAL = ("unit", "cases", "scale")
JUSTIFICATION_FIELDS = ("reason", "approved_by", "reference")
# A narrowing of the item after a counterexample (issue 11): what broke it, the text before and after, why.
SCOPE_DECISION_FIELDS = ("counterexample", "old", "new", "reason")


def default_requirements_dir() -> Path:
    """The active project's requirement items (:mod:`thsa_verify.verification.project`)."""
    from thsa_verify.verification import project

    return project.current().requirements


@dataclass(frozen=True)
class Problem:
    """One integrity finding. ``level`` is ``error`` (blocks a run, exit 2) or ``warning``."""

    level: str
    code: str
    message: str
    path: str | None = None
    line: int | None = None
    field: str | None = None
    item: str | None = None

    def __str__(self) -> str:
        where = ""
        if self.path:
            where = self.path + (f":{self.line}" if self.line else "") + ": "
        fld = f"field '{self.field}': " if self.field else ""
        return f"{where}{self.level}: {fld}{self.message} [{self.code}]"

    def sort_key(self) -> tuple:
        return (self.path or "", self.line or 0, self.code, self.message)


@dataclass(frozen=True)
class Criterion:
    """Machine-checkable acceptance: ``metric op threshold [unit]`` on the listed (or all) cases."""

    metric: str
    op: str
    threshold: Any
    unit: str
    cases: tuple[str, ...] = ()
    scale: float | None = None
    line: int | None = None

    def normative(self) -> dict:
        return {"metric": self.metric, "op": self.op, "threshold": self.threshold, "unit": self.unit,
                "cases": sorted(self.cases), "scale": self.scale}

    def describe(self) -> str:
        thr = f"'{self.threshold}'" if isinstance(self.threshold, str) else str(self.threshold).lower() \
            if isinstance(self.threshold, bool) else f"{self.threshold:g}"
        return f"{self.metric} {self.op} {thr}" + (f" {self.unit}" if self.unit else "")


@dataclass(frozen=True)
class Justification:
    reason: str
    approved_by: str
    reference: str = ""


@dataclass(frozen=True)
class Requirement:
    id: str
    title: str
    text: str
    rationale: str
    type: str
    level: str
    method: str
    source: str
    path: Path
    parents: tuple[str, ...] = ()
    criteria: tuple[Criterion, ...] = ()
    verified_by: tuple[str, ...] = ()
    reviewed: str | None = None
    justification: Justification | None = None
    explore: dict | None = None
    mutation_justification: str | None = None   # why no design-fault mutant should fail the evidence
    scope_decisions: tuple = ()                 # ({counterexample, old, new, reason}, ...)
    depends_on: tuple[str, ...] = ()            # model parameters the criteria's thresholds rest on
    lines: dict = field(default_factory=dict, compare=False, hash=False)

    def line(self, key: str) -> int | None:
        return self.lines.get(key)


@dataclass
class LoadResult:
    requirements: list[Requirement]
    problems: list[Problem]
    unreadable: set[str] = field(default_factory=set)  # file stems that could not be parsed at all


# ---------------------------------------------------------------- YAML with line numbers
def read_yaml(path: Path) -> tuple[Any, Document | None, Problem | None]:
    """Parse one file with the suite's loader (thsa_verify.schema). Returns (data, document, problem)."""
    try:
        doc = load_yaml(path)
    except FileErrors as exc:
        p = exc.first
        code = "yaml-syntax" if p.message.startswith("invalid YAML") else "unreadable"
        msg = p.message.replace("invalid YAML:", "YAML syntax error:", 1)
        return None, None, Problem("error", code, msg, str(path), p.line)
    return doc.data, doc, None


suggest = did_you_mean   # the suite's one did-you-mean (kept under its old name for the callers here)


# ---------------------------------------------------------------- schema
def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _string_list(value: Any, key: str, where: dict) -> tuple[tuple[str, ...], list[Problem]]:
    if value is None:
        return (), []
    if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
        return (), [Problem("error", "schema", "must be a list of ids (strings)", field=key, **where)]
    dups = sorted({v for v in value if value.count(v) > 1})
    probs = [Problem("error", "duplicate-link", f"'{d}' listed twice", field=key, **where) for d in dups]
    return tuple(value), probs


def _criterion(raw: Any, index: int, line: int | None, path: str, item: str | None,
               node=None) -> tuple[Criterion | None, list[Problem]]:
    fld = f"criteria[{index}]"
    where = {"path": path, "line": line, "item": item}
    if isinstance(raw, dict) and ("stl" in raw or "pattern" in raw):  # the STL form (verification/stl)
        from thsa_verify.verification.stl.criterion import parse_stl_criterion

        return parse_stl_criterion(raw, index, line, path, item, node)
    if not isinstance(raw, dict):
        return None, [Problem("error", "schema", "a criterion must be a mapping with metric, op, threshold, unit", field=fld, **where)]
    probs: list[Problem] = []
    for key in raw:
        if key not in CRITERION_REQUIRED + CRITERION_OPTIONAL:
            probs.append(Problem("error", "unknown-field", f"unknown field '{key}'{suggest(str(key), CRITERION_REQUIRED + CRITERION_OPTIONAL)}",
                                 field=f"{fld}.{key}", **where))
    for key in CRITERION_REQUIRED:
        if key not in raw:
            probs.append(Problem("error", "missing-field", f"missing required field '{key}'", field=f"{fld}.{key}", **where))
    if probs:
        return None, probs
    metric, op, threshold = raw["metric"], raw["op"], raw["threshold"]
    info = METRICS.get(metric) if isinstance(metric, str) else None
    if info is None:
        probs.append(Problem("error", "unknown-metric", f"unknown metric '{metric}'{suggest(str(metric), METRICS)}",
                             field=f"{fld}.metric", **where))
    if op not in OPS:
        probs.append(Problem("error", "schema", f"op '{op}' is not one of {', '.join(OPS)}", field=f"{fld}.op", **where))
    unit = raw.get("unit", "")
    unit = "" if unit is None else unit
    if not isinstance(unit, str):
        probs.append(Problem("error", "schema", "unit must be a string", field=f"{fld}.unit", **where))
    elif info is not None and unit.strip() != info.unit:
        probs.append(Problem("error", "unit-mismatch",
                             f"unit '{unit}' does not match the unit of metric '{metric}' ('{info.unit}')",
                             field=f"{fld}.unit", **where))
    if info is not None and op in OPS:
        if info.kind in ("bool", "str"):
            want = bool if info.kind == "bool" else str
            if op not in ("==", "!="):
                probs.append(Problem("error", "schema", f"metric '{metric}' is {info.kind}: use == or !=", field=f"{fld}.op", **where))
            if not isinstance(threshold, want):
                probs.append(Problem("error", "schema", f"threshold must be a {info.kind} for metric '{metric}'",
                                     field=f"{fld}.threshold", **where))
        elif not _is_number(threshold):
            probs.append(Problem("error", "schema", f"threshold must be a finite number for metric '{metric}'",
                                 field=f"{fld}.threshold", **where))
    scale = raw.get("scale")
    if scale is not None and not (_is_number(scale) and scale > 0):
        probs.append(Problem("error", "schema", "scale must be a positive number (normalises the margin)", field=f"{fld}.scale", **where))
    if (scale is None and _is_number(threshold) and threshold == 0 and op in ("<=", "<", ">=", ">")):
        probs.append(Problem("error", "schema", "threshold 0 cannot normalise the margin: declare 'scale' in the metric's unit",
                             field=f"{fld}.scale", **where))
    cases, cprobs = _string_list(raw.get("cases"), f"{fld}.cases", {"path": path, "line": line, "item": item})
    probs += cprobs
    if probs:
        return None, probs
    if isinstance(threshold, int) and not isinstance(threshold, bool):
        threshold = float(threshold) if info.kind == "float" else threshold
    return Criterion(metric, op, threshold, unit.strip(), cases, float(scale) if scale is not None else None, line), []


def parse_requirement(data: Any, doc: Document | None, path: Path) -> tuple[Requirement | None, list[Problem]]:
    """Validate one item's mapping. Returns the item (None when unusable) and all problems found."""
    spath = str(path)
    if not isinstance(data, dict):
        return None, [Problem("error", "schema", "a requirement file must hold one mapping (id, title, text, ...)", spath, 1)]
    lines = doc.top_lines() if doc is not None else {}
    item = data.get("id") if isinstance(data.get("id"), str) else None

    def at(key: str, code: str, msg: str, level: str = "error") -> Problem:
        return Problem(level, code, msg, spath, lines.get(key, 1 if key not in data else None), key, item)

    probs: list[Problem] = [Problem("error", "duplicate-key", d.message, spath, d.line, d.field, item)
                            for d in (doc.duplicates if doc is not None else [])]
    for key in data:
        if key not in FIELDS:
            probs.append(at(str(key), "unknown-field", f"unknown field '{key}'{suggest(str(key), FIELDS)}"))
    for key in REQUIRED:
        if key not in data or data[key] is None or (isinstance(data[key], str) and not data[key].strip()):
            probs.append(Problem("error", "missing-field", f"missing required field '{key}'", spath,
                                 lines.get(key, 1), key, item))
    for key in ("id", "title", "text", "rationale", "source", "type", "level", "method"):
        if key in data and data[key] is not None and not isinstance(data[key], str):
            probs.append(at(key, "schema", "must be a string"))
    if isinstance(data.get("id"), str) and not ID_PATTERN.match(data["id"]):
        probs.append(at("id", "schema", f"id '{data['id']}' must look like THSA-SAF-001 (capitals, digits, dashes)"))
    if isinstance(data.get("id"), str) and ID_PATTERN.match(data["id"]) and path.stem != data["id"]:
        probs.append(at("id", "file-name", f"file name '{path.name}' does not match id '{data['id']}' (expected {data['id']}.yaml)",
                        level="warning"))
    if isinstance(data.get("title"), str) and "\n" in data["title"].strip():
        probs.append(at("title", "schema", "title must be one line"))
    if isinstance(data.get("text"), str) and data["text"].strip() and "shall" not in data["text"]:
        probs.append(at("text", "schema", "requirement text must be a 'shall' statement"))
    for key, allowed in (("type", TYPES), ("level", LEVELS), ("method", METHODS)):
        v = data.get(key)
        if isinstance(v, str) and v not in allowed:
            probs.append(at(key, "schema", f"'{v}' is not one of {', '.join(allowed)}{suggest(v, allowed)}"))
    parents, p = _string_list(data.get("parents"), "parents", {"path": spath, "line": lines.get("parents"), "item": item})
    probs += p
    verified_by, p = _string_list(data.get("verified_by"), "verified_by", {"path": spath, "line": lines.get("verified_by"), "item": item})
    probs += p
    if item and item in parents:
        probs.append(at("parents", "cycle", f"'{item}' lists itself as a parent"))

    criteria: list[Criterion] = []
    raw_criteria = data.get("criteria")
    if raw_criteria is not None and not isinstance(raw_criteria, list):
        probs.append(at("criteria", "schema", "must be a list of criteria"))
    elif raw_criteria:
        for i, raw in enumerate(raw_criteria):
            line = doc.line(("criteria", i)) if doc is not None else lines.get("criteria")
            key_line = (lambda key, i=i: doc.line(("criteria", i) + tuple(key.split(".")))) if doc is not None else None
            c, p = _criterion(raw, i, line, spath, item, key_line)
            probs += p
            if c is not None:
                criteria.append(c)
                stray = [k for k in c.cases if k not in verified_by]
                for k in stray:
                    probs.append(Problem("error", "broken-link", f"criterion applies to case '{k}' that is not in verified_by",
                                         spath, line, f"criteria[{i}].cases", item))
    if criteria and len(criteria) == len(raw_criteria):
        judged = {k for c in criteria for k in (c.cases or verified_by)}
        for k in verified_by:
            if k not in judged:
                probs.append(at("verified_by", "schema", f"case '{k}' is linked but no criterion applies to it "
                                "(drop its 'cases' restriction or add a criterion)"))
    method = data.get("method")
    if method in ("test", "analysis") and verified_by and not raw_criteria:
        probs.append(at("criteria", "missing-field", f"method '{method}' with verified_by needs at least one criterion"))
    if raw_criteria and not verified_by:
        probs.append(at("criteria", "schema", "criteria given but no verified_by case to evaluate them on"))

    reviewed = data.get("reviewed")
    if reviewed is not None and not isinstance(reviewed, str) and doc is not None:
        reviewed = doc.text.get(("reviewed",), reviewed)   # a stamp that reads as a number: its source text
    if reviewed is not None and not (isinstance(reviewed, str) and re.fullmatch(r"[0-9a-f]{16}", reviewed)):
        probs.append(at("reviewed", "schema", "must be the 16-hex-digit stamp written by `verify review`"))
        reviewed = None

    justification = None
    raw_j = data.get("justification")
    if raw_j is not None:
        if not isinstance(raw_j, dict):
            probs.append(at("justification", "schema", "must be a mapping with reason and approved_by"))
        else:
            for k in raw_j:
                if k not in JUSTIFICATION_FIELDS:
                    probs.append(at("justification", "unknown-field", f"unknown field 'justification.{k}'{suggest(str(k), JUSTIFICATION_FIELDS)}"))
            for k in ("reason", "approved_by"):
                if not isinstance(raw_j.get(k), str) or not raw_j[k].strip():
                    probs.append(at("justification", "missing-field", f"justification needs a non-empty '{k}'"))
            if all(isinstance(raw_j.get(k), str) and raw_j[k].strip() for k in ("reason", "approved_by")):
                justification = Justification(raw_j["reason"].strip(), raw_j["approved_by"].strip(), str(raw_j.get("reference", "")).strip())
    explore = data.get("exploration")
    if explore is not None and not isinstance(explore, dict):
        probs.append(at("exploration", "schema", "must be a mapping (the exploration domain)"))
        explore = None

    mutation_justification = data.get("mutation_justification")
    if mutation_justification is not None and not (isinstance(mutation_justification, str) and mutation_justification.strip()):
        probs.append(at("mutation_justification", "schema", "must be the reason (text) why no design-fault mutant should fail the evidence"))
        mutation_justification = None
    scope_decisions = []
    raw_sd = data.get("scope_decision")
    raw_sd = [raw_sd] if isinstance(raw_sd, dict) else raw_sd
    if raw_sd is not None:
        if not isinstance(raw_sd, list):
            probs.append(at("scope_decision", "schema", "must be a mapping (or a list of them) with " + ", ".join(SCOPE_DECISION_FIELDS)))
        else:
            for i, d in enumerate(raw_sd):
                if not isinstance(d, dict):
                    probs.append(at("scope_decision", "schema", f"scope_decision[{i}] must be a mapping"))
                    continue
                for k in d:
                    if k not in SCOPE_DECISION_FIELDS:
                        probs.append(at("scope_decision", "unknown-field", f"unknown field 'scope_decision[{i}].{k}'{suggest(str(k), SCOPE_DECISION_FIELDS)}"))
                missing = [k for k in SCOPE_DECISION_FIELDS if not isinstance(d.get(k), str) or not d[k].strip()]
                if missing:
                    probs.append(at("scope_decision", "missing-field", f"scope_decision[{i}] needs a non-empty {', '.join(missing)}"))
                else:
                    scope_decisions.append({k: " ".join(d[k].split()) for k in SCOPE_DECISION_FIELDS})
    depends_on, p = _string_list(data.get("depends_on"), "depends_on", {"path": spath, "line": lines.get("depends_on"), "item": item})
    probs += p

    if not item or not ID_PATTERN.match(item):
        return None, probs

    def s(key: str) -> str:  # a missing or mistyped field is already reported; keep the item for link checks
        v = data.get(key)
        return " ".join(v.split()) if isinstance(v, str) else ""

    req = Requirement(
        id=item, title=s("title"), text=s("text"), rationale=s("rationale"), type=s("type"), level=s("level"),
        method=s("method"), source=s("source"), path=path, parents=parents,
        criteria=tuple(criteria), verified_by=verified_by, reviewed=reviewed, justification=justification,
        explore=explore, mutation_justification=" ".join(mutation_justification.split()) if mutation_justification else None,
        scope_decisions=tuple(scope_decisions), depends_on=depends_on, lines=lines)
    return req, probs


def requirement_files(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*") if p.suffix in (".yaml", ".yml") and p.is_file())


def load_requirements(directory: Path | None = None) -> LoadResult:
    """Read every ``*.yaml`` under ``directory``; never raises for bad content."""
    directory = Path(directory) if directory is not None else default_requirements_dir()
    reqs: list[Requirement] = []
    problems: list[Problem] = []
    if not directory.is_dir():
        problems.append(Problem("error", "missing-dir", "requirements directory not found", str(directory)))
        return LoadResult(reqs, problems)
    files = requirement_files(directory)
    unreadable: set[str] = set()
    if not files:
        problems.append(Problem("error", "missing-dir", "no requirement files (*.yaml) found", str(directory)))
    for path in files:
        data, doc, problem = read_yaml(path)
        if problem is not None:
            problems.append(problem)
            unreadable.add(path.stem)
            continue
        req, probs = parse_requirement(data, doc, path)
        problems += probs
        if req is not None:
            reqs.append(req)
    reqs.sort(key=lambda r: (r.id, str(r.path)))
    return LoadResult(reqs, problems, unreadable)

