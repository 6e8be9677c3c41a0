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
