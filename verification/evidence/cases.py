"""Test cases: scenario YAML files in ``verification/cases/`` (one case per file).

A simulation case names its command and load profiles (model/profiles.py shapes; command in mm/s,
load in N, tensile positive), its duration, the model configuration, optional parameter overrides
and effects, the faults it injects and the requirement ids it verifies::

    id: paper-5.2-triangular-speed
    title: Triangular trim speed under constant tensile load (paper section 5.2)
    kind: simulation
    config: full
    duration_s: 24.5
    command: {shape: triangle, amplitude: 15, period_s: 24, start_s: 0.5}
    load: {shape: constant, value: 29000}
    faults: []
    verifies: [THSA-PER-001]

An analysis case (``kind: analysis``) names an analysis instead of a scenario
(``analysis: speed_loop_margins``). Every problem is reported with file, line and field.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from thsa_verify.model.profiles import ProfileError, validate as validate_profile
from thsa_verify.model.scenario import Fault, Scenario
from thsa_verify.schema import Document, FileErrors, Problem, did_you_mean, load_yaml, problems_from_validation
from thsa_verify.verification.errors import InputError


def project_cases_dir() -> Path:
    """The active project's test cases (:mod:`thsa_verify.verification.project`)."""
    from thsa_verify.verification import project

    return project.current().cases

TOP_FIELDS = {
    "id": "case id (file stem)", "title": "one line", "description": "what the case exercises",
    "kind": "simulation | analysis", "source": "paper section or reason", "config": "full | baseline | FILE",
    "duration_s": "simulated time", "command": "trim speed profile (mm/s)", "load": "load profile (N)",
    "faults": "list of fault records", "drive": "on | off", "brakes": "released | engaged",
    "monitors": "true | false", "initial": "initial pawl free play (gap_fraction) and gear mesh position (mesh)", "sets": "parameter overrides",
    "withs": "effects switched on", "hold_window_s": "[start, end] of the drift window", "verifies": "requirement ids",
    "analysis": "analysis name (kind: analysis)", "seed": "seed of a generated case", "generated_by": "provenance",
    "amplitude_mm_s": "command amplitude for normalising tracking errors",
    "calibrated": "fields of this case fitted to a table: {field: {against, method, uncertainty}} (model credibility)",
}
SIM_REQUIRED = ("duration_s", "command", "load")
ANALYSES = ("speed_loop_margins", "internal_jam_boundary", "braked_free_play_worn")


