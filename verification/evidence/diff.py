"""`verify diff OLD NEW`: status and margin changes per requirement between two results.json files.

Rows are ordered worst news first: status regressions, then margins by how much they shrank. A
margin that is still positive but fell by more than ``threshold`` (a fraction of the old margin)
is flagged: the requirement still passes, but the design is eating its reserve.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Mapping

from thsa_verify.verification.errors import InputError

RANK = {"pass": 0, "justified": 1, "not-run": 2, "fail": 3}
DEFAULT_THRESHOLD = 0.25


def load_results(path: Path) -> dict:
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("results file not found", path=str(p)) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", path=str(p), line=exc.lineno) from None
    if not isinstance(data, dict) or not isinstance(data.get("requirements"), list):
        raise InputError("not a verify results.json (no 'requirements' list)", path=str(p))
    return data


def _evidence(r: Mapping) -> list:
    return sorted(c.get("fingerprint", "") for c in r.get("criteria", []))


def diff_results(old: Mapping, new: Mapping, threshold: float = DEFAULT_THRESHOLD) -> list[dict]:
    o = {r["id"]: r for r in old["requirements"]}
    n = {r["id"]: r for r in new["requirements"]}
    rows = []
    for rid in sorted(set(o) | set(n)):
        a, b = o.get(rid), n.get(rid)
        om = a.get("margin") if a else None
        nm = b.get("margin") if b else None
        delta = nm - om if om is not None and nm is not None else None
        flags = []
        if a is None:
            flags.append("new requirement")
        elif b is None:
            flags.append("removed requirement")
        else:
            ra, rb = RANK.get(a["status"], 2), RANK.get(b["status"], 2)
            if rb > ra:
                flags.append("status worse")
            elif rb < ra:
                flags.append("status better")
            if om is not None and nm is not None and om > 0 and nm > 0 and om - nm > threshold * abs(om):
                flags.append(f"margin fell {100 * (om - nm) / abs(om):.0f} % (still positive)")
            if om is not None and nm is not None and om >= 0 > nm:
                flags.append("margin went negative")
            if a.get("fingerprint") != b.get("fingerprint"):
                flags.append("requirement changed")
            elif _evidence(a) != _evidence(b):
                flags.append("evidence changed")
        rows.append({"id": rid, "old_status": a["status"] if a else None, "new_status": b["status"] if b else None,
                     "old_margin": om, "new_margin": nm, "delta": delta, "flags": flags})

    def key(row):
        bad = any(f.startswith(("status worse", "margin")) for f in row["flags"])
        d = row["delta"]
        return (0 if bad else 1, d if d is not None and math.isfinite(d) else math.inf, row["id"])

    return sorted(rows, key=key)


def regressions(rows: list[dict]) -> bool:
    return any(f.startswith(("status worse", "margin")) for r in rows for f in r["flags"])


def format_rows(rows: list[dict]) -> str:
    def m(x):
        return "—" if x is None else f"{x:+.3f}"

    head = f"{'requirement':<16} {'old':<10} {'new':<10} {'old margin':>10} {'new margin':>10} {'change':>8}  flags"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['id']:<16} {r['old_status'] or '—':<10} {r['new_status'] or '—':<10} {m(r['old_margin']):>10} "
                     f"{m(r['new_margin']):>10} {m(r['delta']):>8}  {', '.join(r['flags'])}")
    return "\n".join(lines)
