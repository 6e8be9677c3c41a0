"""Motion generation seeds for six-bars whose guided link is in the second loop.

The Watt II's tracked point G is a joint of the coupler E-G of its second
four-bar D-E-G-F; the Stephenson III's P rides on E-G, tied to the first
loop's coupler at E and to the ground at F.  The seeds are exact six-bars
through the poses from Burmester dyads (:meth:`MotionProblem._second_loop_designs`);
before, these linkages had no seeds at all.
"""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.kinematics.library import load_linkage
from mechsynth.problems.motion import MotionProblem
from mechsynth.run import run

#: bounds that hold the Watt II's library design (the default ones, scaled to the
#: targets, put the rocker pivot's y in [2.24, 7.88]; the design has yd = 0).
WIDE = {"pivot": [-10.0, 10.0], "lengths": [0.02, 10.0]}


def _poses(name: str, link: str, n: int = 5) -> np.ndarray:
    """The tracked point and the guided link's angle of the library design at n inputs."""
    prog = load_linkage(name).compile()
    x = prog.default_design()[None, :]
    m = prog(x, np.linspace(0.3, 0.3 + 1.6 * np.pi, n))
    z, a = m.point(prog.tracked[0])[0], m.link_angle(link)[0]
    return np.c_[z.real, z.imag, a]


def _best(prob: MotionProblem, X: np.ndarray) -> float:
    """The best feasible seed's objective over the targets' scale²."""
    ev = prob.evaluate(X)
    z = prob.targets
    return float(np.min(np.where(ev.feasible, ev.f, np.inf))) / float(
        np.ptp(z.real) + np.ptp(z.imag)) ** 2


@pytest.mark.parametrize("kw", [{}, {"crank_variables": "angles"}, {"circuit": 1}])
def test_stephenson3_seeds_are_exact_feasible_six_bars(kw):
    prob = MotionProblem(_poses("stephenson3", "EG"), linkage="stephenson3", link="EG", **kw)
    X = prob.initial_designs()
    assert X is not None and X.shape[1] == prob.dim
    assert np.all((X >= prob.lower) & (X <= prob.upper))
    assert _best(prob, X) <= 1e-20
    assert prob.evaluate(X[:1]).feasible[0]  # the best comes first


@pytest.mark.parametrize("kw", [{}, {"crank_variables": "angles"}])
def test_watt2_seeds_are_exact_feasible_six_bars_where_the_bounds_allow(kw):
    prob = MotionProblem(_poses("watt2", "coupler2"), linkage="watt2", link="coupler2",
                         bounds=WIDE, **kw)
    X = prob.initial_designs()
    assert X is not None and _best(prob, X) <= 1e-20


def test_watt2_exact_design_outside_the_bounds_gives_no_seed():
    # the coupler E-G has two real Burmester dyads only: G about F and E about D = (4, 0);
    # the default bounds exclude D, so there is no exact design to start from (not clipped)
    prob = MotionProblem(_poses("watt2", "coupler2"), linkage="watt2", link="coupler2")
    assert prob.lower[prob.variables.index("yd")] > 0.0
    assert prob.initial_designs() is None


def test_stephenson3_motion_is_solved_from_the_seeds():
    prob = MotionProblem(_poses("stephenson3", "EG"), linkage="stephenson3", link="EG")
    r = run(prob, get_algorithm("lshade", max_evaluations=2000), seed=0)
    z = prob.targets
    assert r.feasible and r.objective / float(np.ptp(z.real) + np.ptp(z.imag)) ** 2 <= 1e-20


def test_fourbar_seeds_unchanged():
    prob = MotionProblem(_poses("fourbar", "coupler"))
    X = prob.initial_designs()
    assert X is not None and X.shape == (12, prob.dim) and _best(prob, X) <= 1e-28
