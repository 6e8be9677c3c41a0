"""The knee designer's trade-offs as a Pareto set: ``mechsynth front knee --objectives A,B,C``.

A prosthetist does not want the knee whose instant centre passes Radcliffe's
polode best, nor the most stable one, but to see what each buys of the other.
:func:`trace_pareto` searches the knee problem (seed 000's constraints, and any
knee-suite constraints the settings add) for the designs that no other design
beats in every one of two or more objective terms
(:data:`~mechsynth.problems.knee_suite.OBJECTIVE_TERMS`: ``polode``,
``stability``, ``zone``, ``flexion``, ``clearance``, ``toe_clearance``,
``height``, ``gait``), with :class:`~mechsynth.algorithms.gde3.GDE3` under the same
comparison rule that decides feasibility in a single-objective run.

Anchors
-------
The knee's feasible set is thin where eqs. 9–14 (the flexions at points 1 and 6
and the inactive joints, equalities to 1e-4) are constraints: a multi-objective
search from random designs spends its whole budget without meeting them
(measured: 60,000 evaluations from random designs, and three 10,000-evaluation
single-term lshade runs, found no feasible design).  So on the six-bar the set
solves them per design unless told otherwise (``stroke_ends="solved"``, set by
``mechsynth front knee --objectives``; :mod:`~mechsynth.problems.knee_ends`), and
with ``anchors=True`` (default) the search starts from designs that meet every
constraint:

1. a *feasibility anchor*: one :class:`~mechsynth.algorithms.lshade.LShade` run
   of ``feasibility_evaluations`` (default :data:`DEFAULT_FEASIBILITY_EVALUATIONS`)
   on the problem's own objective (seed 000's polode, cheap to evaluate: no
   flexion sweep); measured on seeds 1–3 at 100,000 evaluations: feasible in
   all three, 2.3 s each;
2. one *term anchor* per objective term other than ``polode``: an lshade run
   with that term alone as the objective, the same constraints, its initial
   population holding the feasibility anchor, on an equal share
   ``anchor_share`` of ``max_evaluations``;
3. the *polode end*, where the problem declares variables that the polode does
   not read (``polode_free_variables``: the Watt I's r8 and r10 with its stroke
   ends solved): GDE3 over those alone, every other variable held at the
   feasibility anchor's value, on :data:`DEFAULT_END_SHARE` of the rest of the
   budget.  Its set is flat in the polode, so only the designs that no other
   beats by more than 1e-3 of the anchors' spread in every term (additive
   ε-dominance, Laumanns et al. 2002) go on as seeds; without that, near-copies
   with α in metres filled half the front (measured);
4. *ε-constraint levels* (Haimes et al. 1971; ``levels = "auto"``, the
   default: :data:`DEFAULT_LEVELS` on the six-bar wherever the polode, a term
   that a suite constraint can bound and the anchors are there; ``levels = N``
   for N, 0 for none): lshade runs of the polode under a bound on the first such term
   (``TERM_CONSTRAINTS``; stability: α ≥ level), the levels between the polode
   end's value and that term's anchor, denser near the polode end
   (:data:`LEVEL_SPACING`), each seeded with the previous level's design, the
   polode end and the anchor, ``level_evaluations`` each on top of
   ``max_evaluations``.  Without them the Watt I's set had no design between
   the polode end (41.92 mm) and 200 mm (README);
5. the multi-objective search (:class:`~mechsynth.algorithms.gde3.GDE3`, Deb's
   rule, so that a seeded feasible design is never replaced by an infeasible
   one) from a population holding every anchor, the polode end's designs and
   the levels', on the rest of the budget.

The set reported is the non-dominated designs among GDE3's last population and
every feasible seed: the population is truncated by crowding, which had dropped
seeds that nothing dominated (an ε level, measured).

The anchors' results are recorded (``anchors`` in ``pareto.json``, the polode
end in its ``algorithm_settings``); their designs compete like any other, so a
dominated anchor is not reported.  How wide a front this finds depends on the
linkage: on the four-bar knee (``formulation = "fourbar"``, inequality
constraints only) the search spreads over the whole trade-off; on the Watt I
with its stroke ends solved it spans the stability-gain trade-off, with a gap
between the polode end and the rest (README, "A knee a prosthetist would fit").

Files (in ``out_dir/pareto/``)
------------------------------
``P001.json`` …
    One re-evaluable ``result.json`` layout per design of the front (sorted by
    the first objective), with a ``pareto`` block (its objective terms, the
    values as a designer reads them, the ``evaluate`` command that reproduces
    it): ``mechsynth evaluate knee --design out/pareto/P001.json`` and
    ``mechsynth report out/pareto/P001.json`` work on it.
``pareto.json``, ``pareto.csv``, ``pareto.md``, ``pareto.png``
    The summary (settings, seed, version, anchors, every point), a table, a
    Markdown report and the picture: every pair of objectives as a scatter,
    the front's points coloured by the last objective, the anchors marked.

All files are written atomically, after the search; the output folder is
created and probed before it.
"""

