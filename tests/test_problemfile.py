"""Problem files (TOML) and CSV targets (mechsynth.problemfile)."""

from __future__ import annotations

import json
import math
import os
import re
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mechsynth.errors import UserError
from mechsynth.problemfile import (
    ProblemSpec,
    example_names,
    example_text,
    load_problem_file,
    parse_problem_text,
    parse_targets_csv,
    parse_timing,
    path_problem,
    read_targets_csv,
)
from mechsynth.problems.path import PathProblem

#: fuzz examples per test (raise MECHSYNTH_FUZZ_EXAMPLES for a longer hunt).
FUZZ = settings(
    max_examples=int(os.environ.get("MECHSYNTH_FUZZ_EXAMPLES", "150")),
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
DEG = math.pi / 180.0


def _available(name: str) -> bool:
    try:
        __import__(f"mechsynth.problems.{name}")
    except ImportError:
        return False
    return True


def _need(name: str) -> None:
    if not _available(name):
        pytest.skip(f"mechsynth.problems.{name} is not importable yet (written by another helper)")


def parse(text: str, base: Path | None = None) -> ProblemSpec:
    return parse_problem_text(text, source="p.toml", base_dir=base)


MINIMAL = """
[problem]
type = "path"
[units]
length = "m"
angle = "deg"
[targets]
points = [[0.0, 0.0], [1.0, 0.2], [2.0, 0.1], [3.0, -0.3]]
"""


# ------------------------------------------------------------------- examples
def test_example_names_and_text_match_package_data():
    assert set(example_names()) == {"path", "motion", "function", "curve", "knee", "biped"}
    for n in example_names():
        f = resources.files("mechsynth.examples").joinpath(f"{n}.toml")
        assert example_text(n) == f.read_text("utf-8")
        tomllib.loads(example_text(n))  # valid TOML
    with pytest.raises(UserError, match="unknown example 'nope'; allowed: path, motion, "
                                        "function, curve, knee, biped"):
        example_text("nope")


@pytest.mark.parametrize("name", ["path", "knee", "biped"])
def test_examples_load(name, tmp_path):
    if name != "path":
        _need(name)
    f = tmp_path / f"{name}.toml"
    f.write_text(example_text(name))
    spec = load_problem_file(f)
    assert spec.problem.name == name == spec.problem_type
    assert spec.source == f and spec.seed == 1
    assert spec.out_dir == tmp_path / "out" / name
    alg = spec.make_algorithm()
    assert alg.name == spec.algorithm
    json.dumps(spec.problem.settings(), default=list)


def test_path_example_problem():
    spec = parse(example_text("path"))
    p = spec.problem
    assert isinstance(p, PathProblem)
    assert p.length_unit == "mm" and p.n_points == 10 and not p.closed
    lo = dict(zip(p.variables, p.lower, strict=True))
    hi = dict(zip(p.variables, p.upper, strict=True))
    assert (lo["r1"], hi["r4"]) == (2.0, 400.0)
    assert (lo["theta0"], hi["theta0"]) == pytest.approx((-2 * math.pi, 2 * math.pi))
    assert p.mu_range == pytest.approx((30 * DEG, 150 * DEG))
    assert spec.algorithm == "lshade" and spec.algorithm_settings == {"max_evaluations": 100000}


def test_knee_example_is_the_builtin_problem():
    _need("knee")
    from mechsynth.problems.knee import KneeProblem

    spec = parse(example_text("knee"))
    ref = KneeProblem()
    assert spec.problem.settings() == ref.settings()
    assert spec.problem.variables == ref.variables
    np.testing.assert_array_equal(spec.problem.lower, ref.lower)
    np.testing.assert_array_equal(spec.problem.upper, ref.upper)
    X = np.random.default_rng(0).uniform(ref.lower, ref.upper, (64, ref.dim))
    a, b = spec.problem.evaluate(X), ref.evaluate(X)
    np.testing.assert_array_equal(a.f, b.f)
    np.testing.assert_array_equal(a.g, b.g)
    assert spec.algorithm == "ga"


def test_biped_example_is_the_builtin_problem():
    _need("biped")
    from mechsynth.problems.biped import BipedProblem

    spec = parse(example_text("biped"))
    ref = BipedProblem()
    assert spec.problem.settings() == ref.settings()
    X = np.random.default_rng(0).uniform(ref.lower, ref.upper, (64, ref.dim))
    np.testing.assert_array_equal(spec.problem.evaluate(X).f, ref.evaluate(X).f)
    assert spec.algorithm == "de"
    from mechsynth.algorithms import get_algorithm

    assert spec.make_algorithm().settings() == get_algorithm("de").settings()  # paper's DE


def test_knee_lengths_in_metres_are_converted():
    _need("knee")
    mm = parse(example_text("knee")).problem
    t = example_text("knee").replace('length = "mm"', 'length = "m"')
    t = t.replace("length_max = 60.0", "length_max = 0.06").replace(
        "pivot_box = 50.0", "pivot_box = 0.05"
    )
    pts = re.search(r"points = \[(.*?)\n\]", t, re.S).group(0)
    new = re.sub(r"-?\d+\.\d+", lambda m: repr(float(m.group(0)) / 1000), pts)
    m = parse(t.replace(pts, new)).problem
    assert m.length_unit == "mm"
    np.testing.assert_allclose(m.lower, mm.lower, atol=1e-12)
    np.testing.assert_allclose(m.upper, mm.upper, rtol=1e-12)
    np.testing.assert_allclose(
        np.asarray(m.settings()["targets"], dtype=float),
        np.asarray(mm.settings()["targets"], dtype=float),
        rtol=1e-12,
    )


def test_knee_rejects_unknown_setting_and_path_tables():
    _need("knee")
    t = example_text("knee").replace("sigma = 1 ", "sigmaa = 1 ")
    with pytest.raises(UserError, match=r"\[problem\] key 'sigmaa' \(line \d+\): unknown key"):
        parse(t)
    with pytest.raises(UserError, match=r"\[timing\] applies to problem type 'path' only"):
        parse(example_text("knee") + '\n[timing]\nmode = "free"\n')
    with pytest.raises(UserError, match="invalid problem settings for type 'knee'"):
        parse(example_text("knee").replace('formulation = "default"', 'formulation = "x"'))
    with pytest.raises(UserError, match=r"key 'sigma'.*expected an integer"):
        parse(example_text("knee").replace("sigma = 1 ", "sigma = 1.5 "))


def test_biped_takes_no_targets():
    _need("biped")
    t = example_text("biped") + "\n[targets]\npoints = [[0, 0], [1, 1]]\n"
    with pytest.raises(UserError, match=r"\[targets\].*takes no \[targets\]"):
        parse(t)


# --------------------------------------------------------------------- units
def test_degrees_and_radians_give_the_same_problem():
    common = MINIMAL + (
        '[timing]\nmode = "increments"\nstart = {s}\nincrements = [{d}, {d}, {d}]\n'
        "[constraints]\ntransmission_range = [{lo}, {hi}]\n"
        "[bounds]\ntheta0 = [{a}, {b}]\n"
    )
    deg = parse(common.format(s=10, d=30, lo=40, hi=140, a=-90, b=90)).problem
    rad = parse(
        common.replace('angle = "deg"', 'angle = "rad"').format(
            s=10 * DEG, d=30 * DEG, lo=40 * DEG, hi=140 * DEG, a=-90 * DEG, b=90 * DEG
        )
    ).problem
    assert deg.variables == rad.variables and "theta2_start" not in deg.variables
    np.testing.assert_allclose(deg.lower, rad.lower)
    np.testing.assert_allclose(deg.upper, rad.upper)
    np.testing.assert_allclose(deg.timing._offsets, np.deg2rad([0, 30, 60, 90]))
    assert deg.timing.start == pytest.approx(10 * DEG)
    assert deg.mu_range == pytest.approx(rad.mu_range)
    X = np.random.default_rng(0).uniform(deg.lower, deg.upper, (32, deg.dim))
    np.testing.assert_allclose(deg.evaluate(X).g, rad.evaluate(X).g)


def test_timing_modes():
    p = parse(
        MINIMAL.replace('"deg"', '"rad"') + '[timing]\nmode = "absolute"\n'
        "angles = [0.1, 0.5, 0.9, 1.3]\n"
    ).problem
    assert p.timing_mode == "absolute" and p.timing.start == 0.1
    p = parse(MINIMAL + '[timing]\nmode = "increments"\nstep = 20\n').problem
    assert "theta2_start" in p.variables
    np.testing.assert_allclose(p.timing._offsets, np.deg2rad([0, 20, 40, 60]))
    p = parse(MINIMAL + '[timing]\nmode = "free"\nvariables = "angles"\n').problem
    assert p.variables[9:13] == ("theta2_1", "theta2_2", "theta2_3", "theta2_4")
    p = parse(MINIMAL + '[constraints]\ncircuit = -1\ndirection = "cw"\n').problem
    assert p.circuit == -1 and p.direction == "cw"
    assert "sigma" not in p.variables and "rotation" not in p.variables


def test_targets_from_csv_relative_to_the_file(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "pts.csv").write_text("# my points\nx_m,y_m\n0,0\n1,0.2\n2,0.1\n3,-0.3\n")
    f = tmp_path / "prob.toml"
    f.write_text(
        MINIMAL.replace('length = "m"', 'length = "mm"').replace(
            "points = [[0.0, 0.0], [1.0, 0.2], [2.0, 0.1], [3.0, -0.3]]", 'csv = "data/pts.csv"'
        )
    )
    spec = load_problem_file(f)
    assert spec.problem.length_unit == "mm"
    np.testing.assert_allclose(spec.problem.targets, [0, 1000 + 200j, 2000 + 100j, 3000 - 300j])


def test_closed_key():
    ring = MINIMAL.replace("[3.0, -0.3]]", "[3.0, -0.3], [0.0, 0.0]]")
    assert parse(ring).problem.closed
    assert not parse(ring.replace("[targets]", "[targets]\nclosed = false")).problem.closed
    assert parse(MINIMAL.replace("[targets]", "[targets]\nclosed = true")).problem.closed
    with pytest.raises(UserError, match=r"\[targets\] key 'closed'.*allowed: 'auto', True"):
        parse(MINIMAL.replace("[targets]", '[targets]\nclosed = "yes"'))


# ---------------------------------------------------------------- bad files
def _swap(old: str, new: str, text: str = MINIMAL) -> str:
    assert old in text, old
    return text.replace(old, new)


BAD = [
    # (text, [substrings the one error must contain])
    ("[problem\ntype = 1", ["p.toml (line 1, column", "TOML syntax error"]),
    (_swap('type = "path"', 'type = "pat'), ["(line 3, column", "TOML syntax error"]),
    (_swap('type = "path"', 'type = "path"\ntype = "knee"'), ["TOML syntax error"]),
    (
        _swap('type = "path"', 'type = "crank"'),
        ["[problem] key 'type' (line 3)", "found 'crank'", "'path', 'curve', 'knee', 'biped'"],
    ),
    (_swap('type = "path"', "type = 3"), ["[problem] key 'type'", "found 3"]),
    (_swap('type = "path"\n', ""), ["[problem]", "missing required key 'type'"]),
    (
        _swap('type = "path"', 'type = "path"\nmechanism = "watt1"'),
        ["[problem] key 'mechanism' (line 4)", "synthesises a 'fourbar'", "found 'watt1'"],
    ),
    (
        _swap('type = "path"', 'type = "path"\nmechanism = "cam"'),
        ["[problem] key 'mechanism'", "'fourbar', 'watt1', 'eightbar'"],
    ),
    (MINIMAL + "[extra]\nx = 1\n", ["[extra] (line", "unknown key", "allowed: problem, units"]),
    (_swap("[units]", '[units]\nmass = "kg"'), ["[units] key 'mass'", "unknown key"]),
    (_swap('angle = "deg"\n', ""), ["[units]", "missing required key 'angle'"]),
    (_swap('length = "m"', 'length = "cm"'), ["[units] key 'length'", "found 'cm'", "'mm'"]),
    (_swap('angle = "deg"', 'angle = "grad"'), ["[units] key 'angle'", "'deg', 'rad'"]),
    (_swap("[units]", "units = 3\n[unitz]"), ["unknown key", "unitz"]),
    (_swap("[targets]\n", '[targets]\ncsv = "a.csv"\n'), ["[targets]", "exactly one of"]),
    (
        _swap("[[0.0, 0.0], [1.0, 0.2]", "[[0.0, 0.0], [0.0, 0.0]"),
        ["[targets] key 'points'", "points 1 and 2 coincide"],
    ),
    (_swap("[1.0, 0.2]", '[1.0, "a"]'), ["point 2 is not an [x, y] pair"]),
    (_swap("[1.0, 0.2]", "[1.0, nan]"), ["point 2 is not finite"]),
    (_swap("[1.0, 0.2]", "[1.0, 0.2, 3.0]"), ["point 2 is not an [x, y] pair"]),
    (
        _swap("[[0.0, 0.0], [1.0, 0.2], [2.0, 0.1], [3.0, -0.3]]", "[[0.0, 0.0], [1.0, 0.2]]"),
        ["too few target points", "at least 3", "found 2"],
    ),
    (_swap("points = [", "points = 5 #["), ["expected an array, got a integer"]),
    (MINIMAL + '[timing]\nmode = "sometimes"\n', ["[timing] key 'mode'", "'free'"]),
    (
        MINIMAL + '[timing]\nmode = "absolute"\nangles = [1, 2]\n',
        ["[timing] key 'angles'", "2 crank angles for 4 target points", "exactly 4"],
    ),
    (
        MINIMAL + '[timing]\nmode = "increments"\nincrements = [1, 2]\n',
        ["[timing] key 'increments'", "2 increments for 4 target points", "exactly 3"],
    ),
    (MINIMAL + '[timing]\nmode = "increments"\nstep = 0\n', ["step must not be zero"]),
    (MINIMAL + '[timing]\nmode = "increments"\n', ["[timing]", "exactly one of"]),
    (
        MINIMAL + '[timing]\nmode = "increments"\nstep = 10\nstart = "later"\n',
        ["[timing] key 'start'", "'free'"],
    ),
    (
        MINIMAL + '[timing]\nmode = "increments"\nincrements = [10, -10, 10]\n',
        ["invalid problem settings", "one sign"],
    ),
    (
        MINIMAL + '[timing]\nmode = "free"\nangles = [1, 2, 3, 4]\n',
        ["[timing] key 'angles'", "unknown key", "allowed: mode, variables"],
    ),
    (
        MINIMAL + "[bounds]\nr1 = [5.0, 1.0]\n",
        ["[bounds] key 'r1' (line", "min 5 is not below max 1"],
    ),
    (MINIMAL + "[bounds]\nlengths = [-1.0, 1.0]\n", ["[bounds] key 'lengths'", "negative"]),
    (MINIMAL + "[bounds]\nx0 = [1.0]\n", ["[bounds] key 'x0'", "expected 2 values"]),
    (MINIMAL + '[bounds]\nx0 = "wide"\n', ["[bounds] key 'x0'", "expected an array"]),
    (MINIMAL + "[bounds]\nwings = [0, 1]\n", ["[bounds] key 'wings'", "unknown bounds key"]),
    (MINIMAL + "[bounds]\ntheta2_9 = [0, 1]\n", ["[bounds] key 'theta2_9'", "unknown"]),
    (MINIMAL + "[bounds]\ndtheta2 = [-10, 10]\n", ["[bounds] key 'dtheta2'", "min >= 0"]),
    (MINIMAL + "[bounds]\nx0 = [-inf, 1]\n", ["[bounds] key 'x0'", "not finite"]),
    (MINIMAL + '[constraints]\ngrashof = "yes"\n', ["[constraints] key 'grashof'", "true"]),
    (MINIMAL + "[constraints]\nlaziness = true\n", ["[constraints] key 'laziness'", "unknown"]),
    (MINIMAL + "[constraints]\ntransmission_range = [30, 200]\n", ["within [0, 180°]"]),
    (MINIMAL + "[constraints]\ncircuit = 2\n", ["[constraints] key 'circuit'", "1, -1, 'free'"]),
    (MINIMAL + '[algorithm]\nname = "pso"\n', ["[algorithm] key 'name'", "found 'pso'", "lshade"]),
    (MINIMAL + "[algorithm]\nseed = -3\n", ["[algorithm] key 'seed'", "integer >= 0"]),
    (MINIMAL + "[algorithm]\nseed = 1.5\n", ["[algorithm] key 'seed'", "expected an integer"]),
    (MINIMAL + "[algorithm]\nseed = true\n", ["[algorithm] key 'seed'", "got a boolean"]),
    (MINIMAL + "[algorithm]\nseed = 1979-05-27\n", ["[algorithm] key 'seed'", "date"]),
    (
        MINIMAL + '[algorithm]\nname = "lshade"\n[algorithm.settings]\nmax_evals = 10\n',
        ["[algorithm.settings] key 'max_evals'", "unknown key", "max_evaluations"],
    ),
    (
        MINIMAL + '[algorithm]\nname = "lshade"\n[algorithm.settings]\nmax_evaluations = -1\n',
        ["[algorithm.settings] (line", "invalid for 'lshade'", "max_evaluations"],
    ),
    (
        MINIMAL + '[algorithm]\nname = "de"\n[algorithm.settings]\ncr = "high"\n',
        ["[algorithm.settings] key 'cr'", "expected a number"],
    ),
    (MINIMAL + "[output]\ndir = 3\n", ["[output] key 'dir'", "expected a string"]),
    (MINIMAL + '[output]\nfolder = "x"\n', ["[output] key 'folder'", "unknown key"]),
    (MINIMAL + "[problem.extra]\nx = 1\n", ["[problem] key 'extra'", "unknown key"]),
    (MINIMAL + "[problem]\n", ["TOML syntax error"]),
    ("", ["missing required key 'problem'"]),
]


@pytest.mark.parametrize(("text", "parts"), BAD)
def test_bad_files_give_one_clear_usererror(text, parts):
    with pytest.raises(UserError) as ei:
        parse(text)
    msg = str(ei.value)
    assert msg.startswith("p.toml"), msg
    assert "\n" not in msg
    for part in parts:
        assert part in msg, (part, msg)


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(UserError, match="problem file not found"):
        load_problem_file(tmp_path / "none.toml")
    with pytest.raises(UserError, match="is a folder"):
        load_problem_file(tmp_path)
    f = tmp_path / "bin.toml"
    f.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(UserError, match=r"not UTF-8 text \(invalid byte at offset 0\)"):
        load_problem_file(f)
    g = tmp_path / "p.toml"
    g.write_text(
        MINIMAL.replace(
            "points = [[0.0, 0.0], [1.0, 0.2], [2.0, 0.1], [3.0, -0.3]]", 'csv = "missing.csv"'
        )
    )
    with pytest.raises(UserError, match=r"missing\.csv: CSV file not found"):
        load_problem_file(g)


# ----------------------------------------------------------------------- CSV
@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("1,2\n3,4\n", [[1, 2], [3, 4]]),
        ("x,y\n1,2\n3,4\n", [[1, 2], [3, 4]]),
        ("\ufeffX;Y\n1;2\n3;4\n", [[1, 2], [3, 4]]),
        ("# comment\n\nx\ty\n1\t2\n\n3\t4\n", [[1, 2], [3, 4]]),
        ("t,y,x\n0,2,1\n1,4,3\n", [[1, 2], [3, 4]]),
        ("x [mm],y [mm]\n1000,2000\n3000,4000\n", [[1, 2], [3, 4]]),
        ("x (m), y (m)\n1,2\n3,4\n", [[1, 2], [3, 4]]),
        ("1 2\n3 4\n", [[1, 2], [3, 4]]),
        ("1e0,2.0\n-3,+4\n", [[1, 2], [-3, 4]]),
    ],
)
def test_csv_formats(text, expect):
    np.testing.assert_allclose(parse_targets_csv(text, unit="m"), expect)


