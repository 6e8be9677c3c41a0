"""Optimisers: they see only bounds and :class:`~mechsynth.evaluation.Evaluation` arrays.

Built-in algorithms are registered by name in :data:`ALGORITHMS` and imported
lazily by :func:`get_algorithm`.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .base import Algorithm, Callback, OptimizeResult, OptProblem, Termination, Tracker

__all__ = [
    "ALGORITHMS",
    "Algorithm",
    "Callback",
    "OptProblem",
    "OptimizeResult",
    "Termination",
    "Tracker",
    "UnknownAlgorithmError",
    "algorithm_class",
    "get_algorithm",
]

#: algorithm name -> "module:Class" (imported lazily)
ALGORITHMS: dict[str, str] = {
    "ga": "mechsynth.algorithms.ga:BinaryGA",
    "de": "mechsynth.algorithms.de:DE",
    "lshade": "mechsynth.algorithms.lshade:LShade",
}


class UnknownAlgorithmError(KeyError, ValueError):
    """An algorithm name that is not registered (both a KeyError and a ValueError)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


def algorithm_class(name: str) -> type[Algorithm]:
    """The class registered as ``name``.

    Raises
    ------
    UnknownAlgorithmError
        For an unknown name (the message lists the known ones).
    """
    if name not in ALGORITHMS:
        raise UnknownAlgorithmError(
            f"unknown algorithm {name!r}; known algorithms: {', '.join(sorted(ALGORITHMS))}"
        )
    mod, cls = ALGORITHMS[name].split(":")
    return getattr(import_module(mod), cls)


def get_algorithm(name: str, **settings: Any) -> Algorithm:
    """Instantiate a built-in algorithm by name with keyword settings.

    Raises
    ------
    UnknownAlgorithmError
        For an unknown name (a KeyError and a ValueError; the message lists the
        known names).
    ValueError
        For invalid settings (raised by the algorithm).
    """
    from ..keywords import check_keywords

    cls = algorithm_class(name)
    check_keywords(cls, settings, f"algorithm '{name}'")
    try:
        return cls(**settings)
    except TypeError as err:  # unknown or missing setting names
        raise ValueError(f"{name}: {err}") from err
