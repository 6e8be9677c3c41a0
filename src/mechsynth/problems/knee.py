"""Seed 000: a Watt I six-bar knee whose lower-coupler ICR passes six polode points.

Design vector (eq. v, Table 2; 19 variables)::

    r1 … r10, x0, y0, theta1, theta2_1 … theta2_6

lengths in mm within ``[0, length_max]``, the crank pivot ``(x0, y0)`` within
``[-pivot_box, pivot_box]²`` mm, angles in rad within ``[0, 2π]``.  The
kinematics and circuit conventions are those of :mod:`mechsynth.kinematics.watt1`.

Objective (eq. 18 summed, the numerator of eq. 19)::

    f = Σ_i |ICR(θ2^i) − P_d^i|²        (mm²)

with P_d the six points of Table 1 and the ICR the intersection of lines AB and
DC (eqs. 15–17).  A design whose ICR is not finite at a precision point has
``f = +inf``.  The paper's eq. 19, ``(1/6)·sqrt(f/n_i)``, is reported by
:meth:`KneeProblem.describe` as ``seed_error``; it is a monotone transform of f
that only rescales it by the population size.

Constraints (``g <= 0`` feasible, one named column each; units in the
descriptions; nothing normalised):

* eq. 2, Grashof order ``r2 < r3 < r4 < r1``: ``r2 − r3 + m``, ``r3 − r4 + m``,
  ``r4 − r1 + m`` with the margin ``m = grashof_margin`` (default 0: the strict
  inequalities of the paper are met up to equality);
* eq. 3, Grashof sum ``r1 + r2 − r3 − r4 + m``;
* eqs. 4–5: the ternary triangles BCE and CDF must exist.  The printed
  "angle sum = π ± tol" holds identically whenever the law-of-cosines angles
  exist; what can fail is the triangle inequality, so its margin (longest side
  minus the two others, mm) is the column (imaginary);
* eq. 6, transmission angle at θ2 = θ1 (``BD = |r1 − r2|``) within
  ``[π/4, 3π/4]``: ``π/4 − μ`` and ``μ − 3π/4`` (rad).  ``transmission="both"``
  adds the other extreme of the crank turn (``BD = r1 + r2``);
  ``"off"`` drops them;
* eqs. 7–8, valid assembly at every precision point: ``−radicand`` (mm⁴) of the
  lower loop (eqs. 7 and 8 have the same radicand, 16 × squared area of triangle
  BCD; the smaller of the two computed values is used) and of the upper loop
  CEFG (section 3.3.2; 16 × squared area of triangle EFG) (imaginary);
* eqs. 9–12, flexion: ``|wrap(θ6^1 − 0°)| − tol`` and ``|wrap(θ6^6 − 65°)| − tol``
  (rad, tol = 1e-4 rad: the paper gives no unit for its tolerance; radians is
  the consistent reading since every angle in its code is in rad).

  **Reading of θ6.**  Section 3.5.5 calls θ6 "the inclination of the thigh
  relative to the leg, which has the direction of the Y axis".  Here θ6 is
  ``angle(G − E)``, measured from +x, exactly as R6 = R5 + r6·e^{jθ6} of
  section 3.6 defines it.  The published design supports this reading: at its
  own inactive-joint crank angles (A, B, E collinear, eqs. 13–14) it has
  θ6 = 0.71° and 65.39° measured from +x, i.e. it nearly meets eqs. 9–10 —
  measured from the y axis (θ6 − 90°) the same positions read −89.3° and −24.6°.
  (See :func:`verify_published`, which computes these figures.)
* eqs. 13–14, inactive joints at points 1 and 6.  As printed (θ9 = θ2) they
  cannot both hold on a crank-rocker: θ3 − θ2 is monotone over a crank turn
  (the coupler turns once relative to the crank), so θ9 = θ2 (mod 2π) happens at
  one crank angle only.  ``inactive_joints="collinear"`` (default) reads them as
  A, B, E collinear, θ9 ≡ θ2 (mod π): ``|sin(θ9 − θ2)| − tol`` (dimensionless,
  ``|sin x| ≈ |x|`` rad, tol = 1e-4); ``"literal"`` uses
  ``|wrap(θ9 − θ2)| − tol`` (rad), met at both points only when θ2^1 = θ2^6;
  ``"off"`` drops them;
* ordered stroke (not in the paper; ``ordered_stroke=True`` by default): the six
  crank angles are one flexion stroke, run in one direction within one crank
  turn.  :func:`stroke_increments` reads the increments ``θ2^{i+1} − θ2^i`` for
  each direction ``s``: a step back of up to ``w = π/2`` counts as backward,
  any other step as forward (so a single forward step may exceed half a turn),
  and takes the direction that needs the smaller correction.  Then

  - ``stroke_one_direction`` = total backward travel ``Σ max(−s·δ_i, 0)`` (rad),
    zero exactly when every increment has the stroke's sign; a small step back
    gives a small value (continuous up to a step back of ``w``);
  - ``stroke_within_turn = Σ|δ_i| − 2π`` (rad): the stroke does not lap the
    crank turn.

  (A first reading of every increment "the short way round", in [−π, π),
  was dropped: on Table 1 optimisers push a step against ±π, where that reading
  flips the step's direction, so it silently forbade strokes with one step of
  more than half a turn.)

* assembly along the stroke (not in the paper; ``upper_along_stroke=True`` by
  default): at ``stroke_samples`` (K) crank angles evenly spaced inside each of
  the five increments (as read by :func:`stroke_increments`), ``−min radicand``
  (mm⁴) of the lower and of the upper loop.  Together with the per-point
  radicands this keeps both loops assembled, on their fixed circuits, over the
  whole stroke (a branch change would need a zero radicand) (imaginary).

``formulation="paper"`` switches the two additions off (ordered stroke and
assembly along the stroke), i.e. the paper's formulation with the corrected
readings above; explicit keyword settings override the preset.

``formulation="fourbar"`` keeps the lower four-bar ABCD alone (the mechanism
whose ICR is the objective).  Its design vector has 13 variables::

    r1 … r4, x0, y0, theta1, theta2_1 … theta2_6

(r5 … r10 are not in it: nothing of this formulation depends on them), and its
constraints are the Grashof order and sum (eqs. 2–3), the lower loop's
assembly at the six precision points (eqs. 7–8) and, by default, the ordered
stroke.  Everything that involves the upper loop or the ternary links is
dropped: the triangles (eqs. 4–5), the upper radicands, the flexion (eqs.
9–12), the inactive joints (eqs. 13–14, they involve E) and the assembly along
the stroke (a Grashof crank-rocker, which the Grashof constraints enforce,
assembles over the whole crank turn anyway).  Eq. 6 (transmission, a property
of r1 … r4 alone) is off by default and may be switched on with
``transmission``.  The objective is unchanged.

Circuits: ``sigma = +1`` (C left of B → D) and ``tau = +1`` (G left of E → F)
by default.  They are the circuits on which the published design works: on
sigma = +1 its whole six-bar assembles over the full crank turn and its
inactive-joint crank angles give θ6 ≈ 0° and 65°; on sigma = −1 its six-bar
assembles over less than half the turn.  Short L-SHADE probes (1.5e6
evaluations, every constraint) also did best on sigma = tau = +1 (RMS 43 mm,
against 64 mm for sigma = −1 and over 100 mm for tau = −1).  A Grashof
crank-rocker never changes lower circuit, so one fixed circuit per design
loses nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.fourbar import fourbar_pose, icr, transmission_angle
from ..kinematics.loops import (
    circle_intersection,
    line_intersection,
    triangle_margin,
    wrap_angle,
)
from ..kinematics.watt1 import (
    Watt1Links,
    Watt1Pose,
    assembly_ranges,
    ternary_factors,
    watt1_assembly,
    watt1_cycle,
    watt1_pose,
)
from .base import Constraint, Problem, finite_setting
from .knee_data import TABLE1_TARGETS, TABLE4_DESIGN, TABLE4_NOTES, TABLE4_PRINTED, TABLE5_POINTS

__all__ = [
    "FORMULATIONS",
    "FOURBAR_VARIABLES",
    "STROKE_BACKSTEP",
    "KneeProblem",
    "seed_error",
    "stroke_increments",
    "verify_published",
]

TWO_PI = 2.0 * math.pi
LENGTHS = ("r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10")
N_POINTS = 6
VARIABLES = (*LENGTHS, "x0", "y0", "theta1", *(f"theta2_{i}" for i in range(1, N_POINTS + 1)))

#: presets of the two additions to the paper's formulation.
FORMULATIONS: dict[str, dict[str, bool]] = {
    "default": {"ordered_stroke": True, "upper_along_stroke": True},
    "paper": {"ordered_stroke": False, "upper_along_stroke": False},
    "fourbar": {"ordered_stroke": True, "upper_along_stroke": False},
}
#: design vector of ``formulation="fourbar"``: the lower four-bar and the crank angles.
FOURBAR_VARIABLES = (
    "r1", "r2", "r3", "r4", "x0", "y0", "theta1",
    *(f"theta2_{i}" for i in range(1, N_POINTS + 1)),
)
INACTIVE_MODES = ("collinear", "literal", "off")
TRANSMISSION_MODES = ("eq6", "both", "off")


def seed_error(sum_sq: ArrayLike, n_individuals: int = 1000, n_points: int = N_POINTS) -> Any:
    """Seed 000 eq. 19: ``(1/N)·sqrt(Σ F_i / n_i)`` from the sum of squared distances."""
    return np.sqrt(np.asarray(sum_sq, dtype=float) / n_individuals) / n_points


#: backward crank step (rad) up to which an increment is read as a step back in
#: the stroke's direction; larger ones are read as forward steps (< 2π − this).
STROKE_BACKSTEP = 0.5 * math.pi


def stroke_increments(theta2: ArrayLike, axis: int = -1) -> tuple[Any, Any, Any, Any]:
    """Read six crank angles as one stroke: increments, direction, violations.

    For each direction ``s = ±1`` the increments ``θ2^{i+1} − θ2^i`` are wrapped
    into ``s·[−w, 2π − w)`` with ``w =`` :data:`STROKE_BACKSTEP` (a step back of
    up to ``w`` counts as backward, anything else as forward).  With
    ``V_s = Σ max(−s·δ_i, 0)`` (backward travel) and ``S_s = Σ |δ_i|`` (total
    travel), the direction with the smaller ``V_s + max(S_s − 2π, 0)`` is taken
    (+1 on ties).

    Returns
    -------
    delta : ndarray
        Increments in the chosen direction's reading (rad).
    direction : ndarray of int
        +1 (counter-clockwise) or −1.
    backward : ndarray
        ``V_s`` (rad): zero when every increment has the stroke's sign.
    sweep : ndarray
        ``S_s`` (rad): below 2π when the stroke stays within one crank turn.

    Both violations are continuous in the angles except where a step back
    reaches ``w`` (it is then re-read as a long step forward); the smallest
    violation is continuous up to that point.
    """
    d = np.diff(np.asarray(theta2, dtype=float), axis=axis)
    w = STROKE_BACKSTEP
    dp = np.mod(d + w, TWO_PI) - w
    dm = w - np.mod(w - d, TWO_PI)
    vp = np.maximum(-dp, 0.0).sum(axis=axis)
    vm = np.maximum(dm, 0.0).sum(axis=axis)
    sp = np.abs(dp).sum(axis=axis)
    sm = np.abs(dm).sum(axis=axis)
    plus = vp + np.maximum(sp - TWO_PI, 0.0) <= vm + np.maximum(sm - TWO_PI, 0.0)
    delta = np.where(np.expand_dims(plus, axis), dp, dm)
    return (
        delta,
        np.where(plus, 1, -1),
        np.where(plus, vp, vm),
        np.where(plus, sp, sm),
    )


def _as_targets(targets: Any) -> NDArray[np.complex128]:
    try:
        arr = np.asarray(targets)
        if np.iscomplexobj(arr):
            z = arr.astype(complex).reshape(-1)
        else:
            a = arr.astype(float)
            if a.shape != (N_POINTS, 2) or not np.all(np.isfinite(a)):
                raise ValueError
            z = a[:, 0] + 1j * a[:, 1]
    except (TypeError, ValueError):
        raise ValueError(
            "knee: setting 'targets' must be six points [[x, y], ...] in mm "
            f"(or six complex numbers), got {targets!r}"
        ) from None
    if z.shape != (N_POINTS,) or not np.all(np.isfinite(z)):
        raise ValueError(
            f"knee: setting 'targets' must be six finite points in mm, got {targets!r}"
        )
    return z


def _positive(name: str, value: Any) -> float:
    return finite_setting("knee", name, value, positive=True)


def _circuit(name: str, value: Any) -> int:
    if isinstance(value, bool) or value not in (1, -1):
        raise ValueError(f"knee: setting '{name}' must be +1 or -1, got {value!r}")
    return int(value)


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"knee: setting '{name}' must be true or false, got {value!r}")
    return bool(value)


class KneeProblem(Problem):
    """The seed 000 knee: Watt I six-bar, lower-coupler ICR through Table 1's polode points.

    Parameters
    ----------
    formulation : {"default", "paper", "fourbar"}
        Preset of ``ordered_stroke`` and ``upper_along_stroke`` (both True for
        "default", both False for "paper"); explicit values override it.
        "fourbar" is the lower four-bar alone (13 variables, see the module
        docstring): ordered stroke on by default, no upper loop.
    length_max : float
        Upper bound of every link length (Table 2: 60 mm).
    pivot_box : float
        ``x0, y0`` lie in ``[-pivot_box, pivot_box]`` (Table 2: 50 mm).
    sigma, tau : {+1, -1}
        Lower (C left of B → D) and upper (G left of E → F) circuits.
    inactive_joints : {"collinear", "literal", "off"}, optional
        Reading of eqs. 13–14 (see the module docstring); default "collinear"
        ("off", the only value allowed, for the four-bar).
    transmission : {"eq6", "both", "off"}, optional
        Eq. 6 at θ2 = θ1 only, also at BD = r1 + r2, or neither; default
        "eq6" ("off" for the four-bar).
    ordered_stroke : bool, optional
        θ2^1 … θ2^6 run in one direction within one crank turn.
    upper_along_stroke : bool, optional
        Both loops assembled at ``stroke_samples`` angles inside every increment
        (not available for the four-bar).
    stroke_samples : int
        K, the crank angles checked inside each of the five increments.
    n_individuals : int
        n_i of eq. 19 (only used by the reported ``seed_error``).
    targets : sequence of six [x, y] (mm), optional
        Override of Table 1.
    grashof_margin : float
        Margin ``m >= 0`` (mm) of eqs. 2–3 (``r2 − r3 + m <= 0`` …).
    flexion_deg : (float, float)
        θ6 at points 1 and 6 (eqs. 9–10: 0° and 65°).
    flexion_tol : float
        Tolerance of eqs. 11–12 (rad).
    inactive_tol : float
        Tolerance of eqs. 13–14 (|sin| for "collinear", rad for "literal").

    Raises
    ------
    ValueError
        On any invalid setting (the message names the setting and what is allowed).
    """

    periodic_angles = True  # every theta* enters only through cos/sin (tests)

    name: ClassVar[str] = "knee"
    length_unit = "mm"
    #: describe(): polode samples farther than this factor times the farthest
    #: target (from the origin) are dropped from the drawn curves.
    polode_clip_factor: ClassVar[float] = 5.0

    def __init__(
        self,
        *,
        formulation: str = "default",
        length_max: float = 60.0,
        pivot_box: float = 50.0,
        sigma: int = 1,
        tau: int = 1,
        inactive_joints: str | None = None,
        transmission: str | None = None,
        ordered_stroke: bool | None = None,
        upper_along_stroke: bool | None = None,
        stroke_samples: int = 8,
        n_individuals: int = 1000,
        targets: Sequence[Sequence[float]] | Sequence[complex] | None = None,
        grashof_margin: float = 0.0,
        flexion_deg: Sequence[float] = (0.0, 65.0),
        flexion_tol: float = 1e-4,
        inactive_tol: float = 1e-4,
    ) -> None:
        if formulation not in FORMULATIONS:
            raise ValueError(
                f"knee: setting 'formulation' must be one of {', '.join(FORMULATIONS)}, "
                f"got {formulation!r}"
            )
        preset = FORMULATIONS[formulation]
        self.formulation = formulation
        #: True for ``formulation="fourbar"``: the lower four-bar alone.
        self.fourbar = formulation == "fourbar"
        if inactive_joints is None:
            inactive_joints = "off" if self.fourbar else "collinear"
        if transmission is None:
            transmission = "off" if self.fourbar else "eq6"
        self.length_max = _positive("length_max", length_max)
        self.pivot_box = _positive("pivot_box", pivot_box)
        self.sigma = _circuit("sigma", sigma)
        self.tau = _circuit("tau", tau)
        if inactive_joints not in INACTIVE_MODES:
            raise ValueError(
                f"knee: setting 'inactive_joints' must be one of {', '.join(INACTIVE_MODES)}, "
                f"got {inactive_joints!r}"
            )
        if self.fourbar and inactive_joints != "off":
            raise ValueError(
                "knee: setting 'inactive_joints' must be 'off' for formulation 'fourbar' "
                f"(eqs. 13-14 involve the ternary link's joint E), got {inactive_joints!r}"
            )
        self.inactive_joints = inactive_joints
        if transmission not in TRANSMISSION_MODES:
            raise ValueError(
                f"knee: setting 'transmission' must be one of {', '.join(TRANSMISSION_MODES)}, "
                f"got {transmission!r}"
            )
        self.transmission = transmission
        self.ordered_stroke = _flag(
            "ordered_stroke", preset["ordered_stroke"] if ordered_stroke is None else ordered_stroke
        )
        self.upper_along_stroke = _flag(
            "upper_along_stroke",
            preset["upper_along_stroke"] if upper_along_stroke is None else upper_along_stroke,
        )
        if self.fourbar and self.upper_along_stroke:
            raise ValueError(
                "knee: setting 'upper_along_stroke' must be false for formulation 'fourbar' "
                "(it has no upper loop)"
            )
        if isinstance(stroke_samples, bool) or not isinstance(stroke_samples, int | np.integer):
            raise ValueError(
                f"knee: setting 'stroke_samples' must be an integer >= 1, got {stroke_samples!r}"
            )
        if stroke_samples < 1:
            raise ValueError(
                f"knee: setting 'stroke_samples' must be an integer >= 1, got {stroke_samples!r}"
            )
        self.stroke_samples = int(stroke_samples)
        if (
            isinstance(n_individuals, bool)
            or not isinstance(n_individuals, int | np.integer)
            or n_individuals < 1
        ):
            raise ValueError(
                f"knee: setting 'n_individuals' must be an integer >= 1, got {n_individuals!r}"
            )
        self.n_individuals = int(n_individuals)
        self.targets = _as_targets(list(TABLE1_TARGETS.values()) if targets is None else targets)
        if isinstance(grashof_margin, bool) or not isinstance(grashof_margin, int | float):
            raise ValueError(
                f"knee: setting 'grashof_margin' must be a number >= 0 (mm), got {grashof_margin!r}"
            )
        if not (math.isfinite(grashof_margin) and grashof_margin >= 0.0):
            raise ValueError(
                f"knee: setting 'grashof_margin' must be a number >= 0 (mm), got {grashof_margin!r}"
            )
        self.grashof_margin = float(grashof_margin)
        try:
            fl = tuple(float(v) for v in flexion_deg)
        except (TypeError, ValueError):
            fl = ()
        if len(fl) != 2 or not all(math.isfinite(v) for v in fl):
            raise ValueError(
                "knee: setting 'flexion_deg' must be two finite angles in degrees "
                f"(θ6 at points 1 and 6), got {flexion_deg!r}"
            )
        self.flexion_deg = fl
        self.flexion_tol = _positive("flexion_tol", flexion_tol)
        self.inactive_tol = _positive("inactive_tol", inactive_tol)

        n_len = 4 if self.fourbar else 10
        self.variables = FOURBAR_VARIABLES if self.fourbar else VARIABLES
        #: position of theta2_1 … theta2_6 in the design vector
        self._th2 = slice(n_len + 3, n_len + 3 + N_POINTS)
        lo = [0.0] * n_len + [-self.pivot_box, -self.pivot_box, 0.0] + [0.0] * N_POINTS
        hi = [self.length_max] * n_len + [self.pivot_box, self.pivot_box, TWO_PI] + [TWO_PI] * 6
        self.lower = np.array(lo)
        self.upper = np.array(hi)
        self.constraints = self._build_constraints()
        # e^{-j·target} of the two flexion constraints
        self._flex_rot = np.exp(-1j * np.radians(np.array(self.flexion_deg)))

    # ------------------------------------------------------------- settings
    def settings(self) -> dict[str, Any]:
        """The JSON-able settings (``KneeProblem(**settings())`` rebuilds the problem)."""
        return {
            "formulation": self.formulation,
            "length_max": self.length_max,
            "pivot_box": self.pivot_box,
            "sigma": self.sigma,
            "tau": self.tau,
            "inactive_joints": self.inactive_joints,
            "transmission": self.transmission,
            "ordered_stroke": self.ordered_stroke,
            "upper_along_stroke": self.upper_along_stroke,
            "stroke_samples": self.stroke_samples,
            "n_individuals": self.n_individuals,
            "targets": [[float(z.real), float(z.imag)] for z in self.targets],
            "grashof_margin": self.grashof_margin,
            "flexion_deg": list(self.flexion_deg),
            "flexion_tol": self.flexion_tol,
            "inactive_tol": self.inactive_tol,
        }

    def _build_constraints(self) -> tuple[Constraint, ...]:
        C = Constraint
        m = self.grashof_margin
        cs: list[Constraint] = [
            C(
                "grashof_order_1",
                "infeasible",
                "seed 000 eq. 2",
                f"r2 - r3 + {m:g} <= 0 (mm): crank shorter than coupler",
            ),
            C(
                "grashof_order_2",
                "infeasible",
                "seed 000 eq. 2",
                f"r3 - r4 + {m:g} <= 0 (mm): coupler shorter than rocker",
            ),
            C(
                "grashof_order_3",
                "infeasible",
                "seed 000 eq. 2",
                f"r4 - r1 + {m:g} <= 0 (mm): rocker shorter than ground",
            ),
            C(
                "grashof_sum",
                "infeasible",
                "seed 000 eq. 3",
                f"r1 + r2 - r3 - r4 + {m:g} <= 0 (mm): Grashof crank-rocker",
            ),
        ]
        if not self.fourbar:
            cs += [
                C(
                    "triangle_bce",
                    "imaginary",
                    "seed 000 eq. 4",
                    "ternary BCE (r3, r5, r9) exists: longest side minus the two others (mm)",
                ),
                C(
                    "triangle_cdf",
                    "imaginary",
                    "seed 000 eq. 5",
                    "ternary CDF (r4, r8, r10) exists: longest side minus the two others (mm)",
                ),
            ]
        if self.transmission != "off":
            cs += [
                C(
                    "transmission_min",
                    "infeasible",
                    "seed 000 eq. 6",
                    "pi/4 - mu (rad), mu at theta2 = theta1 (BD = |r1 - r2|)",
                ),
                C(
                    "transmission_max",
                    "infeasible",
                    "seed 000 eq. 6",
                    "mu - 3pi/4 (rad), mu at theta2 = theta1 (BD = |r1 - r2|)",
                ),
            ]
        if self.transmission == "both":
            cs += [
                C(
                    "transmission_opposite_min",
                    "infeasible",
                    "seed 000 eq. 6 (other extreme)",
                    "pi/4 - mu (rad), mu at theta2 = theta1 + pi (BD = r1 + r2)",
                ),
                C(
                    "transmission_opposite_max",
                    "infeasible",
                    "seed 000 eq. 6 (other extreme)",
                    "mu - 3pi/4 (rad), mu at theta2 = theta1 + pi (BD = r1 + r2)",
                ),
            ]
        cs += [
            C(
                f"assembly_lower[{i}]",
                "imaginary",
                "seed 000 eqs. 7-8",
                f"-radicand of the lower loop ABCD at precision point {i} (mm^4)",
            )
            for i in range(1, N_POINTS + 1)
        ]
        if self.fourbar:
            return tuple(cs + self._stroke_constraints())
        cs += [
            C(
                f"assembly_upper[{i}]",
                "imaginary",
                "seed 000 eqs. 7-8 (upper loop, sec. 3.3.2)",
                f"-radicand of the upper loop CEFG at precision point {i} (mm^4)",
            )
            for i in range(1, N_POINTS + 1)
        ]
        f1, f6 = self.flexion_deg
        tol = self.flexion_tol
        cs += [
            C(
                "flexion_extension",
                "infeasible",
                "seed 000 eqs. 9, 11",
                f"|theta6 - {f1:g} deg| - {tol:g} (rad) at point 1, theta6 = angle(G - E)",
            ),
            C(
                "flexion_max",
                "infeasible",
                "seed 000 eqs. 10, 12",
                f"|theta6 - {f6:g} deg| - {tol:g} (rad) at point 6, theta6 = angle(G - E)",
            ),
        ]
        itol = self.inactive_tol
        if self.inactive_joints == "collinear":
            cs += [
                C(
                    f"inactive_joint[{i}]",
                    "infeasible",
                    f"seed 000 eq. {eq} (collinear reading)",
                    f"|sin(theta9 - theta2)| - {itol:g} at point {i}: A, B, E collinear",
                )
                for i, eq in ((1, 13), (N_POINTS, 14))
            ]
        elif self.inactive_joints == "literal":
            cs += [
                C(
                    f"inactive_joint[{i}]",
                    "infeasible",
                    f"seed 000 eq. {eq} (as printed)",
                    f"|wrap(theta9 - theta2)| - {itol:g} (rad) at point {i}: theta9 = theta2",
                )
                for i, eq in ((1, 13), (N_POINTS, 14))
            ]
        return tuple(cs + self._stroke_constraints())

    def _stroke_constraints(self) -> list[Constraint]:
        """The two additions to the paper (ordered stroke, assembly along the stroke)."""
        C = Constraint
        cs: list[Constraint] = []
        if self.ordered_stroke:
            cs += [
                C(
                    "stroke_one_direction",
                    "infeasible",
                    "ordered stroke (not in the paper)",
                    "total backward crank travel between successive points in the stroke's "
                    "direction (rad); 0 when theta2^1..theta2^6 run one way",
                ),
                C(
                    "stroke_within_turn",
                    "infeasible",
                    "ordered stroke (not in the paper)",
                    "sum |increments| - 2pi (rad): the stroke stays within one crank turn",
                ),
            ]
        if self.upper_along_stroke:
            k = self.stroke_samples
            cs += [
                C(
                    "stroke_assembly_lower",
                    "imaginary",
                    "eqs. 7-8 along the stroke (not in the paper)",
                    f"-min radicand of the lower loop at {k} angles inside each increment (mm^4)",
                ),
                C(
                    "stroke_assembly_upper",
                    "imaginary",
                    "eqs. 7-8 along the stroke (not in the paper)",
                    f"-min radicand of the upper loop at {k} angles inside each increment (mm^4)",
                ),
            ]
        return cs

    # ----------------------------------------------------------- evaluation
    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Objective and constraint block of a population (see the module docstring).

        Internally positions-first: every array is shaped (positions, designs), so
        the per-design parameters broadcast along contiguous rows and the
        reductions over positions are element-wise.  Trig-free except for the
        crank unit vectors (``exp``) and the angles the constraints need
        (``arctan2``).  Cross-checked against
        :func:`~mechsynth.kinematics.watt1.watt1_pose` in the tests.
        """
        if self.fourbar:
            return self._evaluate_fourbar(X)
        n = X.shape[0]
        Xt = np.ascontiguousarray(X.T)
        links = Watt1Links(*Xt[:13])  # fields shaped (designs,)
        r1, r2, r3, r4 = links.r1, links.r2, links.r3, links.r4
        th2 = Xt[13:19]  # (6, designs)
        e2 = np.exp(1j * th2)
        A = links.A
        D = A + r1 * np.exp(1j * links.theta1)
        B = A + r2 * e2
        C, _ = circle_intersection(B, r3, D, r4, self.sigma)
        P, _ = line_intersection(A, B - A, D, C - D)  # the ICR, as fourbar.icr
        dz = P - self.targets[:, None]
        with np.errstate(invalid="ignore", over="ignore"):
            f = (dz.real * dz.real + dz.imag * dz.imag).sum(axis=0)

        m = self.grashof_margin
        rows: list[NDArray[np.float64]] = [
            r2 - r3 + m,
            r3 - r4 + m,
            r4 - r1 + m,
            r1 + r2 - r3 - r4 + m,
            triangle_margin(r3, links.r5, links.r9),
            triangle_margin(r4, links.r8, links.r10),
        ]
        if self.transmission != "off":
            mu = transmission_angle(r3, r4, np.abs(r1 - r2))
            rows += [0.25 * np.pi - mu, mu - 0.75 * np.pi]
        if self.transmission == "both":
            mu2 = transmission_angle(r3, r4, r1 + r2)
            rows += [0.25 * np.pi - mu2, mu2 - 0.75 * np.pi]

        # Radicands at the six points, then along the stroke, in one lean call.
        uv = ternary_factors(links)
        e2_all = e2
        if self.ordered_stroke or self.upper_along_stroke:
            delta, _, backward, sweep = stroke_increments(th2, axis=0)  # (5, designs)
        if self.upper_along_stroke:
            k = self.stroke_samples
            w = np.exp(1j * delta / (k + 1))
            steps = np.multiply.accumulate(np.broadcast_to(w, (k, *w.shape)), axis=0)
            e2s = (e2[None, :-1] * steps).reshape(-1, n)
            e2_all = np.concatenate([e2, e2s], axis=0)
        rad_l, rad_u = watt1_assembly(links, e2_all, self.sigma, self.tau, uv)
        rows += [-rad_l[:N_POINTS], -rad_u[:N_POINTS]]

        # Points 1 and 6: E, F, G for the flexion and inactive-joint constraints.
        ends = [0, N_POINTS - 1]
        u, v = uv
        Be, Ce = B[ends], C[ends]
        E = Be + u * (Ce - Be)
        F = D + v * (Ce - D)
        G, _ = circle_intersection(E, links.r6, F, links.r7, self.tau)
        with np.errstate(invalid="ignore"):
            rows.append(np.abs(np.angle((G - E) * self._flex_rot[:, None])) - self.flexion_tol)
        if self.inactive_joints != "off":
            s = (E - Be) * np.conj(e2[ends])  # r9·e^{j(θ9 − θ2)}
            with np.errstate(invalid="ignore", divide="ignore"):
                if self.inactive_joints == "collinear":
                    rows.append(np.abs(s.imag / links.r9) - self.inactive_tol)
                else:
                    rows.append(np.abs(np.angle(s)) - self.inactive_tol)
        if self.ordered_stroke:
            rows += [backward, sweep - TWO_PI]
        if self.upper_along_stroke:
            rows += [-rad_l[N_POINTS:].min(axis=0), -rad_u[N_POINTS:].min(axis=0)]
        g = np.concatenate([np.reshape(r, (-1, n)) for r in rows], axis=0)
        return f, np.ascontiguousarray(g.T)

    def _evaluate_fourbar(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """``formulation="fourbar"``: the lower four-bar's ICR error and its constraints.

        The same objective and the same Grashof, transmission, lower-assembly
        and ordered-stroke columns as the six-bar (eqs. 2–3, 6, 7–8), computed
        from the 13 variables ``r1 … r4, x0, y0, theta1, theta2_1 … theta2_6``.
        """
        n = X.shape[0]
        Xt = np.ascontiguousarray(X.T)
        r1, r2, r3, r4, x0, y0, theta1 = Xt[:7]
        th2 = Xt[self._th2]  # (6, designs)
        A = x0 + 1j * y0
        D = A + r1 * np.exp(1j * theta1)
        B = A + r2 * np.exp(1j * th2)
        C, rad_l = circle_intersection(B, r3, D, r4, self.sigma)
        P, _ = line_intersection(A, B - A, D, C - D)
        dz = P - self.targets[:, None]
        with np.errstate(invalid="ignore", over="ignore"):
            f = (dz.real * dz.real + dz.imag * dz.imag).sum(axis=0)
        m = self.grashof_margin
        rows: list[NDArray[np.float64]] = [
            r2 - r3 + m,
            r3 - r4 + m,
            r4 - r1 + m,
            r1 + r2 - r3 - r4 + m,
        ]
        if self.transmission != "off":
            mu = transmission_angle(r3, r4, np.abs(r1 - r2))
            rows += [0.25 * np.pi - mu, mu - 0.75 * np.pi]
        if self.transmission == "both":
            mu2 = transmission_angle(r3, r4, r1 + r2)
            rows += [0.25 * np.pi - mu2, mu2 - 0.75 * np.pi]
        rows.append(-rad_l)
        if self.ordered_stroke:
            _, _, backward, sweep = stroke_increments(th2, axis=0)
            rows += [backward, sweep - TWO_PI]
        g = np.concatenate([np.reshape(r, (-1, n)) for r in rows], axis=0)
        return f, np.ascontiguousarray(g.T)

    # ------------------------------------------------------------- describe
    def stroke_angles(self, x: ArrayLike, per_increment: int = 24) -> NDArray[np.float64]:
        """Crank angles from θ2^1 to θ2^6 along the stroke (as :func:`stroke_increments`)."""
        th2 = np.asarray(x, dtype=float).reshape(-1)[self._th2]
        delta = stroke_increments(th2)[0]
        s = np.arange(per_increment) / per_increment
        path = (th2[:-1, None] + delta[:, None] * s[None, :]).reshape(-1)
        return np.append(path, th2[0] + delta.sum())

    def _curve_segments(
        self, z: NDArray[np.complex128], breaks: NDArray[np.bool_], closed: bool
    ) -> list[list[list[float]]]:
        """Split a sampled curve where a sample is dropped or a break lies before it."""
        far = self.polode_clip_factor * float(np.max(np.abs(self.targets)))
        with np.errstate(invalid="ignore"):
            keep = np.isfinite(z) & (np.abs(z) <= far)
        segs: list[list[int]] = []
        cur: list[int] = []
        for i in range(z.size):
            if not keep[i] or (i > 0 and breaks[i]):
                if cur:
                    segs.append(cur)
                cur = [i] if keep[i] else []
            else:
                cur.append(i)
        if cur:
            segs.append(cur)
        if closed and len(segs) > 1 and segs[0][0] == 0 and segs[-1][-1] == z.size - 1:
            if not breaks[0]:
                segs[0] = segs.pop() + segs[0]
        return [[[float(z[i].real), float(z[i].imag)] for i in s] for s in segs if len(s) > 1]

    @staticmethod
    def _pose_dict(pose: Watt1Pose, j: int) -> dict[str, Any]:
        joints = {
            k: [float(v[..., j].real), float(v[..., j].imag)]
            for k, v in pose.joints.items()
            if np.isfinite(v[..., j])
        }
        links = [
            ["A", "D"],
            ["A", "B"],
            ["B", "C"],
            ["C", "E"],
            ["B", "E"],
            ["D", "C"],
            ["C", "F"],
            ["D", "F"],
            ["E", "G"],
            ["F", "G"],
        ]
        tern = [["B", "C", "E"], ["C", "D", "F"]]
        z = pose.icr[..., j]
        return {
            "joints": joints,
            "links": [lk for lk in links if all(p in joints for p in lk)],
            "ternary": [t for t in tern if all(p in joints for p in t)],
            "ground": ["A", "D"],
            "theta2": float(pose.theta2[..., j]),
            "icr": [float(z.real), float(z.imag)] if np.isfinite(z) else None,
        }

    def describe(self, x: ArrayLike) -> dict[str, Any]:
        """Report one design: metrics, targets and ICRs, polode, flexion, poses, constraints.

        Keys: ``metrics`` (objective Σd² in mm², rms / mean / max distance in mm,
        ``seed_error`` = eq. 19 with ``n_individuals``, transmission angles and
        flexion in degrees); ``points`` (``targets``, ``generated`` = ICRs at the
        six crank angles, ``[None, None]`` where not finite); ``curves``
        (``polode``, ``polode_2`` … : the ICR over a full crank turn in 1° steps,
        split where the six-bar is not assembled, where the ICR passes through
        infinity and where it is farther than ``polode_clip_factor`` × the
        farthest target; ``stroke`` …: the ICR along the stroke θ2^1 → θ2^6);
        ``poses`` (``full extension`` = point 1, ``full flexion`` = point 6);
        ``constraints``; extras ``flexion`` (θ6 vs θ2 in degrees, over the
        assembled part of the turn), ``stroke``, ``inactive_joints``,
        ``circuits``, ``assembly_ranges``, ``settings``, ``design``.
        """
        x = np.asarray(x, dtype=float).reshape(-1)
        if self.fourbar:
            return self._describe_fourbar(x)
        links_s = Watt1Links(*(float(v) for v in x[:13]))
        th2 = x[13:19]
        pose = watt1_pose(links_s, th2, self.sigma, self.tau)
        P = pose.icr
        with np.errstate(invalid="ignore", over="ignore"):
            d = np.abs(P - self.targets)
            sq = d * d
        total = float(sq.sum()) if np.all(np.isfinite(sq)) else math.inf
        mu, mu2 = (
            float(np.degrees(transmission_angle(links_s.r3, links_s.r4, bd)))
            for bd in (abs(links_s.r1 - links_s.r2), links_s.r1 + links_s.r2)
        )
        th6 = pose.theta6
        metrics = {
            "objective": total,
            "rms": math.sqrt(total / N_POINTS) if math.isfinite(total) else math.inf,
            "mean_distance": float(d.mean()) if math.isfinite(total) else math.inf,
            "max_distance": float(d.max()) if math.isfinite(total) else math.inf,
            "seed_error": float(seed_error(total, self.n_individuals)),
            "transmission_angle_deg": mu,
            "transmission_angle_opposite_deg": mu2,
            "flexion_1_deg": float(np.degrees(th6[0])),
            "flexion_6_deg": float(np.degrees(th6[-1])),
        }
        cyc = watt1_cycle(links_s, self.sigma, self.tau)
        sgn = np.sign(cyc.icr_cross)
        brk = ~cyc.assembled | (sgn != np.roll(sgn, 1))
        icr_full = np.where(cyc.assembled, cyc.icr, complex(np.nan, np.nan))
        curves: dict[str, list[list[float]]] = {}
        for i, seg in enumerate(self._curve_segments(icr_full, brk, closed=True)):
            curves["polode" if i == 0 else f"polode_{i + 1}"] = seg
        st = self.stroke_angles(x)
        spose = watt1_pose(links_s, st, self.sigma, self.tau)
        sz = np.where(spose.assembled, spose.icr, complex(np.nan, np.nan))
        ssgn = np.sign(icr(spose.lower)[1])
        sbrk = ~spose.assembled | (ssgn != np.roll(ssgn, 1))
        for i, seg in enumerate(self._curve_segments(sz, sbrk, closed=False)):
            curves["stroke" if i == 0 else f"stroke_{i + 1}"] = seg

        ok = cyc.assembled
        flex_curve = [
            [float(a), float(b)]
            for a, b in zip(np.degrees(cyc.theta2[ok]), np.degrees(cyc.theta6[ok]), strict=True)
        ]
        delta, direction, backward, sweep = stroke_increments(th2)
        s92 = pose.theta9[[0, -1]] - th2[[0, -1]]

        def pt(z: complex) -> list[float | None]:
            return [float(z.real), float(z.imag)] if np.isfinite(z) else [None, None]

        return {
            "metrics": metrics,
            "points": {
                "targets": [pt(z) for z in self.targets],
                "generated": [pt(z) for z in P],
            },
            "curves": curves,
            "poses": {
                "full extension": self._pose_dict(pose, 0),
                "full flexion": self._pose_dict(pose, N_POINTS - 1),
            },
            "constraints": self.constraint_report(x),
            "distances": [float(v) if np.isfinite(v) else None for v in d],
            "flexion": {
                "unit": "deg",
                "definition": "theta6 = angle(G - E) from +x, versus the crank angle theta2",
                "theta2_theta6": flex_curve,
                "at_points_deg": [float(v) if np.isfinite(v) else None for v in np.degrees(th6)],
                "targets_deg": list(self.flexion_deg),
            },
            "stroke": {
                "theta2_deg": [float(v) for v in np.degrees(th2)],
                "increments_deg": [float(v) for v in np.degrees(delta)],
                "direction": int(direction),
                "direction_meaning": "+1 counter-clockwise, -1 clockwise",
                "backward_deg": float(np.degrees(backward)),
                "sweep_deg": float(np.degrees(sweep)),
            },
            "inactive_joints": {
                "theta9_minus_theta2_deg": [
                    float(v) if np.isfinite(v) else None for v in np.degrees(wrap_angle(s92))
                ],
                "reading": self.inactive_joints,
            },
            "circuits": {"sigma": self.sigma, "tau": self.tau},
            "assembly_ranges": [[a, b] for a, b in cyc.ranges],
            "assembly_ranges_deg": [[math.degrees(a), math.degrees(b)] for a, b in cyc.ranges],
            "settings": self.settings(),
            "design": self.design_dict(x),
        }


    def _describe_fourbar(self, x: NDArray[np.float64]) -> dict[str, Any]:
        """:meth:`describe` for ``formulation="fourbar"``: the four-bar ABCD only.

        Keys as for the six-bar, without the flexion and inactive-joint extras;
        the poses draw A, B, C, D.
        """
        r1, r2, r3, r4, x0, y0, theta1 = (float(v) for v in x[:7])
        th2 = x[self._th2]

        def pose_at(t: ArrayLike) -> Any:
            return fourbar_pose(r1, r2, r3, r4, theta1, t, self.sigma, x0, y0)

        pose = pose_at(th2)
        P, _ = icr(pose)
        with np.errstate(invalid="ignore", over="ignore"):
            d = np.abs(P - self.targets)
            sq = d * d
        total = float(sq.sum()) if np.all(np.isfinite(sq)) else math.inf
        fin = math.isfinite(total)
        mu, mu2 = (
            float(np.degrees(transmission_angle(r3, r4, bd))) for bd in (abs(r1 - r2), r1 + r2)
        )
        metrics = {
            "objective": total,
            "rms": math.sqrt(total / N_POINTS) if fin else math.inf,
            "mean_distance": float(d.mean()) if fin else math.inf,
            "max_distance": float(d.max()) if fin else math.inf,
            "seed_error": float(seed_error(total, self.n_individuals)),
            "transmission_angle_deg": mu,
            "transmission_angle_opposite_deg": mu2,
        }
        t_full = TWO_PI * np.arange(360) / 360
        full = pose_at(t_full)
        z_full, cross = icr(full)
        ok = full.assembled
        sgn = np.sign(cross)
        curves: dict[str, list[list[float]]] = {}
        brk = ~ok | (sgn != np.roll(sgn, 1))
        z_full = np.where(ok, z_full, complex(np.nan, np.nan))
        for i, seg in enumerate(self._curve_segments(z_full, brk, closed=True)):
            curves["polode" if i == 0 else f"polode_{i + 1}"] = seg
        st = self.stroke_angles(x)
        spose = pose_at(st)
        sz, scross = icr(spose)
        sz = np.where(spose.assembled, sz, complex(np.nan, np.nan))
        ssgn = np.sign(scross)
        sbrk = ~spose.assembled | (ssgn != np.roll(ssgn, 1))
        for i, seg in enumerate(self._curve_segments(sz, sbrk, closed=False)):
            curves["stroke" if i == 0 else f"stroke_{i + 1}"] = seg
        delta, direction, backward, sweep = stroke_increments(th2)

        def pt(z: complex) -> list[float | None]:
            return [float(z.real), float(z.imag)] if np.isfinite(z) else [None, None]

        def pose_dict(j: int) -> dict[str, Any]:
            joints = {
                k: [float(v[j].real), float(v[j].imag)]
                for k, v in (("A", pose.A), ("B", pose.B), ("C", pose.C), ("D", pose.D))
                if np.isfinite(v[j])
            }
            links = [["A", "D"], ["A", "B"], ["B", "C"], ["D", "C"]]
            return {
                "joints": joints,
                "links": [lk for lk in links if all(q in joints for q in lk)],
                "ternary": [],
                "ground": ["A", "D"],
                "theta2": float(th2[j]),
                "icr": [float(P[j].real), float(P[j].imag)] if np.isfinite(P[j]) else None,
            }

        ranges = assembly_ranges(t_full, ok)
        return {
            "metrics": metrics,
            "points": {
                "targets": [pt(z) for z in self.targets],
                "generated": [pt(z) for z in P],
            },
            "curves": curves,
            "poses": {"full extension": pose_dict(0), "full flexion": pose_dict(N_POINTS - 1)},
            "constraints": self.constraint_report(x),
            "distances": [float(v) if np.isfinite(v) else None for v in d],
            "stroke": {
                "theta2_deg": [float(v) for v in np.degrees(th2)],
                "increments_deg": [float(v) for v in np.degrees(delta)],
                "direction": int(direction),
                "direction_meaning": "+1 counter-clockwise, -1 clockwise",
                "backward_deg": float(np.degrees(backward)),
                "sweep_deg": float(np.degrees(sweep)),
            },
            "circuits": {"sigma": self.sigma},
            "assembly_ranges": [[a, b] for a, b in ranges],
            "assembly_ranges_deg": [[math.degrees(a), math.degrees(b)] for a, b in ranges],
            "settings": self.settings(),
            "design": self.design_dict(x),
        }

    def cycle(self, x: ArrayLike, n_frames: int = 120) -> dict[str, Any]:
        """One design over a full crank turn, frame by frame (JSON-able, for animation).

        The turn starts at θ2^1 and runs in the stroke's direction of rotation
        (:func:`stroke_increments`), so the ICR passes the targets in order.  All
        frames come from one vectorised position analysis; the drawing of each
        frame is the one of the ``poses`` of :meth:`describe`.

        Parameters
        ----------
        x : array_like
            One design vector (:attr:`variables`).
        n_frames : int
            Crank positions, evenly spaced over one turn; the end of the turn
            (equal to its start) is not repeated, so the frames loop seamlessly.

        Returns
        -------
        dict
            ``angles``: the crank angles θ2 of the frames (rad, in [0, 2π));
            ``frames``: per angle ``joints`` (``{name: [x, y]}``; joints that do
            not assemble at that angle are left out), ``links`` and ``ternary``
            (among the joints present) and ``point``: the ICR of the lower
            four-bar, or None where it is not finite (not assembled, or crank
            parallel to rocker); ``unit``: :attr:`length_unit`.

        Raises
        ------
        ValueError
            If ``n_frames`` is not an integer >= 1 or ``x`` has the wrong size
            (:class:`~mechsynth.problems.base.DesignError`).
        """
        from .base import DesignError

        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames < 1
        ):
            raise ValueError(f"knee: n_frames must be an integer >= 1, got {n_frames!r}")
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.size != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, got {x.size}")
        th2 = x[self._th2]
        direction = int(stroke_increments(th2)[1])
        angles = np.mod(th2[0] + direction * TWO_PI * np.arange(int(n_frames)) / n_frames, TWO_PI)
        frames: list[dict[str, Any]] = []
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            if self.fourbar:
                r1, r2, r3, r4, x0, y0, theta1 = (float(v) for v in x[:7])
                lower = fourbar_pose(r1, r2, r3, r4, theta1, angles, self.sigma, x0, y0)
                P = icr(lower)[0]
                pts = {"A": lower.A, "B": lower.B, "C": lower.C, "D": lower.D}
                links = [["A", "D"], ["A", "B"], ["B", "C"], ["D", "C"]]
                for j in range(angles.size):
                    joints = {
                        k: [float(v[j].real), float(v[j].imag)]
                        for k, v in pts.items()
                        if np.isfinite(v[j])
                    }
                    frames.append(
                        {
                            "joints": joints,
                            "links": [lk for lk in links if all(q in joints for q in lk)],
                            "ternary": [],
                            "point": [float(P[j].real), float(P[j].imag)]
                            if np.isfinite(P[j])
                            else None,
                        }
                    )
            else:
                links_s = Watt1Links(*(float(v) for v in x[:13]))
                pose = watt1_pose(links_s, angles, self.sigma, self.tau)
                for j in range(angles.size):
                    d = self._pose_dict(pose, j)
                    frames.append(
                        {
                            "joints": d["joints"],
                            "links": d["links"],
                            "ternary": d["ternary"],
                            "point": d["icr"],
                        }
                    )
        return {
            "angles": [float(a) for a in angles],
            "frames": frames,
            "unit": self.length_unit,
        }


