"""The five-bar loop of seed 002 (eqs. 18–29): the RRR dyad between two moving points.

The leg's program closes the five-bar at P11 with the one RRR solver
(:func:`~mechsynth.kinematics.dyads.rrr`: Q → P11 = l11, P8 → P11 = l12); the
paper's raw angles θ11, θ12 come from the joints (:func:`legs.raw_angle`).  These
tests hold that against the paper's printed coefficients (eqs. 22 and 28, the
latter with the spec's sign fix).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.dyads import rrr
from mechsynth.kinematics.legs import half_angle_denominators, mirror, raw_angle
from mechsynth.kinematics.loops import circle_intersection

pytestmark = pytest.mark.filterwarnings("error")

coord = st.floats(-0.3, 0.3, allow_nan=False)
length = st.floats(0.02, 0.3, allow_nan=False)


def fivebar(Q, l11, P, l12, s11=1, s12=-1):
    """P11 (sign −s12: left of Q → P for the paper's s12 = −1) and the raw θ11, θ12."""
    Q = np.asarray(Q, dtype=complex)
    P = np.asarray(P, dtype=complex)
    x, y, rad = rrr((Q.real, Q.imag), (P.real, P.imag), l11, l12, float(-s12))
    P11 = x + 1j * y
    w = P - Q
    x12, x11 = half_angle_denominators((w.real, w.imag), l11, l12)
    t12 = raw_angle((P11 - P).real, (P11 - P).imag, x12)
    other = P11
    if s11 != -s12:  # θ11 of the other root: the mirrored joint
        mx, my = mirror((P11.real, P11.imag), (Q.real, Q.imag), (P.real, P.imag))
        other = mx + 1j * my
    t11 = raw_angle((other - Q).real, (other - Q).imag, x11)
    return P11, t11, t12, rad


@st.composite
def assemblable(draw):
    """Two points and two coupler lengths that close with margin."""
    Q = complex(draw(coord), draw(coord))
    l11 = draw(length)
    l12 = draw(length)
    lo, hi = abs(l11 - l12), l11 + l12
    frac = draw(st.floats(0.05, 0.95))
    dist = lo + frac * (hi - lo)
    phi = draw(st.floats(-np.pi, np.pi))
    return Q, l11, Q + dist * np.exp(1j * phi), l12


@settings(max_examples=150, deadline=None)
@given(assemblable())
def test_loop_closes_and_the_raw_angles_solve_the_paper_equations(case):
    Q, l11, P, l12 = case
    P11, t11, t12, rad = fivebar(Q, l11, P, l12)
    assert rad >= 0
    # Eq. (18): Q + l11·e^{jθ11} = P + l12·e^{jθ12}, each angle from its own root.
    assert abs(Q + l11 * np.exp(1j * t11) - P - l12 * np.exp(1j * t12)) < 1e-9
    assert abs(abs(P11 - Q) - l11) < 1e-12 and abs(abs(P11 - P) - l12) < 1e-12
    # The paper's "codo arriba" (s11 = +1, s12 = −1) is the joint left of Q → P.
    ref, _ = circle_intersection(Q, l11, P, l12, side=1)
    assert abs(P11 - ref) < 1e-12
    # The raw values of 2·atan2(−B + s·√(A² + B² − C²), C − A), eqs. (25), (29).
    w = P - Q
    ww = abs(w) ** 2
    for (a, b, c, s, t) in ((2 * l12 * w.real, 2 * l12 * w.imag, ww + l12**2 - l11**2, -1, t12),
                            (-2 * l11 * w.real, -2 * l11 * w.imag, ww + l11**2 - l12**2, 1, t11)):
        r = a * a + b * b - c * c
        if r > 1e-9:  # away from the half-angle pair's 0/0
            assert t == pytest.approx(2 * np.arctan2(-b + s * np.sqrt(r), c - a), abs=1e-9)
    assert -2 * np.pi < t11 <= 2 * np.pi and -2 * np.pi < t12 <= 2 * np.pi


@settings(max_examples=100, deadline=None)
@given(assemblable())
def test_other_branch_is_the_mirror_assembly(case):
    Q, l11, P, l12 = case
    P11, t11, t12, _ = fivebar(Q, l11, P, l12, s11=-1, s12=1)
    ref, _ = circle_intersection(Q, l11, P, l12, side=-1)
    assert abs(P11 - ref) < 1e-12
    assert abs(Q + l11 * np.exp(1j * t11) - P - l12 * np.exp(1j * t12)) < 1e-9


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
    with np.errstate(invalid="ignore"):
        P11, t11, t12, rad = fivebar(Q, l11, P, l12)
    ok = rad >= 0
    assert ok.sum() > 10
    (A12, B12, C12), (A11, B11, C11) = _paper_coefficients(l8, t8, l9, t9, l15, t15, l11, l12)
    res12 = A12 * np.cos(t12) + B12 * np.sin(t12) + C12
    res11 = A11 * np.cos(t11) + B11 * np.sin(t11) + C11
    assert np.max(np.abs(res12[ok])) < 1e-12
    assert np.max(np.abs(res11[ok])) < 1e-12
    # The dyad's radicand is the paper's Ā² + B̄² − C̄² (eq. 59 for the five-bar), and
    # Â² + B̂² − Ĉ² in exact arithmetic.
    np.testing.assert_allclose(rad, A12**2 + B12**2 - C12**2, atol=1e-14)
    np.testing.assert_allclose(rad, A11**2 + B11**2 - C11**2, atol=1e-14)
    # With eq. (28) as printed ("−") the θ11 solve does not close the loop.
    _, (a, b, c) = _paper_coefficients(l8, t8, l9, t9, l15, t15, l11, l12, plus_fix=False)
    r = a * a + b * b - c * c
    with np.errstate(invalid="ignore"):
        t11_printed = 2 * np.arctan2(-b + np.sqrt(r), c - a)
    miss = np.abs(Q + l11 * np.exp(1j * t11_printed) - P11)
    assert np.nanmax(miss[ok]) > 1e-3


def test_not_assemblable_gives_nan_and_negative_radicand_without_raising():
    Q = np.array([0.0, 0.0, 0.0])
    P = np.array([1.0, 0.05, 0.0])  # too far, too close, coincident
    P11, t11, t12, rad = fivebar(Q, 0.2, P, 0.3)
    assert np.isnan(t11[:2]).all() and np.isnan(t12[:2]).all() and np.isnan(P11[:2]).all()
    assert (rad[:2] < 0).all()
    assert not np.isfinite(P11[2])  # coincident points: undefined, not an error


def test_inconsistent_signs_do_not_close():
    Q, P = 0.0, 0.25 + 0.05j
    _, t11, t12, rad = fivebar(Q, 0.2, P, 0.15, s11=1, s12=1)
    assert rad >= 0
    assert abs(Q + 0.2 * np.exp(1j * t11) - P - 0.15 * np.exp(1j * t12)) > 1e-3


def test_broadcasting_shapes():
    Q = np.zeros((4, 1), dtype=complex)
    P = 0.2 + np.linspace(0, 0.05, 5)[None, :] * 1j
    P11, t11, t12, rad = fivebar(Q, np.full((4, 1), 0.15), P, 0.12)
    assert t11.shape == t12.shape == (4, 5) and P11.shape == (4, 5) and rad.shape == (4, 5)
