"""``mechsynth front knee``: bounds, nesting, files, evaluate round trip, resume, warm start."""

from __future__ import annotations

import json
from typing import Any, ClassVar

import numpy as np
import pytest

from mechsynth.algorithms.base import Algorithm, OptimizeResult
from mechsynth.errors import UserError
from mechsynth.front import (
    DEFAULT_BOUNDS,
    FrontResult,
    front_bounds,
    front_command,
    trace_front,
)
from mechsynth.problems import get_problem


# ----------------------------------------------------------------- helpers
class PickAlgorithm(Algorithm):
    """A deterministic stand-in optimiser: returns ``pick(problem)`` and counts calls."""

    name: ClassVar[str] = "pick"

    def __init__(self, pick: Any, tag: str = "") -> None:
        self.pick = pick
        self.tag = tag
        self.calls: list[float] = []

    def settings(self) -> dict[str, Any]:
        return {"algorithm": self.name, "tag": self.tag}

    def minimize(self, problem: Any, seed: Any = None, callback: Any = None) -> OptimizeResult:
        x = np.asarray(self.pick(problem), dtype=float)
        ev = problem.evaluate(x[None, :])
        self.calls.append(float(problem.upper[0]))
        return OptimizeResult(x=x, f=float(ev.f[0]), feasible=bool(ev.feasible[0]),
                              evaluation=ev, population=x[None, :], population_evaluation=ev,
                              nfev=1, nit=0, message="picked")


def _sample(n: int = 400, L: float = 60.0) -> np.ndarray:
    p = get_problem("knee", length_max=L, pivot_box=round(L * 50 / 60, 2))
    rng = np.random.default_rng(7)
    return p.lower + rng.random((n, p.dim)) * (p.upper - p.lower)


def _ranked(X: np.ndarray) -> list[int]:
    """Rows of X best first, by the front's comparison (feasible, f, violations)."""
    from mechsynth.front import _rank

    p = get_problem("knee")
    ev = p.evaluate(X)
    keys = [_rank(bool(ev.feasible[i]), float(ev.f[i]), int(ev.n_violated[i]),
                  float(ev.total_violation()[i])) for i in range(ev.n)]
    return sorted(range(len(keys)), key=keys.__getitem__)


@pytest.fixture(scope="module")
def best_worst() -> tuple[np.ndarray, np.ndarray]:
    X = _sample()
    order = _ranked(X)
    p = get_problem("knee")
    f = p.evaluate(X).f
    finite = [i for i in order if np.isfinite(f[i])]
    return X[order[0]], X[finite[-1]]


@pytest.fixture
def main_cli():
    """``mechsynth.cli.main`` with ``front`` registered (the lead registers it for real)."""
    from mechsynth.cli import cli, main

    added = "front" not in cli.commands
    if added:
        cli.add_command(front_command, "front")
    yield main
    if added:
        cli.commands.pop("front", None)


# ------------------------------------------------------------------ bounds
def test_default_and_explicit_bounds():
    assert front_bounds() == DEFAULT_BOUNDS
    assert DEFAULT_BOUNDS == tuple(float(v) for v in range(40, 151, 10))
    assert len(DEFAULT_BOUNDS) == 12
    assert front_bounds(50, 70, 5) == (50.0, 55.0, 60.0, 65.0, 70.0)
    assert front_bounds(0.1, 0.3, 0.1) == (0.1, 0.2, 0.3)
    assert front_bounds(bounds="80, 40,60") == (40.0, 60.0, 80.0)
    assert front_bounds(bounds=[66.5]) == (66.5,)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"bounds": "40,60", "minimum": 40}, "not both"),
        ({"bounds": "40,,60"}, "comma-separated"),
        ({"bounds": "40,abc"}, "comma-separated"),
        ({"bounds": "40,0"}, "positive"),
        ({"bounds": "40,nan"}, "positive"),
        ({"bounds": "40,60,40"}, "repeated"),
        ({"bounds": []}, "at least one"),
        ({"minimum": 100, "maximum": 50}, "--max must be >= --min"),
        ({"minimum": -5}, "--min must be a positive"),
        ({"step": 0}, "--step must be a positive"),
        ({"minimum": 1, "maximum": 1e6, "step": 1}, "at most 1000"),
    ],
)
def test_bad_bounds(kwargs, match):
    with pytest.raises(UserError, match=match):
        front_bounds(**kwargs)


