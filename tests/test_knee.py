"""Tests of problems.knee: the seed 000 knee problem and the re-evaluation of its results."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mechsynth.evaluation import Evaluation
from mechsynth.kinematics.fourbar import fourbar_pose, icr
from mechsynth.kinematics.loops import wrap_angle
from mechsynth.kinematics.watt1 import Watt1Links, ternary_factors, watt1_pose
from mechsynth.problems import get_problem
from mechsynth.problems.base import DesignError
from mechsynth.problems.knee import (
    KneeProblem,
    seed_error,
    stroke_increments,
    verify_published,
)
from mechsynth.problems.knee_data import TABLE1_TARGETS, TABLE4_DESIGN, TABLE5_POINTS

TWO_PI = 2 * math.pi
TABLE4_LINKS = Watt1Links(*(TABLE4_DESIGN[k] for k in KneeProblem().variables[:13]))


def sin_rel(t: float, sigma: int = 1) -> float:
    """sin(θ9 − θ2) of Table 4's design at crank angle t."""
    p = watt1_pose(TABLE4_LINKS, np.array(t), sigma)
    return float(np.sin(p.theta9 - t))


#: Table 4's crank angles where A, B, E are collinear (computed here, by bracketing)
PARALLEL = brentq(sin_rel, 1.3, 1.5, xtol=1e-14)
ANTI = brentq(sin_rel, 5.9, 6.05, xtol=1e-14)


def design(prob: KneeProblem, theta2=None, **over) -> np.ndarray:
    th = theta2 if theta2 is not None else np.linspace(PARALLEL, ANTI, 6)
    d = {**TABLE4_DESIGN, **{f"theta2_{i + 1}": float(t) for i, t in enumerate(th)}, **over}
    return prob.design_vector(d)


def col(prob: KneeProblem, x: np.ndarray, name: str) -> float:
    ev = prob.evaluate(x)
    return float(ev.g[0, prob.constraint_names.index(name)])


# ------------------------------------------------------------------ structure
def test_variables_bounds_and_registry():
    p = KneeProblem()
    assert p.name == "knee" and p.length_unit == "mm" and p.dim == 19
    assert p.variables[:10] == tuple(f"r{i}" for i in range(1, 11))
    assert p.variables[10:13] == ("x0", "y0", "theta1")
    assert p.variables[13:] == tuple(f"theta2_{i}" for i in range(1, 7))
    assert np.all(p.lower[:10] == 0) and np.all(p.upper[:10] == 60)
    assert np.all(p.lower[10:12] == -50) and np.all(p.upper[10:12] == 50)
    assert np.all(p.lower[12:] == 0) and np.allclose(p.upper[12:], TWO_PI)
    names = p.constraint_names
    assert len(set(names)) == len(names)
    kinds = {c.name: c.kind for c in p.constraints}
    for n in names:
        if n.startswith(("triangle", "assembly", "stroke_assembly")):
            assert kinds[n] == "imaginary", n
        else:
            assert kinds[n] == "infeasible", n
    assert all(c.equation and c.description for c in p.constraints)
    assert np.allclose(p.targets, [complex(*v) for v in TABLE1_TARGETS.values()])
    q = get_problem("knee", length_max=80.0)
    assert isinstance(q, KneeProblem) and q.upper[0] == 80.0


def test_formulations_and_switches():
    full = KneeProblem().constraint_names
    paper = KneeProblem(formulation="paper").constraint_names
    assert "stroke_one_direction" in full and "stroke_assembly_upper" in full
    assert not any(n.startswith("stroke") for n in paper)
    mixed = KneeProblem(formulation="paper", ordered_stroke=True).constraint_names
    assert "stroke_within_turn" in mixed and "stroke_assembly_lower" not in mixed
    assert "transmission_opposite_min" in KneeProblem(transmission="both").constraint_names
    off = KneeProblem(transmission="off", inactive_joints="off").constraint_names
    assert not any(n.startswith(("transmission", "inactive")) for n in off)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"formulation": "fancy"}, "formulation"),
        ({"length_max": 0}, "length_max"),
        ({"length_max": float("nan")}, "length_max"),
        ({"pivot_box": -1}, "pivot_box"),
        ({"sigma": 0}, "sigma"),
        ({"sigma": True}, "sigma"),
        ({"tau": 2}, "tau"),
        ({"inactive_joints": "parallel"}, "inactive_joints"),
        ({"transmission": "eq7"}, "transmission"),
        ({"ordered_stroke": "yes"}, "ordered_stroke"),
        ({"upper_along_stroke": 1}, "upper_along_stroke"),
        ({"stroke_samples": 0}, "stroke_samples"),
        ({"stroke_samples": 2.5}, "stroke_samples"),
        ({"n_individuals": 0}, "n_individuals"),
        ({"targets": [[0, 0]] * 5}, "targets"),
        ({"targets": "abc"}, "targets"),
        ({"targets": [[0, float("inf")]] * 6}, "targets"),
        ({"grashof_margin": -0.1}, "grashof_margin"),
        ({"flexion_deg": (0.0,)}, "flexion_deg"),
        ({"flexion_tol": 0.0}, "flexion_tol"),
        ({"inactive_tol": -1e-4}, "inactive_tol"),
    ],
)
def test_settings_are_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        KneeProblem(**kwargs)


