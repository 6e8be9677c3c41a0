"""The command line: runs, evaluations, verification, and one-line errors for bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mechsynth.cli import main


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def test_run_knee_writes_result_and_picture(tmp_path, capsys):
    out = tmp_path / "k"
    rc, stdout, _ = run_cli(capsys, "run", "knee", "--max-evals", "3000", "--seed", "3",
                            "--out", str(out))
    assert rc == 0
    data = json.loads((out / "result.json").read_text())
    assert (out / "result.png").stat().st_size > 10_000
    assert data["problem"] == "knee" and data["algorithm"] == "lshade" and data["seed"] == 3
    assert data["version"] and data["algorithm_settings"]["max_evaluations"] == 3000
    assert set(data["design"]) >= {"r1", "r10", "x0", "y0", "theta1", "theta2_6"}
    assert data["evaluations"] <= 3000 and data["length_unit"] == "mm"
    assert {"rms", "mean_distance", "max_distance", "seed_error"} <= set(data["metrics"])
    assert len(data["report"]["points"]["targets"]) == 6
    assert "Constraints" in stdout and "Precision points" in stdout


def test_same_seed_same_result_json(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert run_cli(capsys, "run", "biped", "-a", "de", "--generations", "20", "--seed", "5",
                       "--out", str(d), "--no-plot", "-q")[0] == 0
    ra = json.loads((a / "result.json").read_text())
    rb = json.loads((b / "result.json").read_text())
    for k in ("design", "objective", "history", "constraints", "algorithm_extra"):
        assert ra[k] == rb[k]


def test_evaluate_accepts_result_json_and_plain_design(tmp_path, capsys):
    out = tmp_path / "r"
    assert run_cli(capsys, "run", "biped", "-a", "de", "--generations", "5", "--out", str(out),
                   "-q", "--no-plot")[0] == 0
    res = json.loads((out / "result.json").read_text())
    rc, stdout, _ = run_cli(capsys, "evaluate", "biped", "--design", str(out / "result.json"),
                            "--json")
    assert rc == 0
    ev = json.loads(stdout)
    assert ev["objective"] == pytest.approx(res["objective"], rel=1e-12)
    plain = tmp_path / "d.json"
    plain.write_text(json.dumps(res["design"]))
    rc, stdout, _ = run_cli(capsys, "evaluate", "biped", "--design", str(plain))
    assert rc == 0 and "Constraints" in stdout


def test_verify_json_outputs(capsys):
    rc, stdout, _ = run_cli(capsys, "verify", "knee", "--json")
    knee = json.loads(stdout)
    assert rc == 0 and knee["rms_best_circuit_mm"] == pytest.approx(146.26, abs=0.05)
    rc, stdout, _ = run_cli(capsys, "verify", "biped", "--json")
    biped = json.loads(stdout)
    assert rc == 0 and biped["summary"]["all_expected_reproduced"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["run", "nope"], "unknown problem 'nope'"),
        (["run", "knee", "--algorithm", "xx"], "unknown algorithm 'xx'"),
        (["run", "knee", "--cr", "0.5"], "--cr applies to --algorithm de"),
        (["run", "biped", "--pivot-box", "3"], "--pivot-box does not apply"),
        (["run", "knee", "--length-max", "-5"], "--length-max"),
        (["run", "path"], "needs --targets"),
        (["evaluate", "knee", "--design", "/nonexistent/x.json"], "cannot read the design file"),
        (["example", "nope"], "unknown example"),
    ],
)
def test_bad_input_is_one_error_line(capsys, args, needle):
    rc, _, err = run_cli(capsys, *args)
    assert rc == 2
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("{not json", "not valid JSON"),
        ('{"r1": 1}', "missing variable"),
        ('{"r1": "a"}', "unknown variable"),
        ("[1, 2]", "expected an object"),
    ],
)
def test_malformed_design_json(tmp_path, capsys, content, needle):
    f = tmp_path / "bad.json"
    f.write_text(content)
    if needle == "unknown variable":
        f.write_text(json.dumps({"bogus": 1.0}))
    rc, _, err = run_cli(capsys, "evaluate", "knee", "--design", str(f))
    assert rc == 2 and needle in err and "Traceback" not in err


def test_non_numeric_design_value(tmp_path, capsys):
    from mechsynth.problems import get_problem

    names = get_problem("knee").variables
    d = {k: 1.0 for k in names}
    d["r3"] = "long"
    f = tmp_path / "d.json"
    f.write_text(json.dumps(d))
    rc, _, err = run_cli(capsys, "evaluate", "knee", "--design", str(f))
    assert rc == 2 and "'r3' must be a number" in err


def test_usage_errors_exit_2_without_traceback():
    p = subprocess.run([sys.executable, "-m", "mechsynth.cli", "run", "knee", "--population",
                        "0"], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and "--population" in p.stderr


def test_example_prints_a_problem_file(capsys):
    rc, stdout, _ = run_cli(capsys, "example", "biped")
    assert rc == 0 and "[problem]" in stdout


def test_run_path_from_csv(tmp_path, capsys):
    import numpy as np

    t = np.linspace(0, 2 * np.pi, 9)
    csv = tmp_path / "oval.csv"
    csv.write_text("x,y\n" + "".join(f"{3 * np.cos(a):.6f},{1.5 * np.sin(a):.6f}\n" for a in t))
    out = tmp_path / "p"
    rc, _, _ = run_cli(capsys, "run", "path", "--targets", str(csv), "--unit", "mm",
                       "--max-evals", "4000", "--out", str(out), "--no-plot")
    assert rc == 0
    data = json.loads((out / "result.json").read_text())
    assert data["problem"] == "path" and data["length_unit"] == "mm"
    assert len(data["report"]["points"]["targets"]) == 8  # closed: the repeated row dropped


def test_run_path_bad_csv_is_one_error(tmp_path, capsys):
    csv = tmp_path / "bad.csv"
    csv.write_text("x,y\n0,0\n1,nan\n2,1\n")
    rc, _, err = run_cli(capsys, "run", "path", "--targets", str(csv))
    assert rc == 2 and err.startswith("error: ") and "Traceback" not in err


def test_export_dxf_round_trip(tmp_path, capsys):
    import ezdxf

    out = tmp_path / "r"
    assert run_cli(capsys, "run", "biped", "-a", "de", "--generations", "3", "--out", str(out),
                   "-q", "--no-plot")[0] == 0
    dxf = tmp_path / "leg.dxf"
    rc, stdout, _ = run_cli(capsys, "export", str(out / "result.json"), "--dxf", str(dxf))
    assert rc == 0 and "POSE_STANCE" in stdout
    doc = ezdxf.readfile(dxf)
    lines = doc.modelspace().query("LINE")
    assert len(lines) > 5 and {e.dxf.layer for e in lines} >= {"POSE_STANCE", "POSE_SWING"}
    res = json.loads((out / "result.json").read_text())
    joints = res["report"]["poses"]["stance"]["joints"]
    ends = {tuple(round(c, 9) for c in e.dxf.start)[:2] for e in lines}
    assert any(abs(j[0] - x) < 1e-9 and abs(j[1] - y) < 1e-9 for j in joints.values()
               for x, y in ends)
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    rc, _, err = run_cli(capsys, "export", str(bad), "--dxf", str(dxf))
    assert rc == 2 and "not a mechsynth result" in err


def test_biped_crank_form_follows_the_algorithm_unless_given(tmp_path, capsys):
    """lshade solves the crank angles per point (17 variables); de/ga and --cranks
    variables run the paper's 37-variable problem; the result.json says which."""
    def settings(*args: str) -> dict:
        out = tmp_path / "_".join(a.strip("-") for a in args)
        assert run_cli(capsys, "run", "biped", *args, "--out", str(out), "--no-plot",
                       "-q")[0] == 0
        return json.loads((out / "result.json").read_text())

    lsh = settings("--max-evals", "3000")
    assert lsh["problem_settings"]["cranks"] == "solved" and len(lsh["design"]) == 17
    assert len(lsh["report"]["full_design"]) == 37
    assert lsh["algorithm_settings"]["max_evaluations"] == 3000
    assert settings("-a", "de", "--generations", "3")["problem_settings"]["cranks"] == "variables"
    var = settings("--max-evals", "3000", "--cranks", "variables")
    assert var["problem_settings"]["cranks"] == "variables" and len(var["design"]) == 37
    # the solved result re-evaluated by the paper's 37-variable problem: the same J
    rc, stdout, _ = run_cli(capsys, "evaluate", "biped", "--design",
                            str(tmp_path / "max-evals_3000" / "result.json"), "--json")
    assert rc == 0
    assert json.loads(stdout)["objective"] == pytest.approx(lsh["objective"], rel=1e-12)


