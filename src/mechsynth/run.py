"""One run: a problem, an algorithm and a seed give a JSON-able :class:`RunResult`.

This is the layer above problems and algorithms: it is the only place that
knows both, and it records everything needed to reproduce a run (mechsynth
version, problem and algorithm settings, seed).
"""

from __future__ import annotations

import json
import math
import os
import platform
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import mechsynth

from .algorithms.base import Algorithm, Callback, OptimizeResult
from .problems.base import Problem

__all__ = ["RunResult", "bounds_report", "evaluate_design", "jsonable", "run", "write_json"]

SCHEMA = "mechsynth.result/1"


def jsonable(obj: Any) -> Any:
    """Recursively convert numpy scalars/arrays and non-finite floats to JSON-safe values.

    Non-finite floats become ``None`` (JSON has no NaN/inf).
    """
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, complex | np.complexfloating):
        return [jsonable(obj.real), jsonable(obj.imag)]
    return obj


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write JSON atomically (temporary file + rename): a killed run leaves no half file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(jsonable(data), fh, indent=2, allow_nan=False)
            fh.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the usual mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@dataclass
class RunResult:
    """Everything one run produced, with what is needed to reproduce it."""

    problem: str
    algorithm: str
    seed: int | None
    spawn_key: list[int]
    problem_settings: dict[str, Any]
    algorithm_settings: dict[str, Any]
    design: dict[str, float]
    objective: float
    feasible: bool
    imaginary: bool
    n_violated: int
    metrics: dict[str, Any]
    constraints: list[dict[str, Any]]
    report: dict[str, Any]
    evaluations: int
    generations: int
    wall_time: float
    message: str
    history: list[dict[str, float]] = field(default_factory=list)
    #: generation records the run made; ``history`` keeps at most
    #: :data:`HISTORY_ROWS` of them (:func:`thin_history`).
    history_records: int | None = None
    algorithm_extra: dict[str, Any] = field(default_factory=dict)
    length_unit: str = "m"
    #: True when the user stopped the run (Ctrl-C): the design is the best found so far.
    interrupted: bool = False
    version: str = field(default_factory=lambda: mechsynth.__version__)
    schema: str = SCHEMA
    environment: dict[str, str] = field(
        default_factory=lambda: {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "platform": platform.platform(),
            # the backends agree to the bit (mechsynth.kinematics.jit): provenance only
            "kinematics": _kinematics_summary(),
        }
    )

    def to_dict(self) -> dict[str, Any]:
        """JSON-able dict (the ``result.json`` layout)."""
        return jsonable(asdict(self))


def _kinematics_summary() -> str:
    from .kinematics.jit import summary

    return summary()


#: most generation records a result keeps (a default run makes thousands: 3 MB of JSON).
HISTORY_ROWS = 200


