"""The Watt I six-bar knee of seed 000 (sections 3.2, 3.3 and 3.6): position analysis.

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
    "Watt1Cycle",
    "Watt1Links",
    "Watt1Pose",
    "assembly_ranges",
    "ternary_factors",
    "watt1_assembly",
    "watt1_cycle",
    "watt1_pose",
]

TWO_PI = 2.0 * np.pi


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


def watt1_assembly(
    links: Watt1Links,
    e2: ArrayLike,
    sigma: ArrayLike = 1,
    tau: ArrayLike = 1,
    factors: tuple[ComplexArray, ComplexArray] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Radicands of both loops at crank unit vectors ``e2 = e^{jθ2}`` (fast, trig-free).

    The lean path used along a stroke, in real arithmetic.  With ``d = D − B``
    (``|d|² = dd``) the lower loop's C is the intersection (B, r3) ∩ (D, r4) on
    side ``sigma``, ``C − B = d·(α + jβ)``, ``α = k/(2·dd)``,
    ``β = sigma·sqrt(rad_l)/(2·dd)``, ``k = dd + r3² − r4²``, where
    ``rad_l = 4·dd·r3² − k²`` is the radicand of seed 000 eqs. 7–8 (the same
    Heron radicand :func:`~mechsynth.kinematics.fourbar.fourbar_pose` and
    :func:`~mechsynth.kinematics.loops.circle_intersection` return).  With the
    :func:`ternary_factors` ``u, v``, ``F − E = d·[(1 − v) + (v − u)·(α + jβ)]``,
    so ``|EF|²`` and the upper radicand
    ``rad_u = 4·|EF|²·r6² − (|EF|² + r6² − r7²)²`` (that of
    :func:`~mechsynth.kinematics.loops.circle_intersection` for the G solve) need
    no complex product.  The upper radicand does not depend on ``tau`` (both
    intersections exist or neither); ``tau`` is accepted for symmetry.

    Parameters
    ----------
    links : Watt1Links
    e2 : array_like of complex
        Crank unit vectors, e.g. shaped (designs, positions).
    sigma, tau : array_like, +1 or -1
        Lower and upper circuits.
    factors : (u, v), optional
        Precomputed :func:`ternary_factors` of ``links``.

    Returns
    -------
    radicand_lower, radicand_upper : ndarray
        NaN in ``radicand_upper`` where the lower loop or a ternary triangle does
        not exist.
    """
    del tau  # the radicand of the G solve is circuit independent
    u, v = factors if factors is not None else ternary_factors(links)
    e2 = np.asarray(e2, dtype=complex)
    g = links.r1 * np.exp(1j * links.theta1)  # D - A
    r2, r3, r4 = links.r2, links.r3, links.r4
    p = 1.0 - v
    q = v - u
    r6s = links.r6 * links.r6
    # In-place arithmetic on a few full-size buffers: allocation, not flops,
    # dominates at these array sizes.
    with np.errstate(invalid="ignore", divide="ignore"):
        dx = g.real - r2 * e2.real
        dy = g.imag - r2 * e2.imag
        dd = dx * dx
        dy *= dy
        dd += dy  # |BD|^2
        k = dd + (r3 * r3 - r4 * r4)
        rad_l = (4.0 * r3 * r3) * dd
        rad_l -= np.multiply(k, k, out=dx)
        inv = np.divide(0.5, dd, out=dy)
        k *= inv  # alpha
        beta = np.sqrt(rad_l)
        beta *= inv
        beta *= np.asarray(sigma, dtype=float)
        wr = np.multiply(k, q.real, out=dx)
        wr -= np.multiply(beta, q.imag, out=inv)
        wr += p.real
        wi = np.multiply(k, q.imag, out=k)
        beta *= q.real
        wi += beta
        wi += p.imag
        wr *= wr
        wi *= wi
        wr += wi
        wr *= dd  # |EF|^2
        m = np.add(wr, r6s - links.r7 * links.r7, out=beta)
        m *= m
        wr *= 4.0 * r6s
        wr -= m
    return rad_l, wr


