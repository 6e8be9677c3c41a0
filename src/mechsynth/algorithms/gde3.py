"""GDE3: constrained multi-objective differential evolution with pluggable comparison rules.

GDE3, the third version of generalised differential evolution (Kukkonen &
Lampinen, "GDE3: the third evolution step of generalized differential
evolution", IEEE CEC 2005), keeps DE's variation and its one-to-one
trial-versus-parent selection and adds a Pareto step and a population
truncation after NSGA-II (Deb, Pratap, Agarwal & Meyarivan, "A fast and elitist
multiobjective genetic algorithm: NSGA-II", IEEE TEVC 6(2), 2002):

* variation DE/rand/1/bin: ``v = x_r1 + F (x_r2 − x_r3)`` with three distinct
  random partners (all different from the parent ``i``), binomial crossover
  with the parent at rate ``CR`` and one forced gene; a trial coordinate
  outside the box is replaced by the midpoint of the parent's coordinate and
  the violated bound (as :class:`~mechsynth.algorithms.lshade.LShade` does);
* selection of trial ``u`` against its parent ``x``: first the constraints, by
  the project's comparison rule (:mod:`mechsynth.algorithms.selection`) with
  the objective neutralised (both Evaluations get ``f = 0``, see "Non-finite
  objectives"): with ``a = rule.better(u, x)`` and ``b = rule.better(x, u)``,
  ``a`` and not ``b`` — ``u`` replaces ``x``; ``b`` and not ``a`` — ``x``
  stays; both (a tie: both feasible, both within ε, equal violation …) —
  Pareto dominance on the objectives decides: ``u`` weakly dominating ``x``
  (``u <= x`` in every objective) replaces it, ``x`` dominating ``u`` stays,
  and if neither dominates both are kept and the population grows for the
  moment (neither ``a`` nor ``b``, which no built-in rule gives: ``x``
  stays);
* truncation back to ``NP`` when the population has grown: individuals are
  ranked by the rule's :meth:`~mechsynth.algorithms.selection.Rule.keys`
  (objective neutralised, most significant first); only the group of
  individuals with identical keys that straddles the cut needs more: within
  it, by non-dominated rank (:func:`nondominated_rank`), rows with a
  non-finite objective last, and in the front that does not fit entirely by
  crowding distance (:func:`crowding_distance`).  ``pruning="iterative"``
  (default) removes the most crowded member of that front one at a time,
  recomputing the distances after each removal (the pruning used with GDE3;
  Kukkonen & Deb, "Improved pruning of non-dominated solutions based on
  crowding distance for bi-objective optimization problems", IEEE CEC 2006);
  ``pruning="once"`` keeps the members with the largest distances computed
  once, as in NSGA-II.  Both are exact and deterministic (ties: the lower
  index goes first); the iterative one is computed incrementally (ZDT1, NP
  = 100: a run takes about 1.3 times as long as with the single pass).

The rule's :meth:`~mechsynth.algorithms.selection.Rule.update` is called after
the initial population and after every generation's selection (before the
truncation) with the share of the budget used, so that ε decays as in
L-SHADE.  The default rule is ε with the rule's own defaults (``tc = 0.5``: ε
is zero for the second half of the budget, which then spreads a feasible
front).

Non-finite objectives.  Every non-finite objective value (NaN, ±inf) is
treated as +inf, so a NaN never wins a dominance test.  Moreover the
neutralised objective given to the rule is 0 for rows whose objectives are
all finite and +inf otherwise, so that the rule sees a row with a non-finite
objective as imaginary (:attr:`Evaluation.is_imaginary`) with infinite
violation: under ε it loses to every row with finite objectives, under Deb
and seed002 to every row with finite objectives and finite violation (a row
with NaN constraints has infinite violation too, and Deb may then prefer the
one with fewer violated constraints).  Within a tie group of the rule such
rows come last in the truncation, and the returned front never holds one
while the population holds a row with finite objectives.

Periodic variables.  As in :class:`~mechsynth.algorithms.lshade.LShade`, a
problem may declare an optional boolean mask ``periodic`` (shape (d,), read
with ``getattr``): such a variable has period ``upper − lower``; the mutation's
difference is taken the short way round and a trial value outside the box is
wrapped back into it instead of being repaired.

Termination.  ``max_evaluations``, ``max_generations`` and ``max_time`` of
:class:`~mechsynth.algorithms.base.Termination` are honoured (whichever comes
first); ``target`` and ``stagnation`` are single-objective notions and are
ignored.  The budget share given to the rule is that of the evaluations if
``max_evaluations`` is set, else of the generations, else of the time (only
then is a seeded run not reproducible).  With an evaluation budget the last
generation evaluates a random subset of the trials so that the budget is met
exactly.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from .base import Callback, Termination, Tracker
from .selection import RULES, EpsilonRule, Rule, get_rule

__all__ = [
    "GDE3",
    "PRUNING",
    "MOProblem",
    "MOResult",
    "crowding_distance",
    "nondominated_rank",
]

#: truncation of the last front: one at a time (GDE3) or by one crowding pass (NSGA-II)
PRUNING = ("iterative", "once")
#: default population: ``max(DEFAULT_POP_MIN, DEFAULT_POP_PER_VARIABLE · d)``
DEFAULT_POP_MIN = 100
DEFAULT_POP_PER_VARIABLE = 5


class MOProblem(Protocol):
    """The view of a multi-objective problem that :class:`GDE3` uses.

    ``evaluate_objectives(X)`` maps a population ``X`` (n, d) to ``(F, ev)``:
    ``F`` (n, k) objectives, all minimised, and an
    :class:`~mechsynth.evaluation.Evaluation` of n rows whose constraint block
    (``g``, ``imaginary``) is used; its ``f`` is not.  ``k >= 2`` is the
    intended case (``k = 1`` works: DE with the rule's constraint handling).
    An optional boolean attribute ``periodic`` (d,) marks periodic variables.
    """

    @property
    def lower(self) -> NDArray[np.float64]: ...

    @property
    def upper(self) -> NDArray[np.float64]: ...

    def evaluate_objectives(
        self, X: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], Evaluation]: ...


# --------------------------------------------------------------------------- helpers
def _clean(F: ArrayLike) -> NDArray[np.float64]:
    """``F`` as a float (n, k) array with every non-finite entry replaced by +inf."""
    F = np.asarray(F, dtype=float)
    if F.ndim == 1:
        F = F.reshape(-1, 1)
    if F.ndim != 2:
        raise ValueError(f"objectives must be an (n, k) array, got shape {F.shape}")
    return np.where(np.isfinite(F), F, np.inf)


def nondominated_rank(F: ArrayLike) -> NDArray[np.int64]:
    """Non-dominated sorting rank of each row (0: the first, non-dominated front).

    Row ``i`` dominates row ``j`` when ``F[i] <= F[j]`` in every objective and
    ``F[i] < F[j]`` in at least one (all objectives minimised).  The rank of a
    row is the index of the front it belongs to when the fronts are peeled one
    after another (Deb et al. 2002, NSGA-II).  Non-finite entries count as
    +inf, so a NaN never dominates; identical rows share a rank.

    Vectorised: the domination matrix is built by broadcasting (``n²·k``
    comparisons, memory ``n²`` booleans) and the fronts are peeled in a loop
    over fronts.

    Parameters
    ----------
    F : array_like, shape (n, k)
        Objective values (a 1-D array is one objective).

    Returns
    -------
    ndarray of int, shape (n,)
    """
    F = _clean(F)
    n = F.shape[0]
    rank = np.zeros(n, dtype=np.int64)
    if n <= 1:
        return rank
    le = np.ones((n, n), dtype=bool)  # le[i, j]: F[i] <= F[j] everywhere
    lt = np.zeros((n, n), dtype=bool)  # lt[i, j]: F[i] < F[j] somewhere
    for c in F.T:  # broadcasting per objective (k is small)
        le &= c[:, None] <= c[None, :]
        lt |= c[:, None] < c[None, :]
    dom = le & lt  # dom[i, j]: i dominates j
    count = dom.sum(axis=0)  # how many rows dominate j
    left = np.ones(n, dtype=bool)
    r = 0
    while left.any():
        front = left & (count == 0)
        rank[front] = r
        left &= ~front
        count = count - dom[front].sum(axis=0)
        r += 1
    return rank


def crowding_distance(F: ArrayLike) -> NDArray[np.float64]:
    """Crowding distance of each row (Deb et al. 2002, NSGA-II), larger = less crowded.

    For each objective the rows are sorted; the two boundary rows get +inf and
    every other row the gap between its two neighbours divided by that
    objective's range over the finite rows; the distances add over the
    objectives.  An objective whose finite range is zero contributes nothing
    (and marks no boundary).  Conventions:

    * rows with a non-finite objective get 0 (and are left out of the sorts);
    * identical rows: the first occurrence gets the distance of the point, the
      later copies 0 (so pruning removes duplicates first);
    * with at most two distinct finite points every distinct point gets +inf.

    It is meant for one front (e.g. ``F[nondominated_rank(F) == 0]``) but
    works on any set of rows.

    Parameters
    ----------
    F : array_like, shape (n, k)

    Returns
    -------
    ndarray of float, shape (n,)
    """
    F = _clean(F)
    n, k = F.shape
    out = np.zeros(n)
    idx = np.flatnonzero(np.isfinite(F).all(axis=1))
    if idx.size == 0:
        return out
    U, first = np.unique(F[idx], axis=0, return_index=True)  # ties: lexicographic order
    m = U.shape[0]
    if m <= 2:
        d = np.full(m, np.inf)
    else:
        d = np.zeros(m)
        for j in range(k):
            o = np.argsort(U[:, j], kind="stable")
            col = U[o, j]
            span = col[-1] - col[0]
            if not span > 0:
                continue
            d[o[1:-1]] += (col[2:] - col[:-2]) / span
            d[o[0]] = d[o[-1]] = np.inf
    res = np.zeros(idx.size)
    res[first] = d
    out[idx] = res
    return out


def _prune(F: NDArray[np.float64], keep: int, pruning: str) -> NDArray[np.int64]:
    """Sorted indices (into ``F``: one front, finite rows) of the ``keep`` rows pruning keeps.

    ``"once"``: the ``keep`` largest crowding distances of one pass (ties: lower
    index first).  ``"iterative"``: remove the row with the smallest crowding
    distance (ties: the lowest index), recompute, repeat; see
    :func:`_prune_iterative`.
    """
    n = F.shape[0]
    if keep >= n:
        return np.arange(n)
    if pruning == "once":
        c = crowding_distance(F)
        return np.sort(np.argsort(-c, kind="stable")[:keep])
    return _prune_iterative(F, keep)


def _prune_iterative(F: NDArray[np.float64], keep: int) -> NDArray[np.int64]:
    """Remove the most crowded row one at a time until ``keep`` rows are left.

    The result is that of recomputing :func:`crowding_distance` on the rows
    left after every removal and removing its argmin (the lowest index on
    ties), but computed incrementally: per objective the distinct points left
    form a doubly linked list in sorted order, and removing an interior point
    changes only its two neighbours' terms.  (A duplicate row has distance 0
    and its removal changes nothing; an objective's range changes only when a
    boundary point goes, which happens only when every distance left is
    infinite: the lists are then rebuilt.)
    """
    n, k = F.shape
    if keep >= n:
        return np.arange(n)
    U, first, inv = np.unique(F, axis=0, return_index=True, return_inverse=True)
    m = U.shape[0]
    inv = inv.reshape(-1)
    cols = [U[:, j].tolist() for j in range(k)]
    alive_row = np.ones(n, dtype=bool)
    alive_pt = np.ones(m, dtype=bool)
    n_rows = np.bincount(inv, minlength=m).tolist()  # rows left per distinct point
    rep = first.copy()  # the row holding each point's distance (its lowest row left)
    count = n
    while count > keep:
        # ---- (re)build the sorted lists and the distances of the points left
        ids = np.flatnonzero(alive_pt)
        prev_a = np.full((k, m), -1, dtype=np.intp)
        nxt_a = np.full((k, m), -1, dtype=np.intp)
        spans = [0.0] * k
        contrib = np.zeros((k, m))
        if ids.size <= 2:
            contrib[0, ids] = np.inf
        else:
            for j in range(k):
                g = ids[np.argsort(U[ids, j], kind="stable")]
                nxt_a[j, g[:-1]] = g[1:]
                prev_a[j, g[1:]] = g[:-1]
                spans[j] = cols[j][g[-1]] - cols[j][g[0]]
                if spans[j] > 0:
                    contrib[j, g[1:-1]] = (U[g[2:], j] - U[g[:-2], j]) / spans[j]
                    contrib[j, g[0]] = contrib[j, g[-1]] = np.inf
        prev, nxt = prev_a.tolist(), nxt_a.tolist()
        dpt = contrib.sum(axis=0)
        terms = contrib.T.tolist()
        active = [j for j in range(k) if spans[j] > 0]
        d = np.zeros(n)  # duplicate copies: 0
        d[rep[ids]] = dpt[ids]
        d[~alive_row] = np.inf
        # ---- remove one row at a time
        while count > keep:
            p = int(np.argmin(d))
            if not d[p] < np.inf:  # every row left is a boundary point: rebuild after this one
                p = int(np.flatnonzero(alive_row)[0])
                alive_row[p] = False
                alive_pt[inv[p]] = False
                count -= 1
                break
            alive_row[p] = False
            d[p] = np.inf
            count -= 1
            u = int(inv[p])
            n_rows[u] -= 1
            if n_rows[u]:
                if p == rep[u]:  # the next copy takes over the point's distance
                    rep[u] = np.flatnonzero(alive_row & (inv == u))[0]
                    d[rep[u]] = dpt[u]
                continue
            alive_pt[u] = False
            for j in active:
                q, s = prev[j][u], nxt[j][u]
                nxt[j][q] = s
                prev[j][s] = q
                c = cols[j]
                if prev[j][q] != -1:
                    terms[q][j] = (c[s] - c[prev[j][q]]) / spans[j]
                    dpt[q] = sum(terms[q])
                    d[rep[q]] = dpt[q]
                if nxt[j][s] != -1:
                    terms[s][j] = (c[nxt[j][s]] - c[q]) / spans[j]
                    dpt[s] = sum(terms[s])
                    d[rep[s]] = dpt[s]
    return np.flatnonzero(alive_row)


def _select_group(F: NDArray[np.float64], keep: int, pruning: str) -> NDArray[np.int64]:
    """Indices of the ``keep`` best rows of one rule-tie group: by front, then crowding."""
    n = F.shape[0]
    if keep >= n:
        return np.arange(n)
    fin = np.isfinite(F).all(axis=1)
    level = np.full(n, n, dtype=np.int64)  # non-finite rows: after every front
    if fin.any():
        level[fin] = nondominated_rank(F[fin])
    order = np.argsort(level, kind="stable")
    lv = level[order]
    cut = lv[keep - 1]
    if keep < n and lv[keep] != cut:  # the cut falls between two fronts
        return np.sort(order[:keep])
    start = int(np.searchsorted(lv, cut, side="left"))
    stop = int(np.searchsorted(lv, cut, side="right"))
    members = order[start:stop]
    need = keep - start
    if cut == n:  # the non-finite rows: all equally crowded (0), index order
        chosen = members[:need]
    else:
        chosen = members[_prune(F[members], need, pruning)]
    return np.sort(np.concatenate([order[:start], chosen]))


def _rule_groups(keys: tuple[NDArray, ...]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Rule order (best first) and the tie-group id of each position in that order."""
    order = np.lexsort(tuple(reversed(keys)))
    n = order.size
    change = np.zeros(n, dtype=bool)
    if n:
        change[0] = True
    for key in keys:
        ks = np.asarray(key)[order]
        change[1:] |= ks[1:] != ks[:-1]
    return order, np.cumsum(change) - 1


