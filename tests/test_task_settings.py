"""What a user must be able to say of a task (issue 15): timing from the ground link,
fixed variables, a zero lower bound on a length, bounds on every input angle, and a
result that keeps what a user needs (a thinned history)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.errors import UserError
from mechsynth.kinematics.library import load_linkage
from mechsynth.problemfile import parse_problem_text, parse_timing
from mechsynth.problems.path import PathProblem
from mechsynth.run import HISTORY_ROWS, run, thin_history

PROG = load_linkage("fourbar").compile()


def _curve(theta0: float = 0.7, n: int = 8):
    """A four-bar with its ground link turned by ``theta0``, and its points at n inputs."""
    x = PROG.design(theta0=theta0)
    q = np.linspace(0.0, 2 * np.pi, n, endpoint=False) + 0.3
    z = PROG(x[None, :], q).point("P")[0]
    return x, q, np.c_[z.real, z.imag]


def _vector(prob: PathProblem, x: np.ndarray) -> np.ndarray:
    """The problem's design vector of the linkage design ``x`` (a circuit as described)."""
    def value(v: str) -> float:
        if v in PROG.columns:
            return float(x[PROG.columns.index(v)])
        var = PROG.variable(v)
        return float(var.value if var.value is not None else var.default)

    return np.array([value(v) for v in prob.variables])


# ------------------------------------------------------------------ timing
def test_prescribed_angles_measured_from_the_ground_link():
    x, q, pts = _curve(theta0=0.7)
    rel = PathProblem(pts, closed=True, circuit="fixed",
                      timing={"angles": list(q - 0.7), "relative_to": "ground"})
    absolute = PathProblem(pts, closed=True, circuit="fixed", timing={"angles": list(q - 0.7)})
    xd = _vector(rel, x)
    assert rel.evaluate(xd).f[0] <= 1e-28
    assert absolute.evaluate(xd).f[0] > 1e-3  # the same numbers read from the x axis miss
    np.testing.assert_allclose(rel.crank_angles(xd)[0], q, atol=1e-14)
    # the ground link's angle is a design variable: the timing turns with it
    x2 = x.copy()
    x2[PROG.columns.index("theta0")] += 0.2
    np.testing.assert_allclose(rel.crank_angles(_vector(rel, x2))[0], q + 0.2, atol=1e-14)
    # it is a setting that rebuilds the problem
    again = PathProblem(**rel.settings())
    assert again.settings()["timing"] == {"angles": list(q - 0.7), "relative_to": "ground"}
    assert again.evaluate(xd).f[0] == rel.evaluate(xd).f[0]


def test_relative_timing_in_a_problem_file_and_on_the_command_line():
    x, q, pts = _curve(theta0=0.7)
    deg = [math.degrees(v - 0.7) for v in q]
    text = f"""
[problem]
type = "path"
[units]
length = "m"
angle = "deg"
[targets]
points = {json.dumps(pts.tolist())}
closed = true
[timing]
mode = "absolute"
angles = {json.dumps(deg)}
relative_to = "ground"
"""
    spec = parse_problem_text(text, source="p.toml")
    assert spec.problem.timing.relative_to == "ground"
    assert spec.problem.evaluate(_vector(spec.problem, x)).f[0] <= 1e-20
    bad = text.replace('relative_to = "ground"', 'relative_to = "rocker"')
    with pytest.raises(UserError, match=r"relative_to.*'absolute', 'ground'"):
        parse_problem_text(bad, source="p.toml")
    t = parse_timing("relative_to=ground; step=45", n_rows=9)
    assert t == {"start": None, "increments": [math.radians(45)] * 8, "relative_to": "ground"}
    with pytest.raises(UserError, match="relative_to must be absolute or ground"):
        parse_timing("relative_to=coupler; step=45", n_rows=9)


def test_relative_timing_needs_a_ground_link():
    pts = _curve()[2]
    with pytest.raises(ValueError, match="relative_to must be 'absolute' or 'ground'"):
        PathProblem(pts, timing={"angles": [0.0] * 8, "relative_to": "x"})


# --------------------------------------------------------------- variables
def test_one_number_or_min_equal_max_fixes_a_linkage_variable():
    x, q, pts = _curve()
    free = PathProblem(pts, closed=True, circuit="fixed",
                       timing={"start": 0.3, "increments": list(np.diff(q))})
    fixed = PathProblem(pts, closed=True, circuit="fixed",
                        timing={"start": 0.3, "increments": list(np.diff(q))},
                        bounds={"r1": 1.0, "r3": [1.0, 1.0]})
    assert "r1" not in fixed.variables and "r3" not in fixed.variables
    assert fixed.dim == free.dim - 2
    assert fixed.evaluate(_vector(fixed, x)).f[0] <= 1e-28
    again = PathProblem(**fixed.settings())
    assert again.variables == fixed.variables
    # a group cannot be fixed, nor a length at zero, nor a circuit at anything but ±1
    for bounds, needle in (({"lengths": [1.0, 1.0]}, "need min < max"),
                           ({"r1": 0.0}, "fixed length must be positive"),
                           ({"sigma": 0.5}, "fixed at 1 or -1"),
                           ({"r2": [-1.0, 2.0]}, "minimum >= 0")):
        with pytest.raises(ValueError, match=needle):
            PathProblem(pts, bounds=bounds)


