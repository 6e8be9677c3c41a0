"""CAD export of a design as DXF: the assembly, the ground, the curve, the targets and the parts.

Writes the :mod:`~mechsynth.report.sheet` of a design report with ezdxf: one
layer per pose (bars as LINEs, plates as closed polylines, joints as CIRCLEs
with their names), ``GROUND``, ``CURVE``, ``TARGETS`` (each a cross, a POINT
and its number: a bare POINT is invisible in most viewers), ``GENERATED``, and
the parts sheet a workshop cuts from: ``PARTS`` (outlines of slot-shaped bars
and rounded plates at true scale), ``HOLES``, ``NAMES``, ``DIMENSIONS``.
Units are the problem's length unit (``$INSUNITS`` set to millimetres or metres).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import ezdxf

from ..problems.report import DesignReport
from .sheet import Sheet, workshop_sheet

__all__ = ["write_dxf"]

_INSUNITS = {"mm": 4, "m": 6}
_COLOURS = {"GROUND": 8, "CURVE": 3, "TARGETS": 1, "GENERATED": 7, "PARTS": 5, "HOLES": 6,
            "NAMES": 7, "DIMENSIONS": 2}


def write_dxf(report: Mapping[str, Any] | DesignReport | Sheet, path: str | os.PathLike[str],
              unit: str = "mm", width: float | None = None, hole: float | None = None,
              part_layers: dict[str, int] | None = None) -> list[str]:
    """Write a design's drawing to a DXF file.

    Parameters
    ----------
    report : mapping, DesignReport or Sheet
        A problem's report (or a result.json's ``report``), or a laid-out sheet.
    path : path-like
        Output file (``.dxf``).
    unit : {"mm", "m"}
        Length unit of the report.
    width, hole : float, optional
        Link width and pivot hole diameter of the parts
        (:func:`~mechsynth.report.sheet.workshop_sheet`).
    part_layers : dict, optional
        Assembly layer of each link, written beside its name.

    Returns
    -------
    list of str
        The layers written.
    """
    sheet = report if isinstance(report, Sheet) else workshop_sheet(
        report, unit, width=width, hole=hole, part_layers=part_layers)
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _INSUNITS.get(sheet.unit, 0)
    msp = doc.modelspace()
    for i, layer in enumerate(sheet.layers):
        doc.layers.add(layer, color=_COLOURS.get(layer, 1 + i % 6))
    for kind, layer, *a in sheet.entities:
        att = {"layer": layer}
        if kind == "line":
            msp.add_line(a[0], a[1], dxfattribs=att)
        elif kind == "arc":
            msp.add_arc(a[0], a[1], a[2], a[3], dxfattribs=att)
        elif kind == "circle":
            msp.add_circle(a[0], a[1], dxfattribs=att)
        elif kind == "polyline":
            msp.add_lwpolyline(a[0], close=a[1], dxfattribs=att)
        elif kind == "text":
            msp.add_text(a[0], height=a[2], dxfattribs=att).set_placement(a[1])
        elif kind == "point":
            msp.add_point(a[0], dxfattribs=att)
    doc.saveas(os.fspath(path))
    return list(sheet.layers)
