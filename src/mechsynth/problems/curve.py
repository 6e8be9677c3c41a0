"""Whole-curve matching: a linkage whose tracked point draws a given shape.

A designer often has a curve (a drawing, a digitised trajectory) whose shape
matters and whose timing, position, orientation or size do not.  The curve is
given as ordered points (closed or open; an open one is matched by an arc of
the tracked point's curve, so a partial arc of a closed curve is matched too);
it is resampled at ``samples`` points evenly spaced along its length, and the
tracked point passes them with free timing (the input angles are searched,
monotone within one turn), matched up to position, orientation and scale
(``match = "shape"``, default), up to position and orientation
(``"shape+scale"``: the size is the drawing's), or exactly (``"points"``):
the objective is the path problem's shape objective
(:mod:`~mechsynth.problems.path`, "Shape matching": the Fourier-descriptor
distance of the two point sets with the best similarity fitted in closed form).

Reported beside it: the shape error (the objective over the targets' second
moment, dimensionless: 0 a perfect match, 1 no better than a point), the RMS
distance of the resampled curve to the matched linkage in length units, the
transform (scale, rotation, translation), and the linkage moved, turned and
scaled onto the drawing with its dimensions in the user's units.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.linkage import Linkage
from .path import PathProblem
from .task import as_points

__all__ = ["CurveProblem", "resample_curve"]


def resample_curve(points: ArrayLike, n: int, closed: bool) -> NDArray[np.complex128]:
    """``n`` points evenly spaced by arc length along a polyline (complex).

    A closed curve runs back to its first point and is sampled at ``n`` points
    from the first (the last not repeated); an open one from its first to its
    last point, both included.

    Raises
    ------
    ValueError
        For fewer than 2 distinct points or a curve of zero length.
    """
    z = as_points(points)
    if z.size < 2:
        raise ValueError("curve: need at least 2 points")
    if closed and abs(z[-1] - z[0]) > 0:
        z = np.concatenate([z, z[:1]])
    seg = np.abs(np.diff(z))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(s[-1])
    if not total > 0.0:
        raise ValueError("curve: the points all coincide (the curve has no length)")
    u = np.arange(n) * (total / n) if closed else np.linspace(0.0, total, n)
    keep = np.concatenate([[True], seg > 0.0])  # interpolate over distinct points only
    return np.interp(u, s[keep], z.real[keep]) + 1j * np.interp(u, s[keep], z.imag[keep])


class CurveProblem(PathProblem):
    """Whole-curve matching with a one-input linkage (module docstring).

    Parameters
    ----------
    targets : array_like
        The curve, ``(J, 2)`` ordered points ``[x, y]`` (or J complex numbers),
        J >= 2, in ``length_unit``.
    samples : int
        Points the curve is resampled at by arc length (3 … 200); the tracked
        point passes them.
    match : {"shape", "shape+scale", "points"}
        What the curve is matched up to.
    closed : bool or None
        None (default): closed when the last point repeats the first.
    **settings
        Every other :class:`~mechsynth.problems.path.PathProblem` setting
        (``linkage``, ``tracked``, ``circuit``, ``direction``, ``constraints``,
        ``transmission``, ``bounds``, ``length_unit``, ...); the timing is free.
    """

    name: ClassVar[str] = "curve"
    #: fewest curve points accepted (it is resampled).
    min_targets: ClassVar[int] = 2

    def __init__(
        self,
        targets: ArrayLike,
        *,
        samples: int = 24,
        match: str = "shape",
        closed: bool | None = None,
        linkage: str | Path | Mapping[str, Any] | Linkage = "fourbar",
        crank_variables: str = "increments",
        close_tol: float = 1e-9,
        **settings: Any,
    ) -> None:
        if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or not (
                3 <= samples <= 200):
            raise ValueError(f"curve: samples must be an integer in [3, 200], got {samples!r}")
        if "timing" in settings and settings["timing"] is not None:
            raise ValueError("curve: the timing of a resampled curve is free (no 'timing')")
        settings.pop("timing", None)
        rows = as_points(targets)
        if rows.size < self.min_targets:
            raise ValueError(f"curve: need at least {self.min_targets} points, got {rows.size}")
        size = float(np.ptp(rows.real) + np.ptp(rows.imag))
        if not (np.isfinite(size) and size > 0.0):
            raise ValueError("curve: the points all coincide")
        repeated = bool(abs(rows[-1] - rows[0]) <= close_tol * size)
        if closed is None:
            closed = repeated
        if not isinstance(closed, bool | np.bool_):
            raise ValueError(f"curve: closed must be true, false or None (auto), got {closed!r}")
        self.curve = rows
        self.samples = int(samples)
        pts = resample_curve(rows[:-1] if (closed and repeated) else rows, self.samples,
                             bool(closed))
        super().__init__(np.c_[pts.real, pts.imag], linkage=linkage, closed=bool(closed),
                         match=match, crank_variables=crank_variables, close_tol=close_tol,
                         **settings)
        self._curve_closed = bool(closed)

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem (the curve as given)."""
        out = super().settings()
        out.pop("timing", None)
        out["targets"] = [[float(z.real), float(z.imag)] for z in self.curve]
        out["samples"] = self.samples
        out["match"] = self.match
        return out
