"""Evaluation throughput of the seed problems, and one paper-settings run of each seed algorithm.

Run by hand:  python benchmarks/bench_problems.py [--runs]

Prints designs/s for the full evaluation (objective + every constraint) of the
knee (seed 000) and biped (seed 002) problems at batch 1, 20 and 1000 (the knee
also with its stroke ends solved, ``stroke_ends="solved"``, the default run's
problem; the biped also with its crank angles solved per point,
``cranks="solved"``: a sampled crank turn per design, batch 20 and 300, a
population's size), then the search view of two path problems of
``benchmarks/paths`` (a four-bar and the eight-bar leg through 12 closed
points, free timing: each design's inputs solved in order over a sampled
turn, the default optimiser's hot path there) at batch 1, 20 and 1000, and with
``--runs`` the wall time of one seed-000 GA run (population 1000, 1000
generations, Table 2 bits) and one seed-002 DE run (NP 20, G 500).  The
machine is noisy: the best of several repeats is shown, with the load average.

Each figure is measured under both kinematics backends in the same run
(``--backend both``, the default where numba is installed:
``mechsynth.kinematics.jit``; they give the same results to the bit), with the
ratio numba / numpy (on the knee the numba figure is the compiled population pass,
``mechsynth.problems.knee_kernel``; on the biped the compiled crank search and
context passes, ``mechsynth.problems.biped_kernel``; ``benchmarks/bench_biped_cranks.py``
measures the solved cranks on a near-feasible population too, against a baseline
tree).  Run by hand:  python benchmarks/bench_problems.py [--runs]
[--backend numpy|numba|both]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from mechsynth.algorithms import get_algorithm
from mechsynth.kinematics import jit
from mechsynth.presets import paper_settings
from mechsynth.problems import get_problem


def throughput(name: str, batch: int, repeat: int = 20, **settings: object) -> float:
    p = get_problem(name, **settings)
    rng = np.random.default_rng(0)
    X = p.lower + rng.random((batch, p.dim)) * (p.upper - p.lower)
    p.evaluate(X)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        p.evaluate(X)
        best = min(best, time.perf_counter() - t0)
    return batch / best


def _path_problem(name: str) -> Any:
    """The problem ``name`` of ``benchmarks/paths/problems.json``."""
    here = Path(__file__).resolve().parent / "paths"
    spec = importlib.util.spec_from_file_location("mechsynth_bench_make_paths",
                                                  here / "make_paths.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    entries = json.loads((here / "problems.json").read_text())["problems"]
    entry = next(e for e in entries if e["name"] == name)
    return mod.build_problem(entry), entry


def view_throughput(name: str, batch: int, repeat: int = 20) -> float:
    """Designs/s of a path problem's search view (its dimensions, the inputs solved in
    order per design): designs within 2 % of the box of the curve's own design, so that
    most assemble, as late in a run."""
    prob, entry = _path_problem(name)
    view = prob.search_view()
    src = entry["source_design"]["design"]
    x = np.array([src[v] for v in view.variables])
    rng = np.random.default_rng(0)
    X = np.clip(x + 0.02 * rng.standard_normal((batch, view.dim)) * (view.upper - view.lower),
                view.lower, view.upper)
    view.evaluate(X)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        view.evaluate(X)
        best = min(best, time.perf_counter() - t0)
    return batch / best


def one_run(problem: str, algorithm: str) -> tuple[float, float, bool, int]:
    p = get_problem(problem)
    alg = get_algorithm(algorithm, **paper_settings(problem, algorithm, p.dim))
    t0 = time.perf_counter()
    res = alg.minimize(p, seed=1)
    return time.perf_counter() - t0, res.f, bool(res.feasible), res.nfev


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", action="store_true", help="also time the paper-settings runs")
    ap.add_argument("--backend", choices=("numpy", "numba", "both"),
                    default="both" if jit.available() else "numpy")
    a = ap.parse_args()
    backends = ("numpy", "numba") if a.backend == "both" else (a.backend,)
    print(f"load average: {os.getloadavg()[0]:.2f}; backends: {', '.join(backends)}")

    def line(label: str, fn) -> None:
        vals = []
        for b in backends:
            jit.set_backend(b)
            vals.append(fn())
        cells = "  ".join(f"{b} {v:10,.0f}" for b, v in zip(backends, vals, strict=True))
        ratio = f"  ratio {vals[1] / vals[0]:.2f}" if len(vals) == 2 else ""
        print(f"{label:<44} {cells}{ratio}", flush=True)

    for name in ("knee", "biped"):
        for batch in (1, 20, 1000):
            line(f"{name} full evaluation, batch {batch} [designs/s]",
                 lambda name=name, batch=batch: throughput(name, batch,
                                                           repeat=200 if batch == 1 else 20))
    for batch in (1, 20, 1000):
        line(f"knee, stroke ends solved, batch {batch} [designs/s]",
             lambda batch=batch: throughput("knee", batch, repeat=200 if batch == 1 else 20,
                                            stroke_ends="solved"))
    for batch in (20, 300):
        line(f"biped, crank angles solved, batch {batch} [designs/s]",
             lambda batch=batch: throughput("biped", batch, repeat=5, cranks="solved"))
    for name in ("fourbar-closed-free", "eightbar_leg-closed"):
        for batch in (1, 20, 1000):
            line(f"path {name.split('-')[0]} search view, batch {batch} [designs/s]",
                 lambda name=name, batch=batch: view_throughput(
                     name, batch, repeat=200 if batch == 1 else 20))
    if a.runs:
        for prob, alg, label in (("knee", "ga", "seed-000 GA 1000 x 1000"),
                                 ("biped", "de", "seed-002 DE NP 20 x G 500")):
            for b in backends:
                jit.set_backend(b)
                wall, f, feas, nfev = one_run(prob, alg)
                print(f"{label} [{b}]: {wall:.2f} s wall, {nfev} evaluations, objective "
                      f"{f:.4g}, feasible {feas}", flush=True)


if __name__ == "__main__":
    main()