# ----------------------------------------------------------------- nesting
@pytest.mark.parametrize(("L1", "L2"), [(60.0, 90.0), (40.0, 150.0)])
def test_bounds_are_the_only_thing_that_depends_on_L(L1, L2):
    """A design has identical f and g at L and L' > L, and the boxes nest.

    This is what makes a feasible design for L feasible for L' (the basis of
    the warm start and of the front's monotonicity).
    """
    p1 = get_problem("knee", length_max=L1, pivot_box=round(L1 * 50 / 60, 2))
    p2 = get_problem("knee", length_max=L2, pivot_box=round(L2 * 50 / 60, 2))
    s1, s2 = p1.settings(), p2.settings()
    assert {k for k in s1 if s1[k] != s2[k]} == {"length_max", "pivot_box"}
    assert np.all(p2.lower <= p1.lower) and np.all(p1.upper <= p2.upper)
    assert np.any(p1.upper < p2.upper)
    X = _sample(600, L1)
    # and designs on the faces of the smaller box, where its optima sit
    corner = X.copy()
    corner[:, 0] = L1  # r1 = L
    corner[:, 10], corner[:, 11] = p1.upper[10], p1.lower[11]  # x0 = +box, y0 = -box
    for Y in (X, corner):
        e1, e2 = p1.evaluate(Y), p2.evaluate(Y)
        np.testing.assert_array_equal(e1.f, e2.f)
        np.testing.assert_array_equal(e1.g, e2.g)
        np.testing.assert_array_equal(e1.feasible, e2.feasible)


