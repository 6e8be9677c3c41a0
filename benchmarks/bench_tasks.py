"""Every task on every linkage (issue 11): success rate over seeds on targets with a known answer.

What it measures
----------------
The grid task × linkage — path, motion, function and curve generation with
the four-bar, the Watt II and the Stephenson III six-bars — on targets taken
from the linkage's own default design (so an exact solution exists):

* path: the tracked point at 10 inputs over the turn, free timing;
* motion: the tracked point and the angle of the link carrying it at 5 inputs;
* function: the angle of the problem's default output link at 5 inputs over 120°
  of crank (input and output measured from the first), structural error aside;
* curve: 200 points of the tracked point's whole curve, turned by 40°, scaled
  1.7 times and moved, resampled at 16 points, matched up to a similarity.

Each cell runs ``lshade`` with the settings ``mechsynth run`` gives it on that
task (:func:`mechsynth.presets.algorithm_defaults`: on path and curve tasks
independent restarts, each run's best polished on the residuals), its budget
set by ``--max-evals`` (default 60,000 evaluations, a test-sized budget: not
the default 50,000 per variable), over ``--seeds`` seeds.  Success: the run is
feasible and its error is at most 1e-8 — the objective over the targets'
``scale²`` (path, motion; ``scale = ptp(x) + ptp(y)``), the objective in rad²
(function), the shape error (curve).  Printed per cell: successes, median and
worst error, median wall time.

Peers
-----
Where a peer has the same task — pylinkage's four-bar motion generation
(Burmester, 3–5 poses) and function generation (Freudenstein) — it runs in the
same run on the same targets, a ``peer`` row under the four-bar motion and
function cells (:mod:`peer_pylinkage_tasks`): the number of solutions it
returned, the error of its best one by the same figure (its four-bar written
as a design vector of the cell's problem and evaluated there), whether that
four-bar is valid (feasible in the cell's problem: assembled at every target,
on one circuit, within the defect constraints; else what fails), the wall time
of its call.  Its method is exact synthesis through the 3–5 positions (a grid
search for 5 poses, least squares on Freudenstein's equation for more than 3
pairs, absolute angles), deterministic, without defect checks: a different
method, run for comparison.  pylinkage is not a dependency of the project;
``pip install pylinkage==1.3.0`` to run it (without it one line says the peers
are skipped); ``--no-peers`` leaves them out.

Run
---
::

    python benchmarks/bench_tasks.py                    # 10 seeds, 60,000 evaluations
    python benchmarks/bench_tasks.py --seeds 3 --only fourbar --tasks path,curve
    python benchmarks/bench_tasks.py --seeds 2 --only fourbar --tasks motion,function
    python benchmarks/bench_tasks.py --design random --seeds 5   # targets from a random design

``--design random`` takes each cell's targets from a random design near the
default (:func:`generating_design`), so that no seed is the targets' own design
(the seeders start from the library's defaults, scaled); the peers are then
left out.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import math
import os
import platform
import statistics
import sys
import time
import zlib
from typing import Any

import numpy as np

import mechsynth
from mechsynth.algorithms import get_algorithm
from mechsynth.kinematics.library import load_linkage
from mechsynth.presets import algorithm_defaults
from mechsynth.run import run

LINKAGES = ("fourbar", "watt2", "stephenson3")
TASKS = ("path", "motion", "function", "curve")
#: the cells a peer has the same task for (pylinkage's four-bar synthesis).
PEER_CELLS = (("motion", "fourbar"), ("function", "fourbar"))
#: the crank angle of the function targets' first input (the default design's).
FUNCTION_START = 0.2


def generating_design(prog: Any, task: str, kind: str = "default") -> np.ndarray:
    """The design (1, d) the cell's targets are taken from.

    ``"default"``: the library's default design.  ``"random"``: that design with
    every length and coordinate scaled by ``1 + 0.25·U(−1, 1)`` and every angle
    moved by ``0.3·U(−1, 1)`` rad (signs kept), redrawn until the linkage
    assembles over the whole input turn with every RRR dyad's transmission angle
    within 35°–145° (so the targets' own design is no degenerate one); the draws
    are seeded by the cell's name, so every run gets the same targets.
    """
    x0 = prog.default_design()
    if kind == "default":
        return x0[None, :]
    rng = np.random.default_rng(zlib.crc32(f"{task}/{prog.linkage.name}".encode()))
    q = prog.input_samples(360)
    kinds = [prog.variable(c).kind for c in prog.columns]
    for _ in range(500):
        x = x0.copy()
        for i, k in enumerate(kinds):
            if k == "angle":
                x[i] += 0.3 * rng.uniform(-1, 1)
            elif k != "sign":
                x[i] *= 1.0 + 0.25 * rng.uniform(-1, 1)
        x = np.clip(x, prog.lower, prog.upper)[None, :]
        m = prog(x, q)
        if not m.assembled.all():
            continue
        mu = [np.degrees(m.transmission_angle(j)) for j in prog.rrr_joints]
        if all(np.all((v >= 35.0) & (v <= 145.0)) for v in mu):
            return x
    raise RuntimeError(f"{prog.linkage.name}: no random design assembles with sound "
                       "transmission in 500 draws")


def build(task: str, name: str, design: str = "default") -> tuple[Any, str]:
    """The problem of one cell and the name of its error figure (targets from the
    :func:`generating_design` of kind ``design``)."""
    from mechsynth.problems.curve import CurveProblem
    from mechsynth.problems.function import FunctionProblem
    from mechsynth.problems.motion import MotionProblem
    from mechsynth.problems.path import PathProblem

    prog = load_linkage(name).compile()
    x = generating_design(prog, task, design)
    tracked = prog.tracked[0]
    named = dict(zip(prog.columns, x[0], strict=True))
    if task == "path":
        q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
        z = prog(x, q).point(tracked)[0]
        return _holding(lambda b: PathProblem(np.c_[z.real, z.imag], linkage=name, closed=True,
                                              bounds=b), named), "f/scale²"
    if task == "motion":
        q = np.linspace(0.3, 0.3 + 1.6 * np.pi, 5)
        m = prog(x, q)
        link = next(k for k, v in prog.links.items() if k != "ground" and tracked in v)
        z, a = m.point(tracked)[0], m.link_angle(link)[0]
        return _holding(lambda b: MotionProblem(np.c_[z.real, z.imag, a], linkage=name,
                                                link=link, bounds=b), named), "f/scale²"
    if task == "function":
        q = np.linspace(FUNCTION_START, FUNCTION_START + math.radians(120), 5)
        probe = FunctionProblem(np.c_[q, np.linspace(0.0, 0.5, 5)], linkage=name)
        psi = prog(x, q).link_angle(probe.output)[0]
        y = np.unwrap(psi - psi[0])
        return FunctionProblem(np.c_[q - q[0], y], linkage=name), "f [rad²]"
    q = np.linspace(0.0, 2 * np.pi, 200, endpoint=False)
    z = 1.7 * np.exp(1j * math.radians(40)) * prog(x, q).point(tracked)[0] + (2 - 1j)
    return CurveProblem(np.c_[z.real, z.imag], linkage=name, closed=True,
                        samples=16), "shape error"


#: cells whose bounds were widened to hold their targets' design: (problem, {name: bounds})
WIDENED: dict[int, dict[str, tuple[float, float]]] = {}


def _holding(make: Any, design: dict[str, float]) -> Any:
    """The cell's problem, its bounds widened where they would exclude the targets' own design.

    Path and motion problems scale their default bounds to the targets (lengths up
    to 4 times the targets' extent); a linkage whose links are long beside the
    curve its point traces (Watt II's default: links up to 16 times it) would have
    its exact answer cut off.  Each variable of the design outside its bounds gets
    them widened to hold it with a 25 % margin (recorded in :data:`WIDENED`).
    """
    prob = make(None)
    extra: dict[str, tuple[float, float]] = {}
    for n, v in design.items():
        if n in prob.variables:
            i = prob.variables.index(n)
            lo, hi = float(prob.lower[i]), float(prob.upper[i])
            if not lo <= v <= hi:
                pad = 0.25 * abs(v) + 1e-6
                extra[n] = (min(lo, v - pad), max(hi, v + pad))
    if not extra:
        return prob
    prob = make(extra)
    WIDENED[id(prob)] = extra
    return prob


def error(task: str, prob: Any, r: Any) -> float:
    """The cell's error figure of a run (inf when infeasible)."""
    if not r.feasible:
        return math.inf
    if task == "curve":
        return float(r.metrics["shape_error"])
    if task == "function":
        return float(r.objective)
    z = prob.targets
    scale = float(np.ptp(z.real) + np.ptp(z.imag))
    return float(r.objective) / scale**2


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--max-evals", type=int, default=60_000)
    ap.add_argument("--only", default=",".join(LINKAGES), help="linkages, NAME[,NAME]")
    ap.add_argument("--tasks", default=",".join(TASKS), help="tasks, TASK[,TASK]")
    ap.add_argument("--design", choices=("default", "random"), default="default",
                    help="the targets' design: the library default, or a random one near it")
    ap.add_argument("--no-peers", action="store_true",
                    help="leave out pylinkage's four-bar motion/function synthesis")
    a = ap.parse_args(argv[1:])
    names = [s for s in a.only.split(",") if s]
    tasks = [s for s in a.tasks.split(",") if s]
    bad = [n for n in names if n not in LINKAGES] + [t for t in tasks if t not in TASKS]
    if bad or a.seeds < 1 or a.max_evals < 1000:
        ap.error(f"unknown {bad}" if bad else "--seeds >= 1, --max-evals >= 1000")
    print(f"bench_tasks: task x linkage, targets from the linkage's own {a.design} design")
    print(f"  mechsynth {mechsynth.__version__}, numpy {np.__version__}, python "
          f"{platform.python_version()}, {os.cpu_count()} CPUs, "
          f"{datetime.datetime.now().isoformat(timespec='seconds')}")
    print(f"  command: python {' '.join(argv)}")
    print(f"  lshade with mechsynth run's settings per task (path, curve: "
          f"{algorithm_defaults('path', 'lshade')}), {a.max_evals} evaluations, seeds "
          f"0..{a.seeds - 1}; success: feasible and error <= 1e-8")
    peers = None
    if a.design != "default" and not a.no_peers:
        print("  peers skipped: their rows are written for the default design's targets")
    elif not a.no_peers and any((t, n) in PEER_CELLS for t in tasks for n in names):
        if importlib.util.find_spec("pylinkage") is None:
            print("  peers skipped: pylinkage is not installed (pip install pylinkage==1.3.0) "
                  "— its four-bar motion/function synthesis is not run")
        else:
            sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
            import peer_pylinkage_tasks as peers

            print(f"  peers: pylinkage {peers.version()} four-bar synthesis on the same "
                  "targets; peer rows: solutions returned, best one's error (same figure), "
                  "wall time of its call")
    print(f"{'task':9s} {'linkage':12s} {'D':>3s} {'success':>8s} {'median':>10s} "
          f"{'worst':>10s} {'time [s]':>9s}  error")
    for task in tasks:
        for name in names:
            prob, what = build(task, name, a.design)
            errs, times = [], []
            for seed in range(a.seeds):
                t0 = time.perf_counter()
                settings = {**algorithm_defaults(task, "lshade", prob.dim),
                            "max_evaluations": a.max_evals}
                r = run(prob, get_algorithm("lshade", **settings), seed=seed)
                times.append(time.perf_counter() - t0)
                errs.append(error(task, prob, r))
            ok = sum(e <= 1e-8 for e in errs)
            print(f"{task:9s} {name:12s} {prob.dim:3d} {ok:>4d}/{a.seeds:<3d} "
                  f"{statistics.median(errs):10.2e} {max(errs):10.2e} "
                  f"{statistics.median(times):9.1f}  {what}", flush=True)
            if id(prob) in WIDENED:
                wid = ", ".join(f"{k} [{lo:.3g}, {hi:.3g}]" for k, (lo, hi)
                                in WIDENED[id(prob)].items())
                print(f"            bounds widened to hold the targets' design: {wid}")
            if peers is not None and (task, name) in PEER_CELLS:
                for line in peers.peer_lines(task, prob, what, start=FUNCTION_START):
                    print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
