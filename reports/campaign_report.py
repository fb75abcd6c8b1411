"""Render a campaign's results as ``DIR/campaign.html``: one self-contained page (inline SVG).

Per requirement: failures / samples with the Clopper-Pearson bounds and the statistical verdict,
the histogram of the normalised margin (violation left of the red line at 0), the sensitivity bars
(Spearman rank correlation of the margin with each parameter, top drivers first) and the worst
samples with a link to their replayable case file.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from markupsafe import Markup  # noqa: E402

from thsa_verify.reports.render import environment  # noqa: E402

RC = {"svg.hashsalt": "thsa-campaign", "svg.fonttype": "none", "font.size": 8, "path.simplify": True}


def _svg(fig: Figure) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    svg = buf.getvalue()
    return svg[svg.index("<svg"):]


def histogram_svg(title: str, hist: Mapping) -> str:
    edges, counts = hist.get("edges") or [], hist.get("counts") or []
    if not counts:
        return ""
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(5.0, 2.2))
        ax = fig.subplots()
        widths = [b - a for a, b in zip(edges[:-1], edges[1:])]
        colors = ["#c0392b" if b <= 0 else "#4a7fb0" for b in edges[1:]]
        ax.bar(edges[:-1], counts, width=widths, align="edge", color=colors, edgecolor="white", linewidth=0.3)
        if edges[0] <= 0 <= edges[-1]:
            ax.axvline(0.0, color="#b00", linewidth=1.0)
        ax.set_xlabel("normalised margin (negative = requirement violated)")
        ax.set_ylabel("samples")
        ax.set_title(title, loc="left", fontsize=8)
        ax.grid(True, axis="y", linewidth=0.3)
        fig.tight_layout()
        return _svg(fig)


def sensitivity_svg(title: str, rows: list[Mapping]) -> str:
    rows = [r for r in rows if r.get("rho") is not None]
    if not rows:
        return ""
    rows = rows[::-1]  # top driver drawn at the top
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(5.0, 0.35 * len(rows) + 0.8))
        ax = fig.subplots()
        ax.barh([r["parameter"] for r in rows], [r["rho"] for r in rows],
                color=["#c0392b" if r["rho"] < 0 else "#4a7fb0" for r in rows])
        ax.axvline(0.0, color="#444", linewidth=0.6)
        ax.set_xlim(-1, 1)
        ax.set_xlabel("Spearman rho of the margin (negative: raising the parameter erodes the margin)")
        ax.set_title(title, loc="left", fontsize=8)
        ax.grid(True, axis="x", linewidth=0.3)
        fig.tight_layout()
        return _svg(fig)


def _fine(x) -> str:
    """A normalised margin with enough digits to tell samples apart (tolerances move it by 1e-4)."""
    return "—" if x is None else f"{x:+.5f}"


def render_campaign(results: Mapping, replays: Mapping[str, list[str]]) -> str:
    stats = results["statistics"]["requirements"]
    plots = {rid: {"hist": Markup(histogram_svg(f"{rid}: margin distribution", st["margin"]["histogram"])),
                   "sens": Markup(sensitivity_svg(f"{rid}: sensitivity", st["sensitivity"]))}
             for rid, st in stats.items()}
    env = environment()
    env.filters["fine"] = _fine
    return env.get_template("campaign.html.j2").render(
        results=results, c=results["campaign"], stats=stats, run=results["run"], plots=plots, replays=replays)


def write_campaign_report(out: Path, results: Mapping, replays: Mapping[str, list[str]]) -> Path:
    path = Path(out) / "campaign.html"
    path.write_text(render_campaign(results, replays), encoding="utf-8")
    return path
