"""The seed papers' own algorithm settings, for the problems they were published with.

The algorithms never learn which problem they solve, so settings that the
papers tie to a problem (seed 000's Table 2 bit counts) are attached here, in
the layer that knows both.  Everything else the papers specify is already the
algorithms' default (seed 000 Table 3 for ``ga``; seed 002 section 5.1 for ``de``).
"""

from __future__ import annotations

from typing import Any

__all__ = ["paper_settings", "problem_defaults"]


def paper_settings(problem: str, algorithm: str, dim: int | None = None) -> dict[str, Any]:
    """Default settings of ``algorithm`` for ``problem`` as the seed paper used them.

    Parameters
    ----------
    problem, algorithm : str
        Registry names.
    dim : int, optional
        The problem's number of variables; paper settings that depend on the
        design vector (bit counts) are only given when it matches.
    """
    if problem == "knee" and algorithm == "ga":
        from .problems.knee_data import TABLE2_BITS

        if dim is None or dim == len(TABLE2_BITS):
            return {"nbits": list(TABLE2_BITS)}
    return {}


def problem_defaults(problem: str, algorithm: str) -> dict[str, Any]:
    """Problem settings that ``mechsynth run PROBLEM`` uses with ``algorithm`` by default.

    The biped's crank angles are solved per point for mechsynth's own ``lshade``
    (``cranks="solved"``: 17 variables; see
    :mod:`mechsynth.problems.biped`), and left as design variables, the paper's
    37-variable problem, for the seed algorithms ``de`` and ``ga`` (their runs
    reproduce the paper's setting).  Explicit settings override these; a
    result records the settings it ran with.
    """
    if problem == "biped":
        return {"cranks": "solved" if algorithm == "lshade" else "variables"}
    return {}
