"""The interactive HTML report in a real headless browser (Debian's chromium, headless mode).

The page is opened from disk with no network at a given slider frame
(``#frame=K``); the DOM chromium dumps after loading must hold no script error
and every joint where the kinematics put it at that frame's input (to 1e-6 of
the drawing's size).  A screenshot is kept in ``MECHSYNTH_TEST_ARTIFACTS``
(default ``out/test-artifacts`` in the repository, which git ignores).  Without a
chromium the browser tests are skipped, saying so; CI installs one (``.ci/run``).
"""

from __future__ import annotations

import json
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


def test_report_of_a_knee_and_bad_input(tmp_path, capsys):
    rc = main(["run", "knee", "--max-evals", "2000", "--out", str(tmp_path / "k"), "-q",
               "--no-plot"])
    assert rc == 0
    assert main(["report", str(tmp_path / "k" / "result.json")]) == 0
    assert (tmp_path / "k" / "result.html").stat().st_size > 10_000
    capsys.readouterr()
    (tmp_path / "bad.json").write_text("{}")
    assert main(["report", str(tmp_path / "bad.json")]) == 2
    assert "not a mechsynth result" in capsys.readouterr().err
