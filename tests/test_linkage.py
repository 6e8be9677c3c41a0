"""Linkage descriptions and compiled programs against the hand-written kinematics."""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mechsynth.kinematics.compile import compile_linkage
from mechsynth.kinematics.fourbar import (
    coupler_point,
    fourbar_pose,
    icr,
    transmission_angle,
)
from mechsynth.kinematics.legs import eightbar_pose
from mechsynth.kinematics.library import LIBRARY_DIR, load_linkage
from mechsynth.kinematics.linkage import (
    LinkageBuilder,
    LinkageError,
    linkage_from_dict,
    linkage_from_json,
    linkage_from_toml,
    read_linkage,
)
from mechsynth.kinematics.watt1 import Watt1Links, watt1_pose
from mechsynth.problems.biped_data import TABLE6

pytestmark = pytest.mark.filterwarnings("error")

TWO_PI = 2 * np.pi


def _fourbar_dict() -> dict:
    with (LIBRARY_DIR / "fourbar.toml").open("rb") as fh:
        return tomllib.load(fh)


def _fourbar_population(prog, n, rng, origin=True):
    cols = {
        "x0": rng.uniform(-3, 3, n) if origin else np.zeros(n),
        "y0": rng.uniform(-3, 3, n) if origin else np.zeros(n),
        "theta0": rng.uniform(-4, 4, n),
        "r1": rng.uniform(0.5, 2, n),
        "r2": rng.uniform(0.1, 0.6, n),
        "r3": rng.uniform(0.5, 2, n),
        "r4": rng.uniform(0.5, 2, n),
        "rcx": rng.uniform(-1, 1, n),
        "rcy": rng.uniform(-1, 1, n),
    }
    return np.column_stack([cols[c] for c in prog.columns]), {k: v[:, None] for k, v in
                                                              cols.items()}


# ------------------------------------------------------------------ four-bar
@pytest.mark.parametrize("origin", [False, True])
def test_fourbar_program_equals_fourbar_pose(origin):
    """Joints B, C, D bit for bit with the crank pivot at the origin; to 1e-12 otherwise.

    B is bitwise for any pivot (the same ``x0 + r2·cos θ2``); C and D only with
    A = 0 (fourbar_pose solves relative to A, the program in absolute
    coordinates).  The coupler point P is never bitwise: coupler_point normalises
    B → C by ``|C − B|`` per position (complex division), the program uses the
    known coupler length r3 once per design; they agree to ~1e-15.
    """
    prog = load_linkage("fourbar").compile()
    rng = np.random.default_rng(3)
    X, c = _fourbar_population(prog, 200, rng, origin)
    q = rng.uniform(-TWO_PI, TWO_PI, (200, 30))
    m = prog(X, q)
    pose = fourbar_pose(c["r1"], c["r2"], c["r3"], c["r4"], c["theta0"], q, 1, c["x0"], c["y0"])
    P = coupler_point(pose, c["rcx"], c["rcy"])
    ok = pose.assembled
    assert 0.3 < ok.mean() < 1.0
    assert np.array_equal(m.assembled, ok)
    assert np.array_equal(np.isnan(m.x["C"]), ~ok)
    for k in "ABCD":
        if not origin or k in "AB":
            assert np.array_equal(m.point(k)[ok], getattr(pose, k)[ok]), k
        else:
            assert np.max(np.abs(m.point(k) - getattr(pose, k))[ok]) < 1e-12, k
    assert np.array_equal(m.radicand["C"], pose.radicand) or origin
    assert np.max(np.abs(m.point("P") - P)[ok]) < 1e-12


def test_fourbar_instant_centre_transmission_and_link_angles():
    prog = load_linkage("fourbar").compile()
    rng = np.random.default_rng(4)
    X, c = _fourbar_population(prog, 300, rng)
    q = rng.uniform(0, TWO_PI, (300, 20))
    m = prog(X, q)
    pose = fourbar_pose(c["r1"], c["r2"], c["r3"], c["r4"], c["theta0"], q, 1, c["x0"], c["y0"])
    ic, _ = icr(pose)
    mine = m.instant_centre("coupler", "ground")
    good = pose.assembled & np.isfinite(ic) & (np.abs(ic) < 1e3)
    rel = np.abs(mine - ic)[good] / np.maximum(1.0, np.abs(ic[good]))
    assert rel.max() < 1e-9
    # where crank ∥ rocker the centre is at infinity: a non-finite value
    m0 = prog(X[:1], np.array([0.0]))  # any position; force ω = 0 below through the ground
    assert not np.isfinite(m0.instant_centre("ground", "ground")).any()
    mu = transmission_angle(c["r3"], c["r4"], np.abs(pose.B - pose.D))
    ok = pose.assembled
    assert np.max(np.abs(m.transmission_angle("C") - mu)[ok]) < 1e-12
    d = np.angle(np.exp(1j * (m.link_angle("coupler") - pose.theta3)))[ok]
    assert np.max(np.abs(d)) < 1e-12
    d = np.angle(np.exp(1j * (m.link_angle("rocker") - pose.theta4)))[ok]
    assert np.max(np.abs(d)) < 1e-12
    # angular velocity of the crank is 1 (d/dq), of the ground 0
    assert np.allclose(m.angular_velocity("crank"), 1.0)
    assert np.all(m.angular_velocity("ground") == 0.0)


