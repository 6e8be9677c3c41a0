"""Function generation's Freudenstein seeds with unknown angle references.

Targets measured from the first pair (as ``benchmarks/bench_tasks.py`` makes
them) leave the crank's and the rocker's angle references unknown; the seeds
must find them, not only when they lie on a grid (they did only for references
0 or π of the rocker: the seed's ``psi0`` had the wrong sign).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.kinematics.library import load_linkage
from mechsynth.problems.function import FunctionProblem, fit_freudenstein, mapped_function
from mechsynth.run import run

PROG = load_linkage("fourbar").compile()
X0 = PROG.default_design()
START = 0.2  # the crank at the first pair (rad): off any 15° or 30° grid


def _relative_targets(n: int, span_deg: float = 120.0) -> tuple[np.ndarray, np.ndarray]:
    """n pairs of the default four-bar, input and output measured from the first."""
    q = np.linspace(START, START + math.radians(span_deg), n)
    psi = PROG(X0[None, :], q).link_angle("rocker")[0]
    return np.c_[q - q[0], np.unwrap(psi - psi[0])], psi


@pytest.mark.parametrize("n", [3, 4, 5, 7])
def test_seeds_are_exact_on_targets_from_a_four_bar(n):
    """The best seed is an exact, feasible four-bar (the references were unknown)."""
    t, _ = _relative_targets(n)
    prob = FunctionProblem(t)
    X = prob.initial_designs()
    assert X is not None and len(X) <= 40
    ev = prob.evaluate(X)
    assert ev.feasible[0] and ev.f[0] <= 1e-20
    assert len(np.unique(np.round(X, 6), axis=0)) == len(X)  # no duplicates


def test_fit_freudenstein_finds_the_references_and_the_four_bar():
    t, psi = _relative_targets(5)
    g = np.radians(np.arange(0, 180, 15))
    a0, b0 = (v.ravel() for v in np.meshgrid(g, g))
    al, be, K, cost = fit_freudenstein(t[:, 0], t[:, 1], a0, b0)
    # the default design: crank 0.4, coupler 1, rocker 0.8, ground 1, references
    # (START, psi[0]), up to π in each (the sign of the link then flips)
    hit = (cost <= 1e-24) & (np.abs(np.sin(al - START)) <= 1e-6) & \
        (np.abs(np.sin(be - psi[0])) <= 1e-6)
    assert hit.any()
    k = K[np.flatnonzero(hit)[0]]
    a, c = 1 / k[0], 1 / k[1]
    assert abs(a) == pytest.approx(0.4, rel=1e-6) and abs(c) == pytest.approx(0.8, rel=1e-6)
    assert a * a + c * c + 1 - 2 * a * c * k[2] == pytest.approx(1.0, rel=1e-6)


def test_function_run_on_relative_targets_reaches_zero():
    """The bench's four-bar function cell, a small budget: every seed reaches 0."""
    t, _ = _relative_targets(5)
    prob = FunctionProblem(t)
    for seed in (1, 2):
        r = run(prob, get_algorithm("lshade", max_evaluations=3000), seed=seed)
        assert r.feasible and r.objective <= 1e-12


def test_logarithm_generator_example_is_not_stuck_at_the_bound():
    """``mechsynth example function`` (seed 1, 20,000 evaluations) ended at 1.99° with the
    crank at its upper bound; from the fitted seeds it ends near 0.38°."""
    t, expr = mapped_function("log10(x)", (1.0, 10.0), (0.0, math.radians(90)),
                              (0.0, math.radians(60)), 5)
    prob = FunctionProblem(t, function=expr)
    r = run(prob, get_algorithm("lshade", max_evaluations=20000), seed=1)
    assert r.feasible and r.metrics["max_error_deg"] <= 1.0


def test_report_shows_generated_angles_on_their_targets_turn():
    """A design whose output link is a whole turn off in its raw angle: the report's
    generated angles (points, curve) lie within half a turn of the targets, as the errors."""
    t, _ = _relative_targets(5)
    prob = FunctionProblem(t)
    x = np.array(prob.initial_designs()[0], dtype=float)
    x[prob.variables.index("psi0")] += 2 * np.pi
    rep = prob.report(x)
    for p in rep.points:
        assert p.generated is not None and abs(p.generated[1] - p.target[1]) <= 180.0
    ref = dict(rep.curves["function"])
    assert all(abs(b - ref[a]) <= 180.0 for a, b in rep.curves["output"] if a in ref)


def _six_bar_targets(name: str) -> tuple[np.ndarray, str]:
    """The bench's six-bar function targets: the default output's angle at 5 inputs
    over 120° of crank, from the library design, input and output from the first."""
    prog = load_linkage(name).compile()
    out = FunctionProblem([[0, 0], [0.1, 0.1], [0.2, 0.3]], linkage=name).output
    q = np.linspace(START, START + math.radians(120), 5)
    psi = prog(prog.default_design()[None, :], q).link_angle(out)[0]
    return np.c_[q - q[0], np.unwrap(psi - psi[0])], out


@pytest.mark.parametrize("name", ["stephenson3", "watt2"])
def test_six_bar_seeds_are_exact_and_feasible(name):
    """The default output of both six-bars is the input four-bar's rocker (the second
    dyad moves nothing of it), so an exact four-bar seed is an exact six-bar once the
    rest assembles.  It did not: the Stephenson III's seeds kept the library's unscaled
    dyad (ground 4 there, 1 here: transmission_min[G] failed on the exact ones, the best
    feasible seed at 1.6e-5 rad²); the Watt II's ground pivot D at free coordinates
    gave no seeds at all."""
    t, out = _six_bar_targets(name)
    prob = FunctionProblem(t, linkage=name)
    assert prob.output == out == "rocker"
    X = prob.initial_designs()
    assert X is not None
    ev = prob.evaluate(X)
    assert ev.feasible[0] and ev.f[0] <= 1e-20


@pytest.mark.parametrize("name", ["stephenson3", "watt2"])
def test_six_bar_seed_places_the_second_dyad(name):
    """Targets from another four-bar (crank 0.54, coupler 1.01, rocker 1.25, ground 1;
    113° from 2.5 rad): the library's dyad, only scaled, leaves the best Stephenson III
    seed at 4e-5 rad²; placed anew along the arc of E it is exact and feasible."""
    x = X0.copy()
    for k, v in (("r2", 0.54), ("r3", 1.01), ("r4", 1.25)):
        x[PROG.columns.index(k)] = v
    q = np.linspace(2.5, 2.5 + math.radians(113), 5)
    psi = PROG(x[None, :], q).link_angle("rocker")[0]
    prob = FunctionProblem(np.c_[q - q[0], np.unwrap(psi - psi[0])], linkage=name)
    ev = prob.evaluate(prob.initial_designs())
    assert ev.feasible[0] and ev.f[0] <= 1e-20


@pytest.mark.parametrize("name", ["stephenson3", "watt2"])
def test_six_bar_function_run_reaches_zero(name):
    """The bench's six-bar function cells, a small budget (0/10 and about 2/5 of the
    seeds succeeded at 60,000 evaluations before)."""
    t, _ = _six_bar_targets(name)
    prob = FunctionProblem(t, linkage=name)
    r = run(prob, get_algorithm("lshade", max_evaluations=3000), seed=1)
    assert r.feasible and r.objective <= 1e-12
