"""The biped's compiled solved-cranks pass equals the numpy path bit for bit (biped_kernel)."""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.kinematics import jit
from mechsynth.problems import biped_kernel
from mechsynth.problems.biped import BipedProblem
from mechsynth.problems.biped_data import TABLE6

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed "
                                "(pip install '.[fast]'): nothing compiled to compare")

SIGNS = [
    None,  # the paper's circuits
    {"s7": -1, "s8": -1},  # the foot of θ7's other root (LegMotion mirrors P8)
    {"s11": -1, "s12": -1},  # θ11's other root (mu5_offset mirrors P11)
    {"s3": -1, "s4": 1, "s7": -1, "s8": 1, "s11": -1, "s12": 1},
]


def _designs(p: BipedProblem, n: int, seed: int) -> np.ndarray:
    """A third uniform in the bounds, the rest near the Table 6 designs (most points
    assemble, many at a constraint edge), and rows whose ternary links are flat
    (a side the sum of the other two: the paper's allowance places them)."""
    rng = np.random.default_rng(seed)
    X = p.lower + (p.upper - p.lower) * rng.random((n, p.dim))
    base = np.array([[*d["lengths"], d["theta1"], d["theta5"], d["x_ini"]]
                     for d in TABLE6.values()])
    k = n - n // 3
    near = base[rng.integers(0, len(base), k)]
    near = near + 0.01 * (p.upper - p.lower) * rng.standard_normal((k, p.dim))
    X[n // 3:] = np.clip(near, p.lower, p.upper)
    X[n // 3: n // 3 + 3, 9] = X[n // 3: n // 3 + 3, 3] + X[n // 3: n // 3 + 3, 8]  # l10 = l4 + l9
    X[n // 3 + 3: n // 3 + 5, 13] = X[n // 3 + 3: n // 3 + 5, 11] + X[n // 3 + 3: n // 3 + 5, 12]
    return X


def _solved(p: BipedProblem, X: np.ndarray, backend: str) -> tuple[np.ndarray, ...]:
    prev = jit.set_backend(backend)
    try:
        T = p.solve_cranks(X)
        ev = p.evaluate(X)
    finally:
        jit.set_backend(prev)
    return T, ev.f, ev.g


@pytest.mark.parametrize("signs", SIGNS, ids=["paper", "s7=s8", "s11=s12", "all-other"])
@pytest.mark.parametrize("n", [1, 7, 300])
def test_compiled_equals_numpy(signs: dict | None, n: int) -> None:
    p = BipedProblem(cranks="solved", branch_signs=signs)
    X = _designs(p, n, seed=n)
    a = _solved(p, X, "numpy")
    b = _solved(p, X, "numba")
    for name, u, v in zip(("theta2", "f", "g"), a, b, strict=True):
        assert u.shape == v.shape
        assert np.array_equal(u, v, equal_nan=True), (
            f"{name}: {np.sum(~((u == v) | (np.isnan(u) & np.isnan(v))))} elements differ")


@pytest.mark.parametrize("settings", [
    {"crank_samples": 40, "morphology_floor": -0.27},
    {"n_stance": 5, "n_swing": 4, "crank_samples": 9, "step_length": 0.1},
], ids=["40-samples", "9-points"])
def test_flat_triangles_and_other_settings(settings: dict) -> None:
    """The flat-triangle rows go through the frame-point program (as in numpy), and the
    pass follows the problem's sample count, gait points and morphology floor."""
    p = BipedProblem(cranks="solved", **settings)
    X = _designs(p, 60, seed=3)
    assert p.leg.bind(X[:, :16]).instructions()[2] is not None  # some flat rows
    a = _solved(p, X, "numpy")
    b = _solved(p, X, "numba")
    for u, v in zip(a, b, strict=True):
        assert np.array_equal(u, v, equal_nan=True)


def test_solve_declines_under_numpy() -> None:
    """The numpy backend keeps the reference path (the pass returns None)."""
    p = BipedProblem(cranks="solved")
    X = _designs(p, 4, seed=1)
    prev = jit.set_backend("numpy")
    try:
        out = biped_kernel.solve(p.leg, X, p._target_x + X[:, 16:17], p._target_y,
                                 p._crank_classes, samples=72, offset=1e6, newton=2,
                                 delta=1e-3, sections=4, points=8, floor=-0.25,
                                 limits=(1.0, -1.0))
    finally:
        jit.set_backend(prev)
    assert out is None


@pytest.mark.parametrize("signs", SIGNS[:3], ids=["paper", "s7=s8", "s11=s12"])
def test_context_pass_on_the_papers_variables(signs: dict | None) -> None:
    """The 37-variable problem (the crank angles its own variables): the compiled
    context pass gives the numpy path's objective and constraints to the bit."""
    p = BipedProblem(branch_signs=signs)
    ps = BipedProblem(cranks="solved", branch_signs=signs)
    X17 = _designs(ps, 200, seed=11)
    prev = jit.set_backend("numpy")
    try:
        T = ps.solve_cranks(X17)  # mostly assembling angles, some at constraint edges
    finally:
        jit.set_backend(prev)
    rng = np.random.default_rng(2)
    T[::3] = rng.random(T[::3].shape) * 2.0 * np.pi
    X = np.concatenate([X17, T], axis=1)
    out = []
    for backend in ("numpy", "numba"):
        prev = jit.set_backend(backend)
        try:
            ev = p.evaluate(X)
        finally:
            jit.set_backend(prev)
        out.append((ev.f, ev.g))
    for u, v in zip(out[0], out[1], strict=True):
        assert np.array_equal(u, v, equal_nan=True)


@pytest.mark.parametrize("n", [20, 40, 300])
def test_the_crank_pass_shared_over_threads_gives_the_same_angles(monkeypatch, n: int) -> None:
    """With MECHSYNTH_THREADS=2 a call of n designs is split into two shares (down to
    PARALLEL_DESIGNS a thread, not whole lockstep blocks): the same angles, objective and
    constraints as one thread."""
    p = BipedProblem(cranks="solved")
    X = _designs(p, n, seed=n + 1)
    one = _solved(p, X, "numba")
    calls = []
    real = biped_kernel._split

    def spy(m: int, run) -> None:
        shares = []
        calls.append((m, shares))

        def counted(a: int, b: int) -> None:
            shares.append(b - a)
            run(a, b)
        real(m, counted)

    monkeypatch.setattr(jit, "_threads", 2)
    monkeypatch.setattr(biped_kernel, "_split", spy)
    two = _solved(p, X, "numba")
    # every call of at least 2·PARALLEL_DESIGNS designs went to two shares of half its size
    big = [(m, sh) for m, sh in calls if m >= 2 * biped_kernel.PARALLEL_DESIGNS]
    assert big and all(len(sh) == 2 and max(sh) == -(-m // 2) for m, sh in big), calls
    for u, v in zip(one, two, strict=True):
        assert np.array_equal(u, v, equal_nan=True)
