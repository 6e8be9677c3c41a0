"""The knee with its stroke ends solved (``stroke_ends="solved"``, problems/knee_ends.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.problems import get_problem
from mechsynth.problems.base import DesignError
from mechsynth.problems.knee import verify_published
from mechsynth.problems.knee_data import TABLE4_DESIGN
from mechsynth.problems.knee_ends import ATOL, collinear_angles, solve_stroke_ends

FULL = get_problem("knee")
SOLVED = get_problem("knee", stroke_ends="solved")
ENDS = ("flexion_extension", "flexion_max", "inactive_joint[1]", "inactive_joint[6]")


#: Table 4's dimensions with crank angles near its ends (verify_published: A, B, E
#: collinear at θ2 = 1.4239 and 5.9769 rad) and four stroke points between them
THETA2 = {"theta2_1": 1.3, "theta2_2": 2.5, "theta2_3": 3.5, "theta2_4": 4.5,
          "theta2_5": 5.5, "theta2_6": 6.1}


def _published() -> np.ndarray:
    return np.array([{**TABLE4_DESIGN, **THETA2}[v] for v in FULL.variables])


def _reduced(x: np.ndarray) -> np.ndarray:
    return x[..., SOLVED._keep]


def test_variables_drop_r6_r7_and_bounds_follow():
    assert SOLVED.dim == 17
    assert "r6" not in SOLVED.variables and "r7" not in SOLVED.variables
    assert SOLVED.full_variables == FULL.variables
    np.testing.assert_array_equal(SOLVED.lower, FULL.lower[SOLVED._keep])
    np.testing.assert_array_equal(SOLVED.upper, FULL.upper[SOLVED._keep])
    assert SOLVED.settings()["stroke_ends"] == "solved"
    assert "stroke_ends" not in FULL.settings()  # the seed problem's settings unchanged
    assert get_problem("knee", **SOLVED.settings()).dim == 17


@pytest.mark.parametrize("kwargs", [{"formulation": "fourbar"},
                                    {"inactive_joints": "literal"},
                                    {"inactive_joints": "off"},
                                    {"stroke_ends": "both"}])
def test_settings_it_cannot_take_are_refused(kwargs):
    with pytest.raises(ValueError, match="stroke_ends"):
        get_problem("knee", **{"stroke_ends": "solved", **kwargs})


def test_the_published_design_solved_meets_eqs_9_to_14_exactly():
    """Table 4 nearly meets eqs. 9-14 (θ6 0.71° and 65.39° at its collinear angles):
    solved, its ends sit where A, B, E are collinear and the thigh at 0° and 65°."""
    x = _published()
    full = SOLVED.full_design(_reduced(x))
    m = SOLVED.program(full[None, :13], full[[13, 18]])
    ex, ey = m.x["E"][0], m.y["E"][0]
    ax, ay = full[10], full[11]
    t = full[[13, 18]]
    cross = (ex - ax) * np.sin(t) - (ey - ay) * np.cos(t)
    np.testing.assert_allclose(cross, 0.0, atol=1e-9)
    th6 = np.degrees(np.arctan2(m.y["G"][0] - ey, m.x["G"][0] - ex))
    np.testing.assert_allclose(th6, [0.0, 65.0], atol=1e-9)
    # the closed form: |G - F| = r7 at both ends, |G - E| = r6
    np.testing.assert_allclose(np.hypot(m.x["G"][0] - m.x["F"][0], m.y["G"][0] - m.y["F"][0]),
                               full[6], rtol=1e-12)
    # the collinear angles verify_published finds by its own root search
    np.testing.assert_allclose(full[[13, 18]], verify_published()["inactive_joint_crank_angles"],
                               atol=1e-9)
    # θ6 missed 0° and 65° by 0.71° and 0.39° there: r6, r7 move a little from Table 4's
    assert abs(full[5] - x[5]) < 2.0 and abs(full[6] - x[6]) < 2.0  # 18.37, 11.33 mm
    g = SOLVED.evaluate(_reduced(x)).g[0]
    idx = [SOLVED.constraint_names.index(n) for n in ENDS]
    assert np.all(g[idx] <= -0.99e-4)  # |residual| − 1e-4, residual ~0


def test_evaluation_equals_the_full_problem_at_the_solved_design():
    rng = np.random.default_rng(3)
    X = SOLVED.lower + rng.random((300, SOLVED.dim)) * (SOLVED.upper - SOLVED.lower)
    X[0] = _reduced(_published())
    F = SOLVED.full_design(X)
    a, b = SOLVED.evaluate(X), FULL.evaluate(F)
    np.testing.assert_array_equal(a.f, b.f)
    np.testing.assert_array_equal(a.g, b.g)
    assert F.shape == (300, 19)
    assert np.all((F >= FULL.lower) & (F <= FULL.upper))  # solved r6, r7 clipped to bounds
    # a design's value does not depend on the designs evaluated with it
    for i in (0, 5, 77):
        one = SOLVED.evaluate(X[i])
        assert one.f[0] == a.f[i] and np.array_equal(one.g[0], a.g[i], equal_nan=True)


def test_where_the_ends_solve_eqs_9_to_14_hold_and_elsewhere_they_judge():
    """On random designs: wherever two collinear angles exist and r6, r7 fall inside
    their bounds with G on circuit tau, the four end constraints are met; the others
    keep their own angles (a graded miss of eqs. 13-14), never NaN."""
    rng = np.random.default_rng(7)
    X = SOLVED.lower + rng.random((20000, SOLVED.dim)) * (SOLVED.upper - SOLVED.lower)
    # Grashof crank-rockers r2 < r3 < r4 < r1 (the lengths sorted)
    X[:, [1, 2, 3, 0]] = np.sort(X[:, [0, 1, 2, 3]], axis=1)
    ev = SOLVED.evaluate(X)
    idx = [SOLVED.constraint_names.index(n) for n in ENDS]
    g = ev.g[:, idx]
    lower_ok = np.all(ev.g[:, :6] <= 0, axis=1)  # Grashof (two collinear angles), triangles
    F = SOLVED.full_design(X)
    inside = (F[:, 5] > 0) & (F[:, 5] < 60) & (F[:, 6] > 0) & (F[:, 6] < 60)
    assembled = np.isfinite(g).all(axis=1)
    sel = lower_ok & inside & assembled
    assert sel.sum() > 20
    # G = E + r6·u at both ends, on the circuit tau = +1 (left of E -> F), or not
    m = SOLVED.program(F[:, :13], F[:, [13, 18]])
    u = np.exp(1j * np.radians(np.array(SOLVED.flexion_deg)))
    gx = m.x["E"] + F[:, 5:6] * u.real
    gy = m.y["E"] + F[:, 5:6] * u.imag
    left = ((m.x["F"] - m.x["E"]) * (gy - m.y["E"]) - (m.y["F"] - m.y["E"]) * (gx - m.x["E"]))
    on_tau = (left > 0).all(axis=1)
    met = (g <= 0).all(axis=1)
    assert (sel & on_tau).sum() > 20
    np.testing.assert_array_equal(met[sel], on_tau[sel])
    # the inactive joints hold wherever the lower loop is a crank-rocker
    np.testing.assert_array_less(g[lower_ok & assembled, 2:], 0.0)
    assert not np.isnan(ev.f[np.isfinite(ev.f)]).any()


def test_a_crank_rocker_has_exactly_two_collinear_angles():
    """The closed form's candidates, checked by the description's own joints: on every
    Grashof crank-rocker (r2 < r3 < r4 < r1, r1 + r2 <= r3 + r4) with a triangle BCE,
    exactly two put E on the crank's line, to round-off (the others miss by >= 1e-3)."""
    rng = np.random.default_rng(11)
    X = FULL.lower + rng.random((5000, 19)) * (FULL.upper - FULL.lower)
    X[:, [1, 2, 3, 0]] = np.sort(X[:, [0, 1, 2, 3]], axis=1)
    ok = np.all(FULL.evaluate(X).g[:, :5] <= 0, axis=1)  # Grashof, triangle BCE
    assert ok.sum() > 500
    cand = collinear_angles(X[:, :13])
    q = np.where(np.isfinite(cand), cand, 0.0)
    with np.errstate(invalid="ignore"):
        m = FULL.program(X[:, :13], q)
        res = np.abs((m.x["E"] - X[:, 10:11]) * np.sin(q) - (m.y["E"] - X[:, 11:12]) * np.cos(q))
    valid = np.isfinite(cand) & (res <= ATOL)
    assert np.all(valid[ok].sum(axis=1) == 2)
    r = res[np.isfinite(cand) & np.isfinite(res)]
    assert r[r <= ATOL].max() < 1e-10 and r[r > ATOL].min() > 1e-4


