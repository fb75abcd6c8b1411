"""Tolerance and Monte Carlo campaigns: the spec, the parameter distributions and the sample design.

A campaign spec (YAML, ``verification/campaigns/``) names the requirements, the scenarios (case ids
or case files) and the parameter distributions, in the unit the parameter file states::

    id: tolerances
    title: Manufacturing tolerances of the no-back and the load path
    samples: 2000              # default; `--samples N` overrides
    seed: 20261212             # default; `--seed S` overrides
    design: lhs                # lhs (Latin hypercube) | sobol (scrambled) | saltelli, scipy.stats.qmc
    dt_s: 5.0e-5               # solver.dt of every run (default: the configuration's): the fixed kernel's step,
                               # the adaptive solver's log and switch-location grid
    requirements:              # ids, or id: {target: P, confidence: C} for a statistical verdict
      THSA-PER-001: {target: 1.0e-3, confidence: 0.95}
      THSA-SAF-004: {}
    scenarios: [paper-5.1-triangular-load, track-up-tension]
    parameters:
      noback.mu_s: {distribution: normal, tolerance: 20%}        # 3 sigma = 20 %, truncated at +-20 %
      noback.F_p:  {distribution: uniform, tolerance: 10%}
      load_path.b_pb: {distribution: uniform, bounds: [0.65, 0.85]}   # mm, the file's unit
      load_path.k_p_u: {distribution: triangular, tolerance: 15%}     # mode at the nominal value
      screw.f_c: {distribution: normal, tolerance: 0.001, sigma: 0.0005}  # absolute, in the file's unit

Operating conditions can be drawn too: ``conditions`` maps a profile field of the scenarios
(``command.<field>`` in mm/s, ``load.<field>`` in N, e.g. ``load.value`` of a constant load or
``command.amplitude``) to a distribution with absolute ``bounds``; every scenario must have that
field, and each sample runs the scenarios with the drawn value (generated scenarios)::

    conditions:
      load.value: {distribution: uniform, bounds: [15000, 29000]}

A condition key prefixed with a scenario id (``paper-5.1-triangular-load:load.delay_s``) is drawn
for that scenario alone; only it must have the field (a case-level stand-in, e.g. the 5.1 load
generator's delay, carried as an uncertain value).

``tolerance`` is relative when written with ``%``, absolute (file unit) otherwise; ``bounds``
gives the absolute interval. Normal distributions are truncated to their bounds (``sigma``
defaults to a third of the half-width, ``mean`` to the nominal value); triangular ones peak at
``mode`` (default the nominal value). The nominal value is the one of the spec's ``config``
(default ``full``). A sampled value is applied after the case's own ``sets``.

A normal parameter may carry an acceptance ``screen``: every unit is measured (``sigma`` the
measurement's standard deviation, absolute or ``%`` of nominal) and rejected above ``limit`` (file
unit), so the drawn law is the process law times P(measurement <= limit), on the bounds::

      noback.mu_s: {distribution: normal, sigma: 2.333e-4, bounds: [6.3e-3, 7.455e-3],
                    screen: {limit: 7.35e-3, sigma: 0.5%}}

``design: saltelli`` draws the A, B and AB_i matrices of Saltelli's scheme from one scrambled
Sobol sequence, so the statistics also give first-order and total Sobol indices of each margin;
``samples`` must then be n x (variables + 2) with n a power of two. Every row is still a draw
from the joint distribution, so the probability estimates hold as for the other designs.

Sample ``i`` is row ``i`` of one design drawn for the whole campaign from (design, seed, samples),
so its parameter values do not depend on how the work is split between workers or machines.
Every problem in a spec is reported with file, line and field.
"""
from __future__ import annotations

import hashlib
import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError
from pydantic_core import PydanticCustomError
from typing_extensions import Annotated

from thsa_verify.model.params import ConfigError, resolve
from thsa_verify.schema import Document, FileErrors, Problem, did_you_mean, load_yaml, problems_from_validation

from thsa_verify.verification.evidence.cases import Case, load_case
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.requirements.items import Criterion, Requirement, load_requirements

