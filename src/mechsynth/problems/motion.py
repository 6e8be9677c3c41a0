"""Motion generation (rigid-body guidance): a link of any one-input linkage through N poses.

A pose is a point and an angle: the guided link (the coupler by default: the
link that carries the tracked point) must bring its point ``P`` to ``(x_k,
y_k)`` with the link at orientation ``φ_k`` (a gripper, a door, a foot that
must stay level).  The link's orientation is the direction of its first two
joints (``link_angle``) turned by a design variable ``phi_offset``, so any
frame fixed in the body can carry the target angles.  Everything else — the
design vector, bounds scaled to the target points, timing, the order / branch
/ circuit defect constraints — is :mod:`~mechsynth.problems.task`'s.

Objective
---------
``J = Σ_k |P(θ_k) − T_k|² + s²·Σ_k wrap(φ(θ_k) − φ_k)²`` with the angle
error wrapped to (−π, π] and ``s`` a length scale (setting ``length_scale``;
default the RMS distance of the target points from their centroid), so that a
degree of orientation weighs like ``s·π/180`` of position.  Reported apart:
the RMS position error (the headline) and the RMS angle error in degrees.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.linkage import Linkage
from .report import DesignReport, PointPair, constraint_rows
from .task import DEFAULT_TRANSMISSION, LinkageTask, TaskContext, segments
from .timing import TWO_PI

__all__ = ["MotionProblem", "as_poses", "wrap"]


def wrap(a: ArrayLike) -> NDArray[np.float64]:
    """Angles wrapped to (−π, π]."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, TWO_PI)


def as_poses(targets: ArrayLike) -> NDArray[np.float64]:
    """Target poses as an array (N, 3): x, y, angle (radians)."""
    t = np.asarray(targets, dtype=float)
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"motion: targets must be N rows of [x, y, angle], got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("motion: targets must be finite numbers")
    return t


