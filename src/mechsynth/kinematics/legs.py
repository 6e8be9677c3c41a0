"""The eight-bar biped leg of seed 002, as the paper reads it, on the compiled description.

The leg's kinematics are those of the shipped linkage description
``library/eightbar_leg.toml`` compiled into a vectorised program
(:mod:`~mechsynth.kinematics.compile`): every joint placed by closed-form
dyads, every radicand its assembly margin.  This module adds what seed 002
(Pantoja-García et al. 2017) reads on top of the joints — its raw Freudenstein
angles, its branch signs, its rounding allowance of the ternary links — and
nothing else: there is no second model of the leg.

Geometry (seed 002 section 2, as pinned down by /work/shared/specs/biped-eight-bar.md)
-------------------------------------------------------------------------------------
Complex points, absolute angles from +x, counter-clockwise, radians.

* Both cranks pivot at ``O = 0`` and turn with the same angle θ2:
  ``P2 = l2·e^{jθ2}``, ``P6 = l6·e^{jθ2}``.
* Ground pivots ``O4 = l1·e^{jθ1}`` and ``O8 = l5·e^{jθ5}``.
* Four-bar 1 (eqs. 1–16): ``P2 + l3·e^{jθ3} = O4 + l4·e^{jθ4} = P4``.
* Four-bar 2 (same equations, l5…l8): ``P6 + l7·e^{jθ7} = O8 + l8·e^{jθ8} = P8``.
* Ternary link A = {l4, l9, l10} turns with the rocker about O4:
  ``θ9 = θ4 − a1``, ``a1 = acos((l4² + l9² − l10²)/(2·l4·l9))`` (eq. 44),
  ``Q = O4 + l9·e^{jθ9}``.
* Five-bar (eqs. 17–29): ``Q + l11·e^{jθ11} = P8 + l12·e^{jθ12} = P11``, ground
  vector ``l15·e^{jθ15} = O8 − O4``.  Seed 002 writes its loop as (eq. 18)
  ``l9·e^{jθ9} + l11·e^{jθ11} − l12·e^{jθ12} − l8·e^{jθ8} − l15·e^{jθ15} = 0``:
  with ``w = P8 − Q = l15·e^{jθ15} + l8·e^{jθ8} − l9·e^{jθ9}`` its Freudenstein
  forms are eq. (22) ``Ā cos θ12 + B̄ sin θ12 + C̄ = 0``, ``Ā = 2·l12·w_x``, ``B̄ =
  2·l12·w_y``, ``C̄ = |w|² + l12² − l11²``, and eq. (28) with ``Â = −2·l11·w_x``,
  ``B̂ = −2·l11·w_y``, ``Ĉ = |w|² + l11² − l12²``.  Expanding ``|w|²`` gives the
  printed coefficients term by term, with one correction: in eq. (28) the term
  ``2·l8·l15·cos(θ8 − θ15)`` of Ĉ carries "+" (as in eqs. 22 and 31), not the
  printed "−" (with "−" the loop misses closure by ~0.3 m on the paper's own
  designs; ``tests/test_fivebar.py``).  Once Q and P8 are placed this is an RRR
  dyad between two moving points (the program's P11); both radicands equal its
  radicand, 16 × the squared area of the triangle (|w|, l11, l12).
* Ternary link B = {l12, l13, l14} has its vertex at P8 (eq. 32):
  ``θ14 = 2π − (a5 − θ12)``, ``a5 = acos((l12² + l14² − l13²)/(2·l12·l14))`` (eq. 45).
* Foot ``E = l6·e^{jθ2} + l7·e^{jθ7} + l14·e^{jθ14}`` (eq. 32).

In the description these are: ground pivots O, O4, O8; the crank P2 and the
point P6 on it; RRR dyads P4, P8 (the four-bars) and P11 (the five-bar); the
ternary vertices Q and E as rigid triangle points.

Branch signs
------------
Seed 002 solves every angle by its own root ``t = 2·atan2(−B + s·√(A² + B² −
C²), C − A)`` with a sign ``s``; "codo arriba" (eqs. 30/31, Tables 1/2) is ``s3 =
+1, s4 = −1, s7 = +1, s8 = −1, s11 = +1, s12 = −1`` (:data:`PAPER_SIGNS`).  The
joints follow the rocker / l12 side: the circuits of the description's dyads
are ``sigma4 = −s4`` (P4), ``sigma8 = −s8`` (P8) and ``sigma12 = −s12`` (P11)
(:func:`leg_linkage`).  A sign that does not match its loop's other one (``s3
= s4``, ``s7 = s8``, ``s11 = s12``) takes the *other* root of that loop, whose
point is the mirror image of the dyad joint in the line of the dyad's two
circle centres; where the paper uses it, so does this module: ``s7 = s8``
moves the foot by ``P8' − P8`` (eq. 32 reads θ7), ``s11 = s12`` gives θ11 of
the mirrored P11 (μ5 reads θ11); s3 enters nothing but θ3 itself.

Raw angles
----------
Seed 002's constraints read raw angle values: the five-bar transmission angle
is ``μ5 = θ12 − θ11 + 2π`` (eq. 54) with θ11, θ12 as ``2·atan2(Y, X)`` gives
them, in (−2π, 2π].  :func:`raw_angle` derives that value from the joints: the
direction of the link (e.g. ``P11 − P8`` for θ12) fixes the angle modulo 2π,
and the sign of the root's denominator ``X = C − A`` — the cosine of the half
angle, up to a positive factor — picks the representative: ``|t| < π`` where
``X > 0``, ``|t| > π`` where ``X < 0`` (:func:`half_angle_denominators` gives X
from the paper's coefficients, eqs. 8, 15, 22, 28, the last with its sign typo
fixed).  This is exact where the printed formula is ill-conditioned (its pair
is 0/0 where the other root is θ = π).  The four-bar raw angles θ3, θ4, θ7, θ8
(reports only) are derived alike.

Ternary links: the rounding allowance
-------------------------------------
A law-of-cosines cosine within :data:`TRIANGLE_TOL` of [−1, 1] is a flat but
existing triangle (seed 002's Tol_h, eqs. 46–49: "not affected by decimal
approximations"; Table 6 case 9 has ``l4 + l10 = l9`` to the printed digits).
The program never clips a radicand (its Q is NaN there, radicand ≈ −1e-19); for
the designs where a ternary radicand is negative but the cosine is within the
allowance, :class:`LegProgram` places Q and E from the clipped interior angles
instead (the paper's θ9 = θ4 − a1 and θ14 = 2π − (a5 − θ12): a second program
compiled from the same description with Q and E as frame points).

Nothing here raises on a non-assemblable design: points and angles are NaN and
the radicand negative where a loop does not close.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .compile import BoundProgram, Motion, Program
from .library import load_linkage
from .linkage import Linkage, linkage_from_dict
from .loops import ComplexArray, FloatArray, triangle_margin

__all__ = [
    "LEG_COLUMNS",
    "LEG_JOINTS",
    "PAPER_SIGNS",
    "TRIANGLE_TOL",
    "BoundLeg",
    "BranchSigns",
    "EightBarPose",
    "LegMotion",
    "LegProgram",
    "clipped_cosine",
    "eightbar_pose",
    "half_angle_denominators",
    "leg_linkage",
    "mirror",
    "raw_angle",
    "ternary_cosines",
]

TWO_PI = 2.0 * np.pi

#: Rounding allowance of the ternary-link triangles: a law-of-cosines cosine
#: within ``TRIANGLE_TOL`` of [−1, 1] is clipped into it, so a triangle that is
#: flat up to rounding (e.g. Table 6 case 9, ``l4 + l10 = l9`` to the printed
#: digits) exists, as seed 002 intends with its tolerance Tol_h (eqs. 46–49,
#: "not affected by decimal approximations").  A larger excursion gives NaN.
TRIANGLE_TOL = 1e-12

#: the design columns of the leg's program: ``l1 … l14, θ1, θ5`` (seed 002 eq. 33 without
#: x_ini and the crank angles).
LEG_COLUMNS = (*(f"l{i}" for i in range(1, 15)), "theta1", "theta5")
#: the joints, in the paper's names.
LEG_JOINTS = ("O", "O4", "O8", "P2", "P6", "P4", "P8", "Q", "P11", "E")


def clipped_cosine(c: ArrayLike) -> FloatArray:
    """Clip a law-of-cosines cosine into [−1, 1] when it is out by <= TRIANGLE_TOL.

    Values further out (no triangle) become NaN, as does NaN input.
    """
    c = np.asarray(c, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.where(np.abs(c) <= 1.0 + TRIANGLE_TOL, np.clip(c, -1.0, 1.0), np.nan)


def ternary_cosines(lengths: ArrayLike) -> FloatArray:
    """Clipped cosines of the interior angles of both ternary links (eqs. 42–45).

    Parameters
    ----------
    lengths : array_like, shape (n, 14)
        ``l1 … l14``.

    Returns
    -------
    ndarray, shape (n, 2, 3)
        Row 0: link A (sides l4, l9, l10), the cosines of the angles opposite each
        side, ``[cos a2, cos a3, cos a1]`` (a1 at O4, a2 at Q, a3 at P4); row 1:
        link B (sides l12, l13, l14), ``[cos a6, cos a5, cos a4]`` (a4 at P11, a5
        at P8, a6 at E).  Clipped by :func:`clipped_cosine` (NaN: no triangle).
    """
    L = np.asarray(lengths, dtype=float)
    S = L[:, [3, 8, 9, 11, 12, 13]].reshape(-1, 2, 3)
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = S * S
        c = sq.sum(axis=2, keepdims=True) - 2.0 * sq
        c *= S
        c /= 2.0 * S.prod(axis=2, keepdims=True)
    return clipped_cosine(c)


@dataclass(frozen=True)
class BranchSigns:
    """Root signs ``s`` of the six Freudenstein solves (seed 002 eqs. 30–31).

    Each is +1 or −1.  The default is the paper's "codo arriba" (Tables 1 and
    2).  ``s3 = −s4`` (and ``s7 = −s8``, ``s11 = −s12``) makes both angles of a
    loop describe one assembly; other combinations are allowed (the paper solves
    each angle independently) but then that loop does not close (module
    docstring, "Branch signs").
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

    @property
    def circuits(self) -> dict[str, int]:
        """The circuit signs of the description's dyads: ``sigma4 = −s4``, ``sigma8 =
        −s8``, ``sigma12 = −s12``."""
        return {"sigma4": -self.s4, "sigma8": -self.s8, "sigma12": -self.s12}


