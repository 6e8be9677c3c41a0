"""Comparison rules for constrained populations.

Each rule answers two questions about :class:`~mechsynth.evaluation.Evaluation`
rows: does a child replace its parent (:meth:`Rule.better`, row-wise), and how
does a population rank (:meth:`Rule.order`, best first).  None of them ever lets
a NaN or non-finite objective win: non-finite objectives are +inf in an
Evaluation and NaN constraints count as violated.

* :class:`Seed002Rule` — the constraint-handling mechanism of seed 002
  (section 4.4), with its "imaginary" / "infeasible" split.
* :class:`DebRule` — Deb's feasibility rules (2000).
* :class:`EpsilonRule` — the ε-constraint method (Takahama & Sakai), violations
  normalised per constraint, ε decaying to 0 over a share of the budget.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation

__all__ = ["RULES", "DebRule", "EpsilonRule", "Rule", "Seed002Rule", "get_rule"]


class Rule(ABC):
    """A comparison rule."""

    name: ClassVar[str] = "rule"

    @abstractmethod
    def better(self, child: Evaluation, parent: Evaluation) -> NDArray[np.bool_]:
        """Row-wise: True where ``child`` should replace ``parent``."""

    @abstractmethod
    def keys(self, ev: Evaluation) -> tuple[NDArray, ...]:
        """Sort keys, most significant first (smaller is better)."""

    def order(self, ev: Evaluation) -> NDArray[np.int64]:
        """Indices of ``ev`` from best to worst (stable)."""
        keys = self.keys(ev)
        return np.lexsort(tuple(reversed(keys)))

    def update(self, population: Evaluation, progress: float) -> None:  # noqa: B027
        """Hook called once per generation with the budget fraction used (0..1)."""

    def settings(self) -> dict[str, Any]:
        return {"rule": self.name}


class Seed002Rule(Rule):
    """Seed 002's constraint-handling mechanism (MMR, section 4.4).

    For a child u and its parent x:

    1. both feasible: the one with the better (lower) J passes (ties: the child);
    2. a feasible or infeasible individual beats an imaginary one;
    3. both imaginary: the child passes;
    4. both infeasible: the one with fewer violated constraints passes (ties:
       the child).

    The paper does not list feasible versus infeasible; as in Deb's rules, which
    the paper says it follows, the feasible one passes.

    Ranking (for "best individual" and reporting): feasible by J, then
    infeasible by number of violated constraints, then imaginary.
    """

    name = "seed002"

    @staticmethod
    def _cls(ev: Evaluation) -> NDArray[np.int64]:
        # 0 feasible, 1 infeasible, 2 imaginary
        return np.where(ev.feasible, 0, np.where(ev.is_imaginary, 2, 1))

    def better(self, child: Evaluation, parent: Evaluation) -> NDArray[np.bool_]:
        cc, cp = self._cls(child), self._cls(parent)
        both_feas = (cc == 0) & (cp == 0)
        both_inf = (cc == 1) & (cp == 1)
        out = cc < cp  # feasible/infeasible beats imaginary; feasible beats infeasible
        out |= (cc == 2) & (cp == 2)
        out |= both_feas & (child.f <= parent.f)
        out |= both_inf & (child.n_violated <= parent.n_violated)
        return out

    def keys(self, ev: Evaluation) -> tuple[NDArray, ...]:
        c = self._cls(ev)
        second = np.where(c == 0, ev.f, np.where(c == 1, ev.n_violated, 0.0))
        return (c, second)


class DebRule(Rule):
    """Deb's feasibility rules.

    Feasible beats infeasible; two feasible compare by f; two infeasible by the
    sum of (optionally normalised) violations, then by number violated.

    Parameters
    ----------
    normalize : bool
        Divide each constraint's violation by its largest violation seen in the
        first population passed to :meth:`update` (so that constraints in mm and
        in radians weigh alike).
    """

    name = "deb"

    def __init__(self, normalize: bool = True) -> None:
        self.normalize = normalize
        self.scale: NDArray[np.float64] | None = None

    def _fit(self, ev: Evaluation) -> None:
        if self.normalize and self.scale is None:
            v = np.where(np.isfinite(ev.violation), ev.violation, 0.0)
            s = v.max(axis=0) if ev.n else np.ones(ev.g.shape[1])
            self.scale = np.where(s > 0, s, 1.0)

    def violation(self, ev: Evaluation) -> NDArray[np.float64]:
        self._fit(ev)
        return ev.total_violation(self.scale if self.normalize else None)

    def better(self, child: Evaluation, parent: Evaluation) -> NDArray[np.bool_]:
        vc, vp = self.violation(child), self.violation(parent)
        fc, fp = child.feasible, parent.feasible
        out = fc & ~fp
        out |= fc & fp & (child.f <= parent.f)
        inf = ~fc & ~fp
        tie = vc == vp  # includes inf == inf
        out |= inf & ((vc < vp) | (tie & (child.n_violated <= parent.n_violated)))
        return out

    def keys(self, ev: Evaluation) -> tuple[NDArray, ...]:
        feas = ev.feasible
        v = self.violation(ev)
        return (~feas, np.where(feas, ev.f, v), ev.n_violated)

    def update(self, population: Evaluation, progress: float) -> None:
        self._fit(population)

    def settings(self) -> dict[str, Any]:
        return {"rule": self.name, "normalize": self.normalize}


class EpsilonRule(Rule):
    """The ε-constraint comparison (Takahama & Sakai 2006/2010).

    With φ the sum of normalised violations, ``(f1, φ1) <ε (f2, φ2)`` iff
    ``f1 <= f2`` when both φ <= ε (or φ1 = φ2), else ``φ1 < φ2``.  ε starts at
    the violation of the ``theta``-quantile individual of the first population
    and decays as ``ε0·(1 − t/Tc)^cp`` for budget fraction ``t < Tc``, 0 after.

    Parameters
    ----------
    theta : float
        Quantile (0..1) of the initial violations used for ε0.
    tc : float
        Share of the budget over which ε decays to zero.
    cp : float
        Decay exponent.
    """

    name = "epsilon"

    def __init__(self, theta: float = 0.2, tc: float = 0.5, cp: float = 5.0) -> None:
        if not 0.0 <= theta <= 1.0:
            raise ValueError(f"epsilon rule: theta must be in [0, 1], got {theta}")
        if not 0.0 < tc <= 1.0:
            raise ValueError(f"epsilon rule: tc must be in (0, 1], got {tc}")
        if cp <= 0:
            raise ValueError(f"epsilon rule: cp must be > 0, got {cp}")
        self.theta, self.tc, self.cp = theta, tc, cp
        self.scale: NDArray[np.float64] | None = None
        self.eps0: float | None = None
        self.eps = 0.0

    def violation(self, ev: Evaluation) -> NDArray[np.float64]:
        if self.scale is None:
            self._init(ev)
        return ev.total_violation(self.scale)

    def _init(self, ev: Evaluation) -> None:
        v = np.where(np.isfinite(ev.violation), ev.violation, 0.0)
        s = v.max(axis=0) if ev.n else np.ones(ev.g.shape[1])
        self.scale = np.where(s > 0, s, 1.0)
        phi = ev.total_violation(self.scale)
        phi = phi[np.isfinite(phi)]
        self.eps0 = float(np.quantile(phi, self.theta)) if phi.size else 0.0
        self.eps = self.eps0

    def update(self, population: Evaluation, progress: float) -> None:
        if self.scale is None:
            self._init(population)
        assert self.eps0 is not None
        self.eps = self.eps0 * (1.0 - progress / self.tc) ** self.cp if progress < self.tc else 0.0

    def better(self, child: Evaluation, parent: Evaluation) -> NDArray[np.bool_]:
        vc, vp = self.violation(child), self.violation(parent)
        by_f = ((vc <= self.eps) & (vp <= self.eps)) | (vc == vp)
        return np.where(by_f, child.f <= parent.f, vc < vp)

    def keys(self, ev: Evaluation) -> tuple[NDArray, ...]:
        v = self.violation(ev)
        within = v <= self.eps
        return (~within, np.where(within, ev.f, v), ev.f)

    def settings(self) -> dict[str, Any]:
        return {"rule": self.name, "theta": self.theta, "tc": self.tc, "cp": self.cp}


RULES: dict[str, type[Rule]] = {"seed002": Seed002Rule, "deb": DebRule, "epsilon": EpsilonRule}


def get_rule(name: str, **kwargs: Any) -> Rule:
    """A rule by name (``seed002``, ``deb``, ``epsilon``)."""
    if name not in RULES:
        raise ValueError(f"unknown comparison rule '{name}'; allowed: {', '.join(RULES)}")
    return RULES[name](**kwargs)
