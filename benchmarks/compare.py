"""mechsynth's default optimiser side by side with the seed algorithms and peer libraries.

Usage::

    python benchmarks/compare.py --quick                  # 1 seed, 10k evaluations
    python benchmarks/compare.py                          # knee + biped, 10k and 200k, 5 seeds
    python benchmarks/compare.py --budgets 10000 50000 --seeds 10 \\
        --optimisers lshade scipy-de-nlc cma-al --markdown cmp.md --json cmp.json

Optimisers (``--list`` shows which are installed): ``ga`` (seed 000's binary
GA), ``de`` (seed 002's DE with its rule), ``lshade`` (mechsynth's default),
``scipy-de-nlc`` / ``scipy-de-penalty`` (``scipy.optimize.differential_evolution``
with a ``NonlinearConstraint`` / a static penalty), ``pymoo-de``,
``pymoo-isres`` and ``cma-al`` (pycma's ``ConstrainedFitnessAL``).  The peer
libraries are optional benchmark dependencies: ``pip install pymoo cma``.

Protocol (see ``benchmarks/peers.py`` for each adapter's settings):

* every optimiser gets the same budget of *individuals evaluated*, counted by a
  wrapper around ``problem.evaluate`` that refuses to go past it (a library
  asking for more is stopped there and the best design it had evaluated is
  kept), and the problem's own bounds;
* the final answer is re-evaluated by the problem's own ``evaluate``;
  feasible means every constraint met (``g <= 0``) and a finite objective,
  exactly :attr:`mechsynth.evaluation.Evaluation.feasible`;
* problems: ``knee``, ``biped`` (the paper's 37 variables) and ``biped-solved``
  (the same J and constraints, crank angles solved per point: 17 variables, each
  evaluation a sampled crank turn, so dearer: compare the wall times);
* reported: the objective ``f`` (knee: Σ d² in mm²; biped: J in m²) and, for
  the knee, the RMS ICR distance ``sqrt(f / 6)`` in mm; best and median over
  the seeds of the feasible runs, the feasibility rate, mean wall and CPU
  seconds a run (``time.perf_counter``, ``time.process_time``), and the mean
  evaluations actually used;
* runs are serial in one process; BLAS/OpenMP threads are set to 1 unless the
  environment already sets them, so CPU and wall time are comparable.
"""

from __future__ import annotations

import os

if __name__ == "__main__":  # before numpy is imported; not when imported by the tests
    for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

import argparse
import datetime as _dt
import importlib.metadata as _md
import json
import math
import platform
import shlex
import statistics
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from mechsynth.problems import get_problem
from peers import (
    ADAPTERS,
    Adapter,
    BudgetExhausted,
    CountingProblem,
    available_adapters,
    get_adapter,
)

DEFAULT_PROBLEMS = ("knee", "biped", "biped-solved")
#: problem names of this benchmark -> (registry name, settings): the biped in the
#: paper's form (37 variables: lengths, angles, 20 crank angles) and with its crank
#: angles solved per point (17 variables; mechsynth's default for lshade)
PROBLEM_FORMS: dict[str, tuple[str, dict[str, Any]]] = {
    "knee": ("knee", {}),
    "biped": ("biped", {"cranks": "variables"}),
    "biped-solved": ("biped", {"cranks": "solved"}),
}


def make_problem(name: str) -> Any:
    """A problem of this benchmark by its name here (:data:`PROBLEM_FORMS`)."""
    reg, settings = PROBLEM_FORMS.get(name, (name, {}))
    return get_problem(reg, **settings)
DEFAULT_BUDGETS = (10_000, 200_000)
DEFAULT_SEEDS = 5


# --------------------------------------------------------------------------- metrics
def problem_metric(problem_name: str, problem: Any) -> tuple[str, Any]:
    """Name and function ``f -> metric`` of the figure reported beside ``f``.

    Knee: RMS ICR distance ``sqrt(f / N)`` in mm, N the number of target
    points (6).  Biped: ``J = f`` in m².  Others: ``f``.
    """
    if problem_name == "knee":
        n = len(problem.settings().get("targets", [None] * 6))
        return "RMS [mm]", lambda f: math.sqrt(f / n) if math.isfinite(f) and f >= 0 else math.nan
    if problem_name in ("biped", "biped-solved"):
        return "J [m²]", lambda f: f
    return "f", lambda f: f


