"""A path's search view: its dimensions alone, the inputs solved in order
(mechsynth.problems.timing_view), and lshade searching it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.problems.path import PathProblem
from mechsynth.problems.timing import Timing
from mechsynth.problems.timing_view import OrderedTimingView
from test_path import coupler_points, stroke, true_vector

TWO_PI = 2.0 * math.pi


def _random(view: OrderedTimingView, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return view.lower + rng.random((n, view.dim)) * (view.upper - view.lower)


def _closed(n: int = 10) -> np.ndarray:
    th = np.linspace(0.4, 0.4 + TWO_PI, n, endpoint=False) + 0.1 * np.sin(np.arange(n))
    return coupler_points(th)


@pytest.mark.parametrize("case", [
    dict(targets="open", encoding="increments", direction="either"),
    dict(targets="closed", encoding="increments", direction="either"),
    dict(targets="open", encoding="increments", direction="cw"),
    dict(targets="closed", encoding="increments", direction="ccw"),
    dict(targets="stephenson3", encoding="increments", direction="either"),
])
def test_lift_gives_the_views_evaluation(case):
    """A view design and its lift evaluate alike: same feasibility, objective and
    constraints to round-off (the increments' running sum), on random designs."""
    if case["targets"] == "stephenson3":
        prob = PathProblem(_closed(9) * 2.0, linkage="stephenson3", closed=True)
    else:
        pts = coupler_points(stroke(8)) if case["targets"] == "open" else _closed()
        prob = PathProblem(pts, closed=case["targets"] == "closed",
                           crank_variables=case["encoding"], direction=case["direction"])
    view = prob.search_view()
    assert isinstance(view, OrderedTimingView)
    assert view.constraint_names == prob.constraint_names
    assert set(view.variables) == set(prob.variables) - set(prob.timing.variables())
    X = _random(view, 600)
    L = view.lift(X)
    assert L.shape == (600, prob.dim)
    assert np.all(L >= prob.lower) and np.all(L <= prob.upper)
    np.testing.assert_array_equal(view.project(L), X)
    a, b = view.evaluate(X), prob.evaluate(L)
    # the comparison covers designs that assemble, and feasible ones
    assert np.isfinite(a.f).sum() >= 100
    assert a.feasible.sum() >= (1 if case["targets"] == "stephenson3" else 10)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    fin = np.isfinite(a.f)
    np.testing.assert_array_equal(fin, np.isfinite(b.f))
    np.testing.assert_allclose(b.f[fin], a.f[fin], rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(b.g, a.g, rtol=1e-9, atol=1e-9)


def test_lift_of_the_true_dimensions_is_exact():
    """The generating four-bar's dimensions lift to a design through every target."""
    th = np.linspace(0.4, 0.4 + TWO_PI, 10, endpoint=False) + 0.1 * np.sin(np.arange(10))
    prob = PathProblem(coupler_points(th), closed=True)
    view = prob.search_view()
    x = view.project(true_vector(prob, th))
    assert view.evaluate(x).f[0] < 1e-24
    L = view.lift(x)
    assert prob.evaluate(L).f[0] < 1e-24
    assert L[0, prob.variables.index("rotation")] == 1.0


@pytest.mark.parametrize("encoding", ["increments", "angles"])
@pytest.mark.parametrize("direction", ["either", "ccw", "cw"])
def test_encode_round_trips(encoding, direction):
    """``Timing.encode`` of monotone inputs gives them back through ``angles``."""
    t = Timing(None, 7, closed=False, dropped_last=False, direction=direction,
               encoding=encoding)
    names = tuple(t.variables())
    t.bind(names)
    rng = np.random.default_rng(3)
    d = np.where(rng.random(20) < 0.5, 1.0, -1.0)
    if direction != "either":
        d[:] = 1.0 if direction == "ccw" else -1.0
    th = rng.random((20, 1)) * TWO_PI + d[:, None] * np.cumsum(
        np.c_[np.zeros(20), rng.random((20, 6)) * 0.9], axis=1)
    vals = t.encode(th, d)
    assert set(vals) == set(names)
    X = np.stack([vals[v] for v in names], axis=1)
    np.testing.assert_allclose(t.angles(X), th, rtol=0, atol=1e-12)


def test_no_view_where_the_timing_is_not_free_or_bounded():
    pts = coupler_points(stroke(8))
    assert PathProblem(pts, timing={"angles": list(stroke(8))}).search_view() is None
    assert PathProblem(pts, crank_variables="ordered").search_view() is None
    assert PathProblem(pts, crank_variables="solved").search_view() is None
    assert PathProblem(pts, crank_variables="angles").search_view() is None
    assert PathProblem(pts, bounds={"theta2_1": [0.0, 1.0]}).search_view() is None
    assert PathProblem(pts, bounds={"dtheta2": [0.0, 1.0]}).search_view() is None
    assert PathProblem(pts, match="shape").search_view() is None
    assert PathProblem(pts, bounds={"lengths": [0.05, 3.0]}).search_view() is not None
    with pytest.raises(ValueError, match="encode"):
        Timing({"angles": [0.0, 1.0, 2.0]}, 3, closed=False,
               dropped_last=False).encode(np.zeros((1, 3)), np.ones(1))


def _run(prob, seed, **kw):
    alg = get_algorithm("lshade", max_evaluations=6000, restarts=1, **kw)
    return alg.minimize(prob, seed=seed)


def test_lshade_searches_the_view_and_returns_a_full_design():
    """The result is the full problem's design and evaluation; the run records the
    view; the same seed repeats it to the bit; ``search_view=False`` searches the
    full problem."""
    prob = PathProblem(_closed(), closed=True)
    r = _run(prob, 1)
    assert r.x.shape == (prob.dim,)
    ev = prob.evaluate(r.x)
    assert ev.f[0] == r.f and bool(ev.feasible[0]) == r.feasible
    assert r.population.shape[1] == prob.dim
    np.testing.assert_array_equal(prob.evaluate(r.population).f, r.population_evaluation.f)
    info = r.extra["search_view"]
    assert info["dim"] == prob.dim - len(prob.timing.variables())
    assert "in_view" in r.extra["polish"]
    again = _run(prob, 1)
    np.testing.assert_array_equal(again.x, r.x)
    assert again.nfev == r.nfev
    plain = _run(prob, 1, search_view=False)
    assert plain.extra["search_view"] is None
    assert "in_view" not in plain.extra["polish"]
    with pytest.raises(ValueError, match="search_view"):
        get_algorithm("lshade", search_view="yes")


def test_view_recovers_an_open_path_exactly():
    """Eight points of a four-bar's coupler curve, free timing: the view's search and
    the full least-squares polish reach the generating curve to round-off."""
    th = stroke(8) + 0.05 * np.cos(np.arange(8))
    prob = PathProblem(coupler_points(th))
    alg = get_algorithm("lshade", max_evaluations=40_000, restarts="auto",
                        polish_runs="auto")
    r = alg.minimize(prob, seed=1)  # seeds 1 and 2 reach it at 40,000, seed 0 at 80,000
    assert r.feasible
    assert r.f < 1e-20
