"""DE/rand/1/bin (seed 002, Algorithm 1), its helpers, and the algorithm registry."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import (
    ALGORITHMS,
    Termination,
    UnknownAlgorithmError,
    algorithm_class,
    get_algorithm,
)
from mechsynth.algorithms.de import (
    DE,
    _draw_indices,
    population_stats,
    resolve_termination,
)
from mechsynth.algorithms.ga import BinaryGA
from mechsynth.algorithms.selection import Seed002Rule
from mechsynth.evaluation import Evaluation
from toy_problems import G06, G08, DiskQuadratic, ImaginaryDisk, Sphere


class Counting:
    """Wraps a problem and records every evaluate call's batch size."""

    def __init__(self, problem) -> None:
        self.problem = problem
        self.lower, self.upper = problem.lower, problem.upper
        self.batches: list[int] = []

    def evaluate(self, X):
        self.batches.append(X.shape[0])
        return self.problem.evaluate(X)


# ------------------------------------------------------------------ indices
def test_indices_distinct_and_not_self() -> None:
    rng = np.random.default_rng(0)
    for n in (4, 5, 20, 101):
        for _ in range(50):
            r = _draw_indices(rng, n)
            i = np.arange(n)
            assert r.shape == (3, n) and r.min() >= 0 and r.max() < n
            assert (r[0] != i).all() and (r[1] != i).all() and (r[2] != i).all()
            assert (r[0] != r[1]).all() and (r[0] != r[2]).all() and (r[1] != r[2]).all()


def test_indices_uniform_over_ordered_triples() -> None:
    # n = 4: for each i the 6 orderings of the other three are equally likely
    rng = np.random.default_rng(1)
    draws = np.concatenate([_draw_indices(rng, 4) for _ in range(6000)], axis=1)  # (3, 24000)
    i = np.tile(np.arange(4), 6000)
    code = (i * 64 + draws[0] * 16 + draws[1] * 4 + draws[2]).astype(int)
    counts = np.bincount(code, minlength=256)
    counts = counts[counts > 0]
    assert counts.size == 24  # 4 individuals × 3! orderings
    expected = 24000 / 24
    chi2 = ((counts - expected) ** 2 / expected).sum()
    assert chi2 < 60.0  # 23 dof: P(chi2 > 60) ~ 4e-5


# ------------------------------------------------------------- optimisation
@pytest.mark.parametrize(
    ("problem", "kwargs", "tol"),
    [
        (Sphere(), {}, 1e-10),
        (DiskQuadratic(), {}, 1e-8),
        (ImaginaryDisk(), {}, 1e-8),
        (G08(), {}, 1e-8),
        (G06(), {"rule": "deb", "cr": 0.9, "f_range": (0.5, 0.9)}, 1e-3),
    ],
    ids=["sphere", "disk", "imaginary", "g08", "g06-deb"],
)
def test_finds_known_optimum(problem, kwargs, tol) -> None:
    res = DE(**kwargs).minimize(problem, seed=3)
    assert res.feasible
    assert res.f == pytest.approx(problem.f_opt, abs=tol)
    np.testing.assert_allclose(res.x, problem.x_opt, atol=1e-3)
    assert res.nit == 500 and res.nfev == 20 * 501


def test_imaginary_problem_starts_mostly_imaginary_and_ends_feasible() -> None:
    res = DE().minimize(ImaginaryDisk(), seed=0)
    assert res.history[0]["imaginary_frac"] > 0.3
    assert res.history[-1]["feasible_frac"] == 1.0
    assert res.extra["inf_percent"] == 0.0


def test_seed002_rule_never_loses_feasibility_or_best() -> None:
    res = DE().minimize(ImaginaryDisk(), seed=5)
    best = np.array([h["best_f"] for h in res.history])
    finite = best[np.isfinite(best)]
    assert (np.diff(finite) <= 0).all()
    frac = np.array([h["feasible_frac"] for h in res.history])
    assert (np.diff(frac) >= 0).all()  # a feasible slot only takes a feasible child


