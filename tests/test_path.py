"""Four-bar path generation (mechsynth.problems.path)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fourbar import coupler_point, fourbar_pose
from mechsynth.problems.path import CONSTRAINT_SWITCHES, PathProblem, diagonal_range

TWO_PI = 2.0 * math.pi

#: a Grashof crank-rocker (r2 shortest), transmission angle 43°–86° over a turn.
TRUE = dict(x0=0.1, y0=-0.2, theta0=0.2, r1=1.0, r2=0.3, r3=1.0, r4=0.9, rcx=0.5, rcy=0.4)


def coupler_points(th, sigma=1, **kw):
    m = {**TRUE, **kw}
    p = fourbar_pose(
        m["r1"], m["r2"], m["r3"], m["r4"], m["theta0"], th, sigma=sigma, x0=m["x0"], y0=m["y0"]
    )
    P = coupler_point(p, m["rcx"], m["rcy"])
    return np.c_[P.real, P.imag]


def stroke(n, start=0.3, frac=0.8):
    return np.linspace(start, start + TWO_PI * frac, n)


def true_vector(prob, th, sigma=1.0, rotation=1.0):
    """The TRUE mechanism as a design vector of ``prob`` for crank angles ``th``."""
    d = dict(TRUE)
    names = prob.variables
    if "theta2_2" in names:
        d.update({f"theta2_{k + 1}": v for k, v in enumerate(th)})
    elif "dtheta2_2" in names:
        d["theta2_1"] = th[0]
        d.update({f"dtheta2_{k + 1}": abs(v) for k, v in enumerate(np.diff(th), start=1)})
    if "theta2_start" in names:
        d["theta2_start"] = th[0]
    if "sigma" in names:
        d["sigma"] = sigma
    if "rotation" in names:
        d["rotation"] = rotation
    return prob.design_vector(d)


# ------------------------------------------------------------------ formulation
@pytest.mark.parametrize("enc", ["increments", "angles"])
def test_true_design_is_exact_and_feasible(enc):
    th = stroke(8)
    prob = PathProblem(coupler_points(th), crank_variables=enc)
    x = true_vector(prob, th)
    ev = prob.evaluate(x)
    assert ev.f[0] == pytest.approx(0.0, abs=1e-25)
    assert ev.feasible[0]
    assert prob.n_points == 8 and not prob.closed


def test_variables_per_timing_mode():
    T = coupler_points(stroke(6))
    base = ("x0", "y0", "theta0", "r1", "r2", "r3", "r4", "rcx", "rcy")
    p = PathProblem(T, crank_variables="angles", circuit=1)
    assert p.variables == (*base, *(f"theta2_{k}" for k in range(1, 7)))
    p = PathProblem(T, circuit=-1, direction="ccw")
    assert p.variables == (*base, "theta2_1", *(f"dtheta2_{k}" for k in range(2, 7)))
    p = PathProblem(T)
    assert p.variables[-2:] == ("rotation", "sigma")
    p = PathProblem(T, timing={"angles": list(stroke(6))}, circuit=1)
    assert p.variables == base
    p = PathProblem(T, timing={"start": None, "increments": [0.5] * 5}, circuit=1)
    assert p.variables == (*base, "theta2_start")
    p = PathProblem(T, timing={"start": 0.3, "increments": [0.5] * 5})
    assert p.variables == (*base, "sigma")


def test_encodings_agree():
    """Angles and increments encodings give identical f and g for the same motion."""
    rng = np.random.default_rng(1)
    th0 = stroke(7)
    T = coupler_points(th0) + rng.normal(0, 0.01, (7, 2))
    pa = PathProblem(T, crank_variables="angles", direction="ccw")
    pi = PathProblem(T, direction="ccw")
    n = 200
    Xa = rng.uniform(pa.lower, pa.upper, (n, pa.dim))
    Xa[:, 9:16] = np.sort(rng.uniform(0, TWO_PI, (n, 7)), axis=1)  # ordered ccw
    Xi = np.concatenate([Xa[:, :10], np.diff(Xa[:, 9:16], axis=1), Xa[:, 16:]], axis=1)
    ea, ei = pa.evaluate(Xa), pi.evaluate(Xi)
    np.testing.assert_allclose(ea.f, ei.f, rtol=1e-12)
    np.testing.assert_allclose(ea.g, ei.g, rtol=1e-9, atol=1e-12)


def test_vectorised_equals_row_by_row_and_chunks():
    th = stroke(6)
    prob = PathProblem(coupler_points(th))
    prob.chunk_size = 64
    X = np.random.default_rng(2).uniform(prob.lower, prob.upper, (300, prob.dim))
    ev = prob.evaluate(X)
    rows = [prob.evaluate(x) for x in X[::37]]
    np.testing.assert_array_equal(ev.f[::37], [r.f[0] for r in rows])
    np.testing.assert_array_equal(ev.g[::37], np.concatenate([r.g for r in rows]))


def test_unassemblable_designs_are_imaginary_not_errors():
    th = stroke(5)
    prob = PathProblem(coupler_points(th))
    x = true_vector(prob, th)
    x[prob.variables.index("r3")] = 0.05  # coupler too short: loop cannot close
    x[prob.variables.index("r4")] = 0.05
    ev = prob.evaluate(x)
    assert ev.f[0] == np.inf
    assert ev.is_imaginary[0] and not ev.feasible[0]
    d = prob.describe(x)  # must not raise
    assert d["metrics"]["rms_distance"] == math.inf


def test_order_defect_is_a_violation():
    th = stroke(6)
    T = coupler_points(th)
    prob = PathProblem(T, crank_variables="angles")
    x = true_vector(prob, th)
    i = prob.variables.index("theta2_3")
    x[i], x[i + 1] = x[i + 1], x[i]  # swap two crank angles: out of order
    g = dict(zip(prob.constraint_names, prob.evaluate(x).g[0], strict=True))
    assert g["order"] > 0
    # the same targets in reverse order are reached clockwise: no order defect
    rev = PathProblem(T[::-1], crank_variables="angles")
    xr = true_vector(rev, th[::-1])
    ev = rev.evaluate(xr)
    assert ev.feasible[0] and ev.f[0] == pytest.approx(0.0, abs=1e-25)
    assert rev.describe(xr)["path"]["direction"] == "cw"
    # and with direction fixed to ccw the reversed order is a defect
    ccw = PathProblem(T[::-1], crank_variables="angles", direction="ccw")
    g = dict(zip(ccw.constraint_names, ccw.evaluate(xr).g[0], strict=True))
    assert g["order"] > 0


def test_motion_assembly_catches_a_branch_defect_between_targets():
    """Assembled at both targets, but the crank's arc between them crosses a dead zone."""
    # non-Grashof: r1 + r2 > r3 + r4, so the crank cannot pass θ2 − θ0 = π
    m = dict(x0=0.0, y0=0.0, theta0=0.0, r1=1.0, r2=0.6, r3=0.8, r4=0.7, rcx=0.3, rcy=0.2)
    th = np.array([0.3, 1.0, 5.3])  # 1.0 -> 5.3 counter-clockwise passes π
    p = fourbar_pose(m["r1"], m["r2"], m["r3"], m["r4"], 0.0, th, sigma=1)
    assert p.assembled.all()
    sweep = fourbar_pose(m["r1"], m["r2"], m["r3"], m["r4"], 0.0, np.linspace(1.0, 5.3, 500))
    assert not sweep.assembled.all()
    P = coupler_point(p, m["rcx"], m["rcy"])
    prob = PathProblem(
        np.c_[P.real, P.imag],
        crank_variables="angles",
        direction="ccw",
        circuit=1,
        constraints={"grashof": False, "crank_shortest": False, "transmission": False},
    )
    x = prob.design_vector({**m, "theta2_1": 0.3, "theta2_2": 1.0, "theta2_3": 5.3})
    ev = prob.evaluate(x)
    g = dict(zip(prob.constraint_names, ev.g[0], strict=True))
    assert ev.f[0] == pytest.approx(0.0, abs=1e-25)
    assert all(g[f"assembly[{k}]"] <= 0 for k in (1, 2, 3))
    assert g["order"] <= 0
    assert g["motion_assembly"] > 0 and not ev.feasible[0]


