"""Closed-form loop solves shared by every mechanism.

All functions broadcast over numpy arrays (typically shaped (designs, positions))
and never raise on non-assemblable input: where a real solution does not exist
the returned angle/point is NaN and the returned *radicand* is negative, so the
caller can turn it into a constraint value (radicand >= 0 feasible).

Points are complex numbers ``x + 1j*y`` throughout the kinematics layer.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = [
    "circle_intersection",
    "cos_sin",
    "half_angle_cos_sin",
    "line_intersection",
    "solve_trig",
    "triangle_angle",
    "triangle_margin",
    "wrap_angle",
]


def solve_trig(
    a: ArrayLike, b: ArrayLike, c: ArrayLike, sign: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Solve ``a·cos t + b·sin t + c = 0`` in closed form (Freudenstein form).

    With the tangent half-angle substitution ``u = tan(t/2)`` the equation becomes
    ``(c - a)·u² + 2b·u + (a + c) = 0`` whose roots give (seed 002, eqs. 10–11, 16,
    25, 29; seed 000, eqs. A.7, A.14)::

        t = 2·atan2(-b + sign·sqrt(a² + b² - c²), c - a)

    Parameters
    ----------
    a, b, c : array_like
        Coefficients, broadcast together.
    sign : array_like
        Root selector, +1 or -1 (the "±" of the papers).

    Returns
    -------
    t : ndarray
        The raw angle in (-2π, 2π]; NaN where the radicand is negative.
    radicand : ndarray
        ``a² + b² - c²``; negative means the loop cannot close (eq. 7-8 of seed
        000, eq. 59 of seed 002).

    Notes
    -----
    This is the papers' raw formula, kept literally because seed 002's
    constraints read raw angle values (e.g. μ5 = θ12 − θ11 + 2π).  When the
    *other* root is t = π (``c = a``) the pair passed to atan2 degenerates to
    (0, 0); :func:`~mechsynth.kinematics.fourbar.fourbar_pose` switches to the
    equivalent product-of-roots pair there, this function does not.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = np.asarray(c, dtype=float)
    rad = a * a + b * b - c * c
    with np.errstate(invalid="ignore"):
        root = np.sqrt(rad)
    t = 2.0 * np.arctan2(-b + np.asarray(sign) * root, c - a)
    return t, rad


def cos_sin(theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``(cos θ, sin θ)`` from one tangent of the half angle.

    One transcendental call instead of two: with ``t = tan(θ/2)``,
    ``cos θ = (1 − t²)/(1 + t²)``, ``sin θ = 2t/(1 + t²)``.  (Some numpy builds
    vectorise ``tan`` while ``cos``/``sin`` stay scalar, ../shared/performance.md;
    on numpy 2.4 here all three call the C library, 14–18 ns an element.)  Absolute
    errors stay at the 1e-16 level, also near θ = π where ``t`` is huge.  The
    compiled backend (:mod:`~mechsynth.kinematics.jit`) computes the same
    expression with the same ``tan``.
    """
    t = np.tan(0.5 * np.asarray(theta, dtype=float))
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    return (1.0 - t2) * inv, 2.0 * t * inv


def half_angle_cos_sin(y: ArrayLike, x: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Cosine and sine of ``t = 2·atan2(y, x)`` without any trigonometric call.

    ``cos t = (x² - y²)/(x² + y²)`` and ``sin t = 2xy/(x² + y²)``; NaN where
    ``x = y = 0``.
    """
    y = np.asarray(y, dtype=float)
    x = np.asarray(x, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = x * x + y * y
        return (x * x - y * y) / n, 2.0 * x * y / n


def circle_intersection(
    p: ArrayLike, rp: ArrayLike, q: ArrayLike, rq: ArrayLike, side: ArrayLike = 1
) -> tuple[ComplexArray, FloatArray]:
    """Intersection of the circles (p, rp) and (q, rq): the classic dyad solve.

    Parameters
    ----------
    p, q : array_like of complex
        Circle centres.
    rp, rq : array_like of float
        Radii.
    side : array_like, +1 or -1
        +1 returns the intersection to the left of the directed line p -> q
        (counter-clockwise side), -1 the one to the right.

    Returns
    -------
    point : ndarray of complex
        NaN (complex) where the circles do not meet.
    radicand : ndarray
        ``4·d²·rp² - (d² + rp² - rq²)²`` (16 × squared triangle area); negative
        where the circles do not meet, zero where they touch.
    """
    p = np.asarray(p, dtype=complex)
    q = np.asarray(q, dtype=complex)
    rp = np.asarray(rp, dtype=float)
    rq = np.asarray(rq, dtype=float)
    d = q - p
    d2 = d.real * d.real + d.imag * d.imag
    k = d2 + rp * rp - rq * rq
    rad = 4.0 * d2 * rp * rp - k * k
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.sqrt(rad)
        point = p + d * (k + 1j * np.asarray(side) * h) / (2.0 * d2)
    return point, rad


def line_intersection(
    p1: ArrayLike, d1: ArrayLike, p2: ArrayLike, d2: ArrayLike
) -> tuple[ComplexArray, FloatArray]:
    """Intersection of the lines ``p1 + s·d1`` and ``p2 + u·d2`` (cross-product form).

    Returns the point and the cross product ``d1 × d2``; where the lines are
    parallel (cross = 0) the point is ``inf + inf·j`` (a point at infinity),
    never a ``ZeroDivisionError``.  Callers test ``np.isfinite``.
    """
    p1 = np.asarray(p1, dtype=complex)
    p2 = np.asarray(p2, dtype=complex)
    d1 = np.asarray(d1, dtype=complex)
    d2 = np.asarray(d2, dtype=complex)
    cross = d1.real * d2.imag - d1.imag * d2.real
    w = p2 - p1
    num = w.real * d2.imag - w.imag * d2.real
    with np.errstate(invalid="ignore", divide="ignore"):
        s = num / cross
        pt = p1 + s * d1
    pt = np.where(cross == 0.0, complex(np.inf, np.inf), pt)
    return pt, cross


def triangle_angle(adj1: ArrayLike, adj2: ArrayLike, opp: ArrayLike) -> FloatArray:
    """Interior angle between sides ``adj1`` and ``adj2`` (law of cosines).

    ``acos((adj1² + adj2² - opp²) / (2·adj1·adj2))``; NaN where the triangle does
    not exist (seed 000 eqs. 4–5, seed 002 eqs. 42–45).
    """
    a = np.asarray(adj1, dtype=float)
    b = np.asarray(adj2, dtype=float)
    c = np.asarray(opp, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosv = (a * a + b * b - c * c) / (2.0 * a * b)
        return np.arccos(cosv)


def triangle_margin(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> FloatArray:
    """Triangle-inequality margin as a constraint value (<= 0 means the triangle exists).

    ``max(c - a - b, a - b - c, b - a - c)``, i.e. the largest side minus the sum of
    the two others. Zero is a degenerate (flat) triangle.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = np.asarray(c, dtype=float)
    return np.maximum(np.maximum(c - a - b, a - b - c), b - a - c)


def wrap_angle(t: ArrayLike) -> FloatArray:
    """Wrap angles to [-π, π)."""
    t = np.asarray(t, dtype=float)
    return (t + np.pi) % (2.0 * np.pi) - np.pi