def test_settings_round_trip_and_targets_override():
    p = KneeProblem(formulation="paper", sigma=-1, tau=-1, stroke_samples=3, grashof_margin=0.1)
    s = p.settings()
    json.dumps(s)
    assert KneeProblem(**s).settings() == s
    t = [[1.0, 2.0]] * 6
    q = KneeProblem(targets=t)
    assert np.allclose(q.targets, 1 + 2j)
    assert KneeProblem(targets=[1 + 2j] * 6).settings()["targets"] == t


def test_design_round_trip():
    p = KneeProblem()
    x = p.lower + np.random.default_rng(0).random(p.dim) * (p.upper - p.lower)
    assert np.array_equal(p.design_vector(p.design_dict(x)), x)
    with pytest.raises(DesignError):
        p.design_vector({**p.design_dict(x), "r11": 1.0})


# --------------------------------------------------------- hand-made constraints
def test_grashof_constraints():
    p = KneeProblem()
    x = design(p, r1=40.0, r2=10.0, r3=20.0, r4=30.0)
    assert [col(p, x, f"grashof_order_{i}") for i in (1, 2, 3)] == [-10.0, -10.0, -10.0]
    assert col(p, x, "grashof_sum") == 0.0  # 40 + 10 = 20 + 30: met up to equality
    strict = KneeProblem(grashof_margin=0.5)
    assert col(strict, x, "grashof_sum") == 0.5
    assert col(strict, x, "grashof_order_1") == -9.5
    bad = design(p, r1=40.0, r2=25.0, r3=20.0, r4=30.0)
    assert col(p, bad, "grashof_order_1") == 5.0
    assert col(p, bad, "grashof_sum") == 15.0
    assert not p.evaluate(bad).feasible[0]


def test_triangle_constraints_are_imaginary():
    p = KneeProblem()
    x = design(p, r3=20.0, r5=12.0, r9=10.0, r4=30.0, r8=10.0, r10=25.0, r1=45.0)
    assert col(p, x, "triangle_bce") == pytest.approx(-2.0)  # 20 - (12 + 10)
    assert col(p, x, "triangle_cdf") == pytest.approx(-5.0)  # 30 - (10 + 25)
    bad = design(p, r3=20.0, r5=5.0, r9=10.0)
    assert col(p, bad, "triangle_bce") == pytest.approx(5.0)
    ev = p.evaluate(bad)
    assert ev.is_imaginary[0] and not ev.feasible[0]


def test_transmission_constraints():
    p = KneeProblem(transmission="both")
    x = design(p, r1=40.0, r2=10.0, r3=20.0, r4=30.0)
    mu = math.acos(1.0 / 3.0)  # BD = 30: (400 + 900 - 900) / 1200
    assert col(p, x, "transmission_min") == pytest.approx(math.pi / 4 - mu)
    assert col(p, x, "transmission_max") == pytest.approx(mu - 3 * math.pi / 4)
    # BD = 50 = r3 + r4: mu = pi at the other extreme, violating 3pi/4
    assert col(p, x, "transmission_opposite_max") == pytest.approx(math.pi / 4)
    # Table 4: mu = 33.1 deg < 45 deg
    t4 = design(p)
    assert math.degrees(math.pi / 4 - col(p, t4, "transmission_min")) == pytest.approx(
        33.118, abs=1e-3
    )


