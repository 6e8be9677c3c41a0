"""L-SHADE / jSO on constrained problems with known optima, and its contracts."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cec_problems import PROBLEMS, CECProblem, CountingProblem
from mechsynth.algorithms.base import OptimizeResult
from mechsynth.algorithms.lshade import LShade
from mechsynth.algorithms.selection import get_rule
from mechsynth.evaluation import Evaluation

RULES = ("epsilon", "deb", "seed002")
#: every seed 0..9 of every rule met these at this budget (worst seen: 6e-10,
#: the pressure vessel 5e-9); the tolerance leaves a margin of ~20.
BUDGET = 10_000
TOL = 1e-7


def rel_err(p: CECProblem, r: OptimizeResult) -> float:
    return (r.f - p.f_star) / abs(p.f_star)


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_reaches_known_optimum_with_polish(name: str, rule: str) -> None:
    p = CountingProblem(PROBLEMS[name])
    r = LShade(rule=rule, max_evaluations=BUDGET).minimize(p, seed=1)
    assert r.feasible, r.evaluation.g
    assert np.all(r.evaluation.g <= 0)
    assert abs(rel_err(p.problem, r)) <= TOL, (r.f, p.problem.f_star)
    # never better than the true optimum by more than round-off
    assert rel_err(p.problem, r) > -1e-12
    # budget honoured and reported, polish included
    assert r.nfev == p.rows <= BUDGET
    assert r.extra["polish"]["nfev"] >= 0
    # the polish never returns a worse or less feasible point
    pol = r.extra["polish"]
    assert pol["feasible"] or not pol["feasible_start"]
    if pol["feasible_start"]:
        assert pol["f"] <= pol["f_start"]


@pytest.mark.parametrize("rule", ["epsilon", "deb"])
@pytest.mark.parametrize("name", ["g04", "g06", "g09", "pressure_vessel"])
def test_search_alone_reaches_optimum(name: str, rule: str) -> None:
    """Without the polish the evolutionary search itself gets there (larger budget)."""
    p = PROBLEMS[name]
    r = LShade(rule=rule, max_evaluations=30_000, polish=False).minimize(p, seed=2)
    assert r.feasible
    assert abs(rel_err(p, r)) <= 1e-6
    assert r.extra["polish"] is None


def test_polish_improves_on_search() -> None:
    p = PROBLEMS["g07"]
    with_p = LShade(max_evaluations=BUDGET).minimize(p, seed=3)
    pol = with_p.extra["polish"]
    assert pol["improved"] and pol["f"] < pol["f_start"]
    assert with_p.f == pol["f"]


def test_same_seed_identical_run() -> None:
    p = PROBLEMS["g09"]
    a = LShade(max_evaluations=4000).minimize(p, seed=123)
    b = LShade(max_evaluations=4000).minimize(p, seed=123)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.population_evaluation.f, b.population_evaluation.f)
    assert a.history == b.history
    assert a.nfev == b.nfev and a.nit == b.nit
    c = LShade(max_evaluations=4000).minimize(p, seed=124)
    assert not np.array_equal(a.population, c.population)


def test_seed_sequence_and_generator_seeds() -> None:
    p = PROBLEMS["g06"]
    alg = LShade(max_evaluations=2000, polish=False)
    a = alg.minimize(p, seed=np.random.SeedSequence(7))
    b = alg.minimize(p, seed=np.random.SeedSequence(7))
    np.testing.assert_array_equal(a.population, b.population)


@pytest.mark.parametrize("rule", RULES)
def test_one_evaluate_call_per_generation(rule: str) -> None:
    p = CountingProblem(PROBLEMS["g04"])
    r = LShade(rule=rule, max_evaluations=3000, polish=False).minimize(p, seed=0)
    assert p.calls == r.nit + 1  # initial population + one call a generation
    assert r.nfev == p.rows == 3000  # the last generation is truncated to the budget
    assert len(r.history) == r.nit + 1
    sizes = [h["pop_size"] for h in r.history]
    assert sizes[0] == LShade().initial_pop_size(5, 3000)
    assert sizes[-1] == 4  # linear population size reduction down to N_min
    assert all(a >= b for a, b in itertools.pairwise(sizes))


def test_epsilon_schedule_reaches_zero() -> None:
    r = LShade(rule="epsilon", max_evaluations=3000, polish=False).minimize(
        PROBLEMS["g06"], seed=0
    )
    eps = [h["epsilon"] for h in r.history]
    assert eps[0] > 0 and eps[-1] == 0.0


def test_rule_options_are_passed() -> None:
    alg = LShade(rule="epsilon", rule_options={"tc": 0.2, "cp": 2.0}, max_evaluations=2000)
    r = alg.minimize(PROBLEMS["g06"], seed=0)
    assert r.extra["rule"]["tc"] == 0.2 and r.extra["rule"]["cp"] == 2.0


def test_restarts_split_budget_and_keep_best() -> None:
    p = CountingProblem(PROBLEMS["g08"])
    r = LShade(restarts=2, max_evaluations=6000).minimize(p, seed=0)
    runs = r.extra["runs"]
    assert len(runs) == 3
    assert all(run["reason"] == "budget" for run in runs)
    assert r.nfev == p.rows <= 6000
    assert r.feasible and abs(rel_err(p.problem, r)) <= TOL
    # the kept best is at least as good as every run's best
    assert all(r.f <= run["best_f"] for run in runs if run["feasible"])


def test_restart_on_stagnation_uses_budget_left() -> None:
    p = CountingProblem(PROBLEMS["g06"])
    r = LShade(restart_stagnation=15, max_evaluations=20_000, polish=False).minimize(p, seed=0)
    runs = r.extra["runs"]
    assert len(runs) >= 2
    assert runs[0]["reason"] == "restart"
    assert sum(run["nfev"] for run in runs) == r.nfev == p.rows <= 20_000
    assert r.feasible


def test_target_stops_early() -> None:
    p = PROBLEMS["g06"]
    target = p.f_star + 1e-3 * abs(p.f_star)
    r = LShade(max_evaluations=50_000, target=target, polish=False).minimize(p, seed=0)
    assert r.f <= target
    assert r.nfev < 50_000
    assert "target" in r.message


def test_stagnation_stops() -> None:
    r = LShade(max_evaluations=100_000, stagnation=10, polish=False).minimize(
        PROBLEMS["g08"], seed=0
    )
    assert "no improvement" in r.message and r.nfev < 100_000


def test_callback_can_stop_and_sees_progress() -> None:
    seen: list[dict] = []

    def cb(info: dict) -> bool:
        seen.append(info)
        return info["gen"] >= 5

    r = LShade(max_evaluations=10_000).minimize(PROBLEMS["g04"], seed=0, callback=cb)
    assert r.nit == 5 and r.message == "stopped by callback"
    assert r.extra["polish"] is None  # a user stop skips the polish
    assert [s["gen"] for s in seen] == list(range(6))
    assert all("nfev" in s and "best_f" in s for s in seen)


def test_time_driven_run() -> None:
    p = PROBLEMS["g09"]
    r = LShade(max_time=0.6).minimize(p, seed=0)
    assert r.extra["time_driven"] and r.wall_time < 3.0
    assert r.history[-1]["pop_size"] <= 6  # the size reduction ran on the clock
    assert r.feasible


def test_imaginary_designs_never_win() -> None:
    """NaN constraints / non-finite objectives (non-assemblable designs) are handled."""

    class Holey:
        lower = np.array([-2.0, -2.0])
        upper = np.array([2.0, 2.0])

        def evaluate(self, X: np.ndarray) -> Evaluation:
            X = np.atleast_2d(X)
            rad = 1.0 - X[:, 0] ** 2  # "radicand": imaginary where negative
            with np.errstate(invalid="ignore"):
                f = np.sqrt(rad) + (X[:, 1] - 1.0) ** 2
            g = np.stack([-rad, X[:, 0] + X[:, 1] - 1.0], axis=1)
            g[rad < 0, 1] = np.nan
            return Evaluation(f, g, np.array([True, False]))

    for rule in RULES:
        r = LShade(rule=rule, max_evaluations=3000).minimize(Holey(), seed=0)
        assert r.feasible and np.isfinite(r.f)
        # optimum: x0 = ±1 (sqrt term 0) with x0 + x1 <= 1 -> x = (-1, 1), f = 0
        assert abs(r.f) < 1e-6, (rule, r.x, r.f)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rule": "nope"}, "unknown rule"),
        ({"rule_options": {"theta": 2.0}}, "theta"),
        ({"rule_options": {"bogus": 1}}, "rule_options"),
        ({"variant": "shade"}, "variant"),
        ({"max_evaluations": 0}, "max_evaluations"),
        ({"max_evaluations": 1.5}, "max_evaluations"),
        ({"max_time": -1.0}, "max_time"),
        ({"pop_size": 3}, "pop_size"),
        ({"min_pop_size": 3}, "min_pop_size"),
        ({"memory_size": 1}, "memory_size"),
        ({"variant": "lshade", "memory_size": 0}, "memory_size"),
        ({"p_best": 0.0}, "p_best"),
        ({"archive_rate": -1}, "archive_rate"),
        ({"restarts": -1}, "restarts"),
        ({"polish": "yes"}, "polish"),
        ({"polish_share": 0.95}, "polish_share"),
        ({"polish_method": "BFGS"}, "polish_method"),
        ({"target": "low"}, "target"),
        ({"stagnation": 0}, "stagnation"),
    ],
)
def test_bad_settings_raise(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        LShade(**kwargs)


def test_too_small_budget_and_bad_bounds_raise() -> None:
    with pytest.raises(ValueError, match="raise max_evaluations"):
        LShade(max_evaluations=7, polish=False).minimize(PROBLEMS["g06"], seed=0)

    class Bad:
        lower = np.array([0.0, 1.0])
        upper = np.array([1.0, 0.0])

        def evaluate(self, X: np.ndarray) -> Evaluation:  # pragma: no cover - never reached
            raise AssertionError

    with pytest.raises(ValueError, match="lower bound"):
        LShade(max_evaluations=100).minimize(Bad(), seed=0)


def test_settings_roundtrip() -> None:
    alg = LShade(rule="deb", variant="lshade", max_evaluations=1234, restarts=1)
    s = alg.settings()
    assert s["algorithm"] == "lshade" and s["rule"] == "deb" and s["variant"] == "lshade"
    assert s["memory_size"] == 6 and s["archive_rate"] == 2.6 and s["p_best"] == 0.11
    kwargs = {k: v for k, v in s.items() if k != "algorithm"}
    assert LShade(**kwargs).settings() == s
    assert get_rule(s["rule"]).name == "deb"


def test_termination_mapping_and_rule_instance() -> None:
    alg = LShade(
        rule=get_rule("epsilon", tc=0.3),
        termination={"max_evaluations": 3000, "target": -1e9},
        max_evaluations=5000,
        restarts=1,
    )
    s = alg.settings()
    assert s["max_evaluations"] == 3000 and s["target"] == -1e9  # whichever comes first
    assert s["rule"] == "epsilon" and s["rule_options"]["tc"] == 0.3
    p = CountingProblem(PROBLEMS["g06"])
    r = alg.minimize(p, seed=0)
    assert r.nfev == p.rows <= 3000 and len(r.extra["runs"]) == 2
    assert alg.rule.scale is None  # the given instance is copied, never fitted in place
    with pytest.raises(ValueError, match="unknown key"):
        LShade(termination={"max_evals": 10})
    with pytest.raises(ValueError, match="rule_options"):
        LShade(rule=get_rule("deb"), rule_options={"normalize": False})


# ------------------------------------------------------------ periodic variables
class Ring:
    """Angles in ``[0, 2π]``: ``f = Σ 1 − cos(x − c)``, minimum at c (here across the wrap).

    ``periodic`` (None: no attribute) is the optional mask an OptProblem may declare.
    """

    def __init__(self, c: np.ndarray, periodic: np.ndarray | None) -> None:
        self.c = np.asarray(c, dtype=float)
        self.lower = np.zeros(self.c.size)
        self.upper = np.full(self.c.size, 2 * np.pi)
        if periodic is not None:
            self.periodic = periodic
        self.seen: list[np.ndarray] = []

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        self.seen.append(X.copy())
        f = (1.0 - np.cos(X - self.c)).sum(axis=1)
        # one constraint, met at the optimum: the first two angles 0.1 rad apart
        # (measured the short way round, so it couples two variables across the wrap)
        d = np.angle(np.exp(1j * (X[:, 1] - X[:, 0])))
        g = np.abs(d - np.angle(np.exp(1j * (self.c[1] - self.c[0])))) - 1e-3
        return Evaluation(f, g[:, None], np.zeros(1, dtype=bool))


def test_wrap_diff_takes_the_short_arc() -> None:
    from mechsynth.algorithms.lshade_step import _wrap_diff

    D = np.array([[6.0, 6.0, -6.0], [3.0, 0.5, -3.5]])
    per = np.array([True, False, True])
    _wrap_diff(D, per, np.full(2, 2 * np.pi))
    assert np.allclose(D, [[6.0 - 2 * np.pi, 6.0, 2 * np.pi - 6.0], [3.0, 0.5, 2 * np.pi - 3.5]])


@pytest.mark.parametrize("rule", RULES)
def test_periodic_variables_are_wrapped(rule: str) -> None:
    c = np.array([6.25, 0.07, 3.0, 6.2])  # optimum straddling 0 ≡ 2π in two coordinates
    per = np.array([True, True, False, True])
    p = Ring(c, per)
    r = LShade(rule=rule, max_evaluations=6000).minimize(p, seed=3)
    assert r.feasible and r.f < 1e-10
    assert np.allclose(np.angle(np.exp(1j * (r.x - c))), 0.0, atol=1e-5)
    seen = np.vstack(p.seen)
    assert np.all((seen >= p.lower) & (seen <= p.upper))  # wrapped into the box, never outside
    # without the mask the constraint's band is cut in two by the bounds 0 and 2π, and
    # the search ends on the wrong piece (f ≈ 1e-3 … 8e-3 for these rules and seed)
    plain = LShade(rule=rule, max_evaluations=6000).minimize(Ring(c, None), seed=3)
    assert plain.f > 1e-4


def test_no_periodic_mask_or_all_false_is_the_plain_run() -> None:
    c = np.array([6.25, 0.07, 3.0])
    runs = [
        LShade(max_evaluations=2000).minimize(Ring(c, m), seed=5)
        for m in (None, np.zeros(3, dtype=bool))
    ]
    assert np.array_equal(runs[0].x, runs[1].x) and runs[0].nfev == runs[1].nfev


def test_bad_periodic_mask_raises() -> None:
    for bad in (np.ones(2, dtype=bool), np.array([1.0, 0.0, 1.0])):
        with pytest.raises(ValueError, match="periodic"):
            LShade(max_evaluations=500).minimize(Ring(np.zeros(3), bad), seed=0)


def test_refine_run_starts_from_the_runs_bests() -> None:
    class Recording(CountingProblem):
        def __init__(self, problem: CECProblem) -> None:
            super().__init__(problem)
            self.batches: list[np.ndarray] = []

        def evaluate(self, X: np.ndarray) -> Evaluation:
            self.batches.append(np.atleast_2d(X).copy())
            return super().evaluate(X)

    p = Recording(PROBLEMS["g06"])
    r = LShade(restarts=2, refine_share=0.3, max_evaluations=9000).minimize(p, seed=2)
    runs = r.extra["runs"]
    assert [run["refine"] for run in runs] == [False, False, False, True]
    explore = sum(run["nfev"] for run in runs[:3])
    # search: 90 % of the budget (10 % polish), of which 30 % for the refine run
    assert abs(runs[3]["nfev"] - 0.3 * 8100) <= runs[3]["pop_init"]
    assert r.nfev == p.rows <= 9000 and r.extra["refine"]["seeds"] >= 1
    # the refine run's first population is the batch after the three runs' evaluations
    sizes = np.cumsum([b.shape[0] for b in p.batches])
    first = p.batches[int(np.searchsorted(sizes, explore, side="right"))]
    assert first.shape[0] == runs[3]["pop_init"]
    seeds = first[: r.extra["refine"]["seeds"]]
    assert r.extra["refine"]["seeds"] <= 3
    k = int(np.searchsorted(sizes, explore, side="right"))
    before = np.vstack(p.batches[:k])
    for row in seeds:  # every seed is a point the earlier runs evaluated
        assert (before == row).all(axis=1).any()
    assert p.problem.evaluate(seeds).feasible[0]  # best first: the runs end feasible on g06
    assert r.feasible and abs(rel_err(p.problem, r)) <= TOL
    assert all(r.f <= run["best_f"] for run in runs if run["feasible"])
    with pytest.raises(ValueError, match="refine_share"):
        LShade(refine_share=0.95)


# ------------------------------------------------------------ stratified restarts
class TwoWells:
    """A broad shallow well (f = 0.05 at x0 = 5.0) and a narrow deep one (f = 0 at
    x0 = 1.2, x1 = 1, x2 = −1, defined for |x0 − 1.2| < 0.2 only) along a periodic
    configuration variable x0 in [0, 2π]; ``strata`` (None: no attribute)
    declares x0 a configuration variable."""

    def __init__(self, strata: tuple[int, ...] | None) -> None:
        self.lower = np.array([0.0, -2.0, -2.0])
        self.upper = np.array([2 * np.pi, 2.0, 2.0])
        self.periodic = np.array([True, False, False])
        if strata is not None:
            self.strata = strata
        self.seen: list[np.ndarray] = []

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        self.seen.append(X.copy())
        d0 = np.angle(np.exp(1j * (X[:, 0] - 5.0)))
        d1 = np.angle(np.exp(1j * (X[:, 0] - 1.2)))
        r2 = X[:, 1] ** 2 + X[:, 2] ** 2
        broad = 0.05 + 0.02 * d0**2 + 0.1 * r2
        deep = 0.5 * (d1**2 + (X[:, 1] - 1.0) ** 2 + (X[:, 2] + 1.0) ** 2)
        deep = np.where(np.abs(d1) < 0.2, deep, np.inf)  # only inside a narrow band
        f = np.minimum(broad, deep)
        g = (X[:, 1] + X[:, 2] - 3.0)[:, None]  # inactive everywhere that matters
        return Evaluation(f, g, np.zeros(1, dtype=bool))


def test_stratified_runs_are_confined_to_their_sectors_then_refined() -> None:
    p = TwoWells(strata=(0,))
    r = LShade(max_evaluations=20_000, sectors=4).minimize(p, seed=1)
    runs = r.extra["runs"]
    assert r.extra["stratified_runs"] == 4 and r.extra["refine_share"] == 0.2
    assert [run["sector"] for run in runs[:4]] == [
        [0, a, b] for a, b in zip(np.linspace(0, 2 * np.pi, 5)[:-1],
                                  np.linspace(0, 2 * np.pi, 5)[1:], strict=True)]
    assert runs[-1]["refine"] and runs[-1]["sector"] is None
    # every design a sector run evaluated lies in its sector
    seen = np.vstack(p.seen)
    n = np.cumsum([run["nfev"] for run in runs[:4]])
    for k, run in enumerate(runs[:4]):
        rows = seen[(n[k - 1] if k else 0) : n[k]]
        assert np.all((rows[:, 0] >= run["sector"][1]) & (rows[:, 0] <= run["sector"][2]))
    assert r.feasible and r.f < 1e-8 and abs(r.x[0] - 1.2) < 1e-4


def test_stratification_finds_the_narrow_well_unstratified_runs_miss() -> None:
    def runs(strata: tuple[int, ...] | None) -> np.ndarray:
        return np.array([LShade(max_evaluations=20_000).minimize(TwoWells(strata), seed=s).f
                         for s in range(8)])

    strat, plain = runs((0,)), runs(None)
    assert np.all(strat < 1e-8)
    assert np.count_nonzero(plain < 1e-8) <= 4  # measured: 2 of 8 find the narrow well


def test_no_strata_or_one_sector_is_the_plain_run() -> None:
    a = LShade(max_evaluations=3000).minimize(TwoWells(None), seed=4)
    b = LShade(max_evaluations=3000, sectors=1).minimize(TwoWells((0,)), seed=4)
    c = LShade(max_evaluations=3000, refine_share=0.0).minimize(TwoWells(None), seed=4)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.x, c.x) and a.nfev == b.nfev
    assert a.extra["stratified_runs"] == 0 and a.extra["refine_share"] == 0.0


def test_bad_strata_or_sectors_raise() -> None:
    for bad in ((3,), (0, 0), ("x",)):
        with pytest.raises(ValueError, match="strata"):
            LShade(max_evaluations=500).minimize(TwoWells(bad), seed=0)
    with pytest.raises(ValueError, match="sectors"):
        LShade(sectors=0)


def test_a_budget_too_small_for_the_sectors_is_not_stratified() -> None:
    # 4 sector runs of 5000·0.9·0.8/4 = 900 evaluations < 50 × 54 (the full population)
    a = LShade(max_evaluations=5000).minimize(TwoWells((0,)), seed=2)
    b = LShade(max_evaluations=5000).minimize(TwoWells(None), seed=2)
    assert a.extra["stratified_runs"] == 0 and "not stratified" in a.extra["stratify_note"]
    assert np.array_equal(a.x, b.x) and a.nfev == b.nfev


def test_polish_runs_polishes_the_bests_of_several_runs() -> None:
    """polish_runs > 1: the polish starts from every run's best (distinct, best first),
    shares its budget, keeps the best; its evaluations are counted."""
    from mechsynth.kinematics.library import load_linkage
    from mechsynth.problems.path import PathProblem

    prog = load_linkage("fourbar").compile()
    q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    z = prog(prog.default_design()[None, :], q).point("P")[0]
    prob = PathProblem(np.c_[z.real, z.imag], closed=True,
                       timing={"start": 0.0, "increments": list(np.diff(q))})
    one = LShade(max_evaluations=20_000, restarts=3).minimize(prob, seed=4)
    many = LShade(max_evaluations=20_000, restarts=3, polish_runs=4).minimize(prob, seed=4)
    starts = many.extra["polish"]["starts"]
    assert 2 <= len(starts) <= 4
    assert starts[0]["f_start"] <= min(s["f_start"] for s in starts)
    assert many.nfev <= 20_000 and many.extra["settings"]["polish_runs"] == 4
    assert many.f <= min(s["f"] for s in starts) + 1e-300
    assert "starts" not in one.extra["polish"]
    with pytest.raises(ValueError, match="polish_runs"):
        LShade(polish_runs=0)


def test_what_the_polish_starts_leave_polishes_the_best_once_more() -> None:
    """A local solver that stops before its share leaves budget: the best result is
    polished again from there (extra["polish"]["finish"]), within the budget, and the
    result is never worse than it."""
    from mechsynth.kinematics.library import load_linkage
    from mechsynth.problems.path import PathProblem

    prog = load_linkage("fourbar").compile()
    q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    z = prog(prog.default_design()[None, :], q).point("P")[0]
    prob = PathProblem(np.c_[z.real, z.imag], closed=True,
                       timing={"start": 0.0, "increments": list(np.diff(q))})
    res = LShade(max_evaluations=60_000, restarts=3, polish_runs=4).minimize(prob, seed=4)
    info = res.extra["polish"]
    fin = info["finish"]  # the last start stopped before its share (converged)
    best_start = min(s["f"] for s in info["starts"])
    assert fin["f_start"] == best_start and fin["f"] <= fin["f_start"]
    assert res.f <= fin["f"] and res.nfev <= 60_000
    assert len(info["starts"]) <= 4


def test_auto_restarts_follow_the_budget() -> None:
    """restarts='auto': as many runs as get 100 generations of their initial population
    each (at most 8 runs), none for a small budget; polish_runs='auto' one per run."""
    p = CountingProblem(PROBLEMS["g06"])  # 2 variables: initial population 36
    small = LShade(max_evaluations=3000, restarts="auto", polish_runs="auto").minimize(p, seed=1)
    assert small.extra["restarts"] == 0 and len(small.extra["runs"]) == 1
    big = LShade(max_evaluations=40_000, restarts="auto", polish_runs="auto").minimize(p, seed=1)
    assert big.extra["restarts"] == 7 and len(big.extra["runs"]) == 8
    assert big.extra["settings"]["restarts"] == "auto" and rel_err(PROBLEMS["g06"], big) < 1e-8
    from mechsynth.presets import algorithm_defaults

    assert algorithm_defaults("path", "lshade", 10)["restarts"] == "auto"
    assert "restarts" not in algorithm_defaults("knee", "lshade", 15)
    with pytest.raises(ValueError, match="restarts"):
        LShade(restarts="many")


# ------------------------------------------------------------ initial population vs budget
def test_initial_population_defaults_are_the_l_shade_rule():
    """18·D, capped at the run budget / 50 (the rule before init_generations existed)."""
    a = LShade()
    for dim, budget in itertools.product((2, 13, 19, 40), (None, 200, 3000, 200_000, 950_000)):
        n = min(round(18 * dim), 1000)
        if budget is not None:
            n = min(n, budget // 50)
        assert a.initial_pop_size(dim, budget) == max(n, 4), (dim, budget)


def test_knee_preset_shrinks_the_population_of_a_cut_budget_only():
    from mechsynth.presets import KNEE_LSHADE, algorithm_defaults

    assert algorithm_defaults("knee", "lshade", 19) == KNEE_LSHADE
    assert "init_generations" not in algorithm_defaults("path", "lshade", 19)
    a = LShade(**KNEE_LSHADE)
    assert a.initial_pop_size(19, 50_000 * 19) == 342  # the default budget: unchanged
    assert a.initial_pop_size(19, 31_500 * 19) == 342
    assert a.initial_pop_size(19, 200_000) == 114  # budget / 1750, not below 6·D
    assert a.initial_pop_size(19, 100_000) == 114  # the floor
    assert a.initial_pop_size(19, 400_000) == 228
    assert a.initial_pop_size(19, None) == 342
    assert a.initial_pop_size(19, 1000) == 20  # a tiny budget keeps its ~100 generations
    assert a.settings()["init_generations"] == 1750 and a.settings()["pop_floor_rate"] == 6.0


@pytest.mark.parametrize(("kw", "needle"), [({"init_generations": 0}, "init_generations"),
                                            ({"init_generations": 2.5}, "init_generations"),
                                            ({"pop_floor_rate": -1.0}, "pop_floor_rate")])
def test_bad_population_budget_settings_are_refused(kw, needle):
    with pytest.raises(ValueError, match=needle):
        LShade(**kw)
