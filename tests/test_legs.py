"""The eight-bar biped leg of seed 002 on the compiled description (legs.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fourbar import fourbar_pose
from mechsynth.kinematics.legs import (
    LEG_COLUMNS,
    PAPER_SIGNS,
    TRIANGLE_TOL,
    BranchSigns,
    LegProgram,
    clipped_cosine,
    eightbar_pose,
    half_angle_denominators,
    leg_linkage,
    mirror,
    raw_angle,
)
from mechsynth.kinematics.loops import solve_trig
from mechsynth.problems.biped import table6_design

CASES = (2, 3, 4, 5, 6, 7, 8, 9, 10)


def _parts(x):
    x = np.asarray(x, dtype=float)
    return x[..., :14], x[..., 14], x[..., 15], x[..., 17:]


def _leg(X, theta2=None, signs=PAPER_SIGNS):
    X = np.atleast_2d(X)
    t2 = X[:, 17:] if theta2 is None else np.broadcast_to(theta2,
                                                          (X.shape[0], np.shape(theta2)[-1]))
    with np.errstate(invalid="ignore", divide="ignore"):
        return LegProgram(signs)(X[:, :16], t2)


# ---------------------------------------------------------------- branch signs
def test_branch_signs_validation_and_defaults():
    assert PAPER_SIGNS.as_dict() == {"s3": 1, "s4": -1, "s7": 1, "s8": -1, "s11": 1, "s12": -1}
    assert PAPER_SIGNS.consistent == (True, True, True)
    assert BranchSigns(s7=-1).consistent == (True, False, True)
    for bad in (0, 2, 0.5, True, None):
        with pytest.raises(ValueError, match="s4"):
            BranchSigns(s4=bad)


def test_paper_signs_are_fourbar_circuit_plus_one():
    """s3 = +1, s4 = −1 on the raw eqs. (8)/(15) is fourbar_pose's sigma = +1 (checked)."""
    rng = np.random.default_rng(0)
    r1, r2, r3, r4, t1 = 0.15, 0.04, 0.13, 0.11, 5.1
    t2 = rng.uniform(0, 2 * np.pi, 200)
    d = r1 * np.exp(1j * t1) - r2 * np.exp(1j * t2)
    dd = np.abs(d) ** 2
    t4, rad4 = solve_trig(2 * r4 * d.real, 2 * r4 * d.imag, dd + r4**2 - r3**2, -1)
    t3, _ = solve_trig(-2 * r3 * d.real, -2 * r3 * d.imag, dd + r3**2 - r4**2, +1)
    fb = fourbar_pose(r1, r2, r3, r4, t1, t2, sigma=1)
    assert np.all(rad4 > 0)
    # Same assembly (angles equal modulo 2π) …
    np.testing.assert_allclose(np.exp(1j * fb.theta4), np.exp(1j * t4), atol=1e-12)
    np.testing.assert_allclose(np.exp(1j * fb.theta3), np.exp(1j * t3), atol=1e-12)
    np.testing.assert_allclose(fb.C, fb.D + r4 * np.exp(1j * t4), atol=1e-12)
    other = fourbar_pose(r1, r2, r3, r4, t1, t2, sigma=-1)
    assert np.max(np.abs(np.exp(1j * other.theta4) - np.exp(1j * t4))) > 1e-2
    # … and the leg reports the paper's raw values themselves.
    L = np.array([r1, r2, r3, r4, r1, r2, r3, r4, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1])
    pose = eightbar_pose(L, t1, t1, t2)
    np.testing.assert_allclose(pose.theta4, t4, rtol=0, atol=1e-12)  # not mod 2π
    np.testing.assert_allclose(pose.theta3, t3, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.theta8, t4, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.radicand4, rad4, rtol=1e-12, atol=1e-18)


# -------------------------------------------------------------- loop closure
def _random_design(draw, base_case=None):
    if base_case is None:
        L = np.array([draw(st.floats(0.01, 0.2)) for _ in range(14)])
        t15 = np.array([draw(st.floats(0, 2 * np.pi)) for _ in range(2)])
    else:
        x0 = table6_design(base_case)
        L = x0[:14] * np.array([draw(st.floats(0.97, 1.03)) for _ in range(14)])
        t15 = x0[14:16] + np.array([draw(st.floats(-0.05, 0.05)) for _ in range(2)])
    t2 = np.array([draw(st.floats(0, 2 * np.pi)) for _ in range(8)])
    return L, t15[0], t15[1], t2


@st.composite
def designs(draw):
    base = draw(st.sampled_from((None, None, *CASES)))
    return _random_design(draw, base)