def test_flexion_constraints():
    p = KneeProblem()
    x = design(p)
    pose = watt1_pose(TABLE4_LINKS, x[13:19], 1, 1)
    t6 = pose.theta6[[0, -1]]
    assert col(p, x, "flexion_extension") == pytest.approx(abs(t6[0]) - 1e-4, abs=1e-12)
    assert col(p, x, "flexion_max") == pytest.approx(
        abs(t6[1] - math.radians(65)) - 1e-4, abs=1e-12
    )
    assert col(p, x, "flexion_extension") > 0 and col(p, x, "flexion_max") > 0
    # a problem whose flexion targets are this design's own angles: met (by tol)
    own = KneeProblem(flexion_deg=tuple(np.degrees(t6)))
    assert col(own, x, "flexion_extension") == pytest.approx(-1e-4, abs=1e-9)
    assert col(own, x, "flexion_max") == pytest.approx(-1e-4, abs=1e-9)
    # angle differences wrap: targets a full turn away are the same targets
    wrapped = KneeProblem(flexion_deg=tuple(np.degrees(t6) + np.array([360.0, -720.0])))
    assert col(wrapped, x, "flexion_extension") == pytest.approx(-1e-4, abs=1e-9)
    assert col(wrapped, x, "flexion_max") == pytest.approx(-1e-4, abs=1e-9)
    # off by one degree: violated by ~1 deg
    off = KneeProblem(flexion_deg=(float(np.degrees(t6[0])) + 1.0, 65.0))
    assert col(off, x, "flexion_extension") == pytest.approx(math.radians(1) - 1e-4, abs=1e-9)


def test_inactive_joint_constraints():
    collinear = KneeProblem()
    literal = KneeProblem(inactive_joints="literal")
    th = np.linspace(PARALLEL, ANTI, 6)
    x = design(collinear, th)
    # parallel at point 1, anti-parallel at point 6: both collinear
    assert col(collinear, x, "inactive_joint[1]") == pytest.approx(-1e-4, abs=1e-9)
    assert col(collinear, x, "inactive_joint[6]") == pytest.approx(-1e-4, abs=1e-9)
    assert col(literal, x, "inactive_joint[1]") == pytest.approx(-1e-4, abs=1e-9)
    assert col(literal, x, "inactive_joint[6]") == pytest.approx(math.pi - 1e-4, abs=1e-9)
    # away from collinearity: |sin(theta9 - theta2)| - tol
    th2 = th.copy()
    th2[0] = 2.5
    y = design(collinear, th2)
    expected = abs(sin_rel(2.5)) - 1e-4
    assert col(collinear, y, "inactive_joint[1]") == pytest.approx(expected, abs=1e-12)
    assert expected > 0.1


def test_ordered_stroke_constraints():
    p = KneeProblem()

    def stroke(th):
        x = design(p, np.asarray(th, dtype=float))
        return col(p, x, "stroke_one_direction"), col(p, x, "stroke_within_turn")

    up = [0.1, 0.3, 0.5, 0.7, 0.9, 1.1]
    assert stroke(up) == (0.0, pytest.approx(1.0 - TWO_PI))
    assert stroke(up[::-1]) == (0.0, pytest.approx(1.0 - TWO_PI))
    # one step back of 0.1 rad among forward steps of 0.2, 0.3, 0.2, 0.2
    one_dir, within = stroke([0.1, 0.3, 0.2, 0.5, 0.7, 0.9])
    assert one_dir == pytest.approx(0.1) and within == pytest.approx(1.0 - TWO_PI)
    # through 2pi -> 0 the increments wrap: still one direction
    assert stroke([6.0, 6.2, 0.1, 0.3, 0.5, 0.7])[0] == pytest.approx(0.0, abs=1e-12)
    # a single forward step of more than half a turn is allowed ...
    assert stroke([0.1, 0.2, 0.3, 3.9, 4.0, 4.1]) == (0.0, pytest.approx(4.0 - TWO_PI))
    # ... and so is one backward (the clockwise stroke 6.0 -> 2.3 -> ... -> 2.0)
    assert stroke([6.0, 2.3, 2.2, 2.1, 2.05, 2.0]) == (0.0, pytest.approx(4.0 - TWO_PI))
    # five steps of 3 rad lap the crank turn
    lap = np.mod(np.arange(6) * 3.0, TWO_PI)
    one_dir, within = stroke(lap)
    assert one_dir == 0.0 and within == pytest.approx(15.0 - TWO_PI)
    # continuity: a small backward step gives a small violation
    for eps in (1e-3, 1e-6):
        assert stroke([0.1, 0.3, 0.3 - eps, 0.5, 0.7, 0.9])[0] == pytest.approx(eps, rel=1e-6)
        assert stroke([0.1, 0.1 - eps, 0.5, 0.7, 0.9, 1.1])[0] == pytest.approx(eps, rel=1e-6)