def test_population_best_is_result_and_inside_bounds() -> None:
    p = DiskQuadratic()
    res = DE(generations=50).minimize(p, seed=2)
    pe = res.population_evaluation
    i = int(Seed002Rule().order(pe)[0])
    np.testing.assert_array_equal(res.x, res.population[i])
    assert res.f == pe.f[i]
    assert (res.population >= p.lower).all() and (res.population <= p.upper).all()


@pytest.mark.parametrize("mode", ["reinit", "clip", "reflect", "midpoint"])
def test_bound_handling_keeps_trials_inside(mode) -> None:
    # optimum on the upper bound: trials leave the box all the time
    p = Counting(Sphere(dim=4, center=5.0))
    seen: list[np.ndarray] = []
    inner = p.problem.evaluate

    def spy(X):
        seen.append(X.copy())
        return inner(X)

    p.problem.evaluate = spy
    res = DE(generations=150, bound_handling=mode).minimize(p, seed=0)
    allX = np.concatenate(seen)
    assert (allX >= -5.0).all() and (allX <= 5.0).all()
    assert res.extra["repaired_components"] > 0
    assert res.f < 1e-3
    if mode == "clip":
        assert (res.x == 5.0).all()


def test_vectorised_generation_equals_per_individual_algorithm_1() -> None:
    """Algorithm 1 written per individual and per gene, fed the same random numbers."""
    p = ImaginaryDisk()
    NP, D, G, CR, (flo, fhi) = 6, 2, 25, 0.45, (0.3, 0.9)
    lo, hi = p.lower, p.upper
    rule = Seed002Rule()
    rng = np.random.default_rng(11)
    X = lo + rng.random((NP, D)) * (hi - lo)
    for _ in range(G):
        F = rng.uniform(flo, fhi)
        u = rng.random((NP, 3))
        j_rand = rng.integers(0, D, NP)
        crand = rng.random((NP, D))
        Xn = X.copy()
        for i in range(NP):
            # offsets from i, drawn without replacement as in _draw_indices
            d = [int(u[i, 0] * (NP - 1)) + 1]
            for k, span in ((1, NP - 2), (2, NP - 3)):
                dk = int(u[i, k] * span) + 1
                for taken in sorted(d):
                    dk += dk >= taken
                d.append(dk)
            r0, r1, r2 = ((i + dk) % NP for dk in d)
            assert len({i, r0, r1, r2}) == 4
            trial = np.empty(D)
            for j in range(D):
                if crand[i, j] <= CR or j == j_rand[i]:
                    trial[j] = X[r0, j] + F * (X[r1, j] - X[r2, j])
                else:
                    trial[j] = X[i, j]
                trial[j] = min(max(trial[j], lo[j]), hi[j])
            if rule.better(p.evaluate(trial[None]), p.evaluate(X[i][None]))[0]:
                Xn[i] = trial
        X = Xn
    res = DE(pop_size=NP, generations=G, cr=CR, bound_handling="clip").minimize(p, seed=11)
    np.testing.assert_array_equal(res.population, X)


# ------------------------------------------------------------ reproducibility
def test_same_seed_identical_different_seed_differs() -> None:
    p = G08()
    a = DE(generations=60).minimize(p, seed=42)
    b = DE(generations=60).minimize(p, seed=42)
    c = DE(generations=60).minimize(p, seed=43)
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.x, b.x)
    assert _nan_equal(a.history, b.history) and _nan_equal(a.extra, b.extra)
    assert not np.array_equal(a.population, c.population)


def _nan_equal(x, y) -> bool:
    return json.dumps(x, sort_keys=True) == json.dumps(y, sort_keys=True)


def test_seed_sequence_accepted() -> None:
    p = Sphere()
    ss = np.random.SeedSequence(7)
    a = DE(generations=20).minimize(p, seed=ss)
    b = DE(generations=20).minimize(p, seed=np.random.SeedSequence(7))
    np.testing.assert_array_equal(a.population, b.population)


