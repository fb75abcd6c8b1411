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

import difflib
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from thsa_verify.model.profiles import ProfileError, validate as validate_profile
from thsa_verify.model.scenario import Fault, Scenario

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
    "monitors": "true | false", "initial": "initial pawl free play", "sets": "parameter overrides",
    "withs": "effects switched on", "hold_window_s": "[start, end] of the drift window", "verifies": "requirement ids",
    "analysis": "analysis name (kind: analysis)", "seed": "seed of a generated case", "generated_by": "provenance",
    "amplitude_mm_s": "command amplitude for normalising tracking errors",
}
REQUIRED = ("id", "title", "kind", "verifies")
SIM_REQUIRED = ("duration_s", "command", "load")
ANALYSES = ("speed_loop_margins", "internal_jam_boundary")
FAULT_FIELDS = {
    "external_jam": {"position_mm", "stiffness_N_m"},
    "internal_jam": {"friction_factor", "friction_force_N"},
    "load_path_failure": {"backlash_mm"},
}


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


def _lines(text: str) -> dict[str, int]:
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return {}
    out = {}
    if isinstance(node, yaml.MappingNode):
        for key, _value in node.value:
            out[str(key.value)] = key.start_mark.line + 1
    return out


def _number(raw, key, path, lines, positive=False, where=None) -> float:
    val = raw.get(key)
    name = where or key
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(float(val)):
        raise InputError(f"expected a number, got {val!r}", path=path, line=lines.get(key), field=name)
    if positive and float(val) <= 0:
        raise InputError("must be positive", path=path, line=lines.get(key), field=name)
    return float(val)


def parse_fault(rec, path, line, index: int, duration: float | None = None) -> Fault:
    """One fault record ``{kind, time_s, ...}`` -> :class:`model.scenario.Fault` (SI)."""
    where = f"faults[{index}]"
    if not isinstance(rec, dict):
        raise InputError("a fault record must be a mapping with 'kind' and 'time_s'", path=path, line=line, field=where)
    kind = rec.get("kind")
    if kind not in FAULT_FIELDS:
        hint = difflib.get_close_matches(str(kind), list(FAULT_FIELDS), n=1)
        more = f" (did you mean '{hint[0]}'?)" if hint else f" (kinds: {', '.join(FAULT_FIELDS)})"
        raise InputError(f"unknown fault kind {kind!r}{more}", path=path, line=line, field=f"{where}.kind")
    allowed = FAULT_FIELDS[kind] | {"kind", "time_s"}
    for key in rec:
        if key not in allowed:
            hint = difflib.get_close_matches(str(key), list(allowed), n=1)
            more = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise InputError(f"unknown field for a {kind} fault{more}", path=path, line=line, field=f"{where}.{key}")
    for key, val in rec.items():
        if key == "kind" or val is None:
            continue
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(float(val)):
            raise InputError(f"expected a number, got {val!r}", path=path, line=line, field=f"{where}.{key}")
    if "time_s" not in rec or rec["time_s"] is None:
        raise InputError("required", path=path, line=line, field=f"{where}.time_s")
    t = float(rec["time_s"])
    if t < 0 or (duration is not None and t > duration):
        raise InputError(f"time_s = {t:g} lies outside the run [0, {duration:g}] s", path=path, line=line, field=f"{where}.time_s")
    if kind == "external_jam":
        pos = rec.get("position_mm")
        k = rec.get("stiffness_N_m")
        if k is not None and float(k) <= 0:
            raise InputError("must be positive", path=path, line=line, field=f"{where}.stiffness_N_m")
        return Fault(kind, t, position_m=None if pos is None else float(pos) * 1e-3,
                     stiffness_N_m=None if k is None else float(k))
    if kind == "internal_jam":
        ff = float(rec.get("friction_factor") or 0.0)
        fF = float(rec.get("friction_force_N") or 0.0)
        if ff < 0 or fF < 0:
            raise InputError("friction increase must not be negative", path=path, line=line, field=where)
        if ff == 0 and fF == 0:
            raise InputError("give friction_factor and/or friction_force_N", path=path, line=line, field=where)
        return Fault(kind, t, friction_factor=ff, friction_force_N=fF)
    b = float(rec.get("backlash_mm", 10.0))
    if b <= 0:
        raise InputError("must be positive", path=path, line=line, field=f"{where}.backlash_mm")
    return Fault(kind, t, backlash_m=b * 1e-3)


