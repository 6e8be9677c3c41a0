"""Reliability of the default optimiser on the first run (issue 15): success rate over seeds.

What it measures
----------------
For every path problem of ``benchmarks/paths/problems.json`` (built by
``benchmarks/paths/make_paths.py``; see its docstring for the set), the default
optimiser is run the way ``mechsynth run path`` runs it: the problem of the
entry, ``lshade`` with the settings that command gives it
(:func:`mechsynth.presets.algorithm_defaults`: its default budget, 50,000
evaluations per design variable), through :func:`mechsynth.run.run`, seeds
0 … n−1.  A run **succeeds** when its design is feasible and its objective is

* at most ``1e-20 · scale²`` (``scale = ptp(x) + ptp(y)`` of the targets), or
* within 1 % of the problem's ``best_known`` (not for an ``optimum_zero``
  problem, whose best known is 0: there only the first rule counts).

Per problem it prints the number of variables ``D``, of targets ``N``, the
successes out of the seeds, the median and worst ratio ``objective / best_known``
(for a zero optimum the median and worst ``objective / scale²``), the number of
feasible runs, and the median wall time (``RunResult.wall_time``, the
optimiser's own clock) and evaluations.

``--problems knee,knee19,knee4,biped37,biped17`` adds the seed problems as
``mechsynth run knee`` / ``mechsynth run biped`` builds them
(:func:`mechsynth.presets.problem_defaults` and
:func:`~mechsynth.presets.algorithm_defaults`): ``knee`` (every constraint,
Table 2 bounds, its stroke ends solved: the default), ``knee19``
(``stroke_ends="variables"``, the paper's 19 variables), ``knee4``
(``formulation="fourbar"``, the lower four-bar alone), ``biped37``
(``cranks="variables"``, the paper's 37 variables) and ``biped17``
(``cranks="solved"``, the default of ``mechsynth run biped``).  Their success is
the issue's threshold on the report's headline metric (``RunResult.metrics``):
knee and knee19 RMS ≤ 41.9 mm, knee4 RMS ≤ 9.536 mm, biped J ≤ 3e-5 m², the
value rounded to the threshold's digits first (the knee's best
known design is 41.92 mm: it counts as 41.9).

The goals, one summary line each at the end: at least 9 of 10 seeds (90 %)
successful on every problem, and every run of a path problem of at most 30
targets within 20 s.  Wall times depend on the machine and its load (printed in
the header); ``--jobs`` > 1 runs seeds side by side, which slows each run.

Run
---
::

    python benchmarks/bench_reliability.py                     # every path problem, 10 seeds
    python benchmarks/bench_reliability.py --max-evals 3000 --seeds 2     # a smoke run
    python benchmarks/bench_reliability.py --only lemniscate,star --jobs 2 --json out.json
    python benchmarks/bench_reliability.py --problems knee,knee4 --seeds 10
    python benchmarks/bench_reliability.py --first-seed 10     # seeds 10..19: held out
    python benchmarks/bench_reliability.py --update-best       # lower best_known in the file

The default optimiser was tuned on seeds 0–9 of this set, so a change's count
there is biased towards the settings it was tuned with; ``--first-seed 10``
measures on seeds it was not tuned on.

``--max-evals N`` sets every run's budget (a cut for a quick look, or a larger one
to search for a better best known): not the default optimiser any more, so the
goals are then printed as not assessed.  ``--update-best`` takes the best
feasible run of each problem that beats its ``best_known``, polishes its design
(:func:`make_paths.polish_design`, SLSQP keeping every constraint) and writes
value, design and how it was found into problems.json (never for an
``optimum_zero`` problem).
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

import mechsynth
from mechsynth.algorithms import get_algorithm
from mechsynth.presets import algorithm_defaults, problem_defaults
from mechsynth.problems import get_problem
from mechsynth.run import run, write_json

HERE = Path(__file__).resolve().parent


def _load_make_paths() -> Any:
    """``benchmarks/paths/make_paths.py`` as a module (benchmarks is not a package)."""
    name = "mechsynth_bench_make_paths"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, HERE / "paths" / "make_paths.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


make_paths = _load_make_paths()

#: a zero optimum is reached at objective <= ZERO_TOL · scale²
ZERO_TOL = 1e-20
#: a non-zero best known is matched within this relative margin
REL_TOL = 0.01
#: share of the seeds that must succeed on every problem
GOAL_SHARE = 0.9
#: wall-time goal for a path problem of at most TIME_TARGETS targets, seconds
TIME_LIMIT = 20.0
TIME_TARGETS = 30

#: the seed problems: registry problem, settings beyond problem_defaults, headline
#: metric, threshold, digits the metric is rounded to before the comparison, unit.
EXTRAS: dict[str, dict[str, Any]] = {
    "knee": {"problem": "knee", "settings": {}, "metric": "rms", "threshold": 41.9,
             "digits": 1, "unit": "mm",
             "text": "knee (every constraint, stroke ends solved): RMS <= 41.9 mm"},
    "knee19": {"problem": "knee", "settings": {"stroke_ends": "variables"}, "metric": "rms",
               "threshold": 41.9, "digits": 1, "unit": "mm",
               "text": "knee, the paper's 19 variables: RMS <= 41.9 mm"},
    "knee4": {"problem": "knee", "settings": {"formulation": "fourbar",
                                              "stroke_ends": "variables"}, "metric": "rms",
              "threshold": 9.536, "digits": 3, "unit": "mm",
              "text": "knee, lower four-bar alone: RMS <= 9.536 mm"},
    "biped37": {"problem": "biped", "settings": {"cranks": "variables"}, "metric": "J",
                "threshold": 3e-5, "digits": None, "unit": "m^2",
                "text": "biped, the paper's 37 variables: J <= 3e-5 m^2"},
    "biped17": {"problem": "biped", "settings": {"cranks": "solved"}, "metric": "J",
                "threshold": 3e-5, "digits": None, "unit": "m^2",
                "text": "biped, solved crank angles (17 variables): J <= 3e-5 m^2"},
}


# -------------------------------------------------------------------- runs
#: algorithm settings of ``--set KEY=VALUE`` (not the default optimiser any more)
_EXTRA: dict[str, Any] = {}


def _algorithm(problem_name: str, dim: int, max_evals: int | None) -> Any:
    settings = algorithm_defaults(problem_name, "lshade", dim)
    if max_evals is not None:
        settings["max_evaluations"] = int(max_evals)
    settings.update(_EXTRA)
    return get_algorithm("lshade", **settings), settings


def run_path(entry: dict[str, Any], seed: int, max_evals: int | None) -> dict[str, Any]:
    """One seed of the default optimiser on a path entry: the per-seed figures."""
    prob = make_paths.build_problem(entry)
    alg, settings = _algorithm(prob.name, prob.dim, max_evals)
    t0 = time.perf_counter()
    r = run(prob, alg, seed=seed)
    total = time.perf_counter() - t0
    return {"problem": entry["name"], "seed": seed, "dim": prob.dim,
            "n_targets": prob.n_points, "objective": r.objective, "feasible": r.feasible,
            "rms_distance": r.metrics.get("rms_distance"), "evaluations": r.evaluations,
            "wall_time": r.wall_time, "total_time": total, "algorithm_settings": settings,
            "design": r.design}


def run_extra(key: str, seed: int, max_evals: int | None) -> dict[str, Any]:
    """One seed of the default optimiser on a seed problem (``EXTRAS``)."""
    spec = EXTRAS[key]
    settings = {**problem_defaults(spec["problem"], "lshade"), **spec["settings"]}
    prob = get_problem(spec["problem"], **settings)
    alg, asettings = _algorithm(prob.name, prob.dim, max_evals)
    t0 = time.perf_counter()
    r = run(prob, alg, seed=seed)
    total = time.perf_counter() - t0
    return {"problem": key, "seed": seed, "dim": prob.dim, "n_targets": None,
            "objective": r.objective, "feasible": r.feasible,
            "metric": r.metrics.get(spec["metric"]), "evaluations": r.evaluations,
            "wall_time": r.wall_time, "total_time": total, "problem_settings": settings,
            "algorithm_settings": asettings, "design": r.design}


def _task(kind: str, key: str, entry: dict[str, Any] | None, seed: int,
          max_evals: int | None, single_thread: bool,
          extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """A worker's job (top level: picklable); an error becomes a row, not a crash."""
    if single_thread:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    _EXTRA.clear()
    _EXTRA.update(extra or {})
    try:
        if kind == "path":
            assert entry is not None
            return run_path(entry, seed, max_evals)
        return run_extra(key, seed, max_evals)
    except Exception as e:  # a failed run is a figure of the benchmark too
        return {"problem": key, "seed": seed, "error": f"{type(e).__name__}: {e}",
                "objective": math.inf, "feasible": False, "wall_time": math.nan,
                "total_time": math.nan, "evaluations": 0}


