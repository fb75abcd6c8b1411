"""STL formulas: parsed by RTAMT's parser, inspected and normalised here.

RTAMT (discrete-time STL, its own syntax: ``always``, ``eventually[0:0.4]``, ``historically``,
``once``, ``since``, ``until``, ``rise``, ``fall``, ``prev``, ``not``/``and``/``or``/``implies``,
``abs`` and arithmetic, bounds in s by default or with ``ms``/``us``) parses the text; this module
walks RTAMT's syntax tree to

* list the variables (each must be a declared signal),
* check units: the variables compared in one predicate must share a unit,
* normalise robustness: every predicate ``L op R`` is rewritten ``(L - R) / s op 0``, where ``s``
  is the scale of its signals (or, when none is declared, the largest |constant| of the predicate,
  as a scalar criterion divides by |threshold|), and a bare boolean signal has robustness +-1; the
  formula's robustness is then a margin in the units of the scales, comparable across predicates,
* compute the future horizon of every sub-formula (how far past ``t`` its value depends on the
  trace), so a bounded obligation that runs past the end of a trace is inconclusive, not a pass.

Unbounded operators (``always``, ``eventually`` without bounds) have the finite-trace meaning
"until the end of the trace", and add nothing to the horizon.
"""
from __future__ import annotations

import contextlib
import io
import logging
import math
import re
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

OPS = {0: "<", 1: "<=", 2: "==", 3: "!==", 4: ">", 5: ">="}
UNIT_S = {"s": Fraction(1), "ms": Fraction(1, 1000), "us": Fraction(1, 10**6), "ns": Fraction(1, 10**9)}
_UNARY = {"Neg": "not", "Rise": "rise", "Fall": "fall", "Previous": "prev", "Next": "next", "Abs": "abs",
          "Sqrt": "sqrt", "Exp": "exp", "Always": "always", "Eventually": "eventually", "Historically": "historically",
          "Once": "once"}
_TIMED = {"TimedAlways": "always", "TimedEventually": "eventually", "TimedHistorically": "historically",
          "TimedOnce": "once"}
_BINARY = {"Conjunction": "and", "Disjunction": "or", "Implies": "implies", "Iff": "iff", "Xor": "xor",
           "Until": "until", "Since": "since", "Addition": "+", "Subtraction": "-", "Multiplication": "*",
           "Division": "/"}
_TIMED_BINARY = {"TimedUntil": "until", "TimedSince": "since"}
ARITHMETIC = {"Abs", "Sqrt", "Exp", "Pow", "Addition", "Subtraction", "Multiplication", "Division", "Variable", "Constant"}
FUTURE = {"TimedAlways", "TimedEventually", "TimedUntil"}
KEYWORDS = {"always", "eventually", "historically", "once", "since", "until", "rise", "fall", "prev", "next",
            "not", "and", "or", "implies", "iff", "xor", "abs", "sqrt", "exp", "pow", "true", "false",
            "G", "F", "H", "O", "U", "S"}
IDENT = re.compile(r"(?<![0-9.A-Za-z_])[A-Za-z_][A-Za-z0-9_]*")  # not a unit suffix such as the 's' of 0.4s


class FormulaError(ValueError):
    """A formula RTAMT cannot parse, or one this suite cannot monitor; the message says why."""


@contextlib.contextmanager
def _quiet():
    """RTAMT logs implicit declarations and ANTLR prints syntax errors to stderr: keep them out of the output."""
    logging.disable(logging.WARNING)
    try:
        with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
            yield
    finally:
        logging.disable(logging.NOTSET)


def parse_tree(text: str, names=()):
    """The root node of RTAMT's syntax tree of ``text`` (variables ``names`` declared as float)."""
    import rtamt
    from rtamt.exception.exception import RTAMTException

    spec = rtamt.StlDiscreteTimeSpecification()
    for n in names:
        spec.declare_var(n, "float")
    spec.spec = text
    try:
        with _quiet():
            spec.parse()
    except RTAMTException as exc:
        msg = str(exc).replace("RTAMT Exception:", "").strip()
        raise FormulaError(f"STL syntax error: {msg}") from None
    except Exception as exc:  # ANTLR and RTAMT's tree builder raise plain errors on some malformed input
        raise FormulaError(f"STL syntax error: {type(exc).__name__}: {exc}") from None
    if len(spec.ast.specs) != 1:
        raise FormulaError("a criterion holds exactly one STL formula")
    return spec, spec.ast.specs[0]


