"""Tests of problems.knee_suite: the knee suite of issue 12, on hand-computed knees.

* a single-axis knee (the ICR at the axle): α equals the alignment offset at
  every flexion, the ICR height is zero and so is the shortening gain;
* a symmetric four-bar whose ICR lies exactly on the TKA line at 0°;
* an envelope that just fits (and one 0.01 mm too small);
* every error message of the settings;
* invariants (hypothesis): a single-axis knee of any size and alignment; the
  metrics do not change when the whole mechanism is moved or turned with its
  leg; the ICR from the velocities is the intersection of the four-bar's links.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.compile import Program
from mechsynth.kinematics.library import load_linkage
from mechsynth.kinematics.linkage import linkage_from_dict
from mechsynth.problems.knee import line_icr
from mechsynth.problems.knee_suite import (
    LIMITS,
    Envelope,
    GaitTrajectory,
    KneeSuiteSettings,
    SuiteError,
    knee_suite,
)

TWO_PI = 2 * math.pi


def single_axis(length: float = 420.0) -> Program:
    """A single-axis knee: the thigh O-B turns about the axle O of the shank (ground O-R)."""
    return linkage_from_dict({
        "linkage": {"name": "single_axis", "input_range": [0.0, TWO_PI]},
        "units": {"length": "mm"},
        "variables": {"L": {"kind": "length", "bounds": [1.0, 1000.0], "default": length}},
        "joints": {"O": {"ground": [0.0, 0.0]},
                   "R": {"ground": {"from": "O", "length": 10.0, "angle": 0.0}},
                   "B": {"crank": {"pivot": "O", "length": "L"}}},
        "links": {"ground": ["O", "R"], "thigh": ["O", "B"]},
    }).compile()


def trapezoid(w: float = 20.0, w2: float = 10.0, h: float = 30.0) -> tuple[Program, Any, float]:
    """The library four-bar as a symmetric knee: pivots A = (-w, 0), D = (w, 0) on the
    shank, thigh = coupler B = (-w2, h), C = (w2, h); its ICR at extension is on x = 0."""
    prog = load_linkage("fourbar").compile()
    r2 = math.hypot(w - w2, h)
    x = prog.design(x0=-w, y0=0.0, theta0=0.0, r1=2 * w, r2=r2, r3=2 * w2, r4=r2,
                    rcx=0.0, rcy=0.0)
    q_ext = math.atan2(h, w - w2)
    return prog, x, q_ext


SUITE_SA = dict(thigh_link="thigh", knee_reference="O")


# ---------------------------------------------------------------- hand-computed
@pytest.mark.parametrize("offset", [0.0, 12.5, -7.0])
def test_single_axis_alpha_is_the_offset_and_no_gain(offset: float) -> None:
    prog = single_axis()
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "alignment_offset_mm": offset})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    ok = r.valid[0]
    assert ok.sum() == r.flexion_deg.size  # a full turn: flexion to the cap
    assert r.max_flexion_deg[0] == pytest.approx(180.0, abs=1e-6)
    assert LIMITS[r.limit[0]] == "flexion cap"
    np.testing.assert_allclose(r.alpha[0], offset, atol=1e-9)
    np.testing.assert_allclose(r.height[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(r.gain[0], 0.0, atol=1e-9)
    # hip to toe of a single-axis knee: |toe - K - e^{jφ}(hip0 - K)|
    toe = r.toe[0]
    hip0 = r.hip0[0]
    expect = np.abs(toe - np.exp(1j * np.radians(r.flexion_deg)) * hip0)
    np.testing.assert_allclose(r.hip_toe[0], expect, rtol=1e-12)
    summ = r.summary()
    assert summ["alpha_0_mm"][0] == pytest.approx(offset, abs=1e-9)
    assert summ["iso_lever_arm_mm"][0] == pytest.approx(offset, abs=1e-9)


def test_single_axis_flexion_grid_is_exact() -> None:
    prog = single_axis()
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                   KneeSuiteSettings.from_mapping(SUITE_SA))
    # B = L e^{j(90° + φ)}: the thigh's angle is the flexion
    assert r.joints is None
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                   KneeSuiteSettings.from_mapping(SUITE_SA), keep_joints=True)
    assert r.joints is not None
    b = r.joints["B"][0]
    np.testing.assert_allclose(np.angle(b * np.exp(-0.5j * math.pi)),
                               np.radians(np.minimum(r.flexion_deg, 179.999999)), atol=1e-6)


def test_flexion_sign_flips_the_anterior_direction() -> None:
    prog = single_axis()
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "flexion_sign": -1})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    assert r.anterior == pytest.approx(-1.0)  # hip goes posterior = +x when flexing clockwise
    assert r.direction[0] == -1.0
    assert r.max_flexion_deg[0] == pytest.approx(180.0)


def test_fourbar_icr_on_the_tka_line_at_extension() -> None:
    prog, x, q = trapezoid()
    s = KneeSuiteSettings.from_mapping({"thigh_link": "coupler"})
    r = knee_suite(prog, x[None, :], q, s)
    # lines AB and DC meet on x = 0 at y = h·w/(w − w2) = 60
    assert r.knee_ref[0] == pytest.approx(0.0, abs=1e-12)
    assert r.icr[0, 0].real == pytest.approx(0.0, abs=1e-9)
    assert r.icr[0, 0].imag == pytest.approx(60.0, rel=1e-9)
    assert r.alpha[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert r.height[0, 0] == pytest.approx(60.0, rel=1e-9)
    assert abs(r.alpha[0, 5]) > 1.0  # the ICR leaves the line as the knee flexes
    assert r.max_flexion_deg[0] > 5.0


def test_envelope_that_just_fits() -> None:
    L = 100.0
    prog = single_axis(L)
    base = {**SUITE_SA, "envelope_flexion_deg": 90.0}
    # over 0–90°: B sweeps anterior [-L, 0], proximal [0, L]; R = (10, 0); O = (0, 0)
    exact = {"rectangle": {"anterior": [-L, 10.0], "proximal": [0.0, L]}}
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                   KneeSuiteSettings.from_mapping({**base, "envelope": exact}))
    np.testing.assert_allclose(r.env_box[0], [-L, 10.0, 0.0, L], atol=1e-9)
    assert r.env_fit[0] == pytest.approx(0.0, abs=1e-9)
    assert r.env_fit[0] <= 1e-9
    small = {"rectangle": {"anterior": [-L, 10.0], "proximal": [0.0, L - 0.01]}}
    r2 = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                    KneeSuiteSettings.from_mapping({**base, "envelope": small}))
    assert r2.env_fit[0] == pytest.approx(0.01, abs=1e-9)
    poly = {"polygon": [[-L, 0.0], [10.0, 0.0], [10.0, L], [-L, L]]}
    r3 = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                    KneeSuiteSettings.from_mapping({**base, "envelope": poly}))
    assert r3.env_fit[0] == pytest.approx(0.0, abs=1e-9)
    s = r.summary()
    assert s["envelope_above_mm"][0] == pytest.approx(L)
    assert s["envelope_below_mm"][0] == pytest.approx(0.0, abs=1e-9)
    assert s["system_height_mm"][0] == pytest.approx(L)


def test_polygon_signed_distance() -> None:
    env = Envelope.from_mapping({"polygon": [[0, 0], [10, 0], [10, 10], [0, 10]]}, "t")
    d = env.signed_distance(np.array([5.0, 12.0, 10.0]), np.array([5.0, 5.0, 10.0]))
    np.testing.assert_allclose(d, [-5.0, 2.0, 0.0], atol=1e-12)


def test_zone_margins_by_hand() -> None:
    """No hip moment: the heel line runs heel → hip; a point on it has zero heel margin."""
    prog = single_axis()
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "hip_moment_Nm": 0.0})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    # the ICR (the axle, K) against the heel → hip line, by hand at 0° flexion
    heel, hip = r.heel[0], r.hip0[0]
    e = (hip - heel) / abs(hip - heel)
    post = ((0.0 - heel) * np.conj(e)).imag  # sign +1: posterior distance
    assert r.heel_margin[0, 0] == pytest.approx(post, abs=1e-9)
    # the heel lies behind the TKA line, so heel -> hip passes behind an axle on the TKA
    # line: at heel contact the load flexes such a knee (margin < 0) unless the hip acts
    assert post < 0
    # with a hip moment the heel line moves anterior: the margin grows by about M/W
    s2 = KneeSuiteSettings.from_mapping({**SUITE_SA, "hip_moment_Nm": 30.0})
    r2 = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s2)
    assert r2.heel_margin[0, 0] > r.heel_margin[0, 0]
    assert s2.moment_arm == pytest.approx(1000 * 30.0 / (s2.body_mass_kg * 9.80665))


def test_anthropometric_defaults() -> None:
    s = KneeSuiteSettings()
    assert s.body_height_mm == 1741.0 and s.body_mass_kg == 73.0
    assert s.thigh == pytest.approx(0.2425 * 1741.0)
    assert s.shank == pytest.approx(0.2493 * 1741.0)
    assert s.foot == pytest.approx(0.1482 * 1741.0)
    assert s.ankle_height == pytest.approx(0.039 * 1741.0)
    s2 = KneeSuiteSettings.from_mapping({"body_height_mm": 1800.0, "thigh_mm": 400.0})
    assert s2.thigh == 400.0 and s2.shank == pytest.approx(0.2493 * 1800.0)
    back = KneeSuiteSettings.from_mapping(s2.to_dict())
    assert back.to_dict() == s2.to_dict()


def test_toe_clearance_standing_is_zero_and_single_axis_matches() -> None:
    prog = single_axis()
    gait = {"cycle_pct": [0.0, 60.0, 70.0, 80.0], "hip_flexion_deg": [0.0, 0.0, 20.0, 25.0],
            "knee_flexion_deg": [0.0, 0.0, 55.0, 30.0], "swing_from_pct": 60.0,
            "source": "hand-made test trajectory"}
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": gait})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    assert r.toe_clearance is not None and r.toe_clearance_single is not None
    assert r.toe_clearance[0, 0] == pytest.approx(0.0, abs=1e-9)  # standing: toe on the floor
    # a single-axis knee at K: both computations agree
    np.testing.assert_allclose(r.toe_clearance[0], r.toe_clearance_single[0], atol=1e-9)
    # by hand at 70 %: hip at the standing height, thigh 20° forward, knee 55°
    hh = ((r.hip0[0] - r.heel[0]) * np.conj(r.proximal)).real
    g = math.radians(20.0 - 55.0)
    v = r.toe[0] - np.exp(1j * math.radians(55.0)) * r.hip0[0]  # toe - hip(φ), anatomical
    z = hh + (np.exp(1j * g) * (v.real + 1j * v.imag)).imag
    assert r.toe_clearance[0, 2] == pytest.approx(z, abs=1e-6)
    assert r.toe_clearance_min is not None
    assert r.toe_clearance_min[0] == pytest.approx(r.toe_clearance[0, 1:].min())


def test_trajectory_beyond_the_flexion_is_nan() -> None:
    prog = single_axis()
    gait = {"cycle_pct": [60.0, 70.0], "hip_flexion_deg": [0.0, 10.0],
            "knee_flexion_deg": [10.0, 60.0], "source": "test"}
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": gait, "flexion_cap_deg": 30.0})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    assert r.toe_clearance is not None and math.isnan(r.toe_clearance[0, 1])
    assert r.toe_clearance_min is not None and math.isnan(r.toe_clearance_min[0])


def test_not_assembled_in_extension() -> None:
    prog, x, q = trapezoid()
    x = x.copy()
    x[prog.columns.index("r3")] = 500.0  # the loop cannot close
    r = knee_suite(prog, x[None, :], q, KneeSuiteSettings.from_mapping({"thigh_link": "coupler"}))
    assert LIMITS[r.limit[0]] == "not assembled in extension"
    assert math.isnan(r.max_flexion_deg[0])
    assert not r.valid.any()
    assert all(math.isnan(v[0]) for k, v in r.summary().items() if k != "envelope_outside_mm")


def test_no_warning_escapes(recwarn: pytest.WarningsRecorder) -> None:
    prog = load_linkage("watt1_knee").compile()
    X = np.random.default_rng(3).uniform(prog.lower, prog.upper, size=(40, prog.dim))
    r = knee_suite(prog, X, np.random.default_rng(4).uniform(0, TWO_PI, 40),
                   KneeSuiteSettings(envelope=Envelope.from_mapping(
                       {"rectangle": {"anterior": [-40, 40], "proximal": [-80, 20]}}, "t")))
    r.summary()
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


# ---------------------------------------------------------------- error messages
BAD = [
    ({"body_height_mm": -1}, "'body_height_mm' must be a positive number"),
    ({"body_mass_kg": "heavy"}, "'body_mass_kg' must be a positive number"),
    ({"thigh_mm": 0}, "'thigh_mm' must be a positive number"),
    ({"heel_mm": -3}, "'heel_mm' must be a number >= 0"),
    ({"hip_moment_Nm": math.nan}, "'hip_moment_Nm' must be a number >= 0"),
    ({"alignment_offset_mm": 900}, "'alignment_offset_mm' must be a number in [-500, 500]"),
    ({"proximal_deg": True}, "'proximal_deg' must be a number in [-360, 360]"),
    ({"knee_reference": 3}, "'knee_reference' must be 'shank', a joint's name or a point"),
    ({"thigh_link": ""}, "'thigh_link' must be a link's name"),
    ({"flexion_sign": 0}, "'flexion_sign' must be +1 or -1"),
    ({"flexion_step_deg": 0.0}, "'flexion_step_deg' must be a number in [0.05, 10]"),
    ({"flexion_cap_deg": 200}, "'flexion_cap_deg' must be a number in [10, 180]"),
    ({"input_samples": 10}, "'input_samples' must be an integer in [36, 7200]"),
    ({"transmission_bound_deg": [100, 50]}, "'transmission_bound_deg' must be [from, to]"),
    ({"stance_deg": [10, 5]}, "'stance_deg' must be increasing flexions"),
    ({"swing_flexion_deg": -1}, "'swing_flexion_deg' must be a number in [0, 180]"),
    ({"stability_range_deg": [5]}, "'stability_range_deg' must be [from, to]"),
    ({"activities_deg": {}}, "'activities_deg' must be a table"),
    ({"activities_deg": {"run": 500}}, "'activities_deg.run' must be a number in [0, 180]"),
    ({"envelope": {"circle": 3}}, "'envelope' must be {rectangle"),
    ({"envelope": {"rectangle": {"anterior": [1, 0], "proximal": [0, 1]}}},
     "'anterior' must be [from, to]"),
    ({"envelope": {"polygon": [[0, 0], [1, 1]]}}, "'polygon' must be at least three"),
    ({"envelope": {"polygon": [[0, 0], [1, 1], [2, 2]]}}, "'polygon' has no area"),
    ({"load_line_offsets_mm": 3}, "'load_line_offsets_mm' must be [at knee level"),
    ({"gait": [1, 2]}, "'gait' must be a table"),
    ({"gait": {"cycle_pct": [0, 1]}}, "'gait' needs 'hip_flexion_deg'"),
    ({"gait": {"cycle_pct": [0, 1], "hip_flexion_deg": [0, 1], "knee_flexion_deg": [0, 1],
               "source": "x", "speed": 1}}, "'gait' has unknown key 'speed'"),
    ({"gait": {"cycle_pct": [1, 0], "hip_flexion_deg": [0, 1], "knee_flexion_deg": [0, 1],
               "source": "x"}}, "'cycle_pct' must increase strictly"),
    ({"gait": {"cycle_pct": [0, 1], "hip_flexion_deg": [0, 1, 2], "knee_flexion_deg": [0, 1],
               "source": "x"}}, "'hip_flexion_deg' has 3 values"),
    ({"gait": {"cycle_pct": [0, 1], "hip_flexion_deg": [0, 1], "knee_flexion_deg": [0, 1],
               "source": " "}}, "'source' must name where the trajectory comes from"),
    ({"gait": {"cycle_pct": [0, 50], "hip_flexion_deg": [0, 1], "knee_flexion_deg": [0, 1],
               "source": "x", "swing_from_pct": 70}}, "no sample at or after swing_from_pct"),
    ({"gait": {"cycle_pct": [0, 1], "hip_flexion_deg": [0, 1], "knee_flexion_deg": [0, 200],
               "source": "x"}}, "'knee_flexion_deg' must lie within [-30, 180]"),
    ({"speed": 1}, "unknown key 'speed'"),
    ({"envelope_flexion_deg": 150, "flexion_cap_deg": 120}, "exceeds 'flexion_cap_deg'"),
    ({"zone_range_deg": [0, 150], "flexion_cap_deg": 120}, "ends beyond 'flexion_cap_deg'"),
]


@pytest.mark.parametrize(("bad", "message"), BAD, ids=[m[:30] for _, m in BAD])
def test_setting_errors(bad: dict[str, Any], message: str) -> None:
    with pytest.raises(SuiteError) as e:
        KneeSuiteSettings.from_mapping(bad)
    assert message in str(e.value)
    assert str(e.value).startswith("knee: setting 'suite'")


def test_settings_not_a_table() -> None:
    with pytest.raises(SuiteError, match="must be a table of settings"):
        KneeSuiteSettings.from_mapping([1, 2])  # type: ignore[arg-type]


def test_unknown_links_and_joints() -> None:
    prog = single_axis()
    with pytest.raises(SuiteError, match="'thigh_link' = 'coupler' is not a link"):
        knee_suite(prog, prog.default_design()[None, :], 0.0, KneeSuiteSettings(
            thigh_link="coupler"))
    with pytest.raises(SuiteError, match="'knee_reference' = 'Z' is neither"):
        knee_suite(prog, prog.default_design()[None, :], 0.0, KneeSuiteSettings(
            thigh_link="thigh", knee_reference="Z"))


def test_gait_from_mapping_round_trip() -> None:
    g = GaitTrajectory.from_mapping({"cycle_pct": [0, 60, 80], "hip_flexion_deg": [0, 5, 20],
                                     "knee_flexion_deg": [0, 40, 60], "source": "s",
                                     "hip_height_mm": [900, 900, 905]}, "t")
    assert GaitTrajectory.from_mapping(g.to_dict(), "t").to_dict() == g.to_dict()


def test_normative_gait_schwartz2008() -> None:
    from mechsynth.problems.gait_data import SCHWARTZ2008_FREE, schwartz2008

    g = GaitTrajectory.from_mapping("schwartz2008", "t")
    t = schwartz2008()
    assert len(SCHWARTZ2008_FREE) == 51
    np.testing.assert_array_equal(g.cycle_pct, np.arange(0.0, 101.0, 2.0))
    # the published curve's landmarks (Schwartz et al. 2008, free speed, means)
    k = g.knee_flexion_deg
    assert k.max() == 59.1317 and g.cycle_pct[k.argmax()] == 72.0  # peak swing flexion
    stance = g.cycle_pct <= 30
    assert k[stance].max() == 19.2943 and g.cycle_pct[stance][k[stance].argmax()] == 12.0
    # thigh inclination = hip flexion (to the pelvis) - anterior pelvic tilt
    np.testing.assert_array_equal(g.hip_flexion_deg, t["hip_flexion_deg"] - t["pelvic_tilt_deg"])
    assert g.swing_from_pct == 60.0 and "Schwartz" in g.source and g.hip_height_mm is None
    assert g.to_dict() == "schwartz2008"
    np.testing.assert_array_equal(GaitTrajectory.from_mapping(g.to_dict(), "t")
                                  .knee_flexion_deg, k)
    with pytest.raises(SuiteError, match="normative trajectory \\(schwartz2008\\)"):
        GaitTrajectory.from_mapping("winter", "t")


def test_named_gait_equals_the_same_table_given_by_hand() -> None:
    from mechsynth.problems.knee import KneeProblem

    g = GaitTrajectory.normative("schwartz2008")
    table = {"cycle_pct": g.cycle_pct.tolist(), "hip_flexion_deg": g.hip_flexion_deg.tolist(),
             "knee_flexion_deg": g.knee_flexion_deg.tolist(), "swing_from_pct": 60.0,
             "source": "typed in"}
    rng = np.random.default_rng(2)
    a = KneeProblem(suite={"gait": "schwartz2008"}, objective="toe_clearance")
    b = KneeProblem(suite={"gait": table}, objective="toe_clearance")
    X = a.lower + rng.random((200, a.dim)) * (a.upper - a.lower)
    np.testing.assert_array_equal(a.evaluate(X).f, b.evaluate(X).f)
    assert a.settings()["suite"] == {"gait": "schwartz2008"}
    assert KneeProblem(**a.settings()).settings() == a.settings()


# ---------------------------------------------------------------- properties
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(L=st.floats(50.0, 600.0), offset=st.floats(-50.0, 50.0),
       proximal=st.floats(-180.0, 180.0), sign=st.sampled_from([1, -1]),
       height=st.floats(1400.0, 2000.0))
@example(L=50.0, offset=0.0, proximal=-49.875, sign=-1, height=1400.0)  # cap a few ulps over
def test_property_single_axis(L: float, offset: float, proximal: float, sign: int,
                              height: float) -> None:
    prog = single_axis(L)
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "alignment_offset_mm": offset,
                                        "proximal_deg": proximal, "flexion_sign": sign,
                                        "body_height_mm": height, "flexion_step_deg": 5.0})
    # full extension: the thigh along the proximal axis
    r = knee_suite(prog, prog.design(L=L)[None, :], math.radians(proximal), s)
    assert r.valid[0].all()
    np.testing.assert_allclose(r.alpha[0], offset, atol=1e-8)
    np.testing.assert_allclose(r.height[0], 0.0, atol=1e-8)
    np.testing.assert_allclose(r.gain[0], 0.0, atol=1e-8)
    np.testing.assert_allclose(np.abs(r.hip[0] - r.knee_ref[0]),
                               abs(r.hip0[0] - r.knee_ref[0]), rtol=1e-12)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dx=st.floats(-100.0, 100.0), dy=st.floats(-100.0, 100.0), turn=st.floats(-3.0, 3.0),
       w2=st.floats(4.0, 14.0), h=st.floats(20.0, 45.0))
def test_property_rigid_motion_invariance(dx: float, dy: float, turn: float, w2: float,
                                          h: float) -> None:
    """Moving and turning the whole knee with its leg changes no anatomical metric."""
    prog, x, q = trapezoid(20.0, w2, h)
    base = {"thigh_link": "coupler", "flexion_step_deg": 5.0, "input_samples": 180,
            "transmission_bound_deg": None, "gait": GAIT_TABLE}
    r0 = knee_suite(prog, x[None, :], q, KneeSuiteSettings.from_mapping(base))
    x1 = x.copy()
    c = prog.columns
    z = complex(-20.0, 0.0) * np.exp(1j * turn) + complex(dx, dy)
    x1[c.index("x0")], x1[c.index("y0")] = z.real, z.imag
    x1[c.index("theta0")] = turn % TWO_PI
    r1 = knee_suite(prog, x1[None, :], q + turn, KneeSuiteSettings.from_mapping(
        {**base, "proximal_deg": 90.0 + math.degrees(turn)}))
    assert r1.max_flexion_deg[0] == pytest.approx(r0.max_flexion_deg[0], abs=1e-6)
    ok = r0.valid[0] & r1.valid[0]
    for name in ("alpha", "height", "zone_margin", "gain", "hip_toe"):
        np.testing.assert_allclose(getattr(r1, name)[0][ok], getattr(r0, name)[0][ok],
                                   atol=1e-6, err_msg=name)
    assert r0.gait_offset is not None and r1.gait_offset is not None
    np.testing.assert_allclose(r1.gait_offset[0], r0.gait_offset[0], atol=1e-6)
    np.testing.assert_allclose(r1.env_box[0], r0.env_box[0], atol=1e-6)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(w2=st.floats(4.0, 16.0), h=st.floats(15.0, 50.0), w=st.floats(18.0, 30.0))
def test_property_icr_is_the_links_intersection(w2: float, h: float, w: float) -> None:
    prog, x, q = trapezoid(w, w2, h)
    s = KneeSuiteSettings.from_mapping({"thigh_link": "coupler", "flexion_step_deg": 5.0,
                                        "transmission_bound_deg": None, "input_samples": 180})
    r = knee_suite(prog, x[None, :], q, s, keep_joints=True)
    assert r.joints is not None
    ok = r.valid[0]
    J = r.joints
    px, py, _ = line_icr(J["A"].real, J["A"].imag, J["B"].real, J["B"].imag, J["C"].real,
                         J["C"].imag, J["D"].real, J["D"].imag)
    fin = ok & np.isfinite(px[0]) & (np.abs(px[0] + 1j * py[0]) < 1e5)
    np.testing.assert_allclose(r.icr[0][fin], (px[0] + 1j * py[0])[fin], rtol=1e-7, atol=1e-6)


# ------------------------------------------------------------ the gait's load lines
def _posterior_of_line(p: complex, a: complex, b: complex) -> float:
    """Distance of p from the line a → b, on the posterior (−x) side positive, by hand."""
    ex, ey = (b - a).real, (b - a).imag
    n = math.hypot(ex, ey)
    # for a line running upward (ey > 0) the posterior normal is e turned by +90°: (−ey, ex)
    return ((p - a).real * -ey + (p - a).imag * ex) / n


GAIT_TABLE = {"cycle_pct": [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0],
              "hip_flexion_deg": [25.0, 20.0, 10.0, 0.0, -10.0, -12.0, -5.0, 20.0],
              "knee_flexion_deg": [0.0, 12.0, 15.0, 8.0, 4.0, 20.0, 40.0, 60.0],
              "swing_from_pct": 60.0, "source": "hand-made test trajectory"}


@pytest.mark.parametrize("offset", [0.0, 15.0])
def test_single_axis_load_line_offsets_by_hand(offset: float) -> None:
    """A single-axis knee: its ICR is the axle K; the hip turns about K by the flexion,
    the contact is the heel while thigh − knee ≥ 0 and the toe after."""
    prog = single_axis()
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": GAIT_TABLE,
                                        "alignment_offset_mm": offset})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    assert r.gait_offset is not None and r.gait_rms is not None
    assert r.gait_heel_contact is not None and r.gait_flexion_deg is not None
    stance = np.array(GAIT_TABLE["cycle_pct"]) < 60.0
    np.testing.assert_array_equal(r.gait_cycle_pct, np.array(GAIT_TABLE["cycle_pct"])[stance])
    hipf = np.array(GAIT_TABLE["hip_flexion_deg"])[stance]
    knee = np.array(GAIT_TABLE["knee_flexion_deg"])[stance]
    np.testing.assert_array_equal(r.gait_heel_contact, hipf - knee >= 0.0)
    K, hip0, heel, toe = complex(r.knee_ref[0]), r.hip0[0], r.heel[0], r.toe[0]
    expect = []
    for h, k in zip(hipf, knee, strict=True):
        hip = K + np.exp(1j * math.radians(k)) * (hip0 - K)
        c = heel if h - k >= 0.0 else toe
        expect.append(_posterior_of_line(K, c, hip))
    np.testing.assert_allclose(r.gait_offset[0], expect, atol=1e-7)
    np.testing.assert_allclose(r.gait_icr[0], K, atol=1e-7)
    assert r.gait_rms[0] == pytest.approx(math.sqrt(np.mean(np.square(expect))), rel=1e-9)
    # a margin shifts what the RMS is taken from
    s2 = KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": GAIT_TABLE,
                                         "alignment_offset_mm": offset, "gait_margin_mm": 7.0})
    r2 = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s2)
    assert r2.gait_rms is not None
    assert r2.gait_rms[0] == pytest.approx(
        math.sqrt(np.mean(np.square(np.array(expect) - 7.0))), rel=1e-9)
    summ = r.summary()
    assert summ["gait_rms_mm"][0] == r.gait_rms[0]
    assert summ["gait_offset_min_mm"][0] == pytest.approx(min(expect), abs=1e-7)
    assert summ["gait_offset_max_mm"][0] == pytest.approx(max(expect), abs=1e-7)


def test_load_lines_beyond_the_flexion_are_nan() -> None:
    prog = single_axis()
    s = KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": GAIT_TABLE, "flexion_cap_deg": 18.0})
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2, s)
    assert r.gait_offset is not None and r.gait_rms is not None
    reach = r.gait_flexion_deg <= 18.0
    assert np.isfinite(r.gait_offset[0][reach]).all() and np.isnan(r.gait_offset[0][~reach]).all()
    assert math.isnan(r.gait_rms[0]) and math.isnan(r.summary()["gait_offset_min_mm"][0])


def test_hyperextension_in_stance_is_read_at_the_extension_stop() -> None:
    prog = single_axis()
    gait = {**GAIT_TABLE, "knee_flexion_deg": [-4.0, *GAIT_TABLE["knee_flexion_deg"][1:]]}
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                   KneeSuiteSettings.from_mapping({**SUITE_SA, "gait": gait}))
    assert r.gait_offset is not None and r.gait_flexion_deg is not None
    assert r.gait_flexion_deg[0] == 0.0 and np.isfinite(r.gait_offset[0]).all()
    # the shank is inclined as the knee on its stop: thigh 25° − 0° > 0, heel
    assert r.gait_heel_contact is not None and r.gait_heel_contact[0]


def test_no_gait_no_load_lines() -> None:
    prog = single_axis()
    r = knee_suite(prog, prog.default_design()[None, :], math.pi / 2,
                   KneeSuiteSettings.from_mapping(SUITE_SA))
    assert r.gait_offset is None and r.gait_rms is None
    assert "gait_rms_mm" not in r.summary()


def test_four_bar_load_lines_at_grid_flexions_match_the_grid() -> None:
    """At a flexion on the suite's grid, the gait's ICR and hip are the grid's: the exact
    inputs of the stance samples and of the grid come from one mapping."""
    prog, x, q = trapezoid(20.0, 9.0, 32.0)
    gait = {"cycle_pct": [0.0, 10.0, 20.0, 50.0], "hip_flexion_deg": [20.0, 10.0, -5.0, 0.0],
            "knee_flexion_deg": [5.0, 10.0, 15.0, 30.0], "swing_from_pct": 40.0,
            "source": "test"}
    s = KneeSuiteSettings.from_mapping({"thigh_link": "coupler", "gait": gait,
                                        "transmission_bound_deg": None})
    r = knee_suite(prog, x[None, :], q, s)
    assert r.gait_icr is not None and r.gait_hip is not None and r.gait_offset is not None
    cols = [5, 10, 15]
    np.testing.assert_allclose(r.gait_icr[0], r.icr[0, cols], rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(r.gait_hip[0], r.hip[0, cols], rtol=1e-9, atol=1e-9)
    # the heel line's offset at 5° equals the zone's heel margin without a hip moment
    s0 = KneeSuiteSettings.from_mapping({"thigh_link": "coupler", "gait": gait,
                                         "transmission_bound_deg": None, "hip_moment_Nm": 0.0})
    r0 = knee_suite(prog, x[None, :], q, s0)
    assert r0.gait_offset is not None
    assert r0.gait_offset[0, 0] == pytest.approx(r0.heel_margin[0, 5], abs=1e-7)
    # and the toe line's (γ = −20° at 15°) is minus the zone's toe margin
    assert r0.gait_offset[0, 2] == pytest.approx(-r0.toe_margin[0, 15], abs=1e-7)


@pytest.mark.parametrize(("name", "thigh", "q_ext"), [("watt2", "coupler2", 2.0),
                                                     ("stephenson3", "EG", 2.0),
                                                     ("stephenson1", "HG", 1.0)])
def test_six_bar_knees_of_the_library(name: str, thigh: str, q_ext: float) -> None:
    """The suite reads any knee description: on Watt II and Stephenson six-bars of the
    library, the ICR over flexion is the pole of the thigh's displacement between two
    near flexions (perpendicular bisectors of two of its joints), α and the height are
    its offsets from the TKA line, and the load lines' offsets are the zone's margins."""
    prog = load_linkage(name).compile()
    x = prog.default_design()[None, :]
    gait = {"cycle_pct": [0.0, 10.0, 70.0], "hip_flexion_deg": [20.0, -10.0, 15.0],
            "knee_flexion_deg": [3.0, 6.0, 50.0], "swing_from_pct": 50.0, "source": "test"}
    s = KneeSuiteSettings.from_mapping({"thigh_link": thigh, "transmission_bound_deg": None,
                                        "flexion_step_deg": 0.05, "flexion_cap_deg": 10.0,
                                        "zone_range_deg": [0.0, 10.0],
                                        "hip_moment_Nm": 0.0, "gait": gait})
    r = knee_suite(prog, x, q_ext, s, keep_joints=True)
    assert r.max_flexion_deg[0] > 8.0 and r.joints is not None
    j1, j2 = prog.links[thigh][:2]
    a1, a2 = r.joints[j1][0], r.joints[j2][0]
    ok = r.valid[0][:-1] & r.valid[0][1:]
    cols = np.flatnonzero(ok)[::10]

    def pole(p: complex, q: complex, u: complex, v: complex) -> complex:
        # the point equidistant from p, q and from u, v (perpendicular bisectors)
        A = np.array([[(q - p).real, (q - p).imag], [(v - u).real, (v - u).imag]])
        b = np.array([(abs(q) ** 2 - abs(p) ** 2) / 2, (abs(v) ** 2 - abs(u) ** 2) / 2])
        z = np.linalg.solve(A, b)
        return complex(z[0], z[1])

    for j in cols:
        fd = pole(a1[j], a1[j + 1], a2[j], a2[j + 1])
        mid = 0.5 * (r.icr[0, j] + r.icr[0, j + 1])
        scale = max(1.0, abs(mid - a1[j]))
        assert abs(fd - mid) < 1e-3 * scale, (j, fd, mid)
    # α: the ICR's posterior offset from the TKA line, height above K
    k = r.icr[0] - r.knee_ref[0]
    np.testing.assert_allclose(r.alpha[0], (-(k * np.conj(r.anterior)).real
                                            + s.alignment_offset_mm), atol=1e-9)
    np.testing.assert_allclose(r.height[0], (k * np.conj(r.proximal)).real, atol=1e-9)
    # stance: 3° with the heel on the floor, 6° with the toe (γ = −16°)
    assert r.gait_offset is not None
    c3, c6 = round(3.0 / 0.05), round(6.0 / 0.05)
    assert r.gait_offset[0, 0] == pytest.approx(r.heel_margin[0, c3], abs=1e-6)
    assert r.gait_offset[0, 1] == pytest.approx(-r.toe_margin[0, c6], abs=1e-6)
