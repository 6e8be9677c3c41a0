"""Every shipped linkage: compiles, mobility 1, assembles at its default, and a property
known from the literature (not fitted)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mechsynth.kinematics.library import list_linkages, load_linkage

pytestmark = pytest.mark.filterwarnings("error")

NAMES = [e.name for e in list_linkages()]
TWO_PI = 2 * np.pi


def test_library_lists_its_files():
    assert set(NAMES) >= {"fourbar", "slider_crank", "watt1_knee", "eightbar_leg", "watt2",
                          "stephenson1", "stephenson3", "jansen", "klann", "chebyshev",
                          "hoeken", "peaucellier"}
    for e in list_linkages():
        assert e.title and e.source, e.name


@pytest.mark.parametrize("name", NAMES)
def test_compiles_and_assembles_at_its_default(name):
    lk = load_linkage(name)
    prog = lk.compile()
    assert prog.mobility == 1
    assert lk.name == name and prog.tracked
    x = prog.default_design()
    assert np.all((prog.lower <= x) & (x <= prog.upper))
    m = prog(x, prog.input_samples(720))
    assert m.assembled.all(), name
    for j in prog.joints:
        assert np.isfinite(m.x[j]).all() and np.isfinite(m.y[j]).all(), j
    for a, b in lk.instant_centres:
        m.instant_centre(a, b)


@pytest.mark.parametrize("name", NAMES)
def test_loop_equations_hold_every_link_is_rigid(name):
    """The loop equations hold: the distance between any two joints of one link (slot
    contacts apart) is the same at every input, to 1e-9 relative."""
    prog = load_linkage(name).compile()
    m = prog(prog.default_design(), prog.input_samples(720))
    guides = {j.name for j in prog.linkage.joints if j.element == "rrp"} | {prog.input}
    for link, members in prog.links.items():
        fixed = [j for j in members if not (j in guides and (link == "ground" or
                                                             prog.input_kind == "slider"))]
        for a, b in itertools.combinations(fixed, 2):
            d = np.abs(m.point(a) - m.point(b))[0]
            assert np.ptp(d) <= 1e-9 * max(1.0, d.max()), (name, link, a, b)


def test_peaucellier_traces_an_exact_straight_line():
    """|OC|·|OP| = L² − s² and C on a circle through O: P on x = (L² − s²)/(2d)."""
    prog = load_linkage("peaucellier").compile()
    x = prog.default_design()
    d, L, s = (x[prog.columns.index(k)] for k in ("d", "L", "s"))
    m = prog(x, prog.input_samples(2001))
    P = m.point("P")[0]
    assert np.max(np.abs(P.real - (L * L - s * s) / (2 * d))) < 1e-12
    assert np.ptp(P.imag) > 4.0  # it does move along the line
    C = m.point("C")[0]
    assert np.max(np.abs(np.abs(C) * np.abs(P) - (L * L - s * s))) < 1e-12
    # and for other dimensions too
    X = np.array([[0.7, 2.5, 1.5], [1.3, 3.3, 2.0]])
    m = prog(X, np.linspace(-0.8, 0.8, 101))
    P = m.point("P")
    expect = (X[:, 1] ** 2 - X[:, 2] ** 2) / (2 * X[:, 0])
    assert np.max(np.abs(P.real - expect[:, None])) < 1e-12


def test_chebyshev_near_straight_segment():
    """Chebyshev's 4 : 5 : 2 : 5 linkage: P (mid-coupler) runs along y = 4 from x = 0 to
    x = 4 (the span of the ground link) as the input rocker turns from (4, 3) to (0, 5).

    Checked: the segment's length is 4 (to the toggle end, 0.03° inside it: > 3.93)
    and P stays within 0.0098 of the line (0.25 % of the length), approaching it
    from above only; the deviation is 0.009754 at x ≈ 0.5 and 3.5.  Literature:
    Hartenberg & Denavit (1964) and the usual textbook figure give the
    proportions and the straight span; the deviation figure is what this
    linkage computes, stated here, not a published number.
    """
    prog = load_linkage("chebyshev").compile()
    m = prog(prog.default_design(), prog.input_samples(4001))
    P = m.point("P")[0]
    assert P.real.min() == pytest.approx(0.0, abs=1e-12) and P.real.max() > 3.93
    dev = P.imag - 4.0
    assert dev.min() > -1e-12 and 0.0095 < dev.max() < 0.0098


def test_hoeken_straight_half_turn_and_cognate_of_chebyshev():
    """Hoeken's 1 : 2 : 2.5 : 2.5 linkage with BP = 5: during half of the crank turn P
    moves along y = 4 over 4 crank lengths, with the same deviation as Chebyshev's
    linkage, of which it is a cognate (Roberts–Chebyshev: the same coupler curve).

    Checked: over the best 180° of crank rotation P spans 4.0 (±0.001) along x with a
    spread in y of at most 0.0098 (0.25 % of the span); every point of
    Chebyshev's straight segment lies on Hoeken's curve (to 1e-3, the sampling);
    the speed along the line varies by less than 10 % over the middle 120°.
    """
    prog = load_linkage("hoeken").compile()
    q = np.radians(np.arange(0, 360, 0.01))
    m = prog(prog.default_design(), q)
    P = m.point("P")[0]
    half = 18000
    best = min((np.ptp(P.imag[np.arange(s, s + half) % q.size]), s)
               for s in range(0, q.size, 50))
    spread, start = best
    idx = np.arange(start, start + half) % q.size
    assert spread <= 0.0098
    assert np.ptp(P.real[idx]) == pytest.approx(4.0, abs=1e-3)
    assert np.abs(P.imag[idx] - 4.0).max() < 0.0098
    cheb = load_linkage("chebyshev").compile()
    C = cheb(cheb.default_design(), cheb.input_samples(200)).point("P")[0]
    dist = np.min(np.abs(C[:, None] - P[None, :]), axis=1)
    assert dist.max() < 1e-3
    v = m.velocity("P")[0]
    mid = idx[3000:15000]
    speed = np.abs(v[mid])
    assert np.ptp(speed) / speed.mean() < 0.10


def test_slider_crank_stroke():
    """Stroke = 2·crank for a zero offset; sqrt((l + r)² − e²) − sqrt((l − r)² − e²) offset."""
    prog = load_linkage("slider_crank").compile()
    q = prog.input_samples(36000)
    x = prog.default_design()
    C = prog(x, q).point("C")[0]
    r = x[prog.columns.index("r")]
    assert np.ptp(C.real) == pytest.approx(2 * r, abs=1e-7)
    assert np.ptp(C.imag) == 0.0
    xo = prog.design(e=0.5, r=1.0, l=3.0, alpha=0.0)
    C = prog(xo, q).point("C")[0]
    expect = np.sqrt(16 - 0.25) - np.sqrt(4 - 0.25)
    assert np.ptp(C.real) == pytest.approx(expect, abs=1e-7)
    assert np.allclose(C.imag, 0.5)
    # the line at 30°: the slider stays on it
    xa = prog.design(alpha=np.radians(30))
    C = prog(xa, q).point("C")[0]
    assert np.max(np.abs(C.imag - np.tan(np.radians(30)) * C.real)) < 1e-12


@pytest.mark.parametrize("name", ["fourbar", "hoeken"])
def test_grashof_crank_rocker_turns_fully(name):
    """s + l < p + q with the crank shortest: the crank turns through a whole turn, the
    rocker oscillates (its angle stays within less than π)."""
    prog = load_linkage(name).compile()
    x = prog.default_design()
    m = prog(x, np.linspace(0, TWO_PI, 3601))
    assert m.assembled.all()
    rocker = np.unwrap(m.link_angle("rocker")[0])
    assert np.ptp(rocker) < np.pi
    assert abs(rocker[-1] - rocker[0]) < 1e-9  # back where it started: no net turn
    crank = np.unwrap(m.link_angle("crank")[0])
    assert crank[-1] - crank[0] == pytest.approx(TWO_PI, abs=1e-9)


def test_jansen_flat_stance():
    """Jansen's holy numbers: the foot has a flat stance stroke.

    Checked (with Jansen's design goal: a long, level, straight stroke on the
    ground and a lifted return): over at least 120° of crank rotation (a third
    of the turn) the foot stays within 1 % of the stride of its lowest point
    while it travels over 70 % of the stride in one direction; and the return
    lifts the foot by more than 20 % of the stride.
    """
    prog = load_linkage("jansen").compile()
    q = np.radians(np.arange(0, 360, 0.05))
    m = prog(prog.default_design(), q)
    F = m.point("F")[0]
    stride = np.ptp(F.real)
    low = F.imag <= F.imag.min() + 0.01 * stride
    # the longest circular run of low positions
    k = np.argmin(low)  # start outside a run
    run = np.roll(low, -k)
    edges = np.flatnonzero(np.diff(np.r_[0, run.astype(int), 0]))
    lengths = edges[1::2] - edges[::2]
    i = np.argmax(lengths)
    sel = (np.arange(edges[2 * i], edges[2 * i + 1]) + k) % q.size
    assert lengths[i] * 0.05 >= 120.0
    xs = F.real[sel]
    assert np.ptp(xs) > 0.7 * stride
    dx = np.diff(xs)
    assert np.all(dx > 0) or np.all(dx < 0)
    assert np.ptp(F.imag) > 0.2 * stride