def test_stroke_increments_reading():
    th = np.array([[0.1, 0.2, 0.3, 3.9, 4.0, 4.1], [6.0, 2.3, 2.2, 2.1, 2.05, 2.0]])
    delta, direction, backward, sweep = stroke_increments(th, axis=1)
    assert direction.tolist() == [1, -1]
    assert np.allclose(delta[0], [0.1, 0.1, 3.6, 0.1, 0.1])
    assert np.allclose(delta[1], [-3.7, -0.1, -0.1, -0.05, -0.05])
    assert np.allclose(backward, 0.0) and np.allclose(sweep, 4.0)
    # positions-first layout gives the same
    d2, s2, _, _ = stroke_increments(th.T, axis=0)
    assert np.allclose(d2.T, delta) and np.array_equal(s2, direction)
    # a step back of 1.5 rad (< pi/2) among forward steps is read as backward
    _, s3, b3, _ = stroke_increments(np.array([0.0, 1.0, 1.0 - 1.5, 2.0, 2.5, 3.0]))
    assert s3 == 1 and b3 == pytest.approx(1.5)


def test_stroke_angles_follow_the_reading():
    p = KneeProblem()
    x = design(p, [6.0, 2.3, 2.2, 2.1, 2.05, 2.0])
    path = p.stroke_angles(x, per_increment=4)
    assert path[0] == pytest.approx(6.0) and np.mod(path[-1], TWO_PI) == pytest.approx(2.0)
    assert np.all(np.diff(path) < 0)  # clockwise all the way, 3.7 rad in the first step
    assert path[0] - path[-1] == pytest.approx(4.0)


def test_assembly_constraints_at_points_and_along_the_stroke():
    p = KneeProblem()
    far = design(p, r1=60.0, r2=1.0, r3=2.0, r4=3.0)
    ev = p.evaluate(far)
    names = p.constraint_names
    lower = [names.index(f"assembly_lower[{i}]") for i in range(1, 7)]
    assert np.all(ev.g[0, lower] > 0) and ev.is_imaginary[0] and ev.f[0] == np.inf
    # a non-Grashof lower loop (r1 + r2 > r3 + r4) assembled on part of the turn only
    links = dict(r1=40.0, r2=30.0, r3=30.0, r4=35.0)
    th = np.linspace(0, TWO_PI, 3600, endpoint=False)
    rad = fourbar_pose(links["r1"], links["r2"], links["r3"], links["r4"], 0.0, th).radicand
    ok = rad > 0
    assert 0.5 < ok.mean() < 0.95  # a gap shorter than half a turn
    gap = th[~ok]
    a, b = gap.min(), gap.max()  # the unassembled interval (not wrapping here)
    assert b - a < math.pi
    # points on both sides of the gap: the short way round crosses it
    pts = [a - 0.3, a - 0.2, a - 0.1, b + 0.1, b + 0.2, b + 0.3]
    x = design(p, pts, theta1=0.0, **links)
    g = dict(zip(names, p.evaluate(x).g[0], strict=True))
    assert all(g[f"assembly_lower[{i}]"] < 0 for i in range(1, 7))
    assert g["stroke_assembly_lower"] > 0
    # points on the assembled side only: the stroke never meets the gap
    pts_ok = [b + 0.1 * k for k in range(1, 7)]
    assert pts_ok[-1] < a + TWO_PI
    x2 = design(p, pts_ok, theta1=0.0, **links)
    g2 = dict(zip(names, p.evaluate(x2).g[0], strict=True))
    assert g2["stroke_assembly_lower"] < 0


def test_hot_path_matches_the_pose():
    """evaluate() (positions-first, trig-free) against watt1_pose on random designs."""
    rng = np.random.default_rng(7)
    for sigma, tau in ((1, 1), (-1, 1), (1, -1)):
        p = KneeProblem(sigma=sigma, tau=tau, inactive_joints="literal")
        X = p.lower + rng.random((300, p.dim)) * (p.upper - p.lower)
        ev = p.evaluate(X)
        links = Watt1Links(*(X[:, i : i + 1] for i in range(13)))
        pose = watt1_pose(links, X[:, 13:19], sigma, tau)
        d2 = np.abs(pose.icr - p.targets) ** 2
        f = d2.sum(axis=1)
        fin = np.isfinite(f)
        assert np.array_equal(np.isfinite(ev.f), fin)
        assert np.allclose(ev.f[fin], f[fin], rtol=1e-8)
        g = {n: ev.g[:, i] for i, n in enumerate(p.constraint_names)}
        t6 = pose.theta6
        fl = np.abs(wrap_angle(t6[:, 0])) - 1e-4
        m = np.isfinite(fl)
        assert np.array_equal(np.isfinite(g["flexion_extension"]), m)
        assert np.allclose(g["flexion_extension"][m], fl[m], atol=1e-9)
        fl6 = np.abs(wrap_angle(t6[:, -1] - math.radians(65))) - 1e-4
        m6 = np.isfinite(fl6)
        assert np.allclose(g["flexion_max"][m6], fl6[m6], atol=1e-9)
        lit = np.abs(wrap_angle(pose.theta9[:, 0] - X[:, 13])) - 1e-4
        ml = np.isfinite(lit)
        assert np.allclose(g["inactive_joint[1]"][ml], lit[ml], atol=1e-8)
        s4 = 60.0**4
        for i in range(6):
            assert np.allclose(
                g[f"assembly_lower[{i + 1}]"], -pose.radicand_lower[:, i], atol=1e-9 * s4
            )
            ru = -pose.radicand_upper[:, i]
            mu = np.isfinite(ru)
            assert np.array_equal(np.isfinite(g[f"assembly_upper[{i + 1}]"]), mu)
            assert np.allclose(g[f"assembly_upper[{i + 1}]"][mu], ru[mu], atol=1e-7 * s4)


