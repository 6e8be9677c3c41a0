"""What the seed papers' own algorithms reach at their own settings, over many seeds.

Run by hand:  python benchmarks/bench_seed_algorithms.py [--seeds 10] [--problem knee|biped|both]

* knee: the seed-000 binary GA (population 1000, 1000 generations, Table 3
  settings, Table 2 bit counts) on the default knee formulation;
* biped: the seed-002 DE/rand/1/bin (NP 20, G 500, CR 0.45, F ~ U(0.3, 0.9),
  the paper's selection rule) on the biped problem (lengths <= 0.2 m).

Prints per seed the objective, feasibility, RMS (knee, mm) or d̄ (biped, m), and
then best / median over the feasible runs and the feasibility count.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from mechsynth.algorithms import get_algorithm
from mechsynth.presets import paper_settings
from mechsynth.problems import get_problem


def study(problem: str, algorithm: str, seeds: int, **settings) -> None:
    p = get_problem(problem)
    alg = get_algorithm(algorithm, **{**paper_settings(problem, algorithm, p.dim), **settings})
    feas_f = []
    print(f"\n{problem} / {algorithm} {settings or ''}")
    for s in range(seeds):
        t0 = time.perf_counter()
        r = alg.minimize(p, seed=s)
        wall = time.perf_counter() - t0
        extra = (f"RMS {math.sqrt(r.f / 6):8.2f} mm" if problem == "knee"
                 else f"J {r.f:.4e} m^2")
        print(f"  seed {s:2d}: f {r.f:12.5g}  {extra}  feasible {r.feasible!s:5}  "
              f"n_violated {int(r.evaluation.n_violated[0]):3d}  {r.nfev} evals  {wall:.2f} s")
        if r.feasible:
            feas_f.append(r.f)
    if feas_f:
        best, med = min(feas_f), statistics.median(feas_f)
        if problem == "knee":
            print(f"  feasible {len(feas_f)}/{seeds}; best RMS {math.sqrt(best / 6):.2f} mm, "
                  f"median RMS {math.sqrt(med / 6):.2f} mm")
        else:
            print(f"  feasible {len(feas_f)}/{seeds}; best J {best:.4e}, median J {med:.4e}")
    else:
        print(f"  feasible 0/{seeds}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--problem", choices=["knee", "biped", "both"], default="both")
    a = ap.parse_args()
    if a.problem in ("biped", "both"):
        study("biped", "de", a.seeds)
    if a.problem in ("knee", "both"):
        study("knee", "ga", a.seeds)


if __name__ == "__main__":
    main()
