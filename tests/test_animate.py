"""Animation of a design through its motion cycle: problem ``cycle()``, GIF, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from mechsynth.cli import main
from mechsynth.errors import UserError
from mechsynth.problems import get_problem
from mechsynth.problems.biped import table6_design
from mechsynth.problems.knee_data import TABLE4_DESIGN
from mechsynth.report.animate import animate

N = 36
KNEE_THETA2 = {f"theta2_{i}": 0.5 + 0.35 * i for i in range(1, 7)}


def knee_design(problem):
    """Seed 000's published dimensions (assembled over the whole turn, sigma = tau = +1)."""
    d = {**TABLE4_DESIGN, **KNEE_THETA2}
    return problem.design_vector({k: d[k] for k in problem.variables})


def path_problem():
    t = np.linspace(0.0, 2.0 * np.pi, 9)[:-1]
    return get_problem("path", targets=np.c_[np.cos(t), 0.5 * np.sin(t)])


def path_design(problem, r=(1.0, 0.3, 1.1, 0.8)):
    d = {"x0": 0.1, "y0": -0.2, "theta0": 0.3, "r1": r[0], "r2": r[1], "r3": r[2],
         "r4": r[3], "rcx": 0.4, "rcy": 0.3, "theta2_1": 0.2, "rotation": 1.0, "sigma": 1.0}
    for v in problem.variables:
        d.setdefault(v, 0.6)  # the increments dtheta2_k
    return problem.design_vector(d)


def cases():
    knee = get_problem("knee")
    four = get_problem("knee", formulation="fourbar")
    biped = get_problem("biped")
    solved = get_problem("biped", cranks="solved")
    path = path_problem()
    xb = table6_design(2)
    return {
        "knee": (knee, knee_design(knee)),
        "knee-fourbar": (four, knee_design(four)),
        "biped-variables": (biped, xb),
        "biped-solved": (solved, xb[:17]),
        "path": (path, path_design(path)),
    }


CASES = cases()


def _check_shape(cyc, n):
    assert set(cyc) == {"angles", "frames", "unit"}
    assert len(cyc["angles"]) == len(cyc["frames"]) == n
    json.dumps(cyc, allow_nan=False)
    a = np.array(cyc["angles"])
    assert np.all((a >= 0.0) & (a < 2.0 * np.pi))
    step = np.mod(np.diff(np.unwrap(a)), 2.0 * np.pi)  # one direction, even steps
    step = np.minimum(step, 2.0 * np.pi - step)
    assert np.allclose(step, 2.0 * np.pi / n, atol=1e-12)
    for f in cyc["frames"]:
        assert set(f) == {"joints", "links", "ternary", "point"}
        for lk in f["links"] + f["ternary"]:
            assert all(j in f["joints"] for j in lk)
        for p in list(f["joints"].values()) + ([f["point"]] if f["point"] else []):
            assert len(p) == 2 and all(math.isfinite(v) for v in p)


def _edges(frame):
    out = {tuple(lk) for lk in frame["links"]}
    for t in frame["ternary"]:
        out |= {(t[i], t[(i + 1) % len(t)]) for i in range(len(t))}
    return out


def _check_rigid(cyc):
    lengths: dict[tuple[str, str], list[float]] = {}
    for f in cyc["frames"]:
        js = f["joints"]
        for a, b in _edges(f):
            lengths.setdefault((a, b), []).append(math.dist(js[a], js[b]))
    assert lengths
    for edge, v in lengths.items():
        v = np.array(v)
        assert np.ptp(v) <= 1e-9 * max(v.mean(), 1e-300), (edge, np.ptp(v), v.mean())


@pytest.mark.parametrize("name", list(CASES))
def test_cycle_frames_json_and_rigid_links(name):
    problem, x = CASES[name]
    cyc = problem.cycle(x, n_frames=N)
    _check_shape(cyc, N)
    assert cyc["unit"] == problem.length_unit
    full = [f for f in cyc["frames"] if f["links"] and len(f["joints"]) == max(
        len(g["joints"]) for g in cyc["frames"])]
    assert len(full) == N  # these designs assemble over the whole turn
    _check_rigid(cyc)
    assert all(f["point"] is not None for f in cyc["frames"]) or name.startswith("knee")


def test_cycle_starts_at_the_first_precision_point():
    """Frame 0 is the design's own first position: its tracked point is describe()'s."""
    for name in ("knee", "knee-fourbar", "path"):
        problem, x = CASES[name]
        p0 = problem.cycle(x, n_frames=8)["frames"][0]["point"]
        assert p0 == pytest.approx(problem.describe(x)["points"]["generated"][0], rel=1e-9)
    for name in ("biped-variables", "biped-solved"):
        problem, x = CASES[name]
        frames = problem.cycle(x, n_frames=8)["frames"]
        assert frames[0]["point"] == frames[0]["joints"]["E"]
        foot = problem.describe(x)["foot_positions"][-1]["foot"]  # k = n, x_ini
        assert frames[0]["point"] == pytest.approx(foot, rel=1e-9)


def test_biped_cranks_settings_give_the_same_motion():
    a = CASES["biped-variables"][0].cycle(CASES["biped-variables"][1], n_frames=12)
    b = CASES["biped-solved"][0].cycle(CASES["biped-solved"][1], n_frames=12)
    pa = np.array([f["point"] for f in a["frames"]])
    pb = np.array([f["point"] for f in b["frames"]])
    # same dimensions, same direction; the start (θ2^n solved vs given) differs slightly
    assert pa.shape == pb.shape
    assert np.abs(pa - pb).max() < 0.02