def campaigns_dir() -> Path:
    """The active project's campaign specs (:mod:`thsa_verify.verification.project`)."""
    from thsa_verify.verification import project

    return project.current().campaigns
DESIGNS = ("lhs", "sobol", "saltelli")
DISTRIBUTIONS = ("normal", "uniform", "triangular")
PROFILE_UNITS = {"command": "mm/s", "load": "N"}
DEFAULT_CONFIDENCE = 0.95
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True)
class Distribution:
    """One toleranced parameter: its law on [low, high], in the parameter file's unit."""

    key: str
    kind: str
    nominal: float
    unit: str
    low: float
    high: float
    mean: float | None = None   # normal
    sigma: float | None = None  # normal
    mode: float | None = None   # triangular
    reason: str = ""
    screen_limit: float | None = None  # normal, screened: units whose measured value exceeds this are rejected
    screen_sigma: float | None = None  # the standard deviation of that acceptance measurement

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Values for unit-interval points ``u`` (inverse CDF), always within [low, high]."""
        from scipy import stats

        u = np.asarray(u, dtype=float)
        if self.kind == "uniform":
            x = self.low + u * (self.high - self.low)
        elif self.kind == "triangular":
            width = self.high - self.low
            x = stats.triang.ppf(u, (self.mode - self.low) / width, loc=self.low, scale=width)
        elif self.screen_limit is not None:
            x = np.interp(u, *self._screened_cdf())
        else:
            a, b = (self.low - self.mean) / self.sigma, (self.high - self.mean) / self.sigma
            x = stats.truncnorm.ppf(u, a, b, loc=self.mean, scale=self.sigma)
        return np.clip(x, self.low, self.high)

    def _screened_cdf(self, n: int = 4001) -> tuple[np.ndarray, np.ndarray]:
        """(CDF, x) on [low, high] of the units an acceptance screen lets through: the process density
        N(mean, sigma) times the probability that a measurement x + N(0, screen_sigma) is at most screen_limit."""
        from scipy import stats

        x = np.linspace(self.low, self.high, n)
        pdf = stats.norm.pdf(x, self.mean, self.sigma) * stats.norm.cdf((self.screen_limit - x) / self.screen_sigma)
        cdf = np.concatenate(([0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]) * np.diff(x))))
        return cdf / cdf[-1], x

    def describe(self) -> str:
        if self.kind == "triangular":
            law = f"triangular, mode {self.mode:.6g}"
        elif self.kind == "normal":
            law = f"normal, mean {self.mean:.6g}, sigma {self.sigma:.4g}, truncated"
            if self.screen_limit is not None:
                law += f", screened: measured <= {self.screen_limit:.6g} (measurement sigma {self.screen_sigma:.4g})"
        else:
            law = "uniform"
        return f"{self.key}: {law} on [{self.low:.6g}, {self.high:.6g}] {self.unit} (nominal {self.nominal:.6g})"

    def as_dict(self) -> dict:
        return {"key": self.key, "distribution": self.kind, "nominal": self.nominal, "unit": self.unit,
                "low": self.low, "high": self.high, "mean": self.mean, "sigma": self.sigma, "mode": self.mode,
                "screen_limit": self.screen_limit, "screen_sigma": self.screen_sigma}


@dataclass(frozen=True)
class Target:
    """A statistical acceptance: P(violation) <= ``probability`` with ``confidence``."""

    probability: float
    confidence: float = DEFAULT_CONFIDENCE


@dataclass(frozen=True)
class Check:
    """One requirement as the campaign evaluates it: its criteria and the campaign cases each applies to."""

    requirement: str
    criteria: tuple[tuple[Criterion, tuple[str, ...]], ...]
    target: Target | None = None


@dataclass(frozen=True)
class Spec:
    id: str
    title: str
    path: Path
    samples: int
    seed: int
    design: str
    dt_s: float | None
    config: str
    checks: tuple[Check, ...]
    cases: tuple[Case, ...]
    parameters: tuple[Distribution, ...]
    description: str = ""
    raw: dict = field(default_factory=dict, compare=False)
    conditions: tuple[Distribution, ...] = ()

    @property
    def keys(self) -> list[str]:
        """Every sampled variable: the model parameters, then the operating conditions."""
        return [d.key for d in self.parameters + self.conditions]

    def with_overrides(self, samples: int | None = None, seed: int | None = None) -> "Spec":
        from dataclasses import replace

        if samples is not None and not 1 <= samples <= MAX_SAMPLES:
            raise InputError(f"must be between 1 and {MAX_SAMPLES}", field="--samples")
        if samples is not None and self.design == "saltelli":
            why = saltelli_problem(samples, len(self.keys))
            if why:
                raise InputError(why, field="--samples")
        return replace(self, samples=self.samples if samples is None else int(samples),
                       seed=self.seed if seed is None else int(seed))

    @property
    def sobol_base(self) -> int | None:
        """n of the Saltelli design (samples = n x (variables + 2)), None for the other designs."""
        return self.samples // (len(self.keys) + 2) if self.design == "saltelli" else None

    def fingerprint(self) -> str:
        """Everything the samples are computed from: spec, design, cases, criteria and model parameters."""
        cfg = resolve(self.config)
        data = {
            "spec": {k: v for k, v in self.raw.items() if k not in ("samples", "seed", "title", "description")},
            "samples": self.samples, "seed": self.seed, "design": self.design, "dt_s": self.dt_s,
            "cases": {c.id: c.definition_fingerprint() for c in self.cases},
            "criteria": {ch.requirement: [[c.normative(), list(cs)] for c, cs in ch.criteria] for ch in self.checks},
            "config": cfg.fingerprint(),
        }
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


# ---------------------------------------------------------------- locations of problems
class _Where:
    def __init__(self, path: Path, lines: dict[tuple, int]):
        self.path, self.lines = path, lines
        self.problems: list[Problem] = []   # every problem of the file found so far

    def error(self, message: str, *keys) -> InputError:
        line = None
        for n in range(len(keys), 0, -1):
            line = self.lines.get(tuple(keys[:n]))
            if line is not None:
                break
        name = ".".join(str(k) if not isinstance(k, int) else f"[{k}]" for k in keys).replace(".[", "[") or None
        err = InputError(message, path=str(self.path), line=line, field=name)
        err.problem = Problem(str(self.path), line, name, message)
        return err


def _collect(problems: list, fn, *args):
    """Run one independent check of the spec; record its problem instead of stopping at it."""
    try:
        return fn(*args)
    except InputError as exc:
        problems.extend(getattr(exc, "problems", None) or [getattr(exc, "problem", None) or Problem(None, None, None, str(exc))])
        return None


_hint = did_you_mean


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(float(x))


def _shape(check, message: str):
    """A field validator that keeps the spec's own words for a wrong value."""
    def run(v: Any) -> Any:
        if not check(v):
            raise PydanticCustomError("spec", message.replace("{v}", repr(v)))
        return v
    return BeforeValidator(run)


