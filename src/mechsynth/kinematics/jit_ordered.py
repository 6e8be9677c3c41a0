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

from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import jit

__all__ = ["NEWTON_CHUNK", "ordered_assignment", "ordered_newton"]


def ordered_assignment(px: NDArray[np.float64], py: NDArray[np.float64],
                       z: NDArray[np.complex128], starts: int,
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
    starts : int
        Start samples of the first target tried per design: its distance's ``starts``
        least local minima (cyclic neighbours, ``<=`` both, finite), the first index
        on ties, then the first other samples where fewer are found, as the numpy
        path's stable ``argsort`` of those keys picks them.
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
           min(int(starts), M), np.asarray(dirs, dtype=float),
           np.ascontiguousarray(grid, dtype=float), float(h), cost, T, direction)
    return cost, T, direction


def _assign_loop(px, py, tx, ty, c, dirs, grid, h, best_cost, best_T,
                 best_dir):  # pragma: no cover - compiled
    """Per design (threads over designs): its distance table, its start samples, then
    for each direction the table of every start, the cheapest start, its backtrack; the
    cheapest direction wins (strictly)."""
    n, M = px.shape
    m = tx.shape[0]
    for i in jit.prange(n):
        D = np.empty((m, M))
        for k in range(m):
            for w in range(M):
                d = px[i, w] - tx[k]
                d = d * d
                e = py[i, w] - ty[k]
                d = d + e * e
                D[k, w] = d if np.isfinite(d) else np.inf
        # the start samples: the c least local minima of the first target's distance
        key = np.empty(M)
        for w in range(M):
            d0 = D[0, w]
            prev = D[0, w - 1] if w > 0 else D[0, M - 1]
            nxt = D[0, w + 1] if w < M - 1 else D[0, 0]
            key[w] = d0 if (d0 <= prev and d0 <= nxt and np.isfinite(d0)) else np.inf
        cand = np.empty(c, dtype=np.int64)
        used = np.zeros(M, dtype=np.bool_)
        for ci in range(c):
            bw = -1
            for w in range(M):
                if not used[w] and (bw < 0 or key[w] < key[bw]):
                    bw = w
            used[bw] = True
            cand[ci] = bw
        # a start's cost is at least its first target's distance plus every other
        # target's least distance anywhere on the turn: a start whose bound exceeds
        # the best cost so far (by more than the sums' rounding) cannot win, strictly,
        # within its direction or overall, and its table is skipped (exact)
        rest = 0.0
        for k in range(1, m):
            low = np.inf
            for w in range(M):
                if D[k, w] < low:
                    low = D[k, w]
            rest += low
        C = np.empty((c, m, M))
        done = np.zeros(c, dtype=np.bool_)
        wk = np.empty(m, dtype=np.int64)
        for si in range(dirs.shape[0]):
            s = dirs[si]
            # the table of each start j: target k at window sample w is the turn's
            # sample (j + w) mod M (counter-clockwise) or (j − w) mod M (clockwise)
            for ci in range(c):
                j = cand[ci]
                done[ci] = not (D[0, j] + rest > best_cost[i] * (1.0 + 1e-12))
                if not done[ci]:
                    continue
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
                low = np.inf
                if done[ci]:
                    low = C[ci, m - 1, 0]
                    for w in range(1, M):
                        if C[ci, m - 1, w] < low:
                            low = C[ci, m - 1, w]
                if ci == 0 or low < cst:
                    cst = low
                    ic = ci
            if not cst < best_cost[i]:
                continue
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
            best_cost[i] = cst
            start = grid[cand[ic]]
            sh = s * h
            for k in range(m):
                best_T[i, k] = start + sh * wk[k]
            best_dir[i] = s


#: designs per block of the compiled Newton steps (their placements in one call)
NEWTON_CHUNK = 64


def ordered_newton(bound: Any, point: str, T: NDArray[np.float64], tx: NDArray[np.float64],
                   ty: NDArray[np.float64], deltas: list[float], h: float
                   ) -> NDArray[np.float64] | None:
    """The Newton steps of :func:`~mechsynth.kinematics.solve.solve_ordered_inputs` in
    one compiled loop, or None where the program is not one the loop places.

    For each finite-difference step ``dl`` of ``deltas`` in turn: the squared distance
    of the tracked point to its target at ``T − dl``, ``T``, ``T + dl``; a Newton step
    (within ``±h``) where all three are finite and the curvature positive; the step
    kept where the distance there is lower.  As in numpy, the steps stop for every
    design once no (design, target) pair of the population has a step.  The designs'
    placements are the description's compiled loop (:func:`~mechsynth.kinematics.
    jit._place_loop`), blocks of :data:`NEWTON_CHUNK` designs a call, every operation
    the numpy path's in its order, so ``T`` comes back the same to the bit.

    Parameters
    ----------
    bound : BoundProgram
        The designs, bound (``program.bind(X)``).
    point : str
        The tracked joint.
    T : float64 (n, m)
        The inputs of the assignment (not modified).
    tx, ty : float64 (m,)
        The targets.
    deltas : list of float
        The finite-difference steps, in order.
    h : float
        The sample step (a Newton step's bound).
    """
    from .compile import BoundProgram

    if not isinstance(bound, BoundProgram) or point not in bound.program.joints:
        return None  # pragma: no cover - other program protocols keep the numpy steps
    prog = bound.program
    tab, sxy, const, phase = bound.instructions()
    serial = _newton_kernel()
    out = np.array(T, dtype=float, order="C")
    serial(tab.ops, tab.static_rows, np.ascontiguousarray(sxy), np.ascontiguousarray(const),
           np.zeros(1) if phase is None else np.ascontiguousarray(phase), phase is not None,
           tab.n_rad, tab.n_aux, len(prog.joints), prog.joints.index(point),
           np.ascontiguousarray(tx, dtype=float), np.ascontiguousarray(ty, dtype=float),
           np.asarray(deltas, dtype=float), float(h), NEWTON_CHUNK, out)
    return out


