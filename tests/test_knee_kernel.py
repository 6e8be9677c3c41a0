"""The knee's compiled population pass equals the numpy path bit for bit (knee_kernel)."""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.kinematics import jit
from mechsynth.problems import knee_kernel
from mechsynth.problems.knee import KneeProblem, _Population
from mechsynth.problems.knee_data import TABLE4_DESIGN

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed "
                                "(pip install '.[fast]'): nothing compiled to compare")

FIELDS = ("f", "rad_c", "lower_at_points", "rad_g", "upper_at_points", "flexion", "inactive",
          "mu", "mu_opposite")

SETTINGS = [
    {},
    {"formulation": "paper"},
    {"formulation": "fourbar"},
    {"sigma": -1, "tau": -1, "inactive_joints": "literal", "transmission": "both"},
    {"inactive_joints": "off", "stroke_samples": 3, "flexion_deg": (5.0, 70.0)},
    {"formulation": "paper", "ordered_stroke": True},
    {"stroke_ends": "solved"},
    {"stroke_ends": "solved", "sigma": -1, "flexion_deg": (2.0, 60.0)},
]


def _designs(p: KneeProblem, n: int, seed: int) -> np.ndarray:
    """Half uniform in the bounds, half near the published design (Table 4) with a
    stroke of crank angles (most positions assemble), and two special rows: a
    parallelogram (AB ∥ DC: the ICR at infinity) and a zero crank."""
    rng = np.random.default_rng(seed)
    X = p.lower + (p.upper - p.lower) * rng.random((n, p.dim))
    x0 = np.array([TABLE4_DESIGN.get(v, 0.0) for v in p.variables])
    th = [i for i, v in enumerate(p.variables) if v.startswith("theta2_")]
    x0[th] = 1.0 + np.linspace(0.0, 2.5, len(th))
    near = x0 + 0.03 * (p.upper - p.lower) * rng.standard_normal((n - n // 2, p.dim))
    X[n // 2:] = np.clip(near, p.lower, p.upper)
    if n > 2:
        X[0, :4] = [20.0, 10.0, 20.0, 10.0]
        X[1, 1] = 0.0
    return X


def _pop(p: KneeProblem, X: np.ndarray, backend: str) -> dict[str, np.ndarray]:
    prev = jit.set_backend(backend)
    try:
        Xf = p._full_block(X) if p.stroke_ends == "solved" else X
        with np.errstate(all="ignore"):
            pop = _Population(p, Xf)
        ev = p.evaluate(X)
    finally:
        jit.set_backend(prev)
    out = {k: np.asarray(getattr(pop, k)) for k in FIELDS if hasattr(pop, k)}
    out["full_design"] = Xf
    for j, part in enumerate(getattr(pop, "stroke", ())):
        out[f"stroke[{j}]"] = np.asarray(part)
    out["objective"], out["constraints"] = ev.f, ev.g
    return out


@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: ",".join(map(str, s)) or "default")
@pytest.mark.parametrize("n", [1, 7, 300])
def test_compiled_pass_equals_numpy_bit_for_bit(settings, n):
    p = KneeProblem(**settings)
    X = _designs(p, n, seed=n)
    a, b = _pop(p, X, "numpy"), _pop(p, X, "numba")
    assert a.keys() == b.keys()
    for key in a:
        assert a[key].shape == b[key].shape and a[key].dtype == b[key].dtype, key
        assert np.array_equal(a[key], b[key], equal_nan=True), key
    if n >= 300:  # the designs do exercise both sides: assembled and not, finite and not
        rad = a["rad_c"]
        assert np.any(rad >= 0) and np.any(rad < 0)
        assert np.any(np.isfinite(a["objective"]))


def test_backend_numpy_never_runs_the_kernel(monkeypatch):
    p = KneeProblem()
    X = _designs(p, 5, seed=0)
    calls = []
    real = knee_kernel.knee_pass
    monkeypatch.setattr(knee_kernel, "knee_pass", lambda *a: calls.append(1) or real(*a))
    prev = jit.set_backend("numpy")
    try:
        p.evaluate(X)
    finally:
        jit.set_backend(prev)
    assert calls == []
