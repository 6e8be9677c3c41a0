"""Evaluation semantics, closed-form loop solves and the run layer's JSON helpers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.evaluation import Evaluation
from mechsynth.kinematics.loops import (
    circle_intersection,
    half_angle_cos_sin,
    line_intersection,
    solve_trig,
    triangle_angle,
    triangle_margin,
    wrap_angle,
)
from mechsynth.run import jsonable, write_json


def test_evaluation_nan_never_wins_and_counts_as_violated():
    ev = Evaluation(
        f=[1.0, np.nan, 0.5, -np.inf],
        g=[[-1.0, -1.0], [-1.0, -1.0], [np.nan, -1.0], [-1.0, 2.0]],
        imaginary=[True, False],
    )
    assert ev.f[1] == np.inf and ev.f[3] == np.inf  # non-finite objective is +inf
    assert ev.feasible.tolist() == [True, False, False, False]
    # a non-computable objective is not a real design: imaginary, like a NaN imaginary column
    assert ev.is_imaginary.tolist() == [False, True, True, True]
    assert ev.is_infeasible.tolist() == [False, False, False, False]
    assert ev.n_violated.tolist() == [0, 0, 1, 1]
    assert np.isinf(ev.total_violation()[2])
    assert np.isinf(ev.total_violation()[1]) and np.isinf(ev.total_violation()[3])
    ok = Evaluation(f=[0.0], g=[[-1.0, 2.0]], imaginary=[True, False])
    assert ok.total_violation()[0] == 2.0 and ok.is_infeasible[0]


def test_evaluation_shape_mismatch_is_reported():
    with pytest.raises(ValueError, match="does not match"):
        Evaluation(f=[1.0, 2.0], g=[[0.0, 0.0, 0.0]], imaginary=[False, False, False])


def test_evaluation_where_take_concat():
    a = Evaluation([1.0, 2.0], [[0.0], [1.0]], [False])
    b = Evaluation([3.0, 4.0], [[-1.0], [-1.0]], [False])
    w = Evaluation.where(np.array([True, False]), a, b)
    assert w.f.tolist() == [1.0, 4.0] and w.g[:, 0].tolist() == [0.0, -1.0]
    c = Evaluation.concat([a, b])
    assert c.n == 4 and c.take(np.array([3])).f.tolist() == [4.0]


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10), st.sampled_from([1.0, -1.0])
)
def test_solve_trig_roots_satisfy_equation(a, b, c, s):
    t, rad = solve_trig(a, b, c, s)
    if rad > 1e-9 and abs(c - a) > 1e-9:
        assert abs(a * math.cos(t) + b * math.sin(t) + c) < 1e-8 * (1 + abs(a) + abs(b) + abs(c))
    if rad < 0:
        assert np.isnan(t)


def test_half_angle_cos_sin_matches_trig():
    rng = np.random.default_rng(1)
    y, x = rng.normal(size=(2, 1000))
    c, s = half_angle_cos_sin(y, x)
    t = 2 * np.arctan2(y, x)
    assert np.allclose(c, np.cos(t)) and np.allclose(s, np.sin(t))


def test_circle_intersection_sides_and_non_meeting():
    p, q = 0.0 + 0.0j, 2.0 + 0.0j
    left, rad = circle_intersection(p, 1.5, q, 1.5, side=1)
    right, _ = circle_intersection(p, 1.5, q, 1.5, side=-1)
    assert rad > 0 and left.imag > 0 and right.imag < 0
    assert abs(abs(left - p) - 1.5) < 1e-12 and abs(abs(left - q) - 1.5) < 1e-12
    far, rad2 = circle_intersection(p, 0.5, q, 0.5)
    assert rad2 < 0 and np.isnan(far.real)


def test_line_intersection_parallel_is_infinite_not_an_error():
    pt, cross = line_intersection(0j, 1 + 0j, 1j, 2 + 0j)
    assert cross == 0 and not np.isfinite(pt)
    pt, cross = line_intersection(0j, 1 + 1j, 2 + 0j, -1 + 1j)
    assert abs(pt - (1 + 1j)) < 1e-12


def test_triangle_helpers():
    assert triangle_margin(3, 4, 5) < 0
    assert triangle_margin(1, 1, 3) == pytest.approx(1.0)
    assert triangle_angle(3, 4, 5) == pytest.approx(math.pi / 2)
    assert np.isnan(triangle_angle(1, 1, 3))
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)


def test_jsonable_and_atomic_write(tmp_path):
    data = {"a": np.float64(1.5), "b": np.array([1, 2]), "c": float("nan"), "d": np.bool_(True)}
    assert jsonable(data) == {"a": 1.5, "b": [1, 2], "c": None, "d": True}
    path = tmp_path / "sub" / "r.json"
    write_json(path, data)
    assert json.loads(path.read_text())["b"] == [1, 2]
    assert [p.name for p in path.parent.iterdir()] == ["r.json"]  # no temp file left
