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

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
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
        as design vectors with their crank angles.  For a six-bar whose guided
        link is in the second loop (the Watt II's coupler E-G, the Stephenson
        III's E-G-P): :meth:`_second_loop_designs`.  None otherwise.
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
            return self._second_loop_designs()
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

    def _second_loop_designs(self, keep: int = 40) -> NDArray[np.float64] | None:
        """Exact six-bars through the poses where the guided link is in the second loop.

        The guided link carries a joint ``G`` placed by an RRR dyad from another
        of its joints ``E`` to a ground pivot ``F`` at free coordinates (the
        Watt II's coupler E-G, the Stephenson III's E-G-P), and ``E`` rides on
        the input four-bar A-B-C-D: on its coupler (frame B, C) or its rocker
        (frame D, C).  From the Burmester dyads ``(c, m)`` of the poses
        (:func:`~mechsynth.problems.burmester.burmester_dyads`; five of them
        spread over the poses where there are more):

        * G and F: a dyad (its body point ``m`` at the tracked point itself
          where the tracked point is G);
        * E on the coupler: the coupler welded to the guided link at the poses,
          so that B (crank pivot A) and C (rocker pivot D) are two more dyads,
          and E anywhere on it (at B, at C, or where the library design has it
          in the frame B, C); or E at B on a dyad and the rest of the input
          four-bar the library design's, scaled by the crank's length and
          turned by 0, 90, 180, 270° about A (a crank-rocker at any size);
        * E on the rocker: E and D a dyad; the rocker's angles at the poses
          are then known, and the input four-bar is the library design's moved
          by the similarity that takes its ground link onto A -> D (A where the
          problem fixes it; else D -> E scaled to the library's D -> E, A
          following), the crank 0.8, 1 or 1.25 times that, the angle
          between the rocker's D -> C and D -> E on a 5° grid (and the library
          design's); the crank angles solve the loop at each pose, greedily in
          either direction from either of the two crank positions at the first.

        The crank angles are written in the problem's timing variables, angles
        taken into their bounds by whole turns; a candidate outside the bounds
        otherwise is dropped, not clipped (clipped, it is no longer exact: the
        Watt II's coupler E-G has one exact dyad pair for five poses from its
        library design, and the default bounds, scaled to the targets, exclude
        its D).  Every candidate is evaluated at once; the ``keep`` best
        (feasible first, then by the objective, duplicates dropped) are
        returned; None where the linkage has not this structure or no candidate
        is left.
        """
        from ..kinematics.linkage import RRR, Ground, GroundPolar, Rigid
        from .burmester import burmester_dyads

        lk, lp = self.linkage, self._loops[0]
        members = list(self.program.links[self.link])
        gj = set(lk.ground_joints)
        found = None
        for g in members:
            p = lk.joint(g).placement
            if not isinstance(p, RRR):
                continue
            for e, f, le, lf in ((p.p1, p.p2, p.l1, p.l2), (p.p2, p.p1, p.l2, p.l1)):
                if e in members and e not in gj and f in gj and \
                        isinstance(lk.joint(f).placement, Ground):
                    found = (g, e, f, le, lf, p.sign, e == p.p1)
                    break
            if found is not None:
                break
        if found is None:
            return None
        g, e, f, l_eg, l_fg, g_sign, e_first = found
        ep = lk.joint(e).placement
        if not (isinstance(ep, Rigid) and ep.form in ("coords", "polar")):
            return None
        if tuple(ep.frame) == (lp.crank, lp.joint):
            kind = "coupler"
        elif tuple(ep.frame) == (lp.ground, lp.joint):
            kind = "rocker"
        else:
            return None
        t = self.tracked
        tp = lk.joint(t).placement
        if t != g and not (isinstance(tp, Rigid) and tp.form == "coords"
                           and set(tp.frame) == {e, g}):
            return None
        j1, j2 = self.program._link_frame(self.link)
        if not {j1, j2} <= {e, g, t}:
            return None
        pa = lk.joint(lp.pivot).placement
        pd = lk.joint(lp.ground).placement
        if not isinstance(pa, Ground) or not isinstance(pd, Ground | GroundPolar):
            return None
        names = {v: i for i, v in enumerate(self.variables)}

        idx = np.unique(np.linspace(0, self.n_points - 1, min(self.n_points, 5)).round()
                        .astype(int))
        dyads = burmester_dyads(self.targets[idx], self.target_angles[idx])
        if len(dyads) < 2:
            return None
        cs = np.array([d[0] for d in dyads])
        ms = np.array([d[1] for d in dyads])
        L = float(np.ptp(self.targets.real) + np.ptp(self.targets.imag))
        g_ok = np.ones(cs.size, dtype=bool) if t != g else np.abs(ms) <= 1e-6 * L
        lib = _LibraryLoop.read(self._linkage_setting, lp, ep)
        A_fixed = not any(isinstance(r, str) and r in names for r in (pa.x, pa.y))
        A_now = complex(float(self._value(pa.x)), float(self._value(pa.y))) if A_fixed \
            else None
        P, E1 = self.targets, np.exp(1j * self.target_angles)

        # ---- the candidates as columns: points (complex) and numbers, (n,)
        cols: dict[str, NDArray[Any]] = {}
        if kind == "coupler":
            rows = []  # (a, d, f, w): B, C, G dyads and E = B + w (C - B) in body terms
            ws = [0.0, 1.0] + ([lib.e_rel] if lib is not None and lib.e_rel is not None
                               else [])
            k = cs.size
            for a, d, ff in itertools.permutations(range(k), 3):
                if g_ok[ff]:
                    rows += [(a, d, ff, w) for w in ws]
            parts = []
            if rows:
                a, d, ff = (np.array([r[i] for r in rows]) for i in range(3))
                w = np.array([r[3] for r in rows], dtype=complex)
                mB, mC = ms[a], ms[d]
                A, D = cs[a], cs[d]
                B0, C0 = P[0] + E1[0] * mB, P[0] + E1[0] * mC
                parts.append({"A": A, "D": D, "mB": mB, "mE": mB + w * (mC - mB),
                              "r2": np.abs(B0 - A), "r3": np.abs(mC - mB),
                              "r4": np.abs(C0 - D), "F": cs[ff], "mG": ms[ff],
                              "sigma": _side(B0, D, C0), "w": w})
            if lib is not None:  # E at B, the rest of the input four-bar the library's
                pairs = [(a, ff) for a in range(k) for ff in range(k) if a != ff and g_ok[ff]]
                if pairs:
                    rot = np.array([1, 1j, -1, -1j])
                    a = np.repeat(np.array([p_[0] for p_ in pairs]), rot.size)
                    ff = np.repeat(np.array([p_[1] for p_ in pairs]), rot.size)
                    rot = np.tile(rot, len(pairs))
                    A, mB = cs[a], ms[a]
                    r2 = np.abs(P[0] + E1[0] * mB - A)
                    s = r2 / lib.r2
                    parts.append({"A": A, "D": A + s * rot * (lib.D - lib.A), "mB": mB,
                                  "mE": mB, "r2": r2, "r3": s * lib.r3, "r4": s * lib.r4,
                                  "F": cs[ff], "mG": ms[ff],
                                  "sigma": np.full(a.size, lib.sigma),
                                  "w": np.zeros(a.size, dtype=complex)})
            if not parts:
                return None
            cols = {key: np.concatenate([q[key] for q in parts]) for key in parts[0]}
            B = P[None, :] + E1[None, :] * cols["mB"][:, None]
            th = np.angle(B - cols["A"][:, None])
            e_frame = cols["w"] * cols["r3"]  # E in the frame (B, B -> C)
        else:
            if lib is None:
                return None
            pairs = [(d, ff) for d in range(cs.size) for ff in range(cs.size)
                     if d != ff and g_ok[ff]]
            if not pairs:
                return None
            betas = np.unique(np.r_[np.radians(np.arange(-180.0, 180.0, 5.0)), lib.beta])
            fac = np.array([0.8, 1.0, 1.25])
            d = np.array([p_[0] for p_ in pairs])
            ff = np.array([p_[1] for p_ in pairs])
            grid = np.stack(np.meshgrid(np.arange(d.size), np.arange(betas.size),
                                        np.arange(fac.size), indexing="ij"), -1).reshape(-1, 3)
            d, ff, beta, fc = d[grid[:, 0]], ff[grid[:, 0]], betas[grid[:, 1]], fac[grid[:, 2]]
            D, mE = cs[d], ms[d]
            if A_now is not None:
                A = np.full(D.size, A_now)
                sim = (D - A) / (lib.D - lib.A)
            else:
                r5_now = np.abs(P[0] + E1[0] * mE - D)
                sim = (r5_now / lib.r5).astype(complex)
                A = D - sim * (lib.D - lib.A)
            r2, r3, r4 = fc * np.abs(sim) * lib.r2, np.abs(sim) * lib.r3, np.abs(sim) * lib.r4
            Ek = P[None, :] + E1[None, :] * mE[:, None]
            psi = np.angle(Ek - D[:, None])
            C = D[:, None] + r4[:, None] * np.exp(1j * (psi - beta[:, None]))
            th2, sig2 = _crank_positions(A, r2, r3, C, D)  # (n, N, 2) each
            seqs = []
            for start in (0, 1):
                for s_ in (1.0, -1.0):
                    seqs.append(_greedy_sequence(th2, start, s_))
            th = np.concatenate(seqs)
            first = np.concatenate([sig2[:, 0, start] for start in (0, 1) for _ in (0, 1)])
            rep = len(seqs)
            cols = {"A": np.tile(A, rep), "D": np.tile(D, rep), "mE": np.tile(mE, rep),
                    "r2": np.tile(r2, rep), "r3": np.tile(r3, rep), "r4": np.tile(r4, rep),
                    "F": np.tile(cs[ff], rep), "mG": np.tile(ms[ff], rep), "sigma": first,
                    "r5": np.tile(np.abs(Ek[:, 0] - D), rep), "beta": np.tile(beta, rep)}
            e_frame = cols["r5"] * np.exp(1j * cols["beta"])  # E in the frame (D, D -> C)
        n = th.shape[0]
        ok = np.all(np.isfinite(th), axis=1)
        mE, mG, F = cols["mE"], cols["mG"], cols["F"]
        E0, G0 = P[0] + E1[0] * mE, P[0] + E1[0] * mG

        base = np.clip(np.array([self.program.variable(v).default or 0.0
                                 if v in self.program.columns else 0.0
                                 for v in self.variables]), self.lower, self.upper)
        X = np.repeat(base[None, :], n, axis=0)

        def put(ref: Any, value: Any) -> None:
            if isinstance(ref, str) and ref in names:
                X[:, names[ref]] = value

        A, D = cols["A"], cols["D"]
        put(pa.x, A.real)
        put(pa.y, A.imag)
        if A_now is not None:
            ok &= np.abs(A - A_now) <= 1e-9 * max(L, 1.0)
        if isinstance(pd, GroundPolar):
            put(pd.length, np.abs(D - A))
            put(pd.angle, np.angle(D - A))
        else:
            put(pd.x, D.real)
            put(pd.y, D.imag)
        put(lp.r2, cols["r2"])
        put(lp.l_bc, cols["r3"])
        put(lp.l_dc, cols["r4"])
        put(lk.joint(lp.joint).placement.sign, cols["sigma"])  # type: ignore[union-attr]
        if ep.form == "coords":
            put(ep.a, e_frame.real)
            put(ep.b, e_frame.imag)
        else:
            put(ep.a, np.abs(e_frame))
            put(ep.b, np.angle(e_frame))
        fp = lk.joint(f).placement
        put(fp.x, F.real)  # type: ignore[union-attr]
        put(fp.y, F.imag)  # type: ignore[union-attr]
        put(l_eg, np.abs(mG - mE))
        put(l_fg, np.abs(G0 - F))
        tau = _side(E0, F, G0) if e_first else _side(F, E0, G0)
        put(g_sign, tau)
        body = {e: mE, g: mG, t: np.zeros(n, dtype=complex)}
        if t != g:
            o1, o2 = (body[q] for q in tp.frame)  # type: ignore[union-attr]
            uv = (0.0 - o1) * np.conj(o2 - o1) / np.abs(o2 - o1)
            put(tp.a, uv.real)  # type: ignore[union-attr]
            put(tp.b, uv.imag)  # type: ignore[union-attr]
        X[:, self._phi] = -np.angle(body[j2] - body[j1])
        phase = lk.input.placement.phase  # type: ignore[union-attr]
        th = th - (float(phase) if not isinstance(phase, str) else
                   X[:, names[phase], None] if phase in names else float(self._value(phase)))
        self._put_timing(X, th, names)
        for j, v in enumerate(self.variables):  # angles into their bounds by whole turns
            if self.variable_kinds[v] == "angle":
                lo, hi = self.lower[j], self.upper[j]
                out = (X[:, j] < lo) | (X[:, j] > hi)
                with np.errstate(invalid="ignore"):  # NaN rows are dropped below
                    X[:, j] = np.where(out, lo + np.mod(X[:, j] - lo, TWO_PI), X[:, j])
        # an exact design outside the bounds is no start: dropped, not clipped
        slack = 1e-9 * np.maximum(self.upper - self.lower, 1.0)
        ok &= np.all(np.isfinite(X), axis=1) & np.all(
            (X >= self.lower - slack) & (X <= self.upper + slack), axis=1)
        X = np.clip(X[ok], self.lower, self.upper)
        if X.shape[0] == 0:
            return None
        ev = self.evaluate(X)
        order = np.lexsort((ev.f, ~ev.feasible))
        X = X[order]
        _, first_ = np.unique(np.round(X, 6), axis=0, return_index=True)
        return X[np.sort(first_)[:keep]]

    def _value(self, ref: Any) -> float:
        """A slot's value where it is not a design variable (a literal or a fixed one)."""
        if not isinstance(ref, str):
            return float(ref)
        v = self.program.variable(ref)
        return float(v.value if v.value is not None else (v.default or 0.0))

    def _put_timing(self, X: NDArray[np.float64], th: NDArray[np.float64],
                    names: Mapping[str, int]) -> None:
        """Crank angles ``th`` (n, N) written in the timing variables (as the four-bar's)."""
        if "theta2_1" in names:
            X[:, names["theta2_1"]] = th[:, 0]
        if self.crank_variables == "angles":
            for k in range(self.n_points):
                X[:, names[f"theta2_{k + 1}"]] = th[:, k]
            return
        with np.errstate(invalid="ignore"):  # NaN rows (no assembly) are dropped later
            dth = np.diff(th, axis=1)
            up, down = np.mod(dth, TWO_PI), np.mod(-dth, TWO_PI)
        pos = up.sum(axis=1) <= down.sum(axis=1)
        if "rotation" in names:
            X[:, names["rotation"]] = np.where(pos, 1.0, -1.0)
        inc = np.where(pos[:, None], up, down)
        for k in range(1, self.n_points):
            X[:, names[f"dtheta2_{k + 1}"]] = inc[:, k - 1]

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


def _side(p1: ArrayLike, p2: ArrayLike, c: ArrayLike) -> NDArray[np.float64]:
    """+1 where ``c`` is left of the directed line p1 -> p2 (an RRR dyad's sign), else -1."""
    p1, p2, c = (np.asarray(v, dtype=complex) for v in (p1, p2, c))
    return np.where((np.conj(p2 - p1) * (c - p1)).imag > 0, 1.0, -1.0)


def _crank_positions(A: NDArray[np.complex128], r2: NDArray[np.float64],
                     r3: NDArray[np.float64], C: NDArray[np.complex128],
                     D: NDArray[np.complex128]
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The two crank positions B (|B − A| = r2, |C − B| = r3) for each C (n, N).

    Returns the crank angles ``arg(B − A)`` and the loop's sign (C left of
    B -> D: +1), each (n, N, 2); NaN angles where the circles do not meet.
    """
    d = C - A[:, None]
    rho = np.abs(d)
    with np.errstate(all="ignore"):
        a = (r2[:, None] ** 2 - r3[:, None] ** 2 + rho * rho) / (2.0 * rho)
        h = np.sqrt(r2[:, None] ** 2 - a * a)  # NaN where they do not meet
        u = d / rho
        B = A[:, None, None] + (a[..., None] + 1j * np.stack([h, -h], -1)) * u[..., None]
    th = np.angle(B - A[:, None, None])
    th = np.where(np.isfinite(B), th, np.nan)
    return th, _side(B, D[:, None, None], C[..., None])


def _greedy_sequence(th2: NDArray[np.float64], start: int, s: float) -> NDArray[np.float64]:
    """Crank angles (n, N) through the poses from candidates ``th2`` (n, N, 2).

    From candidate ``start`` at the first pose, at each next pose the candidate
    reached first turning in direction ``s`` (the least travel to every pose).
    """
    out = np.empty(th2.shape[:2])
    out[:, 0] = th2[:, 0, start]
    with np.errstate(invalid="ignore"):  # NaN: no crank position there
        for k in range(1, th2.shape[1]):  # over the poses, vectorised over the designs
            adv = np.mod(s * (th2[:, k, :] - out[:, k - 1, None]), TWO_PI)
            out[:, k] = out[:, k - 1] + s * np.min(
                np.where(np.isfinite(adv), adv, np.inf), axis=1)
    return out


@dataclass(frozen=True)
class _LibraryLoop:
    """The input four-bar of a linkage's library design (its defaults, unscaled)."""

    A: complex
    D: complex
    r2: float
    r3: float
    r4: float
    sigma: float
    r5: float  # |E − D| where E rides on the rocker, else nan
    beta: float  # angle of D -> E from D -> C (rocker), else nan
    e_rel: complex | None  # E in the frame (B, B -> C) over |BC| (coupler), else None

    @classmethod
    def read(cls, setting: Any, lp: Any, ep: Any) -> _LibraryLoop | None:
        from ..kinematics.linkage import LinkageError
        from .task import resolve_linkage

        try:
            base = resolve_linkage(setting)
            prog = base.compile()
            x = prog.default_design()[None, :]
            m = prog(x, np.zeros((1, 1)))
        except (LinkageError, ValueError, KeyError):
            return None
        raw = {v.name: (v.value if v.fixed else v.default) for v in base.variables}

        def val(ref: Any) -> float:
            if not isinstance(ref, str):
                return float(ref)
            r = raw.get(ref)
            return math.nan if r is None else float(r)

        pt = {j: complex(m.point(j)[0, 0]) for j in (lp.pivot, lp.ground, lp.crank, lp.joint)}
        r2, r3, r4 = val(lp.r2), val(lp.l_bc), val(lp.l_dc)
        sg = base.joint(lp.joint).placement.sign
        if not all(np.isfinite(v) for v in (*pt.values(), r2, r3, r4)) or \
                pt[lp.pivot] == pt[lp.ground] or min(r2, r3, r4) <= 0.0:
            return None
        a, b = val(ep.a), val(ep.b)
        w = complex(a, b) if ep.form == "coords" else a * complex(math.cos(b), math.sin(b))
        rocker = tuple(ep.frame) == (lp.ground, lp.joint)
        return cls(pt[lp.pivot], pt[lp.ground], r2, r3, r4, 1.0 if val(sg) >= 0 else -1.0,
                   abs(w) if rocker else math.nan,
                   math.atan2(w.imag, w.real) if rocker else math.nan,
                   None if rocker or not np.isfinite(w) else w / r3)
