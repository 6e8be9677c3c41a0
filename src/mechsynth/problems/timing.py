"""Input timing of a synthesis task: the crank angle at each target, free or prescribed.

A task on a one-input linkage (path, motion, function) reaches target ``k`` at
input ``θ_k`` (the crank angle, radians).  :class:`Timing` turns a setting into
design variables and back:

* **free**, encoded as ``increments`` (default): ``theta2_1`` and the magnitudes
  ``dtheta2_2 … dtheta2_N`` in [0, 2π] of the turn from one target to the next,
  ``θ_k = θ_1 + s·Σ_{i<=k} dtheta2_i``, the direction ``s = ±1`` fixed by
  ``direction`` or picked by the sign of the variable ``rotation``; the order
  condition is then the linear ``Σ dtheta2 <= 2π``;
* **free**, encoded as ``angles``: ``theta2_1 … theta2_N`` (absolute);
* **free**, ``solved``: no variables; a task solves each target's input per
  design (the input at which the tracked point comes closest,
  :func:`~mechsynth.kinematics.solve.solve_inputs`), and the order condition
  reads the solved angles as the ``angles`` encoding does;
* **free**, ``ordered``: no variables; the inputs are solved per design as the
  closest assignment that reaches the targets in order within one turn
  (:func:`~mechsynth.kinematics.solve.solve_ordered_inputs`), so the order
  condition holds by construction;
* **prescribed absolute** (``{"angles": [...]}``): nothing to search;
* **prescribed increments** (``{"start": s, "increments": [...]}``): the design
  variable ``theta2_start`` when ``start`` is None.

A prescribed timing may add ``"relative_to": "ground"``: its angles are then
measured from the ground link (from the crank pivot towards the other ground
pivot of the input's four-bar loop), as most of the literature writes them,
and turn with it when the ground link's angle is a design variable; the
default ``"absolute"`` measures them from the x axis.

The motion runs monotonically from ``θ_1`` through every target in turn, in one
direction; for a closed path it then returns to ``θ_1``: one full turn.  The
**order defect** (targets not reached in order within one turn) is the
constraint ``order``; prescribed timings are checked when they are set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["TWO_PI", "Timing"]

TWO_PI = 2.0 * math.pi


class Timing:
    """The timing of ``n_rows`` target rows (see the module docstring).

    Parameters
    ----------
    timing : mapping or None
        None (free), ``{"angles": [...]}`` or ``{"start": s | None, "increments": [...]}``,
        radians, one angle per target row / one increment per consecutive pair.
    n_rows : int
        Target rows as given (a closed path's repeated last row included).
    closed : bool
        The targets are cyclic (the input makes one full turn through them).
    dropped_last : bool
        The last row repeats the first and was dropped from the targets.
    direction : {"either", "ccw", "cw"}
        Direction of the input's rotation (free timing; prescribed must agree).
    encoding : {"increments", "angles"}
        Encoding of free timing.

    Raises
    ------
    ValueError
        A timing of the wrong length, non-finite, not of one direction or more
        than one turn.
    """

    def __init__(self, timing: Mapping[str, Any] | None, n_rows: int, *, closed: bool,
                 dropped_last: bool, direction: str = "either",
                 encoding: str = "increments") -> None:
        if direction not in ("either", "ccw", "cw"):
            raise ValueError(f"direction must be 'either', 'ccw' or 'cw', got {direction!r}")
        if encoding not in ("increments", "angles", "solved", "ordered"):
            raise ValueError("crank_variables must be 'increments', 'angles', 'solved' or "
                             f"'ordered', got {encoding!r}")
        self.closed, self.dropped_last = closed, dropped_last
        self.direction, self.encoding = direction, encoding
        self.n = n_rows - 1 if dropped_last else n_rows
        self.setting: dict[str, Any] | None = None
        self.start: float | None = None
        #: "absolute" (from the x axis) or "ground" (from the ground link), prescribed only
        self.relative_to = "absolute"
        self._dir = 1.0
        self._offsets = np.zeros(self.n)
        if timing is None:
            self.mode = "free"
        else:
            try:
                self._prescribed(timing, n_rows)
            except TypeError as e:
                raise ValueError(f"timing values must be numbers ({e})") from None
            if direction != "either" and (direction == "ccw") != (self._dir > 0):
                raise ValueError(f"direction {direction!r} contradicts the prescribed "
                                 "increments")

    # ----------------------------------------------------------- prescribed
    def _prescribed(self, timing: Mapping[str, Any], n_rows: int) -> None:
        if not isinstance(timing, Mapping):
            raise ValueError(f"timing must be a mapping or None, got {timing!r}")
        keys = set(timing) - {"relative_to"}
        rel = timing.get("relative_to", "absolute")
        if rel not in ("absolute", "ground"):
            raise ValueError(f"timing relative_to must be 'absolute' or 'ground', got {rel!r}")
        self.relative_to = str(rel)
        if keys == {"angles"}:
            ang = np.asarray(timing["angles"], dtype=float).reshape(-1)
            if ang.size != n_rows:
                raise ValueError(f"timing lists {ang.size} crank angles for {n_rows} target "
                                 "points (one per target row is required)")
            if not np.all(np.isfinite(ang)):
                raise ValueError("timing angles must be finite")
            inc = np.diff(ang)
            self.mode = "absolute"
            self.start = float(ang[0])
            self.setting = {"angles": [float(v) for v in ang]}
        elif keys <= {"start", "increments"} and "increments" in keys:
            inc = np.asarray(timing["increments"], dtype=float).reshape(-1)
            if inc.size != n_rows - 1:
                raise ValueError(f"timing lists {inc.size} increments for {n_rows} target "
                                 f"points (one per consecutive pair, {n_rows - 1}, is required)")
            if not np.all(np.isfinite(inc)):
                raise ValueError("timing increments must be finite")
            start = timing.get("start")
            if start is not None:
                start = float(start)
                if not math.isfinite(start):
                    raise ValueError("timing start must be finite")
            self.mode = "increments"
            self.start = start
            self.setting = {"start": start, "increments": [float(v) for v in inc]}
        else:
            raise ValueError("timing must be {'angles': [...]} or {'start': s, 'increments': "
                             f"[...]}} (with 'relative_to' optional), got keys {sorted(keys)}")
        if self.relative_to == "ground":
            self.setting["relative_to"] = "ground"
        if np.any(inc == 0.0) or not (np.all(inc > 0) or np.all(inc < 0)):
            raise ValueError("prescribed crank increments must be non-zero and all of one sign "
                             "(one direction of rotation)")
        total = float(inc.sum())
        tol = 1e-9 * TWO_PI
        if self.dropped_last:
            if abs(abs(total) - TWO_PI) > 1e-6:
                raise ValueError("for a closed path whose last row repeats the first, the "
                                 "prescribed crank angles must turn exactly once (2π); they "
                                 f"turn {total:.6g} rad")
            inc = inc[:-1]
            total = float(inc.sum())
        limit = TWO_PI - tol if self.closed else TWO_PI + tol
        if abs(total) > limit:
            raise ValueError(f"prescribed crank angles turn {abs(total):.6g} rad, more than "
                             "one turn")
        self._dir = 1.0 if inc[0] > 0 else -1.0
        self._offsets = np.concatenate([[0.0], np.cumsum(inc)])

    # ------------------------------------------------------------ variables
    def variables(self) -> list[str]:
        """The timing's design variables, in order."""
        if self.mode == "free" and self.encoding == "angles":
            return [f"theta2_{k + 1}" for k in range(self.n)]
        if self.mode == "free" and self.encoding in ("solved", "ordered"):
            return []  # the inputs are solved per design and target (solved())
        if self.mode == "free":
            names = ["theta2_1"] + [f"dtheta2_{k + 1}" for k in range(1, self.n)]
            return [*names, "rotation"] if self.direction == "either" else names
        if self.mode == "increments" and self.start is None:
            return ["theta2_start"]
        return []

    def encode(self, th: NDArray[np.float64], direction: NDArray[np.float64]
               ) -> dict[str, NDArray[np.float64]]:
        """Values of the free timing variables (``increments`` or ``angles``) that give
        inputs ``th`` (n, N), monotone in ``direction`` (n,) of ±1: each variable's
        column (n,).  :meth:`angles` of the result gives ``th`` back (to round-off of
        the increments' running sum).
        """
        if self.mode != "free" or self.encoding not in ("increments", "angles"):
            raise ValueError("encode: only free timing encoded as increments or angles has "
                             "timing variables to encode")
        th = np.asarray(th, dtype=float)
        if self.encoding == "angles":
            return {f"theta2_{k + 1}": th[:, k] for k in range(self.n)}
        d = np.asarray(direction, dtype=float).reshape(-1)
        if self.direction != "either":
            d = np.full(th.shape[0], 1.0 if self.direction == "ccw" else -1.0)
        out = {"theta2_1": th[:, 0]}
        steps = np.maximum(d[:, None] * np.diff(th, axis=1), 0.0)
        for k in range(1, self.n):
            out[f"dtheta2_{k + 1}"] = steps[:, k - 1]
        if self.direction == "either":
            out["rotation"] = d
        return out

    def bind(self, names: tuple[str, ...]) -> None:
        """Record the columns of the timing variables in the problem's design vector."""
        self._idx = {v: names.index(v) for v in self.variables()}

    def _rotation(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Direction of rotation (n, 1) of the increments encoding."""
        if self.direction == "either":
            return np.where(X[:, self._idx["rotation"], None] >= 0.0, 1.0, -1.0)
        return np.full((X.shape[0], 1), 1.0 if self.direction == "ccw" else -1.0)

    @property
    def solved(self) -> bool:
        """True when the inputs are not variables but solved per design and target."""
        return self.mode == "free" and self.encoding in ("solved", "ordered")

    def angles(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Input angles at the targets, shape (n, N) (not for solved inputs)."""
        if self.solved:
            raise ValueError("solved inputs come from the kinematics, not the design vector")
        if self.mode == "free":
            i = self._idx["theta2_1"]
            if self.encoding == "angles":
                return X[:, i : i + self.n]
            cum = np.cumsum(X[:, i + 1 : i + self.n], axis=1)
            d = self._rotation(X)
            return np.concatenate([X[:, i, None], X[:, i, None] + d * cum], axis=1)
        start = (X[:, self._idx["theta2_start"], None] if self.start is None
                 else self.start)
        return np.broadcast_to(start + self._offsets, (X.shape[0], self.n))

    def motion(self, X: NDArray[np.float64], th: NDArray[np.float64],
               direction: NDArray[np.float64] | None = None
               ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Direction (n, 1), order excess (n,) and signed total input travel (n,).

        ``direction`` (n,) of ±1, optional, is the direction of inputs ``th`` where
        it is known (ordered inputs, monotone in it); otherwise free angles take the
        direction of the shorter travel.
        """
        n = X.shape[0]
        if self.mode != "free":
            span = self._offsets[-1]
            d = np.full((n, 1), self._dir)
            total = np.full(n, self._dir * TWO_PI if self.closed else span)
            return d, np.zeros(n), total
        if self.encoding == "increments" and self.mode == "free":
            i = self._idx["theta2_1"]
            d = self._rotation(X)[:, 0]
            travel = X[:, i + 1 : i + self.n].sum(axis=1)
            total = d * (TWO_PI if self.closed else travel)
            return d[:, None], travel - TWO_PI, total
        dth = np.diff(th, axis=1)
        sp = np.mod(dth, TWO_PI).sum(axis=1)
        sn = np.mod(-dth, TWO_PI).sum(axis=1)
        if self.direction == "ccw":
            d = np.ones(n)
        elif self.direction == "cw":
            d = -np.ones(n)
        elif direction is not None:
            d = np.asarray(direction, dtype=float).reshape(-1)
        else:
            d = np.where(sp <= sn, 1.0, -1.0)
        travel = np.where(d > 0, sp, sn)
        return d[:, None], travel - TWO_PI, d * (TWO_PI if self.closed else travel)

    def arc(self, th: NDArray[np.float64], total: NDArray[np.float64],
            samples: int) -> NDArray[np.float64]:
        """``samples`` inputs evenly along each design's travelled arc, (n, samples)."""
        s = np.linspace(0.0, 1.0, samples)
        return th[:, :1] + total[:, None] * s[None, :]
