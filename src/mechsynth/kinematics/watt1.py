"""The Watt I six-bar knee of seed 000 (sections 3.2, 3.3, 3.6): hand-written position analysis.

The knee problem (:mod:`mechsynth.problems.knee`) does not use this module: its
kinematics are the linkage description ``kinematics/library/watt1_knee.toml``,
compiled into a vectorised program (:mod:`mechsynth.kinematics.compile`).  This
independent, hand-written model of the same linkage stays as the reference the
program is tested against (``tests/test_linkage.py``, ``tests/test_knee.py``:
every joint to 1e-12) and as the baseline of ``benchmarks/bench_linkage.py``.

Conventions (the seed 000 spec, ``/work/shared/specs/knee-watt1.md``)
-------------------------------------------------------------------
Points are complex numbers ``x + 1j*y``; every angle is absolute, measured from
+x counter-clockwise, in radians.

Lower loop ABCD (section 3.3.1), solved by
:func:`~mechsynth.kinematics.fourbar.fourbar_pose`:

* ``A = (x0, y0)``, ``D = A + r1·e^{jθ1}`` (ground link r1 = the tibia),
  ``B = A + r2·e^{jθ2}`` (crank r2, θ2 absolute),
  ``C = B + r3·e^{jθ3} = D + r4·e^{jθ4}``.
* Circuit ``sigma = +1`` puts C to the left of the directed line B → D, ``-1``
  to the right (the lead's four-bar convention; on a Grashof crank-rocker a
  fixed sigma is one assembly mode).

Ternary links (section 3.6):

* BCE, sides ``r3 = BC``, ``r5 = CE``, ``r9 = BE``:
  ``E = B + r9·e^{jθ9}`` with ``θ9 = θ3 + b``, ``b`` the interior angle at B
  (law of cosines, eq. 4), so E lies to the left of B → C.
* CDF, sides ``r4 = DC``, ``r8 = CF``, ``r10 = DF``:
  ``F = D + r10·e^{jθ10}`` with ``θ10 = θ4 − d``, ``d`` the interior angle at D
  (eq. 5), so F lies to the right of D → C.
* ``θ5 = angle(E − C)``, ``θ8 = angle(F − C)``.

Both are evaluated without trigonometric calls:
``E = B + u·(C − B)`` and ``F = D + v·(C − D)`` with the per-design complex
factors ``u = (r9/r3)·e^{jb}`` and ``v = (r10/r4)·e^{−jd}``
(:func:`ternary_factors`).

Upper loop CEFG (section 3.3.2), ``r5 + r6 = r8 + r7``:

* G joins the thigh link r6 (E–G: "E y G definen el muslo") and r7 (F–G):
  ``G = E + r6·e^{jθ6} = F + r7·e^{jθ7}``, found as the intersection of the
  circles (E, r6) and (F, r7) by
  :func:`~mechsynth.kinematics.loops.circle_intersection`.
* Circuit ``tau = +1`` puts G to the left of the directed line E → F.
* ``θ6 = angle(G − E)`` is the knee flexion of eqs. 9–12, measured from +x
  (see :mod:`mechsynth.problems.knee` for why this reading, rather than an angle
  from the y axis, is the one the published design supports).

Angles reported by :class:`Watt1Pose` are wrapped to [−π, π]; compare them
modulo 2π.  Nothing here raises on a non-assemblable design: positions that do
not exist are NaN and the corresponding radicand is negative (or NaN where a
ternary triangle does not exist, which :attr:`Watt1Pose.margin_bce` /
:attr:`Watt1Pose.margin_cdf` report).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .fourbar import FourBarPose, fourbar_pose, icr
from .loops import (
    ComplexArray,
    FloatArray,
    circle_intersection,
    triangle_angle,
    triangle_margin,
    wrap_angle,
)

__all__ = [
    "Watt1Links",
    "Watt1Pose",
    "ternary_factors",
    "watt1_pose",
]



@dataclass(frozen=True)
class Watt1Links:
    """Dimensions and ground placement of a Watt I six-bar (seed 000, Table 2).

    Every field is converted to a float array; fields broadcast together, e.g.
    shaped (designs, 1) against crank angles shaped (designs, positions).

    Attributes
    ----------
    r1, r2, r3, r4 : array_like
        Ground (tibia, A–D), crank (A–B), coupler (B–C) and rocker (D–C) lengths.
    r5, r9 : array_like
        Sides C–E and B–E of the ternary link BCE (with r3).
    r8, r10 : array_like
        Sides C–F and D–F of the ternary link CDF (with r4).
    r6, r7 : array_like
        Thigh link E–G and link F–G of the upper loop.
    x0, y0 : array_like
        Crank pivot A.
    theta1 : array_like
        Absolute angle of the ground link A → D (rad).
    """

    r1: ArrayLike
    r2: ArrayLike
    r3: ArrayLike
    r4: ArrayLike
    r5: ArrayLike
    r6: ArrayLike
    r7: ArrayLike
    r8: ArrayLike
    r9: ArrayLike
    r10: ArrayLike
    x0: ArrayLike = 0.0
    y0: ArrayLike = 0.0
    theta1: ArrayLike = 0.0

    def __post_init__(self) -> None:
        for fd in fields(self):
            object.__setattr__(self, fd.name, np.asarray(getattr(self, fd.name), dtype=float))

    @property
    def A(self) -> ComplexArray:
        """Crank pivot ``A = x0 + j·y0``."""
        return self.x0 + 1j * self.y0

    @property
    def D(self) -> ComplexArray:
        """Rocker pivot ``D = A + r1·e^{jθ1}``."""
        return self.A + self.r1 * np.exp(1j * self.theta1)

    @property
    def is_scalar(self) -> bool:
        """True when every field is a scalar (a single design)."""
        return all(np.ndim(getattr(self, fd.name)) == 0 for fd in fields(self))


def ternary_factors(links: Watt1Links) -> tuple[ComplexArray, ComplexArray]:
    """Complex factors placing E and F on the ternary links, without trigonometry.

    ``E = B + u·(C − B)`` and ``F = D + v·(C − D)`` with

    * ``u = (r9/r3)·e^{jb}``, ``b`` the angle at B of triangle BCE (seed 000 eq. 4:
      ``cos b = (r3² + r9² − r5²)/(2·r3·r9)``), i.e. ``θ9 = θ3 + b``;
    * ``v = (r10/r4)·e^{−jd}``, ``d`` the angle at D of triangle CDF (eq. 5:
      ``cos d = (r4² + r10² − r8²)/(2·r4·r10)``), i.e. ``θ10 = θ4 − d``.

    The sines come from Heron's radicand ``4·r3²·r9² − (r3² + r9² − r5²)²``
    (16 × squared area), so both factors are NaN where the triangle does not
    exist (and non-finite for a zero r3 or r4).
    """
    r3, r4, r5 = links.r3, links.r4, links.r5
    r8, r9, r10 = links.r8, links.r9, links.r10
    with np.errstate(invalid="ignore", divide="ignore"):
        kb = r3 * r3 + r9 * r9 - r5 * r5
        hb = np.sqrt(4.0 * r3 * r3 * r9 * r9 - kb * kb)
        u = (kb + 1j * hb) / (2.0 * r3 * r3)
        kd = r4 * r4 + r10 * r10 - r8 * r8
        hd = np.sqrt(4.0 * r4 * r4 * r10 * r10 - kd * kd)
        v = (kd - 1j * hd) / (2.0 * r4 * r4)
    return u, v


@dataclass(frozen=True)
class Watt1Pose:
    """Solved positions of the Watt I six-bar, broadcast to (designs, positions).

    Attributes
    ----------
    lower : FourBarPose
        The lower loop ABCD (joints A–D, θ2–θ4, radicands of seed 000 eqs. 7–8).
    E, F, G : ndarray of complex
        Ternary joints E (on BCE), F (on CDF) and the upper joint G.
    b, d : ndarray
        Interior angles at B of triangle BCE and at D of triangle CDF (NaN where
        the triangle does not exist).
    radicand_upper : ndarray
        ``4·|EF|²·r6² − (|EF|² + r6² − r7²)²`` of the G solve (16 × squared area
        of triangle EFG): negative where the upper loop does not close, NaN where
        E or F do not exist.
    margin_bce, margin_cdf : ndarray
        Triangle-inequality margins of BCE (r3, r5, r9) and CDF (r4, r8, r10):
        longest side minus the sum of the two others, ``<= 0`` where the
        triangle exists (seed 000 eqs. 4–5).
    tau : ndarray
        Upper circuit used (+1: G left of E → F).
    """

    lower: FourBarPose
    E: ComplexArray
    F: ComplexArray
    G: ComplexArray
    b: FloatArray
    d: FloatArray
    radicand_upper: FloatArray
    margin_bce: FloatArray
    margin_cdf: FloatArray
    tau: FloatArray

    # joints of the lower loop
    @property
    def A(self) -> ComplexArray:
        return self.lower.A

    @property
    def B(self) -> ComplexArray:
        return self.lower.B

    @property
    def C(self) -> ComplexArray:
        return self.lower.C

    @property
    def D(self) -> ComplexArray:
        return self.lower.D

    @property
    def joints(self) -> dict[str, ComplexArray]:
        """Every joint, ``{"A": ..., ..., "G": ...}``."""
        return {
            "A": self.A,
            "B": self.B,
            "C": self.C,
            "D": self.D,
            "E": self.E,
            "F": self.F,
            "G": self.G,
        }

    # radicands
    @property
    def radicand_lower(self) -> FloatArray:
        """Radicand of the θ4 solve (seed 000 eq. 7, A.7)."""
        return self.lower.radicand

    @property
    def radicand_lower3(self) -> FloatArray:
        """Radicand of the θ3 solve (seed 000 eq. 8, A.14); equal to eq. 7's."""
        return self.lower.radicand3

    @property
    def assembled(self) -> NDArray[np.bool_]:
        """True where both loops close and both ternary triangles exist."""
        with np.errstate(invalid="ignore"):
            return (
                self.lower.assembled
                & (self.radicand_upper >= 0.0)
                & (self.margin_bce <= 0.0)
                & (self.margin_cdf <= 0.0)
                & np.isfinite(self.G)
            )

    # angles (absolute, wrapped to [-π, π])
    @property
    def theta2(self) -> FloatArray:
        """Crank angle θ2 as given."""
        return self.lower.theta2

    @property
    def theta3(self) -> FloatArray:
        """Coupler angle θ3 (B → C)."""
        return wrap_angle(self.lower.theta3)

    @property
    def theta4(self) -> FloatArray:
        """Rocker angle θ4 (D → C)."""
        return wrap_angle(self.lower.theta4)

    @property
    def theta5(self) -> FloatArray:
        """θ5 = angle(E − C) (section 3.6)."""
        return np.angle(self.E - self.C)

    @property
    def theta6(self) -> FloatArray:
        """θ6 = angle(G − E), the thigh link r6: knee flexion of eqs. 9–12."""
        return np.angle(self.G - self.E)

    @property
    def theta7(self) -> FloatArray:
        """θ7 = angle(G − F)."""
        return np.angle(self.G - self.F)

    @property
    def theta8(self) -> FloatArray:
        """θ8 = angle(F − C) (section 3.6)."""
        return np.angle(self.F - self.C)

    @property
    def theta9(self) -> FloatArray:
        """θ9 = θ3 + b (section 3.6): direction B → E."""
        return wrap_angle(self.lower.theta3 + self.b)

    @property
    def theta10(self) -> FloatArray:
        """θ10 = θ4 − d (section 3.6): direction D → F."""
        return wrap_angle(self.lower.theta4 - self.d)

    @property
    def icr(self) -> ComplexArray:
        """ICR of the lower coupler (seed 000 eqs. 15–17); non-finite when crank ∥ rocker."""
        return icr(self.lower)[0]