# ---------------------------------------------------------------- verification
def _closest_icr(
    links: Watt1Links, target: complex, sigma: int, n: int = 3600
) -> tuple[float, complex, float]:
    """Crank angle (dense sampling, then a bounded local refinement) bringing the ICR closest."""
    from scipy.optimize import minimize_scalar

    def icr_at(t: ArrayLike) -> NDArray[np.complex128]:
        p = fourbar_pose(
            links.r1, links.r2, links.r3, links.r4, links.theta1, t, sigma, links.x0, links.y0
        )
        return icr(p)[0]

    grid = TWO_PI * np.arange(n) / n
    with np.errstate(invalid="ignore", over="ignore"):
        dist = np.abs(icr_at(grid) - target)
    dist = np.where(np.isfinite(dist), dist, np.inf)
    k = int(np.argmin(dist))
    if not np.isfinite(dist[k]):
        return math.nan, complex(math.nan, math.nan), math.inf
    h = TWO_PI / n

    def fun(t: float) -> float:
        with np.errstate(invalid="ignore", over="ignore"):
            v = float(np.abs(icr_at(np.array(t)) - target))
        return v if math.isfinite(v) else math.inf

    res = minimize_scalar(
        fun, bounds=(grid[k] - h, grid[k] + h), method="bounded", options={"xatol": 1e-12}
    )
    t = float(res.x) if res.fun <= dist[k] else float(grid[k])
    z = complex(icr_at(np.array(t)))
    return t % TWO_PI, z, abs(z - target)