def _wrap_diff(D: NDArray[np.float64], per: NDArray[np.bool_], period: NDArray) -> None:
    """In place: periodic columns of a difference ``D`` to the shortest signed arc."""
    Dp = D[:, per]
    Dp -= period * np.round(Dp / period)
    D[:, per] = Dp


def _periodic_mask(
    problem: MOProblem, lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> NDArray[np.bool_] | None:
    per = getattr(problem, "periodic", None)
    if per is None:
        return None
    per = np.asarray(per)
    if per.dtype != bool or per.shape != lo.shape:
        raise ValueError(
            f"gde3: problem.periodic must be a boolean mask of shape {lo.shape}, "
            f"got {per.dtype} {per.shape}"
        )
    per = per & (hi > lo)
    return per if per.any() else None


def _termination(t: Termination | Mapping[str, Any]) -> Termination:
    if isinstance(t, Mapping):
        known = {f.name for f in dataclasses.fields(Termination)}
        unknown = sorted(set(t) - known)
        if unknown:
            raise ValueError(
                f"gde3: termination: unknown key(s) {', '.join(unknown)}; allowed: "
                f"{', '.join(sorted(known))}"
            )
        t = Termination(**t)
    if not isinstance(t, Termination):
        raise ValueError(
            f"gde3: termination must be a Termination or a mapping, got {type(t).__name__}"
        )
    if t.max_evaluations is None and t.max_generations is None and t.max_time is None:
        raise ValueError(
            "gde3: termination needs max_evaluations, max_generations or max_time "
            "(target and stagnation are ignored for multi-objective runs)"
        )
    for name in ("max_evaluations", "max_generations"):
        v = getattr(t, name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int | np.integer)
                              or v < 1):
            raise ValueError(f"gde3: termination.{name} must be an integer >= 1, got {v!r}")
    if t.max_time is not None and not (np.isfinite(t.max_time) and t.max_time > 0):
        raise ValueError(f"gde3: termination.max_time must be > 0, got {t.max_time!r}")
    return t


