"""An :class:`~mechsynth.evaluation.Evaluation`'s verdicts in one compiled pass (numba).

Every comparison an algorithm makes reads, per individual, how many constraints
it violates, whether it is imaginary or feasible, and its (scaled) sum of
violations.  In numpy that is about fifteen array operations over the
constraint block, some 45 µs an Evaluation whatever its size; late in an
L-SHADE run a generation holds 4–40 individuals and builds two or three
Evaluations, so that fixed cost was about a tenth of a default knee run.
:func:`flags` and :func:`violation_sum` make the same values in one pass over
the block each.

Bit for bit: the flags are exact (comparisons and counts); the sum of a row is
numpy's own ``add.reduce`` of a contiguous row, i.e. the identity 0.0 plus
numpy's pairwise summation (eight accumulators over blocks of up to 128
values, halves above that; ``pairwise_sum`` in numpy's ``loops_utils.h``),
which :func:`_pairwise` restates, on each value ``max(g, 0)`` (NaN: +inf)
divided by the scale as numpy divides it.  numpy sums a row that way only where
the block is C-contiguous, so another layout takes the numpy path.
``tests/test_evaluation_kernel.py`` holds the two paths equal on random blocks of
every width up to 300.  Which path runs follows the backend switch of
:func:`~mechsynth.kinematics.jit.use_compiled` (kernel ``"evaluation"``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .kinematics import jit

__all__ = ["EVAL_WORK", "flags", "usable", "violation_sum"]

#: numpy's fixed cost of an Evaluation's verdicts (about 45 µs), in the units of
#: :data:`~mechsynth.kinematics.jit.AUTO_AFTER` (joint positions, about 25 ns each);
#: each value of the block adds about 6 ns (a quarter of a unit)
EVAL_WORK = 1_800

#: the compiled pieces of the row sum, set before the kernels' first call (:func:`_kernels`)
_leaf_c: Any = None
_pw: Any = None


def usable(g: NDArray[np.float64]) -> bool:
    """Whether a block ``g`` may take the compiled path (its layout gives numpy's
    row sums), counting the numpy work it would replace."""
    if not (g.flags.c_contiguous and g.dtype == np.float64):
        return False
    return jit.use_compiled(EVAL_WORK + g.size // 4, "evaluation")


_passes: tuple[Any, Any] | None = None


def _kernels() -> tuple[Any, Any]:
    global _leaf_c, _pw, _passes
    if _passes is None:
        _leaf_c = jit.callee(_leaf)
        _pw = jit.callee(_pairwise)
        _passes = jit.compiled(_flags_pass)[0], jit.compiled(_sum_pass)[0]
    return _passes


def flags(f: NDArray[np.float64], g: NDArray[np.float64],
          imaginary: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.bool_],
                                                 NDArray[np.bool_]]:
    """``(n_violated, is_imaginary, feasible)`` of a population, as
    :class:`~mechsynth.evaluation.Evaluation` defines them (``f`` already +inf where
    it was not finite; ``imaginary`` a bool mask of the columns)."""
    fl = (_passes or _kernels())[0]
    n = f.shape[0]
    nv = np.empty(n, dtype=np.int64)
    im = np.empty(n, dtype=np.bool_)
    fe = np.empty(n, dtype=np.bool_)
    fl(f, g, imaginary, nv, im, fe)
    return nv, im, fe


_NO_SCALE = np.empty(0)


def violation_sum(f: NDArray[np.float64], g: NDArray[np.float64],
                  scale: NDArray[np.float64] | None) -> NDArray[np.float64]:
    """Each row's sum of violations, each column divided by ``scale`` (where it is
    > 0), +inf where ``f`` is not finite: ``Evaluation.total_violation``."""
    sm = (_passes or _kernels())[1]
    n, m = g.shape
    if scale is None:
        s = _NO_SCALE
    elif scale.shape == (m,) and scale.dtype == np.float64 and scale.flags.c_contiguous:
        s = scale
    else:
        s = np.ascontiguousarray(np.broadcast_to(scale, (m,)), dtype=np.float64)
    out = np.empty(n)
    sm(f, g, s, scale is not None, out)
    return out


def _leaf(a, lo, n):  # pragma: no cover - compiled
    """numpy's ``pairwise_sum`` of ``a[lo:lo + n]`` for ``n <= 128``, in its order."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    i = 8
    stop = n - n % 8
    while i < stop:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


def _pairwise(a, n, stack, left):  # pragma: no cover - compiled
    """numpy's ``pairwise_sum`` of ``a[:n]``: blocks of up to 128 by :func:`_leaf`,
    longer runs split into halves (the first a multiple of 8) and their sums added.

    numpy recurses; this walks the same tree with an explicit stack (numba's cache
    does not keep recursive functions): ``stack`` (64, 3) holds each pending run's
    start, length and state (0 fresh, 1 its first half under way, 2 its second),
    ``left`` (64,) the first half's sum."""
    if n <= 128:
        return _leaf_c(a, 0, n)
    top = 0
    stack[0, 0] = 0
    stack[0, 1] = n
    stack[0, 2] = 0
    ret = 0.0
    have = False  # ret is a finished run's sum, to be handed to the run above it
    while True:
        if have:
            if top < 0:
                return ret
            if stack[top, 2] == 1:  # ret is the first half's sum: start the second
                left[top] = ret
                stack[top, 2] = 2
                k = stack[top, 1]
                h = k // 2
                h -= h % 8
                top += 1
                stack[top, 0] = stack[top - 1, 0] + h
                stack[top, 1] = k - h
                stack[top, 2] = 0
                have = False
            else:  # both halves done
                ret = left[top] + ret
                top -= 1
            continue
        k = stack[top, 1]
        if k <= 128:
            ret = _leaf_c(a, stack[top, 0], k)
            top -= 1
            have = True
        else:
            h = k // 2
            h -= h % 8
            stack[top, 2] = 1
            top += 1
            stack[top, 0] = stack[top - 1, 0]
            stack[top, 1] = h
            stack[top, 2] = 0


def _flags_pass(f, g, imag, nv, im, fe):  # pragma: no cover - compiled
    """Counts and flags, row by row: a value violates where ``max(g, 0) > 0`` or NaN."""
    n, m = g.shape
    for i in range(n):
        c = 0
        bad = False
        for j in range(m):
            x = g[i, j]
            if x > 0.0 or x != x:
                c += 1
                if imag[j]:
                    bad = True
        fin = f[i] < np.inf and f[i] > -np.inf
        nv[i] = c
        im[i] = bad or not fin
        fe[i] = c == 0 and fin


def _sum_pass(f, g, scale, scaled, out):  # pragma: no cover - compiled
    """Row sums of ``max(g, 0)`` (NaN: +inf), each divided by its column's scale."""
    n, m = g.shape
    row = np.empty(m)
    stack = np.empty((64, 3), dtype=np.int64)
    left = np.empty(64)
    div = np.ones(m)
    if scaled:
        for j in range(m):
            if scale[j] > 0.0:
                div[j] = scale[j]
    for i in range(n):
        for j in range(m):
            x = g[i, j]
            if x != x:
                v = np.inf
            elif x >= 0.0:
                v = x
            else:
                v = 0.0
            row[j] = v / div[j] if scaled else v
        s = 0.0 + _pw(row, m, stack, left)
        fi = f[i]
        out[i] = s + (0.0 if (fi < np.inf and fi > -np.inf) else np.inf)