from __future__ import annotations

import csv
import io
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import UserError

__all__ = [
    "DEFAULT_ANCHOR_SHARE",
    "DEFAULT_END_SHARE",
    "DEFAULT_FEASIBILITY_EVALUATIONS",
    "DEFAULT_LEVELS",
    "DEFAULT_LEVEL_EVALUATIONS",
    "DEFAULT_PARETO_EVALUATIONS",
    "PARETO_PROBLEMS",
    "ParetoPoint",
    "ParetoResult",
    "TermsView",
    "trace_pareto",
]

PARETO_PROBLEMS = ("knee",)
#: the whole budget of one ``front --objectives`` run (anchors and search).
DEFAULT_PARETO_EVALUATIONS = 120_000
#: share of the budget that goes to the single-term anchor runs.
DEFAULT_ANCHOR_SHARE = 0.3
#: budget of the feasibility anchor (the problem's own, cheap objective).
DEFAULT_FEASIBILITY_EVALUATIONS = 150_000
#: share of the search budget for the polode end (the variables the polode does not
#: read, around the feasibility anchor), where the problem declares such variables.
DEFAULT_END_SHARE = 0.25
#: the ε levels lie at ``start + (end − start)·u**LEVEL_SPACING``, u = i/(N + 1):
#: denser near the polode end, where the polode's RMS rises fastest with the bound
#: (measured on the Watt I, README: evenly spaced, 4 levels reached RMS 119-192 mm;
#: these, 60-181 mm).
LEVEL_SPACING = 2.0

#: ε levels of ``levels = "auto"`` (where levels can be traced).
DEFAULT_LEVELS = 4

#: budget of each ε-constraint level (``levels``), not counted in ``max_evaluations``.
DEFAULT_LEVEL_EVALUATIONS = 40_000
SCHEMA = "mechsynth-pareto/1"


class TermsView:
    """The view of a problem that a multi-objective algorithm sees: bounds and term arrays.

    Parameters
    ----------
    problem : KneeProblem
        Any problem with ``evaluate_terms(X, terms)``.
    terms : sequence of str
        The objective terms, in order (the columns of ``F``).
    """

    def __init__(self, problem: Any, terms: Sequence[str], lower: Any = None,
                 upper: Any = None) -> None:
        self.problem = problem
        self.terms = tuple(terms)
        #: the box searched: the problem's, or a part of it (``lower``/``upper`` given)
        self.lower = problem.lower if lower is None else lower
        self.upper = problem.upper if upper is None else upper
        self.periodic = getattr(problem, "periodic", None)

    def evaluate_objectives(self, X: Any) -> tuple[Any, Any]:
        """``(F, Evaluation)`` of a population (see ``KneeProblem.evaluate_terms``)."""
        return self.problem.evaluate_terms(X, self.terms)


@dataclass
class ParetoPoint:
    """One design of the front."""

    index: int
    design: dict[str, float]
    terms: dict[str, float]
    shown: dict[str, float]
    file: Path
    dominated_anchor: list[str] = field(default_factory=list)

    def evaluate_command(self) -> str:
        return f"mechsynth evaluate knee --design {self.file.as_posix()}"


@dataclass
class ParetoResult:
    """A traced Pareto set and what produced it."""

    problem: str
    objectives: list[str]
    seed: int
    points: list[ParetoPoint]
    out_dir: Path
    algorithm_settings: dict[str, Any]
    problem_settings: dict[str, Any]
    anchors: list[dict[str, Any]]
    evaluations: int
    generations: int
    wall_time: float
    feasible: bool
    message: str
    #: where the files went (``out_dir/pareto``, or a numbered sibling when that
    #: already holds a front: ``note`` says so)
    pareto_dir: Path = Path("out/pareto")
    note: str | None = None
    files: dict[str, Path] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        import mechsynth

        from .run import jsonable

        return jsonable({
            "schema": SCHEMA,
            "version": mechsynth.__version__,
            "problem": self.problem,
            "objectives": self.objectives,
            "seed": self.seed,
            "algorithm_settings": self.algorithm_settings,
            "problem_settings": self.problem_settings,
            "anchors": self.anchors,
            "evaluations": self.evaluations,
            "generations": self.generations,
            "wall_time": self.wall_time,
            "feasible": self.feasible,
            "message": self.message,
            "points": [{"index": p.index, "file": p.file.name, "terms": p.terms,
                        "shown": p.shown, "design": p.design} for p in self.points],
        })


