"""Render the traceability matrix and the coverage report from a results mapping (jinja2, autoescaped).

Both pages are single self-contained files: CSS and JavaScript inline, plots inline SVG, no
network access needed to view them.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from jinja2 import Environment, FileSystemLoader, StrictUndefined
from markupsafe import Markup

from thsa_verify.reports.plots import case_svg

TEMPLATES = Path(__file__).resolve().parent / "templates"


def _margin(x: Any) -> str:
    if x is None:
        return "—"
    if isinstance(x, float) and math.isinf(x):
        return "+inf" if x > 0 else "-inf"
    return "0.000" if x == 0 else f"{x:+.3f}"  # a strict criterion (<, >) fails at margin 0


def _num(x: Any) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, (int, float)):
        return f"{x:.4g}"
    return str(x)


def _value(x: Any) -> str:
    if isinstance(x, str):
        return f"'{x}'"
    return _num(x)


def environment() -> Environment:
    env = Environment(loader=FileSystemLoader(str(TEMPLATES)), autoescape=True, undefined=StrictUndefined,
                      trim_blocks=True, lstrip_blocks=True)
    env.filters.update(margin=_margin, num=_num, value=_value)
    return env


def matrix_rows(requirements: list[Mapping]) -> list[dict]:
    """Rows grouped by parent: depth-first from the roots; a child with several parents shows under each."""
    by_id = {r["id"]: r for r in requirements}
    rows: list[dict] = []

    def cells(r: Mapping) -> dict:
        out = {}
        for cell in r["cases"]:
            crit = [c for c in r["criteria"] if c["case"] == cell["id"]]
            title = "; ".join(f"{c['metric']} {c['op']} {c['threshold']} {c['unit']}: {_value(c['value'])} ({c['status']})" for c in crit)
            out[cell["id"]] = {"status": cell["status"], "margin": cell["margin"], "title": title}
        for c in r.get("campaigns") or []:  # a campaign column: its statistical verdict, linked to its report
            cell = out.get(f"campaign:{c['campaign']}")
            if cell is not None:
                cell.update(href=c["report"], p_upper=c["p_upper"],
                            title=f"P(violation) <= {_num(c['p_upper'])} ({100 * c['confidence']:g} %) with "
                                  f"{c['failures']}/{c['samples']} failures, target {c['target']:g} ({c['status']})")
        return out

    def walk(rid: str, depth: int, via: str | None, trail: tuple) -> None:
        r = by_id[rid]
        also = [p for p in r["parents"] if p != via and p in by_id]
        rows.append({"req": r, "depth": depth, "cells": cells(r), "also": also if via else []})
        for k in r["children"]:
            if k in by_id and k not in trail:
                walk(k, depth + 1, rid, trail + (k,))

    roots = [r["id"] for r in requirements if not any(p in by_id for p in r["parents"])]
    for rid in sorted(roots):
        walk(rid, 0, None, (rid,))
    return rows


def render_traceability(results: Mapping, plots: Mapping[str, str]) -> str:
    reqs = results["requirements"]
    columns = sorted({cell["id"] for r in reqs for cell in r["cases"]})
    reports = {f"campaign:{c['campaign']}": c["report"] for r in reqs for c in r.get("campaigns") or []}
    return environment().get_template("traceability.html.j2").render(
        results=results, s=results["summary"], rows=matrix_rows(reqs), requirements=reqs, columns=columns,
        campaign_reports=reports,
        cases=results["cases"], case_ids={c["id"] for c in results["cases"]},
        types=sorted({r["type"] for r in reqs}), levels=sorted({r["level"] for r in reqs}),
        plots={k: Markup(v) for k, v in plots.items()})


def render_coverage(results: Mapping) -> str:
    cov = results["coverage"]
    return environment().get_template("coverage.html.j2").render(results=results, cov=cov, counts=cov["counts"])


def case_plots(results: Mapping, series: Mapping[str, Mapping]) -> dict[str, str]:
    """One SVG per case that has time series; fault injection times marked."""
    out = {}
    for c in results["cases"]:
        s = series.get(c["id"])
        if not s:
            continue
        times = [f["time_s"] for f in c.get("faults") or [] if isinstance(f.get("time_s"), (int, float))]
        out[c["id"]] = case_svg(f"{c['id']}: {c['title']}", s, times)
    return out


def write_reports(out: Path, results: Mapping, series: Mapping[str, Mapping]) -> None:
    out = Path(out)
    (out / "traceability.html").write_text(render_traceability(results, case_plots(results, series)), encoding="utf-8")
    (out / "coverage.html").write_text(render_coverage(results), encoding="utf-8")
