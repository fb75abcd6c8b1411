"""The catalogue of design-fault mutants (``catalogue.yaml`` beside this module, or a file given).

A mutant is a named, physically motivated change of a case's model configuration: parameters scaled,
offset or set (in the parameter file's unit) and effects switched on. :meth:`Mutant.apply` turns it
into the ``--with`` / ``--set`` overrides of one case, computed from that case's own configuration, so
a case that already overrides a parameter is mutated from its value.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from thsa_verify.verification.errors import InputError

DEFAULT = Path(__file__).with_name("catalogue.yaml")
CHANGE_KINDS = ("scale", "add", "set", "with")
MUTANT_FIELDS = ("id", "title", "fault", "change", "equivalent")


@dataclass(frozen=True)
class Mutant:
    id: str
    title: str
    fault: str
    scale: dict = field(default_factory=dict)
    add: dict = field(default_factory=dict)
    set: dict = field(default_factory=dict)
    withs: tuple = ()
    equivalent: str | None = None   # why it violates no requirement's intent, with the figures
    line: int | None = None

    def overrides(self, cfg) -> tuple[list[str], list[str]]:
        """(sets, withs) that make ``cfg`` (a case's resolved configuration) this mutant."""
        from thsa_verify.model.params import apply_withs

        if self.withs:
            cfg = apply_withs(cfg.copy(), list(self.withs))
        sets = []
        for key, factor in sorted(self.scale.items()):
            sets.append(f"{key}={cfg.params[key].value * factor!r}")
        for key, offset in sorted(self.add.items()):
            sets.append(f"{key}={cfg.params[key].value + offset!r}")
        for key, value in sorted(self.set.items()):
            sets.append(f"{key}={float(value)!r}")
        return sets, list(self.withs)

    def describe(self) -> str:
        parts = [f"{k} x {v:g}" for k, v in sorted(self.scale.items())]
        parts += [f"{k} {v:+g}" for k, v in sorted(self.add.items())]
        parts += [f"{k} = {v:g}" for k, v in sorted(self.set.items())]
        parts += [f"with {w}" for w in self.withs]
        return ", ".join(parts)

    def fingerprint(self) -> str:
        data = [self.id, sorted(self.scale.items()), sorted(self.add.items()), sorted(self.set.items()), list(self.withs)]
        return hashlib.sha256(json.dumps(data, default=str).encode()).hexdigest()[:12]


def _number_map(raw, where: str) -> dict:
    if not isinstance(raw, dict) or not raw:
        raise InputError(f"{where} must be a non-empty mapping of parameter: number")
    out = {}
    for k, v in raw.items():
        if not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"{where}.{k}: must be a number")
        out[k] = float(v)
    return out


def load_catalogue(path: Path | None = None) -> list[Mutant]:
    """Read and check the catalogue; every problem is one clear error naming the file, line and field."""
    path = Path(path) if path is not None else DEFAULT
    try:
        text = path.read_text(encoding="utf-8")
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except OSError as exc:
        raise InputError(f"cannot read the mutant catalogue: {exc.strerror or exc}", path=str(path)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(f"invalid YAML: {getattr(exc, 'problem', exc)}", path=str(path),
                         line=mark.line + 1 if mark else None) from None
    if not isinstance(data, dict) or not isinstance(data.get("mutants"), list) or not data["mutants"]:
        raise InputError("a mutant catalogue is a mapping with a non-empty 'mutants' list", path=str(path), field="mutants")
    lines = []
    for k, v in node.value:
        if k.value == "mutants":
            lines = [item.start_mark.line + 1 for item in v.value]
    out, seen = [], set()
    for i, raw in enumerate(data["mutants"]):
        line = lines[i] if i < len(lines) else None
        where = f"mutants[{i}]"

        def bad(msg: str, fld: str = ""):
            raise InputError(msg, path=str(path), line=line, field=f"{where}{'.' + fld if fld else ''}")

        if not isinstance(raw, dict):
            bad("each mutant is a mapping with id, title, fault, change")
        for k in raw:
            if k not in MUTANT_FIELDS:
                bad(f"unknown field '{k}' (fields: {', '.join(MUTANT_FIELDS)})", str(k))
        for k in ("id", "title", "fault"):
            if not isinstance(raw.get(k), str) or not raw[k].strip():
                bad(f"needs a non-empty '{k}'", k)
        if raw["id"] in seen:
            bad(f"duplicate mutant id '{raw['id']}'", "id")
        seen.add(raw["id"])
        change = raw.get("change")
        if not isinstance(change, dict) or not change:
            bad("needs a 'change' mapping (scale, add, set, with)", "change")
        for k in change:
            if k not in CHANGE_KINDS:
                bad(f"unknown change '{k}' (changes: {', '.join(CHANGE_KINDS)})", f"change.{k}")
        try:
            kw = {k: _number_map(change[k], f"{where}.change.{k}") for k in ("scale", "add", "set") if k in change}
        except InputError as exc:
            raise InputError(str(exc), path=str(path), line=line) from None
        withs = change.get("with", [])
        if not isinstance(withs, list) or not all(isinstance(w, str) for w in withs):
            bad("must be a list of effect:name=value strings", "change.with")
        eq = raw.get("equivalent")
        if eq is not None and (not isinstance(eq, str) or not eq.strip()):
            bad("must be the reason (with its figures) the mutant violates no requirement's intent", "equivalent")
        out.append(Mutant(raw["id"], " ".join(raw["title"].split()), " ".join(raw["fault"].split()), withs=tuple(withs),
                          equivalent=" ".join(eq.split()) if eq else None, line=line, **kw))
    return out


def check_against(mutants: list[Mutant], cfg) -> None:
    """Every parameter a mutant names must exist in the configuration (one clear error otherwise)."""
    from thsa_verify.model.params import ConfigError

    for m in mutants:
        for key in list(m.scale) + list(m.add) + list(m.set):
            if key not in cfg.params:
                raise InputError(f"mutant '{m.id}' changes unknown parameter '{key}'", line=m.line, field="change")
        try:
            m.overrides(cfg)
        except ConfigError as exc:
            raise InputError(f"mutant '{m.id}': {exc}", line=m.line, field="change.with") from None


def load_justified(path: Path | None = None) -> dict[str, str]:
    """The catalogue's ``justified_criteria``: {"<requirement> <criterion>": why no design fault of the
    catalogue should fail that one criterion, with its figures}. Absent: none."""
    path = Path(path) if path is not None else DEFAULT
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        load_catalogue(path)  # the same clear error as the mutants' reading
        raise
    raw = data.get("justified_criteria") if isinstance(data, dict) else None
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise InputError("justified_criteria must be a mapping of '<requirement> <criterion>': reason", path=str(path),
                         field="justified_criteria")
    out = {}
    for k, v in raw.items():
        if not isinstance(k, str) or len(k.split(None, 1)) != 2:
            raise InputError(f"justified_criteria key {k!r} must be '<requirement> <criterion>'", path=str(path),
                             field="justified_criteria")
        if not isinstance(v, str) or not v.strip():
            raise InputError(f"justified_criteria['{k}'] must be the reason (with its figures) no mutant should fail it",
                             path=str(path), field=f"justified_criteria.{k}")
        out[" ".join(k.split())] = " ".join(v.split())
    return out