# --------------------------------------------------------------- termination
def test_one_evaluate_call_per_generation_and_nfev() -> None:
    p = Counting(Sphere())
    res = DE(generations=37).minimize(p, seed=0)
    assert p.batches == [20] * 38
    assert res.nfev == 20 * 38 and res.nit == 37
    assert len(res.history) == 38 and res.history[-1]["nfev"] == res.nfev
    assert "generation limit" in res.message


def test_evaluation_budget_is_exact_with_a_partial_generation() -> None:
    p = Counting(Sphere())
    res = DE(termination=Termination(max_evaluations=173)).minimize(p, seed=0)
    assert res.nfev == 173 and sum(p.batches) == 173
    assert p.batches[-1] == 13
    assert "evaluation budget" in res.message


def test_target_stagnation_time_callback() -> None:
    p = Sphere()
    res = DE(termination={"target": 1e-3}).minimize(p, seed=0)
    assert res.f <= 1e-3 and res.nit < 500 and "target" in res.message
    # previous generation had not reached it
    assert res.history[-2]["best_f"] > 1e-3

    flat = Sphere(center=0.0)
    flat.evaluate = lambda X: Evaluation(np.zeros(len(X)), np.zeros((len(X), 0)), np.zeros(0, bool))
    res = DE(termination={"stagnation": 7}).minimize(flat, seed=0)
    assert res.nit == 7 and "no improvement" in res.message

    res = DE(generations=None, termination={"max_time": 0.05}).minimize(p, seed=0)
    assert "time limit" in res.message and res.wall_time < 2.0

    calls: list[dict] = []

    def cb(info):
        calls.append(info)
        return info["gen"] >= 4

    res = DE().minimize(p, seed=0, callback=cb)
    assert res.nit == 4 and len(calls) == 5 and res.message == "stopped by callback"


def test_generation_limit_is_the_smaller_one() -> None:
    assert DE(generations=30, termination={"max_generations": 10}).termination.max_generations == 10
    assert DE(generations=5, termination={"max_generations": 10}).termination.max_generations == 5
    t = resolve_termination({"target": 1.0}, 3, target=2.0)
    assert t.target == 2.0 and t.max_generations == 3


def test_rules_by_name_run() -> None:
    for rule in ("deb", "epsilon"):
        res = DE(rule=rule, generations=100).minimize(DiskQuadratic(), seed=0)
        assert res.feasible and res.f == pytest.approx(DiskQuadratic().f_opt, abs=1e-3)
        assert DE(rule=rule).settings()["rule"]["rule"] == rule


def test_generations_zero_is_the_initial_population() -> None:
    res = DE(generations=0).minimize(Sphere(), seed=0)
    assert res.nit == 0 and res.nfev == 20 and len(res.history) == 1


# -------------------------------------------------------------- statistics
def test_population_stats_hand_made() -> None:
    imag = np.array([True, False])
    f = np.array([3.0, 1.0, 2.0, 6.0, 0.5, np.nan, 0.1])
    g = np.array(
        [
            [-1, -1],
            [-1, -1],
            [-1, 0.0],
            [-1, -1],
            [-1, 2.0],  # infeasible
            [-1, -1],  # NaN objective: not a real design (imaginary)
            [1.0, -1],  # imaginary
        ]
    )
    s = population_stats(Evaluation(f, g, imag))
    assert s["J_best"] == 1.0
    assert s["J_mean"] == 3.0
    assert s["J_std"] == pytest.approx(math.sqrt(((3 - 3) ** 2 + 4 + 1 + 9) / 3))  # ddof=1
    assert s["J_median"] == 2.5
    assert s["inf_percent"] == pytest.approx(300 / 7)
    assert s["imaginary_percent"] == pytest.approx(200 / 7)
    assert s["infeasible_percent"] == pytest.approx(100 / 7)
    assert (s["n"], s["n_feasible"], s["n_infeasible"], s["n_imaginary"]) == (7, 4, 1, 2)
    json.dumps(s)

    one = population_stats(Evaluation(np.array([2.0, 1.0]), np.array([[-1.0], [1.0]]), [True]))
    assert one["J_best"] == one["J_mean"] == one["J_median"] == 2.0 and one["J_std"] == 0.0
    assert one["inf_percent"] == 50.0
    none = population_stats(Evaluation(np.array([2.0]), np.array([[1.0]]), [True]))
    assert math.isnan(none["J_best"]) and math.isnan(none["J_std"])
    assert none["inf_percent"] == 100.0