# --------------------------------------------------------------- degenerate designs
def test_degenerate_designs_flag_without_exception():
    p = KneeProblem()
    zero = np.zeros(p.dim)
    ev = p.evaluate(zero)
    assert ev.f[0] == np.inf and ev.is_imaginary[0] and not ev.feasible[0]
    # zero coupler: the lower loop cannot close
    zc = design(p, r3=0.0)
    ev = p.evaluate(zc)
    assert ev.f[0] == np.inf and ev.is_imaginary[0]
    # parallelogram lower loop, exactly flat at theta2 = theta1 = 0: crank and
    # rocker parallel, ICR at infinity -> f = inf (a buildable design: not imaginary)
    para = design(p, [0.0] * 6, r1=40.0, r2=20.0, r3=40.0, r4=20.0, theta1=0.0, x0=0.0, y0=0.0)
    ev = p.evaluate(para)
    assert ev.f[0] == np.inf and not ev.feasible[0]
    # all of them at once, and describe() does not raise either
    ev = p.evaluate(np.stack([zero, zc, para]))
    assert np.all(ev.f == np.inf)
    for x in (zero, zc, para):
        d = p.describe(x)
        assert d["metrics"]["objective"] == math.inf
        json.dumps(d)


def test_random_population():
    p = KneeProblem()
    rng = np.random.default_rng(11)
    X = p.lower + rng.random((1000, p.dim)) * (p.upper - p.lower)
    ev = p.evaluate(X)
    assert isinstance(ev, Evaluation)
    assert ev.f.shape == (1000,) and ev.g.shape == (1000, len(p.constraints))
    names = p.constraint_names
    lower = [names.index(f"assembly_lower[{i}]") for i in range(1, 7)]
    assembled = np.all(ev.g[:, lower] <= 0, axis=1)
    assert 0.02 < assembled.mean() < 0.98
    assert np.all(np.isfinite(ev.f[assembled]))
    assert np.all(ev.f[~assembled] == np.inf)
    assert np.all(ev.is_imaginary[~assembled])
    # where nothing imaginary is violated every column is a number
    real = ~ev.is_imaginary
    assert real.any() and np.all(np.isfinite(ev.g[real]))
    # chunked evaluation gives the same numbers
    p.chunk_size = 128
    ev2 = p.evaluate(X)
    assert np.array_equal(ev2.f, ev.f) and np.allclose(ev2.g, ev.g, equal_nan=True)


# ----------------------------------------------------- eqs. 13-14 as printed
def test_literal_inactive_joints_cannot_hold_at_two_crank_angles():
    """On a Grashof crank-rocker θ3 − θ2 (so θ9 − θ2) is strictly monotone over a
    crank turn and changes by exactly 2π, so θ9 = θ2 (mod 2π) at one crank angle only."""
    rng = np.random.default_rng(5)
    r = rng.uniform(0, 60, (200000, 4))
    r1, r2, r3, r4 = r.T
    ok = (r2 < r3) & (r3 < r4) & (r4 < r1) & (r1 + r2 < r3 + r4)
    r = r[ok][:300]
    n = r.shape[0]
    b = rng.uniform(0.2, math.pi - 0.2, (n, 1))  # angle at B of the ternary BCE
    th1 = rng.uniform(0, TWO_PI, (n, 1))
    th2 = th1 + np.linspace(0, TWO_PI, 7201)[None, :]
    for sigma in (1, -1):
        pose = fourbar_pose(*(r[:, i : i + 1] for i in range(4)), th1, th2, sigma)
        rel = np.unwrap(pose.theta3 + b - th2, axis=1)  # θ9 − θ2, continuous
        step = np.diff(rel, axis=1)
        assert np.all(step < 0) or np.all(step > 0), "not monotone"
        assert np.allclose(np.abs(rel[:, -1] - rel[:, 0]), TWO_PI, atol=1e-6)
        # exactly one crank angle per turn with θ9 ≡ θ2 (mod 2π), one with ≡ π
        k0 = np.floor(rel / TWO_PI)
        kpi = np.floor((rel - math.pi) / TWO_PI)
        assert np.all(np.count_nonzero(np.diff(k0, axis=1), axis=1) == 1)
        assert np.all(np.count_nonzero(np.diff(kpi, axis=1), axis=1) == 1)
    # hence in the problem, "literal" is met at both points only if they coincide
    lit = KneeProblem(inactive_joints="literal")
    same = design(lit, [PARALLEL] * 6)
    assert col(lit, same, "inactive_joint[1]") <= 0 and col(lit, same, "inactive_joint[6]") <= 0
    for t6 in np.linspace(0, TWO_PI, 721):
        if abs(wrap_angle(t6 - PARALLEL)) < 1e-3:
            continue
        x = design(lit, [PARALLEL, 2.0, 2.5, 3.0, 3.5, t6])
        assert col(lit, x, "inactive_joint[6]") > 0


