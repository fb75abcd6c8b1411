"""Coverage: requirements, operating quadrants x load bands, no-back modes, faults x phase.

The eight expected no-back states come from the mechanism of section 3.3.1 (Table 1 as printed is
partly garbled): the ratchet on the load side (upper under compression, lower under tension)
blocks when the load is aiding; in the opposing quadrants it freewheels, and the other ratchet is
blocked while the residual preload exists, freewheeling once |F_L| > 2 F_p.
"""
from __future__ import annotations

from typing import Mapping

QUADRANTS = ("up-tension", "up-compression", "down-tension", "down-compression")
PHASES = QUADRANTS + ("stop",)
FAULT_KINDS = ("external_jam", "internal_jam", "load_path_failure")
LOAD_BANDS = ("light <10 kN", "medium 10-20 kN", "heavy >=20 kN")

# (quadrant, ratchet) -> [(state, condition)]; the first state is the one with residual preload.
NOBACK_EXPECTED: dict[tuple[str, str], list[tuple[str, str]]] = {
    ("up-compression", "upper"): [("blocked", "aiding: friction disk slips")],
    ("up-compression", "lower"): [("freewheeling", "")],
    ("down-compression", "upper"): [("freewheeling", "")],
    ("down-compression", "lower"): [("blocked", "opposing, |F_L| <= 2 F_p"), ("freewheeling", "opposing, |F_L| > 2 F_p")],
    ("down-tension", "upper"): [("freewheeling", "")],
    ("down-tension", "lower"): [("blocked", "aiding: friction disk slips")],
    ("up-tension", "upper"): [("blocked", "opposing, |F_L| <= 2 F_p"), ("freewheeling", "opposing, |F_L| > 2 F_p")],
    ("up-tension", "lower"): [("freewheeling", "")],
}


def load_band(abs_force_N: float) -> str:
    if abs_force_N < 10e3:
        return LOAD_BANDS[0]
    if abs_force_N < 20e3:
        return LOAD_BANDS[1]
    return LOAD_BANDS[2]


def _requirement_coverage(ev) -> dict:
    items = []
    for v in ev.requirements:
        r = v.requirement
        linked = bool(r.verified_by or v.children)
        verified = v.evidence_status in ("pass", "fail")
        items.append({"id": r.id, "title": r.title, "type": r.type, "level": r.level, "linked": linked,
                      "verified": verified, "passing": v.status == "pass", "status": v.status, "suspect": v.suspect})

    def group(key: str) -> dict:
        out: dict[str, dict] = {}
        for it in items:
            g = out.setdefault(it[key], {"total": 0, "linked": 0, "verified": 0, "passing": 0})
            g["total"] += 1
            for k in ("linked", "verified", "passing"):
                g[k] += int(it[k])
        return dict(sorted(out.items()))

    return {"items": items, "by_type": group("type"), "by_level": group("level")}


def _case_requirements(ev) -> dict[str, list[str]]:
    out: dict[str, set] = {}
    for v in ev.requirements:
        for c in v.criteria:
            out.setdefault(c.case, set()).add(v.id)
    return {k: sorted(s) for k, s in out.items()}


def _quadrant_coverage(ev, case_reqs) -> dict:
    rows = []
    for q in QUADRANTS:
        reached = sorted(cid for cid, oc in ev.outcomes.items() if (oc.quadrants or {}).get(q, 0) > 0)
        bands = {}
        for b in LOAD_BANDS:
            cs = sorted(cid for cid, oc in ev.outcomes.items() if (oc.bands or {}).get(f"{q}|{b}", 0) > 0)
            bands[b] = {"cases": cs, "requirements": sorted({r for c in cs for r in case_reqs.get(c, [])}),
                        "fraction": sum(ev.outcomes[c].bands[f"{q}|{b}"] for c in cs)}
        rows.append({"quadrant": q, "cases": reached,
                     "requirements": sorted({r for c in reached for r in case_reqs.get(c, [])}), "bands": bands})
    return {"bands": list(LOAD_BANDS), "rows": rows}


