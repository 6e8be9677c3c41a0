"""L-SHADE's own cost a generation: its trial step in numpy and compiled, and a whole run.

Run by hand:  python benchmarks/bench_lshade_step.py

Prints, for populations of 5, 20, 100 and 300 individuals of 17 variables (7 of
them periodic, the knee's shape), the time of one trial step
(``mechsynth.algorithms.lshade_step.trials``: jSO's clamps, the picks,
mutation, crossover, periodic wrap and bound repair) under both backends, and
the time a generation of a whole L-SHADE run costs on a problem whose
evaluation is nearly free (the knee's budget and settings, 270,000
evaluations, 46 constraint columns): what the algorithm itself costs.  Both
backends give the same results to the bit (``tests/test_lshade_step.py``).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from mechsynth.algorithms import get_algorithm, lshade_step
from mechsynth.evaluation import Evaluation
from mechsynth.kinematics import jit
from mechsynth.presets import algorithm_defaults

DIM = 17


class _Cheap:
    """A 17-variable problem that costs almost nothing to evaluate (46 constraints)."""

    name = "cheap"
    dim = DIM
    lower = np.zeros(DIM)
    upper = np.ones(DIM)
    periodic = np.array([False] * 10 + [True] * 7)

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        f = ((X - 0.3) ** 2).sum(axis=1)
        g = np.tile(X[:, :1] - 2.0, (1, 46))
        return Evaluation(f, g, np.zeros(46, dtype=bool))


def step_time(n: int, repeat: int = 2000) -> float:
    rng = np.random.default_rng(0)
    X = rng.random((n, DIM))
    R = rng.random((n, DIM + 6))
    per = _Cheap.periodic
    args = (np.arange(n), max(2, round(0.25 * n)), rng.random((n // 2, DIM)), per,
            np.ones(int(per.sum())), np.zeros(int(per.sum())), np.zeros(DIM), np.ones(DIM))
    for _ in range(3):
        lshade_step.trials(X, R, np.full(n, 0.5), np.full(n, 0.5), True, 0.3, *args)
    t0 = time.perf_counter()
    for _ in range(repeat):
        lshade_step.trials(X, R, np.full(n, 0.5), np.full(n, 0.5), True, 0.3, *args)
    return (time.perf_counter() - t0) / repeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--evaluations", type=int, default=270_000,
                    help="budget of the whole run (default: the knee's, 270,000)")
    a = ap.parse_args()
    backends = ("numpy", "numba") if jit.available() else ("numpy",)
    print(f"load average: {os.getloadavg()[0]:.2f}; backends: {', '.join(backends)}")
    for n in (5, 20, 100, 300):
        cells = []
        for b in backends:
            jit.set_backend(b)
            cells.append(f"{b} {step_time(n) * 1e6:7.1f} us")
        print(f"trial step, {n:3d} individuals x {DIM} variables: {'  '.join(cells)}",
              flush=True)
    settings = {**algorithm_defaults("knee", "lshade", DIM), "max_evaluations": a.evaluations}
    for b in backends:
        jit.set_backend(b)
        alg = get_algorithm("lshade", **settings)
        t0 = time.perf_counter()
        res = alg.minimize(_Cheap(), seed=1)
        wall = time.perf_counter() - t0
        print(f"whole run [{b}]: {wall:.2f} s, {res.nit} generations, "
              f"{wall / max(res.nit, 1) * 1e6:.0f} us a generation, f = {res.f:.6g}",
              flush=True)


if __name__ == "__main__":
    main()