def assembly_ranges(
    theta2: ArrayLike, assembled: ArrayLike, period: float = TWO_PI
) -> list[tuple[float, float]]:
    """Crank-angle intervals ``(start, end)`` over which ``assembled`` holds.

    ``theta2`` must be a uniform grid covering one full turn (``n`` samples of
    step ``period/n``).  Each run of consecutive assembled samples gives
    ``(first sample, last sample)``; a run through the end of the grid joins the
    run at its start, its end then exceeds the grid by ``period``.  A design
    assembled at every sample gives ``[(theta2[0], theta2[0] + period)]`` and one
    assembled nowhere gives ``[]``.  Resolution is one grid step.
    """
    t = np.asarray(theta2, dtype=float).reshape(-1)
    m = np.asarray(assembled, dtype=bool).reshape(-1)
    if t.shape != m.shape:
        raise ValueError(f"theta2 has {t.size} samples, assembled has {m.size}")
    if m.size == 0 or not m.any():
        return []
    if m.all():
        return [(float(t[0]), float(t[0] + period))]
    edges = np.diff(m.astype(np.int8))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1))
    if m[0]:
        starts.insert(0, 0)
    if m[-1]:
        ends.append(m.size - 1)
    runs = [(float(t[s]), float(t[e])) for s, e in zip(starts, ends, strict=True)]
    if m[0] and m[-1] and len(runs) > 1:
        first = runs.pop(0)
        last = runs.pop()
        runs.append((last[0], first[1] + period))
    return runs


@dataclass(frozen=True)
class Watt1Cycle:
    """A full crank turn of one Watt I design (see :func:`watt1_cycle`).

    Attributes
    ----------
    theta2 : ndarray (n,)
        Crank angles (rad), a uniform grid over one turn.
    pose : Watt1Pose
        The six-bar at every sample.
    icr : ndarray of complex (n,)
        ICR of the lower coupler (the polode, eqs. 15–17); NaN where the lower loop
        is not assembled, non-finite where crank and rocker are parallel.
    icr_cross : ndarray (n,)
        ``(B − A) × (C − D)``: its sign changes where the ICR passes through infinity.
    theta6 : ndarray (n,)
        Flexion angle ``angle(G − E)`` (rad), NaN where the six-bar is not assembled.
    assembled : ndarray of bool (n,)
        Where the whole six-bar assembles.
    ranges : list of (float, float)
        :func:`assembly_ranges` of ``assembled``.
    """

    theta2: FloatArray
    pose: Watt1Pose
    icr: ComplexArray
    icr_cross: FloatArray
    theta6: FloatArray
    assembled: NDArray[np.bool_]
    ranges: list[tuple[float, float]]


def watt1_cycle(
    links: Watt1Links,
    sigma: int = 1,
    tau: int = 1,
    n: int = 360,
    theta2_start: float = 0.0,
) -> Watt1Cycle:
    """Simulate one design over a whole crank turn (default 1° steps, 360 samples).

    Parameters
    ----------
    links : Watt1Links
        One design (scalar fields).
    sigma, tau : int
        Lower and upper circuits.
    n : int
        Number of samples, ``theta2 = theta2_start + 2π·k/n``, k = 0 … n − 1.
    theta2_start : float
        First crank angle (rad).

    Raises
    ------
    ValueError
        If ``links`` is not a single design or ``n < 2``.
    """
    if not links.is_scalar:
        raise ValueError("watt1_cycle simulates one design: every Watt1Links field must be scalar")
    if int(n) < 2:
        raise ValueError(f"watt1_cycle needs n >= 2 samples, got {n}")
    theta2 = theta2_start + TWO_PI * np.arange(int(n)) / int(n)
    pose = watt1_pose(links, theta2, sigma, tau)
    point, cross = icr(pose.lower)
    ok = pose.assembled
    theta6 = np.where(ok, pose.theta6, np.nan)
    return Watt1Cycle(
        theta2=theta2,
        pose=pose,
        icr=np.where(pose.lower.assembled, point, complex(np.nan, np.nan)),
        icr_cross=cross,
        theta6=theta6,
        assembled=ok,
        ranges=assembly_ranges(theta2, ok),
    )
