"""The knee suite inside the knee problem: constraints, objectives, report, pictures, CLI.

The seed problem stays exactly as it was (tests/test_golden.py proves it bit for
bit); here: its settings are unchanged by default, the suite's constraints and
objective terms agree between ``evaluate`` and ``report``, every setting error
has its message, a problem file passes the settings through, and ``knee.png``
is written by ``run`` and ``evaluate --plot``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.problemfile import parse_problem_text
from mechsynth.problems.knee import KneeProblem
from mechsynth.problems.knee_data import TABLE4_DESIGN
from mechsynth.report.knee_plots import plot_knee

#: Table 4's crank angles where A, B, E are collinear (tests/test_knee.py computes them)
EXT, FLEX = 1.4238553318356075, 5.976866174774708
ENVELOPE = {"rectangle": {"anterior": [-40.0, 40.0], "proximal": [-82.0, 17.0]}}
CONSTRAINTS = {"alpha_min_mm": 10.0, "zone_margin_min_mm": 0.0, "flexion_min_deg": 120.0,
               "clearance_gain_min_mm": 10.0, "envelope": True}


def table4(problem: KneeProblem) -> np.ndarray:
    th = np.linspace(EXT, FLEX, 6)
    d = {**TABLE4_DESIGN, **{f"theta2_{i + 1}": float(t) for i, t in enumerate(th)}}
    return problem.design_vector({k: d[k] for k in problem.variables})


def test_default_problem_is_the_seed_problem() -> None:
    p = KneeProblem()
    assert not p.suite_active
    assert p.objective == {"polode": 1.0}
    assert not any(c.startswith("knee_") for c in p.constraint_names)
    assert {"suite", "suite_constraints", "objective"}.isdisjoint(p.settings())
    assert KneeProblem(objective="polode").settings() == p.settings()
    assert KneeProblem(objective={"polode": 1.0}).settings() == p.settings()


def test_constraints_agree_between_evaluate_and_report() -> None:
    p = KneeProblem(suite={"envelope": ENVELOPE}, suite_constraints=CONSTRAINTS)
    x = table4(p)
    ev = p.evaluate(x[None, :])
    rep = p.report(x)
    names = list(p.constraint_names)
    rows = {c.name: c for c in rep.constraints}
    m = rep.metrics
    expect = {
        "knee_stability": 10.0 - m["stability_mm"],
        "knee_zone": 0.0 - m["zone_min_mm"],
        "knee_flexion": 120.0 - m["max_flexion_deg"],
        "knee_clearance_gain": 10.0 - m["clearance_gain_mm"],
        "knee_envelope": m["envelope_outside_mm"],
    }
    for name, value in expect.items():
        g = ev.g[0, names.index(name)]
        assert rows[name].value == pytest.approx(g, rel=1e-12, abs=1e-12)
        assert g == pytest.approx(value, rel=1e-12, abs=1e-12), name
        assert rows[name].met == (g <= 0.0)
    # the seed's own columns are unchanged by the suite
    q = KneeProblem()
    np.testing.assert_array_equal(ev.g[0, : len(q.constraints)], q.evaluate(x[None, :]).g[0])
    assert ev.f[0] == q.evaluate(x[None, :]).f[0]
    ks = rep.details["knee_suite"]
    assert ks["envelope"]["fits"] is (m["envelope_outside_mm"] <= 0.0)
    assert ks["summary"]["max_flexion_deg"] == pytest.approx(m["max_flexion_deg"])


def test_objective_terms_are_weighted() -> None:
    x = table4(KneeProblem())
    f0 = KneeProblem().evaluate(x[None, :]).f[0]
    p = KneeProblem(objective={"polode": 2.0, "stability": 3.0, "height": 0.5})
    su = p.knee_suite(x[None, :])
    f = p.evaluate(x[None, :]).f[0]
    assert f == pytest.approx(2.0 * f0 - 3.0 * su.stability()[0] + 0.5 * su.system_height()[0],
                              rel=1e-12)
    assert p.report(x).metrics["objective"] == f
    pf = KneeProblem(objective="flexion")
    assert pf.evaluate(x[None, :]).f[0] == pytest.approx(-su.max_flexion_deg[0])


def test_population_has_no_design_loop() -> None:
    """Many designs at once give the same values as one at a time."""
    p = KneeProblem(suite_constraints={"alpha_min_mm": 5.0, "flexion_min_deg": 60.0},
                    objective={"polode": 1.0, "clearance": 10.0})
    x = table4(p)
    rng = np.random.default_rng(0)
    X = x[None, :] + rng.normal(0.0, 0.2, size=(30, p.dim)) * (np.arange(p.dim) < 13)
    X[0] = x
    ev = p.evaluate(X)
    for i in (0, 7, 29):
        one = p.evaluate(X[i][None, :])
        np.testing.assert_allclose(one.g[0], ev.g[i], rtol=1e-9, atol=1e-9)
        assert one.f[0] == pytest.approx(ev.f[i], rel=1e-9)


BAD: list[tuple[dict[str, Any], str]] = [
    ({"suite": {"body_height_mm": 0}}, "knee: setting 'suite': 'body_height_mm' must be"),
    ({"suite": {"thigh_link": "femur"}}, "'thigh_link' = 'femur' is not a link of the knee"),
    ({"suite": {"shank_link": "tibia"}}, "'shank_link' = 'tibia' is not a link of the knee"),
    ({"suite": {"knee_reference": "Q"}}, "'knee_reference' = 'Q' must be 'shank', a joint"),
    ({"suite": 3}, "knee: setting 'suite' must be a table of settings"),
    ({"suite_constraints": [1]}, "knee: setting 'suite_constraints' must be a table"),
    ({"suite_constraints": {"alpha": 1}}, "'suite_constraints' has unknown key 'alpha'"),
    ({"suite_constraints": {"alpha_min_mm": "ten"}},
     "setting 'suite_constraints.alpha_min_mm' must be a finite number"),
    ({"suite_constraints": {"envelope": 1}}, "'envelope' must be true or false"),
    ({"suite_constraints": {"envelope": True}}, "'envelope' needs suite.envelope"),
    ({"suite_constraints": {"toe_clearance_min_mm": 10}},
     "'toe_clearance_min_mm' needs suite.gait"),
    ({"objective": 3}, "knee: setting 'objective' must be a term"),
    ({"objective": "speed"}, "'objective' has unknown term 'speed'"),
    ({"objective": {"polode": -1}}, "the weight of 'polode' must be >= 0"),
    ({"objective": {"polode": 0.0}}, "at least one weight must be > 0"),
    ({"objective": {"stability": math.inf}},
     "setting 'objective.stability' must be a finite number"),
    ({"objective": "toe_clearance"}, "'toe_clearance' needs suite.gait"),
    ({"objective": "gait"}, "'gait' needs suite.gait"),
    ({"suite_constraints": {"gait_rms_max_mm": 50}}, "'gait_rms_max_mm' needs suite.gait"),
    ({"objective": "gait", "suite": {"gait": {
        "cycle_pct": [60.0, 80.0], "hip_flexion_deg": [0.0, 20.0],
        "knee_flexion_deg": [30.0, 60.0], "swing_from_pct": 60.0, "source": "test"}}},
     "the gait load lines need stance samples"),
    ({"suite": {"gait": "schwartz2008", "gait_margin_mm": "x"}},
     "'gait_margin_mm' must be a number in [-500, 500]"),
]


@pytest.mark.parametrize(("bad", "message"), BAD, ids=[m[:32] for _, m in BAD])
def test_problem_setting_errors(bad: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError) as e:
        KneeProblem(**bad)
    assert message in str(e.value)


def test_settings_round_trip_and_pickle() -> None:
    import pickle

    p = KneeProblem(suite={"body_height_mm": 1800.0, "envelope": ENVELOPE},
                    suite_constraints={"alpha_min_mm": 5.0, "envelope": True},
                    objective={"polode": 1.0, "stability": 10.0})
    s = p.settings()
    assert s["suite"] == {"body_height_mm": 1800.0, "envelope": ENVELOPE}
    q = KneeProblem(**json.loads(json.dumps(s)))
    assert q.settings() == s
    x = table4(p)
    r = pickle.loads(pickle.dumps(p))
    np.testing.assert_array_equal(r.evaluate(x[None, :]).g, p.evaluate(x[None, :]).g)


def test_fourbar_formulation_report() -> None:
    p = KneeProblem(formulation="fourbar")
    assert p.suite.thigh_link == "coupler"
    rep = p.report(table4(p))
    assert rep.details["knee_suite"]["settings"]["thigh_link"] == "coupler"
    assert "alpha_0_mm" in rep.metrics


def test_report_details_are_json(tmp_path: Path) -> None:
    p = KneeProblem(suite={"envelope": ENVELOPE, "gait": {
        "cycle_pct": [0, 60, 70, 80, 90], "hip_flexion_deg": [20, 0, 15, 25, 25],
        "knee_flexion_deg": [0, 40, 60, 40, 10], "source": "made up for a test"}})
    rep = p.report(table4(p))
    d = json.loads(json.dumps(rep.to_dict(), allow_nan=False))
    ks = d["knee_suite"]
    for key in ("alpha_mm", "icr_height_mm", "zone_margin_mm", "hip_toe_mm", "gain_mm",
                "activities", "envelope", "iso10328", "gait", "stroke", "leg"):
        assert key in ks
    assert ks["gait"]["source"] == "made up for a test"
    out = tmp_path / "knee.png"
    plot_knee(d, out, title="test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 50_000


def test_plot_knee_needs_a_knee_report(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no 'knee_suite' details"):
        plot_knee({"metrics": {"x": 1.0}, "headline": "x"}, tmp_path / "k.png")


def test_problem_file_passes_the_suite_through(tmp_path: Path) -> None:
    text = """
