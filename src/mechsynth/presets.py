"""The seed papers' own algorithm settings, for the problems they were published with.

The algorithms never learn which problem they solve, so settings that the
papers tie to a problem (seed 000's Table 2 bit counts) are attached here, in
the layer that knows both.  Everything else the papers specify is already the
algorithms' default (seed 000 Table 3 for ``ga``; seed 002 section 5.1 for ``de``).
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BIPED_SOLVED_BUDGET",
    "BIPED_SOLVED_POLISH_SHARE",
    "KNEE4_LSHADE",
    "KNEE_LSHADE",
    "KNEE_SOLVED_BUDGET",
    "KNEE_SUITE_BUDGET",
    "PATH_LSHADE",
    "algorithm_defaults",
    "paper_settings",
    "problem_defaults",
]

#: lshade's budget and polish share on the biped with solved crank angles (17
#: variables): each evaluation samples a crank turn, and 50,000·D evaluations
#: (lshade's own default) would take about two minutes.  The polish evaluates small
#: batches (2,400 designs/s against 8,000 in the search): at 350,000 evaluations and
#: the default share 0.1 its 35,000 took 15 of a 59 s run, so its share is halved.
BIPED_SOLVED_BUDGET = 330_000
BIPED_SOLVED_POLISH_SHARE = 0.05


#: lshade on path and curve problems: as many independent runs as leave each 100
#: generations (at most 8 at the default budget), each run's best polished by least
#: squares on the residuals.  Measured (benchmarks/bench_reliability.py, README
#: "Reliability"): a four-bar's own curve with prescribed timing was recovered to
#: round-off in 6 of 6 seeds against 2 of 10 with one run; a Stephenson III's in
#: none of 3 against 1 of 10, but with a median of 1.3e-5 against 7.5e-4.
PATH_LSHADE: dict[str, Any] = {"restarts": "auto", "polish_runs": "auto"}

#: lshade on the knee (both formulations): a budget below lshade's default 50,000·D
#: shrinks the initial population towards budget / 1750, but not below 6·D, so a cut
#: budget buys generations rather than breadth.  At the default budget (and down to
#: 31,500·D) N_init stays 18·D and the run is unchanged, as it is at 300·D or fewer
#: (lshade's own cap, budget / 50, still applies).  Measured on the Watt I knee
#: (D = 19, RMS over seeds 0–3 or 0–9; README, "A cut budget on the knee"): at 200,000
#: evaluations 41.9 mm in 7 seeds of 10 and at most 51.5 mm, against 101–170 mm with
#: N_init = 18·D; at 100,000 51.5 mm in 3 of 6 against 175–180 mm in every seed; a
#: floor-free population of 50 at 100,000 lost feasibility in 3 seeds of 4.
KNEE_LSHADE: dict[str, Any] = {"init_generations": 1750, "pop_floor_rate": 6.0}

#: lshade's budget on the Watt I knee with its stroke ends solved (17 variables, the
#: default of ``mechsynth run knee``): eqs. 9-14 hold by construction, so the search
#: needs far fewer evaluations than lshade's 50,000·D.  Measured (README, "The
#: knee's stroke ends solved"; seeds 0-9, RMS, two runs side by side): 41.92 mm in
#: 10 of 10 at 300,000 (12.4 s a run), 9 of 10 at 200,000 and 5 of 10 at 100,000,
#: against 9 of 10 for the paper's 19 variables at their default 950,000 (16.7 s).
KNEE_SOLVED_BUDGET = 300_000

#: lshade's budget on the knee when its evaluation computes the knee suite (a suite
#: objective term such as ``gait``, or a suite constraint), unless the run sets one:
#: the suite traces each design's flexion from extension and costs about 11 plain
#: evaluations (0.47 ms a design at batch 50 against 0.04 ms).  Measured (README,
#: "Polode targets from the gait"; ``mechsynth run knee --targets gait``, seeds 1-6):
#: 30,000 evaluations reach a load-line RMS of 40.9-45.8 mm (median 42.9) in 8-18 s;
#: 100,000 and 300,000 no better.
KNEE_SUITE_BUDGET = 30_000

#: lshade on the knee's four-bar formulation (13 variables), which declares x0 its
#: configuration variable (``KneeProblem.strata``): its two basins lie at x0 ≈ 33 mm
#: (RMS 9.647 mm, held by r3 = r4) and at the bound x0 = 50 mm (9.536 mm, the best
#: known).  Six sectors of x0's range [-50, 50] put them in different sectors (the
#: top one is [33.3, 50]); with four both lie in [25, 50] and that sector's run
#: settles in either.  Measured (benchmarks/bench_reliability.py --problems knee4,
#: seeds 0-9 or 0-19, two runs side by side, 2026-12-18): 19 of 20 at 9.536 mm with
#: six sectors and 1,200,000 evaluations (median 14.7 s a run), against 8 of 10 with
#: four at lshade's default 650,000 (9.2 s); six at 650,000 gave 1 of 10, four at
#: 1,200,000 6 of 10, eight at 1,200,000 3 of 10 (a sector's run too short).
KNEE4_LSHADE: dict[str, Any] = {"sectors": 6, "max_evaluations": 1_200_000}


def paper_settings(problem: str, algorithm: str, dim: int | None = None) -> dict[str, Any]:
    """Default settings of ``algorithm`` for ``problem`` as the seed paper used them.

    Parameters
    ----------
    problem, algorithm : str
        Registry names.
    dim : int, optional
        The problem's number of variables; paper settings that depend on the
        design vector (bit counts) are only given when it matches.
    """
    if problem == "knee" and algorithm == "ga":
        from .problems.knee_data import TABLE2_BITS

        if dim is None or dim == len(TABLE2_BITS):
            return {"nbits": list(TABLE2_BITS)}
    return {}


def problem_defaults(problem: str, algorithm: str) -> dict[str, Any]:
    """Problem settings that ``mechsynth run PROBLEM`` uses with ``algorithm`` by default.

    The biped's crank angles are solved per point for mechsynth's own ``lshade``
    (``cranks="solved"``: 17 variables; see
    :mod:`mechsynth.problems.biped`), and left as design variables, the paper's
    37-variable problem, for the seed algorithms ``de`` and ``ga`` (their runs
    reproduce the paper's setting).  Likewise the knee's stroke ends (eqs. 9–14)
    are solved per design for ``lshade`` (``stroke_ends="solved"``: 17 variables;
    :mod:`mechsynth.problems.knee_ends`) and constraints on the paper's 19 for
    ``ga`` and ``de``.  Explicit settings override these (the knee's four-bar
    formulation needs ``stroke_ends="variables"``); a result records the settings
    it ran with.
    """
    if problem == "biped":
        return {"cranks": "solved" if algorithm == "lshade" else "variables"}
    if problem == "knee" and algorithm == "lshade":
        return {"stroke_ends": "solved"}
    return {}


def algorithm_defaults(problem: str, algorithm: str, dim: int | None = None,
                       suite: bool = False) -> dict[str, Any]:
    """Settings ``mechsynth run PROBLEM`` gives ``algorithm`` unless told otherwise.

    :func:`paper_settings`, plus mechsynth's own measured presets: ``lshade`` on the
    biped with solved crank angles (``dim`` 17) gets :data:`BIPED_SOLVED_BUDGET`
    evaluations and :data:`BIPED_SOLVED_POLISH_SHARE`; on path and curve
    problems :data:`PATH_LSHADE` (independent restarts, each run's best
    polished on the residuals); on the knee :data:`KNEE_LSHADE` (a cut budget
    shrinks the initial population) and, with its stroke ends solved (``dim`` 17),
    :data:`KNEE_SOLVED_BUDGET` evaluations, or in its four-bar formulation
    (``dim`` 13) :data:`KNEE4_LSHADE` (six sectors of x0, 1,200,000 evaluations);
    a knee whose evaluation computes the knee suite (``suite``: its
    ``suite_active``) gets :data:`KNEE_SUITE_BUDGET` evaluations instead.
    """
    out = paper_settings(problem, algorithm, dim)
    if problem in ("path", "curve") and algorithm == "lshade":
        out.update(PATH_LSHADE)
    if problem == "knee" and algorithm == "lshade":
        out.update(KNEE_LSHADE)
        if dim == 17:  # the Watt I knee with its stroke ends solved
            out["max_evaluations"] = KNEE_SOLVED_BUDGET
        elif dim == 13:  # the four-bar formulation
            out.update(KNEE4_LSHADE)
        if suite:
            out["max_evaluations"] = KNEE_SUITE_BUDGET
    if problem == "biped" and algorithm == "lshade" and dim == 17:
        out["max_evaluations"] = BIPED_SOLVED_BUDGET
        out["polish_share"] = BIPED_SOLVED_POLISH_SHARE
    return out
