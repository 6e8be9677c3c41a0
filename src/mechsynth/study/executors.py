"""Where a study's runs execute: serially, on local processes, or on a Dask cluster.

All three share one small interface, :class:`Executor`: ``map_unordered(fn, tasks)``
yields ``(task, result)`` pairs as runs finish, in whatever order they finish.
A task is always one whole run, never a single evaluation, so the per-task
overhead (measured by ``benchmarks/bench_study.py``) is negligible next to a run.

* :class:`SerialExecutor` — in this process, in order.
* :class:`ProcessExecutor` — a :class:`concurrent.futures.ProcessPoolExecutor`
  (forkserver context where available, else spawn); a pool broken by a dead
  worker is restarted and the unfinished runs resubmitted (a few times).
* :class:`DaskExecutor` — a Dask distributed cluster (``tcp://HOST:PORT``) or a
  LocalCluster started on 127.0.0.1 without dashboard (``"local"``).  Dask
  reschedules the runs of a lost worker on the others.  Dask is an optional
  extra: ``pip install "mechsynth[dask]"``.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
import traceback
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, ClassVar, TypeVar

from ..errors import UserError

__all__ = [
    "DaskExecutor",
    "Executor",
    "ExecutorError",
    "ProcessExecutor",
    "SerialExecutor",
    "TaskError",
    "cpu_count",
    "make_executor",
]

T = TypeVar("T")


class TaskError(RuntimeError):
    """A task raised: carries the task and the worker's traceback text."""

    def __init__(self, task: Any, error: BaseException | str, tb: str = "") -> None:
        self.task = task
        self.error = error
        self.tb = tb
        super().__init__(f"{type(error).__name__ if not isinstance(error, str) else 'error'}: "
                         f"{error}")


class ExecutorError(RuntimeError):
    """The execution backend itself failed (workers keep dying, cluster gone)."""


def cpu_count() -> int:
    """CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Executor(ABC):
    """Runs tasks (whole runs) and yields their results as they finish."""

    name: ClassVar[str] = "executor"

    #: number of tasks that can run at once
    workers: int = 1

    @abstractmethod
    def map_unordered(
        self, fn: Callable[[T], Any], tasks: Sequence[T]
    ) -> Iterator[tuple[T, Any]]:
        """Yield ``(task, fn(task))`` for every task, in completion order.

        Raises
        ------
        TaskError
            When ``fn`` raised for a task (the remaining tasks are cancelled).
        ExecutorError
            When the backend cannot go on.
        """

    def describe(self) -> str:
        """A short human description (``"2 processes"``)."""
        return self.name

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release workers / connections."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialExecutor(Executor):
    """Runs every task in this process, one after the other, in order."""

    name = "serial"

    def map_unordered(
        self, fn: Callable[[T], Any], tasks: Sequence[T]
    ) -> Iterator[tuple[T, Any]]:
        for t in tasks:
            try:
                res = fn(t)
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as e:
                raise TaskError(t, e, traceback.format_exc()) from e
            yield t, res

    def describe(self) -> str:
        return "serial (this process)"


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie — dead, not yet reaped — does not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's process
        return True
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):  # no /proc: trust kill(0)
        return True


def _watch_driver(driver: int, interval: float = 0.2) -> None:
    while True:
        time.sleep(interval)
        if not _alive(driver):
            os._exit(1)


def _worker_init(driver: int) -> None:
    """Worker start-up: ignore Ctrl-C, and exit when the driver process is gone.

    Ctrl-C goes to the whole process group; the driver decides what to do.  A
    driver killed with SIGKILL cannot stop its workers (and a forkserver keeps
    running while its children hold its pipe), so a watchdog thread ends the
    orphan within a fraction of a second instead of letting it run for nobody.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_driver, args=(driver,), daemon=True,
                     name="mechsynth-driver-watch").start()


class _Wrapped:
    """Picklable wrapper returning (ok, value, traceback) instead of raising."""

    def __init__(self, fn: Callable[[Any], Any]) -> None:
        self.fn = fn

    def __call__(self, task: Any) -> tuple[bool, Any, str]:
        try:
            return True, self.fn(task), ""
        except BaseException as e:
            return False, f"{type(e).__name__}: {e}", traceback.format_exc()