def _collinear_angles(links: Watt1Links, sigma: int, n: int = 3600) -> list[tuple[float, float]]:
    """Crank angles where A, B, E are collinear (sin(θ9 − θ2) = 0), with cos(θ9 − θ2)."""
    from scipy.optimize import brentq

    u, _ = ternary_factors(links)

    def rel(t: ArrayLike) -> NDArray[np.complex128]:
        t = np.asarray(t, dtype=float)
        p = fourbar_pose(
            links.r1, links.r2, links.r3, links.r4, links.theta1, t, sigma, links.x0, links.y0
        )
        return (u * (p.C - p.B)) * np.exp(-1j * t)  # r9·e^{j(θ9 − θ2)}

    grid = TWO_PI * np.arange(n + 1) / n
    s = rel(grid).imag
    out = []
    for i in range(n):
        if not (np.isfinite(s[i]) and np.isfinite(s[i + 1])):
            continue
        if s[i] == 0.0:
            t = float(grid[i])
        elif s[i] * s[i + 1] < 0.0:
            t = float(brentq(lambda v: float(rel(v).imag), grid[i], grid[i + 1], xtol=1e-13))
        else:
            continue
        out.append((t % TWO_PI, float(np.sign(rel(t).real))))
    return sorted(set(out))


def verify_published(problem: KneeProblem | None = None) -> dict[str, Any]:
    """Re-evaluate seed 000's published design (Table 4) against Tables 1 and 5.

    What is computed (nothing is taken from the spec's figures):

    * for each Table 1 target and each lower circuit, the crank angle over the
      whole turn (3600 samples, then a bounded local refinement) that brings the
      ICR of Table 4's lower four-bar closest, the ICR there and its distance;
      the RMS of the better circuit per point;
    * Table 4's design against the constraints: Grashof (eqs. 2–3), eq. 6's
      transmission angle (and the other extreme), the crank angles where A, B, E
      are collinear (sin(θ9 − θ2) = 0, found by bracketing and Brent's method)
      and whether parallel or anti-parallel there, θ6 at those crank angles
      against eqs. 9–10 (the inactive-joint positions are, by eqs. 13–14, the
      stroke ends: points 1 and 6), and, as a second reading, θ6 at the
      closest-ICR crank angles of points 1 and 6; and the problem's whole
      constraint report with θ2^i set to the closest-ICR crank angles;
    * eq. 19 of Table 5 against Table 1 (with ``problem.n_individuals``), and the
      RMS that the printed error 0.51582 implies under eq. 19.

    Parameters
    ----------
    problem : KneeProblem, optional
        Supplies the targets, circuits (``sigma`` for the constraint checks,
        ``tau`` for θ6) and ``n_individuals``; default ``KneeProblem()``.

    Returns
    -------
    dict
        JSON-able; ``conclusion`` sums it up in words.
    """
    prob = problem if problem is not None else KneeProblem()
    if prob.fourbar:
        raise ValueError(
            "verify_published re-evaluates the published six-bar; it needs a six-bar "
            "formulation ('default' or 'paper'), not 'fourbar'"
        )
    design = dict(TABLE4_DESIGN)
    links = Watt1Links(*(design[k] for k in (*LENGTHS, "x0", "y0", "theta1")))
    targets = prob.targets
    t5 = np.array([complex(*v) for v in TABLE5_POINTS.values()])

    per_point = []
    best_d = []
    best_theta: dict[int, list[float]] = {1: [], -1: []}
    dists: dict[int, list[float]] = {1: [], -1: []}
    for i, (tg, p5) in enumerate(zip(targets, t5, strict=True)):
        row: dict[str, Any] = {
            "point": i + 1,
            "target": [float(tg.real), float(tg.imag)],
            "table5": [float(p5.real), float(p5.imag)],
            "table5_distance": float(abs(p5 - tg)),
            "circuits": {},
        }
        for sg in (1, -1):
            t, z, dd = _closest_icr(links, complex(tg), sg)
            best_theta[sg].append(t)
            dists[sg].append(dd)
            row["circuits"][f"{sg:+d}"] = {
                "theta2": t,
                "icr": [z.real, z.imag] if np.isfinite(z) else None,
                "distance": dd,
            }
        better = 1 if dists[1][-1] <= dists[-1][-1] else -1
        row["better_circuit"] = better
        best_d.append(min(dists[1][-1], dists[-1][-1]))
        per_point.append(row)
    best_d_arr = np.array(best_d)
    rms_best = float(np.sqrt(np.mean(best_d_arr**2)))
    rms_circuit = {f"{sg:+d}": float(np.sqrt(np.mean(np.square(dists[sg])))) for sg in (1, -1)}

    # constraints of Table 4's design
    r1, r2, r3, r4 = links.r1, links.r2, links.r3, links.r4
    mu = float(np.degrees(transmission_angle(r3, r4, abs(r1 - r2))))
    mu_opp = float(np.degrees(transmission_angle(r3, r4, r1 + r2)))
    grashof = {
        "order_r2<r3<r4<r1": bool(r2 < r3 < r4 < r1),
        "sum_r1+r2<r3+r4": bool(r1 + r2 < r3 + r4),
        "sum_slack_mm": float(r3 + r4 - r1 - r2),
    }
    sig, tau = prob.sigma, prob.tau
    coll = _collinear_angles(links, sig)
    f1, f6 = prob.flexion_deg
    collinear = []
    for t, c in coll:
        p = watt1_pose(links, np.array([t]), sig, tau)
        th6 = float(np.degrees(p.theta6[0]))
        collinear.append(
            {
                "theta2": t,
                "kind": "parallel" if c > 0 else "anti-parallel",
                "theta6_deg": th6,
            }
        )
    par = [c for c in collinear if c["kind"] == "parallel"]
    anti = [c for c in collinear if c["kind"] == "anti-parallel"]

    def miss(th6: float, target: float) -> float:
        return abs(float(np.degrees(wrap_angle(np.radians(th6 - target)))))

    flex_at_inactive = {
        "point1_theta2": par[0]["theta2"] if par else None,
        "point1_theta6_deg": par[0]["theta6_deg"] if par else None,
        "point1_miss_deg": miss(par[0]["theta6_deg"], f1) if par else None,
        "point6_theta2": anti[0]["theta2"] if anti else None,
        "point6_theta6_deg": anti[0]["theta6_deg"] if anti else None,
        "point6_miss_deg": miss(anti[0]["theta6_deg"], f6) if anti else None,
    }
    th_icr = np.array(best_theta[sig])
    p_icr = watt1_pose(links, th_icr, sig, tau)
    th6_icr = np.degrees(p_icr.theta6)
    flex_at_icr = {
        "point1_theta2": float(th_icr[0]),
        "point1_theta6_deg": float(th6_icr[0]),
        "point1_miss_deg": miss(float(th6_icr[0]), f1),
        "point6_theta2": float(th_icr[-1]),
        "point6_theta6_deg": float(th6_icr[-1]),
        "point6_miss_deg": miss(float(th6_icr[-1]), f6),
    }
    xvec = prob.design_vector(
        {**design, **{f"theta2_{i + 1}": float(t % TWO_PI) for i, t in enumerate(th_icr)}}
    )
    report = prob.constraint_report(xvec)
    # the paper's reading: points 1 and 6 are the inactive-joint positions (A, B, E
    # collinear), points 2-5 the closest ICR: the report a reader should compare with
    th_paper = th_icr.copy()
    if par and anti:
        th_paper[0], th_paper[-1] = par[0]["theta2"], anti[0]["theta2"]
    report_inactive = prob.constraint_report(prob.design_vector(
        {**design, **{f"theta2_{i + 1}": float(t % TWO_PI) for i, t in enumerate(th_paper)}}
    ))

    # eq. 19 and the printed error
    sq5 = float(np.sum(np.abs(t5 - targets) ** 2))
    ni = prob.n_individuals
    e19 = float(seed_error(sq5, ni))
    printed = float(TABLE4_PRINTED["error"])
    rms_printed = printed * N_POINTS * math.sqrt(ni / N_POINTS)  # sqrt(Σ/6), Σ = n_i·(6E)²

    eq6_ok = 45.0 <= mu <= 135.0
    conclusion = (
        "The published design (Table 4) does not produce the published points (Table 5). "
        f"Over a whole crank turn its lower four-bar's ICR comes no closer to the Table 1 "
        f"targets than {', '.join(f'{v:.1f}' for v in best_d_arr)} mm (better circuit per "
        f"point; RMS {rms_best:.1f} mm), whereas Table 5 lies "
        f"{math.sqrt(sq5 / N_POINTS):.2f} mm RMS from Table 1. Eq. 19 of Table 5 gives "
        f"{e19:.5f} (n_i = {ni}), not the printed {printed:g}, which under eq. 19 would mean "
        f"an RMS of {rms_printed:.2f} mm. The design "
        + ("meets" if eq6_ok else "violates")
        + f" eq. 6 (mu = {mu:.1f} deg)"
        + (
            f", misses the flexion constraints by {flex_at_inactive['point1_miss_deg']:.2f} "
            f"and {flex_at_inactive['point6_miss_deg']:.2f} deg at its inactive-joint crank "
            f"angles, and meets eqs. 13-14 only in the collinear reading (parallel at "
            f"theta2 = {par[0]['theta2']:.4f}, anti-parallel at {anti[0]['theta2']:.4f} rad)."
            if par and anti
            else "; A, B, E are not collinear at two crank angles on this circuit."
        )
    )
    return {
        "design": design,
        "notes": dict(TABLE4_NOTES),
        "circuits_checked": {"sigma": sig, "tau": tau},
        "points": per_point,
        "rms_best_circuit_mm": rms_best,
        "rms_by_circuit_mm": rms_circuit,
        "grashof": grashof,
        "transmission_angle_deg": mu,
        "transmission_angle_opposite_deg": mu_opp,
        "meets_eq6": bool(eq6_ok),
        "collinear_crank_angles": collinear,
        "literal_eq13_14_both_met": bool(len(par) >= 2),
        "flexion_at_inactive_joints": flex_at_inactive,
        "flexion_at_closest_icr": flex_at_icr,
        "constraint_report_at_closest_icr": report,
        "constraint_report_at_inactive_joints": report_inactive,
        "inactive_joint_crank_angles": [float(th_paper[0]), float(th_paper[-1])],
        "table5_sum_sq_mm2": sq5,
        "table5_rms_mm": math.sqrt(sq5 / N_POINTS),
        "table5_eq19": e19,
        "printed_error": printed,
        "printed_error_implied_rms_mm": rms_printed,
        "n_individuals": ni,
        "conclusion": conclusion,
    }
