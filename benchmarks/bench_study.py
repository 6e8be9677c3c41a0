"""Study benchmarks: the cr-sweep preset's wall time, and the per-task overhead of each backend.

Usage::

    python benchmarks/bench_study.py          # full: 40 runs, NP 20 × G 500, serial and 2 workers
    python benchmarks/bench_study.py --quick  # 1 seed a CR value (10 runs) instead of 4

Prints:

* the cr-sweep preset (seed 002: 10 CR values × 4 runs, NP 20, G 500 on the
  biped) wall time, serially and on N local worker processes (goal on a 2-core
  machine: <= 20 s with 2 workers), with the mean time of one run;
* the per-task overhead of each backend — serial, local processes, Dask
  LocalCluster — measured with a trivial task (``abs``), after the pool or
  cluster has started; start-up time separately.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def bench_sweep(quick: bool, workers: int) -> None:
    from mechsynth.study import ProcessExecutor, SerialExecutor, apply_overrides, preset, run_study

    spec = preset("cr-sweep")
    if quick:
        spec = apply_overrides(spec, seeds=1)
    label = "cr-sweep (NP 20, G 500, " + ("1 seed: --quick)" if quick else "4 seeds)")
    print(f"{label}: {spec.n_runs} runs")
    with tempfile.TemporaryDirectory() as tmp:
        for name, make in (("serial", SerialExecutor),
                           (f"{workers} workers", lambda: ProcessExecutor(workers=workers))):
            with make() as ex:
                t0 = time.perf_counter()
                res = run_study(spec, out=Path(tmp) / name.replace(" ", "-"), executor=ex)
                wall = time.perf_counter() - t0
            print(f"  {name:>10}: {wall:7.2f} s wall ({res.ran} runs, "
                  f"{wall / max(res.ran, 1):.3f} s a run), best feasible J "
                  f"{res.best if res.best is not None else '—'}")


def _overhead(ex: object, n: int) -> float:
    t0 = time.perf_counter()
    out = list(ex.map_unordered(abs, list(range(n))))  # type: ignore[attr-defined]
    dt = time.perf_counter() - t0
    assert len(out) == n
    return dt / n


def bench_overhead(n: int, workers: int) -> None:
    from mechsynth.study import ProcessExecutor, SerialExecutor

    print(f"per-task overhead, trivial task, {n} tasks (after start-up):")
    with SerialExecutor() as ex:
        per = statistics.median(_overhead(ex, n) for _ in range(3))
    print(f"  {'serial':>22}: {per * 1e6:9.1f} µs a task")

    t0 = time.perf_counter()
    with ProcessExecutor(workers=workers) as ex:
        list(ex.map_unordered(abs, [0]))  # starts the pool (kept for the next calls)
        start = time.perf_counter() - t0
        per = statistics.median(_overhead(ex, n) for _ in range(3))
    print(f"  {f'{workers} processes':>22}: {per * 1e6:9.1f} µs a task "
          f"(pool start {start:.2f} s)")
    try:
        import distributed  # noqa: F401
    except ImportError:
        print(f"  {'dask local':>22}: skipped (dask[distributed] not installed)")
        return
    from mechsynth.study import DaskExecutor

    t0 = time.perf_counter()
    with DaskExecutor("local", workers=workers) as ex:
        start = time.perf_counter() - t0
        per = statistics.median(_overhead(ex, n) for _ in range(3))
    print(f"  {f'dask local ({workers} workers)':>22}: {per * 1e6:9.1f} µs a task "
          f"(cluster start {start:.2f} s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="1 seed a CR value (10 runs)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tasks", type=int, default=None, help="trivial tasks for the overhead")
    ap.add_argument("--skip-sweep", action="store_true")
    args = ap.parse_args()
    if not args.skip_sweep:
        bench_sweep(args.quick, args.workers)
    bench_overhead(args.tasks or (100 if args.quick else 500), args.workers)


if __name__ == "__main__":
    main()
