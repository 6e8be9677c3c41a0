"""The biped with its crank angles solved per point (``cranks="solved"``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mechsynth.problems import DesignError
from mechsynth.problems.biped import N_DIMENSIONS, BipedProblem, table6_design, verify_published

REPRODUCING = (2, 4, 5, 6, 8, 9, 10)


@pytest.fixture(scope="module")
def paper() -> BipedProblem:
    return BipedProblem()


@pytest.fixture(scope="module")
def solved() -> BipedProblem:
    return BipedProblem(cranks="solved")


def _population(n: int, seed: int) -> np.ndarray:
    """Random designs and designs near the published ones (17 dimensions)."""
    rng = np.random.default_rng(seed)
    p = BipedProblem(cranks="solved")
    base = np.array([table6_design(c)[:N_DIMENSIONS] for c in REPRODUCING])
    near = base[rng.integers(0, len(base), n)] + rng.normal(0.0, 0.004, (n, N_DIMENSIONS))
    far = p.lower + rng.random((n, p.dim)) * (p.upper - p.lower)
    return np.vstack([near, far])


def test_variables_and_settings(solved):
    assert solved.dim == N_DIMENSIONS == 17
    assert solved.variables == BipedProblem().variables[:17]
    assert solved.periodic is not None and solved.periodic.sum() == 2
    assert len(solved.constraints) == len(BipedProblem().constraints)
    s = solved.settings()
    json.dumps(s)
    assert s["cranks"] == "solved" and BipedProblem(**s).settings() == s
    with pytest.raises(ValueError, match="cranks"):
        BipedProblem(cranks="free")
    with pytest.raises(ValueError, match="crank_samples"):
        BipedProblem(cranks="solved", crank_samples=3)
    with pytest.raises(DesignError):
        solved.evaluate(np.zeros(37))


def test_solved_is_the_paper_problem_at_the_expanded_design(paper, solved):
    X = _population(400, 1)
    XF = solved.full_design(X)
    assert XF.shape == (800, 37) and np.array_equal(XF[:, :17], X)
    assert np.all((XF[:, 17:] >= 0.0) & (XF[:, 17:] < 2 * np.pi))
    a, b = solved.evaluate(X), paper.evaluate(XF)
    assert np.array_equal(a.f, b.f)
    assert np.array_equal(np.isnan(a.g), np.isnan(b.g))
    assert np.array_equal(np.nan_to_num(a.g), np.nan_to_num(b.g))
    # full_design is the identity on the paper problem, and keeps a 1-D shape
    assert np.array_equal(paper.full_design(XF), XF)
    assert solved.full_design(X[0]).shape == (37,)


@pytest.mark.parametrize("case", REPRODUCING)
def test_solved_cranks_do_at_least_as_well_as_the_published_ones(paper, solved, case):
    """Per point: no farther than the published crank angle wherever that one is feasible."""
    x = table6_design(case)
    xs = solved.full_design(x[:17])

    def per_point(xx):
        pose = paper.pose(xx)
        return np.abs(pose.E - paper.targets(xx[16]))

    d_pub, d_sol = per_point(x), per_point(xs)
    assert np.all(np.isfinite(d_sol))
    # where the published angle meets its position's constraints it is a candidate
    viol = paper.crank_state(x[None, :17], x[None, 17:])[2][0]
    ok = viol == 0.0
    assert ok.sum() >= 15
    assert np.all(d_sol[ok] <= d_pub[ok] + 2e-5)  # the edge bisection resolves ~1e-5 m
    if ok.all():  # published angles all feasible: J can only be as low or lower
        assert solved.evaluate(x[:17]).f[0] <= paper.evaluate(x).f[0] * (1 + 1e-3)


def _scan(paper: BipedProblem, X: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per (design, point): distance at the solved angle (inf if infeasible) and the
    least feasible distance of a 0.05° scan of the crank turn (inf if none)."""
    dense = np.linspace(0.0, 2 * np.pi, 7200, endpoint=False)
    stance = np.isin(np.arange(1, 21), paper.stance_k)
    assert stance.sum() == 13 and stance[19] and not stance[12]
    tx = paper._target_x + X[:, 16:17]
    ty = paper._target_y
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        lm = paper.leg(X[:, :16], dense)
        pen = paper.crank_penalty(lm)  # (all positions, stance positions) x (k, 7200)
        ex, ey = lm.x["E"], lm.y["E"]
        d2 = (ex[:, None] - tx[..., None]) ** 2 + (ey[:, None] - ty[None, :, None]) ** 2
        viol = np.where(stance[None, :, None], pen[1][:, None, :], pen[0][:, None, :])
        best = np.sqrt(np.where(viol == 0.0, d2, np.inf).min(axis=2))
        ex, ey, viol = paper.crank_state(X, T)
        got = np.sqrt((ex - tx) ** 2 + (ey - ty) ** 2)
        got = np.where(viol == 0.0, got, np.inf)
    return got, best


def test_solved_cranks_are_the_closest_feasible_crank_angles(paper, solved):
    """Against a dense scan.  Designs near the published ones (all points within 5 cm):
    99 % of the points within 0.02 mm of the scan's best, all within 1 mm (two local
    minima of almost the same distance: the one with the closer sample is refined);
    95 % of the points of any design."""
    X = _population(60, 5)
    got, best = _scan(paper, X, solved.solve_cranks(X))
    has = np.isfinite(best)
    assert np.array_equal(np.isfinite(got), has)  # a feasible angle is found iff one exists
    near = np.where(has, best, np.inf).max(axis=1) < 0.05
    assert near.sum() >= 40
    ok = got <= best + 2e-5
    assert ok[near].mean() >= 0.99
    assert np.all((np.where(has, got, 0.0) - np.where(has, best, 0.0))[near] <= 1e-3)
    assert ok[has].mean() >= 0.95  # far designs: narrow feasible windows between samples


def test_bad_dimensions_are_flagged_not_raised(solved):
    X = np.array([np.full(17, np.nan), np.zeros(17), np.full(17, 0.2)])
    ev = solved.evaluate(X)
    assert ev.is_imaginary[0] and ev.is_imaginary[1]
    assert not ev.feasible.any()
    T = solved.solve_cranks(X)
    assert T.shape == (3, 20)


def test_describe_reports_the_full_design(solved):
    x = table6_design(6)[:17]
    d = solved.describe(x)
    assert d["full_design"] == solved.report(x).details["full_design"]
    json.dumps(d, allow_nan=False)
    assert d["cranks"] == "solved" and len(d["design"]) == 17
    assert len(d["full_design"]) == 37
    full = np.array(list(d["full_design"].values()))
    assert d["metrics"]["J"] == pytest.approx(float(BipedProblem().evaluate(full).f[0]))
    assert [p["theta2"] for p in d["foot_positions"]] == pytest.approx(list(full[17:]))


def test_verify_published_works_from_a_solved_problem(solved):
    a, b = verify_published(solved), verify_published()
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
