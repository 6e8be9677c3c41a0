"""Adapters that run mechsynth's optimisers and peer libraries under one evaluation budget.

Used by ``benchmarks/compare.py``.  Every adapter sees the problem only through a
:class:`CountingProblem`: the problem's own bounds and a counting, budget-enforcing
``evaluate`` (individuals evaluated, whatever the library's own notion of a
"function evaluation").  When a library asks for more than the budget, the rows
that still fit are evaluated, then a private exception stops it and the best
design it had evaluated is kept (feasible first by objective, else the smallest
total violation).

Peers receive the problem in the form each library expects, built from the
same :class:`~mechsynth.evaluation.Evaluation`:

* ``g`` with NaN ("could not be computed", e.g. a loop that does not close)
  replaced by a large finite value ``nan_g`` (default 1e10, far above any
  finite violation of the knee or biped), and one extra column that is
  ``nan_g`` where the objective is non-finite, 0 elsewhere — so "all columns
  <= 0" is exactly mechsynth's feasibility (every constraint met and a finite
  objective);
* the objective with non-finite values replaced by ``f_bad`` (1e30).

Peer libraries (optional benchmark dependencies, not runtime ones): SciPy
(``scipy.optimize.differential_evolution``), pymoo (>= 0.6: DE, ISRES) and
pycma (>= 3.3: ``ConstrainedFitnessAL``).  :func:`available_adapters` lists
those whose library imports.
"""

from __future__ import annotations

import importlib.util
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from mechsynth.evaluation import Evaluation

__all__ = [
    "ADAPTERS",
    "Adapter",
    "BudgetExhausted",
    "CountingProblem",
    "Outcome",
    "available_adapters",
    "get_adapter",
]

#: Table 2 of seed 000: bits per knee variable (10 lengths, x0 and y0, 7 angles).
KNEE_NBITS: tuple[int, ...] = (25,) * 10 + (26,) * 2 + (28,) * 7


class BudgetExhausted(Exception):
    """Raised by :class:`CountingProblem` when an optimiser asks past its budget."""


