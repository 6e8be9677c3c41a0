"""Command line of the study layer: ``mechsynth study`` and ``mechsynth runs ...``.

Standalone click objects (:data:`study_command`, :data:`runs_group`) that the
main CLI group registers.  Bad input raises :class:`~mechsynth.errors.UserError`
(one ``error:`` line, exit 2, from the main CLI's ``main``).
"""

from __future__ import annotations

import contextlib
import inspect
import json
import os
import time
from contextlib import closing
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from ..errors import UserError

if TYPE_CHECKING:
    from rich.console import Console

    from .spec import StudySpec

__all__ = ["runs_group", "study_command"]

#: constructor names tried for --population / --generations, in order
_OPTION_NAMES = {
    "population": ("pop_size", "population", "population_size", "NP", "n_pop"),
    "generations": ("generations", "max_generations", "n_generations", "G", "gmax"),
}


def _console(stderr: bool = False, quiet: bool = False) -> Console:
    from ..report.tables import make_console

    return make_console(quiet, stderr)


def load_source(source: str) -> StudySpec:
    """A study file (``*.toml`` or any existing file) or a preset name."""
    from .spec import PRESETS, load_study, preset

    if source in PRESETS:
        return preset(source)
    if source.endswith(".toml") or Path(source).is_file():
        return load_study(source)
    raise UserError(f"'{source}' is neither a study file (FILE.toml) nor a preset "
                    f"({', '.join(PRESETS)})")


def _algorithm_key(name: str, which: str) -> str:
    """The constructor setting of algorithm ``name`` that --population/--generations set."""
    from ..algorithms import ALGORITHMS, get_algorithm

    cls: Any = None
    ref = ALGORITHMS.get(name)
    if isinstance(ref, str):
        from importlib import import_module

        mod, _, attr = ref.partition(":")
        cls = getattr(import_module(mod), attr)
    else:
        cls = type(get_algorithm(name))
    params = inspect.signature(cls).parameters
    for cand in _OPTION_NAMES[which]:
        if cand in params:
            return cand
    raise UserError(f"--{which} does not apply to algorithm '{name}' (its settings: "
                    f"{', '.join(p for p in params if p != 'self')}); use --set algorithm.KEY=...")


def _convenience_sets(spec: StudySpec, population: int | None,
                      generations: int | None) -> list[str]:
    sets: list[str] = []
    for which, value in (("population", population), ("generations", generations)):
        if value is None:
            continue
        keys = {_algorithm_key(a.name, which) for a in spec.algorithms}
        if len(keys) > 1:
            raise UserError(f"--{which}: the study's algorithms name it differently "
                            f"({', '.join(sorted(keys))}); use --set algorithm.KEY=...")
        sets.append(f"algorithm.{keys.pop()}={value}")
    return sets


