"""Smoke test of benchmarks/compare.py and its adapters (benchmarks/peers.py).

Every installed adapter runs on a 2-D toy problem with a small budget; adapters
whose library is missing are skipped.  Also checks the counting wrapper's
budget enforcement and that the peers' constraint view is mechsynth's
feasibility exactly.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from toy_problems import DiskQuadratic, ImaginaryDisk

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import compare
import peers

BUDGET = 1500
QUALITY = 0.3  # allowed excess over the toy optimum at this budget


@pytest.mark.parametrize("name", list(peers.ADAPTERS))
def test_adapter_runs_within_budget(name: str) -> None:
    cls = peers.ADAPTERS[name]
    if not cls.available():
        pytest.skip(f"{cls.library} not installed")
    prob = DiskQuadratic()
    rec = compare.run_one(prob, "toy", peers.get_adapter(name), BUDGET, seed=1)
    assert rec["error"] is None, rec["error"]
    assert 0 < rec["nfev"] <= BUDGET
    assert rec["in_bounds"]
    assert rec["feasible"], rec
    # optimum (|c| - 1)^2 on the unit circle: a feasible answer cannot beat it, and a
    # loose bar that even the seed GA (1000 + 500 evaluations) clears
    assert prob.f_opt - 1e-6 <= rec["f"] <= prob.f_opt + QUALITY, rec
    assert rec["wall_s"] >= 0.0 and rec["cpu_s"] >= 0.0


@pytest.mark.parametrize("name", ["lshade", "scipy-de-nlc", "pymoo-isres", "cma-al"])
def test_adapter_imaginary_region(name: str) -> None:
    """NaN objectives and constraints (a region that does not 'exist') do not break a peer."""
    cls = peers.ADAPTERS[name]
    if not cls.available():
        pytest.skip(f"{cls.library} not installed")
    prob = ImaginaryDisk()
    rec = compare.run_one(prob, "toy", peers.get_adapter(name), BUDGET, seed=0)
    assert rec["error"] is None, rec["error"]
    assert rec["nfev"] <= BUDGET
    assert rec["feasible"], rec
    assert prob.f_opt - 1e-6 <= rec["f"] <= prob.f_opt + QUALITY, rec


@pytest.mark.parametrize("name", list(peers.ADAPTERS))
def test_adapter_reproducible(name: str) -> None:
    """The same seed gives the same answer (the ga needs 1000 for its first population)."""
    cls = peers.ADAPTERS[name]
    if not cls.available():
        pytest.skip(f"{cls.library} not installed")
    recs = [
        compare.run_one(DiskQuadratic(), "toy", peers.get_adapter(name), 1100, seed=3)
        for _ in range(2)
    ]
    assert recs[0]["error"] is None
    assert recs[0]["x"] == recs[1]["x"] and recs[0]["nfev"] == recs[1]["nfev"]


def test_counting_problem_enforces_budget() -> None:
    prob = DiskQuadratic()
    cp = peers.CountingProblem(prob, budget=10)
    rng = np.random.default_rng(0)
    cp.evaluate(rng.uniform(-3, 3, (6, 2)))
    assert cp.nfev == 6 and not cp.exhausted
    X = np.array([[0.5, 0.5], [1.0, 1.0], [2.0, 2.0], [0.7, 0.7], [-3.0, -3.0]])
    with pytest.raises(peers.BudgetExhausted):
        cp.evaluate(X)
    assert cp.nfev == 10 and cp.exhausted  # the 4 rows that fit were evaluated
    with pytest.raises(peers.BudgetExhausted):
        cp.evaluate(X[:1])
    assert cp.nfev == 10
    # (0.7, 0.7) is feasible and the closest to c = (2, 2) among the evaluated rows
    ev = prob.evaluate(np.vstack([X[:4]]))
    assert cp.best_ev is not None and cp.best_ev.feasible[0]
    assert cp.best_ev.f[0] <= ev.f[ev.feasible].min() + 1e-12
    np.testing.assert_allclose(cp.best_x, [0.7, 0.7])


def test_repeats_are_counted() -> None:
    cp = peers.CountingProblem(DiskQuadratic(), budget=100)
    X = np.random.default_rng(1).uniform(-3, 3, (5, 2))
    cp.evaluate(X)
    cp.evaluate(X[:3])
    assert cp.nfev == 8 and cp.repeats == 3


def test_sanitised_view_is_mechsynth_feasibility() -> None:
    prob = ImaginaryDisk()
    cp = peers.CountingProblem(prob, budget=10_000)
    X = np.random.default_rng(2).uniform(-3, 3, (2000, 2))
    ev = cp.evaluate(X)
    f, G = cp.sanitised(ev)
    assert np.isfinite(f).all() and np.isfinite(G).all()
    assert G.shape == (2000, ev.g.shape[1] + 1)
    np.testing.assert_array_equal((G <= 0).all(axis=1), ev.feasible)
    assert (~np.isfinite(ev.f)).any() and ev.feasible.any()  # both kinds were sampled


def test_summary_and_markdown(tmp_path: Path) -> None:
    runs = [
        compare.run_one(DiskQuadratic(), "toy", peers.get_adapter("de"), 400, seed=s)
        for s in (0, 1, 2)
    ]
    rows = compare.summarise(runs)
    assert len(rows) == 1 and rows[0]["runs"] == 3
    fs = sorted(r["f"] for r in runs if r["feasible"])
    assert rows[0]["best_f"] == fs[0] and rows[0]["median_f"] == fs[len(fs) // 2]
    table = compare.markdown_table(rows)
    assert table.count("\n") == 2 and "| toy | 400 | de | " in table
    json.dumps(rows, allow_nan=False)


def test_cli_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert compare.main(["--list"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in peers.ADAPTERS)
