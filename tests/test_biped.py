"""The seed-002 biped problem: variables, trajectory, objective, constraints, Table 6."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from mechsynth.evaluation import Evaluation
from mechsynth.kinematics.legs import BranchSigns
from mechsynth.problems import get_problem
from mechsynth.problems.biped import (
    BipedProblem,
    desired_trajectory,
    table6_design,
    verify_published,
)
from mechsynth.problems.biped_data import TABLE4_J_BEST, TABLE5, TABLE6
from mechsynth.problems.report import DesignReport
from test_biped_paper import paper_pose

REPRODUCING = (2, 4, 5, 6, 7, 8, 9, 10)


@pytest.fixture(scope="module")
def problem() -> BipedProblem:
    return BipedProblem()


@pytest.fixture(scope="module")
def report() -> dict:
    return verify_published()


# ------------------------------------------------------------------ variables
def test_variables_and_bounds(problem):
    assert problem.name == "biped" and problem.length_unit == "m"
    assert problem.dim == 37
    assert problem.variables[:14] == tuple(f"l{i}" for i in range(1, 15))
    assert problem.variables[14:17] == ("theta1", "theta5", "x_ini")
    assert problem.variables[17:] == tuple(f"theta2_{k}" for k in range(1, 21))
    np.testing.assert_array_equal(problem.lower[:14], 0.0)
    np.testing.assert_array_equal(problem.upper[:14], 0.2)
    np.testing.assert_allclose(problem.upper[[14, 15]], 2 * np.pi)
    assert (problem.lower[16], problem.upper[16]) == (-0.5, 0.5)
    np.testing.assert_allclose(problem.upper[17:], 2 * np.pi)
    np.testing.assert_array_equal(problem.lower[17:], 0.0)
    assert np.all(BipedProblem(length_max=0.5).upper[:14] == 0.5)
    assert isinstance(get_problem("biped"), BipedProblem)


# ----------------------------------------------------------------- trajectory
def test_trajectory_matches_the_spec_formula():
    x_ini, pm, h, y0 = 0.013, 0.08, 0.04, -0.3
    T = desired_trajectory(x_ini)
    assert T.shape == (20,)
    for k in range(1, 13):  # stance, spacing p_m/12
        assert T[k - 1] == pytest.approx(complex(x_ini + k * pm / 12, y0), abs=1e-15)
    for k in range(13, 20):  # swing, φ = π(k − 12)/8
        phi = math.pi * (k - 12) / 8
        ref = complex(x_ini + pm / 2 + pm / 2 * math.cos(phi), y0 + h * math.sin(phi))
        assert T[k - 1] == pytest.approx(ref, abs=1e-15)
    assert T[19] == pytest.approx(complex(x_ini, y0), abs=1e-15)
    # Apex of the swing at k = 16, stance end at k = 12 (x_ini + p_m).
    assert T[15].imag == pytest.approx(y0 + h)
    assert T[11].real == pytest.approx(x_ini + pm)
    # Vectorised over x_ini; other settings follow the same rule.
    np.testing.assert_allclose(desired_trajectory(np.array([0.0, 0.1]))[1] - 0.1,
                               desired_trajectory(0.0), atol=1e-15)
    T2 = desired_trajectory(0.0, step_length=0.1, swing_height=0.02, n_stance=5, n_swing=3,
                            y_ini=-0.2)
    np.testing.assert_allclose(T2[:4].real, [0.025, 0.05, 0.075, 0.1])
    np.testing.assert_allclose(T2[4:7].imag, -0.2 + 0.02 * np.sin(np.pi * np.arange(1, 4) / 4))
    assert T2[7] == pytest.approx(-0.2j)


# --------------------------------------------------------- Table 6 / Tables 4-5
@pytest.mark.parametrize("case", REPRODUCING)
def test_table6_reproduces_published_J(problem, report, case):
    x = table6_design(case)
    run = TABLE6[case]["run"]
    J_pub = TABLE5[case][run][0]
    assert TABLE4_J_BEST[case][run - 1] == J_pub  # Tables 4 and 5 agree
    J = float(problem.evaluate(x).f[0])
    assert abs(J - J_pub) / J_pub <= 0.02
    entry = next(e for e in report["cases"] if e["case"] == case and not e["known_misprint"])
    assert entry["reproduced"] is True
    assert entry["recomputed"]["J"] == pytest.approx(J, rel=1e-12)
    # d̄ and σ_d follow (within a few %; Table 5 rounds to 5 digits).
    assert entry["rel_error"]["d_mean"] == pytest.approx(0.0, abs=0.03)
    assert entry["rel_error"]["d_std"] == pytest.approx(0.0, abs=0.06)
    # The published designs are real (not imaginary); rounding may break active constraints
    # by at most ~1.5e-3 rad (spec).
    assert entry["status"] in ("feasible", "infeasible")
    for v in entry["violated"]:
        assert v["kind"] == "infeasible" and v["unit"] == "rad" and 0 < v["value"] <= 1.5e-3
    assert entry["within_bounds"] is True


def test_case3_does_not_reproduce_and_is_explained(report):
    e = next(e for e in report["cases"] if e["case"] == 3)
    assert e["reproduced"] is False
    assert e["rel_error"]["J"] > 1.0  # ~8.8e-4 vs 2.0365e-4
    assert any("crank-angle" in n for n in e["notes"])
    # Table 5's own d̄, σ_d for case 3 are inconsistent with its J.
    assert e["table5_implied_J"] == pytest.approx(2.571e-4, rel=2e-3)


def test_case7_as_printed_is_a_flagged_misprint(report):
    printed = [e for e in report["cases"] if e["known_misprint"]]
    assert len(printed) == 1 and printed[0]["case"] == 7
    e = printed[0]
    assert e["reproduced"] is False and e["status"] == "imaginary"
    assert e["recomputed"]["J"] is None and e["recomputed"]["n_unassembled"] == 7
    x = table6_design(7, l8_as_printed=True)
    assert x[7] == 0.1697 and table6_design(7)[7] == 0.1997
    assert report["summary"]["all_expected_reproduced"] is True
    json.dumps(report, allow_nan=False)


def test_published_J_identity_and_recomputed_identity(problem):
    # Tables 4/5 obey J = 20·d̄² + 19·σ_d² (reproducing cases), and so do our metrics exactly.
    for case in REPRODUCING:
        J, d, s = TABLE5[case][TABLE6[case]["run"]]
        assert 20 * d * d + 19 * s * s == pytest.approx(J, rel=0.01)
    rng = np.random.default_rng(1)
    X = np.stack([table6_design(c) for c in (2, 3, 4, 5, 6, 7, 8, 9, 10)])
    X = X + rng.normal(0, 1e-3, X.shape)
    met = problem.metrics(X)
    ok = np.isfinite(met["J"])
    assert ok.sum() >= 5
    np.testing.assert_allclose(
        met["J"][ok], 20 * met["d_mean"][ok] ** 2 + 19 * met["d_std"][ok] ** 2, rtol=1e-10
    )
    np.testing.assert_allclose(met["J"][ok], problem.evaluate(X).f[ok], rtol=1e-12)


# ---------------------------------------------------------------- constraints
def test_constraint_catalogue(problem):
    names = problem.constraint_names
    assert len(names) == len(set(names)) == 6 + 4 + 6 + 120 + 26 + 60
    kinds = {c.name: c.kind for c in problem.constraints}
    for c in problem.constraints:
        assert c.equation and c.description
        imag = c.name.startswith(("triangle_", "angle_sum_", "radicand_"))
        assert (c.kind == "imaginary") == imag, c.name
    assert kinds["grashof_g1"] == "infeasible" and kinds["mu5_min[20]"] == "infeasible"
    eq = {c.name: c.equation for c in problem.constraints}
    assert "36" in eq["grashof_g1"] and "38" in eq["grashof_g3"]
    assert eq["grashof_g2"] == "reconstructed (spec)" and eq["P4y_min[3]"] == "reconstructed (spec)"
    assert "54" in eq["mu5_max[1]"] and eq["mu5_min[1]"] == "reconstructed (spec)"
    assert "56" in eq["P11y_min[1]"] and "59" in eq["radicand_theta4[20]"]
    # Stance set of the five-bar constraint: k = 20, 1 … 12 (not 13).
    mu5 = [n for n in names if n.startswith("mu5_max")]
    assert mu5 == ["mu5_max[20]"] + [f"mu5_max[{k}]" for k in range(1, 13)]
    np.testing.assert_array_equal(problem.imaginary_mask,
                                  [c.kind == "imaginary" for c in problem.constraints])


def _reference_g(problem: BipedProblem, x: np.ndarray) -> np.ndarray:
    """The constraint vector recomputed independently: from the paper's equations
    written out literally (``tests/test_biped_paper.py``), not from the program."""
    L = x[:14]
    l1, l2, l3, l4, l5, l6, l7, l8 = L[:8]
    pose = paper_pose(L, x[14], x[15], x[17:], problem.branch_signs)
    g = []
    g += [l2 + l1 - l3 - l4, l2 + l4 - l1 - l3, l2 + l3 - l1 - l4,
          l6 + l5 - l7 - l8, l6 + l8 - l5 - l7, l6 + l7 - l5 - l8]

    def mu(r1, r2, r3, r4, sgn):
        c = (r3**2 + r4**2 - (r1 + sgn * r2) ** 2) / (2 * r3 * r4)
        return math.acos(min(1.0, max(-1.0, c)))

    g += [math.pi / 4 - mu(l1, l2, l3, l4, -1), mu(l1, l2, l3, l4, 1) - 3 * math.pi / 4,
          math.pi / 4 - mu(l5, l6, l7, l8, -1), mu(l5, l6, l7, l8, 1) - 3 * math.pi / 4]
    per = 1e-12
    for sides in ((L[3], L[8], L[9]), (L[11], L[12], L[13])):
        g.append(max(sides) - (sum(sides) - max(sides)) - per * sum(sides))
    def angle(a, b, c):
        cos = (a * a + b * b - c * c) / (2 * a * b)
        return math.acos(min(1.0, max(-1.0, cos))) if abs(cos) <= 1 + 1e-12 else math.nan

    sA = angle(L[3], L[8], L[9]) + angle(L[9], L[8], L[3]) + angle(L[9], L[3], L[8]) - math.pi
    sB = (angle(L[11], L[12], L[13]) + angle(L[11], L[13], L[12])
          + angle(L[13], L[12], L[11]) - math.pi)
    g += [-sA - 1e-10, -sB - 1e-10, sA - 1e-10, sB - 1e-10]
    for k in ("theta3", "theta4", "theta7", "theta8", "theta11", "theta12"):
        g += list(-pose["rad_" + k])
    st = [19, *range(12)]
    mu5 = pose["mu5"][st]
    g += list(mu5 - 3 * math.pi / 4) + list(math.pi / 4 - mu5)
    for P in (pose["P4"], pose["P8"], pose["P11"]):
        g += list(-0.25 - P.imag)
    return np.array(g)


def test_constraint_values_match_an_independent_computation(problem):
    rng = np.random.default_rng(5)
    X = np.stack([table6_design(c) for c in (2, 3, 4, 5, 6, 7, 8, 9, 10)] * 3)
    X[9:] += rng.normal(0, 2e-3, X[9:].shape)
    X[18:, 17:] = rng.uniform(0, 2 * np.pi, (9, 20))
    ev = problem.evaluate(X)
    for i, x in enumerate(X):
        ref = _reference_g(problem, x)
        got = ev.g[i]
        np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
        fin = np.isfinite(ref)
        scale = np.where(np.abs(ref[fin]) > 1, np.abs(ref[fin]), 1.0)
        assert np.max(np.abs(got[fin] - ref[fin]) / scale) < 1e-9


def test_blocks_and_chunks_give_the_same_result():
    p = BipedProblem()
    rng = np.random.default_rng(2)
    X = p.lower + rng.random((300, p.dim)) * (p.upper - p.lower)
    X[:150] = table6_design(5) + rng.normal(0, 1e-3, (150, p.dim))
    whole = p.evaluate(X)
    p.block_size = 7
    small = p.evaluate(X)
    rows = Evaluation.concat([p.evaluate(x) for x in X[:40]])
    # Equal up to the last bit or so (SIMD tan/atan2 may round a vector tail differently).
    for a, b in ((whole, small), (whole.take(np.arange(40)), rows)):
        np.testing.assert_allclose(a.f, b.f, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(np.isnan(a.g), np.isnan(b.g))
        np.testing.assert_allclose(a.g, b.g, rtol=1e-9, atol=1e-15)


# ---------------------------------------------------------------- bad designs
def test_bad_designs_are_flagged_not_raised(problem):
    X = np.zeros((4, 37))  # all zero
    X[1] = table6_design(6)
    X[1, 10] = 0.001  # l11 far too short: the five-bar cannot close
    X[2] = table6_design(6)
    X[2, 9] = 0.5  # l10 > l4 + l9: no ternary link A
    X[3] = problem.upper  # everything at the upper bound
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ev = problem.evaluate(X)
    assert ev.f.shape == (4,) and ev.g.shape == (4, len(problem.constraints))
    assert np.all(ev.f[:3] == np.inf)
    assert ev.is_imaginary[:3].all()
    assert not ev.feasible[:3].any()
    # A non-finite objective never beats a finite one.
    good = problem.evaluate(table6_design(6))
    assert np.all(good.f[0] < ev.f[:3])
    d = problem.describe(X[1])
    json.dumps(d, allow_nan=False)
    assert d["status"] == "imaginary" and d["metrics"]["J"] is None


def test_wrong_dimension_raises_design_error(problem):
    from mechsynth.problems import DesignError

    with pytest.raises(DesignError):
        problem.evaluate(np.zeros(36))


# ------------------------------------------------------------------- settings
@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"length_max": 0.0}, "length_max"),
        ({"length_max": float("nan")}, "length_max"),
        ({"step_length": -0.1}, "step_length"),
        ({"swing_height": -0.01}, "swing_height"),
        ({"swing_height": "high"}, "swing_height"),
        ({"n_stance": 1}, "n_stance"),
        ({"n_stance": 12.5}, "n_stance"),
        ({"n_swing": 0}, "n_swing"),
        ({"y_ini": float("inf")}, "y_ini"),
        ({"branch_signs": {"s4": 0}}, "branch_signs"),
        ({"branch_signs": {"s5": 1}}, "branch_signs"),
        ({"branch_signs": [1, -1]}, "branch_signs"),
        ({"tol_h": -1.0}, "tol_h"),
        ({"morphology_floor": None}, "morphology_floor"),
    ],
)
def test_settings_validation(kw, name):
    with pytest.raises(ValueError, match=name):
        BipedProblem(**kw)


def test_settings_round_trip_and_other_trajectories():
    p = BipedProblem(length_max=0.5, n_stance=9, n_swing=5, branch_signs={"s7": -1})
    s = p.settings()
    json.dumps(s)
    assert s["branch_signs"]["s7"] == -1 and s["n_stance"] == 9
    assert p.dim == 17 + 14
    q = BipedProblem(**s)
    assert q.settings() == s
    assert q.branch_signs == BranchSigns(s7=-1)
    assert next(c.name for c in q.constraints if c.name.startswith("mu5_max")) == "mu5_max[14]"
    with pytest.raises(ValueError, match="n_stance"):
        verify_published(q)


# ------------------------------------------------------------------- report
def test_report_is_typed_json_and_complete(problem):
    x = table6_design(6)
    rep = problem.report(x)
    assert isinstance(rep, DesignReport)
    assert rep.headline == "J" and rep.headline_unit == "m^2"
    assert rep.metrics["J"] == pytest.approx(float(problem.evaluate(x).f[0]), rel=1e-14)
    assert set(rep.metrics) >= {"J", "d_mean", "d_std", "d_max"}
    assert rep.metric_units["d_mean"] == "m"
    assert [p.index for p in rep.points] == list(range(1, 21))
    assert list(rep.curves) == ["foot_path"] and len(rep.curves["foot_path"]) == 361
    assert set(rep.poses) == {"stance", "swing"}
    for pose in rep.poses.values():
        assert set(pose.joints) == {"O", "O4", "O8", "P2", "P6", "P4", "P8", "Q", "P11", "E"}
        assert pose.links["ground"] == ("O", "O4", "O8") and pose.ground == ("O", "O4", "O8")
        assert pose.links["ternaryA"] == ("O4", "P4", "Q")
        assert pose.links["ternaryB"] == ("P8", "P11", "E")
        assert len(pose.links) == 8 and pose.tracked == ("E",)
        # 4 bars (couplers, rocker 2, link 11) and 4 three-joint links drawn as rings
        assert len(pose.segments()) == 4 + 4 * 3
    d = problem.describe(x)  # the base class's: report(x).to_dict()
    json.dumps(d, allow_nan=False)
    assert d["within_bounds"] is True and d["out_of_bounds"] == []
    assert len(d["constraints"]) == len(problem.constraints)
    assert DesignReport.from_dict(d).metrics == rep.metrics
    # Foot on the generated points equals the pose's foot, paired by index.
    pose = problem.pose(x)
    np.testing.assert_allclose(np.array(d["points"]["generated"]),
                               np.c_[pose.E.real, pose.E.imag], atol=1e-15)
    assert [p["k"] for p in d["foot_positions"]] == list(range(1, 21))
    # Out of the paper's bounds: flagged, still evaluated.
    y = x.copy()
    y[0] = 0.25
    d2 = problem.describe(y)
    assert d2["within_bounds"] is False and d2["out_of_bounds"] == ["l1"]
    assert any("l1" in n for n in d2["notes"])


@pytest.mark.parametrize("cranks", ["variables", "solved"])
def test_evaluate_and_report_agree(cranks):
    """Every constraint value in the report is the g column of evaluate, by name."""
    p = BipedProblem(cranks=cranks)
    rng = np.random.default_rng(4)
    designs = [table6_design(c)[: p.dim] for c in (2, 7, 9)]
    designs.append(table6_design(7, l8_as_printed=True)[: p.dim])  # imaginary
    designs.append(table6_design(5)[: p.dim] + rng.normal(0, 2e-3, p.dim))
    for x in designs:
        ev = p.evaluate(x)
        rep = p.report(x)
        assert [c.name for c in rep.constraints] == list(p.constraint_names)
        for c, col, g in zip(rep.constraints, p.constraints, ev.g[0], strict=True):
            assert (c.kind, c.source, c.unit, c.description) == (
                col.kind, col.equation, col.unit, col.description)
            if np.isfinite(g):
                assert c.value == float(g) and c.met == (g <= 0.0)
            else:
                assert c.value is None and c.met is False
        assert rep.details["n_violated"] == int(ev.n_violated[0])
        assert rep.details["status"] == ("imaginary" if ev.is_imaginary[0] else
                                         "feasible" if ev.feasible[0] else "infeasible")
        f = float(ev.f[0])
        assert rep.metrics["J"] == (pytest.approx(f, rel=1e-12) if np.isfinite(f) else None)


def test_report_pairs_points_by_index_when_a_position_does_not_assemble(problem):
    x = table6_design(7, l8_as_printed=True)  # the five-bar fails at 7 of 20 positions
    rep = problem.report(x)
    gen = rep.generated
    assert len(gen) == 20 and sum(g is None for g in gen) == 7
    E = problem.pose(x).E
    for k, g in enumerate(gen):
        if g is None:
            assert not np.isfinite(E[k])
        else:
            assert g == pytest.approx((E[k].real, E[k].imag), abs=1e-15)
            assert rep.points[k].distance == pytest.approx(abs(E[k] - problem.targets(x[16])[k]))


def test_constraints_are_declared_once():
    p = BipedProblem()
    cs = p.constraint_set
    assert p.constraints == cs.columns
    assert len(cs.declared) == 27  # 16 single columns, 11 families
    for d in cs.declared:
        assert d.source and d.unit and d.description and callable(d.compute)
    assert {c.unit for c in p.constraints} == {"m", "rad", "m^4"}
    kinds = {c.name: c.unit for c in p.constraints}
    assert kinds["radicand_theta4[3]"] == "m^4" and kinds["mu5_max[20]"] == "rad"


def test_describe_splits_the_foot_path_at_gaps(problem):
    # (case, variable index, factor): a shorter l11 or l7 makes the leg assemble over part
    # of the crank turn only; for case 2 the assembled arc runs through 0° = 360°.
    for case, idx, factor, wraps in ((6, 10, 0.7, False), (2, 6, 0.8, True)):
        x = table6_design(case)
        x[idx] *= factor
        d = problem.describe(x)
        json.dumps(d, allow_nan=False)
        full = problem.pose(x, np.deg2rad(np.arange(361.0))).E
        ok = np.isfinite(full)
        assert 20 < ok.sum() < 340
        assert bool(ok[0] and ok[-1]) is wraps
        curves = d["curves"]
        assert list(curves) == ["foot_path"]  # one arc, joined across 360° when it wraps
        pts = np.array(curves["foot_path"])
        assert np.all(np.isfinite(pts))
        assert len(pts) == ok.sum() - (1 if wraps else 0)
        z = pts[:, 0] + 1j * pts[:, 1]
        assert np.max(np.abs(np.diff(z))) < 0.02  # 1° apart: no jump across the gap
    # The run finder behind it: isolated samples are dropped, runs are half-open.
    from mechsynth.problems.biped import _finite_runs

    z = np.array([1, np.nan, 2, 3, np.nan, 4, np.nan, np.nan, 5, 6, 7], dtype=complex)
    assert _finite_runs(z) == [(2, 4), (8, 11)]
