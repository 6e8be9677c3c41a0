"""Per-run and per-cell statistics (Tables 4/5 layout), CSV / Markdown / box plot, published."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from mechsynth.cli import main
from mechsynth.study import SerialExecutor, load_study, run_study, write_report
from mechsynth.study.stats import (
    boxplot,
    published_table,
    study_tables,
    write_csv,
    write_markdown,
)
from test_study_fakes import register, study_toml


@pytest.fixture(autouse=True)
def _fakes(monkeypatch: pytest.MonkeyPatch) -> None:
    register(monkeypatch)


def _run(cell: int, k: int, jb: float | None, inf: float, feasible: bool, obj: float,
         d: float, cr: float) -> dict:
    return {
        "id": cell * 10 + k, "cell": cell, "run_index": k, "cell_label": f"cr={cr}",
        "params": {"algorithm.cr": cr}, "problem": "biped", "objective": obj,
        "feasible": feasible, "evaluations": 100, "wall_time": 0.5,
        "metrics": {"d_mean": d, "d_std": d / 2, "J": obj},
        "population_stats": {"J_best": jb, "J_mean": None if jb is None else 2 * jb,
                             "J_std": None if jb is None else jb / 10,
                             "J_median": None if jb is None else 1.5 * jb,
                             "inf_percent": inf},
    }


RUNS = [
    _run(0, 0, None, 100.0, False, 5.0, 0.9, 0.0),
    _run(0, 1, None, 100.0, False, 6.0, 0.8, 0.0),
    _run(1, 0, 2e-4, 50.0, True, 2e-4, 3e-3, 0.05),
    _run(1, 1, 4e-4, 30.0, True, 4e-4, 4e-3, 0.05),
    _run(1, 2, None, 100.0, False, 9.0, 1.0, 0.05),
]


def test_per_run_and_per_cell_figures() -> None:
    t = study_tables(RUNS)
    assert t.metrics == ("d_mean", "d_std")  # the biped defaults, J not shown
    assert t.grid_keys == ("algorithm.cr",)
    assert len(t.runs) == 5 and len(t.cells) == 2
    c0, c1 = t.cells
    assert c0["runs"] == 2 and c0["feasible_runs"] == 0
    assert c0["J_best"] is None and c0["inf_percent"] == 100.0
    assert c0["metric.d_mean"] is None  # metrics only of runs whose best design is feasible
    assert c1["runs"] == 3 and c1["feasible_runs"] == 2
    assert math.isclose(c1["J_best"], 3e-4) and math.isclose(c1["J_mean"], 6e-4)
    assert math.isclose(c1["inf_percent"], 60.0)  # over all runs, like the paper's "Promedio"
    assert math.isclose(c1["metric.d_mean"], 3.5e-3)
    assert c1["best_J_best"] == 2e-4 and c1["best_run"] == 0
    assert c1["best.metric.d_mean"] == 3e-3
    assert t.runs[4]["metric.d_mean"] is None and t.runs[2]["metric.d_std"] == 1.5e-3


def test_cells_without_runs_still_appear(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(study_toml(values=(0.2, 0.5, 0.7)))
    spec = load_study(p)
    t = study_tables([], cells=spec.cells(), metrics=["rms"])
    assert [c["runs"] for c in t.cells] == [0, 0, 0]
    assert [c["param.problem.shift"] for c in t.cells] == [0.2, 0.5, 0.7]
    assert boxplot(t, tmp_path / "b.png") is None  # nothing feasible to plot


def test_files(tmp_path: Path) -> None:
    t = study_tables(RUNS)
    write_csv(t.cells, tmp_path / "cells.csv")
    with (tmp_path / "cells.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows[0]["J_best"] == "" and float(rows[1]["J_best"]) == pytest.approx(3e-4)
    md = write_markdown(t, tmp_path / "r.md", title="T").read_text()
    assert "| cell | cr | runs | feasible | J_best |" in md
    assert "| 1 | 0.05 | 3 | 2 | 3.0000e-04 |" in md
    png = boxplot(t, tmp_path / "b.png")
    assert png is not None and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_published_seed002_table() -> None:
    data = pytest.importorskip("mechsynth.problems.biped_data")
    pub = published_table("seed002-cr-sweep")
    assert pub["available"] and pub["grid_key"] == "algorithm.cr"
    assert [c["value"] for c in pub["cases"]] == list(data.CROSSOVER.values())
    case2 = pub["cases"][1]
    jb = data.TABLE4_J_BEST[2]
    assert math.isclose(case2["average"]["J_best"], sum(jb) / 4)
    assert case2["best"]["J_best"] == min(jb) and case2["best"]["run"] == 3
    assert case2["best"]["d_mean"] == data.TABLE5[2][3][1]
    assert pub["cases"][0]["best"] == {} and pub["cases"][0]["average"]["J_best"] is None
    t = study_tables(RUNS, published="seed002-cr-sweep")
    assert [r["case"] for r in t.comparison] == [1, 3]
    r = t.comparison[1]
    assert r["measured.J_best"] == pytest.approx(3e-4)
    assert r["published.J_best"] == pytest.approx(sum(data.TABLE4_J_BEST[3]) / 4)
    assert r["published.inf_percent"] == pytest.approx(45.0)


def test_report_of_a_study(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(study_toml(seeds=3))
    spec = load_study(p)
    run_study(spec, out=tmp_path / "o", executor=SerialExecutor())
    files = write_report(spec, out=tmp_path / "o")
    assert files.tables.metrics == ("rms",)  # the headline metric (a legacy RMS here)
    assert len(files.tables.runs) == 6
    for f in (files.cells_csv, files.runs_csv, files.markdown):
        assert f.exists() and f.stat().st_size > 0
    assert files.boxplot is not None and files.boxplot.exists()
    assert files.published_csv is None


def test_cr_sweep_preset_reduced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("mechsynth.problems.biped")
    pytest.importorskip("mechsynth.algorithms.de")
    monkeypatch.chdir(tmp_path)
    rc = main(["study", "cr-sweep", "--generations", "3", "--seeds", "1", "--serial",
               "--out", "crs"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "measured beside PUBLISHED" in out and "10 run(s) done" in out
    md = (tmp_path / "crs" / "report.md").read_text()
    assert "published" in md.lower() and "not produced by this software" in md
    with (tmp_path / "crs" / "comparison.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 10 and "published.J_best" in rows[0]
    with (tmp_path / "crs" / "runs.csv").open() as fh:
        runs = list(csv.DictReader(fh))
    assert len(runs) == 10 and {"J_best", "inf_percent", "metric.d_mean"} <= set(runs[0])


def test_a_path_study_shows_the_rms_column(tmp_path: Path) -> None:
    """The tables show each problem's declared headline metric (the path's rms_distance)."""
    from mechsynth.study.stats import study_tables

    runs = [{"cell": 0, "run_index": k, "problem": "path", "feasible": True, "objective": 1.0,
             "metrics": {"rms_distance": 0.5 + k, "objective": 1.0}, "params": {},
             "cell_label": "c", "result": {"report": {"headline": "rms_distance"}}}
            for k in range(2)]
    assert study_tables(runs).metrics == ("rms_distance",)


def test_the_box_plots_axis_names_the_objectives_unit(tmp_path, monkeypatch) -> None:
    from mechsynth.study.stats import objective_unit

    assert objective_unit({"problem": "knee"}) == "mm²"
    assert objective_unit({"problem": "biped"}) == "m²"
    assert objective_unit({"problem": "path", "problem.length_unit": "mm"}) == "mm²"
    assert objective_unit({"problem": "function"}) == "rad²"
    assert objective_unit({"problem": "nope"}) == ""
    labels: list[str] = []
    import matplotlib.axes

    real = matplotlib.axes.Axes.set_ylabel
    monkeypatch.setattr(matplotlib.axes.Axes, "set_ylabel",
                        lambda self, text, *a, **k: (labels.append(text),
                                                     real(self, text, *a, **k))[1])
    t = study_tables(RUNS)
    boxplot(t, tmp_path / "b.png")
    unit = objective_unit(t.runs[0])
    assert labels and (f"[{unit}]" in labels[-1] if unit else "[" not in labels[-1])
