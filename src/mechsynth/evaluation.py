"""The one data type shared by problems and algorithms: an evaluated population.

A problem turns a population ``X`` (n, d) into an :class:`Evaluation`; an
algorithm only ever reads an :class:`Evaluation` (objective, constraint values,
and which constraint columns are *imaginary*).  Neither layer imports the other.

Constraint convention: ``g <= 0`` is satisfied.  NaN in ``g`` means "could not be
computed" (e.g. a loop that does not close) and counts as violated.  A
non-finite objective is treated as +inf, so a NaN never wins a comparison.

"Imaginary" constraints (seed 002, Definition 1) are those whose violation means
the design cannot be built or assembled at all: triangle inequalities and loop
radicands.  All others, when violated, make a design merely "infeasible"
(Definition 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from . import evaluation_kernel as _kernel

__all__ = ["Evaluation"]


@dataclass(frozen=True)
class Evaluation:
    """Objective and constraint values of a population.

    Parameters
    ----------
    f : ndarray, shape (n,)
        Objective values (minimised).  Non-finite values are replaced by +inf.
    g : ndarray, shape (n, m)
        Constraint values, ``g <= 0`` satisfied, NaN violated.
    imaginary : ndarray of bool, shape (m,)
        Column mask of the imaginary constraints (Definition 1 of seed 002).
    """

    f: NDArray[np.float64]
    g: NDArray[np.float64]
    imaginary: NDArray[np.bool_]
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        f = np.asarray(self.f, dtype=float).reshape(-1)
        f = np.where(np.isfinite(f), f, np.inf)
        g = np.asarray(self.g, dtype=float)
        if g.ndim == 1:
            g = g.reshape(f.shape[0], -1)
        imag = np.asarray(self.imaginary, dtype=bool).reshape(-1)
        if g.shape != (f.shape[0], imag.shape[0]):
            raise ValueError(
                f"constraint block shape {g.shape} does not match "
                f"{f.shape[0]} objectives and {imag.shape[0]} constraint kinds"
            )
        object.__setattr__(self, "f", f)
        object.__setattr__(self, "g", g)
        object.__setattr__(self, "imaginary", imag)

    @property
    def n(self) -> int:
        """Number of individuals."""
        return int(self.f.shape[0])

    @property
    def violation(self) -> NDArray[np.float64]:
        """Per-constraint violation ``max(g, 0)``, +inf where g is NaN; shape (n, m)."""
        v = self._cache.get("violation")
        if v is None:
            with np.errstate(invalid="ignore"):
                v = np.where(np.isnan(self.g), np.inf, np.maximum(self.g, 0.0))
            self._cache["violation"] = v
        return v

    @property
    def n_violated(self) -> NDArray[np.int64]:
        """Number of violated constraints per individual (seed 002, selection rule 4)."""
        v = self._cache.get("n_violated")
        if v is None:
            if self._compiled_flags():
                return self._cache["n_violated"]
            v = self._cache["n_violated"] = np.count_nonzero(self.violation > 0.0, axis=1)
        return v

    @property
    def is_imaginary(self) -> NDArray[np.bool_]:
        """True for individuals violating an imaginary constraint (Definition 1).

        An individual whose objective could not be computed (non-finite f) is
        imaginary too: it is not a real design, whatever its constraint values.
        """
        v = self._cache.get("is_imaginary")
        if v is None:
            if self._compiled_flags():
                return self._cache["is_imaginary"]
            v = ~np.isfinite(self.f)
            if self.imaginary.any():
                v = v | (self.violation[:, self.imaginary] > 0.0).any(axis=1)
            self._cache["is_imaginary"] = v
        return v

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """True where every constraint holds and the objective is finite."""
        v = self._cache.get("feasible")
        if v is None:
            if self._compiled_flags():
                return self._cache["feasible"]
            v = self._cache["feasible"] = (self.n_violated == 0) & np.isfinite(self.f)
        return v

    def _compiled_flags(self) -> bool:
        """Fill the cache's counts and flags in one compiled pass where the backend
        says so (:mod:`mechsynth.evaluation_kernel`; the same values); False: not."""
        if not self._compiled():
            return False
        nv, im, fe = _kernel.flags(self.f, self.g, self.imaginary)
        self._cache.update(n_violated=nv, is_imaginary=im, feasible=fe)
        return True

    def _compiled(self) -> bool:
        """Whether this Evaluation's verdicts come from the compiled pass: asked of the
        backend once (which counts the numpy work the answer stands for)."""
        v = self._cache.get("compiled")
        if v is None:
            v = self._cache["compiled"] = _kernel.usable(self.g)
        return v

    @property
    def is_infeasible(self) -> NDArray[np.bool_]:
        """Real but infeasible individuals (Definition 2): not imaginary, not feasible."""
        return ~self.feasible & ~self.is_imaginary

    def total_violation(self, scale: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Sum of violations per individual, optionally each column divided by ``scale``.

        Cached per ``scale`` object (the comparison rules fit their scale once and
        ask for it several times a generation); do not modify a scale in place.
        """
        key = ("total_violation", None if scale is None else id(scale))
        hit = self._cache.get(key)
        if hit is not None and hit[0] is scale:
            return hit[1]
        if self._compiled():
            out = _kernel.violation_sum(self.f, self.g, scale)
            self._cache[key] = (scale, out)
            return out
        v = self.violation
        if scale is not None:
            v = v / np.where(scale > 0, scale, 1.0)
        out = v.sum(axis=1) + np.where(np.isfinite(self.f), 0.0, np.inf)
        self._cache[key] = (scale, out)
        return out

    def take(self, idx: NDArray[np.int64] | NDArray[np.bool_]) -> Evaluation:
        """Rows ``idx`` as a new :class:`Evaluation`."""
        return Evaluation(self.f[idx], self.g[idx], self.imaginary)

    @staticmethod
    def where(mask: NDArray[np.bool_], a: Evaluation, b: Evaluation) -> Evaluation:
        """Row-wise choice: ``a`` where mask, else ``b``."""
        return Evaluation(
            np.where(mask, a.f, b.f), np.where(mask[:, None], a.g, b.g), a.imaginary
        )

    @staticmethod
    def concat(parts: list[Evaluation]) -> Evaluation:
        """Stack several evaluations of the same problem."""
        return Evaluation(
            np.concatenate([p.f for p in parts]),
            np.concatenate([p.g for p in parts]),
            parts[0].imaginary,
        )