# --------------------------------------------------------------------- describe
def test_describe_contract():
    p = KneeProblem()
    x = design(p)
    d = p.describe(x)
    s = json.dumps(d, allow_nan=False)  # strict JSON: no NaN / inf for this design
    assert s
    m = d["metrics"]
    assert set(m) >= {"objective", "rms", "mean_distance", "max_distance", "seed_error"}
    assert m["rms"] == pytest.approx(math.sqrt(m["objective"] / 6))
    assert m["seed_error"] == pytest.approx(math.sqrt(m["objective"] / 1000) / 6)
    assert m["transmission_angle_deg"] == pytest.approx(33.118, abs=1e-3)
    assert len(d["points"]["targets"]) == 6 and len(d["points"]["generated"]) == 6
    pose = watt1_pose(TABLE4_LINKS, x[13:19])
    assert np.allclose([complex(*g) for g in d["points"]["generated"]], pose.icr)
    assert "polode" in d["curves"] and "stroke" in d["curves"]
    for pts in d["curves"].values():
        arr = np.asarray(pts, dtype=float)
        assert arr.ndim == 2 and arr.shape[1] == 2 and np.all(np.isfinite(arr))
    for name in ("full extension", "full flexion"):
        pz = d["poses"][name]
        assert set(pz["joints"]) == set("ABCDEFG")
        assert pz["links"] == {"ground": ["A", "D"], "crank": ["A", "B"], "BCE": ["B", "C", "E"],
                               "CDF": ["D", "C", "F"], "thigh": ["E", "G"], "FG": ["F", "G"]}
        assert pz["ground"] == ["A", "D"]
    ext = d["poses"]["full extension"]["joints"]
    assert complex(*ext["G"]) == pytest.approx(complex(pose.G[0]))
    fl = np.asarray(d["flexion"]["theta2_theta6"])
    assert fl.shape == (360, 2)
    assert fl[:, 1].min() == pytest.approx(0.625, abs=0.05)
    assert d["constraints"] == p.constraint_report(x)
    assert d["assembly_ranges"] == [[0.0, pytest.approx(TWO_PI)]]
    assert d["circuits"] == {"sigma": 1, "tau": 1}
    assert d["stroke"]["direction"] == 1
    assert d["design"] == p.design_dict(x)


def test_describe_splits_the_polode_at_gaps():
    p = KneeProblem(sigma=-1)  # Table 4's six-bar assembles over part of the turn only
    d = p.describe(design(p))
    polodes = [k for k in d["curves"] if k.startswith("polode")]
    assert len(polodes) >= 2
    assert len(d["assembly_ranges"]) == 2


# ------------------------------------------------------------------ verification
def test_seed_error_of_table5():
    t5 = np.array([complex(*v) for v in TABLE5_POINTS.values()])
    t1 = np.array([complex(*v) for v in TABLE1_TARGETS.values()])
    assert float(seed_error(np.sum(np.abs(t5 - t1) ** 2), 1000)) == pytest.approx(0.01934, abs=5e-6)


@pytest.fixture(scope="module")
def verified():
    return verify_published()


