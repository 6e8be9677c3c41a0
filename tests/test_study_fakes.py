"""Tiny fake problem and algorithm for the study tests (importable by worker processes).

Registered by name through the registries' "module:Class" entries, so spawned
workers (local processes, Dask workers) import them from this module.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mechsynth.algorithms.base import Algorithm, OptimizeResult, Termination, Tracker
from mechsynth.evaluation import Evaluation
from mechsynth.problems.base import Constraint, Problem

PROBLEM_REF = "test_study_fakes:FakeProblem"
ALGORITHM_REF = "test_study_fakes:FakeSearch"


class FakeProblem(Problem):
    """Shifted sphere in 3 variables with one ordinary and one imaginary constraint."""

    name = "fake"
    variables = ("a", "b", "c")
    length_unit = "m"

    def __init__(self, shift: float = 0.3, limit: float = 1.5) -> None:
        if not isinstance(shift, int | float) or isinstance(shift, bool):
            raise ValueError(f"fake: shift must be a number, got {shift!r}")
        self.shift = float(shift)
        self.limit = float(limit)
        self.lower = np.zeros(3)
        self.upper = np.ones(3)
        self.constraints = (
            Constraint("sum_ab", "infeasible", "fake", "a + b <= limit"),
            Constraint("c_real", "imaginary", "fake", "c >= 0.05"),
        )

    def _evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = ((X - self.shift) ** 2).sum(axis=1)
        g = np.stack([X[:, 0] + X[:, 1] - self.limit, 0.05 - X[:, 2]], axis=1)
        return f, g

    def metrics(self, x: np.ndarray) -> dict[str, float]:
        d = np.abs(np.asarray(x, dtype=float) - self.shift)
        return {"d_mean": float(d.mean()), "d_std": float(d.std(ddof=1)), "rms": float(
            np.sqrt((d**2).mean()))}

    def describe(self, x: Any) -> dict[str, Any]:
        x = np.asarray(x, dtype=float)
        return {
            "metrics": self.metrics(x),
            "points": {"targets": [[self.shift, self.shift]], "generated": [[x[0], x[1]]]},
            "curves": {},
            "poses": {},
            "constraints": self.constraint_report(x),
        }

    def settings(self) -> dict[str, Any]:
        return {"shift": self.shift, "limit": self.limit}


class FakeSearch(Algorithm):
    """(μ+λ)-like random search: each generation, each parent tries one Gaussian child.

    ``sleep`` seconds per generation make a run slow without changing its result;
    ``fail`` raises inside the run; ``crash_once`` (a file path) kills the worker
    process the first time (the file does not exist yet), to test lost workers.
    """

    name = "fakesearch"

    def __init__(self, pop_size: int = 8, generations: int = 5, sigma: float = 0.1,
                 sleep: float = 0.0, fail: bool = False, crash_once: str | None = None) -> None:
        if not isinstance(pop_size, int) or pop_size < 2:
            raise ValueError(f"fakesearch: pop_size must be an integer >= 2, got {pop_size!r}")
        if not isinstance(generations, int) or generations < 0:
            raise ValueError(f"fakesearch: generations must be an integer >= 0, "
                             f"got {generations!r}")
        self.pop_size, self.generations, self.sigma = pop_size, generations, float(sigma)
        self.sleep, self.fail, self.crash_once = float(sleep), bool(fail), crash_once

    def settings(self) -> dict[str, Any]:
        return {"pop_size": self.pop_size, "generations": self.generations,
                "sigma": self.sigma}

    def minimize(self, problem: Any, seed: Any = None, callback: Any = None) -> OptimizeResult:
        from mechsynth.algorithms.selection import Seed002Rule

        if self.fail:
            raise RuntimeError("fakesearch: asked to fail")
        if self.crash_once is not None:
            marker = Path(self.crash_once)
            if not marker.exists():
                marker.write_text(str(os.getpid()))
                os._exit(3)
        rng = np.random.default_rng(seed)
        rule = Seed002Rule()
        lo, hi = np.asarray(problem.lower), np.asarray(problem.upper)
        tr = Tracker(Termination(max_generations=self.generations), callback)
        X = lo + rng.random((self.pop_size, lo.size)) * (hi - lo)
        ev = tr.evaluate(problem, X)
        tr.record(ev)
        while not tr.done():
            if self.sleep:
                time.sleep(self.sleep)
            U = np.clip(X + self.sigma * rng.standard_normal(X.shape) * (hi - lo), lo, hi)
            evu = tr.evaluate(problem, U)
            win = rule.better(evu, ev)
            X = np.where(win[:, None], U, X)
            ev = Evaluation.where(win, evu, ev)
            tr.gen += 1
            tr.record(ev)
        i = int(rule.order(ev)[0])
        best = ev.take(np.array([i]))
        return OptimizeResult(
            x=X[i].copy(), f=float(best.f[0]), feasible=bool(best.feasible[0]), evaluation=best,
            population=X, population_evaluation=ev, nfev=tr.nfev, nit=tr.gen,
            message=tr.message, history=tr.history, wall_time=tr.elapsed(),
        )


def register(monkeypatch: pytest.MonkeyPatch) -> None:
    """Register the fakes in this process's registries (undone after the test)."""
    from mechsynth.algorithms import ALGORITHMS
    from mechsynth.problems import PROBLEMS

    monkeypatch.setitem(PROBLEMS, "fake", PROBLEM_REF)
    monkeypatch.setitem(ALGORITHMS, "fakesearch", ALGORITHM_REF)