def _num(v: Any) -> float | None:
    """A JSON-safe float (None for NaN/inf)."""
    v = float(v)
    return v if math.isfinite(v) else None


# ------------------------------------------------------------------------------- runs
def run_one(
    problem: Any,
    problem_name: str,
    adapter: Adapter,
    budget: int,
    seed: int,
    nan_g: float = 1e10,
) -> dict[str, Any]:
    """Run ``adapter`` once on ``problem`` under ``budget`` and re-evaluate its answer.

    Returns
    -------
    dict
        JSON-able record: ``f``, ``feasible``, ``metric``, ``nfev``, ``wall_s``,
        ``cpu_s``, ``stopped_at_budget``, ``message``, ``x`` (named design),
        ``best_seen_f`` / ``best_seen_feasible`` (the best design it evaluated,
        as the counting wrapper saw it), and ``error`` when it raised.
    """
    cp = CountingProblem(problem, budget, nan_g=nan_g)
    metric_name, metric = problem_metric(problem_name, problem)
    stopped, error, message = False, None, ""
    extra: dict[str, Any] = {}
    x: np.ndarray | None = None
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        out = adapter.run(cp, seed, problem_name)
        x, message, extra = out.x, out.message, out.extra
    except BudgetExhausted:
        stopped = True
        x = cp.best_x
        message = "stopped at the budget; best evaluated design kept"
    except Exception as exc:  # a failed run is reported, not fatal to a long benchmark
        error = f"{type(exc).__name__}: {exc}"
        traceback.print_exc(file=sys.stderr)
        x = cp.best_x
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    rec: dict[str, Any] = {
        "problem": problem_name,
        "budget": budget,
        "optimiser": adapter.name,
        "seed": seed,
        "nfev": cp.nfev,
        "repeat_evals": cp.repeats,
        "wall_s": wall,
        "cpu_s": cpu,
        "stopped_at_budget": stopped,
        "message": message,
        "error": error,
        "metric_name": metric_name,
        "extra": _jsonable(extra),
    }
    if x is None:
        rec.update(f=None, feasible=False, metric=None, in_bounds=None, x=None)
    else:
        x = np.asarray(x, dtype=float).reshape(-1)
        ev = problem.evaluate(x[None, :])  # the problem's own verdict
        f = float(ev.f[0])
        tol = 1e-9 * np.maximum(1.0, np.abs(cp.upper - cp.lower))
        rec.update(
            f=_num(f),
            feasible=bool(ev.feasible[0]),
            n_violated=int(ev.n_violated[0]),
            metric=_num(metric(f)),
            in_bounds=bool(np.all(x >= cp.lower - tol) and np.all(x <= cp.upper + tol)),
            x=(problem.design_dict(x) if hasattr(problem, "design_dict") else x.tolist()),
        )
    if cp.best_ev is not None:
        rec["best_seen_f"] = _num(cp.best_ev.f[0])
        rec["best_seen_feasible"] = bool(cp.best_ev.feasible[0])
    return rec