# --------------------------------------------------------------------------- result
@dataclass
class MOResult:
    """Outcome of one multi-objective run.

    Attributes
    ----------
    X : ndarray (p, d)
        The returned front: the non-dominated feasible designs of the final
        population if it has feasible ones (feasible: every constraint holds and
        every objective is finite), else the non-dominated designs of the best
        tie group under the rule of its rows with finite objectives (for ε = 0
        or Deb usually the single least violated design; a single row if no
        row has finite objectives); duplicate designs removed, sorted by the
        objectives (first objective first).
    F : ndarray (p, k)
        Their objectives (non-finite values as +inf).
    evaluation : Evaluation
        Their evaluations (the problem's, ``f`` as the problem gave it).
    population : ndarray (NP, d)
        The final population.
    population_F : ndarray (NP, k)
    population_evaluation : Evaluation
    nfev : int
        Individuals evaluated.
    nit : int
        Generations done.
    message : str
        Why the run stopped.
    history : list of dict
        One record per generation (generation 0 is the initial population):
        ``gen``, ``nfev``, ``feasible_frac`` (share of the population that is
        feasible), ``n_front`` (size the returned front would have then),
        ``pop_size`` (population before the truncation) and, with the ε rule,
        ``epsilon``.
    wall_time : float
        Seconds.
    extra : dict
        JSON-able run information (population size, rule settings, ...).
    """

    X: NDArray[np.float64]
    F: NDArray[np.float64]
    evaluation: Evaluation
    population: NDArray[np.float64]
    population_F: NDArray[np.float64]
    population_evaluation: Evaluation
    nfev: int
    nit: int
    message: str
    history: list[dict[str, float]] = field(default_factory=list)
    wall_time: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """Whether the returned front is feasible (all its rows are, or none)."""
        return bool(self.X.shape[0]) and bool(
            self.evaluation.n_violated[0] == 0 and np.isfinite(self.F[0]).all()
        )


