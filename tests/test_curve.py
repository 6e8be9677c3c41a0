"""Whole-curve matching (issue 11): a shape up to position, orientation and size."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.cli import main
from mechsynth.errors import UserError
from mechsynth.kinematics.library import load_linkage
from mechsynth.problemfile import example_text, parse_problem_text
from mechsynth.problems.curve import CurveProblem, resample_curve
from mechsynth.problems.path import PathProblem
from mechsynth.run import run

FOURBAR = load_linkage("fourbar").compile()
A, B = 2.5 * np.exp(0.8j), 3.0 - 2.0j  # the drawing: the curve turned, scaled and moved


def _drawn(n: int = 200) -> np.ndarray:
    q = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    z = FOURBAR(FOURBAR.default_design()[None, :], q).point("P")[0]
    return A * z + B


def test_resampling_by_arc_length():
    sq = np.array([0, 1, 1 + 1j, 1j])  # a unit square
    c = resample_curve(sq, 8, closed=True)
    np.testing.assert_allclose(c, [0, 0.5, 1, 1 + 0.5j, 1 + 1j, 0.5 + 1j, 1j, 0.5j], atol=1e-15)
    o = resample_curve(sq, 4, closed=False)  # three sides, 3 units long
    np.testing.assert_allclose(o, [0, 1, 1 + 1j, 1j], atol=1e-15)
    with pytest.raises(ValueError, match="no length"):
        resample_curve([1 + 1j, 1 + 1j], 5, closed=False)


def test_shape_objective_is_invariant_under_a_similarity():
    z = _drawn(16)
    for match, a in (("shape", 0.3 * np.exp(2j)), ("shape+scale", np.exp(-1j))):
        p = PathProblem(np.c_[z.real, z.imag], closed=True, match=match)
        w = a * z + (5 - 1j)
        q = PathProblem(np.c_[w.real, w.imag], closed=True, match=match)
        X = p.lower + np.random.default_rng(1).random((300, p.dim)) * (p.upper - p.lower)
        # the same designs, lengths scaled with the targets where the size is free
        fp = p.evaluate(X).f
        ok = np.isfinite(fp)
        assert ok.sum() > 30
        if match == "shape+scale":
            np.testing.assert_allclose(q.evaluate(X).f[ok], fp[ok], rtol=1e-9)
        ev, R = p.evaluate_residuals(X[ok])
        np.testing.assert_allclose((R**2).sum(axis=1), ev.f, rtol=1e-12)


def test_a_turned_scaled_moved_curve_is_recovered_with_its_transform():
    z = _drawn()
    prob = CurveProblem(np.c_[z.real, z.imag], samples=16, closed=True)
    assert prob.closed and prob.n_points == 16 and prob.match == "shape"
    r = run(prob, get_algorithm("lshade", max_evaluations=60_000), seed=0)
    assert r.feasible and r.metrics["shape_error"] <= 1e-8
    m = r.report["match"]
    # the linkage moved onto the drawing draws the drawing: its own curve through the
    # matched points, at the matched inputs turned by the transform's rotation
    moved = m["design"]
    # the four-bar with every dimension free (the curve problem fixes its frame) and its
    # circuit a design variable, as the curve problem's
    prog = PathProblem(np.c_[z.real, z.imag][:5]).program
    xm = np.array([moved[c] for c in prog.columns])
    th = prob.crank_angles(prob.design_vector(r.design))[0] + math.radians(m["input_offset_deg"])
    P = prog(xm[None, :], th).point("P")[0]
    gen = np.array([complex(*g) for g in r.report["points"]["generated"]])
    np.testing.assert_allclose(P, gen, atol=1e-9 * abs(A))
    # (the linkage need not be the one the curve came from: Roberts' cognates draw it too)
    # it round-trips through result.json's settings
    again = CurveProblem(**r.problem_settings)
    assert again.variables == prob.variables
    assert again.evaluate(prob.design_vector(r.design)).f[0] == pytest.approx(r.objective)


def test_a_partial_arc_is_matched():
    z = _drawn()[30:130]
    prob = CurveProblem(np.c_[z.real, z.imag], samples=8)
    assert not prob.closed
    r = run(prob, get_algorithm("lshade", max_evaluations=150_000), seed=0)
    assert r.feasible and r.metrics["shape_error"] <= 1e-10
    assert r.metrics["crank_travel_deg"] < 360.0


def test_shape_and_scale_keeps_the_drawings_size():
    z = _drawn(120) / abs(A)  # the four-bar's own size, turned and moved
    prob = CurveProblem(np.c_[z.real, z.imag], samples=14, match="shape+scale")
    assert "r1" in prob.variables  # the size is not normalised away
    r = run(prob, get_algorithm("lshade", max_evaluations=60_000), seed=1)
    assert r.feasible and r.report["match"]["scale"] == pytest.approx(1.0, abs=1e-12)
    assert r.metrics["shape_error"] <= 1e-6


@pytest.mark.parametrize(("kw", "needle"), [
    ({"samples": 2}, "samples must be an integer in \\[3, 200\\]"),
    ({"timing": {"angles": [0.0] * 24}}, "timing of a resampled curve is free"),
    ({"match": "affine"}, "match must be one of"),
    ({"crank_variables": "ordered"}, "solved inputs find the points closest"),
])
def test_bad_curve_settings_are_clear(kw, needle):
    z = _drawn(50)
    with pytest.raises(ValueError, match=needle):
        CurveProblem(np.c_[z.real, z.imag], **kw)


def test_curve_problem_file_and_command_line(tmp_path, capsys, monkeypatch):
    spec = parse_problem_text(example_text("curve"), source="curve.toml")
    assert spec.problem.name == "curve" and spec.problem.samples == 18
    bad = example_text("curve").replace('match = "shape"', 'match = "affine"')
    with pytest.raises(UserError, match="'shape', 'shape\\+scale'"):
        parse_problem_text(bad, source="curve.toml")
    timed = example_text("curve") + '\n[timing]\nmode = "free"\n'
    with pytest.raises(UserError, match="curve's timing is free"):
        parse_problem_text(timed, source="curve.toml")
    monkeypatch.chdir(tmp_path)
    z = _drawn(60)
    (tmp_path / "c.csv").write_text("x,y\n" + "\n".join(f"{v.real},{v.imag}" for v in z))
    rc = main(["run", "curve", "--targets", "c.csv", "--samples", "10", "--max-evals", "3000",
               "--no-plot", "--quiet", "--out", "o"])
    assert rc == 0, capsys.readouterr().err
    data = json.loads((tmp_path / "o" / "result.json").read_text())
    assert data["problem"] == "curve" and data["problem_settings"]["samples"] == 10
    assert "shape_error" in data["metrics"] and "match" in data["report"]
    rc = main(["run", "path", "--targets", "c.csv", "--samples", "10"])
    assert rc == 2 and "apply to the 'motion', 'function' and 'curve'" in capsys.readouterr().err


# ------------------------------------------------------------------ SVG targets
_SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="200mm" height="100mm"
     viewBox="0 0 100 50">
  <circle id="dot" cx="5" cy="5" r="2"/>
  <g transform="translate(10,5)">
    <path id="{pid}" d="M 0 0 L 80 0 L 80 30 {end}"/>
  </g>
  <ellipse id="oval" cx="50" cy="25" rx="20" ry="10"/>
</svg>"""