def test_no_collinear_angle_keeps_the_design_own_angles():
    x = _reduced(_published()).copy()
    # a lower loop that never assembles: no sample brackets a root
    x[0] = 60.0
    x[1:4] = 0.5
    full = SOLVED.full_design(x)
    assert full[13] == x[11] and full[18] == x[16]
    assert full[5] == full[6] == 30.0
    ev = SOLVED.evaluate(x)
    assert not ev.feasible[0]


def test_solver_shapes_and_its_own_module():
    x = _published()[None, :]
    t1, t6, r6, r7 = solve_stroke_ends(FULL.program, x[:, :13], x[:, [13, 18]], (0.0, 65.0),
                                       (0.0, 60.0))
    assert t1.shape == t6.shape == r6.shape == r7.shape == (1,)
    assert 0.0 <= t1[0] < 2 * np.pi and 0.0 <= t6[0] < 2 * np.pi


def test_report_cycle_and_terms_read_the_full_design():
    xr = _reduced(_published())
    rep = SOLVED.report(xr)
    full = SOLVED.full_design(xr)
    assert rep.details["design"] == SOLVED.design_dict(xr)
    assert rep.details["full_design"]["r6"] == pytest.approx(full[5])
    assert rep.metrics["flexion_1_deg"] == pytest.approx(0.0, abs=1e-6)
    assert rep.metrics["flexion_6_deg"] == pytest.approx(65.0, abs=1e-6)
    assert rep.metrics["objective"] == SOLVED.evaluate(xr).f[0]
    cyc = SOLVED.cycle(xr, n_frames=6)
    assert len(cyc["frames"]) == 6
    F, ev = SOLVED.evaluate_terms(xr[None, :], ["polode", "stability"])
    assert F[0, 0] == ev.f[0] == SOLVED.evaluate(xr).f[0]
    with pytest.raises(DesignError):
        SOLVED.report(_published())  # a 19-vector is not this problem's design