def _check_objectives(objectives: Sequence[str] | str) -> list[str]:
    from .problems.knee_suite import OBJECTIVE_TERMS

    if isinstance(objectives, str):
        objectives = [o.strip() for o in objectives.split(",") if o.strip()]
    obj = list(objectives)
    bad = [o for o in obj if o not in OBJECTIVE_TERMS]
    if bad:
        raise UserError(f"--objectives: unknown term {bad[0]!r}; allowed: "
                        f"{', '.join(OBJECTIVE_TERMS)}")
    if len(obj) < 2:
        raise UserError(f"--objectives: a front needs at least two terms, got {obj!r} "
                        f"(allowed: {', '.join(OBJECTIVE_TERMS)})")
    if len(set(obj)) != len(obj):
        raise UserError(f"--objectives: a term is named twice in {obj!r}")
    return obj


def trace_pareto(
    objectives: Sequence[str] | str,
    *,
    problem: str = "knee",
    problem_settings: Mapping[str, Any] | None = None,
    seed: int = 1,
    max_evaluations: int | None = None,
    pop_size: int | None = None,
    anchors: bool = True,
    anchor_share: float = DEFAULT_ANCHOR_SHARE,
    feasibility_evaluations: int = DEFAULT_FEASIBILITY_EVALUATIONS,
    out_dir: str | os.PathLike[str] = "out",
    progress: Callable[[dict[str, Any]], None] | None = None,
    plot: bool = True,
    levels: int | str = "auto",
    level_evaluations: int = DEFAULT_LEVEL_EVALUATIONS,
) -> ParetoResult:
    """Search the knee for its Pareto set in ``objectives`` and write it.

    Parameters
    ----------
    objectives : sequence of str or str
        Two or more distinct terms of
        :data:`~mechsynth.problems.knee_suite.OBJECTIVE_TERMS` (or one
        comma-separated string), each minimised in its own unit.
    problem : str
        Only ``"knee"``.
    problem_settings : mapping, optional
        :class:`~mechsynth.problems.knee.KneeProblem` settings (bounds, suite,
        suite constraints; not ``objective``, which the front replaces).  With
        ``toe_clearance`` or ``gait`` among the objectives and no ``suite.gait``, the
        normative ``"schwartz2008"`` trajectory is used (and recorded).
    seed : int
        Root of every random stream (anchors and search): the same seed and
        settings give the same files.
    max_evaluations : int, optional
        The budget of the term anchors and the search, whose evaluations
        compute every term (:data:`DEFAULT_PARETO_EVALUATIONS`).
    pop_size : int, optional
        The multi-objective population (GDE3's default otherwise).
    anchors : bool
        Start from one single-objective run per term (see the module docstring).
    anchor_share : float
        Share of ``max_evaluations`` for the term anchors (0 < share < 1).
    feasibility_evaluations : int
        Budget of the feasibility anchor (evaluations of the problem's own
        objective, not counted in ``max_evaluations``).
    out_dir : path
        Files go to ``out_dir/pareto/``.
    progress : callable, optional
        Called with event dicts: ``{"event": "anchor", "term", "index", "of"}``,
        ``{"event": "gen", **algorithm progress}``, ``{"event": "search"}``.
    plot : bool
        Write ``pareto.png``.
    levels : int or "auto"
        ε-constraint levels (Haimes et al. 1971) between the polode end and the
        anchor of the first other term that a suite constraint can bound
        (``TERM_CONSTRAINTS``: stability → ``alpha_min_mm``, …): one lshade run
        each on the polode under that term's bound, seeded with the previous
        level's design, the polode end and the term's anchor; their designs seed
        the search.  ``"auto"`` (default): :data:`DEFAULT_LEVELS` on the six-bar
        where the objectives hold the polode and such a term and ``anchors`` is
        on, else none (the four-bar knee's search spans its set without them,
        README); 0 for none; a number needs ``anchors``.
    level_evaluations : int
        Budget of each level (not counted in ``max_evaluations``).

    Returns
    -------
    ParetoResult

    Raises
    ------
    UserError
        On bad input (problem, terms, settings, budget, an unwritable folder).
    """
    import numpy as np

    from .algorithms.base import Termination
    from .algorithms.gde3 import GDE3, nondominated_rank
    from .algorithms.lshade import LShade
    from .outputs import prepare_output_dir
    from .presets import KNEE_LSHADE
    from .problems import get_problem
    from .problems.knee_suite import GAIT_TERMS
    from .run import jsonable

    if problem not in PARETO_PROBLEMS:
        raise UserError(f"a Pareto front over objective terms can be traced for problem(s) "
                        f"{', '.join(PARETO_PROBLEMS)} only, not {problem!r}")
    obj = _check_objectives(objectives)
    level_term, levels = _level_term(
        obj, levels, anchors, level_evaluations,
        fourbar=(problem_settings or {}).get("formulation") == "fourbar")
    budget = DEFAULT_PARETO_EVALUATIONS if max_evaluations is None else max_evaluations
    if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 1:
        raise UserError(f"--max-evals: need a positive integer, got {max_evaluations!r}")
    if not (isinstance(anchor_share, int | float) and 0.0 < anchor_share < 1.0):
        raise UserError(f"anchor share must lie strictly between 0 and 1, got {anchor_share!r}")
    psettings = dict(problem_settings or {})
    if "objective" in psettings:
        raise UserError("problem setting 'objective' is set by the front (--objectives)")
    if any(t in obj for t in GAIT_TERMS):
        suite = dict(psettings.get("suite") or {})
        suite.setdefault("gait", "schwartz2008")
        psettings["suite"] = suite
    try:
        prob = get_problem(problem, **psettings)
    except (TypeError, ValueError) as e:
        raise UserError(f"problem '{problem}': {e}") from None
    out = prepare_output_dir(Path(out_dir) / "pareto", marker="pareto.json")
    emit = progress or (lambda e: None)
    t0 = time.perf_counter()
    root = np.random.SeedSequence(seed)
    ss_anchor, ss_search = root.spawn(2)
    view = TermsView(prob, obj)

    anchor_rows: list[dict[str, Any]] = []
    x0 = None
    used = 0
    cheap = 0
    if anchors:
        if isinstance(feasibility_evaluations, bool) or not isinstance(
                feasibility_evaluations, int | np.integer) or feasibility_evaluations < 1_000:
            raise UserError("feasibility anchor: need at least 1000 evaluations, got "
                            f"{feasibility_evaluations!r}")
        terms = [t for t in obj if t != "polode"]
        each = int(budget * anchor_share) // max(len(terms), 1)
        if terms and each < 2_000:
            raise UserError(f"--max-evals {budget}: the term anchors would get {each} "
                            "evaluations each (at least 2000); raise --max-evals or use "
                            "--no-anchors")
        streams = ss_anchor.spawn(len(terms) + 1)
        emit({"event": "anchor", "term": "feasibility (the problem's own objective)",
              "index": 0, "of": len(terms) + 1})
        alg = LShade(max_evaluations=int(feasibility_evaluations), **KNEE_LSHADE)
        res0 = alg.minimize(prob, seed=streams[0], callback=lambda info: emit(
            {"event": "gen", **info}) and None)
        cheap = int(res0.nfev)
        rows = [("feasibility", res0, alg, cheap)]
        xs = [res0.x]
        for i, term in enumerate(terms):
            emit({"event": "anchor", "term": term, "index": i + 1, "of": len(terms) + 1})
            sprob = get_problem(problem, **{**psettings, "objective": term})
            alg = LShade(max_evaluations=each)
            res = alg.minimize(sprob, seed=streams[i + 1], x0=res0.x[None, :],
                               callback=lambda info: emit({"event": "gen", **info}) and None)
            xs.append(res.x)
            used += int(res.nfev)
            rows.append((term, res, alg, int(res.nfev)))
        X_a = np.array(xs)
        F_a, ev_a = view.evaluate_objectives(X_a)
        used += X_a.shape[0]
        for (term, res, alg, nfev), f, feas in zip(rows, F_a, ev_a.feasible, strict=True):
            anchor_rows.append({
                "term": term, "evaluations": nfev, "feasible": bool(feas),
                "terms": dict(zip(obj, (float(v) for v in f), strict=True)),
                "design": prob.design_dict(res.x), "message": res.message,
                "algorithm_settings": alg.settings(),
            })
        x0 = X_a
    settings: dict[str, Any] = {"rule": "deb"}
    if pop_size is not None:
        settings["pop_size"] = int(pop_size)
    try:
        mo = GDE3(**settings)
    except (TypeError, ValueError) as e:
        raise UserError(f"gde3: {e}") from None
    left = budget - used
    if left < 1:
        raise UserError(f"--max-evals {budget}: nothing left for the search after the anchors")
    # The polode end: the terms' trade-off at the feasibility anchor's polode, searched
    # over the variables the polode does not read (the Watt I's r8, r10 with its stroke
    # ends solved), every other variable held at the anchor's value.
    free = [prob.variables.index(v) for v in getattr(prob, "polode_free_variables", ())]
    end_info: dict[str, Any] | None = None
    if anchors and free and "polode" in obj and anchor_rows[0]["feasible"]:
        n_end = int(left * DEFAULT_END_SHARE)
        lo = np.array(X_a[0], dtype=float)
        hi = lo.copy()
        lo[free] = prob.lower[free]
        hi[free] = prob.upper[free]
        emit({"event": "polode_end", "variables": [prob.variables[i] for i in free]})
        res_end = mo.minimize(TermsView(prob, obj, lo, hi), Termination(max_evaluations=n_end),
                              seed=root.spawn(1)[0], x0=X_a[:1],
                              callback=lambda info: emit({"event": "gen", **info}) and None)
        used += int(res_end.nfev)
        left -= int(res_end.nfev)
        # its set is flat (the polode fixed): keep the designs no other beats by more
        # than 1e-3 of the anchors' spread in every term, so that copies differing in a
        # fourth digit do not crowd the front out of the search
        fin = np.isfinite(F_a).all(axis=1)
        spread = np.ptp(F_a[fin], axis=0) if fin.sum() > 1 else np.ones(len(obj))
        keep = _eps_nondominated(res_end.F, 1e-3 * np.where(spread > 0, spread, 1.0))
        x0 = np.vstack([X_a, res_end.X[keep]])
        end_info = {"variables": [prob.variables[i] for i in free],
                    "evaluations": int(res_end.nfev), "designs": int(res_end.X.shape[0]),
                    "kept": int(keep.sum())}
    level_rows: list[dict[str, Any]] = []
    if level_term is not None:
        x0, level_rows = _levels(prob, problem, psettings, obj, level_term, int(levels),
                                 int(level_evaluations), x0, F_a, anchor_rows, view, root,
                                 emit)
        used += sum(r["evaluations"] for r in level_rows)
    emit({"event": "search"})
    res = mo.minimize(view, Termination(max_evaluations=left), seed=ss_search,
                      callback=lambda info: emit({"event": "gen", **info}) and None, x0=x0)
    X, F = res.X, res.F
    if x0 is not None:
        # the search's population is truncated by crowding, which can drop a seed that
        # nothing dominates (an ε level, measured): the set is the non-dominated designs
        # among the final population and every feasible seed
        Fs, evs = view.evaluate_objectives(x0)  # designs already counted when found
        ok = evs.feasible & np.isfinite(Fs).all(axis=1)
        if ok.any() and res.evaluation.feasible.all():
            XA = np.vstack([X, x0[ok]])
            FA = np.vstack([F, Fs[ok]])
            first = nondominated_rank(FA) == 0
            X, F = XA[first], FA[first]
    feasible = bool(res.evaluation.feasible.all()) and X.shape[0] > 0
    order = np.lexsort(tuple(F[:, k] for k in reversed(range(len(obj)))))
    X, F = X[order], F[order]
    # drop exact duplicates (the same design twice in the archive)
    keep = np.ones(X.shape[0], dtype=bool)
    _, first = np.unique(X, axis=0, return_index=True)
    keep[:] = False
    keep[np.sort(first)] = True
    X, F = X[keep], F[keep]

    pdir = out.path
    points = []
    for i, (x, f) in enumerate(zip(X, F, strict=True)):
        terms = dict(zip(obj, (float(v) for v in f), strict=True))
        shown = {t: prob.term_value(t, v) for t, v in terms.items()}
        points.append(ParetoPoint(i + 1, prob.design_dict(x), terms, shown,
                                  pdir / f"P{i + 1:03d}.json"))
    for a in anchor_rows:
        a["shown"] = {t: prob.term_value(t, v) for t, v in a["terms"].items()}
    result = ParetoResult(
        problem=problem, objectives=obj, seed=int(seed), points=points, out_dir=Path(out_dir),
        algorithm_settings={"search": mo.settings(), "anchors": bool(anchors),
                            "anchor_share": float(anchor_share) if anchors else 0.0,
                            "feasibility_evaluations": cheap,
                            "max_evaluations": int(budget),
                            **({"polode_end": end_info} if end_info is not None else {}),
                            **({"levels": level_rows} if level_rows else {})},
        problem_settings=jsonable(prob.settings()), anchors=anchor_rows,
        evaluations=cheap + used + int(res.nfev), generations=int(res.nit),
        wall_time=time.perf_counter() - t0, feasible=feasible, message=res.message,
        pareto_dir=pdir, note=out.note,
    )
    _write(result, prob, X, mo, ss_search, res, pdir, plot)
    return result


