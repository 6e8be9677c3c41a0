"""Path synthesis with several linkages on one curve: does a six-bar beat the four-bar?

Targets: a figure-eight (the lemniscate of Gerono, x = R·cos t, y = R·sin t·cos t,
two lobes crossing at the centre) sampled at N points, closed, timing free; or
``--curve cusps``: a curve with two cusps (a nephroid-like epicycloid,
x = 3 cos t − cos 3t, y = 3 sin t − sin 3t, scaled).  Every linkage gets the
same default optimiser (lshade) and the same evaluation budget per run, over the
same seeds; the table gives the best and median RMS distance of the feasible
runs and the run time.

Run by hand:  python benchmarks/bench_linkage_paths.py [--curve eight|cusps]
              [--linkages fourbar stephenson3 watt2] [--seeds 3] [--evals 200000]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from mechsynth.algorithms import get_algorithm
from mechsynth.problems.path import PathProblem
from mechsynth.run import run


def curve(name: str, n: int) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    if name == "eight":
        return np.c_[np.cos(t), np.sin(t) * np.cos(t)]
    if name == "cusps":
        return 0.25 * np.c_[3 * np.cos(t) - np.cos(3 * t), 3 * np.sin(t) - np.sin(3 * t)]
    raise SystemExit(f"unknown curve {name!r}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--curve", default="eight", choices=["eight", "cusps"])
    ap.add_argument("--points", type=int, default=16)
    ap.add_argument("--linkages", nargs="+", default=["fourbar", "stephenson3", "watt2"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--evals", type=int, default=200_000, help="evaluations per run")
    args = ap.parse_args()
    pts = curve(args.curve, args.points)
    print(f"{args.curve}: {args.points} points, closed, free timing; lshade, "
          f"{args.evals} evaluations a run, seeds 0..{args.seeds - 1}")
    print(f"{'linkage':14s} {'vars':>4s} {'feasible':>8s} {'best RMS':>10s} {'median RMS':>11s} "
          f"{'s/run':>6s}")
    for name in args.linkages:
        prob = PathProblem(np.vstack([pts, pts[:1]]), linkage=name)
        rms, times = [], []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            r = run(prob, get_algorithm("lshade", max_evaluations=args.evals), seed=seed)
            times.append(time.perf_counter() - t0)
            if r.feasible:
                rms.append(r.metrics["rms_distance"])
        best = f"{min(rms):.4g}" if rms else "–"
        med = f"{statistics.median(rms):.4g}" if rms else "–"
        print(f"{name:14s} {prob.dim:4d} {len(rms):>5d}/{args.seeds:<2d} {best:>10s} {med:>11s} "
              f"{statistics.mean(times):6.1f}")


if __name__ == "__main__":
    main()
