"""Problem: a design vector mapped to kinematics, objective and constraint arrays.

A :class:`Problem` knows its named variables and bounds, evaluates a whole
population at once (``X`` shaped (n, d)) into an
:class:`~mechsynth.evaluation.Evaluation`, and describes a single design for
reports (metrics, per-constraint values, generated points).  It knows nothing
of the algorithm that calls it.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..evaluation import Evaluation
from .report import DesignReport

__all__ = ["MAX_MAGNITUDE", "Constraint", "DesignError", "Problem", "finite_setting"]

ConstraintKind = Literal["imaginary", "infeasible"]


class DesignError(ValueError):
    """A design (vector or named mapping) that does not fit the problem."""


#: the largest magnitude a length, coordinate or bound may have, in the problem's
#: own unit (1 km in millimetres): beyond it a value is a typo or a unit mix-up,
#: and its squares (every loop solve squares lengths) would overflow or lose the
#: problem's own digits.
MAX_MAGNITUDE = 1e6


def finite_setting(problem: str, name: str, value: Any, *, positive: bool = False,
                   max_magnitude: float | None = MAX_MAGNITUDE) -> float:
    """A numeric setting checked to be finite (positive) and of sane size.

    Raises
    ------
    ValueError
        Naming the problem, the setting, what was found and what is allowed.
    """
    allowed = "a positive number" if positive else "a finite number"
    if max_magnitude is not None:
        allowed += f" of magnitude <= {max_magnitude:g}"
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, int | float | np.integer | np.floating
    ):
        raise ValueError(f"{problem}: setting '{name}' must be {allowed}, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0.0) or (
        max_magnitude is not None and abs(v) > max_magnitude
    ):
        raise ValueError(f"{problem}: setting '{name}' must be {allowed}, got {value!r}")
    return v


@dataclass(frozen=True)
class Constraint:
    """One column of a problem's constraint block (``g <= 0`` satisfied).

    Attributes
    ----------
    name : str
        Unique identifier, e.g. ``"grashof_order_1"`` or ``"radicand_lower[3]"``.
    kind : {"imaginary", "infeasible"}
        Imaginary constraints (triangles, loop radicands) make a design
        non-buildable when violated (seed 002, Definition 1).
    equation : str
        Where it comes from (its source), e.g. ``"seed 000 eq. 6"``.
    description : str
        Human-readable meaning, with units.
    unit : str
        Unit of the column's value (``"mm"``, ``"rad"``; empty if unitless or
        unsaid).
    """

    name: str
    kind: ConstraintKind
    equation: str
    description: str
    unit: str = ""


class Problem(ABC):
    """Base class of every synthesis problem.

    Subclasses set :attr:`name`, :attr:`variables`, :attr:`lower`, :attr:`upper`,
    :attr:`constraints` and implement :meth:`_evaluate` and :meth:`report` (the
    typed report; older problems implement :meth:`describe` instead).
    """

    name: ClassVar[str] = "problem"
    #: unit of every length in designs, targets and reports ("mm" or "m").
    length_unit: str = "m"
    #: batch size used by :meth:`evaluate` (large batches slow down on allocation).
    chunk_size: int = 512

    variables: tuple[str, ...]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    constraints: tuple[Constraint, ...]

    # ------------------------------------------------------------------ shape
    @property
    def dim(self) -> int:
        """Number of design variables."""
        return len(self.variables)

    @property
    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The search box ``(lower, upper)``, two arrays of shape (d,)."""
        return np.asarray(self.lower, dtype=float), np.asarray(self.upper, dtype=float)

    @property
    def imaginary_mask(self) -> NDArray[np.bool_]:
        """Column mask of the imaginary constraints (cached per constraint tuple)."""
        cache = self.__dict__.get("_imaginary_cache")
        if cache is None or cache[0] is not self.constraints:
            mask = np.array([c.kind == "imaginary" for c in self.constraints], dtype=bool)
            cache = self.__dict__["_imaginary_cache"] = (self.constraints, mask)
        return cache[1]

    #: True when every variable named ``theta*`` whose bounds span exactly one turn
    #: enters the kinematics only through its direction, so that ``x`` and
    #: ``x + 2π`` are the same design (tested per problem).
    periodic_angles: ClassVar[bool] = False

    #: names of configuration variables: ranges that hold qualitatively different
    #: designs, over which an optimiser may stratify its restarts (see
    #: :mod:`mechsynth.algorithms.lshade`, "Stratified restarts").
    strata_variables: ClassVar[tuple[str, ...]] = ()

    @property
    def strata(self) -> tuple[int, ...] | None:
        """Indices of :attr:`strata_variables` present in this instance, or None."""
        idx = tuple(self.variables.index(v) for v in self.strata_variables
                    if v in self.variables)
        return idx or None

    @property
    def periodic(self) -> NDArray[np.bool_] | None:
        """Mask of the variables that are periodic over their bounds, or None.

        A periodic variable's two bounds are the same point (an angle in
        [0, 2π]); an optimiser may take differences the short way round and
        wrap a trial back into the box instead of repairing it towards a bound
        (see :mod:`mechsynth.algorithms.lshade`).  Derived from
        :attr:`periodic_angles`.
        """
        if not self.periodic_angles:
            return None
        span = np.asarray(self.upper) - np.asarray(self.lower)
        mask = np.array([v.startswith("theta") for v in self.variables]) & np.isclose(
            span, 2.0 * np.pi, rtol=0.0, atol=1e-12
        )
        return mask if mask.any() else None

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """Names of the constraint columns, in order."""
        return tuple(c.name for c in self.constraints)

    # ------------------------------------------------------------- evaluation
    def evaluate(self, X: ArrayLike) -> Evaluation:
        """Evaluate a population ``X`` of shape (n, d) (or one design of shape (d,)).

        Large populations are evaluated in chunks of :attr:`chunk_size`.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.dim:
            raise DesignError(
                f"{self.name}: a design has {self.dim} variables, got {X.shape[1]}"
            )
        if X.shape[0] <= self.chunk_size:
            f, g = self._evaluate(X)
            return Evaluation(f, g, self.imaginary_mask)
        parts = []
        for i in range(0, X.shape[0], self.chunk_size):
            f, g = self._evaluate(X[i : i + self.chunk_size])
            parts.append(Evaluation(f, g, self.imaginary_mask))
        return Evaluation.concat(parts)

    @abstractmethod
    def _evaluate(self, X: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Return ``(f, g)`` of shapes (n,) and (n, m) for a population."""

    def report(self, x: ArrayLike) -> DesignReport:
        """The typed report of one design (:class:`~mechsynth.problems.report.DesignReport`).

        Problems implement this (or, until they are rebuilt on it, the older
        :meth:`describe`, whose dict is parsed into the typed model here).
        """
        if type(self).describe is Problem.describe:
            raise NotImplementedError(f"{type(self).__name__} implements neither report() "
                                      "nor describe()")
        from ..run import jsonable

        return DesignReport.from_dict(jsonable(self.describe(x)))

    def describe(self, x: ArrayLike) -> dict[str, Any]:
        """Everything a report needs about one design, JSON-able: ``report(x).to_dict()``."""
        if type(self).report is Problem.report:
            raise NotImplementedError(f"{type(self).__name__} implements neither report() "
                                      "nor describe()")
        return self.report(x).to_dict()

    def settings(self) -> dict[str, Any]:
        """The JSON-able settings that define this problem instance."""
        return {}

    # -------------------------------------------------------- named variables
    def design_dict(self, x: ArrayLike) -> dict[str, float]:
        """A design vector as ``{variable name: value}``."""
        x = np.asarray(x, dtype=float).reshape(-1)
        return {k: float(v) for k, v in zip(self.variables, x, strict=True)}

    def design_vector(self, design: Mapping[str, Any], where: str = "design") -> np.ndarray:
        """A named design mapping as a vector, with clear errors.

        Raises
        ------
        DesignError
            On a missing, unknown or non-numeric (or non-finite) variable.
        """
        if not isinstance(design, Mapping):
            raise DesignError(
                f"{where}: expected an object of named variables "
                f"({', '.join(self.variables[:4])}, ...), got {type(design).__name__}"
            )
        unknown = [k for k in design if k not in self.variables]
        if unknown:
            raise DesignError(
                f"{where}: unknown variable(s) {', '.join(map(repr, unknown))} for problem "
                f"'{self.name}'; allowed: {', '.join(self.variables)}"
            )
        missing = [k for k in self.variables if k not in design]
        if missing:
            raise DesignError(
                f"{where}: missing variable(s) {', '.join(missing)} for problem '{self.name}'"
            )
        out = np.empty(self.dim)
        for i, k in enumerate(self.variables):
            v = design[k]
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise DesignError(f"{where}: variable '{k}' must be a number, got {v!r}")
            if not math.isfinite(float(v)):
                raise DesignError(f"{where}: variable '{k}' must be finite, got {v!r}")
            if abs(float(v)) > MAX_MAGNITUDE:
                raise DesignError(
                    f"{where}: variable '{k}' = {v!r} is out of range; allowed: magnitude "
                    f"<= {MAX_MAGNITUDE:g} ({self.length_unit} for lengths)"
                )
            out[i] = float(v)
        return out

    def constraint_report(self, x: ArrayLike) -> list[dict[str, Any]]:
        """Per-constraint value, kind and status for one design."""
        ev = self.evaluate(np.asarray(x, dtype=float)[None, :])
        rows = []
        for c, g in zip(self.constraints, ev.g[0], strict=True):
            rows.append(
                {
                    "name": c.name,
                    "kind": c.kind,
                    "equation": c.equation,
                    "description": c.description,
                    "unit": c.unit,
                    "value": None if not np.isfinite(g) else float(g),
                    "met": bool(np.isfinite(g) and g <= 0.0),
                }
            )
        return rows
