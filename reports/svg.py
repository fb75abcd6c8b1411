"""Matplotlib figures as inline SVG that can sit many to a page.

Matplotlib names every group of every figure the same way (``figure_1``, ``axes_1``, ``patch_1``
...), so two inline figures on one page repeat ids and the page is invalid HTML. ``inline_svg``
drops the ids nothing refers to and prefixes the others (clip paths, markers) with a per-figure
prefix, rewriting every ``url(#...)`` and ``href="#..."`` reference to match.
"""
from __future__ import annotations

import io
import re

from matplotlib.figure import Figure

_ID = re.compile(r'\sid="([^"]+)"')
_URL = re.compile(r'url\(#([^)]+)\)')
_HREF = re.compile(r'((?:xlink:)?href)="#([^"]+)"')

RC = {"svg.hashsalt": "thsa-verify", "svg.fonttype": "none", "font.size": 8, "path.simplify": True,
      "legend.fontsize": 7, "axes.titlesize": 8, "axes.labelsize": 8}


def prefix_ids(svg: str, prefix: str) -> str:
    """Ids referenced inside the SVG get ``prefix-``; unreferenced ids are removed."""
    referenced = set(_URL.findall(svg)) | {m[1] for m in _HREF.findall(svg)}

    def rename_id(m: re.Match) -> str:
        return f' id="{prefix}-{m.group(1)}"' if m.group(1) in referenced else ""

    svg = _ID.sub(rename_id, svg)
    svg = _URL.sub(lambda m: f"url(#{prefix}-{m.group(1)})", svg)
    return _HREF.sub(lambda m: f'{m.group(1)}="#{prefix}-{m.group(2)}"', svg)


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "-", text).strip("-") or "x"


def inline_svg(fig: Figure, prefix: str) -> str:
    """The figure as an ``<svg>`` element (no XML prolog, no date), ids unique under ``prefix``."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    svg = buf.getvalue()
    return prefix_ids(svg[svg.index("<svg"):], slug(prefix))
