"""CAD export of a design: the mechanism's links and joints as a DXF drawing.

Drawn from the typed design report (its named ``poses``): each pose gets its
own layer with one LINE per bar, a closed polyline per plate, a CIRCLE per
joint and the joint names as TEXT; the ground link and pivots, the targets
(crosses with their numbers) and the generated points get layers of their own.
Units are the problem's length unit (``$INSUNITS`` is set to millimetres or
metres).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Any

import ezdxf

from ..problems.report import DesignReport

__all__ = ["write_dxf"]

_INSUNITS = {"mm": 4, "m": 6}


def _layer_name(name: str) -> str:
    return "POSE_" + (re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_").upper() or "X")


def write_dxf(report: Mapping[str, Any] | DesignReport, path: str | os.PathLike[str],
              unit: str = "mm", joint_radius: float | None = None) -> list[str]:
    """Write the poses and points of a design report to a DXF file.

    Parameters
    ----------
    report : mapping or DesignReport
        A problem's report (or a result.json's ``report``).
    path : path-like
        Output file (``.dxf``).
    unit : {"mm", "m"}
        Length unit of the report.
    joint_radius : float, optional
        Radius of the joint circles; default 1 % of the drawing's extent.

    Returns
    -------
    list of str
        The layers written: one per pose (bars as LINEs, plates as closed
        polylines, joints as CIRCLEs with their names), ``GROUND`` (the ground
        link and a triangle under each ground pivot), ``TARGETS`` (each target a
        cross, a point entity and its number: a bare POINT is invisible in most
        viewers) and ``GENERATED``.
    """
    rep = report if isinstance(report, DesignReport) else DesignReport.from_dict(report)
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _INSUNITS.get(unit, 0)
    msp = doc.modelspace()
    pts = [p for pose in rep.poses.values() for p in pose.joints.values()]
    pts += rep.targets
    xs = [p[0] for p in pts] or [0.0, 1.0]
    ys = [p[1] for p in pts] or [0.0, 1.0]
    extent = max(max(xs) - min(xs), max(ys) - min(ys), 1e-12)
    r = joint_radius if joint_radius is not None else 0.01 * extent
    layers: list[str] = []

    def layer(name: str, colour: int) -> str:
        if name not in layers:
            doc.layers.add(name, color=colour)
            layers.append(name)
        return name

    for i, (name, pose) in enumerate(rep.poses.items()):
        lay = layer(_layer_name(name), 1 + i % 6)
        js = pose.joints
        for lname, members in pose.links.items():
            ring = [js[j] for j in members if j in js]
            if len(ring) < 2:
                continue
            target = layer("GROUND", 8) if lname == "ground" else lay
            if len(ring) == 2:
                msp.add_line(ring[0], ring[1], dxfattribs={"layer": target})
            else:
                msp.add_lwpolyline(ring, close=True, dxfattribs={"layer": target})
        for j in pose.ground:
            if j in js:
                x, y = js[j]
                msp.add_lwpolyline([(x, y), (x - 2 * r, y - 3 * r), (x + 2 * r, y - 3 * r)],
                                   close=True, dxfattribs={"layer": layer("GROUND", 8)})
        for jname, p in js.items():
            msp.add_circle(p, r, dxfattribs={"layer": lay})
            msp.add_text(jname, height=2 * r, dxfattribs={"layer": lay}).set_placement(
                (p[0] + 1.5 * r, p[1] + 1.5 * r))
    if rep.points:
        lay = layer("TARGETS", 1)
        for pp in rep.points:
            x, y = pp.target
            msp.add_line((x - 2 * r, y), (x + 2 * r, y), dxfattribs={"layer": lay})
            msp.add_line((x, y - 2 * r), (x, y + 2 * r), dxfattribs={"layer": lay})
            msp.add_point((x, y), dxfattribs={"layer": lay})
            msp.add_text(str(pp.index), height=2 * r, dxfattribs={"layer": lay}).set_placement(
                (x + 2 * r, y + 2 * r))
        gen = [pp.generated for pp in rep.points if pp.generated is not None]
        if gen:
            lay = layer("GENERATED", 7)
            for p in gen:
                msp.add_circle(p, 0.5 * r, dxfattribs={"layer": lay})
                msp.add_point(p, dxfattribs={"layer": lay})
    doc.saveas(os.fspath(path))
    return layers
