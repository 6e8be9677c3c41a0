"""The knee population's kinematics in one compiled pass (numba), bit for bit the numpy path.

:class:`~mechsynth.problems.knee.KneeProblem` reads, for every design of a
population, the joints of the Watt I knee (or its lower four-bar) at the six
precision points and at the angles inside the stroke, the ICR of the coupler
BCE (seed 000 eqs. 15–17), the objective (eq. 18), the radicands of the two
loops (eqs. 7–8), θ6 at the stroke's ends (eqs. 9–12) and the inactive-joint
readings (eqs. 13–14).  In numpy that is the compiled description
(:class:`~mechsynth.kinematics.compile.Program`: a per-call binding of the
design constants, then one array operation per placement step) followed by
about forty more array operations, each a full pass over (positions, designs)
arrays with its own temporaries; at the population sizes L-SHADE evaluates
late in a run (1–40 designs) the fixed cost of those calls (about 0.4 ms)
is most of an evaluation.

:func:`knee_pass` does all of it per design in one compiled loop: the
constants, each position's placements, the ICR and the readings, written
straight into the arrays :class:`~mechsynth.problems.knee._Population` holds.
The constraint functions declared by the problem then read those arrays as
they read the numpy ones; nothing about a constraint is stated here.

Bit for bit.  Every expression below performs the numpy path's operations in
its order — the description's placements (:mod:`~mechsynth.kinematics.dyads`:
``cos_sin`` by one ``tan``, the RRR dyad, the ternary factors and frame
points), :func:`~mechsynth.problems.knee.line_icr`, the sum over the six
points (numpy adds the rows of a positions-first array in order), ``arctan2``,
``cos`` and ``sin`` of the C library that numpy's float64 functions also call
here — with IEEE 754's correctly rounded ``+ − × ÷ √`` and no fused
multiply-add (numba compiles without fast-math).  So which path ran never
changes a result; ``tests/test_knee_kernel.py`` holds the two equal, element
for element and NaN for NaN, on random designs of every formulation, and a
platform where a library function differs (numba given Intel's SVML, numpy's
own AVX-512 code) fails that test.

Which path runs follows the kinematics backend
(:func:`~mechsynth.kinematics.jit.use_compiled`: ``MECHSYNTH_BACKEND``,
``auto`` by cost, counting each call's fixed numpy cost as
:data:`CALL_WORK` joint positions).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kinematics import jit
from .knee_ends import ATOL

__all__ = ["CALL_WORK", "INACTIVE_CODES", "ends_pass", "knee_pass", "run", "solve_ends"]

#: the fixed numpy cost of one knee population call (about 0.4 ms), in the joint
#: positions of :data:`~mechsynth.kinematics.jit.AUTO_AFTER` (about 25 ns each).
CALL_WORK = 16_000
#: ``inactive_joints`` as the kernel reads it.
INACTIVE_CODES = {"off": 0, "collinear": 1, "literal": 2}


def run(Xt: NDArray[np.float64], ncols: int, *, stroke: int, frac: NDArray[np.float64],
        backstep: float, sigma: float, tau: float, fourbar: bool, tx: NDArray[np.float64],
        ty: NDArray[np.float64], fcos: NDArray[np.float64], fsin: NDArray[np.float64],
        flex_tol: float, inactive: str, inactive_tol: float) -> dict[str, Any] | None:
    """The knee population's arrays from the compiled pass, or None for the numpy path.

    Parameters
    ----------
    Xt : float64 (columns, n)
        The full designs, transposed: ``r1 … r4`` (``… r10``), ``x0, y0, theta1``,
        then θ2^1 … θ2^6 (the knee's variable order).
    ncols : int
        The description's columns (``x0, y0, theta1`` are the last three; θ2^1
        is column ``ncols``).
    stroke : {0, 1, 2}
        0: the six points alone; 1: also
        :func:`~mechsynth.problems.knee.stroke_increments` (``ordered_stroke``);
        2: also the positions inside the stroke (``upper_along_stroke``), at
        θ2^j + δ_j·``frac``.
    frac : float64 (K,)
        Fractions of each increment (stroke 2).
    backstep : float
        :data:`~mechsynth.problems.knee.STROKE_BACKSTEP`.
    sigma, tau : ±1.0
        The circuits.
    fourbar : bool
        The lower four-bar alone (no E, F, G).
    tx, ty : float64 (6,)
        The targets.
    fcos, fsin : float64 (2,)
        ``e^{−j·flexion}`` at points 1 and 6.
    flex_tol, inactive_tol : float
    inactive : {"off", "collinear", "literal"}

    Returns
    -------
    dict or None
        ``f`` (n,), ``rad_c`` and ``rad_g`` (P, n), ``flexion`` and ``inactive``
        (2, n), ``stroke`` (δ (5, n), direction, backward, sweep: (n,) each, as
        :func:`~mechsynth.problems.knee.stroke_increments`); None where the
        backend says numpy.
    """
    n = Xt.shape[1]
    npts = tx.shape[0]
    P = npts + (npts - 1) * frac.shape[0] if stroke == 2 else npts
    if not jit.use_compiled(n * P * (4 if fourbar else 7) + CALL_WORK, "knee"):
        return None
    serial, parallel = _kernels(knee_pass)
    f = np.empty(n)
    rad_c = np.empty((P, n))
    rad_g = np.empty((0 if fourbar else P, n))
    flex = np.empty((0 if fourbar else 2, n))
    inact = np.empty((2 if not fourbar and inactive != "off" else 0, n))
    delta = np.empty((npts - 1, n))
    sdir = np.empty(n, dtype=np.int64)
    sback = np.empty(n)
    ssweep = np.empty(n)
    kernel = parallel if jit.parallel_ok(n * P) else serial
    kernel(Xt, ncols, int(stroke), frac, float(backstep), float(sigma), float(tau),
           bool(fourbar), tx, ty, fcos, fsin, float(flex_tol), INACTIVE_CODES[inactive],
           float(inactive_tol), f, rad_c, rad_g, flex, inact, delta, sdir, sback, ssweep)
    out: dict[str, Any] = {"f": f, "rad_c": rad_c, "rad_g": rad_g, "flexion": flex,
                           "inactive": inact}
    if stroke:
        out["stroke"] = (delta, sdir, sback, ssweep)
    return out


def _kernels(fn: Any) -> tuple[Any, Any]:
    """The compiled variants of a kernel of this module, its callees compiled first."""
    global _remainder, _pos
    if _remainder is jit.np_remainder:
        _remainder = jit.callee(jit.np_remainder)
        _pos = jit.callee(jit.np_positive)
    return jit.compiled(fn)


#: the kernels' callees (numpy's remainder and maximum(x, 0)): compiled once a kernel is
_remainder: Any = jit.np_remainder
_pos: Any = jit.np_positive


def knee_pass(Xt, ncols, stroke, frac, w, sigma, tau, fourbar, tx, ty, fcos, fsin, flex_tol,
              inactive, itol, f, rad_c, rad_g, flex, inact, delta, sdir, sback,
              ssweep):  # pragma: no cover - compiled
    """The compiled loop (numba; plain Python runs it too, slowly): one design at a time.

    Each expression mirrors the numpy operation it replaces, named beside it.
    """
    n = Xt.shape[1]
    P = rad_c.shape[0]
    npts = tx.shape[0]
    last = npts - 1
    nk = frac.shape[0]
    two_pi = 2.0 * np.pi
    for i in jit.prange(n):
        if stroke:  # knee.stroke_increments of theta2^1 ... theta2^6
            vp = 0.0
            vm = 0.0
            sp = 0.0
            sm = 0.0
            for j in range(last):
                d = Xt[ncols + j + 1, i] - Xt[ncols + j, i]
                dp = _remainder(d + w, two_pi) - w
                dm = w - _remainder(w - d, two_pi)
                delta[j, i] = dp
                vp = _pos(-dp) if j == 0 else vp + _pos(-dp)
                vm = _pos(dm) if j == 0 else vm + _pos(dm)
                sp = np.abs(dp) if j == 0 else sp + np.abs(dp)
                sm = np.abs(dm) if j == 0 else sm + np.abs(dm)
            plus = vp + _pos(sp - two_pi) <= vm + _pos(sm - two_pi)
            if not plus:
                for j in range(last):
                    d = Xt[ncols + j + 1, i] - Xt[ncols + j, i]
                    delta[j, i] = w - _remainder(w - d, two_pi)
            sdir[i] = 1 if plus else -1
            sback[i] = vp if plus else vm
            ssweep[i] = sp if plus else sm
        r1 = Xt[0, i]
        r2 = Xt[1, i]
        r3 = Xt[2, i]
        r4 = Xt[3, i]
        x0 = Xt[ncols - 3, i]
        y0 = Xt[ncols - 2, i]
        # D: ground polar from A (loops.cos_sin of theta1)
        tq = np.tan(0.5 * Xt[ncols - 1, i])
        t2 = tq * tq
        inv = 1.0 / (1.0 + t2)
        Dx = x0 + r1 * ((1.0 - t2) * inv)
        Dy = y0 + r1 * (2.0 * tq * inv)
        # C: dyads.rrr_constants(r3, r4)
        cc1 = r4 * r4 - r3 * r3
        cc2 = 4.0 * r4 * r4
        if not fourbar:
            r5 = Xt[4, i]
            r6 = Xt[5, i]
            r7 = Xt[6, i]
            r8 = Xt[7, i]
            r9 = Xt[8, i]
            r10 = Xt[9, i]
            # E, F: dyads._triangle_factors_kernel at the frame lengths r3 (BC), r4 (DC)
            kq = r3 * r3 + r9 * r9 - r5 * r5
            rd = 4.0 * r3 * r3 * r9 * r9 - kq * kq
            scl = 1.0 / (2.0 * r3 * r3)
            ex_f = kq * scl
            ey_f = np.sqrt(rd) * scl
            kq = r4 * r4 + r10 * r10 - r8 * r8
            rd = 4.0 * r4 * r4 * r10 * r10 - kq * kq
            scl = 1.0 / (2.0 * r4 * r4)
            fx_f = kq * scl
            fy_f = (np.sqrt(rd) * -1.0) * scl
            # G: dyads.rrr_constants(r6, r7)
            cg1 = r7 * r7 - r6 * r6
            cg2 = 4.0 * r7 * r7
        acc = 0.0
        for k in range(P):
            if k < npts:
                qk = Xt[ncols + k, i]
            else:  # theta2^j + delta_j * frac_m, the m-th angle inside increment j
                j = (k - npts) // nk
                qk = Xt[ncols + j, i] + delta[j, i] * frac[(k - npts) - j * nk]
            # B: dyads._crank_kernel (loops.cos_sin)
            tq = np.tan(0.5 * qk)
            t2 = tq * tq
            inv = 1.0 / (1.0 + t2)
            Bx = r2 * ((1.0 - t2) * inv) + x0
            By = r2 * (2.0 * tq * inv) + y0
            # C: dyads._rrr_kernel from B to D
            dx = Dx - Bx
            dy = Dy - By
            dd = dx * dx + dy * dy
            kk = dd + cc1
            rd = cc2 * dd - kk * kk
            sh = np.sqrt(rd) * sigma
            inv = -0.5 / dd
            Cx = (dx * kk + dy * sh) * inv + Dx
            Cy = (dy * kk - dx * sh) * inv + Dy
            rad_c[k, i] = rd
            if k < npts:
                # line_icr(A, B, C, D) and eq. 18's squared distance
                d1x = Bx - x0
                d1y = By - y0
                d2x = Cx - Dx
                d2y = Cy - Dy
                cross = d1x * d2y - d1y * d2x
                wx = Dx - x0
                wy = Dy - y0
                s = (wx * d2y - wy * d2x) / cross
                px = s * d1x + x0
                py = s * d1y + y0
                if cross == 0.0:
                    px = np.inf
                    py = np.inf
                px = px - tx[k]
                py = py - ty[k]
                e = px * px + py * py
                acc = e if k == 0 else acc + e
            if fourbar:
                continue
            # E, F: dyads._frame_point_kernel on the frames B -> C and D -> C
            dx = Cx - Bx
            dy = Cy - By
            Ex = dx * ex_f - dy * ey_f + Bx
            Ey = dy * ex_f + dx * ey_f + By
            dx = Cx - Dx
            dy = Cy - Dy
            Fx = dx * fx_f - dy * fy_f + Dx
            Fy = dy * fx_f + dx * fy_f + Dy
            # G: dyads._rrr_kernel from E to F
            dx = Fx - Ex
            dy = Fy - Ey
            dd = dx * dx + dy * dy
            kk = dd + cg1
            rd = cg2 * dd - kk * kk
            sh = np.sqrt(rd) * tau
            inv = -0.5 / dd
            Gx = (dx * kk + dy * sh) * inv + Fx
            Gy = (dy * kk - dx * sh) * inv + Fy
            rad_g[k, i] = rd
            if k == 0 or k == last:
                j = 0 if k == 0 else 1
                # eqs. 9-12: theta6 = angle(G - E) turned by e^{-j.target}
                dx = Gx - Ex
                dy = Gy - Ey
                c = fcos[j]
                s = fsin[j]
                flex[j, i] = np.abs(np.arctan2(dx * s + dy * c, dx * c - dy * s)) - flex_tol
                if inactive != 0:
                    # eqs. 13-14: (E - B).e^{-j theta2}
                    c = np.cos(qk)
                    s = np.sin(qk)
                    ux = Ex - Bx
                    uy = Ey - By
                    im = uy * c - ux * s
                    if inactive == 1:
                        inact[j, i] = np.abs(im / r9) - itol
                    else:
                        inact[j, i] = np.abs(np.arctan2(im, ux * c + uy * s)) - itol
        f[i] = acc


def solve_ends(cols: NDArray[np.float64], seeds: NDArray[np.float64], sigma: float,
               ux: NDArray[np.float64], uy: NDArray[np.float64],
               length_bounds: tuple[float, float]) -> tuple[NDArray, ...] | None:
    """:func:`~mechsynth.problems.knee_ends.solve_stroke_ends` in one compiled pass, or
    None for the numpy path (same arguments, the program's lower circuit ``sigma``
    given as a number; ``ux, uy`` the thigh directions ``cos, sin`` of
    ``flexion_deg`` in radians, as numpy computes them)."""
    n = cols.shape[0]
    if not jit.use_compiled(n * 4 * 5 + CALL_WORK, "knee_ends"):
        return None
    serial, parallel = _kernels(ends_pass)
    out = np.empty((4, n))
    kernel = parallel if jit.parallel_ok(4 * n) else serial
    kernel(np.ascontiguousarray(cols), np.ascontiguousarray(seeds), float(sigma), ux, uy,
           float(length_bounds[0]), float(length_bounds[1]), ATOL, out)
    return out[0], out[1], out[2], out[3]


def ends_pass(cols, seeds, sigma, ux, uy, lo, hi, atol, out):  # pragma: no cover - compiled
    """The compiled :func:`~mechsynth.problems.knee_ends.solve_stroke_ends`, a design at
    a time, each expression that of the numpy function (and of the description's
    placements of B, C, E, F, as in :func:`knee_pass`)."""
    n = cols.shape[0]
    two_pi = 2.0 * np.pi
    mid = 0.5 * (lo + hi)
    for i in jit.prange(n):
        r1 = cols[i, 0]
        r2 = cols[i, 1]
        r3 = cols[i, 2]
        r4 = cols[i, 3]
        r5 = cols[i, 4]
        r8 = cols[i, 7]
        r9 = cols[i, 8]
        r10 = cols[i, 9]
        x0 = cols[i, 10]
        y0 = cols[i, 11]
        th1 = cols[i, 12]
        # knee_ends.collinear_angles
        cand = np.empty(4)
        cb = (r3 * r3 + r9 * r9 - r5 * r5) / (2.0 * r3 * r9)
        sb = np.sqrt(1.0 - cb * cb)
        for b in range(2):
            s = 1.0 if b == 0 else -1.0
            cx = r2 + s * r3 * cb
            cy = -s * r3 * sb
            rho = np.hypot(cx, cy)
            kk = (rho * rho + r1 * r1 - r4 * r4) / (2.0 * r1 * rho)
            base = np.arctan2(cy, cx)
            half = np.arccos(kk)
            cand[2 * b] = _remainder(th1 - (base + half), two_pi)
            cand[2 * b + 1] = _remainder(th1 - (base - half), two_pi)
        # the description at the four candidates: D, then B, C, E, F (knee_pass)
        tq = np.tan(0.5 * th1)
        t2 = tq * tq
        inv = 1.0 / (1.0 + t2)
        Dx = x0 + r1 * ((1.0 - t2) * inv)
        Dy = y0 + r1 * (2.0 * tq * inv)
        cc1 = r4 * r4 - r3 * r3
        cc2 = 4.0 * r4 * r4
        kq = r3 * r3 + r9 * r9 - r5 * r5
        rd = 4.0 * r3 * r3 * r9 * r9 - kq * kq
        scl = 1.0 / (2.0 * r3 * r3)
        ex_f = kq * scl
        ey_f = np.sqrt(rd) * scl
        kq = r4 * r4 + r10 * r10 - r8 * r8
        rd = 4.0 * r4 * r4 * r10 * r10 - kq * kq
        scl = 1.0 / (2.0 * r4 * r4)
        fx_f = kq * scl
        fy_f = (np.sqrt(rd) * -1.0) * scl
        valid = np.empty(4, dtype=np.bool_)
        ddx = np.empty(4)
        ddy = np.empty(4)
        for c in range(4):
            qq = cand[c] if np.isfinite(cand[c]) else 0.0
            tq = np.tan(0.5 * qq)
            t2 = tq * tq
            inv = 1.0 / (1.0 + t2)
            Bx = r2 * ((1.0 - t2) * inv) + x0
            By = r2 * (2.0 * tq * inv) + y0
            dx = Dx - Bx
            dy = Dy - By
            dd = dx * dx + dy * dy
            kk = dd + cc1
            rd = cc2 * dd - kk * kk
            sh = np.sqrt(rd) * sigma
            inv = -0.5 / dd
            Cx = (dx * kk + dy * sh) * inv + Dx
            Cy = (dy * kk - dx * sh) * inv + Dy
            dx = Cx - Bx
            dy = Cy - By
            Ex = dx * ex_f - dy * ey_f + Bx
            Ey = dy * ex_f + dx * ey_f + By
            dx = Cx - Dx
            dy = Cy - Dy
            Fx = dx * fx_f - dy * fy_f + Dx
            Fy = dy * fx_f + dx * fy_f + Dy
            res = (Ex - x0) * np.sin(qq) - (Ey - y0) * np.cos(qq)
            valid[c] = np.isfinite(cand[c]) and np.abs(res) <= atol
            ddx[c] = Ex - Fx
            ddy[c] = Ey - Fy
        # nearest(seed, exclude): the first smallest angular distance among the valid
        ks = np.empty(2, dtype=np.int64)
        ok = True
        for e in range(2):
            best = np.inf
            kb = 0
            for c in range(4):
                d = np.inf
                if valid[c] and not (e == 1 and c == ks[0]):
                    d = np.abs(_remainder(cand[c] - seeds[i, e] + np.pi, two_pi) - np.pi)
                if d < best:
                    best = d
                    kb = c
            ks[e] = kb
            if not np.isfinite(best):
                ok = False
        dx1 = ddx[ks[0]]
        dy1 = ddy[ks[0]]
        dx6 = ddx[ks[1]]
        dy6 = ddy[ks[1]]
        dd1 = dx1 * dx1 + dy1 * dy1
        dd6 = dx6 * dx6 + dy6 * dy6
        p1 = ux[0] * dx1 + uy[0] * dy1
        p6 = ux[1] * dx6 + uy[1] * dy6
        r6 = (dd6 - dd1) / (2.0 * (p1 - p6))
        if ok and np.isfinite(r6):
            r6 = min(max(r6, lo), hi)
        else:
            r6 = mid
        r7 = np.hypot(dx1 + r6 * ux[0], dy1 + r6 * uy[0])
        if ok and np.isfinite(r7):
            r7 = min(max(r7, lo), hi)
        else:
            r7 = mid
        out[0, i] = cand[ks[0]] if ok else seeds[i, 0]
        out[1, i] = cand[ks[1]] if ok else seeds[i, 1]
        out[2, i] = r6
        out[3, i] = r7
