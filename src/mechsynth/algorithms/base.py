"""What every optimiser shares: the problem view it sees, termination, results, history.

An algorithm sees only an :class:`OptProblem`: bounds and a function that turns a
population into an :class:`~mechsynth.evaluation.Evaluation`.  It never learns
what mechanism it is solving.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from ..kinematics import jit

__all__ = [
    "Algorithm",
    "Callback",
    "OptProblem",
    "OptimizeResult",
    "Termination",
    "Tracker",
]


class OptProblem(Protocol):
    """The minimal view of a problem an algorithm may use.

    Optional methods an algorithm may read with ``getattr`` (the protocol stays
    minimal): ``periodic`` and ``strata`` (masks and indices of the variables),
    ``initial_designs()``, ``evaluate_residuals(X)`` (a sum-of-squares objective's
    residuals, for a least-squares polish) and ``search_view()``: None, or an
    object with the same ``lower``/``upper``/``evaluate`` over fewer variables
    (plus ``project(X)`` of full designs and ``lift(X)`` back to full designs)
    that a population search may search instead, polishing the lifted designs
    in the full problem (:mod:`mechsynth.problems.timing_view`).
    """

    @property
    def lower(self) -> NDArray[np.float64]: ...

    @property
    def upper(self) -> NDArray[np.float64]: ...

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation: ...


#: called once per generation with a progress dict; returning True stops the run.
Callback = Callable[[dict[str, Any]], bool | None]


@dataclass(frozen=True)
class Termination:
    """When to stop (whichever comes first; ``None`` disables a criterion).

    Attributes
    ----------
    max_evaluations : int, optional
        Budget of objective/constraint evaluations (individuals evaluated).
    max_generations : int, optional
        Generation limit.
    max_time : float, optional
        Wall-clock limit in seconds.
    target : float, optional
        Stop when a feasible individual reaches ``f <= target``.
    stagnation : int, optional
        Stop after this many generations without improvement of the best
        individual (by the algorithm's comparison rule).
    """

    max_evaluations: int | None = None
    max_generations: int | None = None
    max_time: float | None = None
    target: float | None = None
    stagnation: int | None = None


@dataclass
class OptimizeResult:
    """Outcome of one run.

    Attributes
    ----------
    x : ndarray (d,)
        The best individual found (by the algorithm's comparison rule).
    f : float
        Its objective.
    feasible : bool
        Whether it meets every constraint.
    evaluation : Evaluation
        Its evaluation (one row).
    population : ndarray (NP, d)
        The final population.
    population_evaluation : Evaluation
        The final population's evaluation.
    nfev : int
        Evaluations used (individuals evaluated, polish included).
    nit : int
        Generations (iterations) done.
    message : str
        Why the run stopped.
    history : list of dict
        One record per generation: ``gen``, ``nfev``, ``best_f`` (best feasible
        objective so far, NaN if none), ``feasible_frac``, ``imaginary_frac``.
    wall_time : float
        Seconds.
    extra : dict
        Algorithm-specific JSON-able information.
    """

    x: NDArray[np.float64]
    f: float
    feasible: bool
    evaluation: Evaluation
    population: NDArray[np.float64]
    population_evaluation: Evaluation
    nfev: int
    nit: int
    message: str
    history: list[dict[str, float]] = field(default_factory=list)
    wall_time: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)


class Tracker:
    """Book-keeping shared by the algorithms: evaluations, history, termination, callback.

    Parameters
    ----------
    termination : Termination
    callback : Callback, optional
    """

    def __init__(self, termination: Termination, callback: Callback | None = None) -> None:
        self.termination = termination
        self.callback = callback
        self.nfev = 0
        self.gen = 0
        self.t0 = time.perf_counter()
        self.history: list[dict[str, float]] = []
        self.best_feasible = np.inf
        self._since_improvement = 0
        self.message = ""

    def evaluate(self, problem: OptProblem, X: NDArray[np.float64]) -> Evaluation:
        """Evaluate and count (telling the kinematics backend how far the run is,
        :func:`~mechsynth.kinematics.jit.set_progress`)."""
        jit.set_progress(self.progress() if self._bounded else None)
        ev = problem.evaluate(X)
        self.nfev += X.shape[0]
        return ev

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    @property
    def _bounded(self) -> bool:
        t = self.termination
        return bool(t.max_generations or t.max_evaluations or t.max_time)

    def progress(self) -> float:
        """Fraction (0..1) of the run's budget used: the largest of the bounded
        criteria (generations, evaluations, time); 0 where none is bounded."""
        t = self.termination
        p = 0.0
        if t.max_generations:
            p = max(p, self.gen / t.max_generations)
        if t.max_evaluations:
            p = max(p, self.nfev / t.max_evaluations)
        if t.max_time:
            p = max(p, self.elapsed() / t.max_time)
        return min(p, 1.0)

    def record(self, ev: Evaluation, improved: bool | None = None, **extra: float) -> None:
        """Record one generation of the population ``ev`` and run the callback."""
        feas = ev.feasible
        n = ev.n
        n_feas = int(np.count_nonzero(feas))
        fbest = float(ev.f[feas].min()) if n_feas else np.inf
        if improved is None:
            improved = fbest < self.best_feasible
        self.best_feasible = min(self.best_feasible, fbest)
        self._since_improvement = 0 if improved else self._since_improvement + 1
        rec = {
            "gen": self.gen,
            "nfev": self.nfev,
            "best_f": float(self.best_feasible if np.isfinite(self.best_feasible) else np.nan),
            # the means of the flags, as counts over n (the same doubles)
            "feasible_frac": n_feas / n if n else 0.0,
            "imaginary_frac": int(np.count_nonzero(ev.is_imaginary)) / n if n else 0.0,
            **{k: float(v) for k, v in extra.items()},
        }
        self.history.append(rec)
        if self.callback is not None and self.callback(
            {**rec, "elapsed": self.elapsed(), "termination": self.termination}
        ):
            self.message = "stopped by callback"

    def poll(self, nfev: int = 0, phase: str = "polish") -> bool:
        """Ask the callback between generations (e.g. during a polish); True: stop now.

        The callback gets the last generation's record with ``nfev`` raised by
        the evaluations done since (``nfev``) and ``phase`` set; if it asks to stop,
        :attr:`message` says so.
        """
        if self.callback is None:
            return False
        rec = dict(self.history[-1]) if self.history else {"gen": self.gen, "best_f": np.nan}
        rec.update(nfev=self.nfev + nfev, phase=phase, elapsed=self.elapsed(),
                   termination=self.termination)
        if self.callback(rec):
            self.message = "stopped by callback"
            return True
        return False

    def done(self) -> bool:
        """True when a termination criterion is met (sets :attr:`message`)."""
        t = self.termination
        if self.message:
            return True
        if t.max_evaluations is not None and self.nfev >= t.max_evaluations:
            self.message = f"evaluation budget reached ({self.nfev})"
        elif t.max_generations is not None and self.gen >= t.max_generations:
            self.message = f"generation limit reached ({self.gen})"
        elif t.max_time is not None and self.elapsed() >= t.max_time:
            self.message = f"time limit reached ({t.max_time:g} s)"
        elif t.target is not None and self.best_feasible <= t.target:
            self.message = f"target objective reached ({self.best_feasible:.6g} <= {t.target:g})"
        elif t.stagnation is not None and self._since_improvement >= t.stagnation:
            self.message = f"no improvement in {t.stagnation} generations"
        return bool(self.message)

    def budget_left(self) -> int | None:
        """Evaluations left in the budget, or None if unlimited."""
        if self.termination.max_evaluations is None:
            return None
        return max(self.termination.max_evaluations - self.nfev, 0)


class Algorithm(ABC):
    """Base class: an optimiser configured by keyword settings.

    Subclasses define :attr:`name`, accept their settings in ``__init__`` (and
    validate them, raising ``ValueError`` with a clear message), report them from
    :meth:`settings`, and implement :meth:`minimize`.
    """

    name: ClassVar[str] = "algorithm"

    @abstractmethod
    def settings(self) -> dict[str, Any]:
        """JSON-able settings of this instance (everything that affects a run)."""

    @abstractmethod
    def minimize(
        self,
        problem: OptProblem,
        seed: int | np.random.SeedSequence | None = None,
        callback: Callback | None = None,
    ) -> OptimizeResult:
        """Run once from ``seed``; the same seed and settings give identical results."""