[problem]
type = "knee"
suite_constraints = { alpha_min_mm = 5.0, flexion_min_deg = 90.0 }
objective = { polode = 1.0, stability = 100.0 }

[problem.suite]
body_height_mm = 1800.0
alignment_offset_mm = 5.0

[units]
length = "mm"
angle = "rad"
"""
    spec = parse_problem_text(text, base_dir=tmp_path)
    p = spec.problem
    assert isinstance(p, KneeProblem)
    assert p.suite.body_height_mm == 1800.0 and p.suite.alignment_offset_mm == 5.0
    assert "knee_stability" in p.constraint_names and "knee_flexion" in p.constraint_names
    assert p.objective == {"polode": 1.0, "stability": 100.0}
    bad = text.replace("body_height_mm = 1800.0", "body_height_mm = -1.0")
    with pytest.raises(Exception, match="'body_height_mm' must be a positive number"):
        parse_problem_text(bad, base_dir=tmp_path)


def test_cli_run_and_evaluate_write_knee_png(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["run", "knee", "--max-evals", "400", "--out", str(out), "-q"]) == 0
    assert (out / "result.png").exists() and (out / "knee.png").exists()
    data = json.loads((out / "result.json").read_text())
    assert "knee_suite" in data["report"]
    assert "alpha_0_mm" in data["metrics"] or "alpha_0_mm" in data["report"]["metrics"]
    design = tmp_path / "design.json"
    p = KneeProblem()
    design.write_text(json.dumps(p.design_dict(table4(p))))
    png = tmp_path / "eval.png"
    assert main(["evaluate", "knee", "--design", str(design), "--plot", str(png)]) == 0
    assert png.exists() and (tmp_path / "eval-knee.png").exists()
    text = capsys.readouterr().out
    assert "max_flexion_deg" in text and "alpha_0_mm" in text


def test_cli_reports_a_bad_suite_setting(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "k.toml"
    f.write_text('[problem]\ntype = "knee"\n[problem.suite]\nhip_moment_Nm = -5\n'
                 '[units]\nlength = "mm"\nangle = "rad"\n')
    assert main(["run", str(f), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "'hip_moment_Nm' must be a number >= 0" in err
    assert err.count("\n") == 1


def test_gait_objective_is_the_suites_load_line_rms() -> None:
    p = KneeProblem(objective="gait", suite={"gait": "schwartz2008"})
    x = table4(p)
    rng = np.random.default_rng(3)
    X = x[None, :] + rng.normal(0.0, 0.1, size=(8, p.dim)) * (np.arange(p.dim) < 13)
    X[0] = x
    su = p.knee_suite(X)
    assert su.gait_rms is not None and su.gait_offset is not None
    # the normative gait's stance: 0 % to 58 % in 2 % steps (toe-off at 60 %)
    assert su.gait_offset.shape == (8, 30)
    f = p.evaluate(X).f
    fin = np.isfinite(su.gait_rms)
    assert fin[0]
    np.testing.assert_array_equal(f[fin], su.gait_rms[fin])
    assert np.all(np.isinf(f[~fin]))
    rep = p.report(x)
    assert rep.headline == "gait_rms_mm"
    assert rep.metrics["objective"] == rep.metrics["gait_rms_mm"] == pytest.approx(f[0])
    assert rep.metric_units["objective"] == "mm"
    assert any("shown for comparison" in n for n in rep.notes)
    ll = rep.details["knee_suite"]["gait"]["load_lines"]
    assert len(ll["offset_mm"]) == 30 and set(ll["contact"]) == {"heel", "toe"}
    assert ll["rms_mm"] == pytest.approx(f[0])
    # the seed problem's report is unchanged in these
    q = KneeProblem()
    assert q.report(table4(q)).headline == "rms"
    # and as a constraint: RMS - bound <= 0
    c = KneeProblem(suite={"gait": "schwartz2008"}, suite_constraints={"gait_rms_max_mm": 50.0})
    g = c.evaluate(X).g[:, c.constraint_names.index("knee_gait_load_lines")]
    np.testing.assert_allclose(g[fin], su.gait_rms[fin] - 50.0, rtol=1e-12)


def test_cli_run_knee_targets_gait(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "gait"
    assert main(["run", "knee", "--targets", "gait", "--max-evals", "300", "--out", str(out),
                 "-q"]) == 0
    data = json.loads((out / "result.json").read_text())
    assert data["problem_settings"]["objective"] == {"gait": 1.0}
    assert data["problem_settings"]["suite"]["gait"] == "schwartz2008"
    assert data["report"]["headline"] == "gait_rms_mm"
    assert (out / "knee.png").exists()
    # the run's objective is reproduced by evaluate --design result.json
    capsys.readouterr()
    assert main(["evaluate", "knee", "--design", str(out / "result.json"), "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["objective"] == pytest.approx(data["objective"], rel=1e-12)
    assert main(["run", "knee", "--targets", "pts.csv", "-q", "--out",
                 str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "the knee takes '--targets gait'" in err and err.count("\n") == 1


LAZY_CASES = [
    ({"objective": "gait"}, {}),
    ({"objective": {"polode": 1.0, "stability": 2.0}},
     {"zone_margin_min_mm": -50.0, "clearance_gain_min_mm": 0.0}),
    ({"objective": "toe_clearance"}, {"flexion_min_deg": 70.0}),
    ({"objective": "height"}, {"gait_rms_max_mm": 60.0, "alpha_min_mm": 0.0}),
    ({"objective": "flexion"}, {"toe_clearance_min_mm": 0.0}),
]


@pytest.mark.parametrize(("setting", "cons"), LAZY_CASES)
def test_an_evaluation_computes_only_what_it_reads_to_the_bit(setting: dict[str, Any],
                                                              cons: dict[str, Any],
                                                              monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    """evaluate() cuts the suite's grid to the flexions its terms and constraints read
    and skips the transmission's refinement: the same f and g as the whole suite."""
    kw = {**setting, "suite": {"gait": "schwartz2008"}, "suite_constraints": cons,
          "stroke_ends": "solved"}
    lazy, full = KneeProblem(**kw), KneeProblem(**kw)
    monkeypatch.setattr(full, "_suite_of",
                        lambda F, keep_joints=False, terms=None: KneeProblem._suite_of(
                            full, F, keep_joints))
    rng = np.random.default_rng(7)
    X = lazy.lower + rng.random((40, lazy.dim)) * (lazy.upper - lazy.lower)
    x4 = table4(lazy)
    X[:15] = x4 + rng.normal(0.0, 0.3, size=(15, lazy.dim)) * (np.arange(lazy.dim) < 11)
    a, b = lazy.evaluate(X), full.evaluate(X)
    assert np.isfinite(a.f).sum() >= 10
    np.testing.assert_array_equal(a.f, b.f)
    np.testing.assert_array_equal(a.g, b.g)
    terms = ["polode", "stability", "clearance", "gait"]
    Fa, ea = lazy.evaluate_terms(X, terms)
    Fb, eb = full.evaluate_terms(X, terms)
    np.testing.assert_array_equal(Fa, Fb)
    np.testing.assert_array_equal(ea.g, eb.g)


