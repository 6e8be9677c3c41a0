"""Comparison rules (algorithms.selection) on hand-made pairs."""

from __future__ import annotations

import numpy as np
import pytest

from mechsynth.algorithms.selection import DebRule, EpsilonRule, Seed002Rule, get_rule
from mechsynth.evaluation import Evaluation

NAN = np.nan
# constraint columns: one imaginary (a radicand), two ordinary
IMAG = np.array([True, False, False])

ROWS = {
    "feas1": (1.0, [-1.0, -1.0, -1.0]),
    "feas2": (2.0, [-1.0, 0.0, -1.0]),  # g = 0 is satisfied
    "inf1": (0.5, [-1.0, 0.3, -1.0]),  # one violated
    "inf1b": (0.1, [-1.0, -1.0, 7.0]),  # one violated, another
    "inf2": (0.2, [-1.0, 0.3, 0.3]),  # two violated
    "imag": (0.01, [0.5, -1.0, -1.0]),
    "imag3": (9.0, [0.5, 1.0, 1.0]),
    "nan_f": (NAN, [-1.0, -1.0, -1.0]),
    "nan_g": (1.0, [-1.0, NAN, -1.0]),  # NaN ordinary constraint
    "nan_gi": (1.0, [NAN, -1.0, -1.0]),  # NaN imaginary constraint
}


def ev(*names: str) -> Evaluation:
    f = [ROWS[n][0] for n in names]
    g = [ROWS[n][1] for n in names]
    return Evaluation(np.array(f), np.array(g), IMAG)


def beats(rule, child: str, parent: str) -> bool:
    return bool(rule.better(ev(child), ev(parent))[0])


# ----------------------------------------------------------------- Seed002Rule
@pytest.fixture
def s002() -> Seed002Rule:
    return Seed002Rule()


def test_classes_of_hand_made_rows() -> None:
    e = ev(*ROWS)
    names = list(ROWS)
    feas = dict(zip(names, e.feasible, strict=True))
    imag = dict(zip(names, e.is_imaginary, strict=True))
    assert feas["feas1"] and feas["feas2"]
    assert not any(feas[n] for n in names if not n.startswith("feas"))
    assert imag["imag"] and imag["imag3"] and imag["nan_gi"] and imag["nan_f"]
    assert not imag["nan_g"] and not imag["inf2"]
    assert dict(zip(names, e.n_violated, strict=True))["nan_g"] == 1


def test_rule1_both_feasible_lower_objective_passes(s002: Seed002Rule) -> None:
    assert beats(s002, "feas1", "feas2")
    assert not beats(s002, "feas2", "feas1")
    assert beats(s002, "feas1", "feas1")  # tie: the child passes


@pytest.mark.parametrize("real", ["feas1", "inf1", "inf2", "nan_g"])
@pytest.mark.parametrize("imaginary", ["imag", "imag3", "nan_gi"])
def test_rule2_real_beats_imaginary(s002: Seed002Rule, real: str, imaginary: str) -> None:
    assert beats(s002, real, imaginary)
    assert not beats(s002, imaginary, real)


@pytest.mark.parametrize(
    ("child", "parent"), [("imag3", "imag"), ("imag", "imag3"), ("imag", "nan_gi")]
)
def test_rule3_both_imaginary_child_passes(s002: Seed002Rule, child: str, parent: str) -> None:
    # regardless of J (9.0 vs 0.01) or of how many constraints are violated
    assert beats(s002, child, parent)


def test_rule4_infeasible_fewer_violations_pass(s002: Seed002Rule) -> None:
    assert beats(s002, "inf1", "inf2")
    assert not beats(s002, "inf2", "inf1")  # although its J is lower
    assert beats(s002, "inf1b", "inf1") and beats(s002, "inf1", "inf1b")  # tie: child
    assert beats(s002, "nan_g", "inf2") and not beats(s002, "inf2", "nan_g")


@pytest.mark.parametrize("infeasible", ["inf1", "inf2", "nan_g"])
def test_feasible_beats_infeasible(s002: Seed002Rule, infeasible: str) -> None:
    assert beats(s002, "feas2", infeasible)
    assert not beats(s002, infeasible, "feas2")


@pytest.mark.parametrize("rule", [Seed002Rule(), DebRule(), DebRule(normalize=False)])
def test_nan_objective_never_beats_feasible(rule) -> None:
    assert not beats(rule, "nan_f", "feas2")
    assert beats(rule, "feas2", "nan_f")
    assert Evaluation(np.array([NAN]), np.zeros((1, 0)), np.zeros(0, bool)).f[0] == np.inf


@pytest.mark.parametrize("rule", [Seed002Rule(), DebRule(normalize=False)])
def test_nan_objective_does_not_beat_finite_infeasible(rule) -> None:
    assert not beats(rule, "nan_f", "inf1")