# ----------------------------------------------- files and evaluate round trip
def test_front_files_and_evaluate_round_trip(tmp_path, main_cli, capsys):
    events: list[str] = []
    res = trace_front(bounds=(60, 80), seeds=1, algorithm_settings={"max_evaluations": 600},
                      out_dir=tmp_path, progress=lambda e: events.append(e["event"]))
    assert isinstance(res, FrontResult)
    d = tmp_path / "front"
    for name in ("L60.json", "L80.json", "front.csv", "front.md", "front.png"):
        assert (d / name).is_file(), name
    assert (d / "front.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert events[0] == "start" and events.count("done") == 2 and "gen" in events
    assert [p.length_max for p in res.points] == [60.0, 80.0]
    assert [p.pivot_box for p in res.points] == [50.0, 66.67]

    data = json.loads((d / "L80.json").read_text())
    for key in ("problem", "algorithm", "seed", "problem_settings", "algorithm_settings",
                "design", "objective", "feasible", "metrics", "constraints", "report"):
        assert key in data, key
    assert data["problem"] == "knee" and data["algorithm"] == "lshade"
    assert data["problem_settings"]["length_max"] == 80.0
    assert data["problem_settings"]["pivot_box"] == 66.67
    assert data["algorithm_settings"]["max_evaluations"] == 600
    assert data["front"]["length_max"] == 80.0 and data["front"]["seeds_run"] == 1
    assert data["front"]["evaluate_command"].endswith("--length-max 80 --pivot-box 66.67")

    lines = (d / "front.csv").read_text().splitlines()
    assert lines[0].startswith("length_max_mm,pivot_box_mm,best_rms_mm")
    assert len(lines) == 3 and lines[2].startswith("80.0,66.67,")
    md = (d / "front.md").read_text()
    assert f"mechsynth evaluate knee --design {d / 'L80.json'} --length-max 80 " \
           "--pivot-box 66.67" in md

    capsys.readouterr()
    rc = main_cli(["evaluate", "knee", "--design", str(d / "L80.json"), "--length-max", "80",
                   "--pivot-box", "66.67", "--json"])
    assert rc == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["problem_settings"]["length_max"] == 80.0
    assert ev["problem_settings"]["pivot_box"] == 66.67
    assert ev["within_bounds"] is True
    assert ev["design"] == data["design"]
    assert ev["objective"] == data["objective"]
    assert ev["feasible"] == data["feasible"] and ev["n_violated"] == data["n_violated"]
    assert [c["value"] for c in ev["constraints"]] == [c["value"] for c in data["constraints"]]
    assert ev["metrics"]["rms"] == data["metrics"]["rms"]


def test_cli_front_runs_and_prints_table(tmp_path, main_cli, capsys):
    rc = main_cli(["front", "knee", "--bounds", "50", "--max-evals", "300",
                   "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "best RMS [mm]" in out and "seeds feasible / run" in out and "pivot box [mm]" in out
    row = next(line for line in out.splitlines() if line.startswith("│     50 │"))
    assert "41.67" in row and "seed 1" in row and "1" in row
    assert (tmp_path / "front" / "L50.json").is_file()
    data = json.loads((tmp_path / "front" / "L50.json").read_text())
    assert data["problem_settings"]["pivot_box"] == 41.67
    rc = main_cli(["front", "knee", "--bounds", "50", "--max-evals", "300", "--quiet",
                   "--resume", "--out", str(tmp_path)])
    assert rc == 0 and capsys.readouterr().out == ""


# ------------------------------------------------------------------ resume
def test_resume_skips_bounds_written_with_the_same_settings(tmp_path, best_worst):
    good, _ = best_worst
    alg = PickAlgorithm(lambda p: good)
    first = trace_front(bounds=(50, 60, 70), seeds=2, algorithm=alg, out_dir=tmp_path)
    assert alg.calls == [50.0, 50.0, 60.0, 60.0, 70.0, 70.0]
    assert not any(p.resumed for p in first.points)
    files = {p.file: p.file.read_bytes() for p in first.points}

    alg.calls.clear()
    again = trace_front(bounds=(50, 60, 70), seeds=2, algorithm=alg, out_dir=tmp_path,
                        resume=True)
    assert alg.calls == []
    assert all(p.resumed for p in again.points)
    assert {p.file: p.file.read_bytes() for p in again.points} == files
    assert [p.rms for p in again.points] == [p.rms for p in first.points]

    # an interrupted front: the missing bound only is run
    (tmp_path / "front" / "L70.json").unlink()
    trace_front(bounds=(50, 60, 70), seeds=2, algorithm=alg, out_dir=tmp_path, resume=True)
    assert alg.calls == [70.0, 70.0]

    # other settings (seeds, algorithm settings, warm start, ratio): run again
    for kwargs in ({"seeds": 1}, {"warm_start": False}, {"pivot_ratio": 0.9}):
        alg.calls.clear()
        trace_front(bounds=(50, 60, 70), algorithm=alg, out_dir=tmp_path, resume=True,
                    **{"seeds": 2, **kwargs})
        assert len(alg.calls) >= 3, kwargs
    other = PickAlgorithm(lambda p: good, tag="other")
    trace_front(bounds=(50,), seeds=1, algorithm=other, out_dir=tmp_path, resume=True)
    assert other.calls == [50.0]

    # without --resume everything is run again
    alg.calls.clear()
    trace_front(bounds=(50, 60), seeds=1, algorithm=alg, out_dir=tmp_path)
    assert alg.calls == [50.0, 60.0]


def test_resume_ignores_a_corrupt_file(tmp_path, best_worst):
    good, _ = best_worst
    alg = PickAlgorithm(lambda p: good)
    trace_front(bounds=(60,), algorithm=alg, out_dir=tmp_path)
    (tmp_path / "front" / "L60.json").write_text("{not json")
    alg.calls.clear()
    res = trace_front(bounds=(60,), algorithm=alg, out_dir=tmp_path, resume=True)
    assert alg.calls == [60.0] and not res.points[0].resumed
    json.loads((tmp_path / "front" / "L60.json").read_text())


# -------------------------------------------------------------- warm start
def test_warm_start_never_reports_worse_at_a_larger_bound(tmp_path, best_worst, main_cli,
                                                          capsys):
    """An optimiser that does worse at the larger L: warm start keeps the smaller L's design."""
    good, bad = best_worst
    alg = PickAlgorithm(lambda p: good if p.upper[0] == 60.0 else bad)

    cold = trace_front(bounds=(60, 90), algorithm=alg, out_dir=tmp_path / "cold",
                       warm_start=False)
    assert not cold.monotone()
    assert cold.points[1].rank > cold.points[0].rank
    assert cold.points[1].source == "seed 1"

    warm = trace_front(bounds=(90, 60), algorithm=alg, out_dir=tmp_path / "warm")
    assert [p.length_max for p in warm.points] == [60.0, 90.0]  # processed ascending
    assert warm.monotone()
    p60, p90 = warm.points
    assert p90.source == "carried from L=60" and p90.carried
    assert p90.rank == p60.rank and p90.rms == p60.rms
    data = p90.data
    assert data["design"] == p60.data["design"]
    assert data["front"]["carried"]["kept"] is True
    # what the run at L = 90 found (the cold front's point) is worse than what is kept
    assert cold.points[1].rank > p90.rank
    assert data["front"]["per_seed"][0]["objective"] == cold.points[1].data["objective"]
    assert "carried from L=60" in data["message"]
    assert data["problem_settings"]["length_max"] == 90.0
    md = (tmp_path / "warm" / "front" / "front.md").read_text()
    assert "carried from L=60" in md and "worse design (feasible first, then by RMS): yes" in md
    # the carried design re-evaluates under L = 90 exactly as saved
    capsys.readouterr()
    rc = main_cli(["evaluate", "knee", "--design", str(p90.file), "--length-max", "90",
                   "--pivot-box", "75", "--json"])
    ev = json.loads(capsys.readouterr().out)
    assert rc == 0 and ev["objective"] == data["objective"] and ev["within_bounds"]

    # a run better than the carried design is kept
    alg2 = PickAlgorithm(lambda p: bad if p.upper[0] == 60.0 else good)
    up = trace_front(bounds=(60, 90), algorithm=alg2, out_dir=tmp_path / "up")
    assert up.points[1].source == "seed 1" and up.monotone()
    assert up.points[1].data["front"]["carried"]["kept"] is False


def test_lshade_front_is_monotone_in_rank(tmp_path):
    res = trace_front(bounds=(40, 60, 80), seeds=2, algorithm_settings={"max_evaluations": 400},
                      out_dir=tmp_path, plot=False)
    assert res.monotone()
    ranks = [p.rank for p in res.points]
    assert ranks == sorted(ranks, reverse=True)
    for p in res.points:
        assert p.seeds_run == 2 and 0 <= p.seeds_feasible <= 2
        assert p.feasible == p.data["feasible"]
    assert not (tmp_path / "front" / "front.png").exists()


def test_infeasible_points_are_reported_as_such(tmp_path, best_worst):
    _, bad = best_worst
    res = trace_front(bounds=(60, 70), algorithm=PickAlgorithm(lambda p: bad),
                      out_dir=tmp_path)
    assert not any(p.feasible for p in res.points)
    md = (tmp_path / "front" / "front.md").read_text()
    assert "No feasible design was found at L = 60, 70 mm" in md
    rows = (tmp_path / "front" / "front.csv").read_text().splitlines()[1:]
    assert all(",False," in r for r in rows)


# --------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["biped"], "supports problem\\(s\\) knee only, not 'biped'"),
        (["knee", "--bounds", "40,60", "--min", "30"], "not both"),
        (["knee", "--bounds", "40,x"], "comma-separated"),
        (["knee", "--min", "90", "--max", "50"], "--max must be >= --min"),
        (["knee", "--bounds", "60", "--max-evals", "3"], "raise max_evaluations"),
        (["knee", "--bounds", "1", "--pivot-ratio", "0.001"], "pivot box"),
    ],
)
def test_cli_bad_input(args, match, tmp_path, main_cli, capsys):
    with pytest.raises(UserError, match=match):
        front_command.main(args=[*args, "--out", str(tmp_path), "--quiet"],
                           standalone_mode=False)
    capsys.readouterr()
    rc = main_cli(["front", *args, "--out", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"problem": "biped"}, "knee only"),
        ({"algorithm": "nope"}, "unknown algorithm 'nope'; known algorithms: .*lshade"),
        ({"problem_settings": {"length_max": 3.0}}, "set by the front"),
        ({"problem_settings": {"sigma": 3}}, "problem 'knee'.*sigma"),
        ({"pivot_ratio": 0.0}, "pivot ratio"),
        ({"seeds": 0}, "at least one seed"),
        ({"seeds": [1, 1]}, "distinct"),
        ({"algorithm_settings": {"bogus": 1}}, "algorithm 'lshade'"),
    ],
)
def test_library_bad_input(kwargs, match, tmp_path):
    with pytest.raises(UserError, match=match):
        trace_front(bounds=(60,), out_dir=tmp_path, **kwargs)
    assert not (tmp_path / "front").exists()


def test_carried_design_seeds_the_population_when_the_algorithm_takes_x0(tmp_path, best_worst):
    good, bad = best_worst

    class SeededPick(PickAlgorithm):
        def __init__(self) -> None:
            super().__init__(lambda p: bad)
            self.x0s: list[Any] = []

        def minimize(self, problem: Any, seed: Any = None, callback: Any = None,
                     x0: Any = None) -> OptimizeResult:
            self.x0s.append(None if x0 is None else np.array(x0))
            if x0 is not None:  # a search seeded with the carried design keeps it
                return PickAlgorithm(lambda p: x0[0]).minimize(problem, seed, callback)
            return PickAlgorithm(lambda p: good).minimize(problem, seed, callback)

    alg = SeededPick()
    res = trace_front(bounds=(60, 70), algorithm=alg, out_dir=tmp_path, plot=False)
    assert alg.x0s[0] is None and alg.x0s[1].shape == (1, good.size)
    np.testing.assert_array_equal(alg.x0s[1][0], good)
    second = res.points[1].data["front"]
    assert second["carried"]["seeded_population"] is True
    assert res.points[1].source == "seed 1"  # equal to the carried design: the run's is kept
    assert res.monotone()
