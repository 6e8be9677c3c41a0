"""Seed 002: dimensional synthesis of the eight-bar biped leg (Pantoja-García et al. 2017).

The model is the one of /work/shared/specs/biped-eight-bar.md, the reading
under which the paper's Table 6 designs reproduce its Tables 4/5.  Its
kinematics are the shipped linkage description ``eightbar_leg`` compiled into a
vectorised program, read with the paper's conventions (raw angles, branch signs,
the rounding allowance of the ternary links) by
:class:`~mechsynth.kinematics.legs.LegProgram`.

Design vector (eq. 33), 17 + n entries (37 with the paper's n = 20)::

    p = [l1 … l14, θ1, θ5, x_ini, θ2^1 … θ2^n]

Objective (eq. 32): ``J = Σ_k |E_k − Ē_k|²`` [m²] between the foot point E at
crank angle θ2^k and the desired point Ē_k (eqs. 34–35, spec reading):

* k = 1 … n_a − 1: ``(x_ini + k·p_m/(n_a − 1), y_ini)`` (stance);
* k = n_a … n − 1: ``(x_ini + p_m/2 + (p_m/2)·cos φ, y_ini + h·sin φ)``,
  ``φ = π(k − n_a + 1)/(n_b + 1)`` (swing);
* k = n: ``(x_ini, y_ini)`` (first stance point of the paper's numbering).

Constraints (``g <= 0`` satisfied), section 3.3 as printed and as reconstructed
by the spec, each declared once (:meth:`BipedProblem._declare`: name, kind,
source, unit, description and the function that computes it); "imaginary" ones
(Definition 1) are the triangle and radicand constraints:

===========================  ==========  =======================================
block                        kind        source
===========================  ==========  =======================================
grashof_g1 … g6              infeasible  eqs. 36, 38 printed; g2, g4–g6 spec
mu_min_4r1 … mu_max_4r2      infeasible  eqs. 50–53
triangle_A/B inequality      imaginary   eqs. 42–45 (domain of the angles)
angle_sum_A/B low/high       imaginary   eqs. 46–49 (Tol_h = 1e-10)
radicand_theta{3,4,7,8}[k]   imaginary   eq. 59, all n positions
radicand_theta{11,12}[k]     imaginary   eq. 59 applied to eq. 31 (spec)
mu5_max[k] / mu5_min[k]      infeasible  eq. 54 / spec; k in {n, 1 … n_a − 1}
P4y/P8y/P11y_min[k]          infeasible  eq. 56 (P11) / spec (P4, P8); all k
===========================  ==========  =======================================

The radicands are the program's dyad radicands: P4's is eq. (59) for θ3 and θ4
(one polynomial, ``4·l4²·|d|² − (|d|² + l4² − l3²)²`` with ``d = O4 − P2``), P8's
for θ7 and θ8, P11's for θ11 and θ12.  μ5 reads the raw angles of
:meth:`~mechsynth.kinematics.legs.LegMotion.theta12_theta11`.

Crank angles as variables or solved (``cranks``).  ``cranks="variables"``
(default) is the paper's 37-variable problem.  With ``cranks="solved"`` the
design vector is the 17 dimensions ``[l1 … l14, θ1, θ5, x_ini]`` and each θ2^k
is solved per target point by :meth:`BipedProblem.solve_cranks`: the generic
solved-input service (:func:`~mechsynth.kinematics.solve.solve_inputs`) with the
biped's position constraints as its penalty, then the biped's constraint-edge
section.  ``J`` and every ``g`` column are then those of the paper's problem at
the expanded 37-vector (:meth:`BipedProblem.full_design`), the same numbers.
The θ2^k enter only the objective and their own position's constraints
(radicands, five-bar transmission at the stance set, morphology), so the inner
problem separates into one 1-D problem per point; the outer search no longer
has to find 20 crank angles in step with the dimensions.

Bounds (eq. 61, Table 3) are the algorithm's business, not g columns:
lengths in ``[0, length_max]`` (0.2 m reproduces the paper; Table 3 prints 0.5),
angles in ``[0, 2π]``, ``x_ini`` in ``[−0.5, 0.5]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.legs import (
    LEG_JOINTS,
    PAPER_SIGNS,
    TRIANGLE_TOL,
    BoundLeg,
    BranchSigns,
    EightBarPose,
    LegMotion,
    LegProgram,
    eightbar_pose,
)
from ..kinematics.solve import SolvedInputs, scores_at, solve_inputs
from . import biped_kernel
from .base import DesignError, Problem, finite_setting
from .biped_data import TABLE4_J_BEST, TABLE5, TABLE6, TABLE6_CASE7_L8_AS_PRINTED
from .constraints import ConstraintSet, Declared
from .report import DesignReport, PointPair, Pose, constraint_rows

__all__ = ["BipedProblem", "desired_trajectory", "table6_design", "verify_published"]

TWO_PI = 2.0 * math.pi
#: the two design-vector forms (module docstring: "Crank angles as variables or solved")
CRANKS = ("variables", "solved")
#: lengths, θ1, θ5, x_ini: the design vector without the crank angles
N_DIMENSIONS = 17
#: score offset of a crank sample that violates its position's constraints
_INFEASIBLE = 1e6
#: finite-difference step of the crank-angle Newton steps [rad]
_NEWTON_STEP = 1e-3
#: sectioning of an interval towards a constraint edge of the crank turn: steps, and
#: points per step (each step shrinks it 9-fold: 5°/9^4 ≈ 0.0008°)
_EDGE_SECTIONS = 4
_EDGE_SECTIONS_POINTS = 8
QUARTER_PI = 0.25 * math.pi
THREE_QUARTER_PI = 0.75 * math.pi

_LINK_NAMES = tuple(f"l{i}" for i in range(1, 15))
_TRI_SIDES = [3, 8, 9, 11, 12, 13]  # ternary links A (l4, l9, l10) and B (l12, l13, l14)
#: links of the leg drawn as bars from their first joint (the frame, and the crank shaft
#: whose joints O, P2, P6 are collinear); the others with three joints are plates.
_STAR_LINKS = ("ground", "crank")

# Grashof / crank-rocker conditions (eqs. 36–41) as a matrix on [l1 … l8].
_GRASHOF = np.zeros((8, 6))
for _j, _base in enumerate((0, 4)):
    # g1: l2 + l1 − l3 − l4; g2: l2 + l4 − l1 − l3; g3: l2 + l3 − l1 − l4.
    for _col, _coef in enumerate(((1, 1, -1, -1), (-1, 1, -1, 1), (-1, 1, 1, -1))):
        _GRASHOF[_base : _base + 4, 3 * _j + _col] = _coef
del _j, _base, _col, _coef
# Transmission extremes: BD = r1 ∓ r2 for [μ_min, μ_max]; g = [π/4 − μ_min, μ_max − 3π/4].
_MINUS_PLUS = np.array([-1.0, 1.0])
_MU_OFFSET_T = np.array([QUARTER_PI, -THREE_QUARTER_PI])[:, None, None]
#: columns of the per-design block (:meth:`BipedProblem._design_block`)
_DESIGN_COLUMNS = {"grashof": slice(0, 6), "transmission": slice(6, 10),
                   "triangle_margin": slice(10, 12), "angle_sum_low": slice(12, 14),
                   "angle_sum_high": slice(14, 16)}


def desired_trajectory(
    x_ini: ArrayLike = 0.0,
    step_length: float = 0.08,
    swing_height: float = 0.04,
    n_stance: int = 13,
    n_swing: int = 7,
    y_ini: float = -0.3,
) -> NDArray[np.complex128]:
    """Desired foot points Ē_k, k = 1 … n (seed 002 eqs. 34–35, spec reading).

    Parameters
    ----------
    x_ini : array_like
        Start of the stance line (design variable); shape (...) gives (..., n).
    step_length, swing_height : float
        ``p_m`` and ``h_pm`` [m].
    n_stance, n_swing : int
        ``n_a`` and ``n_b``; n = n_a + n_b.
    y_ini : float
        Height of the stance line [m].

    Returns
    -------
    ndarray of complex, shape (..., n)
        Points ordered like the crank angles θ2^1 … θ2^n: stance k = 1 … n_a − 1,
        swing k = n_a … n − 1, and k = n at ``(x_ini, y_ini)``.
    """
    n = n_stance + n_swing
    k = np.arange(1, n + 1, dtype=float)
    stance = k <= n_stance - 1
    phi = np.pi * (k - n_stance + 1) / (n_swing + 1)
    half = 0.5 * step_length
    x = np.where(stance, k * step_length / (n_stance - 1), half + half * np.cos(phi))
    y = np.where(stance, y_ini, y_ini + swing_height * np.sin(phi))
    x[-1] = 0.0
    y[-1] = y_ini
    return (x + 1j * y) + np.asarray(x_ini, dtype=float)[..., None]


@dataclass
class _Context:
    """What the declared constraints read for one block of designs (n, 37 expanded).

    ``design``: the per-design block (n, 16) (:meth:`BipedProblem._design_block`);
    the per-position arrays (n, m) of the leg at the designs' crank angles: the foot
    ``ex``, ``ey``, negated radicands, morphology heights, and the raw ``θ12 − θ11``
    at the stance set (n, len(stance_k)).
    """

    design: NDArray[np.float64]
    ex: NDArray[np.float64]
    ey: NDArray[np.float64]
    neg_rad4: NDArray[np.float64]
    neg_rad8: NDArray[np.float64]
    neg_rad12: NDArray[np.float64]
    dth: NDArray[np.float64]
    p4y: NDArray[np.float64]
    p8y: NDArray[np.float64]
    p11y: NDArray[np.float64]


class BipedProblem(Problem):
    """Path synthesis of the seed-002 eight-bar biped leg.

    Parameters
    ----------
    length_max : float
        Upper bound of every length [m]; 0.2 (default) reproduces the paper's
        runs, 0.5 is Table 3 as printed.
    step_length : float
        Step length ``p_m`` [m] (0.08).
    swing_height : float
        Swing height ``h_pm`` [m] (0.04).
    n_stance, n_swing : int
        Stance and swing point counts ``n_a``, ``n_b`` (13, 7).
    y_ini : float
        Height of the stance line [m] (−0.3).
    branch_signs : BranchSigns or mapping, optional
        Root signs ``s3, s4, s7, s8, s11, s12``; default the paper's.
    morphology_floor : float
        P4, P8 and P11 must stay above this height [m] (−0.25, eq. 56).
    tol_h : float
        Tolerance of the triangle angle-sum equalities (1e-10, eqs. 46–49).
    cranks : {"variables", "solved"}
        Crank angles θ2^k as design variables (the paper's problem, default), or
        solved per point from the 17 dimensions (:meth:`solve_cranks`).
    crank_samples : int
        Crank angles sampled per turn by :meth:`solve_cranks` (72: 5° steps).

    Raises
    ------
    ValueError
        On an invalid setting (the message names it).
    """

    periodic_angles = True  # every theta* enters only through cos/sin (tests)
    #: θ1, the direction of the first four-bar's ground link O→O4, sets on which side
    #: of the crank shaft the linkage is built: the deep basin (J ≈ 1e-7, θ1 ≈ 3.5)
    #: and the broad one (J ≈ 1e-4, θ1 ≈ 5.8) lie in different quarters of it.
    strata_variables = ("theta1",)

    name = "biped"
    length_unit = "m"
    chunk_size = 8192
    #: designs per internal block of :meth:`_evaluate` (keeps the work arrays in cache).
    block_size: int = 256

    def __init__(
        self,
        length_max: float = 0.2,
        step_length: float = 0.08,
        swing_height: float = 0.04,
        n_stance: int = 13,
        n_swing: int = 7,
        y_ini: float = -0.3,
        branch_signs: BranchSigns | Mapping[str, int] | None = None,
        morphology_floor: float = -0.25,
        tol_h: float = 1e-10,
        cranks: str = "variables",
        crank_samples: int = 72,
    ) -> None:
        self.length_max = _positive("length_max", length_max)
        self.step_length = _positive("step_length", step_length)
        self.swing_height = _finite("swing_height", swing_height)
        if self.swing_height < 0.0:
            raise ValueError(f"swing_height must be >= 0 m, got {swing_height!r}")
        self.n_stance = _count("n_stance", n_stance, 2)
        self.n_swing = _count("n_swing", n_swing, 1)
        self.y_ini = _finite("y_ini", y_ini)
        self.morphology_floor = _finite("morphology_floor", morphology_floor)
        self.tol_h = _finite("tol_h", tol_h)
        if self.tol_h < 0.0:
            raise ValueError(f"tol_h must be >= 0, got {tol_h!r}")
        if cranks not in CRANKS:
            raise ValueError(f"cranks must be one of {', '.join(CRANKS)}, got {cranks!r}")
        self.cranks = cranks
        self.crank_samples = _count("crank_samples", crank_samples, 8)
        if branch_signs is None:
            self.branch_signs = PAPER_SIGNS
        elif isinstance(branch_signs, BranchSigns):
            self.branch_signs = branch_signs
        elif isinstance(branch_signs, Mapping):
            unknown = set(branch_signs) - set(PAPER_SIGNS.as_dict())
            if unknown:
                raise ValueError(
                    f"branch_signs: unknown sign(s) {sorted(unknown)}; "
                    "allowed: s3, s4, s7, s8, s11, s12"
                )
            try:
                self.branch_signs = BranchSigns(**{**PAPER_SIGNS.as_dict(), **branch_signs})
            except ValueError as exc:
                raise ValueError(f"branch_signs: {exc}") from None
        else:
            raise ValueError(
                "branch_signs must be a BranchSigns or a mapping, "
                f"got {type(branch_signs).__name__}"
            )
        #: the leg's kinematics: the compiled description with the paper's conventions
        self.leg = LegProgram(self.branch_signs)

        n = self.n_positions
        self.full_variables = (
            *_LINK_NAMES,
            "theta1",
            "theta5",
            "x_ini",
            *(f"theta2_{k}" for k in range(1, n + 1)),
        )
        lower = np.concatenate([np.zeros(16), [-0.5], np.zeros(n)])
        upper = np.concatenate(
            [np.full(14, self.length_max), [TWO_PI, TWO_PI, 0.5], np.full(n, TWO_PI)]
        )
        nv = N_DIMENSIONS if cranks == "solved" else N_DIMENSIONS + n
        self.variables = self.full_variables[:nv]
        self.lower, self.upper = lower[:nv], upper[:nv]
        self._target0 = desired_trajectory(
            0.0, self.step_length, self.swing_height, self.n_stance, self.n_swing, self.y_ini
        )
        self._target_x = np.ascontiguousarray(self._target0.real)
        self._target_y = np.ascontiguousarray(self._target0.imag)
        # Stance set of the five-bar transmission constraint, paper order:
        # k = n (paper point 1), then k = 1 … n_a − 1.
        self.stance_k = (n, *range(1, self.n_stance))
        self._stance_idx = np.array([k - 1 for k in self.stance_k])
        #: penalty class of each position in the crank search: 1 at the stance set
        #: (its μ5 counts), 0 elsewhere
        self._crank_classes = np.isin(np.arange(n), self._stance_idx).astype(np.intp)
        self.constraint_set = self._declare()
        self.constraints = self.constraint_set.columns
        layout: list[Any] = []
        col = 0
        for d in self.constraint_set.declared:
            i = getattr(d.compute, "design_column", None)
            if i == col and layout and layout[-1][0] is None and layout[-1][1].stop == col:
                layout[-1] = (None, slice(0, col + 1), None)  # a run of design columns
            elif i == col == 0:
                layout.append((None, slice(0, 1), None))
            else:
                layout.append((d, col if d.labels is None else slice(col, col + d.width),
                               () if d.labels is None else (d.width,)))
            col += d.width
        self._layout = tuple(layout)
        self._imaginary_mask = np.array([c.kind == "imaginary" for c in self.constraints],
                                        dtype=bool)

    # ---------------------------------------------------------------- settings
    @property
    def n_positions(self) -> int:
        """Number of precision points n = n_a + n_b."""
        return self.n_stance + self.n_swing

    def settings(self) -> dict[str, Any]:
        return {
            "length_max": self.length_max,
            "step_length": self.step_length,
            "swing_height": self.swing_height,
            "n_stance": self.n_stance,
            "n_swing": self.n_swing,
            "y_ini": self.y_ini,
            "branch_signs": self.branch_signs.as_dict(),
            "morphology_floor": self.morphology_floor,
            "tol_h": self.tol_h,
            "cranks": self.cranks,
            "crank_samples": self.crank_samples,
        }

    def targets(self, x_ini: ArrayLike = 0.0) -> NDArray[np.complex128]:
        """Desired foot points for a given ``x_ini`` (eqs. 34–35)."""
        return self._target0 + np.asarray(x_ini, dtype=float)[..., None]

    # ------------------------------------------------------------- constraints
    def _declare(self) -> ConstraintSet:
        """Every constraint, declared once: name, kind, source, unit, description, compute."""
        ks = tuple(str(k) for k in range(1, self.n_positions + 1))
        stance = tuple(str(k) for k in self.stance_k)
        floor = self.morphology_floor
        D = Declared

        def design(i: int) -> Callable[[_Context], NDArray[np.float64]]:
            def column(c: _Context) -> NDArray[np.float64]:
                return c.design[:, i]

            column.design_column = i  # type: ignore[attr-defined]
            return column

        tri = "seed 002 eqs. 42–45 (triangle inequality: domain of the law-of-cosines angles)"
        out = [
            D("grashof_g1", "infeasible", "seed 002 eq. 36", "m",
              "four-bar 1 Grashof: l2 + l1 − l3 − l4 < 0 [m]", design(0)),
            D("grashof_g2", "infeasible", "reconstructed (spec)", "m",
              "four-bar 1 crank-rocker: l2 + l4 − l1 − l3 < 0 [m]", design(1)),
            D("grashof_g3", "infeasible", "seed 002 eq. 38", "m",
              "four-bar 1 crank-rocker: l2 + l3 − l1 − l4 < 0 [m]", design(2)),
            D("grashof_g4", "infeasible", "reconstructed (spec)", "m",
              "four-bar 2 Grashof: l6 + l5 − l7 − l8 < 0 [m]", design(3)),
            D("grashof_g5", "infeasible", "reconstructed (spec)", "m",
              "four-bar 2 crank-rocker: l6 + l8 − l5 − l7 < 0 [m]", design(4)),
            D("grashof_g6", "infeasible", "reconstructed (spec)", "m",
              "four-bar 2 crank-rocker: l6 + l7 − l5 − l8 < 0 [m]", design(5)),
            D("mu_min_4r1", "infeasible", "seed 002 eq. 50", "rad",
              "four-bar 1: π/4 − acos((l3² + l4² − (l1 − l2)²)/(2·l3·l4)) <= 0 [rad]",
              design(6)),
            D("mu_max_4r1", "infeasible", "seed 002 eq. 51", "rad",
              "four-bar 1: acos((l3² + l4² − (l1 + l2)²)/(2·l3·l4)) − 3π/4 <= 0 [rad]",
              design(7)),
            D("mu_min_4r2", "infeasible", "seed 002 eq. 52", "rad",
              "four-bar 2: π/4 − acos((l7² + l8² − (l5 − l6)²)/(2·l7·l8)) <= 0 [rad]",
              design(8)),
            D("mu_max_4r2", "infeasible", "seed 002 eq. 53", "rad",
              "four-bar 2: acos((l7² + l8² − (l5 + l6)²)/(2·l7·l8)) − 3π/4 <= 0 [rad]",
              design(9)),
            D("triangle_A", "imaginary", tri, "m",
              "ternary link A {l4, l9, l10}: longest side − sum of the others "
              "− 1e-12·perimeter (rounding allowance) <= 0 [m]", design(10)),
            D("triangle_B", "imaginary", tri, "m",
              "ternary link B {l12, l13, l14}: longest side − sum of the others "
              "− 1e-12·perimeter (rounding allowance) <= 0 [m]", design(11)),
            D("angle_sum_A_low", "imaginary", "seed 002 eq. 46", "rad",
              "−(a1 + a2 + a3 − π) − Tol_h <= 0 [rad] (NaN: no triangle)", design(12)),
            D("angle_sum_B_low", "imaginary", "seed 002 eq. 48", "rad",
              "−(a4 + a5 + a6 − π) − Tol_h <= 0 [rad] (NaN: no triangle)", design(13)),
            D("angle_sum_A_high", "imaginary", "seed 002 eq. 47", "rad",
              "(a1 + a2 + a3 − π) − Tol_h <= 0 [rad] (NaN: no triangle)", design(14)),
            D("angle_sum_B_high", "imaginary", "seed 002 eq. 49", "rad",
              "(a4 + a5 + a6 − π) − Tol_h <= 0 [rad] (NaN: no triangle)", design(15)),
        ]
        rad = (
            ("theta3", "seed 002 eq. 59", "four-bar 1 coupler", "neg_rad4"),
            ("theta4", "seed 002 eq. 59", "four-bar 1 rocker", "neg_rad4"),
            ("theta7", "seed 002 eq. 59", "four-bar 2 coupler", "neg_rad8"),
            ("theta8", "seed 002 eq. 59", "four-bar 2 rocker", "neg_rad8"),
            ("theta11", "reconstructed (spec): eq. 59 for the five-bar (eq. 29)", "five-bar l11",
             "neg_rad12"),
            ("theta12", "reconstructed (spec): eq. 59 for the five-bar (eq. 25)", "five-bar l12",
             "neg_rad12"),
        )
        for ang, src, what, attr in rad:
            out.append(D(f"radicand_{ang}", "imaginary", src, "m^4",
                         f"{what} solve closes at θ2^k: −(A² + B² − C²) <= 0 [m⁴]",
                         _getter(attr), labels=ks))
        out.append(D("mu5_max", "infeasible", "seed 002 eq. 54", "rad",
                     "five-bar at stance θ2^k: θ12 − θ11 + 2π − 3π/4 <= 0 [rad] (raw angles)",
                     lambda c: c.dth + (TWO_PI - THREE_QUARTER_PI), labels=stance))
        out.append(D("mu5_min", "infeasible", "reconstructed (spec)", "rad",
                     "five-bar at stance θ2^k: π/4 − (θ12 − θ11 + 2π) <= 0 [rad] (raw angles)",
                     lambda c: (QUARTER_PI - TWO_PI) - c.dth, labels=stance))
        for joint, src, attr in (("P4", "reconstructed (spec)", "p4y"),
                                 ("P8", "reconstructed (spec)", "p8y"),
                                 ("P11", "seed 002 eq. 56 (all positions: spec)", "p11y")):
            out.append(D(f"{joint}y_min", "infeasible", src, "m",
                         f"joint {joint} above the ground at θ2^k: {floor} − {joint}_y < 0 [m]",
                         _floor_getter(floor, attr), labels=ks))
        return ConstraintSet(out)

    # -------------------------------------------------------------- evaluation
    @property
    def imaginary_mask(self) -> NDArray[np.bool_]:
        """Column mask of the imaginary constraints (cached)."""
        return self._imaginary_mask

    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        n = X.shape[0]
        f = np.empty(n)
        g = np.empty((n, len(self.constraints)))
        b = self.block_size
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            design = self._design_block(X)
            for i in range(0, n, b):
                Xb = X[i : i + b]
                bound = self.leg.bind(Xb[:, :16])  # the dimensions, bound once for both
                self._evaluate_block(self._full_block(Xb, bound), design[i : i + b],
                                     f[i : i + b], g[i : i + b], bound)
        return f, g

    def constraint_values(self, ctx: _Context, out: NDArray[np.float64]) -> None:
        """Every declared constraint of :attr:`constraint_set`, computed from ``ctx`` into
        its columns of ``out`` (n, m), in declaration order: the values of
        ``constraint_set.evaluate(ctx, n)`` (tested), written in place; the declarations
        that are columns of the per-design block (their ``compute`` says which) are
        copied as one block."""
        n = out.shape[0]
        for d, sl, shape in self._layout:
            if d is None:  # declarations that are columns of the per-design block, at once
                out[:, sl] = ctx.design[:, sl]
                continue
            v = d.compute(ctx)
            if np.shape(v) != (n, *shape):
                raise ValueError(f"constraint {d.name!r} computed shape {np.shape(v)}, "
                                 f"declared ({n}, {d.width})")
            out[:, sl] = v

    def _context(self, XF: NDArray[np.float64], design: NDArray[np.float64],
                 bound: BoundLeg | None = None) -> _Context:
        """The leg at the designs' own crank angles and what the constraints read
        (``bound``: the designs' dimensions already bound, :meth:`LegProgram.bind`)."""
        if bound is None:
            bound = self.leg.bind(XF[:, :16])
        fast = biped_kernel.context(bound, XF[:, 17:], self._stance_idx)
        if fast is not None:  # the same arrays to the bit, in one compiled pass
            return _Context(design, *fast)
        lm = bound(XF[:, 17:])
        rad = lm.radicand
        return _Context(design, lm.x["E"], lm.y["E"], -rad["P4"], -rad["P8"], -rad["P11"],
                        lm.mu5_offset(self._stance_idx), lm.y["P4"], lm.y["P8"], lm.y["P11"])

    def _evaluate_block(self, XF: NDArray[np.float64], design: NDArray[np.float64],
                        f: NDArray[np.float64], g: NDArray[np.float64],
                        bound: BoundLeg | None = None) -> None:
        """Objective (eq. 32) and every constraint column of one block (expanded designs),
        written into ``f`` and ``g``."""
        ctx = self._context(XF, design, bound)
        # positions-first memory, whatever the motion's (einsum's order of addition
        # follows the layout): the objective does not depend on how the leg was placed
        ex = np.asfortranarray(ctx.ex) - self._target_x
        ex -= XF[:, 16:17]
        ey = np.asfortranarray(ctx.ey) - self._target_y
        np.einsum("ij,ij->i", ex, ex, out=f)
        f += np.einsum("ij,ij->i", ey, ey)
        self.constraint_values(ctx, g)

    def _design_block(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Per-design constraint values (n, 16): Grashof (eqs. 36–41), transmission
        extremes (eqs. 50–53), triangle inequalities and angle sums (eqs. 42–49)."""
        n = X.shape[0]
        out = np.empty((n, 16))
        sl = _DESIGN_COLUMNS
        LT = np.ascontiguousarray(X[:, :14].T)  # (14, n)
        # Grashof / crank-rocker (eqs. 36–41).
        np.matmul(X[:, :8], _GRASHOF, out=out[:, sl["grashof"]])
        # Transmission-angle extremes (eqs. 50–53): (extreme [μ_min, μ_max], four-bar, n)
        # with BD = r1 ∓ r2, clipped like fourbar.transmission_angle.
        r1, r2, r3, r4 = LT[:8].reshape(2, 4, n).transpose(1, 0, 2)
        num = r3 * r3 + r4 * r4
        bd = r1 + _MINUS_PLUS[:, None, None] * r2
        bd *= bd
        cosmu = num - bd
        cosmu /= 2.0 * r3 * r4
        np.maximum(cosmu, -1.0, out=cosmu)
        np.minimum(cosmu, 1.0, out=cosmu)
        mu = np.arccos(cosmu)
        mu *= _MINUS_PLUS[:, None, None]
        mu += _MU_OFFSET_T
        np.copyto(out[:, sl["transmission"]].reshape(n, 2, 2), mu.transpose(2, 1, 0))
        # Ternary links (eqs. 42–49): (link, side, n).
        S = LT[_TRI_SIDES].reshape(2, 3, n)
        tot = S.sum(axis=1)
        np.subtract(
            2.0 * S.max(axis=1), (1.0 + TRIANGLE_TOL) * tot, out=out[:, sl["triangle_margin"]].T
        )
        sq = S * S
        c = sq.sum(axis=1, keepdims=True) - 2.0 * sq
        c *= S
        c /= 2.0 * S.prod(axis=1, keepdims=True)
        # clipped_cosine (legs.py) without its own error state: min/max as np.clip
        c = np.where(np.abs(c) <= 1.0 + TRIANGLE_TOL, np.minimum(np.maximum(c, -1.0), 1.0),
                     np.nan)
        excess = np.arccos(c).sum(axis=1)
        excess -= math.pi
        np.subtract(-self.tol_h, excess, out=out[:, sl["angle_sum_low"]].T)
        np.subtract(excess, self.tol_h, out=out[:, sl["angle_sum_high"]].T)
        return out

    # ------------------------------------------------------------ crank angles
    def _full_block(self, X: NDArray[np.float64],
                    bound: BoundLeg | None = None) -> NDArray[np.float64]:
        if self.cranks == "variables":
            return X
        return np.concatenate([X, self._solve_cranks(X, bound)], axis=1)

    def full_design(self, X: ArrayLike) -> NDArray[np.float64]:
        """Designs as the paper's full vectors ``[l1 … l14, θ1, θ5, x_ini, θ2^1 … θ2^n]``.

        With ``cranks="variables"`` a copy of ``X``; with ``"solved"`` ``X`` (17
        columns) followed by :meth:`solve_cranks`.  Shape of ``X`` kept: (d,) or (k, d).
        """
        X = np.asarray(X, dtype=float)
        one = X.ndim == 1
        X2 = np.atleast_2d(X)
        if X2.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, got {X2.shape[1]}")
        if self.cranks == "variables":
            out = X2.copy()
        else:
            out = np.empty((X2.shape[0], len(self.full_variables)))
            b = self.block_size
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                for i in range(0, X2.shape[0], b):
                    out[i : i + b] = self._full_block(X2[i : i + b])
        return out[0] if one else out

    def solve_cranks(self, X: ArrayLike) -> NDArray[np.float64]:
        """Crank angle θ2^k of every target point, solved from the dimensions.

        For each design (the first 17 entries of each row of ``X``: lengths,
        θ1, θ5, x_ini) and each target point ``k`` it returns the crank angle
        whose foot point is closest to ``Ē_k`` among those that meet position
        ``k``'s own constraints (radicands of eq. 59, morphology of eq. 56,
        and the five-bar transmission of eq. 54 at the stance set); if none
        does, the least violating one.  Vectorised over designs and points:

        1–3. :func:`~mechsynth.kinematics.solve.solve_inputs` on the leg with the
           position constraints as its penalty (:meth:`crank_penalty`; two classes:
           the stance set, where μ5 counts, and the rest): the crank turn sampled
           at ``crank_samples`` angles; per point the best sample by (violation,
           distance), refined by the vertex of the parabola through it and its two
           neighbours and then two Newton steps (central differences, δ = 1e-3 rad),
           each kept only if it stays feasible and comes closer; and the sample
           closest regardless of constraints, refined by two Newton steps on the
           distance alone, where it ends feasible and closer (an optimum next to a
           narrow infeasible band of the crank turn, which the samples step over);
        4. the biped's constraint-edge section (:meth:`_edge_section`): a
           constrained optimum lies on the edge of an infeasible band of the turn
           where the distance falls into the band: the sample pairs (feasible,
           infeasible) with an end closer than the best so far (the best on each
           side of a band) and the refinements of 1–3 that ended infeasible but
           closer are sectioned four times at eight points (to h/6561), keeping
           the feasible end.

        Under the compiled backend the same steps run per design in one compiled pass
        (:mod:`~mechsynth.problems.biped_kernel`), giving the same angles to the bit.

        Measured against a 0.05° scan (``tests/test_biped_cranks.py``): on
        designs whose points all lie within 5 cm of their targets, over 99 % of
        the points are within 0.02 mm of the scan's closest feasible angle and
        all within 1 mm (where two local minima of the turn are almost equally
        close, the one with the closer sample is refined); on random designs 95 %
        (a feasible window narrower than a sample step can be missed).

        Returns
        -------
        ndarray, shape (k, n)
            Angles in [0, 2π); deterministic in ``X``.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))[:, :N_DIMENSIONS]
        out = np.empty((X.shape[0], self.n_positions))
        b = self.block_size
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for i in range(0, X.shape[0], b):
                out[i : i + b] = self._solve_cranks(X[i : i + b])
        return out

    def crank_penalty(self, lm: LegMotion) -> NDArray[np.float64]:
        """Violation of each position's own constraints at the crank angles of ``lm``.

        Returns
        -------
        ndarray, shape (2, n, p)
            Row 0: the summed violations of the radicands (eq. 59) and the morphology
            (eq. 56) at every position, inf where the foot or a value is undefined;
            row 1: the same plus the violation of the five-bar transmission bounds
            (eq. 54 and the spec's μ5 >= π/4), which hold at the stance set only.
        """
        floor = self.morphology_floor
        rad = lm.radicand
        y = lm.y
        v = np.maximum(-rad["P4"], 0.0) + np.maximum(-rad["P8"], 0.0)
        v += np.maximum(-rad["P11"], 0.0)
        v += np.maximum(floor - y["P4"], 0.0) + np.maximum(floor - y["P8"], 0.0)
        v += np.maximum(floor - y["P11"], 0.0)
        dth = lm.mu5_offset()
        vs = np.maximum(dth + (TWO_PI - THREE_QUARTER_PI), 0.0)
        vs += np.maximum((QUARTER_PI - TWO_PI) - dth, 0.0)
        ok = np.isfinite(lm.x["E"]) & np.isfinite(lm.y["E"]) & np.isfinite(v)
        v = np.where(ok, v, np.inf)
        vs = np.where(np.isfinite(vs), vs, np.inf)
        out = np.empty((2, *v.shape))
        out[0] = v
        np.add(v, vs, out=out[1])
        return out

    def crank_state(
        self, X: ArrayLike, T: ArrayLike
    ) -> tuple[NDArray, NDArray, NDArray]:
        """Foot x, y and the position constraints' violation at crank angles ``T``.

        ``X`` (k, >= 17) designs, ``T`` (k, m) crank angles of the positions 1 … m
        (m = n: the violation at position k counts μ5 where k is in the stance set).

        Returns
        -------
        ex, ey, violation : ndarray (k, m)
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        T = np.atleast_2d(np.asarray(T, dtype=float))
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            lm = self.leg(X[:, :16], T)
            pen = self.crank_penalty(lm)
            cls = np.broadcast_to(self._crank_classes[: T.shape[1]], T.shape)
            return lm.x["E"], lm.y["E"], np.choose(cls, pen)

    def _solve_cranks(self, X: NDArray[np.float64],
                      bound: BoundLeg | None = None) -> NDArray[np.float64]:
        """:meth:`solve_cranks` of one block (inside np.errstate; ``bound``: its
        dimensions already bound)."""
        k, m = X.shape[0], self.n_positions
        tx = self._target_x + X[:, 16:17]  # (k, m)
        fast = biped_kernel.solve(
            self.leg, X, tx, self._target_y, self._crank_classes, samples=self.crank_samples,
            offset=_INFEASIBLE, newton=2, delta=_NEWTON_STEP, sections=_EDGE_SECTIONS,
            points=_EDGE_SECTIONS_POINTS, floor=self.morphology_floor,
            limits=(TWO_PI - THREE_QUARTER_PI, QUARTER_PI - TWO_PI), bound=bound)
        if fast is not None:  # the same angles to the bit, in one compiled pass
            return fast
        ty = np.broadcast_to(self._target_y, (k, m))
        res = solve_inputs(self.leg, X[:, :16], "E", (tx, ty), samples=self.crank_samples,
                           penalty=self.crank_penalty, classes=self._crank_classes,
                           offset=_INFEASIBLE, newton=2, delta=_NEWTON_STEP, polish=0)
        T = self._edge_section(X, tx, ty, res)
        return np.mod(T, TWO_PI)

    def _edge_section(self, X: NDArray[np.float64], tx: NDArray, ty: NDArray,
                      res: SolvedInputs) -> NDArray[np.float64]:
        """Step 4 of :meth:`solve_cranks`: section towards the constraint edges.

        Edges of the infeasible bands where the distance falls into the band (per
        point the most promising on each side of a band, gathered from this
        design's few band edges), and the refinements that ended infeasible but
        closer (``res.edge``): a constrained optimum lies on such an edge.  Those
        with an end closer than the best so far are sectioned on one compressed
        list, keeping the feasible end.  Returns the (unwrapped) crank angles.
        """
        k, m = X.shape[0], self.n_positions
        smp = res.samples
        M, h, grid = smp.inputs.size, smp.step, smp.inputs
        stance = self._crank_classes.astype(bool)
        f_any = smp.penalty[0] == 0.0
        f_stance = smp.penalty[1] == 0.0
        ex, ey = smp.x, smp.y
        T, best, Tr = res.unwrapped, res.score, res.edge

        def take(A: NDArray, jj: NDArray) -> NDArray:
            return np.take_along_axis(A, jj[..., None], axis=2)[..., 0]

        groups = []
        for shift in (1, -1):  # the infeasible neighbour is sample j − shift
            cands = []
            for fz in (f_any, f_stance):
                E = fz & ~np.roll(fz, shift, axis=1)
                ne = int(E.sum(axis=1).max(initial=0))
                if ne == 0:
                    cands.append((np.full((k, m), np.inf), np.zeros((k, m), dtype=int)))
                    continue
                idx = np.argsort(~E, axis=1, kind="stable")[:, :ne]  # (k, ne)
                valid = np.take_along_axis(E, idx, axis=1)

                def d2(jj: NDArray) -> NDArray:
                    x_ = np.take_along_axis(ex, jj, axis=1)[:, None, :] - tx[:, :, None]
                    y_ = np.take_along_axis(ey, jj, axis=1)[:, None, :] - ty[:, :, None]
                    out = x_ * x_ + y_ * y_
                    return np.where(np.isfinite(out), out, np.inf)  # (k, m, ne)

                d0, dn, do = d2(idx), d2((idx - shift) % M), d2((idx + shift) % M)
                # a neighbour that does not assemble: falling towards it from the other
                # side (extrapolated linearly to estimate the distance at the edge)
                fin = np.isfinite(dn)
                falls = np.where(fin, dn < d0, do > d0)
                est = np.where(fin, np.minimum(dn, d0), 2.0 * d0 - do)
                Vb = np.where(valid[:, None, :] & falls, est, np.inf)
                c = np.argmin(Vb, axis=2)
                cands.append((take(Vb, c), np.take_along_axis(idx, c, axis=1)))
            Ve = np.where(stance, cands[1][0], cands[0][0])
            g0 = grid[np.where(stance, cands[1][1], cands[0][1])]
            groups.append((Ve < best, g0, g0 - shift * h))
        groups.append((np.isfinite(Tr) & (best < _INFEASIBLE), T, Tr))
        sel = [np.nonzero(use) for use, _, _ in groups]
        sizes = [r.size for r, _ in sel]
        if not sum(sizes):
            return T
        rows = np.concatenate([r for r, _ in sel])
        pts = np.concatenate([q for _, q in sel])
        lo = np.concatenate([g[1][r, q] for g, (r, q) in zip(groups, sel, strict=True)])
        hi = np.concatenate([g[2][r, q] for g, (r, q) in zip(groups, sel, strict=True)])
        bound = self.leg.bind(X[rows, :16])
        tgt = (tx[rows, pts, None], ty[rows, pts, None])
        cls = self._crank_classes[pts, None]

        def score(P: NDArray) -> NDArray:
            return scores_at(bound, "E", tgt, P, self.crank_penalty, cls, _INFEASIBLE)[0]

        frac = np.arange(1, _EDGE_SECTIONS_POINTS + 1) / (_EDGE_SECTIONS_POINTS + 1.0)
        for _ in range(_EDGE_SECTIONS):
            Pc = lo[:, None] + (hi - lo)[:, None] * frac  # (n_c, points)
            okc = score(Pc) < _INFEASIBLE
            first = np.where(okc.all(axis=1), okc.shape[1], np.argmin(okc, axis=1))
            lo_new = np.where(first > 0, np.take_along_axis(
                Pc, np.maximum(first - 1, 0)[:, None], axis=1)[:, 0], lo)
            hi = np.where(first < okc.shape[1], np.take_along_axis(
                Pc, np.minimum(first, okc.shape[1] - 1)[:, None], axis=1)[:, 0], hi)
            lo = lo_new
        s_lo = score(lo[:, None])[:, 0]
        start = 0
        for n_g in sizes:
            r, q = rows[start : start + n_g], pts[start : start + n_g]
            s_full = np.full((k, m), np.inf)
            s_full[r, q] = s_lo[start : start + n_g]
            t_full = T.copy()
            t_full[r, q] = lo[start : start + n_g]
            T, best = _accept(T, best, t_full, s_full)
            start += n_g
        return T

    # ----------------------------------------------------------------- reports
    def split(self, x: ArrayLike) -> dict[str, Any]:
        """A design vector split into ``lengths`` (14,), ``theta1``, ``theta5``,
        ``x_ini`` and ``theta2`` (n,)."""
        x = self.full_design(np.asarray(x, dtype=float).reshape(-1))
        return {
            "lengths": x[:14],
            "theta1": float(x[14]),
            "theta5": float(x[15]),
            "x_ini": float(x[16]),
            "theta2": x[17:],
        }

    def pose(self, x: ArrayLike, theta2: ArrayLike | None = None) -> EightBarPose:
        """Full :class:`~mechsynth.kinematics.legs.EightBarPose` of one design.

        ``theta2`` defaults to the design's own crank angles.
        """
        p = self.split(x)
        t2 = p["theta2"] if theta2 is None else np.asarray(theta2, dtype=float)
        return eightbar_pose(p["lengths"], p["theta1"], p["theta5"], t2, self.branch_signs)

    def motion(self, x: ArrayLike, theta2: ArrayLike | None = None) -> LegMotion:
        """The leg's :class:`~mechsynth.kinematics.legs.LegMotion` of one design, (1, p).

        ``theta2`` defaults to the design's own crank angles.
        """
        xf = self.full_design(np.asarray(x, dtype=float).reshape(-1))
        t2 = xf[17:] if theta2 is None else np.asarray(theta2, dtype=float).reshape(-1)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return self.leg(xf[None, :16], t2)

    def metrics(self, X: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Tracking metrics of a population (Table 5): J [m²], mean, sample std
        (ddof = 1) and max of the distances |E_k − Ē_k| [m]; NaN where a position
        does not assemble.  Also ``n_unassembled`` (positions where the foot is
        undefined) and ``J_assembled`` (J over the assembled positions only)."""
        X = self.full_design(np.atleast_2d(np.asarray(X, dtype=float)))
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            lm = self.leg(X[:, :16], X[:, 17:])
            d = np.abs(lm.point("E") - self.targets(X[:, 16]))
            ok = np.isfinite(d)
            d0 = np.where(ok, d, 0.0)
            return {
                "J": (d * d).sum(axis=1),
                "d_mean": d.mean(axis=1),
                "d_std": d.std(axis=1, ddof=1),
                "d_max": d.max(axis=1),
                "n_unassembled": (~ok).sum(axis=1).astype(float),
                "J_assembled": (d0 * d0).sum(axis=1),
            }

    #: units of :meth:`metrics`
    metric_units: ClassVar[dict[str, str]] = {
        "J": "m^2", "d_mean": "m", "d_std": "m", "d_max": "m", "n_unassembled": "",
        "J_assembled": "m^2"}

    def within_bounds(self, x: ArrayLike) -> tuple[bool, list[str]]:
        """Whether ``x`` lies within the bounds (eq. 61), and the variables outside."""
        x = np.asarray(x, dtype=float).reshape(-1)
        bad = [v for v, xi, lo, hi in zip(self.variables, x, self.lower, self.upper, strict=True)
               if not (lo <= xi <= hi)]
        return not bad, bad

    def violations(self, x: ArrayLike) -> dict[str, Any]:
        """Constraint status of one design: status, violated constraints, largest per unit."""
        return self._violations(self.evaluate(np.asarray(x, dtype=float)[None, :]))

    def _violations(self, ev: Any) -> dict[str, Any]:
        viol = ev.violation[0]
        status = "imaginary" if ev.is_imaginary[0] else ("feasible" if ev.feasible[0] else
                                                         "infeasible")
        rows = []
        largest: dict[str, dict[str, Any]] = {}
        for c, gv, vv in zip(self.constraints, ev.g[0], viol, strict=True):
            if vv > 0.0:
                val = float(gv) if np.isfinite(gv) else None
                rows.append({"name": c.name, "kind": c.kind, "value": val, "unit": c.unit})
                cur = largest.setdefault(c.unit, {"name": c.name, "value": val, "n_nan": 0})
                if val is None:
                    cur["n_nan"] += 1
                elif cur["value"] is None or val > cur["value"]:
                    cur["name"], cur["value"] = c.name, val
        rows.sort(key=lambda r: -np.inf if r["value"] is None else -r["value"])
        return {
            "status": status,
            "objective_finite": bool(np.isfinite(ev.f[0])),
            "n_violated": int(ev.n_violated[0]),
            "violated": rows,
            "largest_violation": largest,
        }

    def report(self, x: ArrayLike) -> DesignReport:
        """The typed report of one design.

        Metrics (``objective``: evaluate's f; headline J [m²], the same where the leg
        assembles at every position), the 20 targets paired with the foot points by
        index (a position that does not assemble: ``generated = None``), the foot
        path over a crank turn (1° steps, split where it does not assemble), the leg
        drawn at a stance and a swing position, every constraint, and as
        ``details``: status, largest violation per unit, bounds, the design, the
        per-position table (crank angle, target, foot, distance, μ5), the stance
        set, the branch signs, the crank form and the paper's full 37-vector
        (``full_design``: with ``cranks="solved"`` the solved θ2^k).
        """
        x = np.asarray(x, dtype=float).reshape(-1)
        if not np.isfinite(x).all():
            bad = [v for v, xi in zip(self.variables, x, strict=True) if not np.isfinite(xi)]
            raise DesignError(f"{self.name}: a reported design must be finite; not finite: "
                              f"{', '.join(bad)}")
        xf = self.full_design(x)
        ev = self.evaluate(x[None, :])
        lm = self.motion(x)
        p = self.split(x)
        met = {"objective": _num(ev.f[0]),
               **{k: _num(v[0]) for k, v in self.metrics(x).items()}}
        tgt = self.targets(p["x_ini"])
        E = lm.point("E")[0]
        ok = np.isfinite(E)
        points = [PointPair.make(k + 1, tgt[k], E[k] if ok[k] else None)
                  for k in range(self.n_positions)]
        # Full crank turn, 1° steps (closed: 0° … 360°), split where it does not assemble.
        t_full = np.deg2rad(np.arange(0.0, 361.0, 1.0))
        E_full = self.motion(x, t_full).point("E")[0]
        pieces = [E_full[a:b] for a, b in _finite_runs(E_full)]
        if len(pieces) > 1 and np.isfinite(E_full[0]) and np.isfinite(E_full[-1]):
            # 360° is 0°: the piece ending at 360° continues into the one starting at 0°.
            pieces = [np.concatenate([pieces[-1], pieces[0][1:]]), *pieces[1:-1]]
        curves = {}
        for i, piece in enumerate(pieces):
            name = "foot_path" if len(pieces) == 1 else f"foot_path_{i + 1}"
            curves[name] = [(float(z.real), float(z.imag)) for z in piece]
        poses = {}
        at = {}
        k_stance = max(1, (self.n_stance - 1) // 2)
        k_swing = self.n_stance - 1 + (self.n_swing + 1) // 2
        for pname, k in (("stance", k_stance), ("swing", k_swing)):
            poses[pname] = Pose(
                joints=self._joints(lm, k - 1), links=dict(self.leg.links),
                ground=self.leg.ground, tracked=self.leg.tracked,
                input=float(p["theta2"][k - 1]), label=f"{pname} (θ2^{k})")
            at[pname] = {"k": k, "theta2": float(p["theta2"][k - 1])}
        inb, outside = self.within_bounds(x)
        status = self._violations(ev)
        t12, t11 = lm.theta12_theta11()
        mu5 = (t12 - t11 + TWO_PI)[0]
        notes = []
        if not inb:
            notes.append("outside the bounds: " + ", ".join(outside))
        details = {
            "status": status["status"],
            "n_violated": status["n_violated"],
            "largest_violation": status["largest_violation"],
            "violated": status["violated"],
            "within_bounds": inb,
            "out_of_bounds": outside,
            "design": self.design_dict(x),
            "pose_positions": at,
            "foot_positions": [
                {
                    "k": k + 1,
                    "theta2": float(p["theta2"][k]),
                    "target": [float(tgt[k].real), float(tgt[k].imag)],
                    "foot": [float(E[k].real), float(E[k].imag)] if ok[k] else None,
                    "distance": _num(abs(E[k] - tgt[k])),
                    "mu5": _num(mu5[k]),
                }
                for k in range(self.n_positions)
            ],
            "stance_k": list(self.stance_k),
            "branch_signs": self.branch_signs.as_dict(),
            "cranks": self.cranks,
            # the paper's 37 variables (with cranks="solved": θ2^k as solved)
            "full_design": {k: float(v) for k, v in zip(self.full_variables, xf, strict=True)},
        }
        return DesignReport(
            metrics=met, headline="J", metric_units={"objective": "m^2", **self.metric_units},
            points=points,
            curves=curves, poses=poses,
            constraints=constraint_rows(self.constraints, ev.g[0]), notes=notes,
            details=details)

    @staticmethod
    def _joints(lm: LegMotion, i: int, row: int = 0) -> dict[str, tuple[float, float]]:
        """The placed joints of position ``i`` (those that assemble)."""
        out = {}
        for nm in LEG_JOINTS:
            a, b = float(lm.x[nm][row, i]), float(lm.y[nm][row, i])
            if math.isfinite(a) and math.isfinite(b):
                out[nm] = (a, b)
        return out

    def _drawing(self, joints: Mapping[str, Any]) -> tuple[list[list[str]], list[list[str]]]:
        """Bars and plates among the placed ``joints``: the frame and the crank shaft as
        bars from their first joint, the other links as bars (two joints) or plates."""
        bars, plates = [], []
        for name, members in self.leg.links.items():
            if name in _STAR_LINKS or len(members) == 2:
                bars += [[members[0], j] for j in members[1:]]
            else:
                plates.append(list(members))
        return ([b for b in bars if all(j in joints for j in b)],
                [t for t in plates if all(j in joints for j in t)])

    def cycle(self, x: ArrayLike, n_frames: int = 120) -> dict[str, Any]:
        """One design over a full crank turn, frame by frame (JSON-able, for animation).

        The turn starts at θ2^n (the paper's first stance point, ``x_ini``) and
        runs in the direction in which the design's crank angles θ2^n, θ2^1 …
        θ2^(n−1) travel least, so the foot passes the targets in order.  All
        frames come from one vectorised evaluation of the leg (with
        ``cranks="solved"`` the crank angles are solved first, as in
        :meth:`full_design`); each frame is drawn like the ``poses`` of
        :meth:`report`.

        Parameters
        ----------
        x : array_like
            One design vector (:attr:`variables`: 37 entries, or 17 with
            ``cranks="solved"``).
        n_frames : int
            Crank positions, evenly spaced over one turn; the end of the turn
            (equal to its start) is not repeated, so the frames loop seamlessly.

        Returns
        -------
        dict
            ``angles``: the crank angles θ2 of the frames (rad, in [0, 2π));
            ``frames``: per angle ``joints`` (``{name: [x, y]}``; joints that do
            not assemble at that angle are left out), ``links`` (bars: pairs of
            joints) and ``ternary`` (plates: the ternary links), among the joints
            present, and ``point``: the foot E, or None where it does not
            assemble; ``unit``: :attr:`length_unit`.

        Raises
        ------
        ValueError
            If ``n_frames`` is not an integer >= 1 or ``x`` has the wrong size
            (:class:`~mechsynth.problems.base.DesignError`).
        """
        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames < 1
        ):
            raise ValueError(f"biped: n_frames must be an integer >= 1, got {n_frames!r}")
        x = np.asarray(x, dtype=float).reshape(-1)
        th = self.full_design(x)[17:]
        order = np.concatenate([th[-1:], th[:-1], th[-1:]])  # θ2^n, θ2^1 … θ2^(n−1), θ2^n
        d = np.diff(order)
        direction = 1.0 if np.mod(d, TWO_PI).sum() <= np.mod(-d, TWO_PI).sum() else -1.0
        angles = np.mod(th[-1] + direction * TWO_PI * np.arange(int(n_frames)) / n_frames, TWO_PI)
        lm = self.motion(x, angles)
        frames = []
        for i in range(angles.size):
            joints = {k: [a, b] for k, (a, b) in self._joints(lm, i).items()}
            bars, plates = self._drawing(joints)
            frames.append({"joints": joints, "links": bars, "ternary": plates,
                           "point": joints.get("E")})
        return {
            "angles": [float(a) for a in angles],
            "frames": frames,
            "unit": self.length_unit,
        }


def _getter(attr: str) -> Callable[[_Context], NDArray[np.float64]]:
    return lambda c: getattr(c, attr)


def _floor_getter(floor: float, attr: str) -> Callable[[_Context], NDArray[np.float64]]:
    return lambda c: floor - getattr(c, attr)


def _accept(
    T: NDArray[np.float64], best: NDArray[np.float64], T_new: NDArray[np.float64],
    s_new: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Keep ``T_new`` where its score is strictly lower."""
    better = s_new < best
    return np.where(better, T_new, T), np.where(better, s_new, best)


# --------------------------------------------------------------- validation
def _finite(name: str, v: Any) -> float:
    return finite_setting("biped", name, v)


def _positive(name: str, v: Any) -> float:
    return finite_setting("biped", name, v, positive=True)


def _count(name: str, v: Any, lo: int) -> int:
    if isinstance(v, bool | np.bool_) or not isinstance(v, int | np.integer) or int(v) < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
    return int(v)


def _num(v: Any) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _finite_runs(z: NDArray[np.complex128]) -> list[tuple[int, int]]:
    """Half-open index ranges of consecutive finite samples."""
    ok = np.isfinite(z)
    runs = []
    i = 0
    while i < ok.size:
        if ok[i]:
            j = i
            while j < ok.size and ok[j]:
                j += 1
            if j - i >= 2:
                runs.append((i, j))
            i = j
        else:
            i += 1
    return runs


# ------------------------------------------------------------ published data
def table6_design(case: int, l8_as_printed: bool = False) -> NDArray[np.float64]:
    """Table 6 design vector p (eq. 33) of a study case (2–10), 37 entries.

    ``l8_as_printed=True`` gives case 7 with the printed (misprinted) l8 = 0.1697.
    """
    if case not in TABLE6:
        raise KeyError(f"Table 6 has cases {sorted(TABLE6)}, not {case!r}")
    d = TABLE6[case]
    lengths = list(d["lengths"])
    if l8_as_printed:
        if case != 7:
            raise ValueError("only case 7 has a known l8 misprint")
        lengths[7] = TABLE6_CASE7_L8_AS_PRINTED
    return np.array([*lengths, d["theta1"], d["theta5"], d["x_ini"], *d["theta2"]], dtype=float)


_CASE3_NOTE = (
    "Case 3 run 1 does not reproduce (spec): its printed crank-angle block is wrong; "
    "Table 5's own d̄ and σ_d for it imply J = 20·d̄² + 19·σ_d² ≈ 2.571e-4, not the "
    "published 2.0365e-4, and re-optimising only its 20 crank angles gives J ≈ 2.08e-4."
)
_CASE7_NOTE = (
    "Table 6 prints l8 = 0.1697 for case 7 run 2; this is a known misprint (spec): as "
    "printed the five-bar cannot assemble at several positions. Evaluated with 0.1997."
)
_ROUNDING_NOTE = (
    "Table 6 values are rounded to 4–5 digits; constraints active at the optimum (μ at "
    "π/4 or 3π/4, P11y at −0.25, lengths at 0.2) can be violated by the rounding alone "
    "(spec: up to ~1.5e-3 rad)."
)


def verify_published(problem: BipedProblem | None = None) -> dict[str, Any]:
    """Re-evaluate every Table 6 design against Tables 4/5 (JSON-able report).

    Parameters
    ----------
    problem : BipedProblem, optional
        Defaults to ``BipedProblem()`` (the paper's settings).  Its trajectory
        must have 13 + 7 points.

    Returns
    -------
    dict
        ``cases``: one entry per evaluated design (cases 2–10, case 7 also as
        printed) with published and recomputed J, d̄, σ_d, relative errors,
        ``reproduced`` (|ΔJ|/J <= 2 %), constraint status (feasible /
        infeasible / imaginary), violated constraints and the largest violation
        per unit, bounds, and notes; ``summary``; ``notes``.
    """
    problem = BipedProblem() if problem is None else problem
    if problem.cranks == "solved":  # the published designs are 37-vectors
        problem = BipedProblem(**{**problem.settings(), "cranks": "variables"})
    if problem.n_positions != 20 or problem.n_stance != 13:
        raise ValueError(
            "verify_published needs the paper's trajectory (n_stance = 13, n_swing = 7), got "
            f"n_stance = {problem.n_stance}, n_swing = {problem.n_swing}"
        )
    entries: list[dict[str, Any]] = []
    plan: list[tuple[int, bool]] = [(c, False) for c in sorted(TABLE6)]
    plan.insert(plan.index((7, False)) + 1, (7, True))
    for case, as_printed in plan:
        run = TABLE6[case]["run"]
        x = table6_design(case, l8_as_printed=as_printed)
        met = problem.metrics(x)
        J_pub, d_pub, s_pub = TABLE5[case][run]
        rec = {"J": _num(met["J"][0]), "d_mean": _num(met["d_mean"][0]),
               "d_std": _num(met["d_std"][0]), "d_max": _num(met["d_max"][0]),
               "n_unassembled": int(met["n_unassembled"][0]),
               "J_assembled_positions_only": _num(met["J_assembled"][0])}
        pub = {"J": J_pub, "d_mean": d_pub, "d_std": s_pub,
               "J_table4": TABLE4_J_BEST[case][run - 1]}

        def rel(a: float | None, b: float) -> float | None:
            return None if a is None else (a - b) / b

        err = {"J": rel(rec["J"], J_pub), "d_mean": rel(rec["d_mean"], d_pub),
               "d_std": rel(rec["d_std"], s_pub)}
        reproduced = err["J"] is not None and abs(err["J"]) <= 0.02
        inb, outside = problem.within_bounds(x)
        status = problem.violations(x)
        notes = []
        if case == 3:
            notes.append(_CASE3_NOTE)
        if case == 7:
            notes.append(_CASE7_NOTE if not as_printed else
                         "As printed (l8 = 0.1697): known misprint, kept for the record.")
        if status["status"] == "infeasible" and reproduced:
            notes.append(_ROUNDING_NOTE)
        entries.append(
            {
                "case": case,
                "run": run,
                "label": f"case {case} run {run}" + (" (l8 as printed)" if as_printed else ""),
                "known_misprint": as_printed,
                "published": pub,
                "table5_implied_J": 20.0 * d_pub**2 + 19.0 * s_pub**2,
                "recomputed": rec,
                "rel_error": err,
                "reproduced": reproduced,
                "expected_to_reproduce": case != 3 and not as_printed,
                "status": status["status"],
                "n_violated": status["n_violated"],
                "largest_violation": status["largest_violation"],
                "violated": status["violated"],
                "within_bounds": inb,
                "out_of_bounds": outside,
                "notes": notes,
            }
        )
    main = [e for e in entries if e["expected_to_reproduce"]]
    return {
        "problem": problem.settings(),
        "criterion": "reproduced: |J_recomputed − J_published| / J_published <= 2 %",
        "cases": entries,
        "summary": {
            "reproduced": [e["label"] for e in entries if e["reproduced"]],
            "not_reproduced": [e["label"] for e in entries if not e["reproduced"]],
            "all_expected_reproduced": all(e["reproduced"] for e in main),
            "max_abs_rel_error_J": max(abs(e["rel_error"]["J"]) for e in main),
        },
        "notes": [_CASE3_NOTE, _CASE7_NOTE, _ROUNDING_NOTE],
    }
