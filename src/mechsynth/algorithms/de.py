"""DE/rand/1/bin with seed 002's constraint handling (seed 002, section 4, Algorithm 1).

Besides :class:`DE`, this module holds helpers the other optimisers reuse:
:func:`population_stats` (the per-run figures of seed 002's Table 4),
:func:`resolve_termination` and :func:`make_rule`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from .base import Algorithm, Callback, OptimizeResult, OptProblem, Termination, Tracker
from .selection import RULES, Rule, get_rule

__all__ = [
    "BOUND_HANDLING",
    "DE",
    "budget_progress",
    "make_rule",
    "population_stats",
    "problem_bounds",
    "resolve_termination",
]

#: treatments of a trial component outside the bounds (see :class:`DE`).
BOUND_HANDLING: tuple[str, ...] = ("reinit", "clip", "reflect", "midpoint")


# --------------------------------------------------------------------------- helpers
def population_stats(ev: Evaluation) -> dict[str, float | int]:
    """The figures seed 002's Table 4 reports for one run's last population.

    Parameters
    ----------
    ev : Evaluation
        The last generation's evaluation.

    Returns
    -------
    dict
        ``J_best`` — J of the best feasible individual; ``J_mean``, ``J_std``
        (sample standard deviation, ddof = 1, like MATLAB's ``std``; 0 for a
        single feasible individual, as MATLAB gives), ``J_median`` — over the
        feasible individuals (Table 4's Σ_cf, σ_cf, Me_cf); ``inf_percent`` —
        percentage of non-feasible individuals (imaginary or infeasible, Table
        4's INF); plus ``imaginary_percent``, ``infeasible_percent``, ``n``,
        ``n_feasible``, ``n_infeasible``, ``n_imaginary``.  Figures over an
        empty feasible set are NaN (the "–" of Table 4).
    """
    n = ev.n
    feas = ev.feasible
    imag = ev.is_imaginary
    fz = ev.f[feas]
    nf = int(fz.size)
    ni = int(np.count_nonzero(imag))
    nan = float("nan")
    if nf:
        j_best, j_mean, j_med = float(fz.min()), float(fz.mean()), float(np.median(fz))
        j_std = float(fz.std(ddof=1)) if nf > 1 else 0.0
    else:
        j_best = j_mean = j_std = j_med = nan
    pct = (lambda k: 100.0 * k / n) if n else (lambda k: nan)
    return {
        "J_best": j_best,
        "J_mean": j_mean,
        "J_std": j_std,
        "J_median": j_med,
        "inf_percent": pct(n - nf),
        "imaginary_percent": pct(ni),
        "infeasible_percent": pct(n - nf - ni),
        "n": n,
        "n_feasible": nf,
        "n_infeasible": n - nf - ni,
        "n_imaginary": ni,
    }


def resolve_termination(
    termination: Termination | Mapping[str, Any] | None,
    max_generations: int | None = None,
    target: float | None = None,
) -> Termination:
    """Merge an algorithm's own limits into a :class:`Termination`.

    Criteria combine as "whichever comes first": the generation limit is the
    smaller of ``max_generations`` and ``termination.max_generations``, the
    target the larger of ``target`` and ``termination.target``.

    Raises
    ------
    ValueError
        On invalid values, unknown keys, or when no budget (generations,
        evaluations or time) bounds the run.
    """
    if termination is None:
        t = Termination()
    elif isinstance(termination, Termination):
        t = termination
    elif isinstance(termination, Mapping):
        known = {f.name for f in dataclasses.fields(Termination)}
        unknown = sorted(set(termination) - known)
        if unknown:
            raise ValueError(
                f"termination: unknown key(s) {', '.join(unknown)}; allowed: "
                f"{', '.join(sorted(known))}"
            )
        t = Termination(**termination)
    else:
        raise ValueError(
            f"termination must be a Termination or a mapping, got {type(termination).__name__}"
        )
    for key, low in (("max_evaluations", 1), ("max_generations", 0), ("stagnation", 1)):
        v = getattr(t, key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int | np.integer)):
            raise ValueError(f"termination: {key} must be an integer, got {v!r}")
        if v is not None and v < low:
            raise ValueError(f"termination: {key} must be >= {low}, got {v}")
    if t.max_time is not None and not t.max_time > 0:
        raise ValueError(f"termination: max_time must be > 0 seconds, got {t.max_time}")
    if t.target is not None and math.isnan(float(t.target)):
        raise ValueError("termination: target must not be NaN")
    gens = [g for g in (t.max_generations, max_generations) if g is not None]
    tgts = [float(x) for x in (t.target, target) if x is not None]
    t = dataclasses.replace(
        t,
        max_generations=min(gens) if gens else None,
        target=max(tgts) if tgts else None,
    )
    if t.max_generations is None and t.max_evaluations is None and t.max_time is None:
        raise ValueError(
            "termination: no budget; set generations, max_generations, max_evaluations or max_time"
        )
    return t


def make_rule(rule: str | Rule, options: Mapping[str, Any] | None = None) -> Rule:
    """A fresh comparison rule (rules keep per-run state such as ε or scales).

    Parameters
    ----------
    rule : str or Rule
        A name of :data:`~mechsynth.algorithms.selection.RULES` or an instance
        (deep-copied, so that runs do not share state).
    options : mapping, optional
        Keyword arguments of the rule's constructor (names only).
    """
    if isinstance(rule, Rule):
        if options:
            raise ValueError("rule_options apply to a rule given by name, not to an instance")
        return copy.deepcopy(rule)
    if not isinstance(rule, str) or rule not in RULES:
        raise ValueError(f"unknown comparison rule {rule!r}; allowed: {', '.join(RULES)}")
    try:
        return get_rule(rule, **dict(options or {}))
    except TypeError as exc:
        raise ValueError(f"bad rule_options for rule '{rule}': {exc}") from None


def rule_settings(rule: str | Rule, options: Mapping[str, Any] | None) -> dict[str, Any]:
    """JSON-able description of a rule setting."""
    return make_rule(rule, options).settings()


def problem_bounds(problem: OptProblem) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validated ``(lower, upper)`` of a problem as float arrays."""
    lo = np.asarray(problem.lower, dtype=float).reshape(-1)
    hi = np.asarray(problem.upper, dtype=float).reshape(-1)
    if lo.shape != hi.shape or lo.size == 0:
        raise ValueError(f"problem bounds: lower {lo.shape} and upper {hi.shape} do not match")
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError("problem bounds must be finite")
    if (hi < lo).any():
        bad = np.flatnonzero(hi < lo).tolist()
        raise ValueError(f"problem bounds: upper < lower for variable(s) {bad}")
    return lo, hi


def budget_progress(tracker: Tracker) -> float:
    """Fraction (0..1) of the run's budget used: the largest of the bounded criteria
    (:meth:`Tracker.progress`)."""
    return tracker.progress()


class _Best:
    """Best individual found so far, by a comparison rule.

    :attr:`order` holds the ranking (best first, ``rule.order``) of the
    population last offered.
    """

    def __init__(self) -> None:
        self.x: NDArray[np.float64] | None = None
        self.ev: Evaluation | None = None
        self.order: NDArray[np.int64] = np.zeros(0, dtype=np.int64)

    def update(self, rule: Rule, X: NDArray[np.float64], ev: Evaluation) -> bool:
        """Offer the population ``X`` (evaluated as ``ev``); True on a strict improvement.

        The archive is ranked together with the population in one
        ``rule.order`` call (stable, archive first), so a tie keeps the archive.
        """
        if self.ev is None:
            self.order = rule.order(ev)
            i = int(self.order[0])
        else:
            both = rule.order(Evaluation.concat([self.ev, ev]))
            self.order = both[both > 0] - 1
            if both[0] == 0:
                return False
            i = int(both[0]) - 1
        self.x, self.ev = X[i].copy(), ev.take(np.array([i]))
        return True


def _check_int(name: str, v: Any, low: int, who: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer):
        raise ValueError(f"{who}: {name} must be an integer, got {v!r}")
    if v < low:
        raise ValueError(f"{who}: {name} must be >= {low}, got {v}")
    return int(v)


def _result(
    best: _Best,
    X: NDArray[np.float64],
    ev: Evaluation,
    tr: Tracker,
    extra: dict[str, Any],
) -> OptimizeResult:
    assert best.x is not None and best.ev is not None
    return OptimizeResult(
        x=best.x,
        f=float(best.ev.f[0]),
        feasible=bool(best.ev.feasible[0]),
        evaluation=best.ev,
        population=X,
        population_evaluation=ev,
        nfev=tr.nfev,
        nit=tr.gen,
        message=tr.message,
        history=tr.history,
        wall_time=tr.elapsed(),
        extra=extra,
    )


def _draw_indices(rng: np.random.Generator, n: int) -> NDArray[np.int64]:
    """Indices ``r0, r1, r2`` per individual ``i``, mutually distinct and ``!= i``.

    Vectorised exact uniform sampling without replacement: the offsets
    ``d_k = r_k - i (mod n)`` are drawn from ``{1..n-1}``, the k-th uniformly
    over ``n - 1 - k`` values and shifted past the offsets already taken.
    Shape (3, n).
    """
    # floor(U * m) is uniform on {0..m-1} (U in [0, 1)); cheaper than integers(0, m)
    spans = np.array([n - 1.0, n - 2.0, n - 3.0])
    u = (rng.random((n, 3)) * spans).astype(np.int64) + 1
    d0, d1, d2 = u[:, 0], u[:, 1], u[:, 2]
    d1 = d1 + (d1 >= d0)
    lo, hi = np.minimum(d0, d1), np.maximum(d0, d1)
    d2 = d2 + (d2 >= lo)
    d2 = d2 + (d2 >= hi)
    return (np.stack([d0, d1, d2]) + np.arange(n)) % n


# ------------------------------------------------------------------------------ DE
class DE(Algorithm):
    """DE/rand/1/bin with a constraint comparison rule (seed 002, Algorithm 1).

    Each generation G:

    * mutation (eq. 68): ``v_i = x_r0 + F (x_r1 - x_r2)``, with ``r0, r1, r2``
      mutually distinct and different from ``i``, and ``F`` drawn uniformly in
      ``f_range`` once per generation (section 5.1: F ∈ (0.3, 0.9));
    * binomial crossover (eq. 69): ``u_ij = v_ij`` if ``rand_j <= CR`` or
      ``j = j_rand``, else ``x_ij``;
    * bound handling of trial components outside ``[lower, upper]`` (the paper
      says nothing; see ``bound_handling``);
    * selection (Algorithm 1, lines 13–17): the trial replaces its parent when
      the comparison rule says it is better — by default seed 002's MMR
      (:class:`~mechsynth.algorithms.selection.Seed002Rule`).

    The initial population follows eq. 67: ``x_ij = rand(0,1)(b_jU - b_jL) + b_jL``.

    Vectorisation.  Algorithm 1 is written per individual and per gene, but
    every mutant is built from the generation-G population ``x_G`` and
    selection writes into ``x_{G+1}`` (lines 13–16), so no trial depends on an
    earlier selection in the same generation.  Building all NP trials at once,
    evaluating them in one ``problem.evaluate`` call and selecting row-wise is
    therefore exactly the algorithm as written (only the order in which random
    numbers are drawn differs).

    Generations.  Algorithm 1 loops ``while G <= Gmax`` from G = 0, which
    would run Gmax + 1 generations; here ``generations`` counts the
    generations after the initial population, so a run at the paper's settings
    uses NP + Gmax·NP = 10,020 evaluations.

    Parameters
    ----------
    pop_size : int
        NP (paper: 20); at least 4 so that r0, r1, r2, i can differ.
    generations : int or None
        Gmax (paper: 500); ``None`` leaves the limit to ``termination``.
    cr : float
        Crossover factor CR in [0, 1].  Default 0.45: the paper studies
        CR ∈ {0, …, 1} (Table 4) and concludes that CR = 0.45 gives the best
        convergence on average (case 6, section 5.1).
    f_range : (float, float)
        Interval of the per-generation scale factor F (paper: (0.3, 0.9));
        equal ends fix F.
    rule : str or Rule
        Comparison rule: ``"seed002"`` (default), ``"deb"``, ``"epsilon"``, or an
        instance.
    rule_options : mapping, optional
        Keyword arguments of a rule given by name.
    bound_handling : {"reinit", "clip", "reflect", "midpoint"}
        Treatment of a trial component outside the bounds (seed 002 does not
        say).  ``"reinit"`` (default): re-drawn uniformly inside the bounds —
        random reinitialisation, the classic DE treatment (Price, Storn &
        Lampinen 2005), which adds no bias towards the bounds and keeps the
        initial distribution of eq. 67.  ``"clip"``: set to the violated bound.
        ``"reflect"``: mirrored at the violated bound (then clipped).
        ``"midpoint"``: halfway between the parent component and the violated
        bound (as in JADE / L-SHADE).
    termination : Termination or mapping, optional
        Further criteria (max_evaluations, max_time, target, stagnation); the
        generation limit is the smaller of this one's and ``generations``.
    """

    name: ClassVar[str] = "de"

    def __init__(
        self,
        pop_size: int = 20,
        generations: int | None = 500,
        cr: float = 0.45,
        f_range: Sequence[float] = (0.3, 0.9),
        rule: str | Rule = "seed002",
        rule_options: Mapping[str, Any] | None = None,
        bound_handling: str = "reinit",
        termination: Termination | Mapping[str, Any] | None = None,
    ) -> None:
        who = "de"
        self.pop_size = _check_int("pop_size (NP)", pop_size, 4, who)
        if generations is not None:
            generations = _check_int("generations (Gmax)", generations, 0, who)
        self.generations = generations
        if isinstance(cr, bool) or not isinstance(cr, int | float) or not 0.0 <= cr <= 1.0:
            raise ValueError(f"{who}: cr (CR) must be a number in [0, 1], got {cr!r}")
        self.cr = float(cr)
        try:
            flo, fhi = (float(v) for v in f_range)
        except (TypeError, ValueError):
            raise ValueError(f"{who}: f_range must be two numbers, got {f_range!r}") from None
        if not 0.0 < flo <= fhi <= 2.0:
            raise ValueError(f"{who}: f_range must satisfy 0 < low <= high <= 2, got {f_range!r}")
        self.f_range = (flo, fhi)
        self.rule = rule
        self.rule_options = dict(rule_options or {})
        make_rule(rule, self.rule_options)  # validate now
        if bound_handling not in BOUND_HANDLING:
            raise ValueError(
                f"{who}: unknown bound_handling {bound_handling!r}; allowed: "
                f"{', '.join(BOUND_HANDLING)}"
            )
        self.bound_handling = bound_handling
        self.termination = resolve_termination(termination, generations)

    def settings(self) -> dict[str, Any]:
        return {
            "algorithm": self.name,
            "pop_size": self.pop_size,
            "generations": self.generations,
            "cr": self.cr,
            "f_range": list(self.f_range),
            "rule": rule_settings(self.rule, self.rule_options),
            "bound_handling": self.bound_handling,
            "termination": dataclasses.asdict(self.termination),
        }

    # ---------------------------------------------------------------- helpers
    def _repair(
        self,
        U: NDArray[np.float64],
        X: NDArray[np.float64],
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
        rng: np.random.Generator,
    ) -> tuple[NDArray[np.float64], int]:
        below, above = U < lo, U > hi
        out = below | above
        k = int(np.count_nonzero(out))
        if not k:
            return U, 0
        mode = self.bound_handling
        if mode == "reinit":
            cols = np.nonzero(out)[1]
            U[out] = lo[cols] + rng.random(k) * (hi[cols] - lo[cols])
        elif mode == "clip":
            np.clip(U, lo, hi, out=U)
        elif mode == "reflect":
            U = np.where(below, 2.0 * lo - U, np.where(above, 2.0 * hi - U, U))
            np.clip(U, lo, hi, out=U)
        else:  # midpoint
            U = np.where(below, 0.5 * (lo + X), np.where(above, 0.5 * (hi + X), U))
        return U, k

    # ---------------------------------------------------------------- run
    def minimize(
        self,
        problem: OptProblem,
        seed: int | np.random.SeedSequence | None = None,
        callback: Callback | None = None,
    ) -> OptimizeResult:
        """Run DE/rand/1/bin once (Algorithm 1) from ``seed``."""
        lo, hi = problem_bounds(problem)
        n_pop, dim = self.pop_size, lo.size
        t = self.termination
        if t.max_evaluations is not None and t.max_evaluations < n_pop:
            raise ValueError(
                f"de: max_evaluations ({t.max_evaluations}) is smaller than the initial "
                f"population (NP = {n_pop})"
            )
        rng = np.random.default_rng(seed)
        rule = make_rule(self.rule, self.rule_options)
        tr = Tracker(t, callback)
        best = _Best()
        flo, fhi = self.f_range
        rows = np.arange(n_pop)
        repaired = 0

        X = lo + rng.random((n_pop, dim)) * (hi - lo)  # eq. 67
        ev = tr.evaluate(problem, X)
        rule.update(ev, 0.0)
        best.update(rule, X, ev)
        tr.record(ev, improved=True, F=float("nan"))

        while not tr.done():
            left = tr.budget_left()
            n = n_pop if left is None else min(n_pop, left)
            F = rng.uniform(flo, fhi) if fhi > flo else flo
            r0, r1, r2 = _draw_indices(rng, n_pop)
            j_rand = rng.integers(0, dim, n_pop)
            cross = rng.random((n_pop, dim)) <= self.cr  # eq. 69
            cross[rows, j_rand] = True
            V = X[r0] + F * (X[r1] - X[r2])  # eq. 68
            U = np.where(cross, V, X)
            U, k = self._repair(U, X, lo, hi, rng)
            repaired += k
            if n < n_pop:  # last, partial generation of an evaluation budget
                U = np.concatenate([U[:n], X[n:]])
                evu = Evaluation.concat([tr.evaluate(problem, U[:n]), ev.take(rows[n:])])
            else:
                evu = tr.evaluate(problem, U)
            win = rule.better(evu, ev)  # Algorithm 1, lines 13-17
            X = np.where(win[:, None], U, X)
            ev = Evaluation.where(win, evu, ev)
            tr.gen += 1
            rule.update(ev, budget_progress(tr))
            improved = best.update(rule, X, ev) if win.any() else False
            tr.record(ev, improved=improved, F=F)

        extra = {**population_stats(ev), "repaired_components": repaired}
        return _result(best, X, ev, tr, extra)