def _level_term(obj: Sequence[str], levels: Any, anchors: bool,
                level_evaluations: Any, fourbar: bool = False) -> tuple[str | None, int]:
    """The term the ε levels bound (the first objective a suite constraint bounds) and
    how many levels, or (None, 0) without levels; a clear error where levels that were
    asked for cannot be traced (``"auto"`` traces them only on the six-bar, and only
    where they can be)."""
    from .problems.knee_suite import TERM_CONSTRAINTS

    if levels == "auto":
        can = (anchors and not fourbar and "polode" in obj
               and any(t in TERM_CONSTRAINTS for t in obj))
        levels = DEFAULT_LEVELS if can else 0
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 0:
        raise UserError(f"--levels: need an integer >= 0 or 'auto', got {levels!r}")
    if levels == 0:
        return None, 0
    if isinstance(level_evaluations, bool) or not isinstance(level_evaluations, int) or (
            level_evaluations < 1_000):
        raise UserError(f"level evaluations: need an integer >= 1000, got {level_evaluations!r}")
    if not anchors:
        raise UserError("--levels needs the anchors (they give its ends); drop --no-anchors")
    if "polode" not in obj:
        raise UserError("--levels bounds a term while minimising the polode: name polode "
                        "among --objectives")
    bounded = [t for t in obj if t in TERM_CONSTRAINTS]
    if not bounded:
        raise UserError(f"--levels: no term of {', '.join(obj)} can be bounded by a suite "
                        f"constraint (those that can: {', '.join(TERM_CONSTRAINTS)})")
    return bounded[0], levels