# --------------------------------------------------------------------------- algorithm
class GDE3:
    """GDE3 (Kukkonen & Lampinen 2005) with the project's constraint comparison rules.

    See the module docstring for the algorithm.

    Parameters
    ----------
    pop_size : int, optional
        Population size ``NP`` (>= 4).  Default ``max(100, 5·d)``: 100 is the
        customary size for bi- and tri-objective fronts (``NP`` bounds how
        many points the returned front can hold), and DE/rand/1 wants a
        population that grows with the dimension (d = 19: 100, d = 37: 185).
    F : float
        Differential weight, in (0, 2].  Default 0.5.
    CR : float
        Crossover rate, in [0, 1].  Default 0.9, for non-separable problems
        such as linkages.  Separable benchmarks prefer a small CR, markedly so
        with three objectives, where most trials are non-dominated by their
        parents: on DTLZ2 (7 variables, NP = 100) the front's radius error
        after 10,000 evaluations was at most 0.003 with CR = 0.2 (10 seeds),
        while with CR = 0.9 its median stayed near 0.03 from 15,000 to 30,000
        evaluations (5 seeds).  ZDT1 (10 variables) converges with 0.9
        (distance to the front <= 0.01 at 20,000 evaluations, 10 seeds).
    rule : {"epsilon", "deb", "seed002"} or Rule
        Constraint comparison rule (:mod:`mechsynth.algorithms.selection`);
        an instance is deep-copied for each run.  Default ε.
    rule_options : dict, optional
        Keyword settings of a rule given by name (e.g. ``{"tc": 0.9}``).
    pruning : {"iterative", "once"}
        How the front that straddles the truncation is thinned: remove the
        most crowded member one at a time, recomputing crowding (GDE3), or
        keep the largest crowding distances of one pass (NSGA-II).
    """

    name: ClassVar[str] = "gde3"

    def __init__(
        self,
        pop_size: int | None = None,
        F: float = 0.5,
        CR: float = 0.9,
        rule: str | Rule = "epsilon",
        rule_options: Mapping[str, Any] | None = None,
        pruning: Literal["iterative", "once"] = "iterative",
    ) -> None:
        if pop_size is not None and (
            isinstance(pop_size, bool) or not isinstance(pop_size, int | np.integer)
            or pop_size < 4
        ):
            raise ValueError(f"gde3: pop_size must be an integer >= 4, got {pop_size!r}")
        for name, v, lo, lo_open, hi in (("F", F, 0.0, True, 2.0), ("CR", CR, 0.0, False, 1.0)):
            ok = isinstance(v, int | float | np.floating) and not isinstance(v, bool)
            ok = ok and bool(np.isfinite(v)) and (v > lo if lo_open else v >= lo) and v <= hi
            if not ok:
                br = "(" if lo_open else "["
                raise ValueError(f"gde3: {name} must be a number in {br}{lo}, {hi}], got {v!r}")
        if isinstance(rule, Rule):
            if rule_options:
                raise ValueError("gde3: rule_options apply to a rule given by name only")
        elif not isinstance(rule, str) or rule not in RULES:
            raise ValueError(f"gde3: unknown rule {rule!r}; allowed: {', '.join(RULES)}")
        if rule_options is not None and not isinstance(rule_options, Mapping):
            raise ValueError(f"gde3: rule_options must be a mapping, got {rule_options!r}")
        if isinstance(rule, str):
            try:
                get_rule(rule, **dict(rule_options or {}))
            except TypeError as err:
                raise ValueError(f"gde3: bad rule_options for rule {rule!r}: {err}") from err
        if pruning not in PRUNING:
            raise ValueError(f"gde3: pruning must be one of {', '.join(PRUNING)}, got {pruning!r}")
        self.pop_size = None if pop_size is None else int(pop_size)
        self.F = float(F)
        self.CR = float(CR)
        self.rule = rule
        self.rule_options = dict(rule_options or {})
        self.pruning = pruning

    def settings(self) -> dict[str, Any]:
        """JSON-able settings (everything that affects a run)."""
        return {
            "algorithm": self.name,
            "pop_size": self.pop_size,
            "F": self.F,
            "CR": self.CR,
            "rule": self.rule.name if isinstance(self.rule, Rule) else self.rule,
            "rule_options": (
                {k: v for k, v in self.rule.settings().items() if k != "rule"}
                if isinstance(self.rule, Rule)
                else dict(self.rule_options)
            ),
            "pruning": self.pruning,
        }

    def population_size(self, dim: int) -> int:
        """``NP`` for a problem of ``dim`` variables."""
        if self.pop_size is not None:
            return self.pop_size
        return max(DEFAULT_POP_MIN, DEFAULT_POP_PER_VARIABLE * dim)

    def _new_rule(self) -> Rule:
        if isinstance(self.rule, Rule):
            return copy.deepcopy(self.rule)
        return get_rule(self.rule, **self.rule_options)

    # ------------------------------------------------------------------ minimise
    def minimize(
        self,
        problem: MOProblem,
        termination: Termination | Mapping[str, Any],
        seed: int | np.random.SeedSequence | None = None,
        callback: Callback | None = None,
        x0: ArrayLike | None = None,
    ) -> MOResult:
        """Run once from ``seed`` (same seed, settings and budget => identical run).

        Parameters
        ----------
        problem : MOProblem
        termination : Termination or mapping
            ``max_evaluations``, ``max_generations``, ``max_time`` (at least
            one); ``target`` and ``stagnation`` are ignored.
        seed : int or SeedSequence, optional
        callback : callable, optional
            Called once per generation with the history record (plus
            ``elapsed`` and ``termination``); returning True stops the run.
        x0 : array_like (m, d), optional
            Initial individuals, clipped into the box, placed first in the
            initial population (the rest random).  If ``m > NP`` all of them
            are evaluated (budget permitting) and the initial population is
            truncated to ``NP`` as after a generation.
        """
        term = _termination(termination)
        lo = np.asarray(problem.lower, dtype=float).reshape(-1)
        hi = np.asarray(problem.upper, dtype=float).reshape(-1)
        if lo.shape != hi.shape or lo.size == 0:
            raise ValueError("gde3: problem bounds must be two 1-D arrays of the same length")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("gde3: problem bounds must be finite")
        if np.any(hi < lo):
            raise ValueError("gde3: every lower bound must be <= its upper bound")
        dim = lo.size
        init = None
        if x0 is not None:
            init = np.asarray(x0, dtype=float)
            if init.ndim == 1:
                init = init.reshape(1, -1)
            if init.ndim != 2 or init.shape[1] != dim:
                raise ValueError(f"gde3: x0 must be an (m, {dim}) array, got shape {init.shape}")
            if not np.all(np.isfinite(init)):
                raise ValueError("gde3: x0 must be finite")
            init = np.clip(init, lo, hi)
        per = _periodic_mask(problem, lo, hi)
        if per is not None:
            period = (hi - lo)[per]
            lop = lo[per]
        rng = np.random.default_rng(seed)
        rule = self._new_rule()
        is_eps = isinstance(rule, EpsilonRule)
        NP = self.population_size(dim)
        tracker = Tracker(term, callback)
        k_obj: int | None = None
        imag: NDArray[np.bool_] | None = None

        def evaluate(Xe: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
            nonlocal k_obj, imag
            n = Xe.shape[0]
            Fe, ev = problem.evaluate_objectives(Xe)
            Fe = _clean(Fe)
            if Fe.shape[0] != n:
                raise ValueError(f"gde3: {n} designs gave {Fe.shape[0]} objective rows")
            if not isinstance(ev, Evaluation) or ev.n != n:
                raise ValueError("gde3: evaluate_objectives must return (F, Evaluation of n rows)")
            if k_obj is None:
                k_obj, imag = Fe.shape[1], ev.imaginary
            elif Fe.shape[1] != k_obj or ev.imaginary.shape != imag.shape:
                raise ValueError("gde3: the number of objectives or constraints changed")
            tracker.nfev += n
            return Fe, ev.g, ev.f

        def neutral(Fn: NDArray, Gn: NDArray) -> Evaluation:
            f0 = np.where(np.isfinite(Fn).all(axis=1), 0.0, np.inf)
            return Evaluation(f0, Gn, imag)

        def progress() -> float:
            if term.max_evaluations is not None:
                p = tracker.nfev / term.max_evaluations
            elif term.max_generations is not None:
                p = tracker.gen / term.max_generations
            else:
                assert term.max_time is not None
                p = tracker.elapsed() / term.max_time
            return min(max(p, 0.0), 1.0)

        def truncate(n_keep: int, ev0: Evaluation) -> NDArray[np.int64]:
            n = ev0.n
            if n <= n_keep:
                return np.arange(n)
            order, grp = _rule_groups(rule.keys(ev0))
            g = grp[n_keep - 1]
            if grp[n_keep] != g:
                return np.sort(order[:n_keep])
            start = int(np.searchsorted(grp, g, side="left"))
            stop = int(np.searchsorted(grp, g, side="right"))
            members = order[start:stop]
            chosen = members[_select_group(F[members], n_keep - start, self.pruning)]
            return np.sort(np.concatenate([order[:start], chosen]))

        def front(ev0: Evaluation) -> NDArray[np.int64]:
            feas = ev0.feasible
            if feas.any():
                cand = np.flatnonzero(feas)
            else:  # the best tie group of the rows with finite objectives
                fin = np.flatnonzero(np.isfinite(F).all(axis=1))
                if not fin.size:
                    return rule.order(ev0)[:1]
                order, grp = _rule_groups(rule.keys(ev0.take(fin)))
                cand = np.sort(fin[order[grp == 0]])
            sel = cand[nondominated_rank(F[cand]) == 0]
            _, first = np.unique(X[sel], axis=0, return_index=True)
            sel = sel[np.sort(first)]
            return sel[np.lexsort(F[sel].T[::-1])]

        def record(ev0: Evaluation, n_before: int) -> None:
            rec: dict[str, float] = {
                "gen": tracker.gen,
                "nfev": tracker.nfev,
                "feasible_frac": float(ev0.feasible.mean()) if ev0.n else 0.0,
                "n_front": float(front(ev0).size),
                "pop_size": float(n_before),
            }
            if is_eps:
                rec["epsilon"] = float(rule.eps)  # type: ignore[attr-defined]
            tracker.history.append(rec)
            if callback is not None and callback(
                {**rec, "elapsed": tracker.elapsed(), "termination": term}
            ):
                tracker.message = "stopped by callback"

        # ---- initial population
        m0 = 0 if init is None else init.shape[0]
        n0 = max(NP, m0)
        if term.max_evaluations is not None:
            n0 = min(n0, term.max_evaluations)
        X = lo + rng.random((n0, dim)) * (hi - lo)
        if init is not None:
            X[: min(m0, n0)] = init[:n0]
        F, G, fp = evaluate(X)
        ev0 = neutral(F, G)
        rule.update(ev0, progress())
        NP = min(NP, n0)
        keep = truncate(NP, ev0)
        if keep.size < X.shape[0]:
            X, F, G, fp = X[keep], F[keep], G[keep], fp[keep]
            ev0 = neutral(F, G)
        record(ev0, n0)

        # ---- generations
        while not tracker.done():
            n = X.shape[0]
            if n < 4:
                tracker.message = f"population of {n} too small for DE/rand/1 (needs 4)"
                break
            # one uniform block: crossover (dim columns), r1, r2, r3, forced gene
            R = rng.random((n, dim + 4))
            idx = np.arange(n)
            r1 = (R[:, dim] * (n - 1)).astype(np.intp)
            r1 += r1 >= idx
            a, b = np.minimum(idx, r1), np.maximum(idx, r1)
            r2 = (R[:, dim + 1] * (n - 2)).astype(np.intp)
            r2 += r2 >= a
            r2 += r2 >= b
            s = np.sort(np.stack([idx, r1, r2], axis=1), axis=1)
            r3 = (R[:, dim + 2] * (n - 3)).astype(np.intp)
            r3 += r3 >= s[:, 0]
            r3 += r3 >= s[:, 1]
            r3 += r3 >= s[:, 2]
            D = X[r2] - X[r3]
            if per is not None:
                _wrap_diff(D, per, period)
            V = X[r1] + self.F * D
            cross = R[:, :dim] < self.CR
            cross[idx, (R[:, dim + 3] * dim).astype(np.intp)] = True
            U = np.where(cross, V, X)
            if per is not None:
                Up = U[:, per]
                Up -= lop
                np.mod(Up, period, out=Up)
                Up += lop
                U[:, per] = Up
            low = U < lo
            if low.any():
                rows, cols = np.nonzero(low)
                U[rows, cols] = 0.5 * (lo[cols] + X[rows, cols])
            high = U > hi
            if high.any():
                rows, cols = np.nonzero(high)
                U[rows, cols] = 0.5 * (hi[cols] + X[rows, cols])
            # ---- evaluate (the last generation only as many as the budget allows)
            left = tracker.budget_left()
            if left is not None and left < n:
                sel = np.sort(rng.permutation(n)[:left])
                U = U[sel]
            else:
                sel = idx
            Fu, Gu, fpu = evaluate(U)
            # ---- selection: constraints by the rule, then Pareto dominance
            eu0, ex0 = neutral(Fu, Gu), ev0.take(sel)
            wa = rule.better(eu0, ex0)
            wb = rule.better(ex0, eu0)
            tie = wa & wb
            Fx = F[sel]
            u_weak = (Fu <= Fx).all(axis=1)
            x_dom = (Fx <= Fu).all(axis=1) & (Fx < Fu).any(axis=1)
            replace = (wa & ~wb) | (tie & u_weak)
            both = tie & ~u_weak & ~x_dom
            rows = sel[replace]
            X[rows], F[rows], G[rows], fp[rows] = U[replace], Fu[replace], Gu[replace], fpu[replace]
            if both.any():
                X = np.concatenate([X, U[both]])
                F = np.concatenate([F, Fu[both]])
                G = np.concatenate([G, Gu[both]])
                fp = np.concatenate([fp, fpu[both]])
            ev0 = neutral(F, G)
            tracker.gen += 1
            rule.update(ev0, progress())
            n_before = X.shape[0]
            keep = truncate(NP, ev0)
            if keep.size < n_before:
                X, F, G, fp = X[keep], F[keep], G[keep], fp[keep]
                ev0 = neutral(F, G)
            record(ev0, n_before)

        assert imag is not None and k_obj is not None
        best = front(ev0)
        extra: dict[str, Any] = {
            "pop_size": int(NP),
            "n_objectives": int(k_obj),
            "n_constraints": int(imag.size),
            "pruning": self.pruning,
            "rule": rule.settings(),
            "progress": (
                "evaluations" if term.max_evaluations is not None
                else "generations" if term.max_generations is not None else "time"
            ),
            "periodic": None if per is None else [int(i) for i in np.flatnonzero(per)],
        }
        if is_eps:
            extra["epsilon"] = float(rule.eps)  # type: ignore[attr-defined]
        return MOResult(
            X=X[best].copy(),
            F=F[best].copy(),
            evaluation=Evaluation(fp[best], G[best], imag),
            population=X.copy(),
            population_F=F.copy(),
            population_evaluation=Evaluation(fp, G, imag),
            nfev=tracker.nfev,
            nit=tracker.gen,
            message=tracker.message,
            history=tracker.history,
            wall_time=tracker.elapsed(),
            extra=extra,
        )

