"""Four-bar path generation: a coupler point through prescribed points.

The classic dimensional-synthesis problem (the problem that seed 000's eq. 1 /
B5–B6 variable list was copied from): find a four-bar ABCD and a coupler point
P whose path passes through N target points.

Design vector
-------------
``x0, y0`` crank pivot A; ``theta0`` angle of the ground link A → D; ``r1``
ground, ``r2`` crank, ``r3`` coupler, ``r4`` rocker; ``rcx, rcy`` the coupler
point in the coupler's frame (origin B, x axis B → C, seed 000 eq. A.15); then,
depending on the timing:

* no prescribed timing: one crank-angle variable per target.  With
  ``crank_variables="angles"`` these are the absolute angles ``theta2_1 …
  theta2_N``; with ``"increments"`` (the default) ``theta2_1`` and the
  magnitudes ``dtheta2_2 … dtheta2_N`` (in [0, 2π]) of the crank's turn from
  one target to the next, ``θ2_k = θ2_1 + s·Σ_{i<=k} dtheta2_i``, with the
  direction ``s = ±1`` fixed by ``direction`` or picked by the sign of the
  variable ``rotation`` in [−1, 1].  Both describe the same mechanisms and
  motions; the increments turn the order condition into the linear
  ``Σ dtheta2 <= 2π`` and make the search much more reliable (the
  package's L-SHADE, 1e5 evaluations, seeds 0–2, RMS distance: closed
  12-point ellipse with semi-axes 1 and 0.5, 6.6e-4–9.2e-4 against
  6.5e-4–0.57 with absolute angles; 10 points on a unit straight line,
  2.2e-4–1.3e-3 against 2.4e-4–0.16);
* prescribed absolute crank angles: nothing more;
* prescribed start + increments: ``theta2_start`` when the start is free;

and ``sigma`` (its sign picks the circuit) when the circuit is left free.

Kinematics go through :func:`~mechsynth.kinematics.fourbar.fourbar_pose` and
:func:`~mechsynth.kinematics.fourbar.coupler_point` (conventions there: angles
absolute from +x, circuit sigma = +1 puts C left of B → D).

Objective
---------
``J = Σ_k |P(θ2_k) − T_k|²`` (length unit²).  Metrics: RMS ``sqrt(J/N)``, mean
and max distance.

The motion, and the three classic defects
-----------------------------------------
The crank moves monotonically from ``θ2_1`` through every target angle in
turn, in one direction of rotation (counter-clockwise, clockwise or whichever
is shorter, setting ``direction``).  For a closed path (targets cyclic) it
then goes back to ``θ2_1``: one full turn.  Along that arc the diagonal
``BD² = r1² + r2² − 2·r1·r2·cos(θ2 − θ0)`` takes every value between its
extremes, which are found in closed form (the arc's end points, plus
``θ2 − θ0 ≡ 0`` or ``π`` when the arc contains them).  Hence, exactly and
without sampling:

* **order defect**: the target crank angles, taken in the direction of
  rotation from ``θ2_1``, lie within one turn: ``Σ_k dtheta2_k ≤ 2π`` with the
  increments encoding, ``Σ_k mod(±(θ2_{k+1} − θ2_k), 2π) ≤ 2π`` with absolute
  angles (constraint ``order``; prescribed timing is checked when the problem
  is built);
* **branch defect**: the loop stays assembled along the whole arc (between the
  targets too): ``|r3 − r4| ≤ BD ≤ r3 + r4`` at the extremes of BD
  (constraint ``motion_assembly``).  The triangle BCD then never flattens
  strictly inside the arc, so the solution with a fixed sigma is continuous
  and the mechanism cannot toggle onto its other branch between two targets;
* **circuit defect**: one sigma is used at every position, so every target is
  reached on the same circuit; with ``motion_assembly`` it is reached
  *continuously* on that circuit.

Further constraints: assembly at every target (the only *imaginary* ones;
the triangle margin of B, C, D, seed 000 eqs. 7–8), Grashof's criterion, the
crank as shortest link (a crank-rocker, or a double-crank with r1 = r2), or
the looser "full rotation" (the shortest link is the crank or the ground), and
the transmission angle ``μ = acos((r3² + r4² − BD²)/(2·r3·r4))`` (seed 000 eq. 6,
seed 002 eqs. 50–53) within ``[μ_min, μ_max]`` along the arc; μ is monotone in
BD, so its extremes along the arc are exact too.  The default range is
[30°, 150°]: looser than the 40°–45° rule of thumb (seed 002 uses 45°), so
that it only rules out near-toggle designs unless the user asks for more.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.fourbar import (
    GrashofType,
    coupler_point,
    fourbar_pose,
    grashof_type,
    transmission_angle,
)
from ..kinematics.loops import triangle_margin
from .base import Constraint, Problem

__all__ = ["CONSTRAINT_SWITCHES", "DEFAULT_TRANSMISSION", "FourBarPathProblem", "default_bounds"]

TWO_PI = 2.0 * math.pi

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

_MECH_VARS = ("x0", "y0", "theta0", "r1", "r2", "r3", "r4", "rcx", "rcy")
_LENGTHS = ("r1", "r2", "r3", "r4")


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
    """Default variable bounds scaled to the target cloud.

    With ``L`` the diagonal of the targets' bounding box and ``c`` its centre:
    link lengths in ``[0.02·L, 4·L]``, the crank pivot in ``c ± 3·L``, the coupler
    point in ``±4·L``, crank increments in ``[0, 2π]``, ``sigma`` and
    ``rotation`` in ``[−1, 1]``.  The periodic angles get two turns, ``theta0``
    in ``[−2π, 2π]`` and absolute crank angles in ``[−π, 3π]``: every angle then
    has a representative at least π away from both bounds, so an optimiser
    never converges against a bound that only cuts the circle (with
    ``[0, 2π]`` a start angle near 0 got stuck at 2π in about half of the
    L-SHADE runs of an 8-point prescribed-timing problem).
    """
    z = _as_targets(targets)
    lo = complex(z.real.min(), z.imag.min())
    hi = complex(z.real.max(), z.imag.max())
    L = abs(hi - lo)
    c = 0.5 * (lo + hi)
    return {
        "lengths": (0.02 * L, 4.0 * L),
        "x0": (c.real - 3.0 * L, c.real + 3.0 * L),
        "y0": (c.imag - 3.0 * L, c.imag + 3.0 * L),
        "theta0": (-TWO_PI, TWO_PI),
        "rcx": (-4.0 * L, 4.0 * L),
        "rcy": (-4.0 * L, 4.0 * L),
        "theta2": (-math.pi, 3.0 * math.pi),
        "dtheta2": (0.0, TWO_PI),
        "theta2_start": (-math.pi, 3.0 * math.pi),
        "sigma": (-1.0, 1.0),
        "rotation": (-1.0, 1.0),
    }


class FourBarPathProblem(Problem):
    """Four-bar path generation through N target points (see the module docstring).

    Parameters
    ----------
    targets : array_like
        ``(N, 2)`` rows of ``[x, y]`` (or N complex numbers), in ``length_unit``.
    closed : bool or None
        ``None`` (default) detects a closed path: the last target equal to the
        first (within ``close_tol`` times the target size).  A closed path drops
        that repeated last row and treats the targets as cyclic: the crank makes
        one full turn through them.  ``True`` with distinct first and last rows
        makes the targets cyclic as given.
    timing : mapping or None
        ``None``: crank angles are design variables.  ``{"angles": [...]}``:
        absolute crank angles θ2 (rad, from +x), one per target row as given.
        ``{"start": s, "increments": [...]}``: ``θ2_1 = s`` (rad; ``None`` makes it
        the design variable ``theta2_start``), then one increment per
        consecutive pair of target rows as given.  Prescribed angles must turn in
        one direction, within one turn (closed: the repeated last row, when
        given, must complete exactly one turn).
    circuit : {1, -1, "free"}
        Fixed circuit sigma, or ``"free"``: the variable ``sigma`` in [−1, 1]
        picks it (sign, 0 counting as +1).
    direction : {"either", "ccw", "cw"}
        Direction of crank rotation through the targets (free timing only;
        with prescribed timing it must agree with the increments' sign).
    crank_variables : {"increments", "angles"}
        Encoding of the free crank angles (see the module docstring).
    constraints : mapping of str to bool, optional
        Switches for ``grashof``, ``crank_shortest``, ``full_rotation``,
        ``order``, ``motion_assembly``, ``transmission`` (defaults in
        :data:`CONSTRAINT_SWITCHES`; ``order`` applies to free timing only).
    transmission : (float, float)
        Allowed transmission angle range along the motion, radians
        (default 30°–150°).
    bounds : mapping of str to (float, float), optional
        Overrides of :func:`default_bounds`: a variable name, ``"lengths"``
        (r1..r4), ``"pivot"`` (x0 and y0 alike), ``"theta2"`` (every
        absolute crank-angle variable: theta2_1..theta2_N, or theta2_1 alone
        with increments) or ``"dtheta2"`` (every increment; minimum >= 0).
        Lengths must have a positive lower bound.
    length_unit : {"m", "mm"}
        Unit of every length.
    close_tol : float
        Relative tolerance of the closed-path detection.
    curve_samples : int
        Crank positions used to draw the full-turn coupler curve in :meth:`describe`.
    """

    name: ClassVar[str] = "path"
    #: fewest target points accepted (open or closed).
    min_targets: ClassVar[int] = 3

    def __init__(
        self,
        targets: ArrayLike,
        *,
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
    ) -> None:
        rows = _as_targets(targets)
        if rows.size < self.min_targets:
            raise ValueError(
                f"path: need at least {self.min_targets} target points, got {rows.size}"
            )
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
            raise ValueError(
                f"path: target points {k + 1} and {k + 2} coincide (consecutive duplicates)"
            )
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
            raise ValueError(
                f"path: a closed path needs at least {self.min_targets} distinct points, "
                f"got {self.targets.size}"
            )
        self.n_points = int(self.targets.size)

        if isinstance(circuit, bool | np.bool_) or circuit not in (1, -1, "free"):
            raise ValueError(f"path: circuit must be 1, -1 or 'free', got {circuit!r}")
        self.circuit = circuit
        if direction not in ("either", "ccw", "cw"):
            raise ValueError(f"path: direction must be 'either', 'ccw' or 'cw', got {direction!r}")
        self.direction = direction
        if crank_variables not in ("increments", "angles"):
            raise ValueError(
                f"path: crank_variables must be 'increments' or 'angles', got {crank_variables!r}"
            )
        self.crank_variables = crank_variables

        switches = dict(CONSTRAINT_SWITCHES)
        for k, v in (constraints or {}).items():
            if k not in switches:
                raise ValueError(
                    f"path: unknown constraint {k!r}; allowed: {', '.join(CONSTRAINT_SWITCHES)}"
                )
            if not isinstance(v, bool | np.bool_):
                raise ValueError(f"path: constraint switch {k!r} must be true or false, got {v!r}")
            switches[k] = bool(v)

        try:
            mu = [float(v) for v in transmission]
        except (TypeError, ValueError):
            mu = []
        if len(mu) != 2 or not (0.0 <= mu[0] < mu[1] <= math.pi):
            raise ValueError(
                f"path: transmission range must be [min, max] with 0 <= min < max <= pi rad, "
                f"got {list(transmission)}"
            )
        self.mu_range = (mu[0], mu[1])
        if (
            isinstance(curve_samples, bool)
            or not isinstance(curve_samples, int | np.integer)
            or not 8 <= curve_samples <= 100_000
        ):
            raise ValueError(
                f"path: curve_samples must be an integer in [8, 100000], got {curve_samples!r}"
            )
        self.curve_samples = int(curve_samples)
        if not (isinstance(close_tol, int | float) and 0.0 <= close_tol < 1.0):
            raise ValueError(f"path: close_tol must be a number in [0, 1), got {close_tol!r}")
        self.close_tol = float(close_tol)

        try:
            self._setup_timing(timing)
        except TypeError as e:
            raise ValueError(f"path: timing values must be numbers ({e})") from None
        if self.timing_mode != "free":
            switches["order"] = False  # prescribed angles are validated above
            if direction != "either" and (direction == "ccw") != (self._dir > 0):
                raise ValueError(
                    f"path: direction {direction!r} contradicts the prescribed crank increments"
                )
        self.switches = switches

        names = list(_MECH_VARS)
        if self.timing_mode == "free" and crank_variables == "angles":
            names += [f"theta2_{k + 1}" for k in range(self.n_points)]
        elif self.timing_mode == "free":
            names += ["theta2_1"] + [f"dtheta2_{k + 1}" for k in range(1, self.n_points)]
            if direction == "either":
                names.append("rotation")
        elif self.timing_mode == "increments" and self._start is None:
            names.append("theta2_start")
        if circuit == "free":
            names.append("sigma")
        self.variables = tuple(names)
        if bounds is not None and not isinstance(bounds, Mapping):
            raise ValueError(f"path: bounds must be a mapping of [min, max], got {bounds!r}")
        self.lower, self.upper, self._bounds_in = self._make_bounds(bounds or {})
        self.constraints = self._make_constraints()

    # ------------------------------------------------------------ settings
    def _setup_timing(self, timing: Mapping[str, Any] | None) -> None:
        n_rows = self._rows.size
        self._timing_in: dict[str, Any] | None = None
        self._start: float | None = None
        if timing is None:
            self.timing_mode = "free"
            return
        if not isinstance(timing, Mapping):
            raise ValueError(f"path: timing must be a mapping or None, got {timing!r}")
        keys = set(timing)
        if keys == {"angles"}:
            ang = np.asarray(timing["angles"], dtype=float).reshape(-1)
            if ang.size != n_rows:
                raise ValueError(
                    f"path: timing lists {ang.size} crank angles for {n_rows} target points "
                    "(one per target row is required)"
                )
            if not np.all(np.isfinite(ang)):
                raise ValueError("path: timing angles must be finite")
            inc = np.diff(ang)
            self.timing_mode = "absolute"
            self._start = float(ang[0])
            self._timing_in = {"angles": [float(v) for v in ang]}
        elif keys <= {"start", "increments"} and "increments" in keys:
            inc = np.asarray(timing["increments"], dtype=float).reshape(-1)
            if inc.size != n_rows - 1:
                raise ValueError(
                    f"path: timing lists {inc.size} increments for {n_rows} target points "
                    f"(one per consecutive pair, {n_rows - 1}, is required)"
                )
            if not np.all(np.isfinite(inc)):
                raise ValueError("path: timing increments must be finite")
            start = timing.get("start")
            if start is not None:
                start = float(start)
                if not math.isfinite(start):
                    raise ValueError("path: timing start must be finite")
            self.timing_mode = "increments"
            self._start = start
            self._timing_in = {"start": start, "increments": [float(v) for v in inc]}
        else:
            raise ValueError(
                f"path: timing must be {{'angles': [...]}} or {{'start': s, 'increments': [...]}},"
                f" got keys {sorted(keys)}"
            )
        if np.any(inc == 0.0) or not (np.all(inc > 0) or np.all(inc < 0)):
            raise ValueError(
                "path: prescribed crank increments must be non-zero and all of one sign "
                "(one direction of rotation)"
            )
        total = float(inc.sum())
        tol = 1e-9 * TWO_PI
        if self.dropped_last:
            if abs(abs(total) - TWO_PI) > 1e-6:
                raise ValueError(
                    "path: for a closed path whose last row repeats the first, the prescribed "
                    f"crank angles must turn exactly once (2π); they turn {total:.6g} rad"
                )
            inc = inc[:-1]
            total = float(inc.sum())
        limit = TWO_PI - tol if self.closed else TWO_PI + tol
        if abs(total) > limit:
            raise ValueError(
                f"path: prescribed crank angles turn {abs(total):.6g} rad, more than one turn"
            )
        self._dir = 1.0 if inc[0] > 0 else -1.0
        self._offsets = np.concatenate([[0.0], np.cumsum(inc)])  # θ2_k − θ2_1

    def bound_keys(self) -> tuple[str, ...]:
        """Keys accepted by the ``bounds`` setting: every variable and the groups."""
        groups = ["lengths", "pivot"]
        if self.timing_mode == "free":
            groups.append("theta2")
            if self.crank_variables == "increments":
                groups.append("dtheta2")
        return (*groups, *self.variables)

    def _make_bounds(
        self, bounds: Mapping[str, Any]
    ) -> tuple[np.ndarray, np.ndarray, dict[str, tuple[float, float]]]:
        b = default_bounds(self.targets)
        allowed = set(self.bound_keys())
        per: dict[str, tuple[float, float]] = {}
        for key, val in bounds.items():
            if key not in allowed:
                raise ValueError(
                    f"path: unknown bounds key {key!r}; allowed: {', '.join(self.bound_keys())}"
                )
            try:
                lo, hi = (float(v) for v in val)
            except (TypeError, ValueError):
                raise ValueError(
                    f"path: bounds {key!r} must be [min, max] numbers, got {val!r}"
                ) from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"path: bounds {key!r} must be finite, got [{lo}, {hi}]")
            if not lo < hi:
                raise ValueError(f"path: bounds {key!r} need min < max, got [{lo}, {hi}]")
            if (key == "dtheta2" or key.startswith("dtheta2_")) and lo < 0.0:
                raise ValueError(
                    f"path: bounds {key!r} of crank increments need a minimum >= 0 "
                    f"(the direction is set apart), got [{lo}, {hi}]"
                )
            if (key == "lengths" or key in _LENGTHS) and lo <= 0.0:
                raise ValueError(
                    f"path: length bounds {key!r} need a positive minimum, got [{lo}, {hi}]"
                )
            per[key] = (lo, hi)
        lower, upper = [], []
        for v in self.variables:
            if v in _LENGTHS:
                lo, hi = per.get(v, per.get("lengths", b["lengths"]))
            elif v in ("x0", "y0"):
                lo, hi = per.get(v, per.get("pivot", b[v]))
            elif v.startswith("theta2_") and v != "theta2_start":
                lo, hi = per.get(v, per.get("theta2", b["theta2"]))
            elif v.startswith("dtheta2_"):
                lo, hi = per.get(v, per.get("dtheta2", b["dtheta2"]))
            else:
                lo, hi = per.get(v, b[v])
            lower.append(lo)
            upper.append(hi)
        return np.array(lower), np.array(upper), per

    def _make_constraints(self) -> tuple[Constraint, ...]:
        u = self.length_unit
        cons = [
            Constraint(
                f"assembly[{k + 1}]",
                "imaginary",
                "seed 000 eqs. 7–8",
                f"loop closes at target {k + 1}: max(BD, r3, r4) − sum of the other two ≤ 0 ({u})",
            )
            for k in range(self.n_points)
        ]
        s = self.switches
        if s["grashof"]:
            cons.append(
                Constraint(
                    "grashof",
                    "infeasible",
                    "Grashof s + l ≤ p + q",
                    f"2·(shortest + longest) − (r1 + r2 + r3 + r4) ≤ 0 ({u})",
                )
            )
        if s["crank_shortest"]:
            cons.append(
                Constraint(
                    "crank_shortest",
                    "infeasible",
                    "crank-rocker condition",
                    f"r2 − min(r1, r3, r4) ≤ 0 ({u})",
                )
            )
        if s["full_rotation"]:
            cons.append(
                Constraint(
                    "full_rotation",
                    "infeasible",
                    "Grashof crank (crank or ground shortest)",
                    f"min(r1, r2) − min(r3, r4) ≤ 0 ({u})",
                )
            )
        if s["order"]:
            cons.append(
                Constraint(
                    "order",
                    "infeasible",
                    "order defect",
                    "Σ crank increments in the direction of rotation − 2π ≤ 0 (rad)",
                )
            )
        if s["motion_assembly"]:
            cons.append(
                Constraint(
                    "motion_assembly",
                    "infeasible",
                    "branch defect (seed 000 eqs. 7–8)",
                    f"max(|r3 − r4| − min BD, max BD − (r3 + r4)) ≤ 0 along the crank arc ({u})",
                )
            )
        if s["transmission"]:
            lo, hi = (math.degrees(v) for v in self.mu_range)
            cons.append(
                Constraint(
                    "transmission_min",
                    "infeasible",
                    "seed 000 eq. 6; seed 002 eq. 52",
                    f"{lo:g}° − min μ along the crank arc ≤ 0 (rad)",
                )
            )
            cons.append(
                Constraint(
                    "transmission_max",
                    "infeasible",
                    "seed 002 eq. 53",
                    f"max μ along the crank arc − {hi:g}° ≤ 0 (rad)",
                )
            )
        return tuple(cons)

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem (targets as given)."""
        return {
            "targets": [[float(z.real), float(z.imag)] for z in self._rows],
            "closed": self.closed,
            "timing": self._timing_in,
            "circuit": self.circuit,
            "direction": self.direction,
            "crank_variables": self.crank_variables,
            "constraints": dict(self.switches),
            "transmission": list(self.mu_range),
            "bounds": {k: list(v) for k, v in self._bounds_in.items()},
            "length_unit": self.length_unit,
            "close_tol": self.close_tol,
            "curve_samples": self.curve_samples,
        }

    # ---------------------------------------------------------- kinematics
    def _col(self, X: NDArray[np.float64], name: str) -> NDArray[np.float64]:
        return X[:, self.variables.index(name), None]

    def _sigma(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.circuit == "free":
            return np.where(self._col(X, "sigma") >= 0.0, 1.0, -1.0)
        return np.full((X.shape[0], 1), float(self.circuit))

    def _rotation(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Direction of rotation (n, 1) of the increments encoding."""
        if self.direction == "either":
            return np.where(self._col(X, "rotation") >= 0.0, 1.0, -1.0)
        return np.full((X.shape[0], 1), 1.0 if self.direction == "ccw" else -1.0)

    def crank_angles(self, X: ArrayLike) -> NDArray[np.float64]:
        """Crank angles θ2 at the targets, shape (n, N)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.timing_mode == "free":
            i = self.variables.index("theta2_1")
            if self.crank_variables == "angles":
                return X[:, i : i + self.n_points]
            cum = np.cumsum(X[:, i + 1 : i + self.n_points], axis=1)
            d = self._rotation(X)
            return np.concatenate([X[:, i, None], X[:, i, None] + d * cum], axis=1)
        start = self._col(X, "theta2_start") if self._start is None else self._start
        return np.broadcast_to(start + self._offsets, (X.shape[0], self.n_points))

    def _motion(self, X: NDArray[np.float64], th: NDArray[np.float64]):
        """Direction (n,1), order excess (n,) and signed total crank travel (n,)."""
        if self.timing_mode != "free":
            span = self._offsets[-1]
            d = np.full((X.shape[0], 1), self._dir)
            total = np.full(X.shape[0], self._dir * TWO_PI if self.closed else span)
            return d, np.zeros(X.shape[0]), total
        if self.crank_variables == "increments":
            i = self.variables.index("theta2_1")
            d = self._rotation(X)[:, 0]
            travel = X[:, i + 1 : i + self.n_points].sum(axis=1)
            total = d * (TWO_PI if self.closed else travel)
            return d[:, None], travel - TWO_PI, total
        dth = np.diff(th, axis=1)
        sp = np.mod(dth, TWO_PI).sum(axis=1)
        sn = np.mod(-dth, TWO_PI).sum(axis=1)
        if self.direction == "ccw":
            d = np.ones(X.shape[0])
        elif self.direction == "cw":
            d = -np.ones(X.shape[0])
        else:
            d = np.where(sp <= sn, 1.0, -1.0)
        travel = np.where(d > 0, sp, sn)
        excess = travel - TWO_PI
        total = d * (TWO_PI if self.closed else travel)
        return d[:, None], excess, total

    def _bd_range(self, X, th, total):
        """Exact min and max of |BD| along the crank arc θ2_1 → θ2_1 + total."""
        r1, r2 = self._col(X, "r1")[:, 0], self._col(X, "r2")[:, 0]
        th0 = self._col(X, "theta0")[:, 0]
        a = th[:, 0] - th0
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

    def pose(self, X: ArrayLike, theta2: ArrayLike | None = None):
        """Four-bar pose and coupler point at ``theta2`` (default: the target crank angles).

        Returns ``(FourBarPose, P)`` with arrays shaped (n, positions).
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        th = self.crank_angles(X) if theta2 is None else np.asarray(theta2, dtype=float)
        c = {k: self._col(X, k) for k in _MECH_VARS}
        p = fourbar_pose(
            c["r1"],
            c["r2"],
            c["r3"],
            c["r4"],
            c["theta0"],
            th,
            sigma=self._sigma(X),
            x0=c["x0"],
            y0=c["y0"],
        )
        return p, coupler_point(p, c["rcx"], c["rcy"])

    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        th = self.crank_angles(X)
        pose, P = self.pose(X, th)
        err = P - self.targets[None, :]
        f = (err.real * err.real + err.imag * err.imag).sum(axis=1)
        r1, r2, r3, r4 = (self._col(X, k)[:, 0] for k in _LENGTHS)
        bd = np.abs(pose.D - pose.B)
        cols = [triangle_margin(bd, r3[:, None], r4[:, None])]
        s = self.switches
        if s["grashof"]:
            L = np.stack([r1, r2, r3, r4])
            cols.append((2.0 * (L.min(axis=0) + L.max(axis=0)) - L.sum(axis=0))[:, None])
        if s["crank_shortest"]:
            cols.append((r2 - np.minimum(np.minimum(r1, r3), r4))[:, None])
        if s["full_rotation"]:
            cols.append((np.minimum(r1, r2) - np.minimum(r3, r4))[:, None])
        _, excess, total = self._motion(X, th)
        if s["order"]:
            cols.append(excess[:, None])
        if s["motion_assembly"] or s["transmission"]:
            bdmin, bdmax = self._bd_range(X, th, total)
            if s["motion_assembly"]:
                g = np.maximum(np.abs(r3 - r4) - bdmin, bdmax - (r3 + r4))
                cols.append(g[:, None])
            if s["transmission"]:
                cols.append((self.mu_range[0] - transmission_angle(r3, r4, bdmin))[:, None])
                cols.append((transmission_angle(r3, r4, bdmax) - self.mu_range[1])[:, None])
        return f, np.concatenate(cols, axis=1)

    # ------------------------------------------------------------ reports
    def describe(self, x: ArrayLike) -> dict[str, Any]:
        """Metrics, targets and generated points, coupler curve, poses, constraints."""
        x = np.asarray(x, dtype=float).reshape(-1)
        X = x[None, :]
        th = self.crank_angles(X)
        pose, P = self.pose(X, th)
        d = np.abs(P[0] - self.targets)
        ev = self.evaluate(X)
        r = self.design_dict(x)
        direction, excess, total = self._motion(X, th)
        bdmin, bdmax = self._bd_range(X, th, total)
        mu_lo = float(transmission_angle(r["r3"], r["r4"], bdmin[0]))
        mu_hi = float(transmission_angle(r["r3"], r["r4"], bdmax[0]))
        gt = int(grashof_type(r["r1"], r["r2"], r["r3"], r["r4"]))
        finite = bool(np.all(np.isfinite(d)))
        metrics = {
            "objective": float(ev.f[0]),
            "rms_distance": float(np.sqrt(np.mean(d**2))) if finite else math.inf,
            "mean_distance": float(np.mean(d)) if finite else math.inf,
            "max_distance": float(np.max(d)) if finite else math.inf,
            "transmission_min_deg": math.degrees(mu_lo),
            "transmission_max_deg": math.degrees(mu_hi),
            "crank_travel_deg": math.degrees(abs(float(total[0]))),
        }
        # full-turn coupler curve, split where the loop does not close
        t = r["theta0"] + np.linspace(0.0, TWO_PI, self.curve_samples + 1)
        cp, cP = self.pose(X, t[None, :])
        ok = cp.assembled[0] & np.isfinite(cP[0])
        curves: dict[str, list[list[float]]] = {}
        for i, seg in enumerate(_segments(cP[0], ok)):
            curves["coupler_curve" if i == 0 else f"coupler_curve_{i + 1}"] = seg
        # the arc actually travelled, from the first target onwards
        s = np.linspace(0.0, 1.0, max(16, self.curve_samples // 2))
        mt = th[0, 0] + float(total[0]) * s
        mp, mP = self.pose(X, mt[None, :])
        for i, seg in enumerate(_segments(mP[0], mp.assembled[0] & np.isfinite(mP[0]))):
            curves["motion" if i == 0 else f"motion_{i + 1}"] = seg
        picks = {"first": 0, "middle": self.n_points // 2, "last": self.n_points - 1}
        poses = {}
        for nm, k in picks.items():
            joints = {
                "A": pose.A[0, k],
                "B": pose.B[0, k],
                "C": pose.C[0, k],
                "D": pose.D[0, k],
                "P": P[0, k],
            }
            if not all(np.isfinite(z) for z in joints.values()):
                continue
            poses[nm] = {
                "joints": {j: [float(z.real), float(z.imag)] for j, z in joints.items()},
                "links": [["A", "B"], ["C", "D"]],
                "ternary": [["B", "C", "P"]],
                "ground": [["A", "D"]],
                "target": k + 1,
            }
        gen = [[float(z.real), float(z.imag)] if np.isfinite(z) else None for z in P[0]]
        return {
            "metrics": metrics,
            "points": {
                "targets": [[float(z.real), float(z.imag)] for z in self.targets],
                "generated": [g for g in gen if g is not None],
            },
            "curves": curves,
            "poses": poses,
            "constraints": self.constraint_report(x),
            "path": {
                "closed": self.closed,
                "timing": self.timing_mode,
                "circuit": int(self._sigma(X)[0, 0]),
                "direction": "ccw" if direction[0, 0] > 0 else "cw",
                "grashof_type": GrashofType(gt).name.lower(),
                "crank_angles_deg": [math.degrees(float(v)) for v in th[0]],
                "distances": [float(v) if np.isfinite(v) else None for v in d],
                "order_excess_rad": float(excess[0]),
            },
        }

    def cycle(self, x: ArrayLike, n_frames: int = 120) -> dict[str, Any]:
        """One design over a full crank turn, frame by frame (JSON-able, for animation).

        The turn starts at the first target's crank angle θ2_1 and runs in the
        design's direction of rotation, so the coupler point passes the targets
        in order (an open path's motion covers only part of this turn).  All
        frames come from one vectorised :meth:`pose` call; each frame is drawn
        like the ``poses`` of :meth:`describe` (ground A–D, crank A–B, coupler
        B–C with the coupler point P as a ternary link, rocker C–D).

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
            (among the joints present) and ``point``: the coupler point P, or
            None where it does not assemble; ``unit``: :attr:`length_unit`.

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
            raise ValueError(f"path: n_frames must be an integer >= 1, got {n_frames!r}")
        X = np.asarray(x, dtype=float).reshape(1, -1)
        if X.shape[1] != self.dim:
            raise DesignError(f"{self.name}: a design has {self.dim} variables, got {X.shape[1]}")
        th = self.crank_angles(X)
        direction = float(self._motion(X, th)[0][0, 0])
        angles = np.mod(
            th[0, 0] + direction * TWO_PI * np.arange(int(n_frames)) / n_frames, TWO_PI
        )
        links = [["A", "D"], ["A", "B"], ["B", "C"], ["C", "D"]]
        ternary = [["B", "C", "P"]]
        frames: list[dict[str, Any]] = []
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            pose, P = self.pose(X, angles[None, :])
            pts = {"A": pose.A[0], "B": pose.B[0], "C": pose.C[0], "D": pose.D[0], "P": P[0]}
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
                        "ternary": [t for t in ternary if all(q in joints for q in t)],
                        "point": joints.get("P"),
                    }
                )
        return {
            "angles": [float(a) for a in angles],
            "frames": frames,
            "unit": self.length_unit,
        }


def _segments(z: NDArray[np.complex128], ok: NDArray[np.bool_]) -> list[list[list[float]]]:
    """Runs of consecutive ``ok`` samples as ``[[x, y], ...]`` lists (length >= 2)."""
    out: list[list[list[float]]] = []
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return out
    breaks = np.flatnonzero(np.diff(idx) > 1)
    for run in np.split(idx, breaks + 1):
        if run.size >= 2:
            out.append([[float(v.real), float(v.imag)] for v in z[run]])
    return out