@settings(max_examples=150, deadline=None)
@given(
    r=st.lists(st.floats(0.2, 2.0), min_size=4, max_size=4),
    th0=st.floats(-3.0, 3.0),
    start=st.floats(-3.0, 9.0),
    span=st.floats(-TWO_PI, TWO_PI),
)
def test_bd_range_is_exact(r, th0, start, span):
    """The closed-form BD extremes along the arc match a dense sampling of it."""
    lo, hi = diagonal_range(np.array([r[0]]), np.array([r[1]]), np.array([start - th0]),
                            np.array([span]))
    t = start + span * np.linspace(0.0, 1.0, 20001)
    bd = np.sqrt(r[0] ** 2 + r[1] ** 2 - 2 * r[0] * r[1] * np.cos(t - th0))
    assert lo[0] <= bd.min() + 1e-12 and hi[0] >= bd.max() - 1e-12
    # squares: smooth in t, so the sampling error at an interior extreme is O(Δt²)
    assert bd.min() ** 2 - lo[0] ** 2 <= 1e-6 and hi[0] ** 2 - bd.max() ** 2 <= 1e-6


def test_transmission_constraint_uses_the_whole_motion():
    th = stroke(6)
    T = coupler_points(th)
    # TRUE: μ from 43.0° (BD = 0.7) to 86.2° (BD = 1.3) over a full turn
    ok = PathProblem(T, transmission=(math.radians(40), math.radians(90)))
    tight = PathProblem(T, transmission=(math.radians(50), math.radians(90)))
    assert ok.evaluate(true_vector(ok, th)).feasible[0]
    g = dict(zip(tight.constraint_names, tight.evaluate(true_vector(tight, th)).g[0], strict=True))
    assert g["transmission_min"] > 0 and g["transmission_max"] < 0
    d = ok.describe(true_vector(ok, th))["metrics"]
    assert d["transmission_min_deg"] == pytest.approx(42.97, abs=0.01)