def _whole(lo: int, hi: int | None):
    return lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= lo and (hi is None or v <= hi)


def _amount(value: Any, nominal: float, w: _Where, *keys) -> float:
    """'20%' / '20 %' -> relative to the nominal value; a number -> absolute, in the file's unit."""
    if isinstance(value, str) and value.strip().endswith("%"):
        try:
            pct = float(value.strip()[:-1].strip().lstrip("+").lstrip("±"))
        except ValueError:
            raise w.error(f"expected a percentage such as '20%', got {value!r}", *keys) from None
        if pct <= 0:
            raise w.error("must be positive", *keys)
        if nominal == 0:
            raise w.error("a relative tolerance of a parameter whose nominal value is 0 is 0; give an absolute value", *keys)
        return abs(nominal) * pct / 100.0
    if not _is_number(value):
        raise w.error(f"expected a number (file unit) or a percentage such as '20%', got {value!r}", *keys)
    if float(value) <= 0:
        raise w.error("must be positive", *keys)
    return float(value)


def _distribution_name(v: Any) -> str:
    if v not in DISTRIBUTIONS:
        raise PydanticCustomError("spec", f"expected one of {', '.join(DISTRIBUTIONS)}, got {v!r}{_hint(v, DISTRIBUTIONS)}")
    return v


