"""The study driver: validate, open the store, run what is missing, commit each run at once.

Resuming.  The store's unique key (study fingerprint, cell, run index) and the
seeds' dependence on the grid position alone make a resumed study exactly the
study that would have run uninterrupted: ``resume=True`` skips every stored
run, runs the others, and a run is never stored twice.

Without ``resume``: a store that holds another study is refused (pass another
output folder); a store that already holds runs of *the same* study is refused
too, with the count of stored runs and a pointer to ``--resume`` — a study is
never silently continued, redone or overwritten.  An existing store of the same
study with no run yet is simply used.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from .executors import Executor, ProcessExecutor
from .spec import StudySpec, validate
from .store import DEFAULT_NAME, Store, StoreMismatch
from .task import RunTask, execute_task, registry_ref

__all__ = ["ReportFiles", "StudyOutcome", "output_dir", "plan_tasks", "run_study", "write_report"]

#: called after each committed run with (done, total, best feasible objective or None, row)
ProgressFn = Callable[[int, int, float | None, dict[str, Any]], None]


@dataclass
class StudyOutcome:
    """What a call of :func:`run_study` did."""

    spec: StudySpec
    out: Path
    db: Path
    total: int
    skipped: int
    ran: int
    wall_time: float
    executor: str
    best: float | None
    run_ids: list[int] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return self.skipped + self.ran >= self.total


def output_dir(spec: StudySpec, out: str | Path | None = None) -> Path:
    """The study's output folder: ``out``, else the spec's ``out``, else ``out/<name>``.

    ``out/`` is the one default place of every command's output
    (:data:`mechsynth.outputs.DEFAULT_ROOT`).
    """
    from ..outputs import DEFAULT_ROOT

    return Path(out or spec.out or DEFAULT_ROOT / spec.name)


def plan_tasks(spec: StudySpec) -> list[RunTask]:
    """Every run of the study as a task, in grid order (cell, then run index)."""
    tasks = []
    for cell in spec.cells():
        pref = registry_ref("problem", cell.problem.name)
        aref = registry_ref("algorithm", cell.algorithm.name)
        for k in range(spec.seeds):
            tasks.append(
                RunTask(
                    cell=cell.index,
                    run=k,
                    problem=cell.problem.name,
                    problem_settings=cell.problem_settings,
                    algorithm=cell.algorithm.name,
                    algorithm_settings=cell.algorithm_settings,
                    root_seed=spec.root_seed,
                    problem_ref=pref,
                    algorithm_ref=aref,
                    meta={"label": cell.label, "params": cell.params},
                )
            )
    return tasks


def open_store(spec: StudySpec, db: Path, resume: bool) -> Store:
    """Open the study's store, applying the resume rules of this module."""
    fp = spec.fingerprint()
    info = Store.peek(db) if db.exists() else None
    if info is not None and info["fingerprint"] != fp:
        what = "--resume refused: " if resume else ""
        raise StoreMismatch(
            f"{what}{db} holds another study ('{info['name']}', fingerprint "
            f"{info['fingerprint'][:12]}, {info['done']} run(s)), not '{spec.name}' "
            f"({fp[:12]}); the definitions differ, so the runs cannot be mixed — "
            "pass another --out for this study"
        )
    if info is not None and not resume and info["done"] > 0:
        raise UserError(
            f"{db} already holds {info['done']} of {spec.n_runs} run(s) of study "
            f"'{spec.name}'; pass --resume to run the missing ones (stored runs are kept), "
            "or another --out to start afresh"
        )
    return Store.open(db, fp, spec.name, spec.to_dict(), spec.n_cells, spec.n_runs)