def watt1_pose(
    links: Watt1Links, theta2: ArrayLike, sigma: ArrayLike = 1, tau: ArrayLike = 1
) -> Watt1Pose:
    """Position analysis of the Watt I six-bar at crank angles ``theta2`` (seed 000 §3.6).

    Parameters
    ----------
    links : Watt1Links
        Dimensions, e.g. fields shaped (designs, 1).
    theta2 : array_like
        Absolute crank angles, e.g. shaped (designs, positions).
    sigma : array_like, +1 or -1
        Lower circuit (+1: C left of B → D).
    tau : array_like, +1 or -1
        Upper circuit (+1: G left of E → F).

    Returns
    -------
    Watt1Pose
        Never raises; see the module docstring for the NaN / radicand flags.
    """
    lower = fourbar_pose(
        links.r1, links.r2, links.r3, links.r4, links.theta1, theta2, sigma, links.x0, links.y0
    )
    u, v = ternary_factors(links)
    B, C, D = lower.B, lower.C, lower.D
    E = B + u * (C - B)
    F = D + v * (C - D)
    tau_a = np.asarray(tau, dtype=float)
    G, rad_u = circle_intersection(E, links.r6, F, links.r7, tau_a)
    shape = lower.B.shape
    return Watt1Pose(
        lower=lower,
        E=E,
        F=F,
        G=G,
        b=triangle_angle(links.r3, links.r9, links.r5),
        d=triangle_angle(links.r4, links.r10, links.r8),
        radicand_upper=np.broadcast_to(rad_u, shape),
        margin_bce=triangle_margin(links.r3, links.r5, links.r9),
        margin_cdf=triangle_margin(links.r4, links.r8, links.r10),
        tau=tau_a,
    )