_NUMBER_OR_PERCENT = _shape(lambda v: _is_number(v) or isinstance(v, str),
                            "expected a number (file unit) or a percentage such as '20%', got {v}")
_NUMBER = _shape(_is_number, "expected a number in the parameter's unit, got {v}")
_PAIR = _shape(lambda v: isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v),
               "expected [low, high] in the parameter's unit, got {v}")


class ConditionFile(BaseModel):
    """A drawn operating condition: its law on absolute bounds (the profile field's unit)."""

    model_config = ConfigDict(extra="forbid")

    distribution: Annotated[str, BeforeValidator(_distribution_name)]
    bounds: Annotated[list, _PAIR] | None = None
    sigma: Annotated[Any, _NUMBER_OR_PERCENT] | None = None
    mean: Annotated[float, _NUMBER] | None = None
    mode: Annotated[float, _NUMBER] | None = None
    reason: str = ""


class ScreenFile(BaseModel):
    """An acceptance screen of a normal parameter: units measured above ``limit`` are rejected."""

    model_config = ConfigDict(extra="forbid")

    limit: Annotated[float, _NUMBER]
    sigma: Annotated[Any, _NUMBER_OR_PERCENT]


class DistributionFile(ConditionFile):
    """A toleranced parameter: its law, and either a tolerance about the nominal value or bounds."""

    tolerance: Annotated[Any, _NUMBER_OR_PERCENT] | None = None
    screen: ScreenFile | None = None


class TargetFile(BaseModel):
    """A statistical acceptance: P(violation) <= target with confidence."""

    model_config = ConfigDict(extra="forbid")

    target: Annotated[float, _shape(lambda v: _is_number(v) and 0 < float(v) < 1,
                                    "a probability strictly between 0 and 1, got {v}")]
    confidence: Annotated[float, _shape(lambda v: _is_number(v) and 0.5 <= float(v) < 1,
                                        "a confidence level in [0.5, 1), got {v}")] = DEFAULT_CONFIDENCE


PARAM_FIELDS = tuple(DistributionFile.model_fields)
TARGET_FIELDS = tuple(TargetFile.model_fields)


def _shape_problems(model, raw: dict, w: _Where, prefix: tuple = ()) -> tuple[Any, list[Problem]]:
    """``raw`` validated by ``model`` at ``prefix``: (the model or None, every problem at file:line:field)."""
    try:
        return model.model_validate(raw), []
    except ValidationError as exc:
        doc = Document(w.path, raw, w.lines)
        return None, problems_from_validation(exc, doc, prefix, {tuple(map(str, prefix)): list(model.model_fields)})


def _entry_problems(model, raw: dict, w: _Where, where: tuple, extra_words: dict | None = None):
    """One entry (a parameter, a condition, a target) validated by ``model``; InputError with all its problems."""
    entry, probs = _shape_problems(model, raw, w, where)
    if probs:
        raise InputError.from_problems([
            Problem(p.path, p.line, p.field, p.message + (extra_words or {}).get(p.field.rsplit(".", 1)[-1], "")
                    if p.message.startswith("unknown field") else p.message) for p in probs])
    return entry