def test_presets_give_the_solved_biped_its_budget_unless_the_clock_is_asked_for():
    from mechsynth.presets import (
        BIPED_SOLVED_BUDGET,
        KNEE_SOLVED_BUDGET,
        KNEE_SUITE_BUDGET,
        algorithm_defaults,
        problem_defaults,
    )

    assert problem_defaults("biped", "lshade") == {"cranks": "solved"}
    assert problem_defaults("biped", "de") == {"cranks": "variables"}
    assert problem_defaults("knee", "lshade") == {"stroke_ends": "solved"}
    assert problem_defaults("knee", "ga") == {}
    assert algorithm_defaults("knee", "lshade", 17)["max_evaluations"] == KNEE_SOLVED_BUDGET
    four = algorithm_defaults("knee", "lshade", 13)  # the four-bar formulation
    assert four["sectors"] == 6 and four["max_evaluations"] == 1_200_000
    assert "max_evaluations" not in algorithm_defaults("knee", "lshade", 19)
    assert algorithm_defaults("biped", "lshade", 17)["max_evaluations"] == BIPED_SOLVED_BUDGET
    assert "max_evaluations" not in algorithm_defaults("biped", "lshade", 37)
    assert algorithm_defaults("knee", "ga", 19)["nbits"]
    # a knee whose evaluation computes the knee suite (e.g. --targets gait)
    assert algorithm_defaults("knee", "lshade", 17, suite=True)["max_evaluations"] == (
        KNEE_SUITE_BUDGET)
    assert algorithm_defaults("knee", "lshade", 19, suite=True)["max_evaluations"] == (
        KNEE_SUITE_BUDGET)
    assert "max_evaluations" not in algorithm_defaults("knee", "ga", 19, suite=True)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("run", "knee", "--cranks", "solved"), "--cranks does not apply to problem 'knee'"),
        (("run", "path", "--targets", "x.csv", "--cranks", "solved"), "do not apply to 'path'"),
        (("run", "biped", "--cranks", "free"), "Invalid value for '--cranks'"),
    ],
)
def test_bad_cranks_option(capsys, args, needle):
    rc, _, err = run_cli(capsys, *args)
    assert rc == 2 and needle in err and "Traceback" not in err


