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

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError
from pydantic_core import PydanticCustomError
from typing_extensions import Annotated

from thsa_verify.schema import Document, FileErrors, did_you_mean, load_yaml
from thsa_verify.schema.errors import field_name
from thsa_verify.verification.evidence.metric_registry import METRICS

TYPES = ("safety", "performance", "function", "interface")
LEVELS = ("system", "subsystem")
METHODS = ("test", "analysis", "inspection", "demonstration")  # ARP4754A verification methods
OPS = ("<=", "<", ">=", ">", "==", "!=")
ID_PATTERN = re.compile(r"^[A-Z][A-Z0-9]*(-[A-Z0-9]+)+$")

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
    model_evidence: dict | None = None          # {kind: readback, reason}: the model run reads a stand-in back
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
# The fields of an item file are one pydantic model (the schema layer the case, campaign and
# parameter files use too); each field's validator carries the words a requirements engineer reads.
# Rules between fields (links, units of a registered metric, the file name) follow the model.
def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _text(v: Any) -> str:
    if not isinstance(v, str):
        raise PydanticCustomError("schema", "must be a string")
    return v


def _required_text(v: Any) -> str:
    if v is None or (isinstance(v, str) and not v.strip()):
        raise PydanticCustomError("missing", "required field is missing")
    return _text(v)


def _ids(v: Any) -> list[str]:
    if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
        raise PydanticCustomError("schema", "must be a list of ids (strings)")
    return v


def _choice(allowed: tuple[str, ...]):
    def check(v: Any) -> str:
        v = _required_text(v)
        if v not in allowed:
            raise PydanticCustomError("schema", "'{v}' is not one of {allowed}{hint}",
                                      {"v": v, "allowed": ", ".join(allowed), "hint": suggest(v, allowed)})
        return v
    return check


def _item_id(v: Any) -> str:
    v = _required_text(v)
    if not ID_PATTERN.match(v):
        raise PydanticCustomError("schema", "id '{v}' must look like THSA-SAF-001 (capitals, digits, dashes)", {"v": v})
    return v


def _title(v: Any) -> str:
    v = _required_text(v)
    if "\n" in v.strip():
        raise PydanticCustomError("schema", "title must be one line")
    return v


def _shall(v: Any) -> str:
    v = _required_text(v)
    if "shall" not in v:
        raise PydanticCustomError("schema", "requirement text must be a 'shall' statement")
    return v


def _stamp(v: Any) -> str:
    if not (isinstance(v, str) and re.fullmatch(r"[0-9a-f]{16}", v)):
        raise PydanticCustomError("schema", "must be the 16-hex-digit stamp written by `verify review`")
    return v


def _of_type(kind: type, what: str):
    """A validator that accepts a ``kind`` (list, dict) and otherwise says ``what`` the field must be."""
    def check(v: Any):
        if not isinstance(v, kind):
            raise PydanticCustomError("schema", what)
        return v
    return check


def _one_or_list(v: Any) -> list:
    if isinstance(v, dict):
        return [v]
    if not isinstance(v, list) or not all(isinstance(d, dict) for d in v):
        raise PydanticCustomError("schema", "must be a mapping (or a list of them) with " + ", ".join(SCOPE_DECISION_FIELDS))
    return v


