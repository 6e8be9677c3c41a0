"""The five-bar dyad solve (seed 002 eqs. 18–29)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.fivebar import fivebar_dyad
from mechsynth.kinematics.loops import circle_intersection

coord = st.floats(-0.3, 0.3, allow_nan=False)
length = st.floats(0.02, 0.3, allow_nan=False)


@st.composite
def assemblable(draw):
    """Two points and two coupler lengths that close with margin."""
    Q = complex(draw(coord), draw(coord))
    l11 = draw(length)
    l12 = draw(length)
    # |P − Q| strictly between |l11 − l12| and l11 + l12.
    lo, hi = abs(l11 - l12), l11 + l12
    frac = draw(st.floats(0.05, 0.95))
    dist = lo + frac * (hi - lo)
    phi = draw(st.floats(-np.pi, np.pi))
    P = Q + dist * np.exp(1j * phi)
    return Q, l11, P, l12


@settings(max_examples=150, deadline=None)
@given(assemblable())
def test_loop_closes_and_matches_circle_intersection(case):
    Q, l11, P, l12 = case
    sol = fivebar_dyad(Q, l11, P, l12)
    assert sol.assembled
    # Eq. (18): Q + l11·e^{jθ11} = P + l12·e^{jθ12}, each angle from its own solve.
    assert sol.closure < 1e-9
    assert abs(Q + l11 * np.exp(1j * sol.theta11) - P - l12 * np.exp(1j * sol.theta12)) < 1e-9
    assert abs(abs(sol.P11 - Q) - l11) < 1e-9
    assert abs(abs(sol.P11 - P) - l12) < 1e-9
    # The paper's "codo arriba" (s11 = +1, s12 = −1) is the joint left of Q → P.
    ref, _ = circle_intersection(Q, l11, P, l12, side=1)
    assert abs(sol.P11 - ref) < 1e-9
    # The trig-free unit vectors agree with the raw angles.
    assert abs(sol.e12 - np.exp(1j * sol.theta12)) < 1e-9
    assert abs(sol.e11 - np.exp(1j * sol.theta11)) < 1e-9
    # Both radicands are 16 × the squared triangle area.
    assert sol.radicand11 == pytest.approx(sol.radicand12, rel=1e-9, abs=1e-15)
    # Raw angles as 2·atan2(...) lie in (−2π, 2π].
    assert -2 * np.pi < sol.theta11 <= 2 * np.pi
    assert -2 * np.pi < sol.theta12 <= 2 * np.pi


@settings(max_examples=100, deadline=None)
@given(assemblable())
def test_other_branch_is_the_mirror_assembly(case):
    Q, l11, P, l12 = case
    sol = fivebar_dyad(Q, l11, P, l12, s11=-1, s12=1)
    ref, _ = circle_intersection(Q, l11, P, l12, side=-1)
    assert sol.closure < 1e-9
    assert abs(sol.P11 - ref) < 1e-9


def _paper_coefficients(l8, t8, l9, t9, l15, t15, l11, l12, plus_fix=True):
    """Eqs. (22) and (28) exactly as printed (eq. 28 optionally with its printed '−')."""
    c, s = np.cos, np.sin
    A12 = 2 * l12 * l15 * c(t15) - 2 * l9 * l12 * c(t9) + 2 * l8 * l12 * c(t8)
    B12 = 2 * l12 * l15 * s(t15) - 2 * l9 * l12 * s(t9) + 2 * l8 * l12 * s(t8)
    C12 = (l8**2 + l9**2 + l12**2 + l15**2 - l11**2 + 2 * l8 * l15 * c(t8 - t15)
           - 2 * l8 * l9 * c(t8 - t9) - 2 * l9 * l15 * c(t9 - t15))
    A11 = -2 * l8 * l11 * c(t8) + 2 * l9 * l11 * c(t9) - 2 * l11 * l15 * c(t15)
    B11 = -2 * l8 * l11 * s(t8) + 2 * l9 * l11 * s(t9) - 2 * l11 * l15 * s(t15)
    sgn = 1.0 if plus_fix else -1.0
    C11 = (l8**2 + l9**2 + l11**2 + l15**2 - l12**2 - 2 * l8 * l9 * c(t8 - t9)
           + sgn * 2 * l8 * l15 * c(t8 - t15) - 2 * l9 * l15 * c(t9 - t15))
    return (A12, B12, C12), (A11, B11, C11)


def test_paper_coefficients_and_the_eq28_sign_typo():
    rng = np.random.default_rng(3)
    O4, O8 = 0.12 * np.exp(5.1j), 0.10 * np.exp(3.6j)
    l8, l9, l11, l12 = 0.11, 0.15, 0.15, 0.14
    t8 = rng.uniform(0, 2 * np.pi, 50)
    t9 = rng.uniform(0, 2 * np.pi, 50)
    Q = O4 + l9 * np.exp(1j * t9)
    P = O8 + l8 * np.exp(1j * t8)
    g15 = O8 - O4
    l15, t15 = np.abs(g15), np.angle(g15)
    sol = fivebar_dyad(Q, l11, P, l12)
    ok = sol.assembled
    assert ok.sum() > 10
    (A12, B12, C12), (A11, B11, C11) = _paper_coefficients(l8, t8, l9, t9, l15, t15, l11, l12)
    res12 = A12 * np.cos(sol.theta12) + B12 * np.sin(sol.theta12) + C12
    res11 = A11 * np.cos(sol.theta11) + B11 * np.sin(sol.theta11) + C11
    assert np.max(np.abs(res12[ok])) < 1e-12
    assert np.max(np.abs(res11[ok])) < 1e-12
    # The radicands are the paper's Ā² + B̄² − C̄² and Â² + B̂² − Ĉ².
    np.testing.assert_allclose(sol.radicand12, A12**2 + B12**2 - C12**2, atol=1e-14)
    np.testing.assert_allclose(sol.radicand11, A11**2 + B11**2 - C11**2, atol=1e-14)
    # With eq. (28) as printed ("−") the θ11 solve does not close the loop.
    _, (a, b, c) = _paper_coefficients(l8, t8, l9, t9, l15, t15, l11, l12, plus_fix=False)
    rad = a * a + b * b - c * c
    with np.errstate(invalid="ignore"):
        t11 = 2 * np.arctan2(-b + np.sqrt(rad), c - a)
    miss = np.abs(Q + l11 * np.exp(1j * t11) - sol.P11)
    assert np.nanmax(miss[ok]) > 1e-3


def test_not_assemblable_gives_nan_and_negative_radicand_without_raising():
    Q = np.array([0.0, 0.0, 0.0])
    P = np.array([1.0, 0.05, 0.0])  # too far, too close, coincident
    sol = fivebar_dyad(Q, 0.2, P, 0.3)
    assert np.isnan(sol.theta11[:2]).all() and np.isnan(sol.theta12[:2]).all()
    assert np.isnan(sol.P11[:2]).all()
    assert (sol.radicand11[:2] < 0).all() and (sol.radicand12[:2] < 0).all()
    assert not sol.assembled[:2].any()
    assert not np.isfinite(sol.P11[2])  # coincident points: undefined, not an error


def test_inconsistent_signs_do_not_close():
    sol = fivebar_dyad(0.0, 0.2, 0.25 + 0.05j, 0.15, s11=1, s12=1)
    assert sol.assembled
    assert sol.closure > 1e-3


def test_broadcasting_shapes():
    Q = np.zeros((4, 1), dtype=complex)
    P = 0.2 + np.linspace(0, 0.05, 5)[None, :] * 1j
    sol = fivebar_dyad(Q, np.full((4, 1), 0.15), P, 0.12)
    assert sol.theta11.shape == (4, 5) and sol.P11.shape == (4, 5) and sol.Q.shape == (4, 5)
