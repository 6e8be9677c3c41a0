"""The planar four-bar ABCD: position analysis, coupler points, ICR, transmission, Grashof.

Conventions (seed 000 spec, used by every mechanism in the package)
-----------------------------------------------------------------
All angles are absolute, measured from +x counter-clockwise, in radians.

* ``A = (x0, y0)`` is the crank's ground pivot, ``D = A + r1·e^{jθ1}`` the
  rocker's ground pivot (r1 = ground link, at any angle θ1).
* ``B = A + r2·e^{jθ2}`` (r2 = crank, θ2 absolute: eq. R2 = R0 + r2·e^{jθ2}).
* ``C = B + r3·e^{jθ3} = D + r4·e^{jθ4}`` (r3 = coupler, r4 = rocker).
* Circuit ``sigma = +1`` puts C to the *left* of the directed line B → D
  (counter-clockwise side), ``sigma = -1`` to the right.  A Grashof crank-rocker
  never changes circuit, so a fixed sigma is one assembly mode.

θ4 and θ3 come from the Freudenstein form ``a·cos t + b·sin t + c = 0`` written
with absolute angles (seed 002 eqs. 8 and 15, equivalent to seed 000 Annex A
applied to θ2 − θ1), solved by :func:`~mechsynth.kinematics.loops.solve_trig`.
The root sign that realises circuit sigma is ``s4 = -sigma`` for θ4 and
``s3 = +sigma`` for θ3 (checked against a direct circle intersection in the
tests).  The radicand ``a² + b² − c²`` of eq. (8) is returned: negative means
the loop does not close at that crank angle (seed 000 eqs. 7–8).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from .loops import ComplexArray, FloatArray, half_angle_cos_sin, line_intersection, solve_trig

__all__ = [
    "FourBarPose",
    "GrashofType",
    "coupler_point",
    "fourbar_pose",
    "grashof_type",
    "icr",
    "transmission_angle",
    "transmission_angle_extremes",
]


@dataclass(frozen=True)
class FourBarPose:
    """Solved positions of a four-bar, every field broadcast to (designs, positions).

    Attributes
    ----------
    theta2, theta3, theta4 : ndarray
        Crank, coupler and rocker angles (θ3, θ4 raw values in (-2π, 2π]; NaN
        where not assembled).
    A, B, C, D : ndarray of complex
        Joint positions.
    radicand : ndarray
        Radicand of the θ4 solve (eq. 7 of seed 000, eq. 59 of seed 002).
    radicand3 : ndarray
        Radicand of the θ3 solve (eq. 8 of seed 000).
    """

    theta2: FloatArray
    theta3: FloatArray
    theta4: FloatArray
    A: ComplexArray
    B: ComplexArray
    C: ComplexArray
    D: ComplexArray
    radicand: FloatArray
    radicand3: FloatArray

    @property
    def assembled(self) -> np.ndarray:
        """True where the loop closes (both radicands >= 0 and finite)."""
        with np.errstate(invalid="ignore"):
            return (self.radicand >= 0.0) & (self.radicand3 >= 0.0)

    @property
    def e3(self) -> ComplexArray:
        """Unit vector of the coupler, ``e^{jθ3}`` (no trigonometric call)."""
        return _unit(self.C - self.B)

    @property
    def e4(self) -> ComplexArray:
        """Unit vector of the rocker, ``e^{jθ4}``."""
        return _unit(self.C - self.D)


def _unit(z: ComplexArray) -> ComplexArray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return z / np.abs(z)


def fourbar_pose(
    r1: ArrayLike,
    r2: ArrayLike,
    r3: ArrayLike,
    r4: ArrayLike,
    theta1: ArrayLike,
    theta2: ArrayLike,
    sigma: ArrayLike = 1,
    x0: ArrayLike = 0.0,
    y0: ArrayLike = 0.0,
) -> FourBarPose:
    """Position analysis of the four-bar for given crank angles.

    Parameters
    ----------
    r1, r2, r3, r4 : array_like
        Ground, crank, coupler and rocker lengths, e.g. shaped (n, 1).
    theta1 : array_like
        Absolute angle of the ground link A → D.
    theta2 : array_like
        Absolute crank angles, e.g. shaped (n, positions).
    sigma : array_like, +1 or -1
        Circuit (see module docstring).
    x0, y0 : array_like
        Crank pivot A.

    Returns
    -------
    FourBarPose
        Never raises: non-assemblable positions give NaN angles/points and a
        negative radicand.
    """
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    r3 = np.asarray(r3, dtype=float)
    r4 = np.asarray(r4, dtype=float)
    theta2 = np.asarray(theta2, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    A = np.asarray(x0, dtype=float) + 1j * np.asarray(y0, dtype=float)
    g = r1 * np.exp(1j * np.asarray(theta1, dtype=float))  # ground vector A -> D
    e2 = np.exp(1j * theta2)
    crank = r2 * e2
    # d = D - B = g - crank.  Eq. (8): a4 cos θ4 + b4 sin θ4 + c4 = 0.
    d = g - crank
    dd = d.real * d.real + d.imag * d.imag
    a4 = 2.0 * r4 * d.real
    b4 = 2.0 * r4 * d.imag
    c4 = dd + r4 * r4 - r3 * r3
    # Eq. (15): a3 cos θ3 + b3 sin θ3 + c3 = 0 with a3 = -2 r3 d.x, b3 = -2 r3 d.y.
    a3 = -2.0 * r3 * d.real
    b3 = -2.0 * r3 * d.imag
    c3 = dd + r3 * r3 - r4 * r4
    t4, rad4 = solve_trig(a4, b4, c4, -sigma)
    t3, rad3 = solve_trig(a3, b3, c3, sigma)
    B = A + crank
    D = A + g
    # Coupler joint from the θ4 solution, trig-free (cos, sin of t4 from the half angle).
    with np.errstate(invalid="ignore"):
        root = np.sqrt(rad4)
    c4c, s4c = half_angle_cos_sin(-b4 - sigma * root, c4 - a4)
    C = D + r4 * (c4c + 1j * s4c)
    shape = np.broadcast_shapes(t3.shape, t4.shape, np.shape(A), np.shape(D))
    return FourBarPose(
        theta2=np.broadcast_to(theta2, shape),
        theta3=np.broadcast_to(t3, shape),
        theta4=np.broadcast_to(t4, shape),
        A=np.broadcast_to(A, shape),
        B=np.broadcast_to(B, shape),
        C=np.broadcast_to(C, shape),
        D=np.broadcast_to(D, shape),
        radicand=np.broadcast_to(rad4, shape),
        radicand3=np.broadcast_to(rad3, shape),
    )


def coupler_point(pose: FourBarPose, rcx: ArrayLike, rcy: ArrayLike) -> ComplexArray:
    """Coupler point ``P = B + (rcx + j·rcy)·e^{jθ3}`` in the coupler's frame (B, B→C).

    This is eq. A.15 of seed 000 with its misprint corrected (the printed
    ``e^{j(90+θ2)}`` should be ``e^{j(90°+θ3)}``).
    """
    rc = np.asarray(rcx, dtype=float) + 1j * np.asarray(rcy, dtype=float)
    return pose.B + rc * pose.e3


def icr(pose: FourBarPose) -> tuple[ComplexArray, FloatArray]:
    """Instant centre of rotation of the coupler relative to ground (seed 000 eqs. 15–17).

    The ICR P13 is the intersection of the crank line A–B with the rocker line
    D–C.  Eqs. 16–17 use ``tan θ2``, ``tan θ4`` and are singular at ±90°; this
    uses the equivalent cross-product form.

    Returns
    -------
    point : ndarray of complex
        The ICR; non-finite where crank and rocker are parallel (ICR at infinity)
        or where the linkage is not assembled.
    cross : ndarray
        ``(B - A) × (C - D)``; zero means parallel lines.
    """
    return line_intersection(pose.A, pose.B - pose.A, pose.D, pose.C - pose.D)


def transmission_angle(r3: ArrayLike, r4: ArrayLike, bd: ArrayLike) -> FloatArray:
    """Transmission angle μ between coupler and rocker for a diagonal length ``bd = |BD|``.

    ``μ = acos((r3² + r4² − bd²)/(2·r3·r4))`` (seed 000 eq. 6; seed 002 eqs. 50–53).
    """
    r3 = np.asarray(r3, dtype=float)
    r4 = np.asarray(r4, dtype=float)
    bd = np.asarray(bd, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.arccos(np.clip((r3 * r3 + r4 * r4 - bd * bd) / (2.0 * r3 * r4), -1.0, 1.0))


def transmission_angle_extremes(
    r1: ArrayLike, r2: ArrayLike, r3: ArrayLike, r4: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Extremes of the transmission angle over a full crank turn.

    Returns ``(μ at BD = |r1 − r2|, μ at BD = r1 + r2)``: the crank along the ground
    link (θ2 = θ1, seed 000 eq. 6, seed 002 eq. 50) and opposite it (θ2 = θ1 + π,
    seed 002 eq. 51).  Values outside the law-of-cosines domain are clipped,
    so a linkage that cannot reach that position reports 0 or π.
    """
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    return (
        transmission_angle(r3, r4, np.abs(r1 - r2)),
        transmission_angle(r3, r4, r1 + r2),
    )


