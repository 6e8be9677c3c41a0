"""The seed-002 leg on the compiled description against the paper's own equations.

:func:`paper_pose` is seed 002's position analysis written out literally (eqs. 8,
11, 15, 16, 22, 25, 28 with the spec's sign fix, 29, 32, 44, 45): every angle its
raw Freudenstein root ``2·atan2(−B + s·√(A² + B² − C²), C − A)``, every joint from
the angles.  It is the independent reference of the program-based leg
(:class:`~mechsynth.kinematics.legs.LegProgram`, :func:`eightbar_pose`) and of the
biped's constraint values (``tests/test_biped.py``).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.legs import (
    PAPER_SIGNS,
    TRIANGLE_TOL,
    BranchSigns,
    LegProgram,
    eightbar_pose,
)
from mechsynth.kinematics.loops import solve_trig
from mechsynth.problems.biped import table6_design

pytestmark = pytest.mark.filterwarnings("error")

TWO_PI = 2 * np.pi
CASES = (2, 3, 4, 5, 6, 7, 8, 9, 10)


def _angle(adj1, adj2, opp):
    c = (adj1**2 + adj2**2 - opp**2) / (2 * adj1 * adj2)
    with np.errstate(invalid="ignore"):
        return np.arccos(np.where(np.abs(c) <= 1 + TRIANGLE_TOL, np.clip(c, -1, 1), np.nan))


def paper_pose(L, t1, t5, t2, signs: BranchSigns = PAPER_SIGNS) -> dict:
    """Seed 002 eqs. 1–32 literally, for one design (L (14,), angles, t2 (m,))."""
    l1, l2, l3, l4, l5, l6, l7, l8, l9, l10, l11, l12, l13, l14 = L
    t2 = np.asarray(t2, dtype=float)
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for (r1, r2, r3, r4, tg, s_c, s_r, nc, nr) in (
            (l1, l2, l3, l4, t1, signs.s3, signs.s4, "theta3", "theta4"),
            (l5, l6, l7, l8, t5, signs.s7, signs.s8, "theta7", "theta8"),
        ):
            d = r1 * np.exp(1j * tg) - r2 * np.exp(1j * t2)
            dd = np.abs(d) ** 2
            # eq. (8) / (11): rocker; eq. (15) / (16): coupler
            out[nr], out["rad_" + nr] = solve_trig(2 * r4 * d.real, 2 * r4 * d.imag,
                                                   dd + r4**2 - r3**2, s_r)
            out[nc], out["rad_" + nc] = solve_trig(-2 * r3 * d.real, -2 * r3 * d.imag,
                                                   dd + r3**2 - r4**2, s_c)
        O4, O8 = l1 * np.exp(1j * t1), l5 * np.exp(1j * t5)
        P4 = O4 + l4 * np.exp(1j * out["theta4"])
        P8 = O8 + l8 * np.exp(1j * out["theta8"])
        a1 = _angle(l4, l9, l10)
        a5 = _angle(l12, l14, l13)
        t9 = out["theta4"] - a1
        Q = O4 + l9 * np.exp(1j * t9)
        w = P8 - Q  # = l15·e^{jθ15} + l8·e^{jθ8} − l9·e^{jθ9}
        ww = np.abs(w) ** 2
        # eq. (22) / (25): θ12; eq. (28) with "+" (spec) / (29): θ11
        t12, r12 = solve_trig(2 * l12 * w.real, 2 * l12 * w.imag, ww + l12**2 - l11**2,
                              signs.s12)
        t11, r11 = solve_trig(-2 * l11 * w.real, -2 * l11 * w.imag, ww + l11**2 - l12**2,
                              signs.s11)
        t14 = TWO_PI - (a5 - t12)
        E = l6 * np.exp(1j * t2) + l7 * np.exp(1j * out["theta7"]) + l14 * np.exp(1j * t14)
    out.update(theta9=t9, theta11=t11, theta12=t12, theta14=t14, rad_theta11=r11,
               rad_theta12=r12, O4=O4, O8=O8, P2=l2 * np.exp(1j * t2), P6=l6 * np.exp(1j * t2),
               P4=P4, P8=P8, Q=Q, P11=P8 + l12 * np.exp(1j * t12), E=E,
               mu5=t12 - t11 + TWO_PI, a1=a1, a5=a5)
    return out


def _well_conditioned(ref: dict, L) -> np.ndarray:
    """Positions where every loop closes with margin and the raw half-angle pairs are not
    near 0/0 (the printed formula's ill-conditioned points)."""
    rads = np.stack([ref["rad_" + k] for k in ("theta3", "theta4", "theta7", "theta8",
                                               "theta11", "theta12")])
    with np.errstate(invalid="ignore"):
        ok = np.all(rads > 1e-9 * np.max(L) ** 4, axis=0)
        for k, (c, r) in (("3", (ref["P2"], ref["P4"])), ("7", (ref["P6"], ref["P8"]))):
            ok &= np.abs(np.abs(r - c) - L[2 if k == "3" else 6]) < 1e-12
        ok &= np.abs(np.abs(ref["P11"] - ref["Q"]) - L[10]) < 1e-12
    return ok


def _compare(L, t1, t5, t2, signs=PAPER_SIGNS):
    ref = paper_pose(L, t1, t5, t2, signs)
    pose = eightbar_pose(L, t1, t5, t2, signs)
    ok = _well_conditioned(ref, L) & pose.assembled
    # A near-flat ternary link makes its interior angle ill-conditioned (δa ~ ε/sin a:
    # acos in the paper, a square root in the program): widen there.
    sines = np.sin(np.array([pose.a1, pose.a5]))
    sin_min = float(np.nanmin(sines)) if np.isfinite(sines).any() else 1.0
    tol = 1e-12 + 1e-15 / max(sin_min, 1e-8)
    with np.errstate(invalid="ignore"):
        consistent = signs.consistent
        for k in ("O4", "O8", "P2", "P6", "P4", "P8", "Q", "P11"):
            if (k == "P4" and not consistent[0]) or (k == "P8" and not consistent[1]):
                continue  # the paper's P4/P8 follow the rocker root: same as the program
            lim = tol if k in ("Q", "P11") else 1e-12
            assert np.max(np.abs(getattr(pose, k) - ref[k])[ok], initial=0) < lim, k
        # the foot: eq. (32) reads θ7's own root (the mirrored P8 where s7 = s8)
        assert np.max(np.abs(pose.E - ref["E"])[ok], initial=0) < tol
        for k in ("theta3", "theta4", "theta7", "theta8", "theta11", "theta12", "theta9",
                  "theta14"):
            # the raw values themselves, not modulo 2π
            lim = 1e-9 if k in ("theta3", "theta4", "theta7", "theta8") else 1e-9 + 1e3 * tol
            assert np.max(np.abs(getattr(pose, k) - ref[k])[ok], initial=0) < lim, k
        assert np.max(np.abs(pose.mu5 - ref["mu5"])[ok], initial=0) < 1e-9 + 1e3 * tol
        for k in ("theta4", "theta8", "theta12"):
            # eq. (59): the program's dyad radicand is the paper's A² + B² − C² (the
            # five-bar's where the paper's own Q and P8 are exact)
            a = getattr(pose, "radicand" + k[5:])
            m = ok if k == "theta12" else np.ones_like(ok)
            np.testing.assert_allclose(a[m], ref["rad_" + k][m], rtol=1e-9, atol=1e-15)
    return ok


def test_the_program_leg_is_the_paper_leg_on_table6():
    n_ok = 0
    for case in CASES:
        x = table6_design(case)
        ok = _compare(x[:14], x[14], x[15], x[17:])
        n_ok += ok.sum()
        assert eightbar_pose(x[:14], x[14], x[15], x[17:]).assembled.all(), case
    assert n_ok >= 170  # nearly every published position is well-conditioned


@st.composite
def _designs(draw):
    base = draw(st.sampled_from((None, *CASES)))
    if base is None:
        L = np.array([draw(st.floats(0.01, 0.2)) for _ in range(14)])
        t15 = [draw(st.floats(0, TWO_PI)) for _ in range(2)]
    else:
        x0 = table6_design(base)
        L = x0[:14] * np.array([draw(st.floats(0.97, 1.03)) for _ in range(14)])
        t15 = list(x0[14:16] + np.array([draw(st.floats(-0.05, 0.05)) for _ in range(2)]))
    t2 = np.array([draw(st.floats(0, TWO_PI)) for _ in range(12)])
    return L, t15[0], t15[1], t2


@settings(max_examples=120, deadline=None)
@given(_designs())
def test_the_program_leg_is_the_paper_leg_on_random_designs(design):
    _compare(*design)


@pytest.mark.parametrize(
    "signs",
    [
        BranchSigns(s3=-1, s4=1, s7=-1, s8=1, s11=-1, s12=1),  # all mirrored
        BranchSigns(s7=-1),  # θ7 inconsistent with θ8: the foot reads θ7's own root
        BranchSigns(s3=-1, s11=-1),  # θ3 and θ11 of the other roots
        BranchSigns(s4=1, s3=-1),  # four-bars on different circuits
        BranchSigns(s12=1, s11=-1),  # the five-bar mirrored
    ],
)
def test_other_branches_follow_the_paper(signs):
    rng = np.random.default_rng(7)
    n_ok = 0
    for case in CASES:
        x = table6_design(case)
        n_ok += _compare(x[:14], x[14], x[15], rng.uniform(0, TWO_PI, 20), signs).sum()
    assert n_ok >= 20


def test_every_sign_combination_is_a_circuit_or_an_other_root():
    """All 64 sign combinations: the foot equals the paper's wherever both are exact."""
    x = table6_design(5)
    t2 = np.linspace(0, TWO_PI, 30, endpoint=False)
    for signs in itertools.product((1, -1), repeat=6):
        bs = BranchSigns(*signs)
        ref = paper_pose(x[:14], x[14], x[15], t2, bs)
        pose = eightbar_pose(x[:14], x[14], x[15], t2, bs)
        ok = _well_conditioned(ref, x[:14]) & pose.assembled
        assert np.max(np.abs(pose.E - ref["E"])[ok], initial=0) < 1e-12, signs
        assert np.max(np.abs(pose.mu5 - ref["mu5"])[ok], initial=0) < 1e-9, signs


def test_case9_flat_triangle_is_placed_by_the_allowance():
    """Table 6 case 9: l4 + l10 = l9 to the printed digits.  The program's radicand of Q
    is slightly negative (its joint NaN); the leg places Q on the line O4 → P4 from the
    clipped interior angle, as the paper does, and the foot matches its equations."""
    x = table6_design(9)
    leg = LegProgram()
    raw = leg.program(x[:16], x[17:])
    assert np.isnan(raw.x["Q"]).all() and (raw.radicand["Q"] < 0).all()
    m = leg(x[:16], x[17:])
    assert np.isfinite(m.x["E"]).all()
    ref = paper_pose(x[:14], x[14], x[15], x[17:])
    np.testing.assert_allclose(m.point("Q")[0], ref["Q"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.point("E")[0], ref["E"], rtol=0, atol=1e-12)
    # Q, O4, P4 collinear (a1 = 0)
    u, v = m.point("P4")[0] - m.point("O4")[0], m.point("Q")[0] - m.point("O4")[0]
    assert np.max(np.abs((u.conjugate() * v).imag)) < 1e-15
    # the allowance is per design: rows beside it are the program's own values
    X = np.stack([x[:16], table6_design(5)[:16]])
    T = np.stack([x[17:], table6_design(5)[17:]])
    both = leg(X, T)
    five = leg.program(X[1:], T[1:])
    assert np.array_equal(both.x["E"][1], five.x["E"][0])
    assert np.array_equal(both.x["E"][0], m.x["E"][0])
