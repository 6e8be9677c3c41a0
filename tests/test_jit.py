"""The compiled backend (:mod:`mechsynth.kinematics.jit`) equals the numpy program bit for bit.

On random designs of every library linkage and of two linkages written for the
elements no library linkage uses (a linear input, RRP dyads on moving lines with
and without an angle, rigid points on frames of unknown length, a crank phase,
a circuit sign as a design column), with inputs per design and shared, inside
and outside the assembly range: every joint position, radicand, velocity,
transmission angle and instant centre.  Then whole optimisation runs, serial
and threaded calls, and the backend's selection.  Skipped, saying so, where
numba is not installed.
"""

from __future__ import annotations

import itertools
import threading

import numpy as np
import pytest

from mechsynth.kinematics import jit
from mechsynth.kinematics.library import list_linkages, load_linkage
from mechsynth.kinematics.linkage import linkage_from_toml

pytestmark = pytest.mark.skipif(not jit.available(), reason="numba is not installed "
                                "(pip install numba; the [test] extra installs it)")

SLIDER_BLOCK = """
[linkage]
name = "slider_block"
tracked = ["R", "S"]
input_range = [-1, 1]
[variables]
xd = { kind = "coordinate", bounds = [-3, 3], default = 1.2 }
yd = { kind = "coordinate", bounds = [-3, 3], default = 0.6 }
alpha = { kind = "angle", bounds = [-3.2, 3.2], default = 0.3 }
a = { kind = "length", bounds = [0.1, 3], default = 1.0 }
b = { kind = "length", bounds = [0.1, 3], default = 0.9 }
sigma = { kind = "sign", bounds = [-1, 1], default = 1 }
u = { kind = "coordinate", bounds = [-2, 2], default = 0.4 }
v = { kind = "coordinate", bounds = [-2, 2], default = 0.3 }
t1 = { kind = "length", bounds = [0.1, 3], default = 0.7 }
t2 = { kind = "length", bounds = [0.1, 3], default = 0.6 }
u2 = { kind = "coordinate", bounds = [-2, 2], default = 0.2 }
v2 = { kind = "coordinate", bounds = [-2, 2], default = -0.4 }
[joints]
O = { ground = [0, 0] }
D = { ground = ["xd", "yd"] }
Q = { slider = { through = "O", angle = "alpha" } }
C = { rrr = { from = ["Q", "D"], lengths = ["a", "b"], sign = "sigma" } }
P = { rigid = { frame = ["Q", "C"], coords = ["u", "v"] } }
R = { rigid = { frame = ["Q", "P"], triangle = ["t1", "t2"], sign = -1 } }
S = { rigid = { frame = ["C", "P"], coords = ["u2", "v2"] } }
[links]
ground = ["O", "D", "Q"]
coupler = ["Q", "C", "P", "R", "S"]
rocker = ["D", "C"]
"""

SLOTTED = """
[linkage]
name = "slotted"
tracked = ["E", "G"]
[variables]
r1 = { kind = "length", bounds = [0.2, 3], default = 1.0 }
th0 = { kind = "angle", bounds = [-3.2, 3.2], default = 0.1 }
r2 = { kind = "length", bounds = [0.05, 3], default = 0.35 }
phi = { kind = "angle", bounds = [-3.2, 3.2], default = 0.5 }
r3 = { kind = "length", bounds = [0.2, 3], default = 1.1 }
r4 = { kind = "length", bounds = [0.2, 3], default = 0.8 }
l5 = { kind = "length", bounds = [0.2, 3], default = 0.9 }
beta = { kind = "angle", bounds = [-3.2, 3.2], default = 0.2 }
l6 = { kind = "length", bounds = [0.2, 3], default = 1.3 }
[joints]
A = { ground = [0, 0] }
D = { ground = { from = "A", length = "r1", angle = "th0" } }
B = { crank = { pivot = "A", length = "r2", phase = "phi" } }
C = { rrr = { from = ["B", "D"], lengths = ["r3", "r4"] } }
E = { rrp = { from = "D", length = "l5", line = { through = "B", along = "C", angle = "beta" } } }
G = { rrp = { from = "A", length = "l6", line = { through = "C", along = "D" }, sign = -1 } }
[links]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C", "E"]
rocker = ["D", "C", "G"]
arm = ["D", "E"]
arm2 = ["A", "G"]
"""

LIBRARY = [e.name for e in list_linkages()]
EXTRA = {"slider_block": SLIDER_BLOCK, "slotted": SLOTTED}


def _program(name: str):
    if name in EXTRA:
        return linkage_from_toml(EXTRA[name]).compile()
    return load_linkage(name).compile()


