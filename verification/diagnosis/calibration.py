"""Calibration parameters: the continuous quantities in which any test rig differs from its model.

Declared in the ``calibration:`` block of a configuration file (``model/parameters/full.yaml``;
a file that inherits gets its parent's block, its own entries replacing the parent's), each with
physical bounds, unit and reason, in three groups:

- ``parameters``: model parameters (``group.symbol`` keys of the file), fitted by re-simulating;
- ``replay``: delays of the recorded speed command and load (``delay_command``, ``delay_load``),
  applied to the replayed inputs, fitted by re-simulating;
- ``sensor``: gain, offset and slow drift (linear and quadratic in time) of the current and
  trim-speed measurements; linear in the outputs, solved within their bounds in closed form
  inside every evaluation (bounded variable projection);
- ``model_form``: numerical constants of the model's contact regularisation (sliding bands,
  presliding stiffnesses) that no rig measurement fixes, each with a ``factor`` by which it is
  uncertain. They are not fitted: the diagnosis widens the intervals of the named causes by how far
  the estimates move when each is set to value / factor and value * factor (pipeline.model_form_shifts).

The diagnosis fits them first (bounded, robust, multi-start) and fits every structural candidate
jointly with them, so an efficiency error cannot pass for a backlash, nor a backlash be absorbed by
a wrong damping.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from thsa_verify.model import units
from thsa_verify.model.params import PARAM_DIR, Config, named_config

from thsa_verify.verification.diagnosis.candidates import ParamSpec
from thsa_verify.verification.errors import InputError

CAL = "calibration"            # the effect name of calibration ParamSpecs in an assignment
REPLAY_KEYS = ("delay_command", "delay_load")
SENSOR_CHANNELS = {"current": "motor_current_A", "speed": "trim_speed_mm_s"}
SENSOR_TERMS = ("gain", "offset", "drift")


@dataclass(frozen=True)
class CalEntry:
    key: str          # "gearbox.eta", "replay.delay_command", "sensor.current_gain"
    group: str        # parameters | replay | sensor
    lo: float
    hi: float
    unit: str
    reason: str
    file_value: float | None   # the configuration's value (model parameters; replay 0, sensor gain 1 / offset 0)

    def spec(self) -> ParamSpec:
        return ParamSpec(CAL, self.key, self.unit, self.lo, self.hi, None, ())


@dataclass(frozen=True)
class FormEntry:
    """A model-form constant: a numerical choice of the model, uncertain by ``factor`` either way."""

    key: str          # a parameter of the file ("screw.v_slide")
    factor: float
    unit: str
    reason: str
    file_value: float

    def values(self) -> tuple[float, float]:
        return self.file_value / self.factor, self.file_value * self.factor


@dataclass(frozen=True)
class Calibration:
    entries: tuple[CalEntry, ...]
    source: str
    model_form: tuple[FormEntry, ...] = ()

    @property
    def fitted(self) -> list[CalEntry]:
        """Entries fitted by re-simulating (model parameters and input delays)."""
        return [e for e in self.entries if e.group in ("parameters", "replay")]

    def sensor(self, channel: str, term: str) -> CalEntry | None:
        for e in self.entries:
            if e.key == f"sensor.{channel}_{term}":
                return e
        return None

    def specs(self) -> list[ParamSpec]:
        return [e.spec() for e in self.fitted]

    def start(self) -> list[float]:
        return [min(max(e.file_value, e.lo), e.hi) for e in self.fitted]


def _chain(path: Path, seen=()) -> list[dict]:
    data = yaml.safe_load(path.read_text()) or {}
    if path.resolve() in seen:
        return []
    out = []
    if "inherits" in data:
        ref = str(data["inherits"])
        parent = Path(ref) if ref.endswith((".yaml", ".yml")) else (named_config(ref) or PARAM_DIR / f"{ref}.yaml")
        if not parent.is_absolute() and not parent.exists():
            parent = path.parent / ref
        if parent.exists():
            out = _chain(parent, seen + (path.resolve(),))
    out.append(data.get(CAL) or {})
    return out


def _entry(group: str, name: str, spec, where: str, base: Config) -> CalEntry:
    if not isinstance(spec, dict) or not {"lo", "hi", "unit", "reason"} <= set(spec):
        raise InputError(f"{where}: calibration.{group}.{name} needs lo, hi, unit and reason")
    try:
        lo, hi = float(spec["lo"]), float(spec["hi"])
    except (TypeError, ValueError):
        raise InputError(f"{where}: calibration.{group}.{name}: lo and hi must be numbers") from None
    if not lo < hi:
        raise InputError(f"{where}: calibration.{group}.{name}: lo {lo:g} must be below hi {hi:g}")
    unit = str(spec["unit"])
    if unit not in units.TO_SI:
        raise InputError(f"{where}: calibration.{group}.{name}: unknown unit '{unit}'")
    if group == "parameters":
        if name not in base.params:
            raise InputError(f"{where}: calibration.parameters.{name}: not a parameter of configuration '{base.name}'")
        p = base.params[name]
        if p.unit != unit:
            raise InputError(f"{where}: calibration.parameters.{name}: unit '{unit}' differs from the file's '{p.unit}'")
        value = base.effective(name) / units.TO_SI[unit]
        return CalEntry(name, group, lo, hi, unit, str(spec["reason"]), value)
    if group == "replay":
        if name not in REPLAY_KEYS:
            raise InputError(f"{where}: calibration.replay.{name}: known delays are {', '.join(REPLAY_KEYS)}")
        if unit != "s":   # the replay reads the delays in seconds (replay.delays_of)
            raise InputError(f"{where}: calibration.replay.{name}: unit '{unit}': delays are stated in s")
        return CalEntry(f"replay.{name}", group, lo, hi, unit, str(spec["reason"]), 0.0)
    if group == "sensor":
        ch, _, term = name.partition("_")
        if ch not in SENSOR_CHANNELS or term not in SENSOR_TERMS:
            raise InputError(f"{where}: calibration.sensor.{name}: expected current|speed _ gain|offset|drift")
        return CalEntry(f"sensor.{name}", group, lo, hi, unit, str(spec["reason"]), 1.0 if term == "gain" else 0.0)
    raise InputError(f"{where}: calibration.{group}: groups are parameters, replay, sensor, model_form")


def _form_entry(name: str, spec, where: str, base: Config) -> FormEntry:
    if not isinstance(spec, dict) or not {"factor", "unit", "reason"} <= set(spec):
        raise InputError(f"{where}: calibration.model_form.{name} needs factor, unit and reason")
    try:
        factor = float(spec["factor"])
    except (TypeError, ValueError):
        raise InputError(f"{where}: calibration.model_form.{name}: factor must be a number") from None
    if not factor > 1.0:
        raise InputError(f"{where}: calibration.model_form.{name}: factor {factor:g} must be above 1")
    if name not in base.params:
        raise InputError(f"{where}: calibration.model_form.{name}: not a parameter of configuration '{base.name}'")
    unit = str(spec["unit"])
    if base.params[name].unit != unit:
        raise InputError(f"{where}: calibration.model_form.{name}: unit '{unit}' differs from the file's "
                         f"'{base.params[name].unit}'")
    value = base.effective(name) / units.TO_SI[unit]
    if not value > 0.0:
        raise InputError(f"{where}: calibration.model_form.{name}: the file's value {value:g} must be positive")
    return FormEntry(name, factor, unit, str(spec["reason"]), value)


def declared(base: Config) -> Calibration:
    """The calibration block of ``base``'s file chain (an empty one if the file has none)."""
    path = Path(base.path) if base.path else PARAM_DIR / "full.yaml"
    merged: dict[tuple[str, str], object] = {}
    for block in _chain(path):
        for group, items in (block or {}).items():
            for name, spec in (items or {}).items():
                merged[(group, name)] = spec
    entries = tuple(_entry(g, n, s, str(path), base) for (g, n), s in merged.items() if g != "model_form")
    form = tuple(_form_entry(n, s, str(path), base) for (g, n), s in merged.items() if g == "model_form")
    return Calibration(entries, str(path), form)
