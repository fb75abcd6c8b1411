"""Model map: how the suite drives an FMU and reads it back (one YAML file).

::

    fmu: thsa.fmu                     # relative to this file (left out in the map an FMU carries inside)
    communication_step_s: 1.0e-3      # co-simulation step; inputs are held over it
    output_interval_s: 1.0e-3         # optional, a multiple of the step (default: the step)
    represents: full                  # configuration the FMU's own parameter values stand for
    inputs:                           # our input channel -> FMU input
      speed_cmd_mm_s: {variable: v_cmd, unit: rpm, scale: 0.0102}   # scale: FMU unit per our unit, beyond the units
      load_force_N:   {variable: F_load, unit: kN, sign: -1}         # the FMU counts compression positive
    channels:                         # our logged channel -> FMU output (or a constant the model asserts)
      trim_speed_mm_s: {variable: v_trim, unit: m/s}
      frozen: {value: 0}              # e.g. a plant without monitors is never frozen
    figures:                          # run-wide figures the FMU computes itself (SimResult.summary, SI)
      det_time: {variable: detection_time, unit: s}
    parameters:                       # case parameter (group.symbol) -> FMU parameter
      gearbox.eta: {variable: eta, unit: "-"}
    effects:                          # effect switch -> FMU Boolean/0-1 parameter
      load_path_backlash: {variable: with_load_path_backlash}
    scenario:                         # drive | brakes_engaged | monitors | gap_fraction_upper | gap_fraction_lower
      drive: {variable: drive_on}
    faults:                           # the fault kinds the FMU supports, each field -> FMU parameter
      internal_jam: {time_s: {variable: jam_t, unit: s}, friction_force_N: {variable: jam_F, unit: N}}

Each FMU value converts to ours as ``ours = sign * scale' * to_our_unit(fmu)``: units by name (both
sides' dimensions must agree), ``sign`` for the convention, ``scale`` for a gain the units do not
express. A field a case gives as "none" (an external jam locked where the surface is) needs a
``none:`` value for the FMU. Every problem names file:line:field.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from thsa_verify.model import units
from thsa_verify.verification.errors import InputError
from thsa_verify.verification.model_under_test.needs import CHANNEL_UNITS, FIGURE_UNITS, INPUT_CHANNELS

# Dimension of every unit a map may name (ours, model/units.py, plus the usual ones of other tools).
EXTRA_TO_SI = {"kN": 1e3, "rpm": 2 * math.pi / 60.0, "deg/s": math.pi / 180.0, "m/s^2": 1.0, "km": 1e3,
               "cm": 1e-2, "kg*m2": 1.0, "1": 1.0, "": 1.0, "Nm": 1.0, "N.m": 1.0}
DIMENSION = {
    "-": "1", "1": "1", "": "1", "m": "L", "mm": "L", "um": "L", "cm": "L", "km": "L", "s": "T", "ms": "T",
    "N": "F", "kN": "F", "N*m": "F*L", "Nm": "F*L", "N.m": "F*L", "N/m": "F/L", "N*s/m": "F*T/L", "N*m/A": "F*L/I",
    "V*s/rad": "V*T", "N*m/rad": "F*L", "N*m/deg": "F*L", "N*m*s/rad": "F*L*T", "A": "I", "V": "V", "ohm": "R",
    "H": "H", "mH": "H", "rad": "angle", "deg": "angle", "rad/s": "angle/T", "r/min": "angle/T", "rpm": "angle/T",
    "deg/s": "angle/T", "Hz": "angle/T", "m/s": "L/T", "mm/s": "L/T", "mm/s^2": "L/T2", "m/s^2": "L/T2",
    "kg": "M", "kg*m^2": "M*L2", "kg*m2": "M*L2",
}
SCENARIO_FIELDS = {"drive": "-", "brakes_engaged": "-", "monitors": "-", "gap_fraction_upper": "-", "gap_fraction_lower": "-"}
SCENARIO_DEFAULTS = {"drive": True, "brakes_engaged": False, "monitors": True, "gap_fraction_upper": 1.0,
                     "gap_fraction_lower": 1.0}
FAULT_FIELDS = {
    "external_jam": {"time_s": "s", "position_m": "m", "stiffness_N_m": "N/m"},
    "internal_jam": {"time_s": "s", "friction_factor": "-", "friction_force_N": "N"},
    "load_path_failure": {"time_s": "s", "backlash_m": "m"},
}
TOP = ("fmu", "communication_step_s", "output_interval_s", "represents", "inputs", "channels", "figures",
       "parameters", "effects", "scenario", "faults", "description")
ENTRY = ("variable", "unit", "sign", "scale", "value", "none")


def factor(unit: str) -> float:
    return units.TO_SI[unit] if unit in units.TO_SI else EXTRA_TO_SI[unit]


@dataclass(frozen=True)
class Entry:
    """One mapped quantity: our name, the FMU variable (or a constant), the conversion."""

    ours: str
    our_unit: str
    variable: str | None
    unit: str
    sign: float = 1.0
    scale: float = 1.0
    value: float | None = None  # a constant the model asserts instead of a variable
    none: float | None = None   # FMU value standing for "not given"
    line: int | None = None
    where: str = ""

    def to_ours(self, fmu_value):
        """FMU value(s) -> our unit."""
        return self.sign * (fmu_value * (factor(self.unit) / factor(self.our_unit))) / self.scale

    def to_fmu(self, our_value: float) -> float:
        return self.sign * our_value * self.scale * (factor(self.our_unit) / factor(self.unit))


@dataclass
class ModelMap:
    path: Path
    fmu: Path | None
    communication_step_s: float
    output_interval_s: float
    represents: str
    inputs: dict[str, Entry]
    channels: dict[str, Entry]
    figures: dict[str, Entry]
    parameters: dict[str, Entry]
    effects: dict[str, Entry]
    scenario: dict[str, Entry]
    faults: dict[str, dict[str, Entry]]
    lines: dict[str, int] = field(default_factory=dict)
    text: str = ""

    def entries(self):
        for group in ("inputs", "channels", "figures", "parameters", "effects", "scenario"):
            yield from getattr(self, group).values()
        for fields in self.faults.values():
            yield from fields.values()


def _line_map(text: str) -> dict[str, int]:
    """'a.b.c' -> line of that key, for every mapping key of the YAML document."""
    out: dict[str, int] = {}

    def walk(node, prefix):
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                key = f"{prefix}{k.value}"
                out[key] = k.start_mark.line + 1
                walk(v, key + ".")

    try:
        walk(yaml.compose(text, Loader=yaml.SafeLoader), "")
    except yaml.YAMLError:
        pass
    return out


def _hint(name, known) -> str:
    close = difflib.get_close_matches(str(name), list(known), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def load_map(path: str | Path, text: str | None = None, fmu: Path | None = None) -> ModelMap:
    """Read and check a model map (its own consistency; :meth:`FMUModel` checks it against the FMU)."""
    path = Path(path)
    if text is None:
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise InputError(f"cannot read the model map: {exc.strerror}", path=str(path)) from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(f"invalid YAML: {getattr(exc, 'problem', None) or exc}", path=str(path),
                         line=mark.line + 1 if mark else None) from None
    lines = _line_map(text)

    def err(msg, key):
        return InputError(msg, path=str(path), line=lines.get(key), field=key)

    if not isinstance(raw, dict):
        raise InputError("a model map must be a YAML mapping", path=str(path))
    for key in raw:
        if key not in TOP:
            raise err(f"unknown field{_hint(key, TOP)}", str(key))

    def number(key, default=None, positive=True):
        v = raw.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise err(f"expected a number, got {v!r}", key)
        if positive and float(v) <= 0:
            raise err("must be positive", key)
        return float(v)

    if fmu is None:
        if "fmu" not in raw:
            raise err("required: the FMU file this map is for", "fmu")
        fmu = (path.parent / str(raw["fmu"])).resolve()
    h = number("communication_step_s", None)
    out_dt = number("output_interval_s", h)
    ratio = out_dt / h
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise err(f"must be a multiple of communication_step_s = {h:g} s", "output_interval_s")

    def entry(group, ours, our_unit, spec, boolean=False) -> Entry:
        where = f"{group}.{ours}"
        if not isinstance(spec, dict):
            raise err("expected a mapping {variable: NAME, unit: UNIT}", where)
        for k in spec:
            if k not in ENTRY:
                raise err(f"unknown field{_hint(k, ENTRY)}", f"{where}.{k}")
        if "value" in spec:
            if group != "channels":
                raise err("a constant 'value' is only for channels the model asserts", f"{where}.value")
            v = spec["value"]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise err(f"expected a number, got {v!r}", f"{where}.value")
            return Entry(ours, our_unit, None, our_unit, value=float(v), line=lines.get(where), where=where)
        if not isinstance(spec.get("variable"), str) or not spec["variable"]:
            raise err("required: the FMU variable name", f"{where}.variable")
        unit = str(spec.get("unit", "-" if (boolean or our_unit == "-") else ""))
        if not unit and our_unit != "-":
            raise err(f"required: the unit of the FMU variable (ours is {our_unit})", f"{where}.unit")
        if unit not in DIMENSION:
            raise err(f"unknown unit '{unit}'{_hint(unit, DIMENSION)}", f"{where}.unit")
        if DIMENSION[unit] != DIMENSION[our_unit]:
            raise err(f"unit mismatch: '{unit}' cannot express {ours} (unit {our_unit})", f"{where}.unit")
        sign = spec.get("sign", 1)
        if sign not in (1, -1):
            raise err("sign must be 1 or -1", f"{where}.sign")
        scale = spec.get("scale", 1.0)
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) or scale == 0:
            raise err("scale must be a non-zero number", f"{where}.scale")
        none = spec.get("none")
        if none is not None and (isinstance(none, bool) or not isinstance(none, (int, float))):
            raise err("expected a number (nan allowed)", f"{where}.none")
        return Entry(ours, our_unit, spec["variable"], unit, float(sign), float(scale), None,
                     None if none is None else float(none), lines.get(where), where)

    def group(name, known: dict, boolean=False):
        g = raw.get(name) or {}
        if not isinstance(g, dict):
            raise err("expected a mapping", name)
        out = {}
        for ours, spec in g.items():
            if known is not None and ours not in known:
                raise err(f"unknown {name[:-1] if name != 'effects' else 'effect'} '{ours}'{_hint(ours, known)}",
                          f"{name}.{ours}")
            out[ours] = entry(name, ours, known[ours] if known is not None else "-", spec, boolean)
        return out

    from thsa_verify.model.params import EFFECTS

    inputs = group("inputs", {c: CHANNEL_UNITS[c] for c in INPUT_CHANNELS})
    for c in INPUT_CHANNELS:
        if c not in inputs:
            raise err(f"required: the FMU input for {c}", f"inputs.{c}" if "inputs" in raw else "inputs")
    channels = group("channels", CHANNEL_UNITS)
    figures = group("figures", FIGURE_UNITS)
    represents = str(raw.get("represents", "full"))
    try:
        from thsa_verify.model.params import load_config

        base = load_config(represents)
    except Exception as exc:  # ConfigError
        raise err(str(exc), "represents") from None
    parameters = group("parameters", {k: p.unit for k, p in base.params.items()})
    effects = group("effects", {e: "-" for e in EFFECTS}, boolean=True)
    scenario = group("scenario", SCENARIO_FIELDS, boolean=True)
    faults_raw = raw.get("faults") or {}
    if not isinstance(faults_raw, dict):
        raise err("expected a mapping of fault kind -> fields", "faults")
    faults = {}
    for kind, fields in faults_raw.items():
        if kind not in FAULT_FIELDS:
            raise err(f"unknown fault kind '{kind}'{_hint(kind, FAULT_FIELDS)}", f"faults.{kind}")
        if not isinstance(fields, dict) or "time_s" not in fields:
            raise err("expected a mapping with at least time_s", f"faults.{kind}")
        faults[kind] = {}
        for fname, spec in fields.items():
            if fname not in FAULT_FIELDS[kind]:
                raise err(f"unknown field of a {kind} fault{_hint(fname, FAULT_FIELDS[kind])}", f"faults.{kind}.{fname}")
            faults[kind][fname] = entry(f"faults.{kind}", fname, FAULT_FIELDS[kind][fname], spec)
    return ModelMap(path, Path(fmu), h, out_dt, represents, inputs, channels, figures, parameters, effects,
                    scenario, faults, lines, text)
