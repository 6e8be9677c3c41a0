"""An Evaluation's verdicts from the compiled pass equal numpy's, bit for bit.

:mod:`mechsynth.evaluation_kernel` restates numpy's pairwise row sum; this holds
the counts, flags and (scaled) violation sums of both paths equal on random
constraint blocks of every width up to 300 and a few longer ones (numpy splits
rows above 128 values), with NaN, ±inf, -0.0 and zero scales, and checks that a
block of another layout takes the numpy path.  Skipped where numba is not
installed.
"""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth import evaluation_kernel
from mechsynth.evaluation import Evaluation
from mechsynth.kinematics import jit

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed "
                                "(pip install numba; the [test] extra installs it)")


def _verdicts(ev: Evaluation, scale: np.ndarray) -> list[np.ndarray]:
    return [ev.n_violated, ev.is_imaginary, ev.feasible, ev.total_violation(),
            ev.total_violation(scale)]


def _block(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, ...]:
    g = rng.normal(0.0, 1.0, (n, m)) * np.exp(rng.normal(0.0, 6.0, (n, m)))
    for value, share in ((np.nan, 0.05), (np.inf, 0.02), (-np.inf, 0.02), (-0.0, 0.05),
                         (0.0, 0.05)):
        g[rng.random(g.shape) < share] = value
    f = rng.normal(size=n)
    f[rng.random(n) < 0.2] = np.nan
    f[rng.random(n) < 0.1] = -np.inf
    imag = rng.random(m) < 0.4
    scale = np.abs(rng.normal(size=m))
    scale[rng.random(m) < 0.2] = 0.0
    return f, g, imag, scale


@pytest.mark.parametrize("widths", [range(0, 150), range(150, 301), (511, 512, 1111, 3001)])
def test_the_compiled_verdicts_are_numpys(widths) -> None:
    rng = np.random.default_rng(len(widths))
    prev = jit.set_backend("numpy")
    try:
        for m in widths:
            for n in (1, 7, 40):
                f, g, imag, scale = _block(rng, n, m)
                jit.set_backend("numpy")
                ref = _verdicts(Evaluation(f, g, imag), scale)
                jit.set_backend("numba")
                ev = Evaluation(f, g, imag)
                got = _verdicts(ev, scale)
                assert "violation" not in ev._cache  # the compiled path ran
                for a, b in zip(ref, got, strict=True):
                    assert a.dtype == b.dtype and a.shape == b.shape
                    assert a.tobytes() == b.tobytes(), (m, n)
    finally:
        jit.set_backend(prev)


def test_a_block_of_another_layout_takes_the_numpy_path() -> None:
    rng = np.random.default_rng(5)
    f, g, imag, scale = _block(rng, 30, 40)
    prev = jit.set_backend("numba")
    try:
        gf = np.asfortranarray(g)
        assert not evaluation_kernel.usable(gf) and evaluation_kernel.usable(g)
        ev = Evaluation(f, gf, imag)
        got = _verdicts(ev, scale)
        assert "violation" in ev._cache  # numpy's path, whose sums follow the layout
        jit.set_backend("numpy")
        ref = _verdicts(Evaluation(f, gf, imag), scale)
        for a, b in zip(ref, got, strict=True):
            assert a.tobytes() == b.tobytes()
    finally:
        jit.set_backend(prev)