def test_program_velocities_match_central_differences():
    for name in ("fourbar", "watt1_knee", "eightbar_leg", "stephenson3", "slider_crank",
                 "peaucellier", "jansen"):
        prog = load_linkage(name).compile()
        x = prog.default_design()
        q = prog.input_samples(90)
        h = 1e-6
        m = prog(x, q)
        mp = prog(x, q + h)
        mm = prog(x, q - h)
        for j in prog.joints:
            fd = (mp.point(j) - mm.point(j)) / (2 * h)
            v = m.velocity(j)
            ok = np.isfinite(v) & (np.abs(v) < 1e4)
            assert ok.mean() > 0.9, (name, j)
            assert np.all(np.abs(v - fd)[ok] <= 1e-5 * (1 + np.abs(fd[ok]))), (name, j)


def test_inputs_shapes_and_broadcast():
    prog = load_linkage("fourbar").compile()
    X = np.tile(prog.default_design(), (5, 1))
    q = np.linspace(0, 1, 7)
    a = prog(X, q)
    b = prog(X, np.tile(q, (5, 1)))
    assert a.x["P"].shape == (5, 7) and a.x["A"].shape == (5, 7)
    assert np.array_equal(a.x["P"], b.x["P"]) and np.array_equal(a.y["C"], b.y["C"])
    with pytest.raises(ValueError, match="shape"):
        prog(X[:, :3], q)
    with pytest.raises(ValueError, match="inputs"):
        prog(X, np.ones((3, 7)))


def test_no_warning_where_nothing_assembles():
    prog = load_linkage("watt1_knee").compile()
    x = prog.design(r3=1.0, r4=1.0)  # the lower loop never closes
    m = prog(x, np.linspace(0, TWO_PI, 50))
    assert not m.assembled.any()
    for j in prog.joints:
        m.velocity(j)
    m.instant_centre("BCE")
    assert set(m.transmission) == {"C", "G"}
    assert np.isnan(m.x["G"]).all()


def test_variables_columns_bounds_periodic_defaults():
    prog = load_linkage("fourbar").compile()
    assert prog.columns == ("x0", "y0", "theta0", "r1", "r2", "r3", "r4", "rcx", "rcy")
    assert prog.variable("sigma").value == 1.0 and prog.variable("sigma").column is None
    assert prog.variable("theta0").period == pytest.approx(TWO_PI)
    # periodic from the kind "angle" (bounds of one turn), not from the name
    assert prog.periodic.tolist() == [c == "theta0" for c in prog.columns]
    assert np.allclose(prog.upper[prog.columns.index("theta0")], TWO_PI)  # converted from deg
    d = _fourbar_dict()
    d["variables"]["alpha"] = d["variables"].pop("theta0")
    d["joints"]["D"]["ground"]["angle"] = "alpha"
    p2 = linkage_from_dict(d).compile()
    assert p2.periodic[p2.columns.index("alpha")]
    d["variables"]["r5"] = {"kind": "angle", "bounds": [0, 90], "default": 10}
    d["joints"]["B"]["crank"]["phase"] = "r5"
    p3 = linkage_from_dict(d).compile()
    assert not p3.periodic[p3.columns.index("r5")]  # an angle confined to 90°
    assert prog.ground == ("A", "D") and prog.tracked == ("P",) and prog.input == "B"
    assert prog.joints == ("A", "D", "B", "C", "P")
    assert prog.mobility == 1