class MotionProblem(LinkageTask):
    """Rigid-body guidance through N poses with a one-input linkage (module docstring).

    Parameters
    ----------
    targets : array_like
        ``(N, 3)`` rows of ``[x, y, angle]`` (length unit, radians), N >= 3.
    linkage : str, path, mapping or Linkage
        As for :class:`~mechsynth.problems.path.PathProblem` (default the four-bar).
    tracked : str, optional
        The guided point (default: the description's first tracked joint).
    link : str, optional
        The guided link (default: the one link other than the ground that
        carries ``tracked``).
    length_scale : float, optional
        ``s`` of the objective (default: the target points' RMS radius).
    closed, timing, circuit, direction, crank_variables, constraints, transmission,
    bounds, length_unit, close_tol, curve_samples, motion_samples
        As for the path problem; ``bounds`` also takes ``phi_offset``.
    """

    name: ClassVar[str] = "motion"
    min_targets: ClassVar[int] = 3

    def __init__(
        self,
        targets: ArrayLike,
        *,
        linkage: str | Path | Mapping[str, Any] | Linkage = "fourbar",
        tracked: str | None = None,
        link: str | None = None,
        length_scale: float | None = None,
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
        rows = as_poses(targets)
        if rows.shape[0] < self.min_targets:
            raise ValueError(f"motion: need at least {self.min_targets} poses, "
                             f"got {rows.shape[0]}")
        if length_unit not in ("m", "mm"):
            raise ValueError(f"motion: length_unit must be 'm' or 'mm', got {length_unit!r}")
        self.length_unit = length_unit
        z = rows[:, 0] + 1j * rows[:, 1]
        size = float(np.ptp(z.real) + np.ptp(z.imag))
        if not (math.isfinite(size) and size > 0.0):
            raise ValueError("motion: the target points all coincide")
        if not (isinstance(close_tol, int | float) and 0.0 <= close_tol < 1.0):
            raise ValueError(f"motion: close_tol must be a number in [0, 1), got {close_tol!r}")
        self.close_tol = float(close_tol)
        self._rows = rows
        repeated = bool(abs(z[-1] - z[0]) <= close_tol * size
                        and abs(wrap(rows[-1, 2] - rows[0, 2])) <= 1e-9)
        closed = repeated if closed is None else closed
        if not isinstance(closed, bool | np.bool_):
            raise ValueError(f"motion: closed must be true, false or None (auto), got {closed!r}")
        self.closed = bool(closed)
        self.dropped_last = self.closed and repeated
        poses = rows[:-1] if self.dropped_last else rows
        self.targets = poses[:, 0] + 1j * poses[:, 1]
        self.target_angles = poses[:, 2].copy()
        self.n_points = int(poses.shape[0])
        if self.n_points < self.min_targets:
            raise ValueError(f"motion: need at least {self.min_targets} distinct poses")
        c = self.targets.mean()
        rms = float(np.sqrt(np.mean(np.abs(self.targets - c) ** 2)))
        if length_scale is None:
            length_scale = rms
        if isinstance(length_scale, bool) or not isinstance(length_scale, int | float) or \
                not (math.isfinite(length_scale) and length_scale > 0):
            raise ValueError(f"motion: length_scale must be a positive number, "
                             f"got {length_scale!r}")
        self.length_scale = float(length_scale)
        if crank_variables in ("solved", "ordered"):
            raise ValueError("motion: solved inputs find the closest point, not the closest "
                             "pose; use crank_variables 'increments' or 'angles'")
        self._link_in = link
        self._setup_task(
            n_rows=rows.shape[0], scale_points=self.targets, linkage=linkage, tracked=tracked,
            timing=timing, circuit=circuit, direction=direction,
            crank_variables=crank_variables, constraints=constraints,
            transmission=transmission, bounds=bounds, curve_samples=curve_samples,
            motion_samples=motion_samples,
            extra_variables=(("phi_offset", -TWO_PI, TWO_PI),))
        holders = [n for n, m in self.program.links.items() if n != "ground"
                   and self.tracked in m]
        if link is None:
            if len(holders) != 1:
                raise ValueError(f"motion: the tracked point {self.tracked!r} is on links "
                                 f"{', '.join(holders) or 'none'}; name the guided link with "
                                 "link = ...")
            link = holders[0]
        if link not in self.program.links or link == "ground":
            raise ValueError(f"motion: guided link {link!r} is not a moving link of the "
                             f"linkage (links: {', '.join(self.program.links)})")
        if self.tracked not in self.program.links[link]:
            raise ValueError(f"motion: the tracked point {self.tracked!r} is not on the guided "
                             f"link {link!r} ({', '.join(self.program.links[link])})")
        self.link = link
        self._phi = self.variables.index("phi_offset")

    def initial_designs(self) -> NDArray[np.float64] | None:
        """Exact four-bars through the poses (Burmester), as starting designs.

        For a linkage whose tracked point is a coupler point of the input
        four-bar (a rigid point in the frame of the crank joint and the loop's
        joint, as the library four-bar's P): the Burmester dyads of the poses
        (all of them for 3–5 poses; for more, of five poses spread over them),
        paired into four-bars (:mod:`~mechsynth.problems.burmester`) and written
        as design vectors with their crank angles.  None otherwise.
        """
        from ..kinematics.linkage import Ground, GroundPolar, Rigid
        from .burmester import burmester_dyads, dyads_to_fourbars

        if not self._loops or self.timing_mode != "free":
            return None
        lp = self._loops[0]
        lk = self.linkage
        pt = lk.joint(self.tracked).placement
        if not (isinstance(pt, Rigid) and pt.form == "coords"
                and tuple(pt.frame) == (lp.crank, lp.joint)):
            return None
        if self.link not in self.program.links or not {lp.crank, lp.joint} <= set(
                self.program.links[self.link]):
            return None
        a = lk.joint(lp.pivot).placement
        d = lk.joint(lp.ground).placement
        sign = lk.joint(lp.joint).placement.sign  # type: ignore[union-attr]
        if not isinstance(a, Ground):
            return None
        idx = np.unique(np.linspace(0, self.n_points - 1, min(self.n_points, 5)).round()
                        .astype(int))
        dyads = burmester_dyads(self.targets[idx], self.target_angles[idx])
        fbs = dyads_to_fourbars(self.targets[idx], self.target_angles[idx], dyads)
        if not fbs:
            return None
        names = {v: i for i, v in enumerate(self.variables)}

        def put(x: NDArray[np.float64], ref: Any, value: float) -> None:
            if isinstance(ref, str) and ref in names:
                x[names[ref]] = value

        base = np.clip(np.array([self.program.variable(v).default or 0.0
                                 if v in self.program.columns else 0.0
                                 for v in self.variables]), self.lower, self.upper)
        out = []
        for fb in fbs:
            x = base.copy()
            put(x, a.x, fb.x0)
            put(x, a.y, fb.y0)
            if isinstance(d, GroundPolar):
                put(x, d.length, fb.r1)
                put(x, d.angle, fb.theta0)
            elif isinstance(d, Ground):
                put(x, d.x, fb.x0 + fb.r1 * math.cos(fb.theta0))
                put(x, d.y, fb.y0 + fb.r1 * math.sin(fb.theta0))
            put(x, lp.r2, fb.r2)
            put(x, lp.l_bc, fb.r3)
            put(x, lp.l_dc, fb.r4)
            put(x, pt.a, fb.rcx)
            put(x, pt.b, fb.rcy)
            put(x, sign, fb.sigma)
            x[self._phi] = fb.phi_offset
            # the crank angle at every pose: B_k = P_k + e^{i phi_k} m1
            u = complex(fb.rcx, fb.rcy)
            bc = np.exp(1j * (self.target_angles - fb.phi_offset))  # coupler direction
            B = self.targets - u * bc
            th = np.angle(B - complex(fb.x0, fb.y0))
            if "theta2_1" in names:
                x[names["theta2_1"]] = th[0]
            if self.crank_variables == "angles":
                for k in range(self.n_points):
                    x[names[f"theta2_{k + 1}"]] = th[k]
            else:
                dth = np.diff(th)
                travel = {s_: np.mod(s_ * dth, 2 * math.pi) for s_ in (1.0, -1.0)}
                s_ = min(travel, key=lambda k: travel[k].sum())
                if "rotation" in names:
                    x[names["rotation"]] = s_
                for k in range(1, self.n_points):
                    x[names[f"dtheta2_{k + 1}"]] = travel[s_][k - 1]
            out.append(np.clip(x, self.lower, self.upper))
        return np.array(out)

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem (targets as given)."""
        return {
            "targets": self._rows.tolist(),
            "link": self.link,
            "length_scale": self.length_scale,
            **self.task_settings(),
            "close_tol": self.close_tol,
        }

    def _errors(self, ctx: TaskContext) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position errors (n, N) complex and angle errors (n, N) radians."""
        m = ctx.motion
        dz = m.point(self.tracked) - self.targets[None, :]
        phi = m.link_angle(self.link) + ctx.X[:, self._phi, None]
        return dz, wrap(phi - self.target_angles[None, :])

    def _residuals(self, ctx: TaskContext) -> NDArray[np.float64]:
        """``(n, N, 3)``: x and y errors of the point, and ``length_scale`` × angle error."""
        dz, da = self._errors(ctx)
        return np.stack([dz.real, dz.imag, self.length_scale * da], axis=2)

    def report(self, x: ArrayLike) -> DesignReport:
        """Metrics (RMS position and angle errors), paired poses, curves, linkage poses."""
        x = np.asarray(x, dtype=float).reshape(-1)
        X = x[None, :]
        ctx = TaskContext(self, X)
        ev = self.evaluate(X)
        dz, da = self._errors(ctx)
        dz, da = dz[0], da[0]
        P = ctx.motion.point(self.tracked)[0]
        phi = ctx.motion.link_angle(self.link)[0] + x[self._phi]
        d = np.abs(dz)
        ok = bool(np.all(np.isfinite(d)) and np.all(np.isfinite(da)))
        u = self.length_unit
        metrics: dict[str, float | None] = {
            "objective": float(ev.f[0]),
            "rms_position": float(np.sqrt(np.mean(d * d))) if ok else math.inf,
            "max_position": float(np.max(d)) if ok else math.inf,
            "rms_angle_deg": math.degrees(float(np.sqrt(np.mean(da * da)))) if ok else math.inf,
            "max_angle_deg": math.degrees(float(np.max(np.abs(da)))) if ok else math.inf,
            "crank_travel_deg": math.degrees(abs(float(ctx.total[0]))),
        }
        units = {"objective": f"{u}²", "rms_position": u, "max_position": u,
                 "rms_angle_deg": "deg", "max_angle_deg": "deg", "crank_travel_deg": "deg"}
        points = [PointPair.make(k + 1, (t.real, t.imag), (P[k].real, P[k].imag))
                  for k, t in enumerate(self.targets)]
        t_full = ctx.th[0, 0] + np.linspace(0.0, TWO_PI, self.curve_samples + 1)
        full = self.motion(X, t_full[None, :])
        curves = {("coupler_curve" if i == 0 else f"coupler_curve_{i + 1}"): seg
                  for i, seg in enumerate(segments(full.point(self.tracked)[0],
                                                   full.assembled[0]))}
        picks = {"first": 0, "middle": self.n_points // 2, "last": self.n_points - 1}
        poses = {nm: self._pose(ctx.motion, k, f"pose {k + 1}", float(ctx.th[0, k]))
                 for nm, k in picks.items()}
        frames = [{"target": [float(t.real), float(t.imag), float(a)],
                   "generated": None if not np.isfinite(P[k]) else
                   [float(P[k].real), float(P[k].imag), float(phi[k])],
                   "angle_error_deg": None if not np.isfinite(da[k]) else
                   math.degrees(float(da[k]))}
                  for k, (t, a) in enumerate(zip(self.targets, self.target_angles,
                                                 strict=True))]
        details = {"motion": {"linkage": self.linkage.name, "tracked": self.tracked,
                              "link": self.link, "length_scale": self.length_scale,
                              "frames": frames,
                              "crank_angles_deg": [math.degrees(float(v)) for v in ctx.th[0]]}}
        return DesignReport(metrics=metrics, headline="rms_position", metric_units=units,
                            points=points, curves=curves, poses=poses,
                            constraints=constraint_rows(self.constraints, ev.g[0]),
                            details=details)
