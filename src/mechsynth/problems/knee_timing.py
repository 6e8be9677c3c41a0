"""The knee searched over its dimensions alone, the crank angles of points 2–5 solved.

With its stroke ends solved (:mod:`~mechsynth.problems.knee_ends`) the Watt I
knee of seed 000 still carries the crank angles θ2², …, θ2⁵ of the four inner
polode points as design variables: 4 of its 17.  Like a path's inputs with free
timing (:mod:`~mechsynth.problems.timing_view`), they only say *where along the
stroke* each target is met.  :class:`KneeTimingView` is the same problem over
the other 13 variables; per design it solves them as the generic service of a
linkage program does for a tracked joint, here for the instant centre (issue
10: "crank angles solved per target ... so the knee ... can use it too"):

1. **The stroke.**  The stroke ends θ2¹, θ2⁶ are solved (eqs. 9–14 in closed
   form); the stroke runs from θ2¹ to θ2⁶ one way round or the other.  For each
   direction the arc is sampled at :data:`SAMPLES` crank angles in one program
   call, and the lower four-bar's ICR (eqs. 15–17) computed there.
2. **Ordered assignment.**  Targets 2–5 are assigned to samples in stroke order
   (``s₂ ≤ s₃ ≤ s₄ ≤ s₅``) with the least summed squared distance (eq. 18): the
   same monotone dynamic programme as a path's ordered inputs
   (:func:`~mechsynth.kinematics.solve._ordered_dp`), target 1 at the arc's
   start; a sample where the loop does not assemble costs ∞.
3. **Parabola.**  Each assigned sample moves to the vertex of the parabola
   through its cost and its neighbours' (within one sample step, the order
   kept).
4. **Both directions, the better kept.**  Each direction's angles are written
   into the full design (:meth:`KneeTimingView.lift`) and evaluated by the full
   problem; per design the better of the two (feasible first, then the
   objective; else the smaller violation) is the view's evaluation.

The view's evaluation is therefore the full problem's, exactly, at the lifted
design; the solved angles are a sampled optimum (accurate to a fraction of a
sample step), which the full problem's polish then refines with every other
variable.  An optimiser uses the view through ``search_view()`` (as a path's):
:class:`~mechsynth.problems.knee.KneeProblem` offers it with ``timing =
"solved"`` (issue 10 asks to measure whether solved inputs help the knee; the
README says what was measured, and the default stays ``"variables"`` unless
that shows a gain).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from ..kinematics.solve import _backtrack, _ordered_dp

if TYPE_CHECKING:
    from .knee import KneeProblem

__all__ = ["SAMPLES", "KneeTimingView"]

#: crank angles sampled along each direction of the stroke
SAMPLES = 64
TWO_PI = 2.0 * np.pi
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore", "under": "ignore"}
#: the inner points' crank-angle variables the view solves
INNER = ("theta2_2", "theta2_3", "theta2_4", "theta2_5")


class KneeTimingView:
    """``task`` searched over its variables less θ2², …, θ2⁵, those solved per design.

    Parameters
    ----------
    task : KneeProblem
        The Watt I knee with ``stroke_ends = "solved"``.

    Attributes
    ----------
    variables : tuple of str
        The view's variables.
    lower, upper : ndarray
        Their bounds (the full problem's).
    """

    def __init__(self, task: KneeProblem) -> None:
        if task.fourbar or task.stroke_ends != "solved":
            raise ValueError("knee timing view: needs the six-bar with stroke_ends='solved'")
        self.task = task
        self.name = task.name
        self._inner = np.array([task.variables.index(v) for v in INNER], dtype=np.intp)
        self._cols = np.array([i for i, v in enumerate(task.variables) if v not in INNER],
                              dtype=np.intp)
        self.variables = tuple(task.variables[i] for i in self._cols)
        self.lower = task.lower[self._cols].copy()
        self.upper = task.upper[self._cols].copy()

    @property
    def dim(self) -> int:
        """Number of variables the view searches."""
        return len(self.variables)

    @property
    def periodic(self) -> NDArray[np.bool_] | None:
        """The full problem's periodic mask on the view's variables, or None."""
        per = self.task.periodic
        if per is None:
            return None
        mask = per[self._cols]
        return mask if mask.any() else None

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """The constraints, the full problem's."""
        return self.task.constraint_names

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """The view's columns of full design vectors ``X`` (n, task.dim)."""
        return np.atleast_2d(np.asarray(X, dtype=float))[:, self._cols]

    def _candidates(self, X: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        """The full designs (n, task.dim) of both stroke directions (steps 1–3)."""
        t = self.task
        n = X.shape[0]
        base = np.zeros((n, t.dim))
        base[:, self._cols] = X
        lo, hi = t.lower[self._inner], t.upper[self._inner]
        base[:, self._inner] = 0.5 * (lo + hi)  # not read by the stroke ends' solve
        F = t._full_block(base)
        th = t._th2
        t1, t6 = F[:, th.start], F[:, th.stop - 1]
        P = t.targets[1:5]  # points 2-5
        u = np.linspace(0.0, 1.0, SAMPLES)
        out = []
        for d in (1.0, -1.0):
            span = np.mod(d * (t6 - t1), TWO_PI)
            T = t1[:, None] + d * span[:, None] * u[None, :]
            with np.errstate(**_QUIET):
                from .knee import _motion_icr

                px, py, _ = _motion_icr(t.program(F[:, : t._ncols], T))
                E = (px[None] - P.real[:, None, None]) ** 2 + (py[None] - P.imag[:, None,
                                                                                  None]) ** 2
            E = np.where(np.isfinite(E), E, np.inf)
            E5 = np.concatenate([np.zeros((1, n, SAMPLES)), E])  # target 1 at the start
            idx = _backtrack(_ordered_dp(E5))[:, 1:]  # (n, 4)
            rows = np.arange(n)[:, None]
            e0 = E[np.arange(4)[None, :], rows, np.maximum(idx - 1, 0)]
            e1 = E[np.arange(4)[None, :], rows, idx]
            e2 = E[np.arange(4)[None, :], rows, np.minimum(idx + 1, SAMPLES - 1)]
            with np.errstate(**_QUIET):
                den = e0 - 2.0 * e1 + e2
                shift = np.where((den > 0) & np.isfinite(den) & (idx > 0)
                                 & (idx < SAMPLES - 1), 0.5 * (e0 - e2) / den, 0.0)
            pos = idx + np.clip(shift, -1.0, 1.0)
            pos = np.maximum.accumulate(np.clip(pos, 0.0, SAMPLES - 1.0), axis=1)
            ang = t1[:, None] + d * span[:, None] * pos / (SAMPLES - 1.0)
            cand = base.copy()
            cand[:, self._inner] = lo + np.mod(ang - lo, hi - lo)
            out.append(cand)
        return out

    def _solve(self, X: ArrayLike) -> tuple[NDArray[np.float64], Evaluation]:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        a, b = self._candidates(X)
        ev = self.task.evaluate(np.concatenate([a, b]))
        ea, eb = ev.take(np.arange(n)), ev.take(np.arange(n, 2 * n))
        fa = np.where(np.isfinite(ea.f), ea.f, np.inf)
        fb = np.where(np.isfinite(eb.f), eb.f, np.inf)
        va, vb = ea.total_violation(), eb.total_violation()
        pick_b = np.where(ea.feasible & eb.feasible, fb < fa,
                          np.where(ea.feasible | eb.feasible, eb.feasible, vb < va))
        return np.where(pick_b[:, None], b, a), Evaluation.where(pick_b, eb, ea)

    def evaluate(self, X: ArrayLike) -> Evaluation:
        """The full problem's evaluation at each design's solved inner crank angles."""
        return self._solve(X)[1]

    def lift(self, X: ArrayLike) -> NDArray[np.float64]:
        """Full design vectors (n, task.dim) of view designs ``X`` (n, dim): the inner
        crank angles solved (wrapped into their bounds, which span whole turns)."""
        return self._solve(X)[0]

    def initial_designs(self) -> Any:
        """The full problem's initial designs on the view's columns, if it offers any."""
        get: Any = getattr(self.task, "initial_designs", None)
        x0 = get() if callable(get) else None
        return None if x0 is None or np.size(x0) == 0 else self.project(x0)
