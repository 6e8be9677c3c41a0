"""The biped with its crank angles solved per point: evaluation throughput and the default run.

Run by hand:  python benchmarks/bench_biped_cranks.py [--baseline SRC] [--run]

Prints designs/s of ``get_problem("biped", cranks="solved").evaluate(X)`` (the
crank angles solved per design and gait point, then every constraint: the default
biped run's hot path) at batch 1, 20 and 300, on two populations:

* ``uniform``: designs uniform in the bounds (most points assemble nowhere);
* ``near``: the Table 6 designs of seed 002 perturbed by 1 % of each range (most
  points assemble, many at a constraint edge: what a run evaluates after its first
  generations, and the costlier case).

Each under the numpy path and the compiled pass (``mechsynth.problems.biped_kernel``,
the same angles to the bit), in one process, with the ratio; with ``--baseline
SRC`` also the same measurement of another source tree (e.g. a worktree of commit
096072e: ``git worktree add /tmp/base 096072e``, then ``--baseline /tmp/base/src``)
in a subprocess right after, on the same designs.  With ``--run`` the wall time
of the default biped run (``mechsynth run biped --no-plot``) of this tree and of
the baseline, alternated.  The machine is noisy: the best of several repeats is
shown, with the load average.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

BATCHES = (1, 20, 300)

#: the measurement, run in this process and in the baseline's (it uses only the API
#: both trees share)
_MEASURE = r"""
import sys, time
import numpy as np
from mechsynth.problems import get_problem

def rate(p, X, repeat):
    p.evaluate(X)
    number = max(1, 600 // X.shape[0])
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            p.evaluate(X)
        best = min(best, (time.perf_counter() - t0) / number)
    return X.shape[0] / best

if __name__ == "__main__":
    p = get_problem("biped", cranks="solved")
    out = []
    for path in sys.argv[2:]:
        X = np.load(path)
        out.append(rate(p, X, int(sys.argv[1])))
    print(" ".join(f"{v:.1f}" for v in out))
"""


def populations(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """The two populations (largest batch; smaller batches are their first rows)."""
    from mechsynth.problems import get_problem
    from mechsynth.problems.biped_data import TABLE6

    p = get_problem("biped", cranks="solved")
    n = max(BATCHES)
    uniform = p.lower + (p.upper - p.lower) * rng.random((n, p.dim))
    base = np.array([[*d["lengths"], d["theta1"], d["theta5"], d["x_ini"]]
                     for d in TABLE6.values()])
    near = base[rng.integers(0, len(base), n)]
    near = np.clip(near + 0.01 * (p.upper - p.lower) * rng.standard_normal((n, p.dim)),
                   p.lower, p.upper)
    return {"uniform": uniform, "near": near}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", metavar="SRC", help="another source tree to time alike")
    ap.add_argument("--repeat", type=int, default=5, help="repeats (the best is shown)")
    ap.add_argument("--run", action="store_true",
                    help="also time the default biped run of this tree (and the baseline's)")
    a = ap.parse_args()
    from mechsynth.kinematics import jit

    ns: dict[str, object] = {}
    exec(compile(_MEASURE, "<measure>", "exec"), ns)  # the same code as the baseline's
    rate = ns["rate"]
    from mechsynth.problems import get_problem

    pops = populations(np.random.default_rng(7))
    print(f"load average: {os.getloadavg()[0]:.2f}")
    backends = ("numpy", "numba") if jit.available() else ("numpy",)
    with tempfile.TemporaryDirectory() as d:
        paths = []
        rows = []
        for name, X in pops.items():
            for b in BATCHES:
                path = os.path.join(d, f"{name}{b}.npy")
                np.save(path, X[:b])
                paths.append(path)
                rows.append((name, b, X[:b]))
        vals: dict[str, list[float]] = {}
        for be in backends:
            jit.set_backend(be)
            p = get_problem("biped", cranks="solved")
            vals[be] = [rate(p, X, a.repeat) for _, _, X in rows]  # type: ignore[operator]
        jit.set_backend(None)
        base = None
        if a.baseline:
            env = {**os.environ, "PYTHONPATH": a.baseline}
            res = subprocess.run([sys.executable, "-c", _MEASURE, str(a.repeat), *paths],
                                 env=env, capture_output=True, text=True, check=True)
            base = [float(v) for v in res.stdout.split()]
    head = f"{'population':<10} {'batch':>5}" + "".join(f" {b:>10}" for b in backends)
    if len(backends) == 2:
        head += f" {'ratio':>6}"
    if base is not None:
        head += f" {'baseline':>10} {'vs base':>8}"
    print(head + "   [designs/s]")
    for i, (name, b, _) in enumerate(rows):
        line = f"{name:<10} {b:>5}" + "".join(f" {vals[be][i]:>10,.0f}" for be in backends)
        if len(backends) == 2:
            line += f" {vals['numba'][i] / vals['numpy'][i]:>6.2f}"
        if base is not None:
            line += f" {base[i]:>10,.0f} {vals[backends[-1]][i] / base[i]:>8.2f}"
        print(line, flush=True)
    if a.run:
        trees = [("this tree", None)] + ([("baseline", a.baseline)] if a.baseline else [])
        for label, src in trees + trees:
            env = dict(os.environ)
            if src:
                env["PYTHONPATH"] = src
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-c", "import sys; from mechsynth.cli import "
                                "main; sys.exit(main(sys.argv[1:]))", "run", "biped",
                                "--no-plot", "--out", out], env=env, check=True,
                               capture_output=True)
                print(f"mechsynth run biped --no-plot ({label}): "
                      f"{time.perf_counter() - t0:.1f} s", flush=True)


if __name__ == "__main__":
    main()
