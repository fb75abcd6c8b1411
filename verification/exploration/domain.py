"""Exploration domains: the ``exploration:`` block of a requirement item, parsed and checked.

A requirement declares where ``verify explore`` may search for a scenario that breaks it::

    exploration:
      strategy: hold            # hold | tracking | nominal | fault (what kind of scenario)
      config: full              # model configuration the scenarios run on (default full)
      duration_s: [4, 6]        # total simulated time: a number or [min, max]
      load_N: [-40000, 40000]   # load envelope, tensile positive
      load_rate_N_s: 80000      # largest |dF/dt| of a generated load profile
      min_abs_load_N: 1000      # constant loads, or the hold strategy's held (final) load: keep |F| above this
      load_shapes: [constant, ramp, triangle, sine, steps]
      speed_mm_s: [5, 15]       # |command amplitude| band (the actuator's limit is 15 mm/s)
      accel_mm_s2: 30           # largest command acceleration (the actuator's limit is 30 mm/s^2)
      command_shapes: [trapezoid, triangle, sine, steps]
      tolerances:               # parameter bands: relative to the nominal value, or absolute in its unit
        noback.mu_s: [-20%, +20%]
        load_path.b_pb: [0.6, 0.9]
      faults: [external_jam, internal_jam]       # fault strategy: kinds to inject
      fault_time_s: [2.0, 3.5]
      fault_magnitudes: {internal_jam: {friction_factor: [0.2, 0.5], friction_force_N: [15000, 30000]}}
      max_faults: 1
      settle_s: 0.5             # hold strategy: the drift window starts this long after the last load change
      load_reversals: false     # hold strategy: every level has the final load's sign (default true: any sign)
      examples: {ci: 60, deep: 2000}
      criteria: [detected, monitor]   # judge these metrics' criteria (default: every criterion not restricted to named cases)

Every problem is an :class:`~verification.errors.InputError` naming the requirement file, the line
and the field (``exploration.tolerances.noback.mu_s``).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError
from pydantic_core import PydanticCustomError
from typing_extensions import Annotated

from thsa_verify.schema import FileErrors, Problem, did_you_mean, load_yaml
from thsa_verify.verification.errors import InputError

STRATEGIES = ("hold", "tracking", "nominal", "fault")
COMMAND_SHAPES = ("hold", "trapezoid", "triangle", "sine", "steps")
LOAD_SHAPES = ("constant", "ramp", "triangle", "sine", "steps")
FAULT_KINDS = ("external_jam", "internal_jam", "load_path_failure")
FAULT_MAGNITUDES = {
    "external_jam": ("stiffness_N_m", "position_mm"),
    "internal_jam": ("friction_factor", "friction_force_N"),
    "load_path_failure": ("backlash_mm",),
}
PROFILE_NAMES = ("ci", "deep")
ACTUATOR_SPEED_MM_S = 15.0     # paper section 5: the actuator's trim speed limit
ACTUATOR_ACCEL_MM_S2 = 30.0    # paper section 5.1: the trim acceleration of the test profiles
DEFAULTS = {
    "hold": {"duration_s": (4.0, 6.0), "load_shapes": ("steps",), "command_shapes": ("hold",), "load_rate_N_s": 80000.0},
    "tracking": {"duration_s": (5.0, 10.0), "load_shapes": LOAD_SHAPES, "command_shapes": COMMAND_SHAPES[1:],
                 "load_rate_N_s": 10000.0},
    "nominal": {"duration_s": (5.0, 10.0), "load_shapes": LOAD_SHAPES, "command_shapes": COMMAND_SHAPES,
                "load_rate_N_s": 10000.0},
    "fault": {"duration_s": (5.0, 5.0), "load_shapes": ("constant",), "command_shapes": ("trapezoid",),
              "load_rate_N_s": 10000.0},
}


@dataclass(frozen=True)
class Domain:
    """Where one requirement is explored (bands in the units their names carry)."""

    requirement: str
    path: str
    line: int | None
    strategy: str
    config: str = "full"
    duration_s: tuple[float, float] = (5.0, 10.0)
    load_N: tuple[float, float] = (0.0, 0.0)
    load_rate_N_s: float = 10000.0
    min_abs_load_N: float = 0.0
    load_shapes: tuple[str, ...] = LOAD_SHAPES
    speed_mm_s: tuple[float, float] = (5.0, ACTUATOR_SPEED_MM_S)
    accel_mm_s2: float = ACTUATOR_ACCEL_MM_S2
    command_shapes: tuple[str, ...] = COMMAND_SHAPES
    tolerances: tuple[tuple[str, str, float, float], ...] = ()  # (key, 'rel'|'abs', lo, hi); rel in %
    faults: tuple[str, ...] = ()
    fault_time_s: tuple[float, float] | None = None
    fault_magnitudes: tuple[tuple[str, str, float, float], ...] = ()  # (kind, field, lo, hi)
    max_faults: int = 1
    settle_s: float = 0.5
    load_reversals: bool = True  # hold strategy: False keeps every level of the history on the final load's sign
    examples: tuple[tuple[str, int], ...] = ()
    criteria: tuple[str, ...] = ()
    lines: dict = field(default_factory=dict, compare=False, hash=False)

    def budget(self, profile: str) -> int | None:
        return dict(self.examples).get(profile)

    def magnitude(self, kind: str, name: str) -> tuple[float, float] | None:
        for k, n, lo, hi in self.fault_magnitudes:
            if k == kind and n == name:
                return lo, hi
        return None

    def fingerprint(self) -> str:
        data = {k: getattr(self, k) for k in FIELDS}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _block(path: Path) -> tuple[Any, dict[str, int] | None, int | None]:
    """The ``exploration`` block of a requirement file: (data, dotted key -> line, line of the block)."""
    try:
        doc = load_yaml(path)
    except FileErrors as exc:
        raise InputError(f"cannot read the requirement file: {exc.first.message}", path=str(path),
                         line=exc.first.line) from None
    if not isinstance(doc.data, dict) or "exploration" not in doc.data:
        return None, None, None
    lines = {".".join(str(x) for x in loc[1:]): line for loc, line in doc.lines.items()
             if len(loc) > 1 and loc[0] == "exploration" and all(isinstance(x, str) for x in loc)}
    return doc.data["exploration"], lines, doc.line(("exploration",))


class _Where:
    def __init__(self, path: str, lines: dict[str, int], top: int | None):
        self.path, self.lines, self.top = path, lines, top

    def error(self, fld: str, msg: str) -> InputError:
        line = None
        probe = fld
        while probe and line is None:
            line = self.lines.get(probe)
            probe = probe.rpartition(".")[0]
        name = f"exploration.{fld}" if fld else "exploration"
        err = InputError(msg, path=self.path, line=line or self.top, field=name)
        err.problem = Problem(self.path, line or self.top, name, msg)
        return err


def _num(w: _Where, fld: str, v: Any, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise w.error(fld, f"expected a number, got {v!r}")
    if positive and float(v) <= 0:
        raise w.error(fld, "must be positive")
    return float(v)


def _band(w: _Where, fld: str, v: Any, positive: bool = False) -> tuple[float, float]:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        x = _num(w, fld, v, positive)
        return x, x
    if not (isinstance(v, list) and len(v) == 2):
        raise w.error(fld, f"expected a number or [min, max], got {v!r}")
    lo, hi = _num(w, fld, v[0], positive), _num(w, fld, v[1], positive)
    if lo > hi:
        raise w.error(fld, f"min {lo:g} is above max {hi:g}")
    return lo, hi


def _names(w: _Where, fld: str, v: Any, allowed: tuple[str, ...]) -> tuple[str, ...]:
    if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
        raise w.error(fld, f"expected a non-empty list of names from: {', '.join(allowed)}")
    for x in v:
        if x not in allowed:
            more = did_you_mean(x, allowed) or f" (known: {', '.join(allowed)})"
            raise w.error(fld, f"unknown name '{x}'{more}")
    return tuple(dict.fromkeys(v))


def _tolerance(w: _Where, key: str, v: Any) -> tuple[str, str, float, float]:
    fld = f"tolerances.{key}"
    if not (isinstance(v, list) and len(v) == 2):
        raise w.error(fld, f"expected [low, high]: percentages of the nominal value ('-20%', '+20%') or absolute values, got {v!r}")
    rel = [isinstance(x, str) for x in v]
    if all(rel):
        vals = []
        for x in v:
            s = x.strip()
            if not s.endswith("%"):
                raise w.error(fld, f"'{x}': a relative band is written as a percentage, e.g. '-20%'")
            try:
                vals.append(float(s[:-1]))
            except ValueError:
                raise w.error(fld, f"'{x}' is not a percentage") from None
        lo, hi = vals
        if lo < -100:
            raise w.error(fld, f"{lo:g}% would change the sign of the parameter")
        kind = "rel"
    elif not any(rel):
        lo, hi = _num(w, fld, v[0]), _num(w, fld, v[1])
        kind = "abs"
    else:
        raise w.error(fld, "give both bounds as percentages or both as values in the parameter's unit")
    if lo > hi:
        raise w.error(fld, f"low bound {lo:g} is above the high bound {hi:g}")
    return key, kind, lo, hi


def _strategy(v: Any) -> str:
    if v not in STRATEGIES:
        raise PydanticCustomError("domain", f"expected one of {', '.join(STRATEGIES)}, got {v!r}{did_you_mean(v, STRATEGIES)}")
    return v


class DomainFile(BaseModel):
    """The fields of an ``exploration`` block (the module docstring shows each). Values are checked
    against each other and against the strategy's defaults by :func:`parse_domain`."""

    model_config = ConfigDict(extra="forbid")

    strategy: Annotated[str, BeforeValidator(_strategy)]
    config: Any = None
    duration_s: Any = None
    load_N: Any = None
    load_rate_N_s: Any = None
    min_abs_load_N: Any = None
    load_shapes: Any = None
    speed_mm_s: Any = None
    accel_mm_s2: Any = None
    command_shapes: Any = None
    tolerances: Any = None
    faults: Any = None
    fault_time_s: Any = None
    fault_magnitudes: Any = None
    max_faults: Any = None
    settle_s: Any = None
    load_reversals: Any = None
    examples: Any = None
    criteria: Any = None