@settings(max_examples=150, deadline=None)
@given(designs())
def test_all_three_loops_close(design):
    L, t1, t5, t2 = design
    pose = eightbar_pose(L, t1, t5, t2)
    ok = pose.assembled
    r1, r2, r3 = pose.closure()
    if ok.any():
        assert np.max(r1[ok]) < 1e-9
        assert np.max(r2[ok]) < 1e-9
        assert np.max(r3[ok]) < 1e-9
        # The joints respect every link length.
        for a, b, li in (
            ("O", "O4", 0), ("P2", "P4", 2), ("O4", "P4", 3), ("O", "O8", 4), ("P6", "P8", 6),
            ("O8", "P8", 7), ("O4", "Q", 8), ("P4", "Q", 9), ("Q", "P11", 10),
            ("P8", "P11", 11), ("P11", "E", 12), ("P8", "E", 13),
        ):
            dist = np.abs(getattr(pose, a) - getattr(pose, b))[ok]
            assert np.max(np.abs(dist - L[li])) < 1e-9, (a, b)
    # Not assembled: NaN foot, no exception.
    assert np.all(np.isnan(pose.E[~ok]) | ~np.isfinite(pose.E[~ok]))


def test_published_designs_assemble_everywhere():
    for case in CASES:
        L, t1, t5, t2 = _parts(table6_design(case))
        pose = eightbar_pose(L, t1, t5, t2)
        assert pose.assembled.all(), case
        assert max(float(np.max(r)) for r in pose.closure()) < 1e-9


# ------------------------------------------------------------- rigid motion
@settings(max_examples=100, deadline=None)
@given(
    st.sampled_from(CASES),
    st.floats(-np.pi, np.pi),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
)
def test_foot_moves_rigidly_with_the_frame(case, phi, tx, ty):
    L, t1, t5, _ = _parts(table6_design(case))
    t2 = np.linspace(0, 2 * np.pi, 37)
    base = eightbar_pose(L, t1, t5, t2)
    t = complex(tx, ty)
    moved = eightbar_pose(L, t1 + phi, t5 + phi, t2 + phi, origin=t)
    rot = np.exp(1j * phi)
    ok = base.assembled
    np.testing.assert_array_equal(ok, moved.assembled)
    for nm in ("O4", "O8", "P4", "P8", "Q", "P11", "E"):
        a = getattr(moved, nm)[ok]
        b = t + rot * getattr(base, nm)[ok]
        assert np.max(np.abs(a - b)) < 1e-12, nm
    # Relative angles are frame-invariant (raw values may differ by 2π).
    d = np.exp(1j * (moved.mu5 - base.mu5))[ok]
    assert np.max(np.abs(d - 1)) < 1e-9
    # The leg's own motion is rotation-equivariant too (its pivot is O = 0).
    X = np.concatenate([L, [t1, t5, 0.0], t2])
    Xr = np.concatenate([L, [t1 + phi, t5 + phi, 0.0], t2 + phi])
    e0 = _leg(X).point("E")[0]
    e1 = _leg(Xr).point("E")[0]
    assert np.max(np.abs((e1 - rot * e0)[ok])) < 1e-12


# ------------------------------------------------------- the leg program
def test_the_leg_is_the_library_description_with_the_paper_circuits():
    leg = LegProgram()
    assert leg.columns == LEG_COLUMNS == leg.program.columns
    lk = leg_linkage(PAPER_SIGNS)
    assert [lk.variable(k).value for k in ("sigma4", "sigma8", "sigma12")] == [1, 1, 1]
    mirrored = leg_linkage(BranchSigns(s3=-1, s4=1, s7=-1, s8=1, s11=-1, s12=1))
    assert [mirrored.variable(k).value for k in ("sigma4", "sigma8", "sigma12")] == [-1] * 3
    assert leg_linkage(PAPER_SIGNS) is leg_linkage(BranchSigns())  # cached
    # the default signs give the library program's own joints, bit for bit
    from mechsynth.kinematics.library import load_linkage

    x = table6_design(4)
    lib = load_linkage("eightbar_leg").compile()(x[:16], x[17:])
    m = leg(x[:16], x[17:])
    for k in lib.x:
        assert np.array_equal(lib.x[k], m.x[k], equal_nan=True), k


def test_bound_designs_give_the_same_motion():
    rng = np.random.default_rng(3)
    X = np.stack([table6_design(c) for c in CASES])
    X[:, :14] *= rng.uniform(0.98, 1.02, (len(CASES), 14))
    leg = LegProgram()
    bound = leg.bind(X[:, :16])
    for T in (X[:, 17:], rng.uniform(0, 2 * np.pi, (len(CASES), 7)), np.linspace(0, 6, 5)):
        a, b = bound(T), leg(X[:, :16], T)
        for k in ("P4", "P8", "Q", "P11", "E"):
            assert np.array_equal(a.x[k], b.x[k], equal_nan=True), k
        assert np.array_equal(a.mu5_offset(), b.mu5_offset(), equal_nan=True)


