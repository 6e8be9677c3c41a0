"""L-SHADE / jSO for constrained problems, with pluggable comparison rules and a local polish.

L-SHADE (Tanabe & Fukunaga, CEC 2014) is success-history adaptive differential
evolution with linear population size reduction:

* mutation current-to-pbest/1 with an external archive,
  ``v = x_i + F_i (x_pbest − x_i) + F_i (x_r1 − x̃_r2)``, ``x_pbest`` drawn from
  the best ``p·N`` individuals (ranked by the comparison rule's ``order``),
  ``x_r1`` from the population and ``x̃_r2`` from population ∪ archive, all
  distinct from ``i``; binomial crossover with one forced gene;
* ``F_i ~ Cauchy(M_F[r], 0.1)`` (redrawn while <= 0, truncated at 1) and
  ``CR_i ~ N(M_CR[r], 0.1)`` clipped to [0, 1], ``r`` a random memory slot;
* after each generation the successful ``F`` and ``CR`` update memory slot
  ``k`` (cycling): ``M_F[k]`` = weighted Lehmer mean ``Σw F² / Σw F``,
  ``M_CR[k]`` = weighted mean ``Σw CR`` (once a slot's CR memory reaches 0 it
  stays there, the "terminal value" of L-SHADE);
* bound repair: a violated bound is replaced by the midpoint between the
  parent's coordinate and that bound;
* population size ``N = round(N_init + (N_min − N_init)·t)`` with ``t`` the
  fraction of the run's budget used, the worst individuals (by rule) removed;
  the archive is shrunk at random to ``round(archive_rate·N)``.

``variant="jso"`` adds the refinements of jSO (Brest, Maučec & Bošković, CEC
2017) that this module implements — all keyed to ``t`` rather than to the
generation count:

* memory initialised to ``M_F = 0.3``, ``M_CR = 0.8``; the last slot is fixed
  at ``M_F = M_CR = 0.9`` and skipped by the update;
* the new memory value is the mean of the old one and the weighted mean of
  the successes;
* ``CR >= 0.7`` while ``t < 0.25``, ``CR >= 0.6`` while ``t < 0.5``;
  ``F <= 0.7`` while ``t < 0.6``;
* the pbest step is weighted: ``F_w = 0.7F`` (``t < 0.2``), ``0.8F``
  (``t < 0.4``), ``1.2F`` after;
* the pbest rate decreases linearly from ``p_best`` to ``p_best/2``.

jSO's population-size formula is *not* used (``N_init = pop_rate·D`` in both
variants); neither is its archive rate unless set (``archive_rate`` default 1.0
for jSO, 2.6 for L-SHADE; memory size 5 for jSO, 6 for L-SHADE).

Constraints.  Survival (child versus parent) is the comparison rule's
``better``; ranking (pbest, size reduction, best individual) its ``order``; the
rule's ``update(population, t)`` is called each generation (ε decays with
``t``).  A success, for the memories and the archive, is a child *strictly*
better than its parent (``better(u, x)`` and not ``better(x, u)``).  Its weight
is its improvement measured where the rule compared it: ``|Δf|`` when the two
were compared by objective (both feasible, both within ε, or equal violation),
else ``|Δφ|`` with ``φ`` the sum of violations normalised per constraint by
the initial population's largest; the weights of each of the two kinds are
normalised within the kind and the kind is weighted by its share of the
successes, so objective and violation units never mix.

Periodic variables.  A problem may declare an optional boolean mask
``periodic`` (shape (d,), read with ``getattr``; the
:class:`~mechsynth.algorithms.base.OptProblem` protocol stays minimal): variable
``j`` is then periodic with period ``upper_j − lower_j`` (e.g. an angle in
``[0, 2π]``), its two bounds being the same point.  For those columns the two
difference vectors of the mutation are taken the short way round (wrapped into
``[−P/2, P/2]``) and a trial value outside the box is wrapped back into it
instead of being repaired towards the bound; the polish moves them freely
(:func:`~mechsynth.algorithms.polish.polish`).  Without the mask (or an
all-False one) a run is bit-identical to one on a problem without it.  An
artificial bound on an angle otherwise traps the search: on the biped the
best designs of ε runs sat on ``θ2^k = 0`` (J = 1.39e-4 and 1.53e-4, 1e6
evaluations, seeds 0–1; with the mask 1.00e-4 both), on the knee (1e6
evaluations, seeds 0–2) RMS 53.7 / 62.1 / 101 mm became 41.9 / 41.9 / 51.5 mm.

Restarts.  ``restarts = R`` splits the search budget into ``R + 1`` independent
runs (each with its own LPSR schedule and a fresh rule);
``restart_stagnation = k`` ends a run whose best has not improved for ``k``
generations and starts a new one on the budget left.  With
``refine_share = s > 0`` the last share ``s`` of the search budget goes to one
more run whose initial population holds the best individual of every earlier
run (best first, duplicates dropped; the rest random), so that a basin found by
a short run is worked out by a longer one (on the biped a J = 1.98e-5 design of
a 1e5-evaluation run went to 9.1e-6 in a 5e5-evaluation run seeded with it).
The best over all runs is kept.

Stratified restarts.  A problem may declare an optional tuple ``strata`` of
variable indices (read with ``getattr``, like ``periodic``): configuration
variables whose ranges hold qualitatively different designs (on the biped the
direction θ1 of the first four-bar's ground link).  With ``sectors = n >= 2``
each such variable's range is cut into ``n`` equal sectors and the search
budget starts with one run per (variable, sector), that variable confined to
its sector (and not periodic there), the others free; then come the
``restarts`` unconfined runs and the refine run in the whole box, seeded with
every run's best (``refine_share`` defaults to :data:`SECTOR_REFINE_SHARE`
here), so that a sector's artificial bounds never hold the answer.  A budget
too small to give every stratified run 50 generations of its full population
(``pop_rate·D``) is not stratified (``extra["stratify_note"]`` says so).  Why: a population from the
whole box settles in the basin it reaches first; on the biped with its crank
angles solved (17 variables, 4e5 evaluations) the deep basin (J ≈ 1e-7 …
2e-5, θ1 ≈ 3.5) was reached by 2 of 6 unstratified runs (``pop_rate`` 40)
and by 6 of 6 runs confined to θ1 ∈ [π, 3π/2] at 8e4 evaluations, while runs
confined to [3π/2, 2π] all ended in the broad basin (J ≈ 1.0e-4).  With four
sectors (3.3e5 evaluations, ``benchmarks/bench_quality.py --only biped``,
seeds 0–9) every seed ended in the deep basin: best J = 1.47e-7, median
5.4e-7, worst 1.25e-5, 43–51 s a run.

Search views.  A problem may offer ``search_view()`` (read with ``getattr``):
None, or the same problem over fewer variables, with ``project`` and ``lift``
between the two (:mod:`mechsynth.problems.timing_view`: a path with free timing
seen over its dimensions alone, the inputs at the targets solved in order per
design).  With ``search_view=True`` (default) the runs search the view.  A share
:data:`VIEW_POLISH_IN_VIEW` (0.3) of the polish budget then polishes every
run's best in the view; the bests and the last population are lifted and
evaluated by the full problem, and the rest polishes the lifted bests there,
where a least-squares polish refines dimensions and timing together and
reaches a zero residual to round-off; half of that rest
(:data:`VIEW_FINISH_SHARE`) is kept back to polish the best of them once more,
so a start in a zero-residual basin that converges only linearly (a cusp among
the targets) gets it.  The result, its design and its population are the full
problem's.  The default budget is then :data:`VIEW_EVALS_PER_VARIABLE`
(15,000) per variable of the view and the polish share
:data:`VIEW_POLISH_SHARE` (0.3): a view's evaluation samples a crank turn,
about four times a plain one's cost.  Measured with
``benchmarks/bench_reliability.py`` (README, "Reliability"; nine free-timing
problems, 10 seeds each): 45 successes of 90 against 33 with the full search
(a four-bar's cusp 5/10 against 1/10, a noisy closed path 7/10 against 0/10,
a Stephenson III's own curve 3/10 against 1/10), every four-bar run 7–12 s
against 15–79 s; 53 of 90 once the polish's least-squares stage took its own
forward-difference step (:func:`~mechsynth.algorithms.polish.polish`: the cusp
8/10, Stephenson III 5/10, the closed four-bar 2/10).  On the cusp and the noisy closed
path (10 seeds each, successes cusp + noise) the view's share of the polish
0.5 / 0.3 / 0.15 / 0 gave 4 + 6 / 5 + 7 / 6 + 5 / 1 + 2 with the finishing
share 0.5, and 0.5 without it 3 + 4 (the cusp at a median 3e-16 against
5e-20 with 0.3 and finishing).

Polish.  With ``polish=True`` the last ``polish_share`` of the budget goes to
:func:`~mechsynth.algorithms.polish.polish` (SLSQP) from the best point; the
polished point is kept only if it is strictly better under the rule, so it is
never worse or less feasible.  ``nfev`` includes the polish.  A small budget's
share would not pay for a converged polish (SLSQP needs its gradients, ``2D + 1``
evaluations each with central differences), so the polish gets at least
``polish_gradients`` gradients' worth (200: 7,000 evaluations for D = 17), up to
half the budget, if that half buys at least 100 gradients (fewer would not
converge either: at D = 37 and 10,000 evaluations the floor made the biped's
median J worse, 2.3e-3 against 1.6e-3); at the default budgets (50,000·D) the
share is the larger.
Measured at 10,000 evaluations (seeds 0–9/0–4): the biped with solved crank
angles went from median J = 2.0e-4 (share 0.05) to 7.0e-5 (half the budget),
the knee from 0 of 5 feasible runs to 2 of 5 (one at RMS 51.5 mm).

Default rule, ε schedule, variant and budget (measured, not assumed).  With the polish, all three
rules solve every problem in ``tests/cec_problems.py`` to a relative 5e-9 at
10,000 evaluations (10 seeds each).  Without it, "seed002" never reaches
feasibility on g06 and g08 even at 30,000 evaluations (its infeasible-vs-
infeasible test counts violated constraints, a plateau), while ε and Deb do.
On the knee problem (1e6 evaluations, 2 seeds) ε reached RMS 54-62 against Deb's
138-171, and "seed002" stayed infeasible at 3e5; on the biped (5e5, 3 seeds)
"seed002" reached J = 3.0e-5-8.4e-5 against 1.4e-4-1.6e-4 for ε and Deb
(those seed002 figures are the luck of a few seeds: on seeds 3–9 it gave
1.1e-4–1.8e-4, and 1.4e-4–1.6e-4 at 2e6 evaluations).  ε is the default as the
one rule that is never the worst.  Its decay share ``tc`` is 0.9 here
(:data:`EPSILON_DEFAULTS`; the rule's own default is 0.5): on the knee with
periodic angles, 10 seeds, the share of runs reaching the best basin (RMS 41.9
mm) was 3/10 at ``tc = 0.5`` and 1e6 evaluations, 10/10 at ``tc = 0.8`` (1e6)
and at ``tc = 0.9`` (6e5), 0/10 at ``tc = 0.3``: the knee's near-equality
constraints need a long relaxed phase, and once ε is 0 its population has
converged.  On the biped ``tc`` made no difference (J ≈ 1.0e-4 either way).
With these defaults (``benchmarks/bench_quality.py``, seeds 0–9): knee RMS
41.92 mm on 9 seeds, 94.4 mm on one; biped J = 1.0046e-4 on 9 seeds and
1.15e-7 on one — the biped has a deep basin (J ≈ 1e-7 … 1e-6, ground link of
the first four-bar pointing left, θ1 ≈ 3.5) that about one run in ten to
forty finds, whatever the rule, ``p_best``, population, ``tc``, restarts or
budget tried; the broad basin at ≈ 1e-4 (θ1 ≈ 5.8) captures the others.  (Those
biped figures predate the stratified restarts, which reach the deep basin in 8
of 10 seeds on the 37 variables and in 10 of 10 with the crank angles solved:
see "Stratified restarts".)
``variant="jso"`` is the default: at 8,000 evaluations it solved all 63 (rule,
problem, seed) cases, plain L-SHADE missed one (seed002 on g08).

Budget and clock.  With ``max_evaluations`` (default
:data:`DEFAULT_EVALS_PER_VARIABLE` ``· D`` = 50,000·D when neither it nor
``max_time`` is given: 0.95e6 for the knee, 1.85e6 for the biped, about 10 s
and 25 s on the 2-core development machine) the schedules run on evaluations
and a seeded run is bit-reproducible.  With only ``max_time`` they run on wall
time (``t`` = elapsed / time budget): useful for "best within 60 s", not
reproducible.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from .base import Algorithm, Callback, OptimizeResult, OptProblem, Termination, Tracker
from .lshade_step import trials
from .polish import POLISH_METHODS, PolishResult, polish
from .selection import RULES, EpsilonRule, Rule, get_rule

__all__ = ["DEFAULT_EVALS_PER_VARIABLE", "EPSILON_DEFAULTS", "SECTOR_REFINE_SHARE",
           "VIEW_EVALS_PER_VARIABLE", "LShade"]

VARIANTS = ("jso", "lshade")

#: default budget: evaluations per design variable (when neither max_evaluations nor
#: max_time is given); see "Budget and clock" in the module docstring.
DEFAULT_EVALS_PER_VARIABLE = 50_000
#: default budget per variable of a problem's search view (see "Search views"): a
#: view's evaluation solves inputs over a sampled turn, several times a plain one's
#: cost, on fewer variables.
VIEW_EVALS_PER_VARIABLE = 15_000
#: default polish share, and that of a run searching a view ("Search views")
POLISH_SHARE = 0.1
VIEW_POLISH_SHARE = 0.3
#: a view run's polish: the share spent in the view, and the share of the rest kept
#: back to finish the best polished design in the full problem ("Search views")
VIEW_POLISH_IN_VIEW = 0.3
VIEW_FINISH_SHARE = 0.5
#: a run's budget caps the default ``N_init`` at budget / this (~100 generations).
MIN_INIT_GENERATIONS = 50
#: ε-rule settings that differ from :class:`~mechsynth.algorithms.selection.EpsilonRule`'s
#: own defaults when the rule is chosen by name (explicit rule_options override them).
EPSILON_DEFAULTS: dict[str, float] = {"tc": 0.9}
#: most restarts of ``restarts="auto"``, and the generations of its initial population
#: each run must get (measured on benchmarks/paths: README, "Reliability")
AUTO_RESTARTS = 7
AUTO_RUN_GENERATIONS = 100

#: the polish floor applies only if half the budget buys at least this many gradients
_MIN_POLISH_GRADIENTS = 100
#: refine share of stratified runs when ``refine_share`` is not given (see "Stratified restarts")
SECTOR_REFINE_SHARE = 0.2

_REASONS = {
    "budget": "search budget spent",
    "time": "search time spent",
    "restart": "last run stagnated, too little budget left to restart",
}


def _termination(t: Termination | Mapping[str, Any]) -> Termination:
    if isinstance(t, Termination):
        return t
    if not isinstance(t, Mapping):
        raise ValueError(
            f"lshade: termination must be a Termination or a mapping, got {type(t).__name__}"
        )
    known = {f.name for f in dataclasses.fields(Termination)}
    unknown = sorted(set(t) - known)
    if unknown:
        raise ValueError(
            f"lshade: termination: unknown key(s) {', '.join(unknown)}; allowed: "
            f"{', '.join(sorted(known))}"
        )
    return Termination(**t)


def _first(a: Any, b: Any, pick: Any) -> Any:
    """Combine two optional limits (``pick`` = min for limits, max for a target)."""
    if a is None:
        return b
    if b is None:
        return a
    return pick(a, b)


def _is_int(v: Any) -> bool:
    return isinstance(v, int | np.integer) and not isinstance(v, bool)


def _check_int(name: str, v: Any, lo: int, allow_none: bool = False) -> None:
    if v is None and allow_none:
        return
    if not _is_int(v) or v < lo:
        raise ValueError(f"lshade: {name} must be an integer >= {lo}, got {v!r}")


def _check_float(
    name: str, v: Any, lo: float, hi: float, lo_open: bool = False, allow_none: bool = False
) -> None:
    if v is None and allow_none:
        return
    ok = isinstance(v, int | float | np.floating) and not isinstance(v, bool) and np.isfinite(v)
    if ok:
        ok = (v > lo if lo_open else v >= lo) and v <= hi
    if not ok:
        bracket = "(" if lo_open else "["
        raise ValueError(f"lshade: {name} must be a number in {bracket}{lo}, {hi}], got {v!r}")


def _periodic_mask(
    problem: OptProblem, lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> NDArray[np.bool_] | None:
    """The problem's optional ``periodic`` mask (period ``upper − lower``), validated."""
    per = getattr(problem, "periodic", None)
    if per is None:
        return None
    per = np.asarray(per)
    if per.dtype != bool or per.shape != lo.shape:
        raise ValueError(
            f"lshade: problem.periodic must be a boolean mask of shape {lo.shape}, "
            f"got {per.dtype} {per.shape}"
        )
    per = per & (hi > lo)
    return per if per.any() else None


