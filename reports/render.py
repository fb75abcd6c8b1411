"""Render the traceability matrix and the coverage report from a results mapping (jinja2, autoescaped).

Both pages are single self-contained files: CSS and JavaScript inline, plots inline SVG (ids
prefixed per figure, so the page stays valid HTML), no network access needed to view them. Every
page carries the provenance block of :mod:`reports.provenance`.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Mapping

from jinja2 import Environment, FileSystemLoader, StrictUndefined
from markupsafe import Markup, escape

from thsa_verify.reports.plots import case_svg, criterion_svg
from thsa_verify.reports.provenance import collect
from thsa_verify.reports.svg import slug

TEMPLATES = Path(__file__).resolve().parent / "templates"
STATUSES = ("pass", "fail", "inconclusive", "error", "not-run", "not-applicable", "justified")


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


def _with_unit(x: Any, unit: str | None) -> str:
    """A number with its unit ('8.059 A'); booleans, strings and missing values stay bare."""
    text = _value(x)
    if unit and isinstance(x, (int, float)) and not isinstance(x, bool):
        return f"{text} {unit}"
    return text


def _wbr(text: str) -> Markup:
    """Allow a line break after each hyphen / colon (compact column headers of long case ids)."""
    return Markup(re.sub(r"([-:])", r"\1<wbr>", str(escape(text))))


def environment() -> Environment:
    env = Environment(loader=FileSystemLoader(str(TEMPLATES)), autoescape=True, undefined=StrictUndefined,
                      trim_blocks=True, lstrip_blocks=True)
    env.filters.update(margin=_margin, num=_num, value=_value, unit=_with_unit, wbr=_wbr, slug=slug)
    return env


def evidence_anchor(rid: str, case: str) -> str:
    """Id of the requirement x case evidence row (first criterion row of that case in the requirement's table)."""
    return f"ev-{slug(rid)}-{slug(case)}"


def matrix_rows(requirements: list[Mapping]) -> list[dict]:
    """Rows grouped by parent: depth-first from the roots; a child with several parents shows under each."""
    by_id = {r["id"]: r for r in requirements}
    rows: list[dict] = []

    def cells(r: Mapping) -> dict:
        out = {}
        for cell in r["cases"]:
            crit = [c for c in r["criteria"] if c["case"] == cell["id"]]
            title = "; ".join(f"{c['metric']} {c['op']} {c['threshold']} {c['unit']}: {_with_unit(c['value'], c['unit'])} ({c['status']})"
                              for c in crit)
            href = f"#{evidence_anchor(r['id'], cell['id'])}" if crit else f"#req-{r['id']}"
            if cell["id"] == "exploration" and r.get("exploration"):
                href = f"#explore-{r['id']}"
            out[cell["id"]] = {"status": cell["status"], "margin": cell["margin"], "title": title or cell["status"], "href": href}
        for c in r.get("campaigns") or []:  # a campaign column: its statistical verdict, linked to its report
            cell = out.get(f"campaign:{c['campaign']}")
            if cell is not None:
                cell.update(href=c["report"], p_upper=c["p_upper"], campaign=True,
                            title=f"P(violation) <= {_num(c['p_upper'])} ({100 * c['confidence']:g} %) with "
                                  f"{c['failures']}/{c['samples']} failures, target {c['target']:g} ({c['status']})")
        return out

    def walk(rid: str, depth: int, via: str | None, trail: tuple) -> None:
        r = by_id[rid]
        also = [p for p in r["parents"] if p != via and p in by_id]
        kids = [k for k in r["children"] if k in by_id]
        rows.append({"req": r, "depth": depth, "cells": cells(r), "also": also if via else [],
                     "rollup": kids, "own": bool(r["cases"])})
        for k in r["children"]:
            if k in by_id and k not in trail:
                walk(k, depth + 1, rid, trail + (k,))

    roots = [r["id"] for r in requirements if not any(p in by_id for p in r["parents"])]
    for rid in sorted(roots):
        walk(rid, 0, None, (rid,))
    return rows


def evidence_rows(r: Mapping) -> list[dict]:
    """The requirement's criteria grouped by case (first-seen order): each case's criterion rows, the first
    carrying the case x criterion anchor, then that case's plot rows (``plot`` True), so a plot never splits
    the rows of its case."""
    order: dict[str, list[int]] = {}
    for i, c in enumerate(r["criteria"]):
        order.setdefault(c["case"], []).append(i)
    rows = []
    for case, idx in order.items():
        for k, i in enumerate(idx):
            rows.append({"c": r["criteria"][i], "key": f"{r['id']}#{i}", "plot": False,
                         "anchor": evidence_anchor(r["id"], case) if k == 0 else None})
        rows += [{"c": r["criteria"][i], "key": f"{r['id']}#{i}", "plot": True, "anchor": None} for i in idx]
    return rows


def _search_text(r: Mapping) -> str:
    """What the search box matches a requirement by: id, title, text, rationale, linked cases, metrics."""
    parts = [r["id"], r["title"], r["text"], r.get("rationale") or "", r["type"], r["level"],
             " ".join(c["id"] for c in r["cases"]), " ".join(c["metric"] for c in r["criteria"]),
             " ".join(r["parents"]), " ".join(r["children"])]
    return " ".join(parts).lower()


def report_provenance(results: Mapping) -> dict:
    return collect(config_names=[c.get("config") for c in results.get("cases", [])],
                   requirements=results.get("requirements", []))


def render_traceability(results: Mapping, plots: Mapping[str, str], criterion_plots: Mapping | None = None,
                        provenance: Mapping | None = None) -> str:
    reqs = results["requirements"]
    columns = sorted({cell["id"] for r in reqs for cell in r["cases"]})
    reports = {f"campaign:{c['campaign']}": c["report"] for r in reqs for c in r.get("campaigns") or []}
    case_ids = {c["id"] for c in results["cases"]}
    headers = {}
    for col in columns:
        if col in reports:
            headers[col] = reports[col]
        elif col in case_ids:
            headers[col] = f"#case-{col}"
        elif col == "mutation":
            headers[col] = "#mutation"
        else:
            headers[col] = "#exploration"
    return environment().get_template("traceability.html.j2").render(
        results=results, s=results["summary"], rows=matrix_rows(reqs), requirements=reqs, columns=columns,
        headers=headers, evidence_rows=evidence_rows, search_text=_search_text,
        cases=results["cases"], case_ids=case_ids, statuses=STATUSES,
        explored=[r for r in reqs if r.get("exploration")],
        mutated=[r for r in reqs if any(c["case"] == "mutation" for c in r["criteria"])],
        types=sorted({r["type"] for r in reqs}), levels=sorted({r["level"] for r in reqs}),
        plots={k: Markup(v) for k, v in plots.items()},
        criterion_plots={k: Markup(v) for k, v in (criterion_plots or {}).items()},
        metrics=metric_info(), prov=provenance or report_provenance(results))


def metric_info() -> dict[str, dict]:
    """Unit and meaning of every metric name, for the index legends."""
    from thsa_verify.verification.evidence.metric_registry import METRICS

    return {k: {"unit": m.unit, "description": m.description} for k, m in METRICS.items()}


def coverage_view(results: Mapping) -> dict:
    """The coverage mapping with what exploration reached folded in: a quadrant or fault x phase
    that no case covers but generated scenarios reached is 'explored', not uncovered."""
    cov = dict(results["coverage"])
    explored_faults: dict[str, list[str]] = {}
    explored_quadrants: dict[str, list[str]] = {}
    for x in cov.get("exploration") or []:
        for key, n in (x.get("fault_phases") or {}).items():
            if n:
                explored_faults.setdefault(key, []).append(f"{x['id']} ({n})")
        for q, n in (x.get("quadrants") or {}).items():
            if n:
                explored_quadrants.setdefault(q, []).append(f"{x['id']} ({n})")
    uncovered, by_exploration = [], []
    for u in cov["uncovered"]:
        key = None
        if u["area"] == "fault x phase":
            kind, _, phase = u["item"].partition(" during ")
            key = explored_faults.get(f"{kind}|{phase}")
        elif u["area"] == "quadrant":
            key = explored_quadrants.get(u["item"])
        if key:
            by_exploration.append({**u, "why": "no test case; reached by exploration of " + ", ".join(key)})
        else:
            uncovered.append(u)
    cov["uncovered"], cov["by_exploration"] = uncovered, by_exploration
    cov["explored_counts"] = {"fault_phases": sum(u["area"] == "fault x phase" for u in by_exploration)}
    cov["explored_faults"] = explored_faults
    return cov


def render_coverage(results: Mapping, provenance: Mapping | None = None) -> str:
    cov = coverage_view(results)
    reqs = {r["id"]: r for r in results.get("requirements", [])}
    return environment().get_template("coverage.html.j2").render(
        results=results, cov=cov, counts=cov["counts"], reqs=reqs,
        case_ids={c["id"] for c in results.get("cases", [])}, prov=provenance or report_provenance(results))


def case_plots(results: Mapping, series: Mapping[str, Mapping]) -> dict[str, str]:
    """One overview SVG per case that has time series; fault injection times marked."""
    out = {}
    for c in results["cases"]:
        s = series.get(c["id"])
        if not s:
            continue
        out[c["id"]] = case_svg(f"case-{c['id']}", s, c.get("faults") or [])
    return out


def criterion_plots(results: Mapping, series: Mapping[str, Mapping]) -> dict[tuple, str]:
    """(requirement id, criterion index) -> SVG of what that criterion checked on its case."""
    cases = {c["id"]: c for c in results["cases"]}
    out = {}
    for r in results["requirements"]:
        for i, c in enumerate(r["criteria"]):
            case = cases.get(c["case"])
            if case is None or not series.get(c["case"]):
                continue
            svg = criterion_svg(f"crit-{r['id']}-{i}", case, c, series[c["case"]])
            if svg:
                out[f"{r['id']}#{i}"] = svg
    return out


def write_reports(out: Path, results: Mapping, series: Mapping[str, Mapping]) -> None:
    out = Path(out)
    prov = report_provenance(results)
    (out / "traceability.html").write_text(
        render_traceability(results, case_plots(results, series), criterion_plots(results, series), prov), encoding="utf-8")
    (out / "coverage.html").write_text(render_coverage(results, prov), encoding="utf-8")
