"""Seed 000: a Watt I six-bar knee whose lower-coupler ICR passes six polode points.

Design vector (eq. v, Table 2; 19 variables)::

    r1 … r10, x0, y0, theta1, theta2_1 … theta2_6

lengths in mm within ``[0, length_max]``, the crank pivot ``(x0, y0)`` within
``[-pivot_box, pivot_box]²`` mm, angles in rad within ``[0, 2π]``.

Kinematics: the shipped linkage description ``watt1_knee``
(``mechsynth/kinematics/library/watt1_knee.toml``, sections 3.2, 3.3 and 3.6),
compiled once into a vectorised program (:func:`knee_program`); its design
columns are the first 13 variables above, θ2 is its input.  Joints A, D
(ground, the tibia), B (crank r2), C (lower loop, eqs. 7–8 / A.7, A.14, circuit
``sigma``: C left of B → D), E and F (the ternary links BCE and CDF, eqs. 4–5:
E left of B → C, F right of D → C) and G (upper loop CEFG, section 3.3.2,
circuit ``tau``: G left of E → F).  Evaluation, :meth:`KneeProblem.report`,
:meth:`KneeProblem.cycle` (animation) and :func:`verify_published` all read
that one program.

Objective (eq. 18 summed, the numerator of eq. 19)::

    f = Σ_i |ICR(θ2^i) − P_d^i|²        (mm²)

with P_d the six points of Table 1 and the ICR the intersection of lines AB and
DC (eqs. 15–17, in the cross-product form of :func:`line_icr`: the tangent form
of eq. 17 is singular at θ2 or θ4 = ±90°).  It is the instant centre of the
coupler BCE relative to the tibia, which the program also gives from the
joints' velocities (``motion.instant_centre("BCE")``; equal to 1e-9, tested):
the line intersection is used because it needs no velocities (half the time of
``instant_centre`` at the precision points) and is the paper's own form.
Parallel lines (crank ∥ rocker) put the ICR at infinity: a value (``inf``), not
an error.  A design whose ICR is not finite at a precision point has
``f = +inf``.  The paper's eq. 19,
``(1/6)·sqrt(f/n_i)``, is reported by :meth:`KneeProblem.report` as
``seed_error``; it is a monotone transform of f that only rescales it by the
population size.

Constraints (``g <= 0`` feasible, one named column each, each declared once
with its source, unit and the function computing it: :meth:`KneeProblem.declared`;
nothing normalised):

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
  lower loop (eqs. 7 and 8 have the same radicand, 16 × squared area of
  triangle BCD: the program's radicand of joint C) and of the upper loop CEFG
  (section 3.3.2; 16 × squared area of triangle EFG: the radicand of joint G)
  (imaginary);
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
whose ICR is the objective).  Its kinematics are the same description
restricted to its lower loop (:func:`lower_fourbar`: joints A, D, B, C; links
ground, crank, coupler B–C, rocker D–C).  Its design vector has 13 variables::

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

``stroke_ends="solved"`` (the default of ``mechsynth run knee`` with lshade,
:func:`~mechsynth.presets.problem_defaults`) keeps the six-bar and its every
constraint but solves eqs. 9–14 per design instead of searching for them: θ2^1
and θ2^6 go to the crank angles nearest them where A, B, E are collinear, and
r6, r7 are those that put the thigh at ``flexion_deg`` there, both in closed form
(:mod:`~mechsynth.problems.knee_ends`).  The design vector loses r6 and r7 (17
variables); :meth:`KneeProblem.full_design` gives the paper's 19, which every
report, picture and drawing reads, and the declared constraints of eqs. 9–14
stay as the check.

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
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from ..kinematics.compile import Motion, Program
from ..kinematics.fourbar import transmission_angle
from ..kinematics.library import load_linkage
from ..kinematics.linkage import Link, Linkage
from ..kinematics.loops import triangle_margin, wrap_angle
from . import knee_kernel
from .base import DesignError, Problem, finite_setting
from .constraints import ConstraintSet, Declared
from .knee_data import TABLE1_TARGETS, TABLE4_DESIGN, TABLE4_NOTES, TABLE4_PRINTED, TABLE5_POINTS
from .knee_ends import solve_stroke_ends
from .knee_suite import (
    GAIT_TERMS,
    LIMITS,
    OBJECTIVE_TERMS,
    SUITE_CONSTRAINTS,
    TERM_DISPLAY,
    KneeSuiteSettings,
    SuiteResult,
    knee_suite,
)
from .report import DesignReport, PointPair, Pose, constraint_rows

__all__ = [
    "FORMULATIONS",
    "FOURBAR_VARIABLES",
    "LINKAGE",
    "STROKE_BACKSTEP",
    "KneeProblem",
    "assembly_ranges",
    "knee_program",
    "line_icr",
    "lower_fourbar",
    "seed_error",
    "stroke_increments",
    "verify_published",
]

TWO_PI = 2.0 * math.pi
LENGTHS = ("r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10")
N_POINTS = 6
VARIABLES = (*LENGTHS, "x0", "y0", "theta1", *(f"theta2_{i}" for i in range(1, N_POINTS + 1)))

#: the shipped linkage description of the knee (``kinematics/library/watt1_knee.toml``).
LINKAGE = "watt1_knee"
#: the coupler link of the lower four-bar, whose ICR relative to the tibia is the objective.
COUPLER = "BCE"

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
#: ``stroke_ends``: eqs. 9–14 as constraints on design variables, or solved per design
STROKE_ENDS = ("variables", "solved")
TRANSMISSION_MODES = ("eq6", "both", "off")
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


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


# ------------------------------------------------------------------ kinematics
#: the lower four-bar's joints, and its links' names in :func:`lower_fourbar`.
_LOWER_JOINTS = ("A", "D", "B", "C")
_LOWER_LINKS = {"ground": "ground", "crank": "crank", "BCE": "coupler", "CDF": "rocker"}


def lower_fourbar(linkage: Linkage) -> Linkage:
    """The lower loop ABCD of the Watt I knee description, as a four-bar description.

    Keeps the joints A, D, B, C and the variables they read (r1 … r4, x0, y0,
    theta1, sigma, in the description's order), and the links restricted to those
    joints: ``ground`` (A, D), ``crank`` (A, B), ``coupler`` (B, C: the side of the
    ternary BCE) and ``rocker`` (D, C: the side of CDF).  Nothing is restated: the
    placements are the six-bar's own, so the two formulations share one model.

    Parameters
    ----------
    linkage : Linkage
        The ``watt1_knee`` description (circuits already fixed).

    Returns
    -------
    Linkage
        Mobility 1; the instant centre of ``coupler`` relative to ``ground`` declared.
    """
    keep = set(_LOWER_JOINTS)
    joints = tuple(j for j in linkage.joints if j.name in keep)
    used = {r for j in joints for _, _, r in j.refs() if isinstance(r, str)}
    links = tuple(
        Link(_LOWER_LINKS[lk.name], tuple(m for m in lk.joints if m in keep))
        for lk in linkage.links
        if lk.name in _LOWER_LINKS
    )
    return Linkage(
        name=f"{linkage.name}_lower",
        variables=tuple(v for v in linkage.variables if v.name in used),
        joints=joints,
        links=links,
        title=f"{linkage.title}: lower four-bar ABCD",
        source=linkage.source,
        description="The lower loop of the Watt I knee: crank r2 at A, coupler r3, rocker "
        "r4 at D, ground r1 (the tibia); its coupler's ICR is the knee's.",
        tracked=(),
        instant_centres=(("coupler", "ground"),),
        input_range=linkage.input_range,
        length_unit=linkage.length_unit,
    )


def knee_program(sigma: int = 1, tau: int = 1, fourbar: bool = False) -> Program:
    """The compiled knee description with the circuits fixed (compiled once per circuits).

    Parameters
    ----------
    sigma, tau : {+1, -1}
        Lower (C left of B → D) and upper (G left of E → F) circuits.
    fourbar : bool
        The lower four-bar alone (:func:`lower_fourbar`; ``tau`` is then unused).

    Returns
    -------
    Program
        Design columns ``r1 … r10, x0, y0, theta1`` (``r1 … r4, x0, y0, theta1``
        for the four-bar); its input is the absolute crank angle θ2.
    """
    return _compiled(int(sigma), 1 if fourbar else int(tau), bool(fourbar))


@lru_cache(maxsize=16)
def _compiled(sigma: int, tau: int, fourbar: bool) -> Program:
    lk = load_linkage(LINKAGE).with_variables(sigma={"value": float(sigma)},
                                              tau={"value": float(tau)})
    return (lower_fourbar(lk) if fourbar else lk).compile()


def line_icr(ax: ArrayLike, ay: ArrayLike, bx: ArrayLike, by: ArrayLike, cx: ArrayLike,
             cy: ArrayLike, dx: ArrayLike, dy: ArrayLike) -> tuple[Any, Any, Any]:
    """ICR of the coupler BC of the four-bar ABCD: the intersection of lines AB and DC.

    Seed 000 eqs. 15–17 in cross-product form (eq. 17's tangents are singular at
    θ2 or θ4 = ±90°): with ``d1 = B − A``, ``d2 = C − D`` and ``w = D − A``,
    ``ICR = A + s·d1``, ``s = (w × d2)/(d1 × d2)``.  Arguments broadcast.

    Returns
    -------
    x, y : ndarray
        The ICR; ``+inf`` where the lines are parallel (``d1 × d2 = 0``: a point
        at infinity, a value, never an error), NaN where a joint is NaN.
    cross : ndarray
        ``d1 × d2``; its sign changes where the ICR passes through infinity.
    """
    with np.errstate(**_QUIET):
        d1x = np.subtract(bx, ax)
        d1y = np.subtract(by, ay)
        d2x = np.subtract(cx, dx)
        d2y = np.subtract(cy, dy)
        cross = d1x * d2y - d1y * d2x
        wx = np.subtract(dx, ax)
        wy = np.subtract(dy, ay)
        s = (wx * d2y - wy * d2x) / cross
        px = s * d1x
        px += ax
        s *= d1y
        s += ay
    at_inf = cross == 0.0
    if np.any(at_inf):
        px = np.where(at_inf, np.inf, px)
        s = np.where(at_inf, np.inf, s)
    return px, s, cross


def _complex(x: ArrayLike, y: ArrayLike) -> NDArray[np.complex128]:
    """``x + j·y`` assembled component-wise (no product: ``1j·inf`` would give NaN)."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    z = np.empty(x.shape, dtype=complex)
    z.real = x
    z.imag = y
    return z


def _motion_icr(m: Motion) -> tuple[Any, Any, Any]:
    """:func:`line_icr` of a motion's lower four-bar ABCD, arrays (n, p)."""
    return line_icr(m.x["A"], m.y["A"], m.x["B"], m.y["B"], m.x["C"], m.y["C"],
                    m.x["D"], m.y["D"])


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

    Raises
    ------
    ValueError
        If ``theta2`` and ``assembled`` differ in size.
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


#: rows 0 and 5 of a (positions, n) array, as a view: precision points 1 and 6.
_ENDS = slice(0, N_POINTS, N_POINTS - 1)


class _Population:
    """One population's kinematics, computed once; read by the objective and every constraint.

    Arrays are positions-first, ``(positions, designs)`` (the program's own
    layout), so the per-design columns broadcast along contiguous rows; the
    constraint functions return rows ``(designs,)`` of them.  Positions 0 … 5 are
    the precision points; with ``upper_along_stroke`` they are followed by the
    ``5·K`` crank angles inside the stroke's increments.  Everything a declared
    constraint of the problem reads is computed here, under one error state
    (non-assembled positions are NaN, no warning).
    """

    def __init__(self, problem: KneeProblem, X: NDArray[np.float64]) -> None:
        p = problem
        self.n = n = X.shape[0]
        Xt = np.ascontiguousarray(X.T)
        self.r1, self.r2, self.r3, self.r4 = r1, r2, r3, r4 = Xt[:4]
        th2 = Xt[p._th2]  # (6, n)
        q = th2
        k = N_POINTS
        t = p.targets
        got = knee_kernel.run(
            Xt, p._ncols, stroke=2 if p.upper_along_stroke else 1 if p.ordered_stroke else 0,
            frac=p._stroke_frac, backstep=STROKE_BACKSTEP, sigma=p.sigma, tau=p.tau,
            fourbar=p.fourbar, tx=p._tx, ty=p._ty, fcos=p._fcos, fsin=p._fsin,
            flex_tol=p.flexion_tol, inactive=p.inactive_joints, inactive_tol=p.inactive_tol)
        if got is not None and "stroke" in got:
            self.stroke = got["stroke"]
        elif got is None and (p.ordered_stroke or p.upper_along_stroke):
            #: :func:`stroke_increments` of θ2^1 … θ2^6: delta, direction, backward, sweep
            self.stroke = stroke_increments(th2, axis=0)
        if got is None and p.upper_along_stroke:
            inside = th2[:-1, None, :] + self.stroke[0][:, None, :] * p._stroke_frac[:, None]
            q = np.concatenate([th2, inside.reshape(-1, n)])  # (6 + 5·K, n)
        if got is None:
            m = p.program(X[:, : p._ncols], q.T)
            bx, by = m.x["B"].T, m.y["B"].T  # (positions, n) views of the program's arrays
            cx, cy = m.x["C"].T, m.y["C"].T
            #: the program's radicand of C (eqs. 7–8), (positions, n)
            self.rad_c = m.radicand["C"].T
            px, py, _ = line_icr(Xt[p._ncols - 3], Xt[p._ncols - 2], bx[:k], by[:k], cx[:k],
                                 cy[:k], m.x["D"][:, 0], m.y["D"][:, 0])
            px -= t.real[:, None]
            py -= t.imag[:, None]
            px *= px
            py *= py
            px += py
            #: eq. 18 summed over the six points: Σ_i |ICR^i − P_d^i|² (mm²)
            self.f = px.sum(axis=0)
        else:  # the same arrays, bit for bit, from one compiled pass (knee_kernel)
            self.rad_c = got["rad_c"]
            self.f = got["f"]
        #: eqs. 7–8: −radicand of the lower loop at the six points, (6, n)
        self.lower_at_points = -self.rad_c[:k]
        if p.transmission != "off":
            #: eq. 6: the transmission angle at θ2 = θ1 (BD = |r1 − r2|)
            self.mu = transmission_angle(r3, r4, np.abs(r1 - r2))
        if p.transmission == "both":
            #: the other extreme of the crank turn, BD = r1 + r2
            self.mu_opposite = transmission_angle(r3, r4, r1 + r2)
        if p.fourbar:
            return
        self.r5, self.r6, self.r7, self.r8, self.r9, self.r10 = Xt[4:10]
        if got is not None:
            self.rad_g = got["rad_g"]
            self.upper_at_points = -self.rad_g[:k]
            self.flexion = got["flexion"]
            if p.inactive_joints != "off":
                self.inactive = got["inactive"]
            return
        ex, ey = m.x["E"].T, m.y["E"].T
        gx, gy = m.x["G"].T, m.y["G"].T
        #: the program's radicand of G (the upper loop, section 3.3.2), (positions, n)
        self.rad_g = m.radicand["G"].T
        self.upper_at_points = -self.rad_g[:k]
        # eqs. 9–12: |wrap(θ6 − target)| − tol at points 1 and 6, with θ6 = angle(G − E)
        # turned by e^{-j·target}
        dx = gx[_ENDS] - ex[_ENDS]
        dy = gy[_ENDS] - ey[_ENDS]
        c, s = p._flex_cos, p._flex_sin
        self.flexion = np.abs(np.arctan2(dx * s + dy * c, dx * c - dy * s)) - p.flexion_tol
        if p.inactive_joints != "off":
            # eqs. 13–14 at points 1 and 6: (E − B)·e^{−jθ2} = r9·e^{j(θ9 − θ2)}
            t2 = th2[_ENDS]
            c, s = np.cos(t2), np.sin(t2)
            ux = ex[_ENDS] - bx[_ENDS]
            uy = ey[_ENDS] - by[_ENDS]
            im = uy * c - ux * s
            if p.inactive_joints == "collinear":
                self.inactive = np.abs(im / self.r9) - p.inactive_tol
            else:
                self.inactive = np.abs(np.arctan2(im, ux * c + uy * s)) - p.inactive_tol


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
    stroke_ends : {"variables", "solved"}
        "variables" (default): eqs. 9–14 are constraints on the 19 design variables,
        as in the paper.  "solved": per design, θ2^1 and θ2^6 are moved to the
        crank angles nearest them where A, B, E are collinear (eqs. 13–14) and r6,
        r7 are those that put the thigh at ``flexion_deg`` there (eqs. 9–12), in
        closed form (:mod:`~mechsynth.problems.knee_ends`); the design vector
        loses r6 and r7 (17 variables), :meth:`full_design` gives the paper's 19,
        and the constraints of eqs. 9–14 stay as the check.  Six-bar with
        ``inactive_joints="collinear"`` only.
    timing : {"variables", "solved"}
        "variables" (default): the crank angles θ2², …, θ2⁵ of the inner points
        are design variables.  "solved" (with ``stroke_ends="solved"``): an
        optimiser that reads ``search_view()`` searches the other 13 variables
        and solves those four per design, in stroke order, as the closest points
        of the ICR along the stroke
        (:class:`~mechsynth.problems.knee_timing.KneeTimingView`); the design
        vector, the result and the report are the 17-variable problem's.
    suite : mapping, optional
        The knee suite's leg, alignment and metric settings
        (:class:`~mechsynth.problems.knee_suite.KneeSuiteSettings`, keys as its
        attributes: ``body_height_mm``, ``alignment_offset_mm``, ``hip_moment_Nm``,
        ``envelope``, ``gait``, …).  Defaults: the thigh link ``thigh`` (E–G; the
        four-bar's ``coupler``), the shank ``ground``, the flexion sign of
        ``flexion_deg``.  Used by :meth:`report` always, by :meth:`evaluate` only
        when ``suite_constraints`` or a suite ``objective`` term is set.
    suite_constraints : mapping, optional
        Knee-suite constraints (:data:`~mechsynth.problems.knee_suite.SUITE_CONSTRAINTS`):
        ``alpha_min_mm``, ``zone_margin_min_mm``, ``flexion_min_deg``,
        ``clearance_gain_min_mm``, ``toe_clearance_min_mm``, ``gait_rms_max_mm``,
        ``envelope = true``.
        Off by default (the seed problem).
    objective : str or mapping, optional
        ``"polode"`` (default, also for None: seed 000's Σ|ICR − P_d|²), another term of
        :data:`~mechsynth.problems.knee_suite.OBJECTIVE_TERMS`, or a weighted sum
        ``{term: weight}`` (each term minimised, in its own unit).  ``"gait"``
        (with ``suite.gait``; ``mechsynth run knee --targets gait``) replaces
        Radcliffe's six points by the normative gait's stance load lines: the RMS
        distance (mm) of the ICR, at each stance sample's knee flexion, from the
        line from the foot's contact to the hip
        (:func:`~mechsynth.problems.knee_suite._stance_load_lines`).

    Raises
    ------
    ValueError
        On any invalid setting (the message names the setting and what is allowed).
    """

    periodic_angles = True  # every theta* enters only through cos/sin (tests)

    name: ClassVar[str] = "knee"
    length_unit = "mm"
    #: report(): polode samples farther than this factor times the farthest
    #: target (from the origin) are dropped from the drawn curves.
    polode_clip_factor: ClassVar[float] = 5.0
    #: :meth:`evaluate` keeps each (positions, designs) array of a chunk near this
    #: many values: the program places every joint at every position, and beyond
    #: ~200 designs × 46 positions its arrays outgrow the cache (measured: chunks of
    #: 300 or 512 designs evaluate 20–40 % fewer designs/s than chunks of 200).
    chunk_values: ClassVar[int] = 9_200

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
        stroke_ends: str = "variables",
        timing: str = "variables",
        suite: Mapping[str, Any] | KneeSuiteSettings | None = None,
        suite_constraints: Mapping[str, Any] | None = None,
        objective: str | Mapping[str, float] | None = None,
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
        if stroke_ends not in STROKE_ENDS:
            raise ValueError(f"knee: setting 'stroke_ends' must be one of "
                             f"{', '.join(STROKE_ENDS)}, got {stroke_ends!r}")
        if stroke_ends == "solved" and (self.fourbar or inactive_joints != "collinear"):
            raise ValueError(
                "knee: setting 'stroke_ends' = 'solved' solves eqs. 9-14 (the inactive "
                "joints read as A, B, E collinear, and the flexion), so it needs the six-bar "
                "and inactive_joints = 'collinear'; got formulation "
                f"{formulation!r}, inactive_joints {inactive_joints!r}")
        #: "solved": θ2^1, θ2^6 and r6, r7 solved per design (:mod:`.knee_ends`)
        self.stroke_ends = stroke_ends
        if timing not in ("variables", "solved"):
            raise ValueError("knee: setting 'timing' must be 'variables' or 'solved', got "
                             f"{timing!r}")
        if timing == "solved" and stroke_ends != "solved":
            raise ValueError("knee: setting 'timing' = 'solved' solves the inner points' crank "
                             "angles along the solved stroke: it needs stroke_ends = 'solved'")
        #: "solved": θ2^2 … θ2^5 solved per design by :meth:`search_view`
        self.timing = timing

        n_len = 4 if self.fourbar else 10
        self.variables = FOURBAR_VARIABLES if self.fourbar else VARIABLES
        #: number of leading variables that are the program's design columns
        self._ncols = n_len + 3
        #: position of theta2_1 … theta2_6 in the design vector
        self._th2 = slice(n_len + 3, n_len + 3 + N_POINTS)
        lo = [0.0] * n_len + [-self.pivot_box, -self.pivot_box, 0.0] + [0.0] * N_POINTS
        hi = [self.length_max] * n_len + [self.pivot_box, self.pivot_box, TWO_PI] + [TWO_PI] * 6
        #: the 19 (four-bar: 13) variables of the paper's design vector, which the
        #: evaluation, reports and pictures read (:meth:`full_design`)
        self.full_variables = self.variables
        #: columns of the full vector that are design variables (all but r6, r7 when
        #: the stroke ends are solved)
        self._keep = np.array([i for i, v in enumerate(self.full_variables)
                               if not (self.stroke_ends == "solved" and v in ("r6", "r7"))])
        self.variables = tuple(self.full_variables[i] for i in self._keep)
        self.lower = np.array(lo)[self._keep]
        self.upper = np.array(hi)[self._keep]
        #: the compiled description (:func:`knee_program`): every position this problem reads
        self.program = knee_program(self.sigma, self.tau, self.fourbar)
        if self.program.columns != self.full_variables[: self._ncols]:  # pragma: no cover
            raise RuntimeError(f"knee: the description's columns {self.program.columns} are not "
                               f"the problem's variables {self.full_variables[: self._ncols]}")
        #: the coupler link whose ICR relative to the ground is the objective
        self.coupler = _LOWER_LINKS[COUPLER] if self.fourbar else COUPLER
        self._suite_settings(suite, suite_constraints, objective)
        self.constraint_set = ConstraintSet(self.declared())
        self.constraints = self.constraint_set.columns
        # e^{-j·target} of the two flexion constraints, as cos and sin (2, 1)
        rot = np.exp(-1j * np.radians(np.array(self.flexion_deg)))
        self._flex_cos = rot.real[:, None]
        self._flex_sin = rot.imag[:, None]
        # the same, and the targets, as the compiled pass reads them (knee_kernel)
        self._fcos = np.ascontiguousarray(rot.real)
        self._fsin = np.ascontiguousarray(rot.imag)
        self._tx = np.ascontiguousarray(self.targets.real)
        self._ty = np.ascontiguousarray(self.targets.imag)
        # k/(K + 1), k = 1 … K: where the samples lie inside each increment of the stroke
        self._stroke_frac = np.arange(1, self.stroke_samples + 1) / (self.stroke_samples + 1)
        # the precision points, and K angles inside each of the five increments
        positions = N_POINTS + (N_POINTS - 1) * self.stroke_samples * self.upper_along_stroke
        self.chunk_size = int(np.clip(self.chunk_values // positions, 64, 512))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickled as its settings (the declarations hold closures); ``chunk_size`` kept."""
        return (_rebuild, (self.settings(), self.chunk_size))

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
            **({"stroke_ends": self.stroke_ends} if self.stroke_ends != "variables" else {}),
            **({"timing": self.timing} if self.timing != "variables" else {}),
            # the knee suite's settings only where they are given (the seed problem's
            # settings stay as they were)
            **({"suite": self._suite_given} if self._suite_given is not None else {}),
            **({"suite_constraints": dict(self.suite_constraints)}
               if self.suite_constraints else {}),
            **({"objective": dict(self.objective)} if self.objective != {"polode": 1.0}
               else {}),
        }

    # ----------------------------------------------------------- knee suite
    def _suite_settings(self, suite: Any, cons: Any, objective: Any) -> None:
        """Validate the knee suite's settings, constraints and objective (one message each)."""
        fl = self.flexion_deg
        defaults = {"thigh_link": _LOWER_LINKS["BCE"] if self.fourbar else "thigh",
                    "flexion_sign": 1 if fl[1] >= fl[0] else -1}
        if isinstance(suite, KneeSuiteSettings):
            self.suite = suite
            self._suite_given: dict[str, Any] | None = suite.to_dict()
        else:
            self.suite = KneeSuiteSettings.from_mapping(suite, **defaults)
            self._suite_given = None if suite is None else _jsonable(dict(suite))
        for key in ("thigh_link", "shank_link"):
            name = getattr(self.suite, key)
            if name not in self.program.links:
                raise ValueError(f"knee: setting 'suite': '{key}' = {name!r} is not a link of "
                                 f"the knee (links: {', '.join(self.program.links)})")
        ref = self.suite.knee_reference
        if isinstance(ref, str) and ref != "shank" and ref not in self.program.joints:
            raise ValueError(f"knee: setting 'suite': 'knee_reference' = {ref!r} must be "
                             f"'shank', a joint ({', '.join(self.program.joints)}) or [x, y]")
        if cons is None:
            cons = {}
        if not isinstance(cons, Mapping):
            raise ValueError("knee: setting 'suite_constraints' must be a table "
                             f"{{{', '.join(SUITE_CONSTRAINTS)}}}, got {cons!r}")
        out: dict[str, Any] = {}
        for k, v in cons.items():
            if k not in SUITE_CONSTRAINTS:
                raise ValueError(f"knee: setting 'suite_constraints' has unknown key {k!r}; "
                                 f"allowed: {', '.join(SUITE_CONSTRAINTS)}")
            if k == "envelope":
                if not isinstance(v, bool | np.bool_):
                    raise ValueError("knee: setting 'suite_constraints': 'envelope' must be "
                                     f"true or false, got {v!r}")
                if v and self.suite.envelope is None:
                    raise ValueError("knee: setting 'suite_constraints': 'envelope' needs "
                                     "suite.envelope (a rectangle or polygon)")
                if v:
                    out[k] = True
                continue
            out[k] = finite_setting("knee", f"suite_constraints.{k}", v)
            if k in ("toe_clearance_min_mm", "gait_rms_max_mm") and self.suite.gait is None:
                raise ValueError(f"knee: setting 'suite_constraints': {k!r} "
                                 "needs suite.gait (a hip/knee trajectory with its source)")
        self.suite_constraints: dict[str, Any] = out
        if objective is None:
            objective = "polode"
        if isinstance(objective, str):
            objective = {objective: 1.0}
        if not isinstance(objective, Mapping) or not objective:
            raise ValueError("knee: setting 'objective' must be a term "
                             f"({', '.join(OBJECTIVE_TERMS)}) or a table {{term = weight}}, "
                             f"got {objective!r}")
        obj: dict[str, float] = {}
        for k, w in objective.items():
            if k not in OBJECTIVE_TERMS:
                raise ValueError(f"knee: setting 'objective' has unknown term {k!r}; allowed: "
                                 f"{', '.join(OBJECTIVE_TERMS)}")
            wv = finite_setting("knee", f"objective.{k}", w)
            if wv < 0.0:
                raise ValueError(f"knee: setting 'objective': the weight of {k!r} must be "
                                 f">= 0, got {w!r}")
            obj[k] = wv
        if not any(v > 0.0 for v in obj.values()):
            raise ValueError("knee: setting 'objective': at least one weight must be > 0, "
                             f"got {objective!r}")
        for k in GAIT_TERMS:
            if k in obj and self.suite.gait is None:
                raise ValueError(f"knee: setting 'objective': {k!r} needs suite.gait "
                                 "(a hip/knee trajectory with its source, e.g. "
                                 "\"schwartz2008\")")
        g = self.suite.gait
        if g is not None and ("gait" in obj or "gait_rms_max_mm" in out) and not np.any(
                g.cycle_pct < g.swing_from_pct):
            raise ValueError("knee: the gait load lines need stance samples: suite.gait has "
                             f"none before swing_from_pct = {g.swing_from_pct:g} %")
        self.objective = obj
        #: True when :meth:`evaluate` computes the knee suite (a suite constraint or term)
        self.suite_active = bool(out) or set(obj) != {"polode"}

    def knee_suite(self, X: ArrayLike, keep_joints: bool = False) -> SuiteResult:
        """The knee suite of designs ``X`` (n, dim): full extension at θ2¹, flexion from it.

        See :mod:`~mechsynth.problems.knee_suite`; the thigh and shank links and
        the leg come from the ``suite`` setting.
        """
        return self._suite_of(self.full_design(np.atleast_2d(np.asarray(X, dtype=float))),
                              keep_joints)

    def _suite_of(self, F: NDArray[np.float64], keep_joints: bool = False,
                  terms: Sequence[str] | None = None) -> SuiteResult:
        """:meth:`knee_suite` of full design vectors (:meth:`full_design`); with
        ``terms``, only what those objective terms and the suite constraints read
        (:meth:`_suite_upto`), for an evaluation."""
        if terms is None:
            return knee_suite(self.program, F[:, : self._ncols], F[:, self._th2.start],
                              self.suite, keep_joints=keep_joints)
        return knee_suite(self.program, F[:, : self._ncols], F[:, self._th2.start],
                          self.suite, keep_joints=keep_joints,
                          upto_deg=self._suite_upto(terms), transmission=False)

    def _suite_upto(self, terms: Sequence[str]) -> float | None:
        """The largest flexion (deg) of the suite's grid that ``terms`` and the suite
        constraints read; None: the whole grid (the envelope reads every column).
        No objective term or suite constraint reads the transmission's flexion."""
        st = self.suite
        reads = {"stability": st.stability_range_deg[1], "alpha_min_mm": st.stability_range_deg[1],
                 "zone": st.zone_range_deg[1], "zone_margin_min_mm": st.zone_range_deg[1],
                 "clearance": st.swing_flexion_deg,
                 "clearance_gain_min_mm": st.swing_flexion_deg,
                 "flexion": 0.0, "flexion_min_deg": 0.0, "gait": 0.0, "gait_rms_max_mm": 0.0,
                 "polode": 0.0}
        if st.gait is not None:
            reads["toe_clearance"] = reads["toe_clearance_min_mm"] = max(
                0.0, float(np.max(st.gait.knee_flexion_deg)))
        upto = 0.0
        for k in (*terms, *self.suite_constraints):
            if k not in reads:  # height, envelope: every column
                return None
            upto = max(upto, reads[k])
        return upto

    def _objective_of(self, pop: _Population) -> NDArray[np.float64]:
        """The weighted objective of :attr:`objective` (each term minimised)."""
        su: SuiteResult | None = getattr(pop, "suite", None)
        f = np.zeros(pop.n)
        for k, w in self.objective.items():
            if w == 0.0:
                continue
            if k == "polode":
                v = pop.f
            else:
                assert su is not None
                v = _objective_term(su, k)
            f = f + w * v
        return np.where(np.isfinite(f), f, np.inf)

    # ---------------------------------------------------------- constraints
    def declared(self) -> list[Declared]:
        """Every constraint of this instance, declared once, in column order.

        Each :class:`~mechsynth.problems.constraints.Declared` names its column(s),
        kind, source (seed 000's equation, or what it adds to the paper), unit,
        description and the function computing it from one population's
        kinematics (see the module docstring for the readings).
        """
        D = Declared
        m = self.grashof_margin
        out: list[Declared] = [
            D("grashof_order_1", "infeasible", "seed 000 eq. 2", "mm",
              f"r2 - r3 + {m:g} <= 0 (mm): crank shorter than coupler",
              lambda c: c.r2 - c.r3 + m),
            D("grashof_order_2", "infeasible", "seed 000 eq. 2", "mm",
              f"r3 - r4 + {m:g} <= 0 (mm): coupler shorter than rocker",
              lambda c: c.r3 - c.r4 + m),
            D("grashof_order_3", "infeasible", "seed 000 eq. 2", "mm",
              f"r4 - r1 + {m:g} <= 0 (mm): rocker shorter than ground",
              lambda c: c.r4 - c.r1 + m),
            D("grashof_sum", "infeasible", "seed 000 eq. 3", "mm",
              f"r1 + r2 - r3 - r4 + {m:g} <= 0 (mm): Grashof crank-rocker",
              lambda c: c.r1 + c.r2 - c.r3 - c.r4 + m),
        ]
        if not self.fourbar:
            out += [
                D("triangle_bce", "imaginary", "seed 000 eq. 4", "mm",
                  "ternary BCE (r3, r5, r9) exists: longest side minus the two others (mm)",
                  lambda c: triangle_margin(c.r3, c.r5, c.r9)),
                D("triangle_cdf", "imaginary", "seed 000 eq. 5", "mm",
                  "ternary CDF (r4, r8, r10) exists: longest side minus the two others (mm)",
                  lambda c: triangle_margin(c.r4, c.r8, c.r10)),
            ]
        if self.transmission != "off":
            out += [
                D("transmission_min", "infeasible", "seed 000 eq. 6", "rad",
                  "pi/4 - mu (rad), mu at theta2 = theta1 (BD = |r1 - r2|)",
                  lambda c: 0.25 * np.pi - c.mu),
                D("transmission_max", "infeasible", "seed 000 eq. 6", "rad",
                  "mu - 3pi/4 (rad), mu at theta2 = theta1 (BD = |r1 - r2|)",
                  lambda c: c.mu - 0.75 * np.pi),
            ]
        if self.transmission == "both":
            out += [
                D("transmission_opposite_min", "infeasible", "seed 000 eq. 6 (other extreme)",
                  "rad", "pi/4 - mu (rad), mu at theta2 = theta1 + pi (BD = r1 + r2)",
                  lambda c: 0.25 * np.pi - c.mu_opposite),
                D("transmission_opposite_max", "infeasible", "seed 000 eq. 6 (other extreme)",
                  "rad", "mu - 3pi/4 (rad), mu at theta2 = theta1 + pi (BD = r1 + r2)",
                  lambda c: c.mu_opposite - 0.75 * np.pi),
            ]
        out += [
            D(f"assembly_lower[{i}]", "imaginary", "seed 000 eqs. 7-8", "mm^4",
              f"-radicand of the lower loop ABCD at precision point {i} (mm^4)",
              lambda c, i=i: c.lower_at_points[i - 1])
            for i in range(1, N_POINTS + 1)
        ]
        if not self.fourbar:
            out += [
                D(f"assembly_upper[{i}]", "imaginary", "seed 000 eqs. 7-8 (upper loop, sec. 3.3.2)",
                  "mm^4", f"-radicand of the upper loop CEFG at precision point {i} (mm^4)",
                  lambda c, i=i: c.upper_at_points[i - 1])
                for i in range(1, N_POINTS + 1)
            ]
            f1, f6 = self.flexion_deg
            tol = self.flexion_tol
            out += [
                D("flexion_extension", "infeasible", "seed 000 eqs. 9, 11", "rad",
                  f"|theta6 - {f1:g} deg| - {tol:g} (rad) at point 1, theta6 = angle(G - E)",
                  lambda c: c.flexion[0]),
                D("flexion_max", "infeasible", "seed 000 eqs. 10, 12", "rad",
                  f"|theta6 - {f6:g} deg| - {tol:g} (rad) at point 6, theta6 = angle(G - E)",
                  lambda c: c.flexion[1]),
            ]
            itol = self.inactive_tol
            ends = ((0, 1, 13), (1, N_POINTS, 14))  # (row of c.inactive, point, equation)
            if self.inactive_joints == "collinear":
                out += [
                    D(f"inactive_joint[{i}]", "infeasible",
                      f"seed 000 eq. {eq} (collinear reading)", "",
                      f"|sin(theta9 - theta2)| - {itol:g} at point {i}: A, B, E collinear",
                      lambda c, row=row: c.inactive[row])
                    for row, i, eq in ends
                ]
            elif self.inactive_joints == "literal":
                out += [
                    D(f"inactive_joint[{i}]", "infeasible", f"seed 000 eq. {eq} (as printed)",
                      "rad",
                      f"|wrap(theta9 - theta2)| - {itol:g} (rad) at point {i}: theta9 = theta2",
                      lambda c, row=row: c.inactive[row])
                    for row, i, eq in ends
                ]
        if self.ordered_stroke:
            out += [
                D("stroke_one_direction", "infeasible", "ordered stroke (not in the paper)", "rad",
                  "total backward crank travel between successive points in the stroke's "
                  "direction (rad); 0 when theta2^1..theta2^6 run one way",
                  lambda c: c.stroke[2]),
                D("stroke_within_turn", "infeasible", "ordered stroke (not in the paper)", "rad",
                  "sum |increments| - 2pi (rad): the stroke stays within one crank turn",
                  lambda c: c.stroke[3] - TWO_PI),
            ]
        if self.upper_along_stroke:
            k = self.stroke_samples
            out += [
                D("stroke_assembly_lower", "imaginary",
                  "eqs. 7-8 along the stroke (not in the paper)", "mm^4",
                  f"-min radicand of the lower loop at {k} angles inside each increment (mm^4)",
                  lambda c: -c.rad_c[N_POINTS:].min(axis=0)),
                D("stroke_assembly_upper", "imaginary",
                  "eqs. 7-8 along the stroke (not in the paper)", "mm^4",
                  f"-min radicand of the upper loop at {k} angles inside each increment (mm^4)",
                  lambda c: -c.rad_g[N_POINTS:].min(axis=0)),
            ]
        return out + self._declared_suite()

    def _declared_suite(self) -> list[Declared]:
        """The knee suite's constraints of :attr:`suite_constraints`, declared once."""
        D = Declared
        c = self.suite_constraints
        st = self.suite
        out: list[Declared] = []
        if "alpha_min_mm" in c:
            v = c["alpha_min_mm"]
            r0, r1 = st.stability_range_deg
            out.append(D("knee_stability", "infeasible",
                         "alignment stability, Radcliffe 1977 (issue 12)", "mm",
                         f"{v:g} - min alpha over {r0:g}-{r1:g} deg flexion <= 0 (mm): the ICR "
                         f"at least {v:g} mm posterior of the TKA line",
                         lambda p, v=v: v - p.suite.stability()))
        if "zone_margin_min_mm" in c:
            v = c["zone_margin_min_mm"]
            r0, r1 = st.zone_range_deg
            out.append(D("knee_zone", "infeasible",
                         "zone of voluntary control, Radcliffe 1977", "mm",
                         f"{v:g} - min margin to the zone over {r0:g}-{r1:g} deg flexion <= 0 "
                         f"(mm); hip moment {st.hip_moment_Nm:g} N m, body {st.body_mass_kg:g} kg",
                         lambda p, v=v: v - p.suite.zone()))
        if "flexion_min_deg" in c:
            v = c["flexion_min_deg"]
            out.append(D("knee_flexion", "infeasible", "flexion range (issue 12)", "deg",
                         f"{v:g} - maximum flexion <= 0 (deg): assembled, before a dead point",
                         lambda p, v=v: v - p.suite.max_flexion_deg))
        if "clearance_gain_min_mm" in c:
            v = c["clearance_gain_min_mm"]
            out.append(D("knee_clearance_gain", "infeasible",
                         "toe clearance against a single-axis knee (issue 12)", "mm",
                         f"{v:g} - shortening gain at {st.swing_flexion_deg:g} deg flexion <= 0 "
                         "(mm)", lambda p, v=v: v - p.suite.clearance_gain()))
        if "toe_clearance_min_mm" in c:
            v = c["toe_clearance_min_mm"]
            src = st.gait.source if st.gait is not None else ""
            out.append(D("knee_toe_clearance", "infeasible",
                         f"toe clearance in swing, trajectory: {src}", "mm",
                         f"{v:g} - minimum toe clearance in swing <= 0 (mm)",
                         lambda p, v=v: v - p.suite.toe_clearance_min))
        if "gait_rms_max_mm" in c:
            v = c["gait_rms_max_mm"]
            src = st.gait.source if st.gait is not None else ""
            out.append(D("knee_gait_load_lines", "infeasible",
                         f"stance load lines through the ICR, Radcliffe 1994; trajectory: {src}",
                         "mm", f"RMS offset of the ICR from the stance load lines - {v:g} <= 0 "
                         f"(mm; less a margin of {st.gait_margin_mm:g} mm)",
                         lambda p, v=v: p.suite.gait_rms - v))
        if c.get("envelope"):
            out.append(D("knee_envelope", "infeasible", "envelope (issue 12)", "mm",
                         "largest distance of a joint outside the envelope over the flexion "
                         "<= 0 (mm, anatomical frame about the knee reference)",
                         lambda p: p.suite.env_fit))
        return out

    # ----------------------------------------------------------- evaluation
    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Objective and constraint block of a population (see the module docstring).

        One call of the compiled description at the six precision points (and,
        with ``upper_along_stroke``, at the ``5·K`` angles inside the stroke),
        then the declared constraints.
        """
        if self.stroke_ends == "solved":
            X = self._full_block(X)
        with np.errstate(**_QUIET):
            pop = _Population(self, X)
            if not self.suite_active:
                return pop.f, self.constraint_set.evaluate(pop, pop.n)
            pop.suite = self._suite_of(X, terms=list(self.objective))
            return self._objective_of(pop), self.constraint_set.evaluate(pop, pop.n)

    def evaluate_terms(self, X: ArrayLike, terms: Sequence[str]) -> tuple[
            NDArray[np.float64], Evaluation]:
        """Several objective terms of a population at once, for a multi-objective search.

        Parameters
        ----------
        X : array_like (n, dim)
            Designs.
        terms : sequence of str
            Terms of :data:`~mechsynth.problems.knee_suite.OBJECTIVE_TERMS`, each
            minimised in its own unit (``polode``: eq. 18 summed over the six
            points, mm²; ``stability``: −least α, mm; …).

        Returns
        -------
        F : ndarray (n, len(terms))
            The terms; +inf where a term cannot be computed (never a NaN that wins).
        evaluation : Evaluation
            The constraint block of :meth:`evaluate` (its ``f`` is this problem's
            own objective), from the same kinematics.
        """
        terms = list(terms)
        bad = [t for t in terms if t not in OBJECTIVE_TERMS]
        if bad or not terms:
            raise ValueError(f"knee: objective term(s) {bad or terms!r} unknown; allowed: "
                             f"{', '.join(OBJECTIVE_TERMS)}")
        for k in GAIT_TERMS:
            if k in terms and self.suite.gait is None:
                raise ValueError(f"knee: objective term {k!r} needs suite.gait "
                                 "(a hip/knee trajectory, e.g. \"schwartz2008\")")
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, "
                              f"got {X.shape[1]}")
        need_suite = self.suite_active or any(t != "polode" for t in terms)
        Fs, fs, gs = [], [], []
        for i in range(0, max(X.shape[0], 1), self.chunk_size):
            Xc = self._full_block(X[i: i + self.chunk_size])
            with np.errstate(**_QUIET):
                pop = _Population(self, Xc)
                if need_suite:
                    pop.suite = self._suite_of(Xc, terms=[*self.objective, *terms])
                cols = [pop.f if t == "polode" else _objective_term(pop.suite, t)
                        for t in terms]
                Fs.append(np.column_stack(cols) if cols else np.zeros((pop.n, 0)))
                fs.append(self._objective_of(pop) if need_suite else pop.f)
                gs.append(self.constraint_set.evaluate(pop, pop.n))
        F = np.concatenate(Fs)
        F = np.where(np.isfinite(F), F, np.inf)
        return F, Evaluation(np.concatenate(fs), np.concatenate(gs), self.imaginary_mask)

    @staticmethod
    def term_label(term: str) -> str:
        """What a designer calls an objective term (:data:`~.knee_suite.TERM_DISPLAY`)."""
        return TERM_DISPLAY[term][0]

    @staticmethod
    def term_unit(term: str) -> str:
        """The unit of :meth:`term_value`."""
        return TERM_DISPLAY[term][1]

    @staticmethod
    def term_sense(term: str) -> str:
        """``"lower"`` or ``"higher"``: which way :meth:`term_value` is better."""
        return TERM_DISPLAY[term][3]

    def term_value(self, term: str, value: float) -> float:
        """An objective term's value as a designer reads it: the polode's RMS distance
        ``sqrt(Σ|ICR − P_d|² / 6)`` (mm), α, margins, flexion and gains with their
        own sign (higher is better), the system height as it is; NaN if not finite."""
        if not math.isfinite(value):
            return math.nan
        if term == "polode":
            return math.sqrt(max(value, 0.0) / len(self.targets))
        return TERM_DISPLAY[term][2] * value

    # --------------------------------------------------------------- report
    def _design(self, x: ArrayLike) -> NDArray[np.float64]:
        """One design as the full vector (:meth:`full_design`), its size checked."""
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.size != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, got {x.size}")
        return self.full_design(x)

    # ------------------------------------------------------------ stroke ends
    def _full_block(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Designs (n, dim) as full vectors (n, 19): with ``stroke_ends="solved"``
        θ2^1, θ2^6 at the collinear crank angles and r6, r7 from the flexion
        (:func:`~mechsynth.problems.knee_ends.solve_stroke_ends`); else ``X``."""
        if self.stroke_ends != "solved":
            return X
        n = X.shape[0]
        F = np.empty((n, len(self.full_variables)))
        F[:, self._keep] = X
        F[:, 5:7] = 0.5 * self.length_max  # not read by the solve (E, F need neither)
        th = self._th2
        t1, t6, r6, r7 = solve_stroke_ends(self.program, F[:, : self._ncols],
                                           F[:, [th.start, th.stop - 1]], self.flexion_deg,
                                           (0.0, self.length_max))
        F[:, th.start] = t1
        F[:, th.stop - 1] = t6
        F[:, 5] = r6
        F[:, 6] = r7
        return F

    def design_vector(self, design: Mapping[str, Any], where: str = "design") -> np.ndarray:
        """:meth:`Problem.design_vector`, saying what to do with a solved-ends design."""
        try:
            return super().design_vector(design, where)
        except DesignError as e:
            if (self.stroke_ends == "variables" and isinstance(design, Mapping)
                    and {"r6", "r7"}.isdisjoint(design)
                    and set(design) == set(self.variables) - {"r6", "r7"}):
                raise DesignError(
                    f"{e} (a design of the knee with its stroke ends solved, the default of "
                    "'mechsynth run knee': evaluate it with --stroke-ends solved, or pass its "
                    "result.json, which carries its settings)") from None
            raise

    def search_view(self) -> Any:
        """With ``timing = "solved"``: the problem over its variables less θ2², …, θ2⁵,
        those solved per design (:class:`~mechsynth.problems.knee_timing.KneeTimingView`);
        else None."""
        if self.timing != "solved":
            return None
        from .knee_timing import KneeTimingView

        return KneeTimingView(self)

    @property
    def strata(self) -> tuple[int, ...] | None:
        """Configuration variables an optimiser may stratify its restarts over
        (:mod:`mechsynth.algorithms.lshade`, "Stratified restarts").

        The four-bar formulation: ``x0``, the crank pivot's anterior–posterior
        position.  Its two best basins lie in different quarters of the pivot box
        (9.647 mm at x0 = 33 mm, held by r3 = r4; 9.536 mm, the best known, at x0 =
        50 mm), and a population from the whole box settles in the first (10 of 10
        seeds); with four x0 sectors every seed measured reached the second (README,
        "Reliability").  The six-bar: none.
        """
        return (self.variables.index("x0"),) if self.fourbar else None

    @property
    def polode_free_variables(self) -> tuple[str, ...]:
        """Variables that the polode objective (eq. 18) does not read and that can move alone.

        With ``stroke_ends="solved"``: r8 and r10, the sides of the ternary link CDF,
        which place F, i.e. only the upper loop (whose r6, r7 are solved from it):
        the lower four-bar, E and so the collinear crank angles do not move.  A Pareto
        set searches them around its feasibility anchor (:mod:`mechsynth.pareto`).  Else
        none: with eqs. 9–14 as constraints r6, r7, r8 and r10 can move only together.
        """
        return ("r8", "r10") if self.stroke_ends == "solved" else ()

    def full_design(self, X: ArrayLike) -> NDArray[np.float64]:
        """Designs as the paper's full vectors ``r1 … r10, x0, y0, theta1, theta2_1 … 6``.

        With ``stroke_ends="variables"`` (the default) a copy of ``X``; with
        ``"solved"`` (17 variables: no r6, r7) θ2^1 and θ2^6 are moved to the crank
        angles where A, B, E are collinear nearest to them (eqs. 13–14) and r6, r7
        are those that put the thigh at ``flexion_deg`` there (eqs. 9–12), in closed
        form (:mod:`~mechsynth.problems.knee_ends`).  Shape kept: (d,) or (k, d).
        """
        X = np.asarray(X, dtype=float)
        one = X.ndim == 1
        X2 = np.atleast_2d(X)
        if X2.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, "
                              f"got {X2.shape[1]}")
        with np.errstate(**_QUIET):
            out = self._full_block(X2).copy()
        return out[0] if one else out

    def _motion(self, x: NDArray[np.float64], theta2: ArrayLike) -> Motion:
        """The program for one design ``x`` at crank angles ``theta2`` (p,): arrays (1, p)."""
        return self.program(x[None, : self._ncols], np.asarray(theta2, dtype=float).reshape(-1))

    def stroke_angles(self, x: ArrayLike, per_increment: int = 24) -> NDArray[np.float64]:
        """Crank angles from θ2^1 to θ2^6 along the stroke (as :func:`stroke_increments`)."""
        return self._stroke_path(self._design(x)[self._th2], per_increment)

    @staticmethod
    def _stroke_path(th2: NDArray[np.float64], per_increment: int = 24) -> NDArray[np.float64]:
        delta = stroke_increments(th2)[0]
        s = np.arange(per_increment) / per_increment
        path = (th2[:-1, None] + delta[:, None] * s[None, :]).reshape(-1)
        return np.append(path, th2[0] + delta.sum())

    def _curve_segments(
        self, z: NDArray[np.complex128], breaks: NDArray[np.bool_], closed: bool
    ) -> list[list[tuple[float, float]]]:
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
        return [[(float(z[i].real), float(z[i].imag)) for i in s] for s in segs if len(s) > 1]

    def _icr_curve(self, m: Motion, closed: bool,
                   name: str) -> dict[str, list[tuple[float, float]]]:
        """The ICR of one design's motion as named polylines, split at gaps and at infinity."""
        px, py, cross = _motion_icr(m)
        ok = m.assembled[0]
        z = np.where(ok, _complex(px[0], py[0]), complex(np.nan, np.nan))
        sgn = np.sign(cross[0])
        brk = ~ok | (sgn != np.roll(sgn, 1))
        return {name if i == 0 else f"{name}_{i + 1}": seg
                for i, seg in enumerate(self._curve_segments(z, brk, closed=closed))}

    def _pose(self, m: Motion, j: int, theta2: float, label: str) -> Pose:
        """Position ``j`` of a one-design motion as a report pose: the placed joints and
        every link of the description by name.  The ICR is not a joint (it lies far
        from the linkage): it is the pose's generated point in ``points``."""
        joints = {}
        for k in self.program.joints:
            xv, yv = float(m.x[k][0, j]), float(m.y[k][0, j])
            if math.isfinite(xv) and math.isfinite(yv):
                joints[k] = (xv, yv)
        return Pose(joints=joints, links=dict(self.program.links), ground=self.program.ground,
                    input=theta2, label=label)

    def report(self, x: ArrayLike) -> DesignReport:
        """The typed report of one design (:class:`~mechsynth.problems.report.DesignReport`).

        * ``metrics`` (headline ``rms``): ``objective`` = f of :meth:`evaluate`
          (Σd², mm²), ``rms`` = sqrt(f/6), mean and max distance (mm),
          ``seed_error`` (eq. 19 with ``n_individuals``), the transmission angles of
          eq. 6 at both extremes (deg) and, for the six-bar, θ6 at points 1 and 6
          (deg);
        * ``points``: the targets (Table 1) paired with the ICRs at θ2^1 … θ2^6
          (None where the ICR is not finite);
        * ``curves``: ``polode``, ``polode_2`` …: the ICR over a full crank turn in
          1° steps, split where the linkage is not assembled, where the ICR passes
          through infinity and where it is farther than ``polode_clip_factor`` × the
          farthest target; ``stroke`` …: the ICR along the stroke θ2^1 → θ2^6;
        * ``poses``: ``full extension`` (point 1) and ``full flexion`` (point 6),
          every joint and link of the description by name (ground ``ground``);
        * ``constraints``: the constraint table of :meth:`evaluate`'s ``g``;
        * ``details``: ``flexion`` (θ6 vs θ2 in degrees over the assembled part of
          the turn; six-bar), ``stroke`` (θ2^i, increments, direction, backward
          travel, sweep), ``inactive_joints`` (θ9 − θ2 at points 1 and 6; six-bar),
          ``circuits``, ``assembly_ranges`` (rad) and ``assembly_ranges_deg``,
          ``settings`` and ``design``.
        """
        xr = np.asarray(x, dtype=float).reshape(-1)
        x = self._design(xr)
        ev = self.evaluate(xr[None, :])
        f = float(ev.f[0])
        th2 = x[self._th2]
        m = self._motion(x, th2)
        px, py, _ = _motion_icr(m)
        P = _complex(px[0], py[0])
        points = [PointPair.make(i + 1, (t.real, t.imag), (P[i].real, P[i].imag))
                  for i, t in enumerate(self.targets)]
        fin = math.isfinite(f)
        d = np.array([np.inf if p.distance is None else p.distance for p in points])
        r1, r2, r3, r4 = (float(v) for v in x[:4])
        metrics: dict[str, float | None] = {
            "objective": f,
            # the polode's RMS distance: of f itself when f is the polode (eq. 18)
            "rms": (math.sqrt(f / N_POINTS) if fin else math.inf) if self.objective == {
                "polode": 1.0} else (float(np.sqrt(np.mean(d ** 2))) if np.isfinite(d).all()
                                     else math.inf),
            "mean_distance": float(d.mean()) if fin else math.inf,
            "max_distance": float(d.max()) if fin else math.inf,
            "seed_error": float(seed_error(f, self.n_individuals)),
            "transmission_angle_deg": _deg(transmission_angle(r3, r4, abs(r1 - r2))),
            "transmission_angle_opposite_deg": _deg(transmission_angle(r3, r4, r1 + r2)),
        }
        units = {"objective": "mm^2", "rms": "mm", "mean_distance": "mm",
                 "max_distance": "mm", "seed_error": "mm", "transmission_angle_deg": "deg",
                 "transmission_angle_opposite_deg": "deg"}
        th6 = None
        if not self.fourbar:
            with np.errstate(**_QUIET):
                th6 = np.arctan2(m.y["G"][0] - m.y["E"][0], m.x["G"][0] - m.x["E"][0])
            metrics["flexion_1_deg"] = _deg(th6[0])
            metrics["flexion_6_deg"] = _deg(th6[-1])
            units["flexion_1_deg"] = units["flexion_6_deg"] = "deg"

        grid = TWO_PI * np.arange(360) / 360
        full = self._motion(x, grid)
        curves = self._icr_curve(full, closed=True, name="polode")
        curves.update(self._icr_curve(self._motion(x, self._stroke_path(th2)), closed=False,
                                      name="stroke"))
        poses = {"full extension": self._pose(m, 0, float(th2[0]),
                                              "full extension: precision point 1"),
                 "full flexion": self._pose(m, N_POINTS - 1, float(th2[-1]),
                                            "full flexion: precision point 6")}

        delta, direction, backward, sweep = stroke_increments(th2)
        ok = full.assembled[0]
        ranges = assembly_ranges(grid, ok)
        details: dict[str, Any] = {}
        if th6 is not None:
            with np.errstate(**_QUIET):
                t6 = np.arctan2(full.y["G"][0] - full.y["E"][0], full.x["G"][0] - full.x["E"][0])
                u = _complex(m.x["E"][0] - m.x["B"][0], m.y["E"][0] - m.y["B"][0])
                s92 = np.angle(u[[0, -1]] * np.exp(-1j * th2[[0, -1]]))  # θ9 − θ2
            details["flexion"] = {
                "unit": "deg",
                "definition": "theta6 = angle(G - E) from +x, versus the crank angle theta2",
                "theta2_theta6": [[float(a), float(b)] for a, b in
                                  zip(np.degrees(grid[ok]), np.degrees(t6[ok]), strict=True)],
                "at_points_deg": [_deg(v) for v in th6],
                "targets_deg": list(self.flexion_deg),
            }
        details["stroke"] = {
            "theta2_deg": [float(v) for v in np.degrees(th2)],
            "increments_deg": [float(v) for v in np.degrees(delta)],
            "direction": int(direction),
            "direction_meaning": "+1 counter-clockwise, -1 clockwise",
            "backward_deg": float(np.degrees(backward)),
            "sweep_deg": float(np.degrees(sweep)),
        }
        if th6 is not None:
            details["inactive_joints"] = {
                "theta9_minus_theta2_deg": [_deg(v) for v in s92],
                "reading": self.inactive_joints,
            }
        details["circuits"] = ({"sigma": self.sigma} if self.fourbar
                               else {"sigma": self.sigma, "tau": self.tau})
        details["assembly_ranges"] = [[a, b] for a, b in ranges]
        details["assembly_ranges_deg"] = [[math.degrees(a), math.degrees(b)] for a, b in ranges]
        details["settings"] = self.settings()
        details["design"] = self.design_dict(xr)
        if self.stroke_ends == "solved":
            # the paper's 19 variables, θ2^1, θ2^6, r6 and r7 as solved
            details["full_design"] = {k: float(v) for k, v in
                                      zip(self.full_variables, x, strict=True)}
        suite_metrics, suite_units, details["knee_suite"] = self._suite_report(x)
        metrics.update(suite_metrics)
        units.update(suite_units)
        notes = [f"the ICR at precision point {p.index} is not finite (the lower loop does not "
                 "assemble there, or crank and rocker are parallel)"
                 for p in points if p.generated is None]
        terms = [k for k, w in self.objective.items() if w > 0.0]
        headline = "rms"
        if terms != ["polode"]:
            units["objective"] = (TERM_DISPLAY[terms[0]][1] if len(terms) == 1
                                  else "weighted sum of the terms' units")
            if "polode" not in terms:
                notes.append("the precision points are Radcliffe's six (Table 1), shown for "
                             "comparison: the objective does not read them "
                             f"({', '.join(terms)})")
        if terms == ["gait"]:
            headline = "gait_rms_mm"
        return DesignReport(metrics=metrics, headline=headline, metric_units=units, points=points,
                            curves=curves, poses=poses,
                            constraints=constraint_rows(self.constraints, ev.g[0]),
                            notes=notes, details=details)

    #: report(): the suite metrics of the result table, in this order (unit by suffix).
    SUITE_METRICS: ClassVar[tuple[str, ...]] = (
        "alpha_0_mm", "alpha_5_mm", "alpha_10_mm", "alpha_15_mm",
        "icr_height_0_mm", "icr_height_5_mm", "icr_height_10_mm", "icr_height_15_mm",
        "zone_margin_0_mm", "zone_margin_5_mm", "zone_margin_10_mm", "zone_margin_15_mm",
        "stability_mm", "zone_min_mm", "max_flexion_deg", "transmission_flexion_deg",
        "clearance_gain_mm", "clearance_gain_max_mm", "envelope_above_mm", "envelope_below_mm",
        "system_height_mm", "envelope_outside_mm", "iso_lever_arm_mm", "toe_clearance_min_mm",
        "toe_clearance_single_axis_mm", "gait_rms_mm", "gait_offset_min_mm",
        "gait_offset_max_mm",
    )

    def _suite_report(self, x: NDArray[np.float64]) -> tuple[dict[str, float | None],
                                                              dict[str, str], dict[str, Any]]:
        """The knee suite of one design: metrics, their units and the report's details."""
        from scipy.spatial import ConvexHull, QhullError

        su = self._suite_of(x[None, :], keep_joints=True)
        st = su.settings
        summ = {k: float(v[0]) for k, v in su.summary().items()}

        def num(v: float) -> float | None:
            return v if math.isfinite(v) else None

        metrics = {k: num(summ[k]) for k in self.SUITE_METRICS if k in summ}
        units = {k: "mm" if k.endswith("_mm") else "deg" for k in metrics}
        ok = su.valid[0]
        fl = su.flexion_deg

        def curve(a: NDArray[Any]) -> list[float | None]:
            return [num(float(v)) if ok[i] else None for i, v in enumerate(a[0])]

        def pt(z: complex) -> list[float] | None:
            z = complex(z)
            return [z.real, z.imag] if math.isfinite(z.real) and math.isfinite(z.imag) else None

        def pts(z: NDArray[Any]) -> list[list[float] | None]:
            return [pt(v) if ok[i] else None for i, v in enumerate(z[0])]

        an = su.anatomical
        kr = complex(su.knee_ref[0])
        # envelope: every joint over the flexion, its box and convex hull (anatomical)
        lim = su.max_flexion_deg[0] if st.envelope_flexion_deg is None else min(
            su.max_flexion_deg[0], st.envelope_flexion_deg)
        cloud = []
        assert su.joints is not None
        keep = ok & (fl <= lim + 1e-9)
        for z in su.joints.values():
            w = an(z[0][keep][None, :], 0)[0] if keep.any() else np.empty(0, complex)
            cloud += [(c.real, c.imag) for c in w if np.isfinite(c)]
        hull: list[list[float]] = []
        hull_area = None
        if len(cloud) >= 3:
            arr = np.array(cloud)
            try:
                h = ConvexHull(arr)
                hull = arr[h.vertices].tolist()
                hull_area = float(h.volume)
            except QhullError:  # every point on a line
                hull = []
        every = max(1, round(5.0 / st.flexion_step_deg))
        poses = []
        for j in range(0, fl.size, every):
            if ok[j] and fl[j] <= lim + 1e-9:
                poses.append({"flexion_deg": float(fl[j]),
                              "joints": {k: pt(an(np.array([[z[0, j]]]), 0)[0, 0])
                                         for k, z in su.joints.items()}})
        stroke = self._stroke_path(x[self._th2], 12)
        ms = self._motion(x, stroke)
        rel = ms.link_angle(st.thigh_link)[0] - (
            0.0 if st.shank_link == "ground" else ms.link_angle(st.shank_link)[0])
        fs = st.flexion_sign * np.unwrap(rel - rel[0])
        with np.errstate(**_QUIET):
            hyper = float(-np.nanmin(fs)) if np.isfinite(fs).any() else math.nan
            rev = float(np.nanmax(fs) - fs[-1]) if np.isfinite(fs).any() else math.nan
        b = su.env_box[0]
        details: dict[str, Any] = {
            "what": "the knee suite (issue 12): mechsynth.problems.knee_suite",
            "settings": st.to_dict(),
            "frames": "shank frame = the description's frame of the shank link at full "
                      "extension (mm); 'anatomical' = [anterior, proximal] about the knee "
                      "reference point",
            "anterior": pt(su.anterior), "proximal": pt(su.proximal),
            "leg": {"knee_reference": pt(kr), "tka": pt(su.tka[0]), "hip": pt(su.hip0[0]),
                    "ankle": pt(su.ankle[0]), "heel": pt(su.heel[0]), "toe": pt(su.toe[0]),
                    "moment_arm_mm": st.moment_arm},
            "flexion_deg": fl.tolist(),
            "icr": pts(su.icr), "hip_path": pts(su.hip),
            "alpha_mm": curve(su.alpha), "icr_height_mm": curve(su.height),
            "heel_margin_mm": curve(su.heel_margin), "toe_margin_mm": curve(su.toe_margin),
            "zone_margin_mm": curve(su.zone_margin), "hip_toe_mm": curve(su.hip_toe),
            "hip_toe_single_axis_mm": curve(su.hip_toe_single), "gain_mm": curve(su.gain),
            "max_flexion_deg": num(float(su.max_flexion_deg[0])),
            "max_flexion_limit": LIMITS[int(su.limit[0])],
            "max_flexion_joint": su.limit_joint[0],
            "transmission_flexion_deg": num(float(su.transmission_flexion_deg[0])),
            "transmission_joint": su.transmission_joint[0],
            "activities": {k: {"needs_deg": v,
                               "met": bool(math.isfinite(su.max_flexion_deg[0])
                                           and su.max_flexion_deg[0] >= v),
                               "met_within_transmission": bool(
                                   math.isfinite(su.transmission_flexion_deg[0])
                                   and su.transmission_flexion_deg[0] >= v)}
                           for k, v in st.activities_deg.items()},
            "envelope": {"flexion_to_deg": num(float(lim)),
                         "box": {"anterior": [num(float(b[0])), num(float(b[1]))],
                                 "proximal": [num(float(b[2])), num(float(b[3]))]},
                         "hull": hull, "hull_area_mm2": hull_area,
                         "user": st.envelope.to_dict() if st.envelope is not None else None,
                         "outside_mm": num(float(su.env_fit[0])),
                         "fits": (bool(su.env_fit[0] <= 0.0) if st.envelope is not None
                                  and math.isfinite(su.env_fit[0]) else None),
                         "poses": poses,
                         "links": {k: list(v) for k, v in self.program.links.items()}},
            "iso10328": {"effective_knee_centre": pt(su.iso_centre[0]),
                         "effective_knee_centre_anatomical": pt(an(su.iso_centre[:1], 0)[0]),
                         "lever_arm_mm": num(float(su.iso_lever[0])),
                         "load_line_offsets_mm": list(st.load_line_offsets_mm),
                         "reading": "effective knee centre = the ICR in full extension; lever "
                                    "arm = its posterior distance from the load line (positive: "
                                    "the load extends the knee). Not a structural test; the "
                                    "standard's test offsets are not typed in."},
            "stroke": {"flexion_input_direction": int(su.direction[0]),
                       "stroke_direction": int(stroke_increments(x[self._th2])[1]),
                       "reading": "the suite flexes the knee from full extension (theta2^1) "
                                  "turning the crank the way in which flexion grows; the "
                                  "designed stroke theta2^1 -> theta2^6 may turn the other "
                                  "way, through a hyperextension",
                       "hyperextension_along_stroke_deg": num(math.degrees(hyper)),
                       "flexion_reversal_along_stroke_deg": num(math.degrees(rev))},
            "summary": {k: num(v) for k, v in summ.items()},
        }
        if su.toe_clearance is not None and st.gait is not None:
            details["gait"] = {"cycle_pct": st.gait.cycle_pct.tolist(),
                               "source": st.gait.source,
                               "swing_from_pct": st.gait.swing_from_pct,
                               "toe_clearance_mm": [num(float(v)) for v in su.toe_clearance[0]],
                               "toe_clearance_single_axis_mm": [
                                   num(float(v)) for v in su.toe_clearance_single[0]]
                               if su.toe_clearance_single is not None else None}
        if (su.gait_offset is not None and su.gait_icr is not None and su.gait_hip is not None
                and su.gait_heel_contact is not None and "gait" in details):
            heel_c = su.gait_heel_contact
            details["gait"]["load_lines"] = {
                "reading": "stance samples (before toe-off): the load line runs from the foot's "
                           "contact point (heel while the shank's distal end is forward of "
                           "vertical, toe after) to the hip; offset = the ICR's distance from "
                           "it, posterior positive (Radcliffe 1994, as seed 000 cites him: "
                           "the load line should pass through the ICR); "
                           "knee_suite._stance_load_lines",
                "cycle_pct": [float(v) for v in np.asarray(su.gait_cycle_pct)],
                "flexion_deg": [float(v) for v in np.asarray(su.gait_flexion_deg)],
                "contact": ["heel" if c else "toe" for c in heel_c],
                "offset_mm": [num(float(v)) for v in su.gait_offset[0]],
                "icr": [pt(z) for z in su.gait_icr[0]],
                "hip": [pt(z) for z in su.gait_hip[0]],
                "margin_mm": st.gait_margin_mm,
                "rms_mm": num(float(np.asarray(su.gait_rms)[0])) if su.gait_rms is not None
                else None,
            }
        return metrics, units, details

    # ------------------------------------------------------------- animation
    def cycle(self, x: ArrayLike, n_frames: int = 120) -> dict[str, Any]:
        """One design over a full crank turn, frame by frame (JSON-able, for animation).

        The turn starts at θ2^1 and runs in the stroke's direction of rotation
        (:func:`stroke_increments`), so the ICR passes the targets in order.  All
        frames come from one call of the compiled description; each frame draws
        its links as in :meth:`report`'s poses.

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
            not assemble at that angle are left out), ``links`` (the bars and the
            plates' edges, pairs of joints) and ``ternary`` (the plates), among the
            joints present, and ``point``: the ICR of the lower four-bar, or None
            where it is not finite (not assembled, or crank parallel to rocker);
            ``unit``: :attr:`length_unit`.

        Raises
        ------
        ValueError
            If ``n_frames`` is not an integer >= 1 or ``x`` has the wrong size
            (:class:`~mechsynth.problems.base.DesignError`).
        """
        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames < 1
        ):
            raise ValueError(f"knee: n_frames must be an integer >= 1, got {n_frames!r}")
        x = self._design(x)
        th2 = x[self._th2]
        direction = int(stroke_increments(th2)[1])
        angles = np.mod(th2[0] + direction * TWO_PI * np.arange(int(n_frames)) / n_frames, TWO_PI)
        m = self._motion(x, angles)
        px, py, _ = _motion_icr(m)
        xs = {k: m.x[k][0] for k in self.program.joints}
        ys = {k: m.y[k][0] for k in self.program.joints}
        bars: list[list[str]] = []
        plates: list[list[str]] = []
        for members in self.program.links.values():
            if len(members) == 2:
                bars.append(list(members))
            else:
                plates.append(list(members))
                bars += [[a, b] for a, b in zip(members, (*members[1:], members[0]), strict=True)]
        frames: list[dict[str, Any]] = []
        for j in range(angles.size):
            joints = {k: [float(xs[k][j]), float(ys[k][j])] for k in self.program.joints
                      if math.isfinite(xs[k][j]) and math.isfinite(ys[k][j])}
            ok = math.isfinite(px[0, j]) and math.isfinite(py[0, j])
            frames.append({
                "joints": joints,
                "links": [lk for lk in bars if all(q in joints for q in lk)],
                "ternary": [t for t in plates if all(q in joints for q in t)],
                "point": [float(px[0, j]), float(py[0, j])] if ok else None,
            })
        return {"angles": [float(a) for a in angles], "frames": frames, "unit": self.length_unit}


