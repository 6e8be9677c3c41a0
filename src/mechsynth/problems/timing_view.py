"""A path's population search over its dimensions alone, the input angles solved in order.

With free timing a path problem's design vector holds the linkage's
dimensions and one input angle (or increment) per target, plus the direction
of rotation: 23 variables for a four-bar through 12 points, of which only the
10 dimensions decide the curve.  A population search in that space must find
the timing as well as the shape, and on closed paths it rarely does (README,
"Reliability").  :class:`OrderedTimingView` is the same problem seen over the
dimensions alone: each design's inputs are solved as the closest assignment
that reaches the targets in order within one turn
(:func:`~mechsynth.kinematics.solve.solve_ordered_inputs`, the problem's own
``crank_variables = "ordered"``), so the order condition holds by
construction.  :meth:`OrderedTimingView.lift` turns a design of the view into
the full design vector (the solved inputs written as the timing variables), on
which a local polish then refines dimensions and timing together: the solved
inputs come from a sampled turn and a few Newton steps, so the view's objective
is accurate to about 1e-5 of its value, while the full problem's least-squares
polish reaches a zero residual to round-off.

An optimiser uses the view through the optional problem method
``search_view()`` (see :class:`~mechsynth.algorithms.base.OptProblem`): it
searches the view and polishes the lifted designs in the full problem, so the
result, the report and ``result.json`` are the full problem's, as without it.
The view has the same constraints, in the same order, as the full problem.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation

if TYPE_CHECKING:
    from .task import LinkageTask

__all__ = ["OrderedTimingView"]


class OrderedTimingView:
    """``task`` searched over its dimensions, its free inputs solved in order.

    Parameters
    ----------
    task : LinkageTask
        The full problem (free timing, encoded as ``increments``).
    inner : LinkageTask
        The same problem with ``crank_variables = "ordered"``: the view evaluates
        through it.

    Attributes
    ----------
    variables : tuple of str
        The view's variables: the full problem's less its timing variables.
    lower, upper : ndarray
        Their bounds (the full problem's).
    """

    def __init__(self, task: LinkageTask, inner: LinkageTask) -> None:
        if inner.constraint_names != task.constraint_names:
            raise ValueError("timing view: the ordered problem's constraints differ from the "
                             "full problem's")
        missing = [v for v in inner.variables if v not in task.variables]
        if missing:
            raise ValueError(f"timing view: variables {missing} of the ordered problem are not "
                             "the full problem's")
        self.task, self.inner = task, inner
        self.name = task.name
        self.variables = inner.variables
        self._cols = np.array([task.variables.index(v) for v in inner.variables], dtype=np.intp)
        self.lower = task.lower[self._cols].copy()
        self.upper = task.upper[self._cols].copy()
        self._timing = {v: task.variables.index(v) for v in task.timing.variables()}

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

    def evaluate(self, X: ArrayLike) -> Evaluation:
        """Objective and constraints of designs ``X`` (n, dim) at their solved inputs."""
        return self.inner.evaluate(X)

    def evaluate_residuals(self, X: ArrayLike) -> tuple[Evaluation, NDArray[np.float64]]:
        """:meth:`evaluate` and the residuals of the sum-of-squares objective at the
        solved inputs (the least-squares polish reads them)."""
        return self.inner.evaluate_residuals(X)

    def project(self, X: ArrayLike) -> NDArray[np.float64]:
        """The view's columns of full design vectors ``X`` (n, task.dim)."""
        return np.atleast_2d(np.asarray(X, dtype=float))[:, self._cols]

    def lift(self, X: ArrayLike) -> NDArray[np.float64]:
        """Full design vectors (n, task.dim) of view designs ``X`` (n, dim).

        The dimensions are copied; the timing variables are those of each
        design's solved inputs (:meth:`~mechsynth.problems.timing.Timing.encode`),
        absolute angles wrapped into their bounds, which span whole turns.  The
        lifted design reaches the targets at the same inputs (to round-off of
        the increments' sum), so the full problem gives it the same objective.
        """
        from .task import TaskContext

        X = np.atleast_2d(np.asarray(X, dtype=float))
        ctx = TaskContext(self.inner, X)
        out = np.zeros((X.shape[0], self.task.dim))
        out[:, self._cols] = X
        lo, hi = self.task.lower, self.task.upper
        assert ctx.input_direction is not None
        for name, col in self.task.timing.encode(ctx.th, ctx.input_direction).items():
            j = self._timing[name]
            if name.startswith("theta2_"):
                col = lo[j] + np.mod(col - lo[j], hi[j] - lo[j])
            out[:, j] = np.clip(col, lo[j], hi[j])
        return out

    def initial_designs(self) -> NDArray[np.float64] | None:
        """The full problem's initial designs on the view's columns, if it offers any."""
        get: Any = getattr(self.task, "initial_designs", None)
        x0 = get() if callable(get) else None
        return None if x0 is None or np.size(x0) == 0 else self.project(x0)
