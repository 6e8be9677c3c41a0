"""Closed-form placements of planar joints, with their radicands and velocities.

Every linkage that :mod:`~mechsynth.kinematics.compile` runs is a sequence of
these placements, each putting one joint from joints placed before it.  They are
pure numpy, vectorised over any broadcastable shapes (the program uses
(positions, designs)), and work in *real* arithmetic: a point is a pair
``(x, y)`` of arrays, never a complex number (complex products and divisions
cost more and numpy's complex division rounds differently).  No placement calls
a trigonometric function on a solved quantity; the inputs' cosines and sines come
from one ``tan`` of the half angle (:func:`~mechsynth.kinematics.loops.cos_sin`).

Conventions (those of :mod:`~mechsynth.kinematics.fourbar`): angles absolute,
from +x, counter-clockwise, radians; "left of p1 → p2" is the counter-clockwise
side.

Placements and what they return
-------------------------------
* :func:`rrr` — the joint at distance ``l1`` from ``p1`` and ``l2`` from ``p2``
  (two circles): ``(x, y, radicand)``.
* :func:`rrp` — the joint on a line at distance ``l`` from a point (circle and
  line): ``(x, y, radicand)``.
* :func:`coords`, :func:`polar` — a point fixed in the frame of a link given by
  two of its joints: ``(x, y)`` (always placeable).
* :func:`triangle` — the third vertex of a ternary link from its two other
  sides: ``(x, y, radicand)``.
* :func:`crank`, :func:`slider` — the inputs: ``(x, y)``.

A *radicand* is the assembly margin of a placement: ``>= 0`` where it exists,
negative where it does not, and the point is then NaN.  It is never clipped.

Velocities are derivatives with respect to the input ``q`` (d/dq, not d/dt), in
closed form from the velocities of the joints a placement reads
(:func:`rrr_velocity`, :func:`rrp_velocity`, :func:`rigid_velocity`,
:func:`crank_velocity`, :func:`slider_velocity`, :func:`angular_velocity`).  A
velocity given as ``None`` is zero (a ground joint); a singular position (the
dyad at its toggle, radicand 0) gives inf/NaN, never an exception or a warning.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .loops import cos_sin

__all__ = [
    "Point",
    "Velocity",
    "angular_velocity",
    "coords",
    "crank",
    "crank_velocity",
    "polar",
    "polar_factors",
    "rigid_velocity",
    "rrp",
    "rrp_velocity",
    "rrr",
    "rrr_velocity",
    "slider",
    "slider_velocity",
    "triangle",
    "triangle_factors",
]

FloatArray = NDArray[np.float64]
#: a point as ``(x, y)`` arrays (or numbers), broadcast together.
Point = tuple[ArrayLike, ArrayLike]
#: a velocity as ``(vx, vy)``, or ``None`` for zero (a ground joint).
Velocity = tuple[ArrayLike, ArrayLike] | None

_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


def _f(a: ArrayLike) -> FloatArray | float:
    return a if isinstance(a, float) else np.asarray(a, dtype=float)


def _diff(
    a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike, *others: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """``(a − b, c − d)`` as float arrays of the broadcast shape of everything given.

    The placements then work in place on these two buffers and their offspring
    (all-scalar input gives shape (1,): numpy has no in-place 0-d arithmetic).
    """
    dx = np.subtract(a, b, dtype=float)
    dy = np.subtract(c, d, dtype=float)
    shape = np.broadcast(dx, dy, *others).shape or (1,)
    if dx.shape != shape:
        dx = np.array(np.broadcast_to(dx, shape))
    if dy.shape != shape:
        dy = np.array(np.broadcast_to(dy, shape))
    return dx, dy


def _full(a: ArrayLike, b: ArrayLike, shape: tuple[int, ...]) -> FloatArray:
    """``a − b`` as a float array of ``shape`` (a fresh buffer the caller may consume):
    :func:`_diff` for a caller that knows the broadcast shape."""
    d = np.subtract(a, b, dtype=float)
    if d.shape != shape:
        d = np.array(np.broadcast_to(d, shape))
    return d


def _is_one(sign: ArrayLike) -> bool:
    return isinstance(sign, (int, float)) and not isinstance(sign, bool) and sign == 1


# ------------------------------------------------------------------ placements
def rrr(
    p1: Point, p2: Point, l1: ArrayLike, l2: ArrayLike, sign: ArrayLike = 1.0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The joint C with ``|C − p1| = l1`` and ``|C − p2| = l2`` (RRR dyad).

    With ``d = p2 − p1``, ``dd = |d|²``, ``k = dd + (l2² − l1²)`` and the radicand
    ``rad = (4·l2²)·dd − k²`` (16 × the squared area of triangle p1, p2, C)::

        C − p2 = −d·(k − j·sign·√rad)/(2·dd)

    in real arithmetic, exactly the operations (and their order) of
    :func:`~mechsynth.kinematics.fourbar.fourbar_pose` with ``p1 = B``,
    ``p2 = D``, ``l1 = r3``, ``l2 = r4``, so that a four-bar built from it gives
    the same C bit for bit (relative to the crank pivot at the origin).

    Parameters
    ----------
    p1, p2 : (x, y)
        The two placed joints.
    l1, l2 : array_like
        Distances from ``p1`` and ``p2``.
    sign : array_like, +1 or -1
        +1 puts C to the left of the directed line p1 → p2, −1 to the right.

    Returns
    -------
    x, y : ndarray
        C; NaN where the circles do not meet.
    radicand : ndarray
        Negative exactly where the circles (p1, l1) and (p2, l2) do not meet
        (zero where they touch).
    """
    x1, y1 = p1
    x2, y2 = p2
    l1 = _f(l1)
    l2 = _f(l2)
    with np.errstate(**_QUIET):
        dx, dy = _diff(x2, x1, y2, y1, l1, l2, sign)
        return _rrr_kernel(dx, dy, x2, y2, *rrr_constants(l1, l2), sign)