def test_a_length_may_have_a_zero_lower_bound():
    pts = _curve()[2]
    p = PathProblem(pts, bounds={"r2": [0.0, 2.0], "lengths": [0.0, 5.0]})
    assert p.lower[p.variables.index("r2")] == 0.0
    assert p.lower[p.variables.index("r3")] == 0.0
    X = p.lower + np.random.default_rng(0).random((200, p.dim)) * (p.upper - p.lower)
    X[:, p.variables.index("r2")] = 0.0
    ev = p.evaluate(X)  # a degenerate design evaluates (to a verdict), never raises
    assert ev.f.shape == (200,)


def test_fixed_variables_and_zero_bounds_in_a_problem_file():
    pts = _curve()[2]
    text = f"""
[problem]
type = "path"
[units]
length = "m"
angle = "rad"
[targets]
points = {json.dumps(pts.tolist())}
[bounds]
r1 = 1.0
r4 = [0.8, 0.8]
r2 = [0, 2]
"""
    p = parse_problem_text(text, source="p.toml").problem
    assert "r1" not in p.variables and "r4" not in p.variables
    assert p.lower[p.variables.index("r2")] == 0.0
    for line, needle in (("lengths = [1, 1]", "min 1 is not below max 1"),
                         ("r3 = [-1, 2]", "must not be negative"),
                         ("r3 = 0", "must not be negative")):
        with pytest.raises(UserError, match=needle):
            parse_problem_text(text + line + "\n", source="p.toml")


def test_bounds_on_every_free_input_angle():
    """With free timing as increments, ``theta2_k`` (k >= 2) is not a variable: its
    bounds are a declared constraint on the input's direction at target k."""
    x, q, pts = _curve(theta0=0.0)
    p = PathProblem(pts, closed=True, circuit="fixed",
                    bounds={"theta2_3": [1.0, 1.2], "theta2_5": [-3.0, -2.0]})
    names = p.constraint_names
    assert "input_bounds[3]" in names and "input_bounds[5]" in names
    i3, i5 = names.index("input_bounds[3]"), names.index("input_bounds[5]")
    xd = np.zeros(p.dim)
    xd[[p.variables.index(v) for v in PROG.columns]] = x
    xd[p.variables.index("theta2_1")] = q[0]
    for k in range(2, 9):
        xd[p.variables.index(f"dtheta2_{k}")] = q[k - 1] - q[k - 2]
    xd[p.variables.index("rotation")] = 1.0
    g = p.evaluate(xd).g[0]
    th = p.crank_angles(xd)[0]  # θ3 = 0.3 + π/2 ≈ 1.87: outside [1, 1.2]
    assert g[i3] == pytest.approx(th[2] - 1.2)
    a5 = -3.0 + np.mod(th[4] + 3.0, 2 * np.pi)  # θ5 = 0.3 + π ≡ −2.70: inside
    assert g[i5] == pytest.approx(a5 + 2.0) and g[i5] < 0
    assert "theta2_3" in p.bound_keys()
    with pytest.raises(ValueError, match="unknown bounds key 'theta2_9'"):
        PathProblem(pts, closed=True, bounds={"theta2_9": [0.0, 1.0]})


# ------------------------------------------------------------------ result
def test_history_is_thinned_to_what_a_user_needs():
    rows = [{"gen": i, "best_f": 1.0 / (i + 1)} for i in range(5000)]
    t = thin_history(rows)
    assert len(t) <= HISTORY_ROWS and t[0] is rows[0] and t[-1] is rows[-1]
    assert [r["gen"] for r in t] == sorted(r["gen"] for r in t)
    assert thin_history(rows[:50]) == rows[:50]
    # a step of the convergence curve survives the thinning
    steps = [{"gen": i, "best_f": 1.0 if i < 2777 else 0.5} for i in range(5000)]
    assert any(r["gen"] == 2777 for r in thin_history(steps))


def test_a_run_records_its_history_length_and_stays_small(tmp_path):
    pts = _curve()[2]
    r = run(PathProblem(pts, closed=True), get_algorithm("lshade", max_evaluations=40_000),
            seed=0)
    d = r.to_dict()
    assert d["history_records"] > HISTORY_ROWS >= len(d["history"])
    assert len(json.dumps(d)) < 400_000