def test_result_extra_has_table4_figures_of_last_population() -> None:
    res = DE(generations=30).minimize(ImaginaryDisk(), seed=1)
    s = population_stats(res.population_evaluation)
    for k in ("J_best", "J_mean", "J_std", "J_median", "inf_percent"):
        assert res.extra[k] == s[k] or (math.isnan(res.extra[k]) and math.isnan(s[k]))


# ------------------------------------------------------------ bad settings
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pop_size": 3}, "pop_size"),
        ({"pop_size": 20.5}, "pop_size"),
        ({"cr": 1.2}, r"cr \(CR\) must be a number in \[0, 1\]"),
        ({"cr": -0.1}, "cr"),
        ({"generations": -1}, "generations"),
        ({"f_range": (0.9, 0.3)}, "f_range"),
        ({"f_range": (0.0, 0.5)}, "f_range"),
        ({"f_range": 0.5}, "f_range"),
        ({"bound_handling": "wrap"}, "reinit, clip, reflect, midpoint"),
        ({"rule": "nope"}, "seed002, deb, epsilon"),
        ({"rule": "epsilon", "rule_options": {"theta": 2.0}}, "theta"),
        ({"rule": "deb", "rule_options": {"bogus": 1}}, "rule_options"),
        ({"generations": None}, "no budget"),
        ({"termination": {"max_gens": 3}}, "unknown key"),
        ({"termination": {"max_evaluations": 0}}, "max_evaluations"),
        ({"termination": {"max_time": -1.0}}, "max_time"),
    ],
)
def test_bad_settings_raise(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        DE(**kwargs)


def test_budget_smaller_than_population_raises() -> None:
    with pytest.raises(ValueError, match="smaller than the initial population"):
        DE(termination={"max_evaluations": 10}).minimize(Sphere(), seed=0)


def test_bad_bounds_raise() -> None:
    p = Sphere()
    p.upper = p.lower - 1.0
    with pytest.raises(ValueError, match="upper < lower"):
        DE().minimize(p, seed=0)


def test_settings_json() -> None:
    s = DE().settings()
    assert json.loads(json.dumps(s)) == s
    assert s["pop_size"] == 20 and s["generations"] == 500 and s["cr"] == 0.45
    assert s["f_range"] == [0.3, 0.9] and s["rule"] == {"rule": "seed002"}


# ----------------------------------------------------------------- registry
def test_registry() -> None:
    assert {"ga", "de", "lshade"} <= set(ALGORITHMS)
    assert ALGORITHMS["lshade"] == "mechsynth.algorithms.lshade:LShade"
    assert algorithm_class("de") is DE and algorithm_class("ga") is BinaryGA
    de = get_algorithm("de", pop_size=10, cr=0.9)
    assert isinstance(de, DE) and de.pop_size == 10 and de.cr == 0.9
    assert isinstance(get_algorithm("ga", pop_size=10), BinaryGA)
    for exc in (KeyError, ValueError):
        with pytest.raises(exc, match="known algorithms: de, ga, lshade"):
            get_algorithm("pso")
    assert str(UnknownAlgorithmError("x")) == "x"
    with pytest.raises(ValueError, match="pop_size"):
        get_algorithm("de", pop_size=2)
