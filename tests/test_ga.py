"""Binary GA of seed 000 (Annex B, Tables 2 and 3)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import Termination
from mechsynth.algorithms.ga import BinaryCoding, BinaryGA, bits_per_variable
from mechsynth.evaluation import Evaluation
from toy_problems import G08, DiskQuadratic, ImaginaryDisk, Sphere

# Table 2 of seed 000: ten lengths 0-60 mm, x0, y0 in ±50 mm, θ1 and θ2¹…θ2⁶ over 0-360°
KNEE_LO = np.array([0.0] * 10 + [-50.0, -50.0] + [0.0] * 7)
KNEE_HI_DEG = np.array([60.0] * 10 + [50.0, 50.0] + [360.0] * 7)


class Counting:
    def __init__(self, problem) -> None:
        self.problem = problem
        self.lower, self.upper = problem.lower, problem.upper
        self.batches: list[int] = []

    def evaluate(self, X):
        self.batches.append(X.shape[0])
        return self.problem.evaluate(X)


def small(**kw) -> BinaryGA:
    base = {"pop_size": 100, "generations": 60, "min_error": None}
    return BinaryGA(**{**base, **kw})


# ------------------------------------------------------------------- coding
def test_eq_b1_reproduces_table2() -> None:
    nb = bits_per_variable(KNEE_LO, KNEE_HI_DEG, 6)
    assert nb.tolist() == [25] * 10 + [26, 26] + [28] * 7
    assert nb.sum() == 498  # six θ2 genes
    assert nb[:13].sum() + 28 == 358  # the seed's chromosome: θ2 coded once
    assert bits_per_variable([0, -50, 0], [60, 50, 360], 6, "ceil").tolist() == [26, 27, 29]
    assert bits_per_variable([0.0], [2 * np.pi], 6).tolist() == [22]  # radians: not Table 2
    assert bits_per_variable([0.0, 0.0], [1.0, 0.0], 0).tolist() == [1, 1]  # floor at 1 bit
    assert bits_per_variable([0.0], [1024e-6], 6).tolist() == [10]  # exact power of two


def test_decode_eq_b3() -> None:
    code = BinaryCoding(np.array([0.0, -50.0]), np.array([60.0, 50.0]), np.array([3, 4]))
    assert code.length == 7
    zeros, ones = np.zeros((1, 7), bool), np.ones((1, 7), bool)
    np.testing.assert_array_equal(code.decode(zeros), [[0.0, -50.0]])
    np.testing.assert_allclose(code.decode(ones), [[60.0, 50.0]])
    b = np.zeros((1, 7), bool)
    b[0, 1] = True  # gene 0, bit j = 1: weight 2
    b[0, 3 + 3] = True  # gene 1, bit j = 3: weight 8
    np.testing.assert_allclose(code.decode(b), [[2 * 60 / 7, -50 + 8 * 100 / 15]])
    rng = np.random.default_rng(0)
    B = rng.random((50, 7)) < 0.5
    np.testing.assert_array_equal(code.integers(B), B.astype(float) @ code.weights)


def test_decode_is_exact_for_28_bit_genes_and_encode_inverts() -> None:
    lo, hi = KNEE_LO, np.where(KNEE_HI_DEG == 360.0, 2 * np.pi, KNEE_HI_DEG)
    code = BinaryCoding(lo, hi, bits_per_variable(KNEE_LO, KNEE_HI_DEG, 6))
    rng = np.random.default_rng(1)
    B = rng.random((200, code.length)) < 0.5
    ints = code.integers(B)
    gene = np.repeat(np.arange(19), code.nbits)
    j = np.arange(code.length) - code.starts[gene]
    exact = np.zeros((200, 19), dtype=np.int64)
    np.add.at(exact.T, gene, (B.astype(np.int64) << j).T)
    np.testing.assert_array_equal(ints, exact.astype(float))
    assert ints.max() < 2**28
    np.testing.assert_array_equal(code.encode(code.decode(B)), B)


# -------------------------------------------------------------- operators
def test_crossover_shapes() -> None:
    L, m = 40, 300
    P1, P2 = np.zeros((m, L), bool), np.ones((m, L), bool)
    rng = np.random.default_rng(0)
    for kind in ("single_point", "two_point", "uniform"):
        ga = small(crossover=kind, crossover_prob=1.0)
        C = ga._crossover(rng, P1, P2)
        c1, c2 = C[:m], C[m:]
        np.testing.assert_array_equal(c1, ~c2)  # complementary children
        switches = np.count_nonzero(np.diff(c1.astype(int), axis=1), axis=1)
        if kind == "single_point":
            assert (switches == 1).all() and (~c1[:, 0]).all() and c1[:, -1].all()
        elif kind == "two_point":
            assert set(np.unique(switches)) <= {0, 1, 2} and (~c1[:, 0]).all()
            assert (switches == 2).mean() > 0.9
        else:
            assert abs(c1.mean() - 0.5) < 0.02
    C = small(crossover_prob=0.0)._crossover(rng, P1, P2)
    np.testing.assert_array_equal(C, np.concatenate([P1, P2]))
    C = small(crossover_prob=0.85)._crossover(rng, P1, P2)
    assert abs((C[:m].any(axis=1)).mean() - 0.85) < 0.07


@pytest.mark.parametrize(("prob", "nbits"), [(1.0, 1), (1.0, 3), (0.0, 1), (0.85, 1)])
def test_mutation_per_individual(prob, nbits) -> None:
    rng = np.random.default_rng(0)
    C = np.zeros((2000, 100), bool)
    small(mutation_prob=prob, mutation_bits=nbits)._mutate(rng, C)
    flipped = np.count_nonzero(C, axis=1)
    assert abs((flipped > 0).mean() - prob) < 0.03
    assert flipped.max() <= nbits
    if prob == 1.0:
        assert flipped.min() >= 1
        assert (flipped == nbits).mean() > 0.9  # distinct positions, almost always


def test_selection_schemes_favour_better_ranks() -> None:
    rng = np.random.default_rng(0)
    n = 200
    f = np.linspace(1.0, 10.0, n)[::-1].copy()  # individual n-1 best
    ev = Evaluation(f, np.zeros((n, 0)), np.zeros(0, bool))
    order = np.argsort(f, kind="stable")
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    for kind in ("tournament", "rank", "roulette"):
        pick = small(pop_size=n, selection=kind)._select(rng, rank, order, ev, 20000)
        assert 0 <= pick.min() and pick.max() < n
        assert rank[pick].mean() < 0.45 * (n - 1), kind
    # binary tournament: P(rank r) = (2(n - r) - 1)/n^2 -> mean rank ~ n/3
    pick = small(pop_size=n)._select(rng, rank, order, ev, 40000)
    assert rank[pick].mean() == pytest.approx((n - 1) / 3, rel=0.05)
    # roulette: probability ∝ 1/F (eq. 20)
    pick = small(pop_size=n, selection="roulette")._select(rng, rank, order, ev, 200000)
    p = (1 / f) / (1 / f).sum()
    assert np.mean(f[pick]) == pytest.approx((p * f).sum(), rel=0.02)


def test_roulette_needs_nonnegative_objectives() -> None:
    with pytest.raises(ValueError, match="roulette selection needs objectives F >= 0"):
        small(selection="roulette").minimize(G08(), seed=0)


# ------------------------------------------------------------- optimisation
@pytest.mark.parametrize(
    ("problem", "kwargs", "tol"),
    [
        (Sphere(), {}, 0.05),
        (DiskQuadratic(), {}, 0.05),
        (ImaginaryDisk(), {"rule": "seed002"}, 0.05),
        (G08(), {}, 0.01),
    ],
    ids=["sphere", "disk", "imaginary", "g08"],
)
def test_finds_known_optimum(problem, kwargs, tol) -> None:
    res = BinaryGA(
        pop_size=200, generations=150, min_error=None, convergence="none", **kwargs
    ).minimize(problem, seed=4)
    assert res.feasible
    assert res.f - problem.f_opt < tol
    # and much better than random search with the same budget
    X = problem.lower + np.random.default_rng(4).random((res.nfev, problem.lower.size)) * (
        problem.upper - problem.lower
    )
    ev = problem.evaluate(X)
    rs = ev.f[ev.feasible].min() if ev.feasible.any() else np.inf
    assert res.f - problem.f_opt < 0.5 * (rs - problem.f_opt)


def test_elitism_keeps_the_best() -> None:
    for replacement in ("worst", "random"):
        res = small(replacement=replacement, generations=80).minimize(DiskQuadratic(), seed=1)
        best = np.array([h["best_f"] for h in res.history])
        pop_best = res.population_evaluation.f[res.population_evaluation.feasible].min()
        assert pop_best == res.f  # the archived best is still in the population
        assert (np.diff(best[np.isfinite(best)]) <= 0).all()


def test_same_seed_identical_different_seed_differs() -> None:
    p = ImaginaryDisk()
    a = small().minimize(p, seed=9)
    b = small().minimize(p, seed=9)
    c = small().minimize(p, seed=10)
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.x, b.x)
    assert json.dumps(a.history) == json.dumps(b.history)
    assert json.dumps(a.extra) == json.dumps(b.extra)
    assert not np.array_equal(a.population, c.population)
    d = small().minimize(p, seed=np.random.SeedSequence(9))
    e = small().minimize(p, seed=np.random.SeedSequence(9))
    np.testing.assert_array_equal(d.population, e.population)


# --------------------------------------------------------------- termination
def test_one_evaluate_call_per_generation_and_nfev() -> None:
    p = Counting(Sphere())
    res = small(pop_size=101, regeneration=0.5, convergence="none").minimize(p, seed=0)
    assert p.batches == [101] + [50] * 60  # round(0.5 · 101) = 50 children a generation
    assert res.nfev == 101 + 60 * 50 and res.nit == 60
    assert "generation limit" in res.message


def test_evaluation_budget_exact() -> None:
    p = Counting(Sphere())
    res = small(convergence="none", termination=Termination(max_evaluations=333)).minimize(
        p, seed=0
    )
    assert res.nfev == 333 and p.batches == [100, 50, 50, 50, 50, 33]
    with pytest.raises(ValueError, match="smaller than the initial population"):
        small(termination={"max_evaluations": 99}).minimize(p, seed=0)


def test_min_error_stops_like_minimoerror() -> None:
    res = small(min_error=0.5, convergence="none", generations=500).minimize(Sphere(), seed=0)
    assert res.f <= 0.5 and res.nit < 500 and "target" in res.message
    assert res.history[-2]["best_f"] > 0.5
    assert BinaryGA().termination.target == 0.001
    assert BinaryGA().termination.max_generations == 1000


def test_convergence_rule_bit_and_gene() -> None:
    p = DiskQuadratic()
    kw = {"mutation_prob": 0.05, "generations": 400}
    bit = small(convergence="bit", **kw).minimize(p, seed=3)
    gene = small(convergence="gene", **kw).minimize(p, seed=3)
    none = small(convergence="none", **kw).minimize(p, seed=3)
    assert "converged" in bit.message and bit.extra["converged"]
    assert bit.nit < 400 and none.nit == 400
    # the stop happens at the first generation where every bit position is >= 95 % shared
    shares = [h["bit_share"] for h in bit.history]
    assert shares[-1] >= 0.95 and max(shares[:-1]) < 0.95
    code = BinaryGA(pop_size=100).coding(p)
    bits = code.encode(bit.population)
    ones = bits.sum(axis=0)
    assert (np.maximum(ones, 100 - ones) >= 95).all()
    # the per-gene rule is stricter: same random stream, stops no earlier
    assert gene.nit >= bit.nit
    if "converged" in gene.message:
        ints = code.integers(code.encode(gene.population))
        for col in ints.T:
            assert np.unique(col, return_counts=True)[1].max() >= 95


# ------------------------------------------------------------------ settings
def test_explicit_nbits_and_chromosome_report() -> None:
    p = Sphere(dim=3)
    res = small(nbits=[5, 6, 7], generations=3).minimize(p, seed=0)
    assert res.extra["nbits"] == [5, 6, 7] and res.extra["chromosome_length"] == 18
    assert len(res.extra["best_population_bits"]) == 18
    # every decoded design lies on the grid lower + k · (upper - lower)/(2^n - 1)
    k = (res.population - p.lower) / ((p.upper - p.lower) / (2.0 ** np.array([5, 6, 7]) - 1))
    np.testing.assert_allclose(k, np.rint(k), atol=1e-9)
    assert small(nbits=9).coding(p).nbits.tolist() == [9, 9, 9]
    assert small().coding(p).nbits.tolist() == [23, 23, 23]  # floor(log2(10e6))
    with pytest.raises(ValueError, match="nbits has 2 entries for 3 variables"):
        small(nbits=[5, 6]).minimize(p, seed=0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pop_size": 1}, "pop_size"),
        ({"generations": -5}, "generations"),
        ({"crossover_prob": 1.5}, "crossover_prob"),
        ({"mutation_prob": -0.1}, "mutation_prob"),
        ({"regeneration": 0.0}, "regeneration"),
        ({"regeneration": 1.5}, "regeneration"),
        ({"pop_size": 10, "elitism": 10}, "elitism"),
        ({"pop_size": 10, "regeneration": 0.01}, "replaces no individual"),
        ({"selection": "best"}, "tournament, rank, roulette"),
        ({"crossover": "three_point"}, "single_point, two_point, uniform"),
        ({"replacement": "oldest"}, "worst, random"),
        ({"convergence": "all"}, "bit, gene, none"),
        ({"convergence_share": 2}, "convergence_share"),
        ({"tournament_size": 0}, "tournament_size"),
        ({"rank_pressure": 3.0}, "rank_pressure"),
        ({"nbits": 0}, "nbits"),
        ({"nbits": 60}, "nbits"),
        ({"precision": -1}, "precision"),
        ({"bits_rounding": "round"}, "bits_rounding"),
        ({"min_error": float("nan")}, "min_error"),
        ({"rule": "nope"}, "allowed: seed002, deb, epsilon"),
        ({"generations": None, "min_error": None}, "no budget"),
    ],
)
def test_bad_settings_raise(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        BinaryGA(**kwargs)


def test_settings_json_and_defaults_of_table3() -> None:
    s = BinaryGA().settings()
    assert json.loads(json.dumps(s)) == s
    assert (s["pop_size"], s["generations"], s["precision"]) == (1000, 1000, 6)
    assert (s["crossover_prob"], s["mutation_prob"], s["regeneration"]) == (0.85, 0.85, 0.5)
    assert s["min_error"] == 0.001 and s["convergence_share"] == 0.95
    assert math.isclose(BinaryGA().n_children, 500)
