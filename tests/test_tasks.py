"""Motion and function generation on any one-input linkage (issue 11)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.cli import main
from mechsynth.kinematics.library import load_linkage
from mechsynth.problemfile import parse_problem_text
from mechsynth.problems.function import (
    FunctionProblem,
    chebyshev_points,
    freudenstein_fourbar,
    mapped_function,
    parse_function,
)
from mechsynth.problems.motion import MotionProblem, wrap
from mechsynth.run import run

PROG = load_linkage("fourbar").compile()
X0 = PROG.default_design()


def cli(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def _poses(q):
    m = PROG(X0[None, :], q)
    P = m.point("P")[0]
    return np.c_[P.real, P.imag, m.link_angle("coupler")[0] + 0.4]


def _true_motion_design(prob: MotionProblem, q) -> np.ndarray:
    d = dict(zip(PROG.columns, X0, strict=True))
    x = np.zeros(prob.dim)
    for i, v in enumerate(prob.variables):
        if v in d:
            x[i] = d[v]
    x[prob.variables.index("phi_offset")] = 0.4
    x[prob.variables.index("theta2_1")] = q[0]
    for k in range(1, len(q)):
        x[prob.variables.index(f"dtheta2_{k + 1}")] = q[k] - q[k - 1]
    x[prob.variables.index("rotation")] = 1.0
    x[prob.variables.index("sigma")] = 1.0
    return x


def test_motion_problem_has_the_guiding_four_bar_as_an_exact_zero():
    q = np.linspace(0.3, 2.0, 5)
    prob = MotionProblem(_poses(q))
    assert prob.link == "coupler" and "phi_offset" in prob.variables
    x = _true_motion_design(prob, q)
    ev = prob.evaluate(x)
    assert ev.f[0] <= 1e-24 and ev.feasible[0]
    rep = prob.report(x)
    assert rep.headline == "rms_position" and rep.metrics["rms_angle_deg"] <= 1e-9
    frames = rep.details["motion"]["frames"]
    assert len(frames) == 5 and abs(frames[2]["angle_error_deg"]) <= 1e-9
    # an orientation error counts: 1 degree off at every pose
    x2 = x.copy()
    x2[prob.variables.index("phi_offset")] += math.radians(1)
    assert prob.evaluate(x2).f[0] == pytest.approx(5 * (prob.length_scale
                                                        * math.radians(1)) ** 2, rel=1e-9)


def test_wrap():
    np.testing.assert_allclose(wrap([0.0, math.pi, -math.pi, 3 * math.pi, 2.0]),
                               [0.0, math.pi, math.pi, math.pi, 2.0])


def test_freudenstein_recovers_the_four_bar_exactly():
    q = np.array([0.3, 1.1, 2.0])
    psi = PROG(X0[None, :], q).link_angle("rocker")[0]
    sol = freudenstein_fourbar(q, psi)
    d = dict(zip(PROG.columns, X0, strict=True))
    for k in ("r1", "r2", "r3", "r4"):
        assert sol[k] == pytest.approx(d[k], rel=1e-12)


def test_function_generation_is_recovered_exactly():
    """Targets from a four-bar's own rocker: the default optimiser, seeded by Freudenstein
    through triples of the points, reaches zero."""
    q = chebyshev_points(0.3, 2.0, 5)
    psi = PROG(X0[None, :], q).link_angle("rocker")[0]
    prob = FunctionProblem(np.c_[q, psi])
    assert prob.output == "rocker"
    assert set(prob.variables) == {"r2", "r3", "r4", "psi0", "theta2_start", "sigma"}
    assert prob.initial_designs() is not None
    for seed in (1, 2):
        r = run(prob, get_algorithm("lshade", max_evaluations=5000), seed=seed)
        assert r.feasible and r.objective <= 1e-10


def test_function_structural_error_over_the_range():
    t, expr = mapped_function("log10(x)", (1.0, 10.0), (0.0, math.radians(90)),
                              (0.0, math.radians(60)), 5)
    f = parse_function(expr)
    np.testing.assert_allclose(f(t[:, 0]), t[:, 1], atol=1e-12)
    np.testing.assert_allclose(np.degrees(t[:, 0]), 45 - 45 * np.cos((2 * np.arange(1, 6) - 1)
                                                                        * math.pi / 10))
    prob = FunctionProblem(t, function=expr)
    r = run(prob, get_algorithm("lshade", max_evaluations=8000), seed=1)
    m = r.metrics
    assert m["structural_error_max_deg"] >= m["max_error_deg"] - 1e-9
    assert r.report["curves"]["function"] and r.report["curves"]["output"]


@pytest.mark.parametrize("bad", ["__import__('os')", "x.real", "lambda x: x", "open('f')",
                                 "x if x else 1", "[x]", "sin(x, 2)", "y + 1", ""])
def test_function_expressions_are_parsed_not_executed(bad):
    with pytest.raises(ValueError, match="function"):
        parse_function(bad)


def test_cli_function_and_motion(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, out, err = cli(capsys, "run", "function", "--function", "log10(x)", "--x-range", "1,10",
                       "--input-range", "0,90", "--output-range", "0,60", "--max-evals", "3000",
                       "--out", "fn", "--no-plot")
    assert rc == 0, err
    data = json.loads((tmp_path / "fn" / "result.json").read_text())
    assert data["problem"] == "function" and "log10" in data["problem_settings"]["function"]
    rc, out, _ = cli(capsys, "evaluate", "function", "--design", "fn/result.json", "--json")
    assert rc == 0 and json.loads(out)["objective"] == data["objective"]
    q = np.linspace(0.3, 2.0, 5)
    P = _poses(q)
    (tmp_path / "p.csv").write_text("x,y,angle_deg\n" + "".join(
        f"{a:.12f},{b:.12f},{math.degrees(c):.12f}\n" for a, b, c in P))
    rc, _, err = cli(capsys, "run", "motion", "--targets", "p.csv", "--max-evals", "3000",
                     "--out", "mo", "--no-plot", "-q")
    assert rc == 0, err
    data = json.loads((tmp_path / "mo" / "result.json").read_text())
    np.testing.assert_allclose(np.array(data["problem_settings"]["targets"])[:, 2], P[:, 2],
                               atol=1e-12)
    rc, _, err = cli(capsys, "run", "function", "--targets", "p.csv")
    assert rc == 2 and "header does not name one input and one output" in err
    rc, _, err = cli(capsys, "run", "motion", "--targets", "p.csv", "--function", "x")
    assert rc == 2 and "'function' problem only" in err


def test_problem_files_for_motion_and_function():
    fn = parse_problem_text('''
[problem]
type = "function"
[units]
length = "m"
angle = "deg"
[function]
expression = "x**2"
x_range = [0, 1]
input_range = [30, 120]
output_range = [10, 80]
points = 4
''')
    p = fn.problem
    assert isinstance(p, FunctionProblem) and p.n_points == 4
    assert math.degrees(p.inputs[0]) > 30 and math.degrees(p.outputs[-1]) < 80
    q = np.linspace(0.3, 2.0, 5)
    rows = ", ".join(f"[{a:.12g}, {b:.12g}, {math.degrees(c):.12g}]" for a, b, c in _poses(q))
    mo = parse_problem_text(f'''
[problem]
type = "motion"
link = "coupler"
[units]
length = "m"
angle = "deg"
[targets]
points = [{rows}]
''')
    assert isinstance(mo.problem, MotionProblem)
    np.testing.assert_allclose(mo.problem.target_angles, _poses(q)[:, 2], atol=1e-10)


def test_burmester_finds_the_guiding_dyads_of_five_poses():
    from mechsynth.problems.burmester import burmester_dyads

    q = np.linspace(0.3, 2.0, 5)
    m = PROG(X0[None, :], q)
    P = m.point("P")[0]
    dyads = burmester_dyads(P, m.link_angle("coupler")[0])
    centres = [c for c, _ in dyads]
    A = complex(m.x["A"][0, 0], m.y["A"][0, 0])
    D = complex(m.x["D"][0, 0], m.y["D"][0, 0])
    assert any(abs(c - A) < 1e-9 for c in centres) and any(abs(c - D) < 1e-9 for c in centres)
    for c, z in dyads:  # every dyad keeps its circle point on its circle
        M = P + np.exp(1j * m.link_angle("coupler")[0]) * z
        assert np.ptp(np.abs(M - c)) <= 1e-9


@pytest.mark.parametrize("n", [3, 4, 5, 7])
def test_motion_generation_is_recovered_exactly(n):
    """Poses from a known four-bar's coupler: the default optimiser, seeded by Burmester's
    exact four-bars, reaches <= 1e-10 (issue 11)."""
    q = np.linspace(0.3, 2.0, n)
    prob = MotionProblem(_poses(q))
    assert prob.initial_designs() is not None
    r = run(prob, get_algorithm("lshade", max_evaluations=5000), seed=1)
    assert r.feasible and r.objective <= 1e-10