FIELDS = tuple(DomainFile.model_fields)


def _shape_problems(raw: dict, w: _Where) -> list[InputError]:
    """Unknown fields and a missing or unknown strategy, all at once (the schema layer's model)."""
    try:
        DomainFile.model_validate(raw)
        return []
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
    out = []
    for err in errors:
        key = str(err["loc"][0]) if err["loc"] else ""
        if err["type"] == "extra_forbidden":
            out.append(w.error(key, f"unknown field{did_you_mean(key, FIELDS)}; fields: {', '.join(FIELDS)}"))
        elif err["type"] == "missing":
            out.append(w.error(key, f"required: one of {', '.join(STRATEGIES)}"))
        else:
            out.append(w.error(key, err["msg"]))
    return out


def parse_domain(raw: Any, requirement: str, path: str, lines: dict[str, int] | None = None,
                 top: int | None = None) -> Domain:
    """Validate one ``exploration`` mapping (see the module docstring) into a :class:`Domain`.

    ``lines`` gives the line of every nested key (dotted, below ``exploration``); ``top`` is the
    line of the ``exploration:`` key itself.
    """
    lines = dict(lines or {})
    w = _Where(str(path), lines, top)
    if not isinstance(raw, dict):
        raise w.error("", "must be a mapping (strategy, load_N, ...)")
    problems: list[InputError] = []   # every independent problem of the block, reported together

    def attempt(fn, *args, default=None):
        try:
            return fn(*args)
        except InputError as exc:
            problems.append(exc)
            return default

    def done():
        if problems:
            raise InputError.from_problems([p.problem for p in problems])

    problems += _shape_problems(raw, w)
    strategy = raw.get("strategy")
    if strategy not in STRATEGIES:
        done()   # every default below depends on the strategy
    dflt = DEFAULTS[strategy]
    load = None
    if "load_N" not in raw:
        problems.append(w.error("load_N", "required: the load envelope [min, max] in N (tensile positive)"))
    else:
        load = attempt(_band, w, "load_N", raw["load_N"])
    duration = attempt(_band, w, "duration_s", raw.get("duration_s", list(dflt["duration_s"])), True)
    if duration is not None and duration[1] > 120:
        problems.append(w.error("duration_s", "longer than 120 s per scenario: explore shorter scenarios"))
    rate = attempt(_num, w, "load_rate_N_s", raw.get("load_rate_N_s", dflt["load_rate_N_s"]), True)
    speed = attempt(_band, w, "speed_mm_s", raw.get("speed_mm_s", [5.0, ACTUATOR_SPEED_MM_S]), True)
    if speed is not None and speed[1] > ACTUATOR_SPEED_MM_S:
        problems.append(w.error("speed_mm_s", f"above the actuator's speed limit of {ACTUATOR_SPEED_MM_S:g} mm/s"))
    accel = attempt(_num, w, "accel_mm_s2", raw.get("accel_mm_s2", ACTUATOR_ACCEL_MM_S2), True)
    if accel is not None and accel > ACTUATOR_ACCEL_MM_S2:
        problems.append(w.error("accel_mm_s2", f"above the actuator's acceleration limit of {ACTUATOR_ACCEL_MM_S2:g} mm/s^2"))
    load_shapes = attempt(_names, w, "load_shapes", raw["load_shapes"], LOAD_SHAPES) if "load_shapes" in raw \
        else dflt["load_shapes"]
    command_shapes = (attempt(_names, w, "command_shapes", raw["command_shapes"], COMMAND_SHAPES)
                      if "command_shapes" in raw else dflt["command_shapes"])
    min_abs = attempt(_num, w, "min_abs_load_N", raw.get("min_abs_load_N", 0.0))
    if min_abs is not None and min_abs < 0:
        problems.append(w.error("min_abs_load_N", "must not be negative"))
    elif (min_abs is not None and min_abs > 0 and strategy != "hold" and load_shapes is not None
          and load_shapes != ("constant",)):
        problems.append(w.error("min_abs_load_N", "applies to constant loads (or the hold strategy's held load) only: "
                                                  "set load_shapes: [constant]"))
    elif min_abs is not None and load is not None and min_abs > max(abs(load[0]), abs(load[1])):
        problems.append(w.error("min_abs_load_N", f"no load of the envelope [{load[0]:g}, {load[1]:g}] N is that large"))
    if command_shapes is not None and strategy == "hold" and command_shapes != ("hold",):
        problems.append(w.error("command_shapes", "the hold strategy runs with the motor unpowered: the command is always 'hold'"))
    if command_shapes is not None and strategy == "fault" and set(command_shapes) - {"trapezoid"}:
        problems.append(w.error("command_shapes", "the fault strategy injects faults during a steady trapezoidal trim: use [trapezoid]"))
    tol = raw.get("tolerances") or {}
    tolerances: tuple = ()
    if not isinstance(tol, dict):
        problems.append(w.error("tolerances", "expected a mapping of parameter key: [low, high]"))
    else:
        tolerances = tuple(attempt(_tolerance, w, str(k), v) for k, v in tol.items())
    faults: tuple[str, ...] = ()
    fault_time = None
    mags: list[tuple[str, str, float, float]] = []
    if strategy == "fault":
        faults, fault_time, mags = attempt(_fault_block, w, raw, duration, default=((), None, []))
    else:
        for key in ("faults", "fault_time_s", "fault_magnitudes", "max_faults"):
            if key in raw:
                problems.append(w.error(key, f"only the fault strategy injects faults (strategy is '{strategy}')"))
    max_faults = raw.get("max_faults", 1)
    if isinstance(max_faults, bool) or not isinstance(max_faults, int) or not 1 <= max_faults <= 3:
        problems.append(w.error("max_faults", "expected an integer from 1 to 3"))
    settle = attempt(_num, w, "settle_s", raw.get("settle_s", 0.5), True)
    if "settle_s" in raw and strategy != "hold":
        problems.append(w.error("settle_s", "only the hold strategy has a settling time before its drift window"))
    reversals = raw.get("load_reversals", True)
    if not isinstance(reversals, bool):
        problems.append(w.error("load_reversals", "expected true or false"))
        reversals = True
    elif "load_reversals" in raw and strategy != "hold":
        problems.append(w.error("load_reversals", "only the hold strategy draws a load history before its drift window"))
    if (strategy == "hold" and not reversals and min_abs and load is not None and load[0] < 0.0 < load[1]
            and min(-load[0], load[1]) < min_abs):
        # without reversals the hold draws its sign first: each side of the envelope must reach the floor
        problems.append(w.error("min_abs_load_N", f"one side of the envelope [{load[0]:g}, {load[1]:g}] N does not reach "
                                                  f"{min_abs:g} N, and without load_reversals either side may be drawn"))
    ex = raw.get("examples") or {}
    examples = []
    if not isinstance(ex, dict):
        problems.append(w.error("examples", "expected {ci: N, deep: N}"))
        ex = {}
    for k, v in ex.items():
        if k not in PROFILE_NAMES:
            problems.append(w.error(f"examples.{k}", f"unknown profile (profiles: {', '.join(PROFILE_NAMES)})"))
        elif isinstance(v, bool) or not isinstance(v, int) or v < 1:
            problems.append(w.error(f"examples.{k}", "expected a positive integer"))
        else:
            examples.append((str(k), int(v)))
    crit = raw.get("criteria") or []
    if not isinstance(crit, list) or not all(isinstance(c, str) and c for c in crit):
        problems.append(w.error("criteria", "expected a list of metric names of this requirement's criteria"))
    config = raw.get("config", "full")
    if not isinstance(config, str) or not config.strip():
        problems.append(w.error("config", "expected a configuration name (full, baseline) or a file"))
    done()
    return Domain(requirement=requirement, path=str(path), line=top, strategy=strategy, config=config,
                  duration_s=duration, load_N=load, load_rate_N_s=rate, min_abs_load_N=min_abs, load_shapes=load_shapes, speed_mm_s=speed,
                  accel_mm_s2=accel, command_shapes=command_shapes, tolerances=tolerances, faults=faults,
                  fault_time_s=fault_time, fault_magnitudes=tuple(mags), max_faults=max_faults, settle_s=settle,
                  load_reversals=reversals,
                  examples=tuple(examples), criteria=tuple(crit), lines=lines)


