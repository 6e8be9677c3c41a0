"""Dyad extrema along a motion in one compiled pass: assembly margins and transmission angles.

A task's constraints along its input arc (:mod:`~mechsynth.problems.task`,
``motion_assembly[J]`` and ``transmission_min/max[J]`` of each dyad outside
the input loop) read, per design, the largest assembly margin of a dyad over
the arc's positions and the least and largest transmission angle of an RRR
joint there.  In numpy each is a handful of array operations per dyad, each a
pass over (designs, positions) with its own temporaries, and at the small
batches of a local polish their fixed cost is most of an evaluation (an
eight-bar: about 0.4 ms a call, 45 % of its polish).  Here one compiled loop
reads the positions the compiled placement loop wrote
(:meth:`~mechsynth.kinematics.compile.Motion.placed`) and reduces them per
design, with no temporaries.

Bit for bit.  The numpy expressions it replaces (the task's ``_margin``, the
distance ``√(dx² + dy²)``, :func:`~mechsynth.kinematics.loops.triangle_margin`,
the RRP margin ``√max(ℓ² − radicand, 0) − ℓ``, :meth:`~mechsynth.kinematics.
compile.Motion.transmission_angle`, then ``np.max`` over the positions, or the
least and largest finite angle) are performed in their order with IEEE 754's
``+ − × ÷ √``, numpy's NaN-propagating ``maximum`` and the C library's
``atan2`` that numpy's float64 ``arctan2`` also calls; max and min are exact
whatever the order.  ``tests/test_jit.py`` holds the two equal on random
designs of every library linkage.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import jit

__all__ = ["RADICAL", "TRIANGLE", "dyad_extrema", "worst_margin"]

#: margin kinds: a triangle of the distance between two joints and two lengths
#: (``triangle_margin(|b − a|, l1, l2)``), or an RRP dyad's ``√max(ℓ² − r, 0) − ℓ``
TRIANGLE, RADICAL = 0, 1


def dyad_extrema(xy: NDArray[np.float64], rad: NDArray[np.float64],
                 margins: NDArray[np.int64], lengths: NDArray[np.float64],
                 angles: NDArray[np.int64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The largest margin and the extreme transmission angles over the positions.

    Parameters
    ----------
    xy : float64 (J, 2, p, n)
        Every joint's position at each of ``p`` positions (the compiled placement
        loop's output).
    rad : float64 (R, p, n)
        The radicands it wrote.
    margins : int64 (k, 4)
        Per margin: its kind (:data:`TRIANGLE` or :data:`RADICAL`), the joints
        ``a``, ``b`` whose distance a triangle reads, the radicand row a radical
        reads.
    lengths : float64 (k, 2, n)
        A triangle's two lengths ``l1``, ``l2``; a radical's ``ℓ`` (first row).
    angles : int64 (t, 3)
        Per RRR joint: the joint and its two parents.

    Returns
    -------
    margin : (k, n)
        The largest margin over the positions (NaN where any is NaN, as ``np.max``).
    mu_min, mu_max : (t, n)
        The least and largest finite transmission angle (NaN where none is finite).
    """
    global _nanmax_c, _positive
    if _nanmax_c is _nanmax:  # the callees compiled first (numba reads globals)
        _nanmax_c = jit.callee(_nanmax)
        _positive = jit.callee(jit.np_positive)
    serial, _ = jit.compiled(_extrema_loop)
    k, t, n = margins.shape[0], angles.shape[0], xy.shape[3]
    margin = np.empty((k, n))
    mu_min = np.empty((t, n))
    mu_max = np.empty((t, n))
    serial(xy, rad, np.ascontiguousarray(margins, dtype=np.int64),
           np.ascontiguousarray(lengths, dtype=float),
           np.ascontiguousarray(angles, dtype=np.int64), margin, mu_min, mu_max)
    return margin, mu_min, mu_max