@pytest.fixture(autouse=True)
def _restore_backend():
    prev = jit.set_backend(None)
    yield
    jit.set_backend(prev)


def _designs(prog, n: int, rng: np.random.Generator) -> np.ndarray:
    """Half near the working design (mostly assembled), half anywhere in the bounds."""
    x = prog.default_design()
    near = x * (1.0 + 0.2 * rng.uniform(-1, 1, (n // 2, x.size)))
    lo, hi = prog.lower, prog.upper
    wide = lo + rng.random((n - n // 2, x.size)) * (hi - lo)
    return np.vstack([near, wide])


def _inputs(prog, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    if prog.input_kind == "slider":
        return rng.uniform(-1.5, 1.5, shape)
    return rng.uniform(-7, 7, shape)


def _everything(prog, X: np.ndarray, q: np.ndarray, backend: str) -> dict[str, np.ndarray]:
    jit.set_backend(backend)
    m = prog(X, q)
    out: dict[str, np.ndarray] = {}
    for j in prog.joints:
        out[f"x {j}"] = m.x[j]
        out[f"y {j}"] = m.y[j]
        v = m.velocity(j)
        out[f"v {j}"] = np.asarray(v)
    for j in m.radicand:
        out[f"rad {j}"] = m.radicand[j]
    for j in prog.rrr_joints:
        out[f"mu {j}"] = m.transmission_angle(j)
    for a, b in itertools.combinations(prog.links, 2):
        out[f"icr {a} {b}"] = m.instant_centre(a, b)
    out["assembled"] = m.assembled
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("name", LIBRARY + list(EXTRA))
@pytest.mark.parametrize("shared", [False, True], ids=["inputs per design", "shared inputs"])
def test_compiled_program_equals_numpy_bit_for_bit(name: str, shared: bool) -> None:
    prog = _program(name)
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    X = _designs(prog, 300, rng)  # n·p above PARALLEL_MIN: the threaded loop
    q = _inputs(prog, (17,) if shared else (300, 17), rng)
    ref = _everything(prog, X, q, "numpy")
    got = _everything(prog, X, q, "numba")
    assert ref.keys() == got.keys()
    for k in ref:
        np.testing.assert_array_equal(got[k], ref[k], err_msg=f"{name}: {k}")
    assert ref["assembled"].any() and not ref["assembled"].all(), "both cases exercised"


def test_every_opcode_is_exercised() -> None:
    from mechsynth.kinematics.compile import _table

    used = set()
    for name in LIBRARY + list(EXTRA):
        tab = _table(_program(name))
        used |= set(tab.ops[:, jit.OP].tolist())
        if name == "slotted":
            assert set(tab.ops[tab.ops[:, jit.OP] == jit.RRP_ALONG, jit.FLAG]) == {0, 1}
    assert used == set(range(8))


def test_small_batches_serial_loop_and_other_threads_agree() -> None:
    prog = _program("watt1_knee")
    rng = np.random.default_rng(5)
    X = _designs(prog, 40, rng)
    q = _inputs(prog, (40, 9), rng)  # 360 < PARALLEL_MIN: the serial loop
    ref = _everything(prog, X, q, "numpy")
    got = _everything(prog, X, q, "numba")
    for k in ref:
        np.testing.assert_array_equal(got[k], ref[k], err_msg=k)
    # a call from another thread runs the serial loop (numba's workqueue layer is
    # entered from the main thread only); large enough to be threaded otherwise
    X = _designs(prog, 400, rng)
    q = _inputs(prog, (400, 9), rng)
    jit.set_backend("numba")
    box: dict[str, np.ndarray] = {}
    t = threading.Thread(target=lambda: box.setdefault("x", prog(X, q).x["G"].copy()))
    t.start()
    t.join()
    jit.set_backend("numpy")
    np.testing.assert_array_equal(box["x"], prog(X, q).x["G"])


def test_threads_do_not_change_results() -> None:
    import numba

    prog = _program("eightbar_leg")
    rng = np.random.default_rng(6)
    X = _designs(prog, 500, rng)
    q = _inputs(prog, (500, 20), rng)
    jit.set_backend("numba")
    before = numba.get_num_threads()
    try:
        outs = []
        for t in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(t)
            outs.append(prog(X, q).x["E"].copy())
    finally:
        numba.set_num_threads(before)
    for o in outs[1:]:
        np.testing.assert_array_equal(o, outs[0])


def test_a_whole_run_is_the_same_under_either_backend() -> None:
    """A knee L-SHADE run and a path run: the same designs, objective and history."""
    from mechsynth.algorithms import get_algorithm
    from mechsynth.problems import get_problem

    t = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    targets = np.cos(t) + 0.5j * np.sin(t)
    cases = [("knee", {}), ("path", {"targets": targets, "linkage": "stephenson3"})]
    for name, settings in cases:
        res = {}
        for backend in ("numpy", "numba"):
            jit.set_backend(backend)
            problem = get_problem(name, **settings)
            alg = get_algorithm("lshade", max_evaluations=2500)
            res[backend] = alg.minimize(problem, seed=3)
        a, b = res["numpy"], res["numba"]
        np.testing.assert_array_equal(a.x, b.x, err_msg=name)
        assert a.f == b.f or (np.isnan(a.f) and np.isnan(b.f)), name
        assert a.nfev == b.nfev


def test_auto_places_with_numpy_first_then_compiled(monkeypatch) -> None:
    prog = _program("fourbar")
    X = np.tile(prog.default_design(), (50, 1))
    q = np.linspace(0, 6, 10)
    jit.set_backend("auto")
    monkeypatch.setattr(jit, "_placed", {})
    monkeypatch.setattr(jit, "_compiled", {})  # numba not started in this process yet
    monkeypatch.setattr(jit, "_progress", None)  # no run's forecast
    monkeypatch.setattr(jit, "AUTO_AFTER", 50 * 10 * 3 * 2)  # two calls' worth
    calls = []
    real = jit.place
    monkeypatch.setattr(jit, "place", lambda *a: calls.append(1) or real(*a))
    b = prog.bind(X)
    for _ in range(4):
        b(q)
    assert len(calls) == 2  # calls 3 and 4
    # once a kernel runs compiled, another kernel turns after a fiftieth of the work
    jit.compiled(jit.np_positive)
    monkeypatch.setattr(jit, "AUTO_AFTER", 50 * 50 * 10 * 3 * 2)
    assert not jit.use_compiled(50 * 10 * 3 * 2, "other")
    assert jit.use_compiled(50 * 10 * 3 * 2, "other")
    assert not jit.use_compiled(1, "one more")


def test_auto_buys_the_compiled_code_early_when_the_run_forecasts_enough_work(
        monkeypatch) -> None:
    jit.set_backend("auto")
    monkeypatch.setattr(jit, "_placed", {})
    monkeypatch.setattr(jit, "_compiled", {})
    monkeypatch.setattr(jit, "AUTO_AFTER", 20_000)
    sample = 20_000 // jit.FORECAST_SAMPLE
    # a long run: a sample's worth of numpy work at 1 % of the budget forecasts 99 times more
    monkeypatch.setattr(jit, "_progress", None)
    jit.set_progress(0.01)
    assert not jit.use_compiled(sample, "long")
    assert jit.use_compiled(1, "long") and jit.use_compiled(1, "long")
    # a short run: the same work at 60 % of its budget forecasts less than the switch-over
    jit.set_progress(0.6)
    assert not jit.use_compiled(sample, "short")
    assert not jit.use_compiled(1, "short")
    # no forecast without a known length or before the first evaluation
    for p in (None, 0.0):
        jit.set_progress(p)
        assert not jit.use_compiled(sample, f"unknown {p}")
        assert not jit.use_compiled(1, f"unknown {p}")
    jit.set_progress(None)


def test_backend_selection_and_messages(monkeypatch) -> None:
    with pytest.raises(ValueError, match="allowed: auto, numba, numpy"):
        jit.set_backend("cuda")
    monkeypatch.setenv("MECHSYNTH_BACKEND", "fast")
    monkeypatch.setattr(jit, "_mode", None)
    with pytest.raises(ValueError, match=r"MECHSYNTH_BACKEND='fast'.*allowed: auto, numba, numpy"):
        jit.backend()
    monkeypatch.setenv("MECHSYNTH_BACKEND", "numpy")
    monkeypatch.setattr(jit, "_mode", None)
    assert jit.backend() == "numpy" and not jit.use_compiled(10**12)
    # without numba: numpy whatever is asked, and asking for numba says what to install
    monkeypatch.setenv("MECHSYNTH_BACKEND", "numba")
    monkeypatch.setattr(jit, "_mode", None)
    monkeypatch.setattr(jit, "available", lambda: False)
    assert jit.backend() == "numpy"
    with pytest.raises(ValueError, match="pip install numba"):
        jit.set_backend("numba")


def test_results_record_what_placed_the_joints() -> None:
    jit.set_backend("numpy")
    assert jit.summary() == "numpy"
    jit.set_backend("numba")
    prog = _program("fourbar")
    prog(prog.default_design(), np.linspace(0, 6, 5))
    assert jit.summary().startswith("numba: numba ")
    from mechsynth.run import RunResult

    assert "kinematics" in RunResult.__dataclass_fields__["environment"].default_factory()


@pytest.mark.parametrize("name", ["fourbar", "stephenson3", "jansen", "slider_crank"])
@pytest.mark.parametrize("closed,direction", [(True, "either"), (False, "cw"), (True, "ccw")])
def test_compiled_ordered_assignment_equals_numpy(name: str, closed: bool, direction: str) -> None:
    """solve_ordered_inputs' monotone assignment and Newton steps (jit_ordered): the same
    inputs, directions and distances to the bit, on designs that assemble, that do not,
    and noisy targets."""
    from mechsynth.kinematics.solve import solve_ordered_inputs

    prog = _program(name)
    rng = np.random.default_rng(11)
    X = _designs(prog, 120, rng)
    x = prog.default_design()
    m0 = prog(x, np.linspace(0, 2 * np.pi, 11, endpoint=False))
    z = m0.point(prog.tracked[0])[0] + 0.02 * (rng.standard_normal(11)
                                                + 1j * rng.standard_normal(11))
    for rows in (slice(None), slice(0, 1), slice(5, 8)):  # the Newton steps stop per population
        out = {}
        for backend in ("numpy", "numba"):
            jit.set_backend(backend)
            out[backend] = solve_ordered_inputs(prog, X[rows], prog.tracked[0], z, closed=closed,
                                                direction=direction)
        a, b = out["numpy"], out["numba"]
        np.testing.assert_array_equal(b.inputs, a.inputs)
        np.testing.assert_array_equal(b.direction, a.direction)
        np.testing.assert_array_equal(b.d2, a.d2)
        if rows == slice(None):
            assert np.isfinite(a.d2).any() and not np.isfinite(a.d2).all()


def test_a_bad_thread_count_is_reported_with_the_mode(monkeypatch) -> None:
    monkeypatch.setenv("MECHSYNTH_THREADS", "two")
    monkeypatch.setattr(jit, "_mode", None)
    monkeypatch.setattr(jit, "_threads", None)
    with pytest.raises(ValueError, match=r"MECHSYNTH_THREADS='two'.*integer >= 1"):
        jit.backend()


@pytest.mark.parametrize("name", [n for n in LIBRARY + list(EXTRA) if n != "slider_block"])
def test_constraints_along_the_arc_are_the_same_under_either_backend(name: str) -> None:
    """A path task's constraints along its input arc (each dyad's largest margin, its
    least and largest transmission angle: jit_extrema) equal numpy's to the bit, with
    free timing and with inputs solved in order, on designs that assemble and that do
    not."""
    from mechsynth.problems.path import PathProblem

    prog = _program(name)
    lk = linkage_from_toml(EXTRA[name]) if name in EXTRA else load_linkage(name)
    x = prog.default_design()
    m0 = prog(x, np.linspace(0.3, 0.3 + 2 * np.pi, 36, endpoint=False))
    z = m0.point(prog.tracked[0])[0]
    z = z[np.isfinite(z)][::4][:7]  # where the working design assembles
    rng = np.random.default_rng(5)
    from mechsynth.kinematics.solve import input_grid

    full_turn = input_grid(prog, 8)[2]  # ordered inputs need a crank over a full turn
    for enc in ("increments", "ordered") if full_turn else ("increments",):
        prob = PathProblem(np.c_[z.real, z.imag], linkage=lk, crank_variables=enc)
        lo, hi = prob.lower, prob.upper
        X = lo + rng.random((60, prob.dim)) * (hi - lo)
        # half near the working design: most of them assemble
        xp = prob.program.default_design()
        X[:30, prob._prog_idx] = xp * (1.0 + 0.05 * rng.uniform(-1, 1, (30, xp.size)))
        X = np.clip(X, lo, hi)
        names = [c for c in prob.constraint_names if c.startswith(
            ("motion_assembly[", "transmission_min[", "transmission_max["))]
        out = {}
        for backend in ("numpy", "numba"):
            jit.set_backend(backend)
            out[backend] = prob.evaluate(X)
        a, b = out["numpy"], out["numba"]
        np.testing.assert_array_equal(b.g, a.g, err_msg=f"{name} {enc}")
        np.testing.assert_array_equal(b.f, a.f, err_msg=f"{name} {enc}")
        if names and enc == "increments":
            cols = [prob.constraint_names.index(c) for c in names]
            assert np.isfinite(a.g[:, cols]).any(), "some designs assemble along the arc"