Text = Annotated[str, BeforeValidator(_text)]
RequiredText = Annotated[str, BeforeValidator(_required_text)]
IdList = Annotated[list[str], BeforeValidator(_ids)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class JustificationFile(_Strict):
    reason: RequiredText
    approved_by: RequiredText
    reference: Text = ""


class ScopeDecisionFile(_Strict):
    counterexample: RequiredText
    old: RequiredText
    new: RequiredText
    reason: RequiredText


MODEL_EVIDENCE_KINDS = ("readback",)


class ModelEvidenceFile(_Strict):
    """What the model's evidence for the item is when it is not a test of the design: ``readback`` = the run reads a
    stand-in parameter back (only a change of that parameter can fail it), with the reason and where the real
    evidence is."""

    kind: Annotated[str, BeforeValidator(_choice(MODEL_EVIDENCE_KINDS))]
    reason: RequiredText


class ThresholdCriterionFile(_Strict):
    """``metric op threshold [unit]``; the metric's registry entry is checked after the model."""

    metric: RequiredText
    op: Annotated[str, BeforeValidator(_choice(OPS))]
    threshold: Any
    unit: Annotated[str, BeforeValidator(lambda v: "" if v is None else _text(v))] = ""
    cases: IdList | None = None
    scale: Annotated[float, BeforeValidator(lambda v: v if _is_number(v) and v > 0 else _bad_scale())] | None = None


def _bad_scale():
    raise PydanticCustomError("schema", "scale must be a positive number (normalises the margin)")


class ItemFile(_Strict):
    """The fields of one requirement item file (README and BRIEF describe each)."""

    id: Annotated[str, BeforeValidator(_item_id)]
    title: Annotated[str, BeforeValidator(_title)]
    text: Annotated[str, BeforeValidator(_shall)]
    rationale: RequiredText
    type: Annotated[str, BeforeValidator(_choice(TYPES))]
    level: Annotated[str, BeforeValidator(_choice(LEVELS))]
    method: Annotated[str, BeforeValidator(_choice(METHODS))]
    source: RequiredText
    parents: IdList | None = None
    criteria: Annotated[list, BeforeValidator(_of_type(list, "must be a list of criteria"))] | None = None
    verified_by: IdList | None = None
    reviewed: Annotated[str, BeforeValidator(_stamp)] | None = None
    justification: Annotated[JustificationFile, BeforeValidator(_of_type(dict, "must be a mapping with reason and approved_by"))] | None = None
    exploration: Annotated[dict, BeforeValidator(_of_type(dict, "must be a mapping (the exploration domain)"))] | None = None
    mutation_justification: Annotated[str, BeforeValidator(
        lambda v: v if isinstance(v, str) and v.strip() else _bad_mutation_justification())] | None = None
    scope_decision: Annotated[list[ScopeDecisionFile], BeforeValidator(_one_or_list)] | None = None
    depends_on: IdList | None = None
    model_evidence: Annotated[ModelEvidenceFile, BeforeValidator(_of_type(dict, "must be a mapping with kind and reason"))] | None = None


def _bad_mutation_justification():
    raise PydanticCustomError("schema", "must be the reason (text) why no design-fault mutant should fail the evidence")


FIELDS = tuple(ItemFile.model_fields)
REQUIRED = tuple(k for k, f in ItemFile.model_fields.items() if f.is_required())
CRITERION_FIELDS = tuple(ThresholdCriterionFile.model_fields)
HINTS = {(): FIELDS, ("justification",): JUSTIFICATION_FIELDS, ("scope_decision",): SCOPE_DECISION_FIELDS}


def _line(doc: Document | None, loc: tuple) -> int | None:
    """Line of ``loc``; a block written as one mapping where a list is allowed (``scope_decision``)
    has its fields at the location without the list index."""
    if doc is None:
        return None
    if tuple(str(x) if not isinstance(x, int) else x for x in loc) not in doc.lines:
        flat = tuple(x for x in loc if not isinstance(x, int))
        if flat != loc and tuple(map(str, flat)) in doc.lines:
            return doc.lines[tuple(map(str, flat))]
    return doc.line(loc)


def _validate(model, raw: dict, doc: Document | None, prefix: tuple, path: str, item: str | None,
              hints: dict, default_line: int | None = None):
    """``model`` validated from ``raw``; (instance or None, integrity problems at file:line:field)."""
    try:
        return model.model_validate(raw), []
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
    probs = []
    for err in errors:
        loc = prefix + tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith(("function-", "union["))))
        fld = field_name(loc)
        key = str(loc[-1]) if loc else ""
        line = _line(doc, loc)
        if err["type"] == "extra_forbidden":
            allowed = hints.get(tuple(str(x) for x in loc[len(prefix):-1] if not isinstance(x, int)), ())
            probs.append(Problem("error", "unknown-field", f"unknown field '{key}'{suggest(key, allowed)}", path,
                                 line or default_line, fld, item))
        elif err["type"] == "missing":
            at_line = line if doc is not None and len(loc) > len(prefix) + 1 else (
                doc.top_lines().get(key, 1) if doc is not None and not prefix else default_line)
            probs.append(Problem("error", "missing-field", f"missing required field '{key}'", path,
                                 at_line or default_line or 1, fld, item))
        else:
            probs.append(Problem("error", "schema", err["msg"], path, line or default_line, fld, item))
    return None, probs