def test_verify_published_distances(verified):
    json.dumps(verified, allow_nan=False)
    spec = {1: [361, 306, 204, 110, 5.5, 128], -1: [286, 167, 46, 1.8, 97, 150]}
    for sg, values in spec.items():
        got = [pt["circuits"][f"{sg:+d}"]["distance"] for pt in verified["points"]]
        assert got == pytest.approx(values, abs=1.0)
    assert verified["rms_best_circuit_mm"] == pytest.approx(146, abs=0.5)
    assert [pt["better_circuit"] for pt in verified["points"]] == [-1, -1, -1, -1, 1, 1]
    # the closest ICR is a true minimum: nothing on a fine grid comes closer
    t = np.linspace(0, TWO_PI, 20001)
    L = TABLE4_LINKS
    for pt in verified["points"]:
        for sg in (1, -1):
            p = fourbar_pose(L.r1, L.r2, L.r3, L.r4, L.theta1, t, sg, L.x0, L.y0)
            dist = np.abs(icr(p)[0] - complex(*pt["target"]))
            best = np.nanmin(np.where(np.isfinite(dist), dist, np.nan))
            assert pt["circuits"][f"{sg:+d}"]["distance"] <= best + 1e-9
    # Table 5 sits within ~2 mm of Table 1, far from what Table 4 can do
    assert verified["table5_rms_mm"] < 2.5


def test_verify_published_constraints(verified):
    v = verified
    assert v["transmission_angle_deg"] == pytest.approx(33.1, abs=0.05)
    assert v["meets_eq6"] is False
    assert v["grashof"]["order_r2<r3<r4<r1"] and v["grashof"]["sum_r1+r2<r3+r4"]
    kinds = [(c["kind"], c["theta2"]) for c in v["collinear_crank_angles"]]
    assert [k for k, _ in kinds] == ["parallel", "anti-parallel"]
    assert kinds[0][1] == pytest.approx(1.4239, abs=5e-4)
    assert kinds[1][1] == pytest.approx(5.9769, abs=5e-4)
    assert kinds[0][1] == pytest.approx(PARALLEL, abs=1e-9)
    f = v["flexion_at_inactive_joints"]
    assert f["point1_miss_deg"] == pytest.approx(0.71, abs=0.005)
    assert f["point6_miss_deg"] == pytest.approx(0.39, abs=0.005)
    assert v["literal_eq13_14_both_met"] is False
    report = {c["name"]: c["met"] for c in v["constraint_report_at_closest_icr"]}
    assert report["transmission_min"] is False and report["grashof_sum"] is True


def test_verify_published_errors(verified):
    v = verified
    assert v["table5_eq19"] == pytest.approx(0.01934, abs=5e-6)
    assert v["printed_error_implied_rms_mm"] == pytest.approx(39.96, abs=0.005)
    assert "does not produce the published points" in v["conclusion"]
    assert v["design"]["y0"] == v["design"]["x0"] == -13.6797
    assert "y0" in v["notes"]


def test_verify_uses_the_problem_settings():
    v = verify_published(KneeProblem(n_individuals=10))
    assert v["n_individuals"] == 10
    assert v["table5_eq19"] == pytest.approx(0.01934 * math.sqrt(100), abs=1e-4)


def test_ternary_factors_place_e_and_f():
    u, v = ternary_factors(TABLE4_LINKS)
    assert abs(u) == pytest.approx(TABLE4_DESIGN["r9"] / TABLE4_DESIGN["r3"])
    assert abs(v) == pytest.approx(TABLE4_DESIGN["r10"] / TABLE4_DESIGN["r4"])


# ---------------------------------------------------------- the four-bar alone
FOURBAR_VARS = ("r1", "r2", "r3", "r4", "x0", "y0", "theta1", *(f"theta2_{i}" for i in range(1, 7)))


def fourbar_design(prob: KneeProblem, six: np.ndarray) -> np.ndarray:
    """The four-bar part of a six-bar design vector of KneeProblem()."""
    names = KneeProblem().variables
    return np.array([six[names.index(v)] for v in prob.variables])


def test_fourbar_formulation_structure():
    p = KneeProblem(formulation="fourbar")
    assert p.dim == 13 and p.variables == FOURBAR_VARS
    assert np.all(p.lower[:4] == 0) and np.all(p.upper[:4] == 60)
    assert np.all(p.lower[4:6] == -50) and np.all(p.upper[4:6] == 50)
    assert np.all(p.lower[6:] == 0) and np.allclose(p.upper[6:], TWO_PI)
    assert p.constraint_names == (
        "grashof_order_1",
        "grashof_order_2",
        "grashof_order_3",
        "grashof_sum",
        *(f"assembly_lower[{i}]" for i in range(1, 7)),
        "stroke_one_direction",
        "stroke_within_turn",
    )
    assert p.transmission == "off" and p.inactive_joints == "off" and not p.upper_along_stroke
    assert not KneeProblem(formulation="fourbar", ordered_stroke=False).ordered_stroke
    with_mu = KneeProblem(formulation="fourbar", transmission="both").constraint_names
    assert "transmission_min" in with_mu and "transmission_opposite_max" in with_mu
    s = p.settings()
    json.dumps(s)
    assert KneeProblem(**s).settings() == s
    assert get_problem("knee", formulation="fourbar").dim == 13


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"inactive_joints": "collinear"}, "inactive_joints"),
        ({"inactive_joints": "literal"}, "inactive_joints"),
        ({"upper_along_stroke": True}, "upper_along_stroke"),
    ],
)
def test_fourbar_rejects_six_bar_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        KneeProblem(formulation="fourbar", **kwargs)