def _distribution(key: str, raw: Any, cfg, w: _Where) -> Distribution:
    where = ("parameters", key)
    if key not in cfg.params:
        raise w.error(f"unknown parameter{_hint(key, cfg.params)}", *where)
    if not isinstance(raw, dict):
        raise w.error("expected a mapping such as {distribution: uniform, tolerance: 10%}", *where)
    _entry_problems(DistributionFile, raw, w, where)
    kind = raw.get("distribution")
    p = cfg.params[key]
    nominal = float(p.value)
    if ("tolerance" in raw) == ("bounds" in raw):
        raise w.error("give either 'tolerance' (nominal +- amount) or 'bounds' [low, high]", *where)
    if "tolerance" in raw:
        tol = _amount(raw["tolerance"], nominal, w, *where, "tolerance")
        low, high = nominal - tol, nominal + tol
    else:
        b = raw["bounds"]
        if not (isinstance(b, list) and len(b) == 2 and all(_is_number(x) for x in b)):
            raise w.error(f"expected [low, high] in {p.unit}, got {b!r}", *where, "bounds")
        low, high = float(b[0]), float(b[1])
    if not low < high:
        raise w.error(f"empty interval [{low:g}, {high:g}]", *where, "bounds" if "bounds" in raw else "tolerance")
    if nominal > 0 and low < 0 or nominal < 0 and high > 0:
        raise w.error(f"the interval [{low:g}, {high:g}] {p.unit} crosses zero: the parameter would change sign",
                      *where, "bounds" if "bounds" in raw else "tolerance")
    mean = sigma = mode = None
    for k in ("mean", "mode"):
        if k in raw and not _is_number(raw[k]):
            raise w.error(f"expected a number in {p.unit}, got {raw[k]!r}", *where, k)
    if kind != "normal" and ("sigma" in raw or "mean" in raw):
        raise w.error(f"'sigma' and 'mean' belong to a normal distribution, not a {kind} one", *where,
                      "sigma" if "sigma" in raw else "mean")
    if kind != "triangular" and "mode" in raw:
        raise w.error(f"'mode' belongs to a triangular distribution, not a {kind} one", *where, "mode")
    if kind == "normal":
        mean = float(raw.get("mean", nominal))
        sigma = _amount(raw["sigma"], nominal, w, *where, "sigma") if "sigma" in raw else (high - low) / 6.0
        if not low <= mean <= high:
            raise w.error(f"mean {mean:g} lies outside [{low:g}, {high:g}]", *where, "mean")
    if kind == "triangular":
        mode = float(raw.get("mode", nominal))
        if not low <= mode <= high:
            raise w.error(f"mode {mode:g} lies outside [{low:g}, {high:g}]", *where, "mode")
    screen_limit = screen_sigma = None
    if "screen" in raw:
        if kind != "normal":
            raise w.error(f"'screen' belongs to a normal distribution, not a {kind} one", *where, "screen")
        screen_limit = float(raw["screen"]["limit"])
        screen_sigma = _amount(raw["screen"]["sigma"], nominal, w, *where, "screen", "sigma")
        if not low < screen_limit < high:
            raise w.error(f"screen limit {screen_limit:g} lies outside ({low:g}, {high:g}): the bounds must leave room for "
                          "the units the measurement's error lets through", *where, "screen", "limit")
    return Distribution(key, kind, nominal, p.unit, low, high, mean, sigma, mode, str(raw.get("reason", "")),
                        screen_limit, screen_sigma)


def vary_case(case: Case, conditions: dict[str, float]) -> Case:
    """The case with its profile fields (``command.amplitude``, ``load.value``, ...) set to the given values."""
    from thsa_verify.verification.evidence.cases import parse_case

    if not conditions:
        return case
    raw = dict(case.raw)
    for key, value in conditions.items():
        scope, _, key = key.rpartition(":")
        if scope and scope != case.id:   # a condition of another scenario
            continue
        part, name = key.split(".", 1)
        raw[part] = {**raw[part], name: float(value)}
    return parse_case(raw, case.path, case.lines)


