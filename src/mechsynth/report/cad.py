"""CAD export of a design: the mechanism's links and joints as a DXF drawing.

Drawn from a problem's ``describe()`` report (its named ``poses``): each pose
gets its own layer with one LINE per link, a CIRCLE per joint, closed
polylines for the ternary links and the joint names as TEXT; the targets and
generated points get layers of their own.  Units are the problem's length unit
(``$INSUNITS`` is set to millimetres or metres).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Any

import ezdxf

__all__ = ["write_dxf"]

_INSUNITS = {"mm": 4, "m": 6}


def _layer_name(name: str) -> str:
    return "POSE_" + (re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_").upper() or "X")


def write_dxf(report: Mapping[str, Any], path: str | os.PathLike[str], unit: str = "mm",
              joint_radius: float | None = None) -> list[str]:
    """Write the poses and points of a ``describe()`` report to a DXF file.

    Parameters
    ----------
    report : mapping
        A problem's ``describe()`` output (or a result.json's ``report``).
    path : path-like
        Output file (``.dxf``).
    unit : {"mm", "m"}
        Length unit of the report.
    joint_radius : float, optional
        Radius of the joint circles; default 1 % of the drawing's extent.

    Returns
    -------
    list of str
        The layers written.
    """
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _INSUNITS.get(unit, 0)
    msp = doc.modelspace()
    poses = report.get("poses", {}) or {}
    pts = [p for pose in poses.values() for p in (pose.get("joints") or {}).values()
           if p is not None and None not in p]
    xs = [p[0] for p in pts] or [0.0, 1.0]
    ys = [p[1] for p in pts] or [0.0, 1.0]
    extent = max(max(xs) - min(xs), max(ys) - min(ys), 1e-12)
    r = joint_radius if joint_radius is not None else 0.01 * extent
    layers: list[str] = []
    for i, (name, pose) in enumerate(poses.items()):
        layer = _layer_name(name)
        doc.layers.add(layer, color=1 + i % 6)
        layers.append(layer)
        joints = {k: v for k, v in (pose.get("joints") or {}).items()
                  if v is not None and None not in v}
        for a, b in pose.get("links", []) or []:
            if a in joints and b in joints:
                msp.add_line(tuple(joints[a]), tuple(joints[b]), dxfattribs={"layer": layer})
        for tri in pose.get("ternary", []) or []:
            if all(j in joints for j in tri):
                msp.add_lwpolyline([tuple(joints[j]) for j in tri], close=True,
                                   dxfattribs={"layer": layer})
        for jname, p in joints.items():
            msp.add_circle(tuple(p), r, dxfattribs={"layer": layer})
            msp.add_text(jname, height=2 * r, dxfattribs={"layer": layer}).set_placement(
                (p[0] + 1.5 * r, p[1] + 1.5 * r))
    points = report.get("points", {}) or {}
    for key, layer in (("targets", "TARGETS"), ("generated", "GENERATED")):
        xy = [p for p in points.get(key) or [] if p is not None and None not in p]
        if xy:
            doc.layers.add(layer, color=7)
            layers.append(layer)
            for p in xy:
                msp.add_point(tuple(p), dxfattribs={"layer": layer})
    doc.saveas(os.fspath(path))
    return layers