class ProcessExecutor(Executor):
    """Local worker processes (``concurrent.futures``, forkserver or spawn context).

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: every CPU this process may use).
    context : str, optional
        Multiprocessing start method; default forkserver where available, else spawn
        (never fork: a forked numpy/BLAS process can hang).
    max_restarts : int
        How many times a pool broken by a dead worker is replaced before giving up.
    """

    name = "processes"

    def __init__(
        self, workers: int | None = None, context: str | None = None, max_restarts: int = 3
    ) -> None:
        if workers is not None and workers < 1:
            raise UserError(f"--workers must be >= 1, got {workers}")
        self.workers = workers or cpu_count()
        methods = multiprocessing.get_all_start_methods()
        self.context = context or ("forkserver" if "forkserver" in methods else "spawn")
        self.max_restarts = max_restarts
        self.restarts = 0
        self._pool: ProcessPoolExecutor | None = None

    def describe(self) -> str:
        return f"{self.workers} local process{'es' if self.workers != 1 else ''}"

    def _new_pool(self, n: int) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=n,
            mp_context=multiprocessing.get_context(self.context),
            initializer=_worker_init,
            initargs=(os.getpid(),),
        )

    def map_unordered(
        self, fn: Callable[[T], Any], tasks: Sequence[T]
    ) -> Iterator[tuple[T, Any]]:
        """See :meth:`Executor.map_unordered`.

        The pool starts on the first call and is kept for the next ones; it is
        torn down (running tasks killed) when a task fails, when the caller stops
        early (Ctrl-C, an exception while handling a result), and by :meth:`close`.
        """
        pending: dict[int, T] = dict(enumerate(tasks))
        wrapped = _Wrapped(fn)
        while pending:
            if self._pool is None:
                self._pool = self._new_pool(self.workers)
            futs: dict[Future, int] = {
                self._pool.submit(wrapped, t): i for i, t in pending.items()
            }
            broken = False
            finished = False
            try:
                not_done = set(futs)
                while not_done and not broken:
                    done, not_done = wait(not_done, return_when=FIRST_COMPLETED)
                    for fut in done:
                        try:
                            ok, value, tb = fut.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        i = futs[fut]
                        if not ok:
                            raise TaskError(pending[i], value, tb)
                        yield pending.pop(i), value
                if broken:
                    # keep what did finish before the pool broke
                    for fut, i in futs.items():
                        if i in pending and fut.done() and not fut.cancelled():
                            try:
                                ok, value, tb = fut.result()
                            except BrokenProcessPool:
                                continue
                            if ok:
                                yield pending.pop(i), value
                    self.restarts += 1
                    if self.restarts > self.max_restarts:
                        raise ExecutorError(
                            f"worker processes died {self.restarts} times "
                            f"({len(pending)} run(s) unfinished); giving up"
                        )
                else:
                    finished = True
            finally:
                if not finished:
                    self._shutdown()

    def _shutdown(self) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        # a run in progress would otherwise keep its worker busy after we stop
        # (interrupt, error); every finished run has been yielded by now.
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)

    def close(self) -> None:
        self._shutdown()


class DaskExecutor(Executor):
    """A Dask distributed cluster: an existing scheduler or a local one.

    Parameters
    ----------
    address : str
        ``"tcp://HOST:PORT"`` of a running scheduler, or ``"local"`` to start a
        ``LocalCluster`` on 127.0.0.1 with no dashboard.
    workers : int, optional
        Worker processes of a local cluster (default: every CPU).  Ignored for
        an existing scheduler.
    connect_timeout : float
        Seconds to wait for an existing scheduler before reporting it unreachable.
    """

    name = "dask"

    def __init__(
        self, address: str = "local", workers: int | None = None, connect_timeout: float = 5.0
    ) -> None:
        try:
            import distributed
        except ImportError:
            raise UserError(
                "--dask needs Dask distributed: pip install 'mechsynth[dask]' "
                "(or 'dask[distributed]')"
            ) from None
        import logging

        self.address = address
        self._cluster: Any = None
        if address == "local":
            n = workers or cpu_count()
            self._cluster = distributed.LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            self.client = distributed.Client(self._cluster)
        else:
            if "://" not in address:
                raise UserError(
                    f"--dask {address!r}: expected 'local' or a scheduler address tcp://HOST:PORT"
                )
            try:
                self.client = distributed.Client(address, timeout=f"{connect_timeout}s")
            except (OSError, TimeoutError) as e:
                raise UserError(
                    f"cannot reach the Dask scheduler at {address} within "
                    f"{connect_timeout:g} s ({type(e).__name__}: {e})"
                ) from None
        self.workers = max(len(self.client.scheduler_info().get("workers", {})), 1)

    def describe(self) -> str:
        where = "local Dask cluster" if self.address == "local" else f"Dask at {self.address}"
        return f"{where} ({self.workers} worker{'s' if self.workers != 1 else ''})"

    def map_unordered(
        self, fn: Callable[[T], Any], tasks: Sequence[T]
    ) -> Iterator[tuple[T, Any]]:
        import distributed

        wrapped = _Wrapped(fn)
        futs = [self.client.submit(wrapped, t, pure=False) for t in tasks]
        index = {f.key: i for i, f in enumerate(futs)}
        try:
            for fut in distributed.as_completed(futs):
                t = tasks[index[fut.key]]
                if fut.status == "error":
                    exc = fut.exception()
                    raise ExecutorError(f"Dask could not run a task: {type(exc).__name__}: {exc}")
                if fut.status == "cancelled":
                    raise ExecutorError("Dask cancelled a task (scheduler or workers lost?)")
                ok, value, tb = fut.result()
                if not ok:
                    raise TaskError(t, value, tb)
                yield t, value
                fut.release()
        finally:
            pending = [f for f in futs if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self._cluster is not None:
                self._cluster.close()
                self._cluster = None


def make_executor(
    serial: bool = False, workers: int | None = None, dask: str | None = None
) -> Executor:
    """The executor for the CLI's options: ``--serial``, ``--workers N``, ``--dask ADDR``."""
    if serial and dask:
        raise UserError("--serial and --dask exclude each other")
    if dask:
        return DaskExecutor(dask, workers=workers)
    if serial or workers == 1:
        return SerialExecutor()
    return ProcessExecutor(workers=workers)
