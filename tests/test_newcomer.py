"""Regression tests of the defects a new user met (issue 13), one or more per defect.

Each test names the defect it pins.  They run the real command line (``main``)
in a temporary folder; runs use small budgets.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.problemfile import EXCERPT_CHARS, MAX_TARGETS, example_text


def cli(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _small(text: str, name: str) -> str:
    """A shipped example with a budget small enough for a test."""
    if name == "path":
        return text.replace("max_evaluations = 100000", "max_evaluations = 3000")
    if name == "knee":  # the paper's GA, 1000 x 1000: shorten it
        return text.replace("[algorithm.settings]", "[algorithm.settings]\npop_size = 20\n"
                            "generations = 3", 1) if "pop_size" not in text else text
    return text


# ------------------------------------------------------------------ defect 1
@pytest.mark.parametrize("name", ["path", "knee", "biped"])
def test_example_problem_files_run_into_their_output_dir(in_tmp, capsys, name):
    text = example_text(name)
    (in_tmp / f"{name}.toml").write_text(text)
    args = ["run", f"{name}.toml", "-q", "--no-plot"]
    args += ["--max-evals", "3000"] if name == "path" else ["--generations", "2",
                                                             "--population", "20"]
    rc, _, err = cli(capsys, *args)
    assert rc == 0, err
    data = json.loads((in_tmp / "out" / name / "result.json").read_text())
    assert data["problem"] == name


# ------------------------------------------------------------------ defect 2
def test_unwritable_output_folder_is_found_before_the_search(in_tmp, capsys, monkeypatch):
    import mechsynth.run as run_mod

    def never(*a, **k):  # the search must not start
        raise AssertionError("the search ran")

    monkeypatch.setattr(run_mod, "run", never)
    (in_tmp / "afile").write_text("x")
    for bad in ("/proc/nowrite", "afile/sub", "afile"):
        rc, _, err = cli(capsys, "run", "knee", "--out", bad)
        msg = one_error(err)
        assert rc == 2 and "--out" in msg and bad.split("/")[0] in msg


def test_a_write_failure_at_the_end_saves_to_a_named_fallback(in_tmp, capsys, monkeypatch):
    import mechsynth.run as run_mod

    real = run_mod.write_json
    calls = []

    def flaky(path, data):
        calls.append(Path(path))
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        return real(path, data)

    monkeypatch.setattr(run_mod, "write_json", flaky)
    rc, out, err = cli(capsys, "run", "knee", "--max-evals", "2000", "--out", "k", "--no-plot")
    assert rc == 1
    assert "Design" in out and "Constraints" in out  # the tables were printed
    msg = one_error(err)
    assert "No space left on device" in msg
    saved = calls[1]
    assert str(saved.parent) in msg and saved.exists()
    assert json.loads(saved.read_text())["problem"] == "knee"


# ------------------------------------------------------------------ defect 3
def _path_file(folder: Path, targets: str, out: str | None = None) -> Path:
    text = example_text("path")
    start = text.index("points = [")
    end = text.index("]\n", text.index("[100.0, 0.0]")) + 2
    text = text[:start] + targets + "\n" + text[end:]
    if out is not None:
        text = text.replace('dir = "out/path"', f'dir = "{out}"')
    f = folder / "p.toml"
    folder.mkdir(parents=True, exist_ok=True)
    f.write_text(text)
    return f


@pytest.mark.parametrize("name", ["../../../../etc/passwd", "/etc/passwd", "../x.csv"])
def test_problem_file_paths_stay_in_its_folder(in_tmp, capsys, name):
    (in_tmp / "x.csv").write_text("0,0\n1,0\n2,1\n3,3\n4,1\n")
    f = _path_file(in_tmp / "sub", f'csv = "{name}"')
    rc, _, err = cli(capsys, "run", str(f))
    msg = one_error(err)
    assert rc == 2 and "outside the problem file's folder" in msg and name in msg
    assert "root:" not in msg


def test_allow_root_admits_a_named_folder(in_tmp, capsys):
    (in_tmp / "data").mkdir()
    (in_tmp / "data" / "x.csv").write_text("0,0\n10,0\n20,10\n30,30\n40,10\n")
    f = _path_file(in_tmp / "sub", 'csv = "../data/x.csv"')
    rc, _, err = cli(capsys, "run", str(f), "--allow-root", str(in_tmp / "data"),
                     "--max-evals", "2000", "-q", "--no-plot")
    assert rc == 0, err


def test_output_dir_of_a_problem_file_stays_in_its_folder(in_tmp, capsys):
    f = _path_file(in_tmp / "sub", 'points = [[0, 0], [10, 0], [20, 10], [30, 30]]',
                   out="../../elsewhere")
    rc, _, err = cli(capsys, "run", str(f))
    assert rc == 2
    msg = one_error(err)
    assert "[output] key 'dir'" in msg and "outside" in msg
    assert not (in_tmp.parent / "elsewhere").exists()


def test_messages_echo_only_a_short_sanitised_excerpt(in_tmp, capsys):
    secret = "root:x:0:0:root:/root:/bin/bash\x1b[31m" + "S" * 200
    (in_tmp / "sub").mkdir()
    (in_tmp / "sub" / "bad.csv").write_text(secret + "\n")
    f = _path_file(in_tmp / "sub", 'csv = "bad.csv"')
    rc, _, err = cli(capsys, "run", str(f))
    assert rc == 2
    msg = one_error(err)
    assert "\x1b" not in msg and "S" * 30 not in msg
    found = msg.split("found ", 1)[1].split("; allowed")[0]
    assert len(found) <= EXCERPT_CHARS + 2


# ------------------------------------------------------------------ defect 4
def test_too_many_targets_are_refused_at_once(in_tmp, capsys):
    rows = "\n".join(f"{np.cos(t):.6f},{np.sin(t):.6f}"
                     for t in np.linspace(0, 6, MAX_TARGETS + 1))
    (in_tmp / "many.csv").write_text(rows + "\n")
    t0 = time.perf_counter()
    rc, _, err = cli(capsys, "run", "path", "--targets", "many.csv")
    assert rc == 2 and f"at most {MAX_TARGETS}" in one_error(err)
    big = in_tmp / "big.csv"
    with big.open("w") as fh:  # 3 MB: refused by size before it is read
        line = "0.123456789,0.987654321\n"
        fh.write(line * (3_000_000 // len(line)))
    rc, _, err = cli(capsys, "run", "path", "--targets", "big.csv")
    assert rc == 2 and "MB" in one_error(err)
    assert time.perf_counter() - t0 < 5.0


# ------------------------------------------------------------------ defect 5
def test_every_default_output_is_under_out(in_tmp, capsys):
    rc, _, err = cli(capsys, "study", "cr-sweep", "--generations", "2", "--seeds", "1",
                     "--serial", "-q")
    assert rc == 0, err
    assert (in_tmp / "out" / "cr-sweep" / "runs.sqlite").exists()
    rc, out, _ = cli(capsys, "runs", "list", "--db", "out/cr-sweep/runs.sqlite")
    assert rc == 0 and "cr-sweep" in out
    rc, _, _ = cli(capsys, "runs", "export", "--csv", "runs.csv", "--db",
                   "out/cr-sweep/runs.sqlite")
    assert rc == 0 and (in_tmp / "runs.csv").exists()
    assert not (in_tmp / "cr-sweep").exists()
    rc, _, _ = cli(capsys, "run", "knee", "--max-evals", "2000", "-q", "--no-plot")
    assert rc == 0 and (in_tmp / "out" / "knee-lshade-seed1" / "result.json").exists()


def test_gitignore_ignores_out():
    text = (Path(__file__).parents[1] / ".gitignore").read_text()
    assert "/out/" in text.splitlines()


# ------------------------------------------------------------------ defect 6
def test_unit_default_is_shown_and_a_wrong_scale_warned(in_tmp, capsys):
    rc, out, _ = cli(capsys, "run", "--help")
    assert rc == 0 and "default: m" in " ".join(out.split())
    pts = [(300 * np.cos(t), 150 * np.sin(t)) for t in np.linspace(0, 5, 8)]
    (in_tmp / "mm.csv").write_text("".join(f"{x:.3f},{y:.3f}\n" for x, y in pts))
    rc, out, err = cli(capsys, "run", "path", "--targets", "mm.csv", "--max-evals", "2000",
                       "--no-plot")
    assert rc == 0
    assert "warning:" in err and "--unit mm" in err
    assert "length unit" in out
    rc, out, err = cli(capsys, "run", "path", "--targets", "mm.csv", "--unit", "mm",
                       "--max-evals", "2000", "--no-plot", "--out", "b")
    assert rc == 0 and "warning" not in err


# ------------------------------------------------------------------ defect 7
def test_evaluate_reproduces_a_path_result(in_tmp, capsys):
    (in_tmp / "p.csv").write_text("0,0\n10,0\n20,10\n30,30\n40,10\n")
    rc, _, _ = cli(capsys, "run", "path", "--targets", "p.csv", "--unit", "mm", "--max-evals",
                   "3000", "--out", "r", "-q", "--no-plot")
    assert rc == 0
    res = json.loads((in_tmp / "r" / "result.json").read_text())
    rc, out, err = cli(capsys, "evaluate", "path", "--design", "r/result.json", "--json")
    assert rc == 0, err
    assert json.loads(out)["objective"] == res["objective"]
    (in_tmp / "plain.json").write_text(json.dumps(res["design"]))
    rc, _, err = cli(capsys, "evaluate", "path", "--design", "plain.json")
    assert rc == 2 and "--targets" in one_error(err)


def test_evaluate_uses_the_bounds_stored_in_the_file(in_tmp, capsys):
    rc, _, _ = cli(capsys, "run", "knee", "--max-evals", "3000", "--length-max", "80",
                   "--pivot-box", "66.67", "--out", "k80", "-q", "--no-plot")
    assert rc == 0
    res = json.loads((in_tmp / "k80" / "result.json").read_text())
    rc, out, _ = cli(capsys, "evaluate", "knee", "--design", "k80/result.json", "--json")
    ev = json.loads(out)
    assert ev["problem_settings"]["length_max"] == 80 and ev["within_bounds"]
    assert ev["objective"] == res["objective"] and ev["feasible"] == res["feasible"]
    over = max(res["design"][k] for k in res["design"] if k.startswith("r"))
    if over > 60:  # a 60 mm override puts the design out of bounds: never "feasible"
        rc, out, err = cli(capsys, "evaluate", "knee", "--design", "k80/result.json",
                           "--length-max", "60", "--json")
        ev = json.loads(out)
        assert "overrides length_max = 80" in err
        assert ev["within_bounds"] is False and ev["feasible"] is False


# ------------------------------------------------------------------ defect 8
def test_absurd_values_are_refused_up_front(in_tmp, capsys):
    text = example_text("knee")
    line = next(ln for ln in text.splitlines() if ln.startswith("length_max"))
    text = text.replace(line, "length_max = 1e308", 1)
    (in_tmp / "k.toml").write_text(text)
    rc, _, err = cli(capsys, "run", "k.toml")
    assert rc == 2 and "length_max" in one_error(err)
    rc, _, _ = cli(capsys, "run", "knee", "--max-evals", "2000", "--out", "k", "-q",
                     "--no-plot")
    assert rc == 0
    # the paper's 19 variables (a default run solves the stroke ends: 17 of its own)
    design = json.loads((in_tmp / "k" / "result.json").read_text())["report"]["full_design"]
    (in_tmp / "d.json").write_text(json.dumps({**design, "r1": 1e308}))
    rc, _, err = cli(capsys, "evaluate", "knee", "--design", "d.json")
    assert rc == 2 and "'r1'" in one_error(err)
    (in_tmp / "huge.csv").write_text("1e300,2\n3,4\n5,6\n7,8\n9,1\n")
    rc, _, err = cli(capsys, "run", "path", "--targets", "huge.csv")
    msg = one_error(err)
    assert rc == 2 and "out of range" in msg and "repeat" not in msg


def test_no_runtime_warning_reaches_the_user(in_tmp, capsys):
    rc, _, _ = cli(capsys, "run", "knee", "--max-evals", "2000", "--out", "k", "-q",
                   "--no-plot")
    assert rc == 0
    design = json.loads((in_tmp / "k" / "result.json").read_text())["report"]["full_design"]
    # a design that does not assemble anywhere: NaN kinematics throughout
    (in_tmp / "d.json").write_text(json.dumps({**design, "r1": 1e5, "r2": 1e-3}))
    env = {**os.environ, "PYTHONWARNINGS": "error::RuntimeWarning"}
    p = subprocess.run([sys.executable, "-m", "mechsynth.cli", "evaluate", "knee", "--design",
                        "d.json"], capture_output=True, text=True, env=env, cwd=in_tmp,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert "Warning" not in p.stderr and "Traceback" not in p.stderr


# ------------------------------------------------------------------ defect 9
@pytest.mark.parametrize(
    ("args", "names"),
    [
        (["run", "knee", "--nope"], "--nope"),
        (["run", "knee", "--population", "-5"], "--population"),
        (["run", "knee", "--max-time", "0"], "--max-time"),
        (["run", "knee", "--cr", "1.5"], "--cr"),
        (["run", "knee", "--seed", "-1"], "--seed"),
        (["run", "knee", "--generations", "0"], "--generations"),
        (["run", "path", "--unit", "km"], "--unit"),
        (["study", "cr-sweep", "--workers", "0"], "--workers"),
        (["runs", "show", "abc"], "ID"),
        (["export", "x.json", "--dxf", "no/such/folder/x.dxf"], "--dxf"),
        (["study", "cr-sweep", "--set", "algorithm.__init__=1", "--dry-run"], "'__init__'"),
        (["run"], "TARGET"),
        (["nosuchcommand"], "nosuchcommand"),
    ],
)
def test_every_error_is_one_line_naming_the_option(in_tmp, capsys, args, names):
    (in_tmp / "x.json").write_text('{"report": {}}')
    rc, _, err = cli(capsys, *args)
    msg = one_error(err)
    assert rc == 2 and names in msg
    assert "__init__()" not in msg and "self" not in msg


def test_generations_help_matches_what_is_accepted(capsys):
    rc, out, _ = cli(capsys, "run", "--help")
    line = next(ln for ln in out.splitlines() if "--generations" in ln)
    assert "x>=1" in line
    rc, _, err = cli(capsys, "run", "knee", "--generations", "1", "--max-evals", "0")
    assert rc == 2 and "--max-evals" in one_error(err)


# ----------------------------------------------------------------- defect 10
def test_ctrl_c_saves_the_best_design_so_far(in_tmp):
    p = subprocess.Popen([sys.executable, "-m", "mechsynth.cli", "run", "biped", "--out", "b",
                          "--no-plot"], cwd=in_tmp, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(6.0)  # imports and the first generations
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    data = json.loads((in_tmp / "b" / "result.json").read_text())
    assert data["interrupted"] is True and "interrupted" in data["message"]
    assert data["design"] and data["evaluations"] > 0
    assert "Design" in out and "Traceback" not in err


# ----------------------------------------------------------------- defect 11
def test_an_existing_result_is_kept(in_tmp, capsys):
    args = ["run", "knee", "--max-evals", "2000", "--out", "k", "-q", "--no-plot"]
    assert cli(capsys, *args)[0] == 0
    first = (in_tmp / "k" / "result.json").read_text()
    rc, _, _ = cli(capsys, *[*args[:-1], "--seed", "2", "--no-plot"])
    assert rc == 0
    assert (in_tmp / "k" / "result.json").read_text() == first
    assert json.loads((in_tmp / "k-2" / "result.json").read_text())["seed"] == 2
    rc, _, _ = cli(capsys, *args, "--seed", "3", "--force")
    assert json.loads((in_tmp / "k" / "result.json").read_text())["seed"] == 3


def test_an_unreachable_dask_scheduler_leaves_nothing(in_tmp, capsys):
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc, _, err = cli(capsys, "study", "cr-sweep", "--dask", f"tcp://127.0.0.1:{port}",
                     "--out", "st", "-q")
    assert rc == 2 and "Dask" in one_error(err)
    assert not (in_tmp / "st").exists()


# ----------------------------------------------------------------- defect 12
def test_verify_knee_table_agrees_with_its_conclusion(capsys):
    rc, out, _ = cli(capsys, "verify", "knee", "--json")
    assert rc == 0
    data = json.loads(out)
    rows = {c["name"]: c["met"] for c in data["constraint_report_at_inactive_joints"]}
    assert rows["inactive_joint[1]"] and rows["inactive_joint[6]"]
    assert not rows["flexion_extension"] and not rows["flexion_max"]
    assert "meets eqs. 13-14 only in the collinear reading" in data["conclusion"]
    rc, out, _ = cli(capsys, "verify", "knee")
    assert rc == 0
    table = out[out.index("inactive-joint crank angles"):out.index("Conclusion")]
    assert "inactive_joint" not in table


# ----------------------------------------------------------------- defect 13
def test_animate_reports_progress_and_is_fast(in_tmp, capsys):
    from mechsynth.problems import get_problem
    from mechsynth.report.animate import animate

    rc, _, _ = cli(capsys, "run", "knee", "--max-evals", "2000", "--out", "k", "-q",
                   "--no-plot")
    assert rc == 0
    data = json.loads((in_tmp / "k" / "result.json").read_text())
    prob = get_problem("knee", **data["problem_settings"])
    cycle = prob.cycle(prob.design_vector(data["design"]), n_frames=60)
    seen = []
    t0 = time.perf_counter()
    animate(cycle, in_tmp / "a.gif", progress=lambda d, n: seen.append((d, n)))
    assert time.perf_counter() - t0 < 15.0
    assert seen == [(i, 60) for i in range(1, 61)]
    from PIL import Image

    with Image.open(in_tmp / "a.gif") as im:
        assert im.n_frames == 60


def test_no_warning_filters_are_needed_for_a_clean_evaluation():
    from mechsynth.problems import get_problem

    prob = get_problem("knee")
    X = np.random.default_rng(0).uniform(prob.lower, prob.upper, (50, prob.dim))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        ev = prob.evaluate(X)
    assert ev.f.shape == (50,)
