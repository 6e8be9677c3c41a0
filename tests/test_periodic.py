"""Problems that declare periodic angles must really be periodic in them."""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.problems import get_problem


@pytest.mark.parametrize(
    ("name", "settings"), [("knee", {}), ("biped", {}), ("biped", {"cranks": "solved"})]
)
def test_declared_periodic_angles_are_periodic(name, settings):
    p = get_problem(name, **settings)
    per = p.periodic
    assert per is not None and per.shape == (p.dim,)
    assert all(p.variables[i].startswith("theta") for i in np.flatnonzero(per))
    rng = np.random.default_rng(7)
    X = p.lower + rng.random((3000, p.dim)) * (p.upper - p.lower)
    X2 = X.copy()
    X2[:, per] += 2 * np.pi * rng.integers(-1, 2, (X.shape[0], int(per.sum())))
    a, b = p.evaluate(X), p.evaluate(X2)
    assert np.array_equal(a.feasible, b.feasible)
    assert np.array_equal(a.is_imaginary, b.is_imaginary)
    fin = np.isfinite(a.f)
    assert np.array_equal(fin, np.isfinite(b.f))
    assert np.allclose(a.f[fin], b.f[fin], rtol=1e-9, atol=1e-9)


def test_problems_without_periodic_angles_declare_none():
    from mechsynth.problems.base import Problem

    assert Problem.periodic_angles is False


def _linkage_tasks():
    from mechsynth.problems.function import FunctionProblem
    from mechsynth.problems.motion import MotionProblem
    from mechsynth.problems.path import PathProblem

    s = np.linspace(0.0, 5.0, 7)
    pts = np.c_[np.cos(s), 0.5 * np.sin(2 * s)]
    return [
        PathProblem(pts),
        PathProblem(pts, linkage="stephenson3", crank_variables="angles"),
        PathProblem(pts[:5], timing={"start": None, "increments": [0.5, 0.5, 0.5, 0.5]}),
        MotionProblem(np.c_[pts[:5], np.linspace(0.0, 1.0, 5)]),
        FunctionProblem(np.c_[np.linspace(0.2, 1.4, 5), 0.5 * np.linspace(0.2, 1.4, 5) ** 2]),
    ]


@pytest.mark.parametrize("k", range(5))
def test_linkage_tasks_are_periodic_in_their_angle_variables(k):
    """Periodicity declared by the variables' kind (not their names): every angle whose
    bounds span whole turns, and nothing else (increments, lengths, signs)."""
    p = _linkage_tasks()[k]
    per = p.periodic
    assert per is not None and per.shape == (p.dim,)
    kinds = p.variable_kinds
    assert all(kinds[p.variables[i]] == "angle" for i in np.flatnonzero(per))
    assert not any(p.variables[i].startswith("dtheta2") for i in np.flatnonzero(per))
    rng = np.random.default_rng(k)
    X = p.lower + rng.random((2000, p.dim)) * (p.upper - p.lower)
    X2 = X.copy()
    X2[:, per] += 2 * np.pi * rng.integers(-1, 2, (X.shape[0], int(per.sum())))
    a, b = p.evaluate(X), p.evaluate(X2)
    assert np.array_equal(a.is_imaginary, b.is_imaginary)
    fin = np.isfinite(a.f)
    assert np.array_equal(fin, np.isfinite(b.f))
    assert np.allclose(a.f[fin], b.f[fin], rtol=1e-9, atol=1e-12)
    assert np.mean(a.feasible == b.feasible) >= 0.999
