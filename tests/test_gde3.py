"""GDE3: Pareto helpers on hand-computed cases, fronts of known test problems, contracts."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from numpy.typing import NDArray

from mechsynth.algorithms.base import Termination
from mechsynth.algorithms.gde3 import (
    GDE3,
    MOResult,
    _prune_iterative,
    crowding_distance,
    nondominated_rank,
)
from mechsynth.algorithms.selection import EpsilonRule
from mechsynth.evaluation import Evaluation

RULES = ("epsilon", "deb", "seed002")


def _ev(n: int, g: NDArray[np.float64] | None = None, imag: NDArray[np.bool_] | None = None
        ) -> Evaluation:
    if g is None:
        g = np.zeros((n, 0))
    if imag is None:
        imag = np.zeros(g.shape[1], dtype=bool)
    return Evaluation(f=np.zeros(n), g=g, imaginary=imag)


# ----------------------------------------------------------------------------- problems
class ZDT1:
    """Zitzler, Deb & Thiele (2000); front f2 = 1 − sqrt(f1), f1 in [0, 1]."""

    def __init__(self, d: int = 10) -> None:
        self.lower, self.upper = np.zeros(d), np.ones(d)
        self.rows = 0

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        self.rows += X.shape[0]
        f1 = X[:, 0]
        g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
        f2 = g * (1.0 - np.sqrt(f1 / g))
        return np.column_stack([f1, f2]), _ev(X.shape[0])


class TNK:
    """Tanaka et al. (1995): f = x; the front lies on the wavy boundary g1 = 0."""

    lower = np.array([1e-12, 1e-12])
    upper = np.array([np.pi, np.pi])

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        x1, x2 = X[:, 0], X[:, 1]
        g1 = -(x1**2) - x2**2 + 1.0 + 0.1 * np.cos(16.0 * np.arctan(x1 / x2))
        g2 = (x1 - 0.5) ** 2 + (x2 - 0.5) ** 2 - 0.5
        return X.copy(), _ev(X.shape[0], np.column_stack([g1, g2]))

    @staticmethod
    def front(n: int = 20001) -> NDArray[np.float64]:
        """Dense reference front: g1 = 0 in polar form r² = 1 + 0.1 cos 16θ, filtered."""
        th = np.linspace(1e-6, np.pi / 2 - 1e-6, n)
        r = np.sqrt(1.0 + 0.1 * np.cos(16.0 * th))
        P = np.column_stack([r * np.cos(th), r * np.sin(th)])
        P = P[((P - 0.5) ** 2).sum(axis=1) <= 0.5]
        P = P[np.argsort(P[:, 0])]
        best_before = np.minimum.accumulate(np.r_[np.inf, P[:-1, 1]])
        return P[P[:, 1] < best_before]  # 2-D non-dominated filter (sweep)


class DTLZ2:
    """Deb et al. (2002) with 3 objectives: the front is the unit sphere's positive octant."""

    def __init__(self, d: int = 7) -> None:
        self.lower, self.upper = np.zeros(d), np.ones(d)

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        g = ((X[:, 2:] - 0.5) ** 2).sum(axis=1)
        a, b = 0.5 * np.pi * X[:, 0], 0.5 * np.pi * X[:, 1]
        F = (1.0 + g)[:, None] * np.column_stack(
            [np.cos(a) * np.cos(b), np.cos(a) * np.sin(b), np.sin(a)]
        )
        return F, _ev(X.shape[0])


class Holes:
    """f = (x1, 1 − x1 + x2²) with a NaN objective for x1 < 0.3, f1 = −inf for
    0.45 < x1 < 0.5, a NaN constraint for x1 > 0.8: all of them on the true front."""

    lower, upper = np.zeros(2), np.ones(2)

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        x1, x2 = X[:, 0], X[:, 1]
        F = np.column_stack([x1, 1.0 - x1 + x2**2])
        F[x1 < 0.3, 1] = np.nan
        F[(x1 > 0.45) & (x1 < 0.5), 0] = -np.inf
        g = np.where(x1 > 0.8, np.nan, -1.0)[:, None]
        return F, _ev(X.shape[0], g, np.array([True]))


class Needle:
    """Feasible only in a ball of radius 0.01 around ``c`` in [0, 1]^5."""

    c = np.array([0.3, 0.6, 0.2, 0.8, 0.5])
    lower, upper = np.zeros(5), np.ones(5)

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        g = ((X - self.c) ** 2).sum(axis=1, keepdims=True) - 1e-4
        return np.column_stack([X[:, 0], 1.0 - X[:, 0]]), _ev(X.shape[0], g)