def summarise(runs: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (problem, budget, optimiser): best/median over the feasible runs, etc."""
    groups: dict[tuple[str, int, str], list[dict[str, Any]]] = {}
    for r in runs:
        groups.setdefault((r["problem"], r["budget"], r["optimiser"]), []).append(r)
    rows = []
    for (prob, budget, opt), rs in groups.items():
        feas = [r for r in rs if r["feasible"] and r["f"] is not None]
        fs = sorted(r["f"] for r in feas)
        ms = sorted(r["metric"] for r in feas if r["metric"] is not None)
        rows.append(
            {
                "problem": prob,
                "budget": budget,
                "optimiser": opt,
                "runs": len(rs),
                "feasible_runs": len(feas),
                "feasible_rate": len(feas) / len(rs),
                "errors": sum(r["error"] is not None for r in rs),
                "best_f": fs[0] if fs else None,
                "median_f": statistics.median(fs) if fs else None,
                "metric_name": rs[0]["metric_name"],
                "best_metric": ms[0] if ms else None,
                "median_metric": statistics.median(ms) if ms else None,
                "wall_s": statistics.fmean(r["wall_s"] for r in rs),
                "cpu_s": statistics.fmean(r["cpu_s"] for r in rs),
                "nfev": statistics.fmean(r["nfev"] for r in rs),
                "nfev_min": min(r["nfev"] for r in rs),
                "nfev_max": max(r["nfev"] for r in rs),
                "stopped_at_budget": sum(r["stopped_at_budget"] for r in rs),
                "repeat_evals": statistics.fmean(r["repeat_evals"] for r in rs),
                "median_n_violated": _num(
                    statistics.median(r.get("n_violated", math.inf) for r in rs)
                ),
            }
        )
    return rows


# ----------------------------------------------------------------------------- output
def _fmt(v: float | None, digits: int = 4) -> str:
    if v is None:
        return "–"
    return f"{v:.{digits}g}"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """The summary as a Markdown table."""
    head = [
        "problem", "budget", "optimiser", "feasible", "viol.", "best f", "median f",
        "best metric", "median metric", "wall s/run", "CPU s/run", "evals/run",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        ev = f"{r['nfev']:.0f}" if r["nfev_min"] == r["nfev_max"] else (
            f"{r['nfev']:.0f} ({r['nfev_min']}–{r['nfev_max']})"
        )
        feas = f"{r['feasible_runs']}/{r['runs']}"
        if r["errors"]:
            feas += f" ({r['errors']} err)"
        name = r["metric_name"]
        lines.append(
            "| " + " | ".join([
                r["problem"], f"{r['budget']:,}", r["optimiser"], feas,
                _fmt(r["median_n_violated"]),
                _fmt(r["best_f"]), _fmt(r["median_f"]),
                f"{_fmt(r['best_metric'])} {name}" if r["best_metric"] is not None else "–",
                f"{_fmt(r['median_metric'])} {name}" if r["median_metric"] is not None else "–",
                f"{r['wall_s']:.2f}", f"{r['cpu_s']:.2f}", ev,
            ]) + " |"
        )
    return "\n".join(lines)


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for pkg in ("mechsynth", "numpy", "scipy", "pymoo", "cma"):
        try:
            out[pkg] = _md.version(pkg)
        except _md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def markdown_report(doc: dict[str, Any]) -> str:
    """The whole Markdown document: date, command, versions, protocol notes, table."""
    v = doc["versions"]
    lines = [
        "# Optimiser comparison",
        "",
        f"- date: {doc['date']}",
        f"- command: `{doc['command']}`",
        f"- problems: {', '.join(doc['settings']['problems'])}; budgets: "
        f"{', '.join(f'{b:,}' for b in doc['settings']['budgets'])} evaluations; "
        f"seeds: {', '.join(map(str, doc['settings']['seeds']))}",
        "- versions: " + ", ".join(f"{k} {v[k]}" for k in v if k != "platform"),
        f"- machine: {v['platform']}, {os.cpu_count()} CPUs, serial, one process",
        "",
        "Every optimiser gets the same budget of individuals evaluated (counted by a "
        "wrapper around `problem.evaluate`, which stops a library at the budget and "
        "keeps the best design it had evaluated) and the problem's own bounds. The "
        "final answer is re-evaluated by the problem: *feasible* = every constraint "
        "met (g <= 0) and a finite objective. Best and median are over the feasible "
        "runs; f is Σd² [mm²] for the knee (metric: RMS ICR distance sqrt(f/6) [mm]) "
        "and J [m²] for the biped. *viol.*: median number of violated constraints of the "
        "answers (0 = feasible). Wall/CPU seconds and evaluations are means per run.",
        "",
        markdown_table(doc["summary"]),
        "",
        "Optimisers:",
        "",
    ]
    for name, desc in doc["optimisers"].items():
        lines.append(f"- `{name}`: {desc}")
    lines += ["", "Notes:", ""] + [f"- {n}" for n in NOTES]
    rep = [r for r in doc["summary"] if r["repeat_evals"] > 0]
    if rep:
        lines.append(
            "- evaluations of a point already evaluated in one of the two previous requests "
            "(counted against the budget): "
            + ", ".join(f"{r['optimiser']} on {r['problem']} at {r['budget']:,}: "
                        f"{r['repeat_evals']:.0f}/run" for r in rep)
        )
    return "\n".join(lines) + "\n"


NOTES = (
    "Peers see g with NaN (a loop that does not close) replaced by `nan_g` "
    "(default 1e10) and one extra constraint column that is `nan_g` where the objective "
    "is non-finite, so 'all <= 0' is exactly mechsynth's feasibility; a non-finite "
    "objective is passed as 1e30.",
    "scipy differential_evolution: defaults (best1bin, popsize 15, mutation (0.5, 1), "
    "recombination 0.7, Latin hypercube) except maxiter fitted to the budget, tol = atol = 0 "
    "(no early stop), polish = False (it would spend evaluations past the budget), "
    "updating='deferred' with vectorized=True. With constraints, SciPy re-evaluates its "
    "whole population each generation while no member is feasible (counted).",
    "scipy-de-penalty: f + ρ·Σ max(G, 0), ρ = 1e6 by default (--penalty-weight).",
    "pymoo: DE and ISRES at their defaults with termination ('n_eval', budget); ISRES's "
    "stochastic ranking is given the run's seeded generator (pymoo 0.6.2 passes none, so "
    "seeded runs were not reproducible).",
    "pycma: CMA-ES (x scaled to [0, 1]^D, sigma0 0.3, random x0) on "
    "ConstrainedFitnessAL(find_feasible_first=True), IPOP restarts (population doubled) "
    "while budget is left; answer: best feasible design evaluated, else the last mean.",
    "mechsynth: `ga` = BinaryGA at Table 3's settings (pop 1000, its own convergence "
    "stops; knee: Table 2's bits), `de` = DE/rand/1/bin NP 20 CR 0.45 with seed 002's "
    "rule, `lshade` = LShade with the settings `mechsynth run` gives it on the problem "
    "(presets.algorithm_defaults, the budget excepted); all bounded by "
    "Termination(max_evaluations=budget).",
    "A library stopped at the budget by the counting wrapper keeps the best design it had "
    "evaluated (feasible by f, else least total violation).",
)


# ------------------------------------------------------------------------------- main
class _Eta:
    """ETA from measured seconds per evaluation, per (problem, optimiser) once known."""

    def __init__(self) -> None:
        self.rate: dict[tuple[str, str], float] = {}
        self.spent = 0.0
        self.evals = 0

    def add(self, problem: str, opt: str, budget: int, wall: float) -> None:
        self.rate[(problem, opt)] = wall / budget
        self.spent += wall
        self.evals += budget

    def remaining(self, todo: Sequence[tuple[str, str, int]]) -> float:
        mean = self.spent / self.evals if self.evals else 0.0
        return sum(self.rate.get((p, o), mean) * b for p, o, b in todo)


def _hms(s: float) -> str:
    s = round(s)
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problems", nargs="+", default=list(DEFAULT_PROBLEMS))
    ap.add_argument("--budgets", nargs="+", type=int, default=None,
                    help="evaluation budgets (default 10000 200000)")
    ap.add_argument("--seeds", type=int, default=None,
                    help=f"number of seeds 0..N-1 (default {DEFAULT_SEEDS})")
    ap.add_argument("--seed-list", nargs="+", type=int, default=None,
                    help="explicit seeds (overrides --seeds)")
    ap.add_argument("--optimisers", nargs="+", default=None,
                    help="subset of: " + ", ".join(ADAPTERS) + " (default: all installed)")
    ap.add_argument("--quick", action="store_true",
                    help="1 seed, 10k evaluations only (a fast check that everything runs)")
    ap.add_argument("--penalty-weight", type=float, default=1e6,
                    help="ρ of scipy-de-penalty's f + ρ·Σmax(g,0) (default 1e6)")
    ap.add_argument("--nan-g", type=float, default=1e10,
                    help="finite stand-in for non-computable constraints given to peers")
    ap.add_argument("--markdown", type=Path, default=None, help="write the report here")
    ap.add_argument("--json", type=Path, default=None, help="write runs and summary here")
    ap.add_argument("--list", action="store_true", help="list optimisers and exit")
    args = ap.parse_args(argv)

    installed = available_adapters()
    if args.list:
        for name, cls in ADAPTERS.items():
            mark = "installed" if name in installed else f"missing ({cls.library})"
            print(f"{name:18s} {mark:22s} {cls.description}")
        return 0

    budgets = args.budgets or ([10_000] if args.quick else list(DEFAULT_BUDGETS))
    if args.seed_list is not None:
        seeds = list(args.seed_list)
    else:
        seeds = list(range(args.seeds if args.seeds is not None else
                           (1 if args.quick else DEFAULT_SEEDS)))
    if args.optimisers is None:
        names = installed
        missing = [n for n in ADAPTERS if n not in installed]
        if missing:
            print(f"skipping (library not installed): {', '.join(missing)}", file=sys.stderr)
    else:
        unknown = [n for n in args.optimisers if n not in ADAPTERS]
        if unknown:
            ap.error(f"unknown optimiser(s) {', '.join(unknown)}; known: {', '.join(ADAPTERS)}")
        absent = [n for n in args.optimisers if n not in installed]
        if absent:
            ap.error(f"not installed: {', '.join(absent)} (pip install pymoo cma)")
        names = list(args.optimisers)
    if any(b < 1 for b in budgets) or not seeds or not names:
        ap.error("need budgets >= 1, at least one seed and one optimiser")

    problems = {p: make_problem(p) for p in args.problems}
    opts = {"penalty_weight": args.penalty_weight}
    adapters = {n: get_adapter(n, **opts) for n in names}
    plan = [(p, b, n, s) for p in problems for b in sorted(budgets) for n in names for s in seeds]
    total_evals = sum(b for _, b, _, _ in plan)
    print(f"{len(plan)} runs ({len(problems)} problems × {len(budgets)} budgets × "
          f"{len(names)} optimisers × {len(seeds)} seeds), {total_evals:,} evaluations in all")
    for p, prob in problems.items():
        X = prob.lower + np.random.default_rng(0).random((1000, prob.dim)) * (
            prob.upper - prob.lower)
        t0 = time.perf_counter()
        prob.evaluate(X)
        per = (time.perf_counter() - t0) / 1000
        share = sum(b for q, b, _, _ in plan if q == p)
        print(f"  {p}: {prob.dim} variables, {per * 1e6:.1f} µs an evaluation in batches of "
              f"1000 -> evaluation alone >= {_hms(per * share)}")

    eta = _Eta()
    runs: list[dict[str, Any]] = []
    t_start = time.perf_counter()
    for k, (p, b, n, s) in enumerate(plan):
        rec = run_one(problems[p], p, adapters[n], b, s, nan_g=args.nan_g)
        runs.append(rec)
        eta.add(p, n, b, rec["wall_s"])
        left = eta.remaining([(q, o, bb) for q, bb, o, _ in plan[k + 1:]])
        status = "feasible" if rec["feasible"] else ("ERROR" if rec["error"] else "infeasible")
        mval = f", {rec['metric_name']} {_fmt(rec['metric'])}" if p == "knee" else ""
        print(f"[{k + 1}/{len(plan)}] {p} {b:,} {n} seed {s}: f {_fmt(rec['f'], 6)}{mval} "
              f"{status}, {rec['nfev']:,} evals, {rec['wall_s']:.1f} s "
              f"(elapsed {_hms(time.perf_counter() - t_start)}, ETA {_hms(left)})", flush=True)

    summary = summarise(runs)
    doc = {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "command": shlex.join([Path(sys.executable).name, *sys.argv]),
        "versions": _versions(),
        "settings": {
            "problems": list(problems),
            "budgets": sorted(budgets),
            "seeds": seeds,
            "penalty_weight": args.penalty_weight,
            "nan_g": args.nan_g,
            "threads": {v: os.environ.get(v) for v in ("OMP_NUM_THREADS",
                                                        "OPENBLAS_NUM_THREADS")},
        },
        "optimisers": {n: ADAPTERS[n].description for n in names},
        "optimiser_settings": {
            n: {
                p: {
                    str(b): _jsonable(adapters[n].settings(CountingProblem(problems[p], b), p))
                    for b in sorted(budgets)
                }
                for p in problems
            }
            for n in names
        },
        "summary": summary,
        "runs": runs,
        "total_wall_s": time.perf_counter() - t_start,
    }
    print()
    print(markdown_table(summary))
    if args.markdown:
        args.markdown.write_text(markdown_report(doc), encoding="utf-8")
        print(f"\nwrote {args.markdown}")
    if args.json:
        args.json.write_text(json.dumps(doc, indent=1, allow_nan=False), encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def _jsonable(obj: Any) -> Any:
    """Settings made JSON-able (dataclasses -> dicts, numpy -> Python)."""
    import dataclasses

    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return _jsonable(dataclasses.asdict(obj))
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


if __name__ == "__main__":
    raise SystemExit(main())