def test_the_suite_grid_an_evaluation_needs() -> None:
    p = KneeProblem(objective="gait", suite={"gait": "schwartz2008"})
    assert p._suite_upto(["gait"]) == 0.0
    assert p._suite_upto(["stability", "zone"]) == 15.0
    assert p._suite_upto(["clearance"]) == 60.0
    assert p.suite.gait is not None
    assert p._suite_upto(["toe_clearance"]) == float(np.max(p.suite.gait.knee_flexion_deg))
    assert p._suite_upto(["height"]) is None
    su = p._suite_of(p.full_design(table4(p)[None, :]), terms=["gait"])
    assert su.flexion_deg.size == 2 and su.toe_clearance is None
    assert np.isnan(su.transmission_flexion_deg).all() and np.isnan(su.clearance_gain()).all()


def test_cli_objective_and_require_on_the_knee(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """``--objective`` and ``--require``: the knee-suite objective and constraints on the
    command line, the same settings a problem file gives (and the normative gait where a
    term or constraint needs one); evaluate takes them too."""
    out = tmp_path / "r"
    assert main(["run", "knee", "--objective", "polode=1,stability=100", "--require",
                 "alpha_min_mm=5,toe_clearance_min_mm=0", "--max-evals", "400", "--out",
                 str(out), "-q", "--no-plot"]) == 0
    data = json.loads((out / "result.json").read_text())
    ps = data["problem_settings"]
    assert ps["objective"] == {"polode": 1.0, "stability": 100.0}
    assert ps["suite_constraints"] == {"alpha_min_mm": 5.0, "toe_clearance_min_mm": 0.0}
    assert ps["suite"]["gait"] == "schwartz2008"
    names = {c["name"] for c in data["constraints"]}
    assert {"knee_stability", "knee_toe_clearance"} <= names
    # the same problem as from a problem file
    text = ('[problem]\ntype = "knee"\nstroke_ends = "solved"\n'
            'objective = { polode = 1.0, stability = 100.0 }\n'
            'suite_constraints = { alpha_min_mm = 5.0, toe_clearance_min_mm = 0.0 }\n'
            '[problem.suite]\ngait = "schwartz2008"\n[units]\nlength = "mm"\nangle = "rad"\n')
    spec = parse_problem_text(text, base_dir=tmp_path)
    p = spec.problem
    x = p.design_vector(data["design"])
    assert p.evaluate(x[None, :]).f[0] == pytest.approx(data["objective"], rel=1e-12)
    capsys.readouterr()
    design = tmp_path / "d.json"
    design.write_text(json.dumps(data["design"]))
    assert main(["evaluate", "knee", "--design", str(design), "--stroke-ends", "solved",
                 "--objective", "polode=1,stability=100", "--require",
                 "alpha_min_mm=5,toe_clearance_min_mm=0", "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["objective"] == pytest.approx(data["objective"], rel=1e-12)


@pytest.mark.parametrize(("args", "msg"), [
    (["--require", "alpha=3"], "unknown key 'alpha'"),
    (["--require", "alpha_min_mm"], "expected KEY=VALUE"),
    (["--objective", "polode=x"], "'x' is not a number"),
    (["--objective", "speed"], "unknown term 'speed'"),
    (["--targets", "gait", "--objective", "gait"], "instead of both"),
])
def test_cli_knee_objective_errors(args: list[str], msg: str, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "knee", *args, "-q", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err