def _string_list(value: Any, key: str, where: dict) -> tuple[tuple[str, ...], list[Problem]]:
    """A list of ids (already schema-checked by the item model, or checked here for STL criteria)
    with duplicates reported."""
    if value is None:
        return (), []
    try:
        _ids(value)
    except PydanticCustomError as exc:
        return (), [Problem("error", "schema", exc.message(), field=key, **where)]
    dups = sorted({v for v in value if value.count(v) > 1})
    probs = [Problem("error", "duplicate-link", f"'{d}' listed twice", field=key, **where) for d in dups]
    return tuple(value), probs


def _criterion(raw: Any, index: int, line: int | None, path: str, item: str | None,
               node=None, doc: Document | None = None) -> tuple[Criterion | None, list[Problem]]:
    fld = f"criteria[{index}]"
    where = {"path": path, "line": line, "item": item}
    if isinstance(raw, dict) and ("stl" in raw or "pattern" in raw):  # the STL form (verification/stl)
        from thsa_verify.verification.stl.criterion import parse_stl_criterion

        return parse_stl_criterion(raw, index, line, path, item, node)
    if not isinstance(raw, dict):
        return None, [Problem("error", "schema", "a criterion must be a mapping with metric, op, threshold, unit", field=fld, **where)]
    cf, probs = _validate(ThresholdCriterionFile, raw, doc, ("criteria", index), path, item,
                          {(): CRITERION_FIELDS}, default_line=line)
    if cf is None:
        return None, probs
    metric, op, threshold, unit = cf.metric, cf.op, cf.threshold, cf.unit
    at = (lambda key: (doc.line(("criteria", index, key)) if doc is not None else None) or line)
    info = METRICS.get(metric)
    if info is None:
        probs.append(Problem("error", "unknown-metric", f"unknown metric '{metric}'{suggest(metric, METRICS)}",
                             path, at("metric"), f"{fld}.metric", item))
    elif unit.strip() != info.unit:
        probs.append(Problem("error", "unit-mismatch",
                             f"unit '{unit}' does not match the unit of metric '{metric}' ('{info.unit}')",
                             path, at("unit"), f"{fld}.unit", item))
    if info is not None:
        if info.kind in ("bool", "str"):
            want = bool if info.kind == "bool" else str
            if op not in ("==", "!="):
                probs.append(Problem("error", "schema", f"metric '{metric}' is {info.kind}: use == or !=", path, at("op"), f"{fld}.op", item))
            if not isinstance(threshold, want):
                probs.append(Problem("error", "schema", f"threshold must be a {info.kind} for metric '{metric}'",
                                     path, at("threshold"), f"{fld}.threshold", item))
        elif not _is_number(threshold):
            probs.append(Problem("error", "schema", f"threshold must be a finite number for metric '{metric}'",
                                 path, at("threshold"), f"{fld}.threshold", item))
    if cf.scale is None and _is_number(threshold) and threshold == 0 and op in ("<=", "<", ">=", ">"):
        probs.append(Problem("error", "schema", "threshold 0 cannot normalise the margin: declare 'scale' in the metric's unit",
                             path, at("threshold"), f"{fld}.scale", item))
    cases, cprobs = _string_list(cf.cases, f"{fld}.cases", {"path": path, "line": at("cases"), "item": item})
    probs += cprobs
    if probs:
        return None, probs
    if isinstance(threshold, int) and not isinstance(threshold, bool):
        threshold = float(threshold) if info.kind == "float" else threshold
    return Criterion(metric, op, threshold, unit.strip(), cases, cf.scale, line), []


