"""The SQLite store: what a run row holds, unique runs, refusal of other studies, export."""

from __future__ import annotations

import csv
import json
import sqlite3
from pathlib import Path

import pytest
from click.testing import CliRunner

from mechsynth.errors import UserError
from mechsynth.study import SerialExecutor, Store, StoreMismatch, load_study, run_study
from mechsynth.study.cli import runs_group
from mechsynth.study.runner import plan_tasks
from mechsynth.study.task import execute_task
from test_study_fakes import register, study_toml


@pytest.fixture(autouse=True)
def _fakes(monkeypatch: pytest.MonkeyPatch) -> None:
    register(monkeypatch)


@pytest.fixture()
def spec(tmp_path: Path):
    p = tmp_path / "s.toml"
    p.write_text(study_toml())
    return load_study(p)


def test_run_row_holds_everything(tmp_path: Path, spec) -> None:
    out = tmp_path / "out"
    res = run_study(spec, out=out, executor=SerialExecutor())
    assert res.ran == 4 and res.skipped == 0 and res.complete
    db = out / "runs.sqlite"
    conn = sqlite3.connect(db)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    conn.close()
    with Store.read(db) as st:
        runs = st.runs()
        (study,) = st.studies()
    assert study["fingerprint"] == spec.fingerprint() and study["name"] == "fake-study"
    assert study["definition"]["grid"] == [["problem.shift", [0.2, 0.5]]]
    assert [(r["cell"], r["run_index"]) for r in runs] == [(0, 0), (0, 1), (1, 0), (1, 1)]
    r = runs[2]
    assert r["params"] == {"problem.shift": 0.5} and r["cell_label"] == "shift=0.5"
    assert r["problem"] == "fake" and r["algorithm"] == "fakesearch"
    assert r["problem_settings"] == {"shift": 0.5, "limit": 1.5}
    assert r["algorithm_settings"] == {"pop_size": 8, "generations": 5, "sigma": 0.1}
    assert r["root_seed"] == 7 and r["spawn_key"] == [1, 0]
    assert set(r["design"]) == {"a", "b", "c"}
    assert r["evaluations"] == 48 and r["generations"] == 5 and r["wall_time"] > 0
    assert len(r["history"]) == 6 and r["history"][-1]["gen"] == 5
    assert set(r["metrics"]) == {"d_mean", "d_std", "rms"}
    assert r["constraint_summary"]["total"] == 2
    assert r["population_stats"]["n"] == 8
    assert r["result"]["design"] == r["design"] and r["version"]
    # the stored run is exactly what a fresh execution of that task gives
    task = plan_tasks(spec)[2]
    again = execute_task(task)["result"]
    assert again["design"] == r["design"] and again["objective"] == r["objective"]


def test_unique_key_and_other_study_refused(tmp_path: Path, spec) -> None:
    out = tmp_path / "out"
    run_study(spec, out=out, executor=SerialExecutor())
    db = out / "runs.sqlite"
    task = plan_tasks(spec)[0]
    with Store.open(db, spec.fingerprint(), spec.name, spec.to_dict(), 2, 4) as st:
        assert st.add_run(0, 0, "x", {}, 7, execute_task(task)) is None
        assert st.count() == 4
    with pytest.raises(StoreMismatch, match="another study"):
        Store.open(db, "f" * 64, "other", {}, 1, 1)
    other = load_study(_write(tmp_path, study_toml(generations=3), "o.toml"))
    for resume in (False, True):
        with pytest.raises(StoreMismatch, match=r"another study.*pass another --out"):
            run_study(other, out=out, executor=SerialExecutor(), resume=resume)
    with Store.read(db) as st:
        assert st.count() == 4 and len(st.studies()) == 1


def test_same_study_without_resume_is_refused(tmp_path: Path, spec) -> None:
    out = tmp_path / "out"
    run_study(spec, out=out, executor=SerialExecutor())
    with pytest.raises(UserError, match=r"already holds 4 of 4 run.*--resume"):
        run_study(spec, out=out, executor=SerialExecutor())
    res = run_study(spec, out=out, executor=SerialExecutor(), resume=True)
    assert res.ran == 0 and res.skipped == 4 and res.complete


def _write(tmp_path: Path, text: str, name: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_not_a_store(tmp_path: Path) -> None:
    bad = tmp_path / "x.sqlite"
    bad.write_text("not sqlite at all, just text" * 20)
    with pytest.raises(UserError, match="not a mechsynth study store"):
        Store.read(bad)
    with pytest.raises(UserError, match="no such store"):
        Store.read(tmp_path / "none.sqlite")


def test_runs_cli_and_load_runs(tmp_path: Path, spec) -> None:
    out = tmp_path / "out"
    run_study(spec, out=out, executor=SerialExecutor())
    db = str(out / "runs.sqlite")
    cli = CliRunner()
    r = cli.invoke(runs_group, ["list", "--db", str(out)])
    assert r.exit_code == 0, r.output
    assert "fake-study" in r.output and "4 of 4 run(s)" in r.output
    r = cli.invoke(runs_group, ["list", "--db", db, "--json"])
    rows = [json.loads(line) for line in r.output.splitlines()]
    assert len(rows) == 4 and rows[0]["params"] == {"problem.shift": 0.2}
    r = cli.invoke(runs_group, ["show", str(rows[1]["id"]), "--db", db])
    assert r.exit_code == 0, r.output
    assert "spawn_key=(0, 1)" in r.output and "design" in r.output
    r = cli.invoke(runs_group, ["show", str(rows[1]["id"]), "--db", db, "--json"])
    full = json.loads(r.output)
    assert full["result"]["spawn_key"] == [0, 1] and len(full["history"]) == 6
    r = cli.invoke(runs_group, ["show", "999", "--db", db])
    assert r.exit_code != 0 and "no run with id 999" in str(r.exception)
    csv_path = tmp_path / "runs.csv"
    r = cli.invoke(runs_group, ["export", "--db", db, "--csv", str(csv_path)])
    assert r.exit_code == 0 and "wrote 4 run(s)" in r.output
    with csv_path.open() as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 4
    assert {"x.a", "metric.d_mean", "pop.J_best", "param.problem.shift",
            "algorithm.generations"} <= set(table[0])
    pd = pytest.importorskip("pandas")
    df = __import__("mechsynth.study", fromlist=["load_runs"]).load_runs(db)
    assert isinstance(df, pd.DataFrame) and len(df) == 4
    assert df["objective"].tolist() == [float(t["objective"]) for t in table]


def test_load_runs_without_pandas(tmp_path: Path, spec, monkeypatch) -> None:
    import builtins

    real = builtins.__import__

    def fake_import(name, *a, **k):
        if name == "pandas":
            raise ImportError("no pandas")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    from mechsynth.study import load_runs

    with pytest.raises(UserError, match="needs pandas"):
        load_runs(tmp_path / "x.sqlite")