def run_study(
    spec: StudySpec,
    out: str | Path | None = None,
    executor: Executor | None = None,
    resume: bool = False,
    db: str | Path | None = None,
    progress: ProgressFn | None = None,
    check: bool = True,
) -> StudyOutcome:
    """Run every missing run of ``spec`` and commit each to the store as it finishes.

    Parameters
    ----------
    spec : StudySpec
    out : path, optional
        Output folder (default :func:`output_dir`); holds the store, ``study.toml``
        and ``study.json``.
    executor : Executor, optional
        Where runs execute (default: local processes on every CPU).  Not closed here.
    resume : bool
        Skip stored runs (see the module docstring for the rules).
    db : path, optional
        The store (default ``OUT/runs.sqlite``).
    progress : callable, optional
        Called after each committed run.
    check : bool
        Build every cell's problem and algorithm first, so bad settings fail
        before any run starts.

    Raises
    ------
    UserError
        Bad settings, or a store that belongs to another study / already holds runs.
    TaskError
        A run raised (runs committed so far stay; ``resume`` finishes the study).
    """
    if check:
        validate(spec)
    out_dir = output_dir(spec, out)
    db_path = Path(db) if db is not None else out_dir / DEFAULT_NAME
    store = open_store(spec, db_path, resume)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "study.toml").write_text(spec.to_toml())
        (out_dir / "study.json").write_text(json.dumps(spec.to_dict(), indent=2) + "\n")
        done = store.done()
        tasks = [t for t in plan_tasks(spec) if t.key not in done]
        best = _best_so_far(store)
        outcome = StudyOutcome(
            spec=spec, out=out_dir, db=db_path, total=spec.n_runs, skipped=len(done), ran=0,
            wall_time=0.0, executor="", best=best,
        )
        if not tasks:
            return outcome
        own = executor is None
        ex = executor or ProcessExecutor()
        outcome.executor = ex.describe()
        t0 = time.perf_counter()
        try:
            for task, output in ex.map_unordered(execute_task, tasks):
                rid = store.add_run(task.cell, task.run, task.meta["label"],
                                    task.meta["params"], task.root_seed, output)
                outcome.ran += 1
                if rid is not None:
                    outcome.run_ids.append(rid)
                r = output["result"]
                obj = r.get("objective")
                if r.get("feasible") and obj is not None and (best is None or obj < best):
                    best = float(obj)
                outcome.best = best
                outcome.wall_time = time.perf_counter() - t0
                if progress is not None:
                    progress(len(done) + outcome.ran, spec.n_runs, best, output)
        finally:
            outcome.wall_time = time.perf_counter() - t0
            if own:
                ex.close()
        return outcome
    finally:
        store.close()


def _best_so_far(store: Store) -> float | None:
    row = store.conn.execute(
        "SELECT min(objective) FROM runs WHERE study = ? AND feasible = 1 "
        "AND objective IS NOT NULL",
        (store.fingerprint,),
    ).fetchone()
    return None if row is None or row[0] is None else float(row[0])


@dataclass
class ReportFiles:
    """Files written by :func:`write_report`."""

    tables: Any
    cells_csv: Path
    runs_csv: Path
    markdown: Path
    boxplot: Path | None
    published_csv: Path | None = None


def write_report(spec: StudySpec, out: str | Path | None = None,
                 db: str | Path | None = None) -> ReportFiles:
    """Statistics of the stored runs: ``cells.csv``, ``runs.csv``, ``report.md``, ``boxplot.png``.

    With a published table (``report.published``), ``comparison.csv`` too.
    """
    from contextlib import closing

    from .stats import boxplot, study_tables, write_csv, write_markdown

    out_dir = output_dir(spec, out)
    db_path = Path(db) if db is not None else out_dir / DEFAULT_NAME
    with closing(Store.read(db_path)) as st:
        runs = st.runs(spec.fingerprint(), full=False)
    tables = study_tables(runs, metrics=spec.metrics, cells=spec.cells(),
                          published=spec.published)
    notes = [
        f"Study '{spec.name}', fingerprint {spec.fingerprint()[:12]}: {len(runs)} of "
        f"{spec.n_runs} run(s) stored ({spec.n_cells} cell(s) × {spec.seeds} seed(s), "
        f"root seed {spec.root_seed}).",
    ]
    if spec.description:
        notes.insert(0, spec.description)
    title = f"Study {spec.name}"
    files = ReportFiles(
        tables=tables,
        cells_csv=write_csv(tables.cells, out_dir / "cells.csv"),
        runs_csv=write_csv(tables.runs, out_dir / "runs.csv"),
        markdown=write_markdown(tables, out_dir / "report.md", title=title, notes=notes),
        boxplot=boxplot(tables, out_dir / "boxplot.png", title=title),
    )
    if tables.comparison:
        files.published_csv = write_csv(tables.comparison, out_dir / "comparison.csv")
    return files
