"""The knee's stroke ends solved per design: eqs. 9–14 of seed 000 met by construction.

Seed 000 asks of the Watt I knee, at the stroke's two ends (precision points 1
and 6), four equalities to a tolerance of 1e-4: the inactive joints (eqs.
13–14, read as A, B, E collinear: joint E of the ternary link BCE on the crank's
line) and the flexion (eqs. 9–12: the thigh E→G at ``flexion_deg`` = 0° and 65°
from +x).  As constraints they make the feasible set a thin sheet of the
19-dimensional box: a random design meets them with probability ~0, and a
search (or a Pareto set's children) moves along them only by luck.  With
``stroke_ends="solved"`` (:class:`~mechsynth.problems.knee.KneeProblem`) they are
solved instead, in closed form, per design and vectorised over the population:

1. **Collinear crank angles.**  In the crank's frame (A at the origin, B at
   ``r2`` on the x axis) E lies on the x axis exactly when the coupler's angle
   relative to the crank is ``φ = −β`` or ``π − β``, where β is the angle of BE
   from BC in the ternary link BCE (law of cosines of its sides r3, r9, r5; E
   left of B → C).  Then C = ``r2 + r3·e^{jφ}`` is known in that frame, and the
   rocker closes the loop where ``|C − r1·e^{jψ}| = r4``, ψ = θ1 − θ2 the ground's
   angle in the crank frame::

       |C|·cos(ψ − arg C) = (|C|² + r1² − r4²) / (2·r1),

   so ψ = arg C ± arccos(·): up to four crank angles θ2 = θ1 − ψ.  One program
   call at the four keeps those where the description's own joints (C on circuit
   ``sigma``) put E on the crank's line (``|(E − A) × e^{jθ2}| ≤`` :data:`ATOL`):
   on a Grashof crank-rocker exactly two, the two ends of the stroke (θ9 − θ2 is
   monotone over the turn).  θ2^1 is the one nearest the design's own
   ``theta2_1`` (angular distance), θ2^6 the nearest to ``theta2_6`` of the others.
2. **The thigh's lengths.**  With ``d_k = E_k − F_k`` at the two ends (the same
   program call) and ``u_k = (cos φ_k, sin φ_k)`` the required thigh directions
   (eqs. 9–12), G = E + r6·u_k must lie at r7 from F at both ends:
   ``|d_1 + r6·u_1|² = |d_6 + r6·u_6|²``, which is linear in r6::

       r6 = (|d_6|² − |d_1|²) / (2·(u_1·d_1 − u_6·d_6)),   r7 = |d_1 + r6·u_1|.

Where a step has no answer (fewer than two collinear angles; a zero
denominator) the design keeps what it has: θ2^1, θ2^6 its own values and r6, r7
the middle of their bounds; solved r6, r7 outside their bounds are clipped to
them.  The declared constraints of eqs. 9–14 stay in the problem and judge the
result, so such a design is reported infeasible by exactly as much as it
misses, never silently accepted (and a G that ``tau`` puts on the other circuit
is caught the same way).  Each design's answer depends on its own variables
alone (no iteration shared by the population), so it does not depend on the
designs evaluated with it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["ATOL", "collinear_angles", "solve_stroke_ends"]

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * np.pi
#: a candidate crank angle is kept where E is this close to the crank's line (mm)
ATOL = 1e-7
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


def collinear_angles(cols: FloatArray) -> FloatArray:
    """The (up to) four crank angles at which A, B, E can be collinear, (n, 4), NaN where
    a branch has no solution (step 1 of the module docstring, before the circuit check).

    Parameters
    ----------
    cols : ndarray (n, 13)
        ``r1 … r10, x0, y0, theta1`` of the knee's description.
    """
    r1, r2, r3, r4, r5, r9, th1 = (cols[:, i] for i in (0, 1, 2, 3, 4, 8, 12))
    out = np.empty((cols.shape[0], 4))
    with np.errstate(**_QUIET):
        cb = (r3 * r3 + r9 * r9 - r5 * r5) / (2.0 * r3 * r9)
        sb = np.sqrt(1.0 - cb * cb)  # E left of B -> C: β in (0, π); NaN: no triangle
        for i, s in enumerate((1.0, -1.0)):  # φ = −β, π − β: e^{jφ} = s·(cos β, −sin β)
            cx = r2 + s * r3 * cb
            cy = -s * r3 * sb
            rho = np.hypot(cx, cy)
            k = (rho * rho + r1 * r1 - r4 * r4) / (2.0 * r1 * rho)
            base = np.arctan2(cy, cx)
            half = np.arccos(k)  # NaN where |k| > 1: the loop does not close
            out[:, 2 * i] = th1 - (base + half)
            out[:, 2 * i + 1] = th1 - (base - half)
        return np.mod(out, TWO_PI)


def solve_stroke_ends(
    program: Any,
    cols: FloatArray,
    seeds: FloatArray,
    flexion_deg: tuple[float, float],
    length_bounds: tuple[float, float],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """θ2^1, θ2^6 at the A–B–E collinear crank angles, and r6, r7 from the flexion.

    Parameters
    ----------
    program : Program
        The knee's compiled description (columns ``r1 … r10, x0, y0, theta1``).
    cols : ndarray (n, 13)
        The designs' program columns; r6 and r7 (columns 5, 6) are not read.
    seeds : ndarray (n, 2)
        The designs' own ``theta2_1``, ``theta2_6``: which collinear angle is which end.
    flexion_deg : (float, float)
        The thigh's direction θ6 at the two ends (eqs. 9–12), degrees from +x.
    length_bounds : (float, float)
        Bounds of r6 and r7.

    Returns
    -------
    theta_1, theta_6, r6, r7 : ndarray (n,)
        θ2 in [0, 2π).  Where a step has no answer, the fallbacks of the module
        docstring.
    """
    phi = np.radians(np.asarray(flexion_deg, dtype=float))
    ux, uy = np.cos(phi), np.sin(phi)
    from . import knee_kernel

    got = knee_kernel.solve_ends(cols, seeds, program.variable("sigma").value, ux, uy,
                                 length_bounds)
    if got is not None:  # the same values, bit for bit, from one compiled pass
        return got
    n = cols.shape[0]
    rows = np.arange(n)
    with np.errstate(**_QUIET):
        cand = collinear_angles(cols)
        q = np.where(np.isfinite(cand), cand, 0.0)
        m = program(cols, q)
        res = (m.x["E"] - cols[:, 10:11]) * np.sin(q) - (m.y["E"] - cols[:, 11:12]) * np.cos(q)
        valid = np.isfinite(cand) & (np.abs(res) <= ATOL)

        def nearest(seed: FloatArray, exclude: NDArray[np.intp] | None) -> tuple[
                NDArray[np.intp], NDArray[np.bool_]]:
            d = np.abs((cand - seed[:, None] + np.pi) % TWO_PI - np.pi)
            d = np.where(valid, d, np.inf)
            if exclude is not None:
                d[rows, exclude] = np.inf
            k = np.argmin(d, axis=1)
            return k, np.isfinite(d[rows, k])

        k1, ok1 = nearest(seeds[:, 0], None)
        k6, ok6 = nearest(seeds[:, 1], k1)
        ok = ok1 & ok6
        K = np.stack([k1, k6], axis=1)
        t = cand[rows[:, None], K]
        dx = (m.x["E"] - m.x["F"])[rows[:, None], K]
        dy = (m.y["E"] - m.y["F"])[rows[:, None], K]
        dd = dx * dx + dy * dy
        proj = ux * dx + uy * dy
        r6 = (dd[:, 1] - dd[:, 0]) / (2.0 * (proj[:, 0] - proj[:, 1]))
        lo, hi = length_bounds
        r6 = np.where(ok & np.isfinite(r6), np.clip(r6, lo, hi), 0.5 * (lo + hi))
        r7 = np.hypot(dx[:, 0] + r6 * ux[0], dy[:, 0] + r6 * uy[0])
        r7 = np.where(ok & np.isfinite(r7), np.clip(r7, lo, hi), 0.5 * (lo + hi))
    t1 = np.where(ok, t[:, 0], seeds[:, 0])
    t6 = np.where(ok, t[:, 1], seeds[:, 1])
    return t1, t6, r6, r7