class GrashofType(IntEnum):
    """Grashof classification of a four-bar (ground r1, crank r2, coupler r3, rocker r4)."""

    NON_GRASHOF = 0
    CRANK_ROCKER = 1
    DOUBLE_CRANK = 2
    DOUBLE_ROCKER = 3
    ROCKER_CRANK = 4
    CHANGE_POINT = 5


def grashof_type(r1: ArrayLike, r2: ArrayLike, r3: ArrayLike, r4: ArrayLike) -> np.ndarray:
    """Classify by Grashof's criterion ``s + l <= p + q``.

    Returns an integer array of :class:`GrashofType` codes: the shortest link
    decides the type of a Grashof chain (crank shortest: crank-rocker; ground
    shortest: double-crank; coupler shortest: double-rocker; rocker shortest:
    rocker-crank); ``s + l = p + q`` is a change-point linkage.
    """
    L = np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (r1, r2, r3, r4))))
    s = L.min(axis=0)
    lmax = L.max(axis=0)
    total = L.sum(axis=0)
    slack = (total - s - lmax) - (s + lmax)
    shortest = L.argmin(axis=0)
    by_shortest = np.array(
        [
            GrashofType.DOUBLE_CRANK,
            GrashofType.CRANK_ROCKER,
            GrashofType.DOUBLE_ROCKER,
            GrashofType.ROCKER_CRANK,
        ]
    )
    out = np.where(slack > 0, by_shortest[shortest], GrashofType.NON_GRASHOF)
    scale = np.maximum(lmax, 1e-300)
    out = np.where(np.abs(slack) <= 1e-12 * scale, GrashofType.CHANGE_POINT, out)
    return out.astype(int)
