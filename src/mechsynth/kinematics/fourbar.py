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
tests); the computation is done in real arithmetic, without trigonometric calls
on the solved angles (numpy's sin/cos are scalar and dominate otherwise).
The radicand ``a² + b² − c²`` of eq. (8) is returned: negative means
the loop does not close at that crank angle (seed 000 eqs. 7–8).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from .loops import ComplexArray, FloatArray, cos_sin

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
    """Solved positions of a four-bar, every array broadcast to (designs, positions).

    Stored in real arithmetic (fast); complex joint positions are properties.

    Attributes
    ----------
    theta2, theta3, theta4 : ndarray
        Crank, coupler and rocker angles; θ3 and θ4 in (−π, π] (equal modulo
        2π to the raw ``2·atan2(·, ·)`` values of the Freudenstein solves), NaN
        where not assembled.
    x0, y0 : ndarray
        Crank pivot A.
    bx, by, cx, cy, dx, dy : ndarray
        B, C and D *relative to A*.
    radicand : ndarray
        Radicand ``a² + b² − c²`` of the θ4 solve, eq. (8) (seed 000 eq. 7, seed
        002 eq. 59).  The θ3 solve, eq. (15), has the identical radicand
        ``2·BD²·(r3² + r4²) − BD⁴ − (r3² − r4²)²`` (16 × squared area of triangle
        B, C, D), so ``radicand3`` is the same array.
    """

    theta2: FloatArray
    theta3: FloatArray
    theta4: FloatArray
    x0: FloatArray
    y0: FloatArray
    bx: FloatArray
    by: FloatArray
    cx: FloatArray
    cy: FloatArray
    dx: FloatArray
    dy: FloatArray
    radicand: FloatArray

    @property
    def radicand3(self) -> FloatArray:
        """Radicand of the θ3 solve (eq. 15; seed 000 eq. 8) — equal to :attr:`radicand`."""
        return self.radicand

    @property
    def assembled(self) -> np.ndarray:
        """True where the loop closes (radicand >= 0)."""
        with np.errstate(invalid="ignore"):
            return self.radicand >= 0.0

    @property
    def A(self) -> ComplexArray:
        """Crank ground pivot."""
        return np.broadcast_to(self.x0 + 1j * self.y0, self.theta2.shape)

    @property
    def B(self) -> ComplexArray:
        """Crank–coupler joint."""
        return (self.x0 + self.bx) + 1j * (self.y0 + self.by)

    @property
    def C(self) -> ComplexArray:
        """Coupler–rocker joint."""
        return (self.x0 + self.cx) + 1j * (self.y0 + self.cy)

    @property
    def D(self) -> ComplexArray:
        """Rocker ground pivot."""
        return np.broadcast_to((self.x0 + self.dx) + 1j * (self.y0 + self.dy), self.theta2.shape)

    @property
    def e3(self) -> ComplexArray:
        """Unit vector of the coupler, ``e^{jθ3}`` (no trigonometric call)."""
        return _unit((self.cx - self.bx) + 1j * (self.cy - self.by))

    @property
    def e4(self) -> ComplexArray:
        """Unit vector of the rocker, ``e^{jθ4}``."""
        return _unit((self.cx - self.dx) + 1j * (self.cy - self.dy))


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

    With ``d = D − B = r1·e^{jθ1} − r2·e^{jθ2}`` the loop closure gives eq. (8),
    ``a4·cos θ4 + b4·sin θ4 + c4 = 0`` with ``a4 = 2·r4·d_x``, ``b4 = 2·r4·d_y``,
    ``c4 = |d|² + r4² − r3²``, and eq. (15), ``a3 = −2·r3·d_x``, ``b3 = −2·r3·d_y``,
    ``c3 = |d|² + r3² − r4²``; their roots with signs ``−sigma`` (θ4) and
    ``+sigma`` (θ3) in :func:`~mechsynth.kinematics.loops.solve_trig` are the
    intersection of the circles (B, r3) and (D, r4) on side sigma.  That is how
    C is computed here — ``C − D = −d·(c4 − jσ√rad)/(2|d|²)`` — in real
    arithmetic, then ``θ4 = angle(C − D)``, ``θ3 = angle(C − B)``.  Unlike the
    half-angle form it has no 0/0 where the other root is t = π, and it needs
    only one ``tan`` per crank angle (see :func:`~mechsynth.kinematics.loops.cos_sin`).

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
    f = float
    r1 = np.asarray(r1, dtype=f)
    r2 = np.asarray(r2, dtype=f)
    r3 = np.asarray(r3, dtype=f)
    r4 = np.asarray(r4, dtype=f)
    theta2 = np.asarray(theta2, dtype=f)
    sigma = np.asarray(sigma, dtype=f)
    c1, s1 = cos_sin(theta1)
    c2, s2 = cos_sin(theta2)
    gx = r1 * c1
    gy = r1 * s1
    bx = r2 * c2
    by = r2 * s2
    dx = gx - bx  # d = D − B
    dy = gy - by
    dd = dx * dx + dy * dy
    k = dd + (r4 * r4 - r3 * r3)  # c4 of eq. (8)
    rad = (4.0 * r4 * r4) * dd - k * k  # a4² + b4² − c4²
    bad = rad < 0.0
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # sqrt of the clipped radicand keeps NaN out of arctan2 (whose NaN path is
        # ~4x slower); non-assembled entries are set to NaN once at the end.
        sh = sigma * np.sqrt(np.maximum(rad, 0.0))
        # C − D = −d·(k − jσ√rad)/(2|d|²): the root of eq. (8) with sign −σ, written
        # as the dyad (circle) solution, which has no half-angle 0/0 degeneracy.
        inv = -0.5 / dd
        ex = (dx * k + dy * sh) * inv
        ey = (dy * k - dx * sh) * inv
    cx = gx + ex
    cy = gy + ey
    t4 = np.arctan2(ey, ex)
    t3 = np.arctan2(cy - by, cx - bx)
    nan = np.nan
    t4 = np.where(bad, nan, t4)
    t3 = np.where(bad, nan, t3)
    cx = np.where(bad, nan, cx)
    cy = np.where(bad, nan, cy)
    shape = t4.shape
    bc = np.broadcast_to
    return FourBarPose(
        theta2=bc(theta2, shape),
        theta3=t3,
        theta4=t4,
        x0=bc(np.asarray(x0, dtype=f), shape),
        y0=bc(np.asarray(y0, dtype=f), shape),
        bx=bc(bx, shape),
        by=bc(by, shape),
        cx=cx,
        cy=cy,
        dx=bc(gx, shape),
        dy=bc(gy, shape),
        radicand=rad,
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
    uses the equivalent cross-product form: with ``b = B − A``, ``e = C − D``,
    ``P = A + b·((D − A) × e)/(b × e)``.

    Returns
    -------
    point : ndarray of complex
        The ICR; non-finite (inf) where crank and rocker are parallel (ICR at
        infinity), NaN where the linkage is not assembled.
    cross : ndarray
        ``(B − A) × (C − D)``; zero means parallel lines.
    """
    ex = pose.cx - pose.dx
    ey = pose.cy - pose.dy
    cross = pose.bx * ey - pose.by * ex
    num = pose.dx * ey - pose.dy * ex
    with np.errstate(invalid="ignore", divide="ignore"):
        s = num / cross
        px = pose.x0 + s * pose.bx
        py = pose.y0 + s * pose.by
        pt = px + 1j * py
    pt = np.where(cross == 0.0, complex(np.inf, np.inf), pt)
    return pt, cross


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
