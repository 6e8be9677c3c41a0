"""Constraints declared once: name, kind, source, unit, description and the function.

A problem lists its constraints as :class:`Declared` entries; a
:class:`ConstraintSet` turns them into the problem's column table
(:class:`~mechsynth.problems.base.Constraint`, one per column of ``g``) and
evaluates them, so the name of a column and the value in it come from the same
declaration and can never be matched by position only.  ``g <= 0`` is met.

::

    ConstraintSet([
        Declared("grashof", "infeasible", "Grashof s + l <= p + q", "mm",
                 "2·(shortest + longest) − (sum of the four) <= 0", grashof_fn),
        Declared("assembly", "imaginary", "seed 000 eqs. 7–8", "mm",
                 "loop closes at target k", assembly_fn, labels=("1", "2", "3")),
    ])

A declaration with ``labels`` is a family of columns ``assembly[1]``,
``assembly[2]``, …; its function returns one column per label.  Each function
takes the problem's evaluation context (whatever the problem computes once per
population: the linkage's motion, the design columns, …) and returns an array
``(n,)`` or ``(n, k)``.

Kinds (seed 002, Definitions 1–2): an *imaginary* constraint, violated, means
the design cannot be built or assembled (a loop that does not close, a
triangle that does not exist); an *infeasible* one, violated, means it can be
built but misses a requirement.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .base import Constraint

__all__ = ["ConstraintSet", "Declared"]

Kind = Literal["imaginary", "infeasible"]


@dataclass(frozen=True)
class Declared:
    """One constraint, or one family of constraint columns, declared once.

    Attributes
    ----------
    name : str
        Identifier; with ``labels`` the columns are named ``name[label]``.
    kind : {"imaginary", "infeasible"}
    source : str
        Where it comes from: a paper and equation (``"seed 000 eq. 6"``), or
        ``"mechsynth"`` with what it guards against.
    unit : str
        Unit of the value ``g`` (``"mm"``, ``"rad"``, ``""``).
    description : str
        What ``g <= 0`` means, in words and a formula.
    compute : callable
        ``compute(ctx) -> (n,)`` or ``(n, len(labels))`` values.
    labels : tuple of str, optional
        Column labels of a family (e.g. the target numbers).
    """

    name: str
    kind: Kind
    source: str
    unit: str
    description: str
    compute: Callable[[Any], NDArray[np.float64]]
    labels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("imaginary", "infeasible"):
            raise ValueError(f"constraint {self.name!r}: kind must be 'imaginary' or "
                             f"'infeasible', got {self.kind!r}")
        if self.labels is not None and len(self.labels) == 0:
            raise ValueError(f"constraint {self.name!r}: an empty family")

    @property
    def width(self) -> int:
        """Number of columns."""
        return 1 if self.labels is None else len(self.labels)

    def columns(self) -> list[Constraint]:
        """The declared columns."""
        names = [self.name] if self.labels is None else [f"{self.name}[{lb}]"
                                                         for lb in self.labels]
        return [Constraint(nm, self.kind, self.source, self.description, self.unit)
                for nm in names]


class ConstraintSet:
    """The declared constraints of a problem, in column order.

    Parameters
    ----------
    declared : sequence of Declared
        Names must be unique.
    """

    def __init__(self, declared: Sequence[Declared]) -> None:
        self.declared = tuple(declared)
        seen: set[str] = set()
        cols: list[Constraint] = []
        for d in self.declared:
            for c in d.columns():
                if c.name in seen:
                    raise ValueError(f"constraint {c.name!r} is declared twice")
                seen.add(c.name)
                cols.append(c)
        self.columns: tuple[Constraint, ...] = tuple(cols)
        #: (declaration, first column, width) in column order
        self._plan: tuple[tuple[Declared, int, int], ...] = tuple(
            (d, j, d.width) for d, j in zip(
                self.declared, np.cumsum([0] + [d.width for d in self.declared]).tolist(),
                strict=False))

    def __len__(self) -> int:
        return len(self.columns)

    def evaluate(self, ctx: Any, n: int) -> NDArray[np.float64]:
        """The constraint block ``(n, m)`` of a population, column by declaration.

        Raises
        ------
        ValueError
            If a declaration's function returns the wrong number of columns (a
            programming error, named).
        """
        out = np.empty((n, len(self.columns)))
        for d, j, w in self._plan:
            v = d.compute(ctx)
            shape = getattr(v, "shape", None)
            if shape is None:
                v = np.asarray(v, dtype=float)
                shape = v.shape
            if w == 1 and shape == (n,):
                out[:, j] = v
            elif shape == (n, w):
                out[:, j:j + w] = v
            else:
                raise ValueError(f"constraint {d.name!r} computed shape {shape}, declared "
                                 f"({n}, {w})")
        return out