def test_a_short_run_is_feasible_and_reproducible():
    alg = get_algorithm("lshade", max_evaluations=4000)
    a = alg.minimize(SOLVED, seed=2)
    b = alg.minimize(SOLVED, seed=2)
    assert a.feasible and np.array_equal(a.x, b.x) and a.f == b.f


def test_a_problem_file_runs_it_and_evaluate_reproduces(tmp_path, monkeypatch, capsys):
    from mechsynth.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "knee.toml").write_text(
        '[problem]\ntype = "knee"\nstroke_ends = "solved"\n\n[units]\nlength = "mm"\n'
        'angle = "rad"\n\n[algorithm]\nname = "lshade"\nsettings = { max_evaluations = 3000 }\n')
    assert main(["run", "knee.toml", "--out", "o", "--no-plot", "-q"]) == 0
    data = json.loads((tmp_path / "o" / "result.json").read_text())
    assert data["problem_settings"]["stroke_ends"] == "solved"
    assert set(data["design"]) == set(SOLVED.variables)
    assert set(data["report"]["full_design"]) == set(FULL.variables)
    capsys.readouterr()
    assert main(["evaluate", "knee", "--design", "o/result.json", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["objective"] == data["objective"]


def test_the_six_bar_pareto_front_solves_its_stroke_ends(tmp_path, capsys):
    """``front knee --objectives``: the six-bar's eqs. 9-14 solved unless told otherwise
    (as equalities the set collapses to copies of one design, README)."""
    from mechsynth.cli import main

    base = ["front", "knee", "--objectives", "polode,stability", "--max-evals", "6000", "-q",
            "--no-anchors"]
    assert main([*base, "--out", str(tmp_path / "a")]) == 0
    summary = json.loads((tmp_path / "a" / "pareto" / "pareto.json").read_text())
    files = sorted((tmp_path / "a" / "pareto").glob("P*.json"))
    assert files
    first = json.loads(files[0].read_text())
    assert first["problem_settings"]["stroke_ends"] == "solved"
    assert set(first["design"]) == set(SOLVED.variables)
    assert "stroke_ends" in json.dumps(summary)
    assert main([*base, "--stroke-ends", "variables", "--out", str(tmp_path / "b")]) == 0
    first = json.loads(sorted((tmp_path / "b" / "pareto").glob("P*.json"))[0].read_text())
    assert "stroke_ends" not in first["problem_settings"]
    capsys.readouterr()
    assert main(["front", "knee", "--stroke-ends", "solved", "--out", str(tmp_path / "c")]) == 2
    assert "--stroke-ends" in capsys.readouterr().err


def test_a_solved_design_without_its_settings_gets_a_way_out(tmp_path, monkeypatch, capsys):
    from mechsynth.cli import main

    monkeypatch.chdir(tmp_path)
    xr = _reduced(_published())
    (tmp_path / "d.json").write_text(json.dumps(SOLVED.design_dict(xr)))
    assert main(["evaluate", "knee", "--design", "d.json"]) == 2
    err = capsys.readouterr().err
    assert "missing variable(s) r6, r7" in err and "--stroke-ends solved" in err
    assert main(["evaluate", "knee", "--design", "d.json", "--stroke-ends", "solved",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["objective"] == SOLVED.evaluate(xr).f[0]


def test_the_polode_does_not_read_r8_r10_with_solved_ends():
    """What the Pareto set's polode end searches: r8, r10 move F (the upper loop) only."""
    assert SOLVED.polode_free_variables == ("r8", "r10") and FULL.polode_free_variables == ()
    rng = np.random.default_rng(5)
    X = SOLVED.lower + rng.random((400, SOLVED.dim)) * (SOLVED.upper - SOLVED.lower)
    X[:, [1, 2, 3, 0]] = np.sort(X[:, [0, 1, 2, 3]], axis=1)
    Y = X.copy()
    for v in SOLVED.polode_free_variables:
        i = SOLVED.variables.index(v)
        Y[:, i] = SOLVED.lower[i] + rng.random(400) * (SOLVED.upper[i] - SOLVED.lower[i])
    a, b = SOLVED.evaluate(X), SOLVED.evaluate(Y)
    np.testing.assert_array_equal(a.f, b.f)
    assert not np.array_equal(a.g, b.g, equal_nan=True)


def test_the_pareto_set_searches_its_polode_end(tmp_path):
    from mechsynth.pareto import _eps_nondominated, trace_pareto

    res = trace_pareto(["polode", "stability"], problem_settings={"stroke_ends": "solved"},
                       seed=2, max_evaluations=9000, feasibility_evaluations=4000,
                       out_dir=tmp_path, plot=False, levels=0)
    end = res.algorithm_settings["polode_end"]
    assert end["variables"] == ["r8", "r10"] and 1 <= end["kept"] <= end["designs"]
    # the polode end comes out of the search's budget, not on top of it
    assert res.evaluations == res.algorithm_settings["feasibility_evaluations"] + 9000
    # ε-dominance: copies within eps are one; a better row keeps its place
    F = np.array([[1.0, 5.0], [1.0, 5.0005], [2.0, 1.0], [np.inf, 0.0]])
    assert _eps_nondominated(F, np.array([0.01, 0.01])).tolist() == [True, False, True, False]


def test_epsilon_levels_seed_the_set_and_none_is_lost(tmp_path):
    """``levels``: ε-constraint runs of the polode under α bounds between the polode end
    and the stability anchor; each feasible one is in the set or dominated by a member."""
    from mechsynth.pareto import trace_pareto

    res = trace_pareto(["polode", "stability"], problem_settings={"stroke_ends": "solved"},
                       seed=2, max_evaluations=9000, feasibility_evaluations=4000,
                       out_dir=tmp_path, plot=False, levels=2, level_evaluations=2000)
    rows = res.algorithm_settings["levels"]
    assert [r["constraint"] for r in rows] == ["alpha_min_mm"] * 2
    assert rows[0]["level"] < rows[1]["level"]
    S = np.array([[p.terms["polode"], p.terms["stability"]] for p in res.points])
    for r in rows:
        if not r["feasible"]:
            continue
        assert -r["terms"]["stability"] >= r["level"] - 1e-9  # the bound held
        f = np.array([r["terms"]["polode"], r["terms"]["stability"]])
        inside = np.any(np.all(np.isclose(S, f, rtol=1e-12, atol=0), axis=1))
        dominated = np.any(np.all(S <= f, axis=1) & np.any(S < f, axis=1))
        assert inside or dominated
    # the levels' evaluations are on top of the budget, like the feasibility anchor's
    assert res.evaluations == (res.algorithm_settings["feasibility_evaluations"] + 9000
                               + sum(r["evaluations"] for r in rows))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"levels": 2, "anchors": False}, "needs the anchors"),
    ({"levels": 2, "objectives": ["polode", "height"]}, "no term of polode, height"),
    ({"levels": 2, "objectives": ["stability", "clearance"]}, "name polode"),
    ({"levels": -1}, "integer >= 0"),
    ({"levels": 1, "level_evaluations": 10}, ">= 1000"),
])
def test_bad_levels_are_refused(kwargs, match, tmp_path):
    from mechsynth.errors import UserError
    from mechsynth.pareto import trace_pareto

    kw = {"objectives": ["polode", "stability"], **kwargs}
    with pytest.raises(UserError, match=match):
        trace_pareto(kw.pop("objectives"), problem_settings={"stroke_ends": "solved"},
                     max_evaluations=9000, feasibility_evaluations=1000, out_dir=tmp_path,
                     plot=False, **kw)