def _newton_kernel() -> Any:
    """The serial compiled :func:`_newton_loop`, its callees compiled first."""
    global _place, _d2
    if _place is jit._place_loop:
        _place = jit.callee(jit._place_loop)
        _d2 = jit.callee(_d2_at)
    return jit.compiled(_newton_loop)[0]


def _d2_at(x, y, tx, ty):  # pragma: no cover - compiled
    """``solve._d2`` of one element: ``(x − tx)² + (y − ty)²``, inf where not finite."""
    d = x - tx
    d = d * d
    e = y - ty
    d = d + e * e
    if not np.isfinite(d):
        d = np.inf
    return d


def _newton_loop(ops, sr, sxy, const, ph, has, n_rad, n_aux, n_joints, jt, tx, ty, deltas,
                 h, chunk, T):  # pragma: no cover - compiled
    """The compiled Newton steps (see :func:`ordered_newton`); updates ``T`` (n, m)."""
    n, m = T.shape
    one = n - n + 1  # the inputs per design (ci = 1), not a compile-time literal
    P = np.empty((n_joints, 2, 3 * m, chunk))
    rad = np.empty((n_rad, 3 * m, chunk))
    aux = np.empty((n_aux, 2, 3 * m, chunk))
    q = np.empty((3 * m, chunk))
    steps = np.empty((n, m))
    oks = np.empty((n, m), dtype=np.bool_)
    f0s = np.empty((n, m))  # the distance at T: placed once, then carried from each check
    for it in range(deltas.shape[0]):
        dl = deltas[it]
        npos = 3 * m if it == 0 else 2 * m  # T − dl, (T,) T + dl
        lo = m if it == 0 else 0  # where T + dl starts: after T, or right after T − dl
        # the derivatives at T: one pass over every design, then whether any step exists
        anyok = False
        for i0 in range(0, n, chunk):
            i1 = min(n, i0 + chunk)
            nc = i1 - i0
            for k in range(m):
                for c in range(nc):
                    t = T[i0 + c, k]
                    q[k, c] = t - dl
                    if it == 0:
                        q[m + k, c] = t
                    q[lo + m + k, c] = t + dl
            _place(ops, sr, np.ascontiguousarray(sxy[:, :, i0:i1]),
                   np.ascontiguousarray(const[:, i0:i1]), q[:npos, :nc], one,
                   np.ascontiguousarray(ph[i0:i1] if has else ph[0:1]), has,
                   P[:, :, :npos, :nc], rad[:, :npos, :nc], aux[:, :, :npos, :nc], 256)
            for k in range(m):
                for c in range(nc):
                    fm = _d2(P[jt, 0, k, c], P[jt, 1, k, c], tx[k], ty[k])
                    if it == 0:
                        fc = _d2(P[jt, 0, m + k, c], P[jt, 1, m + k, c], tx[k], ty[k])
                        f0s[i0 + c, k] = fc
                    else:
                        fc = f0s[i0 + c, k]
                    fp = _d2(P[jt, 0, lo + m + k, c], P[jt, 1, lo + m + k, c], tx[k], ty[k])
                    ok = np.isfinite(fm) and np.isfinite(fc) and np.isfinite(fp)
                    g2 = (fm - 2.0 * fc + fp) / (dl * dl)
                    ok = ok and (g2 > 0.0) and np.isfinite(g2)
                    g1 = (fp - fm) / (2.0 * dl)
                    st = -g1 / g2 if ok else 0.0
                    if st < -h:
                        st = -h
                    elif st > h:
                        st = h
                    steps[i0 + c, k] = st
                    oks[i0 + c, k] = ok
                    anyok = anyok or ok
        if not anyok:
            break
        # the steps taken where the distance there is lower (that distance carried)
        for i0 in range(0, n, chunk):
            i1 = min(n, i0 + chunk)
            nc = i1 - i0
            for k in range(m):
                for c in range(nc):
                    q[k, c] = T[i0 + c, k] + steps[i0 + c, k]
            _place(ops, sr, np.ascontiguousarray(sxy[:, :, i0:i1]),
                   np.ascontiguousarray(const[:, i0:i1]), q[:m, :nc], one,
                   np.ascontiguousarray(ph[i0:i1] if has else ph[0:1]), has,
                   P[:, :, :m, :nc], rad[:, :m, :nc], aux[:, :, :m, :nc], 256)
            for k in range(m):
                for c in range(nc):
                    i = i0 + c
                    q0 = _d2(P[jt, 0, k, c], P[jt, 1, k, c], tx[k], ty[k])
                    if oks[i, k] and q0 < f0s[i, k]:
                        T[i, k] = q[k, c]
                        f0s[i, k] = q0


#: the kernel's callees (the placement loop, the squared distance), compiled first
_place: Any = jit._place_loop
_d2: Any = _d2_at
