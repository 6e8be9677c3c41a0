"""The knee problem on the compiled ``watt1_knee`` description: one model for evaluation,
report, cycle and verification; its ICR, its declared constraints, the published design's
full crank turn."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from mechsynth.kinematics.fourbar import fourbar_pose, icr
from mechsynth.kinematics.library import load_linkage
from mechsynth.problems.knee import (
    KneeProblem,
    assembly_ranges,
    knee_program,
    line_icr,
    lower_fourbar,
)
from mechsynth.problems.knee_data import TABLE4_DESIGN

pytestmark = pytest.mark.filterwarnings("error")

TWO_PI = 2 * math.pi
#: seed 000 Table 4 (y0 printed equal to x0), the program's design columns
TABLE4 = np.array([TABLE4_DESIGN[k] for k in knee_program().columns])
SETTINGS = [
    {},
    {"formulation": "paper"},
    {"formulation": "fourbar"},
    {"formulation": "fourbar", "transmission": "both", "sigma": -1},
    {"inactive_joints": "literal", "transmission": "both", "sigma": -1, "tau": -1},
]


def table4_design(problem: KneeProblem, theta2=(1.4239, 2.3, 3.1, 4.0, 5.0, 5.9769)) -> np.ndarray:
    d = {**TABLE4_DESIGN, **{f"theta2_{i + 1}": t for i, t in enumerate(theta2)}}
    return problem.design_vector({k: d[k] for k in problem.variables})


def sample_designs(problem: KneeProblem, n: int, seed: int) -> np.ndarray:
    """Uniform designs and designs near Table 4 (most of which assemble)."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.lower, problem.upper
    uni = lo + rng.random((n, problem.dim)) * (hi - lo)
    near = table4_design(problem) + 0.03 * (hi - lo) * rng.standard_normal((n, problem.dim))
    return np.vstack([uni, np.clip(near, lo, hi)])


# ----------------------------------------------------------------- one model
def test_problem_reads_the_library_description():
    p = KneeProblem()
    assert p.program is knee_program(1, 1)
    assert p.program.linkage.name == "watt1_knee"
    assert p.program.columns == p.variables[:13]
    four = KneeProblem(formulation="fourbar", sigma=-1)
    assert four.program.columns == four.variables[:7]
    assert four.program.joints == ("A", "D", "B", "C")
    assert set(four.program.links) == {"ground", "crank", "coupler", "rocker"}
    assert four.program.mobility == 1
    assert four.program.linkage.variable("sigma").value == -1.0


def test_lower_fourbar_is_the_six_bar_lower_loop_bit_for_bit():
    lk = load_linkage("watt1_knee")
    six, four = lk.compile(), lower_fourbar(lk).compile()
    rng = np.random.default_rng(3)
    X = TABLE4 * rng.uniform(0.8, 1.2, (50, 13))
    q = rng.uniform(0, TWO_PI, (50, 17))
    m6, m4 = six(X, q), four(np.c_[X[:, :4], X[:, 10:13]], q)
    for j in "ABCD":
        assert np.array_equal(m6.x[j], m4.x[j], equal_nan=True), j
        assert np.array_equal(m6.y[j], m4.y[j], equal_nan=True), j
    assert np.array_equal(m6.radicand["C"], m4.radicand["C"])


def test_program_icr_equals_the_line_intersection():
    """The instant centre of the coupler BCE relative to the tibia, from the joints'
    velocities, is the intersection of lines AB and DC (eqs. 15-17) to 1e-9."""
    prog = knee_program()
    rng = np.random.default_rng(11)
    X = TABLE4 * rng.uniform(0.9, 1.1, (200, 13))
    q = rng.uniform(0, TWO_PI, (200, 30))
    m = prog(X, q)
    ic = m.instant_centre(KneeProblem().coupler, "ground")
    px, py, _ = line_icr(m.x["A"], m.y["A"], m.x["B"], m.y["B"], m.x["C"], m.y["C"],
                             m.x["D"], m.y["D"])
    ok = m.radicand["C"] > 0
    assert ok.mean() > 0.9
    z = px + 1j * py
    good = ok & (np.abs(z) < 1e5)
    scale = np.maximum(1.0, np.abs(z[good]))
    assert np.max(np.abs(ic[good] - z[good]) / scale) < 1e-9
    # and the four-bar program's coupler, and the hand-written four-bar's icr()
    four = knee_program(fourbar=True)
    ic4 = four(np.c_[X[:, :4], X[:, 10:13]], q).instant_centre(
        KneeProblem(formulation="fourbar").coupler)
    assert np.max(np.abs(ic4[good] - z[good]) / scale) < 1e-9
    pose = fourbar_pose(*(X[:, i : i + 1] for i in (0, 1, 2, 3, 12)), q, 1, X[:, 10:11],
                        X[:, 11:12])
    assert np.max(np.abs(icr(pose)[0][good] - z[good]) / scale) < 1e-9