def _condition(key: str, raw: Any, cases: tuple[Case, ...], w: _Where) -> Distribution:
    where = ("conditions", key)
    scope, _, field_key = key.rpartition(":")
    if scope:
        cases = tuple(c for c in cases if c.id == scope)
        if not cases:
            raise w.error(f"'{scope}' is not one of the campaign's scenarios", *where)
    part, _, name = field_key.partition(".")
    if part not in PROFILE_UNITS or not name:
        raise w.error("a condition is a profile field: command.<field> (mm/s) or load.<field> (N), e.g. load.value", *where)
    if not isinstance(raw, dict):
        raise w.error("expected a mapping such as {distribution: uniform, bounds: [low, high]}", *where)
    _entry_problems(ConditionFile, raw, w, where,
                    {"tolerance": " (a condition takes absolute 'bounds')"})
    kind = raw.get("distribution")
    b = raw.get("bounds")
    unit = "s" if name.endswith("_s") else PROFILE_UNITS[part]  # start_s, delay_s, period_s are times
    if not (isinstance(b, list) and len(b) == 2 and all(_is_number(x) for x in b)) or not float(b[0]) < float(b[1]):
        raise w.error(f"expected [low, high] in {unit} with low < high, got {b!r}", *where, "bounds")
    low, high = float(b[0]), float(b[1])
    for case in cases:
        prof = case.raw.get(part)
        if not isinstance(prof, dict) or not _is_number(prof.get(name)):
            raise w.error(f"scenario '{case.id}' has no numeric {part} field '{name}' (its {part}: {prof!r})", *where)
        for value in (low, high):
            try:
                vary_case(case, {key: value})
            except InputError as exc:
                raise w.error(f"scenario '{case.id}' with {key} = {value:g}: {exc}", *where, "bounds") from None
    mid = 0.5 * (low + high)
    mean = sigma = mode = None
    if kind == "normal":
        mean = float(raw.get("mean", mid))
        sigma = float(raw["sigma"]) if _is_number(raw.get("sigma")) and raw["sigma"] > 0 else (high - low) / 6.0
        if not low <= mean <= high:
            raise w.error(f"mean {mean:g} lies outside [{low:g}, {high:g}]", *where, "mean")
    elif kind == "triangular":
        mode = float(raw.get("mode", mid))
        if not low <= mode <= high:
            raise w.error(f"mode {mode:g} lies outside [{low:g}, {high:g}]", *where, "mode")
    return Distribution(key, kind, mid, unit, low, high, mean, sigma, mode, str(raw.get("reason", "")))


def _target(rid: str, raw: Any, w: _Where) -> Target | None:
    where = ("requirements", rid)
    if raw is None or raw == {}:
        return None
    if not isinstance(raw, dict):
        raise w.error("expected {target: P, confidence: C} or nothing", *where)
    if "target" not in raw:
        raise w.error("a statistical verdict needs 'target' (the largest acceptable P(violation))", *where)
    t = _entry_problems(TargetFile, raw, w, where)
    return Target(float(t.target), float(t.confidence))


def _checks(raw_reqs: Any, cases: tuple[Case, ...], reqs_dir: Path | None, w: _Where) -> tuple[Check, ...]:
    if isinstance(raw_reqs, list):
        if not all(isinstance(r, str) for r in raw_reqs):
            raise w.error("expected a list of requirement ids or a mapping id: {target, confidence}", "requirements")
        items = {r: None for r in raw_reqs}
    elif isinstance(raw_reqs, dict):
        items = dict(raw_reqs)
    else:
        raise w.error("expected a list of requirement ids or a mapping id: {target, confidence}", "requirements")
    if not items:
        raise w.error("name at least one requirement", "requirements")
    loaded = load_requirements(reqs_dir)
    known: dict[str, Requirement] = {r.id: r for r in loaded.requirements}
    case_ids = {c.id for c in cases}
    out = []
    for rid, raw_t in items.items():
        rid = str(rid)
        if rid not in known:
            raise w.error(f"unknown requirement '{rid}'{_hint(rid, known)}", "requirements", rid)
        errors = [p for p in loaded.problems if p.level == "error" and p.item == rid]
        if errors:
            raise w.error(f"requirement '{rid}' has integrity errors (see `verify check`): {errors[0]}", "requirements", rid)
        req = known[rid]
        linked = {c.id for c in cases if c.id in req.verified_by or rid in c.verifies}
        crits = []
        for c in req.criteria:
            if getattr(c, "compiled", None) is not None:
                continue  # STL criteria are judged per case by verify run, not per campaign sample
            on = sorted((set(c.cases) & case_ids) if c.cases else linked)
            if on:
                crits.append((c, tuple(on)))
        if not crits:
            raise w.error(f"none of the campaign's scenarios verifies '{rid}' (its cases: "
                          f"{', '.join(sorted(req.verified_by)) or 'none'})", "requirements", rid)
        out.append(Check(rid, tuple(crits), _target(rid, raw_t, w)))
    return tuple(out)


