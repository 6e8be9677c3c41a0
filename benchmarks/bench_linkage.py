"""Throughput of compiled linkage programs against the hand-written kernels.

Designs per second at 20 positions each (best of several repeats), batch 20 and
1000, and the ratio generic / hand-written (> 1: the generic program is faster):

* the library ``fourbar`` (joints + coupler point P) against
  ``fourbar_pose`` + ``coupler_point``;
* ``watt1_knee`` (every joint) against ``watt1_pose``;
* ``eightbar_leg`` (every joint, foot E) against ``eightbar_core``;
* ``stephenson3`` alone (no hand-written peer).

Each side computes what a problem needs from one evaluation: joint positions and
radicands (the program computes no velocity or angle unless asked).

Run by hand:  python benchmarks/bench_linkage.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from mechsynth.kinematics.fourbar import coupler_point, fourbar_pose
from mechsynth.kinematics.legs import eightbar_core
from mechsynth.kinematics.library import load_linkage
from mechsynth.kinematics.watt1 import Watt1Links, watt1_pose

POSITIONS = 20


def _rate(fn: Callable[[], object], batch: int, repeat: int) -> float:
    number = max(1, 20000 // batch)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return batch / best


def _population(program, batch: int, rng: np.random.Generator, spread: float = 0.02):
    """Designs around the library default (so most positions assemble)."""
    x = program.default_design()
    X = x * (1.0 + spread * rng.uniform(-1, 1, (batch, x.size)))
    return X


def bench_fourbar(batch: int, repeat: int) -> tuple[float, float]:
    prog = load_linkage("fourbar").compile()
    rng = np.random.default_rng(0)
    X = _population(prog, batch, rng)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))
    cols = {c: X[:, i : i + 1] for i, c in enumerate(prog.columns)}

    def hand() -> None:
        pose = fourbar_pose(cols["r1"], cols["r2"], cols["r3"], cols["r4"], cols["theta0"], q,
                            1, cols["x0"], cols["y0"])
        coupler_point(pose, cols["rcx"], cols["rcy"])

    def generic() -> None:
        m = prog(X, q)
        m.x["P"]
        m.y["P"]

    return _rate(hand, batch, repeat), _rate(generic, batch, repeat)


def bench_knee(batch: int, repeat: int) -> tuple[float, float]:
    prog = load_linkage("watt1_knee").compile()
    rng = np.random.default_rng(1)
    X = _population(prog, batch, rng)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))
    links = Watt1Links(**{c: X[:, i : i + 1] for i, c in enumerate(prog.columns)})

    def hand() -> None:
        watt1_pose(links, q, 1, 1)

    def generic() -> None:
        m = prog(X, q)
        m.x["G"]

    return _rate(hand, batch, repeat), _rate(generic, batch, repeat)


def bench_leg(batch: int, repeat: int) -> tuple[float, float]:
    prog = load_linkage("eightbar_leg").compile()
    rng = np.random.default_rng(2)
    X = _population(prog, batch, rng, spread=0.005)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))
    L = np.ascontiguousarray(X[:, :14])
    t1 = X[:, 14].copy()
    t5 = X[:, 15].copy()

    def hand() -> None:
        with np.errstate(invalid="ignore", divide="ignore"):
            eightbar_core(L, t1, t5, q)

    def generic() -> None:
        m = prog(X, q)
        m.x["E"]

    return _rate(hand, batch, repeat), _rate(generic, batch, repeat)


def bench_stephenson3(batch: int, repeat: int) -> float:
    prog = load_linkage("stephenson3").compile()
    rng = np.random.default_rng(3)
    X = _population(prog, batch, rng)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))

    def generic() -> None:
        m = prog(X, q)
        m.x[prog.tracked[0]]

    return _rate(generic, batch, repeat)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    print(f"designs/s at {POSITIONS} positions (best of {args.repeat}); ratio = generic / hand")
    print(f"{'linkage':<14} {'batch':>6} {'hand-written':>14} {'generic':>14} {'ratio':>7}")
    for name, fn in (("fourbar", bench_fourbar), ("watt1_knee", bench_knee),
                     ("eightbar_leg", bench_leg)):
        for batch in (20, 1000):
            h, g = fn(batch, args.repeat)
            print(f"{name:<14} {batch:>6} {h:>14,.0f} {g:>14,.0f} {g / h:>7.2f}")
    for batch in (20, 1000):
        g = bench_stephenson3(batch, args.repeat)
        print(f"{'stephenson3':<14} {batch:>6} {'-':>14} {g:>14,.0f} {'-':>7}")


if __name__ == "__main__":
    main()
