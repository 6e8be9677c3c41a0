"""Studies: grids of runs, executed serially, on local processes or on Dask, kept in SQLite.

>>> from mechsynth.study import preset, run_study, write_report
>>> spec = preset("cr-sweep")                      # or load_study("my-study.toml")
>>> outcome = run_study(spec, out="cr-sweep")      # doctest: +SKIP
>>> write_report(spec, out="cr-sweep")             # doctest: +SKIP

Modules: :mod:`~mechsynth.study.spec` (definition, TOML, presets, seeds),
:mod:`~mechsynth.study.executors` (serial / processes / Dask),
:mod:`~mechsynth.study.store` (SQLite), :mod:`~mechsynth.study.stats`
(per-cell statistics, tables, box plot), :mod:`~mechsynth.study.runner`
(the driver), :mod:`~mechsynth.study.cli` (``mechsynth study``, ``mechsynth runs``).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .executors import (
        DaskExecutor,
        Executor,
        ExecutorError,
        ProcessExecutor,
        SerialExecutor,
        TaskError,
        make_executor,
    )
    from .runner import StudyOutcome, plan_tasks, run_study, write_report
    from .spec import (
        PRESETS,
        AlgorithmSpec,
        Cell,
        ProblemSpec,
        StudySpec,
        apply_overrides,
        load_study,
        parse_study,
        preset,
        run_seed,
    )
    from .stats import study_tables
    from .store import Store, StoreMismatch, load_runs
    from .task import RunTask, execute_task

#: public name -> submodule that defines it (imported on first use, so that
#: ``import mechsynth.study.cli`` stays cheap: no executors, store or statistics)
_LAZY: dict[str, str] = {
    **dict.fromkeys(("DaskExecutor", "Executor", "ExecutorError", "ProcessExecutor",
                     "SerialExecutor", "TaskError", "make_executor"), "executors"),
    **dict.fromkeys(("StudyOutcome", "plan_tasks", "run_study", "write_report"), "runner"),
    **dict.fromkeys(("PRESETS", "AlgorithmSpec", "Cell", "ProblemSpec", "StudySpec",
                     "apply_overrides", "load_study", "parse_study", "preset", "run_seed"),
                    "spec"),
    "study_tables": "stats",
    **dict.fromkeys(("Store", "StoreMismatch", "load_runs"), "store"),
    **dict.fromkeys(("RunTask", "execute_task"), "task"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "PRESETS",
    "AlgorithmSpec",
    "Cell",
    "DaskExecutor",
    "Executor",
    "ExecutorError",
    "ProblemSpec",
    "ProcessExecutor",
    "RunTask",
    "SerialExecutor",
    "Store",
    "StoreMismatch",
    "StudyOutcome",
    "StudySpec",
    "TaskError",
    "apply_overrides",
    "execute_task",
    "load_runs",
    "load_study",
    "make_executor",
    "parse_study",
    "plan_tasks",
    "preset",
    "run_seed",
    "run_study",
    "study_tables",
    "write_report",
]