#: the paper's branch ("codo arriba", Tables 1/2; spec).
PAPER_SIGNS = BranchSigns()


# --------------------------------------------------------------- raw angles
def raw_angle(dx: ArrayLike, dy: ArrayLike, half_x: ArrayLike) -> FloatArray:
    """The raw root ``t = 2·atan2(Y, X)`` in (−2π, 2π] of an angle, from its direction.

    Parameters
    ----------
    dx, dy : array_like
        The direction of the link (``e^{jt}`` up to a positive factor), e.g.
        ``P11 − P8`` for θ12.
    half_x : array_like
        The root's denominator ``X = C − A`` (:func:`half_angle_denominators`),
        ``X ∝ cos(t/2)``.

    Returns
    -------
    ndarray
        ``φ = atan2(dy, dx)`` where ``X >= 0`` (then ``|t| <= π``), and
        ``φ − 2π·sign(φ)`` where ``X < 0`` (``|t| > π``): the value seed 002's
        formula (eqs. 11, 16, 25, 29) gives, computed without its 0/0 where the
        other root is π.  NaN where the direction is NaN.
    """
    with np.errstate(invalid="ignore"):
        return _raw_from(np.arctan2(dy, dx), half_x)


def _raw_from(phi: FloatArray, half_x: ArrayLike) -> FloatArray:
    """:func:`raw_angle` from ``φ = atan2(dy, dx)`` (consumed)."""
    if type(phi) is not np.ndarray:
        phi = np.array(phi, dtype=float)
    np.subtract(phi, np.copysign(TWO_PI, phi), out=phi, where=np.less(half_x, 0.0))
    return phi