def kind(node) -> str:
    return type(node).__name__


def variables(node) -> list[str]:
    out: list[str] = []

    def walk(n):
        if kind(n) == "Variable":
            if n.var not in out:
                out.append(n.var)
        for c in getattr(n, "children", []) or []:
            walk(c)

    walk(node)
    return out


def bound_s(node) -> tuple[Fraction, Fraction]:
    """The [begin, end] bound of a timed operator in seconds (RTAMT: a missing unit is the end's, else s)."""
    bu, eu = node.begin_unit or node.end_unit or "s", node.end_unit or "s"
    return Fraction(node.begin) * UNIT_S[bu], Fraction(node.end) * UNIT_S[eu]


def horizon(node) -> float:
    """Future horizon (s): the bounded future operators' ends, summed along the deepest path."""
    k = kind(node)
    kids = getattr(node, "children", []) or []
    inner = max((horizon(c) for c in kids), default=0.0)
    if k in FUTURE:
        return float(bound_s(node)[1]) + inner
    return inner


def _num(x) -> str:
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return f"{int(x)}.0"
    s = f"{x:.12f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def _bound_text(node) -> str:
    b, e = bound_s(node)
    return f"[{_num(b)}:{_num(e)}]"


def _predicate_constants(node) -> list[float]:
    out = []

    def walk(n):
        if kind(n) == "Constant":
            out.append(abs(float(n.val)))
        for c in getattr(n, "children", []) or []:
            walk(c)

    walk(node)
    return out


def _wrap(node, text: str) -> str:
    k = kind(node)
    compound = k in _BINARY or k in _TIMED_BINARY or k == "Predicate"
    return f"({text})" if compound else text


def render(node, scale_of=None, bools=frozenset()) -> str:
    """Formula text of a tree. With ``scale_of`` (predicate node -> scale), predicates are normalised
    and bare non-boolean variables divided by their scale; without it, the source form (for reports).
    Every compound operand is parenthesised, so the text parses back to the same tree."""
    k = kind(node)
    ch = getattr(node, "children", []) or []

    def r(n):
        return _wrap(n, render(n, scale_of, bools))

    if k == "Variable":
        if scale_of is not None and node.var not in bools:
            return f"({node.var} / {_num(scale_of(node))})"
        return node.var
    if k == "Constant":
        return _num(node.val)
    if k == "Predicate":
        op = OPS[node.operator.value]
        left, right = _wrap(ch[0], render(ch[0])), _wrap(ch[1], render(ch[1]))  # arithmetic stays in the signal's unit
        if scale_of is None:
            return f"{left} {op} {right}"
        return f"({left} - {right}) / {_num(scale_of(node))} {op} 0.0"
    if k == "Pow":
        return f"pow({render(ch[0], scale_of, bools)}, {render(ch[1], scale_of, bools)})"
    if k in _TIMED:
        return f"{_TIMED[k]}{_bound_text(node)}({render(ch[0], scale_of, bools)})"
    if k in _UNARY:
        return f"{_UNARY[k]}({render(ch[0], scale_of, bools)})"
    if k in _TIMED_BINARY:
        return f"{r(ch[0])} {_TIMED_BINARY[k]}{_bound_text(node)} {r(ch[1])}"
    if k in _BINARY:
        return f"{r(ch[0])} {_BINARY[k]} {r(ch[1])}"
    raise FormulaError(f"the STL operator {k} is not supported by the offline monitor")


@dataclass(frozen=True)
class Binding:
    """One formula variable bound to a catalogue signal."""

    name: str
    signal: str
    unit: str
    kind: str
    scale: float | None


@dataclass(frozen=True)
class Compiled:
    source: str          # the formula as written (or compiled from a pattern)
    normalised: str      # the same formula with every predicate divided by its scale
    horizon_s: float     # future horizon of the whole formula
    names: tuple[str, ...]


def _predicates(node) -> list:
    out = []

    def walk(n):
        if kind(n) == "Predicate":
            out.append(n)
            return
        for c in getattr(n, "children", []) or []:
            walk(c)

    walk(node)
    return out


