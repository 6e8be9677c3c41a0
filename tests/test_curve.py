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
