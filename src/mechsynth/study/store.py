"""The study store: one SQLite database per study, every finished run committed at once.

Layout (schema ``mechsynth.store/1``):

``meta``     key/value: schema.
``studies``  one row: fingerprint (primary key), name, definition (JSON), the
             mechsynth version that created it, creation time.
``runs``     one row per finished run, unique on (study, cell, run_index):
             grid cell and its label and parameter values, problem, algorithm,
             every setting (JSON), seed (root + spawn key), mechsynth version,
             final design ({name: value} JSON), objective, feasibility, metrics,
             constraint summary, evaluations, generations, wall time, convergence
             history, population statistics, the whole ``result.json``, worker,
             finish time.

The database runs in WAL mode with ``synchronous=FULL``: a run is on disk when
:meth:`Store.add_run` returns, and a process killed at any moment (``kill -9``)
leaves every committed run intact and no half-written one.

One store holds one study.  A store made for another study (another
fingerprint) is refused: :meth:`Store.open` raises :class:`StoreMismatch`.
"""

from __future__ import annotations

import json
import math
import sqlite3
import time
from contextlib import closing
from pathlib import Path
from typing import Any

from ..errors import UserError

__all__ = ["SCHEMA", "Store", "StoreMismatch", "flatten_run", "load_runs"]

SCHEMA = "mechsynth.store/1"
DEFAULT_NAME = "runs.sqlite"

