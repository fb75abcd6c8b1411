"""Render a measured-data diagnosis as one self-contained HTML page (jinja2, autoescaped, inline SVG).

Takes plain data (the ``--json`` mapping, the time series and the discrepancy figures), so the
reports package does not depend on the diagnosis code.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import matplotlib
import numpy as np

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from jinja2 import Environment, FileSystemLoader, StrictUndefined  # noqa: E402
from markupsafe import Markup  # noqa: E402

from thsa_verify.reports.provenance import collect  # noqa: E402
from thsa_verify.reports.svg import inline_svg  # noqa: E402

TEMPLATES = Path(__file__).resolve().parent / "templates"
MAX_POINTS = 3000
CHANNELS = (("trim_speed_mm_s", "Trim speed", "mm/s"), ("motor_current_A", "Motor current", "A"))
STYLE = {"svg.hashsalt": "thsa-verify-diagnosis", "svg.fonttype": "none", "font.size": 8, "path.simplify": True}


def _svg(fig: Figure, name: str) -> Markup:
    """The figure as inline SVG whose ids are unique on the page (prefixed ``diag-NAME``)."""
    return Markup(inline_svg(fig, f"diag-{name}"))  # produced by matplotlib from numbers only


def _stride(n: int) -> int:
    return max(1, int(math.ceil(n / MAX_POINTS)))


def overlay_svg(series: Mapping[str, Any]) -> Markup:
    t = np.asarray(series["t"])
    k = _stride(t.size)
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(7.2, 6.4))
        axes = fig.subplots(3, 1, sharex=True)
        for ax, (ch, title, unit) in zip(axes, CHANNELS):
            ax.plot(t[::k], np.asarray(series["measured"][ch])[::k], color="#444", linewidth=0.7, label="measured")
            ax.plot(t[::k], np.asarray(series["baseline"][ch])[::k], color="#d62728", linewidth=0.9, label="base model")
            ax.plot(t[::k], np.asarray(series["extended"][ch])[::k], color="#1f77b4", linewidth=0.9,
                    linestyle="--", label="extended model")
            ax.set_title(title, loc="left", fontsize=8)
            ax.set_ylabel(unit)
            ax.grid(True, linewidth=0.3)
            ax.legend(loc="upper right", fontsize=6, frameon=False)
        ax = axes[2]
        ax.plot(t[::k], np.asarray(series["measured"]["speed_cmd_mm_s"])[::k], color="#2ca02c", linewidth=0.9,
                label="speed command (mm/s)")
        ax2 = ax.twinx()
        ax2.plot(t[::k], np.asarray(series["measured"]["load_force_N"])[::k] * 1e-3, color="#9467bd", linewidth=0.9,
                 label="load (kN)")
        ax.set_title("Replayed inputs", loc="left", fontsize=8)
        ax.set_ylabel("mm/s")
        ax2.set_ylabel("kN")
        ax.grid(True, linewidth=0.3)
        ax.set_xlabel("time (s)")
        fig.tight_layout()
        return _svg(fig, "overlay")


def residual_svg(series: Mapping[str, Any]) -> Markup:
    t = np.asarray(series["t"])
    k = _stride(t.size)
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(7.2, 4.2))
        axes = fig.subplots(2, 1, sharex=True)
        for ax, (ch, title, unit) in zip(axes, CHANNELS):
            m = np.asarray(series["measured"][ch])
            ax.plot(t[::k], (m - np.asarray(series["baseline"][ch]))[::k], color="#d62728", linewidth=0.7,
                    label="measured - base model")
            ax.plot(t[::k], (m - np.asarray(series["extended"][ch]))[::k], color="#1f77b4", linewidth=0.7,
                    label="measured - extended model")
            ax.set_title(f"{title} residual", loc="left", fontsize=8)
            ax.set_ylabel(unit)
            ax.grid(True, linewidth=0.3)
            ax.legend(loc="upper right", fontsize=6, frameon=False)
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        return _svg(fig, "residual")


def signature_svg(before: Mapping[str, Mapping], after: Mapping[str, Mapping]) -> Markup:
    """Residual energy enrichment per window class (share of energy / share of time), base vs extended."""
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(7.2, 2.8))
        axes = fig.subplots(1, len(before), squeeze=False)[0]
        for ax, ch in zip(axes, before):
            names = list(before[ch])
            x = np.arange(len(names))
            b = [before[ch][n]["enrichment"] or 0.0 for n in names]
            a = [after[ch][n]["enrichment"] or 0.0 for n in names]
            ax.bar(x - 0.2, b, width=0.4, color="#d62728", label="base model")
            ax.bar(x + 0.2, a, width=0.4, color="#1f77b4", label="extended")
            ax.axhline(1.0, color="#555", linewidth=0.6, linestyle=":")
            ax.set_xticks(x)
            ax.set_xticklabels([n.replace("_", " ") for n in names], rotation=30, ha="right", fontsize=6)
            ax.set_title(f"{ch}: residual energy enrichment", loc="left", fontsize=8)
            ax.legend(fontsize=6, frameon=False)
        fig.tight_layout()
        return _svg(fig, "signature")


def acf_svg(white: Mapping[str, Mapping], white_ext: Mapping[str, Mapping]) -> Markup:
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(7.2, 2.4))
        axes = fig.subplots(1, len(white), squeeze=False)[0]
        for ax, ch in zip(axes, white):
            w, we = white[ch], white_ext[ch]
            ax.plot(w["lags_s"], w["acf"], color="#d62728", linewidth=0.9, label="base model")
            ax.plot(we["lags_s"], we["acf"], color="#1f77b4", linewidth=0.9, label="extended")
            for s in (1, -1):
                ax.axhline(s * w["bound_99"], color="#555", linewidth=0.6, linestyle=":")
            ax.set_title(f"{ch}: residual autocorrelation", loc="left", fontsize=8)
            ax.set_xlabel("lag (s)")
            ax.grid(True, linewidth=0.3)
            ax.legend(fontsize=6, frameon=False)
        fig.tight_layout()
        return _svg(fig, "acf")


def _num(x: Any, nd: int = 4) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        if isinstance(x, float) and not math.isfinite(x):
            return "—"
        return f"{x:.{nd}g}"
    return str(x)


def environment() -> Environment:
    env = Environment(loader=FileSystemLoader(str(TEMPLATES)), autoescape=True, undefined=StrictUndefined,
                      trim_blocks=True, lstrip_blocks=True)
    env.filters["num"] = _num
    return env


def render_diagnosis(result: Mapping[str, Any], series: Mapping[str, Any], discrepancy: Mapping[str, Any],
                     meta: Mapping[str, Any]) -> str:
    plots = {
        "overlay": overlay_svg(series),
        "residual": residual_svg(series),
        "signature": signature_svg(discrepancy["signature"], discrepancy["signature_extended"]),
        "acf": acf_svg(discrepancy["whiteness"], discrepancy["whiteness_extended"]),
    }
    index_keys: Sequence[str] = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
    return environment().get_template("diagnosis.html.j2").render(
        result=result, discrepancy=discrepancy, meta=meta, plots=plots, index_keys=index_keys,
        prov=collect(config_names=[str(meta.get("base") or "")] if meta.get("base") else (),
                     extra={"measured data": str(meta.get("data", ""))}))


def write_diagnosis(path: Path, result, series, discrepancy, meta) -> None:
    Path(path).write_text(render_diagnosis(result, series, discrepancy, meta))