def test_constraint_switches():
    T = coupler_points(stroke(5))
    full = PathProblem(T)
    names = set(full.constraint_names)
    assert {
        "grashof",
        "crank_shortest",
        "order",
        "motion_assembly",
        "transmission_min",
        "transmission_max",
    } <= names and "full_rotation" not in names
    off = PathProblem(T, constraints={k: False for k in CONSTRAINT_SWITCHES})
    assert off.constraint_names == tuple(f"assembly[{k}]" for k in range(1, 6))
    assert all(c.kind == "imaginary" for c in off.constraints)
    fr = PathProblem(T, constraints={"full_rotation": True, "crank_shortest": False})
    assert "full_rotation" in fr.constraint_names
    timed = PathProblem(T, timing={"start": 0.3, "increments": [0.5] * 4})
    assert "order" not in timed.constraint_names


def test_grashof_and_crank_shortest_values():
    th = stroke(5)
    prob = PathProblem(coupler_points(th))
    x = true_vector(prob, th)
    g = dict(zip(prob.constraint_names, prob.evaluate(x).g[0], strict=True))
    assert g["grashof"] == pytest.approx(2 * (0.3 + 1.0) - 3.2)
    assert g["crank_shortest"] == pytest.approx(0.3 - 0.9)
    x[prob.variables.index("r2")] = 1.5  # crank no longer the shortest, nor Grashof
    g = dict(zip(prob.constraint_names, prob.evaluate(x).g[0], strict=True))
    assert g["crank_shortest"] > 0 and g["grashof"] > 0


# -------------------------------------------------------------------- closed paths
def test_closed_path_detection_and_full_turn():
    th = np.linspace(0.0, TWO_PI, 13)
    T = coupler_points(th)  # last row repeats the first
    prob = PathProblem(T)
    assert prob.closed and prob.dropped_last and prob.n_points == 12
    x = true_vector(prob, th[:-1])
    ev = prob.evaluate(x)
    assert ev.feasible[0] and ev.f[0] == pytest.approx(0.0, abs=1e-25)
    assert prob.describe(x)["metrics"]["crank_travel_deg"] == pytest.approx(360.0)
    # a closed path whose crank angles exceed one turn is an order defect
    xa = x.copy()
    xa[prob.variables.index("dtheta2_12")] += 1.0
    g = dict(zip(prob.constraint_names, prob.evaluate(xa).g[0], strict=True))
    assert g["order"] > 0
    # explicit: open although the last repeats the first, or closed without a repeat
    assert PathProblem(T, closed=False).n_points == 13
    c = PathProblem(T[:-1], closed=True)
    assert c.closed and not c.dropped_last and c.n_points == 12
    # closed, the non-Grashof-free motion must cover the whole turn
    m = PathProblem(T, constraints={"grashof": False, "crank_shortest": False})
    xn = x.copy()
    xn[prob.variables.index("r2")] = 0.95
    g = dict(zip(m.constraint_names, m.evaluate(xn).g[0], strict=True))
    assert g["motion_assembly"] > 0