_DDL = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS studies (
    fingerprint TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    definition TEXT NOT NULL,
    n_cells INTEGER NOT NULL,
    n_runs INTEGER NOT NULL,
    version TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    study TEXT NOT NULL REFERENCES studies(fingerprint),
    cell INTEGER NOT NULL,
    run_index INTEGER NOT NULL,
    cell_label TEXT NOT NULL,
    params TEXT NOT NULL,
    problem TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    problem_settings TEXT NOT NULL,
    algorithm_settings TEXT NOT NULL,
    root_seed INTEGER NOT NULL,
    spawn_key TEXT NOT NULL,
    version TEXT NOT NULL,
    design TEXT NOT NULL,
    objective REAL,
    feasible INTEGER NOT NULL,
    imaginary INTEGER NOT NULL,
    n_violated INTEGER NOT NULL,
    metrics TEXT NOT NULL,
    constraint_summary TEXT NOT NULL,
    evaluations INTEGER NOT NULL,
    generations INTEGER NOT NULL,
    wall_time REAL NOT NULL,
    message TEXT NOT NULL,
    history TEXT NOT NULL,
    population_stats TEXT NOT NULL,
    result TEXT NOT NULL,
    worker TEXT,
    finished REAL NOT NULL,
    UNIQUE (study, cell, run_index)
);
"""

#: columns holding JSON text
JSON_COLUMNS = (
    "params", "problem_settings", "algorithm_settings", "spawn_key", "design", "metrics",
    "constraint_summary", "history", "population_stats", "result",
)


class StoreMismatch(UserError):
    """The store belongs to another study."""


def _dumps(v: Any) -> str:
    from ..run import jsonable

    return json.dumps(jsonable(v), allow_nan=False, separators=(",", ":"))


def _num(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def constraint_summary(constraints: list[dict[str, Any]]) -> dict[str, Any]:
    """Count and names of the constraints a design violates, by kind."""
    violated = [c for c in constraints if not c.get("met", True)]
    return {
        "total": len(constraints),
        "violated": len(violated),
        "violated_imaginary": [c["name"] for c in violated if c.get("kind") == "imaginary"],
        "violated_infeasible": [c["name"] for c in violated if c.get("kind") != "imaginary"],
    }


class Store:
    """A study's SQLite store (one writer: the study driver).

    Use :meth:`open` (creates or checks the study row) or :meth:`read` (read-only
    access, any study).
    """

    def __init__(self, path: str | Path, conn: sqlite3.Connection) -> None:
        self.path = Path(path)
        self.conn = conn
        self.fingerprint: str | None = None

    # ----------------------------------------------------------------- opening
    @staticmethod
    def _connect(path: Path, readonly: bool = False) -> sqlite3.Connection:
        # "readonly" opens an existing file without creating one (mode=rw: a WAL
        # database needs its -shm file writable even to read)
        if readonly:
            if not path.exists():
                raise UserError(f"{path}: no such store (run a study first, or pass --db)")
            conn = sqlite3.connect(f"file:{path}?mode=rw", uri=True, timeout=30)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(path, timeout=30)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=FULL")
        conn.row_factory = sqlite3.Row
        return conn

    @classmethod
    def read(cls, path: str | Path) -> Store:
        """Open an existing store for reading."""
        path = Path(path)
        try:
            conn = cls._connect(path, readonly=True)
            conn.execute("SELECT count(*) FROM runs").fetchone()
        except sqlite3.DatabaseError as e:
            raise UserError(f"{path}: not a mechsynth study store ({e})") from None
        return cls(path, conn)

    @classmethod
    def peek(cls, path: str | Path) -> dict[str, Any] | None:
        """The study row of an existing store (fingerprint, name, run count), or None.

        None also for an SQLite file without the store's tables yet (just created).
        """
        path = Path(path)
        if not path.exists():
            return None
        try:
            conn = cls._connect(path, readonly=True)
            with closing(conn):
                tables = {r[0] for r in conn.execute(
                    "SELECT name FROM sqlite_master WHERE type = 'table'")}
                if not {"studies", "runs"} <= tables:
                    return None
                row = conn.execute("SELECT * FROM studies").fetchone()
                if row is None:
                    return None
                n = conn.execute(
                    "SELECT count(*) FROM runs WHERE study = ?", (row["fingerprint"],)
                ).fetchone()[0]
        except sqlite3.DatabaseError as e:
            raise UserError(f"{path}: not a mechsynth study store ({e})") from None
        return {**dict(row), "definition": json.loads(row["definition"]), "done": n}

    @classmethod
    def open(
        cls,
        path: str | Path,
        fingerprint: str,
        name: str,
        definition: dict[str, Any],
        n_cells: int,
        n_runs: int,
    ) -> Store:
        """Open (or create) the store of the study ``fingerprint`` for writing.

        Raises
        ------
        StoreMismatch
            If the store holds another study.
        """
        from .. import __version__

        path = Path(path)
        try:
            conn = cls._connect(path)
            conn.executescript(_DDL)
        except sqlite3.DatabaseError as e:
            raise UserError(f"{path}: not a mechsynth study store ({e})") from None
        st = cls(path, conn)
        problem: UserError | None = None
        with conn:
            conn.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)", (SCHEMA,))
            schema = conn.execute("SELECT value FROM meta WHERE key='schema'").fetchone()[0]
            others = conn.execute(
                "SELECT fingerprint, name FROM studies WHERE fingerprint != ?", (fingerprint,)
            ).fetchall()
            if schema != SCHEMA:
                problem = UserError(
                    f"{path}: store schema {schema!r}, this mechsynth reads {SCHEMA!r}"
                )
            elif others:
                o = others[0]
                problem = StoreMismatch(
                    f"{path} holds runs of another study ('{o['name']}', fingerprint "
                    f"{o['fingerprint'][:12]}), not of '{name}' ({fingerprint[:12]}); "
                    "pass another --out (or --db) for this study"
                )
            else:
                conn.execute(
                    "INSERT OR IGNORE INTO studies VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (fingerprint, name, _dumps(definition), n_cells, n_runs, __version__,
                     time.time()),
                )
        if problem is not None:
            conn.close()
            raise problem
        st.fingerprint = fingerprint
        return st

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ----------------------------------------------------------------- writing
    def add_run(
        self,
        cell: int,
        run_index: int,
        cell_label: str,
        params: dict[str, Any],
        root_seed: int,
        output: dict[str, Any],
    ) -> int | None:
        """Commit one finished run (``output`` as returned by ``execute_task``).

        Returns the new row id, or None if this (cell, run) was already stored
        (the unique key keeps a run from being stored twice).
        """
        if self.fingerprint is None:
            raise RuntimeError("store opened read-only")
        r = output["result"]
        row = (
            self.fingerprint, cell, run_index, cell_label, _dumps(params),
            r["problem"], r["algorithm"], _dumps(r.get("problem_settings", {})),
            _dumps(r.get("algorithm_settings", {})), int(root_seed),
            _dumps(r.get("spawn_key", [])), str(r.get("version", "")),
            _dumps(r.get("design", {})), _num(r.get("objective")), int(bool(r.get("feasible"))),
            int(bool(r.get("imaginary"))), int(r.get("n_violated", 0)),
            _dumps(r.get("metrics", {})), _dumps(constraint_summary(r.get("constraints", []))),
            int(r.get("evaluations", 0)), int(r.get("generations", 0)),
            float(r.get("wall_time", 0.0)), str(r.get("message", "")),
            _dumps(r.get("history", [])), _dumps(output.get("population_stats", {})),
            _dumps(r), output.get("worker"), float(output.get("finished", time.time())),
        )
        with self.conn:
            cur = self.conn.execute(
                f"INSERT INTO runs ({', '.join(_COLUMNS)}) VALUES "
                f"({', '.join('?' * len(_COLUMNS))}) "
                "ON CONFLICT (study, cell, run_index) DO NOTHING",
                row,
            )
        return int(cur.lastrowid) if cur.rowcount == 1 else None

    # ----------------------------------------------------------------- reading
    def done(self) -> set[tuple[int, int]]:
        """(cell, run_index) of every stored run of this store's study."""
        rows = self.conn.execute(
            "SELECT cell, run_index FROM runs WHERE study = ?", (self.fingerprint,)
        ).fetchall()
        return {(int(r[0]), int(r[1])) for r in rows}

    def studies(self) -> list[dict[str, Any]]:
        return [
            {**dict(r), "definition": json.loads(r["definition"])}
            for r in self.conn.execute("SELECT * FROM studies ORDER BY created")
        ]

    def runs(self, study: str | None = None, full: bool = True) -> list[dict[str, Any]]:
        """Every stored run (JSON columns decoded), ordered by cell and run index."""
        cols = "*" if full else ", ".join(c for c in ("id", *_COLUMNS) if c not in
                                          ("history", "result"))
        sql = f"SELECT {cols} FROM runs"
        args: tuple[Any, ...] = ()
        if study is not None:
            sql += " WHERE study = ?"
            args = (study,)
        sql += " ORDER BY study, cell, run_index"
        return [_decode(r) for r in self.conn.execute(sql, args)]

    def get(self, run_id: int) -> dict[str, Any] | None:
        r = self.conn.execute("SELECT * FROM runs WHERE id = ?", (run_id,)).fetchone()
        return _decode(r) if r is not None else None

    def count(self) -> int:
        return int(self.conn.execute("SELECT count(*) FROM runs").fetchone()[0])


