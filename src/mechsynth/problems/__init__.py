"""Synthesis problems: design vector -> kinematics -> objective and constraints."""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .base import Constraint, DesignError, Problem

__all__ = ["PROBLEMS", "Constraint", "DesignError", "Problem", "get_problem"]

#: problem name -> "module:Class" (imported lazily)
PROBLEMS: dict[str, str] = {
    "knee": "mechsynth.problems.knee:KneeProblem",
    "biped": "mechsynth.problems.biped:BipedProblem",
    "path": "mechsynth.problems.path:PathProblem",
    "motion": "mechsynth.problems.motion:MotionProblem",
    "function": "mechsynth.problems.function:FunctionProblem",
    "curve": "mechsynth.problems.curve:CurveProblem",
}


#: names of :mod:`.base` re-exported here, imported on first use (numpy is not
#: needed to list the problems or build the command line)
_FROM_BASE = ("Constraint", "DesignError", "Problem")


def __getattr__(name: str) -> Any:
    if name in _FROM_BASE:
        from . import base

        value = getattr(base, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def get_problem(name: str, **settings: Any) -> Problem:
    """Instantiate a built-in problem by name with keyword settings.

    Raises
    ------
    KeyError
        For an unknown problem name (the message lists the known ones).
    ValueError
        For an unknown or missing setting name (the message lists the allowed
        ones), or invalid settings (raised by the problem).
    """
    if name not in PROBLEMS:
        raise KeyError(f"unknown problem '{name}'; known problems: {', '.join(sorted(PROBLEMS))}")
    from ..keywords import check_keywords

    mod, cls = PROBLEMS[name].split(":")
    klass = getattr(import_module(mod), cls)
    check_keywords(klass, settings, f"problem '{name}'")
    return klass(**settings)
