"""Render a campaign's results as ``DIR/campaign.html``: one self-contained page (inline SVG).

Per requirement: failures / samples with the Clopper-Pearson bounds and the statistical verdict,
the histogram of the normalised margin (violation left of the red line at 0), the sensitivity bars
(Spearman rank correlation of the margin with each parameter, top drivers first) and the worst
samples with a link to their replayable case file.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from markupsafe import Markup  # noqa: E402

from thsa_verify.reports.provenance import collect  # noqa: E402
from thsa_verify.reports.render import environment  # noqa: E402
from thsa_verify.reports.svg import RC, inline_svg  # noqa: E402

ALPHA = 0.05  # a rank correlation is called a driver only when it is significant at this level


def spearman_p(rho: float | None, n: int) -> float | None:
    """Two-sided p-value of a Spearman rho from n samples (t approximation, n - 2 degrees of freedom)."""
    if rho is None or n is None or n < 4:
        return None
    from scipy.stats import t as student_t

    if abs(rho) >= 1.0:
        return 0.0
    tt = rho * math.sqrt((n - 2) / (1.0 - rho * rho))
    return float(2.0 * student_t.sf(abs(tt), n - 2))


def histogram_svg(title: str, hist: Mapping, prefix: str = "hist") -> str:
    edges, counts = hist.get("edges") or [], hist.get("counts") or []
    if not counts:
        return ""
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(6.0, 2.4), layout="constrained")
        ax = fig.subplots()
        widths = [b - a for a, b in zip(edges[:-1], edges[1:])]
        colors = ["#c0392b" if b <= 0 else "#4a7fb0" for b in edges[1:]]
        ax.bar(edges[:-1], counts, width=widths, align="edge", color=colors, edgecolor="white", linewidth=0.3)
        if edges[0] <= 0 <= edges[-1]:
            ax.axvline(0.0, color="#b00", linewidth=1.0)
        ax.set_xlabel("normalised margin (negative = requirement violated)")
        ax.set_ylabel("samples")
        ax.set_title(title, loc="left")
        ax.grid(True, axis="y", linewidth=0.3)
        return inline_svg(fig, prefix)


def sensitivity_svg(title: str, rows: list[Mapping], prefix: str = "sens") -> str:
    """Bars of rho per parameter; bars not significant at ALPHA are drawn hollow and grey."""
    rows = [r for r in rows if r.get("rho") is not None]
    if not rows:
        return ""
    rows = rows[::-1]  # top driver drawn at the top
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(6.0, 0.32 * len(rows) + 1.0), layout="constrained")
        ax = fig.subplots()
        sig = [r.get("p") is not None and r["p"] < ALPHA for r in rows]
        colors = [("#c0392b" if r["rho"] < 0 else "#4a7fb0") if s else "#ffffff" for r, s in zip(rows, sig)]
        ax.barh([r["parameter"] for r in rows], [r["rho"] for r in rows], color=colors,
                edgecolor=["none" if s else "#888" for s in sig], linewidth=0.8)
        ax.axvline(0.0, color="#444", linewidth=0.6)
        ax.set_xlim(-1, 1)
        ax.set_xlabel("Spearman rho of the margin\n(negative: raising the parameter erodes the margin; hollow: p >= 0.05)")
        ax.set_title(title, loc="left")
        ax.grid(True, axis="x", linewidth=0.3)
        return inline_svg(fig, prefix)


def _fine(x) -> str:
    """A normalised margin with enough digits to tell samples apart (tolerances move it by 1e-4)."""
    return "—" if x is None else f"{x:+.5f}"


def _with_significance(st: Mapping) -> list[dict]:
    n = (st.get("samples") or 0) - (st.get("errors") or 0)
    return [{**s, "p": spearman_p(s.get("rho"), n)} for s in st.get("sensitivity") or []]


def _all_equal(st: Mapping) -> bool:
    """Every sample has the same margin (e.g. +1 everywhere): no sample is worse than another."""
    q = (st.get("margin") or {}).get("quantiles") or {}
    lo, hi = q.get("0"), q.get("1")
    return lo is not None and hi is not None and lo == hi


def _display_path(folder: Path | None) -> str:
    if folder is None:
        return "DIR"
    folder = Path(folder)
    try:
        rel = os.path.relpath(folder.resolve(), Path.cwd())
    except ValueError:
        return str(folder)
    return rel if not rel.startswith("..") else str(folder.resolve())


def render_campaign(results: Mapping, replays: Mapping[str, list[str]], folder: Path | None = None,
                    provenance: Mapping | None = None) -> str:
    stats = results["statistics"]["requirements"]
    sens = {rid: _with_significance(st) for rid, st in stats.items()}
    plots = {rid: {"hist": Markup(histogram_svg(f"{rid}: margin distribution", st["margin"]["histogram"], f"hist-{rid}")),
                   "sens": Markup(sensitivity_svg(f"{rid}: sensitivity", sens[rid], f"sens-{rid}"))}
             for rid, st in stats.items()}
    env = environment()
    env.filters["fine"] = _fine
    env.filters["pval"] = lambda p: "—" if p is None else "< 0.0001" if p < 1e-4 else f"{p:.2g}"
    prov = provenance or collect(config_names=[results["campaign"].get("config") or "full"],
                                 extra={"campaign spec fingerprint": results["campaign"].get("fingerprint", "")})
    return env.get_template("campaign.html.j2").render(
        results=results, c=results["campaign"], stats=stats, run=results["run"], plots=plots, replays=replays,
        sens=sens, alpha=ALPHA, flat={rid: _all_equal(st) for rid, st in stats.items()},
        folder=_display_path(folder), prov=prov)


def write_campaign_report(out: Path, results: Mapping, replays: Mapping[str, list[str]]) -> Path:
    path = Path(out) / "campaign.html"
    path.write_text(render_campaign(results, replays, Path(out)), encoding="utf-8")
    return path
