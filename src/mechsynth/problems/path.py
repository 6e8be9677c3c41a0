"""Path generation with any one-input linkage: a tracked point through prescribed points.

The classic dimensional-synthesis problem, for the four-bar of seed 000's eq. 1
/ B5–B6 variable list and for every linkage a description can state (a shipped
one by name — ``mechsynth linkages`` lists them — or a user's file): find the
dimensions of the linkage and the inputs at which its tracked point passes N
target points.

Design vector
-------------
The linkage's own design variables (lengths, ground coordinates and angles,
frame coordinates of rigid points; for the four-bar ``x0, y0`` crank pivot,
``theta0`` ground-link angle, ``r1 … r4``, ``rcx, rcy`` the coupler point in the
frame B, B → C, seed 000 eq. A.15), then the input timing
(:mod:`~mechsynth.problems.timing`: ``theta2_1`` and increments ``dtheta2_k``
with ``rotation``, or absolute ``theta2_k``, or nothing when prescribed), then
the circuit signs of the dyads (``sigma`` for the four-bar) when the circuit is
left free (a sign variable in [−1, 1]: its sign picks the circuit).

Default bounds scale with the targets (``L`` the diagonal of their bounding
box, ``c`` its centre): lengths in ``[0.02·L, 4·L]``, ground-pivot coordinates
in ``c ± 3·L``, other coordinates in ``±4·L``, angles of the linkage in
``[−2π, 2π]``, absolute input angles in ``[−π, 3π]`` (two turns: an optimum is
never cut off by a bound that only cuts the circle), increments in ``[0, 2π]``.

Objective
---------
``J = Σ_k |P(θ_k) − T_k|²`` (length unit²).  Metrics: RMS distance (the
headline), mean and max distance.

The motion and the three classic defects
----------------------------------------
The input turns monotonically from ``θ_1`` through every target angle in turn,
in one direction; a closed path then returns to ``θ_1`` (one full turn).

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
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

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
from .base import Problem
from .constraints import ConstraintSet, Declared
from .report import DesignReport, PointPair, Pose, constraint_rows
from .timing import TWO_PI, Timing

__all__ = [
    "CONSTRAINT_SWITCHES",
    "DEFAULT_TRANSMISSION",
    "PathProblem",
    "default_bounds",
    "diagonal_range",
    "resolve_linkage",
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


def _as_targets(targets: ArrayLike) -> NDArray[np.complex128]:
    t = np.asarray(targets)
    if np.iscomplexobj(t):
        z = t.reshape(-1).astype(complex)
    else:
        t = np.asarray(t, dtype=float)
        if t.ndim != 2 or t.shape[1] != 2:
            raise ValueError(f"path: targets must be N rows of [x, y], got shape {t.shape}")
        z = t[:, 0] + 1j * t[:, 1]
    if not np.all(np.isfinite(z)):
        raise ValueError("path: targets must be finite numbers")
    return z


def default_bounds(targets: ArrayLike) -> dict[str, tuple[float, float]]:
    """Default bounds of the variable groups, scaled to the target cloud (module docstring)."""
    z = _as_targets(targets)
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


class _Ctx:
    """What one population's evaluation computes once (constraint functions read it)."""

    def __init__(self, prob: PathProblem, X: NDArray[np.float64]) -> None:
        self.prob, self.X = prob, X
        self.Xp = X[:, prob._prog_idx]
        self.th = prob.timing.angles(X)
        self.motion = prob.program(self.Xp, self.th)
        self.direction, self.excess, self.total = prob.timing.motion(X, self.th)
        self._arc: Any = None
        self._loops: dict[str, tuple[Any, Any]] = {}

    def ref(self, r: Any) -> Any:
        return self.prob._ref(self.Xp, r)

    @property
    def arc(self) -> Any:
        """The motion at ``motion_samples`` inputs along the travelled arc (lazily)."""
        if self._arc is None:
            q = self.prob.timing.arc(self.th, self.total, self.prob.motion_samples)
            self._arc = self.prob.program(self.Xp, q)
        return self._arc

    def bd_range(self, loop: _Loop) -> tuple[Any, Any]:
        """Exact min and max of |BD| along the input arc for an input loop."""
        if loop.joint not in self._loops:
            self._loops[loop.joint] = self.prob._bd_range(self, loop)
        return self._loops[loop.joint]


