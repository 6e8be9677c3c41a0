"""The four-bar's kinematics side by side: mechsynth's two backends, references and peers.

One task, every implementation in the same run (these machines differ by up to
4× from one day to the next, so only the ratios carry over): the library
four-bar's joints and coupler point P at 20 inputs per design, random inputs per
design (a path problem's timing), batch 20 and 1000; designs/s, best of
``--repeat``, and the ratio to the plain-numpy reference:

* ``numpy reference``: a plain vectorised numpy version (``np.cos``/``np.sin``,
  circle intersection, coupler point), what a user would write;
* ``numba reference, 1 / 2 threads``: a straightforward ``prange`` kernel of the
  same maths (~25 lines, ``cos``/``sin`` per input), the practical ceiling for
  this task short of SIMD C;
* ``mechsynth, numpy`` / ``mechsynth, numba 1 / 2 threads``: the compiled
  program (``load_linkage("fourbar").compile()``) under each backend
  (``mechsynth.kinematics.jit``), designs bound per call (the cost a problem
  pays per evaluation);
* ``096072e``: the hand-written four-bar kernels of that commit
  (``fourbar_pose`` + ``coupler_point``), timed in a subprocess on the same
  designs, with ``--baseline SRC`` (``git worktree add /tmp/base 096072e``, then
  ``--baseline /tmp/base/src``);
* ``pylinkage 1.3``: its numba batch simulation (``benchmarks/peer_pylinkage.py``)
  where pylinkage is installed; it turns the crank in equal steps, so it is
  compared with mechsynth on the same equal steps (its own line, its own ratio).

Every implementation is checked against mechsynth's numpy program before it is
timed (largest deviation printed).

Run by hand:  python benchmarks/bench_kernels.py [--repeat N] [--baseline SRC]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import numpy as np

from mechsynth.kinematics import jit
from mechsynth.kinematics.library import load_linkage

POSITIONS = 20


def _rate(fn: Callable[[], object], batch: int, repeat: int) -> float:
    number = max(1, 20000 // batch)
    fn()
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return batch / best


def numpy_reference(c: dict[str, np.ndarray], q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P's x and y (n, p): the four-bar in plain numpy (one column per design variable)."""
    ax, ay = c["x0"], c["y0"]
    dx = ax + c["r1"] * np.cos(c["theta0"])
    dy = ay + c["r1"] * np.sin(c["theta0"])
    bx = ax + c["r2"] * np.cos(q)
    by = ay + c["r2"] * np.sin(q)
    ex, ey = dx - bx, dy - by
    d2 = ex * ex + ey * ey
    d = np.sqrt(d2)
    a = (c["r3"] ** 2 - c["r4"] ** 2 + d2) / (2 * d)
    with np.errstate(invalid="ignore"):
        h = np.sqrt(c["r3"] ** 2 - a * a)
    cx = bx + (a * ex - h * ey) / d
    cy = by + (a * ey + h * ex) / d
    ux, uy = (cx - bx) / c["r3"], (cy - by) / c["r3"]
    return bx + c["rcx"] * ux - c["rcy"] * uy, by + c["rcx"] * uy + c["rcy"] * ux


def _numba_reference() -> Callable[..., None]:
    import numba

    @numba.njit(parallel=True, cache=True, error_model="numpy")
    def kernel(r1, r2, r3, r4, x0, y0, th0, rcx, rcy, q, px, py):  # pragma: no cover
        n, p = q.shape
        for i in numba.prange(n):
            dx = x0[i] + r1[i] * np.cos(th0[i])
            dy = y0[i] + r1[i] * np.sin(th0[i])
            for k in range(p):
                bx = x0[i] + r2[i] * np.cos(q[i, k])
                by = y0[i] + r2[i] * np.sin(q[i, k])
                ex = dx - bx
                ey = dy - by
                d2 = ex * ex + ey * ey
                d = np.sqrt(d2)
                a = (r3[i] * r3[i] - r4[i] * r4[i] + d2) / (2.0 * d)
                h = np.sqrt(r3[i] * r3[i] - a * a)
                cx = bx + (a * ex - h * ey) / d
                cy = by + (a * ey + h * ex) / d
                ux = (cx - bx) / r3[i]
                uy = (cy - by) / r3[i]
                px[i, k] = bx + rcx[i] * ux - rcy[i] * uy
                py[i, k] = by + rcx[i] * uy + rcy[i] * ux

    return kernel


_BASELINE = """
import sys, time, numpy as np
from mechsynth.kinematics.fourbar import coupler_point, fourbar_pose
X = np.load(sys.argv[1]); q = np.load(sys.argv[2]); repeat = int(sys.argv[3])
cols = [X[:, i:i + 1] for i in range(X.shape[1])]
x0, y0, th0, r1, r2, r3, r4, rcx, rcy = cols
def f():
    return coupler_point(fourbar_pose(r1, r2, r3, r4, th0, q, 1, x0, y0), rcx, rcy)
np.save(sys.argv[4], f())
batch = X.shape[0]; number = max(1, 20000 // batch); best = np.inf
for _ in range(repeat):
    t0 = time.perf_counter()
    for _ in range(number):
        f()
    best = min(best, (time.perf_counter() - t0) / number)
print(batch / best)
"""