def _scenarios(raw: Any, spec_path: Path, w: _Where) -> tuple[Case, ...]:
    if not isinstance(raw, list) or not raw or not all(isinstance(s, str) for s in raw):
        raise w.error("expected a non-empty list of case ids or case files", "scenarios")
    out, seen = [], set()
    for i, ref in enumerate(raw):
        p = Path(ref)
        if p.suffix in (".yaml", ".yml") and not p.is_absolute():
            p = spec_path.parent / p
            ref = str(p)
        try:
            case = load_case(ref)
        except InputError as exc:
            raise w.error(str(exc), "scenarios", i) from None
        if case.kind != "simulation":
            raise w.error(f"case '{case.id}' is an analysis; a campaign samples simulations", "scenarios", i)
        if case.id in seen:
            raise w.error(f"case '{case.id}' is listed twice", "scenarios", i)
        seen.add(case.id)
        out.append(case)
    return tuple(out)


class SpecFile(BaseModel):
    """The fields of a campaign spec file (the module docstring shows each); the rules between
    fields (parameters of the configuration, cases of the requirements, the Saltelli size) follow."""

    model_config = ConfigDict(extra="forbid")

    id: Annotated[Any, _shape(lambda v: isinstance(v, (str, int)) and str(v).strip() != "", "expected a name, got {v}")]
    title: Annotated[Any, _shape(lambda v: isinstance(v, str) and v.strip() != "", "expected a one-line title, got {v}")]
    description: Annotated[Any, _shape(lambda v: isinstance(v, str), "expected text, got {v}")] = ""
    samples: Annotated[int, _shape(_whole(1, MAX_SAMPLES),
                                   f"expected a whole number of samples between 1 and {MAX_SAMPLES}, got {{v}}")] = 1000
    seed: Annotated[int, _shape(_whole(0, None), "expected a non-negative whole number, got {v}")] = 0
    design: Annotated[str, BeforeValidator(lambda v: _design(v))] = "lhs"
    dt_s: Annotated[float, _shape(lambda v: _is_number(v) and 0 < float(v) <= 1e-4,
                                  "a solver step in (0, 1e-4] s (the explicit step is unstable above ~1e-4 s), got {v}")] | None = None
    config: Annotated[Any, _shape(lambda v: isinstance(v, str) and v.strip() != "",
                                  "expected a configuration name (full, baseline) or a file, got {v}")] = "full"
    requirements: Any
    scenarios: Any
    parameters: Annotated[dict, _shape(lambda v: isinstance(v, dict) and bool(v),
                                       "expected a mapping of parameter key: distribution")]
    conditions: Annotated[dict, _shape(lambda v: isinstance(v, dict),
                                       "expected a mapping of profile field: distribution")] | None = None


def _design(v: Any) -> str:
    if v not in DESIGNS:
        raise PydanticCustomError("spec", f"expected one of {', '.join(DESIGNS)}, got {v!r}{_hint(v, DESIGNS)}")
    return v


TOP_FIELDS = tuple(SpecFile.model_fields)
REQUIRED = tuple(k for k, f in SpecFile.model_fields.items() if f.is_required())


def parse_spec(raw: Any, path: Path, lines: dict[tuple, int] | None = None, requirements_dir: Path | None = None) -> Spec:
    """The campaign spec; every independent problem of the file is reported at once (InputError).

    The fields' shapes are one pydantic model (:class:`SpecFile`); a field that is wrong or missing
    only holds back the checks that need it, so a file shows all its problems in one run."""
    w = _Where(Path(path), lines or {})
    if not isinstance(raw, dict):
        raise w.error("a campaign spec must be a YAML mapping")
    problems = w.problems
    top, found = _shape_problems(SpecFile, raw, w)
    problems += found
    bad = {p.field.split(".")[0].split("[")[0] for p in found if p.field}
    ok = (lambda k: k in raw and k not in bad)
    config = str(raw.get("config", "full"))
    cfg = None
    if "config" not in bad:
        try:
            cfg = resolve(config)
        except ConfigError as exc:
            problems.append(w.error(str(exc), "config").problem)
    dists: list = []
    if ok("parameters") and cfg is not None:
        dists = [_collect(problems, _distribution, str(k), v, cfg, w) for k, v in raw["parameters"].items()]
    cases = (_collect(problems, _scenarios, raw["scenarios"], Path(path), w) or ()) if "scenarios" in raw else ()
    for i, case in enumerate(cases):
        try:
            case_cfg = resolve(case.config, sets=list(case.sets), withs=list(case.withs))
        except ConfigError as exc:
            problems.append(w.error(f"case '{case.id}': {exc}", "scenarios", i).problem)
            continue
        missing = [d.key for d in dists if d is not None and d.key not in case_cfg.params]
        if missing:
            problems.append(w.error(f"case '{case.id}' runs configuration '{case.config}', which has no parameter "
                                    f"'{missing[0]}'", "scenarios", i).problem)
    checks = _collect(problems, _checks, raw["requirements"], cases, requirements_dir, w) \
        if cases and "requirements" in raw else None
    conditions: list = []
    if "conditions" not in bad:
        conditions = [_collect(problems, _condition, str(k), v, cases, w) for k, v in (raw.get("conditions") or {}).items()]
    if top is not None and top.design == "saltelli" and not problems:
        why = saltelli_problem(top.samples, len(dists) + len(conditions))
        if why:
            problems.append(w.error(why, "samples").problem)
    if problems:
        raise InputError.from_problems(problems)
    return Spec(id=str(top.id), title=str(top.title), path=Path(path), samples=top.samples, seed=top.seed,
                design=top.design, dt_s=top.dt_s, config=config, checks=checks, cases=cases,
                parameters=tuple(dists), description=str(raw.get("description", "")), raw=raw,
                conditions=tuple(conditions))