def _strata(problem: OptProblem, dim: int) -> tuple[int, ...]:
    """The problem's optional ``strata`` (configuration-variable indices), validated."""
    st = getattr(problem, "strata", None)
    if st is None:
        return ()
    try:
        out = tuple(int(i) for i in st)
    except (TypeError, ValueError):
        raise ValueError(f"lshade: problem.strata must be variable indices, got {st!r}") from None
    if any(i < 0 or i >= dim for i in out) or len(set(out)) != len(out):
        raise ValueError(f"lshade: problem.strata must be distinct indices in [0, {dim}), "
                         f"got {st!r}")
    return out


def _beats(rule: Rule, a: Evaluation, b: Evaluation) -> bool:
    """One-row ``a`` strictly better than one-row ``b`` under ``rule``."""
    return bool(rule.better(a, b)[0] and not rule.better(b, a)[0])


@dataclass
class _Best:
    """Best individual under a rule-agnostic key: feasible by f, else by normalised violation."""

    x: NDArray[np.float64] | None = None
    ev: Evaluation | None = None
    key: tuple[float, float] = (2.0, np.inf)

    @staticmethod
    def candidate(
        ev: Evaluation, feas: NDArray[np.bool_], phi: NDArray[np.float64]
    ) -> tuple[int, tuple[float, float]]:
        """Index and key of the best row of ``ev``."""
        if feas.any():
            fi = np.where(feas, ev.f, np.inf)
            i = int(np.argmin(fi))
            return i, (0.0, float(fi[i]))
        i = int(np.argmin(phi))
        return i, (1.0, float(phi[i]))

    def offer(
        self, X: NDArray[np.float64], ev: Evaluation, cand: tuple[int, tuple[float, float]]
    ) -> bool:
        """Take row ``cand[0]`` of ``X``/``ev`` if its key beats the best so far."""
        i, key = cand
        if key < self.key:
            self.x, self.ev, self.key = X[i].copy(), ev.take(np.array([i])), key
            return True
        return False


