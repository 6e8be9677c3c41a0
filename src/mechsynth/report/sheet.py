"""The drawing sheet of a design: what the DXF and the SVG drawings both contain.

One neutral list of entities on named layers, laid out once, written by
:mod:`~mechsynth.report.cad` (DXF) and :mod:`~mechsynth.report.svg` (SVG):

* ``POSE_<NAME>``: the assembled linkage at each named pose (bars as lines,
  plates as closed polylines, joints as circles with their names);
* ``GROUND``: the ground link and a triangle under each ground pivot;
* ``CURVE``: the tracked point's traced curve(s);
* ``TARGETS``: each target a cross, a point and its number; ``GENERATED``;
* the parts sheet, below the assembly, each link at true scale in its own
  frame: ``PARTS`` (outlines: slot-shaped bars, rounded plates), ``HOLES``
  (pivot holes), ``NAMES`` (link names and their assembly layer),
  ``DIMENSIONS`` (centre distances between the pivots).

Entities: ``("line", layer, p, q)``, ``("arc", layer, c, r, start°, end°)``
(counter-clockwise), ``("circle", layer, c, r)``, ``("polyline", layer, pts,
closed)``, ``("text", layer, text, position, height)``, ``("point", layer, p)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..problems.report import DesignReport
from .bodies import Part, link_part

__all__ = ["Sheet", "workshop_sheet"]


@dataclass
class Sheet:
    """Entities on layers (see the module docstring), with the drawing's unit."""

    unit: str
    entities: list[tuple[Any, ...]] = field(default_factory=list)
    layers: list[str] = field(default_factory=list)
    parts: list[Part] = field(default_factory=list)
    part_layers: dict[str, int] | None = None

    def add(self, kind: str, layer: str, *args: Any) -> None:
        if layer not in self.layers:
            self.layers.append(layer)
        self.entities.append((kind, layer, *args))


def _pose_layer(name: str) -> str:
    import re

    return "POSE_" + (re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_").upper() or "X")


def workshop_sheet(report: Mapping[str, Any] | DesignReport, unit: str = "mm",
                   width: float | None = None, hole: float | None = None,
                   part_layers: dict[str, int] | None = None) -> Sheet:
    """Lay out the drawing of a design report (see the module docstring).

    Parameters
    ----------
    report : mapping or DesignReport
    unit : str
        Length unit of the report.
    width : float, optional
        Link width of the parts (default: 8 % of the mean pivot distance).
    hole : float, optional
        Pivot hole diameter (default: 40 % of the width).
    part_layers : dict, optional
        Assembly layer of each link (:func:`~mechsynth.report.bodies.assign_layers`),
        written beside its name.
    """
    rep = report if isinstance(report, DesignReport) else DesignReport.from_dict(report)
    sheet = Sheet(unit=unit, part_layers=part_layers)
    pts = [p for pose in rep.poses.values() for p in pose.joints.values()] + rep.targets
    xs = [p[0] for p in pts] or [0.0, 1.0]
    ys = [p[1] for p in pts] or [0.0, 1.0]
    extent = max(max(xs) - min(xs), max(ys) - min(ys), 1e-12)
    r = 0.01 * extent
    for i, (name, pose) in enumerate(rep.poses.items()):
        lay = _pose_layer(name)
        js = pose.joints
        for lname, members in pose.links.items():
            ring = [js[j] for j in members if j in js]
            if len(ring) < 2:
                continue
            target = "GROUND" if lname == "ground" else lay
            if len(ring) == 2:
                sheet.add("line", target, ring[0], ring[1])
            else:
                sheet.add("polyline", target, ring, True)
        for j in pose.ground:
            if j in js:
                x, y = js[j]
                sheet.add("polyline", "GROUND",
                          [(x, y), (x - 2 * r, y - 3 * r), (x + 2 * r, y - 3 * r)], True)
        for jname, p in js.items():
            sheet.add("circle", lay, p, r)
            if i == 0:
                sheet.add("text", lay, jname, (p[0] + 1.5 * r, p[1] + 1.5 * r), 2 * r)
    for cname, curve in rep.curves.items():
        if len(curve) >= 2 and not cname.startswith("flexion"):
            sheet.add("polyline", "CURVE", list(curve), False)
    for pp in rep.points:
        x, y = pp.target
        sheet.add("line", "TARGETS", (x - 2 * r, y), (x + 2 * r, y))
        sheet.add("line", "TARGETS", (x, y - 2 * r), (x, y + 2 * r))
        sheet.add("point", "TARGETS", (x, y))
        sheet.add("text", "TARGETS", str(pp.index), (x + 2 * r, y + 2 * r), 2 * r)
    for pp in rep.points:
        if pp.generated is not None:
            sheet.add("circle", "GENERATED", pp.generated, 0.5 * r)
            sheet.add("point", "GENERATED", pp.generated)
    _parts(sheet, rep, min(ys), min(xs), width, hole)
    return sheet


def _parts(sheet: Sheet, rep: DesignReport, y_top: float, x_left: float,
           width: float | None, hole: float | None) -> None:
    """The parts sheet: each non-ground link laid out below the assembly."""
    pose = next(iter(rep.poses.values()), None)
    if pose is None:
        return
    lengths = [math.dist(pose.joints[m[0]], pose.joints[m[1]])
               for n, m in pose.links.items()
               if n != "ground" and len(m) >= 2 and m[0] in pose.joints and m[1] in pose.joints]
    if not lengths:
        return
    w = width if width is not None else 0.08 * sum(lengths) / len(lengths)
    h = hole if hole is not None else 0.4 * w
    parts = [p for n, m in pose.links.items() if n != "ground"
             if (p := link_part(n, pose.joints, m, w, h)) is not None]
    sheet.parts = parts
    x = x_left
    y = y_top - 4.0 * w
    row_h = 0.0
    for part in parts:
        x0, y0, x1, y1 = part.extent()
        dx, dy = x - x0, y - y1
        for prim in part.outline:
            if prim[0] == "line":
                sheet.add("line", "PARTS", (prim[1][0] + dx, prim[1][1] + dy),
                          (prim[2][0] + dx, prim[2][1] + dy))
            else:
                _, c, rad, a0, a1 = prim
                sheet.add("arc", "PARTS", (c[0] + dx, c[1] + dy), rad, a0, a1)
        for jx, jy in part.joints.values():
            sheet.add("circle", "HOLES", (jx + dx, jy + dy), 0.5 * h)
        label = part.name
        if sheet.part_layers is not None and part.name in sheet.part_layers:
            label += f" (layer {sheet.part_layers[part.name]})"
        cx = sum(p[0] for p in part.joints.values()) / len(part.joints) + dx
        cy = sum(p[1] for p in part.joints.values()) / len(part.joints) + dy
        sheet.add("text", "NAMES", label, (cx, cy + 0.6 * w), 0.35 * w)
        for k, (a, b, d) in enumerate(part.dimensions):
            sheet.add("text", "DIMENSIONS", f"{a}-{b} = {d:.6g} {sheet.unit}",
                      (x0 + dx, y0 + dy - (k + 1) * 0.5 * w), 0.3 * w)
        row_h = max(row_h, (y1 - y0) + (len(part.dimensions) + 1) * 0.5 * w)
        x += (x1 - x0) + 1.5 * w