def check_and_compile(text: str, bindings: dict[str, Binding]) -> tuple[Compiled | None, list[tuple[str, str]]]:
    """Parse, check names and units, normalise. Returns (compiled or None, [(code, message), ...])."""
    unknown = [n for n in dict.fromkeys(IDENT.findall(text)) if n not in KEYWORDS and n not in bindings]
    if unknown:
        from thsa_verify.verification.requirements.items import suggest

        return None, [("unknown-signal", f"unknown signal '{v}' in the formula: bind it under 'signals' or use a "
                                         f"catalogue signal{suggest(v, bindings)}") for v in unknown]
    try:
        _spec, root = parse_tree(text, list(bindings))
    except FormulaError as exc:
        return None, [("stl-syntax", str(exc))]
    problems: list[tuple[str, str]] = []
    used = variables(root)
    unknown = [v for v in used if v not in bindings]
    for v in unknown:
        from thsa_verify.verification.requirements.items import suggest

        problems.append(("unknown-signal", f"unknown signal '{v}' in the formula: bind it under 'signals' or use a "
                                           f"catalogue signal{suggest(v, bindings)}"))
    if unknown:
        return None, problems
    bools = frozenset(n for n, b in bindings.items() if b.kind == "bool")
    scales: dict[int, float] = {}
    for p in _predicates(root):
        names = variables(p)
        units = sorted({bindings[n].unit for n in names})
        if len(units) > 1:
            listed = ", ".join(f"{n} [{bindings[n].unit or '-'}]" for n in names)
            problems.append(("unit-mismatch", f"predicate {render(p)} compares signals of different units ({listed})"))
            continue
        if not names:
            problems.append(("stl-schema", f"predicate {render(p)} compares constants only"))
            continue
        declared = [bindings[n].scale for n in names if bindings[n].scale is not None]
        if all(bindings[n].kind == "bool" for n in names) and not declared:
            s = 1.0
        elif declared:
            s = float(declared[0])
        else:
            consts = [c for c in _predicate_constants(p) if c > 0]
            if not consts:
                problems.append(("stl-scale", f"predicate {render(p)} has no constant to normalise its robustness: "
                                              f"declare a scale for {', '.join(names)} under 'signals'"))
                continue
            s = max(consts)
        scales[id(p)] = s
    for n in used:
        b = bindings[n]
        if b.kind != "bool" and b.scale is None and any(kind(x) == "Variable" and x.var == n for x in _bare_variables(root)):
            problems.append(("stl-scale", f"signal '{n}' is used as a formula on its own: declare its scale under 'signals'"))
    if problems:
        return None, problems

    def scale_of(node) -> float:
        if kind(node) == "Variable":
            return float(bindings[node.var].scale)
        return scales[id(node)]

    try:
        normalised = render(root, scale_of, bools)
        source = render(root)
        parse_tree(normalised, list(bindings))
    except FormulaError as exc:
        return None, [("stl-unsupported", str(exc))]
    h = horizon(root)
    if not math.isfinite(h):
        return None, [("stl-schema", "the formula has an infinite horizon")]
    return Compiled(source, normalised, h, tuple(used)), []


def _bare_variables(root) -> list:
    """Variables used as formulas themselves (not inside a predicate or arithmetic)."""
    out = []

    def walk(n, in_pred):
        k = kind(n)
        if k == "Variable" and not in_pred:
            out.append(n)
        for c in getattr(n, "children", []) or []:
            walk(c, in_pred or k == "Predicate" or (k in ARITHMETIC and k != "Variable"))

    walk(root, False)
    return out


@lru_cache(maxsize=256)
def monitor_spec(normalised: str, names: tuple[str, ...], period_us: int):
    """An RTAMT discrete-time specification of a compiled formula at the log's sampling period (cached per process)."""
    import rtamt

    spec = rtamt.StlDiscreteTimeSpecification()
    for n in names:
        spec.declare_var(n, "float")
        spec.set_var_io_type(n, "input")
    spec.spec = normalised
    spec.set_sampling_period(period_us, "us", 0.1)
    with _quiet():
        spec.parse()
    return spec
