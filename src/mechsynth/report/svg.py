"""SVG export of a design's drawing: the same sheet as the DXF, one ``<g>`` per layer.

Coordinates are the model's own (the report's length unit; y up through one
flipping transform), so the geometry read back from the file is the drawing's.
Lines are ``<line>``, arcs ``<path d="M … A …">``, circles ``<circle>``,
polylines ``<polyline>``/``<polygon>``, texts ``<text>`` (written upright).
"""

from __future__ import annotations

import html
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..problems.report import DesignReport
from .sheet import Sheet, workshop_sheet

__all__ = ["write_svg"]

_STROKE = {"GROUND": "#777", "CURVE": "#393", "TARGETS": "#c22", "GENERATED": "#222",
           "PARTS": "#225", "HOLES": "#a3a", "NAMES": "#000", "DIMENSIONS": "#850"}


def _num(v: float) -> str:
    return f"{v:.15g}"


def write_svg(report: Mapping[str, Any] | DesignReport | Sheet, path: str | os.PathLike[str],
              unit: str = "mm", width: float | None = None, hole: float | None = None,
              part_layers: dict[str, int] | None = None) -> list[str]:
    """Write a design's drawing to an SVG file (the layers of :func:`write_dxf`).

    Returns
    -------
    list of str
        The layers written (one ``<g id=...>`` each).
    """
    sheet = report if isinstance(report, Sheet) else workshop_sheet(
        report, unit, width=width, hole=hole, part_layers=part_layers)
    xs: list[float] = []
    ys: list[float] = []
    for kind, _, *a in sheet.entities:
        pts = a[0] if kind == "polyline" else [a[0], a[1]] if kind == "line" else [a[0]] \
            if kind in ("circle", "arc", "point") else [a[1]]
        for p in pts:
            xs.append(p[0])
            ys.append(p[1])
    x0, x1 = min(xs, default=0.0), max(xs, default=1.0)
    y0, y1 = min(ys, default=0.0), max(ys, default=1.0)
    pad = 0.05 * max(x1 - x0, y1 - y0, 1e-12)
    lw = 0.002 * max(x1 - x0, y1 - y0, 1e-12)
    groups: dict[str, list[str]] = {layer: [] for layer in sheet.layers}
    for kind, layer, *a in sheet.entities:
        g = groups[layer]
        if kind == "line":
            (px, py), (qx, qy) = a
            g.append(f'<line x1="{_num(px)}" y1="{_num(py)}" x2="{_num(qx)}" y2="{_num(qy)}"/>')
        elif kind == "arc":
            (cx, cy), r, a0, a1 = a
            sx, sy = cx + r * math.cos(math.radians(a0)), cy + r * math.sin(math.radians(a0))
            ex, ey = cx + r * math.cos(math.radians(a1)), cy + r * math.sin(math.radians(a1))
            large = 1 if (a1 - a0) % 360.0 > 180.0 else 0
            if abs(a1 - a0) >= 360.0 - 1e-9:
                g.append(f'<circle cx="{_num(cx)}" cy="{_num(cy)}" r="{_num(r)}"/>')
            else:
                g.append(f'<path d="M {_num(sx)} {_num(sy)} A {_num(r)} {_num(r)} 0 {large} 1 '
                         f'{_num(ex)} {_num(ey)}" data-centre="{_num(cx)},{_num(cy)}"/>')
        elif kind == "circle":
            (cx, cy), r = a
            g.append(f'<circle cx="{_num(cx)}" cy="{_num(cy)}" r="{_num(r)}"/>')
        elif kind == "polyline":
            pts = " ".join(f"{_num(p[0])},{_num(p[1])}" for p in a[0])
            g.append(f'<{"polygon" if a[1] else "polyline"} points="{pts}"/>')
        elif kind == "text":
            text, (tx, ty), h = a
            g.append(f'<text x="{_num(tx)}" y="{_num(-ty)}" font-size="{_num(h)}" '
                     f'transform="scale(1,-1)" stroke="none" fill="currentColor">'
                     f"{html.escape(text)}</text>")
        elif kind == "point":
            (px, py), = a
            g.append(f'<circle cx="{_num(px)}" cy="{_num(py)}" r="{_num(lw)}" class="point"/>')
    body = "\n".join(
        f'<g id="{layer}" stroke="{_STROKE.get(layer, "#248")}" fill="none" '
        f'stroke-width="{_num(lw)}" color="{_STROKE.get(layer, "#248")}">\n'
        + "\n".join(items) + "\n</g>" for layer, items in groups.items())
    vb = f"{_num(x0 - pad)} {_num(-(y1 + pad))} {_num(x1 - x0 + 2 * pad)} {_num(y1 - y0 + 2 * pad)}"
    mm = 1000.0 if sheet.unit == "m" else 1.0  # true scale, in a unit SVG knows
    text = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{vb}" '
            f'width="{_num(mm * (x1 - x0 + 2 * pad))}mm" '
            f'height="{_num(mm * (y1 - y0 + 2 * pad))}mm">\n'
            f'<g transform="scale(1,-1)">\n{body}\n</g>\n</svg>\n')
    Path(path).write_text(text, encoding="utf-8")
    return list(sheet.layers)