def _fault_block(w: _Where, raw: dict, duration) -> tuple:
    """The fault strategy's kinds, injection window and magnitudes (checked in order: each needs the last)."""
    if "faults" not in raw:
        raise w.error("faults", f"required for the fault strategy: a list of kinds from {', '.join(FAULT_KINDS)}")
    faults = _names(w, "faults", raw["faults"], FAULT_KINDS)
    if "fault_time_s" not in raw:
        raise w.error("fault_time_s", "required for the fault strategy: [earliest, latest] injection time in s")
    fault_time = _band(w, "fault_time_s", raw["fault_time_s"], positive=True)
    if duration is not None and fault_time[1] > duration[0] - 1.0:
        raise w.error("fault_time_s", f"latest fault at {fault_time[1]:g} s leaves less than 1 s of the shortest "
                                      f"run ({duration[0]:g} s) to detect and freeze")
    fm = raw.get("fault_magnitudes") or {}
    if not isinstance(fm, dict):
        raise w.error("fault_magnitudes", "expected {kind: {field: [min, max]}}")
    mags = []
    for kind, spec in fm.items():
        if kind not in faults:
            raise w.error(f"fault_magnitudes.{kind}", f"'{kind}' is not one of the faults explored ({', '.join(faults)})")
        if not isinstance(spec, dict):
            raise w.error(f"fault_magnitudes.{kind}", "expected {field: [min, max]}")
        for name, band in spec.items():
            if name not in FAULT_MAGNITUDES[kind]:
                raise w.error(f"fault_magnitudes.{kind}.{name}",
                              f"a {kind} has no magnitude '{name}' (magnitudes: {', '.join(FAULT_MAGNITUDES[kind])})")
            lo, hi = _band(w, f"fault_magnitudes.{kind}.{name}", band)
            if name != "position_mm" and lo < 0:
                raise w.error(f"fault_magnitudes.{kind}.{name}", "must not be negative")
            if name in ("stiffness_N_m", "backlash_mm") and lo <= 0:
                raise w.error(f"fault_magnitudes.{kind}.{name}", "must be positive")
            mags.append((kind, str(name), lo, hi))
    if "internal_jam" in faults and not any(k == "internal_jam" for k, *_ in mags):
        raise w.error("fault_magnitudes.internal_jam", "required: friction_factor and/or friction_force_N bands "
                                                       "(an internal jam is a friction increase of some size)")
    return faults, fault_time, mags


def domain_of(req) -> Domain | None:
    """The exploration domain of a requirement item (None when it declares none)."""
    raw, lines, top = _block(Path(req.path))
    if lines is None:
        return None
    return parse_domain(raw, req.id, str(req.path), lines, top)


def check_tolerances(domain: Domain, cfg) -> list[tuple[str, float, float, float]]:
    """(key, low, nominal, high) in the parameter's file unit; unknown keys are an input error."""
    out = []
    w = _Where(domain.path, domain.lines, domain.line)
    for key, kind, lo, hi in domain.tolerances:
        p = cfg.params.get(key)
        if p is None:
            raise w.error(f"tolerances.{key}", f"unknown parameter '{key}'{did_you_mean(key, cfg.params)}")
        nom = float(p.value)
        a, b = (nom * (1 + lo / 100.0), nom * (1 + hi / 100.0)) if kind == "rel" else (lo, hi)
        a, b = min(a, b), max(a, b)
        out.append((key, a, min(max(nom, a), b), b))  # an absolute band need not contain the nominal value
    return out