# ------------------------------------------------------------------ counting wrapper
class CountingProblem:
    """A problem seen through a counting, budget-enforcing ``evaluate``.

    Parameters
    ----------
    problem : OptProblem
        Anything with ``lower``, ``upper`` and ``evaluate(X) -> Evaluation``.
    budget : int
        Individuals that may be evaluated.
    nan_g, f_bad : float
        Finite stand-ins for non-computable constraint values and non-finite
        objectives, in :meth:`sanitised` (see the module docstring).

    Attributes
    ----------
    periodic, strata
        The problem's own optional declarations, passed through.
    nfev : int
        Individuals evaluated so far (never more than ``budget``).
    repeats : int
        Of those, rows identical to a row of one of the two previous requests
        (e.g. SciPy's DE re-evaluates its population each generation while no
        member is feasible).  They count against the budget like any other.
    exhausted : bool
        Whether a request was cut at the budget.
    best_x, best_ev
        Best design evaluated so far and its one-row evaluation.
    """

    def __init__(
        self, problem: Any, budget: int, nan_g: float = 1e10, f_bad: float = 1e30
    ) -> None:
        if budget < 1:
            raise ValueError(f"budget must be >= 1, got {budget}")
        self.problem = problem
        self.budget = int(budget)
        self.nan_g = float(nan_g)
        self.f_bad = float(f_bad)
        self.lower = np.asarray(problem.lower, dtype=float).copy()
        self.upper = np.asarray(problem.upper, dtype=float).copy()
        self.dim = int(self.lower.size)
        # the problem's optional declarations, for optimisers that read them (lshade:
        # periodic angles, configuration variables to stratify over); others ignore them
        self.periodic = getattr(problem, "periodic", None)
        self.strata = getattr(problem, "strata", None)
        self.nfev = 0
        self.calls = 0
        self.exhausted = False
        self.repeats = 0
        self._recent: tuple[set[bytes], set[bytes]] = (set(), set())
        self.best_x: NDArray[np.float64] | None = None
        self.best_ev: Evaluation | None = None
        self._best_key: tuple[float, float] = (2.0, math.inf)
        self._cache: dict[bytes, tuple[float, NDArray[np.float64]]] = {}
        self.n_constraints: int | None = None

    # ----------------------------------------------------------- evaluation
    @property
    def left(self) -> int:
        """Evaluations left in the budget."""
        return self.budget - self.nfev

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        """Evaluate and count a population; raise :class:`BudgetExhausted` past the budget.

        A request larger than what is left is evaluated up to the budget (those
        rows count, and update the best so far), then the exception is raised.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        if n > self.left:
            if self.left > 0:
                self._evaluate(X[: self.left])
            self.exhausted = True
            raise BudgetExhausted(f"budget of {self.budget} evaluations reached")
        return self._evaluate(X)

    def _evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        ev = self.problem.evaluate(X)
        self.nfev += X.shape[0]
        self.calls += 1
        keys = [row.tobytes() for row in X]
        self.repeats += sum(k in self._recent[0] or k in self._recent[1] for k in keys)
        self._recent = (self._recent[1], set(keys))
        self.n_constraints = ev.g.shape[1]
        self._offer(X, ev)
        return ev

    def _offer(self, X: NDArray[np.float64], ev: Evaluation) -> None:
        feas = ev.feasible
        if feas.any():
            fz = np.where(feas, ev.f, np.inf)
            i = int(np.argmin(fz))
            key = (0.0, float(fz[i]))
        else:
            v = self.violation_sum(ev)
            i = int(np.argmin(v))
            key = (1.0, float(v[i]))
        if key < self._best_key:
            self._best_key = key
            self.best_x = X[i].copy()
            self.best_ev = ev.take(np.array([i]))

    def constraint_count(self) -> int:
        """Columns of the problem's constraint block (known without spending budget).

        From ``problem.constraints`` when the problem lists them, else from one
        uncounted evaluation of the box centre (the shape, not a search step).
        """
        if self.n_constraints is None:
            cons = getattr(self.problem, "constraints", None)
            if cons is not None:
                self.n_constraints = len(cons)
            else:
                mid = ((self.lower + self.upper) / 2.0)[None, :]
                self.n_constraints = int(self.problem.evaluate(mid).g.shape[1])
        return self.n_constraints

    # ----------------------------------------------------------- peer views
    def sanitised(self, ev: Evaluation) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(f, G)``: finite objective and constraint block for a peer library.

        ``G`` has the problem's columns (NaN and +inf -> ``nan_g``, -inf ->
        ``-nan_g``) plus one column that is ``nan_g`` where ``f`` is non-finite;
        all ``G <= 0`` exactly when ``ev.feasible``.
        """
        finite = np.isfinite(ev.f)
        f = np.where(finite, ev.f, self.f_bad)
        g = np.nan_to_num(ev.g, nan=self.nan_g, posinf=self.nan_g, neginf=-self.nan_g)
        G = np.concatenate([g, np.where(finite, 0.0, self.nan_g)[:, None]], axis=1)
        return f, G

    def violation_sum(self, ev: Evaluation) -> NDArray[np.float64]:
        """Total violation ``Σ max(G, 0)`` of the sanitised block, per individual."""
        _, G = self.sanitised(ev)
        return np.maximum(G, 0.0).sum(axis=1)

    def evaluate_cached(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Sanitised ``(f, G)`` of ``X``, remembering the rows for :meth:`lookup_f`.

        Used where a library asks for the constraints and the objective of the
        same points in separate calls: the points are evaluated (and counted)
        once.  Only the last batch is remembered.
        """
        X = np.atleast_2d(X)
        f, G = self.sanitised(self.evaluate(X))
        self._cache = {X[i].tobytes(): (float(f[i]), G[i]) for i in range(X.shape[0])}
        return f, G

    def lookup_f(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Objective of the rows of ``X``: from the last cached batch, else evaluated."""
        X = np.atleast_2d(X)
        out = np.empty(X.shape[0])
        miss = []
        for i in range(X.shape[0]):
            hit = self._cache.get(X[i].tobytes())
            if hit is None:
                miss.append(i)
            else:
                out[i] = hit[0]
        if miss:
            f, _ = self.sanitised(self.evaluate(X[miss]))
            out[miss] = f
        return out


# ------------------------------------------------------------------ adapters
@dataclass
class Outcome:
    """What an adapter returns: its answer and how the library stopped."""

    x: NDArray[np.float64]
    message: str
    extra: dict[str, Any] = field(default_factory=dict)


class Adapter:
    """One optimiser run under a budget.

    Subclasses set :attr:`name`, :attr:`library` (the import name that must be
    available, or None) and implement :meth:`run`, which returns the
    optimiser's own final answer (it may raise :class:`BudgetExhausted`; the
    caller then keeps ``problem.best_x``).
    """

    name: ClassVar[str] = "adapter"
    library: ClassVar[str | None] = None
    description: ClassVar[str] = ""

    def __init__(self, **options: Any) -> None:
        self.options = options

    @classmethod
    def available(cls) -> bool:
        """Whether the library this adapter needs can be imported."""
        return cls.library is None or importlib.util.find_spec(cls.library) is not None

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        """The JSON-able settings used for ``problem`` (after fitting to the budget)."""
        return {}

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        raise NotImplementedError


# ---------------------------------------------------------------- mechsynth's own
class _Mechsynth(Adapter):
    library = None
    algorithm: ClassVar[str] = ""

    def _make(self, problem: CountingProblem, problem_name: str | None) -> Any:
        from mechsynth.algorithms import get_algorithm

        return get_algorithm(self.algorithm, **self.settings(problem, problem_name))

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        res = self._make(problem, problem_name).minimize(problem, seed=seed)
        return Outcome(np.asarray(res.x, dtype=float), res.message, {"nit": res.nit})


class SeedGA(_Mechsynth):
    """Seed 000's binary GA at Table 3's settings, bounded by the budget."""

    name = "ga"
    algorithm = "ga"
    description = "mechsynth BinaryGA (seed 000, Table 3 settings; knee: Table 2 bits)"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        from mechsynth.algorithms import Termination

        s: dict[str, Any] = {
            "generations": None,
            "termination": Termination(max_evaluations=problem.budget),
        }
        if problem_name == "knee" and problem.dim == len(KNEE_NBITS):
            s["nbits"] = list(KNEE_NBITS)
        return s


class SeedDE(_Mechsynth):
    """Seed 002's DE/rand/1/bin (NP 20, CR 0.45, F in (0.3, 0.9)) with its rule."""

    name = "de"
    algorithm = "de"
    description = "mechsynth DE/rand/1/bin, seed 002 rule (NP 20, CR 0.45)"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        from mechsynth.algorithms import Termination

        return {
            "generations": None,
            "rule": "seed002",
            "termination": Termination(max_evaluations=problem.budget),
        }


class LShadeDefault(_Mechsynth):
    """mechsynth's default optimiser: L-SHADE/jSO, ε-constraint rule, SLSQP polish."""

    name = "lshade"
    algorithm = "lshade"
    description = ("mechsynth LShade with the settings `mechsynth run` gives it on the "
                   "problem (jSO, ε rule, SLSQP polish; knee: a cut budget shrinks N_init)")

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        from mechsynth.presets import algorithm_defaults

        base = (problem_name or "").split("-")[0]  # "biped-solved" is the biped
        s = {k: v for k, v in algorithm_defaults(base, "lshade", problem.dim).items()
             if k != "max_evaluations"}  # the comparison's budget, the same for everybody
        return {**s, "max_evaluations": problem.budget}


# -------------------------------------------------------------------------- SciPy
class _ScipyDE(Adapter):
    """``scipy.optimize.differential_evolution`` at its defaults, fitted to the budget.

    Defaults kept: ``strategy="best1bin"``, ``popsize=15`` (NP = 15·D),
    ``mutation=(0.5, 1)``, ``recombination=0.7``, Latin-hypercube init.
    Changed: ``maxiter = (budget − NP) // NP`` so the run fits the budget
    (less than one generation of it is left unused); ``tol = atol = 0`` so it
    does not stop early on its own convergence test; ``polish=False`` (the
    L-BFGS-B / trust-constr polish would spend evaluations beyond the budget);
    ``updating="deferred"`` with ``vectorized=True`` (one call per generation,
    the classic DE generation scheme — like mechsynth's DE).
    """

    library = "scipy"
    popsize: ClassVar[int] = 15

    def _common(self, problem: CountingProblem) -> dict[str, Any]:
        n_pop = max(5, self.popsize * problem.dim)
        maxiter = max((problem.budget - n_pop) // n_pop, 0)
        return {
            "strategy": "best1bin",
            "popsize": self.popsize,
            "population": n_pop,
            "maxiter": maxiter,
            "tol": 0.0,
            "atol": 0.0,
            "polish": False,
            "updating": "deferred",
            "vectorized": True,
            "init": "latinhypercube",
        }

    def _solve(
        self,
        problem: CountingProblem,
        seed: int,
        func: Callable[[NDArray], NDArray],
        constraints: Any = (),
    ) -> Outcome:
        from scipy.optimize import differential_evolution

        s = self._common(problem)
        bounds = list(zip(problem.lower, problem.upper, strict=True))
        kw: dict[str, Any] = {
            k: s[k]
            for k in ("strategy", "popsize", "maxiter", "tol", "atol", "polish", "updating",
                      "vectorized", "init")
        }
        try:  # SciPy >= 1.15 takes ``rng``; older versions ``seed``
            res = differential_evolution(
                func, bounds, constraints=constraints, rng=np.random.default_rng(seed), **kw
            )
        except TypeError as exc:
            if "rng" not in str(exc):
                raise
            res = differential_evolution(
                func, bounds, constraints=constraints, seed=np.random.default_rng(seed), **kw
            )
        return Outcome(np.asarray(res.x, dtype=float), str(res.message), {"nit": int(res.nit)})


class ScipyDEConstraints(_ScipyDE):
    """SciPy DE with one vectorised ``NonlinearConstraint(g, -inf, 0)`` (Lampinen's rule)."""

    name = "scipy-de-nlc"
    description = "scipy differential_evolution + NonlinearConstraint(g <= 0)"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        return {**self._common(problem), "constraints": "NonlinearConstraint(G, -inf, 0)"}

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        from scipy.optimize import NonlinearConstraint

        def cons(xT: NDArray) -> NDArray:
            # vectorized: x is (D, S) and the result (M, S); a single x is (D,) -> (M,)
            if xT.ndim == 1:
                _, G = problem.evaluate_cached(xT[None, :])
                return G[0]
            _, G = problem.evaluate_cached(np.ascontiguousarray(xT.T))
            return G.T

        def func(xT: NDArray) -> NDArray:
            if xT.ndim == 1:
                return problem.lookup_f(xT[None, :])[0]
            return problem.lookup_f(np.ascontiguousarray(xT.T))

        return self._solve(problem, seed, func, NonlinearConstraint(cons, -np.inf, 0.0))


class ScipyDEPenalty(_ScipyDE):
    """SciPy DE on the static penalty ``f + ρ Σ max(G, 0)`` (ρ = ``penalty_weight``)."""

    name = "scipy-de-penalty"
    description = "scipy differential_evolution on f + ρ·Σ max(g, 0)"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        w = float(self.options.get("penalty_weight", 1e6))
        return {**self._common(problem), "penalty": f"f + {w:g}·Σ max(G, 0)"}

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        w = float(self.options.get("penalty_weight", 1e6))

        def func(xT: NDArray) -> NDArray:
            X = xT[None, :] if xT.ndim == 1 else np.ascontiguousarray(xT.T)
            ev = problem.evaluate(X)
            _, G = problem.sanitised(ev)
            f0 = np.where(np.isfinite(ev.f), ev.f, 0.0)
            p = f0 + w * np.maximum(G, 0.0).sum(axis=1)
            return p[0] if xT.ndim == 1 else p

        return self._solve(problem, seed, func)


# -------------------------------------------------------------------------- pymoo
def _pymoo_problem(problem: CountingProblem) -> Any:
    from pymoo.core.problem import Problem as PymooProblem

    n_constr = problem.constraint_count()

    class _Wrapped(PymooProblem):
        def __init__(self) -> None:
            super().__init__(
                n_var=problem.dim,
                n_obj=1,
                n_ieq_constr=n_constr + 1,
                xl=problem.lower,
                xu=problem.upper,
            )

        def _evaluate(self, x: NDArray, out: dict, *args: Any, **kwargs: Any) -> None:
            f, G = problem.sanitised(problem.evaluate(x))
            out["F"] = f[:, None]
            out["G"] = G

    return _Wrapped()


class _Pymoo(Adapter):
    library = "pymoo"

    def _algorithm(self) -> Any:
        raise NotImplementedError

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        from pymoo.optimize import minimize
        from pymoo.termination import get_termination

        try:
            from pymoo.config import Config

            Config.warnings["not_compiled"] = False
        except (ImportError, AttributeError, KeyError, TypeError):
            pass
        pp = _pymoo_problem(problem)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(
                pp,
                self._algorithm(),
                get_termination("n_eval", problem.budget),
                seed=seed,
                verbose=False,
                return_least_infeasible=True,
            )
        X = np.asarray(res.X, dtype=float).reshape(-1, problem.dim)
        return Outcome(X[0], "n_eval termination", {"n_gen": int(res.algorithm.n_gen)})


class PymooDE(_Pymoo):
    """pymoo DE at its defaults; constraints via G (least violation first, then f).

    pymoo 0.6.2's defaults: 100 individuals, DE/best/1/bin with F = 0.5 and
    CR = 0.2 (no parameter control), polynomial mutation with probability 0.1.
    """

    name = "pymoo-de"
    description = "pymoo DE defaults (pop 100, DE/best/1/bin, F 0.5, CR 0.2, PM 0.1), G <= 0"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        return {"pop_size": 100, "variant": "DE/best/1/bin", "termination": ["n_eval",
                problem.budget]}

    def _algorithm(self) -> Any:
        from pymoo.algorithms.soo.nonconvex.de import DE

        return DE(pop_size=100, variant="DE/best/1/bin")


class PymooISRES(_Pymoo):
    """pymoo ISRES at its defaults (λ = 200 offspring, μ = ⌈λ/7⌉ = 29, stochastic ranking)."""

    name = "pymoo-isres"
    description = "pymoo ISRES defaults (λ 200, μ 29, PF 0.45), G <= 0"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        return {"n_offsprings": 200, "rule": 1 / 7, "gamma": 0.85, "alpha": 0.2, "PF": 0.45,
                "termination": ["n_eval", problem.budget]}

    def _algorithm(self) -> Any:
        from pymoo.algorithms.soo.nonconvex.isres import ISRES
        from pymoo.core.population import Population

        class _SeededISRES(ISRES):
            """ISRES whose stochastic ranking draws from the run's seeded generator.

            pymoo 0.6.2's ``SRES._advance`` calls the survival without
            ``random_state``, so the ranking uses a fresh unseeded generator and
            a seeded run is not reproducible; this is the same step with
            ``random_state=self.random_state``.
            """

            def _advance(self, infills: Any = None, **kwargs: Any) -> None:
                if len(infills) < self.pop_size:
                    infills = Population.merge(infills, self.pop)
                self.pop = self.survival.do(
                    self.problem, infills, n_survive=self.pop_size,
                    random_state=self.random_state,
                )

        return _SeededISRES(n_offsprings=200, rule=1.0 / 7.0, gamma=0.85, alpha=0.2)


# --------------------------------------------------------------------------- pycma
class CmaAL(Adapter):
    """pycma CMA-ES on ``cma.ConstrainedFitnessAL`` (augmented Lagrangian), with IPOP restarts.

    Search space normalised to [0, 1]^D (pycma's advice: comparable coordinate
    scales; the knee mixes mm and radians), ``bounds=[0, 1]``, ``sigma0 = 0.3``,
    ``x0`` uniform at random; default population ``4 + ⌊3 ln D⌋``;
    ``find_feasible_first=True`` (pycma's option for a small feasible set: the
    sum of squared violations is minimised until a feasible point is found —
    both problems' boxes are almost all infeasible; with the default ``False``
    a 10k biped run reached J ≈ 1.7–2.9 instead of ≈ 0.016–1.0);
    ``tolstagnation=0`` as ``cma.fmin_con2`` sets it (the AL fitness drifts).  A run that
    stops on pycma's own criteria is restarted with twice the population (IPOP)
    from a new ``x0`` while budget is left, each restart with a fresh
    ``ConstrainedFitnessAL``.  Ask-and-tell: each generation is evaluated in
    one batch; ``cfun.update(es)`` after each ``tell``.  Answer: the best
    feasible solution evaluated (``cfun.best_feas``) over all restarts, else
    the last run's ``xfavorite`` (pycma's advice).
    """

    name = "cma-al"
    library = "cma"
    description = "pycma CMA-ES + ConstrainedFitnessAL, IPOP restarts, x in [0,1]^D"

    def settings(self, problem: CountingProblem, problem_name: str | None) -> dict[str, Any]:
        return {"sigma0": 0.3, "bounds": [0, 1], "normalised": True, "restarts": "IPOP x2",
                "popsize0": 4 + int(3 * math.log(problem.dim)), "maxfevals": problem.budget}

    def run(self, problem: CountingProblem, seed: int, problem_name: str | None) -> Outcome:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycma's AL warns about its iqr scaling
            return self._run(problem, seed)

    def _run(self, problem: CountingProblem, seed: int) -> Outcome:
        import cma

        lo, span = problem.lower, problem.upper - problem.lower
        rng = np.random.default_rng(seed)
        popsize = 4 + int(3 * math.log(problem.dim))
        fff = bool(self.options.get("cma_find_feasible_first", True))
        last_fav: NDArray | None = None
        log: list[dict[str, Any]] = []
        batch: dict[bytes, tuple[float, NDArray]] = {}

        def fun(u: NDArray) -> float:
            return batch[np.asarray(u, dtype=float).tobytes()][0]

        def cons(u: NDArray) -> list[float]:
            return list(batch[np.asarray(u, dtype=float).tobytes()][1])

        def finish() -> Outcome:
            # the best feasible design evaluated (pycma's cfun.best_feas, over all restarts),
            # else the last run's distribution mean
            msg = "; ".join(f"{r['popsize']}: {r['stop']}" for r in log[-3:])
            extra = {"restarts": log}
            if problem.best_ev is not None and problem.best_ev.feasible[0]:
                assert problem.best_x is not None
                return Outcome(problem.best_x.copy(), msg, extra)
            if last_fav is None:
                raise BudgetExhausted("no restart finished and nothing feasible")
            return Outcome(lo + np.clip(last_fav, 0.0, 1.0) * span, msg, extra)

        while problem.left >= popsize:
            try:  # archives (a Pareto archive per aggregator) are not used here
                cfun = cma.ConstrainedFitnessAL(
                    fun, cons, find_feasible_first=fff, archives=False
                )
            except TypeError:  # older pycma without the ``archives`` argument
                cfun = cma.ConstrainedFitnessAL(fun, cons, find_feasible_first=fff)
            opts = {
                "bounds": [0.0, 1.0],
                "seed": int(rng.integers(1, 2**31 - 1)),
                "popsize": popsize,
                "maxfevals": problem.left,
                "verbose": -9,
                "verb_log": 0,
                "verb_disp": 0,
                "tolstagnation": self.options.get("cma_tolstagnation", 0),
            }
            es = cma.CMAEvolutionStrategy(rng.random(problem.dim), 0.3, opts)
            n0 = problem.nfev
            rec: dict[str, Any] = {"popsize": popsize, "stop": "budget"}
            log.append(rec)
            try:
                while not es.stop():
                    U = [np.array(u, dtype=float) for u in es.ask()]
                    X = lo + np.clip(np.array(U), 0.0, 1.0) * span
                    f, G = problem.sanitised(problem.evaluate(X))
                    batch.clear()
                    for u, fi, gi in zip(U, f, G, strict=True):
                        batch[u.tobytes()] = (float(fi), gi)
                    es.tell(U, [cfun(u) for u in U])
                    cfun.update(es)
            except BudgetExhausted:
                rec.update(nfev=problem.nfev - n0, best_feasible_f=_fnum(cfun.best_feas.f))
                if problem.best_ev is None or not problem.best_ev.feasible[0]:
                    raise  # nothing feasible: the wrapper's best evaluated design is kept
                return finish()
            rec.update(
                nfev=problem.nfev - n0,
                best_feasible_f=_fnum(cfun.best_feas.f),
                stop=", ".join(str(k) for k in es.stop()),
            )
            last_fav = np.asarray(es.result.xfavorite, dtype=float)
            popsize *= 2
        return finish()


def _fnum(v: Any) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


#: adapter name -> class, in the order the comparison runs them.
ADAPTERS: dict[str, type[Adapter]] = {
    cls.name: cls
    for cls in (
        SeedGA,
        SeedDE,
        LShadeDefault,
        ScipyDEConstraints,
        ScipyDEPenalty,
        PymooDE,
        PymooISRES,
        CmaAL,
    )
}


def available_adapters() -> list[str]:
    """Names of the adapters whose library can be imported."""
    return [n for n, c in ADAPTERS.items() if c.available()]


def get_adapter(name: str, **options: Any) -> Adapter:
    """An adapter by name (``KeyError`` listing the known ones otherwise)."""
    if name not in ADAPTERS:
        raise KeyError(f"unknown optimiser {name!r}; known: {', '.join(ADAPTERS)}")
    return ADAPTERS[name](**options)