# --------------------------------------------------------- tolerance bands
def test_a_target_within_its_tolerance_costs_nothing():
    x, q, pts = _curve(theta0=0.0)
    shifted = pts.copy()
    shifted[2] += [0.03, 0.0]  # target 3 moved off the curve by 0.03
    kw = dict(closed=True, circuit="fixed", timing={"start": 0.3, "increments": list(np.diff(q))})
    exact = PathProblem(shifted, **kw)
    banded = PathProblem(shifted, tolerance=0.05, **kw)
    tight = PathProblem(shifted, tolerance=[0.0] * 2 + [0.01] + [0.0] * 5, **kw)
    xd = _vector(exact, x)
    assert exact.evaluate(xd).f[0] == pytest.approx(0.03**2)
    assert banded.evaluate(xd).f[0] == 0.0
    assert tight.evaluate(xd).f[0] == pytest.approx(0.02**2)
    ev, R = tight.evaluate_residuals(xd[None, :])
    assert (R**2).sum() == pytest.approx(ev.f[0], rel=1e-12)
    rep = tight.report(xd)
    assert rep.metrics["points_met"] == 7.0
    assert rep.details["tolerance"]["met"][2] is False
    assert any("missed: 3" in n for n in rep.notes)
    assert PathProblem(**tight.settings()).settings()["tolerance"] == tight.settings()["tolerance"]
    for bad, needle in ((-0.1, "finite and >= 0"), ([0.1, 0.2], "2 tolerances for 8")):
        with pytest.raises(ValueError, match=needle):
            PathProblem(shifted, tolerance=bad, **kw)


def _write(tmp_path, name: str, text: str):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_tolerances_and_times_from_a_csv(tmp_path):
    from mechsynth.problemfile import load_problem_file, parse_path_csv, path_problem

    x, q, pts = _curve(theta0=0.0, n=8)
    period = 1.6
    t = (q - q[0]) / (2 * np.pi) * period  # constant crank speed, one cycle in 1.6 s
    rows = "\n".join(f"{a:.15g},{b:.15g},{1000 * s:.15g},{0.002}"
                     for (a, b), s in zip(pts, t, strict=True))
    csv = _write(tmp_path, "gait.csv", "x,y,t_ms,tol\n" + rows + "\n")
    _, extras = parse_path_csv(csv.read_text(), source="gait.csv")
    np.testing.assert_allclose(extras["t"], t, atol=1e-12)
    np.testing.assert_allclose(extras["tol"], 0.002)
    prob = path_problem(str(csv), closed=True, circuit="fixed")
    assert prob.timing_mode == "increments" and prob.timing.start is None
    np.testing.assert_allclose(prob.timing.setting["increments"], np.diff(q), atol=1e-9)
    assert prob.tolerance is not None and np.allclose(prob.tolerance, 0.002)
    assert prob.variables[-1] == "theta2_start"
    xd = np.r_[[float(x[PROG.columns.index(v)]) for v in prob.variables[:-1]], q[0]]
    assert prob.evaluate(xd).f[0] <= 1e-20
    # the problem file: timed by default, or mode = "timed" with a period
    toml = """
[problem]
type = "path"
[units]
length = "m"
angle = "deg"
[targets]
csv = "gait.csv"
closed = true
[constraints]
circuit = 1
"""
    f = _write(tmp_path, "p.toml", toml)
    spec = load_problem_file(f)
    assert spec.problem.timing_mode == "increments" and spec.problem.tolerance is not None
    f2 = _write(tmp_path, "p2.toml", toml + '[timing]\nmode = "timed"\nperiod = 3.2\n')
    inc = load_problem_file(f2).problem.timing.setting["increments"]
    np.testing.assert_allclose(inc, np.diff(q) / 2, atol=1e-9)
    f3 = _write(tmp_path, "p3.toml", toml + '[timing]\nmode = "free"\n')
    with pytest.raises(UserError, match="t column times the targets"):
        load_problem_file(f3)
    f4 = _write(tmp_path, "p4.toml", toml + '[timing]\nmode = "timed"\nperiod = 0.5\n')
    with pytest.raises(UserError, match="more than one crank turn"):
        load_problem_file(f4)


def test_bad_timed_samples_name_their_line(tmp_path):
    from mechsynth.problemfile import parse_path_csv

    with pytest.raises(UserError, match=r"line 4: the sample's time repeats the time of line 3"):
        parse_path_csv("x,y,t\n0,0,0\n1,0,0.1\n2,1,0.1\n3,0,0.3\n", source="g.csv")
    with pytest.raises(UserError, match=r"line 3: the sample's time comes before"):
        parse_path_csv("x,y,t\n0,0,0.2\n1,0,0.1\n2,1,0.3\n", source="g.csv")
    with pytest.raises(UserError, match=r"line 3: missing t value"):
        parse_path_csv("x,y,t\n0,0,0\n1,0,\n2,1,0.3\n", source="g.csv")
    with pytest.raises(UserError, match=r"line 2: a negative tolerance"):
        parse_path_csv("x,y,tol\n0,0,-1\n1,0,0\n2,1,0\n", source="g.csv")
    with pytest.raises(UserError, match="column 't' has the unit 'mm'"):
        parse_path_csv("x,y,t_mm\n0,0,0\n1,0,1\n2,1,2\n", source="g.csv")