def load_spec(ref: str | Path, requirements_dir: Path | None = None) -> Spec:
    """A campaign spec by path, or by name in ``verification/campaigns/``."""
    path = Path(ref)
    if not path.exists() and path.suffix not in (".yaml", ".yml"):
        path = campaigns_dir() / f"{ref}.yaml"
    if not path.exists():
        known = sorted(p.stem for p in campaigns_dir().glob("*.yaml"))
        raise InputError(f"campaign spec not found{_hint(Path(ref).stem, known)}; shipped specs: {', '.join(known) or 'none'}",
                         path=str(ref))
    try:
        doc = load_yaml(path)
    except FileErrors as exc:
        raise InputError.from_problems(exc.problems) from None
    if doc.duplicates:
        raise InputError.from_problems(doc.duplicates)
    return parse_spec(doc.data, path, doc.lines, requirements_dir)


# ---------------------------------------------------------------- the design
def saltelli_problem(samples: int, dims: int) -> str | None:
    n, rest = divmod(samples, dims + 2)
    if rest == 0 and n >= 2 and n & (n - 1) == 0:
        return None
    options = ", ".join(str((dims + 2) * 2 ** m) for m in range(5, 10))
    return (f"a saltelli design of {dims} variables needs n x {dims + 2} samples with n a power of two "
            f"(e.g. {options}); got {samples}")


def unit_design(design: str, dims: int, samples: int, seed: int) -> np.ndarray:
    """(samples, dims) points in [0, 1): scrambled Sobol, Latin hypercube or Saltelli's
    [A; B; AB_0; ...; AB_{d-1}] (AB_i: A with column i taken from B), from the seed alone."""
    from scipy.stats import qmc

    if design == "saltelli":
        n = samples // (dims + 2)
        base = qmc.Sobol(d=2 * dims, scramble=True, seed=seed).random(n)
        a, b = base[:, :dims], base[:, dims:]
        blocks = [a, b]
        for i in range(dims):
            ab = a.copy()
            ab[:, i] = b[:, i]
            blocks.append(ab)
        return np.vstack(blocks)
    if design == "sobol":
        engine = qmc.Sobol(d=dims, scramble=True, seed=seed)
        with warnings.catch_warnings():  # a prefix of a 2^m Sobol sequence is still a valid design
            warnings.simplefilter("ignore", UserWarning)
            return engine.random(samples)
    return qmc.LatinHypercube(d=dims, seed=seed).random(samples)


def sample_values(spec: Spec) -> np.ndarray:
    """(samples, variables) values in the file units (parameters, then conditions); row i is sample i."""
    dists = spec.parameters + spec.conditions
    u = unit_design(spec.design, len(dists), spec.samples, spec.seed)
    return np.column_stack([d.ppf(u[:, j]) for j, d in enumerate(dists)])
