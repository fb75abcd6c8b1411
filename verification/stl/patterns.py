"""Requirement patterns (Dwyer-style specification patterns with real-time bounds) compiled to STL.

Each pattern reads like the requirement sentence and compiles to one RTAMT formula; its
parameters are STL sub-formulas over the criterion's signals (``rise(jam)``, ``brakes_both``,
``abs(drift) <= 10``) and times in seconds.

=============  =========================================================  ==============================================
pattern        reads                                                      STL
=============  =========================================================  ==============================================
response       whenever ``trigger``, ``response`` within ``within_s``     always(T -> eventually[0:W] R)
               (and then holds for ``hold_s``)                            always(T -> eventually[0:W] always[0:H] R)
invariance     ``condition`` always holds (while ``assume``;              always(C) / always(A -> C) /
               for ``for_s`` after ``trigger``)                           always(T -> always[0:F] C)
absence        ``event`` never happens after ``trigger`` (within         always(once(T) -> not E) /
               ``within_s`` of it)                                        always(T -> always[0:W] not E)
precedence     ``event`` happens only after ``trigger`` has happened      always(E -> once(T))
settling       once ``trigger`` has held ``within_s``, ``signal`` stays   always((T and historically[0:W] T) ->
               within ``band`` of ``target`` while ``trigger`` holds      abs(S - target) <= band)
=============  =========================================================  ==============================================
"""
from __future__ import annotations

import math

PATTERNS = {
    "response": {"required": ("trigger", "response", "within_s"), "optional": ("hold_s",)},
    "invariance": {"required": ("condition",), "optional": ("assume", "trigger", "for_s")},
    "absence": {"required": ("trigger", "event"), "optional": ("within_s",)},
    "precedence": {"required": ("trigger", "event"), "optional": ()},
    "settling": {"required": ("trigger", "signal", "band", "within_s"), "optional": ("target",)},
}
TIME_KEYS = ("within_s", "hold_s", "for_s")
NUMBER_KEYS = TIME_KEYS + ("band", "target")


class PatternError(ValueError):
    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key


def fields() -> tuple[str, ...]:
    return tuple(sorted({k for p in PATTERNS.values() for k in p["required"] + p["optional"]}))


def _t(x: float) -> str:
    s = f"{float(x):.9f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def compile_pattern(name: str, params: dict) -> str:
    """The STL text of ``name`` with ``params``; PatternError(key, message) names the bad parameter."""
    if name not in PATTERNS:
        from thsa_verify.verification.requirements.items import suggest

        raise PatternError("pattern", f"unknown pattern '{name}'{suggest(str(name), PATTERNS)} "
                                      f"(patterns: {', '.join(PATTERNS)})")
    spec = PATTERNS[name]
    for k in params:
        if k not in spec["required"] + spec["optional"]:
            raise PatternError(k, f"pattern '{name}' takes no parameter '{k}' "
                                  f"(it takes {', '.join(spec['required'] + spec['optional'])})")
    for k in spec["required"]:
        if params.get(k) is None:
            raise PatternError(k, f"pattern '{name}' needs '{k}'")
    for k, v in params.items():
        if k in NUMBER_KEYS:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise PatternError(k, f"'{k}' must be a finite number")
            if k in TIME_KEYS + ("band",) and v <= 0:
                raise PatternError(k, f"'{k}' must be positive")
        elif not isinstance(v, str) or not v.strip():
            raise PatternError(k, f"'{k}' must be an STL formula (a non-empty string)")
    p = {k: (f"({v.strip()})" if isinstance(v, str) else v) for k, v in params.items()}
    if name == "response":
        r = p["response"] if "hold_s" not in p else f"always[0:{_t(p['hold_s'])}]{p['response']}"
        return f"always({p['trigger']} implies eventually[0:{_t(p['within_s'])}]({r}))"
    if name == "invariance":
        if "for_s" in p and "trigger" not in p:
            raise PatternError("for_s", "'for_s' bounds the invariance after a 'trigger': give the trigger too")
        c = p["condition"]
        if "trigger" in p:
            c = f"always[0:{_t(p['for_s'])}]{c}" if "for_s" in p else f"always{c}"
            c = f"{p['trigger']} implies ({c})"
        if "assume" in p:
            c = f"{p['assume']} implies ({c})"
        return f"always({c})"
    if name == "absence":
        if "within_s" in p:
            return f"always({p['trigger']} implies always[0:{_t(p['within_s'])}](not{p['event']}))"
        return f"always((once{p['trigger']}) implies (not{p['event']}))"
    if name == "precedence":
        return f"always({p['event']} implies (once{p['trigger']}))"
    # settling
    target = float(params.get("target", 0.0))
    dev = p["signal"] if target == 0 else f"({p['signal']} - {_t(target)})"
    return (f"always(({p['trigger']} and historically[0:{_t(p['within_s'])}]{p['trigger']}) "
            f"implies (abs{dev} <= {_t(p['band'])}))")