def _noback_coverage(ev) -> dict:
    reached: dict[tuple, list[str]] = {}
    for cid, oc in ev.outcomes.items():
        for mode in oc.noback_modes or []:
            reached.setdefault(tuple(mode), []).append(cid)
    rows = []
    for (q, ratchet), states in NOBACK_EXPECTED.items():
        for state, cond in states:
            rows.append({"quadrant": q, "ratchet": ratchet, "state": state, "condition": cond,
                         "cases": sorted(reached.get((q, ratchet, state), []))})
    expected = {(q, r, s) for (q, r), sts in NOBACK_EXPECTED.items() for s, _ in sts}
    other = [{"quadrant": m[0], "ratchet": m[1], "state": m[2], "cases": sorted(cs),
              "note": "stop: state set by the load alone" if m[0] == "stop" else "not expected from section 3.3.1"}
             for m, cs in sorted(reached.items()) if m not in expected]
    return {"rows": rows, "other": other}


def _fault_coverage(ev, case_reqs) -> dict:
    cells = {k: {p: [] for p in PHASES} for k in FAULT_KINDS}
    for cid, oc in ev.outcomes.items():
        for f in oc.faults or []:
            kind, phase = f.get("kind"), f.get("phase", "stop")
            cells.setdefault(kind, {p: [] for p in PHASES}).setdefault(phase, [])
            if cid not in cells[kind][phase]:
                cells[kind][phase].append(cid)
    return {"kinds": list(cells), "phases": list(PHASES),
            "cells": {k: {p: sorted(v) for p, v in row.items()} for k, row in cells.items()},
            "requirements": {k: sorted({r for p in row.values() for c in p for r in case_reqs.get(c, [])})
                             for k, row in cells.items()}}


def _exploration_coverage(ev) -> list[dict]:
    """Quadrants and fault kinds x phases reached by the scenarios each requirement's exploration generated."""
    rows = []
    for v in ev.requirements:
        x = getattr(v, "exploration", None)
        if not x:
            continue
        rows.append({"id": v.id, "strategy": x.get("strategy"), "examples": x.get("examples"), "falsified": x.get("falsified"),
                     "quadrants": dict(x.get("quadrants") or {}), "fault_phases": dict(x.get("fault_phases") or {}),
                     "counterexample": x.get("counterexample")})
    return rows


def compute_coverage(ev, checked=None) -> dict:
    """Coverage tables plus the list of uncovered items (which reports show first)."""
    case_reqs = _case_requirements(ev)
    req = _requirement_coverage(ev)
    quad = _quadrant_coverage(ev, case_reqs)
    nb = _noback_coverage(ev)
    fa = _fault_coverage(ev, case_reqs)
    uncovered = []
    for it in req["items"]:
        if not it["passing"]:
            why = "not linked" if not it["linked"] else "not verified (no evidence)" if not it["verified"] else f"status {it['status']}"
            uncovered.append({"area": "requirement", "item": it["id"], "why": why})
    for row in quad["rows"]:
        if not row["cases"]:
            uncovered.append({"area": "quadrant", "item": row["quadrant"], "why": "no case ran in this quadrant"})
        for b, cell in row["bands"].items():
            if not cell["cases"]:
                uncovered.append({"area": "quadrant x load band", "item": f"{row['quadrant']} / {b}", "why": "no case exercised it"})
    for row in nb["rows"]:
        if not row["cases"]:
            uncovered.append({"area": "no-back mode", "item": f"{row['quadrant']} {row['ratchet']} {row['state']}",
                              "why": "no case reached it" + (f" ({row['condition']})" if row["condition"] else "")})
    for k, row in fa["cells"].items():
        for p, cs in row.items():
            if not cs:
                uncovered.append({"area": "fault x phase", "item": f"{k} during {p}", "why": "no case injects it"})
    cov = {"uncovered": uncovered, "requirements": req, "quadrants": quad, "noback": nb, "faults": fa,
           "exploration": _exploration_coverage(ev)}
    cov["counts"] = coverage_counts(cov)
    return cov


def coverage_counts(cov: Mapping) -> dict:
    """Covered / total per area, for the summary line."""
    nb = cov["noback"]["rows"]
    q = [c for r in cov["quadrants"]["rows"] for c in r["bands"].values()]
    f = [cs for row in cov["faults"]["cells"].values() for cs in row.values()]
    reqs = cov["requirements"]["items"]
    pairs: dict[tuple, list] = {}
    for r in nb:
        pairs.setdefault((r["quadrant"], r["ratchet"]), []).append(r)
    return {"requirements_passing": [sum(i["passing"] for i in reqs), len(reqs)],
            "quadrant_load_bands": [sum(bool(c["cases"]) for c in q), len(q)],
            "noback_ratchet_quadrant_pairs": [sum(all(r["cases"] for r in rows) for rows in pairs.values()), len(pairs)],
            "fault_phases": [sum(bool(c) for c in f), len(f)]}
