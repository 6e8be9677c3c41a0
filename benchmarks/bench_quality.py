"""Quality goals of the default optimiser on the knee and biped problems (issue 5).

Run by hand (it takes minutes: run it alone on the machine, the wall times are part
of the goals)::

    python benchmarks/bench_quality.py                       # every goal, 10 seeds
    python benchmarks/bench_quality.py --seeds 3 --only knee fourbar
    python benchmarks/bench_quality.py --quick               # 2 seeds, budgets / 5: a smoke run
    python benchmarks/bench_quality.py --no-periodic         # see below

Every run is what ``mechsynth run knee`` / ``mechsynth run biped`` does: the
problem with the settings that command uses (:func:`mechsynth.presets.problem_defaults`:
the biped's crank angles solved per point), ``lshade`` with the settings that
command uses (:func:`mechsynth.presets.algorithm_defaults`; a goal may fix the
budget), through :func:`mechsynth.run.run`, seeds 0 … n−1.  The best design is
re-evaluated with the problem's own ``evaluate``: "feasible" means every
constraint met there; a biped design with solved crank angles is also
re-evaluated as the paper's 37-variable vector by the paper's problem
(``BipedProblem()``), and that verdict is the one counted.

Goals (feasible runs only count):

``biped``
    J ≤ 1e-5 m² for the best seed and median J ≤ 3e-5, each run within 60 s.
``biped-10k``
    At the paper's budget (10,000 evaluations, seed 002: NP = 20, G = 500):
    median J ≤ 1e-4.  With solved crank angles an evaluation samples a crank
    turn (72 angles and refinements) where the paper's evaluates 20 positions:
    the wall time is printed beside it.

``biped-variables`` and ``biped-variables-10k`` (not run by default) are the
same two goals on the paper's 37-variable form (``cranks="variables"``).
``knee``
    Table 2's bounds, default constraint readings: RMS ICR distance
    ``sqrt(f/6) ≤ 51.5`` mm in at least 9 of the seeds (9 of 10), each run within 30 s.
``fourbar``
    The lower four-bar alone (``KneeProblem(formulation="fourbar")``: Grashof,
    assembly at the points, ordered stroke): RMS ≤ 9.5 mm, counted per seed.

The knee and biped problems declare their angles periodic
(``Problem.periodic_angles``); ``--no-periodic`` runs them without that
declaration (a subclass with ``periodic_angles = False``, everything else the
same), to show what the wrapping of the angles is worth.  The output says which
was used.  Wall times depend on the load of the machine: the load average is
printed with them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mechsynth.algorithms import get_algorithm
from mechsynth.presets import algorithm_defaults, problem_defaults
from mechsynth.problems import get_problem
from mechsynth.problems.base import Problem
from mechsynth.run import run


@dataclass(frozen=True)
class Goal:
    """One quality goal: problem, budget override, figure, and the pass test."""

    name: str
    problem: str
    problem_settings: dict[str, Any]
    algorithm_settings: dict[str, Any]
    figure: str  # "J" (objective) or "RMS" (sqrt(f/6), mm)
    time_limit: float | None
    text: str
    verdict: Callable[[np.ndarray], bool]


_BIPED = problem_defaults("biped", "lshade")
_BIPED_37 = {"cranks": "variables"}


def _biped_best(v: np.ndarray) -> bool:
    return bool(np.min(v) <= 1e-5 and np.median(v) <= 3e-5)


def _biped_10k(v: np.ndarray) -> bool:
    return bool(np.median(v) <= 1e-4)


GOALS: dict[str, Goal] = {
    "biped": Goal(
        "biped", "biped", _BIPED, {}, "J", 60.0,
        "best J <= 1e-5, median J <= 3e-5, each run <= 60 s", _biped_best,
    ),
    "biped-10k": Goal(
        "biped-10k", "biped", _BIPED, {"max_evaluations": 10_000}, "J", None,
        "median J <= 1e-4 at 10,000 evaluations", _biped_10k,
    ),
    "knee": Goal(
        "knee", "knee", problem_defaults("knee", "lshade"), {}, "RMS", 30.0,
        "RMS <= 51.5 mm in >= 90 % of the seeds, each run <= 30 s",
        lambda v: bool(np.count_nonzero(v <= 51.5) >= math.ceil(0.9 * v.size)),
    ),
    "fourbar": Goal(
        "fourbar", "knee", {"formulation": "fourbar"}, {}, "RMS", None,
        "RMS <= 9.5 mm (lower four-bar alone, Grashof, ordered stroke)",
        lambda v: bool(np.all(v <= 9.5)),
    ),
}
#: goals on the paper's 37-variable biped, run only when named with --only
EXTRA_GOALS: dict[str, Goal] = {
    "biped-variables": Goal(
        "biped-variables", "biped", _BIPED_37, {}, "J", 60.0,
        "as 'biped', crank angles as variables (37)", _biped_best,
    ),
    "biped-variables-10k": Goal(
        "biped-variables-10k", "biped", _BIPED_37, {"max_evaluations": 10_000}, "J", None,
        "as 'biped-10k', crank angles as variables (37)", _biped_10k,
    ),
}
#: per-seed thresholds counted in the summary line
THRESHOLDS = {"biped": 3e-5, "biped-10k": 1e-4, "knee": 51.5, "fourbar": 9.5,
              "biped-variables": 3e-5, "biped-variables-10k": 1e-4}


def without_periodic(problem: Problem) -> Problem:
    """The same problem, its angles not declared periodic (``periodic`` is None)."""
    cls = type(problem)
    plain = type(cls.__name__, (cls,), {"periodic_angles": False})
    out = plain(**problem.settings())
    assert out.periodic is None
    return out


def run_goal(goal: Goal, seeds: int, quick: bool, no_periodic: bool) -> dict[str, Any]:
    problem = get_problem(goal.problem, **goal.problem_settings)
    if no_periodic:
        problem = without_periodic(problem)
    asettings = {**algorithm_defaults(goal.problem, "lshade", problem.dim),
                 **goal.algorithm_settings}
    algorithm = get_algorithm("lshade", **asettings)
    if quick and "max_evaluations" not in asettings:
        budget = algorithm.settings()["max_evaluations"]
        if budget is None:
            from mechsynth.algorithms.lshade import DEFAULT_EVALS_PER_VARIABLE

            budget = DEFAULT_EVALS_PER_VARIABLE * problem.dim
        asettings["max_evaluations"] = max(budget // 5, 10_000)
        algorithm = get_algorithm("lshade", **asettings)
    periodic = getattr(problem, "periodic", None)
    if periodic is not None:
        pdesc = f"{int(np.count_nonzero(periodic))} angles (declared by the problem)"
    else:
        pdesc = "none" + (" (--no-periodic)" if no_periodic else "")
    print(f"\n== {goal.name}: {goal.text}")
    print(
        f"   problem {goal.problem} {goal.problem_settings or ''} (D = {problem.dim}), "
        f"periodic: {pdesc}; lshade {asettings or 'defaults'}"
    )
    rows = []
    for seed in range(seeds):
        load = os.getloadavg()[0]
        t0 = time.perf_counter()
        res = run(problem, algorithm, seed)
        wall = time.perf_counter() - t0
        x = problem.design_vector(res.design)
        ev = problem.evaluate(x[None, :])
        feasible = bool(ev.feasible[0])
        f = float(ev.f[0])
        if getattr(problem, "cranks", "variables") == "solved":
            # the verdict of the paper's problem on the 37-vector (the same numbers)
            paper = get_problem(goal.problem, **{**problem.settings(), "cranks": "variables"})
            ev37 = paper.evaluate(problem.full_design(x)[None, :])
            if bool(ev37.feasible[0]) != feasible or float(ev37.f[0]) != f:
                print(f"   seed {seed}: the 37-variable re-evaluation differs: "
                      f"J = {float(ev37.f[0]):.6g}, feasible={bool(ev37.feasible[0])}")
            feasible, f = bool(ev37.feasible[0]), float(ev37.f[0])
        value = f if goal.figure == "J" else math.sqrt(f / 6.0)
        in_time = goal.time_limit is None or wall <= goal.time_limit
        rows.append(
            {"seed": seed, "value": value, "objective": f, "feasible": feasible,
             "evaluations": res.evaluations, "wall_time": wall, "in_time": in_time,
             "load": load}
        )
        unit = "m^2" if goal.figure == "J" else "mm"
        print(
            f"   seed {seed}: {goal.figure} = {value:.6g} {unit}  feasible={feasible}  "
            f"evaluations={res.evaluations}  wall={wall:.1f} s"
            + ("" if in_time else f" (over {goal.time_limit:g} s)")
            + f"  load={load:.2f}",
            flush=True,
        )
    vals = np.array([r["value"] if r["feasible"] else math.inf for r in rows])
    thr = THRESHOLDS[goal.name]
    met = goal.verdict(vals) and all(r["in_time"] for r in rows)
    summary = {
        "goal": goal.name,
        "text": goal.text,
        "best": float(vals.min()),
        "median": float(np.median(vals)),
        "n_feasible": int(np.isfinite(vals).sum()),
        "n_within_threshold": int((vals <= thr).sum()),
        "threshold": thr,
        "max_wall_time": float(max(r["wall_time"] for r in rows)),
        "all_in_time": all(r["in_time"] for r in rows),
        "met": bool(met) and not quick,
        "quick": quick,
        "periodic": periodic is not None,
        "rows": rows,
    }
    print(
        f"   best {summary['best']:.6g}  median {summary['median']:.6g}  "
        f"{summary['n_within_threshold']}/{len(rows)} <= {thr:g}  feasible "
        f"{summary['n_feasible']}/{len(rows)}  max wall {summary['max_wall_time']:.1f} s  -> "
        + ("(quick run: not assessed)" if quick else ("GOAL MET" if met else "goal not met"))
    )
    return summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--seeds", type=int, default=None, help="seeds 0..n-1 (default 10; 2 quick)")
    ap.add_argument("--quick", action="store_true", help="2 seeds, default budgets / 5")
    ap.add_argument("--only", nargs="+", choices=sorted({**GOALS, **EXTRA_GOALS}),
                    help="goals to run (default: all but the biped-variables ones)")
    ap.add_argument("--no-periodic", action="store_true",
                    help="run the problems without their periodic-angle declaration")
    ap.add_argument("--json", help="write the figures to this file")
    a = ap.parse_args()
    seeds = a.seeds if a.seeds is not None else (2 if a.quick else 10)
    if seeds < 1:
        ap.error("--seeds must be >= 1")
    names = a.only or list(GOALS)
    print(f"bench_quality: {seeds} seed(s), cpus {os.cpu_count()}, load {os.getloadavg()}")
    out = [run_goal({**GOALS, **EXTRA_GOALS}[n], seeds, a.quick, a.no_periodic) for n in names]
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