def _levels(prob: Any, problem: str, psettings: Mapping[str, Any], obj: Sequence[str],
            term: str, n: int, budget: int, x0: Any, F_a: Any,
            anchor_rows: list[dict[str, Any]], view: TermsView, root: Any,
            emit: Callable[[dict[str, Any]], None]) -> tuple[Any, list[dict[str, Any]]]:
    """The ε-constraint levels of :func:`trace_pareto` (``levels``): their designs join
    the search's seeds ``x0``; one record per level."""
    import numpy as np

    from .algorithms.lshade import LShade
    from .presets import KNEE_LSHADE
    from .problems import get_problem
    from .problems.knee_suite import TERM_CONSTRAINTS

    k = list(obj).index(term)
    p = list(obj).index("polode")
    F0, ev0 = view.evaluate_objectives(x0)
    # the polode end: the seeds at the least polode; the level starts at their best term
    best = F0[ev0.feasible, p].min() if ev0.feasible.any() else math.inf
    at_end = ev0.feasible & (F0[:, p] <= best * (1.0 + 1e-9))
    vals = np.array([prob.term_value(term, v) for v in F0[at_end, k]])
    fin = np.isfinite(vals)
    start = float(vals[fin].max()) if fin.any() else math.nan
    end = float(prob.term_value(term, F_a[1 + [t for t in obj if t != "polode"].index(term), k]))
    rows: list[dict[str, Any]] = []
    if not (math.isfinite(start) and math.isfinite(end) and end > start):
        return x0, rows
    key = TERM_CONSTRAINTS[term]
    cons = dict(psettings.get("suite_constraints") or {})
    seeds = np.array(x0)
    prev = None
    streams = root.spawn(n)
    for i in range(n):
        level = start + (end - start) * ((i + 1) / (n + 1)) ** LEVEL_SPACING
        emit({"event": "level", "term": term, "key": key, "level": level, "index": i, "of": n})
        lp = get_problem(problem, **{**psettings, "suite_constraints": {**cons, key: level}})
        init = seeds if prev is None else np.vstack([prev[None, :], seeds])
        alg = LShade(max_evaluations=budget, **KNEE_LSHADE)
        res = alg.minimize(lp, seed=streams[i], x0=init,
                           callback=lambda info: emit({"event": "gen", **info}) and None)
        if res.feasible:
            prev = res.x
            x0 = np.vstack([x0, res.x[None, :]])
        F, _ = view.evaluate_objectives(res.x[None, :])
        rows.append({"term": term, "constraint": key, "level": float(level),
                     "evaluations": int(res.nfev), "feasible": bool(res.feasible),
                     "terms": dict(zip(obj, (float(v) for v in F[0]), strict=True)),
                     "design": prob.design_dict(res.x), "message": res.message})
    return x0, rows