def rrr_constants(l1: ArrayLike, l2: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """The per-design constants ``(l2² − l1², 4·l2²)`` of :func:`rrr` (computed once per
    design by a compiled program)."""
    l1 = _f(l1)
    l2 = _f(l2)
    return l2 * l2 - l1 * l1, 4.0 * l2 * l2


def _rrr_kernel(
    dx: FloatArray, dy: FloatArray, x2: ArrayLike, y2: ArrayLike, c1: ArrayLike, c2: ArrayLike,
    sign: ArrayLike,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`rrr` from ``d = p2 − p1`` (full-shape buffers, consumed) and
    :func:`rrr_constants`; no error state of its own (the caller silences)."""
    dd = dx * dx
    t = dy * dy
    dd += t
    k = dd + c1
    rad = c2 * dd
    np.multiply(k, k, out=t)
    rad -= t
    sh = np.sqrt(rad)
    if not _is_one(sign):
        sh *= sign
    inv = np.divide(-0.5, dd, out=dd)
    x = dx * k
    np.multiply(dy, sh, out=t)
    x += t
    x *= inv
    np.multiply(dy, k, out=k)
    np.multiply(dx, sh, out=t)
    k -= t
    k *= inv
    x += x2
    k += y2
    return x, k, rad


def rrp(
    p: Point, l: ArrayLike, through: Point, direction: Point, sign: ArrayLike = 1.0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The joint S on the line ``through + s·u`` at distance ``l`` from ``p`` (RRP dyad).

    With ``w = through − p``: ``s = −(w·u) + sign·√rad``, radicand
    ``rad = l² − (u × w)²`` (``l²`` minus the squared distance of ``p`` from the
    line).

    Parameters
    ----------
    p : (x, y)
        The placed joint at distance ``l``.
    l : array_like
        The distance.
    through : (x, y)
        A point of the line.
    direction : (x, y)
        The line's *unit* direction ``u``.
    sign : array_like, +1 or -1
        +1 takes the root further along ``u`` (larger ``s``), −1 the other.

    Returns
    -------
    x, y, radicand : ndarray
        S is NaN where the circle (p, l) misses the line (radicand < 0).
    """
    px, py = p
    ox, oy = through
    ux, uy = direction
    l = _f(l)
    with np.errstate(**_QUIET):
        wx, wy = _diff(ox, px, oy, py, ux, uy, l, sign)
        return _rrp_kernel(wx, wy, ox, oy, ux, uy, l * l, sign)


def _rrp_kernel(
    wx: FloatArray, wy: FloatArray, ox: ArrayLike, oy: ArrayLike, ux: ArrayLike, uy: ArrayLike,
    ll: ArrayLike, sign: ArrayLike,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`rrp` from ``w = through − p`` (full-shape buffers, consumed) and ``ll = l²``;
    no error state of its own (the caller silences)."""
    dot = wx * ux
    t = wy * uy
    dot += t
    cr = wy * ux
    np.multiply(wx, uy, out=t)
    cr -= t
    np.multiply(cr, cr, out=cr)
    rad = np.subtract(ll, cr, out=cr)
    s = np.sqrt(rad)
    if not _is_one(sign):
        s *= sign
    s -= dot
    x = s * ux
    x += ox
    np.multiply(s, uy, out=s)
    s += oy
    return x, s, rad


def coords(
    j1: Point, j2: Point, u: ArrayLike, v: ArrayLike, length: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray]:
    """A point fixed in the frame (origin J1, x axis J1 → J2): ``P = J1 + (u + j·v)·e``.

    ``e = (J2 − J1)/|J2 − J1|``.  When the frame's length ``|J2 − J1|`` is known
    (a link length), pass it as ``length``: the factor ``(u + j·v)/length`` is
    then formed once per design instead of a square root per position (equal in
    exact arithmetic wherever the linkage is assembled).
    """
    x1, y1 = j1
    x2, y2 = j2
    with np.errstate(**_QUIET):
        dx, dy = _diff(x2, x1, y2, y1, u, v, 1.0 if length is None else length)
        if length is None:
            inv = dx * dx
            inv += dy * dy
            np.sqrt(inv, out=inv)
            np.divide(1.0, inv, out=inv)
        else:
            inv = 1.0 / _f(length)
        fx = np.multiply(u, inv)
        fy = np.multiply(v, inv)
    return _frame_point(x1, y1, dx, dy, fx, fy)


def _frame_point(
    x1: ArrayLike, y1: ArrayLike, dx: FloatArray, dy: FloatArray, fx: ArrayLike, fy: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """``J1 + (fx + j·fy)·(dx + j·dy)`` in real arithmetic (``dx``, ``dy`` are consumed)."""
    with np.errstate(**_QUIET):
        return _frame_point_kernel(x1, y1, dx, dy, fx, fy)


def _frame_point_kernel(
    x1: ArrayLike, y1: ArrayLike, dx: FloatArray, dy: FloatArray, fx: ArrayLike, fy: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """:func:`_frame_point` without an error state of its own (the caller silences)."""
    x = dx * fx
    t = dy * fy
    x -= t
    x += x1
    np.multiply(dy, fx, out=dy)
    np.multiply(dx, fy, out=t)
    dy += t
    dy += y1
    return x, dy


def polar_factors(length: ArrayLike, angle: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Frame coordinates ``(u, v) = length·(cos φ, sin φ)`` of a polar rigid point."""
    c, s = cos_sin(angle)
    length = _f(length)
    return length * c, length * s


def polar(
    j1: Point, j2: Point, length: ArrayLike, angle: ArrayLike, frame: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray]:
    """A point at ``length`` from J1, at ``angle`` from the direction J1 → J2.

    ``P = J1 + length·e^{jφ}·(J2 − J1)/|J2 − J1|``; ``frame`` is the known
    ``|J2 − J1|`` as in :func:`coords`.
    """
    u, v = polar_factors(length, angle)
    return coords(j1, j2, u, v, frame)


def triangle_factors(
    frame: ArrayLike, a: ArrayLike, b: ArrayLike, sign: ArrayLike = 1.0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Complex factor ``f`` and radicand of :func:`triangle` for a frame of length ``L``.

    ``k = L² + a² − b²``, ``rad = 4·a²·L² − k²`` (16 × the squared area),
    ``f = (k + j·sign·√rad)/(2·L²)`` so that ``P = J1 + f·(J2 − J1)``; this is
    :func:`~mechsynth.kinematics.watt1.ternary_factors`'s ``u`` (sign +1) and
    ``v`` (sign −1), with the same operations.

    Returns
    -------
    fx, fy, radicand : ndarray
    """
    with np.errstate(**_QUIET):
        return _triangle_factors_kernel(frame, a, b, sign)


def _triangle_factors_kernel(
    frame: ArrayLike, a: ArrayLike, b: ArrayLike, sign: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`triangle_factors` without an error state of its own (the caller silences)."""
    L = _f(frame)
    a = _f(a)
    b = _f(b)
    k = L * L + a * a - b * b
    rad = 4.0 * L * L * a * a - k * k
    h = np.sqrt(rad)
    if not _is_one(sign):
        h = h * sign
    scl = 1.0 / (2.0 * L * L)
    return k * scl, h * scl, rad


def triangle(
    j1: Point,
    j2: Point,
    a: ArrayLike,
    b: ArrayLike,
    sign: ArrayLike = 1.0,
    frame: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The vertex P of a triangle with ``|P − J1| = a``, ``|P − J2| = b`` (a ternary link).

    ``sign`` +1 puts P to the left of J1 → J2.  ``frame`` is the side
    ``|J2 − J1|`` when it is a known link length (then the factor and the
    radicand are per design); without it both come from the placed joints.

    Returns
    -------
    x, y : ndarray
        NaN where the triangle does not exist.
    radicand : ndarray
        ``4·a²·L² − (L² + a² − b²)²``: the triangle's existence margin (negative
        where the three sides violate the triangle inequality, zero for a flat
        triangle).
    """
    x1, y1 = j1
    x2, y2 = j2
    with np.errstate(**_QUIET):
        dx, dy = _diff(x2, x1, y2, y1, a, b, sign, 1.0 if frame is None else frame)
        if frame is None:
            dd = dx * dx
            dd += dy * dy
            L = np.sqrt(dd)
        else:
            L = _f(frame)
    fx, fy, rad = triangle_factors(L, a, b, sign)
    x, y = _frame_point(x1, y1, dx, dy, fx, fy)
    return x, y, rad


def crank(
    pivot: Point, r: ArrayLike, q: ArrayLike, phase: ArrayLike = 0.0
) -> tuple[FloatArray, FloatArray]:
    """The input joint of a crank: ``B = pivot + r·e^{j(q + phase)}`` (one ``tan``)."""
    ang = q if _is_zero(phase) else np.add(q, phase)
    with np.errstate(**_QUIET):
        return _crank_kernel(pivot, _f(r), ang)


def _crank_kernel(pivot: Point, r: ArrayLike, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """:func:`crank` at the angle ``q`` (phase included); no error state of its own."""
    c, s = cos_sin(q)
    x = _iadd(r * c, pivot[0])
    y = _iadd(r * s, pivot[1])
    return x, y


def _iadd(a: FloatArray, b: ArrayLike) -> FloatArray:
    """``a + b``, in place in ``a`` when that keeps the broadcast shape."""
    if np.ndim(b) == 0 or np.shape(b) == a.shape[a.ndim - np.ndim(b):]:
        a += b
        return a
    return a + b


def _is_zero(a: ArrayLike) -> bool:
    return isinstance(a, (int, float)) and not isinstance(a, bool) and a == 0


def slider(through: Point, direction: Point, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The input joint of a linear input: ``Q = through + q·u`` (``u`` the unit direction)."""
    q = _f(q)
    return q * direction[0] + through[0], q * direction[1] + through[1]


# ------------------------------------------------------------------ velocities
def _dot(v: Velocity, ax: ArrayLike, ay: ArrayLike) -> FloatArray | float:
    if v is None:
        return 0.0
    return np.multiply(ax, v[0]) + np.multiply(ay, v[1])


def rrr_velocity(
    c: Point, p1: Point, p2: Point, v1: Velocity, v2: Velocity
) -> tuple[FloatArray, FloatArray]:
    """dC/dq of an :func:`rrr` joint from the velocities of ``p1`` and ``p2``.

    Differentiating ``|C − p1|² = l1²``, ``|C − p2|² = l2²`` gives the 2 × 2
    system ``a·Ċ = a·ṗ1``, ``b·Ċ = b·ṗ2`` with ``a = C − p1``, ``b = C − p2``;
    it is singular (inf/NaN) where ``a × b = 0``, the dyad's toggle.
    """
    if v1 is None and v2 is None:
        z = np.zeros(np.broadcast_shapes(np.shape(c[0]), np.shape(p1[0]), np.shape(p2[0])))
        return z, z.copy()
    with np.errstate(**_QUIET):
        ax = np.subtract(c[0], p1[0])
        ay = np.subtract(c[1], p1[1])
        bx = np.subtract(c[0], p2[0])
        by = np.subtract(c[1], p2[1])
        r1 = _dot(v1, ax, ay)
        r2 = _dot(v2, bx, by)
        inv = 1.0 / (ax * by - ay * bx)
        vx = (r1 * by - ay * r2) * inv
        vy = (ax * r2 - bx * r1) * inv
    return vx, vy


def rrp_velocity(
    s: Point,
    p: Point,
    through: Point,
    direction: Point,
    vp: Velocity,
    vthrough: Velocity = None,
    omega_line: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray]:
    """dS/dq of an :func:`rrp` joint.

    The circle condition gives ``e·Ṡ = e·ṗ`` (``e = S − p``); the line condition
    ``u × (S − O) = 0`` gives ``u × Ṡ = u × Ȯ + ω·(u·(S − O))`` where ``ω`` is the
    line's angular velocity (``None``: a line of fixed direction).  Singular
    (inf/NaN) where ``e·u = 0``, the circle tangent to the line (radicand 0).
    """
    ux, uy = direction
    with np.errstate(**_QUIET):
        ex = np.subtract(s[0], p[0])
        ey = np.subtract(s[1], p[1])
        r1 = _dot(vp, ex, ey)
        r2: FloatArray | float = 0.0
        if vthrough is not None:
            r2 = np.multiply(ux, vthrough[1]) - np.multiply(uy, vthrough[0])
        if omega_line is not None:
            rx = np.subtract(s[0], through[0])
            ry = np.subtract(s[1], through[1])
            r2 = r2 + omega_line * (rx * ux + ry * uy)
        inv = 1.0 / (ex * ux + ey * uy)
        vx = (r1 * ux - ey * r2) * inv
        vy = (ex * r2 + uy * r1) * inv
    return vx, vy


def angular_velocity(
    j1: Point, j2: Point, v1: Velocity, v2: Velocity, length_sq: ArrayLike | None = None
) -> FloatArray | float:
    """dθ/dq of the direction J1 → J2: ``ω = (J2 − J1) × (J̇2 − J̇1)/|J2 − J1|²``."""
    if v1 is None and v2 is None:
        return 0.0
    with np.errstate(**_QUIET):
        dx = np.subtract(j2[0], j1[0])
        dy = np.subtract(j2[1], j1[1])
        if v1 is None:
            wx, wy = v2  # type: ignore[misc]
        elif v2 is None:
            wx, wy = np.negative(v1[0]), np.negative(v1[1])
        else:
            wx, wy = np.subtract(v2[0], v1[0]), np.subtract(v2[1], v1[1])
        cr = dx * wy - dy * wx
        n = dx * dx + dy * dy if length_sq is None else length_sq
        return cr / n


def rigid_velocity(
    p: Point,
    j1: Point,
    j2: Point,
    v1: Velocity,
    v2: Velocity,
    length_sq: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray]:
    """dP/dq of a point rigid with J1, J2 (:func:`coords`, :func:`polar`, :func:`triangle`).

    ``Ṗ = J̇1 + ω·j(P − J1)`` with ω from :func:`angular_velocity`
    (``length_sq`` the known ``|J2 − J1|²``, if any).
    """
    w = angular_velocity(j1, j2, v1, v2, length_sq)
    with np.errstate(**_QUIET):
        vx = -w * np.subtract(p[1], j1[1])
        vy = w * np.subtract(p[0], j1[0])
        if v1 is not None:
            vx = vx + v1[0]
            vy = vy + v1[1]
    return vx, vy


def crank_velocity(b: Point, pivot: Point) -> tuple[FloatArray, FloatArray]:
    """dB/dq of a :func:`crank` joint about a ground pivot: ``j·(B − pivot)``."""
    return np.negative(np.subtract(b[1], pivot[1])), np.subtract(b[0], pivot[0])


def slider_velocity(direction: Point) -> tuple[ArrayLike, ArrayLike]:
    """dQ/dq of a :func:`slider` input: its unit direction."""
    return direction
