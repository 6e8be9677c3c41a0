"""The knee's Pareto set over objective terms (issue 12): ``front knee --objectives``.

Runs are small (the four-bar knee, whose constraints are inequalities, at a few
thousand evaluations), so these tests check what the files promise, not how good
the front is (README, "A knee a prosthetist would fit", has the measured runs).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from mechsynth.errors import UserError
from mechsynth.pareto import trace_pareto
from mechsynth.problems.knee import KneeProblem

FOURBAR = {"formulation": "fourbar"}
SMALL = {"max_evaluations": 7_000, "feasibility_evaluations": 15_000}


@pytest.fixture(scope="module")
def traced(tmp_path_factory):
    out = tmp_path_factory.mktemp("pareto")
    res = trace_pareto("polode,stability", problem_settings=FOURBAR, seed=3, out_dir=out,
                       **SMALL)
    return res, out


def _dominates(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(a <= b) and np.any(a < b))


def test_front_is_feasible_and_mutually_non_dominated(traced):
    res, _ = traced
    assert res.feasible and len(res.points) >= 2
    p = KneeProblem(**res.problem_settings)
    X = np.array([p.design_vector(q.design) for q in res.points])
    F, ev = p.evaluate_terms(X, res.objectives)
    assert ev.feasible.all()
    # the stored terms are what the problem computes for the stored designs
    np.testing.assert_allclose(F, [[q.terms[t] for t in res.objectives] for q in res.points],
                               rtol=1e-12)
    for i in range(len(F)):
        for j in range(len(F)):
            assert not _dominates(F[i], F[j]) or i == j
    # no feasible anchor dominates a reported design
    for a in res.anchors:
        fa = np.array([a["terms"][t] for t in res.objectives])
        if a["feasible"]:
            assert not any(_dominates(fa, f) for f in F)


def test_files_and_evaluate_round_trip(traced, capsys):
    from mechsynth.cli import main

    res, out = traced
    d = out / "pareto"
    for name in ("pareto.json", "pareto.csv", "pareto.md", "pareto.png"):
        assert (d / name).stat().st_size > 0
    summary = json.loads((d / "pareto.json").read_text())
    assert summary["seed"] == 3 and summary["objectives"] == ["polode", "stability"]
    assert summary["version"] and len(summary["points"]) == len(res.points)
    assert [a["term"] for a in summary["anchors"]] == ["feasibility", "stability"]
    first = res.points[0]
    data = json.loads(first.file.read_text())
    assert data["pareto"]["terms"] == first.terms
    capsys.readouterr()
    assert main(["evaluate", "knee", "--design", str(first.file), "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["feasible"] is True
    # the polode term is the seed objective: re-evaluated from the file, to the bit
    assert ev["objective"] == first.terms["polode"]
    rows = (d / "pareto.csv").read_text().splitlines()
    assert len(rows) == len(res.points) + 1 and rows[0].startswith("point,polode RMS [mm]")


def test_same_seed_same_front(tmp_path):
    kw = {"problem_settings": FOURBAR, "anchors": False, "max_evaluations": 1_200,
          "pop_size": 20, "plot": False}
    a = trace_pareto(["polode", "clearance"], seed=5, out_dir=tmp_path / "a", **kw)
    b = trace_pareto(["polode", "clearance"], seed=5, out_dir=tmp_path / "b", **kw)
    c = trace_pareto(["polode", "clearance"], seed=6, out_dir=tmp_path / "c", **kw)
    assert [p.design for p in a.points] == [p.design for p in b.points]
    assert [p.design for p in a.points] != [p.design for p in c.points]


def test_a_second_run_does_not_overwrite_the_first(tmp_path):
    kw = {"problem_settings": FOURBAR, "anchors": False, "max_evaluations": 300,
          "pop_size": 10, "plot": False}
    a = trace_pareto("polode,height", out_dir=tmp_path, **kw)
    b = trace_pareto("polode,height", out_dir=tmp_path, **kw)
    assert a.pareto_dir != b.pareto_dir and b.note and "already holds" in b.note
    assert (a.pareto_dir / "pareto.json").exists() and (b.pareto_dir / "pareto.json").exists()


def test_toe_clearance_uses_the_normative_gait_unless_one_is_given(tmp_path):
    res = trace_pareto("polode,toe_clearance", problem_settings=FOURBAR, anchors=False,
                       max_evaluations=200, pop_size=10, plot=False, out_dir=tmp_path)
    assert res.problem_settings["suite"]["gait"] == "schwartz2008"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"objectives": "polode"}, "at least two terms"),
        ({"objectives": "polode,speed"}, "unknown term 'speed'; allowed: polode"),
        ({"objectives": "polode,polode"}, "named twice"),
        ({"objectives": "polode,height", "problem": "biped"}, "knee only"),
        ({"objectives": "polode,height", "problem_settings": {"objective": "height"}},
         "set by the front"),
        ({"objectives": "polode,height", "problem_settings": {"sigma": 3}}, "problem 'knee'"),
        ({"objectives": "polode,height", "max_evaluations": 1_000}, "term anchors would get"),
        ({"objectives": "polode,height", "max_evaluations": 0}, "positive integer"),
    ],
)
def test_library_bad_input(kwargs, match, tmp_path):
    with pytest.raises(UserError, match=match):
        trace_pareto(out_dir=tmp_path, **kwargs)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["knee", "--objectives", "polode"], "at least two terms"),
        (["knee", "--objectives", "polode,height", "--bounds", "40,60"],
         "--bounds: option\\(s\\) of the size front"),
        (["knee", "--seed", "3"], "--seed: option\\(s\\) of --objectives"),
        (["biped", "--objectives", "polode,height"], "knee only"),
    ],
)
def test_cli_bad_input(args, match, tmp_path, capsys):
    from mechsynth.cli import main
    from mechsynth.front import front_command

    with pytest.raises(UserError, match=match):
        front_command.main(args=[*args, "--out", str(tmp_path), "--quiet"],
                           standalone_mode=False)
    capsys.readouterr()
    rc = main(["front", *args, "--out", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and len(err.strip().splitlines()) == 1


def test_evaluate_terms_agrees_with_evaluate():
    p = KneeProblem(suite={"gait": "schwartz2008"})
    rng = np.random.default_rng(4)
    X = p.lower + rng.random((300, p.dim)) * (p.upper - p.lower)
    terms = ["polode", "stability", "clearance", "toe_clearance", "height"]
    F, ev = p.evaluate_terms(X, terms)
    base = p.evaluate(X)
    np.testing.assert_array_equal(ev.g, base.g)
    np.testing.assert_array_equal(F[:, 0], base.f)
    assert not np.isnan(F).any()
    for k, t in enumerate(terms[1:], start=1):
        single = KneeProblem(suite={"gait": "schwartz2008"}, objective=t).evaluate(X)
        np.testing.assert_array_equal(F[:, k], single.f)
    with pytest.raises(ValueError, match="unknown"):
        p.evaluate_terms(X[:2], ["polode", "nope"])


def test_auto_levels_where_they_can_be_traced():
    """``levels="auto"``: DEFAULT_LEVELS where the polode, a term a suite constraint
    bounds and the anchors are there; none otherwise; a number is checked."""
    from mechsynth.pareto import DEFAULT_LEVELS, _level_term

    assert _level_term(["polode", "stability", "clearance"], "auto", True, 40_000) == (
        "stability", DEFAULT_LEVELS)
    assert _level_term(["polode", "clearance"], "auto", True, 40_000) == ("clearance",
                                                                        DEFAULT_LEVELS)
    assert _level_term(["polode", "stability"], "auto", False, 40_000) == (None, 0)
    assert _level_term(["polode", "stability"], "auto", True, 40_000, fourbar=True) == (
        None, 0)
    assert _level_term(["polode", "stability"], 2, True, 40_000, fourbar=True) == (
        "stability", 2)
    assert _level_term(["polode", "height"], "auto", True, 40_000) == (None, 0)
    assert _level_term(["stability", "clearance"], "auto", True, 40_000) == (None, 0)
    assert _level_term(["polode", "stability"], 0, True, 40_000) == (None, 0)
    assert _level_term(["polode", "stability"], 3, True, 40_000) == ("stability", 3)
    with pytest.raises(UserError, match="integer >= 0 or 'auto'"):
        _level_term(["polode", "stability"], "many", True, 40_000)


def test_the_six_bar_front_runs_its_auto_levels(traced, tmp_path):
    # the four-bar's front (traced) runs none
    assert "levels" not in traced[0].algorithm_settings
    res = trace_pareto(["polode", "stability"], problem_settings={"stroke_ends": "solved"},
                       seed=2, max_evaluations=9000, feasibility_evaluations=4000,
                       level_evaluations=1000, out_dir=tmp_path, plot=False)
    rows = res.algorithm_settings["levels"]
    assert len(rows) == 4 and all(r["constraint"] == "alpha_min_mm" for r in rows)
    lv = [r["level"] for r in rows]
    assert lv == sorted(lv)
    # denser near the polode end: the gaps grow (LEVEL_SPACING = 2)
    assert np.all(np.diff(np.diff(lv)) > 0)


def test_cli_levels_option(tmp_path, capsys):
    from mechsynth.cli import main

    assert main(["front", "knee", "--objectives", "polode,stability", "--levels", "few",
                 "--out", str(tmp_path)]) == 2
    assert "is not 'auto' or an integer >= 0" in capsys.readouterr().err