def test_closed_prescribed_timing_must_turn_once():
    th = np.linspace(0.0, TWO_PI, 13)
    T = coupler_points(th)
    p = PathProblem(T, timing={"angles": list(th)}, circuit=1)
    ev = p.evaluate(p.design_vector(TRUE))
    assert ev.feasible[0] and ev.f[0] == pytest.approx(0.0, abs=1e-25)
    with pytest.raises(ValueError, match="exactly once"):
        PathProblem(T, timing={"angles": list(th * 0.9)})


# ---------------------------------------------------------------- settings checks
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(timing={"angles": [0.0, 1.0]}), "2 crank angles for 6"),
        (dict(timing={"start": 0.0, "increments": [0.5] * 4}), "4 increments"),
        (dict(timing={"start": 0.0, "increments": [0.5, -0.5, 0.5, 0.5, 0.5]}), "one sign"),
        (dict(timing={"start": 0.0, "increments": [1.5] * 5}), "more than one turn"),
        (dict(timing={"start": 0.0, "increments": [0.5] * 5}, direction="cw"), "contradicts"),
        (dict(timing={"bogus": 1}), "timing must be"),
        (dict(bounds={"r1": [2.0, 1.0]}), "min < max"),
        (dict(bounds={"lengths": [-0.5, 1.0]}), "need a minimum >= 0"),
        (dict(bounds={"dtheta2": [-1.0, 1.0]}), "minimum >= 0"),
        (dict(bounds={"nope": [0.0, 1.0]}), "unknown bounds key"),
        (dict(bounds={"r1": [0.0, math.inf]}), "finite"),
        (dict(bounds={"r1": "wide"}), "must be"),
        (dict(constraints={"nope": True}), "unknown constraint"),
        (dict(constraints={"grashof": 1}), "true or false"),
        (dict(circuit=2), "circuit"),
        (dict(direction="up"), "direction"),
        (dict(crank_variables="x"), "crank_variables"),
        (dict(transmission=(2.0, 1.0)), "transmission"),
        (dict(length_unit="cm"), "length_unit"),
    ],
)
def test_bad_settings_raise_valueerror(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PathProblem(coupler_points(stroke(6)), **kwargs)


def test_bad_targets():
    with pytest.raises(ValueError, match="at least 3"):
        PathProblem([[0, 0], [1, 0]])
    with pytest.raises(ValueError, match="coincide"):
        PathProblem([[0, 0], [1, 0], [1, 0], [2, 1]])
    with pytest.raises(ValueError, match="finite"):
        PathProblem([[0, 0], [1, np.nan], [2, 1]])
    with pytest.raises(ValueError, match="shape"):
        PathProblem([[0, 0, 1], [1, 0, 1], [2, 1, 1]])


def test_bounds_defaults_and_overrides():
    T = coupler_points(stroke(6))
    p = PathProblem(
        T,
        bounds={
            "lengths": [0.1, 2.0],
            "r2": [0.05, 0.5],
            "pivot": [-1.0, 1.0],
            "theta2": [0.0, 7.0],
        },
    )
    lo = dict(zip(p.variables, p.lower, strict=True))
    hi = dict(zip(p.variables, p.upper, strict=True))
    assert (lo["r1"], hi["r1"]) == (0.1, 2.0) and (lo["r2"], hi["r2"]) == (0.05, 0.5)
    assert (lo["x0"], hi["y0"]) == (-1.0, 1.0) and (lo["theta2_1"], hi["theta2_1"]) == (0.0, 7.0)
    assert (lo["dtheta2_2"], hi["dtheta2_2"]) == (0.0, TWO_PI)
    assert np.all(p.lower < p.upper)
    assert p.settings()["bounds"]["r2"] == [0.05, 0.5]
    # the settings rebuild the same problem
    q = PathProblem(**p.settings())
    assert q.variables == p.variables
    np.testing.assert_array_equal(q.lower, p.lower)


# ------------------------------------------------------------------- describe
def test_describe_contract():
    th = stroke(7)
    prob = PathProblem(coupler_points(th), length_unit="mm")
    x = true_vector(prob, th)
    d = prob.describe(x)
    json.dumps(d, allow_nan=False)
    assert {"metrics", "points", "curves", "poses", "constraints"} <= set(d)
    m = d["metrics"]
    assert m["rms_distance"] == pytest.approx(0.0, abs=1e-12)
    assert m["max_distance"] == pytest.approx(0.0, abs=1e-12)
    assert len(d["points"]["targets"]) == len(d["points"]["generated"]) == 7
    assert set(d["poses"]) == {"first", "middle", "last"}
    assert len(d["curves"]["coupler_curve"]) == prob.curve_samples + 1
    for curve in d["curves"].values():
        assert np.all(np.isfinite(np.asarray(curve)))
    for pose in d["poses"].values():
        j = {k: complex(*v) for k, v in pose["joints"].items()}
        assert abs(j["B"] - j["A"]) == pytest.approx(TRUE["r2"])
        assert abs(j["C"] - j["B"]) == pytest.approx(TRUE["r3"])
        assert abs(j["C"] - j["D"]) == pytest.approx(TRUE["r4"])
        assert abs(j["D"] - j["A"]) == pytest.approx(TRUE["r1"])
        assert abs(j["P"] - j["B"]) == pytest.approx(math.hypot(TRUE["rcx"], TRUE["rcy"]))
        k = int(pose["label"].split()[-1]) - 1
        assert j["P"] == pytest.approx(complex(*d["points"]["targets"][k]), abs=1e-12)
    assert [c["met"] for c in d["constraints"]] == [True] * len(prob.constraints)
    assert d["path"]["grashof_type"] == "crank_rocker"


def test_describe_splits_the_curve_at_gaps():
    """A non-Grashof linkage's full-turn coupler curve has a gap: two named pieces."""
    m = dict(x0=0.0, y0=0.0, theta0=0.0, r1=1.0, r2=0.6, r3=0.8, r4=0.7, rcx=0.3, rcy=0.2)
    th = np.array([-0.4, 0.0, 0.4])
    p = fourbar_pose(m["r1"], m["r2"], m["r3"], m["r4"], 0.0, th, sigma=1)
    P = coupler_point(p, m["rcx"], m["rcy"])
    prob = PathProblem(np.c_[P.real, P.imag], crank_variables="angles", circuit=1)
    x = prob.design_vector({**m, "theta2_1": -0.4, "theta2_2": 0.0, "theta2_3": 0.4})
    d = prob.describe(x)
    curves = [k for k in d["curves"] if k.startswith("coupler_curve")]
    # the assembled range is one arc around θ2 = 0, and the full-turn sampling starts
    # at θ0 = 0: the curve comes out as two pieces, at either end of the turn
    assert curves == ["coupler_curve", "coupler_curve_2"]
    total = sum(len(d["curves"][k]) for k in curves)
    assert 10 < total < prob.curve_samples + 1
    json.dumps(d, allow_nan=False)


# ------------------------------------------------------------- quality: stand-in
def _central_polish(prob, x0):
    """SLSQP on problem.evaluate with central-difference gradients (test-only)."""
    from scipy.optimize import minimize

    d = prob.dim
    h = 1e-7 * (prob.upper - prob.lower)

    def fg(x):
        X = np.vstack([x, x + np.diag(h), x - np.diag(h)])
        ev = prob.evaluate(np.clip(X, prob.lower, prob.upper))
        f = np.where(np.isfinite(ev.f), ev.f, 1e6)
        g = np.nan_to_num(ev.g, nan=1e3)
        df = (f[1 : d + 1] - f[d + 1 :]) / (2 * h)
        dg = (g[1 : d + 1] - g[d + 1 :]) / (2 * h[:, None])
        return f[0], df, -g[0], -dg.T

    res = minimize(
        lambda x: fg(x)[0],
        x0,
        jac=lambda x: fg(x)[1],
        method="SLSQP",
        bounds=list(zip(prob.lower, prob.upper, strict=True)),
        constraints=[{"type": "ineq", "fun": lambda x: fg(x)[2], "jac": lambda x: fg(x)[3]}],
        options={"ftol": 1e-18, "maxiter": 300},
    )
    return res.x


def _scipy_de(prob, seed, maxiter, popsize=12):
    from scipy.optimize import differential_evolution

    def penalised(xt):
        ev = prob.evaluate(xt.T)
        v = np.where(np.isfinite(ev.violation), ev.violation, 1e3).sum(axis=1)
        return np.where(np.isfinite(ev.f), ev.f, 1e3) + 1e2 * v

    r = differential_evolution(
        penalised,
        list(zip(prob.lower, prob.upper, strict=True)),
        seed=seed,
        vectorized=True,
        updating="deferred",
        popsize=popsize,
        maxiter=maxiter,
        tol=0,
        polish=False,
        init="sobol",
        strategy="currenttobest1bin",
        mutation=(0.4, 0.9),
        recombination=0.9,
    )
    return _central_polish(prob, r.x)


def test_formulation_exact_with_scipy_de_stand_in():
    """Stand-in optimiser (scipy DE + central-difference SLSQP): exact recovery.

    Validates the formulation independently of the package's optimisers: five
    points of a known crank-rocker's coupler curve (free timing, so exact
    solutions exist) are matched to objective <= 1e-10, feasibly.
    """
    th = stroke(5)
    prob = PathProblem(coupler_points(th))
    x = _scipy_de(prob, seed=0, maxiter=500)
    ev = prob.evaluate(x)
    assert ev.feasible[0]
    assert ev.f[0] <= 1e-10


# -------------------------------------------------------------- quality: L-SHADE
def _lshade(prob, seed, budget):
    algorithms = pytest.importorskip("mechsynth.algorithms")
    try:
        alg = algorithms.get_algorithm("lshade", max_evaluations=budget)
    except (KeyError, ImportError) as e:  # pragma: no cover - not there yet
        pytest.skip(f"lshade not available: {e}")
    r = alg.minimize(prob, seed=seed)
    ev = prob.evaluate(r.x)
    return r.x, float(ev.f[0]), bool(ev.feasible[0])


def test_lshade_recovers_known_fourbar_free_timing():
    """Five points of a known coupler curve, free timing: exact in every seed."""
    th = stroke(5)
    prob = PathProblem(coupler_points(th))
    for seed in (0, 1, 2):
        _, f, feas = _lshade(prob, seed, 100_000)
        assert feas and f <= 1e-10, (seed, f)


def test_lshade_recovers_known_fourbar_prescribed_timing():
    """Eight points with prescribed crank increments (well posed): exact in most seeds."""
    th = stroke(8)
    prob = PathProblem(
        coupler_points(th), timing={"start": None, "increments": list(np.diff(th))}, circuit=1
    )
    fs = [_lshade(prob, seed, 100_000)[1] for seed in (0, 1, 2)]
    assert sorted(fs)[1] <= 1e-10, fs  # at least two of three seeds


def test_lshade_straight_line():
    """Ten points on a unit straight line: no exact four-bar; a close, feasible one."""
    n = 10
    T = np.c_[np.linspace(0.0, 1.0, n), np.zeros(n)]
    prob = PathProblem(T)
    x, f, feas = _lshade(prob, 0, 60_000)
    d = prob.describe(x)
    assert feas
    assert 0.0 < d["metrics"]["rms_distance"] <= 2e-3  # measured ≈ 2e-4
    assert d["metrics"]["max_distance"] <= 5e-3
    assert f == pytest.approx(n * d["metrics"]["rms_distance"] ** 2, rel=1e-9)


def test_lshade_closed_oval():
    """A closed ellipse (semi-axes 1 and 0.5, 12 points, last = first): one crank turn."""
    t = np.linspace(0.0, TWO_PI, 13)
    prob = PathProblem(np.c_[np.cos(t), 0.5 * np.sin(t)])
    assert prob.closed and prob.n_points == 12
    x, _, feas = _lshade(prob, 0, 60_000)
    d = prob.describe(x)
    assert feas
    assert d["metrics"]["rms_distance"] <= 1e-2  # measured ≈ 1.4e-3
    assert d["metrics"]["crank_travel_deg"] == pytest.approx(360.0)
    assert d["path"]["grashof_type"] in ("crank_rocker", "double_crank")