def _eps_nondominated(F: Any, eps: Any) -> Any:
    """Mask of the rows of ``F`` (minimised) kept by additive ε-dominance (Laumanns et
    al. 2002): in order of the summed terms scaled by ``eps``, a row is kept unless a
    kept one is within ``eps`` of it or better in every term.  Non-finite rows are dropped."""
    import numpy as np

    F = np.asarray(F, dtype=float)
    ok = np.isfinite(F).all(axis=1)
    keep = np.zeros(F.shape[0], dtype=bool)
    kept: list[int] = []
    for i in sorted(np.flatnonzero(ok), key=lambda i: float(np.sum(F[i] / eps))):
        if not any(np.all(F[j] - eps <= F[i]) for j in kept):
            kept.append(int(i))
            keep[i] = True
    return keep


# ------------------------------------------------------------------- outputs
def _atomic(path: Path, data: bytes) -> None:
    from .front import _atomic_bytes

    _atomic_bytes(path, data)


def _write(result: ParetoResult, prob: Any, X: Any, mo: Any, ss: Any, res: Any, pdir: Path,
           plot: bool) -> None:
    import json

    import numpy as np

    from .algorithms.base import OptimizeResult
    from .run import jsonable, result_from

    pdir.mkdir(parents=True, exist_ok=True)
    for p, x in zip(result.points, X, strict=True):
        ev = prob.evaluate(x[None, :])
        one = OptimizeResult(x=np.asarray(x, dtype=float), f=float(ev.f[0]),
                             feasible=bool(ev.feasible[0]), evaluation=ev,
                             population=x[None, :], population_evaluation=ev,
                             nfev=int(res.nfev), nit=int(res.nit),
                             message=f"point {p.index} of the Pareto set in "
                                     f"{', '.join(result.objectives)}",
                             history=[], wall_time=float(res.wall_time), extra={})
        data = result_from(prob, mo, ss, one).to_dict()
        data["pareto"] = jsonable({
            "schema": SCHEMA, "index": p.index, "of": len(result.points),
            "objectives": result.objectives, "terms": p.terms, "shown": p.shown,
            "evaluate_command": p.evaluate_command(),
        })
        _atomic(p.file, json.dumps(data, indent=1).encode())
    files = {"json": pdir / "pareto.json", "csv": pdir / "pareto.csv",
             "md": pdir / "pareto.md"}
    _atomic(files["csv"], _csv(result, prob).encode())
    _atomic(files["md"], _markdown(result, prob).encode())
    if plot:
        files["png"] = pdir / "pareto.png"
        plot_pareto(result, prob, files["png"])
    result.files = files
    _atomic(files["json"], json.dumps(result.to_dict(), indent=1).encode())