def _svg(tmp_path, pid: str = "route", end: str = "Z"):
    p = tmp_path / "drawing.svg"
    p.write_text(_SVG.format(pid=pid, end=end))
    return p


def test_svg_path_sampled_by_arc_length_in_the_drawings_units(tmp_path):
    from mechsynth.svgtargets import read_svg_targets

    f = _svg(tmp_path)
    pts, closed = read_svg_targets(f, n=12, unit="mm")
    assert closed and pts.shape == (12, 2)
    # 2 mm per user unit (200 mm over a 100-unit viewBox), y flipped: (10, 5) -> (20, -10)
    np.testing.assert_allclose(pts[0], [20.0, -10.0], atol=1e-9)
    dense, _ = read_svg_targets(f, n=400, unit="mm")
    z = dense[:, 0] + 1j * dense[:, 1]
    steps = np.abs(np.diff(np.r_[z, z[:1]]))
    perimeter = 2 * (80 + 30 + math.hypot(80, 30))
    np.testing.assert_allclose(steps.sum(), perimeter, rtol=2e-3)  # chords cut the corners
    assert np.ptp(steps[steps > 0.9 * steps.max()]) <= 1e-6 * perimeter  # evenly spaced
    assert np.ptp(pts[:, 0]) == pytest.approx(160.0, abs=1e-6)
    m, _ = read_svg_targets(f, n=12, unit="m")
    np.testing.assert_allclose(m, pts / 1000.0)
    oval, oc = read_svg_targets(f, n=40, unit="mm", element_id="oval")
    assert oc and np.ptp(oval[:, 0]) == pytest.approx(80.0, rel=1e-3)
    opened, oc2 = read_svg_targets(_svg(tmp_path, end=""), n=5, unit="mm")
    assert not oc2
    np.testing.assert_allclose(opened[-1], [180.0, -70.0], atol=1e-9)


