"""One task of a study = one whole run, as a picklable description and a worker function.

The worker builds the problem and the algorithm from their registry names and
settings, derives the run's seed from the root seed and the run's place in the
grid, runs, and returns a JSON-able dict.  It never sees the store: the driver
commits what comes back.
"""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass, field
from typing import Any

__all__ = ["RunTask", "execute_task", "registry_ref"]


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs to do one run (picklable, small).

    ``problem_ref`` / ``algorithm_ref`` are the registry entries
    (``"module:Class"``) as the driver saw them, so a worker process whose
    registry lacks a name (a plug-in registered at run time in the driver)
    registers it before building.
    """

    cell: int
    run: int
    problem: str
    problem_settings: dict[str, Any]
    algorithm: str
    algorithm_settings: dict[str, Any]
    root_seed: int
    problem_ref: str | None = None
    algorithm_ref: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> tuple[int, int]:
        return (self.cell, self.run)

    @property
    def spawn_key(self) -> tuple[int, int]:
        return (self.cell, self.run)


def registry_ref(kind: str, name: str) -> str | None:
    """The ``"module:Class"`` registry entry of a problem or algorithm name, if it is one."""
    reg = _registry(kind)
    ref = reg.get(name)
    return ref if isinstance(ref, str) else None


def _registry(kind: str) -> dict[str, Any]:
    if kind == "problem":
        from ..problems import PROBLEMS

        return PROBLEMS
    from ..algorithms import ALGORITHMS

    return ALGORITHMS


def _ensure(kind: str, name: str, ref: str | None) -> None:
    reg = _registry(kind)
    if ref is not None and name not in reg:
        reg[name] = ref


def execute_task(task: RunTask) -> dict[str, Any]:
    """Do one run and return a JSON-able dict.

    Returns
    -------
    dict
        ``result``: :meth:`mechsynth.run.RunResult.to_dict` of the run;
        ``population_stats``: :func:`mechsynth.algorithms.de.population_stats`
        of the final population (seed 002's Table 4 per-run figures, for any
        algorithm);
        ``worker``: host and process id; ``finished``: UNIX time.
    """
    import numpy as np

    from ..algorithms import get_algorithm
    from ..algorithms.de import population_stats
    from ..problems import get_problem
    from ..run import jsonable, result_from
    from .spec import run_seed

    _ensure("problem", task.problem, task.problem_ref)
    _ensure("algorithm", task.algorithm, task.algorithm_ref)
    problem = get_problem(task.problem, **task.problem_settings)
    algorithm = get_algorithm(task.algorithm, **task.algorithm_settings)
    ss = run_seed(task.root_seed, task.cell, task.run)
    with np.errstate(all="ignore"):
        res = algorithm.minimize(problem, seed=ss)
        rr = result_from(problem, algorithm, ss, res)
        pop = population_stats(res.population_evaluation)
    return {
        "result": rr.to_dict(),
        "population_stats": jsonable(pop),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "finished": time.time(),
    }