def worst_margin(xy: NDArray[np.float64], rad: NDArray[np.float64],
                 margins: NDArray[np.int64], lengths: NDArray[np.float64]
                 ) -> NDArray[np.float64]:
    """At each position, the largest of the listed margins (:func:`dyad_extrema`'s
    ``margins`` and ``lengths``), as numpy's ``np.maximum`` of them in their order
    (NaN where any is NaN): (n, p)."""
    global _nanmax_c, _positive
    if _nanmax_c is _nanmax:
        _nanmax_c = jit.callee(_nanmax)
        _positive = jit.callee(jit.np_positive)
    serial, _ = jit.compiled(_worst_loop)
    out = np.empty((xy.shape[3], xy.shape[2]))
    serial(xy, rad, np.ascontiguousarray(margins, dtype=np.int64),
           np.ascontiguousarray(lengths, dtype=float), out)
    return out


def _nanmax(a: float, b: float) -> float:  # pragma: no cover - compiled
    """numpy's ``np.maximum(a, b)``: NaN if either is NaN."""
    if a != a:
        return a
    return a if a > b else b


_nanmax_c: Any = _nanmax
_positive: Any = jit.np_positive


def _extrema_loop(xy: Any, rad: Any, margins: Any, lengths: Any, angles: Any, margin: Any,
                  mu_min: Any, mu_max: Any) -> None:  # pragma: no cover - compiled
    """Per design and position, the expressions of the numpy path, reduced over positions."""
    p, n = xy.shape[2], xy.shape[3]
    for r in range(margins.shape[0]):
        kind, ja, jb, rr = margins[r, 0], margins[r, 1], margins[r, 2], margins[r, 3]
        for i in range(n):
            l1 = lengths[r, 0, i]
            l2 = lengths[r, 1, i]
            best = -np.inf
            nan = False  # np.max propagates NaN
            for w in range(p):
                if kind == 0:  # triangle_margin(√(dx² + dy²), l1, l2)
                    dx = xy[jb, 0, w, i] - xy[ja, 0, w, i]
                    dy = xy[jb, 1, w, i] - xy[ja, 1, w, i]
                    d = np.sqrt(dx * dx + dy * dy)
                    v = _nanmax_c(_nanmax_c(l2 - d - l1, d - l1 - l2), l1 - d - l2)
                else:  # √max(ℓ² − radicand, 0) − ℓ
                    v = np.sqrt(_positive(l1 * l1 - rad[rr, w, i])) - l1
                if v != v:
                    nan = True
                elif v > best:
                    best = v
            margin[r, i] = np.nan if nan else best
    for r in range(angles.shape[0]):
        jc, ja, jb = angles[r, 0], angles[r, 1], angles[r, 2]
        for i in range(n):
            lo = np.inf
            hi = -np.inf
            seen = False
            for w in range(p):
                cx = xy[jc, 0, w, i]
                cy = xy[jc, 1, w, i]
                ux = xy[ja, 0, w, i] - cx
                uy = xy[ja, 1, w, i] - cy
                vx = xy[jb, 0, w, i] - cx
                vy = xy[jb, 1, w, i] - cy
                mu = np.arctan2(np.abs(ux * vy - uy * vx), ux * vx + uy * vy)
                if np.isfinite(mu):
                    seen = True
                    if mu < lo:
                        lo = mu
                    if mu > hi:
                        hi = mu
            mu_min[r, i] = lo if seen else np.nan
            mu_max[r, i] = hi if seen else np.nan


def _worst_loop(xy: Any, rad: Any, margins: Any, lengths: Any,
                out: Any) -> None:  # pragma: no cover - compiled
    """Per design and position, the margins of :func:`_extrema_loop` in order, folded by
    numpy's NaN-propagating maximum."""
    p, n = xy.shape[2], xy.shape[3]
    for i in range(n):
        for w in range(p):
            g = 0.0
            for r in range(margins.shape[0]):
                kind, ja, jb, rr = margins[r, 0], margins[r, 1], margins[r, 2], margins[r, 3]
                l1 = lengths[r, 0, i]
                l2 = lengths[r, 1, i]
                if kind == 0:
                    dx = xy[jb, 0, w, i] - xy[ja, 0, w, i]
                    dy = xy[jb, 1, w, i] - xy[ja, 1, w, i]
                    d = np.sqrt(dx * dx + dy * dy)
                    v = _nanmax_c(_nanmax_c(l2 - d - l1, d - l1 - l2), l1 - d - l2)
                else:
                    v = np.sqrt(_positive(l1 * l1 - rad[rr, w, i])) - l1
                g = v if r == 0 else _nanmax_c(g, v)
            out[i, w] = g