@dataclass(frozen=True)
class Case:
    id: str
    title: str
    path: Path
    kind: str
    verifies: tuple[str, ...]
    config: str
    duration_s: float
    raw: dict
    lines: dict[str, int] = field(default_factory=dict)
    scenario: Scenario | None = None
    sets: tuple[str, ...] = ()
    withs: tuple[str, ...] = ()

    @property
    def amplitude_mm_s(self) -> float:
        if "amplitude_mm_s" in self.raw:
            return float(self.raw["amplitude_mm_s"])
        from thsa_verify.model.profiles import amplitude
        return amplitude(self.raw["command"]) if self.kind == "simulation" else 0.0

    def definition_fingerprint(self) -> str:
        text = json.dumps({k: v for k, v in self.raw.items() if k != "verifies"}, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ExternalJam(_Strict):
    kind: Literal["external_jam"]
    time_s: Number
    position_mm: Number | None = None
    stiffness_N_m: Annotated[Number, Field(gt=0)] | None = None


class InternalJam(_Strict):
    kind: Literal["internal_jam"]
    time_s: Number
    friction_factor: Annotated[Number, Field(ge=0)] | None = None
    friction_force_N: Annotated[Number, Field(ge=0)] | None = None


class LoadPathFailure(_Strict):
    kind: Literal["load_path_failure"]
    time_s: Number
    backlash_mm: Annotated[Number, Field(gt=0)] = 10.0


FAULT_MODELS = {"external_jam": ExternalJam, "internal_jam": InternalJam, "load_path_failure": LoadPathFailure}
FAULT_FIELDS = {kind: set(m.model_fields) - {"kind", "time_s"} for kind, m in FAULT_MODELS.items()}


class GapFraction(_Strict):
    upper: Annotated[Number, Field(ge=0, le=1)] = 1.0
    lower: Annotated[Number, Field(ge=0, le=1)] = 1.0


class Initial(_Strict):
    gap_fraction: GapFraction | None = None
    # Where the gear mesh starts in its backlash, as a fraction of half the backlash: 0 centred, +1 / -1 on the
    # flank that drives the screw positive / negative (the state a trim leaves it in before the brakes engage).
    mesh: Annotated[Number, Field(ge=-1, le=1)] = 0.0


class CaseFile(_Strict):
    """The fields of a case file (TOP_FIELDS documents each); cross-field rules are in parse_case."""

    id: str
    title: str
    kind: Literal["simulation", "analysis"]
    verifies: list[str] | None
    description: str | None = None
    source: str | None = None
    config: str | None = None
    duration_s: Annotated[Number, Field(gt=0, le=3600)] | None = None
    command: dict | None = None
    load: dict | None = None
    faults: list | None = None
    drive: Literal["on", "off", True, False] = "on"
    brakes: Literal["released", "engaged"] = "released"
    monitors: Annotated[bool, Field(strict=True)] = True
    initial: Initial | None = None
    sets: dict[str, Any] | None = None
    withs: list[str] | None = None
    hold_window_s: tuple[Number, Number] | None = None
    analysis: str | None = None
    seed: Any = None
    generated_by: Any = None
    amplitude_mm_s: Number | None = None
    calibrated: dict[str, dict[str, Any]] | None = None


HINTS = {(): list(TOP_FIELDS), ("initial",): ["gap_fraction", "mesh"], ("initial", "gap_fraction"): ["upper", "lower"]}
MESSAGES = {  # clearer words than pydantic's for the fields users get wrong most
    "kind": "expected 'simulation' or 'analysis'",
    "drive": "expected 'on' or 'off'",
    "brakes": "expected 'released' or 'engaged'",
    "monitors": "expected true or false",
    "verifies": "expected a list of requirement ids",
    "withs": "expected a list of effect[:name=value] strings",
    "sets": "expected a mapping of parameter: value",
    "hold_window_s": "expected [start_s, end_s]",
    "faults": "expected a list of fault records",
}


def _fault_problems(rec, doc: Document, index: int, duration: float | None) -> tuple[list[Problem], Fault | None]:
    loc = ("faults", index)
    where = f"faults[{index}]"
    if not isinstance(rec, dict):
        return [Problem(doc.path, doc.line(loc), where, "a fault record must be a mapping with 'kind' and 'time_s'")], None
    kind = rec.get("kind")
    if kind not in FAULT_MODELS:
        more = did_you_mean(kind, FAULT_MODELS) or f" (kinds: {', '.join(FAULT_MODELS)})"
        return [Problem(doc.path, doc.line(loc + ("kind",)), f"{where}.kind", f"unknown fault kind {kind!r}{more}")], None
    model = FAULT_MODELS[kind]
    try:
        f = model.model_validate({k: v for k, v in rec.items() if v is not None})
    except ValidationError as exc:
        hints = {tuple(str(x) for x in loc if not isinstance(x, int)): list(model.model_fields)}
        probs = problems_from_validation(exc, doc, loc, hints)
        return [Problem(p.path, p.line, p.field, p.message.replace("unknown field", f"unknown field for a {kind} fault", 1))
                for p in probs], None
    if f.time_s < 0 or (duration is not None and f.time_s > duration):
        span = f"[0, {duration:g}] s" if duration is not None else "the run"
        return [Problem(doc.path, doc.line(loc + ("time_s",)), f"{where}.time_s",
                        f"time_s = {f.time_s:g} lies outside the run {span}")], None
    if kind == "external_jam":
        return [], Fault(kind, f.time_s, position_m=None if f.position_mm is None else f.position_mm * 1e-3,
                         stiffness_N_m=f.stiffness_N_m)
    if kind == "internal_jam":
        ff, fF = f.friction_factor or 0.0, f.friction_force_N or 0.0
        if ff == 0 and fF == 0:
            return [Problem(doc.path, doc.line(loc), where, "give friction_factor and/or friction_force_N")], None
        return [], Fault(kind, f.time_s, friction_factor=ff, friction_force_N=fF)
    return [], Fault(kind, f.time_s, backlash_m=f.backlash_mm * 1e-3)


def parse_fault(rec, path, line, index: int, duration: float | None = None) -> Fault:
    """One fault record ``{kind, time_s, ...}`` -> :class:`model.scenario.Fault` (SI)."""
    doc = Document(Path(path) if path else None, None, {("faults", index): line} if line else {})
    problems, fault = _fault_problems(rec, doc, index, duration)
    if problems:
        raise InputError.from_problems(problems)
    return fault


def _document(raw, path: Path, lines) -> Document:
    if isinstance(lines, Document):
        return lines
    return Document(Path(path), raw, {(k,): v for k, v in (lines or {}).items()})


def case_problems(raw, path: Path, lines=None) -> tuple[list[Problem], Case | None]:
    """Every problem of one case (file:line:field each) and the case, if there is none."""
    doc = _document(raw, path, lines)
    top = doc.top_lines()
    if not isinstance(raw, dict):
        return [Problem(doc.path, None, None, "a case file must be a YAML mapping")], None
    problems = list(doc.duplicates)
    try:
        cf = CaseFile.model_validate(raw)
    except ValidationError as exc:
        found = problems_from_validation(exc, doc, (), HINTS)
        for p in found:
            head = (p.field or "").split(".")[0].split("[")[0]
            if head in MESSAGES and p.field == head and p.message != "required field is missing":
                p = Problem(p.path, p.line, p.field, MESSAGES[head])
            problems.append(p)
        cf = None
    kind = raw.get("kind")
    # Cross-field rules (checked even when a field above is wrong, so a file shows all its problems).
    duration = raw.get("duration_s") if isinstance(raw.get("duration_s"), (int, float)) else None
    if kind == "analysis" and raw.get("analysis") not in ANALYSES:
        problems.append(Problem(doc.path, top.get("analysis"), "analysis",
                                f"unknown analysis {raw.get('analysis')!r} (analyses: {', '.join(ANALYSES)})"))
    faults = []
    if kind == "simulation":
        for key in SIM_REQUIRED:
            if key not in raw:
                problems.append(Problem(doc.path, None, key, "required field is missing"))
        for key in ("command", "load"):
            if isinstance(raw.get(key), dict) or key in raw:
                try:
                    validate_profile(raw.get(key), key)
                except ProfileError as exc:
                    problems.append(Problem(doc.path, doc.line((key,)), None, str(exc)))
        if isinstance(raw.get("faults"), list):
            for i, rec in enumerate(raw["faults"]):
                probs, fault = _fault_problems(rec, doc, i, duration)
                problems += probs
                faults.append(fault)
        hw = raw.get("hold_window_s")
        if cf is not None and hw is not None and not hw[0] < hw[1]:
            problems.append(Problem(doc.path, top.get("hold_window_s"), "hold_window_s", MESSAGES["hold_window_s"]))
        elif cf is not None and hw is not None and duration is not None and not (0 <= hw[0] and hw[1] <= duration):
            # a window past the run judges an empty stretch of the trace: a drift of 0 that nothing measured
            problems.append(Problem(doc.path, top.get("hold_window_s"), "hold_window_s",
                                    f"hold window [{hw[0]:g}, {hw[1]:g}] s is not inside the run [0, {duration:g}] s"))
    if problems or cf is None:
        return sorted(problems, key=lambda p: p.line or 0), None
    verifies = tuple(cf.verifies or ())
    config = str(cf.config or "full")
    if cf.kind == "analysis":
        return [], Case(id=str(cf.id), title=str(cf.title), path=path, kind=cf.kind, verifies=verifies,
                        config=config, duration_s=0.0, raw=raw, lines=top)
    gf = cf.initial.gap_fraction if cf.initial else None
    gap = (gf.upper, gf.lower) if gf is not None else None
    scenario = Scenario(duration_s=float(cf.duration_s), command=raw["command"], load=raw["load"],
                        faults=tuple(faults), drive=cf.drive in ("on", True), brakes_engaged=cf.brakes == "engaged",
                        monitors=cf.monitors, initial_gap_fraction=gap,
                        initial_mesh=float(cf.initial.mesh) if cf.initial else 0.0)
    return [], Case(id=str(cf.id), title=str(cf.title), path=path, kind=cf.kind, verifies=verifies, config=config,
                    duration_s=float(cf.duration_s), raw=raw, lines=top, scenario=scenario,
                    sets=tuple(f"{k}={v}" for k, v in (cf.sets or {}).items()), withs=tuple(cf.withs or ()))


def parse_case(raw: dict, path: Path, lines=None) -> Case:
    """A case from its YAML data; every problem is reported at once (:class:`InputError`).

    ``lines``: a :class:`thsa_verify.schema.Document` of the file, or the line of each top-level key.
    """
    problems, case = case_problems(raw, path, lines)
    if problems:
        raise InputError.from_problems(problems)
    return case


def read_case_file(path: Path) -> Case:
    try:
        doc = load_yaml(path)
    except FileErrors as exc:
        raise InputError.from_problems(exc.problems) from None
    return parse_case(doc.data, path, doc)


def load_cases(cases_dir: Path | None = None) -> dict[str, Case]:
    """Every case file directly in ``cases_dir`` (not in sub-folders such as ``found/``), by id."""
    d = Path(cases_dir) if cases_dir is not None else project_cases_dir()
    if not d.is_dir():
        raise InputError("cases directory not found", path=d)
    out: dict[str, Case] = {}
    for path in sorted(d.glob("*.yaml")):
        case = read_case_file(path)
        if case.id in out:
            raise InputError(f"duplicate case id '{case.id}' (also in {out[case.id].path.name})", path=path,
                             line=case.lines.get("id"), field="id")
        out[case.id] = case
    return out


def load_case(ref: str | Path, cases_dir: Path | None = None) -> Case:
    """A case by id (looked up in ``cases_dir``) or by path to its YAML file."""
    p = Path(ref)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.exists():
            raise InputError("case file not found", path=p)
        return read_case_file(p)
    d = Path(cases_dir) if cases_dir is not None else project_cases_dir()
    path = d / f"{ref}.yaml"
    if path.exists():
        return read_case_file(path)
    known = sorted(q.stem for q in d.glob("*.yaml"))
    raise InputError(f"unknown case '{ref}'{did_you_mean(ref, known)}; cases are in {d}")
