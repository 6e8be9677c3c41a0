"""The compiled monotone assignment of :func:`~mechsynth.kinematics.solve.solve_ordered_inputs`.

Per design, the targets are assigned to a sampled crank turn in order, at least
total squared distance, from each of a few start samples and in each allowed
direction (a dynamic programme of running minima, then a backtrack).  In numpy
this is a gather of every (design, start) window into an (m, n, c, M) array, a
loop over targets and a backtrack over the same; here one compiled loop per
design, over starts, directions, targets and samples, with no array larger than
one design's table (m, M).

Same operations, same order, same tie-breaking as the numpy steps it replaces
(running minimum then one addition per table entry, the first minimum on ties,
a direction or start replacing the best only if strictly cheaper), so it returns
the same assignment and the same inputs to the bit (``tests/test_jit.py``).
Which runs is decided as for the placements (:func:`~mechsynth.kinematics.jit.
use_compiled`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import jit

__all__ = ["ordered_assignment"]


def ordered_assignment(px: NDArray[np.float64], py: NDArray[np.float64],
                       z: NDArray[np.complex128], cand: NDArray[np.intp],
                       dirs: tuple[float, ...], grid: NDArray[np.float64], h: float
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The cheapest ordered assignment per design.

    Parameters
    ----------
    px, py : float64 (n, M)
        The tracked point at each sample of the turn (NaN where the linkage does
        not assemble).  The squared distance of target k at sample w is
        ``(px − x_k)² + (py − y_k)²`` as :func:`~mechsynth.kinematics.solve._d2`
        computes it, inf where not finite.
    z : complex (m,)
        The targets.
    cand : int (n, c)
        The start samples of the first target, per design.
    dirs : tuple of +1.0 / −1.0
        The directions tried, in order.
    grid : float64 (M,)
        The samples' inputs; ``h`` their step.

    Returns
    -------
    cost : (n,)
        Least total squared distance (inf where no direction gave a finite one).
    T : (n, m)
        The inputs of that assignment, unwrapped from its start:
        ``grid[start] + direction·h·w``.
    direction : (n,)
        +1 or −1 (+1 where none was finite).
    """
    serial, parallel = jit.compiled(_assign_loop)
    n, M = px.shape
    m = z.size
    kernel = parallel if jit.parallel_ok(n * m * M // 20) else serial
    cost = np.full(n, np.inf)
    T = np.zeros((n, m))
    direction = np.ones(n)
    kernel(np.ascontiguousarray(px, dtype=float), np.ascontiguousarray(py, dtype=float),
           np.ascontiguousarray(z.real, dtype=float), np.ascontiguousarray(z.imag, dtype=float),
           np.ascontiguousarray(cand, dtype=np.int64), np.asarray(dirs, dtype=float),
           np.ascontiguousarray(grid, dtype=float), float(h), cost, T, direction)
    return cost, T, direction


def _assign_loop(px, py, tx, ty, cand, dirs, grid, h, best_cost, best_T,
                 best_dir):  # pragma: no cover - compiled
    """Per design (threads over designs): its distance table, then for each direction
    the table of every start, the cheapest start, its backtrack; the cheapest direction
    wins (strictly)."""
    n, M = px.shape
    m = tx.shape[0]
    c = cand.shape[1]
    for i in jit.prange(n):
        D = np.empty((m, M))
        for k in range(m):
            for w in range(M):
                d = px[i, w] - tx[k]
                d = d * d
                e = py[i, w] - ty[k]
                d = d + e * e
                D[k, w] = d if np.isfinite(d) else np.inf
        C = np.empty((c, m, M))
        wk = np.empty(m, dtype=np.int64)
        for si in range(dirs.shape[0]):
            s = dirs[si]
            # the table of each start j: target k at window sample w is the turn's
            # sample (j + w) mod M (counter-clockwise) or (j − w) mod M (clockwise)
            for ci in range(c):
                j = cand[i, ci]
                for w in range(M):
                    C[ci, 0, w] = np.inf
                C[ci, 0, 0] = D[0, j]
                for k in range(1, m):
                    run = np.inf
                    idx = j
                    for w in range(M):  # np.minimum.accumulate, then += E[k]
                        prev = C[ci, k - 1, w]
                        if w == 0 or prev < run:
                            run = prev
                        C[ci, k, w] = run + D[k, idx]
                        if s > 0:
                            idx = idx + 1 if idx < M - 1 else 0
                        else:
                            idx = idx - 1 if idx > 0 else M - 1
            # the cheapest start (the first on ties), its cost the table's last-row minimum
            ic = 0
            cst = np.inf
            for ci in range(c):
                low = C[ci, m - 1, 0]
                for w in range(1, M):
                    if C[ci, m - 1, w] < low:
                        low = C[ci, m - 1, w]
                if ci == 0 or low < cst:
                    cst = low
                    ic = ci
            # backtrack: the first minimum of row k − 1 at or before target k's sample
            last = 0
            for w in range(1, M):
                if C[ic, m - 1, w] < C[ic, m - 1, last]:
                    last = w
            wk[m - 1] = last
            for k in range(m - 2, -1, -1):
                bw = 0
                for w in range(1, wk[k + 1] + 1):
                    if C[ic, k, w] < C[ic, k, bw]:
                        bw = w
                wk[k] = bw
            if cst < best_cost[i]:
                best_cost[i] = cst
                start = grid[cand[i, ic]]
                sh = s * h
                for k in range(m):
                    best_T[i, k] = start + sh * wk[k]
                best_dir[i] = s
