"""Interrupted studies (kill -9, Ctrl-C) resume with no finished run lost and none run twice."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mechsynth.study import SerialExecutor, Store, load_study, run_study
from test_study_fakes import register, register_script, study_toml

N_CELLS, N_SEEDS = 2, 6


@pytest.fixture(autouse=True)
def _fakes(monkeypatch: pytest.MonkeyPatch) -> None:
    register(monkeypatch)


def _cli(args: list[str], cwd: Path) -> subprocess.Popen:
    code = register_script() + (
        "import sys\nfrom mechsynth.cli import main\n"
        f"sys.exit(main({args!r}))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MECHSYNTH_DEBUG"}
    return subprocess.Popen([sys.executable, "-c", code], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _committed(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as c:
            return int(c.execute("SELECT count(*) FROM runs").fetchone()[0])
    except sqlite3.Error:
        return 0


def _rows(db: Path) -> dict[tuple[int, int], tuple[int, float, dict]]:
    with Store.read(db) as st:
        runs = st.runs()
    keys = [(r["cell"], r["run_index"]) for r in runs]
    assert len(keys) == len(set(keys)), "a run was stored twice"
    return {(r["cell"], r["run_index"]): (r["id"], r["objective"], r["design"]) for r in runs}


def _wait_for(db: Path, n: int, proc: subprocess.Popen, limit: float = 30.0) -> None:
    deadline = time.time() + limit
    while _committed(db) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.time() < deadline, "study did not commit runs in time"
        time.sleep(0.02)


def _study(tmp_path: Path) -> Path:
    p = tmp_path / "study.toml"
    # about 0.3 s a run: 12 runs take ~2 s on 2 workers, long enough to interrupt
    p.write_text(study_toml(seeds=N_SEEDS, values=(0.2, 0.5), sleep=0.05, generations=6))
    return p


def _check_complete_and_identical(tmp_path: Path, study: Path, db: Path,
                                  before: dict) -> None:
    after = _rows(db)
    assert sorted(after) == [(c, k) for c in range(N_CELLS) for k in range(N_SEEDS)]
    for key, row in before.items():  # no finished run lost or redone
        assert after[key] == row
    # the reference runs without the per-generation sleep (which changes no result)
    ref_file = tmp_path / "reference.toml"
    ref_file.write_text(study.read_text().replace("sleep = 0.05", "sleep = 0.0"))
    clean = run_study(load_study(ref_file), out=tmp_path / "clean", executor=SerialExecutor())
    ref = _rows(clean.db)
    assert {k: v[1:] for k, v in after.items()} == {k: v[1:] for k, v in ref.items()}


def test_kill_9_then_resume(tmp_path: Path) -> None:
    study = _study(tmp_path)
    db = tmp_path / "out" / "runs.sqlite"
    args = ["study", str(study), "--workers", "2", "--out", "out", "-q"]
    proc = _cli(args, tmp_path)
    _wait_for(db, 3, proc)
    proc.kill()  # SIGKILL: no cleanup at all
    proc.communicate(timeout=30)
    before = _rows(db)
    assert 3 <= len(before) < N_CELLS * N_SEEDS, "the study was not interrupted mid-way"

    # without --resume the partial store is refused, nothing runs
    again = _cli(args, tmp_path)
    out, err = again.communicate(timeout=60)
    assert again.returncode == 2, (out, err)
    assert "--resume" in err and f"already holds {len(before)} of 12" in err
    assert _rows(db) == before

    resumed = _cli([*args, "--resume"], tmp_path)
    out, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, (out, err)
    _check_complete_and_identical(tmp_path, study, db, before)
    assert (tmp_path / "out" / "report.md").exists()


def test_ctrl_c_then_resume(tmp_path: Path) -> None:
    study = _study(tmp_path)
    db = tmp_path / "out" / "runs.sqlite"
    args = ["study", str(study), "--workers", "2", "--out", "out", "-q"]
    proc = _cli(args, tmp_path)
    _wait_for(db, 2, proc)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, (out, err)
    assert "interrupted" in err and "--resume" in err
    before = _rows(db)
    assert len(before) < N_CELLS * N_SEEDS
    resumed = _cli([*args, "--resume"], tmp_path)
    out, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, (out, err)
    _check_complete_and_identical(tmp_path, study, db, before)


def test_resume_refuses_a_different_study(tmp_path: Path) -> None:
    study = tmp_path / "study.toml"
    study.write_text(study_toml(seeds=N_SEEDS, values=(0.2, 0.5), generations=6))
    run_study(load_study(study), out=tmp_path / "out", executor=SerialExecutor())
    other = tmp_path / "other.toml"
    other.write_text(study_toml(seeds=N_SEEDS, values=(0.2, 0.6), sleep=0.0, generations=6))
    for extra in ([], ["--resume"]):
        p = _cli(["study", str(other), "--serial", "--out", "out", "-q", *extra], tmp_path)
        out, err = p.communicate(timeout=60)
        assert p.returncode == 2, (out, err)
        assert "holds another study" in err and "another --out" in err
        assert err.count("\n") == 1  # one error line, no traceback
    assert len(_rows(tmp_path / "out" / "runs.sqlite")) == N_CELLS * N_SEEDS
