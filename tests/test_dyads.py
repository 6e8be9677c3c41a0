"""Closed-form placements (mechsynth.kinematics.dyads): kinematic invariants, velocities."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics import dyads
from mechsynth.kinematics.fourbar import fourbar_pose

pytestmark = pytest.mark.filterwarnings("error")

coord = st.floats(-10, 10, allow_nan=False)
length = st.floats(0.05, 10, allow_nan=False)
sign = st.sampled_from([1.0, -1.0])
seed = st.integers(0, 2**32 - 1)


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _rel(a, b):
    return np.abs(a - b) / np.maximum(1.0, np.abs(b))


# ---------------------------------------------------------------------- RRR
@settings(max_examples=60, deadline=None)
@given(seed, sign)
def test_rrr_distances_side_and_radicand(s, sg):
    rng = np.random.default_rng(s)
    n = 400
    p1 = rng.uniform(-5, 5, (2, n))
    p2 = rng.uniform(-5, 5, (2, n))
    l1 = rng.uniform(0.1, 6, n)
    l2 = rng.uniform(0.1, 6, n)
    x, y, rad = dyads.rrr(tuple(p1), tuple(p2), l1, l2, sg)
    d = np.hypot(*(p2 - p1))
    meet = (d <= l1 + l2) & (d >= np.abs(l1 - l2))
    margin = np.minimum(l1 + l2 - d, d - np.abs(l1 - l2))
    clear = np.abs(margin) > 1e-9
    # negative radicand exactly where the circles do not meet
    assert np.array_equal((rad >= 0)[clear], meet[clear])
    assert np.all(np.isnan(x[rad < 0])) and np.all(np.isnan(y[rad < 0]))
    ok = rad >= 0
    assert np.all(_rel(np.hypot(x - p1[0], y - p1[1])[ok], l1[ok]) < 1e-9)
    assert np.all(_rel(np.hypot(x - p2[0], y - p2[1])[ok], l2[ok]) < 1e-9)
    side = _cross(*(p2 - p1), x - p1[0], y - p1[1])
    strict = ok & (rad > 1e-6 * np.maximum(1, l2**2 * d**2))
    assert np.all(np.sign(side[strict]) == sg)


def test_rrr_is_fourbar_pose_bit_for_bit():
    """p1 = B, p2 = D, l1 = r3, l2 = r4 gives fourbar_pose's C exactly (pivot A at 0).

    With A ≠ 0 the program places B and D absolutely, so ``D − B`` is rounded from
    absolute coordinates instead of the relative ones fourbar_pose uses: C then
    agrees to a few ulps of |A| (checked below: < 1e-14 relative to the
    coordinates), not bit for bit.
    """
    rng = np.random.default_rng(7)
    n, m = 300, 24
    r1, r2, r3, r4 = rng.uniform(0.2, 3, (4, n, 1))
    t1 = rng.uniform(-4, 4, (n, 1))
    t2 = rng.uniform(-4, 8, (n, m))
    sigma = np.where(rng.uniform(-1, 1, (n, 1)) >= 0, 1.0, -1.0)
    pose = fourbar_pose(r1, r2, r3, r4, t1, t2, sigma)
    B = dyads.crank((0.0, 0.0), r2, t2)
    D = dyads.crank((0.0, 0.0), r1, t1)
    x, y, rad = dyads.rrr(B, D, r3, r4, sigma)
    ok = pose.assembled
    assert ok.mean() > 0.3
    assert np.array_equal(x[ok], pose.cx[ok]) and np.array_equal(y[ok], pose.cy[ok])
    assert np.array_equal(rad, pose.radicand)
    assert np.array_equal(B[0], pose.bx) and np.array_equal(B[1], pose.by)
    # A != 0: a few ulps, not bitwise
    x0, y0 = rng.uniform(-50, 50, (2, n, 1))
    poseA = fourbar_pose(r1, r2, r3, r4, t1, t2, sigma, x0, y0)
    BA = dyads.crank((x0, y0), r2, t2)
    DA = dyads.crank((x0, y0), r1, t1)
    xa, ya, _ = dyads.rrr(BA, DA, r3, r4, sigma)
    okA = poseA.assembled
    err = np.abs((xa + 1j * ya) - poseA.C)[okA]
    assert np.max(err / (np.abs(poseA.C[okA]) + 1.0)) < 1e-14


def test_rrr_scalars_and_broadcasting():
    x, y, rad = dyads.rrr((0.0, 0.0), (2.0, 0.0), 2.0, 2.0, 1)
    assert np.isclose(x, 1.0) and np.isclose(y, np.sqrt(3)) and rad > 0
    x, y, rad = dyads.rrr((0.0, 0.0), (2.0, 0.0), np.array([2.0, 5.0]), 2.0, -1)
    assert x.shape == (2,) and np.isnan(x[1]) and rad[1] < 0 and y[0] < 0


# ---------------------------------------------------------------------- RRP
@settings(max_examples=60, deadline=None)
@given(seed, sign)
def test_rrp_on_line_at_distance(s, sg):
    rng = np.random.default_rng(s)
    n = 300
    p = rng.uniform(-5, 5, (2, n))
    o = rng.uniform(-5, 5, (2, n))
    a = rng.uniform(-4, 4, n)
    u = (np.cos(a), np.sin(a))
    l = rng.uniform(0.1, 8, n)
    x, y, rad = dyads.rrp(tuple(p), l, tuple(o), u, sg)
    dist = np.abs(_cross(u[0], u[1], o[0] - p[0], o[1] - p[1]))
    assert np.allclose(rad, l * l - dist * dist, rtol=1e-12, atol=1e-12)
    clear = np.abs(l - dist) > 1e-9
    assert np.array_equal((rad >= 0)[clear], (dist <= l)[clear])
    ok = rad >= 0
    assert np.all(np.isnan(x[~ok]))
    assert np.all(_rel(np.hypot(x - p[0], y - p[1])[ok], l[ok]) < 1e-9)
    assert np.all(np.abs(_cross(u[0], u[1], x - o[0], y - o[1]))[ok] < 1e-9 * (1 + l[ok]))
    # sign: the chosen root lies further along u than the other one
    xo, yo, _ = dyads.rrp(tuple(p), l, tuple(o), u, -sg)
    sa = (x - o[0]) * u[0] + (y - o[1]) * u[1]
    sb = (xo - o[0]) * u[0] + (yo - o[1]) * u[1]
    strict = ok & (rad > 1e-6)
    assert np.all(np.sign(sa - sb)[strict] == sg)


# ------------------------------------------------------------- rigid points
@settings(max_examples=60, deadline=None)
@given(seed, sign)
def test_triangle_sides_side_and_margin(s, sg):
    rng = np.random.default_rng(s)
    n = 300
    j1 = rng.uniform(-5, 5, (2, n))
    j2 = rng.uniform(-5, 5, (2, n))
    a = rng.uniform(0.1, 6, n)
    b = rng.uniform(0.1, 6, n)
    L = np.hypot(*(j2 - j1))
    for frame in (None, L):
        x, y, rad = dyads.triangle(tuple(j1), tuple(j2), a, b, sg, frame)
        exists = (a + b >= L) & (a + L >= b) & (b + L >= a)
        margin = np.min([a + b - L, a + L - b, b + L - a], axis=0)
        clear = np.abs(margin) > 1e-9
        assert np.array_equal((rad >= 0)[clear], exists[clear])
        ok = rad >= 0
        assert np.all(np.isnan(x[~ok]))
        assert np.all(_rel(np.hypot(x - j1[0], y - j1[1])[ok], a[ok]) < 1e-9)
        assert np.all(_rel(np.hypot(x - j2[0], y - j2[1])[ok], b[ok]) < 1e-9)
        side = _cross(*(j2 - j1), x - j1[0], y - j1[1])
        strict = ok & (rad > 1e-6)
        assert np.all(np.sign(side[strict]) == sg)


@settings(max_examples=40, deadline=None)
@given(coord, coord, coord, coord, coord, coord, length, st.floats(-7, 7))
def test_coords_and_polar_are_rigid(x1, y1, x2, y2, u, v, r, phi):
    if np.hypot(x2 - x1, y2 - y1) < 1e-3:
        return
    L = np.hypot(x2 - x1, y2 - y1)
    for frame in (None, L):
        x, y = dyads.coords((x1, y1), (x2, y2), u, v, frame)
        # frame coordinates recovered
        ex, ey = (x2 - x1) / L, (y2 - y1) / L
        assert np.isclose((x - x1) * ex + (y - y1) * ey, u, atol=1e-9 * (1 + abs(u)))
        assert np.isclose(-(x - x1) * ey + (y - y1) * ex, v, atol=1e-9 * (1 + abs(v)))
        px, py = dyads.polar((x1, y1), (x2, y2), r, phi, frame)
        assert np.isclose(np.hypot(px - x1, py - y1), r, rtol=1e-9)
        ang = np.angle(((px - x1) + 1j * (py - y1)) / ((x2 - x1) + 1j * (y2 - y1)))
        assert np.isclose(np.angle(np.exp(1j * (ang - phi))), 0.0, atol=1e-9)


# --------------------------------------------------------------- velocities
def _moving(q, k):
    """Two moving points on circles (functions of q) and their exact velocities."""
    c1, s1 = np.cos(q + k[0]), np.sin(q + k[0])
    c2, s2 = np.cos(1.7 * q + k[1]), np.sin(1.7 * q + k[1])
    p1 = (k[2] + k[3] * c1, k[4] + k[3] * s1)
    v1 = (-k[3] * s1, k[3] * c1)
    p2 = (k[5] + k[6] * c2, k[7] + k[6] * s2)
    v2 = (-1.7 * k[6] * s2, 1.7 * k[6] * c2)
    return p1, v1, p2, v2


def _fd(f, q, h=1e-6):
    a = np.asarray(f(q + h))
    b = np.asarray(f(q - h))
    return (a - b) / (2 * h)


def _close(v, fd, tol=1e-6):
    """``v`` equals the central difference ``fd`` (a callable of q, or (f, q)) where the
    motion is smooth at the step's scale (two step sizes agree; near a toggle the
    position is not differentiable at that scale and such samples are skipped)."""
    v = np.asarray(v)
    f, q = fd
    fd1 = np.asarray(_fd(f, q, 1e-6))
    fd2 = np.asarray(_fd(f, q, 1e-4))
    smooth = np.all(np.abs(fd1 - fd2) <= 1e-4 * (1 + np.abs(fd1)), axis=0)
    placed = np.isfinite(v).all(axis=0) & np.isfinite(fd1).all(axis=0)
    ok = placed & smooth & (np.abs(v).max(axis=0) < 1e3)
    # most of the positions where the dyad assembles are smooth enough to compare
    # (a random design may assemble over only part of the turn)
    if placed.sum() < 4:  # the dyad hardly assembles: nothing to compare
        return
    assert ok.sum() >= 0.5 * placed.sum()
    assert np.all(np.abs(v - fd1)[:, ok] <= tol * (1 + np.abs(fd1)[:, ok]))


@settings(max_examples=30, deadline=None)
@given(seed, sign)
def test_velocities_match_central_differences(s, sg):
    rng = np.random.default_rng(s)
    k = [*rng.uniform(-3, 3, 2), rng.uniform(-1, 1), rng.uniform(0.3, 1.0), rng.uniform(-1, 1),
         rng.uniform(2, 3), rng.uniform(0.3, 1.0), rng.uniform(-1, 1)]
    l1, l2 = rng.uniform(1.5, 3.0, 2)
    q = np.linspace(0, 2 * np.pi, 200)

    def rrr(q):
        p1, _, p2, _ = _moving(q, k)
        x, y, _ = dyads.rrr(p1, p2, l1, l2, sg)
        return x, y

    p1, v1, p2, v2 = _moving(q, k)
    c = rrr(q)
    _close(dyads.rrr_velocity(c, p1, p2, v1, v2), (rrr, q))

    u, v = rng.uniform(-2, 2, 2)

    def rigid(q):
        p1, _, p2, _ = _moving(q, k)
        return dyads.coords(p1, p2, u, v)

    _close(dyads.rigid_velocity(rigid(q), p1, p2, v1, v2), (rigid, q))

    # a triangle needs a rigid frame: J2 = J1 + Lf·e^{j·1.3q}
    Lf = 0.5 * (l1 + l2)

    def frame(q):
        p1, v1, _, _ = _moving(q, k)
        c, sn = np.cos(1.3 * q), np.sin(1.3 * q)
        return p1, v1, (p1[0] + Lf * c, p1[1] + Lf * sn), (v1[0] - 1.3 * Lf * sn,
                                                          v1[1] + 1.3 * Lf * c)

    def tri(q):
        j1, _, j2, _ = frame(q)
        x, y, _ = dyads.triangle(j1, j2, l1, l2, sg, Lf)
        return x, y

    j1, w1, j2, w2 = frame(q)
    _close(dyads.rigid_velocity(tri(q), j1, j2, w1, w2, Lf * Lf), (tri, q))

    # RRP on a fixed line, and on the moving line p1 -> p2 (turned by beta)
    alpha, beta = rng.uniform(-3, 3, 2)
    ua = (np.cos(alpha), np.sin(alpha))
    o = (0.3, -0.2)
    ll = rng.uniform(2.5, 4.0)

    def rrp_fixed(q):
        p1, _, _, _ = _moving(q, k)
        x, y, _ = dyads.rrp(p1, ll, o, ua, sg)
        return x, y

    _close(dyads.rrp_velocity(rrp_fixed(q), p1, o, ua, v1), (rrp_fixed, q))

    def line(q):
        p1, _, p2, _ = _moving(q, k)
        d = np.hypot(p2[0] - p1[0], p2[1] - p1[1])
        ex, ey = (p2[0] - p1[0]) / d, (p2[1] - p1[1]) / d
        return (ex * np.cos(beta) - ey * np.sin(beta), ex * np.sin(beta) + ey * np.cos(beta))

    def rrp_moving(q):
        p1, _, _, _ = _moving(q, k)
        x, y, _ = dyads.rrp((0.1, 0.4), ll, p1, line(q), sg)
        return x, y

    w = dyads.angular_velocity(p1, p2, v1, v2)
    _close(dyads.rrp_velocity(rrp_moving(q), (0.1, 0.4), p1, line(q), None, v1, w),
           (rrp_moving, q))

    def direction(t):
        a, _, b, _ = _moving(t, k)
        return np.arctan2(b[1] - a[1], b[0] - a[0])

    def unit(t):
        a = direction(t)
        return np.cos(a), np.sin(a)

    # d(e^{jθ})/dq = ω·j·e^{jθ}
    ex, ey = unit(q)
    _close(np.array([-w * ey, w * ex]), (unit, q))

    # crank and slider
    def cr(q):
        return dyads.crank((0.5, -0.3), 1.3, q, 0.4)

    _close(dyads.crank_velocity(cr(q), (0.5, -0.3)), (cr, q))

    def sl(q):
        return dyads.slider((0.5, -0.3), ua, q)

    _close(np.broadcast_arrays(*dyads.slider_velocity(ua), q)[:2], (sl, q))


def test_singular_velocity_is_non_finite_without_warning():
    # C at the toggle: p1, p2, C collinear (l1 + l2 = |p2 - p1|)
    c = (1.0, 0.0)
    vx, vy = dyads.rrr_velocity(c, (0.0, 0.0), (2.0, 0.0), (0.0, 1.0), None)
    assert not (np.isfinite(vx) and np.isfinite(vy))
    w = dyads.angular_velocity((1.0, 1.0), (1.0, 1.0), (0.0, 1.0), None)
    assert not np.isfinite(w)
