"""The eight-bar biped leg kinematics of seed 002 (full pose and lean path)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fourbar import fourbar_pose
from mechsynth.kinematics.legs import (
    PAPER_SIGNS,
    TRIANGLE_TOL,
    BranchSigns,
    clipped_cosine,
    eightbar_core,
    eightbar_pose,
)
from mechsynth.kinematics.loops import solve_trig
from mechsynth.problems.biped import table6_design

CASES = (2, 3, 4, 5, 6, 7, 8, 9, 10)


def _parts(x):
    x = np.asarray(x, dtype=float)
    return x[..., :14], x[..., 14], x[..., 15], x[..., 17:]


def _core(X, theta2=None, signs=PAPER_SIGNS):
    X = np.atleast_2d(X)
    L, t1, t5, t2 = _parts(X)
    if theta2 is not None:
        t2 = np.broadcast_to(theta2, (X.shape[0], np.shape(theta2)[-1])).copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        return eightbar_core(L, t1, t5, t2, signs)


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
    # The lean path is rotation-equivariant too (its pivot is O = 0).
    X = np.concatenate([L, [t1, t5, 0.0], t2])
    Xr = np.concatenate([L, [t1 + phi, t5 + phi, 0.0], t2 + phi])
    e0 = _core(X).E[0]
    e1 = _core(Xr).E[0]
    assert np.max(np.abs((e1 - rot * e0)[ok])) < 1e-12


# ------------------------------------------------- lean path == full path
def _compare(X, signs=PAPER_SIGNS):
    X = np.atleast_2d(X)
    core = _core(X, signs=signs)
    for i, x in enumerate(X):
        L, t1, t5, t2 = _parts(x)
        pose = eightbar_pose(L, t1, t5, t2, signs)
        # Compare away from the assembly boundary (rounding may flip a zero radicand).
        rads = np.stack(list(pose.radicands.values()))
        clear = np.all(np.abs(rads) > 1e-12, axis=0)
        # The raw half-angle root (eq. 11) is 0/0 where the companion root is θ = π
        # (C = A): there the full pose loses precision (its loop does not close) while
        # the lean path's circle intersection does not; compare only where the full
        # pose is exact, and check the lean four-bar geometry everywhere it assembles.
        with np.errstate(invalid="ignore"):
            closes = np.stack(pose.closure()) < 1e-9  # False for NaN
            real = np.stack([rads[0:2].min(0) > 0, rads[2:4].min(0) > 0, rads[4:6].min(0) > 0])
        exact = ~np.any(real & ~closes, axis=0)
        P2 = L[1] * np.exp(1j * t2)
        four_ok = np.all(rads[:2] > 1e-12, axis=0)
        assert np.all(np.abs(np.abs(core.P4[i] - P2) - L[2])[four_ok] < 1e-9)
        assert np.all(np.abs(np.abs(core.P4[i] - pose.O4) - L[3])[four_ok] < 1e-9)
        clear &= exact
        # A near-flat ternary link makes e^{−j·a} ill-conditioned (δa ~ ε/sin a): widen.
        sines = np.sin(np.concatenate([pose.a1, pose.a5]))
        sin_min = float(np.nanmin(sines)) if np.isfinite(sines).any() else 1.0
        tol = 1e-12 + 1e-15 / max(sin_min, 1e-8)
        for nm in ("P4", "P8", "Q", "P11", "E"):
            a = getattr(core, nm)[i][clear]
            b = getattr(pose, nm)[clear]
            np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b), err_msg=nm)
            fin = np.isfinite(b)
            assert np.all(np.abs(a[fin] - b[fin]) < tol), nm
        for nm in ("theta11", "theta12"):
            a = getattr(core, nm)[i][clear]
            b = getattr(pose, nm)[clear]
            fin = np.isfinite(b)
            np.testing.assert_array_equal(np.isfinite(a), fin, err_msg=nm)
            assert np.all(np.abs(a[fin] - b[fin]) < 1e-9 + 1e3 * tol), nm  # raw, same branch
        np.testing.assert_allclose(core.radicands[i][:4], rads[:4], rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(
            core.radicands[i][4:, clear], rads[4:, clear], rtol=1e-9, atol=1e-15 + tol
        )
        cos_a = np.cos(np.array([[pose.a2, pose.a3, pose.a1], [pose.a6, pose.a5, pose.a4]]))
        np.testing.assert_allclose(core.cos_opp[i], cos_a.reshape(2, 3), atol=1e-12)


def test_lean_path_matches_full_pose_on_published_designs():
    _compare(np.stack([table6_design(c) for c in CASES]))


@settings(max_examples=100, deadline=None)
@given(designs())
def test_lean_path_matches_full_pose_on_random_designs(design):
    L, t1, t5, t2 = design
    _compare(np.concatenate([L, [t1, t5, 0.0], t2]))


@pytest.mark.parametrize(
    "signs",
    [
        BranchSigns(s3=-1, s4=1, s7=-1, s8=1, s11=-1, s12=1),  # all mirrored
        BranchSigns(s7=-1),  # θ7 inconsistent with θ8: E uses θ7's own root
        BranchSigns(s3=-1, s11=-1),
        BranchSigns(s4=1, s3=-1),  # four-bars on different circuits
    ],
)
def test_lean_path_matches_full_pose_for_other_branches(signs):
    rng = np.random.default_rng(7)
    X = np.stack([table6_design(c) for c in CASES])
    X[:, 17:] = rng.uniform(0, 2 * np.pi, X[:, 17:].shape)
    _compare(X, signs)


def test_full_pose_coupler_angle_uses_its_own_sign():
    L, t1, t5, t2 = _parts(table6_design(6))
    pose = eightbar_pose(L, t1, t5, t2, BranchSigns(s7=-1))
    # θ7 with s7 = −1 is not the coupler of the assembled four-bar 2 …
    assert np.max(pose.closure()[1]) > 1e-3
    # … and the foot follows eq. (32) with that θ7.
    E = (L[5] * np.exp(1j * t2) + L[6] * np.exp(1j * pose.theta7)
         + L[13] * np.exp(1j * pose.theta14))
    np.testing.assert_allclose(pose.E, E, atol=1e-14)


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
    assert np.isnan(_core(x).E).all()


def test_zero_and_degenerate_lengths_do_not_raise():
    X = np.zeros((3, 37))
    X[1, :14] = 0.1
    X[2] = table6_design(4)
    X[2, 11] = 0.0  # l12 = 0
    with np.errstate(all="raise"):  # the functions must silence their own warnings
        pose = eightbar_pose(X[0, :14], 0.0, 0.0, X[0, 17:])
    assert not pose.assembled.any()
    core = _core(X)
    assert np.isnan(core.E[0]).all() and np.isnan(core.E[2]).all()
