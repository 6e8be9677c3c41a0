"""Tests of kinematics.watt1: the hand-written Watt I six-bar of seed 000 (section 3.6).

It is the independent reference the compiled ``watt1_knee`` description is checked
against; the knee problem's own kinematics (the program) are tested in
``tests/test_knee_program.py``, the published design's full cycle included."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fourbar import icr
from mechsynth.kinematics.loops import circle_intersection, triangle_angle, wrap_angle
from mechsynth.kinematics.watt1 import Watt1Links, watt1_pose

TWO_PI = 2 * math.pi
#: seed 000 Table 4 (y0 printed equal to x0)
PUBLISHED = Watt1Links(
    26.0165, 13.2542, 17.062, 23.0065, 12.162, 20.0452, 11.625, 11.367, 18.021, 15.506,
    -13.6797, -13.6797, 0.1573,
)  # fmt: skip


def cross(a, b):
    return (np.conj(a) * b).imag


def random_links(rng, n, scale=60.0):
    v = rng.uniform(0.0, scale, (13, n, 1))
    v[10:12] -= scale / 2  # x0, y0
    v[12] = rng.uniform(0, TWO_PI, (n, 1))
    return Watt1Links(*v)


@settings(max_examples=120, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([1, -1]), st.sampled_from([1, -1]))
def test_pose_geometry(seed, sigma, tau):
    rng = np.random.default_rng(seed)
    links = random_links(rng, 64)
    th2 = rng.uniform(0, TWO_PI, (64, 5))
    p = watt1_pose(links, th2, sigma, tau)
    ok = p.assembled
    assume(ok.any())
    sel = lambda z: np.broadcast_to(z, ok.shape)[ok]  # noqa: E731
    tol = 1e-8 * 60
    # every link keeps its length
    for a, b, r in (
        ("B", "E", links.r9), ("C", "E", links.r5), ("D", "F", links.r10),
        ("C", "F", links.r8), ("E", "G", links.r6), ("F", "G", links.r7),
        ("B", "C", links.r3), ("D", "C", links.r4), ("A", "B", links.r2), ("A", "D", links.r1),
    ):  # fmt: skip
        d = np.abs(getattr(p, b) - getattr(p, a))
        assert np.all(np.abs(sel(d) - sel(r)) < tol)
    # sides: E left of B -> C, F right of D -> C, G on side tau of E -> F,
    # C on side sigma of B -> D (unless a triangle is flat)
    assert np.all(sel(cross(p.C - p.B, p.E - p.B)) >= -tol)
    assert np.all(sel(cross(p.C - p.D, p.F - p.D)) <= tol)
    assert np.all(sel(tau * cross(p.F - p.E, p.G - p.E)) >= -tol)
    assert np.all(sel(sigma * cross(p.D - p.B, p.C - p.B)) >= -tol)
    # angles of section 3.6
    for name, a, b in (
        ("theta5", "C", "E"), ("theta6", "E", "G"), ("theta7", "F", "G"),
        ("theta8", "C", "F"), ("theta9", "B", "E"), ("theta10", "D", "F"),
        ("theta3", "B", "C"), ("theta4", "D", "C"),
    ):  # fmt: skip
        ang = np.angle(getattr(p, b) - getattr(p, a))
        assert np.all(np.abs(wrap_angle(sel(getattr(p, name)) - sel(ang))) < 1e-7), name
    b = triangle_angle(links.r3, links.r9, links.r5)
    assert np.all(np.abs(wrap_angle(sel(p.theta9 - p.theta3 - b))) < 1e-12)
    # the upper radicand is the circle-intersection radicand of (E, r6), (F, r7)
    _, rad = circle_intersection(p.E, links.r6, p.F, links.r7)
    assert np.allclose(sel(rad), sel(p.radicand_upper), rtol=1e-9, atol=1e-6)
    # ICR equals the four-bar's
    assert np.allclose(sel(p.icr), sel(icr(p.lower)[0]), equal_nan=True)


def test_non_assembly_flags_without_exception():
    th2 = np.linspace(0, TWO_PI, 24, endpoint=False)
    # lower loop cannot close
    far = Watt1Links(60, 1, 2, 3, 2, 5, 5, 2, 2, 2)
    p = watt1_pose(far, th2)
    assert np.all(p.radicand_lower < 0) and np.all(np.isnan(p.C)) and np.all(np.isnan(p.G))
    assert not p.assembled.any()
    assert not np.isfinite(p.icr).any()
    # ternary BCE does not exist (r5 + r9 < r3)
    bad = Watt1Links(40, 10, 20, 30, 5, 20, 20, 15, 10, 20)
    p = watt1_pose(bad, th2)
    assert np.all(p.margin_bce > 0) and np.all(np.isnan(p.E)) and not p.assembled.any()
    assert np.all(p.lower.assembled)
    # upper loop cannot close: r6 + r7 far too short for |EF|
    short = Watt1Links(40, 10, 20, 30, 15, 0.5, 0.5, 15, 15, 25)
    p = watt1_pose(short, th2)
    assert np.all(p.radicand_upper < 0) and np.all(np.isnan(p.G))
    assert np.all(p.radicand_lower >= 0)
    # all-zero lengths
    zero = Watt1Links(*([0.0] * 10))
    p = watt1_pose(zero, th2)
    assert not p.assembled.any()
    assert not np.any(p.radicand_upper >= 0)


def test_rigid_motion_shifts_flexion():
    th2 = np.linspace(0, TWO_PI, 90, endpoint=False)
    phi, t = 0.7, 12.0 - 5.0j
    A2 = np.exp(1j * phi) * (PUBLISHED.x0 + 1j * PUBLISHED.y0) + t
    moved = Watt1Links(
        *(getattr(PUBLISHED, f"r{i}") for i in range(1, 11)), A2.real, A2.imag,
        PUBLISHED.theta1 + phi,
    )  # fmt: skip
    p, q = watt1_pose(PUBLISHED, th2), watt1_pose(moved, th2 + phi)
    for k in "ABCDEFG":
        assert np.allclose(getattr(q, k), np.exp(1j * phi) * getattr(p, k) + t, atol=1e-9)
    assert np.allclose(wrap_angle(q.theta6 - p.theta6 - phi), 0.0, atol=1e-9)


def test_vectorised_shapes():
    rng = np.random.default_rng(3)
    links = random_links(rng, 11)
    p = watt1_pose(links, rng.uniform(0, TWO_PI, (11, 4)), 1, -1)
    for k in "ABCDEFG":
        assert getattr(p, k).shape == (11, 4)
    for k in ("theta3", "theta6", "theta9", "radicand_lower", "radicand_upper", "icr"):
        assert np.shape(getattr(p, k)) == (11, 4)
    assert p.margin_bce.shape == (11, 1)
