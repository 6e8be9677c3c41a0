"""Workshop drawings: parts at true scale, pivot holes, dimensions, collision-free layers;
the DXF re-read with ezdxf and the SVG re-parsed give back the sheet's geometry (issue 14)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.report.bodies import assign_layers, bodies_overlap, link_part
from mechsynth.report.cad import write_dxf
from mechsynth.report.sheet import workshop_sheet
from mechsynth.report.svg import write_svg

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def six_bar_result(tmp_path_factory):
    d = tmp_path_factory.mktemp("ws")
    t = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    (d / "t.csv").write_text("".join(f"{math.cos(a):.6f},{0.5 * math.sin(2 * a):.6f}\n"
                                     for a in t))
    assert main(["run", "path", "--targets", str(d / "t.csv"), "--linkage", "stephenson3",
                 "--max-evals", "3000", "--out", str(d / "r"), "-q", "--no-plot"]) == 0
    return d / "r" / "result.json"


def test_a_bar_is_a_slot_and_a_plate_a_rounded_hull():
    bar = link_part("bar", {"A": (1.0, 1.0), "B": (4.0, 5.0)}, ["A", "B"], width=1.0, hole=0.4)
    assert bar.joints["A"] == (0.0, 0.0)
    assert bar.joints["B"] == pytest.approx((5.0, 0.0))
    kinds = [p[0] for p in bar.outline]
    assert kinds == ["line", "arc", "line", "arc"]
    (_, p, q), (_, _c, r, a0, a1) = bar.outline[0], bar.outline[1]
    assert p == pytest.approx((0.0, -0.5)) and q == pytest.approx((5.0, -0.5))
    assert r == 0.5 and a1 - a0 == pytest.approx(180.0)
    plate = link_part("plate", {"A": (0, 0), "B": (3, 0), "C": (1, 2), "D": (1, 0.5)},
                      ["A", "B", "C", "D"], width=0.5, hole=0.2)
    assert [p[0] for p in plate.outline].count("arc") == 3  # D is inside the hull
    assert {(a, b) for a, b, _ in plate.dimensions} >= {("A", "B"), ("B", "C"), ("A", "C")}


def test_layers_keep_crossing_links_apart():
    frames = []
    for a in np.linspace(0, 2 * np.pi, 36, endpoint=False):
        frames.append({"joints": {"O": (0.0, 0.0), "P": (2 * math.cos(a), 2 * math.sin(a)),
                                  "Q1": (1.0, -3.0), "Q2": (1.0, 3.0),
                                  "R1": (5.0, 5.0), "R2": (6.0, 5.0)}})
    links = {"ground": ["O"], "crank": ["O", "P"], "wall": ["Q1", "Q2"], "far": ["R1", "R2"]}
    assert bodies_overlap(frames, links["crank"], links["wall"], 0.2)
    assert not bodies_overlap(frames, links["crank"], links["far"], 0.2)
    layers, conflicts = assign_layers(frames, links, 0.2)
    assert layers is not None and "ground" not in layers
    assert layers["crank"] != layers["wall"]
    assert ("crank", "wall", "collision") in conflicts
    none, _ = assign_layers(frames, links, 0.2, max_layers=1)
    assert none is None


def test_dxf_and_svg_give_back_the_sheet(six_bar_result, tmp_path):
    data = json.loads(six_bar_result.read_text())
    sheet = workshop_sheet(data["report"], data["length_unit"], width=0.1, hole=0.04)
    assert {p.name for p in sheet.parts} == {"crank", "coupler", "rocker", "EG", "FG"}
    write_dxf(sheet, tmp_path / "d.dxf")
    write_svg(sheet, tmp_path / "d.svg")
    msp = ezdxf.readfile(tmp_path / "d.dxf").modelspace()
    root = ET.parse(tmp_path / "d.svg").getroot()
    groups = {g.get("id"): g for g in root.iter(f"{SVG}g") if g.get("id")}
    for layer in ("PARTS", "HOLES", "NAMES", "DIMENSIONS", "TARGETS", "GROUND", "CURVE"):
        assert layer in groups and layer in sheet.layers
    want_lines = sorted((round(a[0][0], 9), round(a[0][1], 9), round(a[1][0], 9),
                         round(a[1][1], 9)) for k, lay, *a in sheet.entities
                        if k == "line" and lay == "PARTS")
    dxf_lines = sorted((round(e.dxf.start[0], 9), round(e.dxf.start[1], 9),
                        round(e.dxf.end[0], 9), round(e.dxf.end[1], 9))
                       for e in msp.query("LINE[layer=='PARTS']"))
    svg_lines = sorted(tuple(round(float(e.get(k)), 9) for k in ("x1", "y1", "x2", "y2"))
                       for e in groups["PARTS"].iter(f"{SVG}line"))
    assert dxf_lines == want_lines
    assert svg_lines == want_lines
    holes = sorted((round(a[0][0], 9), round(a[0][1], 9), round(a[1], 9))
                   for k, lay, *a in sheet.entities if k == "circle" and lay == "HOLES")
    assert holes and all(h[2] == pytest.approx(0.02) for h in holes)
    dxf_holes = sorted((round(e.dxf.center[0], 9), round(e.dxf.center[1], 9),
                        round(e.dxf.radius, 9)) for e in msp.query("CIRCLE[layer=='HOLES']"))
    svg_holes = sorted((round(float(e.get("cx")), 9), round(float(e.get("cy")), 9),
                        round(float(e.get("r")), 9)) for e in groups["HOLES"].iter(f"{SVG}circle"))
    assert dxf_holes == holes == svg_holes
    arcs = [a for k, lay, *a in sheet.entities if k == "arc" and lay == "PARTS"]
    dxf_arcs = msp.query("ARC[layer=='PARTS']")
    assert len(dxf_arcs) == len(arcs)
    for e, (c, r, a0, _a1) in zip(dxf_arcs, arcs, strict=True):
        assert (e.dxf.center[0], e.dxf.center[1], e.dxf.radius) == pytest.approx((*c, r))
        assert e.dxf.start_angle % 360 == pytest.approx(a0 % 360, abs=1e-9)
    texts = {e.dxf.text for e in msp.query("TEXT[layer=='DIMENSIONS']")}
    crank = next(p for p in sheet.parts if p.name == "crank")
    r2 = data["design"]["r2"]
    assert crank.dimensions[0][2] == pytest.approx(r2, rel=1e-9)
    assert any(t.startswith("A-B = ") for t in texts)


def test_export_cli_writes_both_and_the_layers(six_bar_result, tmp_path, capsys):
    rc = main(["export", str(six_bar_result), "--dxf", str(tmp_path / "a.dxf"), "--svg",
               str(tmp_path / "a.svg"), "--link-width", "0.08"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "layer(s), no two links on one collide" in out
    names = {e.dxf.text for e in ezdxf.readfile(tmp_path / "a.dxf").modelspace()
             .query("TEXT[layer=='NAMES']")}
    assert any("(layer " in n for n in names)
    assert main(["export", str(six_bar_result)]) == 2
    assert "--dxf FILE and/or --svg FILE" in capsys.readouterr().err
