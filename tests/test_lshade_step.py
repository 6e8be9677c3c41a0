"""L-SHADE's compiled trial step equals its numpy code bit for bit (lshade_step)."""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.algorithms import lshade_step
from mechsynth.kinematics import jit

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed "
                                "(pip install '.[fast]'): nothing compiled to compare")


def _case(seed: int, n: int, dim: int, n_arc: int, periodic: bool):
    rng = np.random.default_rng(seed)
    lo = -rng.random(dim) * 3.0
    hi = lo + 0.5 + rng.random(dim) * 4.0
    X = lo + rng.random((n, dim)) * (hi - lo)
    R = rng.random((n, dim + 6))
    F = np.minimum(0.05 + rng.random(n) * 1.2, 1.0)
    cr = np.clip(rng.random(n) * 1.1 - 0.05, 0.0, 1.0)
    order = rng.permutation(n)
    archive = lo + rng.random((n_arc, dim)) * (hi - lo)
    per = rng.random(dim) < 0.4 if periodic else None
    if per is not None and not per.any():
        per[0] = True
    period = None if per is None else (hi - lo)[per]
    lop = None if per is None else lo[per]
    return X, R, F, cr, order, archive, per, period, lop, lo, hi


@pytest.mark.parametrize("jso", [True, False])
@pytest.mark.parametrize("t", [0.1, 0.3, 0.45, 0.55, 0.9])
@pytest.mark.parametrize(("n", "n_arc", "periodic"), [(4, 0, False), (5, 3, True),
                                                      (60, 60, True), (300, 17, False)])
def test_compiled_trials_equal_numpy(jso, t, n, n_arc, periodic):
    X, R, F, cr, order, archive, per, period, lop, lo, hi = _case(n + n_arc, n, 9, n_arc,
                                                                   periodic)
    n_pb = min(max(2, round(0.25 * n)), n)
    prev = jit.set_backend("numpy")
    try:
        a = lshade_step.trials(X, R, F.copy(), cr.copy(), jso, t, order, n_pb, archive, per,
                               period, lop, lo, hi)
    finally:
        jit.set_backend(prev)
    prev = jit.set_backend("numba")
    try:
        b = lshade_step.trials(X, R, F.copy(), cr.copy(), jso, t, order, n_pb, archive, per,
                               period, lop, lo, hi)
    finally:
        jit.set_backend(prev)
    for u, v in zip(a, b, strict=True):
        assert u.dtype == v.dtype and np.array_equal(u, v)
    U = a[0]
    assert np.all((U >= lo) & (U <= hi))
    # the cases exercise the repairs: some trial genes left the box before repair
    assert not np.array_equal(U, X)
