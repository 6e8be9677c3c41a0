"""Executors: identical runs serially, on processes and on Dask; lost workers; failures."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import threading
import time
from pathlib import Path

import pytest

from mechsynth.errors import UserError
from mechsynth.study import (
    ProcessExecutor,
    SerialExecutor,
    Store,
    TaskError,
    load_study,
    run_study,
)
from mechsynth.study.runner import plan_tasks
from mechsynth.study.task import execute_task
from test_study_fakes import register, study_toml


@pytest.fixture(autouse=True)
def _fakes(monkeypatch: pytest.MonkeyPatch) -> None:
    register(monkeypatch)


def _spec(tmp_path: Path, **kw):
    p = tmp_path / f"s{len(list(tmp_path.glob('*.toml')))}.toml"
    p.write_text(study_toml(**kw))
    return load_study(p)


def _results(db: Path) -> dict[tuple[int, int], tuple[float, dict]]:
    with Store.read(db) as st:
        return {(r["cell"], r["run_index"]): (r["objective"], r["design"]) for r in st.runs()}


def test_serial_processes_and_dask_give_identical_runs(tmp_path: Path) -> None:
    spec = _spec(tmp_path, seeds=3, values=(0.2, 0.5))
    serial = run_study(spec, out=tmp_path / "serial", executor=SerialExecutor())
    with ProcessExecutor(workers=2) as ex:
        procs = run_study(spec, out=tmp_path / "procs", executor=ex)
    assert serial.ran == procs.ran == 6
    a, b = _results(serial.db), _results(procs.db)
    assert len(a) == 6 and a == b
    # different runs really differ (the comparison can fail)
    assert len({json_key(v) for v in a.values()}) == 6
    pytest.importorskip("distributed")
    from mechsynth.study import make_executor

    # --dask local: a LocalCluster on 127.0.0.1, no dashboard
    with make_executor(dask="local", workers=2) as ex:
        assert ex.workers == 2 and "local Dask cluster" in ex.describe()
        assert all(a.startswith("tcp://127.0.0.1:") for a in
                   ex.client.scheduler_info()["workers"])
        dask = run_study(spec, out=tmp_path / "dask", executor=ex)
    assert dask.ran == 6 and _results(dask.db) == a


def json_key(v: tuple[float, dict]) -> str:
    return repr(v)


def test_execution_order_does_not_change_results(tmp_path: Path) -> None:
    spec = _spec(tmp_path, seeds=2, values=(0.2, 0.5, 0.7))
    tasks = plan_tasks(spec)
    forward = {t.key: execute_task(t)["result"]["design"] for t in tasks}
    backward = {t.key: execute_task(t)["result"]["design"] for t in reversed(tasks)}
    assert forward == backward


def test_real_biped_de_serial_equals_processes(tmp_path: Path) -> None:
    pytest.importorskip("mechsynth.problems.biped")
    pytest.importorskip("mechsynth.algorithms.de")
    p = tmp_path / "real.toml"
    p.write_text('name = "real"\nseeds = 2\nroot_seed = 3\n[[problems]]\nname = "biped"\n'
                 '[[algorithms]]\nname = "de"\nsettings = { pop_size = 20, generations = 10 }\n'
                 '[grid]\n"algorithm.cr" = [0.3, 0.9]\n')
    spec = load_study(p)
    serial = run_study(spec, out=tmp_path / "a", executor=SerialExecutor())
    with ProcessExecutor(workers=2) as ex:
        procs = run_study(spec, out=tmp_path / "b", executor=ex)
    a = _results(serial.db)
    assert len(a) == 4 and a == _results(procs.db)
    with Store.read(serial.db) as st:
        r = st.runs()[0]
    assert r["evaluations"] == 20 + 10 * 20
    assert set(r["population_stats"]) >= {"J_best", "J_mean", "J_std", "J_median",
                                          "inf_percent"}
    assert {"d_mean", "d_std"} <= set(r["metrics"])


def test_failing_run_is_reported_and_earlier_runs_kept(tmp_path: Path) -> None:
    spec = _spec(tmp_path, seeds=2, values=(0.2,))
    run_study(spec, out=tmp_path / "o", executor=SerialExecutor())
    # a study whose second cell fails: the first cell's runs are committed first (serial)
    p = tmp_path / "f.toml"
    p.write_text(study_toml(name="f", seeds=2, values=(0.2, 0.5)).replace(
        '"problem.shift" = [0.2, 0.5]', '"problem.shift" = [0.2, 0.5]\n"algorithm.fail" = '
        "[false, true]"))
    bad = load_study(p)
    with pytest.raises(TaskError, match="asked to fail") as ei:
        run_study(bad, out=tmp_path / "f", executor=SerialExecutor())
    assert ei.value.task.cell == 1 and "RuntimeError" in ei.value.tb
    with Store.read(tmp_path / "f" / "runs.sqlite") as st:
        assert sorted((r["cell"], r["run_index"]) for r in st.runs()) == [(0, 0), (0, 1)]
    with ProcessExecutor(workers=2) as ex, pytest.raises(TaskError, match="asked to fail"):
        run_study(bad, out=tmp_path / "f", executor=ex, resume=True)


def test_process_pool_survives_a_dead_worker(tmp_path: Path) -> None:
    marker = tmp_path / "crashed"
    spec = _spec(tmp_path, seeds=3, values=(0.2, 0.5),
                 extra_alg=f', crash_once = "{marker}"')
    with ProcessExecutor(workers=2) as ex:
        res = run_study(spec, out=tmp_path / "o", executor=ex)
        assert ex.restarts >= 1
    assert marker.exists() and res.ran == 6
    with Store.read(res.db) as st:
        keys = [(r["cell"], r["run_index"]) for r in st.runs()]
    assert sorted(keys) == [(c, k) for c in range(2) for k in range(3)]
    # identical to a study that never lost a worker (the crash setting is not in the results)
    clean = run_study(spec, out=tmp_path / "clean", executor=SerialExecutor())
    assert _results(clean.db) == _results(res.db)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_dask_scheduler_is_reported_quickly() -> None:
    pytest.importorskip("distributed")
    from mechsynth.study import DaskExecutor

    t0 = time.perf_counter()
    with pytest.raises(UserError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1"):
        DaskExecutor(f"tcp://127.0.0.1:{_free_port()}", connect_timeout=2.0)
    assert time.perf_counter() - t0 < 10.0
    with pytest.raises(UserError, match="expected 'local' or"):
        DaskExecutor("127.0.0.1:8786")


def test_missing_dask_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    import builtins

    real = builtins.__import__

    def no_dask(name, *a, **k):
        if name == "distributed":
            raise ImportError("no dask")
        return real(name, *a, **k)

    from mechsynth.study import DaskExecutor

    monkeypatch.setattr(builtins, "__import__", no_dask)
    with pytest.raises(UserError, match=r"needs Dask distributed.*mechsynth\[dask\]"):
        DaskExecutor("local")


def committed(db: Path) -> int:
    """Runs committed so far (0 while the store is being created)."""
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as c:
            return int(c.execute("SELECT count(*) FROM runs").fetchone()[0])
    except sqlite3.Error:
        return 0


def test_killed_dask_worker_mid_study(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    from mechsynth.study import DaskExecutor

    spec = _spec(tmp_path, seeds=5, values=(0.2, 0.5), sleep=0.05, generations=6)
    out = tmp_path / "dask"
    db = out / "runs.sqlite"
    errors: list[BaseException] = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with DaskExecutor(cluster.scheduler_address) as ex:
            pids = ex.client.run(os.getpid)

            def go() -> None:
                try:
                    run_study(spec, out=out, executor=ex)
                except BaseException as e:
                    errors.append(e)

            th = threading.Thread(target=go)
            th.start()
            deadline = time.time() + 30
            while time.time() < deadline and committed(db) < 2:
                time.sleep(0.05)
            at_kill = committed(db)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            th.join(timeout=90)
            assert not th.is_alive()
    assert not errors, errors
    assert 2 <= at_kill < 10, "the worker was not killed mid-study"
    with Store.read(db) as st:
        keys = [(r["cell"], r["run_index"]) for r in st.runs()]
        workers = {r["worker"] for r in st.runs()}
    assert sorted(keys) == [(c, k) for c in range(2) for k in range(5)]  # all, once each
    assert len(workers) >= 2
    clean = run_study(spec, out=tmp_path / "clean", executor=SerialExecutor())
    assert _results(clean.db) == _results(db)
