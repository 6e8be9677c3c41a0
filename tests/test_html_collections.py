"""The HTML reports of a study's store, a size front and a Pareto set (issue 14).

Each is built here at the least budget that gives real designs (a 4-run study of
the path problem, a 2-bound knee front, a 3-term four-bar knee Pareto set), then:
the page is self-contained; the JSON it embeds equals what the store or the
folder holds (the per-cell statistics those of ``study/stats.py``); and, in
Debian's headless chromium (as ``test_html_report.py``; skipped, saying so,
without one) it loads with no script or console error, draws one box per cell
with a feasible run and one mark per front point, and, opened at
``#run=ID&frame=K`` / ``#point=K&frame=F``, draws every joint of that design
where the kinematics put it at that input (to 1e-6 of the drawing's size).
Screenshots go to ``MECHSYNTH_TEST_ARTIFACTS`` (default ``out/test-artifacts``).
"""

from __future__ import annotations

import json
import os
import re
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.problems import get_problem
from test_html_report import ROOT, _browser, needs_browser

TARGETS = [[round(float(np.cos(a)), 6), round(0.5 * float(np.sin(a)), 6)]
           for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
STUDY = f"""name = "tiny-path"
seeds = 2
root_seed = 11

[[problems]]
name = "path"
settings = {{ targets = {json.dumps(TARGETS)} }}

[[algorithms]]
name = "lshade"
settings = {{ polish = false }}

[grid]
"algorithm.max_evaluations" = [300, 1500]
"""


def _data(page: str) -> dict:
    return json.loads(re.search(r'<script type="application/json" id="data">(.*?)</script>',
                                page, re.S).group(1))


def _self_contained(page: str) -> None:
    assert "http://" not in page.replace("http://www.w3.org/2000/svg", "")
    assert "https://" not in page and "<script src" not in page and "<link" not in page


def _same(a: object, b: object) -> None:
    """Equal as JSON (tuples are lists, non-finite numbers null)."""
    from mechsynth.run import jsonable

    assert json.loads(json.dumps(jsonable(a))) == json.loads(json.dumps(jsonable(b)))


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    from mechsynth.study import SerialExecutor, load_study, run_study

    d = tmp_path_factory.mktemp("study")
    (d / "s.toml").write_text(STUDY)
    spec = load_study(d / "s.toml")
    out = run_study(spec, out=d / "o", executor=SerialExecutor())
    assert out.ran == 4
    return spec, out.db


@pytest.fixture(scope="module")
def front(tmp_path_factory):
    from mechsynth.front import trace_front

    d = tmp_path_factory.mktemp("front")
    trace_front(bounds=(60, 100), algorithm_settings={"max_evaluations": 20_000}, out_dir=d,
                plot=False)
    return d / "front"


@pytest.fixture(scope="module")
def pareto(tmp_path_factory):
    from mechsynth.pareto import trace_pareto

    d = tmp_path_factory.mktemp("pareto")
    res = trace_pareto("polode,stability,clearance", problem_settings={"formulation": "fourbar"},
                       seed=3, out_dir=d, anchors=False, max_evaluations=3000, plot=False)
    assert len(res.points) >= 2
    return res.pareto_dir


def _joints(dom: str) -> dict[str, tuple[float, float]]:
    found = re.findall(r'<circle cx="([^"]+)" cy="([^"]+)"[^>]*data-joint="(\w+)"', dom)
    return {j: (float(cx), float(cy)) for cx, cy, j in found}


def _check_joints(circles: dict[str, tuple[float, float]], m, names) -> None:
    assert circles and set(circles) <= set(names)
    size = max(np.ptp([v[0] for v in circles.values()]), np.ptp([v[1] for v in circles.values()]))
    for j, (cx, cy) in circles.items():
        assert abs(cx - float(m.x[j][0, 0])) <= 1e-6 * size, j
        assert abs(cy - float(m.y[j][0, 0])) <= 1e-6 * size, j


def _dom(url: str, profile: Path) -> str:
    p = _browser(["--enable-logging=stderr", "--v=0", "--dump-dom", url], profile)
    assert p.returncode == 0, p.stderr[-2000:]
    assert 'id="errors"></div>' in p.stdout, re.search(r'id="errors"[^<]*', p.stdout).group(0)
    assert "Uncaught" not in p.stderr, p.stderr[-2000:]
    return p.stdout


# ------------------------------------------------------------------ study
def test_study_page_holds_the_stores_statistics(study, capsys):
    from mechsynth.study import Store
    from mechsynth.study.stats import objective_summary, study_tables

    spec, db = study
    assert main(["report", str(db)]) == 0
    assert "runs.html" in capsys.readouterr().out
    page = db.with_suffix(".html").read_text()
    _self_contained(page)
    D = _data(page)
    with Store.read(db) as st:
        runs = st.runs()
    t = study_tables(runs, metrics=spec.metrics, cells=spec.cells(), published=spec.published)
    _same(D["cells"], t.cells)
    _same(D["runs"], t.runs)
    _same(D["summary"], objective_summary(t))
    assert D["unit"] == "m²" and D["frames"] == 60 and len(D["summary"]) == spec.n_cells == 2
    for c in D["summary"]:
        vals = [r["objective"] for r in runs if r["cell"] == c["cell"] and r["feasible"]]
        assert c["runs"] == 2 and c["feasible_runs"] == len(vals)
        if vals:
            assert c["best"] == min(vals) and c["worst"] == max(vals)
            assert c["median"] == pytest.approx(float(np.median(vals)), rel=1e-15)
            assert c["mean"] == pytest.approx(float(np.mean(vals)), rel=1e-15)
    # every run is there to select, drawn from its stored result
    assert sorted(map(int, D["designs"])) == sorted(r["id"] for r in runs)
    for r in runs:
        d = D["designs"][str(r["id"])]
        assert d["drawing"] is not None and len(d["drawing"]["cycle"]["frames"]) == 60
        assert [row[0] for row in d["design"]] == list(r["design"])
    # the study's folder gives the same page; --frames sets the frames per design
    assert main(["report", str(db.parent), "--frames", "12", "--out",
                 str(db.parent / "f.html")]) == 0
    D12 = _data((db.parent / "f.html").read_text())
    assert {len(d["drawing"]["cycle"]["frames"]) for d in D12["designs"].values()} == {12}


@needs_browser
def test_study_page_in_a_browser(study, tmp_path):
    from mechsynth.study import Store

    _, db = study
    page = tmp_path / "runs.html"
    assert main(["report", str(db), "--out", str(page)]) == 0
    with Store.read(db) as st:
        runs = st.runs()
    D = _data(page.read_text())
    run = max(runs, key=lambda r: r["id"])
    dom = _dom(page.as_uri() + f"#run={run['id']}&frame=23", tmp_path / "profile")
    assert len(re.findall(r'<g class="box" data-cell="\d+"', dom)) == sum(
        1 for c in D["summary"] if c["feasible_runs"])
    assert len(re.findall(r'data-run="\d+"', dom)) == sum(1 for r in runs if r["feasible"])
    assert f'data-selected="{run["id"]}"' in dom
    prob = get_problem("path", **run["problem_settings"])
    x = prob.design_vector(run["design"])
    q = prob.cycle(x, n_frames=60)["angles"][23]
    _check_joints(_joints(dom), prob.motion(x[None, :], np.array([[q]])), prob.program.joints)
    assert set(_joints(dom)) == set(prob.program.joints)
    assert f"{np.degrees(q):.2f}°" in dom


def test_a_run_whose_problem_draws_no_linkage_shows_its_tables(tmp_path, monkeypatch):
    from mechsynth.study import SerialExecutor, load_study, run_study
    from test_study_fakes import register, study_toml

    register(monkeypatch)
    (tmp_path / "f.toml").write_text(study_toml(seeds=2, generations=3))
    out = run_study(load_study(tmp_path / "f.toml"), out=tmp_path / "o",
                    executor=SerialExecutor())
    assert main(["report", str(out.db)]) == 0
    D = _data(out.db.with_suffix(".html").read_text())
    assert len(D["designs"]) == 4
    for d in D["designs"].values():
        assert d["drawing"] is None and "draws no linkage" in d["note"]
        assert [row[0] for row in d["design"]] == ["a", "b", "c"]


def test_box_figures_are_matplotlibs_and_the_study_definition_round_trips():
    from matplotlib.cbook import boxplot_stats

    from mechsynth.study import preset
    from mechsynth.study.spec import spec_from_definition
    from mechsynth.study.stats import box_stats, log_scale

    rng = np.random.default_rng(5)
    for n in (1, 2, 5, 40):
        v = list(np.exp(rng.normal(size=n) * 3))
        ours, ref = box_stats(v), boxplot_stats(np.array(v))[0]
        for k in ("q1", "med", "q3", "whislo", "whishi"):
            assert ours["median" if k == "med" else k] == pytest.approx(ref[k], rel=1e-12), k
        assert sorted(ours["fliers"]) == pytest.approx(sorted(ref["fliers"]))
    assert box_stats([]) is None
    assert log_scale([1e-3, 2.0]) and not log_scale([1.0, 50.0]) and not log_scale([-1.0, 1e3])
    spec = preset("cr-sweep")
    back = spec_from_definition(spec.to_dict())
    assert back.fingerprint() == spec.fingerprint() and back.published == spec.published
    assert [c.label for c in back.cells()] == [c.label for c in spec.cells()]


# ------------------------------------------------------------------ fronts
def test_front_page_holds_the_folders_points(front, capsys):
    assert main(["report", str(front)]) == 0
    page = (front / "report.html").read_text()
    _self_contained(page)
    D = _data(page)
    summary = json.loads((front / "front.json").read_text())
    assert [{k: v for k, v in p.items() if k != "key"} for p in D["points"]] == summary["points"]
    assert [p["key"] for p in D["points"]] == [1, 2]
    for p in D["points"]:
        data = json.loads((front / p["file"]).read_text())
        d = D["designs"][str(p["key"])]
        assert [row[0] for row in d["design"]] == list(data["design"])
        assert len(d["drawing"]["cycle"]["frames"]) == 60
    # front.json itself stands for its folder
    assert main(["report", str(front / "front.json"), "--out", str(front / "again.html")]) == 0
    assert _data((front / "again.html").read_text())["points"] == D["points"]
    # a front written before front.json existed: its L*.json files alone
    old = front.parent / "old"
    old.mkdir()
    for p in D["points"]:
        (old / p["file"]).write_bytes((front / p["file"]).read_bytes())
    assert main(["report", str(old)]) == 0
    Dold = _data((old / "report.html").read_text())
    assert [(p["length_max_mm"], p["best_rms_mm"], p["feasible"]) for p in Dold["points"]] == \
        [(p["length_max_mm"], p["best_rms_mm"], p["feasible"]) for p in D["points"]]


@needs_browser
def test_front_page_in_a_browser(front, tmp_path):
    page = tmp_path / "front.html"
    assert main(["report", str(front), "--out", str(page)]) == 0
    D = _data(page.read_text())
    dom = _dom(page.as_uri() + "#point=2&frame=17", tmp_path / "profile")
    assert len(re.findall(r'data-front="\d+"', dom)) == len(D["points"]) == 2
    data = json.loads((front / D["points"][1]["file"]).read_text())
    prob = get_problem("knee", **data["problem_settings"])
    x = prob.design_vector(data["design"])
    q = prob.cycle(x, n_frames=60)["angles"][17]
    _check_joints(_joints(dom), prob._motion(prob._design(x), [q]), prob.program.joints)
    assert 'data-selected="2"' in dom and f"{np.degrees(q):.2f}°" in dom


def test_pareto_page_holds_the_folders_points(pareto):
    assert main(["report", str(pareto)]) == 0
    page = (pareto / "report.html").read_text()
    _self_contained(page)
    D = _data(page)
    summary = json.loads((pareto / "pareto.json").read_text())
    assert [o["term"] for o in D["objectives"]] == summary["objectives"]
    assert D["objectives"][0]["label"] == "polode RMS" and D["objectives"][0]["unit"] == "mm"
    for p, q in zip(D["points"], summary["points"], strict=True):
        assert {k: v for k, v in p.items() if k not in ("key", "feasible")} == q
        assert p["key"] == q["index"]
        assert p["feasible"] == json.loads((pareto / q["file"]).read_text())["feasible"]
    assert len(D["designs"]) == len(summary["points"])
    assert 'id="xaxis"' in page and 'id="yaxis"' in page  # three terms: pick the axes


@needs_browser
def test_pareto_page_in_a_browser(pareto, tmp_path):
    page = tmp_path / "pareto.html"
    assert main(["report", str(pareto), "--out", str(page)]) == 0
    D = _data(page.read_text())
    k = D["points"][-1]["key"]
    dom = _dom(page.as_uri() + f"#point={k}&frame=41", tmp_path / "profile")
    assert len(re.findall(r'<circle [^>]*data-front="\d+"', dom)) == len(D["points"])
    data = json.loads((pareto / D["points"][-1]["file"]).read_text())
    prob = get_problem("knee", **data["problem_settings"])
    x = prob.design_vector(data["design"])
    q = prob.cycle(x, n_frames=60)["angles"][41]
    _check_joints(_joints(dom), prob._motion(prob._design(x), [q]), prob.program.joints)
    assert f'data-selected="{k}"' in dom


@needs_browser
def test_screenshots_are_kept(study, front, pareto, tmp_path):
    art = Path(os.environ.get("MECHSYNTH_TEST_ARTIFACTS", ROOT / "out" / "test-artifacts"))
    art.mkdir(parents=True, exist_ok=True)
    for name, src, frag in (("study", study[1], "#frame=10"), ("front", front, "#point=2"),
                            ("pareto", pareto, "#point=2&frame=10")):
        page = tmp_path / f"{name}.html"
        assert main(["report", str(src), "--out", str(page)]) == 0
        shot = art / f"report-{name}.png"
        p = _browser(["--window-size=1300,1100", f"--screenshot={shot}", page.as_uri() + frag],
                     tmp_path / "profile")
        assert p.returncode == 0, p.stderr[-2000:]
        assert shot.stat().st_size > 20_000, name
        print(f"screenshot: {shot}")


# ------------------------------------------------------------------ bad input
def test_bad_input_is_one_error_line(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    (tmp_path / "junk.bin").write_bytes(bytes(range(256)) * 8)
    (tmp_path / "junk.sqlite").write_bytes(b"not a database at all" * 40)
    with sqlite3.connect(tmp_path / "other.sqlite") as c:
        c.execute("CREATE TABLE t (x)")
    cases = {"empty": "neither front.json, pareto.json nor runs.sqlite",
             "junk.bin": "neither a JSON result nor an SQLite study store",
             "junk.sqlite": "not an SQLite database",
             "other.sqlite": "holding no study",
             "missing": "no such file or folder"}
    for name, msg in cases.items():
        capsys.readouterr()
        assert main(["report", str(tmp_path / name)]) == 2, name
        err = capsys.readouterr().err
        assert err.startswith("error: ") and msg in err and "allowed:" in err, err
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1