class StudyProgress:
    """runs done / total, elapsed, ETA and the best feasible objective so far (rich)."""

    def __init__(self, console: Console, name: str, total: int, done: int,
                 best: float | None) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.progress = Progress(
            TextColumn(f"study {name}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("runs"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            TextColumn("best feasible J {task.fields[best]}"),
            console=console,
        )
        self.progress.start()
        self.task = self.progress.add_task("runs", total=total, completed=done,
                                           best=self._fmt(best))

    @staticmethod
    def _fmt(best: float | None) -> str:
        return "—" if best is None else f"{best:.5g}"

    def __call__(self, done: int, total: int, best: float | None, _output: Any) -> None:
        self.progress.update(self.task, completed=done, best=self._fmt(best))

    def close(self) -> None:
        self.progress.stop()


@click.command("study", context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("source", metavar="FILE.toml|PRESET")
@click.option("--out", type=click.Path(file_okay=False), help="Output folder (store, reports).")
@click.option("--resume", is_flag=True,
              help="Continue an interrupted study: run only the runs not yet stored.")
@click.option("--workers", "-j", type=click.IntRange(min=1),
              help="Local worker processes (default: every CPU); with --dask local, workers.")
@click.option("--serial", is_flag=True, help="Run in this process, one run after the other.")
@click.option("--dask", "dask_address", metavar="ADDRESS",
              help="Run on a Dask cluster: tcp://HOST:PORT, or 'local' (127.0.0.1, no dashboard).")
@click.option("--seeds", type=click.IntRange(min=1), help="Runs per grid cell (overrides).")
@click.option("--root-seed", type=click.IntRange(min=0), help="Root seed (overrides).")
@click.option("--population", type=click.IntRange(min=1),
              help="Population size of every algorithm (overrides; a different study).")
@click.option("--generations", type=click.IntRange(min=1),
              help="Generation limit of every algorithm (overrides; a different study).")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a setting: algorithm.KEY=V, problem.KEY=V, seeds=N, root_seed=N "
                   "(V read as TOML). Repeatable.")
@click.option("--dry-run", is_flag=True, help="Show the study and its cells; run nothing.")
@click.option("--show", is_flag=True, help="Print the study as a study file and exit.")
@click.option("--per-run", is_flag=True, help="Also print the per-run table.")
@click.option("--quiet", "-q", is_flag=True, help="No progress display or tables.")
def study_command(source: str, out: str | None, resume: bool,
                  workers: int | None, serial: bool, dask_address: str | None,
                  seeds: int | None, root_seed: int | None, population: int | None,
                  generations: int | None, sets: tuple[str, ...], dry_run: bool, show: bool,
                  per_run: bool, quiet: bool) -> None:
    """Run a study: problems × algorithms × a grid of values × seeds, stored in SQLite.

    \b
    FILE.toml is a study file (see `mechsynth study cr-sweep --show` for one); or a preset:
      cr-sweep  seed 002: DE CR ∈ {0 … 1} × 4 runs, NP 20, G 500, biped (Tables 4/5)
      knee-ga   seed 000: the binary GA on the knee, 3 seeds (--generations/--population
                to shorten it)

    Every finished run is committed to OUT/runs.sqlite at once; after an interruption
    run the same command with --resume (only the missing runs run).  Without --resume a
    store that already holds runs is refused, whichever study they belong to; a store
    of another study is refused with --resume too.  Seeds derive from the root seed and
    each run's place in the grid, so serial, --workers N and --dask give identical runs.
    Reports: OUT/report.md, cells.csv, runs.csv, boxplot.png (+ comparison.csv).
    """
    from .executors import ExecutorError, TaskError, make_executor
    from .runner import run_study, write_report
    from .spec import apply_overrides

    spec = load_source(source)
    extra = _convenience_sets(spec, population, generations)
    if extra or sets or seeds is not None or root_seed is not None:
        spec = apply_overrides(spec, list(sets) + extra, seeds=seeds, root_seed=root_seed)
    if show:
        click.echo(spec.to_toml(), nl=False)
        return
    from .runner import output_dir
    from .spec import validate

    validate(spec)
    out_dir = output_dir(spec, out)
    console = _console(quiet=quiet)
    if dry_run:
        _print_plan(console, spec, out_dir)
        return
    from ..outputs import prepare_output_dir
    from .runner import open_store
    from .store import DEFAULT_NAME

    db = out_dir / DEFAULT_NAME
    dir_existed, db_existed = out_dir.exists(), db.exists()
    prepare_output_dir(out_dir, force=True)  # created and writable before any work
    # the store rules (another study, runs stored without --resume) before any worker starts
    try:
        with closing(open_store(spec, db, resume)) as st:
            done = len(st.done())
    except BaseException:
        _discard_new(out_dir, db, dir_existed, db_existed, spec)
        raise
    try:
        executor = make_executor(serial=serial, workers=workers, dask=dask_address)
    except BaseException:
        _discard_new(out_dir, db, dir_existed, db_existed, spec)
        raise
    progress: StudyProgress | None = None
    err_console = _console(stderr=True, quiet=quiet)
    outcome = None
    t0 = time.perf_counter()
    try:
        if not quiet:
            console.print(f"study {spec.name}: {spec.n_runs} run(s) in {spec.n_cells} "
                          f"cell(s), {done} already stored, on {executor.describe()}; "
                          f"store {db}")
            if done < spec.n_runs:
                progress = StudyProgress(err_console, spec.name, spec.n_runs, done,
                                         _best(db, spec))
        outcome = run_study(spec, out=out_dir, executor=executor, resume=True,
                            progress=progress, check=False)
    except KeyboardInterrupt:
        if progress is not None:
            progress.close()
            progress = None
        n = _count(out_dir, spec)
        click.echo(f"interrupted: {n} of {spec.n_runs} run(s) stored in "
                   f"{out_dir / 'runs.sqlite'}; run the same command with --resume to "
                   "finish", err=True)
        raise click.exceptions.Abort() from None  # exit status 130
    except TaskError as e:
        if progress is not None:
            progress.close()
            progress = None
        n = _count(out_dir, spec)
        t = e.task
        msg = (f"run {t.run} of cell {t.cell} ({t.meta.get('label')}) failed: {e}; "
               f"{n} of {spec.n_runs} run(s) stored; fix the cause and run again with --resume")
        if os.environ.get("MECHSYNTH_DEBUG"):
            msg += "\n" + e.tb
        raise UserError(msg) from None
    except ExecutorError as e:
        if progress is not None:
            progress.close()
            progress = None
        if _discard_new(out_dir, db, dir_existed, db_existed, spec):
            raise UserError(f"{e}; nothing was stored or left behind") from None
        raise UserError(f"{e}; {_count(out_dir, spec)} of {spec.n_runs} run(s) stored; "
                        "run again with --resume to finish") from None
    finally:
        if progress is not None:
            progress.close()
        executor.close()
    files = write_report(spec, out=out_dir)
    if quiet:
        return
    from .stats import print_tables

    print_tables(console, files.tables, title=spec.name, per_run=per_run)
    assert outcome is not None
    console.print(
        f"{outcome.ran} run(s) done in {time.perf_counter() - t0:.1f} s"
        + (f", {outcome.skipped} already stored" if outcome.skipped else "")
        + f"; store {outcome.db}"
    )
    written = [files.markdown, files.cells_csv, files.runs_csv]
    written += [p for p in (files.boxplot, files.published_csv) if p is not None]
    console.print("wrote " + ", ".join(str(p) for p in written))


def _discard_new(out_dir: Path, db: Path, dir_existed: bool, db_existed: bool,
                 spec: StudySpec) -> bool:
    """Remove a store (and folder) this command created if no run got into it.

    A study that fails to start (an unreachable Dask scheduler, a refused store)
    leaves nothing behind.  Returns True if it removed the store.
    """
    if db_existed or not db.exists():
        return False
    try:
        if _count(out_dir, spec) > 0:
            return False
    except Exception:  # an unreadable store is not ours to judge
        return False
    for suffix in ("", "-wal", "-shm", "-journal"):
        Path(f"{db}{suffix}").unlink(missing_ok=True)
    if not dir_existed:
        with contextlib.suppress(OSError):
            out_dir.rmdir()  # only if empty
    return True


def _best(db: Path, spec: StudySpec) -> float | None:
    from .store import Store

    with closing(Store.read(db)) as st:
        row = st.conn.execute(
            "SELECT min(objective) FROM runs WHERE study = ? AND feasible = 1",
            (spec.fingerprint(),),
        ).fetchone()
    return None if row is None or row[0] is None else float(row[0])


def _count(out_dir: Path, spec: StudySpec) -> int:
    from .store import DEFAULT_NAME, Store

    db = out_dir / DEFAULT_NAME
    if not db.exists():
        return 0
    with closing(Store.read(db)) as st:
        return int(st.conn.execute("SELECT count(*) FROM runs WHERE study = ?",
                                   (spec.fingerprint(),)).fetchone()[0])


def _print_plan(console: Console, spec: StudySpec, out_dir: Path) -> None:
    from rich.table import Table

    from .store import DEFAULT_NAME, Store

    console.print(f"study {spec.name} (fingerprint {spec.fingerprint()[:12]}), "
                  f"source {spec.source}")
    if spec.description:
        console.print(spec.description)
    tb = Table(title=f"{spec.n_cells} cell(s) × {spec.seeds} seed(s) = {spec.n_runs} run(s), "
                     f"root seed {spec.root_seed}")
    for h in ("cell", "label", "problem", "algorithm", "settings"):
        tb.add_column(h)
    for c in spec.cells():
        tb.add_row(str(c.index), c.label, c.problem.name, c.algorithm.name,
                   json.dumps(c.algorithm_settings))
    console.print(tb)
    db = out_dir / DEFAULT_NAME
    info = Store.peek(db) if db.exists() else None
    if info is None:
        console.print(f"store {db}: new")
    elif info["fingerprint"] == spec.fingerprint():
        console.print(f"store {db}: {info['done']} run(s) of this study stored "
                      "(--resume runs the rest)")
    else:
        console.print(f"store {db}: holds another study ('{info['name']}'): refused")


# --------------------------------------------------------------------- runs
def _db_path(db: str) -> Path:
    p = Path(db)
    if p.is_dir():
        p = p / "runs.sqlite"
    if not p.exists():
        raise UserError(f"{p}: no such store (pass --db PATH to a runs.sqlite or a study folder)")
    return p


_db_option = click.option(
    "--db", default="runs.sqlite", show_default=True,
    help="The store: a runs.sqlite file or a study output folder.",
)


@click.group("runs", context_settings={"help_option_names": ["-h", "--help"]})
def runs_group() -> None:
    """Inspect and export the runs stored by `mechsynth study`."""


@runs_group.command("list")
@_db_option
@click.option("--json", "as_json", is_flag=True, help="One JSON object per run.")
def runs_list(db: str, as_json: bool) -> None:
    """List the stored runs (id, cell, run, objective, feasibility, Table 4 figures)."""
    from rich.table import Table

    from .stats import fmt
    from .store import Store

    with closing(Store.read(_db_path(db))) as st:
        studies = {s["fingerprint"]: s for s in st.studies()}
        runs = st.runs(full=False)
    if as_json:
        for r in runs:
            click.echo(json.dumps({k: r[k] for k in (
                "id", "cell", "run_index", "cell_label", "params", "problem", "algorithm",
                "objective", "feasible", "evaluations", "wall_time", "population_stats")}))
        return
    console = _console()
    for fp, s in studies.items():
        n = sum(1 for r in runs if r["study"] == fp)
        console.print(f"study {s['name']} ({fp[:12]}): {n} of {s['n_runs']} run(s) stored, "
                      f"{s['n_cells']} cell(s)")
    tb = Table()
    for h in ("id", "cell", "label", "run", "objective", "feasible", "J_best", "INF %",
              "evals", "time [s]", "worker"):
        tb.add_column(h, justify="right")
    for r in runs:
        pop = r.get("population_stats") or {}
        tb.add_row(str(r["id"]), str(r["cell"]), r["cell_label"], str(r["run_index"]),
                   fmt(r["objective"]), fmt(r["feasible"]), fmt(pop.get("J_best")),
                   fmt(pop.get("inf_percent"), "percent"), str(r["evaluations"]),
                   fmt(r["wall_time"], "wall_time"), str(r.get("worker") or ""))
    console.print(tb)


@runs_group.command("show")
@click.argument("run_id", type=int, metavar="ID")
@_db_option
@click.option("--json", "as_json", is_flag=True, help="The whole stored row as JSON.")
def runs_show(run_id: int, db: str, as_json: bool) -> None:
    """Show one stored run: settings, seed, design, metrics, constraints, statistics."""
    from rich.table import Table

    from .stats import fmt
    from .store import Store

    with closing(Store.read(_db_path(db))) as st:
        r = st.get(run_id)
    if r is None:
        raise UserError(f"no run with id {run_id} in {db} (see 'mechsynth runs list')")
    if as_json:
        click.echo(json.dumps(r, indent=2))
        return
    c = _console()
    c.print(f"run {r['id']}: cell {r['cell']} ({r['cell_label']}), run {r['run_index']}")
    c.print(f"problem {r['problem']} {json.dumps(r['problem_settings'])}")
    c.print(f"algorithm {r['algorithm']} {json.dumps(r['algorithm_settings'])}")
    c.print(f"seed: SeedSequence({r['root_seed']}, spawn_key={tuple(r['spawn_key'])}); "
            f"mechsynth {r['version']}; worker {r.get('worker')}")
    c.print(f"objective {fmt(r['objective'])}, feasible {fmt(r['feasible'])}, "
            f"{r['n_violated']} constraint(s) violated; {r['evaluations']} evaluations, "
            f"{r['generations']} generations, {r['wall_time']:.3g} s; {r['message']}")
    cs = r["constraint_summary"]
    if cs.get("violated"):
        names = cs.get("violated_imaginary", []) + cs.get("violated_infeasible", [])
        c.print(f"violated: {', '.join(names)}")
    pop = r["population_stats"]
    if pop:
        c.print("final population: " + ", ".join(f"{k} {fmt(v, k)}" for k, v in pop.items()))
    tb = Table(title="design")
    tb.add_column("variable")
    tb.add_column("value", justify="right")
    unit = (r.get("result") or {}).get("length_unit", "")
    for k, v in r["design"].items():
        tb.add_row(k, f"{v:.6g}")
    c.print(tb)
    if r["metrics"]:
        c.print("metrics: " + ", ".join(f"{k} {fmt(v)}" for k, v in r["metrics"].items())
                + (f" (lengths in {unit})" if unit else ""))
    c.print(f"history: {len(r['history'])} generation record(s)")


@runs_group.command("export")
@_db_option
@click.option("--csv", "csv_path", required=True, type=click.Path(dir_okay=False),
              help="CSV file to write (one row per run, flat columns).")
def runs_export(db: str, csv_path: str) -> None:
    """Export every stored run as a flat CSV (design x.*, metrics metric.*, stats pop.*)."""
    from .stats import write_csv
    from .store import Store, flatten_run

    with closing(Store.read(_db_path(db))) as st:
        rows = [flatten_run(r) for r in st.runs(full=False)]
    write_csv(rows, csv_path)
    click.echo(f"wrote {len(rows)} run(s) to {csv_path}")