def _labels(prob: Any, terms: Sequence[str]) -> list[str]:
    return [f"{prob.term_label(t)} [{prob.term_unit(t)}]" for t in terms]


def _csv(result: ParetoResult, prob: Any) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    names = list(result.points[0].design) if result.points else []
    w.writerow(["point", *_labels(prob, result.objectives),
                *(f"term {t}" for t in result.objectives), *names, "file"])
    for p in result.points:
        w.writerow([p.index, *(_num(p.shown[t]) for t in result.objectives),
                    *(repr(p.terms[t]) for t in result.objectives),
                    *(repr(p.design[n]) for n in names), p.file.name])
    return out.getvalue()


def _num(v: float) -> str:
    return f"{v:.6g}" if math.isfinite(v) else ""


def _markdown(result: ParetoResult, prob: Any) -> str:
    out = io.StringIO()
    w = out.write
    obj = result.objectives
    a = result.algorithm_settings
    w(f"# {result.problem}: Pareto set in {', '.join(obj)}\n\n")
    how = (f"anchors: a feasibility run of {a['feasibility_evaluations']} evaluations of "
           f"the problem's own objective, one lshade run per other term on "
           f"{a['anchor_share']:.0%} of the rest, then " if a["anchors"] else "")
    senses = ", ".join(f"{prob.term_label(t)} ({prob.term_sense(t)} is better)" for t in obj)
    w(f"{len(result.points)} design(s) that no other design found beats in every objective "
      f"({senses}), under the problem's constraints; seed {result.seed}, "
      f"{result.evaluations} evaluations ({how}{a['search'].get('algorithm', 'gde3')}), "
      f"{result.wall_time:.1f} s, mechsynth {result.to_dict()['version']}.\n\n")
    if not result.feasible:
        w("**No feasible design was found**: the rows below are the least-violating "
          "designs, not a front.\n\n")
    w("| point | " + " | ".join(_labels(prob, obj)) + " | file |\n")
    w("|---:|" + "---:|" * len(obj) + "---|\n")
    for p in result.points:
        w(f"| {p.index} | " + " | ".join(_num(p.shown[t]) for t in obj)
          + f" | {p.file.name} |\n")
    if result.anchors:
        w("\nAnchors (each term optimised alone, the same constraints):\n\n")
        w("| anchor | feasible | " + " | ".join(_labels(prob, obj)) + " |\n")
        w("|---|---|" + "---:|" * len(obj) + "\n")
        for an in result.anchors:
            w(f"| {an['term']} | {'yes' if an['feasible'] else 'NO'} | "
              + " | ".join(_num(an["shown"][t]) for t in obj) + " |\n")
    w("\nRe-evaluate a point (its file carries the problem settings):\n\n")
    for p in result.points[:3]:
        w(f"    {p.evaluate_command()}\n")
    return out.getvalue()