# ----------------------------------------------------------------- verdicts
def path_success(row: dict[str, Any], entry: dict[str, Any]) -> bool:
    """Feasible, and at a zero optimum (objective <= ZERO_TOL scale²) or within 1 % of
    a non-zero best known."""
    f = row["objective"]
    if not row["feasible"] or not math.isfinite(f):
        return False
    if f <= ZERO_TOL * entry["scale"] ** 2:
        return True
    best = entry["best_known"]
    return (not entry["optimum_zero"] and best is not None
            and f <= best * (1.0 + REL_TOL))


def extra_success(row: dict[str, Any], key: str) -> bool:
    spec = EXTRAS[key]
    v = row.get("metric")
    if not row["feasible"] or v is None or not math.isfinite(v):
        return False
    if spec["digits"] is not None:
        v = round(v, spec["digits"])
    return bool(v <= spec["threshold"])


def _fmt(v: float | None, spec: str = ".3g") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if math.isinf(v):
        return "inf"
    return format(v, spec)


def _median(vals: list[float]) -> float:
    return statistics.median(vals) if vals else math.nan


# --------------------------------------------------------------------- main
def _header(argv: list[str]) -> dict[str, Any]:
    try:
        rev = subprocess.run(["git", "-C", str(HERE), "describe", "--always", "--dirty"],
                             capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        rev = ""
    return {
        "mechsynth": mechsynth.__version__, "numpy": np.__version__,
        "python": platform.python_version(), "platform": platform.platform(),
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "cpus": os.cpu_count(), "load": list(os.getloadavg()), "git": rev or None,
        "command": shlex.join(["python", *argv]),
    }


def _names(text: str | None) -> list[str]:
    return [s.strip() for s in (text or "").split(",") if s.strip()]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else ["benchmarks/bench_reliability.py", *argv])
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--only", help="path problems to run, NAME[,NAME] (default: all)")
    ap.add_argument("--problems", default="",
                    help=f"seed problems to add, comma-separated: {','.join(EXTRAS)}")
    ap.add_argument("--no-paths", action="store_true", help="run no path problem")
    ap.add_argument("--seeds", type=int, default=10, help="seeds 0..n-1 (default 10)")
    ap.add_argument("--first-seed", type=int, default=0, metavar="K",
                    help="seeds K..K+n-1 instead (e.g. 10: seeds the default was not tuned "
                         "on)")
    ap.add_argument("--max-evals", type=int, default=None,
                    help="every run's budget in evaluations (e.g. a cut for a quick look)")
    ap.add_argument("--jobs", type=int, default=1, help="runs side by side (processes)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=JSON",
                    help="an lshade setting for every run, e.g. restarts=4 (repeatable; not "
                         "the default optimiser any more: goals not assessed)")
    ap.add_argument("--json", type=Path, help="write every per-seed figure to this file")
    ap.add_argument("--update-best", action="store_true",
                    help="lower best_known in problems.json when a run beats it")
    ap.add_argument("--file", type=Path, default=make_paths.PROBLEMS_JSON,
                    help="the problem set (default benchmarks/paths/problems.json)")
    a = ap.parse_args(argv[1:])
    if (a.seeds < 1 or a.jobs < 1 or a.first_seed < 0
            or (a.max_evals is not None and a.max_evals < 1)):
        ap.error("--seeds, --jobs and --max-evals must be >= 1, --first-seed >= 0")
    extra: dict[str, Any] = {}
    for item in a.set:
        k, sep, v = item.partition("=")
        if not sep or not k.strip():
            ap.error(f"--set {item!r}: expected KEY=VALUE")
        try:
            extra[k.strip()] = json.loads(v)
        except json.JSONDecodeError:
            extra[k.strip()] = v

    entries = [] if a.no_paths else make_paths.load_problems(a.file)
    only = _names(a.only)
    if only:
        unknown = sorted(set(only) - {e["name"] for e in entries})
        if unknown:
            ap.error(f"unknown path problem(s) {', '.join(unknown)}; known: "
                     + ", ".join(e["name"] for e in entries))
        entries = [e for e in entries if e["name"] in only]
    extras = _names(a.problems)
    bad = sorted(set(extras) - set(EXTRAS))
    if bad:
        ap.error(f"unknown --problems {', '.join(bad)}; known: {', '.join(EXTRAS)}")

    head = _header(argv)
    print("bench_reliability: the default optimiser (lshade, default settings) over seeds")
    print(f"  mechsynth {head['mechsynth']}  numpy {head['numpy']}  python {head['python']}  "
          f"git {head['git'] or '-'}")
    print(f"  date {head['date']}  cpus {head['cpus']}  load "
          + " ".join(f"{v:.2f}" for v in head["load"]) + f"  {head['platform']}")
    print(f"  command: {head['command']}")
    budget = ("default budget (50,000 evaluations per variable)" if a.max_evals is None
              else f"--max-evals {a.max_evals} (not the default budget: goals not assessed)")
    if extra:
        budget += f"; lshade settings {extra} (not the default optimiser: goals not assessed)"
    seeds = range(a.first_seed, a.first_seed + a.seeds)
    print(f"  seeds {seeds[0]}..{seeds[-1]}, {budget}, jobs {a.jobs}; problems {a.file}")
    print(f"  success: feasible and objective <= {ZERO_TOL:g}·scale² or <= "
          f"(1 + {REL_TOL:g})·best_known; seed problems: their threshold", flush=True)

    tasks: list[tuple[str, str, dict[str, Any] | None, int]] = []
    tasks += [("path", e["name"], e, s) for e in entries for s in seeds]
    tasks += [("extra", k, None, s) for k in extras for s in seeds]
    rows: dict[tuple[str, int], dict[str, Any]] = {}

    def note(row: dict[str, Any]) -> None:
        rows[(row["problem"], row["seed"])] = row
        err = f"  ERROR {row['error']}" if "error" in row else ""
        print(f"  {row['problem']:30s} seed {row['seed']:2d}: f = {_fmt(row['objective'], '.4g')}"
              f"  feasible={row['feasible']}  {row['evaluations']} evals  "
              f"{_fmt(row['wall_time'], '.1f')} s{err}", flush=True)

    t_start = time.perf_counter()
    if a.jobs == 1:
        for kind, key, entry, seed in tasks:
            note(_task(kind, key, entry, seed, a.max_evals, False, extra))
    else:
        with ProcessPoolExecutor(max_workers=a.jobs) as pool:
            futs = [pool.submit(_task, kind, key, entry, seed, a.max_evals, True, extra)
                    for kind, key, entry, seed in tasks]
            for fut in as_completed(futs):
                note(fut.result())
    elapsed = time.perf_counter() - t_start

    # ---- best known updates (before the verdicts: a better run is the new reference)
    updates: list[str] = []
    if a.update_best:
        for e in entries:
            if e["optimum_zero"]:
                continue
            mine = [rows[(e["name"], s)] for s in seeds]
            ok = [r for r in mine if r["feasible"] and math.isfinite(r["objective"])]
            if not ok:
                continue
            r = min(ok, key=lambda r: r["objective"])
            if e["best_known"] is not None and r["objective"] >= e["best_known"]:
                continue
            by = ("lshade default settings"
                  + ("" if a.max_evals is None else f", max_evaluations {a.max_evals}")
                  + f", seed {r['seed']}")
            f, design = r["objective"], r["design"]
            prob = make_paths.build_problem(e)
            x = np.array([design[v] for v in prob.variables])
            polished = make_paths.polish_design(prob, x)
            if polished is not None:  # the best run, polished to the bottom of its basin
                f, design = polished[0], prob.design_dict(polished[1])
                by += ", then scipy SLSQP from its design (make_paths.polish_design)"
            by += f" (bench_reliability.py --update-best, {head['date'][:10]})"
            if make_paths.update_best_known(e["name"], f, by, a.file, design=design):
                updates.append(f"{e['name']}: {_fmt(e['best_known'], '.10g')} -> {f:.10g}"
                               + (" (polished)" if polished is not None else ""))
                e["best_known"], e["best_known_by"] = f, by

    # ---- table
    need = math.ceil(GOAL_SHARE * a.seeds)
    print()
    cols = (f"{'problem':30s} {'D':>3s} {'N':>3s} {'success':>8s} {'figure':>12s} "
            f"{'median':>10s} {'worst':>10s} {'feas':>5s} {'wall s':>7s} {'evals':>9s}")
    print(cols)
    print("-" * len(cols))
    summary: list[dict[str, Any]] = []
    for e in entries:
        mine = [rows[(e["name"], s)] for s in seeds]
        succ = [path_success(r, e) for r in mine]
        for r, ok in zip(mine, succ, strict=True):
            r["success"] = ok
        if e["optimum_zero"]:
            figure = "f/scale²"
            vals = [r["objective"] / e["scale"] ** 2 if r["feasible"] else math.inf
                    for r in mine]
        else:
            figure = "f/best_known" if e["best_known"] else "f (no best)"
            ref = e["best_known"] or 1.0
            vals = [r["objective"] / ref if r["feasible"] else math.inf for r in mine]
        walls = [r["wall_time"] for r in mine if math.isfinite(r["wall_time"])]
        dim = next((r["dim"] for r in mine if "dim" in r), None)
        unknown = not e["optimum_zero"] and e["best_known"] is None
        s = {"problem": e["name"], "kind": "path", "dim": dim, "n_targets": len(e["targets"]),
             "successes": sum(succ), "seeds": a.seeds, "figure": figure,
             "median": _median(vals), "worst": max(vals), "best_known": e["best_known"],
             "n_feasible": sum(r["feasible"] for r in mine),
             "median_wall_time": _median(walls), "max_wall_time": max(walls, default=math.nan),
             "median_evaluations": _median([r["evaluations"] for r in mine]),
             "assessed": not unknown}
        summary.append(s)
        print(f"{e['name']:30s} {_fmt(dim, 'd'):>3s} {s['n_targets']:3d} "
              f"{(str(s['successes']) + '/' + str(a.seeds)) if not unknown else '?':>8s} "
              f"{figure:>12s} {_fmt(s['median']):>10s} {_fmt(s['worst']):>10s} "
              f"{s['n_feasible']:>5d} {_fmt(s['median_wall_time'], '.1f'):>7s} "
              f"{_fmt(s['median_evaluations'], '.0f'):>9s}")
    for k in extras:
        spec = EXTRAS[k]
        mine = [rows[(k, s)] for s in seeds]
        succ = [extra_success(r, k) for r in mine]
        for r, ok in zip(mine, succ, strict=True):
            r["success"] = ok
        vals = [(r.get("metric") if r["feasible"] and r.get("metric") is not None
                 else math.inf) for r in mine]
        walls = [r["wall_time"] for r in mine if math.isfinite(r["wall_time"])]
        dim = next((r["dim"] for r in mine if "dim" in r), None)
        figure = f"{spec['metric']} [{spec['unit']}]"
        s = {"problem": k, "kind": "seed", "dim": dim, "n_targets": None,
             "successes": sum(succ), "seeds": a.seeds, "figure": figure,
             "median": _median(vals), "worst": max(vals), "threshold": spec["threshold"],
             "n_feasible": sum(r["feasible"] for r in mine),
             "median_wall_time": _median(walls), "max_wall_time": max(walls, default=math.nan),
             "median_evaluations": _median([r["evaluations"] for r in mine]),
             "assessed": True}
        summary.append(s)
        frac = f"{s['successes']}/{a.seeds}"
        print(f"{k:30s} {_fmt(dim, 'd'):>3s} {'-':>3s} {frac:>8s} "
              f"{figure:>12s} {_fmt(s['median'], '.4g'):>10s} {_fmt(s['worst'], '.4g'):>10s} "
              f"{s['n_feasible']:>5d} {_fmt(s['median_wall_time'], '.1f'):>7s} "
              f"{_fmt(s['median_evaluations'], '.0f'):>9s}")
    print(f"\n{len(tasks)} runs in {elapsed:.0f} s; load now "
          + " ".join(f"{v:.2f}" for v in os.getloadavg()))
    for u in updates:
        print(f"best_known lowered: {u}")
    errors = [r for r in rows.values() if "error" in r]
    for r in errors:
        print(f"error: {r['problem']} seed {r['seed']}: {r['error']}")

    # ---- goals
    cut = "" if a.max_evals is None and not extra else (
        "  [--max-evals/--set: not the default optimiser, not assessed]")
    failing = [s["problem"] for s in summary if s["assessed"] and s["successes"] < need]
    unknown = [s["problem"] for s in summary if not s["assessed"]]
    verdict = "MET" if not failing and not unknown and summary else "NOT MET"
    print(f"goal reliability (>= {need}/{a.seeds} seeds successful on every problem): "
          f"{verdict}: {len(summary) - len(failing) - len(unknown)}/{len(summary)} problems"
          + (f"; short: {', '.join(failing)}" if failing else "")
          + (f"; no best known: {', '.join(unknown)}" if unknown else "") + cut)
    timed = [s for s in summary if s["kind"] == "path" and s["n_targets"] <= TIME_TARGETS]
    slow = [s["problem"] for s in timed if not s["max_wall_time"] <= TIME_LIMIT]
    worst = max((s["max_wall_time"] for s in timed), default=math.nan)
    print(f"goal time (every run <= {TIME_LIMIT:g} s for <= {TIME_TARGETS} targets): "
          f"{'MET' if timed and not slow else 'NOT MET'}: slowest run {_fmt(worst, '.1f')} s"
          + (f"; over: {', '.join(slow)}" if slow else "")
          + (f"  [jobs {a.jobs}: runs shared the CPUs]" if a.jobs > 1 else "") + cut)

    if a.json:
        write_json(a.json, {"header": head, "args": {k: str(v) for k, v in vars(a).items()},
                            "summary": summary,
                            "runs": [rows[k] for k in sorted(rows)],
                            "best_known_updates": updates})
        print(f"wrote {a.json}")
    return 0 if not errors else 1


if __name__ == "__main__":
    sys.exit(main())
