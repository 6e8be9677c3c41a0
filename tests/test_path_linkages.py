"""Path synthesis with every shipped linkage and with a user's description (issue 10)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.cli import main
from mechsynth.kinematics.library import list_linkages, load_linkage
from mechsynth.presets import algorithm_defaults
from mechsynth.problemfile import _true_design, linkage_example_text, parse_problem_text
from mechsynth.problems.path import PathProblem
from mechsynth.run import run

NAMES = [e.name for e in list_linkages()]


def cli(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("name", NAMES)
def test_every_linkage_has_an_exact_feasible_path_problem(name):
    """The example problem of each linkage: its default design is a zero of the objective,
    meets every constraint and lies in the bounds (the problem is set up right)."""
    spec = parse_problem_text(linkage_example_text(name))
    prob = spec.problem
    prog = load_linkage(name).compile()
    lo, hi = prog.input_range
    full = math.isclose(hi - lo, 2 * math.pi)
    q = np.linspace(lo, hi, 12, endpoint=not full)
    x = _true_design(prob, prog, q)
    ev = prob.evaluate(x)
    size = float(np.ptp(prob.targets.real) + np.ptp(prob.targets.imag))
    assert ev.f[0] <= 1e-18 * size**2
    assert ev.feasible[0], [c.name for c, g in zip(prob.constraints, ev.g[0], strict=True)
                            if not g <= 0]
    assert np.all((x >= prob.lower) & (x <= prob.upper))
    rep = prob.report(x)
    assert rep.headline == "rms_distance" and rep.headline_value <= 1e-9 * size
    for pose in rep.poses.values():
        assert "ground" in pose.links and set(pose.ground) <= set(pose.joints)
        assert set(pose.joints) == set(prog.joints)


def _exact_problem(name: str, n: int = 10) -> PathProblem:
    """Targets at ``n`` inputs over the linkage's declared range, timing prescribed.

    The default bounds scale to the targets; where they would cut off the targets'
    own design (Watt II: the pivot D at y = 0, below the scaled box), that
    variable's bounds are widened to hold it, so that an exact answer lies inside.
    """
    prog = load_linkage(name).compile()
    lo, hi = prog.input_range
    full = math.isclose(hi - lo, 2 * math.pi)
    q = np.linspace(lo, hi, n, endpoint=not full)
    z = prog(prog.default_design()[None, :], q).point(prog.tracked[0])[0]
    kw = {"linkage": name, "closed": full,
          "timing": {"start": float(q[0]), "increments": list(np.diff(q))},
          "constraints": {"grashof": False, "crank_shortest": False, "transmission": False}}
    prob = PathProblem(np.c_[z.real, z.imag], **kw)
    x = _true_design(prob, prog, q)
    out = (x < prob.lower) | (x > prob.upper)
    if not out.any():
        return prob
    pad = 0.25 * np.abs(x) + 1e-6
    wide = {prob.variables[i]: (float(min(prob.lower[i], x[i] - pad[i])),
                                float(max(prob.upper[i], x[i] + pad[i])))
            for i in np.flatnonzero(out)}
    return PathProblem(np.c_[z.real, z.imag], bounds=wide, **kw)


def test_exact_problems_hold_their_own_design():
    for name in NAMES:
        if name == "chebyshev":  # every dimension fixed: nothing to synthesise
            continue
        prob = _exact_problem(name)
        prog = load_linkage(name).compile()
        lo, hi = prog.input_range
        q = np.linspace(lo, hi, 10, endpoint=not math.isclose(hi - lo, 2 * math.pi))
        x = _true_design(prob, prog, q)
        assert np.all((x >= prob.lower) & (x <= prob.upper)), name
        assert prob.evaluate(x).f[0] <= 1e-20


#: the linkages whose exact paths the default optimiser recovers at a small budget, and
#: that budget; the others (Stephenson III, Klann, Jansen, the eight-bar, the Watt I
#: knee) end between 4e-7 and 50 at 30,000 evaluations and Stephenson III, Klann and
#: the eight-bar still at 1.5e-3, 7.7e-2 and 3.7e-7 at 300,000 (issue 15 keeps them
#: as benchmarks).  Watt II needs its restarts (100,000 evaluations: 8.7e-30, 3 s).
RECOVERED = {"fourbar": 30_000, "slider_crank": 30_000, "stephenson1": 30_000,
             "hoeken": 30_000, "peaucellier": 30_000, "watt2": 100_000}


@pytest.mark.parametrize("name", list(RECOVERED))
def test_default_optimiser_recovers_an_exact_path(name):
    """Targets sampled from the linkage's own curve at known inputs: recovered to <= 1e-10
    by lshade with the settings ``mechsynth run path`` gives it."""
    prob = _exact_problem(name)
    settings = {**algorithm_defaults("path", "lshade", prob.dim),
                "max_evaluations": RECOVERED[name]}
    r = run(prob, get_algorithm("lshade", **settings), seed=1)
    assert r.feasible and r.objective <= 1e-10


def test_cli_runs_a_shipped_six_bar_and_reproduces_it(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    (tmp_path / "eight.csv").write_text(
        "".join(f"{math.cos(a):.6f},{math.sin(a) * math.cos(a):.6f}\n" for a in t))
    rc, out, err = cli(capsys, "run", "path", "--targets", "eight.csv", "--linkage",
                       "stephenson3", "--max-evals", "3000", "--out", "s3", "--no-plot")
    assert rc == 0, err
    data = json.loads((tmp_path / "s3" / "result.json").read_text())
    assert data["problem_settings"]["linkage"] == "stephenson3"
    assert {"r5", "r6", "sigma", "tau"} <= set(data["design"])
    names = {c["name"] for c in data["constraints"]}
    assert {"motion_assembly", "motion_assembly[G]", "transmission_min[G]"} <= names
    rc, out, _ = cli(capsys, "evaluate", "path", "--design", "s3/result.json", "--json")
    assert rc == 0 and json.loads(out)["objective"] == data["objective"]
    rc, out, _ = cli(capsys, "linkages", "--json")
    listed = [json.loads(line)["name"] for line in out.splitlines()]
    assert listed == NAMES


def test_a_users_linkage_file_in_a_problem_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "proj").mkdir()
    src = load_linkage("fourbar").to_dict()
    src["linkage"]["name"] = "mine"
    (tmp_path / "proj" / "mine.json").write_text(json.dumps(src))
    text = linkage_example_text("fourbar").replace('name = "fourbar"', 'file = "mine.json"')
    (tmp_path / "proj" / "p.toml").write_text(text.replace("max_evaluations = 200000",
                                                           "max_evaluations = 3000"))
    rc, _, err = cli(capsys, "run", "proj/p.toml", "-q", "--no-plot")
    assert rc == 0, err
    data = json.loads((tmp_path / "proj" / "out" / "path-fourbar" / "result.json").read_text())
    assert data["problem_settings"]["linkage"]["linkage"]["name"] == "mine"
    (tmp_path / "proj" / "q.toml").write_text(text.replace('file = "mine.json"',
                                                           'file = "../mine.json"'))
    rc, _, err = cli(capsys, "run", "proj/q.toml")
    assert rc == 2 and "outside the problem file's folder" in err


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"linkage": "nosuch"}, "neither a shipped linkage"),
        ({"tracked": "Z"}, "tracked point 'Z'"),
        ({"linkage": "chebyshev", "timing": {"start": 0.0, "increments": [0.1, 0.1]}},
         "nothing to synthesise"),
    ],
)
def test_bad_linkage_settings_are_clear(kw, needle):
    with pytest.raises(ValueError, match=needle):
        PathProblem([[0, 0], [1, 0.2], [2, 1]], **kw)


def test_linear_input_linkage_is_refused():
    lk = {
        "linkage": {"name": "pushed", "tracked": ["C"]},
        "variables": {"l1": {"kind": "length", "bounds": [0.1, 3], "default": 1.5},
                      "l2": {"kind": "length", "bounds": [0.1, 3], "default": 1.5}},
        "joints": {"O": {"ground": [0, 0]}, "D": {"ground": [2, 0]},
                   "Q": {"slider": {"through": "O", "angle": 0}},
                   "C": {"rrr": {"from": ["Q", "D"], "lengths": ["l1", "l2"]}}},
        "links": {"ground": ["O", "D", "Q"], "bar1": ["Q", "C"], "bar2": ["D", "C"]},
    }
    with pytest.raises(ValueError, match="linear input"):
        PathProblem([[0, 0], [1, 0.2], [2, 1]], linkage=lk)


def test_an_unassembled_target_keeps_the_pairing():
    prob = _exact_problem("fourbar", 6)
    x = np.array([prob.upper[i] if v == "r3" else 0.5 * (prob.lower[i] + prob.upper[i])
                  for i, v in enumerate(prob.variables)])
    rep = prob.report(x)
    assert [p.index for p in rep.points] == list(range(1, 7))
    missing = [p for p in rep.points if p.generated is None]
    for p in missing:
        assert p.distance is None
    data = rep.to_dict()
    assert len(data["points"]["generated"]) == len(data["points"]["targets"]) == 6


def test_discrete_choices_are_reported_as_their_meaning():
    prob = _exact_problem("stephenson3")
    prog = load_linkage("stephenson3").compile()
    q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    from mechsynth.problemfile import _true_design

    x = _true_design(prob, prog, q)
    x[prob.variables.index("sigma")] = -0.3
    choices = prob.report(x).details["choices"]
    assert choices["sigma"] == "circuit -1 (C right of B→D)"
    assert choices["tau"] == "circuit +1 (G left of E→F)"


def test_solved_inputs_as_path_timing():
    """crank_variables='solved': no timing variables; each target's input is the one whose
    tracked point comes closest; the true design is an exact, ordered zero."""
    prog = load_linkage("fourbar").compile()
    q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    z = prog(prog.default_design()[None, :], q).point("P")[0]
    pts = np.c_[z.real, z.imag]
    prob = PathProblem(np.vstack([pts, pts[:1]]), crank_variables="solved")
    assert not any(v.startswith(("theta2", "dtheta2", "rotation")) for v in prob.variables)
    d = dict(zip(prog.columns, prog.default_design(), strict=True))
    x = np.array([d.get(v, 1.0) for v in prob.variables])
    ev = prob.evaluate(x)
    assert ev.f[0] <= 1e-20 and ev.feasible[0]
    th = prob.crank_angles(x)[0]
    np.testing.assert_allclose(np.mod(th - q + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-7)
    rep = prob.report(x)
    assert rep.metrics["rms_distance"] <= 1e-10
    with pytest.raises(ValueError, match="solved inputs"):
        from mechsynth.problems.motion import MotionProblem

        MotionProblem(np.c_[pts[:4], np.zeros(4)], crank_variables="solved")