def test_icr_at_infinity_is_a_value():
    """Crank parallel to rocker (a parallelogram at θ2 = θ1): the ICR is +inf, no warning."""
    px, py, cross = line_icr(0.0, 0.0, np.array([20.0]), 0.0, np.array([60.0]), 0.0, 40.0, 0.0)
    assert cross[0] == 0.0 and px[0] == np.inf and py[0] == np.inf
    p = KneeProblem(formulation="fourbar")
    x = p.design_vector({"r1": 40.0, "r2": 20.0, "r3": 40.0, "r4": 20.0, "x0": 0.0, "y0": 0.0,
                         "theta1": 0.0, **{f"theta2_{i}": 0.1 * (i - 1) for i in range(1, 7)}})
    assert p.evaluate(x).f[0] == np.inf
    rep = p.report(x)
    assert rep.points[0].generated is None and rep.points[1].generated is not None
    assert rep.metrics["objective"] == math.inf and rep.notes


# -------------------------------------------------------- evaluate and report
@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: ",".join(map(str, s.values())))
def test_evaluate_and_report_agree(settings):
    """Every constraint row of the report is its column of evaluate's g, in order, with
    the declared name, kind, source and unit; the objective metric is f."""
    p = KneeProblem(**settings)
    X = sample_designs(p, 6, seed=5)
    X = np.vstack([X, table4_design(p), np.zeros(p.dim)])
    ev = p.evaluate(X)
    assert ev.g.shape == (X.shape[0], len(p.constraint_set))
    decl = [c for d in p.declared() for c in d.columns()]
    assert tuple(decl) == p.constraints
    for i, x in enumerate(X):
        rep = p.report(x)
        assert [r.name for r in rep.constraints] == list(p.constraint_names)
        for row, col, g in zip(rep.constraints, p.constraints, ev.g[i], strict=True):
            assert (row.kind, row.source, row.unit) == (col.kind, col.equation, col.unit)
            if np.isfinite(g):
                assert row.value == g and row.met == (g <= 0.0)
            else:
                assert row.value is None and not row.met
        assert rep.metrics["objective"] == ev.f[i]
        assert rep.headline == "rms" and rep.metric_units["rms"] == "mm"
        fin = np.isfinite(ev.f[i])
        assert (rep.metrics["rms"] == math.sqrt(ev.f[i] / 6)) if fin else (
            rep.metrics["rms"] == math.inf)
        assert [q.index for q in rep.points] == [1, 2, 3, 4, 5, 6]
        if fin:
            d2 = sum(q.distance**2 for q in rep.points)
            assert d2 == pytest.approx(ev.f[i], rel=1e-12)
        assert p.describe(x) == rep.to_dict()


def test_constraint_units_and_sources_are_declared():
    p = KneeProblem(transmission="both")
    units = {c.name: c.unit for c in p.constraints}
    assert units["grashof_sum"] == "mm" and units["triangle_bce"] == "mm"
    assert units["transmission_opposite_max"] == "rad" and units["assembly_upper[3]"] == "mm^4"
    assert units["flexion_max"] == "rad" and units["inactive_joint[6]"] == ""
    assert units["stroke_within_turn"] == "rad" and units["stroke_assembly_lower"] == "mm^4"
    src = {c.name: c.equation for c in p.constraints}
    assert src["inactive_joint[1]"] == "seed 000 eq. 13 (collinear reading)"
    assert src["inactive_joint[6]"] == "seed 000 eq. 14 (collinear reading)"
    assert all(c.equation and c.description and c.kind for c in p.constraints)


