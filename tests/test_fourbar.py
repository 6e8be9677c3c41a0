"""Property tests of kinematics.fourbar and kinematics.loops (the lead's four-bar solver)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fourbar import (
    GrashofType,
    fourbar_pose,
    grashof_type,
    icr,
    transmission_angle,
    transmission_angle_extremes,
)
from mechsynth.kinematics.loops import circle_intersection, line_intersection, wrap_angle

SETTINGS = settings(max_examples=150, deadline=None)

length = st.floats(1.0, 100.0)
angle = st.floats(-math.pi, math.pi)
coord = st.floats(-100.0, 100.0)
circuit = st.sampled_from([1, -1])


@st.composite
def assembled_fourbar(draw):
    """A four-bar at one crank angle where the loop closes with some margin."""
    r1, r2, r3, r4 = (draw(length) for _ in range(4))
    th1, th2 = draw(angle), draw(angle)
    x0, y0 = draw(coord), draw(coord)
    sigma = draw(circuit)
    pose = fourbar_pose(r1, r2, r3, r4, th1, th2, sigma, x0, y0)
    scale = max(r1, r2, r3, r4)
    # 16·area² of triangle BCD well above zero: away from the dead points
    assume(pose.radicand > (0.05 * scale**2) ** 2)
    return dict(r1=r1, r2=r2, r3=r3, r4=r4, th1=th1, th2=th2, x0=x0, y0=y0, sigma=sigma), pose


@SETTINGS
@given(assembled_fourbar())
def test_loop_closes(case):
    p, pose = case
    scale = max(p["r1"], p["r2"], p["r3"], p["r4"], abs(p["x0"]), abs(p["y0"]))
    left = pose.B + p["r3"] * np.exp(1j * pose.theta3)
    right = pose.D + p["r4"] * np.exp(1j * pose.theta4)
    assert abs(left - right) < 1e-9 * scale
    assert abs(pose.C - left) < 1e-9 * scale
    assert abs(abs(pose.C - pose.B) - p["r3"]) < 1e-9 * scale
    assert abs(abs(pose.C - pose.D) - p["r4"]) < 1e-9 * scale
    assert abs(pose.B - pose.A - p["r2"] * np.exp(1j * p["th2"])) < 1e-12 * scale
    assert abs(pose.D - pose.A - p["r1"] * np.exp(1j * p["th1"])) < 1e-12 * scale
    assert pose.assembled
    # eqs. 7 and 8 are the same radicand (Heron: 16 x squared area of BCD)
    assert abs(pose.radicand - pose.radicand3) <= 1e-9 * scale**4


@SETTINGS
@given(assembled_fourbar())
def test_circuit_matches_circle_intersection(case):
    p, pose = case
    scale = max(p["r1"], p["r2"], p["r3"], p["r4"])
    c, rad = circle_intersection(pose.B, p["r3"], pose.D, p["r4"], side=p["sigma"])
    assert abs(c - pose.C) < 1e-8 * scale
    assert abs(rad - pose.radicand) <= 1e-9 * scale**4
    # sigma = +1 puts C to the left of B -> D
    cross = ((pose.D - pose.B).conjugate() * (pose.C - pose.B)).imag
    assert np.sign(cross) == p["sigma"]
    other = fourbar_pose(
        p["r1"], p["r2"], p["r3"], p["r4"], p["th1"], p["th2"], -p["sigma"], p["x0"], p["y0"]
    )
    c2, _ = circle_intersection(pose.B, p["r3"], pose.D, p["r4"], side=-p["sigma"])
    assert abs(c2 - other.C) < 1e-8 * scale


@SETTINGS
@given(assembled_fourbar())
def test_icr_is_velocity_pole(case):
    p, pose = case
    P, cross = icr(pose)
    scale = max(p["r1"], p["r2"], p["r3"], p["r4"])
    # away from parallel crank and rocker (ICR at infinity)
    assume(abs(cross) > 0.05 * p["r2"] * p["r4"])
    h = 1e-6
    a = fourbar_pose(
        p["r1"], p["r2"], p["r3"], p["r4"], p["th1"], p["th2"] + h, p["sigma"], p["x0"], p["y0"]
    )
    b = fourbar_pose(
        p["r1"], p["r2"], p["r3"], p["r4"], p["th1"], p["th2"] - h, p["sigma"], p["x0"], p["y0"]
    )
    vB = (a.B - b.B) / (2 * h)
    vC = (a.C - b.C) / (2 * h)
    # angular velocity of the coupler from its two points
    omega = ((vC - vB) * np.conj(pose.C - pose.B)).imag / abs(pose.C - pose.B) ** 2
    assume(abs(omega) > 1e-3)
    pole_b = pose.B + 1j * vB / omega  # v_X = j·omega·(X − P)
    pole_c = pose.C + 1j * vC / omega
    tol = 1e-5 * (scale + abs(P))
    assert abs(pole_b - P) < tol
    assert abs(pole_c - P) < tol


@SETTINGS
@given(assembled_fourbar(), angle, coord, coord)
def test_rigid_motion_of_ground_frame(case, phi, tx, ty):
    p, pose = case
    rot = np.exp(1j * phi)
    t = tx + 1j * ty
    A2 = rot * (p["x0"] + 1j * p["y0"]) + t
    moved = fourbar_pose(
        p["r1"], p["r2"], p["r3"], p["r4"], p["th1"] + phi, p["th2"] + phi, p["sigma"],
        A2.real, A2.imag,
    )  # fmt: skip
    scale = max(p["r1"], p["r2"], p["r3"], p["r4"], abs(p["x0"]), abs(p["y0"]), abs(t))
    for name in ("A", "B", "C", "D"):
        assert abs(getattr(moved, name) - (rot * getattr(pose, name) + t)) < 1e-9 * scale
    for name in ("theta3", "theta4"):
        assert abs(wrap_angle(getattr(moved, name) - getattr(pose, name) - phi)) < 1e-9
    assert abs(wrap_angle((moved.theta3 - moved.theta4) - (pose.theta3 - pose.theta4))) < 1e-9
    assert abs(moved.radicand - pose.radicand) <= 1e-9 * scale**4
    P, cross = icr(pose)
    P2, _ = icr(moved)
    assume(abs(cross) > 0.05 * p["r2"] * p["r4"])
    assert abs(P2 - (rot * P + t)) < 1e-8 * (scale + abs(P))


def test_parallel_crank_and_rocker_give_non_finite_icr():
    # exact parallel lines: A = 0, B = 2j, C = 4 + 2j, D = 4 (a parallelogram)
    P, cross = line_intersection(0j, 2j, 4 + 0j, 2j)
    assert cross == 0.0
    assert not np.isfinite(P)
    # through the solver: parallelogram (r1 = r3, r2 = r4) on its parallel circuit,
    # crank and rocker parallel at every crank angle: ICR at infinity (or beyond 1e12)
    th2 = np.linspace(0.1, 3.0, 50)
    para = fourbar_pose(40.0, 20.0, 40.0, 20.0, 0.0, th2, 1)
    assert np.allclose(para.C - para.D, para.B - para.A)
    P, cross = icr(para)
    assert np.all(~np.isfinite(P) | (np.abs(P) > 1e12))
    # exactly flat (θ2 = θ1 = 0): the crossing is exactly zero
    flat = fourbar_pose(4.0, 2.0, 4.0, 2.0, 0.0, 0.0, 1)
    P, cross = icr(flat)
    assert cross == 0.0 and not np.isfinite(P)


def test_non_assemblable_and_zero_lengths_flag_without_exception():
    th2 = np.linspace(0, 2 * np.pi, 13)
    far = fourbar_pose(100.0, 1.0, 2.0, 3.0, 0.0, th2, 1)  # links cannot reach
    assert np.all(far.radicand < 0) and np.all(far.radicand3 < 0)
    assert np.all(np.isnan(far.C)) and np.all(np.isnan(far.theta3)) and np.all(np.isnan(far.theta4))
    assert not far.assembled.any()
    P, _ = icr(far)
    assert not np.isfinite(P).any()
    for r3, r4 in ((0.0, 7.0), (7.0, 0.0)):  # a zero coupler or rocker
        z = fourbar_pose(10.0, 3.0, r3, r4, 0.2, th2, -1)
        assert np.all(z.radicand < 0) and np.all(np.isnan(z.C))
    zero = fourbar_pose(0.0, 0.0, 0.0, 0.0, 0.0, th2, 1)  # degenerate to a point
    assert np.all(zero.radicand == 0.0) and np.all(np.isnan(zero.C))
    P, _ = icr(zero)
    assert not np.isfinite(P).any()


@pytest.mark.parametrize(
    ("th1", "th2", "sigma"),
    [(1.0, 0.0, -1), (0.0, 1.0, 1)],
    ids=["theta3-from-0/0", "C-from-0/0"],
)
def test_half_angle_degeneracy(th1, th2, sigma):
    # rhombus r1 = r2 = r3 = r4 = 1: one circuit is the parallelogram C = B + D − A,
    # the other folds C onto A (θ3 or θ4 = π), which zeroes the half-angle pair
    pose = fourbar_pose(1.0, 1.0, 1.0, 1.0, th1, th2, sigma)
    c, _ = circle_intersection(pose.B, 1.0, pose.D, 1.0, side=sigma)
    assert abs(pose.C - c) < 1e-12
    assert abs(pose.B + np.exp(1j * pose.theta3) - c) < 1e-12
    assert abs(pose.D + np.exp(1j * pose.theta4) - c) < 1e-12


@pytest.mark.parametrize(
    ("links", "expected"),
    [
        ((4.0, 1.0, 3.0, 3.5), GrashofType.CRANK_ROCKER),  # crank shortest, 1 + 4 < 6.5
        ((1.0, 4.0, 3.0, 3.5), GrashofType.DOUBLE_CRANK),  # ground shortest
        ((4.0, 3.5, 1.0, 3.0), GrashofType.DOUBLE_ROCKER),  # coupler shortest
        ((4.0, 3.0, 3.5, 1.0), GrashofType.ROCKER_CRANK),  # rocker shortest
        ((4.0, 1.0, 2.0, 2.0), GrashofType.NON_GRASHOF),  # 1 + 4 > 4
        ((4.0, 1.0, 2.0, 3.0), GrashofType.CHANGE_POINT),  # 1 + 4 = 2 + 3
    ],
)
def test_grashof_type_hand_cases(links, expected):
    assert int(grashof_type(*links)) == int(expected)


def test_grashof_type_vectorised():
    out = grashof_type(np.array([4.0, 1.0]), np.array([1.0, 4.0]), 3.0, 3.5)
    assert out.tolist() == [GrashofType.CRANK_ROCKER, GrashofType.DOUBLE_CRANK]


def test_transmission_angle_extremes_hand_cases():
    # r1 = 4, r2 = 1, r3 = r4 = 3: BD = 3 -> cos = 1/2; BD = 5 -> cos = -7/18
    lo, hi = transmission_angle_extremes(4.0, 1.0, 3.0, 3.0)
    assert lo == pytest.approx(math.pi / 3)
    assert hi == pytest.approx(math.acos(-7.0 / 18.0))
    # unreachable extreme is clipped to pi
    lo, hi = transmission_angle_extremes(10.0, 1.0, 1.0, 1.0)
    assert lo == pytest.approx(math.pi) and hi == pytest.approx(math.pi)
    assert transmission_angle(3.0, 4.0, 5.0) == pytest.approx(math.pi / 2)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(20.0, 60.0), st.floats(0.05, 0.3), st.floats(0.3, 0.9), st.floats(0.3, 0.9),
    circuit,
)  # fmt: skip
def test_transmission_extremes_bound_the_sampled_angle(r1, f2, f3, f4, sigma):
    r2 = f2 * r1
    r3, r4 = f3 * r1, f4 * r1
    assume(int(grashof_type(r1, r2, r3, r4)) == GrashofType.CRANK_ROCKER)
    th2 = np.linspace(0, 2 * np.pi, 2001)
    pose = fourbar_pose(r1, r2, r3, r4, 0.3, 0.3 + th2, sigma)
    # interior angle at C between coupler (C->B) and rocker (C->D)
    mu = np.abs(np.angle((pose.B - pose.C) * np.conj(pose.D - pose.C)))
    lo, hi = transmission_angle_extremes(r1, r2, r3, r4)
    assert mu.min() == pytest.approx(lo, abs=1e-4)
    assert mu.max() == pytest.approx(hi, abs=1e-4)