def test_fourbar_matches_the_six_bar_columns():
    """Objective and shared columns equal the six-bar's on the same r1…r4, pivot and angles."""
    six = KneeProblem(transmission="both")
    four = KneeProblem(formulation="fourbar", transmission="both")
    rng = np.random.default_rng(11)
    X6 = six.lower + rng.random((400, six.dim)) * (six.upper - six.lower)
    X4 = np.stack([fourbar_design(four, x) for x in X6])
    e6, e4 = six.evaluate(X6), four.evaluate(X4)
    assert np.array_equal(e6.f, e4.f)  # inf where the ICR is not finite, in both
    for j, name in enumerate(four.constraint_names):
        a, b = e6.g[:, six.constraint_names.index(name)], e4.g[:, j]
        assert np.allclose(a, b, equal_nan=True, rtol=1e-12, atol=1e-9), name
    # and against the kinematics layer's own four-bar and ICR
    r = [X4[:, i : i + 1] for i in range(7)]
    pose = fourbar_pose(r[0], r[1], r[2], r[3], r[6], X4[:, 7:], 1, r[4], r[5])
    f = (np.abs(icr(pose)[0] - four.targets) ** 2).sum(axis=1)
    fin = np.isfinite(f)
    assert np.array_equal(np.isfinite(e4.f), fin)
    assert np.allclose(e4.f[fin], f[fin], rtol=1e-9)
    for i in range(6):
        col = four.constraint_names.index(f"assembly_lower[{i + 1}]")
        assert np.allclose(e4.g[:, col], -pose.radicand[:, i], rtol=1e-9, atol=1e-6)


def test_fourbar_of_the_published_design():
    p = KneeProblem(formulation="fourbar")
    x6 = design(KneeProblem())
    x = fourbar_design(p, x6)
    ev = p.evaluate(x)
    assert ev.f[0] == pytest.approx(KneeProblem().evaluate(x6).f[0])
    rep = {c["name"]: c for c in p.constraint_report(x)}
    assert all(rep[n]["met"] for n in ("grashof_order_1", "grashof_sum", "assembly_lower[3]"))
    assert rep["stroke_one_direction"]["met"] and rep["stroke_within_turn"]["met"]
    # a stroke that goes back and forth violates the ordered stroke
    y = x.copy()
    y[8], y[9] = x[9], x[8]
    assert p.evaluate(y).g[0, p.constraint_names.index("stroke_one_direction")] > 0
    # a non-Grashof four-bar (crank longer than the coupler) violates eq. 2
    z = x.copy()
    z[1] = z[2] + 1.0
    assert p.evaluate(z).g[0, 0] == pytest.approx(1.0)


def test_fourbar_describe_contract():
    p = KneeProblem(formulation="fourbar")
    x = fourbar_design(p, design(KneeProblem()))
    d = p.describe(x)
    assert json.dumps(d, allow_nan=False)
    m = d["metrics"]
    assert m["rms"] == pytest.approx(math.sqrt(m["objective"] / 6))
    assert m["transmission_angle_deg"] == pytest.approx(33.118, abs=1e-3)
    pose = watt1_pose(TABLE4_LINKS, x[7:13])
    assert np.allclose([complex(*g) for g in d["points"]["generated"]], pose.icr)
    assert "polode" in d["curves"] and "stroke" in d["curves"]
    for pts in d["curves"].values():
        arr = np.asarray(pts, dtype=float)
        assert arr.ndim == 2 and arr.shape[1] == 2 and np.all(np.isfinite(arr))
    for name in ("full extension", "full flexion"):
        pz = d["poses"][name]
        assert set(pz["joints"]) == set("ABCD")
        assert pz["links"] == {"ground": ["A", "D"], "crank": ["A", "B"], "coupler": ["B", "C"],
                               "rocker": ["D", "C"]}
    ext = d["poses"]["full extension"]["joints"]
    assert complex(*ext["C"]) == pytest.approx(complex(pose.C[0]))
    assert d["constraints"] == p.constraint_report(x)
    assert d["assembly_ranges"] == [[0.0, pytest.approx(TWO_PI)]]
    assert d["design"] == p.design_dict(x)
    assert "flexion" not in d and "inactive_joints" not in d
    with pytest.raises(ValueError, match="fourbar"):
        verify_published(p)
