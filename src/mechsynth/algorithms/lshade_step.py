"""L-SHADE's trial vectors in one compiled pass (numba), bit for bit the numpy code.

A generation of :class:`~mechsynth.algorithms.lshade.LShade` builds its trial
vectors from the uniform block ``R`` it draws: jSO's parameter clamps, the
``p``-best, ``r1`` and ``r2`` picks (``r2`` from the population and the archive),
current-to-pbest/1 mutation with the periodic variables' differences wrapped to
the shortest arc, binomial crossover with one forced gene, the periodic
variables wrapped into their range and the bound repair.  In numpy that is
about forty small array operations a generation; late in a run a population
holds 4–40 individuals, so their fixed cost (about 100 µs a generation) is much
of the run.  :func:`trials` does the same per individual in one compiled loop.

Bit for bit: every value is computed by the operations of the numpy code, in
its order (IEEE 754 ``+ − × ÷``, ``rint`` for ``np.round``, numpy's float
remainder for ``np.mod``; no fused multiply-add, numba compiles without
fast-math); the random numbers are the same because they are drawn by numpy
before the call.  ``tests/test_lshade_step.py`` holds the two equal, and every
golden run of ``tests/test_golden.py`` holds under either.  Which path runs
follows the backend switch of :func:`~mechsynth.kinematics.jit.use_compiled`
(kernel ``"lshade"``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kinematics import jit

__all__ = ["STEP_WORK", "trials", "trials_numpy"]

#: the numpy step's fixed cost a generation (about 100 µs), in the units of
#: :data:`~mechsynth.kinematics.jit.AUTO_AFTER` (joint positions, about 25 ns each)
STEP_WORK = 4_000

#: numpy's remainder, compiled before the kernel's first call (:func:`trials`)
_remainder: Any = jit.np_remainder


def trials_numpy(X: NDArray, R: NDArray, F: NDArray, cr: NDArray, jso: bool, t: float,
                 order: NDArray, n_pb: int, archive: NDArray, per: NDArray | None,
                 period: NDArray | None, lop: NDArray | None, lo: NDArray,
                 hi: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """The trial vectors ``U`` and the generation's ``F``, ``cr`` (jSO-clamped, in place).

    ``F``, ``cr``: each individual's scale factor and crossover rate as drawn
    (before jSO's clamps); ``t``: the budget fraction used; ``order``: the
    population best first; ``n_pb``: how many of them are p-best.
    """
    n, dim = X.shape
    n_arc = archive.shape[0]
    if jso:
        if t < 0.25:
            np.maximum(cr, 0.7, out=cr)
        elif t < 0.5:
            np.maximum(cr, 0.6, out=cr)
        if t < 0.6:
            np.minimum(F, 0.7, out=F)
        fw = F * (0.7 if t < 0.2 else 0.8 if t < 0.4 else 1.2)
    else:
        fw = F
    pbest = order[(R[:, dim + 1] * n_pb).astype(np.intp)]
    idx = np.arange(n)
    r1 = (R[:, dim + 2] * (n - 1)).astype(np.intp)
    r1 += r1 >= idx
    a, b = np.minimum(idx, r1), np.maximum(idx, r1)
    r2 = (R[:, dim + 3] * (n + n_arc - 2)).astype(np.intp)
    r2 += r2 >= a
    r2 += r2 >= b
    x2 = np.empty((n, dim))
    in_pop = r2 < n
    x2[in_pop] = X[r2[in_pop]]
    if n_arc:
        x2[~in_pop] = archive[r2[~in_pop] - n]
    D1 = X[r1]
    D1 -= x2
    D2 = X[pbest] - X
    if per is not None:
        _wrap_diff(D1, per, period)
        _wrap_diff(D2, per, period)
    V = D1
    V *= F[:, None]
    V += X
    V += fw[:, None] * D2
    cross = R[:, :dim] < cr[:, None]
    cross[idx, (R[:, dim + 4] * dim).astype(np.intp)] = True
    U = np.where(cross, V, X)
    if per is not None:  # periodic variables wrap into [lower, upper)
        Up = U[:, per]
        Up -= lop
        np.mod(Up, period, out=Up)
        Up += lop
        U[:, per] = Up
    # bound repair: midpoint of the parent and the violated bound
    low = U < lo
    if low.any():
        rows, cols = np.nonzero(low)
        U[rows, cols] = 0.5 * (lo[cols] + X[rows, cols])
    high = U > hi
    if high.any():
        rows, cols = np.nonzero(high)
        U[rows, cols] = 0.5 * (hi[cols] + X[rows, cols])
    return U, F, cr


def _wrap_diff(D: NDArray[np.float64], per: NDArray[np.bool_], period: NDArray) -> None:
    """In place: periodic columns of a difference ``D`` to the shortest signed arc."""
    Dp = D[:, per]
    turns = Dp / period
    np.rint(turns, out=turns)  # np.round's own kernel (half to even), without its wrapper
    turns *= period
    Dp -= turns
    D[:, per] = Dp


def trials(X: NDArray, R: NDArray, F: NDArray, cr: NDArray, jso: bool, t: float,
           order: NDArray, n_pb: int, archive: NDArray, per: NDArray | None,
           period: NDArray | None, lop: NDArray | None, lo: NDArray,
           hi: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """:func:`trials_numpy`, compiled where the backend says so (same values)."""
    n, dim = X.shape
    if not jit.use_compiled(STEP_WORK + 4 * n * dim, "lshade"):
        return trials_numpy(X, R, F, cr, jso, t, order, n_pb, archive, per, period, lop,
                            lo, hi)
    global _remainder
    if _remainder is jit.np_remainder:
        _remainder = jit.callee(jit.np_remainder)
    serial, _ = jit.compiled(_trial_pass)
    if per is None:
        cols = np.empty(0, dtype=np.intp)
        pp = np.empty(0)
        lp = np.empty(0)
    else:
        cols = np.flatnonzero(per)
        pp = np.ascontiguousarray(period, dtype=float)
        lp = np.ascontiguousarray(lop, dtype=float)
    mode = 0 if not jso else 1
    U = np.empty((n, dim))
    arc = archive if archive.shape[0] else np.empty((0, dim))
    serial(np.ascontiguousarray(X), np.ascontiguousarray(R), F, cr, mode, float(t),
           np.ascontiguousarray(order, dtype=np.intp), int(n_pb), np.ascontiguousarray(arc),
           cols, pp, lp, lo, hi, U)
    return U, F, cr


def _trial_pass(X, R, F, cr, mode, t, order, n_pb, arc, cols, period, lop, lo, hi,
                U):  # pragma: no cover - compiled
    """The compiled step, an individual at a time, each expression the numpy one."""
    n, dim = X.shape
    n_arc = arc.shape[0]
    npc = cols.shape[0]
    if mode == 1:
        fscale = 0.7 if t < 0.2 else 0.8 if t < 0.4 else 1.2
    D1 = np.empty(dim)
    D2 = np.empty(dim)
    for i in range(n):
        if mode == 1:
            if t < 0.25:
                if not cr[i] >= 0.7:
                    cr[i] = 0.7 if cr[i] == cr[i] else cr[i]
            elif t < 0.5:
                if not cr[i] >= 0.6:
                    cr[i] = 0.6 if cr[i] == cr[i] else cr[i]
            if t < 0.6:
                if not F[i] <= 0.7:
                    F[i] = 0.7 if F[i] == F[i] else F[i]
    for i in range(n):
        fi = F[i]
        fw = fi * fscale if mode == 1 else fi
        pb = order[int(R[i, dim + 1] * n_pb)]
        r1 = int(R[i, dim + 2] * (n - 1))
        if r1 >= i:
            r1 += 1
        a = i if i < r1 else r1
        b = r1 if i < r1 else i
        r2 = int(R[i, dim + 3] * (n + n_arc - 2))
        if r2 >= a:
            r2 += 1
        if r2 >= b:
            r2 += 1
        for j in range(dim):
            x2 = X[r2, j] if r2 < n else arc[r2 - n, j]
            D1[j] = X[r1, j] - x2
            D2[j] = X[pb, j] - X[i, j]
        for c in range(npc):
            j = cols[c]
            p = period[c]
            D1[j] = D1[j] - np.rint(D1[j] / p) * p
            D2[j] = D2[j] - np.rint(D2[j] / p) * p
        jr = int(R[i, dim + 4] * dim)
        for j in range(dim):
            if R[i, j] < cr[i] or j == jr:
                U[i, j] = ((D1[j] * fi) + X[i, j]) + fw * D2[j]
            else:
                U[i, j] = X[i, j]
        for c in range(npc):
            j = cols[c]
            U[i, j] = _remainder(U[i, j] - lop[c], period[c]) + lop[c]
        for j in range(dim):
            if U[i, j] < lo[j]:
                U[i, j] = 0.5 * (lo[j] + X[i, j])
            if U[i, j] > hi[j]:
                U[i, j] = 0.5 * (hi[j] + X[i, j])
