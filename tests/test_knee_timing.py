"""The knee searched over its dimensions, the inner points' crank angles solved (issue 10).

``KneeProblem(timing="solved")`` offers ``search_view()``: the 13 variables
other than θ2², …, θ2⁵, those solved per design along the solved stroke.  Its
evaluation is the full problem's at the lifted design, exactly; near the best
known design it loses only the sampling's fraction of a millimetre; the solved
angles run in stroke order; lshade returns a full 17-variable design.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mechsynth.algorithms import get_algorithm
from mechsynth.problems.knee import KneeProblem
from mechsynth.problems.knee_timing import INNER, KneeTimingView
from mechsynth.run import run


def _problem() -> KneeProblem:
    return KneeProblem(stroke_ends="solved", timing="solved")


def test_the_view_is_the_full_problem_at_its_lifted_designs() -> None:
    p = _problem()
    v = p.search_view()
    assert isinstance(v, KneeTimingView)
    assert v.dim == p.dim - 4 and not set(INNER) & set(v.variables)
    assert v.constraint_names == p.constraint_names
    rng = np.random.default_rng(2)
    X = v.lower + rng.random((60, v.dim)) * (v.upper - v.lower)
    ev = v.evaluate(X)
    L = v.lift(X)
    full = p.evaluate(L)
    np.testing.assert_array_equal(ev.f, full.f)
    np.testing.assert_array_equal(ev.g, full.g)
    np.testing.assert_array_equal(v.project(L), X)
    assert np.all((L >= p.lower) & (L <= p.upper))
    per = v.periodic
    assert per is not None and per[v.variables.index("theta1")]


#: the default run's design, RMS 41.92 mm (``mechsynth run knee``, seed 1, 2026-12-18;
#: on its bounds and three constraints' edges, so every digit is kept)
BEST = {"r1": 59.999999999999986, "r2": 26.59693742670371, "r3": 43.64320447171708,
        "r4": 43.64320447171708, "r5": 52.5270355433199, "r8": 4.723393427144361,
        "r9": 9.712856000055368, "r10": 38.953573012371116, "x0": 49.99999999999998,
        "y0": -49.99999999999985, "theta1": 4.917437500993344,
        "theta2_1": 3.3544688241122795, "theta2_2": 1.3611651052144884,
        "theta2_3": 1.1334901584528816, "theta2_4": 0.7696071278488206,
        "theta2_5": 0.15101816774294666, "theta2_6": 4.787216892199324}


def test_near_the_best_design_the_solved_angles_lose_little() -> None:
    """At the best known design's dimensions the view's RMS is within 0.1 % of the
    full problem's (a sampled optimum), its inner angles in stroke order."""
    q = _problem()
    v = q.search_view()
    x = q.design_vector(BEST)
    e_full = q.evaluate(x[None])
    f_full = float(e_full.f[0])
    assert e_full.feasible[0] and math.sqrt(f_full / 6) == pytest.approx(41.924, abs=1e-3)
    e_view = v.evaluate(v.project(x[None]))
    assert e_view.feasible[0] and f_full <= float(e_view.f[0]) <= f_full * 1.001 ** 2
    L = v.lift(v.project(x[None]))[0]
    th = [L[q.variables.index(f"theta2_{i}")] for i in range(1, 7)]
    F = q.full_design(L[None])[0]
    t1, t6 = F[q.full_variables.index("theta2_1")], F[q.full_variables.index("theta2_6")]
    # every inner angle on the stroke's arc, in order from theta2^1
    for d in (1.0, -1.0):
        span = (d * (t6 - t1)) % (2 * math.pi)
        pos = [(d * (a - t1)) % (2 * math.pi) for a in th[1:5]]
        if all(0 <= s_ <= span + 1e-9 for s_ in pos) and pos == sorted(pos):
            break
    else:
        pytest.fail(f"inner angles {th[1:5]} not in stroke order from {t1} to {t6}")


def test_lshade_on_the_view_returns_the_full_design_and_the_setting_round_trips() -> None:
    p = _problem()
    r = run(p, get_algorithm("lshade", max_evaluations=3_000), seed=0)
    assert set(r.design) == set(p.variables)
    assert r.algorithm_settings.get("search_view", True)
    back = KneeProblem(**json.loads(json.dumps(p.settings())))
    assert back.timing == "solved" and back.search_view() is not None
    assert KneeProblem(stroke_ends="solved").search_view() is None


@pytest.mark.parametrize(("kw", "msg"), [
    ({"timing": "free"}, "'timing' must be 'variables' or 'solved'"),
    ({"timing": "solved"}, "needs stroke_ends = 'solved'"),
])
def test_timing_setting_errors(kw: dict[str, str], msg: str) -> None:
    with pytest.raises(ValueError, match=msg):
        KneeProblem(**kw)