class Angle:
    """A periodic angle θ in [0, 2π] whose best values sit at θ = 0 ≡ 2π."""

    lower = np.array([0.0, 0.0])
    upper = np.array([2 * np.pi, 1.0])
    periodic = np.array([True, False])

    def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
        th, y = X[:, 0], X[:, 1]
        w = 1.0 - np.cos(th)
        return np.column_stack([y + w, 1.0 - y + w]), _ev(X.shape[0])


# ----------------------------------------------------------------------------- helpers
def test_nondominated_rank_hand_computed() -> None:
    F = np.array([
        [1, 5], [2, 3], [3, 1], [2, 4], [4, 4], [1, 5], [np.inf, 0], [np.nan, np.nan],
    ], dtype=float)
    # (2,4) is dominated by (2,3); (4,4) by (2,4); NaN counts as +inf: (inf, 0) is on
    # the first front (nothing has f2 <= 0), (nan, nan) is dominated by everything;
    # the duplicate (1,5) shares the first front
    assert nondominated_rank(F).tolist() == [0, 0, 0, 1, 2, 0, 0, 3]
    assert nondominated_rank(np.zeros((0, 2))).tolist() == []
    assert nondominated_rank(np.array([[1.0, 2.0]])).tolist() == [0]
    assert nondominated_rank(np.array([[3.0], [1.0], [2.0], [1.0]])).tolist() == [2, 0, 1, 0]


def test_nondominated_rank_matches_brute_force() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        n, k = int(rng.integers(1, 25)), int(rng.integers(1, 4))
        F = rng.integers(0, 4, (n, k)).astype(float)
        rank = np.full(n, -1)
        left, r = set(range(n)), 0
        while left:
            front = {j for j in left if not any(
                np.all(F[i] <= F[j]) and np.any(F[i] < F[j]) for i in left)}
            for j in front:
                rank[j] = r
            left -= front
            r += 1
        assert nondominated_rank(F).tolist() == rank.tolist()


def test_crowding_distance_hand_computed() -> None:
    # ranges 5 and 5; f1 order 0,1,2,5 -> row1 (2-0)/5, row2 (5-1)/5; f2 order
    # 0,2,3,5 -> row2 (3-0)/5, row1 (5-2)/5; the duplicate of row 1 gets 0, the
    # row with a NaN 0, the boundary rows inf
    F = np.array([[0, 5], [1, 3], [2, 2], [5, 0], [1, 3], [np.nan, 1]], dtype=float)
    np.testing.assert_allclose(crowding_distance(F), [np.inf, 1.0, 1.4, np.inf, 0.0, 0.0])
    # a constant objective contributes nothing
    np.testing.assert_allclose(
        crowding_distance(np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]])), [np.inf, 1.0, np.inf]
    )
    # at most two distinct points: all inf (copies 0)
    assert crowding_distance(np.array([[0.0, 1.0], [1.0, 0.0]])).tolist() == [np.inf, np.inf]
    assert crowding_distance(np.array([[1.0, 1.0], [1.0, 1.0]])).tolist() == [np.inf, 0.0]
    assert crowding_distance(np.array([[np.inf, 1.0]])).tolist() == [0.0]
    assert crowding_distance(np.zeros((0, 2))).tolist() == []


def test_iterative_pruning_equals_recomputing_crowding() -> None:
    """The incremental pruning = remove argmin of a fresh crowding_distance, repeat."""

    def naive(F: NDArray[np.float64], keep: int) -> NDArray[np.int64]:
        cur = np.arange(F.shape[0])
        while cur.size > keep:
            cur = np.delete(cur, int(np.argmin(crowding_distance(F[cur]))))
        return cur

    rng = np.random.default_rng(1)
    for _ in range(300):
        n, k = int(rng.integers(1, 30)), int(rng.integers(1, 4))
        if rng.random() < 0.5:
            F = rng.integers(0, 5, (n, k)).astype(float)  # ties and duplicates
        else:
            F = rng.random((n, k))
        keep = int(rng.integers(1, n + 1))
        np.testing.assert_array_equal(_prune_iterative(F, keep), naive(F, keep))


# ----------------------------------------------------------------------------- fronts
def test_zdt1_converges_and_covers_the_front() -> None:
    p = ZDT1(10)
    r = GDE3().minimize(p, Termination(max_evaluations=20_000), seed=0)
    assert isinstance(r, MOResult)
    assert r.nfev == p.rows == 20_000
    assert r.X.shape == (r.F.shape[0], 10) and r.F.shape[1] == 2
    assert r.X.shape[0] >= 90  # the population is (nearly) all on the front
    gap = r.F[:, 1] - (1.0 - np.sqrt(r.F[:, 0]))
    assert gap.max() < 0.03, gap.max()  # seeds 0-9: worst 0.0092
    assert np.ptp(r.F[:, 0]) >= 0.8
    assert nondominated_rank(r.F).max() == 0
    assert np.all(np.diff(r.F[:, 0]) >= 0)  # sorted by the first objective
    assert r.feasible and r.evaluation.feasible.all()
    assert len(r.history) == r.nit + 1 and r.history[-1]["nfev"] == r.nfev
    assert r.history[-1]["n_front"] == r.X.shape[0]