def test_report_layout():
    p = KneeProblem()
    x = table4_design(p)
    rep = p.report(x)
    pose = rep.poses["full extension"]
    assert pose.links["ground"] == ("A", "D") and pose.ground == ("A", "D")
    assert pose.input == x[13] and rep.poses["full flexion"].input == x[18]
    assert set(pose.joints) == set("ABCDEFG")
    segs = {(a, b) for _, a, b in pose.segments()}
    assert len(segs) == 1 + 1 + 3 + 3 + 1 + 1  # ground, crank, two plates, two bars
    assert set(rep.details) >= {"flexion", "stroke", "inactive_joints", "circuits",
                                "assembly_ranges", "assembly_ranges_deg", "settings", "design"}
    assert rep.details["circuits"] == {"sigma": 1, "tau": 1}
    assert KneeProblem(**rep.details["settings"]).settings() == p.settings()
    four = KneeProblem(formulation="fourbar")
    r4 = four.report(table4_design(four))
    assert "flexion" not in r4.details and "inactive_joints" not in r4.details
    assert set(r4.metrics) == set(rep.metrics) - {"flexion_1_deg", "flexion_6_deg"}


def test_cycle_frame_is_the_report_pose():
    for p in (KneeProblem(), KneeProblem(formulation="fourbar")):
        x = table4_design(p)
        frame = p.cycle(x, n_frames=6)["frames"][0]
        pose = p.report(x).poses["full extension"]
        for j, xy in frame["joints"].items():
            assert tuple(xy) == pytest.approx(pose.joints[j], abs=1e-12)
        assert tuple(frame["point"]) == pytest.approx(p.report(x).points[0].generated, rel=1e-12)


def test_pickles_as_its_settings():
    p = KneeProblem(formulation="paper", sigma=-1, stroke_samples=3)
    p.chunk_size = 77
    q = pickle.loads(pickle.dumps(p))
    assert q.settings() == p.settings() and q.chunk_size == 77
    X = sample_designs(p, 10, seed=2)
    assert np.array_equal(q.evaluate(X).g, p.evaluate(X).g, equal_nan=True)


# ------------------------------------------- the published design's crank turn
def test_published_design_cycle():
    """Table 4 over a whole crank turn (1° steps), on the program: on sigma = +1 the
    whole six-bar assembles and θ6 sweeps about 0.6°..66.5°; on sigma = -1 the upper
    loop closes over part of the turn only."""
    grid = TWO_PI * np.arange(360) / 360
    m = knee_program(1, 1)(TABLE4, grid)
    assert m.assembled.all()
    assert assembly_ranges(grid, m.assembled[0]) == [(0.0, pytest.approx(TWO_PI))]
    th6 = np.degrees(np.arctan2(m.y["G"] - m.y["E"], m.x["G"] - m.x["E"]))[0]
    assert th6.min() == pytest.approx(0.625, abs=0.05)
    assert th6.max() == pytest.approx(66.46, abs=0.05)
    other = knee_program(-1, 1)(TABLE4, grid)
    ok = other.assembled[0]
    assert 0.3 < ok.mean() < 0.6
    ranges = assembly_ranges(grid, ok)
    assert len(ranges) == 2
    total = sum(b - a for a, b in ranges)
    assert total == pytest.approx(ok.sum() * math.radians(1), abs=0.05)
    for a, b in ranges:
        inside = ((grid >= a - 1e-12) & (grid <= b + 1e-12)) | (
            (grid + TWO_PI >= a - 1e-12) & (grid + TWO_PI <= b + 1e-12))
        assert ok[inside].all()
    # the problem's report reads the same ranges
    rep = KneeProblem(sigma=-1).report(table4_design(KneeProblem()))
    assert rep.details["assembly_ranges"] == [list(r) for r in ranges]


def test_assembly_ranges_hand_cases():
    t = np.arange(8) * (TWO_PI / 8)
    step = TWO_PI / 8
    assert assembly_ranges(t, np.zeros(8, bool)) == []
    assert assembly_ranges(t, np.ones(8, bool)) == [(0.0, TWO_PI)]
    m = np.array([0, 1, 1, 0, 0, 1, 0, 0], bool)
    assert assembly_ranges(t, m) == [(step, 2 * step), (5 * step, 5 * step)]
    m = np.array([1, 1, 0, 0, 1, 1, 0, 1], bool)  # the last run wraps into the first
    assert assembly_ranges(t, m) == [(4 * step, 5 * step), (7 * step, TWO_PI + step)]
    with pytest.raises(ValueError):
        assembly_ranges(t, m[:5])
