"""The interactive HTML report in a real headless browser (Debian's chromium, headless mode).

The page is opened from disk with no network at a given slider frame
(``#frame=K``); the DOM chromium dumps after loading must hold no script error
and every joint where the kinematics put it at that frame's input (to 1e-6 of
the drawing's size).  A knee result's page carries the stability diagram: its
data are the knee suite's in ``knee.png``'s anatomical frame, and its lines, ICR
path and marker are in the DOM where those data put them.  Screenshots are kept in
``MECHSYNTH_TEST_ARTIFACTS``
(default ``out/test-artifacts`` in the repository, which git ignores).  Without a
chromium the browser tests are skipped, saying so; CI installs one (``.ci/run``).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.problems import get_problem

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser"),
                             shutil.which("google-chrome")) if p), None)
needs_browser = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine "
                                   "(apt-get install chromium; .ci/run does)")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--mute-audio"]


def _browser(args: list[str], profile: Path) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def path_result(tmp_path_factory):
    d = tmp_path_factory.mktemp("html")
    t = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    (d / "t.csv").write_text("".join(f"{np.cos(a):.6f},{0.5 * np.sin(a):.6f}\n" for a in t))
    rc = main(["run", "path", "--targets", str(d / "t.csv"), "--max-evals", "3000",
               "--out", str(d / "r"), "-q", "--no-plot"])
    assert rc == 0
    return d / "r" / "result.json"


def test_report_is_self_contained(path_result, capsys):
    assert main(["report", str(path_result), "--frames", "60"]) == 0
    page = path_result.with_suffix(".html").read_text()
    assert "http://" not in page.replace("http://www.w3.org/2000/svg", "")
    assert "https://" not in page and "<script src" not in page and "<link" not in page
    data = json.loads(re.search(r'<script type="application/json" id="data">(.*?)</script>',
                                page, re.S).group(1))
    assert len(data["cycle"]["frames"]) == 60 and data["report"]["headline"] == "rms_distance"


@needs_browser
@pytest.mark.parametrize("frame", [0, 17, 41])
def test_slider_puts_each_joint_where_the_kinematics_do(path_result, tmp_path, frame):
    assert main(["report", str(path_result), "--frames", "60", "--out",
                 str(tmp_path / "r.html")]) == 0
    url = (tmp_path / "r.html").as_uri() + f"#frame={frame}"
    p = _browser(["--dump-dom", url], tmp_path / "profile")
    assert p.returncode == 0, p.stderr[-2000:]
    dom = p.stdout
    assert 'id="errors"></div>' in dom, re.search(r'id="errors"[^<]*', dom).group(0)
    found = re.findall(r'<circle cx="([^"]+)" cy="([^"]+)"[^>]*data-joint="(\w+)"', dom)
    circles = {j: (float(cx), float(cy)) for cx, cy, j in found}
    data = json.loads(path_result.read_text())
    prob = get_problem("path", **data["problem_settings"])
    x = prob.design_vector(data["design"])
    cyc = prob.cycle(x, n_frames=60)
    q = cyc["angles"][frame]
    m = prob.motion(x[None, :], np.array([[q]]))
    size = max(np.ptp([v[0] for v in circles.values()]), np.ptp([v[1] for v in circles.values()]))
    assert set(circles) == set(prob.program.joints)
    for j, (cx, cy) in circles.items():
        assert abs(cx - float(m.x[j][0, 0])) <= 1e-6 * size, j
        assert abs(cy - float(m.y[j][0, 0])) <= 1e-6 * size, j
    assert f"{np.degrees(q):.2f}°" in dom


@needs_browser
def test_screenshot_is_kept(path_result, tmp_path):
    assert main(["report", str(path_result), "--out", str(tmp_path / "r.html")]) == 0
    art = Path(os.environ.get("MECHSYNTH_TEST_ARTIFACTS", ROOT / "out" / "test-artifacts"))
    art.mkdir(parents=True, exist_ok=True)
    shot = art / "report-path.png"
    p = _browser(["--window-size=1200,1400", f"--screenshot={shot}",
                  (tmp_path / "r.html").as_uri() + "#frame=10"], tmp_path / "profile")
    assert p.returncode == 0, p.stderr[-2000:]
    assert shot.stat().st_size > 20_000
    print(f"screenshot: {shot}")


def test_report_of_a_knee_and_bad_input(knee_runs, tmp_path, capsys):
    res = knee_runs(1000)
    assert main(["report", str(res)]) == 0
    assert res.with_suffix(".html").stat().st_size > 10_000
    capsys.readouterr()
    (tmp_path / "bad.json").write_text("{}")
    assert main(["report", str(tmp_path / "bad.json")]) == 2
    assert "not a mechsynth result" in capsys.readouterr().err


# ---------------------------------------------------------------- the knee's stability diagram
#: two knee runs: with 1000 evaluations the knee flexes turning the crank against the
#: designed stroke and its ICR in full extension lies metres away (clipped); with 3000
#: it flexes along the stroke and every ICR of the path is in view.
KNEE_BUDGETS = (1000, 3000)


@pytest.fixture(scope="module")
def knee_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("knee")
    done: dict[int, Path] = {}

    def run(n: int) -> Path:
        if n not in done:
            assert main(["run", "knee", "--max-evals", str(n), "--out", str(d / f"k{n}"), "-q",
                         "--no-plot"]) == 0
            done[n] = d / f"k{n}" / "result.json"
        return done[n]

    return run


@pytest.fixture(scope="module")
def knee_page(knee_runs):
    res = knee_runs(KNEE_BUDGETS[0])
    page = res.with_name("stability.html")
    assert main(["report", str(res), "--out", str(page)]) == 0
    return page


def _data(page: str) -> dict:
    return json.loads(re.search(r'<script type="application/json" id="data">(.*?)</script>',
                                page, re.S).group(1))


def _close(a, b, tol: float = 1e-9) -> None:
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                               rtol=0, atol=tol)


@pytest.mark.parametrize("budget", KNEE_BUDGETS)
def test_stability_data_are_the_knee_suites_in_knee_pngs_frame(knee_runs, tmp_path, budget):
    import matplotlib.pyplot as plt

    from mechsynth.report import knee_plots as kp

    res = knee_runs(budget)
    assert main(["report", str(res), "--out", str(tmp_path / "k.html")]) == 0
    S = _data((tmp_path / "k.html").read_text())["stability"]
    data = json.loads(res.read_text())
    ks = data["report"]["knee_suite"]
    fr = kp._Frame(ks)
    leg = {k: fr(v)[0] for k, v in ks["leg"].items() if k != "moment_arm_mm"}
    for k, v in leg.items():
        _close(S["leg"][k], v)
    hip, heel, toe, tka = leg["hip"], leg["heel"], leg["toe"], leg["tka"]
    d = float(ks["leg"]["moment_arm_mm"])
    hx_heel, hx_toe = kp._shifted(heel, hip, d, +1.0), kp._shifted(toe, hip, d, -1.0)
    through = {"tka": [tka, hip], "heel": [heel, hip], "heel-moved": [heel, hx_heel],
               "toe": [toe, hip], "toe-moved": [toe, hx_toe]}
    assert [ln["id"] for ln in S["lines"]] == list(through)
    for ln in S["lines"]:
        _close(ln["through"], through[ln["id"]])
    apex = kp._intersect(heel, hx_heel, toe, hx_toe)
    if np.isfinite(apex).all() and apex[1] < hip[1]:
        _close(S["zone"], [apex, kp._at_height(heel, hx_heel, hip[1]),
                           kp._at_height(toe, hx_toe, hip[1])])
    else:
        assert S["zone"] is None
    chain = np.array([hip, [0.0, 0.0], leg["ankle"], heel, toe, leg["ankle"]])
    _close(S["chain"], chain)
    inc = math.radians(20.0)  # knee.png's leg at heel strike, set aside
    rot = np.array([[math.cos(inc), -math.sin(inc)], [math.sin(inc), math.cos(inc)]])
    off = np.array([-heel[0] + 2.2 * abs(toe[0] - heel[0]) + 250.0, 0.0])
    _close(S["heel_strike"], (chain - heel) @ rot.T + heel + off)
    # the ICR path: the points knee.png draws
    fl, zone = kp._arr(ks["flexion_deg"]), kp._arr(ks["zone_margin_mm"])
    icr = fr(kp._pts(ks["icr"]))
    path_deg = float(ks["settings"]["icr_path_deg"])
    sel = (fl <= path_deg + 1e-9) & np.isfinite(icr).all(axis=1) & np.isfinite(zone)
    idx = np.flatnonzero(sel)
    assert len(idx) > 1
    I = S["icr"]
    assert I["index"] == idx.tolist()
    _close(I["points"], icr[sel])
    _close(I["flexion_deg"], fl[sel])
    _close(I["zone_margin_mm"], zone[sel])
    _close(I["alpha_mm"], kp._arr(ks["alpha_mm"])[sel])
    assert I["segments"] == [[j, j + 1] for j in range(len(idx) - 1) if idx[j + 1] == idx[j] + 1]
    # the views: the knee's framed as knee.png's panel (b); every drawn line on its line
    env = ks["envelope"]
    mech = np.array([v for v in env["poses"][0]["joints"].values() if v is not None],
                    dtype=float).reshape(-1, 2)
    _close(list(S["mechanism"]["joints"].values()), mech)
    size = float(np.ptp(mech, axis=0).max())
    near = sel & (np.hypot(icr[:, 0], icr[:, 1]) <= 4.0 * max(size, 20.0))
    fig, ax = plt.subplots()
    kp._view(ax, np.vstack([mech, icr[near], [[0.0, 0.0]]]), pad=0.25, min_size=40.0)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    plt.close(fig)
    _close(S["views"]["knee"]["box"], [x0, y0, x1, y1])
    for name, (lo, hi) in (("leg", (heel[1], hip[1] + 40.0)), ("knee", (y0, y1))):
        V = S["views"][name]
        for ln in S["lines"]:
            (a, b), (p, q) = through[ln["id"]], V["segments"][ln["id"]]
            _close([p[1], q[1]], [lo, hi])
            for e in (p, q):  # on the line through a and b
                u, w = b - a, np.asarray(e) - a
                assert abs(u[0] * w[1] - u[1] * w[0]) / np.hypot(*u) <= 1e-9, (name, ln["id"])
        box = V["box"]
        assert V["outside"] == sum(1 for p in icr[sel] if not (
            box[0] <= p[0] <= box[2] and box[1] <= p[1] <= box[3]))
        if name == "leg":  # the leg's view is set by the leg, not by a far ICR
            assert box[0] <= min(chain[:, 0]) and box[2] >= max(chain[:, 0])
            assert box[1] <= min(chain[:, 1]) and box[3] >= hip[1]
    assert S["views"]["leg"]["box"][3] - S["views"]["leg"]["box"][1] < 1.2 * (
        hip[1] - heel[1])


@pytest.mark.parametrize("budget", KNEE_BUDGETS)
def test_stability_marker_follows_the_slider_within_the_icr_path(knee_runs, tmp_path, budget):
    """Frame by frame, the flexion and the marked ICR: the suite's trace from full extension
    (the crank turned the way the knee flexes) sampled densely is the oracle."""
    res = knee_runs(budget)
    assert main(["report", str(res), "--out", str(tmp_path / "k.html"), "--frames", "90"]) == 0
    C = _data((tmp_path / "k.html").read_text())["stability"]["cycle"]
    data = json.loads(res.read_text())
    ks, st = data["report"]["knee_suite"], data["report"]["knee_suite"]["settings"]
    prob = get_problem("knee", **data["problem_settings"])
    x = prob.design_vector(data["design"])
    angles = np.array(prob.cycle(x, n_frames=90)["angles"])
    full = prob.full_design(x)  # the paper's 19 (a default run solves its stroke ends)
    q_ext = float(full[prob.full_variables.index("theta2_1")])
    direction = int(ks["stroke"]["flexion_input_direction"])
    sg = float(st["flexion_sign"])

    def rel(q):
        m = prob.program(full[None, : prob.program.dim], np.asarray(q, dtype=float))
        r = m.link_angle(st["thigh_link"])[0]
        if st["shank_link"] != "ground":
            r = r - m.link_angle(st["shank_link"])[0]
        return np.where(m.assembled[0], r, np.nan)

    t = np.linspace(0.0, 2 * np.pi, 72001)
    r = rel(q_ext + direction * t)
    phi = sg * np.degrees(np.unwrap(r - r[0]))
    upto = min(float(st["icr_path_deg"]), float(ks["max_flexion_deg"]))
    ok = np.isfinite(phi) & (phi <= upto + 1e-9)
    ok[1:] &= phi[1:] > phi[:-1]
    end = int(np.argmin(ok)) if not ok.all() else len(t)
    t_last = t[end - 1]
    s = np.mod(direction * (angles - q_ext), 2 * np.pi)
    s[s > 2 * np.pi - 1e-9] = 0.0
    rel0 = rel([q_ext])[0]
    fr_deg = sg * np.degrees((rel(angles) - rel0 + np.pi) % (2 * np.pi) - np.pi)
    fl = np.array(ks["flexion_deg"], dtype=float)
    icr = np.array([[np.nan, np.nan] if p is None else p for p in ks["icr"]], dtype=float)
    icr = (icr - ks["leg"]["knee_reference"]) @ np.array([ks["anterior"], ks["proximal"]]).T
    on = fl <= upto + 1.0
    marked = [k for k, p in enumerate(C["icr"]) if p is not None]
    assert 0 in marked
    for k in range(len(angles)):
        if abs(s[k] - t_last) < 1e-3:
            continue  # at the end of the trace within its sampling
        assert (k in marked) == (s[k] < t_last), k
        if k in marked:
            assert abs(C["flexion_deg"][k] - fr_deg[k]) <= 1e-9, k
            want = [np.interp(fr_deg[k], fl[on], icr[on, i]) for i in (0, 1)]
            _close(C["icr"][k], want, 1e-9 * max(1.0, float(np.abs(icr[on]).max())))
        elif C["flexion_deg"][k] is not None:
            assert abs(C["flexion_deg"][k] - fr_deg[k]) <= 1e-4, k


def test_other_problems_pages_have_no_stability_panel(path_result, tmp_path):
    assert main(["report", str(path_result), "--out", str(tmp_path / "p.html")]) == 0
    page = (tmp_path / "p.html").read_text()
    assert "stability" not in _data(page)
    assert 'id="stab-' not in page and "function mechsynthStability" not in page


def _tags(svg: str, tag: str) -> list[dict[str, str]]:
    return [dict(re.findall(r'([\w:-]+)="([^"]*)"', a))
            for a in re.findall(rf"<{tag}\b([^>]*)>", svg)]


@needs_browser
@pytest.mark.parametrize("where", ["on the ICR path", "off the ICR path"])
def test_stability_diagram_in_a_browser(knee_page, tmp_path, where):
    S = _data(knee_page.read_text())["stability"]
    C = S["cycle"]
    marked = [k for k, p in enumerate(C["icr"]) if p is not None]
    frame = marked[len(marked) // 2] if where == "on the ICR path" else next(
        k for k, p in enumerate(C["icr"]) if p is None)
    p = _browser(["--dump-dom", knee_page.as_uri() + f"#frame={frame}"], tmp_path / "profile")
    assert p.returncode == 0, p.stderr[-2000:]
    dom = p.stdout
    assert 'id="errors"></div>' in dom, re.search(r'id="errors"[^<]*', dom).group(0)
    for name in ("leg", "knee"):
        svg = re.search(rf'<svg id="stab-{name}"(.*?)</svg>', dom, re.S).group(1)
        V = S["views"][name]
        x0, y0, x1, y1 = V["box"]
        size = max(x1 - x0, y1 - y0)
        lines = {e["data-line"]: e for e in _tags(svg, "line") if "data-line" in e}
        assert set(lines) == {ln["id"] for ln in S["lines"]}
        for lid, e in lines.items():
            (a, b) = V["segments"][lid]
            got = [float(e[k]) for k in ("x1", "y1", "x2", "y2")]
            assert max(abs(g - w) for g, w in zip(got, [*a, *b], strict=True)) <= 1e-6 * size
        circles = _tags(svg, "circle")
        icr = [e for e in circles if "data-icr" in e]
        assert len(icr) == len(S["icr"]["points"])
        for e in icr:
            q = S["icr"]["points"][int(e["data-icr"])]
            assert abs(float(e["cx"]) - q[0]) <= 1e-6 * size
            assert abs(float(e["cy"]) - q[1]) <= 1e-6 * size
        segs = [e for e in _tags(svg, "line") if "data-icr-segment" in e]
        assert len(segs) == len(S["icr"]["segments"])
        assert ('data-zone=' in svg) == (S["zone"] is not None)
        assert ("data-clipped" in svg) == (V["outside"] > 0)
        mark = [e for e in circles if e.get("data-marker") == "icr"]
        if where == "on the ICR path":
            assert len(mark) == 1
            assert abs(float(mark[0]["cx"]) - C["icr"][frame][0]) <= 1e-6 * size
            assert abs(float(mark[0]["cy"]) - C["icr"][frame][1]) <= 1e-6 * size
        else:
            assert mark == []
    status = re.search(r'id="stab-status"[^>]*>([^<]*)<', dom).group(1)
    f = C["flexion_deg"][frame]
    assert f is None or f"{f:.2f}°" in status
    assert ("ICR (" in status) == (where == "on the ICR path")
    assert 'id="stab-colourbar"' in dom
    assert math.isfinite(S["vmax"]) and S["vmax"] > 0


@needs_browser
def test_stability_screenshot_is_kept(knee_page, tmp_path):
    S = _data(knee_page.read_text())["stability"]
    frame = next(k for k, p in enumerate(S["cycle"]["icr"]) if p is not None and k > 0)
    art = Path(os.environ.get("MECHSYNTH_TEST_ARTIFACTS", ROOT / "out" / "test-artifacts"))
    art.mkdir(parents=True, exist_ok=True)
    shot = art / "report-knee.png"
    p = _browser(["--window-size=1200,1800", f"--screenshot={shot}",
                  knee_page.as_uri() + f"#frame={frame}"], tmp_path / "profile")
    assert p.returncode == 0, p.stderr[-2000:]
    assert shot.stat().st_size > 20_000
    print(f"screenshot: {shot}")
