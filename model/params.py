"""Model configurations: parameter YAML files -> one flat, typed SI structure for the kernel.

A configuration file (``model/parameters/<name>.yaml``) holds ``parameters`` grouped as
``group.symbol`` (Table 2's symbols, plus assumed ones), each ``{value, unit, source}``, and
``effects``: the switchable fidelity options of the brief. ``inherits`` names a parent file.

Overrides:
- ``--set group.symbol=value`` sets a parameter in the unit its file states;
- ``--with effect[:name=value,...]`` switches an effect on and sets its parameters (unit in the name).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
import os
from pathlib import Path

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from thsa_verify.model import units
from thsa_verify.schema import Document, FileErrors, NumberError, Problem, did_you_mean, load_yaml
from thsa_verify.schema import parse_number as _parse_number
from thsa_verify.schema import problems_from_validation
from thsa_verify.model.effects import REGISTRY, effect_parameters_by_key
from thsa_verify.model.param_domains import domain_problem

PARAM_DIR = Path(__file__).parent / "parameters"
ENV_CONFIG_DIRS = "THSA_VERIFY_CONFIG_DIRS"  # extra folders of named configurations, searched first
SOLVER_METHODS = ("fixed", "adaptive")   # model.simulator.SOLVERS
# The integrator of a configuration that names none (``solver.method``): the adaptive solver, which agrees with
# the fixed kernel at dt/8 on every paper index, event and margin and is 5-7x faster (model/adaptive.py, issue 14).
# The fixed kernel stays the reference (``solver.method: fixed``, ``verify simulate --solver fixed``).
DEFAULT_SOLVER = "adaptive"


def config_dirs() -> list[Path]:
    """Folders where a configuration name (``full``, ``baseline``, ``mine``) is looked up, in order:
    those of ``$THSA_VERIFY_CONFIG_DIRS`` (a verification project sets it), then the shipped ones."""
    extra = [Path(s) for s in os.environ.get(ENV_CONFIG_DIRS, "").split(os.pathsep) if s]
    out: list[Path] = []
    for d in (*extra, PARAM_DIR):
        if d.is_dir() and all(d.resolve() != o.resolve() for o in out):
            out.append(d)
    return out


def named_config(ref: str) -> Path | None:
    for d in config_dirs():
        if (d / f"{ref}.yaml").exists():
            return d / f"{ref}.yaml"
    return None

# Views of the effect registry (model/effects.py) for the code that reads effects by id:
# effect -> {--with name: (parameter key, unit of the name)} and {--with name: physical bounds}.
EFFECTS: dict[str, dict[str, tuple[str, str]]] = {e.id: {p.name: (p.key, p.unit) for p in e.parameters}
                                                  for e in REGISTRY}
EFFECT_BOUNDS: dict[str, dict[str, tuple[float, float]]] = {e.id: {p.name: p.bounds for p in e.parameters}
                                                           for e in REGISTRY}
_EFFECT_OF_KEY = effect_parameters_by_key()


class ConfigError(Exception):
    """Bad configuration input; the message names the file or the option."""


@dataclass(frozen=True)
class Param:
    key: str
    value: float  # in the file's unit
    unit: str
    source: str

    @property
    def si(self) -> float:
        return units.to_si(self.value, self.unit)


@dataclass
class Config:
    """A resolved model configuration: parameters (file units) and effect switches."""

    name: str
    params: dict[str, Param]
    effects: dict[str, bool]
    solver: dict[str, Param]
    path: str = ""
    description: str = ""
    overrides: list[str] = field(default_factory=list)
    solver_method: str | None = None   # ``solver.method`` of the file: fixed | adaptive (None: DEFAULT_SOLVER)

    def si(self, key: str) -> float:
        return self.params[key].si

    def set(self, key: str, value: float, origin: str = "--set") -> None:
        if key not in self.params:
            raise ConfigError(f"{origin}: unknown parameter '{key}'{_did_you_mean(key, self.params)}")
        p = self.params[key]
        if not math.isfinite(value):
            raise ConfigError(f"{origin}: parameter '{key}' must be a finite number")
        why = domain_problem(key, float(value), p.unit)
        if why is not None:
            raise ConfigError(f"{origin}: parameter '{key}' {why}")
        self.params[key] = Param(key, float(value), p.unit, f"override ({origin})")
        self.overrides.append(f"{key}={value}")

    def effective(self, key: str) -> float:
        """SI value the kernel uses, with disabled effects at their "off" value (model/effects.py)."""
        v = self.si(key)
        hit = _EFFECT_OF_KEY.get(key)
        if hit is None or self.effects.get(hit[0].id, False) or hit[1].off is None:
            return v
        off = hit[1].off
        if isinstance(off, str):             # another parameter's value (e.g. Stribeck off: static = kinetic)
            return self.si(off)
        return units.to_si(off, hit[1].unit)

    def fingerprint(self) -> str:
        data = {
            "params": {k: [p.value, p.unit] for k, p in sorted(self.params.items())},
            "effects": dict(sorted(self.effects.items())),
            "solver": {k: [p.value, p.unit] for k, p in sorted(self.solver.items())},
        }
        # the integrator that makes the numbers, given or not: evidence of one solver is not the other's, and
        # a change of the default (it was fixed until issue 14's switch) must not pass for the same evidence
        data["solver_method"] = self.solver_method or DEFAULT_SOLVER
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]

    def copy(self) -> "Config":
        return Config(self.name, dict(self.params), dict(self.effects), dict(self.solver), self.path,
                      self.description, list(self.overrides), self.solver_method)

    def with_solver(self, method: str) -> "Config":
        """A copy that names ``method`` as its integrator (``solver.method``)."""
        out = self.copy()
        out.solver_method = method
        return out


def _did_you_mean(key: str, known) -> str:
    return did_you_mean(key, known)


class _Calibrated(BaseModel):
    """What a fitted parameter was fitted against and how (issue 11: calibration kept apart from validation)."""
    model_config = ConfigDict(extra="forbid")
    against: Annotated[str, Field(min_length=1)]
    method: Annotated[str, Field(min_length=1)]


class _Entry(BaseModel):
    """One parameter: ``{value, unit, source}``, and for a fitted one ``calibrated`` and its ``uncertainty``."""
    model_config = ConfigDict(extra="forbid")
    value: Annotated[float, Field(strict=True, allow_inf_nan=False)]
    unit: str
    source: Annotated[str, Field(min_length=1)]
    calibrated: _Calibrated | None = None
    uncertainty: dict | None = None


class _ParameterFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str | None = None
    description: str | None = None
    inherits: str | None = None
    source_note: str | None = None
    effects: dict[str, Annotated[bool, Field(strict=True)]] | None = None
    parameters: dict[str, dict[str, _Entry]] | None = None
    solver: dict[str, _Entry] | None = None
    # bounds of the quantities a diagnosis calibrates, checked by verification.diagnosis.calibration
    calibration: dict[str, dict[str, dict]] | None = None


_FILE_FIELDS = list(_ParameterFile.model_fields)


def _file_problems(doc: Document) -> list[Problem]:
    """Every problem of one parameter file, file:line:field each."""
    data = doc.data
    if not isinstance(data, dict):
        return [Problem(doc.path, None, None, "a configuration file must be a mapping")]
    problems = list(doc.duplicates)
    if isinstance(data.get("solver"), dict) and "method" in data["solver"]:
        data = dict(data, solver={k: v for k, v in data["solver"].items() if k != "method"})
        problems += _method_problems(doc)
    try:
        _ParameterFile.model_validate(data)
    except ValidationError as exc:
        for pr in problems_from_validation(exc, doc, (), {(): _FILE_FIELDS}):
            if pr.field and pr.field.count(".") >= 1 and pr.message == "required field is missing":
                pr = Problem(pr.path, pr.line, pr.field, "required field is missing (each parameter needs "
                             "'value', 'unit' and 'source': Table 2, or 'assumed: reason')")
            problems.append(pr)
    for section in ("parameters", "solver"):
        groups = data.get(section)
        if not isinstance(groups, dict):
            continue
        entries = [((g, s), e) for g, syms in groups.items() if isinstance(syms, dict) for s, e in syms.items()] \
            if section == "parameters" else [((g,), e) for g, e in groups.items()]
        for loc, entry in entries:
            unit = entry.get("unit") if isinstance(entry, dict) else None
            if isinstance(unit, str) and unit not in units.TO_SI:
                problems.append(Problem(doc.path, doc.line((section, *loc, "unit")), ".".join((section, *loc, "unit")),
                                        f"unknown unit '{unit}'{did_you_mean(unit, units.TO_SI)}"))
                continue
            value = entry.get("value") if isinstance(entry, dict) else None
            if isinstance(unit, str) and isinstance(value, (int, float)) and not isinstance(value, bool):
                why = domain_problem(".".join(loc), float(value), unit)
                if why is not None:
                    problems.append(Problem(doc.path, doc.line((section, *loc, "value")), ".".join((section, *loc, "value")),
                                            f"{'.'.join(loc)} {why}"))
    for eff in (data.get("effects") or {}) if isinstance(data.get("effects"), dict) else ():
        if eff not in EFFECTS:
            problems.append(Problem(doc.path, doc.line(("effects", eff)), f"effects.{eff}",
                                    f"unknown effect '{eff}'{did_you_mean(eff, EFFECTS)}"))
    return problems




def _method_problems(doc: Document) -> list[Problem]:
    """``solver.method: {value: fixed | adaptive, source: ...}``: the integrator (model/simulator.py)."""
    entry = doc.data["solver"]["method"]
    loc = ("solver", "method")
    if not isinstance(entry, dict) or set(entry) - {"value", "source"} or not entry.get("source"):
        return [Problem(doc.path, doc.line(loc), "solver.method",
                        "expected {value: fixed | adaptive, source: why}")]
    if entry.get("value") not in SOLVER_METHODS:
        return [Problem(doc.path, doc.line((*loc, "value")), "solver.method.value",
                        f"unknown solver {entry.get('value')!r} (known: {', '.join(SOLVER_METHODS)})"
                        f"{did_you_mean(str(entry.get('value')), SOLVER_METHODS)}")]
    return []


def _params(raw, section: str) -> dict[str, Param]:
    out: dict[str, Param] = {}
    for group, entries in (raw or {}).items():
        if section == "solver" and group == "method":
            continue
        pairs = [(group, entries)] if section == "solver" else [(f"{group}.{s}", e) for s, e in entries.items()]
        for key, spec in pairs:
            out[key] = Param(key, float(spec["value"]), str(spec["unit"]), str(spec["source"]))
    return out


def load_config(ref: str | Path = "full") -> Config:
    """Load a configuration by name (``full``, ``baseline``) or by path to a YAML file."""
    path = Path(ref)
    if not (path.suffix in (".yaml", ".yml") or path.exists()):
        path = named_config(str(ref))
        if path is None:
            names = sorted({p.stem for d in config_dirs() for p in d.glob("*.yaml")})
            raise ConfigError(f"unknown configuration '{ref}' (known: {', '.join(names)}; or give a YAML file)")
    elif not path.exists():
        raise ConfigError(f"{path}: configuration file not found")
    cfg = _load(path, seen=())
    for e in REGISTRY:          # effect parameters the file does not give: the registry's default
        for p in e.parameters:
            if p.key not in cfg.params and p.default is not None:
                cfg.params[p.key] = Param(p.key, float(p.default[0]), p.unit, p.default[1])
    return cfg


def _load(path: Path, seen: tuple) -> Config:
    if path.resolve() in seen:
        raise ConfigError(f"{path}: 'inherits' forms a cycle")
    try:
        doc = load_yaml(path)
    except FileErrors as exc:
        raise ConfigError(str(exc)) from None
    problems = _file_problems(doc)
    if problems:
        raise ConfigError("\n".join(str(p) for p in problems))
    data = doc.data
    if data.get("inherits") is not None:
        parent_ref = str(data["inherits"])
        parent_path = Path(parent_ref) if parent_ref.endswith((".yaml", ".yml")) else (named_config(parent_ref) or PARAM_DIR / f"{parent_ref}.yaml")
        if not parent_path.is_absolute() and not parent_path.exists():
            parent_path = path.parent / parent_ref
        base = _load(parent_path, seen + (path.resolve(),))
    else:
        base = Config(name="", params={}, effects={e: False for e in EFFECTS}, solver={})
    params = dict(base.params)
    params.update(_params(data.get("parameters"), "parameters"))
    solver = dict(base.solver)
    solver.update(_params(data.get("solver"), "solver"))
    effects = dict(base.effects)
    effects.update(data.get("effects") or {})
    name = str(data.get("name") or path.stem)
    method = ((data.get("solver") or {}).get("method") or {}).get("value", base.solver_method)
    return Config(name=name, params=params, effects=effects, solver=solver, path=str(path),
                  description=str(data.get("description") or ""), solver_method=method)


def parse_number(text: str, origin: str) -> float:
    try:
        return _parse_number(text)
    except NumberError as exc:
        raise ConfigError(f"{origin}: {exc}") from None


def apply_sets(cfg: Config, sets: list[str] | None) -> Config:
    for item in sets or []:
        if "=" not in item:
            raise ConfigError(f"--set {item}: expected KEY=VALUE, e.g. noback.mu_s=0.007")
        key, text = item.split("=", 1)
        key = key.strip()
        cfg.set(key, parse_number(text.strip(), f"--set {item}"), origin=f"--set {item}")
    return cfg


def apply_withs(cfg: Config, withs: list[str] | None) -> Config:
    for item in withs or []:
        effect, _, rest = item.partition(":")
        effect = effect.strip()
        if effect not in EFFECTS:
            raise ConfigError(f"--with {item}: unknown effect '{effect}'{_did_you_mean(effect, EFFECTS)}; effects: {', '.join(EFFECTS)}")
        cfg.effects[effect] = True
        cfg.overrides.append(f"with {effect}")
        if not rest.strip():
            continue
        for pair in rest.split(","):
            if "=" not in pair:
                raise ConfigError(f"--with {item}: expected name=value after ':', e.g. {effect}:{next(iter(EFFECTS[effect]))}=1")
            name, text = (s.strip() for s in pair.split("=", 1))
            if name not in EFFECTS[effect]:
                raise ConfigError(f"--with {item}: effect '{effect}' has no parameter '{name}' (parameters: {', '.join(EFFECTS[effect])})")
            pkey, unit = EFFECTS[effect][name]
            value = parse_number(text, f"--with {item}")
            lo, hi = EFFECT_BOUNDS[effect][name]
            if not lo <= value <= hi:
                raise ConfigError(f"--with {item}: {name}={text} is outside its physical range [{lo:g}, {hi:g}]")
            p = cfg.params[pkey]
            cfg.set(pkey, units.from_si(units.to_si(value, unit), p.unit), origin=f"--with {item}")
    return cfg


def resolve(config: str | Path | Config = "full", sets=None, withs=None) -> Config:
    cfg = config.copy() if isinstance(config, Config) else load_config(config)
    apply_withs(cfg, withs)
    apply_sets(cfg, sets)
    return cfg