@pytest.mark.parametrize("rule", RULES)
def test_tnk_constrained_front(rule: str) -> None:
    r = GDE3(rule=rule).minimize(TNK(), Termination(max_evaluations=10_000), seed=3)
    assert r.evaluation.feasible.all() and np.all(r.evaluation.g <= 0)
    P = TNK.front()
    dist = np.sqrt(((r.F[:, None, :] - P[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    assert dist.max() < 0.05, dist.max()  # seeds 0-9, three rules: worst 0.021
    assert np.ptp(r.F[:, 0]) >= 0.9  # the front spans f1 in [0, 1.04]
    assert r.history[-1]["feasible_frac"] == 1.0


def test_dtlz2_three_objectives_on_the_sphere() -> None:
    # DTLZ2 is separable: small CR (GDE3's advice for such problems); with the default
    # CR = 0.9 the distance variables converge far more slowly in three objectives
    r = GDE3(CR=0.2).minimize(DTLZ2(7), Termination(max_evaluations=10_000), seed=0)
    radius = np.sqrt((r.F**2).sum(axis=1))
    assert np.abs(radius - 1.0).max() < 0.01  # seeds 0-9: worst 0.0028
    assert r.X.shape[0] >= 90
    assert np.all(r.F.max(axis=0) > 0.9)  # each objective's extreme reached


@pytest.mark.parametrize("rule", RULES)
def test_non_finite_values_never_win(rule: str) -> None:
    r = GDE3(pop_size=40, rule=rule).minimize(
        Holes(), Termination(max_evaluations=4_000), seed=0
    )
    assert np.isfinite(r.F).all()
    assert r.evaluation.feasible.all()
    x1 = r.X[:, 0]
    assert not np.any(x1 < 0.3) and not np.any(x1 > 0.8)
    assert not np.any((x1 > 0.45) & (x1 < 0.5))
    assert r.X.shape[0] >= 20 and np.ptp(x1) > 0.4  # both finite pieces of the front


def test_all_nan_problem_returns_one_row() -> None:
    class AllNaN(ZDT1):
        def evaluate_objectives(self, X: NDArray[np.float64]) -> tuple[NDArray, Evaluation]:
            F, ev = super().evaluate_objectives(X)
            return np.full_like(F, np.nan), ev

    r = GDE3(pop_size=10).minimize(AllNaN(3), Termination(max_generations=3), seed=0)
    assert r.X.shape == (1, 3) and not r.feasible
    assert np.all(r.F == np.inf) and r.nit == 3 and r.nfev == 40


# ----------------------------------------------------------------------------- contracts
def test_same_seed_bit_identical_different_seed_differs() -> None:
    alg = GDE3(pop_size=30)
    term = Termination(max_evaluations=2_000)
    a = alg.minimize(TNK(), term, seed=7)
    b = alg.minimize(TNK(), term, seed=7)
    c = alg.minimize(TNK(), term, seed=8)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    np.testing.assert_array_equal(a.population, b.population)
    assert [h for h in a.history] == [h for h in b.history]
    assert a.X.shape != c.X.shape or not np.array_equal(a.X, c.X)


def test_x0_enters_the_initial_population() -> None:
    x0 = np.array([Needle.c, Needle.c + 2.0])  # the second row is clipped to the box
    r = GDE3(pop_size=20).minimize(Needle(), Termination(max_evaluations=20), seed=0, x0=x0)
    assert r.nit == 0
    np.testing.assert_array_equal(r.population[0], Needle.c)
    np.testing.assert_array_equal(r.population[1], np.ones(5))


@pytest.mark.parametrize(("rule", "options"), [("deb", {}), ("epsilon", {"theta": 0.0})])
def test_feasible_x0_keeps_a_rare_feasible_region(rule: str, options: dict) -> None:
    # feasibility is rare (ball volume ~5e-10): the run with x0 is feasible, the one
    # without is not.  (Under ε with the default theta = 0.2 the feasible x0 is only
    # ε-tied with the near-feasible rows while ε > 0 and may be pruned by crowding:
    # 1 seed in 10 at this budget; theta = 0 starts at ε = 0 since x0 is feasible.)
    alg = GDE3(pop_size=20, rule=rule, rule_options=options)
    term = Termination(max_evaluations=300)
    with_x0 = alg.minimize(Needle(), term, seed=0, x0=Needle.c)
    without = alg.minimize(Needle(), term, seed=0)
    assert with_x0.feasible and with_x0.evaluation.feasible.all()
    assert not without.feasible and without.X.shape[0] == 1


def test_more_x0_rows_than_pop_size_are_all_evaluated_then_truncated() -> None:
    p = ZDT1(3)
    x0 = np.random.default_rng(0).random((25, 3))
    r = GDE3(pop_size=10).minimize(p, Termination(max_evaluations=25), seed=0, x0=x0)
    assert p.rows == 25 and r.population.shape == (10, 3)
    assert all(any(np.array_equal(row, x) for x in x0) for row in r.population)


def test_budget_generations_and_callback() -> None:
    p = ZDT1(3)
    r = GDE3(pop_size=12).minimize(p, Termination(max_evaluations=100), seed=0)
    assert r.nfev == p.rows == 100 and "evaluation budget" in r.message
    assert r.population.shape == (12, 3)
    r = GDE3(pop_size=12).minimize(ZDT1(3), {"max_generations": 5}, seed=0)
    assert r.nit == 5 and r.nfev == 72 and "generation limit" in r.message
    seen: list[int] = []

    def cb(rec: dict) -> bool:
        seen.append(rec["gen"])
        return rec["gen"] >= 2

    r = GDE3(pop_size=12).minimize(ZDT1(3), Termination(max_generations=50), seed=0, callback=cb)
    assert seen == [0, 1, 2] and r.nit == 2 and r.message == "stopped by callback"
    r = GDE3(pop_size=12).minimize(ZDT1(3), Termination(max_time=0.2), seed=0)
    assert "time limit" in r.message and r.wall_time < 5.0


def test_periodic_variable_wraps() -> None:
    term = Termination(max_evaluations=2_000)
    r = GDE3(pop_size=20).minimize(Angle(), term, seed=0)
    th = r.population[:, 0]
    assert np.all((th >= 0) & (th <= 2 * np.pi))
    assert np.all(np.cos(r.X[:, 0]) > 0.99)  # at θ ≈ 0 ≡ 2π (seeds 0-9: worst 0.9965)
    assert r.extra["periodic"] == [0]
    # an all-False mask is no mask: bit-identical to a problem without one
    class NoWrap(Angle):
        periodic = np.array([False, False])

    class Plain(Angle):
        periodic = None

    a, b = GDE3(pop_size=20).minimize(NoWrap(), term, seed=1), GDE3(pop_size=20).minimize(
        Plain(), term, seed=1)
    np.testing.assert_array_equal(a.population, b.population)
    assert a.extra["periodic"] is None
    with pytest.raises(ValueError, match="periodic"):
        class Bad(Angle):
            periodic = np.array([True])

        GDE3().minimize(Bad(), term, seed=0)


def test_settings_rules_and_validation() -> None:
    alg = GDE3(rule="deb", rule_options={"normalize": False}, pop_size=50)
    s = alg.settings()
    json.dumps(s)
    assert s == {"algorithm": "gde3", "pop_size": 50, "F": 0.5, "CR": 0.9, "rule": "deb",
                 "rule_options": {"normalize": False}, "pruning": "iterative"}
    assert GDE3().population_size(19) == 100 and GDE3().population_size(37) == 185
    # a Rule instance is copied per run (its state untouched) and reported
    rule = EpsilonRule(tc=0.3)
    before = copy.deepcopy(rule.__dict__)
    r = GDE3(rule=rule, pop_size=20).minimize(TNK(), Termination(max_evaluations=400), seed=0)
    assert rule.__dict__.keys() == before.keys() and rule.scale is None
    assert r.extra["rule"]["tc"] == 0.3 and "epsilon" in r.history[-1]
    assert GDE3(rule=rule).settings()["rule_options"] == {"theta": 0.2, "tc": 0.3, "cp": 5.0}
    json.dumps(r.extra)
    for bad in ({"F": 0.0}, {"CR": 1.5}, {"pop_size": 3}, {"rule": "nope"},
                {"rule_options": {"bogus": 1}}, {"pruning": "x"},
                {"rule": rule, "rule_options": {"tc": 0.1}}):
        with pytest.raises(ValueError):
            GDE3(**bad)
    with pytest.raises(ValueError, match="termination needs"):
        GDE3().minimize(ZDT1(3), Termination(target=0.0), seed=0)
    with pytest.raises(ValueError, match="x0"):
        GDE3().minimize(ZDT1(3), Termination(max_generations=1), seed=0, x0=np.zeros((2, 4)))