def test_path_dxf_has_ground_and_visible_targets(tmp_path, capsys):
    """A path result's DXF: the ground link on its own layer, each target a cross and a number
    (re-read with ezdxf)."""
    import ezdxf

    csv = tmp_path / "p.csv"
    csv.write_text("0,0\n10,2\n20,8\n30,10\n40,6\n")
    out = tmp_path / "r"
    assert run_cli(capsys, "run", "path", "--targets", str(csv), "--unit", "mm", "--max-evals",
                   "3000", "--out", str(out), "-q", "--no-plot")[0] == 0
    dxf = tmp_path / "p.dxf"
    rc, stdout, _ = run_cli(capsys, "export", str(out / "result.json"), "--dxf", str(dxf))
    assert rc == 0 and "GROUND" in stdout and "TARGETS" in stdout
    doc = ezdxf.readfile(dxf)
    msp = doc.modelspace()
    assert {e.dxf.layer for e in msp.query("LINE")} >= {"GROUND", "TARGETS", "POSE_FIRST"}
    texts = {e.dxf.text for e in msp.query("TEXT") if e.dxf.layer == "TARGETS"}
    assert texts == {"1", "2", "3", "4", "5"}
    assert len(msp.query("LINE[layer=='TARGETS']")) == 10  # a cross per target
