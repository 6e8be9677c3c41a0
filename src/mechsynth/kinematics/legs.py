"""The eight-bar biped leg of seed 002: two four-bars on one crank shaft, closed by a five-bar.

Geometry (seed 002 section 2, as pinned down by /work/shared/specs/biped-eight-bar.md)
-------------------------------------------------------------------------------------
Complex points, absolute angles from +x, counter-clockwise, radians.

* Both cranks pivot at ``O = 0`` and turn with the same angle θ2:
  ``P2 = l2·e^{jθ2}``, ``P6 = l6·e^{jθ2}``.
* Ground pivots ``O4 = l1·e^{jθ1}`` and ``O8 = l5·e^{jθ5}``.
* Four-bar 1 (eqs. 1–16): ``P2 + l3·e^{jθ3} = O4 + l4·e^{jθ4} = P4``.
* Four-bar 2 (same equations, l5…l8): ``P6 + l7·e^{jθ7} = O8 + l8·e^{jθ8} = P8``.
* Ternary link A = {l4, l9, l10} turns with the rocker about O4:
  ``θ9 = θ4 − a1``, ``a1 = acos((l4² + l9² − l10²)/(2·l4·l9))``,
  ``Q = O4 + l9·e^{jθ9}``.
* Five-bar (eqs. 17–29): ``Q + l11·e^{jθ11} = P8 + l12·e^{jθ12} = P11``, ground
  vector ``l15·e^{jθ15} = O8 − O4`` (see :mod:`~mechsynth.kinematics.fivebar`).
* Ternary link B = {l12, l13, l14} has its vertex at P8 (eq. 32):
  ``θ14 = 2π − (a5 − θ12)``, ``a5 = acos((l12² + l14² − l13²)/(2·l12·l14))``.
* Foot ``E = l6·e^{jθ2} + l7·e^{jθ7} + l14·e^{jθ14}`` (eq. 32).

Every unknown angle is the raw Freudenstein root ``t = 2·atan2(−B + s·√(A² + B²
− C²), C − A)`` in (−2π, 2π] with the paper's coefficients (eqs. 8, 15, 22, 28,
the last with its sign typo fixed).  The branch signs of eqs. (30)/(31), "codo
arriba" of Tables 1/2, are ``s3 = +1, s4 = −1, s7 = +1, s8 = −1, s11 = +1,
s12 = −1`` (:data:`PAPER_SIGNS`).  In :func:`~mechsynth.kinematics.fourbar.fourbar_pose`
terms (root signs ``s4 = −sigma``, ``s3 = +sigma``) the paper's four-bars are
circuit ``sigma = +1``.

Two entry points:

* :func:`eightbar_pose` — the full analysis through
  :func:`~mechsynth.kinematics.fourbar.fourbar_pose` and
  :func:`~mechsynth.kinematics.fivebar.fivebar_dyad`, every joint, angle,
  radicand and triangle quantity (reports, tests);
* :func:`eightbar_core` — the lean path used by the optimiser: the same
  mathematics in real arithmetic, designs on the contiguous axis, both four-bars
  solved in one stacked array, one vectorised ``tan(θ2/2)`` as the only
  trigonometric call per position (the cosine and sine of ``2·atan2(Y, X)`` are
  ``(X + jY)²/(X² + Y²)``), and only what the objective and constraints need.
  It is tested against :func:`eightbar_pose`.

Raw angles and joints.  The raw half-angle root of eqs. (11)/(16)/(25)/(29) is
0/0 where the *other* root of the same equation is θ = π (``C = A``) and loses
precision near it (e.g. a rhombus four-bar).  The joints of the four-bars are
therefore taken from :func:`~mechsynth.kinematics.fourbar.fourbar_pose` (full
pose) or placed by the equivalent circle intersection (lean path), both exact
there; the reported raw θ3, θ4, θ7, θ8 are the paper's formula as printed
(fourbar_pose's own raw angles may differ from them by 2π).  The five-bar uses
the paper's formula for its angles (their raw values enter μ5 = θ12 − θ11 + 2π)
and for P11 and E, in both paths alike.

Neither raises on a non-assemblable design: angles and points are NaN and the
radicand is negative (the triangle margin positive) where it fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .fivebar import FiveBarDyad, fivebar_dyad
from .fourbar import FourBarPose, fourbar_pose
from .loops import ComplexArray, FloatArray, solve_trig, triangle_margin

__all__ = [
    "PAPER_SIGNS",
    "TRIANGLE_TOL",
    "BranchSigns",
    "EightBarCore",
    "EightBarPose",
    "clipped_cosine",
    "eightbar_core",
    "eightbar_pose",
]

TWO_PI = 2.0 * np.pi

#: Rounding allowance of the ternary-link triangles: a law-of-cosines cosine
#: within ``TRIANGLE_TOL`` of [−1, 1] is clipped into it, so a triangle that is
#: flat up to rounding (e.g. Table 6 case 9, ``l4 + l10 = l9`` to the printed
#: digits) exists, as seed 002 intends with its tolerance Tol_h (eqs. 46–49,
#: "not affected by decimal approximations").  A larger excursion gives NaN.
TRIANGLE_TOL = 1e-12


def clipped_cosine(c: ArrayLike) -> FloatArray:
    """Clip a law-of-cosines cosine into [−1, 1] when it is out by <= TRIANGLE_TOL.

    Values further out (no triangle) become NaN, as does NaN input.
    """
    c = np.asarray(c, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.where(np.abs(c) <= 1.0 + TRIANGLE_TOL, np.clip(c, -1.0, 1.0), np.nan)


def _tri_angle(adj1: FloatArray, adj2: FloatArray, opp: FloatArray) -> FloatArray:
    """Interior angle between ``adj1`` and ``adj2`` (law of cosines, eqs. 44–45),
    with the rounding allowance :data:`TRIANGLE_TOL`."""
    with np.errstate(invalid="ignore", divide="ignore"):
        c = (adj1 * adj1 + adj2 * adj2 - opp * opp) / (2.0 * adj1 * adj2)
        return np.arccos(clipped_cosine(c))


@dataclass(frozen=True)
class BranchSigns:
    """Root signs ``s`` of the six Freudenstein solves (seed 002 eqs. 30–31).

    Each is +1 or −1.  The default is the paper's "codo arriba" (Tables 1 and
    2).  ``s3 = −s4`` (and ``s7 = −s8``, ``s11 = −s12``) makes both angles of a
    loop describe one assembly; other combinations are allowed (the paper solves
    each angle independently) but then that loop does not close.
    """

    s3: int = 1
    s4: int = -1
    s7: int = 1
    s8: int = -1
    s11: int = 1
    s12: int = -1

    def __post_init__(self) -> None:
        for k, v in self.as_dict().items():
            if isinstance(v, bool) or v not in (1, -1):
                raise ValueError(f"branch sign '{k}' must be +1 or -1, got {v!r}")
            object.__setattr__(self, k, int(v))

    def as_dict(self) -> dict[str, int]:
        """The six signs by name (JSON-able)."""
        return {
            "s3": self.s3,
            "s4": self.s4,
            "s7": self.s7,
            "s8": self.s8,
            "s11": self.s11,
            "s12": self.s12,
        }

    @property
    def consistent(self) -> tuple[bool, bool, bool]:
        """Whether each loop's two roots describe one assembly (four-bar 1, 2, five-bar)."""
        return (self.s3 == -self.s4, self.s7 == -self.s8, self.s11 == -self.s12)