def test_nan_constraint_counts_as_violated(s002: Seed002Rule) -> None:
    # NaN in an ordinary column: infeasible with one violation; in an imaginary one: imaginary
    assert not ev("nan_g").feasible[0] and ev("nan_g").n_violated[0] == 1
    assert not beats(s002, "nan_g", "feas1")
    assert beats(s002, "nan_g", "inf2")
    assert ev("nan_gi").is_imaginary[0]
    assert ev("nan_g").violation[0, 1] == np.inf


def test_rowwise_matches_pairwise(s002: Seed002Rule) -> None:
    names = list(ROWS)
    kids = [a for a in names for _ in names]
    pars = [b for _ in names for b in names]
    out = s002.better(ev(*kids), ev(*pars))
    expect = [beats(s002, a, b) for a, b in zip(kids, pars, strict=True)]
    assert out.tolist() == expect


def test_seed002_order_ranks_classes() -> None:
    names = ["imag3", "inf2", "feas2", "imag", "inf1", "feas1", "nan_gi", "inf1b"]
    order = Seed002Rule().order(ev(*names))
    ranked = [names[i] for i in order]
    # feasible by J, infeasible by number violated (stable), then imaginary (stable)
    assert ranked == ["feas1", "feas2", "inf1", "inf1b", "inf2", "imag3", "imag", "nan_gi"]


# ---------------------------------------------------------------------- Deb
def test_deb_basics() -> None:
    r = DebRule(normalize=False)
    assert beats(r, "feas1", "feas2") and not beats(r, "feas2", "feas1")
    assert beats(r, "feas2", "inf1") and not beats(r, "inf1", "feas2")
    # infeasible: by total violation (0.3 vs 0.6), not by J
    assert beats(r, "inf1", "inf2") and not beats(r, "inf2", "inf1")
    # Deb's rules know nothing of "imaginary": smaller violation wins
    assert beats(r, "inf1", "imag3") and not beats(r, "imag3", "inf1")
    order = r.order(ev("inf2", "feas2", "inf1", "feas1"))
    assert order.tolist() == [3, 1, 2, 0]


def test_deb_normalisation_changes_the_decision() -> None:
    imag = np.zeros(2, dtype=bool)
    pop = Evaluation(np.zeros(2), np.array([[100.0, -1.0], [-1.0, 0.1]]), imag)
    a = Evaluation(np.zeros(1), np.array([[10.0, -1.0]]), imag)  # 10 % of column 1's scale
    b = Evaluation(np.zeros(1), np.array([[-1.0, 0.05]]), imag)  # 50 % of column 2's scale
    raw = DebRule(normalize=False)
    assert raw.better(b, a)[0] and not raw.better(a, b)[0]
    norm = DebRule(normalize=True)
    norm.update(pop, 0.0)
    np.testing.assert_allclose(norm.scale, [100.0, 0.1])
    assert norm.better(a, b)[0] and not norm.better(b, a)[0]


# ------------------------------------------------------------------- epsilon
def test_epsilon_compares_by_f_within_epsilon_and_decays() -> None:
    imag = np.zeros(1, dtype=bool)
    pop = Evaluation(np.zeros(5), np.array([[0.0], [1.0], [2.0], [3.0], [4.0]]), imag)
    r = EpsilonRule(theta=0.5, tc=0.5, cp=2.0)
    r.update(pop, 0.0)
    # normalised violations are g/4; eps0 = median of them = 0.5
    assert r.eps0 == pytest.approx(0.5)
    lowf_viol = Evaluation(np.array([0.0]), np.array([[1.0]]), imag)  # phi = 0.25
    highf_feas = Evaluation(np.array([5.0]), np.array([[0.0]]), imag)
    assert r.better(lowf_viol, highf_feas)[0]  # both within eps: by f
    r.update(pop, 0.1)
    assert r.eps == pytest.approx(0.5 * 0.8**2)  # 0.32 >= 0.25: still by f
    assert r.better(lowf_viol, highf_feas)[0] and not r.better(highf_feas, lowf_viol)[0]
    r.update(pop, 0.25)
    assert r.eps == pytest.approx(0.5 * 0.5**2)  # 0.125 < 0.25: by violation
    assert not r.better(lowf_viol, highf_feas)[0] and r.better(highf_feas, lowf_viol)[0]
    r.update(pop, 0.6)
    assert r.eps == 0.0
    assert r.better(highf_feas, lowf_viol)[0]


def test_get_rule_by_name() -> None:
    assert isinstance(get_rule("seed002"), Seed002Rule)
    assert isinstance(get_rule("deb", normalize=False), DebRule)
    assert isinstance(get_rule("epsilon"), EpsilonRule)
    with pytest.raises(ValueError, match="allowed: seed002, deb, epsilon"):
        get_rule("nope")