def half_angle_denominators(
    d: tuple[ArrayLike, ArrayLike], coupler: ArrayLike, rocker: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """``X = C − A`` of the two angle equations of a dyad (seed 002 eqs. 8, 15, 22, 28).

    For a loop ``B + c·e^{jθc} = D + r·e^{jθr}`` with ``d = D − B`` (crank tip to
    rocker pivot; for the five-bar ``w = P8 − Q``):

    * the rocker angle θr (eqs. 8, 22): ``A = 2·r·d_x``, ``C = |d|² + r² − c²``;
    * the coupler angle θc (eqs. 15, 28 with the typo fixed): ``A = −2·c·d_x``,
      ``C = |d|² + c² − r²``.

    Returns
    -------
    X_rocker, X_coupler : ndarray
    """
    dx, dy = (np.asarray(v, dtype=float) for v in d)
    c = np.asarray(coupler, dtype=float)
    r = np.asarray(rocker, dtype=float)
    dd = dx * dx + dy * dy
    k = r * r - c * c
    return dd + k - 2.0 * r * dx, dd - k + 2.0 * c * dx


def mirror(p: tuple[ArrayLike, ArrayLike], a: tuple[ArrayLike, ArrayLike],
           b: tuple[ArrayLike, ArrayLike]) -> tuple[FloatArray, FloatArray]:
    """The mirror image of point ``p`` in the line through ``a`` and ``b``: the other
    intersection of two circles centred at ``a`` and ``b`` through ``p`` (the other
    root of a dyad's angle equation)."""
    px, py = (np.asarray(v, dtype=float) for v in p)
    ax, ay = a
    bx, by = b
    with np.errstate(invalid="ignore", divide="ignore"):
        dx = np.subtract(bx, ax)
        dy = np.subtract(by, ay)
        ux = px - ax
        uy = py - ay
        s = 2.0 * (ux * dx + uy * dy) / (dx * dx + dy * dy)
        return ax + s * dx - ux, ay + s * dy - uy


# ------------------------------------------------------------- the programs
@lru_cache(maxsize=16)
def leg_linkage(signs: BranchSigns = PAPER_SIGNS) -> Linkage:
    """The library description ``eightbar_leg`` with its circuits set from ``signs``
    (``sigma4 = −s4``, ``sigma8 = −s8``, ``sigma12 = −s12``)."""
    lk = load_linkage("eightbar_leg")
    return lk.with_variables(**{k: {"value": float(v)} for k, v in signs.circuits.items()})


@lru_cache(maxsize=16)
def _flat_linkage(signs: BranchSigns) -> Linkage:
    """:func:`leg_linkage` with the ternary vertices placed by frame coordinates:
    ``Q = O4 + (qu + j·qv)·(P4 − O4)/l4`` and ``E = P8 + (eu + j·ev)·(P11 − P8)/l12``
    (for the clipped interior angles of a flat triangle; module docstring)."""
    d = leg_linkage(signs).to_dict()
    var = d["variables"]
    for k in ("l9", "l10", "l13", "l14"):
        del var[k]
    for k in ("qu", "qv", "eu", "ev"):
        var[k] = {"kind": "coordinate", "bounds": [-1e6, 1e6]}
    d["joints"]["Q"] = {"rigid": {"frame": ["O4", "P4"], "coords": ["qu", "qv"]}}
    d["joints"]["E"] = {"rigid": {"frame": ["P8", "P11"], "coords": ["eu", "ev"]}}
    d["linkage"]["name"] = "eightbar_leg_flat"
    return linkage_from_dict(d)


#: columns of the flat program taken from the leg's design (the rest: qu, qv, eu, ev)
_FLAT_FROM = [i for i, c in enumerate(LEG_COLUMNS) if c not in ("l9", "l10", "l13", "l14")]


@lru_cache(maxsize=16)
def _programs(signs: BranchSigns) -> tuple[Program, Program]:
    main = leg_linkage(signs).compile()
    flat = _flat_linkage(signs).compile()
    flat_columns = (*(LEG_COLUMNS[i] for i in _FLAT_FROM), "qu", "qv", "eu", "ev")
    if main.columns != LEG_COLUMNS or flat.columns != flat_columns:  # pragma: no cover
        raise RuntimeError(f"eightbar_leg: columns {main.columns}, expected {LEG_COLUMNS}")
    return main, flat



class LegProgram:
    """The leg as seed 002 reads it: the compiled ``eightbar_leg`` plus its conventions.

    ``leg = LegProgram(signs); motion = leg(X, theta2)`` with ``X`` (n, 16) the
    design columns :data:`LEG_COLUMNS` and ``theta2`` (n, p) or (p,) crank angles
    gives a :class:`LegMotion`; ``leg.bind(X)`` binds the designs once for many
    inputs (a :class:`BoundLeg`).  It follows the protocol of
    :func:`~mechsynth.kinematics.solve.solve_inputs` (``bind``, ``input_kind``,
    ``input_range``).

    Attributes
    ----------
    signs : BranchSigns
    program : Program
        The compiled library description with the circuits of ``signs``.
    """

    def __init__(self, signs: BranchSigns = PAPER_SIGNS) -> None:
        self.signs = signs
        self.program, self._flat = _programs(signs)
        self.columns = LEG_COLUMNS
        self.input_kind = self.program.input_kind
        self.input_range = self.program.input_range
        self.links = self.program.links
        self.ground = self.program.ground
        self.tracked = self.program.tracked
        self.joints = self.program.joints

    def bind(self, X: ArrayLike) -> BoundLeg:
        """The designs ``X`` (n, 16) bound (see :meth:`Program.bind`)."""
        return BoundLeg(self, X)

    def __call__(self, X: ArrayLike, theta2: ArrayLike) -> LegMotion:
        """Evaluate designs ``X`` (n, 16) at crank angles ``theta2`` (n, p) or (p,)."""
        return BoundLeg(self, X)(theta2)


class BoundLeg:
    """Designs bound to a :class:`LegProgram`: call with crank angles -> :class:`LegMotion`.

    The designs whose ternary triangle the program cannot place but the paper's
    allowance accepts (:data:`TRIANGLE_TOL`) are found here, from the program's
    per-design radicands of Q and E, and evaluated by the frame-point program with
    the clipped interior angles.
    """

    def __init__(self, leg: LegProgram, X: ArrayLike) -> None:
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        self.leg = leg
        self.X = X
        self.n = X.shape[0]
        self._main: BoundProgram = leg.program.bind(X)
        self._flat_rows: NDArray[np.intp] | None = None
        self._flat: BoundProgram | None = None
        self._five: tuple[FloatArray, FloatArray, FloatArray] | None = None
        self._find_flat()

    def _find_flat(self) -> None:
        rq = self._main.design_radicand("Q")
        re = self._main.design_radicand("E")
        assert rq is not None and re is not None
        with np.errstate(invalid="ignore", over="ignore"):
            neg = (rq < 0.0) | (re < 0.0)
            if not neg.any():
                return
            # A cosine within TRIANGLE_TOL of ±1 has a radicand 4a²L²(1 − cos²) >=
            # −4a²L²·(2·TOL + TOL²): screen with twice that, then check the cosines.
            X = self.X
            sa = X[:, 3] * X[:, 8]
            sb = X[:, 11] * X[:, 13]
            lim = -16.0 * TRIANGLE_TOL
            near = neg & (rq >= lim * sa * sa) & (re >= lim * sb * sb)
            if not near.any():
                return
            cand = np.flatnonzero(near)
            cos = ternary_cosines(X[cand, :14])
            ok = np.isfinite(cos).all(axis=(1, 2))
        rows = cand[ok]
        if not rows.size:
            return
        self._flat_rows = rows
        Xf = X[rows]
        cos = cos[ok]
        ca = cos[:, [0, 1], [2, 1]]  # cos a1 (at O4), cos a5 (at P8)
        sn = np.sqrt(1.0 - ca * ca)
        side = Xf[:, [8, 13]]  # l9, l14
        XF = np.concatenate([Xf[:, _FLAT_FROM], side[:, :1] * ca[:, :1], -side[:, :1] * sn[:, :1],
                             side[:, 1:] * ca[:, 1:], -side[:, 1:] * sn[:, 1:]], axis=1)
        self._flat = self.leg._flat.bind(XF)

    def instructions(self) -> tuple[tuple[Any, ...], tuple[Any, ...] | None,
                                    NDArray[np.intp] | None]:
        """The compiled loop's inputs (:meth:`BoundProgram.instructions`) of the main
        program, of the frame-point program of the flat-triangle designs (None if
        there are none) and those designs' rows (None), for a kernel that places
        the leg itself (:mod:`~mechsynth.problems.biped_kernel`)."""
        flat = None if self._flat is None else self._flat.instructions()
        return self._main.instructions(), flat, self._flat_rows

    def five_constants(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(l12² − l11², 2·l12, 2·l11)`` (n, 1): the five-bar's per-design constants of
        the half-angle denominators (eqs. 22, 28)."""
        if self._five is None:
            l11 = self.X[:, 10:11]
            l12 = self.X[:, 11:12]
            self._five = (l12 * l12 - l11 * l11, 2.0 * l12, 2.0 * l11)
        return self._five

    def __call__(self, theta2: ArrayLike) -> LegMotion:
        m = self._main(theta2)
        flat = None
        if self._flat is not None:
            q = np.asarray(theta2, dtype=float)
            if q.ndim == 2 and q.shape[0] == self.n and self.n > 1:
                q = q[self._flat_rows]
            flat = (self._flat_rows, self._flat(q))
        return LegMotion(self.leg.signs, self.X, m, flat, self)


class LegMotion:
    """One evaluation of the leg: joints, radicands and seed 002's raw angles, (n, p).

    Attributes
    ----------
    x, y : Mapping[str, ndarray]
        Every joint's coordinates (:data:`LEG_JOINTS`); ``E`` is the foot of eq.
        (32) (with ``s7 = s8`` moved by the other root of θ7, module docstring).
    radicand : Mapping[str, ndarray]
        The program's assembly margins: ``P4`` (θ3 and θ4, eq. 59), ``P8`` (θ7,
        θ8), ``P11`` (θ11, θ12) and the ternary links ``Q``, ``E`` (negative: no
        triangle; where the paper's allowance places a flat triangle the value is
        the program's, slightly negative, and the joints are finite).
    motion : Motion
        The program's own motion (before the allowance and the sign conventions).
    """

    def __init__(self, signs: BranchSigns, X: NDArray[np.float64], motion: Motion,
                 flat: tuple[NDArray[np.intp], Motion] | None = None,
                 bound: BoundLeg | None = None) -> None:
        self.signs = signs
        self.X = X
        self.motion = motion
        self._bound = bound
        self.shape = motion.shape
        if flat is None:
            x: Mapping[str, FloatArray] = motion.x
            y: Mapping[str, FloatArray] = motion.y
            rad: Mapping[str, FloatArray] = motion.radicand
        else:
            rows, fm = flat
            x = {k: _merge(motion.x[k], rows, fm.x[k]) for k in motion.x}
            y = {k: _merge(motion.y[k], rows, fm.y[k]) for k in motion.y}
            rad = {k: (_merge(motion.radicand[k], rows, fm.radicand[k]) if k in fm.radicand
                       else motion.radicand[k]) for k in motion.radicand}
        if signs.s7 == signs.s8:  # θ7 of the other root: the foot moves by P8' − P8
            x = dict(x)
            y = dict(y)
            mx, my = mirror((x["P8"], y["P8"]), (x["P6"], y["P6"]), (x["O8"], y["O8"]))
            with np.errstate(invalid="ignore"):
                x["E"] = x["E"] + (mx - x["P8"])
                y["E"] = y["E"] + (my - y["P8"])
        self.x = x
        self.y = y
        self.radicand = rad

    def point(self, name: str) -> ComplexArray:
        """Joint ``name`` as complex numbers."""
        return self.x[name] + 1j * self.y[name]

    # ---- seed 002's raw angles
    def _cols(self, a: FloatArray, cols: Any) -> FloatArray:
        return a if cols is None else a[:, cols]

    def theta12_theta11(self, cols: Any = None) -> tuple[FloatArray, FloatArray]:
        """Raw θ12, θ11 (eqs. 25, 29) in (−2π, 2π], at the positions ``cols`` (all)."""
        c = self._cols
        x, y = self.x, self.y
        qx, qy = c(x["Q"], cols), c(y["Q"], cols)
        p8x, p8y = c(x["P8"], cols), c(y["P8"], cols)
        px, py = c(x["P11"], cols), c(y["P11"], cols)
        l11 = self.X[:, 10:11]
        l12 = self.X[:, 11:12]
        with np.errstate(invalid="ignore"):
            wx = p8x - qx
            wy = p8y - qy
            x12, x11 = half_angle_denominators((wx, wy), l11, l12)
            t12 = raw_angle(px - p8x, py - p8y, x12)
            if self.signs.s11 == -self.signs.s12:
                t11 = raw_angle(px - qx, py - qy, x11)
            else:  # the other root of θ11: the mirror image of P11 in the line Q–P8
                mx, my = mirror((px, py), (qx, qy), (p8x, p8y))
                t11 = raw_angle(mx - qx, my - qy, x11)
        return t12, t11

    def mu5_offset(self, cols: Any = None) -> FloatArray:
        """``θ12 − θ11`` from the raw angles (``μ5 = θ12 − θ11 + 2π``, eq. 54), at the
        positions ``cols`` (all); the same values as :meth:`theta12_theta11`'s, with
        fewer array passes (the constraints' hot path; call inside ``np.errstate``)."""
        if self.signs.s11 != -self.signs.s12:
            t12, t11 = self.theta12_theta11(cols)
            return t12 - t11
        # few designs: every position, then the columns (the work is per call there)
        late = cols is not None and self.shape[0] < 64
        c = self._cols if cols is not None and not late else (lambda a, _: a)
        x, y = self.x, self.y
        qx, qy = c(x["Q"], cols), c(y["Q"], cols)
        p8x, p8y = c(x["P8"], cols), c(y["P8"], cols)
        px, py = c(x["P11"], cols), c(y["P11"], cols)
        k, c12, c11 = self._five_constants()
        wx = p8x - qx
        wy = p8y - qy
        ww = wx * wx
        ww += wy * wy
        # half-angle denominators X = C − A of eqs. (22) and (28) (half_angle_denominators)
        x12 = ww + k
        t = c12 * wx
        x12 -= t
        np.subtract(ww, k, out=ww)
        np.multiply(c11, wx, out=t)
        ww += t
        t12 = _raw_from(np.arctan2(py - p8y, px - p8x), x12)
        t11 = _raw_from(np.arctan2(py - qy, px - qx), ww)
        t12 -= t11
        return t12[:, cols] if late else t12

    def _five_constants(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self._bound is not None:
            return self._bound.five_constants()
        l11 = self.X[:, 10:11]
        l12 = self.X[:, 11:12]
        return l12 * l12 - l11 * l11, 2.0 * l12, 2.0 * l11

    def fourbar_angles(self) -> dict[str, FloatArray]:
        """Raw θ3, θ4, θ7, θ8 (eqs. 11, 16 and their four-bar-2 forms)."""
        x, y, X = self.x, self.y, self.X
        out = {}
        for (crank, pivot, tip), (c, r), (sc, sr), (nc, nr) in (
            (("P2", "O4", "P4"), (2, 3), (self.signs.s3, self.signs.s4), ("theta3", "theta4")),
            (("P6", "O8", "P8"), (6, 7), (self.signs.s7, self.signs.s8), ("theta7", "theta8")),
        ):
            bx, by = x[crank], y[crank]
            ox, oy = x[pivot], y[pivot]
            px, py = x[tip], y[tip]
            with np.errstate(invalid="ignore"):
                xr, xc = half_angle_denominators((ox - bx, oy - by), X[:, c:c + 1],
                                                 X[:, r:r + 1])
                out[nr] = raw_angle(px - ox, py - oy, xr)
                if sc == -sr:
                    out[nc] = raw_angle(px - bx, py - by, xc)
                else:
                    mx, my = mirror((px, py), (bx, by), (ox, oy))
                    out[nc] = raw_angle(mx - bx, my - by, xc)
        return out


def _merge(a: FloatArray, rows: NDArray[np.intp], b: FloatArray) -> FloatArray:
    out = np.array(a)
    out[rows] = b
    return out


# --------------------------------------------------------------- full pose
@dataclass(frozen=True)
class EightBarPose:
    """Full position analysis of the eight-bar leg, arrays shaped like ``theta2``.

    Attributes
    ----------
    theta2 : ndarray
        Crank angles.
    theta3, theta4, theta7, theta8, theta11, theta12 : ndarray
        Raw angles in (−2π, 2π] as the paper's formula gives them (eqs. 16, 11,
        30, 25, 29; :func:`raw_angle`); NaN where the loop does not close.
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
        ``A² + B² − C²`` of each solve (eq. 59): the program's radicand of the dyad
        (P4, P8, P11; one polynomial for both angles of a loop); negative: does not
        close.
    a1, a2, a3, a4, a5, a6 : ndarray
        Interior angles of the ternary links (eqs. 42–45): a1 at O4 (l4, l9),
        a2 at Q (l10, l9), a3 at P4 (l10, l4); a4 at P11 (l12, l13), a5 at P8
        (l12, l14), a6 at E (l14, l13); one per design.  NaN where the triangle
        does not exist (cosine outside [−1, 1] by more than :data:`TRIANGLE_TOL`).
    triangle_margin_A, triangle_margin_B : ndarray
        Largest side minus the sum of the other two (<= 0: the triangle exists).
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
        """Loop-closure residuals of four-bar 1, four-bar 2 and the five-bar (eqs. 2, 18)
        at the raw angles.

        ``|P2 + l3·e^{jθ3} − O4 − l4·e^{jθ4}|``, ``|P6 + l7·e^{jθ7} − O8 −
        l8·e^{jθ8}|`` and ``|Q + l11·e^{jθ11} − P8 − l12·e^{jθ12}|``: zero (to
        rounding) where the loop closes and its two signs describe one assembly.
        """
        L = self.lengths
        l3, l4, l7, l8, l11, l12 = (L[..., i : i + 1] for i in (2, 3, 6, 7, 10, 11))
        with np.errstate(invalid="ignore"):
            r1 = np.abs(self.P2 + l3 * np.exp(1j * self.theta3) - self.O4
                        - l4 * np.exp(1j * self.theta4))
            r2 = np.abs(self.P6 + l7 * np.exp(1j * self.theta7) - self.O8
                        - l8 * np.exp(1j * self.theta8))
            r3 = np.abs(self.Q + l11 * np.exp(1j * self.theta11) - self.P8
                        - l12 * np.exp(1j * self.theta12))
        return r1, r2, r3


def _tri_angles(lengths: NDArray[np.float64]) -> FloatArray:
    """Interior angles ``[[a2, a3, a1], [a6, a5, a4]]`` (n, 2, 3) from the clipped cosines."""
    return np.arccos(ternary_cosines(lengths))


def eightbar_pose(
    lengths: ArrayLike,
    theta1: ArrayLike,
    theta5: ArrayLike,
    theta2: ArrayLike,
    signs: BranchSigns = PAPER_SIGNS,
    origin: ArrayLike = 0.0,
) -> EightBarPose:
    """Full position analysis of the eight-bar leg (seed 002 eqs. 1–32), on the program.

    Parameters
    ----------
    lengths : array_like, shape (14,) or (n, 14)
        ``l1 … l14``.
    theta1, theta5 : array_like, shape () or (n,)
        Angles of the ground links O → O4 and O → O8.
    theta2 : array_like, shape (m,) or (n, m)
        Crank angles (both cranks).
    signs : BranchSigns
        Root signs of the six solves; default the paper's.
    origin : complex
        The crank pivot O (the paper's frame has O = 0; a rigid motion of the
        frame is ``origin`` plus the same rotation added to θ1, θ5 and θ2).

    Returns
    -------
    EightBarPose
        Arrays (m,) for one design, (n, m) for several.  Never raises on a
        non-assemblable design (NaN + negative radicand).
    """
    L = np.asarray(lengths, dtype=float)
    if L.shape[-1] != 14 or L.ndim > 2:
        raise ValueError(f"lengths must have shape (14,) or (n, 14) (l1…l14), got {L.shape}")
    one = L.ndim == 1
    L2 = np.atleast_2d(L)
    n = L2.shape[0]
    t1 = np.broadcast_to(np.asarray(theta1, dtype=float), (n,))
    t5 = np.broadcast_to(np.asarray(theta5, dtype=float), (n,))
    t2 = np.asarray(theta2, dtype=float)
    X = np.concatenate([L2, t1[:, None], t5[:, None]], axis=1)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        m = LegProgram(signs)(X, t2)
        o = complex(origin)
        pts = {k: m.point(k) + o for k in LEG_JOINTS}
        t12, t11 = m.theta12_theta11()
        fb = m.fourbar_angles()
        ang = _tri_angles(L2)  # (n, 2, 3)
        a2, a3, a1 = (ang[:, 0, i : i + 1] for i in range(3))
        a6, a5, a4 = (ang[:, 1, i : i + 1] for i in range(3))
        g15 = pts["O8"] - pts["O4"]
        rad4 = m.radicand["P4"]
        rad8 = m.radicand["P8"]
        rad12 = m.radicand["P11"]
        vals = {
            "theta2": np.broadcast_to(t2, m.shape),
            "theta3": fb["theta3"], "theta4": fb["theta4"], "theta7": fb["theta7"],
            "theta8": fb["theta8"], "theta9": fb["theta4"] - a1, "theta11": t11,
            "theta12": t12, "theta14": TWO_PI - (a5 - t12), "theta15": np.angle(g15),
            "l15": np.abs(g15), **pts,
            "radicand3": rad4, "radicand4": rad4, "radicand7": rad8, "radicand8": rad8,
            "radicand11": rad12, "radicand12": rad12,
        }
        tri = {"a1": a1, "a2": a2, "a3": a3, "a4": a4, "a5": a5, "a6": a6,
               "triangle_margin_A": triangle_margin(L2[:, 3:4], L2[:, 8:9], L2[:, 9:10]),
               "triangle_margin_B": triangle_margin(L2[:, 11:12], L2[:, 12:13],
                                                    L2[:, 13:14])}
    if one:
        vals = {k: np.asarray(v)[0] for k, v in vals.items()}
        tri = {k: v[0] for k, v in tri.items()}
    else:
        vals = {k: np.array(v) for k, v in vals.items()}
    return EightBarPose(**vals, **tri, lengths=L, signs=signs)

