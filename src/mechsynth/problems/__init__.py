"""Synthesis problems: design vector -> kinematics -> objective and constraints."""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .base import Constraint, DesignError, Problem

__all__ = ["PROBLEMS", "Constraint", "DesignError", "Problem", "get_problem"]

#: problem name -> "module:Class" (imported lazily)
PROBLEMS: dict[str, str] = {
    "knee": "mechsynth.problems.knee:KneeProblem",
    "biped": "mechsynth.problems.biped:BipedProblem",
    "path": "mechsynth.problems.path:FourBarPathProblem",
}


def get_problem(name: str, **settings: Any) -> Problem:
    """Instantiate a built-in problem by name with keyword settings.

    Raises
    ------
    KeyError
        For an unknown problem name (the message lists the known ones).
    """
    if name not in PROBLEMS:
        raise KeyError(f"unknown problem '{name}'; known problems: {', '.join(sorted(PROBLEMS))}")
    mod, cls = PROBLEMS[name].split(":")
    return getattr(import_module(mod), cls)(**settings)