def register_script() -> str:
    """Python source that registers the fakes (for subprocesses)."""
    here = os.path.dirname(os.path.abspath(__file__))
    return (
        f"import sys; sys.path.insert(0, {here!r})\n"
        "from mechsynth.problems import PROBLEMS\n"
        "from mechsynth.algorithms import ALGORITHMS\n"
        f"PROBLEMS['fake'] = {PROBLEM_REF!r}\n"
        f"ALGORITHMS['fakesearch'] = {ALGORITHM_REF!r}\n"
    )


def study_toml(name: str = "fake-study", seeds: int = 2, values: tuple = (0.2, 0.5),
               sleep: float = 0.0, extra_alg: str = "", generations: int = 5) -> str:
    """A small study file over the fakes."""
    vals = ", ".join(repr(v) for v in values)
    return (
        f'name = "{name}"\nseeds = {seeds}\nroot_seed = 7\n\n'
        '[[problems]]\nname = "fake"\n\n'
        '[[algorithms]]\nname = "fakesearch"\n'
        f"settings = {{ generations = {generations}, sleep = {sleep}{extra_alg} }}\n\n"
        f'[grid]\n"problem.shift" = [{vals}]\n'
    )


# -------------------------------------------------------------- the fakes work
def test_fake_problem_and_search_are_deterministic() -> None:
    p, a = FakeProblem(), FakeSearch(generations=4)
    r1 = a.minimize(p, seed=np.random.SeedSequence(1))
    r2 = a.minimize(p, seed=np.random.SeedSequence(1))
    r3 = a.minimize(p, seed=np.random.SeedSequence(2))
    assert np.array_equal(r1.x, r2.x) and r1.f == r2.f
    assert not np.array_equal(r1.x, r3.x)
    assert r1.nit == 4 and r1.nfev == 8 * 5
    assert r1.population_evaluation.n == 8


def test_fake_problem_constraints() -> None:
    p = FakeProblem()
    ev = p.evaluate(np.array([[0.9, 0.9, 0.5], [0.3, 0.3, 0.0], [0.3, 0.3, 0.3]]))
    assert ev.feasible.tolist() == [False, False, True]
    assert ev.is_imaginary.tolist() == [False, True, False]
