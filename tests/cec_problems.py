"""Standard constrained test problems with known optima, for the optimiser tests.

Vectorised implementations of g01, g04, g06, g07, g08 and g09 of the CEC 2006
constrained suite (Liang et al., "Problem definitions and evaluation criteria
for the CEC 2006 special session on constrained real-parameter optimization")
and the continuous pressure-vessel design problem (Kannan & Kramer 1994, in
the continuous form of Coello 2000).  Each satisfies the
:class:`~mechsynth.algorithms.base.OptProblem` protocol (``lower``, ``upper``,
``evaluate(X) -> Evaluation``) and carries its best known solution
``x_star`` / ``f_star``.  None of these problems has imaginary constraints.

All are minimisation problems with ``g <= 0`` feasible (g08 is the negated
maximisation).  The pressure vessel's reference optimum is computed here in
closed form from its active set (L = 200 at the bound; the two thickness
constraints and the volume constraint active) rather than copied from a table.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mechsynth.evaluation import Evaluation

FG = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]

__all__ = ["PROBLEMS", "CECProblem", "CountingProblem", "get"]


class CECProblem:
    """A test problem: bounds, a vectorised ``(f, g)`` function and its known optimum."""

    def __init__(
        self,
        name: str,
        lower: ArrayLike,
        upper: ArrayLike,
        fg: FG,
        x_star: ArrayLike,
        f_star: float,
    ) -> None:
        self.name = name
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self._fg = fg
        self.x_star = np.asarray(x_star, dtype=float)
        self.f_star = float(f_star)
        self.m = int(fg(self.x_star[None, :])[1].shape[1])

    @property
    def dim(self) -> int:
        return int(self.lower.shape[0])

    def evaluate(self, X: ArrayLike) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        f, g = self._fg(X)
        return Evaluation(f, g, np.zeros(self.m, dtype=bool))

    def __repr__(self) -> str:
        return f"CECProblem({self.name!r}, dim={self.dim}, f*={self.f_star:.12g})"


class CountingProblem:
    """Wraps a problem and counts the individuals evaluated and the calls."""

    def __init__(self, problem: CECProblem) -> None:
        self.problem = problem
        self.lower = problem.lower
        self.upper = problem.upper
        self.rows = 0
        self.calls = 0

    def evaluate(self, X: ArrayLike) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        self.rows += X.shape[0]
        self.calls += 1
        return self.problem.evaluate(X)


# ---------------------------------------------------------------------- g01
def _g01(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x = X.T
    f = 5.0 * x[0:4].sum(0) - 5.0 * (x[0:4] ** 2).sum(0) - x[4:13].sum(0)
    g = np.stack(
        [
            2 * x[0] + 2 * x[1] + x[9] + x[10] - 10,
            2 * x[0] + 2 * x[2] + x[9] + x[11] - 10,
            2 * x[1] + 2 * x[2] + x[10] + x[11] - 10,
            -8 * x[0] + x[9],
            -8 * x[1] + x[10],
            -8 * x[2] + x[11],
            -2 * x[3] - x[4] + x[9],
            -2 * x[5] - x[6] + x[10],
            -2 * x[7] - x[8] + x[11],
        ],
        axis=1,
    )
    return f, g


# ---------------------------------------------------------------------- g04
def _g04(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x1, x2, x3, x4, x5 = X.T
    f = 5.3578547 * x3**2 + 0.8356891 * x1 * x5 + 37.293239 * x1 - 40792.141
    u = 85.334407 + 0.0056858 * x2 * x5 + 0.0006262 * x1 * x4 - 0.0022053 * x3 * x5
    v = 80.51249 + 0.0071317 * x2 * x5 + 0.0029955 * x1 * x2 + 0.0021813 * x3**2
    w = 9.300961 + 0.0047026 * x3 * x5 + 0.0012547 * x1 * x3 + 0.0019085 * x3 * x4
    g = np.stack([u - 92, -u, v - 110, 90 - v, w - 25, 20 - w], axis=1)
    return f, g


# ---------------------------------------------------------------------- g06
def _g06(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x1, x2 = X.T
    f = (x1 - 10) ** 3 + (x2 - 20) ** 3
    g = np.stack(
        [-((x1 - 5) ** 2) - (x2 - 5) ** 2 + 100, (x1 - 6) ** 2 + (x2 - 5) ** 2 - 82.81], axis=1
    )
    return f, g


# ---------------------------------------------------------------------- g07
def _g07(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x = X.T
    f = (
        x[0] ** 2
        + x[1] ** 2
        + x[0] * x[1]
        - 14 * x[0]
        - 16 * x[1]
        + (x[2] - 10) ** 2
        + 4 * (x[3] - 5) ** 2
        + (x[4] - 3) ** 2
        + 2 * (x[5] - 1) ** 2
        + 5 * x[6] ** 2
        + 7 * (x[7] - 11) ** 2
        + 2 * (x[8] - 10) ** 2
        + (x[9] - 7) ** 2
        + 45
    )
    g = np.stack(
        [
            -105 + 4 * x[0] + 5 * x[1] - 3 * x[6] + 9 * x[7],
            10 * x[0] - 8 * x[1] - 17 * x[6] + 2 * x[7],
            -8 * x[0] + 2 * x[1] + 5 * x[8] - 2 * x[9] - 12,
            3 * (x[0] - 2) ** 2 + 4 * (x[1] - 3) ** 2 + 2 * x[2] ** 2 - 7 * x[3] - 120,
            5 * x[0] ** 2 + 8 * x[1] + (x[2] - 6) ** 2 - 2 * x[3] - 40,
            x[0] ** 2 + 2 * (x[1] - 2) ** 2 - 2 * x[0] * x[1] + 14 * x[4] - 6 * x[5],
            0.5 * (x[0] - 8) ** 2 + 2 * (x[1] - 4) ** 2 + 3 * x[4] ** 2 - x[5] - 30,
            -3 * x[0] + 6 * x[1] + 12 * (x[8] - 8) ** 2 - 7 * x[9],
        ],
        axis=1,
    )
    return f, g


# ---------------------------------------------------------------------- g08
def _g08(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x1, x2 = X.T
    with np.errstate(divide="ignore", invalid="ignore"):
        f = -(np.sin(2 * np.pi * x1) ** 3) * np.sin(2 * np.pi * x2) / (x1**3 * (x1 + x2))
    g = np.stack([x1**2 - x2 + 1, 1 - x1 + (x2 - 4) ** 2], axis=1)
    return f, g


# ---------------------------------------------------------------------- g09
def _g09(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    x1, x2, x3, x4, x5, x6, x7 = X.T
    f = (
        (x1 - 10) ** 2
        + 5 * (x2 - 12) ** 2
        + x3**4
        + 3 * (x4 - 11) ** 2
        + 10 * x5**6
        + 7 * x6**2
        + x7**4
        - 4 * x6 * x7
        - 10 * x6
        - 8 * x7
    )
    g = np.stack(
        [
            -127 + 2 * x1**2 + 3 * x2**4 + x3 + 4 * x4**2 + 5 * x5,
            -282 + 7 * x1 + 3 * x2 + 10 * x3**2 + x4 - x5,
            -196 + 23 * x1 + x2**2 + 6 * x6**2 - 8 * x7,
            4 * x1**2 + x2**2 - 3 * x1 * x2 + 2 * x3**2 + 5 * x6 - 11 * x7,
        ],
        axis=1,
    )
    return f, g


# ----------------------------------------------------------- pressure vessel
def _vessel(X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    ts, th, r, length = X.T
    f = (
        0.6224 * ts * r * length
        + 1.7781 * th * r**2
        + 3.1661 * ts**2 * length
        + 19.84 * ts**2 * r
    )
    g = np.stack(
        [
            -ts + 0.0193 * r,
            -th + 0.00954 * r,
            -np.pi * r**2 * length - 4.0 / 3.0 * np.pi * r**3 + 1_296_000.0,
            length - 240.0,
        ],
        axis=1,
    )
    return f, g


def _vessel_optimum() -> NDArray[np.float64]:
    """Active-set solution: L = 200, ts = 0.0193 R, th = 0.00954 R, volume = 1,296,000."""
    length = 200.0
    # (4/3)π R³ + 200 π R² − 1,296,000 = 0: the one positive root (Newton from 40).
    r = 40.0
    for _ in range(50):
        h = 4.0 / 3.0 * math.pi * r**3 + math.pi * length * r**2 - 1_296_000.0
        r -= h / (4.0 * math.pi * r**2 + 2.0 * math.pi * length * r)
    return np.array([0.0193 * r, 0.00954 * r, r, length])


_VX = _vessel_optimum()

PROBLEMS: dict[str, CECProblem] = {
    "g01": CECProblem(
        "g01",
        np.zeros(13),
        np.r_[np.ones(9), 100.0, 100.0, 100.0, 1.0],
        _g01,
        np.r_[np.ones(9), 3.0, 3.0, 3.0, 1.0],
        -15.0,
    ),
    "g04": CECProblem(
        "g04",
        [78.0, 33.0, 27.0, 27.0, 27.0],
        [102.0, 45.0, 45.0, 45.0, 45.0],
        _g04,
        [78.0, 33.0, 29.9952560256815985, 45.0, 36.7758129057882073],
        -30665.53867178332,
    ),
    "g06": CECProblem(
        "g06",
        [13.0, 0.0],
        [100.0, 100.0],
        _g06,
        [14.09500000000000064, 0.8429607892154795668],
        -6961.81387558015,
    ),
    "g07": CECProblem(
        "g07",
        np.full(10, -10.0),
        np.full(10, 10.0),
        _g07,
        [
            2.17199634142692,
            2.3636830416034,
            8.77392573913157,
            5.09598443745173,
            0.990654756560493,
            1.43057392853463,
            1.32164415364306,
            9.82872576524495,
            8.2800915887356,
            8.3759266477347,
        ],
        24.30620906818,
    ),
    "g08": CECProblem(
        "g08",
        [0.0, 0.0],
        [10.0, 10.0],
        _g08,
        [1.22797135260752599, 4.24537336612274885],
        -0.0958250414180359,
    ),
    "g09": CECProblem(
        "g09",
        np.full(7, -10.0),
        np.full(7, 10.0),
        _g09,
        [
            2.33049935147405174,
            1.95137236847114592,
            -0.477541399510615805,
            4.36572624923625874,
            -0.624486959100388983,
            1.03813099410962173,
            1.5942266780671519,
        ],
        680.630057374402,
    ),
    "pressure_vessel": CECProblem(
        "pressure_vessel",
        [0.0, 0.0, 10.0, 10.0],
        [99.0, 99.0, 200.0, 200.0],
        _vessel,
        _VX,
        float(_vessel(_VX[None, :])[0][0]),
    ),
}


def get(name: str) -> CECProblem:
    """A test problem by name."""
    return PROBLEMS[name]