def _objective_term(su: SuiteResult, term: str) -> NDArray[np.float64]:
    """One suite term of the objective (minimised), per design; NaN where not computable."""
    if term == "stability":
        return -su.stability()
    if term == "zone":
        return -su.zone()
    if term == "flexion":
        return -su.max_flexion_deg
    if term == "clearance":
        return -su.clearance_gain()
    if term == "toe_clearance":
        v = su.toe_clearance_min
        return -v if v is not None else np.full(su.n, np.nan)
    if term == "height":
        return su.system_height()
    if term == "gait":
        return su.gait_rms if su.gait_rms is not None else np.full(su.n, np.nan)
    raise KeyError(term)  # pragma: no cover - validated in the constructor


def _jsonable(v: Any) -> Any:
    """A settings value as plain JSON types (arrays to lists, tuples to lists)."""
    if isinstance(v, Mapping):
        return {str(k): _jsonable(e) for k, e in v.items()}
    if isinstance(v, list | tuple | np.ndarray):
        return [_jsonable(e) for e in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _rebuild(settings: dict[str, Any], chunk_size: int) -> KneeProblem:
    p = KneeProblem(**settings)
    p.chunk_size = chunk_size
    return p


def _deg(v: Any) -> float | None:
    """Degrees of a finite angle (rad), None otherwise."""
    v = float(v)
    return math.degrees(v) if math.isfinite(v) else None


# ---------------------------------------------------------------- verification
def _icr_at(program: Program, x: NDArray[np.float64], t: ArrayLike) -> NDArray[np.complex128]:
    """ICR of the lower four-bar of one design at crank angles ``t`` (p,)."""
    px, py, _ = _motion_icr(program(x[None, :], np.asarray(t, dtype=float).reshape(-1)))
    return _complex(px[0], py[0])


def _closest_icr(
    program: Program, x: NDArray[np.float64], target: complex, n: int = 3600
) -> tuple[float, complex, float]:
    """Crank angle (dense sampling, then a bounded local refinement) bringing the ICR closest."""
    from scipy.optimize import minimize_scalar

    grid = TWO_PI * np.arange(n) / n
    with np.errstate(**_QUIET):
        dist = np.abs(_icr_at(program, x, grid) - target)
    dist = np.where(np.isfinite(dist), dist, np.inf)
    k = int(np.argmin(dist))
    if not np.isfinite(dist[k]):
        return math.nan, complex(math.nan, math.nan), math.inf
    h = TWO_PI / n

    def fun(t: float) -> float:
        with np.errstate(**_QUIET):
            v = float(np.abs(_icr_at(program, x, t)[0] - target))
        return v if math.isfinite(v) else math.inf

    res = minimize_scalar(
        fun, bounds=(grid[k] - h, grid[k] + h), method="bounded", options={"xatol": 1e-12}
    )
    t = float(res.x) if res.fun <= dist[k] else float(grid[k])
    z = complex(_icr_at(program, x, t)[0])
    return t % TWO_PI, z, abs(z - target)


def _relative_e(program: Program, x: NDArray[np.float64], t: ArrayLike) -> NDArray[np.complex128]:
    """``(E − B)·e^{−jθ2} = r9·e^{j(θ9 − θ2)}`` of one design at crank angles ``t``."""
    t = np.asarray(t, dtype=float).reshape(-1)
    m = program(x[None, :], t)
    u = _complex(m.x["E"][0] - m.x["B"][0], m.y["E"][0] - m.y["B"][0])
    return u * np.exp(-1j * t)


def _collinear_angles(
    program: Program, x: NDArray[np.float64], n: int = 3600
) -> list[tuple[float, float]]:
    """Crank angles where A, B, E are collinear (sin(θ9 − θ2) = 0), with the sign of cos."""
    from scipy.optimize import brentq

    grid = TWO_PI * np.arange(n + 1) / n
    with np.errstate(**_QUIET):
        s = _relative_e(program, x, grid).imag
    out = []
    for i in range(n):
        if not (np.isfinite(s[i]) and np.isfinite(s[i + 1])):
            continue
        if s[i] == 0.0:
            t = float(grid[i])
        elif s[i] * s[i + 1] < 0.0:
            t = float(brentq(lambda v: float(_relative_e(program, x, v)[0].imag), grid[i],
                             grid[i + 1], xtol=1e-13))
        else:
            continue
        out.append((t % TWO_PI, float(np.sign(_relative_e(program, x, t)[0].real))))
    return sorted(set(out))


def _theta6(program: Program, x: NDArray[np.float64], t: ArrayLike) -> NDArray[np.float64]:
    """θ6 = angle(G − E) (rad) of one design at crank angles ``t``."""
    m = program(x[None, :], np.asarray(t, dtype=float).reshape(-1))
    with np.errstate(**_QUIET):
        return np.arctan2(m.y["G"][0] - m.y["E"][0], m.x["G"][0] - m.x["E"][0])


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
    x13 = np.array([design[k] for k in (*LENGTHS, "x0", "y0", "theta1")])
    sig, tau = prob.sigma, prob.tau
    programs = {sg: knee_program(sg, tau) for sg in (1, -1)}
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
            t, z, dd = _closest_icr(programs[sg], x13, complex(tg))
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
    r1, r2, r3, r4 = (float(v) for v in x13[:4])
    mu = float(np.degrees(transmission_angle(r3, r4, abs(r1 - r2))))
    mu_opp = float(np.degrees(transmission_angle(r3, r4, r1 + r2)))
    grashof = {
        "order_r2<r3<r4<r1": bool(r2 < r3 < r4 < r1),
        "sum_r1+r2<r3+r4": bool(r1 + r2 < r3 + r4),
        "sum_slack_mm": float(r3 + r4 - r1 - r2),
    }
    coll = _collinear_angles(programs[sig], x13)
    f1, f6 = prob.flexion_deg
    collinear = []
    for t, c in coll:
        th6 = float(np.degrees(_theta6(programs[sig], x13, t)[0]))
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
    th6_icr = np.degrees(_theta6(programs[sig], x13, th_icr))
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