_COLUMNS = (
    "study", "cell", "run_index", "cell_label", "params", "problem", "algorithm",
    "problem_settings", "algorithm_settings", "root_seed", "spawn_key", "version", "design",
    "objective", "feasible", "imaginary", "n_violated", "metrics", "constraint_summary",
    "evaluations", "generations", "wall_time", "message", "history", "population_stats",
    "result", "worker", "finished",
)


def _decode(row: sqlite3.Row) -> dict[str, Any]:
    d = dict(row)
    for k in JSON_COLUMNS:
        if k in d and isinstance(d[k], str):
            d[k] = json.loads(d[k])
    for k in ("feasible", "imaginary"):
        if k in d:
            d[k] = bool(d[k])
    return d


def flatten_run(r: dict[str, Any]) -> dict[str, Any]:
    """One run as a flat record of scalars (CSV / DataFrame row).

    Grid values become ``param.KEY``, settings ``problem.KEY`` / ``algorithm.KEY``
    (non-scalars as JSON), the design ``x.NAME``, metrics ``metric.NAME``,
    population statistics ``pop.NAME``.
    """

    def scalar(v: Any) -> Any:
        return v if v is None or isinstance(v, str | int | float | bool) else json.dumps(v)

    out: dict[str, Any] = {
        "id": r.get("id"),
        "study": r.get("study"),
        "cell": r.get("cell"),
        "run_index": r.get("run_index"),
        "cell_label": r.get("cell_label"),
        "problem": r.get("problem"),
        "algorithm": r.get("algorithm"),
        "root_seed": r.get("root_seed"),
        "spawn_key": json.dumps(r.get("spawn_key")),
        "version": r.get("version"),
        "objective": r.get("objective"),
        "feasible": r.get("feasible"),
        "imaginary": r.get("imaginary"),
        "n_violated": r.get("n_violated"),
        "evaluations": r.get("evaluations"),
        "generations": r.get("generations"),
        "wall_time": r.get("wall_time"),
        "message": r.get("message"),
        "worker": r.get("worker"),
        "finished": r.get("finished"),
    }
    for k, v in (r.get("params") or {}).items():
        out[f"param.{k}"] = scalar(v)
    for k, v in (r.get("population_stats") or {}).items():
        out[f"pop.{k}"] = scalar(v)
    for k, v in (r.get("metrics") or {}).items():
        out[f"metric.{k}"] = scalar(v)
    for k, v in (r.get("design") or {}).items():
        out[f"x.{k}"] = v
    for k, v in (r.get("problem_settings") or {}).items():
        out[f"problem.{k}"] = scalar(v)
    for k, v in (r.get("algorithm_settings") or {}).items():
        out[f"algorithm.{k}"] = scalar(v)
    cs = r.get("constraint_summary") or {}
    out["constraints_violated"] = cs.get("violated")
    return out


def load_runs(db: str | Path, study: str | None = None) -> Any:
    """Every run of a store as a ``pandas.DataFrame`` (one row per run, see :func:`flatten_run`).

    pandas is optional: ``pip install pandas``.
    """
    try:
        import pandas as pd
    except ImportError:
        raise UserError("load_runs needs pandas: pip install pandas "
                        "(or use 'mechsynth runs export --csv FILE')") from None
    with closing(Store.read(db)) as st:
        rows = [flatten_run(r) for r in st.runs(study)]
    return pd.DataFrame.from_records(rows)