def parse_requirement(data: Any, doc: Document | None, path: Path) -> tuple[Requirement | None, list[Problem]]:
    """Validate one item's mapping. Returns the item (None when unusable) and all problems found."""
    spath = str(path)
    if not isinstance(data, dict):
        return None, [Problem("error", "schema", "a requirement file must hold one mapping (id, title, text, ...)", spath, 1)]
    lines = doc.top_lines() if doc is not None else {}
    item = data.get("id") if isinstance(data.get("id"), str) else None
    raw = dict(data)
    if raw.get("reviewed") is not None and not isinstance(raw["reviewed"], str) and doc is not None:
        raw["reviewed"] = doc.text.get(("reviewed",), raw["reviewed"])   # a stamp that reads as a number: its source text
    probs: list[Problem] = [Problem("error", "duplicate-key", d.message, spath, d.line, d.field, item)
                            for d in (doc.duplicates if doc is not None else [])]
    model, found = _validate(ItemFile, raw, doc, (), spath, item, HINTS)
    probs += found
    bad = {(p.field or "").split(".")[0].split("[")[0] for p in found}

    def field_ok(key: str):
        return raw.get(key) if key not in bad else None

    def at(key: str, code: str, msg: str, level: str = "error") -> Problem:
        return Problem(level, code, msg, spath, lines.get(key, 1 if key not in data else None), key, item)

    if item and ID_PATTERN.match(item) and path.stem != item:
        probs.append(at("id", "file-name", f"file name '{path.name}' does not match id '{item}' (expected {item}.yaml)",
                        level="warning"))
    where = (lambda key: {"path": spath, "line": lines.get(key), "item": item})
    parents, p = _string_list(field_ok("parents"), "parents", where("parents"))
    probs += p
    verified_by, p = _string_list(field_ok("verified_by"), "verified_by", where("verified_by"))
    probs += p
    depends_on, p = _string_list(field_ok("depends_on"), "depends_on", where("depends_on"))
    probs += p
    if item and item in parents:
        probs.append(at("parents", "cycle", f"'{item}' lists itself as a parent"))

    criteria: list[Criterion] = []
    raw_criteria = field_ok("criteria")
    for i, rc in enumerate(raw_criteria or []):
        line = doc.line(("criteria", i)) if doc is not None else lines.get("criteria")
        key_line = (lambda key, i=i: doc.line(("criteria", i) + tuple(key.split(".")))) if doc is not None else None
        c, p = _criterion(rc, i, line, spath, item, key_line, doc)
        probs += p
        if c is not None:
            criteria.append(c)
            for k in (k for k in c.cases if k not in verified_by):
                probs.append(Problem("error", "broken-link", f"criterion applies to case '{k}' that is not in verified_by",
                                     spath, line, f"criteria[{i}].cases", item))
    if criteria and len(criteria) == len(raw_criteria):
        judged = {k for c in criteria for k in (c.cases or verified_by)}
        for k in verified_by:
            if k not in judged:
                probs.append(at("verified_by", "schema", f"case '{k}' is linked but no criterion applies to it "
                                "(drop its 'cases' restriction or add a criterion)"))
    method = data.get("method")
    if method in ("test", "analysis") and verified_by and not data.get("criteria"):
        probs.append(at("criteria", "missing-field", f"method '{method}' with verified_by needs at least one criterion"))
    if data.get("criteria") and not data.get("verified_by"):
        probs.append(at("criteria", "schema", "criteria given but no verified_by case to evaluate them on"))

    if not item or not ID_PATTERN.match(item):
        return None, probs

    def s(key: str) -> str:  # a missing or mistyped field is already reported; keep the item for link checks
        v = data.get(key)
        return " ".join(v.split()) if isinstance(v, str) else ""

    j = model.justification if model is not None else None
    mj = field_ok("mutation_justification")
    sd = model.scope_decision if model is not None else None
    me = model.model_evidence if model is not None else None
    req = Requirement(
        id=item, title=s("title"), text=s("text"), rationale=s("rationale"), type=s("type"), level=s("level"),
        method=s("method"), source=s("source"), path=path, parents=parents,
        criteria=tuple(criteria), verified_by=verified_by,
        reviewed=raw.get("reviewed") if "reviewed" not in bad else None,
        justification=Justification(j.reason.strip(), j.approved_by.strip(), str(j.reference).strip()) if j else None,
        explore=field_ok("exploration"),
        mutation_justification=" ".join(mj.split()) if isinstance(mj, str) else None,
        scope_decisions=tuple({k: " ".join(getattr(d, k).split()) for k in SCOPE_DECISION_FIELDS} for d in sd or ()),
        depends_on=depends_on, lines=lines,
        model_evidence={"kind": me.kind, "reason": " ".join(me.reason.split())} if me else None)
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