def test_bad_drawings_give_one_message(tmp_path):
    from mechsynth.svgtargets import read_svg_targets

    f = _svg(tmp_path)
    with pytest.raises(UserError, match="no shape with id 'nope'; allowed: dot, route, oval"):
        read_svg_targets(f, n=10, element_id="nope")
    g = tmp_path / "g.svg"
    g.write_text('<svg xmlns="http://www.w3.org/2000/svg"><circle r="3"/></svg>')
    with pytest.raises(UserError, match="has no <path>"):
        read_svg_targets(g, n=10)
    h = tmp_path / "h.svg"
    h.write_text("<svg><path d='M 0 0 L 1")
    with pytest.raises(UserError, match=r"not a readable SVG drawing|draws nothing|no <path>"):
        read_svg_targets(h, n=10)
    with pytest.raises(UserError, match="integer in \\[3, 1000\\]"):
        read_svg_targets(f, n=2)
    two = tmp_path / "two.svg"
    two.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 5 0 M 9 9 L 9 1"/>'
                   "</svg>")
    with pytest.raises(UserError, match="2 separate pieces"):
        read_svg_targets(two, n=10)


def test_svg_targets_in_a_problem_file_and_on_the_command_line(tmp_path, capsys, monkeypatch):
    _svg(tmp_path)
    text = """
[problem]
type = "curve"
samples = 10
[units]
length = "mm"
angle = "deg"
[targets]
svg = "drawing.svg"
svg_id = "oval"
"""
    (tmp_path / "p.toml").write_text(text)
    from mechsynth.problemfile import load_problem_file

    prob = load_problem_file(tmp_path / "p.toml").problem
    assert prob.closed and prob.curve.shape == (200,) and prob.n_points == 10
    path_text = text.replace('type = "curve"\nsamples = 10', 'type = "path"').replace(
        'svg_id = "oval"', 'svg_points = 8')
    (tmp_path / "q.toml").write_text(path_text)
    pp = load_problem_file(tmp_path / "q.toml").problem
    assert pp.n_points == 8 and pp.closed
    (tmp_path / "r.toml").write_text(text.replace('svg = "drawing.svg"', 'svg = "../x.svg"'))
    with pytest.raises(UserError, match="outside"):
        load_problem_file(tmp_path / "r.toml")
    monkeypatch.chdir(tmp_path)
    rc = main(["run", "curve", "--targets", "drawing.svg", "--unit", "mm", "--samples", "8",
               "--max-evals", "2000", "--no-plot", "--quiet", "--out", "o"])
    assert rc == 0, capsys.readouterr().err
    data = json.loads((tmp_path / "o" / "result.json").read_text())
    assert data["problem_settings"]["closed"] is True and data["length_unit"] == "mm"
