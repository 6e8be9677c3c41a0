"""Evaluation throughput of the seed problems, and one paper-settings run of each seed algorithm.

Run by hand:  python benchmarks/bench_problems.py [--runs]

Prints designs/s for the full evaluation (objective + every constraint) of the
knee (seed 000) and biped (seed 002) problems at batch 20 and 1000 (the biped
also with its crank angles solved per point, ``cranks="solved"``: a sampled
crank turn per design, batch 20 and 300, a population's size), and with
``--runs`` the wall time of one seed-000 GA run (population 1000, 1000
generations, Table 2 bits) and one seed-002 DE run (NP 20, G 500).  The
machine is noisy: the best of several repeats is shown, with the load average.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from mechsynth.algorithms import get_algorithm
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


def one_run(problem: str, algorithm: str) -> tuple[float, float, bool, int]:
    p = get_problem(problem)
    alg = get_algorithm(algorithm, **paper_settings(problem, algorithm, p.dim))
    t0 = time.perf_counter()
    res = alg.minimize(p, seed=1)
    return time.perf_counter() - t0, res.f, bool(res.feasible), res.nfev


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", action="store_true", help="also time the paper-settings runs")
    a = ap.parse_args()
    print(f"load average: {os.getloadavg()[0]:.2f}")
    for name in ("knee", "biped"):
        for batch in (20, 1000):
            print(f"{name:5s} full evaluation, batch {batch:4d}: "
                  f"{throughput(name, batch):10,.0f} designs/s")
    for batch in (20, 300):
        print(f"biped, crank angles solved, batch {batch:4d}: "
              f"{throughput('biped', batch, repeat=5, cranks='solved'):10,.0f} designs/s")
    if a.runs:
        for prob, alg, label in (("knee", "ga", "seed-000 GA 1000 x 1000"),
                                 ("biped", "de", "seed-002 DE NP 20 x G 500")):
            wall, f, feas, nfev = one_run(prob, alg)
            print(f"{label}: {wall:.2f} s wall, {nfev} evaluations, objective {f:.4g}, "
                  f"feasible {feas}")


if __name__ == "__main__":
    main()
