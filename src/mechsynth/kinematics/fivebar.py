"""The five-bar loop closure: a dyad that closes between two *moving* points.

A five-bar linkage with two driven input links is, once the inputs are placed,
a dyad: two coupler links of lengths ``l11`` and ``l12`` hinged at a common
joint P11 and pinned to two known (moving) points ``Q`` and ``P``.  This module
solves that dyad for any such pair of points; it knows nothing of legs.

Seed 002 (section 2.2) writes the loop of its five-bar as (eq. 18)::

    l9·e^{jθ9} + l11·e^{jθ11} − l12·e^{jθ12} − l8·e^{jθ8} − l15·e^{jθ15} = 0,

i.e. ``Q + l11·e^{jθ11} = P + l12·e^{jθ12} = P11`` with ``Q = O4 + l9·e^{jθ9}``
(end of input link l9), ``P = O8 + l8·e^{jθ8}`` (end of input link l8) and the
ground vector ``l15·e^{jθ15} = O8 − O4``.  With ``w = P − Q = l15·e^{jθ15} +
l8·e^{jθ8} − l9·e^{jθ9}`` the paper's Freudenstein forms are

* eq. (22): ``Ā cos θ12 + B̄ sin θ12 + C̄ = 0`` with ``Ā = 2·l12·w_x``,
  ``B̄ = 2·l12·w_y``, ``C̄ = |w|² + l12² − l11²``;
* eq. (28): ``Â cos θ11 + B̂ sin θ11 + Ĉ = 0`` with ``Â = −2·l11·w_x``,
  ``B̂ = −2·l11·w_y``, ``Ĉ = |w|² + l11² − l12²``.

Expanding ``|w|²`` gives the paper's printed coefficients term by term, with one
correction: in eq. (28) the term ``2·l8·l15·cos(θ8 − θ15)`` of Ĉ carries "+"
(as in eq. 22 and in the compact eq. 31), not the printed "−" (with "−" the
loop misses closure by ~0.3 m on the paper's own designs).

Each angle is the raw root (eqs. 25, 29)::

    t = 2·atan2(−B + s·√(A² + B² − C²), C − A),   t in (−2π, 2π],

with an explicit branch sign ``s``.  Seed 002's "codo arriba" (Table 2) is
``s11 = +1``, ``s12 = −1``.  The two angles are solved *independently*, as in
the paper; they describe the same assembly (the loop closes) when
``s11 = −s12``.  In the language of :mod:`~mechsynth.kinematics.fourbar`
(``Q`` ↔ crank tip B, ``P`` ↔ rocker pivot D), ``s11 = +sigma`` and
``s12 = −sigma``: ``sigma = +1`` puts P11 to the left of the directed line
``Q → P``.  Both radicands equal 16 × the squared area of the triangle
(|w|, l11, l12) in exact arithmetic; each is returned as computed by its own
formula.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .loops import ComplexArray, FloatArray, solve_trig

__all__ = ["FiveBarDyad", "fivebar_dyad"]


@dataclass(frozen=True)
class FiveBarDyad:
    """Solved five-bar dyad, every field broadcast to a common shape.

    Attributes
    ----------
    theta11, theta12 : ndarray
        Raw angles of the couplers ``Q → P11`` (l11) and ``P → P11`` (l12), in
        (−2π, 2π] as eqs. (29) and (25) give them; NaN where not assembled.
    Q, P : ndarray of complex
        The two known joints the dyad closes between.
    P11 : ndarray of complex
        The dyad joint from the l12 side, ``P + l12·e^{jθ12}``.
    P11_from_Q : ndarray of complex
        The same joint from the l11 side, ``Q + l11·e^{jθ11}``; equal to
        :attr:`P11` when the branch signs are consistent (``s11 = −s12``).
    radicand11, radicand12 : ndarray
        ``Â² + B̂² − Ĉ²`` (eq. 29) and ``Ā² + B̄² − C̄²`` (eq. 25); negative where
        the dyad cannot close (seed 002 eq. 59 applied to the five-bar).
    e11, e12 : ndarray of complex
        Unit vectors ``e^{jθ11}``, ``e^{jθ12}`` (computed without trigonometric
        calls).
    """

    theta11: FloatArray
    theta12: FloatArray
    Q: ComplexArray
    P: ComplexArray
    P11: ComplexArray
    P11_from_Q: ComplexArray
    radicand11: FloatArray
    radicand12: FloatArray
    e11: ComplexArray
    e12: ComplexArray

    @property
    def assembled(self) -> np.ndarray:
        """True where both radicands are >= 0 (and finite)."""
        with np.errstate(invalid="ignore"):
            return (self.radicand11 >= 0.0) & (self.radicand12 >= 0.0)

    @property
    def closure(self) -> FloatArray:
        """Loop-closure residual ``|Q + l11·e^{jθ11} − P − l12·e^{jθ12}|`` (eq. 18)."""
        return np.abs(self.P11_from_Q - self.P11)


def _unit_from_half_angle(y: FloatArray, x: FloatArray) -> ComplexArray:
    """``e^{jt}`` for ``t = 2·atan2(y, x)``: ``(x + jy)² / (x² + y²)``, no trig call."""
    z = x + 1j * y
    with np.errstate(invalid="ignore", divide="ignore"):
        return z * z * (1.0 / (x * x + y * y))


def fivebar_dyad(
    Q: ArrayLike,
    l11: ArrayLike,
    P: ArrayLike,
    l12: ArrayLike,
    s11: ArrayLike = 1,
    s12: ArrayLike = -1,
) -> FiveBarDyad:
    """Close the dyad ``Q + l11·e^{jθ11} = P + l12·e^{jθ12}`` (seed 002 eqs. 18–29).

    Parameters
    ----------
    Q : array_like of complex
        End of the first input link (seed 002: ``O4 + l9·e^{jθ9}``).
    l11 : array_like
        Coupler length from ``Q`` to the dyad joint.
    P : array_like of complex
        End of the second input link (seed 002: ``O8 + l8·e^{jθ8}``).
    l12 : array_like
        Coupler length from ``P`` to the dyad joint.
    s11, s12 : array_like, +1 or -1
        Root signs of eqs. (29) and (25); the default is the paper's "codo
        arriba" (Table 2): ``s11 = +1``, ``s12 = −1``.

    Returns
    -------
    FiveBarDyad
        Never raises: where the dyad cannot close the angles and points are NaN
        and the radicands negative.

    Notes
    -----
    ``w = P − Q`` is the paper's ``l15·e^{jθ15} + l8·e^{jθ8} − l9·e^{jθ9}``; the
    coefficients are eqs. (22) and (28) (the latter with the sign of its
    ``l8·l15`` term fixed, see the module docstring).
    """
    Q = np.asarray(Q, dtype=complex)
    P = np.asarray(P, dtype=complex)
    l11 = np.asarray(l11, dtype=float)
    l12 = np.asarray(l12, dtype=float)
    s11 = np.asarray(s11, dtype=float)
    s12 = np.asarray(s12, dtype=float)
    w = P - Q
    wx = w.real
    wy = w.imag
    ww = wx * wx + wy * wy
    # Eq. (22): θ12.
    a12 = 2.0 * l12 * wx
    b12 = 2.0 * l12 * wy
    c12 = ww + l12 * l12 - l11 * l11
    # Eq. (28), "+" fix: θ11.
    a11 = -2.0 * l11 * wx
    b11 = -2.0 * l11 * wy
    c11 = ww + l11 * l11 - l12 * l12
    t12, rad12 = solve_trig(a12, b12, c12, s12)
    t11, rad11 = solve_trig(a11, b11, c11, s11)
    with np.errstate(invalid="ignore"):
        root12 = np.sqrt(rad12)
        root11 = np.sqrt(rad11)
    e12 = _unit_from_half_angle(-b12 + s12 * root12, c12 - a12)
    e11 = _unit_from_half_angle(-b11 + s11 * root11, c11 - a11)
    P11 = P + l12 * e12
    P11q = Q + l11 * e11
    shape = np.broadcast_shapes(t11.shape, t12.shape, Q.shape, P.shape)

    def b(a: np.ndarray) -> np.ndarray:
        return np.broadcast_to(a, shape)

    return FiveBarDyad(
        theta11=b(t11),
        theta12=b(t12),
        Q=b(Q),
        P=b(P),
        P11=b(P11),
        P11_from_Q=b(P11q),
        radicand11=b(rad11),
        radicand12=b(rad12),
        e11=b(e11),
        e12=b(e12),
    )
