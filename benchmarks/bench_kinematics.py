"""Four-bar kinematic throughput: designs/s for 20 positions each (position + ICR).

Run by hand:  python benchmarks/bench_kinematics.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mechsynth.kinematics.fourbar import fourbar_pose, icr


def bench(batch: int, positions: int = 20, repeat: int = 30) -> float:
    rng = np.random.default_rng(0)
    r = rng.uniform(0.5, 2.0, (4, batch, 1))
    th1 = rng.uniform(0, 2 * np.pi, (batch, 1))
    th2 = rng.uniform(0, 2 * np.pi, (batch, positions))
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        p = fourbar_pose(r[0], r[1], r[2], r[3], th1, th2, 1, 0.0, 0.0)
        icr(p)
        best = min(best, time.perf_counter() - t0)
    return batch / best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batches", nargs="+", type=int, default=[20, 100, 1000, 5000])
    ap.add_argument("--repeat", type=int, default=30, help="best of this many calls")
    args = ap.parse_args()
    print(f"four-bar, 20 positions, pose + ICR (best of {args.repeat})")
    for b in args.batches:
        print(f"  batch {b:5d}: {bench(b, repeat=args.repeat):12,.0f} designs/s")


if __name__ == "__main__":
    main()
