"""The ``stl`` / ``pattern`` criterion form of a requirement item, and its checks.

In the requirement YAML::

    criteria:
      - name: frozen-after-jam            # optional; names the criterion in reports (default stl-N)
        pattern: response                 # or  stl: "always(rise(jam) implies eventually[0:0.4](brakes_both))"
        trigger: rise(jam)
        response: brakes_both and abs(drift) <= 0.1
        within_s: 0.4
        hold_s: 1.0
        signals:                          # formula name -> catalogue signal (verification/stl/signals.py)
          jam: fault_active
          drift: {channel: freeze_drift_mm, unit: mm, scale: 0.1}
        cases: [jam-up-tension]           # optional, as for scalar criteria

A formula may also use catalogue signal names directly. ``unit`` (if given) must be the signal's
unit; ``scale`` (in that unit) normalises the robustness of the predicates on the signal (default:
the predicate's largest |constant|). The verdict passes when the normalised robustness is >= 0.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import yaml

from thsa_verify.verification.requirements.items import Criterion, Problem, suggest
from thsa_verify.verification.stl.formula import Binding, Compiled, check_and_compile
from thsa_verify.verification.stl.patterns import PATTERNS, PatternError, compile_pattern, fields as pattern_fields
from thsa_verify.verification.stl.signals import SIGNALS

BASE_FIELDS = ("stl", "pattern", "name", "signals", "cases", "description")
SIGNAL_FIELDS = ("channel", "unit", "scale")
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
CRITERION_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
KEYWORDS = {"always", "eventually", "historically", "once", "since", "until", "rise", "fall", "prev", "next",
            "not", "and", "or", "implies", "iff", "xor", "abs", "sqrt", "exp", "pow", "true", "false"}


def is_stl(raw: Any) -> bool:
    """A raw criterion mapping in the STL form (``stl:`` or ``pattern:``)."""
    return isinstance(raw, dict) and ("stl" in raw or "pattern" in raw)


@dataclass(frozen=True)
class StlCriterion(Criterion):
    """An STL criterion: robustness >= 0 of ``compiled`` on every case it applies to."""

    name: str = ""
    stl: str = ""                          # the formula as written, or compiled from the pattern
    pattern: tuple = ()                    # ((key, value), ...) of a pattern criterion
    bindings: tuple[Binding, ...] = ()
    compiled: Compiled | None = None

    @property
    def key(self) -> str:
        """Stable id of the monitored formula (what the case record is stored under)."""
        from thsa_verify.verification.requirements.fingerprint import digest

        return f"{self.metric}:{digest([self.compiled.normalised, self.stl], 8)}"

    def normative(self) -> dict:
        return {"stl": self.stl, "pattern": [list(kv) for kv in self.pattern], "name": self.name,
                "signals": sorted([b.name, b.signal, b.unit, b.scale] for b in self.bindings),
                "cases": sorted(self.cases)}

    def describe(self) -> str:
        return f"STL {self.name}: {self.stl}"


def _lines(node) -> dict[str, int]:
    if callable(node):  # a key -> line lookup (the suite's YAML document)
        class _L(dict):
            def get(self, key, default=None):
                try:
                    return node(key) or default
                except Exception:
                    return default
        return _L()
    out: dict[str, int] = {}
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            if isinstance(k, yaml.ScalarNode):
                out[str(k.value)] = k.start_mark.line + 1
                if isinstance(v, yaml.MappingNode):
                    for k2, _v2 in v.value:
                        if isinstance(k2, yaml.ScalarNode):
                            out[f"{k.value}.{k2.value}"] = k2.start_mark.line + 1
    return out


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and x == x and abs(x) != float("inf")


def _bindings(raw_signals: Any, fld: str, at) -> tuple[dict[str, Binding], list[Problem]]:
    probs: list[Problem] = []
    out: dict[str, Binding] = {}
    if raw_signals is None:
        raw_signals = {}
    if not isinstance(raw_signals, dict):
        return {}, [at("signals", "stl-schema", "signals must map formula names to catalogue signals")]
    for name, spec in raw_signals.items():
        key = f"signals.{name}"
        name = str(name)
        if not NAME.match(name) or name in KEYWORDS:
            probs.append(at(key, "stl-schema", f"'{name}' cannot name a signal (letters, digits, _; not an STL keyword)"))
            continue
        if isinstance(spec, str):
            spec = {"channel": spec}
        if not isinstance(spec, dict):
            probs.append(at(key, "stl-schema", "a signal is a catalogue name or a mapping with channel, unit, scale"))
            continue
        for k in spec:
            if k not in SIGNAL_FIELDS:
                probs.append(at(f"{key}.{k}" if f"{key}.{k}" else key, "unknown-field",
                                f"unknown field '{k}'{suggest(str(k), SIGNAL_FIELDS)}"))
        channel = spec.get("channel")
        sig = SIGNALS.get(channel) if isinstance(channel, str) else None
        if sig is None:
            probs.append(at(key, "unknown-signal", f"'{channel}' is not a signal of the simulation log{suggest(str(channel), SIGNALS)} "
                                                   f"(catalogue: verification/stl/signals.py)"))
            continue
        unit = spec.get("unit")
        if unit is not None and (not isinstance(unit, str) or unit.strip() != sig.unit):
            probs.append(at(key, "unit-mismatch", f"unit '{unit}' does not match the unit of signal '{channel}' "
                                                  f"('{sig.unit or 'none'}')"))
            continue
        scale = spec.get("scale")
        if scale is not None and not (_is_number(scale) and scale > 0):
            probs.append(at(key, "stl-schema", "scale must be a positive number in the signal's unit"))
            continue
        out[name] = Binding(name, sig.name, sig.unit, sig.kind, float(scale) if scale is not None else None)
    return out, probs


def parse_stl_criterion(raw: dict, index: int, line: int | None, path: str, item: str | None,
                        node: yaml.Node | None = None) -> tuple[StlCriterion | None, list[Problem]]:
    """Validate one STL criterion mapping: fields, pattern, signals, formula (RTAMT), units."""
    fld = f"criteria[{index}]"
    lines = _lines(node)

    def at(key: str, code: str, msg: str) -> Problem:
        ln = lines.get(key) or lines.get(key.split(".")[0]) or line
        return Problem("error", code, msg, path, ln, f"{fld}.{key}", item)

    probs: list[Problem] = []
    allowed = BASE_FIELDS + (pattern_fields() if "pattern" in raw else ())
    for k in raw:
        if k not in allowed:
            probs.append(at(str(k), "unknown-field", f"unknown field '{k}'{suggest(str(k), allowed)}"))
    if "stl" in raw and "pattern" in raw:
        probs.append(at("pattern", "stl-schema", "give either 'stl' (a formula) or 'pattern', not both"))
    name = raw.get("name", f"stl-{index}")
    if not isinstance(name, str) or not CRITERION_NAME.match(name):
        probs.append(at("name", "stl-schema", "name must be a short identifier (letters, digits, . _ -)"))
    from thsa_verify.verification.requirements.items import _string_list

    cases, cprobs = _string_list(raw.get("cases"), f"{fld}.cases", {"path": path, "line": lines.get("cases", line), "item": item})
    probs += cprobs
    bindings, bprobs = _bindings(raw.get("signals"), fld, at)
    probs += bprobs
    if probs:
        return None, probs
    pattern: tuple = ()
    if "pattern" in raw:
        params = {k: v for k, v in raw.items() if k not in BASE_FIELDS}
        try:
            text = compile_pattern(raw["pattern"], params)
        except PatternError as exc:
            return None, [at(exc.key, "stl-pattern", str(exc))]
        pattern = (("pattern", raw["pattern"]),) + tuple(sorted(params.items()))
        formula_field = "pattern"
    else:
        text = raw["stl"]
        formula_field = "stl"
        if not isinstance(text, str) or not text.strip():
            return None, [at("stl", "stl-schema", "stl must be a formula (a non-empty string)")]
    # Catalogue names may be used directly; an explicit binding shadows them.
    env = {n: Binding(n, s.name, s.unit, s.kind, None) for n, s in SIGNALS.items()}
    env.update(bindings)
    compiled, fprobs = check_and_compile(" ".join(text.split()), env)
    if fprobs:
        return None, [at(formula_field, code, msg) for code, msg in fprobs]
    used = tuple(env[n] for n in compiled.names)
    return StlCriterion(metric=f"stl:{name}", op=">=", threshold=0.0, unit="", cases=cases, scale=None, line=line,
                        name=name, stl=" ".join(text.split()), pattern=pattern, bindings=used, compiled=compiled), []


def is_stl_criterion(c: Any) -> bool:
    return isinstance(c, StlCriterion)