def thin_history(rows: list[dict[str, Any]], limit: int = HISTORY_ROWS) -> list[dict[str, Any]]:
    """At most ``limit`` of ``rows``: the first, the last, every one where the best
    objective fell by more than 1 % (the convergence curve's corners, as many as fit) and
    evenly spaced ones in between, in their order."""
    n = len(rows)
    if n <= limit:
        return list(rows)
    keep = set(np.unique(np.linspace(0, n - 1, limit // 2).round().astype(int)).tolist())
    best = np.array([np.inf if r.get("best_f") is None else float(r["best_f"]) for r in rows])
    with np.errstate(invalid="ignore"):
        prev = np.r_[np.inf, best[:-1]]
        drop = np.flatnonzero(best < prev - 0.01 * np.abs(prev))
    room = limit - len(keep)
    corners = [int(i) for i in drop if int(i) not in keep]
    if len(corners) > room:
        corners = [corners[int(j)] for j in np.linspace(0, len(corners) - 1, room).round()]
    keep.update(corners)  # the ends are among the evenly spaced rows
    return [rows[i] for i in sorted(keep)]


def _describe(problem: Problem, x: np.ndarray) -> dict[str, Any]:
    rep = jsonable(problem.describe(x))
    rep.setdefault("constraints", jsonable(problem.constraint_report(x)))
    return rep


def run(
    problem: Problem,
    algorithm: Algorithm,
    seed: int | np.random.SeedSequence | None = None,
    callback: Callback | None = None,
) -> RunResult:
    """Run ``algorithm`` on ``problem`` from ``seed`` and describe the best design.

    An int seed is turned into ``numpy.random.SeedSequence(seed)``; a study passes
    spawned SeedSequences.  The same seed and settings give bit-identical results.
    The result records ``seed`` (the root entropy) and ``spawn_key``.
    """
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    res: OptimizeResult = algorithm.minimize(problem, seed=ss, callback=callback)
    return result_from(problem, algorithm, ss, res)


def result_from(
    problem: Problem, algorithm: Algorithm, ss: np.random.SeedSequence, res: OptimizeResult
) -> RunResult:
    """Build a :class:`RunResult` from an :class:`OptimizeResult`."""
    ev = res.evaluation
    rep = _describe(problem, res.x)
    entropy = ss.entropy
    return RunResult(
        problem=problem.name,
        algorithm=algorithm.name,
        seed=int(entropy) if isinstance(entropy, int) else None,
        spawn_key=[int(k) for k in ss.spawn_key],
        problem_settings=jsonable(problem.settings()),
        algorithm_settings=jsonable(algorithm.settings()),
        design=problem.design_dict(res.x),
        objective=float(res.f),
        feasible=bool(ev.feasible[0]),
        imaginary=bool(ev.is_imaginary[0]),
        n_violated=int(ev.n_violated[0]),
        metrics=rep.get("metrics", {}),
        constraints=rep.get("constraints", []),
        report=rep,
        evaluations=int(res.nfev),
        generations=int(res.nit),
        wall_time=float(res.wall_time),
        message=res.message,
        history=jsonable(thin_history(res.history)),
        history_records=len(res.history),
        algorithm_extra=jsonable(res.extra),
        length_unit=problem.length_unit,
    )


def bounds_report(problem: Problem, x: np.ndarray) -> list[str]:
    """The variables of ``x`` outside the problem's bounds, each as ``name = v > upper``."""
    out = []
    for name, v, lo, hi in zip(problem.variables, x, problem.lower, problem.upper, strict=True):
        if v < lo:
            out.append(f"{name} = {v:.6g} < {lo:.6g}")
        elif v > hi:
            out.append(f"{name} = {v:.6g} > {hi:.6g}")
    return out


def evaluate_design(problem: Problem, design: dict[str, Any]) -> dict[str, Any]:
    """Evaluate one named design: objective, feasibility, metrics, constraints, report.

    ``feasible`` means every constraint is met *and* the design lies within the
    problem's bounds (a bound is a limit of the design space, e.g. seed 000's
    link-length envelope); ``constraints_met`` and ``within_bounds`` say which.
    """
    x = problem.design_vector(design)
    ev = problem.evaluate(x[None, :])
    rep = _describe(problem, x)
    outside = bounds_report(problem, x)
    within = not outside
    constraints_met = bool(ev.feasible[0])
    if outside:
        rep.setdefault("notes", [])
        rep["notes"] = [*rep["notes"], "outside the bounds: " + ", ".join(outside)]
    return jsonable(
        {
            "problem": problem.name,
            "problem_settings": problem.settings(),
            "version": mechsynth.__version__,
            "design": problem.design_dict(x),
            "objective": float(ev.f[0]),
            "feasible": constraints_met and within,
            "constraints_met": constraints_met,
            "imaginary": bool(ev.is_imaginary[0]),
            "n_violated": int(ev.n_violated[0]),
            "within_bounds": within,
            "metrics": rep.get("metrics", {}),
            "constraints": rep.get("constraints", []),
            "report": rep,
            "length_unit": problem.length_unit,
        }
    )
