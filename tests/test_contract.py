"""The contract every registered problem keeps with the readers (issue 10).

For each problem (knee, the knee's four-bar formulation, the biped in both crank
modes, path with the four-bar, with a six-bar and matching a shape, the curve,
motion and function tasks): the typed report agrees with
``evaluate`` (every constraint row equals its g column), it has every field, a
design round-trips through ``result.json``, ``evaluate --design result.json``
reproduces the run's objective, and the picture and the DXF are drawn from it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.cli import main
from mechsynth.problems import get_problem
from mechsynth.problems.report import DesignReport
from mechsynth.run import jsonable, run, write_json

_T = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
_EIGHT = np.c_[np.cos(_T), 0.5 * np.sin(2 * _T)].tolist()

CASES = {
    "knee": ("knee", {}),
    "knee-fourbar": ("knee", {"formulation": "fourbar"}),
    "biped-variables": ("biped", {"cranks": "variables"}),
    "biped-solved": ("biped", {"cranks": "solved"}),
    "path-fourbar": ("path", {"targets": _EIGHT}),
    "path-stephenson3": ("path", {"targets": _EIGHT, "linkage": "stephenson3"}),
    "path-shape": ("path", {"targets": _EIGHT, "match": "shape+scale"}),
    "curve-fourbar": ("curve", {"targets": _EIGHT, "closed": True, "samples": 10}),
    "motion-fourbar": ("motion", {"targets": [[p[0], p[1], 0.3 * k]
                                              for k, p in enumerate(_EIGHT[:5])]}),
    "function-fourbar": ("function", {"targets": [[0.2 * k, 0.1 * k * k] for k in range(1, 6)]}),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request, tmp_path_factory):
    name, settings = CASES[request.param]
    problem = get_problem(name, **settings)
    result = run(problem, get_algorithm("lshade", max_evaluations=1500, restarts=0), seed=3)
    out = tmp_path_factory.mktemp(request.param)
    data = result.to_dict()
    write_json(out / "result.json", data)
    return request.param, problem, result, data, out


def test_report_agrees_with_evaluate(case):
    _, problem, result, _, _ = case
    x = problem.design_vector(result.design)
    ev = problem.evaluate(x[None, :])
    rep = problem.report(x)
    assert isinstance(rep, DesignReport)
    assert [c.name for c in rep.constraints] == list(problem.constraint_names)
    for row, g in zip(rep.constraints, ev.g[0], strict=True):
        if np.isfinite(g):
            assert row.value == pytest.approx(float(g), rel=1e-12, abs=1e-300), row.name
            assert row.met == bool(g <= 0.0)
        else:
            assert row.value is None and not row.met
    assert rep.metrics["objective"] == pytest.approx(float(ev.f[0]), rel=1e-12) or \
        not np.isfinite(ev.f[0])


def test_report_has_every_field(case):
    _, problem, _result, data, _ = case
    rep = DesignReport.from_dict(data["report"])
    assert rep.headline in rep.metrics
    assert rep.points and [p.index for p in rep.points] == list(range(1, len(rep.points) + 1))
    assert rep.poses
    for pose in rep.poses.values():
        assert pose.joints and pose.links
        assert "ground" in pose.links, pose.links
        assert set(pose.ground) <= set(pose.joints) | set(pose.links["ground"])
    assert len(rep.constraints) == len(problem.constraints)
    for c in rep.constraints:
        assert c.kind in ("imaginary", "infeasible") and c.source and c.description


def test_design_round_trips_through_result_json(case):
    _, problem, _result, _, out = case
    data = json.loads((out / "result.json").read_text())
    x = problem.design_vector(data["design"])
    assert problem.design_dict(x) == data["design"]
    rebuilt = get_problem(data["problem"], **data["problem_settings"])
    assert rebuilt.variables == problem.variables
    np.testing.assert_array_equal(rebuilt.lower, problem.lower)
    np.testing.assert_array_equal(rebuilt.upper, problem.upper)


def test_evaluate_reproduces_the_run(case, capsys):
    _, _problem, _result, data, out = case
    rc = main(["evaluate", data["problem"], "--design", str(out / "result.json"), "--json"])
    text, err = capsys.readouterr()
    assert rc == 0, err
    ev = json.loads(text)
    if data["objective"] is None:
        assert ev["objective"] is None
    else:
        assert ev["objective"] == pytest.approx(data["objective"], rel=1e-12)
    assert ev["constraints_met"] == data["feasible"]


def test_pictures_and_dxf_are_drawn(case):
    import ezdxf

    from mechsynth.report.cad import write_dxf
    from mechsynth.report.plots import plot_report

    label, problem, _result, data, out = case
    plot_report(data["report"], out / "r.png", title=label, unit=problem.length_unit)
    assert (out / "r.png").stat().st_size > 10_000
    layers = write_dxf(data["report"], out / "r.dxf", unit=problem.length_unit)
    doc = ezdxf.readfile(out / "r.dxf")
    assert {"TARGETS", "GROUND"} <= set(layers)
    assert len(doc.modelspace().query("LINE")) > 3


def test_reports_are_json(case):
    _, problem, result, _, _ = case
    d = jsonable(problem.describe(problem.design_vector(result.design)))
    json.dumps(d, allow_nan=False)