def test_shared_and_free_sign_variables():
    d = _fourbar_dict()
    d["variables"]["r4"] = {"kind": "length", "same_as": "r3"}
    d["variables"]["sigma"] = {"kind": "sign", "default": 1}
    prog = linkage_from_dict(d).compile()
    assert "r4" not in prog.columns and prog.variable("r4").column == prog.columns.index("r3")
    assert prog.lower[prog.columns.index("sigma")] == -1.0
    x = prog.default_design()
    xs = x.copy()
    xs[prog.columns.index("sigma")] = -0.3
    q = np.linspace(0, TWO_PI, 13)
    a, b = prog(np.stack([x, xs]), q), None
    ref = fourbar_pose(1.0, 0.4, 1.0, 1.0, 0.0, q, np.array([[1.0], [-1.0]]))
    assert np.allclose(a.point("C"), ref.C, atol=1e-14, equal_nan=True)
    del b


# ----------------------------------------------------------------- Watt I knee
def test_knee_program_equals_watt1_pose():
    prog = load_linkage("watt1_knee").compile()
    rng = np.random.default_rng(5)
    n = 100
    X = np.tile(prog.default_design(), (n, 1)) * rng.uniform(0.97, 1.03, (n, prog.dim))
    q = rng.uniform(0, TWO_PI, (n, 40))
    m = prog(X, q)
    links = Watt1Links(**{c: X[:, i : i + 1] for i, c in enumerate(prog.columns)})
    pose = watt1_pose(links, q, 1, 1)
    ok = pose.assembled
    assert ok.mean() > 0.5
    assert np.array_equal(m.assembled, ok)
    for k, z in pose.joints.items():
        assert np.max(np.abs(m.point(k) - z)[ok]) < 1e-12, k
    ic = m.instant_centre("BCE")
    ref = pose.icr
    good = ok & np.isfinite(ref) & (np.abs(ref) < 1e5)
    assert np.max(np.abs(ic - ref)[good] / np.maximum(1.0, np.abs(ref[good]))) < 1e-9
    assert np.allclose(m.radicand["G"][ok], pose.radicand_upper[ok], rtol=1e-9)


# ------------------------------------------------------------- eight-bar leg
@pytest.mark.parametrize("case", [2, 3, 4, 5, 6, 7, 8, 10])
def test_leg_program_equals_eightbar_pose(case):
    """Every joint and the foot E to 1e-12 at seed 002's Table 6 designs.

    eightbar_pose takes the five-bar joint P11 and the foot from the paper's raw
    half-angle roots (eqs. 25, 29, 32); the program places P11 by the RRR circle
    intersection and E as a triangle point: the same points, measured to agree
    within ~3e-16 m here.  Case 9 is tested apart (a flat ternary triangle).
    """
    t = TABLE6[case]
    prog = load_linkage("eightbar_leg").compile()
    x = prog.design({f"l{i + 1}": v for i, v in enumerate(t["lengths"])},
                    theta1=t["theta1"], theta5=t["theta5"])
    th = np.array(t["theta2"])
    m = prog(x, th)
    ref = eightbar_pose(np.array(t["lengths"]), t["theta1"], t["theta5"], th)
    assert m.assembled.all() and ref.assembled.all()
    for k in ("O", "O4", "O8", "P2", "P6", "P4", "P8", "Q", "P11", "E"):
        assert np.max(np.abs(m.point(k)[0] - getattr(ref, k))) < 1e-12, k


def test_leg_case9_flat_triangle_is_not_clipped():
    """Table 6 case 9 has l4 + l10 = l9 to the printed digits: a flat ternary link.

    legs.py clips law-of-cosines cosines within TRIANGLE_TOL (1e-12) and assembles
    it; the program never clips a radicand: it is -1.1e-19 (rounding) and the
    joint Q is NaN.  A caller wanting legs.py's allowance tests the radicand
    against a tolerance itself.
    """
    t = TABLE6[9]
    prog = load_linkage("eightbar_leg").compile()
    x = prog.design({f"l{i + 1}": v for i, v in enumerate(t["lengths"])},
                    theta1=t["theta1"], theta5=t["theta5"])
    m = prog(x, np.array(t["theta2"]))
    rad = m.radicand["Q"]
    assert np.all(rad < 0) and np.all(rad > -1e-18)
    assert np.isnan(m.x["Q"]).all()


# ---------------------------------------------------------- builder / formats
def _built():
    return (LinkageBuilder("fourbar", title="Four-bar with a coupler point", tracked=["P"],
                           instant_centres=[("coupler", "ground")], angle_unit="deg")
            .variable("r1", "length", bounds=(0.1, 4), default=1.0)
            .variable("r2", "length", bounds=(0.1, 4), default=0.4)
            .variable("r3", "length", bounds=(0.1, 4), default=1.0)
            .variable("r4", "length", bounds=(0.1, 4), default=0.8)
            .variable("th", "angle", bounds=(0, 360), default=10)
            .variable("u", "coordinate", bounds=(-4, 4), default=0.5)
            .ground("A", 0.0, 0.0)
            .ground_polar("D", "A", "r1", "th")
            .crank("B", "A", "r2")
            .rrr("C", ("B", "D"), ("r3", "r4"), sign=1)
            .coords("P", ("B", "C"), ("u", 0.3))
            .link("ground", "A", "D").link("crank", "A", "B")
            .link("coupler", "B", "C", "P").link("rocker", "D", "C"))


