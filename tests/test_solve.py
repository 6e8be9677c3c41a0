"""Solved inputs (kinematics/solve.py): the input whose tracked point comes closest."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.library import load_linkage
from mechsynth.kinematics.solve import (
    _backtrack,
    _ordered_dp,
    input_grid,
    scores_at,
    solve_inputs,
    solve_ordered_inputs,
)

pytestmark = pytest.mark.filterwarnings("error")

TWO_PI = 2 * np.pi
FOURBAR = load_linkage("fourbar").compile()
#: the reference scan: 0.01° steps over the crank turn
SCAN = np.deg2rad(np.arange(0.0, 360.0, 0.01))


def _design(draw) -> np.ndarray:
    x = [draw(st.floats(lo, hi, allow_nan=False)) for lo, hi in zip(FOURBAR.lower, FOURBAR.upper,
                                                                   strict=True)]
    return np.array(x)


def _unique_minima(d: np.ndarray, h: float, smooth: np.ndarray) -> tuple[bool, int]:
    """Whether the scan's global minimum is unique: every other local minimum of the
    distance is farther than the distance anywhere within a sample step of the global one
    (so the best sample lies in the global basin), and the motion is smooth there (the
    linkage assembles and is away from a toggle within a sample step: not the end of an
    assembled arc, not the kink where a dyad's radicand touches zero)."""
    M = d.size
    i = int(np.nanargmin(d))
    w = round(h / (SCAN[1] - SCAN[0]))
    window = (i + np.arange(-w, w + 1)) % M
    near = d[window]
    if not np.isfinite(near).all() or not smooth[window].all():
        return False, i
    rise = near.max() - d[i]
    prev, nxt = np.roll(d, 1), np.roll(d, -1)
    loc = np.flatnonzero((d <= prev) & (d <= nxt) & np.isfinite(d))
    far = np.abs(((loc - i + M // 2) % M) - M // 2) > w
    others = d[loc[far]]
    # ends of assembled arcs are minima too when the distance falls towards them
    ends = np.flatnonzero(np.isfinite(d) & ~(np.isfinite(prev) & np.isfinite(nxt)))
    others = np.concatenate([others, d[ends]])
    return bool(np.all(others > d[i] + rise + 1e-9)), i


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_solved_inputs_match_a_fine_scan_on_random_fourbars(data):
    """On random four-bars and targets the solved distance is within 1e-9 of the best of
    a 0.01° scan of the crank turn, wherever that minimum is unique."""
    x = _design(data.draw)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = FOURBAR(x, SCAN)
        P = m.point("P")[0]
        # sin² of the dyad's angle at D between D → B and D → C: 0 at a toggle
        bd = np.abs(m.point("B") - m.point("D"))[0]
        smooth = m.radicand["C"][0] / (4 * x[6] ** 2 * bd**2) > 1e-6
    fin = np.isfinite(P)
    if fin.sum() < 100:
        return  # assembles (almost) nowhere
    # targets: points of the coupler curve moved off it, and a far one
    idx = [data.draw(st.integers(0, int(fin.sum()) - 1)) for _ in range(3)]
    base = P[fin][idx]
    size = np.ptp(P[fin].real) + np.ptp(P[fin].imag) + 1e-3
    off = [complex(data.draw(st.floats(-0.5, 0.5)), data.draw(st.floats(-0.5, 0.5)))
           for _ in idx]
    targets = np.concatenate([base + size * np.array(off), [base[0] + 10 * size]])
    res = solve_inputs(FOURBAR, x, "P", targets)
    _, h, _, _ = input_grid(FOURBAR, 72)
    d = np.abs(P[:, None] - targets[None, :])
    checked = 0
    for k, t in enumerate(targets):
        unique, i = _unique_minima(d[:, k], h, smooth)
        if not unique:
            continue
        checked += 1
        got = res.distance[0, k]
        assert got <= d[i, k] + 1e-9, (k, got, d[i, k])
        # and the solution is a true point of the curve at the solved input (to round-off
        # of the coordinates: a target on the curve has a distance near 1e-13 × size)
        m = FOURBAR(x, res.inputs[:, k : k + 1])
        assert abs(m.point("P")[0, 0] - t) == pytest.approx(
            got, rel=1e-12, abs=1e-14 * (size + abs(t)))
    if checked:
        assert np.all(res.admissible[0][np.isfinite(res.distance[0])])


def test_result_shapes_inputs_and_motion():
    rng = np.random.default_rng(0)
    x0 = FOURBAR.default_design()
    X = x0 * (1 + 0.05 * rng.uniform(-1, 1, (5, x0.size)))
    targets = rng.normal(0, 0.5, (5, 4)) + 1j * rng.normal(0, 0.5, (5, 4))
    res = solve_inputs(FOURBAR, X, "P", targets)
    for a in (res.inputs, res.distance, res.score, res.edge, res.unwrapped):
        assert a.shape == (5, 4)
    assert np.all((res.inputs >= 0) & (res.inputs < TWO_PI))
    np.testing.assert_allclose(np.mod(res.unwrapped, TWO_PI), res.inputs, atol=1e-15)
    m = res.motion  # the program at the solved inputs
    assert m.shape == (5, 4)
    np.testing.assert_allclose(np.abs(m.point("P") - targets), res.distance, rtol=1e-12)
    np.testing.assert_allclose(res.score, res.distance**2, rtol=1e-15)
    # shared targets (m,) and per-design targets give the same
    shared = solve_inputs(FOURBAR, X, "P", targets[0])
    per = solve_inputs(FOURBAR, X, "P", np.broadcast_to(targets[0], (5, 4)))
    np.testing.assert_array_equal(shared.inputs, per.inputs)
    assert res.samples.inputs.shape == (72,) and res.samples.x.shape == (5, 72)
    assert res.samples.periodic and res.samples.step == pytest.approx(TWO_PI / 72)


def test_a_design_that_never_assembles_gets_infinite_distance():
    x = FOURBAR.design(r1=3.0, r2=0.1, r3=0.2, r4=0.2)  # C can never reach D
    res = solve_inputs(FOURBAR, x, "P", np.array([0.0, 1.0 + 1j]))
    assert np.all(np.isinf(res.distance)) and not res.admissible.any()


def test_a_penalty_makes_inputs_inadmissible():
    """A penalty class that forbids the upper half plane of inputs: the solution is the
    closest admissible input; the unconstrained one is closer."""
    x = FOURBAR.default_design()
    with np.errstate(invalid="ignore"):
        P = FOURBAR(x, SCAN).point("P")[0]
    target = P[int(0.25 * SCAN.size)]  # reached at 90°

    def penalty(motion):
        q = np.arctan2(motion.y["B"], motion.x["B"])  # the crank angle
        v = np.maximum(q, 0.0)  # inputs in (0, π) violate
        return np.stack([np.zeros_like(v), v])

    free = solve_inputs(FOURBAR, x, "P", np.array([target, target]), penalty=penalty,
                        classes=[0, 1])
    assert free.distance[0, 0] < 1e-9  # class 0: no constraint
    assert free.admissible.all()
    q = free.inputs[0, 1]
    assert np.sin(q) <= 1e-12  # class 1: an admissible input (lower half plane)
    d = np.abs(P - target)
    allowed = np.sin(SCAN) <= 0
    assert free.distance[0, 1] <= d[allowed].min() + 1e-9
    sc, d2 = scores_at(FOURBAR.bind(x), "P", (np.array([[target.real]]),
                                             np.array([[target.imag]])), [[1.0]], penalty,
                       np.array([[1]]))
    assert sc[0, 0] >= 1e6 and d2[0, 0] < sc[0, 0]  # at 1 rad: penalised


def test_a_bounded_input_range():
    """Peaucellier's cell: input range [−75°, 75°] (not periodic); its point moves on a
    straight line, so the solved input is the one whose height matches the target's."""
    prog = load_linkage("peaucellier").compile()
    x = prog.default_design()
    q = np.linspace(np.deg2rad(-75), np.deg2rad(75), 20001)
    P = prog(x, q).point("P")[0]
    targets = P[[500, 10000, 19000]] + 0.3
    res = solve_inputs(prog, x, "P", targets)
    lo, hi = prog.input_range
    assert np.all((res.inputs >= lo) & (res.inputs <= hi))
    assert not res.samples.periodic
    best = np.abs(P[:, None] - targets[None, :]).min(axis=0)
    assert np.all(res.distance[0] <= best + 1e-9)
    # beyond the range's end: the end itself
    far = solve_inputs(prog, x, "P", np.array([P[-1] + 50j, P[0] - 50j]))
    assert far.inputs[0, 0] == pytest.approx(hi) or far.inputs[0, 0] == pytest.approx(lo)


def test_bad_arguments():
    x = FOURBAR.default_design()
    with pytest.raises(ValueError, match="samples"):
        solve_inputs(FOURBAR, x, "P", np.array([0j]), samples=3)
    with pytest.raises(ValueError, match="targets"):
        solve_inputs(FOURBAR, np.stack([x, x, x]), "P", np.zeros((2, 4), dtype=complex))
    with pytest.raises(ValueError, match="classes"):
        solve_inputs(FOURBAR, x, "P", np.zeros(3, dtype=complex), classes=[0, 1])


@pytest.mark.parametrize("name", ["fourbar", "slider_crank", "watt1_knee", "eightbar_leg",
                                  "stephenson3", "jansen", "klann", "peaucellier"])
def test_bound_designs_evaluate_bit_for_bit_like_the_program(name):
    """``program.bind(X)(q)`` (what the search calls many times) is ``program(X, q)``."""
    prog = load_linkage(name).compile()
    rng = np.random.default_rng(3)
    x = prog.default_design()
    X = x * (1 + 0.02 * rng.uniform(-1, 1, (6, x.size)))
    bound = prog.bind(X)
    lo, hi = prog.input_range
    for q in (rng.uniform(lo, hi, (6, 9)), np.linspace(lo, hi, 5)):
        a, b = bound(q), prog(X, q)
        for j in prog.joints:
            assert np.array_equal(a.x[j], b.x[j], equal_nan=True), j
            assert np.array_equal(a.y[j], b.y[j], equal_nan=True), j
        for j in b.radicand:
            assert np.array_equal(a.radicand[j], b.radicand[j], equal_nan=True), j
        for j in prog.joints:
            r = bound.design_radicand(j)
            if r is not None:
                assert np.array_equal(r, b.radicand[j][:, 0], equal_nan=True), j


# ------------------------------------------------------------ ordered inputs
def test_ordered_dp_is_the_cheapest_monotone_assignment():
    """Against enumeration of every assignment 0 = w_1 <= ... <= w_m < W."""
    import itertools

    rng = np.random.default_rng(5)
    for _ in range(30):
        m, W = int(rng.integers(2, 5)), int(rng.integers(3, 8))
        E = rng.random((m, W))
        E[rng.random((m, W)) < 0.15] = np.inf
        C = _ordered_dp(E[:, None, :])
        cost = C[-1, 0].min()
        best = min((sum(E[k, w[k]] for k in range(m)), w) for w in (
            (0, *c) for c in itertools.combinations_with_replacement(range(W), m - 1)))
        assert cost == pytest.approx(best[0]) or (np.isinf(cost) and np.isinf(best[0]))
        if np.isfinite(cost):
            idx = _backtrack(C[:, :1])[0]
            assert idx[0] == 0 and np.all(np.diff(idx) >= 0)
            assert sum(E[k, idx[k]] for k in range(m)) == pytest.approx(cost)


@pytest.mark.parametrize("closed", [True, False])
def test_ordered_inputs_recover_a_curves_own_timing_in_either_direction(closed):
    x = FOURBAR.default_design()
    rng = np.random.default_rng(2)
    q = np.sort(rng.uniform(0.0, 2 * np.pi if closed else 4.0, 11))
    z = FOURBAR(x[None, :], q).point("P")[0]
    for targets, sign in ((z, 1.0), (z[::-1], -1.0)):
        r = solve_ordered_inputs(FOURBAR, x[None, :], "P", targets, closed=closed)
        assert r.direction[0] == sign
        assert r.d2.max() <= 1e-24
        want = q if sign > 0 else q[::-1]
        np.testing.assert_allclose(np.mod(r.inputs[0] - want + np.pi, 2 * np.pi) - np.pi, 0.0,
                                   atol=1e-10)
    one_way = solve_ordered_inputs(FOURBAR, x[None, :], "P", z[::-1], closed=closed,
                                   direction="ccw")
    assert one_way.direction[0] == 1.0 and one_way.d2.max() > 1e-6


def test_ordered_inputs_are_in_order_within_a_turn_for_every_design():
    rng = np.random.default_rng(4)
    x0 = FOURBAR.default_design()
    X = x0 * (1 + 0.3 * rng.uniform(-1, 1, (400, x0.size)))
    targets = rng.normal(0, 0.8, 9) + 1j * rng.normal(0, 0.8, 9)
    for closed in (True, False):
        r = solve_ordered_inputs(FOURBAR, X, "P", targets, closed=closed)
        d = np.diff(r.inputs, axis=1) * r.direction[:, None]
        assert np.all(d >= 0.0)
        travel = (r.inputs[:, -1] - r.inputs[:, 0]) * r.direction
        assert np.all(travel < 2 * np.pi) if closed else np.all(travel <= 2 * np.pi)
        fin = np.isfinite(r.d2).all(axis=1)
        assert fin.mean() > 0.3
        # the solution is no worse than its own sampled assignment (the Newton steps
        # only ever lower a target's distance before the order is restored)
        m = FOURBAR(X[fin], r.inputs[fin])
        d2 = np.abs(m.point("P") - targets[None, :]) ** 2
        np.testing.assert_allclose(d2, r.d2[fin], rtol=1e-9, atol=1e-15)


def test_path_with_ordered_inputs():
    from mechsynth.problems.path import PathProblem

    x = FOURBAR.default_design()
    q = np.linspace(0.0, 2 * np.pi, 9, endpoint=False) + 0.2
    z = FOURBAR(x[None, :], q).point("P")[0]
    p = PathProblem(np.c_[z.real, z.imag], closed=True, crank_variables="ordered",
                    circuit="fixed")
    assert p.variables == FOURBAR.columns
    assert p.evaluate(x).f[0] <= 1e-22 and p.evaluate(x).feasible[0]
    rng = np.random.default_rng(0)
    X = p.lower + rng.random((300, p.dim)) * (p.upper - p.lower)
    g = p.evaluate(X).g[:, p.constraint_names.index("order")]
    assert np.all(g[np.isfinite(g)] <= 1e-9)  # the order condition holds by construction


def test_an_open_paths_inputs_never_travel_more_than_a_turn():
    """An open path whose last target lies past a full turn from the first: the inputs
    are clamped to one turn, and the clamp's own rounding (T₁ + 2π − T₁) must not take
    the travel over 2π (the order constraint's bound)."""
    x = FOURBAR.default_design()
    over = 0
    for start in np.linspace(0.05, 6.2, 60):
        q = start + np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, TWO_PI + 0.4])
        z = FOURBAR(x[None, :], q).point("P")[0]
        r = solve_ordered_inputs(FOURBAR, x[None, :], "P", z, closed=False, direction="ccw")
        travel = (r.inputs[0, -1] - r.inputs[0, 0]) * r.direction[0]
        over += travel > TWO_PI
    assert over == 0