def _limits(V: Any, A: Any) -> Any:
    """Axis limits per objective: the 5–95 % range of the front, widened to show the
    anchors unless one lies more than that range again beyond it (a design that
    optimises one term alone can be metres off in another)."""
    import numpy as np

    k = V.shape[1] if V.size else A.shape[1]
    out = np.zeros((k, 2))
    for c in range(k):
        v = V[:, c][np.isfinite(V[:, c])] if V.size else np.zeros(0)
        a = A[:, c][np.isfinite(A[:, c])] if A.size else np.zeros(0)
        if v.size:
            lo, hi = np.quantile(v, [0.05, 0.95]) if v.size >= 20 else (v.min(), v.max())
        elif a.size:
            lo, hi = a.min(), a.max()
        else:
            lo, hi = 0.0, 1.0
        span = max(hi - lo, 1e-9 * max(abs(lo), abs(hi), 1.0))
        both = np.concatenate([v, a])
        lo2 = max(both.min(), lo - span) if both.size else lo
        hi2 = min(both.max(), hi + span) if both.size else hi
        pad = 0.06 * max(hi2 - lo2, span)
        out[c] = lo2 - pad, hi2 + pad
    return out


def plot_pareto(result: ParetoResult, prob: Any, path: str | os.PathLike[str]) -> None:
    """Every pair of objectives as a scatter (as a designer reads them), anchors marked.

    With two objectives one panel; with k > 2 the k(k−1)/2 pairs, the points
    coloured by the last objective so that a third dimension stays visible.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    obj = result.objectives
    k = len(obj)
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    n = len(pairs)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols + (1.0 if k > 2 else 0),
                                                  3.8 * rows), dpi=110, squeeze=False)
    V = np.array([[p.shown[t] for t in obj] for p in result.points], dtype=float).reshape(-1, k)
    A = np.array([[a["shown"][t] for t in obj] for a in result.anchors],
                 dtype=float).reshape(-1, k)
    labels = _labels(prob, obj)
    lims = _limits(V, A)
    off = 0
    if V.size:
        inside = np.all((V >= lims[:, 0]) & (V <= lims[:, 1]), axis=1)
        off = int((~inside).sum())
        V = np.clip(V, lims[:, 0], lims[:, 1])
    if A.size:
        A = np.clip(A, lims[:, 0], lims[:, 1])
    try:
        sc = None
        for ax, (i, j) in zip(axes.flat, pairs, strict=False):
            ax.set_xlim(*lims[i])
            ax.set_ylim(*lims[j])
            if V.size:
                if k > 2:
                    sc = ax.scatter(V[:, i], V[:, j], c=V[:, -1], cmap="viridis", s=22,
                                    edgecolors="0.2", linewidths=0.4, zorder=3)
                else:
                    o = np.argsort(V[:, i])
                    ax.plot(V[o, i], V[o, j], "-o", color="tab:blue", ms=4, lw=0.8,
                            label="Pareto set", zorder=3)
            if A.size:
                ax.scatter(A[:, i], A[:, j], marker="*", s=110, color="tab:red",
                           edgecolors="k", linewidths=0.5, zorder=4, label="anchors")
                for an, (u, v) in zip(result.anchors, A[:, [i, j]], strict=True):
                    ax.annotate(f"{an['term']} anchor", (u, v), textcoords="offset points",
                                xytext=(5, 5), fontsize=7, color="tab:red")
            ax.set_xlabel(labels[i], fontsize=8)
            ax.set_ylabel(labels[j], fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if not V.size:
                ax.text(0.5, 0.5, "no design", transform=ax.transAxes, ha="center")
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        axes.flat[0].legend(fontsize=7, loc="best")
        if sc is not None:
            cb = fig.colorbar(sc, ax=list(axes.flat)[:n], shrink=0.9)
            cb.set_label(labels[-1], fontsize=8)
        senses = ", ".join(f"{prob.term_label(t)}: {prob.term_sense(t)}" for t in obj)
        clip = (f"; {off} design(s) beyond the axes drawn at their edge" if off else "")
        fig.suptitle(f"{result.problem}: {len(result.points)} Pareto designs "
                     f"(seed {result.seed}); better is {senses}{clip}", fontsize=9)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", bbox_inches="tight")
        _atomic(Path(path), buf.getvalue())
    finally:
        plt.close(fig)