class PathProblem(Problem):
    """Path generation through N target points with a one-input linkage (module docstring).

    Parameters
    ----------
    targets : array_like
        ``(N, 2)`` rows of ``[x, y]`` (or N complex numbers), in ``length_unit``.
    linkage : str, path, mapping or Linkage
        The linkage: a shipped name (default ``"fourbar"``), a ``.toml``/``.json``
        description file, a description as tables, or a
        :class:`~mechsynth.kinematics.linkage.Linkage`.  Its input must be a crank.
    tracked : str, optional
        The joint that must pass the targets (default: the description's first
        ``tracked`` joint).
    closed : bool or None
        ``None`` (default) detects a closed path: the last target equal to the
        first (within ``close_tol`` times the target size); it drops that row and
        the input makes one full turn through the targets.
    timing : mapping or None
        None (free input angles) or prescribed, see :class:`~mechsynth.problems.timing.Timing`.
    circuit : {"free", 1, -1, "fixed"}
        ``"free"``: every circuit sign of the linkage is a design variable in
        [−1, 1]; ``1``/``-1``: every sign fixed at that value; ``"fixed"``: as
        the description states them.
    direction : {"either", "ccw", "cw"}
    crank_variables : {"increments", "angles"}
        Encoding of free input angles.
    constraints : mapping of str to bool, optional
        Switches of :data:`CONSTRAINT_SWITCHES`.
    transmission : (float, float)
        Allowed transmission-angle range, radians.
    bounds : mapping of str to (float, float), optional
        Per variable, or groups: ``"lengths"``, ``"pivot"`` (ground-pivot
        coordinates), ``"theta2"`` (absolute input-angle variables),
        ``"dtheta2"`` (increments, minimum >= 0).
    length_unit : {"m", "mm"}
    close_tol : float
    curve_samples : int
        Inputs of the full-cycle curve in reports.
    motion_samples : int
        Inputs along the travelled arc at which dyads other than input four-bar
        loops are checked (branch defect, transmission).
    """

    name: ClassVar[str] = "path"
    #: fewest target points accepted (open or closed).
    min_targets: ClassVar[int] = 3

    def __init__(
        self,
        targets: ArrayLike,
        *,
        linkage: str | Path | Mapping[str, Any] | Linkage = "fourbar",
        tracked: str | None = None,
        closed: bool | None = None,
        timing: Mapping[str, Any] | None = None,
        circuit: int | str = "free",
        direction: str = "either",
        crank_variables: str = "increments",
        constraints: Mapping[str, bool] | None = None,
        transmission: tuple[float, float] | list[float] = DEFAULT_TRANSMISSION,
        bounds: Mapping[str, Any] | None = None,
        length_unit: str = "m",
        close_tol: float = 1e-9,
        curve_samples: int = 360,
        motion_samples: int = 48,
    ) -> None:
        rows = _as_targets(targets)
        if rows.size < self.min_targets:
            raise ValueError(f"path: need at least {self.min_targets} target points, "
                             f"got {rows.size}")
        if length_unit not in ("m", "mm"):
            raise ValueError(f"path: length_unit must be 'm' or 'mm', got {length_unit!r}")
        self.length_unit = length_unit
        size = float(np.ptp(rows.real) + np.ptp(rows.imag))
        if not math.isfinite(size) or not math.isfinite(
            abs(np.ptp(rows.real) + 1j * np.ptp(rows.imag))
        ):
            raise ValueError("path: the target points span more than floating point can hold")
        if size <= 0.0:
            raise ValueError("path: the target points all coincide")
        step = np.abs(np.diff(rows))
        if np.any(step <= 1e-12 * size):
            k = int(np.argmax(step <= 1e-12 * size))
            raise ValueError(f"path: target points {k + 1} and {k + 2} coincide "
                             "(consecutive duplicates)")
        if not (isinstance(close_tol, int | float) and 0.0 <= close_tol < 1.0):
            raise ValueError(f"path: close_tol must be a number in [0, 1), got {close_tol!r}")
        self.close_tol = float(close_tol)
        self._rows = rows
        repeated = bool(abs(rows[-1] - rows[0]) <= close_tol * size)
        if closed is None:
            closed = repeated
        if not isinstance(closed, bool | np.bool_):
            raise ValueError(f"path: closed must be true, false or None (auto), got {closed!r}")
        self.closed = bool(closed)
        self.dropped_last = self.closed and repeated
        self.targets = rows[:-1] if self.dropped_last else rows
        if self.targets.size < self.min_targets:
            raise ValueError(f"path: a closed path needs at least {self.min_targets} distinct "
                             f"points, got {self.targets.size}")
        self.n_points = int(self.targets.size)
        for name, v, lo, hi in (("curve_samples", curve_samples, 8, 100_000),
                                ("motion_samples", motion_samples, 4, 10_000)):
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not lo <= v <= hi:
                raise ValueError(f"path: {name} must be an integer in [{lo}, {hi}], got {v!r}")
        self.curve_samples, self.motion_samples = int(curve_samples), int(motion_samples)

        if isinstance(circuit, bool | np.bool_) or circuit not in (1, -1, "free", "fixed"):
            raise ValueError(f"path: circuit must be 1, -1, 'free' or 'fixed', got {circuit!r}")
        self.circuit = circuit
        self.direction = direction
        self.crank_variables = crank_variables
        try:
            mu = [float(v) for v in transmission]
        except (TypeError, ValueError):
            mu = []
        if len(mu) != 2 or not (0.0 <= mu[0] < mu[1] <= math.pi):
            raise ValueError(f"path: transmission range must be [min, max] with 0 <= min < max "
                             f"<= pi rad, got {list(transmission)}")
        self.mu_range = (mu[0], mu[1])
        switches = dict(CONSTRAINT_SWITCHES)
        for k, v in (constraints or {}).items():
            if k not in switches:
                raise ValueError(f"path: unknown constraint {k!r}; allowed: "
                                 f"{', '.join(CONSTRAINT_SWITCHES)}")
            if not isinstance(v, bool | np.bool_):
                raise ValueError(f"path: constraint switch {k!r} must be true or false, "
                                 f"got {v!r}")
            switches[k] = bool(v)

        try:
            self.timing = Timing(timing, rows.size, closed=self.closed,
                                 dropped_last=self.dropped_last, direction=direction,
                                 encoding=crank_variables)
        except ValueError as e:
            raise ValueError(f"path: {e}") from None
        self.timing_mode = self.timing.mode
        if self.timing_mode != "free":
            switches["order"] = False  # prescribed timings are checked when set
        self.switches = switches

        # ---- the linkage, with the circuit and bounds of this problem
        base = resolve_linkage(linkage)
        self._linkage_setting: Any = (linkage if isinstance(linkage, str)
                                      and not Path(linkage).suffix else base.to_dict())
        if not isinstance(base.input.placement, Crank):
            raise ValueError(f"path: linkage {base.name!r} has a linear input; path synthesis "
                             "takes a crank input")
        tracked = tracked if tracked is not None else (base.tracked[0] if base.tracked
                                                       else None)
        if tracked is None or tracked not in {j.name for j in base.joints}:
            raise ValueError(f"path: tracked point {tracked!r} is not a joint of linkage "
                             f"{base.name!r} (joints: {', '.join(j.name for j in base.joints)})")
        self.tracked = tracked
        if bounds is not None and not isinstance(bounds, Mapping):
            raise ValueError(f"path: bounds must be a mapping of [min, max], got {bounds!r}")
        self.linkage = self._configure(base, dict(bounds or {}))
        self.program: Program = self.linkage.compile()

        cols = self.program.columns
        kinds = {v.name: v.kind for v in self.program.variables}
        mech = [c for c in cols if kinds[c] != "sign"]
        signs = [c for c in cols if kinds[c] == "sign"]
        names = [*mech, *self.timing.variables(), *signs]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"path: linkage variable(s) {', '.join(dup)} clash with the "
                             "timing variables; rename them in the description")
        if not names:
            raise ValueError(f"path: linkage {base.name!r} with this timing has no design "
                             "variable left (every dimension fixed, timing prescribed): "
                             "nothing to synthesise")
        self.variables = tuple(names)
        self.timing.bind(self.variables)
        self._prog_idx = np.array([self.variables.index(c) for c in cols], dtype=np.intp)
        b = default_bounds(self.targets)
        lower, upper = [], []
        for v in self.variables:
            if v in cols:
                j = cols.index(v)
                lo, hi = self.program.lower[j], self.program.upper[j]
            elif v.startswith("dtheta2_"):
                lo, hi = self._bounds_in.get(v, self._bounds_in.get("dtheta2", b["dtheta2"]))
            elif v.startswith("theta2_") and v != "theta2_start":
                lo, hi = self._bounds_in.get(v, self._bounds_in.get("theta2", b["theta2"]))
            else:
                lo, hi = self._bounds_in.get(v, b[v])
            lower.append(lo)
            upper.append(hi)
        self.lower, self.upper = np.array(lower, dtype=float), np.array(upper, dtype=float)
        unknown = [k for k in self._bounds_in if k not in self.bound_keys()]
        if unknown:
            raise ValueError(f"path: unknown bounds key {unknown[0]!r}; allowed: "
                             f"{', '.join(self.bound_keys())}")

        self._loops, self._others = self._analyse()
        self._cset = ConstraintSet(self._declare())
        self.constraints = self._cset.columns

    # ------------------------------------------------------------ settings
    def _configure(self, base: Linkage, bounds: dict[str, Any]) -> Linkage:
        """The linkage with target-scaled bounds, the bound overrides and the circuit."""
        per: dict[str, tuple[float, float]] = {}
        for key, val in bounds.items():
            try:
                lo, hi = (float(v) for v in val)
            except (TypeError, ValueError):
                raise ValueError(f"path: bounds {key!r} must be [min, max] numbers, "
                                 f"got {val!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"path: bounds {key!r} must be finite, got [{lo}, {hi}]")
            if not lo < hi:
                raise ValueError(f"path: bounds {key!r} need min < max, got [{lo}, {hi}]")
            if (key == "dtheta2" or key.startswith("dtheta2_")) and lo < 0.0:
                raise ValueError(f"path: bounds {key!r} of crank increments need a minimum "
                                 f">= 0 (the direction is set apart), got [{lo}, {hi}]")
            per[key] = (lo, hi)
        self._bounds_in = per
        b = default_bounds(self.targets)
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
        for v in base.variables:
            if v.same_as is not None:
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
                if lo <= 0.0:
                    raise ValueError(f"path: length bounds of {v.name!r} need a positive "
                                     f"minimum, got [{lo}, {hi}]")
            elif v.kind == "coordinate" and v.name in usage:
                lo, hi = per.get(v.name, per.get("pivot", b[usage[v.name]]))
            elif v.kind == "coordinate":
                lo, hi = per.get(v.name, b["coordinate"])
            else:
                lo, hi = per.get(v.name, b["angle"])
            d = None if v.default is None else float(np.clip(v.default, lo, hi))
            changes[v.name] = {"bounds": (lo, hi), "default": d}
        return base.with_variables(**changes)

    def bound_keys(self) -> tuple[str, ...]:
        """Keys accepted by the ``bounds`` setting: every variable and the groups."""
        groups = ["lengths", "pivot"]
        if self.timing_mode == "free":
            groups.append("theta2")
            if self.crank_variables == "increments":
                groups.append("dtheta2")
        return (*groups, *self.variables)

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem (targets as given)."""
        return {
            "targets": [[float(z.real), float(z.imag)] for z in self._rows],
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
            "close_tol": self.close_tol,
            "curve_samples": self.curve_samples,
            "motion_samples": self.motion_samples,
        }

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
    def _margin(self, ctx: _Ctx, motion: Any, name: str) -> Any:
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

    def _bd_range(self, ctx: _Ctx, loop: _Loop) -> tuple[Any, Any]:
        """Exact min and max of |BD| along the input arc θ_1 → θ_1 + total."""
        r2 = ctx.ref(loop.r2)
        if loop.r1 is not None:
            r1, phi = ctx.ref(loop.r1), ctx.ref(loop.phi)
        else:
            m = ctx.motion
            dx = m.x[loop.ground][:, :1] - m.x[loop.pivot][:, :1]
            dy = m.y[loop.ground][:, :1] - m.y[loop.pivot][:, :1]
            r1, phi = np.hypot(dx, dy), np.arctan2(dy, dx)
        r1 = np.broadcast_to(r1, (ctx.X.shape[0], 1))[:, 0]
        r2 = np.broadcast_to(r2, (ctx.X.shape[0], 1))[:, 0]
        phi = np.broadcast_to(phi, (ctx.X.shape[0], 1))[:, 0]
        phase = ctx.ref(loop.phase)
        start = ctx.th[:, 0] if isinstance(phase, float) and phase == 0.0 else \
            ctx.th[:, 0] + np.broadcast_to(phase, (ctx.X.shape[0], 1))[:, 0]
        return diagonal_range(r1, r2, start - phi, ctx.total)

    def _loop_lengths(self, ctx: _Ctx, loop: _Loop) -> tuple[Any, Any, Any, Any]:
        n = ctx.X.shape[0]

        def col(v: Any) -> Any:
            return np.broadcast_to(v, (n, 1))[:, 0]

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
        out: list[Declared] = []
        if radicand_joints:
            def assembly(ctx: _Ctx) -> Any:
                m = ctx.motion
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
            def grashof(ctx: _Ctx, lp: _Loop = loop) -> Any:
                L = np.stack(self._loop_lengths(ctx, lp))
                return 2.0 * (L.min(axis=0) + L.max(axis=0)) - L.sum(axis=0)

            out.append(Declared("grashof" + sfx, "infeasible", "Grashof s + l ≤ p + q", u,
                                "2·(shortest + longest) − (sum of the four links) <= 0"
                                + ("" if first else where), grashof))
        if s["crank_shortest"]:
            def shortest(ctx: _Ctx, lp: _Loop = loop) -> Any:
                r1, r2, r3, r4 = self._loop_lengths(ctx, lp)
                return r2 - np.minimum(np.minimum(r1, r3), r4)

            out.append(Declared("crank_shortest" + sfx, "infeasible", "crank-rocker condition",
                                u, "crank − min(ground, coupler, rocker) <= 0"
                                + ("" if first else where), shortest))
        if s["full_rotation"]:
            def full(ctx: _Ctx, lp: _Loop = loop) -> Any:
                r1, r2, r3, r4 = self._loop_lengths(ctx, lp)
                return np.minimum(r1, r2) - np.minimum(r3, r4)

            out.append(Declared("full_rotation" + sfx, "infeasible",
                                "Grashof crank (crank or ground shortest)", u,
                                "min(ground, crank) − min(coupler, rocker) <= 0"
                                + ("" if first else where), full))
        if s["motion_assembly"]:
            def along(ctx: _Ctx, lp: _Loop = loop) -> Any:
                bdmin, bdmax = ctx.bd_range(lp)
                _, _, r3, r4 = self._loop_lengths(ctx, lp)
                return np.maximum(np.abs(r3 - r4) - bdmin, bdmax - (r3 + r4))

            out.append(Declared("motion_assembly" + sfx, "infeasible",
                                "branch defect (seed 000 eqs. 7–8)", u,
                                "max(|l1 − l2| − min BD, max BD − (l1 + l2)) <= 0 along the "
                                "input arc (exact)" + ("" if first else where), along))
        if s["transmission"]:
            lo, hi = (math.degrees(v) for v in self.mu_range)

            def mu_min(ctx: _Ctx, lp: _Loop = loop) -> Any:
                bdmin, _ = ctx.bd_range(lp)
                _, _, r3, r4 = self._loop_lengths(ctx, lp)
                return self.mu_range[0] - _mu(r3, r4, bdmin)

            def mu_max(ctx: _Ctx, lp: _Loop = loop) -> Any:
                _, bdmax = ctx.bd_range(lp)
                _, _, r3, r4 = self._loop_lengths(ctx, lp)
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
            def along(ctx: _Ctx, j: str = name) -> Any:
                return np.max(self._margin(ctx, ctx.arc, j), axis=1)

            out.append(Declared(f"motion_assembly[{name}]", "infeasible", "branch defect", u,
                                f"dyad {name} assembled along the input arc (max margin over "
                                f"{ms} inputs) <= 0", along))
        if s["transmission"] and isinstance(p, RRR):
            lo, hi = (math.degrees(v) for v in self.mu_range)

            def mu(ctx: _Ctx, j: str = name) -> tuple[Any, Any]:
                t = ctx.arc.transmission_angle(j)
                ok = np.isfinite(t)
                big = np.where(ok, t, np.inf).min(axis=1), np.where(ok, t, -np.inf).max(axis=1)
                none = ~ok.any(axis=1)
                return np.where(none, np.nan, big[0]), np.where(none, np.nan, big[1])

            out.append(Declared(f"transmission_min[{name}]", "infeasible",
                                "seed 000 eq. 6; seed 002 eq. 52", "rad",
                                f"{lo:g}° − min transmission angle at {name} along the arc "
                                f"({ms} inputs) <= 0",
                                lambda ctx, f=mu: self.mu_range[0] - f(ctx)[0]))
            out.append(Declared(f"transmission_max[{name}]", "infeasible", "seed 002 eq. 53",
                                "rad", f"max transmission angle at {name} along the arc − "
                                f"{hi:g}° <= 0", lambda ctx, f=mu: f(ctx)[1] - self.mu_range[1]))
        return out

    # ---------------------------------------------------------- evaluation
    def crank_angles(self, X: ArrayLike) -> NDArray[np.float64]:
        """Input angles at the targets, shape (n, N)."""
        return self.timing.angles(np.atleast_2d(np.asarray(X, dtype=float)))

    def motion(self, X: ArrayLike, inputs: ArrayLike | None = None) -> Any:
        """The linkage's :class:`~mechsynth.kinematics.compile.Motion` at ``inputs``
        (default: the target input angles)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        q = self.crank_angles(X) if inputs is None else np.asarray(inputs, dtype=float)
        return self.program(X[:, self._prog_idx], q)

    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        ctx = _Ctx(self, X)
        P = ctx.motion.point(self.tracked)
        err = P - self.targets[None, :]
        f = (err.real * err.real + err.imag * err.imag).sum(axis=1)
        return f, self._cset.evaluate(ctx, X.shape[0])

    # ------------------------------------------------------------ reports
    def _pose(self, motion: Any, k: int, label: str, q: float) -> Pose:
        joints = {}
        for j in self.program.joints:
            x, y = float(motion.x[j][0, k]), float(motion.y[j][0, k])
            if math.isfinite(x) and math.isfinite(y):
                joints[j] = (x, y)
        return Pose(joints, dict(self.program.links), tuple(self.program.ground),
                    (self.tracked,), q, label)

    def report(self, x: ArrayLike) -> DesignReport:
        """The typed report: metrics, paired points, curves, poses, constraint table."""
        x = np.asarray(x, dtype=float).reshape(-1)
        X = x[None, :]
        ctx = _Ctx(self, X)
        P = ctx.motion.point(self.tracked)[0]
        ev = self.evaluate(X)
        d = np.abs(P - self.targets)
        finite = bool(np.all(np.isfinite(d)))
        mus = [self._loop_mu(ctx, lp) for lp in self._loops]
        for name in self._others:
            if isinstance(self.linkage.joint(name).placement, RRR):
                t = ctx.arc.transmission_angle(name)[0]
                t = t[np.isfinite(t)]
                if t.size:
                    mus.append((float(t.min()), float(t.max())))
        metrics: dict[str, float | None] = {
            "objective": float(ev.f[0]),
            "rms_distance": float(np.sqrt(np.mean(d**2))) if finite else math.inf,
            "mean_distance": float(np.mean(d)) if finite else math.inf,
            "max_distance": float(np.max(d)) if finite else math.inf,
            "transmission_min_deg": math.degrees(min(m[0] for m in mus)) if mus else None,
            "transmission_max_deg": math.degrees(max(m[1] for m in mus)) if mus else None,
            "crank_travel_deg": math.degrees(abs(float(ctx.total[0]))),
        }
        u = self.length_unit
        units = {"objective": f"{u}²", "rms_distance": u, "mean_distance": u,
                 "max_distance": u, "transmission_min_deg": "deg",
                 "transmission_max_deg": "deg", "crank_travel_deg": "deg"}
        points = [PointPair.make(k + 1, (t.real, t.imag), (P[k].real, P[k].imag))
                  for k, t in enumerate(self.targets)]
        curves: dict[str, list[tuple[float, float]]] = {}
        t_full = ctx.th[0, 0] + np.linspace(0.0, TWO_PI, self.curve_samples + 1)
        full = self.motion(X, t_full[None, :])
        for i, seg in enumerate(_segments(full.point(self.tracked)[0], full.assembled[0])):
            curves["coupler_curve" if i == 0 else f"coupler_curve_{i + 1}"] = seg
        s = np.linspace(0.0, 1.0, max(16, self.curve_samples // 2))
        arc = self.motion(X, (ctx.th[0, 0] + float(ctx.total[0]) * s)[None, :])
        for i, seg in enumerate(_segments(arc.point(self.tracked)[0], arc.assembled[0])):
            curves["motion" if i == 0 else f"motion_{i + 1}"] = seg
        picks = {"first": 0, "middle": self.n_points // 2, "last": self.n_points - 1}
        poses = {nm: self._pose(ctx.motion, k, f"target {k + 1}", float(ctx.th[0, k]))
                 for nm, k in picks.items()}
        signs = {v.name: float(np.asarray(self._ref(ctx.Xp, v.name)).reshape(-1)[0])
                 for v in self.program.variables if v.kind == "sign"}
        details: dict[str, Any] = {"path": {
            "linkage": self.linkage.name,
            "tracked": self.tracked,
            "closed": self.closed,
            "dropped_last": self.dropped_last,
            "timing": self.timing_mode,
            "circuit": signs,
            "direction": "ccw" if ctx.direction[0, 0] > 0 else "cw",
            "crank_angles_deg": [math.degrees(float(v)) for v in ctx.th[0]],
            "order_excess_rad": float(ctx.excess[0]),
        }}
        if self._loops:
            from ..kinematics.fourbar import GrashofType, grashof_type

            r1, r2, r3, r4 = (float(v[0]) for v in self._loop_lengths(ctx, self._loops[0]))
            details["path"]["grashof_type"] = GrashofType(
                int(grashof_type(r1, r2, r3, r4))).name.lower()
        # discrete choices in words (the continuous variables behind them are search devices)
        choices: dict[str, str] = {}
        for v in self.program.variables:
            if v.kind != "sign" or v.column is None:
                continue
            sgn = signs[v.name]
            users = [j for j in self.linkage.joints
                     if isinstance(j.placement, RRR | RRP | Rigid)
                     and getattr(j.placement, "sign", None) == v.name]
            where = []
            for j in users:
                pj = j.placement
                if isinstance(pj, RRR):
                    side = "left" if sgn > 0 else "right"
                    where.append(f"{j.name} {side} of {pj.p1}→{pj.p2}")
                elif isinstance(pj, Rigid):
                    side = "left" if sgn > 0 else "right"
                    where.append(f"{j.name} {side} of {pj.frame[0]}→{pj.frame[1]}")
                else:
                    where.append(f"{j.name} {'further along' if sgn > 0 else 'back along'} "
                                 "its line")
            choices[v.name] = f"circuit {sgn:+.0f}" + (f" ({', '.join(where)})" if where else "")
        if "rotation" in self.variables:
            choices["rotation"] = ("counter-clockwise" if ctx.direction[0, 0] > 0
                                   else "clockwise") + " input rotation"
        details["choices"] = choices
        notes = []
        if self.dropped_last:
            notes.append(f"the last target repeats the first: the path is closed and the "
                         f"repeated row is dropped ({self.n_points} targets)")
        return DesignReport(metrics=metrics, headline="rms_distance", metric_units=units,
                            points=points, curves=curves, poses=poses,
                            constraints=constraint_rows(self.constraints, ev.g[0]),
                            notes=notes, details=details)

    def _loop_mu(self, ctx: _Ctx, loop: _Loop) -> tuple[float, float]:
        bdmin, bdmax = ctx.bd_range(loop)
        _, _, r3, r4 = self._loop_lengths(ctx, loop)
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
        from .base import DesignError

        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames < 1
        ):
            raise ValueError(f"path: n_frames must be an integer >= 1, got {n_frames!r}")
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


def _dist(motion: Any, a: str, b: str) -> Any:
    dx = motion.x[b] - motion.x[a]
    dy = motion.y[b] - motion.y[a]
    return np.sqrt(dx * dx + dy * dy)


def _mu(r3: Any, r4: Any, bd: Any) -> Any:
    """Transmission angle for a diagonal ``bd`` (seed 000 eq. 6; seed 002 eqs. 50–53)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.arccos(np.clip((r3 * r3 + r4 * r4 - bd * bd) / (2.0 * r3 * r4), -1.0, 1.0))


def _segments(z: NDArray[np.complex128], ok: NDArray[np.bool_]) -> list[list[tuple[float, float]]]:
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