def _baseline(src: str, X: np.ndarray, q: np.ndarray, repeat: int) -> tuple[float, np.ndarray]:
    with tempfile.TemporaryDirectory() as d:
        np.save(os.path.join(d, "X.npy"), X)
        np.save(os.path.join(d, "q.npy"), q)
        env = {**os.environ, "PYTHONPATH": src}
        out = subprocess.run([sys.executable, "-c", _BASELINE, os.path.join(d, "X.npy"),
                              os.path.join(d, "q.npy"), str(repeat), os.path.join(d, "P.npy")],
                             env=env, capture_output=True, text=True, check=True)
        return float(out.stdout.strip()), np.load(os.path.join(d, "P.npy"))


def _dev(a: np.ndarray, b: np.ndarray) -> float:
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.max(np.abs(a[ok] - b[ok]))) if ok.any() else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--baseline", metavar="SRC", help="source tree of commit 096072e")
    args = ap.parse_args()
    if not jit.available():
        raise SystemExit("numba is not installed: pip install numba")
    prog = load_linkage("fourbar").compile()
    ref_kernel = _numba_reference()
    print(f"load average {os.getloadavg()[0]:.2f}; designs/s at {POSITIONS} random inputs per "
          f"design (best of {args.repeat}); ratio to the numpy reference; max |ΔP| to "
          "mechsynth's numpy program")
    print(f"{'implementation':<30} {'batch':>6} {'designs/s':>12} {'ratio':>7} {'max |ΔP|':>9}")
    for batch in (20, 1000):
        _batch(prog, ref_kernel, batch, args.repeat, args.baseline)
        jit.set_backend(None)


def _batch(prog, ref_kernel, batch: int, repeat: int, baseline: str | None) -> None:
    """Every implementation at one batch size, one line each."""
    import numba

    threads = numba.config.NUMBA_NUM_THREADS
    rng = np.random.default_rng(0)
    x = prog.default_design()
    X = x * (1.0 + 0.02 * rng.uniform(-1, 1, (batch, x.size)))
    X[:, prog.columns.index("theta0")] = 0.02 * rng.uniform(-1, 1, batch)
    q = rng.uniform(0, 2 * np.pi, (batch, POSITIONS))
    cols = {c: X[:, i : i + 1] for i, c in enumerate(prog.columns)}
    flat = {c: np.ascontiguousarray(X[:, i]) for i, c in enumerate(prog.columns)}
    jit.set_backend("numpy")
    m = prog(X, q)
    P0 = m.x["P"] + 1j * m.y["P"]
    rows: list[tuple[str, float, float]] = []

    def mech() -> tuple[np.ndarray, np.ndarray]:
        m = prog(X, q)
        return m.x["P"], m.y["P"]

    def cplx(xy: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        return xy[0] + 1j * xy[1]

    rows.append(("numpy reference", _rate(lambda: numpy_reference(cols, q), batch, repeat),
                 _dev(cplx(numpy_reference(cols, q)), P0)))
    px = np.empty((batch, POSITIONS))
    py = np.empty((batch, POSITIONS))
    args_ref = (flat["r1"], flat["r2"], flat["r3"], flat["r4"], flat["x0"], flat["y0"],
                flat["theta0"], flat["rcx"], flat["rcy"], q, px, py)
    for t in sorted({1, threads}):
        numba.set_num_threads(t)
        r = _rate(lambda: ref_kernel(*args_ref), batch, repeat)
        rows.append((f"numba reference, {t} thread{'s' if t > 1 else ''}", r,
                     _dev(px + 1j * py, P0)))
    numba.set_num_threads(threads)
    rows.append(("mechsynth, numpy", _rate(mech, batch, repeat), 0.0))
    jit.set_backend("numba")
    for t in sorted({1, threads}):
        numba.set_num_threads(t)
        jit._threads = t  # MECHSYNTH_THREADS for this line
        r = _rate(mech, batch, repeat)
        rows.append((f"mechsynth, numba {t} thread{'s' if t > 1 else ''}", r,
                     _dev(cplx(mech()), P0)))
    jit._threads = None
    numba.set_num_threads(threads)
    if baseline:
        r, Pb = _baseline(baseline, X, q, repeat)
        rows.append(("096072e (hand-written)", r, _dev(Pb, P0)))
    ref = rows[0][1]
    for name, r, dev in rows:
        print(f"{name:<30} {batch:>6} {r:>12,.0f} {r / ref:>7.2f} {dev:>9.1e}")
    _peer(prog, X, batch, repeat)


def _peer(prog, X: np.ndarray, batch: int, repeat: int) -> None:
    """pylinkage's batch simulation against mechsynth on equal crank steps."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    try:
        import peer_pylinkage
    except ImportError:
        print(f"{'pylinkage 1.3':<30} {batch:>6} {'(benchmarks/peer_pylinkage.py missing)':>30}")
        return
    if not peer_pylinkage.available():
        print(f"{'pylinkage 1.3':<30} {batch:>6} {'(not installed)':>12}")
        return
    q = 2 * np.pi * np.arange(POSITIONS) / POSITIONS
    designs = {c: np.ascontiguousarray(X[:, i]) for i, c in enumerate(prog.columns)}
    run = peer_pylinkage.fourbar_batch(designs, POSITIONS)
    jit.set_backend("numba")

    def mech() -> np.ndarray:
        m = prog(X, q)
        return m.x["P"] + 1j * m.y["P"]

    rp = _rate(run, batch, repeat)
    rm = _rate(mech, batch, repeat)
    dev = _dev(run(), mech())
    print(f"{'pylinkage 1.3 (equal steps)':<30} {batch:>6} {rp:>12,.0f} {rp / rm:>7.2f} "
          f"{dev:>9.1e}  (ratio to mechsynth numba on the same steps: {rm:,.0f}/s)")


if __name__ == "__main__":
    main()