def test_builder_toml_json_and_dict_are_one_schema():
    lk = _built().build()
    assert lk.variable("th").default == pytest.approx(np.radians(10))
    again = linkage_from_dict(lk.to_dict())
    assert again == lk
    assert linkage_from_json(json.dumps(lk.to_dict())) == lk
    prog = lk.compile()
    m = prog(prog.default_design(), np.linspace(0, TWO_PI, 8))
    assert m.assembled.all()
    text = (LIBRARY_DIR / "fourbar.toml").read_text()
    assert linkage_from_toml(text) == read_linkage(LIBRARY_DIR / "fourbar.toml")


def test_with_variables_frees_a_fixed_variable():
    lk = load_linkage("fourbar")
    free = lk.with_variables(sigma={"value": None, "bounds": (-1, 1), "default": -1})
    prog = free.compile()
    assert prog.columns[-1] == "sigma"
    with pytest.raises(LinkageError, match="unknown key"):
        lk.with_variables(sigma={"colour": 1})


def test_read_json_file(tmp_path: Path):
    p = tmp_path / "fb.json"
    p.write_text(json.dumps(load_linkage("fourbar").to_dict()))
    assert load_linkage(p).compile().dim == 9


# ------------------------------------------------------------------- errors
def _err(d, match):
    with pytest.raises(LinkageError, match=match) as ei:
        compile_linkage(linkage_from_dict(d))
    assert type(ei.value) is LinkageError
    return str(ei.value)


def test_error_unknown_element_type():
    d = _fourbar_dict()
    d["joints"]["C"] = {"rrrr": {"from": ["B", "D"], "lengths": ["r3", "r4"]}}
    msg = _err(d, "unknown element type 'rrrr'")
    assert "joint 'C'" in msg and "rrp" in msg


def test_error_joint_cannot_be_placed_cycle():
    d = _fourbar_dict()
    d["joints"]["C"] = {"rrr": {"from": ["B", "P"], "lengths": ["r3", "r4"], "sign": "sigma"}}
    msg = _err(d, "cannot be placed by dyads")
    assert "'C'" in msg and "waits for" in msg and "cycle" in msg and "P" in msg


def test_error_stephenson2_needs_a_triad():
    """Stephenson II (ground: the binary link of the series pair) driven from a ground
    pivot is not dyadic: the floating ternary needs a triad, and compile says which
    joints wait."""
    d = {
        "linkage": {"name": "stephenson2", "tracked": ["f"]},
        "variables": {"r": {"kind": "length", "value": 1.0}},
        "joints": {
            "c": {"ground": [0, 0]}, "gp": {"ground": [4, 0]},
            "a": {"crank": {"pivot": "c", "length": "r"}},
            "b": {"rigid": {"frame": ["c", "a"], "polar": [1.5, 1.0]}},
            "d": {"rrr": {"from": ["a", "e"], "lengths": [3, 2]}},
            "e": {"rrr": {"from": ["b", "f"], "lengths": [3, 2]}},
            "f": {"rrr": {"from": ["gp", "d"], "lengths": [2, 2]}},
        },
        "links": {"ground": ["c", "gp"], "T1": ["c", "a", "b"], "L1": ["a", "d"],
                  "L2": ["b", "e"], "T2": ["d", "e", "f"], "L4": ["gp", "f"]},
    }
    msg = _err(d, "cannot be placed by dyads")
    assert "cycle" in msg


def test_error_wrong_mobility():
    """A second link pinned at B and C beside the coupler: rigid, but Gruebler gives M = 0."""
    d = _fourbar_dict()
    d["links"]["twin"] = ["B", "C"]
    msg = _err(d, "wrong mobility")
    assert "M = 3(n − 1) − 2·j1 − j_slot = 3·(5 − 1) − 2·6 − 0 = 0" in msg
    assert "needs M = 1" in msg


def test_error_dangling_link_joint():
    d = _fourbar_dict()
    d["links"]["rocker"] = ["D", "X"]
    msg = _err(d, "link 'rocker': lists joint 'X', which is not defined")
    assert "defined joints" in msg


def test_error_dangling_dyad_joint():
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["from"] = ["B", "Z"]
    _err(d, r"joint 'C' \(rrr\): references joint 'Z', which is not defined")