def test_csv_unit_conversion_and_file(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x_m,y_m\n1,2\n3,4\n")
    np.testing.assert_allclose(read_targets_csv(f, unit="mm"), [[1000, 2000], [3000, 4000]])
    f.write_text("x,y\n1,2\n3,4\n")
    np.testing.assert_allclose(read_targets_csv(f, unit="mm"), [[1, 2], [3, 4]])


@pytest.mark.parametrize(
    ("text", "parts"),
    [
        ("a,b\n1,2\n", ["line 1", "does not name one x and one y"]),
        ("x,x\n1,2\n", ["line 1", "does not name one x and one y"]),
        ("x_mm,y_m\n1,2\n", ["line 1", "different units"]),
        ("x,y\n1,2\n3\n", ["line 3", "expected 2 columns, got 1"]),
        ("x,y\n1,2\n3,4,5\n", ["line 3", "expected 2 columns, got 3"]),
        ("1,2,3\n", ["line 1", "expected 2 columns"]),
        ("x,y\n1,2\n,4\n", ["line 3", "missing x value"]),
        ("x,y\n1,2\n3, \n", ["line 3", "missing y value"]),
        ("x,y\n1,2\n# c\n3,abc\n", ["line 4", "non-numeric y value", "'abc'"]),
        ("x,y\n1,2\nnan,4\n", ["line 3", "x value is not finite"]),
        ("x,y\n1,2\n3,-inf\n", ["line 3", "y value is not finite"]),
        ("x,y\n1,2\n3,1e999\n", ["line 3", "not finite"]),
        ("x,y\n1,2\n1,2\n", ["line 3", "repeats the one on line 2"]),
        ("x,y\n", ["too few target points", "found 0"]),
        ("", ["no data rows"]),
        ("# only\n\n", ["no data rows"]),
        ("x,y\n1,2\x00\n", ["NUL"]),
    ],
)
def test_bad_csv(text, parts):
    with pytest.raises(UserError) as ei:
        parse_targets_csv(text, unit="m", source="pts.csv", min_points=1)
    msg = str(ei.value)
    assert msg.startswith("pts.csv")
    for p in parts:
        assert p in msg, (p, msg)


def test_csv_too_few_points_for_the_problem(tmp_path):
    (tmp_path / "two.csv").write_text("x,y\n0,0\n1,1\n")
    f = tmp_path / "p.toml"
    f.write_text(
        MINIMAL.replace(
            "points = [[0.0, 0.0], [1.0, 0.2], [2.0, 0.1], [3.0, -0.3]]", 'csv = "two.csv"'
        )
    )
    with pytest.raises(UserError, match=r"two\.csv: too few target points.*at least 3"):
        load_problem_file(f)


# ------------------------------------------------------------- CLI helpers
def test_parse_timing_strings():
    assert parse_timing(None) is None and parse_timing("free") is None
    assert parse_timing("angles=0,90,180") == {"angles": pytest.approx([0, math.pi / 2, math.pi])}
    t = parse_timing("start=10;increments=30,30", angle_unit="deg")
    assert t["start"] == pytest.approx(10 * DEG) and t["increments"] == pytest.approx(
        [30 * DEG] * 2
    )
    assert parse_timing("increments=1,1", angle_unit="rad") == {"start": None, "increments": [1, 1]}
    assert parse_timing("step=0.5", angle_unit="rad", n_rows=4)["increments"] == [0.5] * 3
    for bad in (
        "angles=1,x",
        "speed=3",
        "angles=1;step=2",
        "step=1",
        "start=1,2;step=3",
        "angles=1;angles=2",
        "nonsense",
    ):
        with pytest.raises(UserError, match="--timing"):
            parse_timing(bad)


def test_path_problem_helper(tmp_path):
    f = tmp_path / "pts.csv"
    f.write_text("x,y\n0,0\n1,0.2\n2,0.1\n3,-0.3\n")
    p = path_problem(f, unit="mm", timing="start=free;step=20")
    assert p.length_unit == "mm" and "theta2_start" in p.variables
    p = path_problem(np.array([[0, 0], [1, 0.2], [2, 0.1]]), circuit=1)
    assert p.n_points == 3 and "sigma" not in p.variables
    with pytest.raises(UserError, match="2 crank angles for 4 target points"):
        path_problem(f, timing="angles=1,2")
    with pytest.raises(UserError, match="unknown length unit"):
        path_problem(f, unit="cm")


# -------------------------------------------------------------- fuzz tests
def _assert_clean(fn, *args, **kw):
    """``fn`` either succeeds or raises UserError with a one-line message; nothing else."""
    try:
        return fn(*args, **kw)
    except UserError as e:
        msg = str(e)
        assert msg and "\n" not in msg and "Traceback" not in msg
        return None


@FUZZ
@given(st.text(max_size=400))
def test_fuzz_random_text(text):
    with pytest.raises(UserError):
        parse(text)


@FUZZ
@given(st.binary(max_size=400))
def test_fuzz_random_bytes(tmp_path, data):
    f = tmp_path / "rand.toml"
    f.write_bytes(data)
    with pytest.raises(UserError):
        load_problem_file(f)
    g = tmp_path / "rand.csv"
    g.write_bytes(data)
    _assert_clean(read_targets_csv, g, unit="m")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return (
            "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
        )
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(e) for e in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(e)}" for k, e in v.items()) + "}"
    raise TypeError(type(v))