@dataclass
class _RunInfo:
    nfev: int = 0
    generations: int = 0
    reason: str = ""
    pop_init: int = 0
    best_f: float = float("nan")
    feasible: bool = False
    memory_f: list[float] = field(default_factory=list)
    memory_cr: list[float] = field(default_factory=list)
    refine: bool = False
    sector: list[float] | None = None  # [variable index, low, high] of a stratified run

    def as_dict(self) -> dict[str, Any]:
        return {
            "refine": self.refine,
            "sector": self.sector,
            "nfev": self.nfev,
            "generations": self.generations,
            "reason": self.reason,
            "pop_init": self.pop_init,
            "best_f": self.best_f,
            "feasible": self.feasible,
            "memory_f": self.memory_f,
            "memory_cr": self.memory_cr,
        }


class LShade(Algorithm):
    """L-SHADE / jSO with a pluggable comparison rule and a final SLSQP polish.

    Parameters
    ----------
    rule : {"epsilon", "deb", "seed002"} or Rule
        Comparison rule (:mod:`mechsynth.algorithms.selection`); an instance is
        deep-copied for every run.  Default ε: see "Default rule" above.
    rule_options : dict, optional
        Keyword settings of the rule (e.g. ``{"tc": 0.5}`` for ε).  For ε by
        name, :data:`EPSILON_DEFAULTS` (``tc = 0.9``) fill in what is not given.
    variant : {"jso", "lshade"}
        Plain L-SHADE or with the jSO refinements (see the module docstring).
    max_evaluations : int, optional
        Total budget, polish included.  Default ``50000·D`` unless ``max_time``
        alone is given (then the schedules run on wall time).
    max_time : float, optional
        Wall-clock limit in seconds (polish included).
    max_generations, target, stagnation : optional
        Further stops (:class:`~mechsynth.algorithms.base.Termination`);
        ``stagnation`` counts generations without improvement of the best
        (feasible by f, else by normalised violation).
    pop_size : int, optional
        Initial population ``N_init``; default ``round(pop_rate·D)`` capped at
        ``max_pop_size``, at ``run budget / 50`` (so that a run has at least
        ~100 generations) and at ``run budget / init_generations`` unless that
        is below ``pop_floor_rate·D``; never below ``min_pop_size``.
    pop_rate : float
        ``N_init / D`` when ``pop_size`` is not given (L-SHADE: 18).
    max_pop_size : int
        Cap on the default ``N_init``.
    init_generations : int
        Evaluations per initial individual below which a budget shrinks the
        default ``N_init`` (default 50, the same as the ~100-generation cap).
        The knee's preset (:data:`mechsynth.presets.KNEE_LSHADE`) uses 1750: on
        the Watt I knee a cut budget is better spent on more generations of a
        smaller population (README, "A cut budget on the knee").
    pop_floor_rate : float
        ``N_init / D`` below which ``init_generations`` does not shrink the
        default ``N_init`` (default 0: no floor); the ~100-generation cap
        still applies.
    min_pop_size : int
        ``N_min`` of the linear size reduction (>= 4).
    memory_size : int, optional
        ``H`` (default 5 for jSO, 6 for L-SHADE).
    archive_rate : float, optional
        Archive size / population size (default 1.0 jSO, 2.6 L-SHADE).
    p_best : float, optional
        pbest rate (default 0.25 for jSO, decreasing to half; 0.11 for L-SHADE).
    restarts : int or "auto"
        Extra independent runs, the main budget split evenly; ``"auto"``: as
        many as leave each run 100 generations of its initial population, at
        most 7 (none for a run on the clock); the count used is in
        ``extra["restarts"]``.
    restart_stagnation : int, optional
        Restart a run after this many generations without improvement.
    refine_share : float, optional
        Share of the search budget (evaluations, or time) given to a last run
        whose initial population holds the best individual of every earlier
        run (the rest random); 0 for none.  Default :data:`SECTOR_REFINE_SHARE`
        when the runs are stratified (see ``sectors``), else 0.  See "Restarts".
    sectors : int
        Stratified restarts: when the problem declares ``strata`` (indices of
        configuration variables), each of them is cut into this many equal
        sectors and every (variable, sector) gets one run confined to it
        before the ``restarts`` unconfined ones and the refine run (in the
        whole box).  1 turns it off; problems without ``strata`` are
        unaffected.  See "Stratified restarts".
    polish : bool
        Polish the best point with SLSQP at the end.
    polish_share : float, optional
        Share of the budget (evaluations, or time) reserved for the polish
        (default 0.1, :data:`POLISH_SHARE`; 0.3, :data:`VIEW_POLISH_SHARE`, when
        searching a view, see "Search views").
    polish_gradients : int
        With an evaluation budget, the polish gets at least this many finite-
        difference gradients' worth of evaluations, up to half the budget (see
        "Polish"); 0 for the plain share.
    polish_method : {"SLSQP", "trust-constr"}
        Local solver of the polish.
    polish_central : bool
        Central (instead of forward) finite differences in the polish: twice the
        evaluations per gradient, but exact zero-residual optima (f ≤ 1e-10)
        are reached where forward differences stall near 1e-9.
    polish_runs : int or "auto"
        (``"auto"``: one per run.)  Polish the best point and the bests of up to
        ``polish_runs − 1`` other
        runs (restarts, sectors), distinct, best first, sharing the polish
        budget equally; the best result is kept.  With a least-squares polish
        (a problem offering residuals) a run ending near a zero-residual basin
        is finished off even when another run's best looked better.
    search_view : bool
        Search the problem's ``search_view()`` where it offers one (a path with
        free timing: its dimensions alone, the inputs solved in order) and polish
        the lifted designs in the full problem; False searches the full problem.
        See "Search views".
    termination : Termination or mapping, optional
        Alternative way to give the stops; combined with the keyword ones as
        "whichever comes first".
    """

    name: ClassVar[str] = "lshade"

    def __init__(
        self,
        rule: str | Rule = "epsilon",
        rule_options: Mapping[str, Any] | None = None,
        variant: Literal["jso", "lshade"] = "jso",
        max_evaluations: int | None = None,
        max_time: float | None = None,
        max_generations: int | None = None,
        target: float | None = None,
        stagnation: int | None = None,
        pop_size: int | None = None,
        pop_rate: float = 18.0,
        max_pop_size: int = 1000,
        min_pop_size: int = 4,
        init_generations: int = 50,
        pop_floor_rate: float = 0.0,
        memory_size: int | None = None,
        archive_rate: float | None = None,
        p_best: float | None = None,
        restarts: int = 0,
        restart_stagnation: int | None = None,
        refine_share: float | None = None,
        sectors: int = 4,
        polish: bool = True,
        polish_share: float | None = None,
        polish_gradients: int = 200,
        polish_method: Literal["SLSQP", "trust-constr"] = "SLSQP",
        polish_central: bool = True,
        polish_runs: int = 1,
        search_view: bool = True,
        termination: Termination | Mapping[str, Any] | None = None,
    ) -> None:
        if isinstance(rule, Rule):
            if rule_options:
                raise ValueError("lshade: rule_options apply to a rule given by name only")
        elif not isinstance(rule, str) or rule not in RULES:
            raise ValueError(f"lshade: unknown rule {rule!r}; allowed: {', '.join(RULES)}")
        if rule_options is not None and not isinstance(rule_options, Mapping):
            raise ValueError(f"lshade: rule_options must be a mapping, got {rule_options!r}")
        if isinstance(rule, str):
            try:
                get_rule(rule, **dict(rule_options or {}))
            except TypeError as err:
                raise ValueError(f"lshade: bad rule_options for rule {rule!r}: {err}") from err
        if termination is not None:
            t = _termination(termination)
            max_evaluations = _first(max_evaluations, t.max_evaluations, min)
            max_time = _first(max_time, t.max_time, min)
            max_generations = _first(max_generations, t.max_generations, min)
            target = _first(target, t.target, max)
            stagnation = _first(stagnation, t.stagnation, min)
        if variant not in VARIANTS:
            raise ValueError(
                f"lshade: variant must be one of {', '.join(VARIANTS)}, got {variant!r}"
            )
        _check_int("max_evaluations", max_evaluations, 1, allow_none=True)
        _check_float("max_time", max_time, 0.0, np.inf, lo_open=True, allow_none=True)
        _check_int("max_generations", max_generations, 1, allow_none=True)
        if target is not None and not (
            isinstance(target, int | float | np.floating) and not isinstance(target, bool)
        ):
            raise ValueError(f"lshade: target must be a number, got {target!r}")
        _check_int("stagnation", stagnation, 1, allow_none=True)
        _check_int("min_pop_size", min_pop_size, 4)
        _check_int("pop_size", pop_size, min_pop_size, allow_none=True)
        _check_float("pop_rate", pop_rate, 0.0, 1e4, lo_open=True)
        _check_int("max_pop_size", max_pop_size, min_pop_size)
        _check_int("init_generations", init_generations, 1)
        _check_float("pop_floor_rate", pop_floor_rate, 0.0, 1e4)
        jso = variant == "jso"
        _check_int("memory_size", memory_size, 2 if jso else 1, allow_none=True)
        _check_float("archive_rate", archive_rate, 0.0, 100.0, allow_none=True)
        _check_float("p_best", p_best, 0.0, 1.0, lo_open=True, allow_none=True)
        if restarts != "auto":
            _check_int("restarts", restarts, 0)
        _check_int("restart_stagnation", restart_stagnation, 1, allow_none=True)
        _check_float("refine_share", refine_share, 0.0, 0.9, allow_none=True)
        _check_int("sectors", sectors, 1)
        if not isinstance(polish, bool):
            raise ValueError(f"lshade: polish must be True or False, got {polish!r}")
        _check_float("polish_share", polish_share, 0.0, 0.9, allow_none=True)
        _check_int("polish_gradients", polish_gradients, 0)
        if polish_method not in POLISH_METHODS:
            raise ValueError(
                f"lshade: polish_method must be one of {', '.join(POLISH_METHODS)}, "
                f"got {polish_method!r}"
            )
        self.rule = rule
        self.rule_options = dict(rule_options or {})
        if rule == "epsilon":
            self.rule_options = {**EPSILON_DEFAULTS, **self.rule_options}
        self.variant = variant
        self.max_evaluations = None if max_evaluations is None else int(max_evaluations)
        self.max_time = None if max_time is None else float(max_time)
        self.max_generations = max_generations
        self.target = None if target is None else float(target)
        self.stagnation = stagnation
        self.pop_size = pop_size
        self.pop_rate = float(pop_rate)
        self.max_pop_size = int(max_pop_size)
        self.min_pop_size = int(min_pop_size)
        self.init_generations = int(init_generations)
        self.pop_floor_rate = float(pop_floor_rate)
        self.memory_size = int(memory_size if memory_size is not None else (5 if jso else 6))
        self.archive_rate = float(
            archive_rate if archive_rate is not None else (1.0 if jso else 2.6)
        )
        self.p_best = float(p_best if p_best is not None else (0.25 if jso else 0.11))
        self.restarts: int | str = "auto" if restarts == "auto" else int(restarts)
        self.restart_stagnation = restart_stagnation
        self.refine_share = None if refine_share is None else float(refine_share)
        self.sectors = int(sectors)
        self.polish = polish
        self.polish_share = None if polish_share is None else float(polish_share)
        self.polish_gradients = int(polish_gradients)
        self.polish_method = polish_method
        self.polish_central = bool(polish_central)
        if polish_runs != "auto":
            _check_int("polish_runs", polish_runs, 1)
        self.polish_runs: int | str = "auto" if polish_runs == "auto" else int(polish_runs)
        if not isinstance(search_view, bool | np.bool_):
            raise ValueError(f"lshade: search_view must be true or false, got {search_view!r}")
        self.search_view = bool(search_view)

    # ---------------------------------------------------------------- settings
    def settings(self) -> dict[str, Any]:
        return {
            "algorithm": self.name,
            "rule": self.rule.name if isinstance(self.rule, Rule) else self.rule,
            "rule_options": (
                {k: v for k, v in self.rule.settings().items() if k != "rule"}
                if isinstance(self.rule, Rule)
                else dict(self.rule_options)
            ),
            "variant": self.variant,
            "max_evaluations": self.max_evaluations,
            "max_time": self.max_time,
            "max_generations": self.max_generations,
            "target": self.target,
            "stagnation": self.stagnation,
            "pop_size": self.pop_size,
            "pop_rate": self.pop_rate,
            "max_pop_size": self.max_pop_size,
            "min_pop_size": self.min_pop_size,
            "init_generations": self.init_generations,
            "pop_floor_rate": self.pop_floor_rate,
            "memory_size": self.memory_size,
            "archive_rate": self.archive_rate,
            "p_best": self.p_best,
            "restarts": self.restarts,
            "restart_stagnation": self.restart_stagnation,
            "refine_share": self.refine_share,
            "sectors": self.sectors,
            "polish": self.polish,
            "polish_share": self.polish_share,
            "polish_gradients": self.polish_gradients,
            "polish_method": self.polish_method,
            "polish_central": self.polish_central,
            "polish_runs": self.polish_runs,
            "search_view": self.search_view,
        }

    def _new_rule(self) -> Rule:
        if isinstance(self.rule, Rule):
            return copy.deepcopy(self.rule)
        return get_rule(self.rule, **self.rule_options)

    def initial_pop_size(self, dim: int, budget: int | None) -> int:
        """``N_init`` for a run of ``budget`` evaluations (None: time-driven)."""
        if self.pop_size is not None:
            n = self.pop_size
        else:
            n = min(round(self.pop_rate * dim), self.max_pop_size)
            if budget is not None:
                floor = min(n, round(self.pop_floor_rate * dim))
                n = min(n, budget // MIN_INIT_GENERATIONS,
                        max(budget // self.init_generations, floor))
        return int(max(n, self.min_pop_size))

    # ---------------------------------------------------------------- minimise
    def minimize(
        self,
        problem: OptProblem,
        seed: int | np.random.SeedSequence | None = None,
        callback: Callback | None = None,
        x0: ArrayLike | None = None,
    ) -> OptimizeResult:
        """Run from ``seed`` (int or SeedSequence; same seed => identical run).

        ``x0`` (k, d) optionally replaces the first k random individuals of the
        first run's initial population (clipped to the bounds): a warm start.
        Without it, a problem that offers ``initial_designs()`` (designs known
        to be good starts, e.g. an exact solution through some of the targets)
        seeds the population with them; otherwise the run is unchanged.
        """
        full = problem  # what the polish refines and the result describes
        view: Any = None
        if self.search_view and callable(getattr(problem, "search_view", None)):
            view = problem.search_view()  # type: ignore[attr-defined]
        if view is not None:
            full_dim = np.size(full.lower)
            if x0 is not None and np.shape(np.atleast_2d(x0))[1] == full_dim:
                x0 = view.project(x0)  # a warm start of the full problem, on the view's columns
            problem = view
        lo = np.asarray(problem.lower, dtype=float).reshape(-1)
        hi = np.asarray(problem.upper, dtype=float).reshape(-1)
        if lo.shape != hi.shape or lo.size == 0:
            raise ValueError("lshade: problem bounds must be two 1-D arrays of the same length")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("lshade: problem bounds must be finite")
        if np.any(hi < lo):
            raise ValueError("lshade: every lower bound must be <= its upper bound")
        dim = lo.size
        rng = np.random.default_rng(seed)
        if x0 is None and callable(getattr(problem, "initial_designs", None)):
            x0 = problem.initial_designs()  # type: ignore[attr-defined]
            if x0 is not None and np.size(x0) == 0:
                x0 = None
        init = None if x0 is None else np.atleast_2d(np.asarray(x0, dtype=float))
        if init is not None and init.shape[1] != dim:
            raise ValueError(f"lshade: x0 must have {dim} columns, got {init.shape[1]}")

        total = self.max_evaluations
        if total is None and self.max_time is None:
            rate = DEFAULT_EVALS_PER_VARIABLE if view is None else VIEW_EVALS_PER_VARIABLE
            total = rate * dim
        time_driven = total is None
        share = self.polish_share
        if share is None:
            share = POLISH_SHARE if view is None else VIEW_POLISH_SHARE
        share = share if self.polish else 0.0
        polish_evals = None if total is None else round(share * total)
        if polish_evals is not None and self.polish:
            pdim = full_dim if view is not None else dim  # the polish's variables
            per_gradient = 2 * pdim + 1 if self.polish_central else pdim + 1
            floor = min(total // 2, self.polish_gradients * per_gradient)
            if floor >= _MIN_POLISH_GRADIENTS * per_gradient:  # else it cannot converge anyway
                polish_evals = max(polish_evals, floor)
        main_evals = None if total is None else total - polish_evals
        main_time = None if self.max_time is None else self.max_time * (1.0 - share)
        restarts = self._restarts(dim, main_evals)
        # stratified runs: one per (configuration variable, sector), confined to it
        boxes: list[tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]] = []
        if self.sectors >= 2:
            for v in _strata(problem, dim):
                if not hi[v] > lo[v]:
                    continue
                edges = np.linspace(lo[v], hi[v], self.sectors + 1)
                for a, b in itertools.pairwise(edges):
                    blo, bhi = lo.copy(), hi.copy()
                    blo[v], bhi[v] = a, b
                    fixed = np.zeros(dim, dtype=bool)
                    fixed[v] = True
                    boxes.append((blo, bhi, fixed))
        # the search budget: independent runs, then (refine_share) one run seeded with their bests
        stratify_note: str | None = None
        rshare = self.refine_share
        if rshare is None:
            rshare = SECTOR_REFINE_SHARE if boxes else 0.0
        explore_evals = None if main_evals is None else main_evals - round(rshare * main_evals)
        if boxes and main_evals is not None:
            per_run = explore_evals // (len(boxes) + restarts)
            n_full = self.initial_pop_size(dim, None)
            if per_run < 50 * n_full:
                # a run too short for its full population is not split any further
                stratify_note = (f"not stratified: {per_run} evaluations a sector run, fewer "
                                 f"than 50 x the full population {n_full}")
                boxes = []
                rshare = self.refine_share or 0.0
                explore_evals = main_evals - round(rshare * main_evals)
        explore_time = None if main_time is None else main_time * (1.0 - rshare)
        runs_planned = restarts + 1 + max(len(boxes) - 1, 0)
        if explore_evals is not None and explore_evals // runs_planned < 2 * self.min_pop_size:
            raise ValueError(
                f"lshade: a budget of {total} evaluations leaves {main_evals} for the search "
                f"over {runs_planned} run(s), fewer than 2·min_pop_size = "
                f"{2 * self.min_pop_size} a run; raise max_evaluations"
            )

        term = Termination(
            max_evaluations=total,
            max_generations=self.max_generations,
            max_time=self.max_time,
            target=self.target,
            stagnation=self.stagnation,
        )
        tracker = Tracker(term, callback)
        best = _Best()
        judge: Rule | None = None
        judge_best: tuple[NDArray[np.float64], Evaluation] | None = None
        runs: list[_RunInfo] = []
        run_bests: list[tuple[NDArray[np.float64], Evaluation]] = []
        last_pop: tuple[NDArray[np.float64], Evaluation] | None = None
        while True:
            runs_left = max(runs_planned - len(runs), 1)
            if explore_evals is not None:
                left = explore_evals - tracker.nfev
                run_evals: int | None = left // runs_left
            else:
                run_evals = None
            run_time = None
            if explore_time is not None:
                run_time = max(explore_time - tracker.elapsed(), 0.0) / runs_left
            rule = self._new_rule()
            info = _RunInfo()
            r = len(runs)
            rlo, rhi, rfixed = boxes[r] if r < len(boxes) else (lo, hi, None)
            if rfixed is not None:
                v = int(np.flatnonzero(rfixed)[0])
                info.sector = [v, float(rlo[v]), float(rhi[v])]
            X, ev, run_best = self._run(
                problem, rlo, rhi, rng, tracker, rule, best, run_evals, run_time, time_driven,
                info, init if not runs else None, rfixed,
            )
            runs.append(info)
            last_pop = (X, ev)
            if judge is None:
                judge = copy.copy(rule)
                judge.update(ev, 1.0)  # ε = 0: the final verdict is by feasibility first
            # candidates of this run: its final best by rule, and the run's best by key
            i0 = int(rule.order(ev)[0])
            cands = [(X[i0], ev.take(np.array([i0])))]
            if run_best.x is not None and run_best.ev is not None:
                cands.append((run_best.x, run_best.ev))
            mine: tuple[NDArray[np.float64], Evaluation] | None = None
            for cx, cev in cands:
                if mine is None or _beats(judge, cev, mine[1]):
                    mine = (cx.copy(), cev)
                if judge_best is None or _beats(judge, cev, judge_best[1]):
                    judge_best = (cx.copy(), cev)
            assert mine is not None
            run_bests.append(mine)
            if tracker.done() or info.reason in ("budget", "time"):
                if info.reason in ("budget", "time") and len(runs) < runs_planned:
                    if self._budget_for_another(tracker, explore_evals, explore_time, dim):
                        continue
                break
            if info.reason == "restart" and self._budget_for_another(
                tracker, explore_evals, explore_time, dim
            ):
                runs_planned = max(runs_planned, len(runs) + 1)
                continue
            break
        assert judge is not None and judge_best is not None and last_pop is not None

        refine_info: dict[str, Any] | None = None
        if rshare > 0 and not tracker.done():
            seeds = self._refine_seeds(judge, run_bests)
            r_evals = None if main_evals is None else main_evals - tracker.nfev
            r_time = None if main_time is None else max(main_time - tracker.elapsed(), 0.0)
            if (r_evals is None or r_evals >= 2 * self.min_pop_size) and (
                r_time is None or r_time > 0
            ):
                rule = self._new_rule()
                info = _RunInfo()
                X, ev, run_best = self._run(
                    problem, lo, hi, rng, tracker, rule, best, r_evals, r_time, time_driven,
                    info, seeds,
                )
                info.refine = True
                runs.append(info)
                last_pop = (X, ev)
                i0 = int(rule.order(ev)[0])
                cands = [(X[i0], ev.take(np.array([i0])))]
                if run_best.x is not None and run_best.ev is not None:
                    cands.append((run_best.x, run_best.ev))
                for cx, cev in cands:
                    if _beats(judge, cev, judge_best[1]):
                        judge_best = (cx.copy(), cev)
                refine_info = {"seeds": int(seeds.shape[0]), "nfev": info.nfev}
            else:
                refine_info = {"skipped": "no budget left"}
        x_best, ev_best = judge_best

        polish_info: dict[str, Any] | None = None
        view_info: dict[str, Any] | None = None
        do_polish = self.polish and tracker.message != "stopped by callback"
        n_starts = restarts + 1 if self.polish_runs == "auto" else int(self.polish_runs)
        view_polish: list[PolishResult] | None = None
        view_finish: PolishResult | None = None
        if view is not None:
            if do_polish:  # a share of the polish in the view, from every run's best
                p_evals = None if total is None else round((total - tracker.nfev)
                                                           * VIEW_POLISH_IN_VIEW)
                p_time = None if self.max_time is None else (
                    (self.max_time - tracker.elapsed()) * VIEW_POLISH_IN_VIEW)
                starts = self._polish_starts(judge, (x_best, ev_best), run_bests, n_starts)
                x_best, ev_best, view_polish, view_finish = self._polish_stage(
                    problem, starts, p_evals, p_time, judge, tracker, callback, dim,
                    (x_best, ev_best))
                done = view_polish + ([view_finish] if view_finish is not None else [])
                run_bests = [(r.x, r.evaluation) for r in done] + run_bests
            # from here on, the full problem's designs
            x_best, ev_best, run_bests, last_pop = self._lift(
                view, full, tracker, judge, (x_best, ev_best), run_bests, last_pop)
            problem, dim = full, full_dim
            view_info = {"variables": list(view.variables), "dim": int(view.dim),
                         "lifted": len(run_bests) + 1 + int(last_pop[0].shape[0])}
        if do_polish:
            p_evals = None if total is None else total - tracker.nfev
            p_time = None if self.max_time is None else self.max_time - tracker.elapsed()
            # the starts: the best point, then the best of other runs (distinct, best first)
            starts = self._polish_starts(judge, (x_best, ev_best), run_bests, n_starts)
            x_best, ev_best, results, fin = self._polish_stage(
                problem, starts, p_evals, p_time, judge, tracker, callback, dim,
                (x_best, ev_best), finish=VIEW_FINISH_SHARE if view is not None else 0.0)
            if not results:
                polish_info = {"skipped": "no budget left"}
            else:
                polish_info = results[0].summary()
                if len(results) > 1:
                    polish_info["starts"] = [r.summary() for r in results]
                if fin is not None:
                    polish_info["finish"] = fin.summary()
            if view_polish is not None:
                polish_info["in_view"] = [r.summary() for r in view_polish]
                if view_finish is not None:
                    polish_info["in_view_finish"] = view_finish.summary()

        X, ev = last_pop
        return OptimizeResult(
            x=x_best,
            f=float(ev_best.f[0]),
            feasible=bool(ev_best.feasible[0]),
            evaluation=ev_best,
            population=X,
            population_evaluation=ev,
            nfev=tracker.nfev,
            nit=tracker.gen,
            message=tracker.message or _REASONS.get(runs[-1].reason, runs[-1].reason),
            history=tracker.history,
            wall_time=tracker.elapsed(),
            extra={
                "settings": self.settings(),
                "rule": judge.settings(),
                "runs": [r.as_dict() for r in runs],
                "polish": polish_info,
                "refine": refine_info,
                "refine_share": rshare,
                "polish_budget": polish_evals,
                "stratified_runs": len(boxes),
                "restarts": restarts,
                "stratify_note": stratify_note,
                "time_driven": time_driven,
                "budget": total,
                "search_view": view_info,
                "polish_share": share,
            },
        )

    def _polish_starts(
        self,
        judge: Rule,
        best: tuple[NDArray[np.float64], Evaluation],
        run_bests: list[tuple[NDArray[np.float64], Evaluation]],
        n_starts: int,
    ) -> list[tuple[NDArray[np.float64], Evaluation]]:
        """The polish's starts: the best point, then the best of other runs (distinct,
        best first), ``n_starts`` at most."""
        starts = [best]
        if n_starts > 1:
            for cx, cev in self._refine_seeds_pairs(judge, run_bests):
                if len(starts) >= n_starts:
                    break
                if not any(np.array_equal(cx, sx) for sx, _ in starts):
                    starts.append((cx, cev))
        return starts

    def _polish_stage(
        self,
        problem: Any,
        starts: list[tuple[NDArray[np.float64], Evaluation]],
        p_evals: int | None,
        p_time: float | None,
        judge: Rule,
        tracker: Tracker,
        callback: Callback | None,
        dim: int,
        best: tuple[NDArray[np.float64], Evaluation],
        finish: float = 0.0,
    ) -> tuple[NDArray[np.float64], Evaluation, list[PolishResult], PolishResult | None]:
        """Polish each start on an equal share of ``p_evals`` (or of ``p_time``); the
        best point by ``judge`` (``best`` or better), the starts' polish results and
        the finishing polish's (below; None where none ran).

        With an evaluation budget, what the starts leave (a local solver stops when
        it converges or when its constraints are incompatible, before its share is
        spent) polishes the best result once more at the end (the finishing polish,
        returned apart from the starts'); with ``finish > 0`` and several starts
        that share of ``p_evals`` is also kept back for it.  A start that reached
        the basin of a zero residual through its constraints, but not round-off,
        converges there: on
        ``benchmarks/paths``' open four-bar with a free start (seed 2) the best start
        stopped at J = 2.3e-14 ("Inequality constraints incompatible") and a
        second polish from it reached 1.3e-29 in 62 evaluations.
        """
        x_best, ev_best = best
        results: list[PolishResult] = []
        fin: PolishResult | None = None
        reserve = 0
        if finish > 0 and p_evals is not None and len(starts) > 1:
            reserve = int(finish * p_evals)
        for k, (sx, sev) in enumerate(starts):
            left = None if p_evals is None else p_evals - reserve - sum(r.nfev for r in results)
            share = None if left is None else left // (len(starts) - k)
            if (share is not None and share <= dim + 1) or (p_time is not None
                                                            and p_time <= 0):
                continue
            pres: PolishResult = polish(
                problem,
                sx,
                max_evaluations=share,
                method=self.polish_method,
                central=self.polish_central,
                rule=judge,
                max_time=None if p_time is None else p_time / len(starts),
                start=sev,
                should_stop=tracker.poll if callback is not None else None,
            )
            tracker.nfev += pres.nfev
            results.append(pres)
            if _beats(judge, pres.evaluation, ev_best):
                x_best, ev_best = pres.x.copy(), pres.evaluation
                if bool(ev_best.feasible[0]):
                    tracker.best_feasible = min(tracker.best_feasible, float(ev_best.f[0]))
        if results and p_evals is not None:
            # what the starts left (a solver that stopped before its share; the reserve)
            # polishes the best once more: a start that reached the basin of a zero
            # residual through its constraints converges there, where nothing is active
            left = p_evals - sum(r.nfev for r in results)
            if left > dim + 1 and (p_time is None or p_time > 0):
                pres = polish(problem, x_best, max_evaluations=left,
                              method=self.polish_method, central=self.polish_central,
                              rule=judge, max_time=None if p_time is None else p_time / 2,
                              start=ev_best,
                              should_stop=tracker.poll if callback is not None else None)
                tracker.nfev += pres.nfev
                fin = pres
                if _beats(judge, pres.evaluation, ev_best):
                    x_best, ev_best = pres.x.copy(), pres.evaluation
                    if bool(ev_best.feasible[0]):
                        tracker.best_feasible = min(tracker.best_feasible,
                                                    float(ev_best.f[0]))
        return x_best, ev_best, results, fin

    @staticmethod
    def _lift(
        view: Any,
        full: OptProblem,
        tracker: Tracker,
        judge: Rule,
        best: tuple[NDArray[np.float64], Evaluation],
        run_bests: list[tuple[NDArray[np.float64], Evaluation]],
        last_pop: tuple[NDArray[np.float64], Evaluation],
    ) -> tuple[NDArray[np.float64], Evaluation,
               list[tuple[NDArray[np.float64], Evaluation]],
               tuple[NDArray[np.float64], Evaluation]]:
        """The search's best, the runs' bests and the last population as full designs
        (``view.lift``), evaluated by the full problem (counted); the best re-judged
        there (the lift changes the objective by round-off only)."""
        X = np.concatenate([best[0][None, :], np.stack([x for x, _ in run_bests]),
                            last_pop[0]])
        L = view.lift(X)
        ev = tracker.evaluate(full, L)
        k = 1 + len(run_bests)
        lifted = [(L[i], ev.take(np.array([i]))) for i in range(k)]
        x_best, ev_best = lifted[0]
        for cx, cev in lifted[1:]:
            if _beats(judge, cev, ev_best):
                x_best, ev_best = cx, cev
        return (x_best.copy(), ev_best, lifted[1:],
                (L[k:], ev.take(np.arange(k, L.shape[0]))))

    @staticmethod
    def _refine_seeds(
        judge: Rule, run_bests: list[tuple[NDArray[np.float64], Evaluation]]
    ) -> NDArray[np.float64]:
        """The independent runs' bests, best first by ``judge``, duplicates dropped."""
        X = np.stack([x for x, _ in run_bests])
        ev = Evaluation.concat([e for _, e in run_bests])
        X = X[judge.order(ev)]
        _, first = np.unique(X, axis=0, return_index=True)
        return X[np.sort(first)]

    def _restarts(self, dim: int, main_evals: int | None) -> int:
        """The number of restarts: as set, or for ``"auto"`` as many (up to
        :data:`AUTO_RESTARTS`) as leave every run :data:`AUTO_RUN_GENERATIONS`
        generations of its initial population (none on the clock)."""
        if self.restarts != "auto":
            return int(self.restarts)
        if main_evals is None:
            return 0
        per = AUTO_RUN_GENERATIONS * self.initial_pop_size(dim, None)
        return int(max(0, min(AUTO_RESTARTS, main_evals // per - 1)))

    @staticmethod
    def _refine_seeds_pairs(
        judge: Rule, run_bests: list[tuple[NDArray[np.float64], Evaluation]]
    ) -> list[tuple[NDArray[np.float64], Evaluation]]:
        """The runs' bests with their evaluations, best first by ``judge``."""
        ev = Evaluation.concat([e for _, e in run_bests])
        return [(run_bests[i][0], run_bests[i][1]) for i in judge.order(ev)]

    def _budget_for_another(
        self,
        tracker: Tracker,
        main_evals: int | None,
        main_time: float | None,
        dim: int,
    ) -> bool:
        """Enough budget left for a meaningful new run (>= 20 generations of N_min)?"""
        if tracker.done():
            return False
        if main_evals is not None:
            left = main_evals - tracker.nfev
            return left >= max(20 * self.min_pop_size, 2 * self.initial_pop_size(dim, left))
        assert main_time is not None
        return main_time - tracker.elapsed() > 0.05 * main_time

    # -------------------------------------------------------------- one run
    def _run(
        self,
        problem: OptProblem,
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
        rng: np.random.Generator,
        tracker: Tracker,
        rule: Rule,
        best: _Best,
        run_evals: int | None,
        run_time: float | None,
        time_driven: bool,
        info: _RunInfo,
        init: NDArray[np.float64] | None = None,
        confined: NDArray[np.bool_] | None = None,
    ) -> tuple[NDArray[np.float64], Evaluation, _Best]:
        dim = lo.size
        jso = self.variant == "jso"
        H = self.memory_size
        n_init = self.initial_pop_size(dim, run_evals)
        if run_evals is not None:
            n_init = min(n_init, run_evals)
        n_min = min(self.min_pop_size, n_init)
        info.pop_init = n_init
        nfev0 = tracker.nfev
        t0 = time.perf_counter()
        is_eps = isinstance(rule, EpsilonRule)
        per = _periodic_mask(problem, lo, hi)
        if per is not None and confined is not None:  # a sector is not periodic
            per = per & ~confined
            per = per if per.any() else None
        if per is not None:
            period = (hi - lo)[per]
            lop = lo[per]

        def progress() -> float:
            if time_driven:
                assert run_time is not None
                return min((time.perf_counter() - t0) / run_time, 1.0) if run_time > 0 else 1.0
            assert run_evals is not None
            return min((tracker.nfev - nfev0) / run_evals, 1.0)

        X = lo + rng.random((n_init, dim)) * (hi - lo)
        if init is not None:
            k = min(init.shape[0], n_init)
            X[:k] = np.clip(init[:k], lo, hi)
        ev = tracker.evaluate(problem, X)
        rule.update(ev, progress())
        rscale = getattr(rule, "scale", None)
        if isinstance(rscale, np.ndarray) and rscale.shape == (ev.g.shape[1],):
            vscale = rscale  # ε and normalised Deb: φ is then the rule's own violation
        else:
            vmax = np.where(np.isfinite(ev.violation), ev.violation, 0.0).max(axis=0)
            vscale = np.where(vmax > 0, vmax, 1.0)
        # per-individual book-keeping aligned with X: normalised violation, feasibility
        phi = ev.total_violation(vscale)
        feas = ev.feasible
        run_best = _Best()
        cand = _Best.candidate(ev, feas, phi)
        run_best.offer(X, ev, cand)
        improved = best.offer(X, ev, cand)
        m_f = np.full(H, 0.3 if jso else 0.5)
        m_cr = np.full(H, 0.8 if jso else 0.5)
        if jso:
            m_f[-1] = m_cr[-1] = 0.9
        k = 0
        archive = np.empty((0, dim))
        since = 0
        p_now = self.p_best
        tracker.record(ev, improved=improved, **self._extra(rule, ev.n, p_now, m_f, m_cr))

        while True:
            if tracker.done():
                info.reason = "terminated"
                break
            t = progress()
            if t >= 1.0:
                info.reason = "budget" if not time_driven else "time"
                break
            if run_time is not None and not time_driven and time.perf_counter() - t0 >= run_time:
                info.reason = "time"
                break
            if self.restart_stagnation is not None and since >= self.restart_stagnation:
                info.reason = "restart"
                break
            n = X.shape[0]
            # one uniform block per generation: crossover (dim columns), then the
            # memory slot, pbest pick, r1, r2, forced gene and the Cauchy variate of F
            R = rng.random((n, dim + 6))
            # ---- parameters from the success-history memories
            r = (R[:, dim] * H).astype(np.intp)
            mcr = m_cr[r]
            cr = np.clip(mcr + 0.1 * rng.standard_normal(n), 0.0, 1.0)
            cr[mcr < 0] = 0.0  # terminal value
            mf = m_f[r]
            F = mf + 0.1 * np.tan(np.pi * (R[:, dim + 5] - 0.5))
            bad = np.flatnonzero(F <= 0)
            while bad.size:
                F[bad] = mf[bad] + 0.1 * rng.standard_cauchy(bad.size)
                bad = bad[F[bad] <= 0]
            np.minimum(F, 1.0, out=F)
            p_now = self.p_best * (1.0 - 0.5 * t) if jso else self.p_best
            # ---- current-to-pbest/1 with archive, binomial crossover, periodic
            # wrap and bound repair (lshade_step: jSO's clamps of F and cr in place)
            order = rule.order(ev)
            n_pb = min(max(2, round(p_now * n)), n)
            U, F, cr = trials(X, R, F, cr, jso, t, order, n_pb, archive, per,
                              period if per is not None else None,
                              lop if per is not None else None, lo, hi)
            idx = np.arange(n)
            # ---- evaluate (truncated to the budget left)
            if run_evals is not None and run_evals - (tracker.nfev - nfev0) < n:
                left = run_evals - (tracker.nfev - nfev0)
                sel = np.sort(rng.permutation(n)[:left])
                U = U[sel]
                ev_p = ev.take(sel)
            else:
                sel = idx
                ev_p = ev
            ev_u = tracker.evaluate(problem, U)
            win = rule.better(ev_u, ev_p)
            strict = win & ~rule.better(ev_p, ev_u)
            phi_u = ev_u.total_violation(vscale)
            feas_u = ev_u.feasible
            # ---- memories and archive from the strict successes
            if strict.any():
                w = self._weights(
                    rule, is_eps, ev_u, ev_p, strict, feas_u, feas[sel], phi_u, phi[sel], vscale
                )
                s_f, s_cr = F[sel][strict], cr[sel][strict]
                new_f = float(np.dot(w, s_f * s_f) / np.dot(w, s_f))
                new_cr = float(np.dot(w, s_cr)) if m_cr[k] >= 0 and s_cr.max() > 0 else -1.0
                if jso:
                    m_f[k] = 0.5 * (m_f[k] + new_f)
                    m_cr[k] = 0.5 * (m_cr[k] + new_cr) if new_cr >= 0 else -1.0
                    k = (k + 1) % (H - 1)
                else:
                    m_f[k], m_cr[k] = new_f, new_cr
                    k = (k + 1) % H
                archive = np.concatenate([archive, X[sel[strict]]])
            # ---- survival
            if win.any():
                rows = sel[win]
                X[rows] = U[win]
                f_new, g_new = ev.f.copy(), ev.g.copy()
                f_new[rows] = ev_u.f[win]
                g_new[rows] = ev_u.g[win]
                ev = Evaluation(f_new, g_new, ev.imaginary)
                phi[rows] = phi_u[win]
                feas[rows] = feas_u[win]
            tracker.gen += 1
            info.generations += 1
            t = progress()
            rule.update(ev, t)
            # ---- linear population size reduction
            n_new = round(n_init + (n_min - n_init) * t)
            n_new = max(min(n_new, X.shape[0]), n_min)
            if n_new < X.shape[0]:
                keep = np.sort(rule.order(ev)[:n_new])
                X, ev, phi, feas = X[keep], ev.take(keep), phi[keep], feas[keep]
            arc_max = round(self.archive_rate * X.shape[0])
            if archive.shape[0] > arc_max:
                archive = archive[np.sort(rng.permutation(archive.shape[0])[:arc_max])]
            # ---- book-keeping
            cand = _Best.candidate(ev_u, feas_u, phi_u)
            since = 0 if run_best.offer(U, ev_u, cand) else since + 1
            improved = best.offer(U, ev_u, cand)
            tracker.record(ev, improved=improved, **self._extra(rule, X.shape[0], p_now, m_f, m_cr))

        info.nfev = tracker.nfev - nfev0
        if run_best.ev is not None:
            info.feasible = bool(run_best.ev.feasible[0])
            info.best_f = float(run_best.ev.f[0])
        info.memory_f = [float(v) for v in m_f]
        info.memory_cr = [float(v) for v in m_cr]
        return X, ev, run_best

    @staticmethod
    def _extra(
        rule: Rule, n: int, p: float, m_f: NDArray[np.float64], m_cr: NDArray[np.float64]
    ) -> dict[str, float]:
        out = {
            "pop_size": float(n),
            "p_best": p,
            "mean_MF": float(m_f.sum()) / m_f.size,
            "mean_MCR": float(np.maximum(m_cr, 0.0).sum()) / m_cr.size,
        }
        if isinstance(rule, EpsilonRule):
            out["epsilon"] = float(rule.eps)
        return out

    @staticmethod
    def _weights(
        rule: Rule,
        is_eps: bool,
        ev_u: Evaluation,
        ev_p: Evaluation,
        strict: NDArray[np.bool_],
        feas_u: NDArray[np.bool_],
        feas_p: NDArray[np.bool_],
        phi_u: NDArray[np.float64],
        phi_p: NDArray[np.float64],
        vscale: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Improvement weights of the strict successes (see the module docstring)."""
        pu, pp = phi_u[strict], phi_p[strict]
        by_f = (feas_u[strict] & feas_p[strict]) | (pu == pp)
        if is_eps:
            assert isinstance(rule, EpsilonRule)
            if rule.scale is vscale:
                eu, ep = pu, pp
            else:
                eu, ep = rule.violation(ev_u)[strict], rule.violation(ev_p)[strict]
            by_f |= (eu <= rule.eps) & (ep <= rule.eps)
        with np.errstate(invalid="ignore"):
            delta = np.where(by_f, np.abs(ev_p.f[strict] - ev_u.f[strict]), np.abs(pp - pu))
        n = delta.shape[0]
        w = np.empty(n)
        for grp in (by_f, ~by_f):
            m = int(grp.sum())
            if not m:
                continue
            d = delta[grp]
            fin = np.isfinite(d)
            if not fin.all():
                d = np.where(fin, d, d[fin].max() if fin.any() else 1.0)
            s = d.sum()
            w[grp] = (d / s if s > 0 and np.isfinite(s) else np.full(m, 1.0 / m)) * (m / n)
        return w
