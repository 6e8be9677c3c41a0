"""The SLSQP / trust-constr polish: accuracy, evaluation accounting, and its guarantee."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cec_problems import PROBLEMS, CECProblem, CountingProblem
from mechsynth.algorithms.polish import polish
from mechsynth.algorithms.selection import DebRule, EpsilonRule, Rule, Seed002Rule
from mechsynth.evaluation import Evaluation


class Recording(CountingProblem):
    """Counts, and records the size of every evaluate call."""

    def __init__(self, problem: CECProblem) -> None:
        super().__init__(problem)
        self.batches: list[int] = []

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        self.batches.append(X.shape[0])
        return super().evaluate(X)


def near_optimum(p: CECProblem, scale: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = p.x_star + scale * (p.upper - p.lower) * rng.standard_normal(p.dim)
    return np.clip(x, p.lower, p.upper)


def not_worse(rule: Rule, res: Evaluation, start: Evaluation) -> bool:
    """``res`` is not strictly worse than ``start`` under ``rule``."""
    return not (rule.better(start, res)[0] and not rule.better(res, start)[0])


@pytest.mark.parametrize("name", sorted(set(PROBLEMS) - {"g08"}))
def test_polish_converges_from_nearby_start(name: str) -> None:
    """g08 is left out: it is multimodal at this distance (tested from closer below)."""
    p = PROBLEMS[name]
    for seed in range(3):
        r = polish(p, near_optimum(p, 0.01, seed), max_evaluations=3000)
        assert r.evaluation.feasible[0]
        assert abs(r.f - p.f_star) <= 1e-8 * abs(p.f_star), (seed, r.f, r.message)
        assert r.improved


def test_polish_g08_from_close_start_and_trust_constr() -> None:
    p = PROBLEMS["g08"]
    x0 = near_optimum(p, 0.002, 0)
    for method in ("SLSQP", "trust-constr"):
        r = polish(p, x0, max_evaluations=3000, method=method)
        assert r.evaluation.feasible[0] and abs(r.f - p.f_star) <= 1e-8 * abs(p.f_star)


@pytest.mark.parametrize("name", ["g04", "g09", "pressure_vessel"])
def test_trust_constr_option(name: str) -> None:
    p = PROBLEMS[name]
    r = polish(p, near_optimum(p, 0.01, 1), max_evaluations=3000, method="trust-constr")
    assert r.method == "trust-constr" and r.evaluation.feasible[0]
    assert abs(r.f - p.f_star) <= 1e-5 * abs(p.f_star)


@pytest.mark.parametrize("central", [False, True])
def test_evaluations_counted_and_batched(central: bool) -> None:
    p = Recording(PROBLEMS["g07"])
    d = p.problem.dim
    r = polish(p, near_optimum(p.problem, 0.01, 0), max_evaluations=5000, central=central)
    assert r.nfev == p.rows <= 5000
    # single points (f and g together) and whole finite-difference stencils in one call
    stencil = 2 * d if central else d
    assert set(p.batches) <= set(range(1, stencil + 1))
    assert stencil in p.batches
    assert p.batches.count(stencil) >= r.nit  # at least one gradient an iteration
    # the cache: f, g and their Jacobian never cost a second evaluation of a point
    assert p.rows < (r.nit + 2) * (stencil + 4) * 3


def test_budget_is_a_hard_cap() -> None:
    p = CountingProblem(PROBLEMS["g09"])
    x0 = near_optimum(p.problem, 0.05, 0)
    for budget in (1, 2, 7, 8, 9, 30, 100):
        p.rows = 0
        r = polish(p, x0, max_evaluations=budget)
        assert r.nfev == p.rows <= budget
    full = polish(p, x0, max_evaluations=None)
    assert full.nfev > 100


def test_given_start_evaluation_is_not_recounted() -> None:
    p = CountingProblem(PROBLEMS["g04"])
    x0 = near_optimum(p.problem, 0.01, 0)
    ev0 = p.problem.evaluate(x0[None, :])
    r = polish(p, x0, max_evaluations=500, start=ev0)
    assert r.nfev == p.rows
    assert r.start_evaluation.f[0] == ev0.f[0]


def test_start_outside_bounds_is_clipped() -> None:
    p = PROBLEMS["g06"]
    x0 = np.array([5.0, 150.0])  # both coordinates outside [13, 100] x [0, 100]
    r = polish(p, x0, max_evaluations=2000)
    np.testing.assert_array_equal(r.x0, [13.0, 100.0])
    assert np.all(r.x >= p.lower) and np.all(r.x <= p.upper)


def test_infeasible_start_is_made_feasible() -> None:
    p = PROBLEMS["g06"]
    x0 = np.array([20.0, 20.0])  # violates g1 (outside the small crescent)
    assert not p.evaluate(x0[None, :]).feasible[0]
    r = polish(p, x0, max_evaluations=3000)
    assert r.evaluation.feasible[0] and r.improved


class Nasty:
    """Objective and constraints that defeat a smooth local solver.

    A staircase objective (zero gradient almost everywhere, jumps), NaN
    constraints in a band (non-assemblable designs), +inf objective in a corner.
    """

    lower = np.array([-3.0, -3.0, -3.0])
    upper = np.array([3.0, 3.0, 3.0])

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        f = np.floor(4 * X[:, 0]) + np.sin(7 * X[:, 1]) * np.abs(X[:, 2]) ** 0.5
        f = np.where(X[:, 0] + X[:, 1] > 4.0, np.inf, f)
        g = np.stack([X[:, 0] ** 2 + X[:, 1] ** 2 - 4.0, 1.0 - X[:, 2] ** 2], axis=1)
        band = np.abs(X[:, 1] - 0.5) < 0.3
        g[band, 0] = np.nan
        return Evaluation(f, g, np.array([True, False]))


def test_nasty_problem_does_not_crash_and_does_not_worsen() -> None:
    p = Nasty()
    rule = DebRule()
    for x0 in ([0.1, 0.5, 2.0], [2.9, 2.9, 0.0], [0.0, 0.0, 0.0], [-1.0, 1.5, 1.2]):
        x0 = np.array(x0)
        ev0 = p.evaluate(x0[None, :])
        rule.update(ev0, 0.0)
        r = polish(p, x0, max_evaluations=400, rule=rule)
        assert not_worse(rule, r.evaluation, r.start_evaluation), (x0, r.message)
        np.testing.assert_array_equal(p.evaluate(r.x[None, :]).f, r.evaluation.f)


def _fitted_rule(kind: str, ev: Evaluation) -> Rule:
    rule: Rule = {"deb": DebRule, "epsilon": EpsilonRule, "seed002": Seed002Rule}[kind]()
    rule.update(ev, 1.0)
    return rule


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(sorted(PROBLEMS)),
    u=st.lists(st.floats(0.0, 1.0), min_size=13, max_size=13),
    budget=st.integers(1, 200),
    kind=st.sampled_from(["deb", "epsilon", "seed002", "default"]),
    method=st.sampled_from(["SLSQP", "SLSQP", "trust-constr"]),
)
def test_property_never_worse_than_start(
    name: str, u: list[float], budget: int, kind: str, method: str
) -> None:
    """From any start, on any budget, the result is never worse under the rule."""
    p = CountingProblem(PROBLEMS[name])
    lo, hi = p.lower, p.upper
    x0 = lo + np.asarray(u[: lo.size]) * (hi - lo)
    pop = p.problem.evaluate(lo + np.random.default_rng(0).random((30, lo.size)) * (hi - lo))
    rule = None if kind == "default" else _fitted_rule(kind, pop)
    r = polish(p, x0, max_evaluations=budget, rule=rule, method=method, maxiter=50)
    judge = rule if rule is not None else _fitted_rule("deb", r.start_evaluation)
    assert not_worse(judge, r.evaluation, r.start_evaluation)
    assert r.nfev == p.rows <= budget
    assert np.all(r.x >= lo) and np.all(r.x <= hi)
    # the returned evaluation is the point's own
    np.testing.assert_array_equal(p.problem.evaluate(r.x[None, :]).f, r.evaluation.f)
    if r.improved:
        assert judge.better(r.evaluation, r.start_evaluation)[0]


def test_time_limit() -> None:
    p = PROBLEMS["g07"]
    r = polish(p, near_optimum(p, 0.05, 0), max_evaluations=None, max_time=1e-9)
    assert "time" in r.message and r.nfev <= 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "BFGS"}, "method"),
        ({"max_evaluations": -1}, "max_evaluations"),
        ({"max_evaluations": 2.5}, "max_evaluations"),
        ({"max_evaluations": 0}, "max_evaluations"),
        ({"ftol": 0.0}, "ftol"),
        ({"maxiter": 0}, "maxiter"),
        ({"fd_step": 1.0}, "fd_step"),
        ({"margin": -1.0}, "margin"),
        ({"rounds": 0}, "rounds"),
        ({"patience": 0}, "patience"),
        ({"initial_step": 0.0}, "initial_step"),
    ],
)
def test_bad_arguments_raise(kwargs: dict, match: str) -> None:
    p = PROBLEMS["g06"]
    kw = {"max_evaluations": 100, **kwargs}
    with pytest.raises(ValueError, match=match):
        polish(p, p.x_star, **kw)


def test_bad_start_raises() -> None:
    p = PROBLEMS["g06"]
    with pytest.raises(ValueError, match="entries"):
        polish(p, np.zeros(3), max_evaluations=10)
    with pytest.raises(ValueError, match="finite"):
        polish(p, np.array([np.nan, 1.0]), max_evaluations=10)


class Ring:
    """``f = 1 − cos(x − c)`` summed over angles in ``[0, 2π]``, optimum c near 2π.

    Declares every variable periodic (period 2π) when ``periodic`` is True.
    """

    def __init__(self, dim: int = 2, c: float = 6.2, periodic: bool | None = True) -> None:
        self.lower = np.zeros(dim)
        self.upper = np.full(dim, 2 * np.pi)
        self.c = c
        if periodic is not None:
            self.periodic = np.full(dim, periodic)
        self.X: list[np.ndarray] = []

    def evaluate(self, X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        self.X.append(X.copy())
        f = (1.0 - np.cos(X - self.c)).sum(axis=1)
        g = (np.cos(X[:, :1]) - 1.5)  # never active: exercises the constraint path
        return Evaluation(f, g, np.zeros(1, dtype=bool))


def test_periodic_variables_cross_the_bound() -> None:
    """From x = 0.1 the descent runs into the bound 0; a periodic variable wraps to 6.2."""
    x0 = np.array([0.1, 0.2])
    bounded = polish(Ring(periodic=None), x0, max_evaluations=2000, central=True)
    assert np.allclose(bounded.x, 0.0)  # stuck at the bound: f = 2(1 - cos 0.083)
    assert bounded.f == pytest.approx(2 * (1 - np.cos(6.2 - 2 * np.pi)))
    p = Ring(periodic=True)
    res = polish(p, x0, max_evaluations=2000, central=True)
    assert res.f < 1e-12 and np.allclose(res.x, 6.2, atol=1e-5)
    seen = np.vstack(p.X)
    assert np.all((seen >= 0.0) & (seen <= 2 * np.pi))  # every point evaluated lies in the box
    # an explicit mask overrides the problem's attribute
    off = polish(Ring(periodic=True), x0, max_evaluations=2000, central=True,
                 periodic=np.zeros(2, dtype=bool))
    assert np.allclose(off.x, 0.0)
    # an all-False mask is the same as none
    assert np.array_equal(polish(Ring(periodic=False), x0, max_evaluations=500).x,
                          polish(Ring(periodic=None), x0, max_evaluations=500).x)


def test_bad_periodic_mask_raises() -> None:
    with pytest.raises(ValueError, match="periodic"):
        polish(Ring(), np.zeros(2), max_evaluations=10, periodic=np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match="periodic"):
        polish(Ring(), np.zeros(2), max_evaluations=10, periodic=np.array([1.0, 0.0]))


# ------------------------------------------------------------ least squares
def _six_bar_near_its_own_curve():
    """A Stephenson I six-bar through 10 points of its own curve, and a start near it."""
    from mechsynth.kinematics.library import load_linkage
    from mechsynth.problems.path import PathProblem

    prog = load_linkage("stephenson1").compile()
    q = np.linspace(0.0, 2 * np.pi, 10, endpoint=False)
    x = prog.default_design()
    z = prog(x[None, :], q).point(prog.tracked[0])[0]
    prob = PathProblem(np.c_[z.real, z.imag], linkage="stephenson1", closed=True,
                       timing={"start": 0.0, "increments": list(np.diff(q))},
                       constraints={"grashof": False, "crank_shortest": False,
                                    "transmission": False})
    from mechsynth.problemfile import _true_design

    xt = _true_design(prob, prog, q)
    rng = np.random.default_rng(3)
    x0 = xt + 2e-3 * (prob.upper - prob.lower) * rng.standard_normal(prob.dim)
    return prob, xt, np.clip(x0, prob.lower, prob.upper)


def test_residuals_are_the_objective_of_every_task():
    from mechsynth.problems.function import FunctionProblem
    from mechsynth.problems.motion import MotionProblem
    from mechsynth.problems.path import PathProblem

    s = np.linspace(0.0, 5.0, 7)
    pts = np.c_[np.cos(s), 0.5 * np.sin(2 * s)]
    rng = np.random.default_rng(0)
    for p in (PathProblem(pts), PathProblem(pts, linkage="watt2"),
              MotionProblem(np.c_[pts[:5], np.linspace(0.0, 1.0, 5)]),
              FunctionProblem(np.c_[np.linspace(0.2, 1.4, 5), np.linspace(0.2, 1.4, 5) ** 2])):
        X = p.lower + rng.random((400, p.dim)) * (p.upper - p.lower)
        ev, R = p.evaluate_residuals(X)
        ref = p.evaluate(X)
        assert R.shape[0] == 400 and R.shape[1] % p.n_points == 0
        np.testing.assert_array_equal(ev.f, ref.f)
        np.testing.assert_array_equal(ev.g, ref.g)
        fin = np.isfinite(ref.f)
        assert fin.any()
        np.testing.assert_allclose((R[fin] ** 2).sum(axis=1), ref.f[fin], rtol=1e-12)
        assert np.all(~np.isfinite(R[~fin]).all(axis=1) | ~np.isfinite(ref.f[~fin]))


def test_least_squares_stage_reaches_round_off_on_a_zero_residual_path():
    """Gauss-Newton on the residuals goes to round-off where SLSQP on f stops early."""
    prob, _, x0 = _six_bar_near_its_own_curve()
    scale2 = float(np.ptp(prob.targets.real) + np.ptp(prob.targets.imag)) ** 2
    lsq = polish(prob, x0, max_evaluations=3000)
    only = polish(prob, x0, max_evaluations=3000, least_squares=False)
    assert lsq.least_squares is not None and only.least_squares is None
    assert lsq.evaluation.feasible[0]
    assert lsq.f <= 1e-24 * scale2 < only.f
    assert lsq.nfev <= 3000 and lsq.summary()["least_squares"]["nfev"] <= 1500


def test_least_squares_needs_residuals():
    p = PROBLEMS["g06"]
    with pytest.raises(ValueError, match="evaluate_residuals"):
        polish(CountingProblem(p), near_optimum(p, 0.01, 0), max_evaluations=100,
               least_squares=True)


def test_least_squares_stage_never_worsens_a_start():
    """From the exact design itself every stage may only keep it (the start is the design
    mapped through the unit box, exact to round-off)."""
    prob, xt, _ = _six_bar_near_its_own_curve()
    res = polish(prob, xt, max_evaluations=500)
    assert res.f <= res.start_evaluation.f[0] <= 1e-28
    assert res.evaluation.feasible[0]
    np.testing.assert_allclose(res.x, xt, rtol=1e-12, atol=1e-12)



#: a default run's best before its last polish on benchmarks/paths' "fourbar-cusp"
#: (seed 8, J = 7.8e-10): nine targets on a four-bar's coupler curve, the middle one its
#: cusp, where the tracked point's velocity is zero
CUSP_START = ["-0x1.3ab4a66df816dp+0", "-0x1.4a1fd883f5d28p-3", "-0x1.8d24690f23b00p-3",
              "0x1.748274a8404cep+0", "0x1.c96cef6224aecp-2", "0x1.b43bd95b13106p-1",
              "0x1.a480416779429p+0", "0x1.bbd33055a15d4p-2", "0x1.a33e8c4188adcp-2",
              "0x1.0ad6e9ee383f3p+2", "0x1.15bab99c9759ep-2", "0x1.26be70b995be5p-2",
              "0x1.1b7a1cc87f6f8p-2", "0x1.2e435aaf89a3bp-2", "0x1.00ade2822328bp-2",
              "0x1.1c71d5332b1dcp-2", "0x1.22b73491cec31p-2", "0x1.1a3115ccc27c2p-2",
              "0x1.0000000000000p+0", "-0x1.bf83f749ef03cp-3"]


def test_least_squares_stage_converges_at_a_cusp() -> None:
    """The least-squares stage's forward differences take sqrt(eps), also when SLSQP's
    gradients are central (lshade's default): with the central step eps^(1/3) their
    O(step) error held this cusp's residual near 1e-17 after 8,000 evaluations; the
    Jacobian there is singular, so an accurate one matters."""
    import json
    from pathlib import Path

    from mechsynth.problems.path import PathProblem

    root = Path(__file__).resolve().parents[1]
    entries = json.loads((root / "benchmarks" / "paths" / "problems.json").read_text())
    entry = next(e for e in entries["problems"] if e["name"] == "fourbar-cusp")
    prob = PathProblem(entry["targets"], linkage=entry["linkage"], closed=entry["closed"],
                       timing=entry["timing"])
    x0 = np.array([float.fromhex(v) for v in CUSP_START])
    res = polish(prob, x0, max_evaluations=16000, central=True)
    assert res.start_evaluation.f[0] > 1e-10
    assert res.evaluation.feasible[0]
    assert res.f <= 1e-26 * entry["scale"] ** 2
