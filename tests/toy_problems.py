"""Small vectorised test problems implementing the ``OptProblem`` protocol.

Each class has ``lower``, ``upper`` (arrays of shape (d,)), ``evaluate(X) ->
Evaluation`` for a population ``X`` (n, d), and the known optimum as ``x_opt``
and ``f_opt``.  Constraints follow the package convention ``g <= 0``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mechsynth.evaluation import Evaluation

__all__ = ["G06", "G08", "DiskQuadratic", "ImaginaryDisk", "Sphere"]


class Sphere:
    """Unconstrained shifted sphere ``f = sum((x - c)^2)`` on ``[-5, 5]^d``.

    Optimum ``x = c`` (default ``c_j = 1``), ``f = 0``.
    """

    def __init__(self, dim: int = 5, center: float = 1.0, bound: float = 5.0) -> None:
        self.dim = dim
        self.lower = np.full(dim, -bound)
        self.upper = np.full(dim, bound)
        self.x_opt = np.full(dim, center)
        self.f_opt = 0.0
        self.calls = 0

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        X = np.atleast_2d(X)
        self.calls += 1
        f = ((X - self.x_opt) ** 2).sum(axis=1)
        return Evaluation(f, np.empty((X.shape[0], 0)), np.zeros(0, dtype=bool))


class DiskQuadratic:
    """``min |x - c|^2`` subject to ``|x|^2 <= 1`` (one infeasible-kind constraint).

    With ``|c| > 1`` the optimum is on the circle, ``x* = c/|c|``,
    ``f* = (|c| - 1)^2``.  Bounds ``[-3, 3]^d``.
    """

    def __init__(self, center: tuple[float, ...] = (2.0, 2.0)) -> None:
        c = np.asarray(center, dtype=float)
        self.c = c
        self.lower = np.full(c.size, -3.0)
        self.upper = np.full(c.size, 3.0)
        r = float(np.linalg.norm(c))
        self.x_opt = c / r
        self.f_opt = (r - 1.0) ** 2

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        X = np.atleast_2d(X)
        f = ((X - self.c) ** 2).sum(axis=1)
        g = (X**2).sum(axis=1, keepdims=True) - 1.0
        return Evaluation(f, g, np.array([False]))


class ImaginaryDisk:
    """A problem with an "imaginary" region, like a linkage that cannot assemble.

    ``min (x1 - 2)^2 + (x2 - 1.5)^2`` on ``[-3, 3]^2`` where the design only
    "exists" inside the disk ``|x| <= 2``: the objective carries a
    ``0·sqrt(4 - |x|^2)`` term, NaN outside the disk (a negative radicand,
    imaginary constraint ``|x|^2 - 4 <= 0``), and one ordinary constraint
    ``x2 <= 1``.  About 65 % of the box is imaginary.  Both constraints are
    active at the optimum ``x* = (sqrt(3), 1)``, ``f* = (2 - sqrt(3))^2 + 0.25``.
    """

    def __init__(self) -> None:
        self.lower = np.full(2, -3.0)
        self.upper = np.full(2, 3.0)
        self.x_opt = np.array([np.sqrt(3.0), 1.0])
        self.f_opt = float((2.0 - np.sqrt(3.0)) ** 2 + 0.25)

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        X = np.atleast_2d(X)
        radicand = 4.0 - (X**2).sum(axis=1)
        with np.errstate(invalid="ignore"):
            f = (X[:, 0] - 2.0) ** 2 + (X[:, 1] - 1.5) ** 2 + 0.0 * np.sqrt(radicand)
        g = np.stack([-radicand, X[:, 1] - 1.0], axis=1)
        return Evaluation(f, g, np.array([True, False]))


class G06:
    """CEC 2006 problem g06 (Floudas & Pardalos): two nonlinear constraints.

    ``min (x1 - 10)^3 + (x2 - 20)^3`` s.t. ``-(x1-5)^2 - (x2-5)^2 + 100 <= 0``,
    ``(x1-6)^2 + (x2-5)^2 - 82.81 <= 0``, ``13 <= x1 <= 100``, ``0 <= x2 <= 100``.
    Optimum ``x* = (14.095, 0.8429607892154796)``, ``f* = -6961.81387558015``
    (a tiny feasible crescent; both constraints active).
    """

    def __init__(self) -> None:
        self.lower = np.array([13.0, 0.0])
        self.upper = np.array([100.0, 100.0])
        self.x_opt = np.array([14.095, 0.8429607892154796])
        self.f_opt = -6961.81387558015

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        X = np.atleast_2d(X)
        x1, x2 = X[:, 0], X[:, 1]
        f = (x1 - 10.0) ** 3 + (x2 - 20.0) ** 3
        g1 = -((x1 - 5.0) ** 2) - (x2 - 5.0) ** 2 + 100.0
        g2 = (x1 - 6.0) ** 2 + (x2 - 5.0) ** 2 - 82.81
        return Evaluation(f, np.stack([g1, g2], axis=1), np.array([False, False]))


class G08:
    """CEC 2006 problem g08: a multimodal objective in a small feasible region.

    ``min -sin^3(2πx1) sin(2πx2) / (x1^3 (x1 + x2))`` s.t. ``x1^2 - x2 + 1 <= 0``,
    ``1 - x1 + (x2 - 4)^2 <= 0``, ``0 <= x <= 10``.  Optimum
    ``x* = (1.2279713, 4.2453733)``, ``f* = -0.0958250414180359``.
    """

    def __init__(self) -> None:
        self.lower = np.zeros(2)
        self.upper = np.full(2, 10.0)
        self.x_opt = np.array([1.2279713, 4.2453733])
        self.f_opt = -0.0958250414180359

    def evaluate(self, X: NDArray[np.float64]) -> Evaluation:
        X = np.atleast_2d(X)
        x1, x2 = X[:, 0], X[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = -(np.sin(2 * np.pi * x1) ** 3) * np.sin(2 * np.pi * x2) / (x1**3 * (x1 + x2))
        g1 = x1**2 - x2 + 1.0
        g2 = 1.0 - x1 + (x2 - 4.0) ** 2
        return Evaluation(f, np.stack([g1, g2], axis=1), np.array([False, False]))
