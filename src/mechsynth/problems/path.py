"""Path generation with any one-input linkage: a tracked point through prescribed points.

The classic dimensional-synthesis problem, for the four-bar of seed 000's eq. 1
/ B5–B6 variable list and for every linkage a description can state (a shipped
one by name — ``mechsynth linkages`` lists them — or a user's file): find the
dimensions of the linkage and the inputs at which its tracked point passes N
target points.  Everything but the targets and the objective is the shared
machinery of :mod:`~mechsynth.problems.task` (design vector, bounds scaled to
the targets, timing, the order / branch / circuit defect constraints).

For the four-bar the design vector is ``x0, y0`` crank pivot, ``theta0``
ground-link angle, ``r1 … r4``, ``rcx, rcy`` the coupler point in the frame
B, B → C (seed 000 eq. A.15), the timing (``theta2_1`` and increments
``dtheta2_k`` with ``rotation``, or absolute ``theta2_k``, or nothing when
prescribed) and ``sigma`` when the circuit is free.

Objective
---------
``J = Σ_k |P(θ_k) − T_k|²`` (length unit²).  Metrics: RMS distance (the
headline), mean and max distance.

Tolerance bands
---------------
With ``tolerance`` (one radius, or one per target row) a target counts as met
anywhere within its radius: ``J = Σ_k max(0, |e_k| − tol_k)²`` with ``e_k`` the
error above; the report says which targets are met (``points_met``).

Shape matching
--------------
With ``match = "shape"`` the targets are matched up to position, orientation
and scale, with ``"shape+scale"`` up to position and orientation (the default
``"points"`` is the objective above): ``J = min_{a, b} Σ_k |T_k − (a·P(θ_k) +
b)|²`` over complex ``a`` (any ``|a|``, or ``|a| = 1``) and ``b``, in closed
form per design: with the centred ``p_k = P_k − P̄`` and ``t_k = T_k − T̄``,
``a = ⟨p, t⟩ / ‖p‖²`` (or ``⟨p, t⟩ / |⟨p, t⟩|``), ``b = T̄ − a·P̄``, so ``J =
‖t‖² − |⟨p, t⟩|² / ‖p‖²`` (or ``‖t‖² + ‖p‖² − 2|⟨p, t⟩|``).  By Parseval's
theorem this is the distance of the two point sets' Fourier descriptors with
the translation term dropped and the rotation and scale fitted.  The
linkage's frame is then fixed (:func:`~mechsynth.problems.task.frame_normalisation`:
the crank pivot at the origin, the input four-bar's ground link along x and,
for ``"shape"``, of the targets' size), and the report gives the transform
and the design moved, turned and scaled onto the targets.  The residuals
``T_k − (a·P_k + b)`` are the least-squares polish's (a variable projection:
``a`` and ``b`` are eliminated).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.linkage import RRP, RRR, Crank, Ground, GroundPolar, Linkage, Rigid
from ..kinematics.solve import input_grid
from .report import DesignReport, PointPair, constraint_rows
from .task import (
    CONSTRAINT_SWITCHES,
    DEFAULT_TRANSMISSION,
    LinkageTask,
    TaskContext,
    as_points,
    default_bounds,
    diagonal_range,
    frame_normalisation,
    resolve_linkage,
    segments,
)
from .timing import TWO_PI
from .timing_view import OrderedTimingView

#: what the targets are matched up to (module docstring, "Shape matching").
MATCHES = ("points", "shape", "shape+scale")

__all__ = [
    "CONSTRAINT_SWITCHES",
    "DEFAULT_TRANSMISSION",
    "MATCHES",
    "PathProblem",
    "default_bounds",
    "diagonal_range",
    "resolve_linkage",
]


class PathProblem(LinkageTask):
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
    crank_variables : {"increments", "angles", "solved", "ordered"}
        Encoding of free input angles.
    constraints : mapping of str to bool, optional
        Switches of :data:`CONSTRAINT_SWITCHES`.
    transmission : (float, float)
        Allowed transmission-angle range, radians.
    bounds : mapping of str to (float, float), optional
        Per variable, or groups: ``"lengths"``, ``"pivot"`` (ground-pivot
        coordinates), ``"theta2"`` (absolute input-angle variables),
        ``"dtheta2"`` (increments, minimum >= 0).
    match : {"points", "shape", "shape+scale"}
        What the targets are matched up to (module docstring).
    tolerance : float or sequence of float, optional
        A tolerance radius (length unit) for every target, or one per target
        row (module docstring, "Tolerance bands").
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
        match: str = "points",
        tolerance: float | ArrayLike | None = None,
    ) -> None:
        if match not in MATCHES:
            raise ValueError(f"path: match must be one of {', '.join(MATCHES)}, got {match!r}")
        if match != "points" and crank_variables in ("solved", "ordered"):
            raise ValueError(f"path: solved inputs find the points closest to the targets before "
                             f"the shape is aligned; with match = {match!r} use crank_variables "
                             "'increments' or 'angles'")
        self.match = match
        rows = as_points(targets)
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
        self.tolerance: NDArray[np.float64] | None = None
        if tolerance is not None:
            tol = np.asarray(tolerance, dtype=float).reshape(-1)
            if tol.size == 1:
                tol = np.full(rows.size, float(tol[0]))
            if tol.size != rows.size:
                raise ValueError(f"path: {tol.size} tolerances for {rows.size} target rows "
                                 "(one, or one per row)")
            if not np.all(np.isfinite(tol)) or np.any(tol < 0.0):
                raise ValueError("path: tolerances must be finite and >= 0")
            self._tol_rows = tol
            self.tolerance = tol[:-1] if self.dropped_last else tol
        fixed = None
        if match != "points":
            base = resolve_linkage(linkage)
            z = self.targets
            size = abs(complex(np.ptp(z.real), np.ptp(z.imag)))
            fixed = frame_normalisation(base, size if match == "shape" else None)

        self._view: OrderedTimingView | bool | None = None  # search_view(), built on first use
        self._setup_task(
            n_rows=rows.size, scale_points=self.targets, linkage=linkage, tracked=tracked,
            timing=timing, circuit=circuit, direction=direction,
            crank_variables=crank_variables, constraints=constraints,
            transmission=transmission, bounds=bounds, curve_samples=curve_samples,
            motion_samples=motion_samples, fixed=fixed)

    def search_view(self) -> OrderedTimingView | None:
        """The problem searched over its dimensions alone, inputs solved in order, or None.

        Offered for free timing encoded as ``increments`` (the default; ``angles``
        reads the direction of rotation from the angles, as the shorter way round,
        which solved inputs need not take), matched as points, on a crank that
        turns fully, with no bounds set on the timing variables (a bound on an input
        angle is a choice the solved inputs would not honour); see
        :mod:`~mechsynth.problems.timing_view`.  Built once.
        """
        if self._view is False:
            return None
        if self._view is None:
            self._view = False
            timing_bounds = [k for k in self._bounds_in
                             if k.startswith(("theta2", "dtheta2")) or k == "rotation"]
            if (self.timing_mode == "free" and self.crank_variables == "increments"
                    and self.match == "points" and not timing_bounds
                    and input_grid(self.program, 8)[2]):
                inner = PathProblem(**{**self.settings(), "crank_variables": "ordered"})
                self._view = OrderedTimingView(self, inner)
        return self._view or None

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem (targets as given)."""
        return {
            "targets": [[float(z.real), float(z.imag)] for z in self._rows],
            **self.task_settings(),
            "close_tol": self.close_tol,
            **({"match": self.match} if self.match != "points" else {}),
            **({"tolerance": self._tol_rows.tolist()} if self.tolerance is not None else {}),
        }

    def alignment(self, P: NDArray[np.complex128]) -> tuple[NDArray, NDArray]:
        """The transform ``z -> a·z + b`` (each (n, 1)) that best lays points ``P`` (n, N)
        onto the targets under :attr:`match` (module docstring); ``a = 1, b = 0`` for
        ``"points"``."""
        n = P.shape[0]
        if self.match == "points":
            return np.ones((n, 1), dtype=complex), np.zeros((n, 1), dtype=complex)
        T = self.targets[None, :]
        mp = P.mean(axis=1, keepdims=True)
        mt = T.mean(axis=1, keepdims=True)
        pc, tc = P - mp, T - mt
        inner = (np.conj(pc) * tc).sum(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            if self.match == "shape":
                a = inner / (pc.real * pc.real + pc.imag * pc.imag).sum(axis=1, keepdims=True)
            else:
                mag = np.abs(inner)
                a = np.where(mag > 0.0, inner / np.where(mag > 0.0, mag, 1.0), 1.0 + 0j)
        return a, mt - a * mp

    def design_in_target_frame(self, x: ArrayLike, a: complex, b: complex
                               ) -> tuple[dict[str, float] | None, str]:
        """The linkage's variables after the similarity ``z -> a·z + b``, or None and why.

        Lengths and frame coordinates scale by ``|a|``; ground pivots move as
        points; absolute angles (a ground pivot's polar angle, a line fixed in
        ground) turn by ``arg a``; angles within a link stay; the input turns by
        ``arg a`` too (the report's ``input_offset_deg``).  A literal number in
        the description that would have to change, or a variable shared by two
        roles that change differently, makes the transform inexpressible.
        """
        x = np.asarray(x, dtype=float).reshape(-1)
        Xp = x[None, self._prog_idx]
        vals = {v.name: float(np.asarray(self._ref(Xp, v.name)).reshape(-1)[0])
                if v.kind != "sign" else float(np.sign(np.asarray(self._ref(Xp, v.name)))
                                                .reshape(-1)[0])
                for v in self.program.variables}
        rho, phi = abs(a), float(np.angle(a))
        out: dict[str, float] = {}
        problems: list[str] = []

        def value(ref: Any) -> float:
            return vals[ref] if isinstance(ref, str) else float(ref)

        def put(ref: Any, new: float, what: str) -> None:
            if not isinstance(ref, str):
                if not math.isclose(new, float(ref), rel_tol=1e-12, abs_tol=1e-12):
                    problems.append(f"the literal {what} {ref:g} would have to change")
                return
            if ref in out and not math.isclose(out[ref], new, rel_tol=1e-9, abs_tol=1e-12):
                problems.append(f"{ref!r} is shared by roles that change differently")
            out[ref] = new

        for j in self.linkage.joints:
            p = j.placement
            if isinstance(p, Ground):
                w = a * complex(value(p.x), value(p.y)) + b
                put(p.x, w.real, "coordinate")
                put(p.y, w.imag, "coordinate")
            elif isinstance(p, GroundPolar):
                put(p.length, rho * value(p.length), "length")
                put(p.angle, value(p.angle) + phi, "angle")
            elif isinstance(p, Crank):
                put(p.length, rho * value(p.length), "length")
            elif isinstance(p, RRR):
                put(p.l1, rho * value(p.l1), "length")
                put(p.l2, rho * value(p.l2), "length")
            elif isinstance(p, RRP):
                put(p.length, rho * value(p.length), "length")
                if p.line.angle is not None:
                    turn = phi if p.line.along is None else 0.0
                    put(p.line.angle, value(p.line.angle) + turn, "angle")
            elif isinstance(p, Rigid):
                put(p.a, rho * value(p.a), "length")
                if p.form != "polar":
                    put(p.b, rho * value(p.b), "length")
        if problems:
            return None, "the design cannot be given in the targets' frame: " + problems[0]
        return {v: out.get(v, vals[v]) for v in vals}, ""

    def _residuals(self, ctx: TaskContext) -> NDArray[np.float64]:
        """``(n, N, 2)``: the x and y errors of each target, ``P(θ_k) − T_k`` (or, when
        matching a shape, ``a·P(θ_k) + b − T_k`` with the best transform)."""
        P = ctx.motion.point(self.tracked)
        if self.match != "points":
            a, b = self.alignment(P)
            P = a * P + b
        err = P - self.targets[None, :]
        if self.tolerance is not None:  # the error beyond each target's tolerance radius
            with np.errstate(invalid="ignore", divide="ignore"):
                d = np.abs(err)
                err = err * np.where(d > self.tolerance, 1.0 - self.tolerance / d, 0.0)
        return np.stack([err.real, err.imag], axis=2)

    # ------------------------------------------------------------ reports
    def report(self, x: ArrayLike) -> DesignReport:
        """The typed report: metrics, paired points, curves, poses, constraint table."""
        x = np.asarray(x, dtype=float).reshape(-1)
        X = x[None, :]
        ctx = TaskContext(self, X)
        P = ctx.motion.point(self.tracked)[0]
        a_, b_ = self.alignment(P[None, :])
        a, b = complex(a_[0, 0]), complex(b_[0, 0])

        def tf(z: Any) -> Any:
            """Generated points in the targets' frame (the identity matching points)."""
            return z if self.match == "points" else a * z + b

        P = tf(P)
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
        for i, seg in enumerate(segments(tf(full.point(self.tracked)[0]), full.assembled[0])):
            curves["coupler_curve" if i == 0 else f"coupler_curve_{i + 1}"] = seg
        s = np.linspace(0.0, 1.0, max(16, self.curve_samples // 2))
        arc = self.motion(X, (ctx.th[0, 0] + float(ctx.total[0]) * s)[None, :])
        for i, seg in enumerate(segments(tf(arc.point(self.tracked)[0]), arc.assembled[0])):
            curves["motion" if i == 0 else f"motion_{i + 1}"] = seg
        picks = {"first": 0, "middle": self.n_points // 2, "last": self.n_points - 1}
        poses = {nm: self._pose(ctx.motion, k, f"target {k + 1}", float(ctx.th[0, k]))
                 for nm, k in picks.items()}
        if self.match != "points":
            for pose in poses.values():
                for j, (u, v) in list(pose.joints.items()):
                    w = tf(complex(u, v))
                    pose.joints[j] = (w.real, w.imag)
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
        if self.tolerance is not None:
            met = [bool(np.isfinite(v) and v <= t * (1 + 1e-12) + 1e-15)
                   for v, t in zip(d, self.tolerance, strict=True)]
            metrics["points_met"] = float(sum(met))
            units["points_met"] = ""
            details["tolerance"] = {"tolerance": self.tolerance.tolist(), "met": met}
            missed = [str(k + 1) for k, ok in enumerate(met) if not ok]
            notes.append(f"{sum(met)} of {self.n_points} targets within their tolerance"
                         + (f"; missed: {', '.join(missed)}" if missed else ""))
        if self.match != "points":
            tc = self.targets - self.targets.mean()
            norm = float(np.sum(np.abs(tc) ** 2))
            metrics["shape_error"] = float(ev.f[0]) / norm if norm > 0 else math.inf
            units["shape_error"] = ""
            moved, why = self.design_in_target_frame(x, a, b)
            details["match"] = {
                "match": self.match,
                "scale": abs(a), "rotation_deg": math.degrees(float(np.angle(a))),
                "translation": [b.real, b.imag],
                "input_offset_deg": math.degrees(float(np.angle(a))),
                "design": moved,
            }
            upto = ("position, orientation and scale" if self.match == "shape"
                    else "position and orientation")
            notes.append(f"matched up to {upto}: the generated points and poses are shown moved "
                         f"onto the targets (scale {abs(a):.6g}, rotation "
                         f"{math.degrees(float(np.angle(a))):.4g}°)"
                         + ("" if moved is not None else f"; {why}"))
            if moved is not None:
                notes.append("the linkage in the targets' frame: " + ", ".join(
                    f"{k} = {v:.6g}" for k, v in moved.items()
                    if self.program.variable(k).kind != "sign"))
        if self.dropped_last:
            notes.append(f"the last target repeats the first: the path is closed and the "
                         f"repeated row is dropped ({self.n_points} targets)")
        return DesignReport(metrics=metrics, headline="rms_distance", metric_units=units,
                            points=points, curves=curves, poses=poses,
                            constraints=constraint_rows(self.constraints, ev.g[0]),
                            notes=notes, details=details)

