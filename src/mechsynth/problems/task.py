"""A synthesis task on a one-input linkage: what path, motion and function generation share.

A task asks a linkage (a shipped name, a description file or tables; see
:mod:`~mechsynth.kinematics.linkage`) to reach N targets at N inputs of its
crank.  :class:`LinkageTask` holds everything that does not depend on what a
target is: the linkage configured for the task (bounds scaled to the targets by
variable kind, circuit signs free or fixed), the input timing
(:mod:`~mechsynth.problems.timing`), the defect constraints, the poses and the
animation cycle.  A task subclass (:class:`~mechsynth.problems.path.PathProblem`,
:class:`~mechsynth.problems.motion.MotionProblem`,
:class:`~mechsynth.problems.function.FunctionProblem`) validates its targets,
computes its objective and writes its report.

Design vector: the linkage's design variables (lengths, ground coordinates
and angles, frame coordinates), the task's own variables, the input timing,
then the dyads' circuit signs when left free (a sign variable in [−1, 1]: its
sign picks the circuit).

Default bounds scale with the targets' points (``L`` the diagonal of their
bounding box, ``c`` its centre): lengths in ``[0.02·L, 4·L]``, ground-pivot
coordinates in ``c ± 3·L``, other coordinates in ``±4·L``, angles of the
linkage in ``[−2π, 2π]``, absolute input angles in ``[−π, 3π]`` (two turns: an
optimum is never cut off by a bound that only cuts the circle), increments in
``[0, 2π]``.

The motion and the three classic defects
----------------------------------------
The input turns monotonically from ``θ_1`` through every target angle in turn,
in one direction; a closed task then returns to ``θ_1`` (one full turn).

* **order defect**: the constraint ``order`` (:mod:`~mechsynth.problems.timing`);
* **branch defect**: every dyad stays assembled along the whole motion, not
  only at the targets.  For each *input four-bar loop* — an RRR dyad placed
  from the crank joint and a ground pivot (the four-bar's coupler–rocker joint)
  — this is exact: the diagonal from the crank joint to the ground pivot takes
  every value between its extremes along the arc, found in closed form (the
  arc's ends plus the crank along or against the ground link), so
  ``|l1 − l2| ≤ BD ≤ l1 + l2`` along the arc (``motion_assembly``).  Every other
  dyad is checked on ``motion_samples`` inputs evenly along the arc
  (``motion_assembly[J]``);
* **circuit defect**: each dyad keeps one circuit sign throughout; with the
  branch constraints the targets are then reached continuously on that circuit.

Further constraints: assembly at every target, of every dyad (the only
*imaginary* ones: ``max(d, l1, l2) − (sum of the other two) <= 0`` for a
triangle, seed 000 eqs. 7–8; the perpendicular distance minus the length for
an RRP dyad); for the driving (first) input four-bar loop Grashof's criterion,
the crank as shortest link (a crank-rocker; or the looser ``full_rotation``:
the crank or the ground shortest); and the transmission angle of every RRR
dyad (seed 000 eq. 6, seed 002 eqs. 50–53) within ``[μ_min, μ_max]`` along
the motion — exact for input loops (μ is monotone in the diagonal), sampled
for the others.  The default range [30°, 150°] only rules out near-toggle
designs unless the user asks for more.

Names: the driving loop's columns are ``grashof``, ``crank_shortest``,
``full_rotation``, ``motion_assembly``, ``transmission_min`` and
``transmission_max``; a further dyad's carry its joint, ``motion_assembly[E]``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from ..kinematics.compile import Program
from ..kinematics.library import load_linkage
from ..kinematics.linkage import (
    RRP,
    RRR,
    Crank,
    Ground,
    GroundPolar,
    Linkage,
    LinkageError,
    Rigid,
    linkage_from_dict,
)
from ..kinematics.loops import triangle_margin
from .base import DesignError, Problem
from .constraints import ConstraintSet, Declared
from .report import Pose
from .timing import TWO_PI, Timing

__all__ = [
    "CONSTRAINT_SWITCHES",
    "DEFAULT_TRANSMISSION",
    "LinkageTask",
    "TaskContext",
    "as_points",
    "default_bounds",
    "diagonal_range",
    "resolve_linkage",
    "segments",
]

#: switchable constraints and their default state.
CONSTRAINT_SWITCHES: dict[str, bool] = {
    "grashof": True,
    "crank_shortest": True,
    "full_rotation": False,
    "order": True,
    "motion_assembly": True,
    "transmission": True,
}

#: default allowed transmission-angle range (rad): 30° to 150°.
DEFAULT_TRANSMISSION: tuple[float, float] = (math.radians(30.0), math.radians(150.0))


def as_points(targets: ArrayLike) -> NDArray[np.complex128]:
    t = np.asarray(targets)
    if np.iscomplexobj(t):
        z = t.reshape(-1).astype(complex)
    else:
        t = np.asarray(t, dtype=float)
        if t.ndim != 2 or t.shape[1] != 2:
            raise ValueError(f"targets must be N rows of [x, y], got shape {t.shape}")
        z = t[:, 0] + 1j * t[:, 1]
    if not np.all(np.isfinite(z)):
        raise ValueError("targets must be finite numbers")
    return z


def default_bounds(targets: ArrayLike) -> dict[str, tuple[float, float]]:
    """Default bounds of the variable groups, scaled to the target cloud (module docstring)."""
    z = as_points(targets)
    lo = complex(z.real.min(), z.imag.min())
    hi = complex(z.real.max(), z.imag.max())
    L = abs(hi - lo)
    c = 0.5 * (lo + hi)
    return {
        "lengths": (0.02 * L, 4.0 * L),
        "pivot_x": (c.real - 3.0 * L, c.real + 3.0 * L),
        "pivot_y": (c.imag - 3.0 * L, c.imag + 3.0 * L),
        "coordinate": (-4.0 * L, 4.0 * L),
        "angle": (-TWO_PI, TWO_PI),
        "theta2": (-math.pi, 3.0 * math.pi),
        "dtheta2": (0.0, TWO_PI),
        "theta2_start": (-math.pi, 3.0 * math.pi),
        "sign": (-1.0, 1.0),
        "rotation": (-1.0, 1.0),
    }


def frame_normalisation(linkage: Linkage, ground_length: float | None) -> dict[str, float]:
    """Variables that fix a linkage's frame: where it stands, which way it points, its size.

    A task whose objective does not change when the whole linkage moves and
    turns (and, with ``ground_length``, scales) fixes them: the crank pivot's
    coordinates at 0, and the direction of a ground pivot placed from the crank
    pivot in polar form (the ground link of an input four-bar) at 0, its length
    at ``ground_length`` (None: left free).  Variables the description fixes
    are left out.
    """
    cp = linkage.input.placement
    out: dict[str, float] = {}
    pivot = linkage.joint(cp.pivot).placement if isinstance(cp, Crank) else None
    if isinstance(pivot, Ground):
        for ref in (pivot.x, pivot.y):
            if isinstance(ref, str):
                out[ref] = 0.0
    for j in linkage.joints:
        p = j.placement
        if isinstance(p, GroundPolar) and isinstance(cp, Crank) and p.origin == cp.pivot:
            if isinstance(p.angle, str):
                out.setdefault(p.angle, 0.0)
            if isinstance(p.length, str) and ground_length is not None:
                out.setdefault(p.length, float(ground_length))
            break
    return {k: v for k, v in out.items() if not linkage.variable(k).fixed}


def resolve_linkage(linkage: str | Path | Mapping[str, Any] | Linkage) -> Linkage:
    """A linkage from a shipped name, a description file, a description dict or itself.

    Raises
    ------
    ValueError
        (a :class:`~mechsynth.kinematics.linkage.LinkageError`) naming what is wrong.
    """
    if isinstance(linkage, Linkage):
        return linkage
    if isinstance(linkage, Mapping):
        return linkage_from_dict(linkage)
    if isinstance(linkage, str | Path):
        return load_linkage(linkage)
    raise LinkageError(f"linkage must be a name, a file or a description, got {linkage!r}")


@dataclass(frozen=True)
class _Loop:
    """An input four-bar loop: crank pivot A, crank joint B, ground pivot D, joint C."""

    joint: str
    crank: str
    pivot: str
    ground: str
    l_bc: Any
    l_dc: Any
    r2: Any
    phase: Any
    r1: Any  # |AD| (a ref when D is placed from A in polar form, else None)
    phi: Any  # angle of A -> D (ditto)


class TaskContext:
    """What one population's evaluation computes once (constraint functions read it)."""

    def __init__(self, prob: LinkageTask, X: NDArray[np.float64]) -> None:
        self.prob, self.X = prob, X
        self.Xp = X[:, prob._prog_idx]
        #: the solved inputs' direction of rotation (n,) of ±1 (ordered inputs), else None
        self.input_direction: NDArray[np.float64] | None = None
        if prob.timing.encoding == "ordered":
            from ..kinematics.solve import solve_ordered_inputs

            o = solve_ordered_inputs(prob.program, self.Xp, prob.tracked, prob.targets,
                                     closed=prob.closed, direction=prob.direction)
            self.th = o.inputs
            self.motion = o.motion
            self.input_direction = o.direction
            self._bound = o._bound
        elif prob.timing.solved:
            from ..kinematics.solve import solve_inputs

            res = solve_inputs(prob.program, self.Xp, prob.tracked, prob.targets)
            self.th = res.inputs
            self.motion = res.motion
            self._bound = res._bound
        else:
            self.th = prob._input_angles(X, self.Xp)
            self._bound = prob.program.bind(self.Xp)
            self.motion = self._bound(self.th)
        self.direction, self.excess, self.total = prob.timing.motion(
            X, self.th, self.input_direction)
        self._arc: Any = None
        self._extrema: Any = None
        self._loops: dict[str, tuple[Any, Any]] = {}
        self._lengths: dict[str, tuple[Any, Any, Any, Any]] = {}
        self._refs: dict[Any, Any] = {}

    def ref(self, r: Any) -> Any:
        """A variable slot's values (:meth:`LinkageTask._ref`), computed once a context."""
        got = self._refs.get(r)
        if got is None:
            got = self._refs[r] = self.prob._ref(self.Xp, r)
        return got

    def loop_lengths(self, loop: _Loop) -> tuple[Any, Any, Any, Any]:
        """Ground, crank, coupler and rocker lengths (n,) of an input loop, computed once
        a context (several constraints read them)."""
        got = self._lengths.get(loop.joint)
        if got is None:
            got = self._lengths[loop.joint] = self.prob._loop_lengths(self, loop)
        return got

    @property
    def arc(self) -> Any:
        """The motion at ``motion_samples`` inputs along the travelled arc (lazily)."""
        if self._arc is None:
            q = self.prob.timing.arc(self.th, self.total, self.prob.motion_samples)
            # the designs bound once per context (the same placements, bit for bit)
            self._arc = self._bound(q)
        return self._arc

    def arc_extrema(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """The dyads' extrema along the arc (:meth:`LinkageTask._arc_extrema`), once."""
        if self._extrema is None:
            self._extrema = self.prob._arc_extrema(self)
        return self._extrema

    def bd_range(self, loop: _Loop) -> tuple[Any, Any]:
        """Exact min and max of |BD| along the input arc for an input loop."""
        if loop.joint not in self._loops:
            self._loops[loop.joint] = self.prob._bd_range(self, loop)
        return self._loops[loop.joint]


class LinkageTask(Problem):
    """The machinery every task on a one-input linkage shares (see the module docstring).

    Subclasses validate their targets, set :attr:`closed`, :attr:`dropped_last`,
    :attr:`n_points` and :attr:`length_unit`, call :meth:`_setup_task`, and
    implement :meth:`_objective` and :meth:`report`.
    """

    closed: bool
    dropped_last: bool
    n_points: int

    def _setup_task(
        self,
        *,
        n_rows: int,
        scale_points: ArrayLike,
        linkage: str | Path | Mapping[str, Any] | Linkage,
        tracked: str | None,
        timing: Mapping[str, Any] | None,
        circuit: int | str,
        direction: str,
        crank_variables: str,
        constraints: Mapping[str, bool] | None,
        transmission: tuple[float, float] | list[float],
        bounds: Mapping[str, Any] | None,
        curve_samples: int,
        motion_samples: int,
        extra_variables: tuple[tuple[str, float, float], ...] = (),
        fixed: Mapping[str, float] | None = None,
    ) -> None:
        """Configure the linkage, the timing, the variables, the bounds and the constraints.

        Called by a task's ``__init__`` once its targets are validated and
        :attr:`closed`, :attr:`dropped_last` and :attr:`n_points` are set.

        Parameters
        ----------
        n_rows : int
            Target rows as given (a closed task's repeated last row included).
        scale_points : array_like
            The points whose bounding box scales the default bounds.
        extra_variables : tuple of (name, lower, upper)
            The task's own design variables, placed after the linkage's; each
            is an angle (an offset of an output or pose angle, period 2π).
        fixed : mapping, optional
            Linkage variables the task fixes (name -> value), e.g. the
            normalisations of a scale-free task.
        """
        self._scale_points = as_points(scale_points)
        for name, v, lo, hi in (("curve_samples", curve_samples, 8, 100_000),
                                ("motion_samples", motion_samples, 4, 10_000)):
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not lo <= v <= hi:
                raise ValueError(f"{self.name}: {name} must be an integer in [{lo}, {hi}], "
                                 f"got {v!r}")
        self.curve_samples, self.motion_samples = int(curve_samples), int(motion_samples)
        if isinstance(circuit, bool | np.bool_) or circuit not in (1, -1, "free", "fixed"):
            raise ValueError(f"{self.name}: circuit must be 1, -1, 'free' or 'fixed', "
                             f"got {circuit!r}")
        self.circuit = circuit
        self.direction = direction
        self.crank_variables = crank_variables
        try:
            mu = [float(v) for v in transmission]
        except (TypeError, ValueError):
            mu = []
        if len(mu) != 2 or not (0.0 <= mu[0] < mu[1] <= math.pi):
            raise ValueError(f"{self.name}: transmission range must be [min, max] with "
                             f"0 <= min < max <= pi rad, got {list(transmission)}")
        self.mu_range = (mu[0], mu[1])
        switches = dict(CONSTRAINT_SWITCHES)
        for k, v in (constraints or {}).items():
            if k not in switches:
                raise ValueError(f"{self.name}: unknown constraint {k!r}; allowed: "
                                 f"{', '.join(CONSTRAINT_SWITCHES)}")
            if not isinstance(v, bool | np.bool_):
                raise ValueError(f"{self.name}: constraint switch {k!r} must be true or false, "
                                 f"got {v!r}")
            switches[k] = bool(v)

        try:
            self.timing = Timing(timing, n_rows, closed=self.closed,
                                 dropped_last=self.dropped_last, direction=direction,
                                 encoding=crank_variables)
        except ValueError as e:
            raise ValueError(f"{self.name}: {e}") from None
        self.timing_mode = self.timing.mode
        if self.timing_mode != "free":
            switches["order"] = False  # prescribed timings are checked when set
        self.switches = switches

        # ---- the linkage, with the circuit and bounds of this problem
        base = resolve_linkage(linkage)
        self._linkage_setting: Any = (linkage if isinstance(linkage, str)
                                      and not Path(linkage).suffix else base.to_dict())
        if not isinstance(base.input.placement, Crank):
            raise ValueError(f"{self.name}: linkage {base.name!r} has a linear input; this "
                             "task takes a crank input")
        tracked = tracked if tracked is not None else (base.tracked[0] if base.tracked
                                                       else None)
        if tracked is None or tracked not in {j.name for j in base.joints}:
            raise ValueError(f"{self.name}: tracked point {tracked!r} is not a joint of linkage "
                             f"{base.name!r} (joints: {', '.join(j.name for j in base.joints)})")
        self.tracked = tracked
        if bounds is not None and not isinstance(bounds, Mapping):
            raise ValueError(f"{self.name}: bounds must be a mapping of [min, max], got {bounds!r}")
        self._fixed = dict(fixed or {})
        unknown = [k for k in self._fixed if k not in {v.name for v in base.variables}]
        if unknown:
            raise ValueError(f"{self.name}: cannot fix {unknown[0]!r}: not a variable of "
                             f"linkage {base.name!r}")
        self.linkage = self._configure(base, dict(bounds or {}))
        self.program: Program = self.linkage.compile()

        cols = self.program.columns
        kinds = {v.name: v.kind for v in self.program.variables}
        mech = [c for c in cols if kinds[c] != "sign"]
        signs = [c for c in cols if kinds[c] == "sign"]
        extra = [v[0] for v in extra_variables]
        names = [*mech, *extra, *self.timing.variables(), *signs]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"{self.name}: linkage variable(s) {', '.join(dup)} clash with the "
                             "timing variables; rename them in the description")
        if not names:
            raise ValueError(f"{self.name}: linkage {base.name!r} with this timing has no design "
                             "variable left (every dimension fixed, timing prescribed): "
                             "nothing to synthesise")
        self.variables = tuple(names)
        self.timing.bind(self.variables)
        self._prog_idx = np.array([self.variables.index(c) for c in cols], dtype=np.intp)
        b = default_bounds(self._scale_points)
        lower, upper = [], []
        for v in self.variables:
            if v in cols:
                j = cols.index(v)
                lo, hi = self.program.lower[j], self.program.upper[j]
            elif v in extra:
                _, lo, hi = extra_variables[extra.index(v)]
                lo, hi = self._bounds_in.get(v, (lo, hi))
            elif v.startswith("dtheta2_"):
                lo, hi = self._bounds_in.get(v, self._bounds_in.get("dtheta2", b["dtheta2"]))
            elif v.startswith("theta2_") and v != "theta2_start":
                lo, hi = self._bounds_in.get(v, self._bounds_in.get("theta2", b["theta2"]))
            else:
                lo, hi = self._bounds_in.get(v, b[v])
            lower.append(lo)
            upper.append(hi)
        self.lower, self.upper = np.array(lower, dtype=float), np.array(upper, dtype=float)
        timing_kinds = {"rotation": "sign", "theta2_start": "angle"}
        self.variable_kinds: dict[str, str] = {
            v: (kinds[v] if v in cols else "angle" if v in extra
                else timing_kinds.get(v, "increment" if v.startswith("dtheta2_") else "angle"))
            for v in self.variables}
        unknown = [k for k in self._bounds_in
                   if k not in self.bound_keys() and k not in self._fixed_by_bounds]
        if unknown:
            raise ValueError(f"{self.name}: unknown bounds key {unknown[0]!r}; allowed: "
                             f"{', '.join(self.bound_keys())}")

        self._loops, self._others = self._analyse()
        if self.timing.relative_to == "ground":
            if not self._loops:
                raise ValueError(f"{self.name}: timing relative to the ground link needs a crank "
                                 "that drives a four-bar loop (a ground link from the crank "
                                 f"pivot to another ground pivot); linkage {base.name!r} has none")
            self._ground_link = (self._loops[0].pivot, self._loops[0].ground)
        self._cset = ConstraintSet(self._declare())
        self.constraints = self._cset.columns

    # ------------------------------------------------------------ settings
    def _configure(self, base: Linkage, bounds: dict[str, Any]) -> Linkage:
        """The linkage with target-scaled bounds, the bound overrides and the circuit."""
        per: dict[str, tuple[float, float]] = {}
        groups = ("lengths", "pivot", "theta2", "dtheta2")
        for key, val in bounds.items():
            try:
                if isinstance(val, int | float) and not isinstance(val, bool):
                    val = (val, val)  # one number: the variable is fixed at it
                lo, hi = (float(v) for v in val)
            except (TypeError, ValueError):
                raise ValueError(f"{self.name}: bounds {key!r} must be [min, max] numbers (or "
                                 f"one number, which fixes the variable), got {val!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"{self.name}: bounds {key!r} must be finite, got [{lo}, {hi}]")
            if not (lo < hi or (lo == hi and key not in groups)):
                raise ValueError(f"{self.name}: bounds {key!r} need min < max (or min = max, "
                                 f"which fixes one variable), got [{lo}, {hi}]")
            if (key == "dtheta2" or key.startswith("dtheta2_")) and lo < 0.0:
                raise ValueError(f"{self.name}: bounds {key!r} of crank increments need a minimum "
                                 f">= 0 (the direction is set apart), got [{lo}, {hi}]")
            per[key] = (lo, hi)
        self._bounds_in = per
        b = default_bounds(self._scale_points)
        usage: dict[str, str] = {}
        for j in base.joints:
            if isinstance(j.placement, Ground):
                for axis, ref in (("x", j.placement.x), ("y", j.placement.y)):
                    if isinstance(ref, str):
                        usage.setdefault(ref, f"pivot_{axis}")
        self._length_vars = tuple(v.name for v in base.variables
                                  if v.kind == "length" and not v.fixed and v.same_as is None)
        self._pivot_vars = tuple(n for n, u in usage.items() if u.startswith("pivot"))
        changes: dict[str, dict[str, Any]] = {}
        #: linkage variables fixed by ``min = max`` bounds: they leave the design vector
        self._fixed_by_bounds: dict[str, float] = {}
        for v in base.variables:
            if v.same_as is not None:
                continue
            if v.name in self._fixed:
                changes[v.name] = {"value": float(self._fixed[v.name]), "bounds": None,
                                   "default": None}
                continue
            if v.name in per and per[v.name][0] == per[v.name][1] and (
                    not v.fixed or v.kind == "sign"):
                val = per[v.name][0]
                if v.kind == "sign":
                    if val not in (1.0, -1.0):
                        raise ValueError(f"{self.name}: a circuit sign {v.name!r} can be fixed "
                                         f"at 1 or -1, got {val:g}")
                elif v.kind == "length" and val <= 0.0:
                    raise ValueError(f"{self.name}: length {v.name!r} fixed at {val:g}: a fixed "
                                     "length must be positive")
                changes[v.name] = {"value": val, "bounds": None, "default": None}
                self._fixed_by_bounds[v.name] = val
                continue
            if v.kind == "sign":
                if self.circuit == "free":
                    d = v.value if v.value is not None else (v.default or 1.0)
                    changes[v.name] = {"value": None, "bounds": (-1.0, 1.0), "default": d}
                elif self.circuit in (1, -1):
                    changes[v.name] = {"value": float(self.circuit), "bounds": None,
                                       "default": None}
                continue
            if v.fixed:
                continue
            if v.kind == "length":
                lo, hi = per.get(v.name, per.get("lengths", b["lengths"]))
                if lo < 0.0:
                    raise ValueError(f"{self.name}: length bounds of {v.name!r} need a minimum "
                                     f">= 0, got [{lo}, {hi}]")
            elif v.kind == "coordinate" and v.name in usage:
                lo, hi = per.get(v.name, per.get("pivot", b[usage[v.name]]))
            elif v.kind == "coordinate":
                lo, hi = per.get(v.name, b["coordinate"])
            else:
                lo, hi = per.get(v.name, b["angle"])
            d = None if v.default is None else float(np.clip(v.default, lo, hi))
            changes[v.name] = {"bounds": (lo, hi), "default": d}
        return base.with_variables(**changes)

    @property
    def periodic(self) -> NDArray[np.bool_] | None:
        """Variables an optimiser may treat as periodic over their bounds, or None.

        Declared by kind, not by name: a variable of kind ``"angle"`` (a
        linkage's angle, a task's angle offset, an absolute input angle
        ``theta2_*``) enters the kinematics, the objective and every constraint
        only through its direction (the order constraint reads input angles
        modulo 2π), so ``x`` and ``x + 2π`` are the same design; its bounds are
        then one period when they span a whole number of turns (the default
        ``[−2π, 2π]`` and ``[−π, 3π]`` span two).  Increments ``dtheta2_*``
        are not periodic (their sum is the travel).
        """
        span = self.upper - self.lower
        turns = np.round(span / TWO_PI)
        mask = np.array([self.variable_kinds[v] == "angle" for v in self.variables]) & (
            turns >= 1) & np.isclose(span, turns * TWO_PI, rtol=0.0, atol=1e-9)
        return mask if mask.any() else None

    def task_settings(self) -> dict[str, Any]:
        """The JSON-able settings every task has (a task adds its targets and its own)."""
        return {
            "linkage": self._linkage_setting,
            "tracked": self.tracked,
            "closed": self.closed,
            "timing": self.timing.setting,
            "circuit": self.circuit,
            "direction": self.direction,
            "crank_variables": self.crank_variables,
            "constraints": dict(self.switches),
            "transmission": list(self.mu_range),
            "bounds": {k: list(v) for k, v in self._bounds_in.items()},
            "length_unit": self.length_unit,
            "curve_samples": self.curve_samples,
            "motion_samples": self.motion_samples,
        }

    def bound_keys(self) -> tuple[str, ...]:
        """Keys accepted by the ``bounds`` setting: every variable and the groups."""
        groups = ["lengths", "pivot"]
        if self.timing_mode == "free":
            groups.append("theta2")
            if self.crank_variables == "increments":
                groups.append("dtheta2")
        return (*groups, *self.variables, *self._input_angle_keys(),
                *getattr(self, "_fixed_by_bounds", {}))

    def _input_angle_keys(self) -> tuple[str, ...]:
        """``theta2_k`` (k >= 2) bounds keys where the input angles are not variables
        themselves (free timing encoded as increments, or solved): constraints."""
        if self.timing_mode == "free" and self.crank_variables in ("increments", "solved",
                                                                   "ordered"):
            first = 2 if self.crank_variables == "increments" else 1
            return tuple(f"theta2_{k}" for k in range(first, self.n_points + 1))
        return ()

    # ------------------------------------------------------ the structure
    def _ref(self, Xp: NDArray[np.float64], ref: Any) -> Any:
        """A variable slot's values: (n, 1) for a design column, else the number."""
        if not isinstance(ref, str):
            return float(ref)
        v = self.program.variable(ref)
        if v.column is None:
            return float(v.value)  # type: ignore[arg-type]
        col = Xp[:, v.column, None]
        return np.where(col >= 0.0, 1.0, -1.0) if v.kind == "sign" else col

    def _analyse(self) -> tuple[list[_Loop], list[str]]:
        """The input four-bar loops, and the other joints with an assembly margin."""
        lk = self.linkage
        crank = lk.input
        cp = crank.placement
        assert isinstance(cp, Crank)
        ground = set(lk.ground_joints)
        loops, others = [], []
        for j in lk.joints:
            p = j.placement
            if isinstance(p, RRR) and {p.p1, p.p2} - {crank.name} <= ground and \
                    crank.name in (p.p1, p.p2) and p.p1 != p.p2:
                gnd = p.p2 if p.p1 == crank.name else p.p1
                l_bc, l_dc = (p.l1, p.l2) if p.p1 == crank.name else (p.l2, p.l1)
                gp = lk.joint(gnd).placement
                r1 = phi = None
                if isinstance(gp, GroundPolar) and gp.origin == cp.pivot:
                    r1, phi = gp.length, gp.angle
                loops.append(_Loop(j.name, crank.name, cp.pivot, gnd, l_bc, l_dc, cp.length,
                                   cp.phase, r1, phi))
            elif isinstance(p, RRR | RRP) or (isinstance(p, Rigid) and p.form == "triangle"):
                others.append(j.name)
        return loops, others

    # ------------------------------------------------------- constraints
    def _margin(self, ctx: TaskContext, motion: Any, name: str) -> Any:
        """Assembly margin of joint ``name`` (length unit; <= 0 assembles), (n, p)."""
        p = self.linkage.joint(name).placement
        if isinstance(p, RRR):
            d = _dist(motion, p.p1, p.p2)
            return triangle_margin(d, ctx.ref(p.l1), ctx.ref(p.l2))
        if isinstance(p, Rigid):
            d = _dist(motion, p.frame[0], p.frame[1])
            return triangle_margin(d, ctx.ref(p.a), ctx.ref(p.b))
        assert isinstance(p, RRP)
        ell = ctx.ref(p.length)
        rad = motion.radicand[name]
        with np.errstate(invalid="ignore"):
            return np.sqrt(np.maximum(ell * ell - rad, 0.0)) - ell

    def _bd_range(self, ctx: TaskContext, loop: _Loop) -> tuple[Any, Any]:
        """Exact min and max of |BD| along the input arc θ_1 → θ_1 + total."""
        r2 = ctx.ref(loop.r2)
        if loop.r1 is not None:
            r1, phi = ctx.ref(loop.r1), ctx.ref(loop.phi)
        else:
            m = ctx.motion
            dx = m.x[loop.ground][:, :1] - m.x[loop.pivot][:, :1]
            dy = m.y[loop.ground][:, :1] - m.y[loop.pivot][:, :1]
            r1, phi = np.hypot(dx, dy), np.arctan2(dy, dx)
        n = ctx.X.shape[0]
        r1, r2, phi = _column(r1, n), _column(r2, n), _column(phi, n)
        phase = ctx.ref(loop.phase)
        start = ctx.th[:, 0] if isinstance(phase, float) and phase == 0.0 else \
            ctx.th[:, 0] + _column(phase, n)
        return diagonal_range(r1, r2, start - phi, ctx.total)

    def _loop_lengths(self, ctx: TaskContext, loop: _Loop) -> tuple[Any, Any, Any, Any]:
        n = ctx.X.shape[0]

        def col(v: Any) -> Any:
            return _column(v, n)

        if loop.r1 is not None:
            r1 = col(ctx.ref(loop.r1))
        else:
            m = ctx.motion
            r1 = np.hypot(m.x[loop.ground][:, 0] - m.x[loop.pivot][:, 0],
                          m.y[loop.ground][:, 0] - m.y[loop.pivot][:, 0])
        return r1, col(ctx.ref(loop.r2)), col(ctx.ref(loop.l_bc)), col(ctx.ref(loop.l_dc))

    def _declare(self) -> list[Declared]:
        u = self.length_unit
        s = self.switches
        n_t = self.n_points
        radicand_joints = [lp.joint for lp in self._loops] + self._others
        out: list[Declared] = list(self._task_constraints())
        if radicand_joints:
            def assembly(ctx: TaskContext) -> Any:
                m = ctx.motion
                placed = m.placed()
                if placed is not None:  # one compiled pass, the same values to the bit
                    from ..kinematics.jit_extrema import worst_margin

                    spec, lengths = self._margin_specs(ctx, radicand_joints, placed[2])
                    g = worst_margin(placed[0], placed[1], spec, lengths)
                else:
                    g = self._margin(ctx, m, radicand_joints[0])
                    for name in radicand_joints[1:]:
                        g = np.maximum(g, self._margin(ctx, m, name))
                return np.broadcast_to(g, (ctx.X.shape[0], n_t))

            what = ("loop closes" if len(radicand_joints) == 1
                    else f"every dyad ({', '.join(radicand_joints)}) assembles")
            out.append(Declared(
                "assembly", "imaginary", "seed 000 eqs. 7–8", u,
                f"{what} at the target: max(side) − sum of the other two sides <= 0",
                assembly, labels=tuple(str(k + 1) for k in range(n_t))))
        loops = [(lp, "" if i == 0 else f"[{lp.joint}]") for i, lp in enumerate(self._loops)]
        for lp, sfx in loops:  # the loops' dimensional conditions first, as seed 000 lists them
            out += [d for d in self._loop_constraints(lp, sfx, u) if not d.name.startswith(
                ("motion_assembly", "transmission"))]
        if s["order"]:
            out.append(Declared(
                "order", "infeasible", "order defect", "rad",
                "Σ input increments in the direction of rotation − 2π <= 0",
                lambda ctx: ctx.excess))
        keys = [k for k in self._input_angle_keys() if k in self._bounds_in]
        if keys:
            idx = np.array([int(k.split("_")[1]) - 1 for k in keys])
            lo = np.array([self._bounds_in[k][0] for k in keys])
            hi = np.array([self._bounds_in[k][1] for k in keys])

            def input_bounds(ctx: TaskContext) -> Any:
                # the input's direction within [lo, hi]: its angle taken into [lo, lo + 2π)
                a = lo + np.mod(ctx.th[:, idx] - lo, TWO_PI)
                return np.where(hi - lo >= TWO_PI, lo - a, a - hi)

            out.append(Declared(
                "input_bounds", "infeasible", "mechsynth (bounds on an input angle that is "
                "not a design variable)", "rad",
                "input angle at the target (taken into [min, min + 2π)) − max <= 0",
                input_bounds, labels=tuple(k.split("_")[1] for k in keys)))
        for lp, sfx in loops:
            out += [d for d in self._loop_constraints(lp, sfx, u) if d.name.startswith(
                ("motion_assembly", "transmission"))]
        for name in self._others:
            out += self._sampled_constraints(name, u)
        return out

    def _loop_constraints(self, loop: _Loop, sfx: str, u: str) -> list[Declared]:
        s = self.switches
        out: list[Declared] = []
        first = not sfx
        where = f" of the input four-bar through {loop.joint}"
        if s["grashof"]:
            def grashof(ctx: TaskContext, lp: _Loop = loop) -> Any:
                L = np.stack(ctx.loop_lengths(lp))
                return 2.0 * (L.min(axis=0) + L.max(axis=0)) - L.sum(axis=0)

            out.append(Declared("grashof" + sfx, "infeasible", "Grashof s + l ≤ p + q", u,
                                "2·(shortest + longest) − (sum of the four links) <= 0"
                                + ("" if first else where), grashof))
        if s["crank_shortest"]:
            def shortest(ctx: TaskContext, lp: _Loop = loop) -> Any:
                r1, r2, r3, r4 = ctx.loop_lengths(lp)
                return r2 - np.minimum(np.minimum(r1, r3), r4)

            out.append(Declared("crank_shortest" + sfx, "infeasible", "crank-rocker condition",
                                u, "crank − min(ground, coupler, rocker) <= 0"
                                + ("" if first else where), shortest))
        if s["full_rotation"]:
            def full(ctx: TaskContext, lp: _Loop = loop) -> Any:
                r1, r2, r3, r4 = ctx.loop_lengths(lp)
                return np.minimum(r1, r2) - np.minimum(r3, r4)

            out.append(Declared("full_rotation" + sfx, "infeasible",
                                "Grashof crank (crank or ground shortest)", u,
                                "min(ground, crank) − min(coupler, rocker) <= 0"
                                + ("" if first else where), full))
        if s["motion_assembly"]:
            def along(ctx: TaskContext, lp: _Loop = loop) -> Any:
                bdmin, bdmax = ctx.bd_range(lp)
                _, _, r3, r4 = ctx.loop_lengths(lp)
                return np.maximum(np.abs(r3 - r4) - bdmin, bdmax - (r3 + r4))

            out.append(Declared("motion_assembly" + sfx, "infeasible",
                                "branch defect (seed 000 eqs. 7–8)", u,
                                "max(|l1 − l2| − min BD, max BD − (l1 + l2)) <= 0 along the "
                                "input arc (exact)" + ("" if first else where), along))
        if s["transmission"]:
            lo, hi = (math.degrees(v) for v in self.mu_range)

            def mu_min(ctx: TaskContext, lp: _Loop = loop) -> Any:
                bdmin, _ = ctx.bd_range(lp)
                _, _, r3, r4 = ctx.loop_lengths(lp)
                return self.mu_range[0] - _mu(r3, r4, bdmin)

            def mu_max(ctx: TaskContext, lp: _Loop = loop) -> Any:
                _, bdmax = ctx.bd_range(lp)
                _, _, r3, r4 = ctx.loop_lengths(lp)
                return _mu(r3, r4, bdmax) - self.mu_range[1]

            out.append(Declared("transmission_min" + sfx, "infeasible",
                                "seed 000 eq. 6; seed 002 eq. 52", "rad",
                                f"{lo:g}° − min μ along the input arc <= 0 (exact)"
                                + ("" if first else where), mu_min))
            out.append(Declared("transmission_max" + sfx, "infeasible", "seed 002 eq. 53",
                                "rad", f"max μ along the input arc − {hi:g}° <= 0 (exact)"
                                + ("" if first else where), mu_max))
        return out

    def _sampled_constraints(self, name: str, u: str) -> list[Declared]:
        s = self.switches
        p = self.linkage.joint(name).placement
        out: list[Declared] = []
        ms = self.motion_samples
        if s["motion_assembly"] and not isinstance(p, Rigid):
            def along(ctx: TaskContext, j: str = name) -> Any:
                return ctx.arc_extrema()[0][j]

            out.append(Declared(f"motion_assembly[{name}]", "infeasible", "branch defect", u,
                                f"dyad {name} assembled along the input arc (max margin over "
                                f"{ms} inputs) <= 0", along))
        if s["transmission"] and isinstance(p, RRR):
            lo, hi = (math.degrees(v) for v in self.mu_range)

            def mu(ctx: TaskContext, j: str = name) -> tuple[Any, Any]:
                return ctx.arc_extrema()[1][j]

            out.append(Declared(f"transmission_min[{name}]", "infeasible",
                                "seed 000 eq. 6; seed 002 eq. 52", "rad",
                                f"{lo:g}° − min transmission angle at {name} along the arc "
                                f"({ms} inputs) <= 0",
                                lambda ctx, f=mu: self.mu_range[0] - f(ctx)[0]))
            out.append(Declared(f"transmission_max[{name}]", "infeasible", "seed 002 eq. 53",
                                "rad", f"max transmission angle at {name} along the arc − "
                                f"{hi:g}° <= 0", lambda ctx, f=mu: f(ctx)[1] - self.mu_range[1]))
        return out

    def _margin_specs(self, ctx: TaskContext, joints: list[str], rad_names: tuple[str, ...]
                      ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """:meth:`_margin` of ``joints`` as the compiled pass reads it
        (:func:`~mechsynth.kinematics.jit_extrema.dyad_extrema`): a kind and the joints
        or radicand row per margin, and its lengths per design."""
        from ..kinematics.jit_extrema import RADICAL, TRIANGLE

        n = ctx.X.shape[0]
        idx = self.program.joints.index
        spec = np.zeros((len(joints), 4), dtype=np.int64)
        lengths = np.zeros((len(joints), 2, n))
        for r, j in enumerate(joints):
            p = self.linkage.joint(j).placement
            if isinstance(p, RRR):
                spec[r] = (TRIANGLE, idx(p.p1), idx(p.p2), 0)
                lengths[r, 0] = _column(ctx.ref(p.l1), n)
                lengths[r, 1] = _column(ctx.ref(p.l2), n)
            elif isinstance(p, Rigid):
                spec[r] = (TRIANGLE, idx(p.frame[0]), idx(p.frame[1]), 0)
                lengths[r, 0] = _column(ctx.ref(p.a), n)
                lengths[r, 1] = _column(ctx.ref(p.b), n)
            else:
                assert isinstance(p, RRP)
                spec[r] = (RADICAL, 0, 0, rad_names.index(j))
                lengths[r, 0] = _column(ctx.ref(p.length), n)
        return spec, lengths

    def _arc_extrema(self, ctx: TaskContext) -> tuple[dict[str, Any], dict[str, Any]]:
        """Along the input arc, for the dyads outside the input loops: each one's largest
        assembly margin (:meth:`_margin`, max over the arc's inputs; NaN where any is NaN)
        and each RRR joint's least and largest finite transmission angle (NaN where
        none is finite), as ``({joint: (n,)}, {joint: ((n,), (n,))})``.

        Where the compiled placement loop placed the arc, one compiled pass reads its
        arrays (:func:`~mechsynth.kinematics.jit_extrema.dyad_extrema`, the same
        values to the bit); else numpy, joint by joint.
        """
        s = self.switches
        arc = ctx.arc
        margin_joints = [j for j in self._others if s["motion_assembly"]
                         and not isinstance(self.linkage.joint(j).placement, Rigid)]
        angle_joints = [j for j in self._others if s["transmission"]
                        and isinstance(self.linkage.joint(j).placement, RRR)]
        placed = arc.placed()
        if placed is None:
            margins = {j: np.max(self._margin(ctx, arc, j), axis=1) for j in margin_joints}
            angles = {}
            for j in angle_joints:
                t = arc.transmission_angle(j)
                ok = np.isfinite(t)
                lo = np.where(ok, t, np.inf).min(axis=1)
                hi = np.where(ok, t, -np.inf).max(axis=1)
                none = ~ok.any(axis=1)
                angles[j] = (np.where(none, np.nan, lo), np.where(none, np.nan, hi))
            return margins, angles
        from ..kinematics.jit_extrema import dyad_extrema

        xy, rad, rad_names = placed
        idx = self.program.joints.index
        spec, lengths = self._margin_specs(ctx, margin_joints, rad_names)
        tri = np.zeros((len(angle_joints), 3), dtype=np.int64)
        for r, j in enumerate(angle_joints):
            p = self.linkage.joint(j).placement
            tri[r] = (idx(j), idx(p.p1), idx(p.p2))
        m, lo, hi = dyad_extrema(xy, rad, spec, lengths, tri)
        return ({j: m[r] for r, j in enumerate(margin_joints)},
                {j: (lo[r], hi[r]) for r, j in enumerate(angle_joints)})

    # ---------------------------------------------------------- evaluation
    def crank_angles(self, X: ArrayLike) -> NDArray[np.float64]:
        """Input angles at the targets, shape (n, N) (solved ones for solved timing)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.timing.solved:
            return TaskContext(self, X).th
        return self._input_angles(X, X[:, self._prog_idx])

    def _input_angles(self, X: NDArray[np.float64], Xp: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
        """Input angles (n, N) of a timing that is not solved: absolute, or measured from
        the ground link (``relative_to = "ground"``)."""
        th = self.timing.angles(X)
        if self.timing.relative_to == "ground":
            a, d = self._ground_link
            m = self.program(Xp, np.zeros((Xp.shape[0], 1)))
            th = th + np.angle(m.point(d) - m.point(a))
        return th

    def motion(self, X: ArrayLike, inputs: ArrayLike | None = None) -> Any:
        """The linkage's :class:`~mechsynth.kinematics.compile.Motion` at ``inputs``
        (default: the target input angles)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        q = self.crank_angles(X) if inputs is None else np.asarray(inputs, dtype=float)
        return self.program(X[:, self._prog_idx], q)

    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        ctx = TaskContext(self, X)
        return self._objective(ctx), self._cset.evaluate(ctx, X.shape[0])

    def evaluate_residuals(self, X: ArrayLike) -> tuple[Evaluation, NDArray[np.float64]]:
        """The evaluation of a population and its residuals, from one analysis.

        The objective of a task is the sum of squares of its residuals
        (:meth:`_residuals`, ``(n, N, c)``: ``c`` components per target); this
        returns them flattened to ``(n, N·c)``, NaN where a target does not
        assemble, for a least-squares local solver
        (:func:`~mechsynth.algorithms.polish.polish`).
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, "
                              f"got {X.shape[1]}")
        ctx = TaskContext(self, X)
        R = self._residuals(ctx)
        ev = Evaluation(self._sum_squares(R), self._cset.evaluate(ctx, X.shape[0]),
                        self.imaginary_mask)
        return ev, R.reshape(X.shape[0], -1)

    def _residuals(self, ctx: TaskContext) -> NDArray[np.float64]:
        """The task's residuals ``(n, N, c)``: ``c`` real components per target."""
        raise NotImplementedError

    @staticmethod
    def _sum_squares(R: NDArray[np.float64]) -> NDArray[np.float64]:
        """``Σ_k Σ_c R²``, summed per target first (the order of the objective)."""
        return (R * R).sum(axis=2).sum(axis=1)

    def _objective(self, ctx: TaskContext) -> NDArray[np.float64]:
        """The task's objective ``(n,)``: the sum of squares of :meth:`_residuals`."""
        return self._sum_squares(self._residuals(ctx))

    def _task_constraints(self) -> list[Declared]:
        """Constraints of the task itself, declared before the linkage's (none by default)."""
        return []

    # ------------------------------------------------------------ reports
    def _pose(self, motion: Any, k: int, label: str, q: float) -> Pose:
        joints = {}
        for j in self.program.joints:
            x, y = float(motion.x[j][0, k]), float(motion.y[j][0, k])
            if math.isfinite(x) and math.isfinite(y):
                joints[j] = (x, y)
        return Pose(joints, dict(self.program.links), tuple(self.program.ground),
                    (self.tracked,), q, label)

    def _loop_mu(self, ctx: TaskContext, loop: _Loop) -> tuple[float, float]:
        bdmin, bdmax = ctx.bd_range(loop)
        _, _, r3, r4 = ctx.loop_lengths(loop)
        return float(_mu(r3, r4, bdmin)[0]), float(_mu(r3, r4, bdmax)[0])

    def cycle(self, x: ArrayLike, n_frames: int = 120) -> dict[str, Any]:
        """One design over a full input turn, frame by frame (JSON-able, for animation).

        The turn starts at the first target's input angle and runs in the
        design's direction of rotation.  Each frame has ``joints`` (placed ones),
        ``links`` (bars as joint pairs), ``ternary`` (plates of three or more
        joints) and ``point`` (the tracked point, or None).

        Raises
        ------
        ValueError
            If ``n_frames`` is not an integer >= 1 or ``x`` has the wrong size.
        """
        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames < 1
        ):
            raise ValueError(f"{self.name}: n_frames must be an integer >= 1, got {n_frames!r}")
        X = np.asarray(x, dtype=float).reshape(1, -1)
        if X.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, got {X.shape[1]}")
        th = self.crank_angles(X)
        direction = float(self.timing.motion(X, th)[0][0, 0])
        angles = np.mod(th[0, 0] + direction * TWO_PI * np.arange(int(n_frames)) / n_frames,
                        TWO_PI)
        bars = [list(m) for m in self.program.links.values() if len(m) == 2]
        plates = [list(m) for m in self.program.links.values() if len(m) > 2]
        m = self.motion(X, angles[None, :])
        frames: list[dict[str, Any]] = []
        for k in range(angles.size):
            joints = {}
            for j in self.program.joints:
                xv, yv = float(m.x[j][0, k]), float(m.y[j][0, k])
                if math.isfinite(xv) and math.isfinite(yv):
                    joints[j] = [xv, yv]
            frames.append({
                "joints": joints,
                "links": [b for b in bars if all(q in joints for q in b)],
                "ternary": [t for t in plates if all(q in joints for q in t)],
                "point": joints.get(self.tracked),
            })
        return {"angles": [float(a) for a in angles], "frames": frames, "unit": self.length_unit}


def diagonal_range(r1: Any, r2: Any, a: Any, total: Any) -> tuple[Any, Any]:
    """Exact min and max of a four-bar's diagonal along a crank arc.

    With ground link ``r1``, crank ``r2`` and the crank's angle measured from the
    ground link, ``BD² = r1² + r2² − 2·r1·r2·cos t`` for ``t`` from ``a`` to
    ``a + total``: the extremes are at the arc's ends, or at ``t ≡ 0`` (minimum)
    and ``t ≡ π`` (maximum) when the arc contains them.  Arrays (n,).
    """
    b = a + total
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    has0 = np.floor(hi / TWO_PI) * TWO_PI >= lo
    hasp = np.floor((hi - math.pi) / TWO_PI) * TWO_PI + math.pi >= lo
    ca, cb = np.cos(a), np.cos(b)
    cmax = np.where(has0, 1.0, np.maximum(ca, cb))
    cmin = np.where(hasp, -1.0, np.minimum(ca, cb))
    q = r1 * r1 + r2 * r2
    bdmin = np.sqrt(np.maximum(q - 2.0 * r1 * r2 * cmax, 0.0))
    bdmax = np.sqrt(np.maximum(q - 2.0 * r1 * r2 * cmin, 0.0))
    return bdmin, bdmax


def _column(v: Any, n: int) -> Any:
    """A slot's values as an (n,) array: the column of an (n, 1) one, else ``v``
    broadcast (the same values as ``np.broadcast_to(v, (n, 1))[:, 0]``, cheaper)."""
    if type(v) is np.ndarray and v.shape == (n, 1):
        return v[:, 0]
    return np.broadcast_to(v, (n, 1))[:, 0]


def _dist(motion: Any, a: str, b: str) -> Any:
    dx = motion.x[b] - motion.x[a]
    dy = motion.y[b] - motion.y[a]
    return np.sqrt(dx * dx + dy * dy)


def _mu(r3: Any, r4: Any, bd: Any) -> Any:
    """Transmission angle for a diagonal ``bd`` (seed 000 eq. 6; seed 002 eqs. 50–53)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.arccos(np.clip((r3 * r3 + r4 * r4 - bd * bd) / (2.0 * r3 * r4), -1.0, 1.0))


def segments(z: NDArray[np.complex128], ok: NDArray[np.bool_]) -> list[list[tuple[float, float]]]:
    """Runs of consecutive ``ok`` samples as ``[(x, y), ...]`` lists (length >= 2)."""
    ok = ok & np.isfinite(z)
    out: list[list[tuple[float, float]]] = []
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return out
    breaks = np.flatnonzero(np.diff(idx) > 1)
    for run in np.split(idx, breaks + 1):
        if run.size >= 2:
            out.append([(float(v.real), float(v.imag)) for v in z[run]])
    return out