def test_raw_angle_is_the_printed_half_angle_root():
    """2·atan2(−B + s·√(A² + B² − C²), C − A) (eqs. 11, 16, 25, 29) from a direction and
    the sign of C − A: the same raw value in (−2π, 2π], not only modulo 2π."""
    rng = np.random.default_rng(11)
    A, B, C = rng.normal(size=(3, 4000))
    for s in (1, -1):
        t, rad = solve_trig(A, B, C, s)
        ok = rad > 1e-6
        got = raw_angle(np.cos(t), np.sin(t), C - A)
        np.testing.assert_allclose(got[ok], t[ok], rtol=0, atol=1e-12)
        assert np.all((got[ok] > -2 * np.pi) & (got[ok] <= 2 * np.pi))
        assert (np.abs(t[ok]) > np.pi).any() and (np.abs(t[ok]) < np.pi).any()
    assert np.isnan(raw_angle(np.nan, 1.0, -1.0))


def test_half_angle_denominators_are_the_papers_coefficients():
    rng = np.random.default_rng(2)
    dx, dy = rng.normal(size=(2, 50))
    c, r = 0.13, 0.11
    dd = dx * dx + dy * dy
    xr, xc = half_angle_denominators((dx, dy), c, r)
    np.testing.assert_allclose(xr, (dd + r * r - c * c) - 2 * r * dx, atol=1e-15)  # eq. 8
    np.testing.assert_allclose(xc, (dd + c * c - r * r) + 2 * c * dx, atol=1e-15)  # eq. 15


def test_mirror_is_the_other_circle_intersection():
    from mechsynth.kinematics.loops import circle_intersection

    rng = np.random.default_rng(5)
    p = rng.normal(size=20) + 1j * rng.normal(size=20)
    q = p + rng.uniform(0.5, 1.0, 20) * np.exp(1j * rng.uniform(0, 6.3, 20))
    up, _ = circle_intersection(p, 0.6, q, 0.5, side=1)
    down, _ = circle_intersection(p, 0.6, q, 0.5, side=-1)
    ok = np.isfinite(up)
    mx, my = mirror((up.real, up.imag), (p.real, p.imag), (q.real, q.imag))
    np.testing.assert_allclose((mx + 1j * my)[ok], down[ok], atol=1e-12)


def test_mu5_of_the_hot_path_equals_the_raw_angles():
    X = np.stack([table6_design(c) for c in CASES])
    rng = np.random.default_rng(1)
    X[:, 17:] = rng.uniform(0, 2 * np.pi, X[:, 17:].shape)
    for signs in (PAPER_SIGNS, BranchSigns(s11=-1)):
        m = _leg(X, signs=signs)
        with np.errstate(invalid="ignore"):
            t12, t11 = m.theta12_theta11()
            d = m.mu5_offset()
            cols = [19, 0, 3]
            assert np.array_equal(d, t12 - t11, equal_nan=True)
            assert np.array_equal(m.mu5_offset(cols), (t12 - t11)[:, cols], equal_nan=True)


# ---------------------------------------------------------------- triangles
def test_triangle_rounding_allowance():
    c = np.array([1.0 + 0.5 * TRIANGLE_TOL, -1.0 - 0.5 * TRIANGLE_TOL, 1.0 + 1e-9, np.nan, 0.3])
    out = clipped_cosine(c)
    assert out[0] == 1.0 and out[1] == -1.0
    assert np.isnan(out[2]) and np.isnan(out[3]) and out[4] == 0.3
    # Table 6 case 9 has l4 + l10 = l9 to the printed digits: a flat but existing triangle.
    L, t1, t5, t2 = _parts(table6_design(9))
    assert L[3] + L[9] == pytest.approx(L[8], abs=1e-15)
    pose = eightbar_pose(L, t1, t5, t2)
    assert np.isfinite(pose.angle_sum_A).all()
    assert abs(pose.angle_sum_A.item() - np.pi) < 1e-12
    assert pose.assembled.all()


def test_impossible_triangle_is_not_assembled():
    x = table6_design(6)
    x[9] = x[3] + x[8] + 0.01  # l10 > l4 + l9
    L, t1, t5, t2 = _parts(x)
    pose = eightbar_pose(L, t1, t5, t2)
    assert pose.triangle_margin_A.item() > 0
    assert np.isnan(pose.a1).all() and not pose.assembled.any()
    assert np.isnan(pose.E).all()
    assert np.isnan(_leg(x).x["E"]).all()


def test_zero_and_degenerate_lengths_do_not_raise():
    X = np.zeros((3, 37))
    X[1, :14] = 0.1
    X[2] = table6_design(4)
    X[2, 11] = 0.0  # l12 = 0
    with np.errstate(all="raise"):  # the functions must silence their own warnings
        pose = eightbar_pose(X[0, :14], 0.0, 0.0, X[0, 17:])
    assert not pose.assembled.any()
    m = _leg(X)
    assert np.isnan(m.x["E"][0]).all() and np.isnan(m.x["E"][2]).all()