def _dump(d: dict, prefix: tuple[str, ...] = ()) -> str:
    lines = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    out = "\n".join(lines) + "\n"
    for k, v in d.items():
        if isinstance(v, dict):
            name = ".".join(json.dumps(p) for p in (*prefix, k))
            out += f"\n[{name}]\n" + _dump(v, (*prefix, k))
    return out


scalars = st.one_of(
    st.booleans(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda kids: st.one_of(
        st.lists(kids, max_size=4),
        st.dictionaries(st.text(min_size=1, max_size=8), kids, max_size=3),
    ),
    max_leaves=8,
)


def _paths(d: dict, prefix=()):
    for k, v in d.items():
        yield (*prefix, k)
        if isinstance(v, dict):
            yield from _paths(v, (*prefix, k))


@FUZZ
@given(
    name=st.sampled_from(["path", "knee", "biped"]),
    data=st.data(),
)
def test_fuzz_structured_mutations_of_examples(name, data):
    if name != "path" and not _available(name):
        pytest.skip(f"mechsynth.problems.{name} not importable yet")
    doc = tomllib.loads(example_text(name))
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        paths = list(_paths(doc))
        p = data.draw(st.sampled_from(paths), label="path")
        parent = doc
        for k in p[:-1]:
            parent = parent[k]
        op = data.draw(st.sampled_from(["delete", "replace", "add", "perturb"]), label="op")
        if op == "delete":
            del parent[p[-1]]
        elif op == "replace":
            parent[p[-1]] = data.draw(values, label="value")
        elif op == "add":
            k = data.draw(st.text(min_size=1, max_size=8), label="key")
            parent[k] = data.draw(values, label="value")
        else:
            v = parent[p[-1]]
            if isinstance(v, int | float) and not isinstance(v, bool):
                parent[p[-1]] = v * data.draw(st.sampled_from([-1, 0, 1e-9, 1e9, 2]), label="k")
            elif isinstance(v, list) and v:
                parent[p[-1]] = v[: data.draw(st.integers(0, len(v) - 1), label="cut")]
    text = _dump(doc)
    spec = _assert_clean(parse, text)
    if spec is not None:
        assert isinstance(spec, ProblemSpec)


@FUZZ
@given(
    name=st.sampled_from(["path", "knee", "biped"]),
    data=st.data(),
)
def test_fuzz_textual_mutations_of_examples(name, data):
    if name != "path" and not _available(name):
        pytest.skip(f"mechsynth.problems.{name} not importable yet")
    lines = example_text(name).splitlines()
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        i = data.draw(st.integers(0, len(lines) - 1), label="line")
        op = data.draw(st.sampled_from(["drop", "dup", "text", "chars"]), label="op")
        if op == "drop":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "text":
            lines[i] = data.draw(st.text(max_size=30), label="text")
        else:
            s = lines[i]
            j = data.draw(st.integers(0, len(s)), label="at")
            lines[i] = s[:j] + data.draw(st.text(max_size=3), label="ins") + s[j + 1 :]
        if not lines:
            lines = [""]
    spec = _assert_clean(parse, "\n".join(lines))
    if spec is not None:
        assert isinstance(spec, ProblemSpec)


BAD_CELLS = [
    "",
    " ",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e999",
    "abc",
    "1,5",
    "--1",
    "0x10",
    "1..2",
    '"',
    "x",
    "∞",
    "1 2",
]


@FUZZ
@given(
    n=st.integers(3, 12),
    header=st.booleans(),
    row=st.integers(0, 11),
    col=st.integers(0, 1),
    cell=st.sampled_from(BAD_CELLS),
)
def test_fuzz_csv_bad_cells(n, header, row, col, cell):
    rows = [[f"{k:.3f}", f"{math.sin(k):.3f}"] for k in range(n)]
    row %= n
    rows[row][col] = cell
    text = ("x,y\n" if header else "") + "\n".join(",".join(r) for r in rows) + "\n"
    with pytest.raises(UserError) as ei:
        parse_targets_csv(text, unit="m", source="f.csv", min_points=3)
    line = row + 1 + int(header)
    msg = str(ei.value)
    assert "\n" not in msg
    if not (row == 0 and not header):  # a bad first row may read as a bad header instead
        assert f"f.csv line {line}:" in msg, msg


@FUZZ
@given(st.lists(st.lists(st.text(max_size=6), min_size=0, max_size=4), max_size=8))
def test_fuzz_csv_random_cells(rows):
    text = "\n".join(",".join(r) for r in rows)
    res = _assert_clean(parse_targets_csv, text, unit="m", source="f.csv")
    if res is not None:
        assert res.ndim == 2 and res.shape[1] == 2 and np.all(np.isfinite(res))
