"""The biped's solved crank angles in one compiled pass (numba), bit for bit the numpy path.

With ``cranks = "solved"`` every evaluation of
:class:`~mechsynth.problems.biped.BipedProblem` first finds, per design and
gait point, the crank angle whose foot comes closest to the point among those
that meet the position's own constraints (:meth:`~mechsynth.problems.biped.
BipedProblem.solve_cranks`): a sampled crank turn, the parabola and two Newton
steps from the best sample, two Newton steps from the closest sample, and the
sectioning towards the constraint edges of the turn.  In numpy that is
:func:`~mechsynth.kinematics.solve.solve_inputs` and the problem's edge
section: some three hundred array operations a call, over (designs, points,
samples) arrays, plus eight evaluations of the leg; it is the default biped
run's hot path, and at the small populations late in a run (1–20 designs) the
fixed cost of those calls (about 2 ms) is most of it.

:func:`cranks_pass` does all of it per design in one compiled loop.  The leg
is placed by the compiled placement loop of the linkage description itself
(:func:`~mechsynth.kinematics.jit._place_loop`, run on one design's constants:
the instruction table of the description, so nothing about the leg's geometry
is restated here), then the position constraints (the radicands of eq. 59,
the morphology of eq. 56, and the five-bar transmission of eq. 54 at the
stance set: :meth:`~mechsynth.problems.biped.BipedProblem.crank_penalty`) and
the search's steps, in the numpy path's order.

Bit for bit.  Every expression performs the numpy path's operations in its
order (the squared distances, the scores ``offset + violation``, the parabola
and Newton steps with their clips, ``arctan2`` of the C library that numpy's
float64 function also calls, numpy's float remainder), with IEEE 754's
correctly rounded ``+ − × ÷ √`` and no fused multiply-add; ``argmin`` is
numpy's (the first of equal minima).  So which path ran never changes a
result; ``tests/test_biped_kernel.py`` holds the two equal, element for
element, on random and near-feasible designs of every circuit.  Which path
runs follows the kinematics backend (:func:`~mechsynth.kinematics.jit.
use_compiled`, ``auto`` by cost).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kinematics import jit
from ..kinematics.solve import input_grid

__all__ = ["CALL_WORK", "CHUNK", "CONTEXT_WORK", "context", "context_pass", "cranks_pass", "solve"]

#: the fixed numpy cost of one solved-cranks call (about 2 ms), in the joint positions
#: of :data:`~mechsynth.kinematics.jit.AUTO_AFTER` (about 25 ns each).
CALL_WORK = 80_000
#: the fixed numpy cost of one context call (binding aside, about 0.2 ms)
CONTEXT_WORK = 8_000
#: designs placed together (their search steps in lockstep, so that each placement
#: loop runs over a block of designs, as the description's loop is written for)
CHUNK = 32
#: the joints the pass reads, in this order
_JOINTS = ("E", "P4", "P8", "P11", "Q", "P6", "O8")
_RADICANDS = ("P4", "P8", "P11")


def solve(leg: Any, X: NDArray[np.float64], tx: NDArray[np.float64], ty: NDArray[np.float64],
          classes: NDArray[np.intp], *, samples: int, offset: float, newton: int,
          delta: float, sections: int, points: int, floor: float, limits: tuple[float, float],
          bound: Any = None) -> NDArray[np.float64] | None:
    """The solved crank angles (n, m) in [0, 2π) from the compiled pass, or None for the
    numpy path.

    Parameters
    ----------
    leg : LegProgram
        The leg (:class:`~mechsynth.kinematics.legs.LegProgram`).
    X : float64 (n, >= 16)
        The designs (the leg's 16 columns first).
    tx : float64 (n, m)
        The gait points' x, shifted by each design's ``x_ini``.
    ty : float64 (m,)
        Their y.
    classes : int (m,)
        1 where the point is in the stance set (the five-bar transmission counts).
    samples, offset, newton, delta
        As :func:`~mechsynth.kinematics.solve.solve_inputs` (the biped's values).
    sections, points
        The edge section's steps and points per step.
    floor : float
        The morphology floor (eq. 56).
    limits : (float, float)
        ``2π − 3π/4`` and ``π/4 − 2π``: the five-bar transmission bounds on
        ``θ12 − θ11`` (eq. 54).
    bound : BoundLeg, optional
        The designs' dimensions already bound (``leg.bind(X[:, :16])``).

    Returns
    -------
    ndarray (n, m) or None
        None where the backend says numpy (or the leg's programs are not the
        shape this pass reads).
    """
    n, m = tx.shape
    if not jit.use_compiled(n * samples * m * 3 + CALL_WORK, "biped_cranks"):
        return None
    if bound is None:
        bound = leg.bind(X[:, :16])
    got = _parts(leg, bound)
    grid, h, periodic, _ = input_grid(leg, samples)
    if got is None or not periodic:  # pragma: no cover - the leg's crank turns fully
        return None
    jidx, ridx, parts = got
    frac = np.arange(1, points + 1) / (points + 1.0)
    signs = leg.signs
    out = np.empty((n, m))
    kernel = _kernels()[0]
    cls = np.ascontiguousarray(classes, dtype=np.int64)
    for tab, sxy, const, phase, has, idx in parts:
        rows_ = np.arange(n) if idx is None else idx

        def run(a: int, b: int, tab: Any = tab, sxy: Any = sxy, const: Any = const,
                phase: Any = phase, has: bool = has, rows_: Any = rows_) -> None:
            sel = rows_[a:b]
            res = np.empty((b - a, m))
            kernel(tab.ops, tab.static_rows, np.ascontiguousarray(sxy[:, :, a:b]),
                   np.ascontiguousarray(const[:, a:b]), phase[a:b] if has else phase, has,
                   jidx, ridx, tab.n_rad, len(leg.program.joints), X[sel, 10], X[sel, 11],
                   float(floor), signs.s7 == signs.s8, signs.s11 == -signs.s12,
                   float(limits[0]), float(limits[1]), np.ascontiguousarray(tx[sel]),
                   np.ascontiguousarray(ty), cls, grid, float(h), float(delta), float(offset),
                   int(newton), int(sections), frac, CHUNK, res)
            out[sel] = res

        _split(rows_.size, run)
    return out


def _split(n: int, run: Any) -> None:
    """``run(a, b)`` over the designs ``a:b`` of ``n``: at once, or, with
    ``MECHSYNTH_THREADS`` > 1 and at least :data:`PARALLEL_DESIGNS` designs per thread,
    on that many threads, each a contiguous share of equal size (the serial kernel,
    which releases the GIL; each design is computed by one thread alone, so the results
    do not depend on the split).

    A share need not fill a lockstep block of :data:`CHUNK`: a design costs about
    50 µs here, so even a late L-SHADE generation of 8–40 designs is worth sharing
    (the pool's hand-over costs tens of µs).  Measured, ``mechsynth run biped
    --no-plot`` with ``MECHSYNTH_THREADS=2``: 19.3 s, against 24.9 s on one thread
    and 24.9 s when only calls of at least 128 designs were shared.
    """
    k = jit.threads()
    if k < 2 or n < PARALLEL_DESIGNS * k or not jit.parallel_ok(jit.PARALLEL_MIN):
        run(0, n)
        return
    global _pool
    if _pool is None:
        from concurrent.futures import ThreadPoolExecutor

        _pool = ThreadPoolExecutor(k, thread_name_prefix="mechsynth-biped")
    step = -(-n // k)
    futures = [_pool.submit(run, a, min(n, a + step)) for a in range(0, n, step)]
    for f in futures:
        f.result()


#: Fewest designs per thread for a call to be shared (:func:`_split`).
PARALLEL_DESIGNS = 4
_pool: Any = None


def context(bound: Any, T: NDArray[np.float64], stance: NDArray[np.intp]
            ) -> tuple[NDArray[np.float64], ...] | None:
    """What the biped's constraints read at the designs' own crank angles, from the
    compiled pass, or None for the numpy path.

    Parameters
    ----------
    bound : BoundLeg
        The designs' dimensions, bound (:meth:`~mechsynth.kinematics.legs.LegProgram.bind`).
    T : float64 (n, m)
        Each design's crank angles θ2^1 … θ2^m.
    stance : int (s,)
        The stance positions (where ``θ12 − θ11`` is read).

    Returns
    -------
    (ex, ey, −radicand P4, −radicand P8, −radicand P11, θ12 − θ11, y P4, y P8, y P11)
        Arrays (n, m), the offset (n, s); None where the backend says numpy.
    """
    n, m = T.shape
    if not jit.use_compiled(n * m * 9 + CONTEXT_WORK, "biped_context"):
        return None
    leg = bound.leg
    got = _parts(leg, bound)
    if got is None:  # pragma: no cover - the leg's programs are the shape read here
        return None
    jidx, ridx, parts = got
    stance = np.ascontiguousarray(stance, dtype=np.int64)
    # positions-first memory, as the program's motion arrays are (a row sum over the
    # positions, the objective's einsum, then adds in the same order)
    outs = [np.empty((m, n)).T for _ in range(5)]
    outs.insert(5, np.empty((stance.size, n)).T)
    outs += [np.empty((m, n)).T for _ in range(3)]
    X = bound.X
    kernel = _context_kernels()[0]
    signs = leg.signs
    for tab, sxy, const, phase, has, idx in parts:
        rows_ = np.arange(n) if idx is None else idx

        def run(a: int, b: int, tab: Any = tab, sxy: Any = sxy, const: Any = const,
                phase: Any = phase, has: bool = has, rows_: Any = rows_) -> None:
            sel = rows_[a:b]
            res = [np.empty((o.shape[1], b - a)).T for o in outs]
            kernel(tab.ops, tab.static_rows, np.ascontiguousarray(sxy[:, :, a:b]),
                   np.ascontiguousarray(const[:, a:b]), phase[a:b] if has else phase, has,
                   jidx, ridx, tab.n_rad, len(leg.program.joints), X[sel, 10], X[sel, 11],
                   signs.s7 == signs.s8, signs.s11 == -signs.s12, np.ascontiguousarray(T[sel]),
                   stance, CHUNK, *res)
            for o, r in zip(outs, res, strict=True):
                o[sel] = r

        _split(rows_.size, run)
    return tuple(outs)


def _parts(leg: Any, bound: Any) -> tuple[Any, Any, list[tuple[Any, ...]]] | None:
    """The joints' and radicands' indices the passes read, and per program of the leg
    the designs it places: ``(table, static joints, constants, phase, has_phase,
    rows)`` with the per-design arrays in the order of ``rows`` (None: every design).
    The flat-triangle designs run the frame-point program (:class:`~mechsynth.
    kinematics.legs.BoundLeg`), the others the main one.  None where the programs
    are not the shape the passes read."""
    main, flat, rows = bound.instructions()
    if main[0].n_aux or leg.program.input_kind != "crank":  # pragma: no cover
        return None
    if flat is not None and (leg._flat.joints != leg.program.joints or flat[0].n_aux
                             or flat[0].rad_names != main[0].rad_names):
        return None  # pragma: no cover - the leg's two programs agree
    jidx = np.array([leg.program.joints.index(j) for j in _JOINTS], dtype=np.int64)
    ridx = np.array([main[0].rad_names.index(r) for r in _RADICANDS], dtype=np.int64)

    def part(c: tuple[Any, ...], idx: Any, gather: bool) -> tuple[Any, ...]:
        tab, sxy, const, phase = c
        if gather:
            sxy, const = sxy[:, :, idx], const[:, idx]
            phase = None if phase is None else phase[idx]
        return (tab, np.ascontiguousarray(sxy), np.ascontiguousarray(const),
                np.zeros(1) if phase is None else np.ascontiguousarray(phase),
                phase is not None, idx)

    if flat is None:
        return jidx, ridx, [part(main, None, False)]
    keep = np.setdiff1d(np.arange(bound.n), rows)
    parts = [part(main, keep, True)] if keep.size else []
    return jidx, ridx, [*parts, part(flat, rows, False)]


def _kernels() -> tuple[Any, Any]:
    """The compiled variants of :func:`cranks_pass`, its callees compiled first (each
    before the functions that call it: numba reads a global when it compiles)."""
    global _place, _remainder, _pos, _score, _clip, _leg_at, _gather, _foot, _offset
    if _remainder is jit.np_remainder:
        _place = jit.callee(jit._place_loop)
        _remainder = jit.callee(jit.np_remainder)
        _pos = jit.callee(jit.np_positive)
        _foot = jit.callee(_foot_xy)
        _offset = jit.callee(_theta_offset)
        _score = jit.callee(_score_at)
        _clip = jit.callee(_clip_to)
        _leg_at = jit.callee(_leg_motion)
        _gather = jit.callee(_gather_columns)
    return jit.compiled(cranks_pass)


def _context_kernels() -> tuple[Any, Any]:
    """The compiled variants of :func:`context_pass` (its callees compiled first)."""
    _kernels()
    return jit.compiled(context_pass)


def _foot_xy(P, t, c, jidx, mirror7):  # pragma: no cover - compiled
    """The foot E (LegMotion.x["E"], y["E"]) at position ``t`` of design ``c`` of ``P``:
    with θ7's other root (``mirror7``) moved by P8' − P8 (legs.mirror of P8 in P6–O8)."""
    je, j8, j6, jo8 = jidx[0], jidx[2], jidx[5], jidx[6]
    exv = P[je, 0, t, c]
    eyv = P[je, 1, t, c]
    if mirror7:
        p8x = P[j8, 0, t, c]
        p8y = P[j8, 1, t, c]
        ax = P[j6, 0, t, c]
        ay = P[j6, 1, t, c]
        dx = P[jo8, 0, t, c] - ax
        dy = P[jo8, 1, t, c] - ay
        ux = p8x - ax
        uy = p8y - ay
        s = 2.0 * (ux * dx + uy * dy) / (dx * dx + dy * dy)
        exv = exv + ((ax + s * dx - ux) - p8x)
        eyv = eyv + ((ay + s * dy - uy) - p8y)
    return exv, eyv


def _theta_offset(P, t, c, jidx, l11, l12, direct11):  # pragma: no cover - compiled
    """``θ12 − θ11`` from the raw angles (LegMotion.mu5_offset, theta12_theta11) at
    position ``t`` of design ``c``; ``direct11`` False: θ11's other root (P11 mirrored
    in the line Q–P8)."""
    j8, j11, jq = jidx[2], jidx[3], jidx[4]
    two_pi = 2.0 * np.pi
    p8x = P[j8, 0, t, c]
    p8y = P[j8, 1, t, c]
    qx = P[jq, 0, t, c]
    qy = P[jq, 1, t, c]
    px = P[j11, 0, t, c]
    py = P[j11, 1, t, c]
    k5 = l12 * l12 - l11 * l11  # BoundLeg.five_constants
    wx = p8x - qx
    wy = p8y - qy
    ww = wx * wx + wy * wy
    x12 = (ww + k5) - (2.0 * l12) * wx
    x11 = (ww - k5) + (2.0 * l11) * wx
    if direct11:
        bx = px - qx
        by = py - qy
    else:
        ux = px - qx
        uy = py - qy
        s = 2.0 * (ux * wx + uy * wy) / (wx * wx + wy * wy)
        bx = (qx + s * wx - ux) - qx
        by = (qy + s * wy - uy) - qy
    t12 = np.arctan2(py - p8y, px - p8x)
    if x12 < 0.0:
        t12 = t12 - np.copysign(two_pi, t12)
    t11 = np.arctan2(by, bx)
    if x11 < 0.0:
        t11 = t11 - np.copysign(two_pi, t11)
    return t12 - t11


def _leg_motion(prog, stat, const, ph, q, p, ci, rows1, cols1, l11s, l12s, leg,
                buf):  # pragma: no cover - compiled
    """The foot and the two penalty classes of a block of designs at the inputs ``q[:p]``
    (``ci`` 0: column 0 for every design, 1: one column per design):
    :class:`~mechsynth.kinematics.legs.LegMotion` and
    :meth:`~mechsynth.problems.biped.BipedProblem.crank_penalty`, element for element.
    The stance class (``pen1``, two ``arctan2`` more) only where a row of ``rows1`` or a
    column of ``cols1`` asks for it (NaN elsewhere, never read).  ``prog``: the
    instruction table; ``buf``: the work arrays (joints, radicands, directions) and the
    outputs (foot, penalties); ``leg``: the joints' and radicands' indices, the
    morphology floor, the circuit flags and the transmission bounds
    (:func:`cranks_pass`)."""
    ops, sr, has = prog
    P, rad, aux, ex, ey, pen0, pen1 = buf
    jidx, ridx, floor, mirror7, direct11, lim_hi, lim_lo = leg
    nc = stat.shape[2]
    _place(ops, sr, stat, const, q[:p], ci, ph, has, P[:, :, :p, :nc], rad[:, :p, :nc],
           aux[:, :, :p, :nc], 256)
    j4, j8, j11 = jidx[1], jidx[2], jidx[3]
    r4, r8, r11 = ridx[0], ridx[1], ridx[2]
    for t in range(p):
        for c in range(nc):
            exv, eyv = _foot(P, t, c, jidx, mirror7)
            ex[t, c] = exv
            ey[t, c] = eyv
            # radicands (eq. 59) and morphology (eq. 56), as crank_penalty sums them
            v = _pos(-rad[r4, t, c]) + _pos(-rad[r8, t, c])
            v = v + _pos(-rad[r11, t, c])
            v = v + (_pos(floor - P[j4, 1, t, c]) + _pos(floor - P[j8, 1, t, c]))
            v = v + _pos(floor - P[j11, 1, t, c])
            if not (np.isfinite(exv) and np.isfinite(eyv) and np.isfinite(v)):
                v = np.inf
            pen0[t, c] = v
            if not (rows1[t] or cols1[c]):
                pen1[t, c] = np.nan
                continue
            # the five-bar's transmission (eq. 54) on θ12 − θ11
            dth = _offset(P, t, c, jidx, l11s[c], l12s[c], direct11)
            vs = _pos(dth + lim_hi)
            vs = vs + _pos(lim_lo - dth)
            if not np.isfinite(vs):
                vs = np.inf
            pen1[t, c] = v + vs


def context_pass(ops, sr, sxy, const, ph, has, jidx, ridx, n_rad, n_joints, l11s, l12s,
                 mirror7, direct11, T, stance, chunk, ex, ey, nr4, nr8, nr11, dth, y4, y8,
                 y11):  # pragma: no cover - compiled
    """The leg at each design's own crank angles ``T`` (n, m), in blocks of ``chunk``
    designs: the foot, the negated radicands (eq. 59), the morphology heights (eq. 56)
    and ``θ12 − θ11`` at the stance positions (n, len(stance)), as
    :meth:`~mechsynth.problems.biped.BipedProblem._context` reads them."""
    n, m = T.shape
    ns = stance.shape[0]
    nb = (n + chunk - 1) // chunk
    j4, j8, j11 = jidx[1], jidx[2], jidx[3]
    r4, r8, r11 = ridx[0], ridx[1], ridx[2]
    for b in jit.prange(nb):
        i0 = b * chunk
        i1 = min(n, i0 + chunk)
        nc = i1 - i0
        P = np.empty((n_joints, 2, m, nc))
        rad = np.empty((n_rad, m, nc))
        aux = np.empty((0, 2, m, nc))
        q = np.empty((m, nc))
        for t in range(m):
            for c in range(nc):
                q[t, c] = T[i0 + c, t]
        _place(ops, sr, sxy[:, :, i0:i1], const[:, i0:i1], q, 1, ph[i0:i1] if has else ph[0:1],
               has, P, rad, aux, 256)
        for c in range(nc):
            i = i0 + c
            for t in range(m):
                exv, eyv = _foot(P, t, c, jidx, mirror7)
                ex[i, t] = exv
                ey[i, t] = eyv
                nr4[i, t] = -rad[r4, t, c]
                nr8[i, t] = -rad[r8, t, c]
                nr11[i, t] = -rad[r11, t, c]
                y4[i, t] = P[j4, 1, t, c]
                y8[i, t] = P[j8, 1, t, c]
                y11[i, t] = P[j11, 1, t, c]
            for u in range(ns):
                dth[i, u] = _offset(P, stance[u], c, jidx, l11s[i], l12s[i], direct11)


def _score_at(exv, eyv, tx, ty, viol, off):  # pragma: no cover - compiled
    """(score, squared distance) of one foot position (solve._score)."""
    d = exv - tx
    d = d * d
    e = eyv - ty
    d = d + e * e
    if not np.isfinite(d):
        d = np.inf
    if viol > 0.0:
        return off + viol, d
    return d, d


def _clip_to(v, h):  # pragma: no cover - compiled
    """``np.clip(v, -h, h)`` of a number (not NaN)."""
    if v < -h:
        return -h
    if v > h:
        return h
    return v


def _gather_columns(stat, cst, phs, has, l11, l12, cols, n):  # pragma: no cover - compiled
    """The per-design inputs of the placement loop for the columns ``cols[:n]`` (each a
    design of the block): one column per (design, point) pair of a compressed list."""
    stat_g = np.empty((stat.shape[0], 2, n))
    cst_g = np.empty((cst.shape[0], n))
    ph_g = np.empty(n if has else 1)
    if not has:
        ph_g[0] = phs[0]
    l11_g = np.empty(n)
    l12_g = np.empty(n)
    for u in range(n):
        c = cols[u]
        for j in range(stat.shape[0]):
            stat_g[j, 0, u] = stat[j, 0, c]
            stat_g[j, 1, u] = stat[j, 1, c]
        for r in range(cst.shape[0]):
            cst_g[r, u] = cst[r, c]
        if has:
            ph_g[u] = phs[c]
        l11_g[u] = l11[c]
        l12_g[u] = l12[c]
    return stat_g, cst_g, ph_g, l11_g, l12_g


#: the kernel's callees (the description's placement loop, numpy's remainder and
#: maximum(x, 0), and the helpers above): compiled once the kernel is
_place: Any = jit._place_loop
_remainder: Any = jit.np_remainder
_pos: Any = jit.np_positive
_score: Any = _score_at
_clip: Any = _clip_to
_foot: Any = _foot_xy
_offset: Any = _theta_offset
_leg_at: Any = _leg_motion
_gather: Any = _gather_columns


def cranks_pass(ops, sr, sxy, const, ph, has, jidx, ridx, n_rad, n_joints, l11s, l12s, floor,
                mirror7, direct11, lim_hi, lim_lo, tx, ty, cls, grid, h, dl, off, newton,
                sections, frac, chunk, out):  # pragma: no cover - compiled
    """The compiled loop (numba; plain Python runs it too, slowly): blocks of ``chunk``
    designs, their search steps in lockstep.

    Steps 1–3 of :func:`~mechsynth.kinematics.solve.solve_inputs` (``polish=0``, a
    crank's full turn) and :meth:`~mechsynth.problems.biped.BipedProblem._edge_section`,
    then the wrap into [0, 2π); writes ``out`` (n, m).  Each step places the block's
    designs in one call of the description's loop; where the designs need different
    numbers of inputs (steps 3 and 4) the shorter ones are padded with inputs whose
    results are not read.
    """
    n, m = tx.shape
    M = grid.shape[0]
    K = frac.shape[0]
    maxp = max(M, 5 * m, 3 * m)
    nb = (n + chunk - 1) // chunk
    span = 2.0 * np.pi
    # which rows and columns of a placement call need the stance class: every sample;
    # the proposals of stance points (row r·m + k is point k); a compressed list's
    # columns by their point (st_g)
    every = np.ones(maxp, dtype=np.bool_)
    stance_rows = np.zeros(maxp, dtype=np.bool_)
    for t in range(maxp):
        stance_rows[t] = cls[t % m] == 1
    none = np.zeros(max(maxp, 3 * chunk * m), dtype=np.bool_)
    leg = (jidx, ridx, floor, mirror7, direct11, lim_hi, lim_lo)
    prog = (ops, sr, has)
    for b in jit.prange(nb):
        i0 = b * chunk
        i1 = min(n, i0 + chunk)
        nc = i1 - i0
        P = np.empty((n_joints, 2, maxp, nc))
        rad = np.empty((n_rad, maxp, nc))
        aux = np.empty((0, 2, maxp, nc))
        q = np.zeros((maxp, nc))
        ex = np.empty((maxp, nc))
        ey = np.empty((maxp, nc))
        pen0 = np.empty((maxp, nc))
        pen1 = np.empty((maxp, nc))
        buf = (P, rad, aux, ex, ey, pen0, pen1)
        # the block's per-design inputs contiguous, like a compressed list's, and the
        # counts below not compile-time constants: one compiled variant of
        # _leg_motion and of the placement loop serves every call (about 25 s of
        # compilation on first use otherwise, once a machine)
        one = i1 - i0 - nc + 1
        stat = np.ascontiguousarray(sxy[:, :, i0:i1])
        cst = np.ascontiguousarray(const[:, i0:i1])
        phs = np.ascontiguousarray(ph[i0:i1] if has else ph[0:1])
        l11 = np.ascontiguousarray(l11s[i0:i1])
        l12 = np.ascontiguousarray(l12s[i0:i1])
        # 1. the sampled turn (one input for every design): squared distances D, the best
        # sample by score and the closest one
        for j in range(M):
            q[j, 0] = grid[j]
        _leg_at(prog, stat, cst, phs, q, M, i0 * 0, every, none, l11, l12, leg, buf)
        f_any = np.empty((nc, M), dtype=np.bool_)
        f_stance = np.empty((nc, M), dtype=np.bool_)
        D = np.empty((nc, m, M))
        T = np.empty((nc, m))
        best = np.empty((nc, m))
        sm = np.empty((nc, m))
        sp = np.empty((nc, m))
        jbest = np.empty((nc, m), dtype=np.int64)
        jclose = np.empty((nc, m), dtype=np.int64)
        for c in range(nc):
            i = i0 + c
            for j in range(M):
                f_any[c, j] = pen0[j, c] == 0.0
                f_stance[c, j] = pen1[j, c] == 0.0
            for k in range(m):
                st1 = cls[k] == 1
                sb = np.inf
                jb = 0
                db = np.inf
                ja = 0
                for j in range(M):
                    viol = pen1[j, c] if st1 else pen0[j, c]
                    s, d = _score(ex[j, c], ey[j, c], tx[i, k], ty[k], viol, off)
                    D[c, k, j] = d
                    if s < sb:
                        sb = s
                        jb = j
                    if d < db:
                        db = d
                        ja = j
                jbest[c, k] = jb
                jclose[c, k] = ja
                jm = (jb - 1) % M
                jp = (jb + 1) % M
                vm = pen1[jm, c] if st1 else pen0[jm, c]
                vp = pen1[jp, c] if st1 else pen0[jp, c]
                sm[c, k] = off + vm if vm != 0.0 else D[c, k, jm]
                sp[c, k] = off + vp if vp != 0.0 else D[c, k, jp]
                T[c, k] = grid[jb]
                best[c, k] = sb
        # 2. the parabola's vertex, with the derivatives at it and at the sample
        V0 = np.empty((nc, m))
        for k in range(m):
            for c in range(nc):
                s0 = best[c, k]
                den = sm[c, k] - 2.0 * s0 + sp[c, k]
                ok = (s0 < off) and (sm[c, k] < off) and (sp[c, k] < off) and (den > 0.0)
                st = (0.5 * h) * (sm[c, k] - sp[c, k]) / den if ok else 0.0
                v0 = T[c, k] + _clip(st, h)
                V0[c, k] = v0
                q[k, c] = v0 - dl
                q[m + k, c] = v0
                q[2 * m + k, c] = v0 + dl
                q[3 * m + k, c] = T[c, k] - dl
                q[4 * m + k, c] = T[c, k] + dl
        _leg_at(prog, stat, cst, phs, q, 5 * m, one, stance_rows, none, l11, l12, leg, buf)
        fm = np.empty((nc, m))
        fp = np.empty((nc, m))
        edge = np.full((nc, m), np.nan)
        sc = np.empty(5)
        for c in range(nc):
            i = i0 + c
            for k in range(m):
                st1 = cls[k] == 1
                for r in range(5):
                    t = r * m + k
                    viol = pen1[t, c] if st1 else pen0[t, c]
                    sc[r] = _score(ex[t, c], ey[t, c], tx[i, k], ty[k], viol, off)[0]
                took = sc[1] < best[c, k]
                if took:
                    T[c, k] = V0[c, k]
                    best[c, k] = sc[1]
                fm[c, k] = sc[0] if took else sc[3]
                fp[c, k] = sc[2] if took else sc[4]
        # Newton steps, each kept where lower; a closer inadmissible proposal marks an edge
        Pn = np.empty((nc, m))
        okn = np.empty((nc, m), dtype=np.bool_)
        for it in range(newton):
            last = it == newton - 1
            for k in range(m):
                for c in range(nc):
                    f0 = best[c, k]
                    ok = (f0 < off) and (fm[c, k] < off) and (fp[c, k] < off)
                    g2 = (fm[c, k] - 2.0 * f0 + fp[c, k]) / (dl * dl)
                    ok = ok and (g2 > 0.0) and np.isfinite(g2)
                    g1 = (fp[c, k] - fm[c, k]) / (2.0 * dl)
                    st = -g1 / g2 if ok else 0.0
                    pn = T[c, k] + _clip(st, h)
                    Pn[c, k] = pn
                    okn[c, k] = ok
                    if last:
                        q[k, c] = pn
                    else:
                        q[k, c] = pn - dl
                        q[m + k, c] = pn
                        q[2 * m + k, c] = pn + dl
            _leg_at(prog, stat, cst, phs, q, m if last else 3 * m, one, stance_rows, none, l11,
                    l12, leg, buf)
            for c in range(nc):
                i = i0 + c
                for k in range(m):
                    st1 = cls[k] == 1
                    t = k if last else m + k
                    viol = pen1[t, c] if st1 else pen0[t, c]
                    ps, pd = _score(ex[t, c], ey[t, c], tx[i, k], ty[k], viol, off)
                    if okn[c, k] and ps >= off and pd < best[c, k]:
                        edge[c, k] = Pn[c, k]
                    if ps < best[c, k]:
                        T[c, k] = Pn[c, k]
                        best[c, k] = ps
                        if not last:
                            viol = pen1[k, c] if st1 else pen0[k, c]
                            fm[c, k] = _score(ex[k, c], ey[k, c], tx[i, k], ty[k], viol, off)[0]
                            t = 2 * m + k
                            viol = pen1[t, c] if st1 else pen0[t, c]
                            fp[c, k] = _score(ex[t, c], ey[t, c], tx[i, k], ty[k], viol, off)[0]
        # 3. where the closest sample is not the best one: Newton steps on the distance
        # alone, on the compressed list of those (design, point) pairs (one column each)
        cd = np.empty(nc * m, dtype=np.int64)
        ck = np.empty(nc * m, dtype=np.int64)
        w = 0
        for c in range(nc):
            for k in range(m):
                if jclose[c, k] != jbest[c, k] and np.isfinite(D[c, k, jclose[c, k]]):
                    cd[w] = c
                    ck[w] = k
                    w += 1
        if w:
            stat_g, cst_g, ph_g, l11_g, l12_g = _gather(stat, cst, phs, has, l11, l12, cd, w)
            st_g = np.empty(w, dtype=np.bool_)
            for u in range(w):
                st_g[u] = cls[ck[u]] == 1
            Pg = np.empty((n_joints, 2, 3, w))
            radg = np.empty((n_rad, 3, w))
            auxg = np.empty((0, 2, 3, w))
            qg = np.empty((3, w))
            exg = np.empty((3, w))
            eyg = np.empty((3, w))
            p0g = np.empty((3, w))
            p1g = np.empty((3, w))
            bufg = (Pg, radg, auxg, exg, eyg, p0g, p1g)
            TA = np.empty(w)
            for u in range(w):
                TA[u] = grid[jclose[cd[u], ck[u]]]
            for _it in range(newton):
                for u in range(w):
                    qg[0, u] = TA[u] + (-dl)
                    qg[1, u] = TA[u] + 0.0
                    qg[2, u] = TA[u] + dl
                _leg_at(prog, stat_g, cst_g, ph_g, qg, 3 * one, one, none, st_g, l11_g, l12_g,
                        leg, bufg)
                for u in range(w):
                    i = i0 + cd[u]
                    k = ck[u]
                    dm = _score(exg[0, u], eyg[0, u], tx[i, k], ty[k], 0.0, off)[1]
                    d0 = _score(exg[1, u], eyg[1, u], tx[i, k], ty[k], 0.0, off)[1]
                    dp = _score(exg[2, u], eyg[2, u], tx[i, k], ty[k], 0.0, off)[1]
                    g2 = (dm - 2.0 * d0 + dp) / (dl * dl)
                    ok = (g2 > 0.0) and np.isfinite(g2)
                    g1 = (dp - dm) / (2.0 * dl)
                    st = -g1 / g2 if ok else 0.0
                    TA[u] = TA[u] + _clip(st, h)
            for u in range(w):
                qg[0, u] = TA[u]
            _leg_at(prog, stat_g, cst_g, ph_g, qg, one, one, none, st_g, l11_g, l12_g, leg, bufg)
            for u in range(w):
                c = cd[u]
                i = i0 + c
                k = ck[u]
                viol = p1g[0, u] if cls[k] == 1 else p0g[0, u]
                sA, dA = _score(exg[0, u], eyg[0, u], tx[i, k], ty[k], viol, off)
                gap = TA[u] - T[c, k]
                gap = gap - span * np.rint(gap / span)
                if (sA >= off and dA < best[c, k] and np.abs(gap) <= 2.0 * h
                        and np.isnan(edge[c, k])):
                    edge[c, k] = T[c, k] + gap
                if sA < best[c, k]:
                    T[c, k] = TA[u]
                    best[c, k] = sA
        # 4. the edge section (BipedProblem._edge_section): per point the most promising
        # band edge on each side, and the refinements that ended inadmissible but closer;
        # sectioned on one compressed list of (design, point) pairs, in group order
        cd = np.empty(3 * nc * m, dtype=np.int64)
        ck = np.empty(3 * nc * m, dtype=np.int64)
        clo = np.empty(3 * nc * m)
        chi = np.empty(3 * nc * m)
        w = 0
        for c in range(nc):
            for g in range(3):
                shift = 1 if g == 0 else -1
                for k in range(m):
                    if g == 2:
                        if np.isfinite(edge[c, k]) and best[c, k] < off:
                            cd[w] = c
                            ck[w] = k
                            clo[w] = T[c, k]
                            chi[w] = edge[c, k]
                            w += 1
                        continue
                    st1 = cls[k] == 1
                    vb_min = np.inf
                    cj = -1
                    for j in range(M):
                        jn = (j - shift) % M
                        fj = f_stance[c, j] if st1 else f_any[c, j]
                        fn = f_stance[c, jn] if st1 else f_any[c, jn]
                        if not (fj and not fn):
                            continue
                        d0 = D[c, k, j]
                        dn = D[c, k, jn]
                        if np.isfinite(dn):
                            falls = dn < d0
                            est = min(dn, d0)
                        else:
                            do = D[c, k, (j + shift) % M]
                            falls = do > d0
                            est = 2.0 * d0 - do
                        if falls and est < vb_min:
                            vb_min = est
                            cj = j
                    if vb_min < best[c, k]:
                        cd[w] = c
                        ck[w] = k
                        clo[w] = grid[cj]
                        chi[w] = grid[cj] - shift * h
                        w += 1
        if w:
            stat_g, cst_g, ph_g, l11_g, l12_g = _gather(stat, cst, phs, has, l11, l12, cd, w)
            st_g = np.empty(w, dtype=np.bool_)
            for u in range(w):
                st_g[u] = cls[ck[u]] == 1
            Pg = np.empty((n_joints, 2, K, w))
            radg = np.empty((n_rad, K, w))
            auxg = np.empty((0, 2, K, w))
            qg = np.empty((K, w))
            exg = np.empty((K, w))
            eyg = np.empty((K, w))
            p0g = np.empty((K, w))
            p1g = np.empty((K, w))
            bufg = (Pg, radg, auxg, exg, eyg, p0g, p1g)
            for _it in range(sections):
                for r in range(K):
                    for u in range(w):
                        qg[r, u] = clo[u] + (chi[u] - clo[u]) * frac[r]
                _leg_at(prog, stat_g, cst_g, ph_g, qg, K, one, none, st_g, l11_g, l12_g, leg, bufg)
                for u in range(w):
                    i = i0 + cd[u]
                    k = ck[u]
                    st1 = cls[k] == 1
                    fst = K
                    for r in range(K):
                        viol = p1g[r, u] if st1 else p0g[r, u]
                        if not (_score(exg[r, u], eyg[r, u], tx[i, k], ty[k], viol,
                                       off)[0] < off):
                            fst = r
                            break
                    new_lo = qg[fst - 1, u] if fst > 0 else clo[u]
                    if fst < K:
                        chi[u] = qg[fst, u]
                    clo[u] = new_lo
            for u in range(w):
                qg[0, u] = clo[u]
            _leg_at(prog, stat_g, cst_g, ph_g, qg, one, one, none, st_g, l11_g, l12_g, leg, bufg)
            for u in range(w):  # in group order: the groups' acceptances are sequential
                c = cd[u]
                i = i0 + c
                k = ck[u]
                viol = p1g[0, u] if cls[k] == 1 else p0g[0, u]
                s = _score(exg[0, u], eyg[0, u], tx[i, k], ty[k], viol, off)[0]
                if s < best[c, k]:
                    T[c, k] = clo[u]
                    best[c, k] = s
        for c in range(nc):
            for k in range(m):
                out[i0 + c, k] = _remainder(T[c, k], span)