def test_non_assembling_designs_give_missing_joints():
    path = path_problem()
    cyc = path.cycle(path_design(path, r=(1.0, 0.9, 0.5, 0.5)), n_frames=N)  # BD > 1 breaks
    _check_shape(cyc, N)
    missing = [f for f in cyc["frames"] if "C" not in f["joints"]]
    present = [f for f in cyc["frames"] if "C" in f["joints"]]
    assert missing and present
    assert all(f["point"] is None and ["B", "C"] not in f["links"] for f in missing)
    _check_rigid(cyc)

    knee = get_problem("knee")
    x = knee_design(knee)
    x[2] = x[3] = 1.0  # r3 = r4 = 1 mm: the lower loop never closes
    cyc = knee.cycle(x, n_frames=N)
    _check_shape(cyc, N)
    assert all("C" not in f["joints"] and f["point"] is None for f in cyc["frames"])
    assert all({"A", "B", "D"} <= set(f["joints"]) for f in cyc["frames"])

    for problem, xb in (CASES["biped-variables"], CASES["biped-solved"]):
        xb = xb.copy()
        xb[:14] = 0.01  # nothing but the crank and ground assemble
        xb[3] = 0.0
        cyc = problem.cycle(xb, n_frames=N)
        _check_shape(cyc, N)
        assert all("E" not in f["joints"] and f["point"] is None for f in cyc["frames"])


def test_cycle_rejects_bad_frame_counts():
    problem, x = CASES["path"]
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ValueError, match="n_frames"):
            problem.cycle(x, n_frames=bad)
    for name in ("knee", "knee-fourbar", "biped-variables", "biped-solved", "path"):
        with pytest.raises(ValueError, match="variables"):
            CASES[name][0].cycle(np.ones(5))


def test_animate_writes_a_gif_with_one_image_per_frame(tmp_path):
    problem, x = CASES["biped-variables"]
    cyc = problem.cycle(x, n_frames=6)
    targets = problem.describe(x)["points"]["targets"]
    out = animate(cyc, tmp_path / "leg.gif", fps=10, title="biped", targets=targets)
    assert out == tmp_path / "leg.gif" and out.stat().st_size > 1000
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 6
    # a cycle that does not assemble anywhere still animates
    xb = x.copy()
    xb[:14] = 0.01
    out = animate(problem.cycle(xb, n_frames=6), tmp_path / "broken.gif",
                  targets=[[0.0, -0.3], None, [None, None]])
    with Image.open(out) as im:
        assert im.n_frames == 6
    with pytest.raises(ValueError, match="no frames"):
        animate({"frames": []}, tmp_path / "x.gif")
    with pytest.raises(ValueError, match="fps"):
        animate(cyc, tmp_path / "x.gif", fps=0)


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_animate_result_json(tmp_path, capsys):
    out = tmp_path / "k"
    rc, _, _ = run_cli(capsys, "run", "knee", "--max-evals", "3000", "--out", str(out), "-q",
                       "--no-plot")
    assert rc == 0
    rc, stdout, err = run_cli(capsys, "animate", str(out / "result.json"), "--frames", "6",
                              "--fps", "12")
    assert rc == 0, err
    gif = out / "result.gif"
    assert f"wrote {gif}" in stdout
    with Image.open(gif) as im:
        assert im.n_frames == 6
    other = tmp_path / "other.gif"
    rc, _, err = run_cli(capsys, "animate", str(out / "result.json"), "--frames", "4",
                         "--out", str(other))
    assert rc == 0, err
    with Image.open(other) as im:
        assert im.n_frames == 4


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (None, "cannot read"),
        ("{nope", "not valid JSON"),
        ('{"a": 1}', "not a mechsynth result"),
        ('{"problem": "gear", "design": {}}', "unknown problem 'gear'"),
        ('{"problem": "knee", "problem_settings": {"zz": 1}, "design": {}}', "zz"),
        ('{"problem": "knee", "design": {"r1": 1}}', "missing variable"),
    ],
)
def test_cli_animate_bad_input_is_one_error_line(tmp_path, capsys, content, needle):
    f = tmp_path / "result.json"
    if content is not None:
        f.write_text(content)
    rc, _, err = run_cli(capsys, "animate", str(f))
    assert rc == 2
    assert err.startswith("error: ") and needle in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
    assert not (tmp_path / "result.gif").exists()


def test_animate_writes_an_mp4_where_an_encoder_is_present(tmp_path, monkeypatch):
    """An MP4 through imageio-ffmpeg (a test extra): a real H.264 file, every frame in it,
    read back with ffmpeg itself; without the extra, one clear error."""
    import subprocess
    import sys

    problem, x = CASES["biped-variables"]
    cyc = problem.cycle(x, n_frames=8)
    try:
        import imageio_ffmpeg
    except ImportError:
        monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
        with pytest.raises(UserError, match="mechsynth\\[video\\]"):
            animate(cyc, tmp_path / "leg.mp4")
        pytest.skip("imageio-ffmpeg is not installed (pip install '.[video]'): the MP4 "
                    "itself is not tested")
    out = animate(cyc, tmp_path / "leg.mp4", fps=10, title="biped")
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 2000
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-i", str(out)],
                           capture_output=True, text=True)
    assert "Video: h264" in probe.stderr
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 8
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(UserError, match="mechsynth\\[video\\]"):
        animate(cyc, tmp_path / "again.mp4")