def parse_case(raw: dict, path: Path, lines: dict[str, int] | None = None) -> Case:
    lines = lines or {}
    if not isinstance(raw, dict):
        raise InputError("a case file must be a YAML mapping", path=path)
    for key in raw:
        if key not in TOP_FIELDS:
            hint = difflib.get_close_matches(str(key), list(TOP_FIELDS), n=1)
            more = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise InputError(f"unknown field{more}", path=path, line=lines.get(key), field=str(key))
    for key in REQUIRED:
        if key not in raw:
            raise InputError("required field is missing", path=path, field=key)
    kind = raw["kind"]
    if kind not in ("simulation", "analysis"):
        raise InputError(f"expected 'simulation' or 'analysis', got {kind!r}", path=path, line=lines.get("kind"), field="kind")
    verifies = raw.get("verifies") or []
    if not isinstance(verifies, list) or not all(isinstance(v, str) for v in verifies):
        raise InputError("expected a list of requirement ids", path=path, line=lines.get("verifies"), field="verifies")
    config = str(raw.get("config", "full"))
    if kind == "analysis":
        if raw.get("analysis") not in ANALYSES:
            raise InputError(f"unknown analysis {raw.get('analysis')!r} (analyses: {', '.join(ANALYSES)})",
                             path=path, line=lines.get("analysis"), field="analysis")
        return Case(id=str(raw["id"]), title=str(raw["title"]), path=path, kind=kind, verifies=tuple(verifies),
                    config=config, duration_s=0.0, raw=raw, lines=lines)
    for key in SIM_REQUIRED:
        if key not in raw:
            raise InputError("required field is missing", path=path, field=key)
    duration = _number(raw, "duration_s", path, lines, positive=True)
    if duration > 3600:
        raise InputError("longer than an hour of simulated time; split the case", path=path, line=lines.get("duration_s"), field="duration_s")
    for key in ("command", "load"):
        try:
            validate_profile(raw[key], key)
        except ProfileError as exc:
            raise InputError(str(exc), path=path, line=lines.get(key)) from None
    faults_raw = raw.get("faults") or []
    if not isinstance(faults_raw, list):
        raise InputError("expected a list of fault records", path=path, line=lines.get("faults"), field="faults")
    faults = tuple(parse_fault(rec, path, lines.get("faults"), i, duration) for i, rec in enumerate(faults_raw))
    drive = raw.get("drive", "on")
    if drive not in ("on", "off", True, False):
        raise InputError("expected 'on' or 'off'", path=path, line=lines.get("drive"), field="drive")
    brakes = raw.get("brakes", "released")
    if brakes not in ("released", "engaged"):
        raise InputError("expected 'released' or 'engaged'", path=path, line=lines.get("brakes"), field="brakes")
    monitors = raw.get("monitors", True)
    if not isinstance(monitors, bool):
        raise InputError("expected true or false", path=path, line=lines.get("monitors"), field="monitors")
    gap = None
    initial = raw.get("initial") or {}
    if initial:
        gf = initial.get("gap_fraction") if isinstance(initial, dict) else None
        if not isinstance(gf, dict) or set(gf) - {"upper", "lower"}:
            raise InputError("expected {gap_fraction: {upper: 0..1, lower: 0..1}}", path=path, line=lines.get("initial"), field="initial")
        vals = []
        for side in ("upper", "lower"):
            v = gf.get(side, 1.0)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= float(v) <= 1.0:
                raise InputError("a fraction between 0 and 1", path=path, line=lines.get("initial"), field=f"initial.gap_fraction.{side}")
            vals.append(float(v))
        gap = (vals[0], vals[1])
    sets = raw.get("sets") or {}
    if not isinstance(sets, dict):
        raise InputError("expected a mapping of parameter: value", path=path, line=lines.get("sets"), field="sets")
    withs = raw.get("withs") or []
    if not isinstance(withs, list) or not all(isinstance(w, str) for w in withs):
        raise InputError("expected a list of effect[:name=value] strings", path=path, line=lines.get("withs"), field="withs")
    hw = raw.get("hold_window_s")
    if hw is not None and not (isinstance(hw, list) and len(hw) == 2 and all(isinstance(x, (int, float)) for x in hw) and hw[0] < hw[1]):
        raise InputError("expected [start_s, end_s]", path=path, line=lines.get("hold_window_s"), field="hold_window_s")
    scenario = Scenario(duration_s=duration, command=raw["command"], load=raw["load"], faults=faults,
                        drive=drive in ("on", True), brakes_engaged=brakes == "engaged", monitors=monitors,
                        initial_gap_fraction=gap)
    return Case(id=str(raw["id"]), title=str(raw["title"]), path=path, kind=kind, verifies=tuple(verifies),
                config=config, duration_s=duration, raw=raw, lines=lines, scenario=scenario,
                sets=tuple(f"{k}={v}" for k, v in sets.items()), withs=tuple(withs))


def read_case_file(path: Path) -> Case:
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read case file: {exc.strerror}", path=path) from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(f"invalid YAML: {getattr(exc, 'problem', None) or exc}", path=path,
                         line=mark.line + 1 if mark is not None else None) from None
    return parse_case(raw, path, _lines(text))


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
    hint = difflib.get_close_matches(str(ref), known, n=1)
    more = f" (did you mean '{hint[0]}'?)" if hint else ""
    raise InputError(f"unknown case '{ref}'{more}; cases are in {d}")
