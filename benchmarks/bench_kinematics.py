"""Four-bar kinematic throughput: designs/s for 20 positions each (position + ICR).

Run by hand:  python benchmarks/bench_kinematics.py
"""

from __future__ import annotations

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


if __name__ == "__main__":
    print("four-bar, 20 positions, pose + ICR (best of 30)")
    for b in (20, 100, 1000, 5000):
        print(f"  batch {b:5d}: {bench(b):12,.0f} designs/s")