def test_error_dangling_variable():
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["lengths"] = ["r3", "r44"]
    _err(d, r"lengths\[1\] = 'r44' is not a defined variable")


def test_error_unused_variable():
    d = _fourbar_dict()
    d["variables"]["r9"] = {"kind": "length", "value": 2.0}
    _err(d, "variable 'r9': is declared but no joint uses it")


def test_error_duplicated_names():
    text = (LIBRARY_DIR / "fourbar.toml").read_text()
    dup = text.replace('[joints]\n', '[joints]\nC = { ground = [0, 0] }\n')
    with pytest.raises(LinkageError, match="duplicated name"):
        linkage_from_toml(dup)
    with pytest.raises(LinkageError, match="duplicated name"):
        linkage_from_json('{"linkage": {"name": "a"}, "linkage": {"name": "b"}}')
    with pytest.raises(LinkageError, match="joint 'B': duplicated name"):
        LinkageBuilder("x").ground("A", 0, 0).crank("B", "A", 1.0).crank("B", "A", 1.0)
    d = _fourbar_dict()
    d["links"]["coupler"] = ["B", "C", "B"]
    _err(d, "lists joint 'B' twice")
    d = _fourbar_dict()
    d["variables"]["B"] = {"kind": "length", "value": 1.0}
    d["joints"]["C"]["rrr"]["lengths"] = ["r3", "B"]
    _err(d, "also a variable")


def test_error_non_positive_fixed_length():
    d = _fourbar_dict()
    d["variables"]["r1"] = {"kind": "length", "value": 0.0}
    _err(d, "variable 'r1': a fixed length must be positive, found 0.0")
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["lengths"] = ["r3", -1.5]
    _err(d, r"lengths\[1\] = -1.5 is a non-positive fixed length")


def test_error_unknown_keys():
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["circuit"] = 1
    msg = _err(d, "unknown key 'circuit'")
    assert "allowed keys: from, lengths, sign" in msg
    d = _fourbar_dict()
    d["variables"]["r1"]["min"] = 0
    _err(d, "variable 'r1': unknown key 'min'")
    d = _fourbar_dict()
    d["extra"] = {}
    _err(d, "unknown key 'extra'")


def test_error_wrong_types():
    d = _fourbar_dict()
    d["variables"]["r1"]["bounds"] = "0..4"
    _err(d, r"variable 'r1': bounds: expected a list of two numbers")
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["lengths"] = "r3"
    _err(d, "expected a list of two lengths")
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["sign"] = True
    _err(d, "expected a number, found a boolean")
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["lengths"] = ["theta0", "r4"]
    _err(d, "is a variable of kind 'angle'; this slot takes length")
    d = _fourbar_dict()
    d["joints"]["C"]["rrr"]["sign"] = 0.5
    _err(d, "is not a sign")
    d = _fourbar_dict()
    d["variables"]["r1"]["kind"] = "distance"
    _err(d, "unknown kind 'distance'")


def test_error_link_rigidity_and_input_count():
    d = _fourbar_dict()
    d["links"]["rocker"] = ["D", "B"]
    d["links"]["extra"] = ["D", "C"]
    _err(d, "link 'rocker': is not rigid")
    d = _fourbar_dict()
    d["joints"]["C"] = {"crank": {"pivot": "D", "length": "r4"}}
    _err(d, "exactly one input")


def test_error_from_files(tmp_path: Path):
    p = tmp_path / "bad.toml"
    p.write_text("[linkage\nname = 1")
    with pytest.raises(LinkageError, match=r"bad\.toml: TOML"):
        read_linkage(p)
    with pytest.raises(LinkageError, match="cannot read"):
        read_linkage(tmp_path / "missing.toml")
    with pytest.raises(LinkageError, match="neither a shipped linkage"):
        load_linkage("no_such_linkage")


def _mutations():
    leaf = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True),
                     st.text(max_size=4), st.lists(st.integers(0, 2), max_size=3),
                     st.dictionaries(st.sampled_from(["from", "x", "kind"]), st.integers(),
                                     max_size=2))
    return st.lists(st.tuples(st.integers(0, 10_000), leaf), min_size=1, max_size=4)


def _paths(obj, prefix=()):
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mutations())
def test_malformed_descriptions_raise_only_linkage_error(muts):
    base = _fourbar_dict()
    for idx, leaf in muts:
        d = copy.deepcopy(base)
        paths = _paths(d)[1:]
        path = paths[idx % len(paths)]
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = leaf
        try:
            compile_linkage(linkage_from_dict(d))
        except LinkageError:
            pass