#: the paper's branch ("codo arriba", Tables 1/2; spec).
PAPER_SIGNS = BranchSigns()


@dataclass(frozen=True)
class EightBarPose:
    """Full position analysis of the eight-bar leg, arrays shaped like ``theta2``.

    Attributes
    ----------
    theta2 : ndarray
        Crank angles.
    theta3, theta4, theta7, theta8, theta11, theta12 : ndarray
        Raw solved angles in (−2π, 2π] exactly as the paper's formula gives them
        (eqs. 16, 11, 30, 25, 29); NaN where the loop does not close.
    theta9 : ndarray
        ``θ4 − a1`` (ternary link A).
    theta14 : ndarray
        ``2π − (a5 − θ12)`` (eq. 32).
    theta15, l15 : ndarray
        Angle and length of the five-bar ground vector ``O8 − O4``.
    O, O4, O8, P2, P6, P4, P8, Q, P11, E : ndarray of complex
        Joints: crank pivot, ground pivots, crank tips, rocker tips, ternary-A
        corner, five-bar joint, foot.
    radicand3, radicand4, radicand7, radicand8, radicand11, radicand12 : ndarray
        ``A² + B² − C²`` of each solve (eq. 59); negative: does not close.
    a1, a2, a3, a4, a5, a6 : ndarray
        Interior angles of the ternary links (eqs. 42–45): a1 at O4 (l4, l9),
        a2 at Q (l10, l9), a3 at P4 (l10, l4); a4 at P11 (l12, l13), a5 at P8
        (l12, l14), a6 at E (l14, l13); shape (..., 1).  NaN where the triangle
        does not exist (cosine outside [−1, 1] by more than :data:`TRIANGLE_TOL`).
    triangle_margin_A, triangle_margin_B : ndarray
        Largest side minus the sum of the other two (<= 0: the triangle exists).
    fourbar1, fourbar2 : FourBarPose
        The two four-bar solutions.
    fivebar : FiveBarDyad
        The five-bar solution.
    lengths : ndarray, shape (..., 14)
        The link lengths ``l1 … l14`` analysed.
    signs : BranchSigns
    """

    theta2: FloatArray
    theta3: FloatArray
    theta4: FloatArray
    theta7: FloatArray
    theta8: FloatArray
    theta9: FloatArray
    theta11: FloatArray
    theta12: FloatArray
    theta14: FloatArray
    theta15: FloatArray
    l15: FloatArray
    O: ComplexArray
    O4: ComplexArray
    O8: ComplexArray
    P2: ComplexArray
    P6: ComplexArray
    P4: ComplexArray
    P8: ComplexArray
    Q: ComplexArray
    P11: ComplexArray
    E: ComplexArray
    radicand3: FloatArray
    radicand4: FloatArray
    radicand7: FloatArray
    radicand8: FloatArray
    radicand11: FloatArray
    radicand12: FloatArray
    a1: FloatArray
    a2: FloatArray
    a3: FloatArray
    a4: FloatArray
    a5: FloatArray
    a6: FloatArray
    triangle_margin_A: FloatArray
    triangle_margin_B: FloatArray
    fourbar1: FourBarPose
    fourbar2: FourBarPose
    fivebar: FiveBarDyad
    lengths: FloatArray
    signs: BranchSigns

    @property
    def radicands(self) -> dict[str, FloatArray]:
        """The six radicands by solved angle."""
        return {
            "theta3": self.radicand3,
            "theta4": self.radicand4,
            "theta7": self.radicand7,
            "theta8": self.radicand8,
            "theta11": self.radicand11,
            "theta12": self.radicand12,
        }

    @property
    def mu5(self) -> FloatArray:
        """Five-bar transmission angle ``θ12 − θ11 + 2π`` from the raw angles (eq. 54)."""
        return self.theta12 - self.theta11 + TWO_PI

    @property
    def angle_sum_A(self) -> FloatArray:
        """``a1 + a2 + a3`` (eq. 42; π for an existing triangle)."""
        return self.a1 + self.a2 + self.a3

    @property
    def angle_sum_B(self) -> FloatArray:
        """``a4 + a5 + a6`` (eq. 43)."""
        return self.a4 + self.a5 + self.a6

    @property
    def assembled(self) -> np.ndarray:
        """True where every radicand is >= 0 and both ternary triangles exist
        (angles defined, i.e. within :data:`TRIANGLE_TOL`)."""
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(self.angle_sum_A) & np.isfinite(self.angle_sum_B)
            for r in self.radicands.values():
                ok = ok & (r >= 0.0)
        return ok

    def closure(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Loop-closure residuals of four-bar 1, four-bar 2 and the five-bar (eqs. 2, 18).

        ``|P2 + l3·e^{jθ3} − P4|``, ``|P6 + l7·e^{jθ7} − P8|`` and
        ``|Q + l11·e^{jθ11} − P8 − l12·e^{jθ12}|``, each angle taken from its own
        solve (P4, P8 from the rocker side).
        """
        l3 = self.lengths[..., 2:3]
        l7 = self.lengths[..., 6:7]
        r1 = np.abs(self.P2 + l3 * np.exp(1j * self.theta3) - self.P4)
        r2 = np.abs(self.P6 + l7 * np.exp(1j * self.theta7) - self.P8)
        return r1, r2, self.fivebar.closure


def _split(lengths: ArrayLike) -> list[FloatArray]:
    L = np.asarray(lengths, dtype=float)
    if L.shape[-1] != 14:
        raise ValueError(f"lengths must have 14 entries (l1…l14) on the last axis, got {L.shape}")
    return [L[..., i : i + 1] for i in range(14)]


def eightbar_pose(
    lengths: ArrayLike,
    theta1: ArrayLike,
    theta5: ArrayLike,
    theta2: ArrayLike,
    signs: BranchSigns = PAPER_SIGNS,
    origin: ArrayLike = 0.0,
) -> EightBarPose:
    """Full position analysis of the eight-bar leg (seed 002 eqs. 1–32).

    Parameters
    ----------
    lengths : array_like, shape (..., 14)
        ``l1 … l14``.
    theta1, theta5 : array_like, shape (...)
        Angles of the ground links O → O4 and O → O8.
    theta2 : array_like, shape (..., m)
        Crank angles (both cranks).
    signs : BranchSigns
        Root signs of the six solves; default the paper's.
    origin : array_like of complex
        The crank pivot O (the paper's frame has O = 0; a rigid motion of the
        frame is ``origin`` plus the same rotation added to θ1, θ5 and θ2).

    Returns
    -------
    EightBarPose
        Never raises on a non-assemblable design (NaN + negative radicand).
    """
    ls = _split(lengths)
    l1, l2, l3, l4, l5, l6, l7, l8, l9, l10, l11, l12, l13, l14 = ls
    t1 = np.asarray(theta1, dtype=float)[..., None]
    t5 = np.asarray(theta5, dtype=float)[..., None]
    theta2 = np.asarray(theta2, dtype=float)
    O = np.asarray(origin, dtype=complex)[..., None]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # Joints from fourbar_pose (circuit sigma = −s4); the raw angles and the
        # radicands of each solve from the paper's eqs. (8), (11), (15), (16).
        fb1 = fourbar_pose(l1, l2, l3, l4, t1, theta2, -signs.s4, O.real, O.imag)
        fb2 = fourbar_pose(l5, l6, l7, l8, t5, theta2, -signs.s8, O.real, O.imag)
        t3, rad3, t4, rad4 = _fourbar_raw(l1, l2, l3, l4, t1, theta2, signs.s3, signs.s4)
        t7, rad7, t8, rad8 = _fourbar_raw(l5, l6, l7, l8, t5, theta2, signs.s7, signs.s8)
        O4 = fb1.D
        O8 = fb2.D
        P4 = fb1.C
        P8 = fb2.C
        # Ternary link A (eqs. 42, 44): a1 at O4 between l4 and l9.
        a1 = _tri_angle(l4, l9, l10)
        a2 = _tri_angle(l10, l9, l4)
        a3 = _tri_angle(l10, l4, l9)
        t9 = t4 - a1
        # e^{jθ9} = e^{jθ4}·e^{−j·a1}, e^{jθ4} the rocker direction of the assembled loop.
        Q = O4 + l9 * fb1.e4 * np.exp(-1j * a1)
        # Five-bar (eqs. 18–29).
        fv = fivebar_dyad(Q, l11, P8, l12, signs.s11, signs.s12)
        # Ternary link B (eqs. 43, 45, 32): a5 at P8 between l12 and l14.
        a4 = _tri_angle(l12, l13, l14)
        a5 = _tri_angle(l12, l14, l13)
        a6 = _tri_angle(l14, l13, l12)
        t14 = TWO_PI - (a5 - fv.theta12)
        e2 = np.exp(1j * theta2)
        # Eq. (32); with s7 = −s8 e^{jθ7} is the coupler direction of the assembled loop.
        e7 = fb2.e3 if signs.s7 == -signs.s8 else np.exp(1j * t7)
        E = O + l6 * e2 + l7 * e7 + l14 * np.exp(1j * t14)
        g15 = O8 - O4
    shape = fv.theta12.shape

    def b(a: ArrayLike) -> np.ndarray:
        return np.broadcast_to(a, shape)

    return EightBarPose(
        theta2=b(theta2),
        theta3=b(t3),
        theta4=b(t4),
        theta7=b(t7),
        theta8=b(t8),
        theta9=b(t9),
        theta11=fv.theta11,
        theta12=fv.theta12,
        theta14=b(t14),
        theta15=b(np.angle(g15)),
        l15=b(np.abs(g15)),
        O=b(O),
        O4=b(O4),
        O8=b(O8),
        P2=b(fb1.B),
        P6=b(fb2.B),
        P4=b(P4),
        P8=b(P8),
        Q=b(Q),
        P11=fv.P11,
        E=b(E),
        radicand3=b(rad3),
        radicand4=b(rad4),
        radicand7=b(rad7),
        radicand8=b(rad8),
        radicand11=fv.radicand11,
        radicand12=fv.radicand12,
        a1=a1,
        a2=a2,
        a3=a3,
        a4=a4,
        a5=a5,
        a6=a6,
        triangle_margin_A=triangle_margin(l4, l9, l10),
        triangle_margin_B=triangle_margin(l12, l13, l14),
        fourbar1=fb1,
        fourbar2=fb2,
        fivebar=fv,
        lengths=np.asarray(lengths, dtype=float),
        signs=signs,
    )


def _fourbar_raw(
    r1: FloatArray,
    r2: FloatArray,
    r3: FloatArray,
    r4: FloatArray,
    theta1: FloatArray,
    theta2: FloatArray,
    s3: int,
    s4: int,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Raw θ3, its radicand, raw θ4, its radicand, exactly as seed 002 computes them.

    With ``d = r1·e^{jθ1} − r2·e^{jθ2}``: eq. (8) ``A = 2·r4·d_x``, ``B = 2·r4·d_y``,
    ``C = |d|² + r4² − r3²`` and eq. (15) ``A = −2·r3·d_x``, ``B = −2·r3·d_y``,
    ``C = |d|² + r3² − r4²``, each through
    :func:`~mechsynth.kinematics.loops.solve_trig` (eqs. 11, 16) with its sign.
    """
    d = r1 * np.exp(1j * theta1) - r2 * np.exp(1j * theta2)
    dx = d.real
    dy = d.imag
    dd = dx * dx + dy * dy
    t3, rad3 = solve_trig(-2.0 * r3 * dx, -2.0 * r3 * dy, dd + r3 * r3 - r4 * r4, s3)
    t4, rad4 = solve_trig(2.0 * r4 * dx, 2.0 * r4 * dy, dd + r4 * r4 - r3 * r3, s4)
    return t3, rad3, t4, rad4


class EightBarCore(NamedTuple):
    """What the optimiser needs from one evaluation (lean path, :func:`eightbar_core`).

    Points are kept as separate x / y arrays (the hot path never needs the
    complex form); the properties :attr:`P4`, :attr:`P8`, :attr:`Q`,
    :attr:`P11` and :attr:`E` return them as complex numbers.  The arrays are
    transposed (non-contiguous) views of the internal layout, which keeps the
    designs on the contiguous axis.

    Attributes
    ----------
    P48x, P48y : ndarray, shape (n, 2, m)
        ``[P4, P8]`` (rocker tips).
    Qx, Qy, P11x, P11y, Ex, Ey : ndarray, shape (n, m)
        Ternary-A corner, five-bar joint (from the l12 side), foot.
    theta11, theta12 : ndarray, shape (n, m)
        Raw five-bar angles (eqs. 29, 25) in (−2π, 2π].
    rad_fourbar : ndarray, shape (n, 2, m)
        Radicand of four-bar 1 and 2: the θ3 and θ4 radicands of eqs. (15)
        and (8) (likewise θ7, θ8) are one polynomial in ``|d|²`` (16 × the
        squared area of the triangle |d|, coupler, rocker), computed once as
        ``|d|²·(2(r3² + r4²) − |d|²) − (r3² − r4²)²``.
    rad_fivebar : ndarray, shape (n, m)
        Radicand of the five-bar, shared by θ11 and θ12 (eqs. 25, 29) likewise.
    cos_opp : ndarray, shape (n, 2, 3)
        Law-of-cosines cosine of the angle opposite each side of the ternary
        links, sides ``(l4, l9, l10)`` and ``(l12, l13, l14)``: row 0 is
        ``[cos a2, cos a3, cos a1]``, row 1 ``[cos a6, cos a5, cos a4]``;
        clipped as :func:`clipped_cosine` (NaN: no triangle).
    sides : ndarray, shape (n, 2, 3)
        Those sides.
    """

    P48x: FloatArray
    P48y: FloatArray
    Qx: FloatArray
    Qy: FloatArray
    P11x: FloatArray
    P11y: FloatArray
    Ex: FloatArray
    Ey: FloatArray
    theta11: FloatArray
    theta12: FloatArray
    rad_fourbar: FloatArray
    rad_fivebar: FloatArray
    cos_opp: FloatArray
    sides: FloatArray

    @property
    def P4(self) -> ComplexArray:
        """Rocker tip of four-bar 1, complex."""
        return self.P48x[:, 0] + 1j * self.P48y[:, 0]

    @property
    def P8(self) -> ComplexArray:
        """Rocker tip of four-bar 2, complex."""
        return self.P48x[:, 1] + 1j * self.P48y[:, 1]

    @property
    def Q(self) -> ComplexArray:
        """Ternary-A corner, complex."""
        return self.Qx + 1j * self.Qy

    @property
    def P11(self) -> ComplexArray:
        """Five-bar joint, complex."""
        return self.P11x + 1j * self.P11y

    @property
    def E(self) -> ComplexArray:
        """Foot point, complex."""
        return self.Ex + 1j * self.Ey

    @property
    def radicands(self) -> FloatArray:
        """Radicands of the θ3, θ4, θ7, θ8, θ11, θ12 solves, shape (n, 6, m)."""
        f = self.rad_fourbar
        v = self.rad_fivebar
        return np.stack([f[:, 0], f[:, 0], f[:, 1], f[:, 1], v, v], axis=1)


# Columns of the design block [l1 … l14] gathered for the stacked four-bars.
_FB_GROUND = [0, 4]
_FB_CRANK = [1, 5]
_FB_COUPLER = [2, 6]
_FB_ROCKER = [3, 7]
_TRI_SIDES = [3, 8, 9, 11, 12, 13]  # (l4, l9, l10), (l12, l13, l14)


def eightbar_core(
    lengths: NDArray[np.float64],
    theta1: NDArray[np.float64],
    theta5: NDArray[np.float64],
    theta2: NDArray[np.float64],
    signs: BranchSigns = PAPER_SIGNS,
) -> EightBarCore:
    """Lean, stacked evaluation of the eight-bar leg for a population.

    Mathematically identical to :func:`eightbar_pose` (tested against it); call
    it inside ``np.errstate(invalid="ignore", divide="ignore")``.

    Parameters
    ----------
    lengths : ndarray, shape (n, 14)
    theta1, theta5 : ndarray, shape (n,)
    theta2 : ndarray, shape (n, m)
    signs : BranchSigns

    Notes
    -----
    Real arithmetic on contiguous arrays, both four-bars stacked in (n, 2, m),
    and one (vectorised) ``tan`` as the only trigonometric call per position:

    * ``cos θ2 = (1 − τ²)/(1 + τ²)``, ``sin θ2 = 2τ/(1 + τ²)``, ``τ = tan(θ2/2)``.
    * Four-bar (eqs. 8, 15): with ``d = O_g − r2·e^{jθ2}`` (crank tip to rocker
      pivot), the rocker tip of circuit ``σ = −s4`` is
      ``P = O_g + d·(c3/(2|d|²) − 1 + jσ·√rad/(2|d|²))`` with
      ``c3 = |d|² + r3² − r4²``, the same point as the θ4 root of eq. (11)
      with sign s4 (circle–circle intersection, cf.
      :func:`~mechsynth.kinematics.loops.circle_intersection`).
    * Ternary A: ``Q = O4 + (l9/l4)·e^{−j·a1}·(P4 − O4)`` (θ9 = θ4 − a1), with
      ``e^{−j·a} = cos a − j·√(1 − cos² a)``.
    * Five-bar (eqs. 22, 25, 28, 29) on ``w = P8 − Q``; the raw θ11, θ12 come
      from ``2·atan2(−B + s·√rad, C − A)``, ``e^{jθ12} = (X + jY)²/(X² + Y²)``.
    * Foot (eq. 32): ``E = P6 + l7·e^{jθ7} + l14·e^{jθ14}``; when
      ``s7 = −s8`` the first two terms are the rocker tip P8 itself, otherwise
      θ7's own root is used.  ``e^{jθ14} = e^{jθ12}·e^{−j·a5}``.
    """
    # Internally every per-position array is (m, n) or (m, 2, n): designs on the
    # contiguous axis, so per-design constants broadcast along long inner loops.
    n = theta2.shape[0]
    LT = np.ascontiguousarray(lengths.T)  # (14, n)
    # Ternary links (eqs. 42–45), cosines of the angles opposite each side, (2, 3, n).
    S = LT[_TRI_SIDES].reshape(2, 3, n)
    sq = S * S
    cos_opp = sq.sum(axis=1, keepdims=True) - 2.0 * sq
    cos_opp *= S
    cos_opp /= 2.0 * S.prod(axis=1, keepdims=True)
    cos_opp = np.where(
        np.abs(cos_opp) <= 1.0 + TRIANGLE_TOL, np.minimum(np.maximum(cos_opp, -1.0), 1.0), np.nan
    )
    ca = cos_opp[[0, 1], [2, 1]]  # cos a1, cos a5: (2, n)
    sa = np.sqrt(1.0 - ca * ca)
    # Per-design constants, (2, n): ground pivots and four-bar lengths.
    tg = np.empty((2, n))
    tg[0] = theta1
    tg[1] = theta5
    Lg = LT[_FB_GROUND]
    Gx = Lg * np.cos(tg)
    Gy = Lg * np.sin(tg)
    r2 = LT[_FB_CRANK]
    r3s = np.square(LT[_FB_COUPLER])
    r4s = np.square(LT[_FB_ROCKER])
    K1 = r3s - r4s
    A1 = 2.0 * (r3s + r4s)
    K1s = K1 * K1
    # cos θ2, sin θ2 from τ = tan(θ2/2), (m, n).
    tau = np.multiply(theta2.T, 0.5, order="C")
    np.tan(tau, out=tau)
    tt = tau * tau
    inv2 = tt + 1.0
    np.divide(1.0, inv2, out=inv2)
    c2 = np.subtract(1.0, tt, out=tt)
    c2 *= inv2
    s2 = tau
    s2 *= inv2
    s2 *= 2.0
    c2b = c2[:, None, :]
    s2b = s2[:, None, :]
    # d = O_g − crank tip, stacked (m, 2, n).
    dx = r2 * c2b
    np.subtract(Gx, dx, out=dx)
    dy = r2 * s2b
    np.subtract(Gy, dy, out=dy)
    dd = dx * dx
    dd += dy * dy
    # Radicand of eqs. (8)/(15): |d|²·(2(r3² + r4²) − |d|²) − (r3² − r4²)².
    rad = A1 - dd
    rad *= dd
    rad -= K1s
    # Rocker tips: P − O_g = d·(a + jσb), a = c3/(2dd) − 1 = K1/(2dd) − 1/2, b = √rad/(2dd).
    inv = np.divide(0.5, dd)
    bb = np.sqrt(rad)
    bb *= inv
    sig = (-signs.s4, -signs.s8)
    if sig[0] != sig[1]:
        bb *= np.array(sig, dtype=float)[:, None]
    elif sig[0] < 0:
        np.negative(bb, out=bb)
    aa = inv
    aa *= K1
    aa -= 0.5
    P48x = dx * aa
    P48x -= dy * bb
    P48y = dy * aa
    P48y += dx * bb
    # Ternary A: Q = O4 + κ·(P4 − O4), κ = (l9/l4)·e^{−j a1}.
    q = LT[8] / LT[3]
    kx = q * ca[0]
    ky = -q * sa[0]
    u = P48x[:, 0]
    v = P48y[:, 0]
    Qx = u * kx
    Qx -= v * ky
    Qx += Gx[0]
    Qy = v * kx
    Qy += u * ky
    Qy += Gy[0]
    P48x += Gx
    P48y += Gy
    # Foot base P6 + l7·e^{jθ7}.
    if signs.s7 == -signs.s8:
        bx = P48x[:, 1]
        by = P48y[:, 1]
    else:  # θ7 from its own root (eq. 30): A = −k3·dx, B = −k3·dy, C = c3.
        k3 = 2.0 * LT[6]
        y7 = signs.s7 * np.sqrt(rad[:, 1]) + k3 * dy[:, 1]
        x7 = dd[:, 1] + K1[1] + k3 * dx[:, 1]
        n7 = x7 * x7 + y7 * y7
        bx = LT[5] * c2 + LT[6] * (x7 * x7 - y7 * y7) / n7
        by = LT[5] * s2 + LT[6] * 2.0 * x7 * y7 / n7
    # Five-bar: w = P8 − Q.
    wx = P48x[:, 1] - Qx
    wy = P48y[:, 1] - Qy
    ww = wx * wx
    ww += wy * wy
    l11 = LT[10]
    l12 = LT[11]
    l11s = l11 * l11
    l12s = l12 * l12
    dl = l12s - l11s
    # Radicand of eqs. (25)/(29), shared: ww·(2(l11² + l12²) − ww) − (l12² − l11²)².
    rad5 = 2.0 * (l11s + l12s) - ww
    rad5 *= ww
    rad5 -= dl * dl
    root = np.sqrt(rad5)
    k12 = 2.0 * l12
    k11 = 2.0 * l11
    # θ12 = 2·atan2(Y12, X12): eq. (22), A = k12·wx, B = k12·wy, C = ww + dl.
    y12 = k12 * wy
    if signs.s12 < 0:
        y12 += root
        np.negative(y12, out=y12)
    else:
        np.subtract(root, y12, out=y12)
    x12 = ww + dl
    x12 -= k12 * wx
    # θ11 = 2·atan2(Y11, X11): eq. (28), A = −k11·wx, B = −k11·wy, C = ww − dl.
    y11 = k11 * wy
    if signs.s11 < 0:
        y11 -= root
    else:
        y11 += root
    x11 = ww - dl
    x11 += k11 * wx
    t12 = np.arctan2(y12, x12)
    t12 *= 2.0
    t11 = np.arctan2(y11, x11)
    t11 *= 2.0
    # e^{jθ12} = ((X² − Y²) + j·2XY)/(X² + Y²).
    sin12 = x12 * y12
    x12 *= x12
    y12 *= y12
    nn = x12 + y12
    np.divide(2.0, nn, out=nn)
    sin12 *= nn
    cos12 = x12
    cos12 -= y12
    nn *= 0.5
    cos12 *= nn
    P11x = l12 * cos12
    P11x += P48x[:, 1]
    P11y = l12 * sin12
    P11y += P48y[:, 1]
    # E = base + l14·e^{−j a5}·e^{jθ12}.
    ex = LT[13] * ca[1]
    ey = -LT[13] * sa[1]
    Ex = ex * cos12
    Ex -= ey * sin12
    Ex += bx
    Ey = ex * sin12
    Ey += ey * cos12
    Ey += by
    # Back to the documented (n, …) shapes (views, no copy).
    return EightBarCore(
        P48x.transpose(2, 1, 0),
        P48y.transpose(2, 1, 0),
        Qx.T,
        Qy.T,
        P11x.T,
        P11y.T,
        Ex.T,
        Ey.T,
        t11.T,
        t12.T,
        rad.transpose(2, 1, 0),
        rad5.T,
        cos_opp.transpose(2, 0, 1),
        S.transpose(2, 0, 1),
    )
