"""Throughput of compiled linkage programs against the hand-written kernels.

Designs per second at 20 positions each (best of several repeats), batch 20 and
1000, and the ratio generic / hand-written (> 1: the generic program is faster):

* the library ``fourbar`` (joints + coupler point P) against
  ``fourbar_pose`` + ``coupler_point``;
* ``watt1_knee`` (every joint) against ``watt1_pose``;
* ``eightbar_leg`` (every joint, foot E) against ``eightbar_core``, the leg's
  hand-written kernel of commit 096072e, which the program has replaced: give
  its source tree with ``--baseline`` (``git worktree add /tmp/base 096072e``,
  then ``--baseline /tmp/base/src``); it is timed in a subprocess on the same
  designs;
* ``stephenson3`` alone (no hand-written peer).

Each side computes what a problem needs from one evaluation: joint positions and
radicands (the program computes no velocity or angle unless asked).

Run by hand:  python benchmarks/bench_linkage.py [--repeat N] [--baseline SRC]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

from mechsynth.kinematics.fourbar import coupler_point, fourbar_pose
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


_LEG_BASELINE = """
import sys, time, numpy as np
from mechsynth.kinematics.legs import eightbar_core
X = np.load(sys.argv[1]); q = np.load(sys.argv[2]); repeat = int(sys.argv[3])
L = np.ascontiguousarray(X[:, :14]); t1 = X[:, 14].copy(); t5 = X[:, 15].copy()
batch = X.shape[0]; number = max(1, 20000 // batch); best = np.inf
for _ in range(repeat):
    t0 = time.perf_counter()
    for _ in range(number):
        with np.errstate(invalid="ignore", divide="ignore"):
            eightbar_core(L, t1, t5, q)
    best = min(best, (time.perf_counter() - t0) / number)
print(batch / best)
"""


def bench_leg(batch: int, repeat: int, baseline: str | None) -> tuple[float | None, float]:
    import tempfile

    prog = load_linkage("eightbar_leg").compile()
    rng = np.random.default_rng(2)
    X = _population(prog, batch, rng, spread=0.005)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))

    def generic() -> None:
        m = prog(X, q)
        m.x["E"]

    hand = None
    if baseline:
        with tempfile.TemporaryDirectory() as d:
            np.save(os.path.join(d, "X.npy"), X[:, :16])
            np.save(os.path.join(d, "q.npy"), q)
            env = {**os.environ, "PYTHONPATH": baseline}
            out = subprocess.run([sys.executable, "-c", _LEG_BASELINE, os.path.join(d, "X.npy"),
                                  os.path.join(d, "q.npy"), str(repeat)], env=env,
                                 capture_output=True, text=True, check=True)
            hand = float(out.stdout.strip())
    return hand, _rate(generic, batch, repeat)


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
    ap.add_argument("--baseline", metavar="SRC",
                    help="source tree of commit 096072e, for the leg's hand-written kernel")
    args = ap.parse_args()
    print(f"designs/s at {POSITIONS} positions (best of {args.repeat}); ratio = generic / hand")
    print(f"{'linkage':<14} {'batch':>6} {'hand-written':>14} {'generic':>14} {'ratio':>7}")
    for name, fn in (("fourbar", bench_fourbar), ("watt1_knee", bench_knee)):
        for batch in (20, 1000):
            h, g = fn(batch, args.repeat)
            print(f"{name:<14} {batch:>6} {h:>14,.0f} {g:>14,.0f} {g / h:>7.2f}")
    for batch in (20, 1000):
        hl, g = bench_leg(batch, args.repeat, args.baseline)
        if hl is None:
            print(f"{'eightbar_leg':<14} {batch:>6} {'(--baseline)':>14} {g:>14,.0f} {'-':>7}")
        else:
            print(f"{'eightbar_leg':<14} {batch:>6} {hl:>14,.0f} {g:>14,.0f} {g / hl:>7.2f}")
    for batch in (20, 1000):
        g = bench_stephenson3(batch, args.repeat)
        print(f"{'stephenson3':<14} {batch:>6} {'-':>14} {g:>14,.0f} {'-':>7}")


if __name__ == "__main__":
    main()
