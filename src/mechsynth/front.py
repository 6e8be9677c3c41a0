"""The knee's trade-off between ICR error and size envelope: ``mechsynth front knee``.

Under seed 000's Table 2 bounds (every link ``r_i <= 60`` mm, crank pivot
``x0, y0`` within ±50 mm) every optimum of the knee sits on the bounds
(``r1 = 60``, ``x0 = 50``, ``y0 = −50``, the transmission angle of eq. 6 at
45°): the size envelope, not the optimiser, decides the error of the ICR
polode (eqs. 15–19).  A prosthesis designer must see what each millimetre of
envelope buys.  :func:`trace_front` optimises the knee at a series of link
length bounds ``L`` (the pivot box scaled with it, ``pivot_box = L·ratio``) and
records, for each ``L``, the best design found, as a ``result.json``-layout
file that ``mechsynth evaluate knee --design FILE --length-max L --pivot-box B``
re-evaluates.

Nesting and warm start
----------------------
In :class:`~mechsynth.problems.knee.KneeProblem` the settings ``length_max``
and ``pivot_box`` enter only the variable bounds; no constraint or objective
term depends on them (the Grashof, triangle, transmission, assembly, flexion,
inactive-joint and stroke constraints are functions of the design vector
alone).  With the pivot box growing with ``L`` (``ratio > 0``), the design box
of ``L`` lies inside the box of every ``L' > L`` and a design has the same
objective and constraint values in both problems; so a feasible design for
``L`` is feasible for ``L'`` and the best objective can only improve with ``L``.
``tests/test_front.py`` checks this on random populations.

Each ``L`` is optimised independently, and a stochastic optimiser can do worse
at a larger ``L``.  With ``warm_start=True`` (default) the bounds are processed
in increasing order and the previous ``L``'s best design is carried over: it is
re-evaluated under the new problem and kept in place of the new run's best if
it is strictly better (feasible beats infeasible; two feasible designs compare
by objective, i.e. by RMS; two infeasible ones by the number of violated
constraints, then by the summed violation; a design whose ICR error cannot be
computed comes last).  The point then says so (source
``carried from L=…``).  This makes the front monotone: the best RMS never gets
worse as ``L`` grows, and a bound with a feasible design is followed only by
bounds with feasible designs.  If the algorithm's ``minimize`` accepts a
keyword ``x0`` (initial individuals, shape (k, d)), the carried design is also
put into the new run's initial population (``LShade.minimize`` does), so it
both seeds the new search and competes with its result.

Pivot box
---------
``pivot_box = round(L·ratio, 2)`` mm: rounding to 0.01 mm keeps the nesting
(rounding is monotone), makes the printed value the exact setting (so the
``evaluate`` command printed in ``front.md`` reproduces the file to the bit),
and makes ``L = 60`` with the default ratio 50/60 exactly Table 2's problem.

Files (in ``out_dir/front/``)
-----------------------------
``L{L}.json``
    :meth:`~mechsynth.run.RunResult.to_dict` of the best run at ``L`` (with the
    carried design in place of the run's best when it won), plus a ``front``
    block: ``L``, ``pivot_box``, ``source``, per-seed summaries, wall time and
    the ``key`` that ``resume`` compares.  Written atomically as soon as that
    ``L`` finishes.
``front.json``
    :meth:`FrontResult.to_dict`: the settings and one row per bound (with its
    file's name); ``mechsynth report OUT/front`` reads it.
``front.csv``, ``front.md``, ``front.png``
    The summary table, a Markdown report and the plot (RMS and maximum
    distance versus ``L``; Table 2's ``L = 60`` marked; bounds without a
    feasible design are drawn as crosses on the top edge, never as data).

Resume
------
``resume=True`` skips an ``L`` whose file exists with the same key: the same
problem settings (``L`` and pivot box included), algorithm and algorithm
settings, seeds, warm-start switch and — with warm start — the same design
carried in from the previous ``L``.  Anything else is re-run and overwritten.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from .errors import UserError

if TYPE_CHECKING:
    from .run import RunResult

# numpy and .run are imported where used: the CLI imports this module to register
# ``mechsynth front``, and ``mechsynth --help`` should not pay for them.

__all__ = [
    "DEFAULT_BOUNDS",
    "DEFAULT_MAX_EVALUATIONS",
    "DEFAULT_PIVOT_RATIO",
    "FRONT_PROBLEMS",
    "FrontPoint",
    "FrontResult",
    "front_bounds",
    "front_command",
    "trace_front",
]

#: problems a front can be traced for (settings that scale with L).
FRONT_PROBLEMS = ("knee",)
#: 40, 50, …, 150 mm.
DEFAULT_BOUNDS: tuple[float, ...] = tuple(float(v) for v in range(40, 151, 10))
#: Table 2: pivot box 50 mm for links up to 60 mm.
DEFAULT_PIVOT_RATIO = 50.0 / 60.0
#: evaluations per (L, seed) when neither a budget nor a time limit is given: the
#: default lshade budget for the knee's 19 variables (50,000 per variable).
DEFAULT_MAX_EVALUATIONS = 950_000
#: Table 2's link length bound (mm), marked on the plot.
TABLE2_LENGTH = 60.0
SCHEMA = "mechsynth.front/1"

#: progress callback: one event dict (``event`` = "start", "run", "gen", "done").
FrontProgress = Callable[[dict[str, Any]], None]


# ------------------------------------------------------------------- helpers
def _fmt_l(v: float) -> str:
    """A bound as written in file names and commands: ``80`` or ``66.5``."""
    return str(int(v)) if float(v).is_integer() else format(v, ".10g")


def _pivot(L: float, ratio: float) -> float:
    return round(L * ratio, 2)


def front_bounds(
    minimum: float | None = None,
    maximum: float | None = None,
    step: float | None = None,
    bounds: str | Sequence[float] | None = None,
) -> tuple[float, ...]:
    """The link length bounds of a front, sorted ascending.

    Either ``bounds`` (a list, or a comma-separated string such as
    ``"40,60,80"``) or a range ``minimum, minimum + step, …, <= maximum``
    (defaults 40, 150, 10 mm), not both.

    Raises
    ------
    UserError
        On a non-positive, non-finite or repeated bound, an empty or reversed
        range, or both forms at once.
    """
    if bounds is not None:
        if any(v is not None for v in (minimum, maximum, step)):
            raise UserError("give either --bounds or --min/--max/--step, not both")
        if isinstance(bounds, str):
            parts = [p.strip() for p in bounds.split(",")]
            if not parts or any(not p for p in parts):
                raise UserError(f"--bounds: expected comma-separated lengths (mm) such as "
                                f"40,60,80; got {bounds!r}")
            try:
                vals = [float(p) for p in parts]
            except ValueError:
                raise UserError(f"--bounds: expected comma-separated lengths (mm) such as "
                                f"40,60,80; got {bounds!r}") from None
        else:
            try:
                vals = [float(v) for v in bounds]
            except (TypeError, ValueError):
                raise UserError(f"bounds: expected a list of lengths (mm), got {bounds!r}") \
                    from None
        if not vals:
            raise UserError("bounds: at least one link length bound is needed")
        bad = [v for v in vals if not (math.isfinite(v) and v > 0)]
        if bad:
            raise UserError(f"bounds: every link length bound must be a positive number (mm), "
                            f"got {', '.join(format(v, 'g') for v in bad)}")
        if len(set(vals)) != len(vals):
            raise UserError(f"bounds: repeated value(s) in {', '.join(_fmt_l(v) for v in vals)}")
        return tuple(sorted(vals))
    lo = 40.0 if minimum is None else float(minimum)
    hi = 150.0 if maximum is None else float(maximum)
    st = 10.0 if step is None else float(step)
    if not (math.isfinite(lo) and lo > 0):
        raise UserError(f"--min must be a positive length (mm), got {lo:g}")
    if not (math.isfinite(hi) and hi >= lo):
        raise UserError(f"--max must be >= --min ({lo:g} mm), got {hi:g}")
    if not (math.isfinite(st) and st > 0):
        raise UserError(f"--step must be a positive length (mm), got {st:g}")
    n = math.floor((hi - lo) / st + 1e-9) + 1
    if n > 1000:
        raise UserError(f"--min/--max/--step give {n} bounds; at most 1000")
    return tuple(round(lo + i * st, 9) for i in range(n))


def _rank(feasible: bool, objective: float, n_violated: int, violation: float) -> tuple:
    """Comparison key (smaller is better).

    Feasible designs first, by objective; then infeasible designs with a finite
    objective, by the number of violated constraints, then by the summed
    violation; last, designs whose objective cannot be computed.
    """
    if feasible:
        return (0, objective, 0.0)
    return (1 if math.isfinite(objective) else 2, float(n_violated), violation)


def _rank_of(data: Mapping[str, Any]) -> tuple:
    """:func:`_rank` of a result dict (``objective`` None means +inf)."""
    f = data.get("objective")
    viol = sum(
        math.inf if c.get("value") is None else max(float(c["value"]), 0.0)
        for c in data.get("constraints", []) or []
        if not c.get("met")
    ) + (math.inf if f is None else 0.0)
    return _rank(bool(data.get("feasible")), math.inf if f is None else float(f),
                 int(data.get("n_violated") or 0), viol)


def _metric(data: Mapping[str, Any], name: str) -> float:
    v = (data.get("metrics") or {}).get(name)
    return math.inf if v is None else float(v)


def _canon(obj: Any) -> str:
    from .run import jsonable

    return json.dumps(jsonable(obj), sort_keys=True, allow_nan=False)


def _atomic_bytes(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give it a normal file's mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


# -------------------------------------------------------------------- results
@dataclass
class FrontPoint:
    """The best design found at one link length bound.

    Attributes
    ----------
    length_max, pivot_box : float
        The bounds (mm).
    file : Path
        Its ``L{L}.json``.
    feasible : bool
        Whether the kept design meets every constraint.
    rms, max_distance, objective : float
        RMS and largest ICR-to-target distance (mm), Σd² (mm²); +inf when not
        finite.
    seeds_feasible, seeds_run : int
        Seeds whose run at this ``L`` ended feasible, and seeds run.
    source : str
        ``"seed N"`` (the run of that seed) or ``"carried from L=…"``.
    wall_time : float
        Seconds spent at this ``L`` (all seeds; as recorded when resumed).
    resumed : bool
        Read from an existing file instead of run.
    data : dict
        The file's content.
    """

    length_max: float
    pivot_box: float
    file: Path
    feasible: bool
    rms: float
    max_distance: float
    objective: float
    seeds_feasible: int
    seeds_run: int
    source: str
    wall_time: float
    resumed: bool
    data: dict[str, Any] = field(repr=False, default_factory=dict)

    @property
    def carried(self) -> bool:
        """True when the design is the previous bound's (warm start)."""
        return self.source.startswith("carried")

    @property
    def rank(self) -> tuple:
        """Comparison key of the kept design (smaller is better)."""
        return _rank_of(self.data)

    def evaluate_command(self) -> str:
        """The ``mechsynth evaluate`` command that re-evaluates this point's file."""
        return (f"mechsynth evaluate knee --design {self.file} --length-max "
                f"{_fmt_l(self.length_max)} --pivot-box {self.pivot_box:.2f}")

    def row(self) -> dict[str, Any]:
        """A flat JSON-able summary (the columns of ``front.csv``)."""
        def num(v: float) -> float | None:
            return v if math.isfinite(v) else None

        return {
            "length_max_mm": self.length_max,
            "pivot_box_mm": self.pivot_box,
            "best_rms_mm": num(self.rms),
            "max_distance_mm": num(self.max_distance),
            "objective_mm2": num(self.objective),
            "feasible": self.feasible,
            "seeds_feasible": self.seeds_feasible,
            "seeds_run": self.seeds_run,
            "source": self.source,
            "wall_time_s": self.wall_time,
            "resumed": self.resumed,
            "file": self.file.name,
        }


@dataclass
class FrontResult:
    """A traced front: one :class:`FrontPoint` per bound, ascending in ``L``."""

    problem: str
    algorithm: str
    points: list[FrontPoint]
    out_dir: Path
    pivot_ratio: float
    warm_start: bool
    seeds: list[int]
    algorithm_settings: dict[str, Any]
    problem_settings: dict[str, Any]
    wall_time: float
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def front_dir(self) -> Path:
        return self.out_dir / "front"

    def monotone(self) -> bool:
        """True when no larger bound reports a worse design than a smaller one (by rank)."""
        ranks = [p.rank for p in self.points]
        return all(b <= a for a, b in itertools.pairwise(ranks))

    def rows(self) -> list[dict[str, Any]]:
        return [p.row() for p in self.points]

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (no per-point reports)."""
        from .run import jsonable

        return jsonable({
            "schema": SCHEMA,
            "problem": self.problem,
            "algorithm": self.algorithm,
            "pivot_ratio": self.pivot_ratio,
            "warm_start": self.warm_start,
            "seeds": self.seeds,
            "algorithm_settings": self.algorithm_settings,
            "problem_settings": self.problem_settings,
            "wall_time": self.wall_time,
            "monotone": self.monotone(),
            "points": self.rows(),
        })


# ------------------------------------------------------------------- tracing
def _point_from(data: dict[str, Any], file: Path, resumed: bool) -> FrontPoint:
    fr = data["front"]
    return FrontPoint(
        length_max=float(fr["length_max"]),
        pivot_box=float(fr["pivot_box"]),
        file=file,
        feasible=bool(data.get("feasible")),
        rms=_metric(data, "rms"),
        max_distance=_metric(data, "max_distance"),
        objective=math.inf if data.get("objective") is None else float(data["objective"]),
        seeds_feasible=int(fr["seeds_feasible"]),
        seeds_run=int(fr["seeds_run"]),
        source=str(fr["source"]),
        wall_time=float(fr["wall_time"]),
        resumed=resumed,
        data=data,
    )


def _load(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("front"), dict):
        return None
    return data


def trace_front(
    bounds: Sequence[float] = DEFAULT_BOUNDS,
    seeds: int | Sequence[int] = 1,
    algorithm: str | Any = "lshade",
    algorithm_settings: Mapping[str, Any] | None = None,
    pivot_ratio: float = DEFAULT_PIVOT_RATIO,
    out_dir: str | os.PathLike[str] = "out",
    problem_settings: Mapping[str, Any] | None = None,
    progress: FrontProgress | None = None,
    *,
    problem: str = "knee",
    resume: bool = False,
    warm_start: bool = True,
    plot: bool = True,
) -> FrontResult:
    """Optimise the knee at each link length bound and write the front.

    Parameters
    ----------
    bounds : sequence of float
        Link length bounds ``L`` (mm; ``length_max`` of every r1 … r10).
        Processed in increasing order.
    seeds : int or sequence of int
        Seeds run at every ``L`` (an int ``N`` means seeds 1 … N); the best
        design over the seeds is kept (feasible by objective first).
    algorithm : str or Algorithm
        Registered algorithm name (default ``"lshade"``), or an instance.
    algorithm_settings : mapping, optional
        Keyword settings of the algorithm (for a name).  For ``"lshade"`` with
        neither ``max_evaluations`` nor ``max_time`` given,
        ``max_evaluations = DEFAULT_MAX_EVALUATIONS`` per (L, seed).
    pivot_ratio : float
        ``pivot_box = round(L·pivot_ratio, 2)`` mm (Table 2: 50/60).
    out_dir : path
        Files go to ``out_dir/front/`` (see the module docstring).
    problem_settings : mapping, optional
        Further :class:`~mechsynth.problems.knee.KneeProblem` settings (not
        ``length_max``/``pivot_box``, which the front sets).
    progress : callable, optional
        Called with event dicts: ``{"event": "start", "total", "bounds"}``,
        ``{"event": "run", "index", "length_max", "seed", "seeds"}``,
        ``{"event": "gen", **algorithm progress}`` (each generation; a true
        return value is ignored), ``{"event": "done", "index", "point",
        "best_rms"}`` (``best_rms``: best feasible RMS so far, mm, or None).
    problem : str
        Only ``"knee"``.
    resume : bool
        Skip the bounds already written with the same key.
    warm_start : bool
        Carry the previous bound's best over (see the module docstring).
    plot : bool
        Write ``front.png``.

    Returns
    -------
    FrontResult

    Raises
    ------
    UserError
        On bad input (unknown problem or algorithm, bad bounds, seeds, ratio or
        settings).
    """
    import numpy as np

    from .algorithms import ALGORITHMS, get_algorithm
    from .problems import get_problem
    from .run import jsonable

    if problem not in FRONT_PROBLEMS:
        raise UserError(f"a front can be traced for problem(s) {', '.join(FRONT_PROBLEMS)} "
                        f"only, not {problem!r}")
    Ls = front_bounds(bounds=bounds)
    if isinstance(pivot_ratio, bool) or not isinstance(pivot_ratio, int | float) or not (
        math.isfinite(pivot_ratio) and pivot_ratio > 0
    ):
        raise UserError(f"pivot ratio must be a positive number, got {pivot_ratio!r}")
    if isinstance(seeds, int | np.integer) and not isinstance(seeds, bool):
        if seeds < 1:
            raise UserError(f"seeds: need at least one seed, got {seeds}")
        seed_list = list(range(1, int(seeds) + 1))
    else:
        try:
            seed_list = [int(s) for s in seeds]  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise UserError(f"seeds: expected a count or a list of integers, got {seeds!r}") \
                from None
        if not seed_list or len(set(seed_list)) != len(seed_list) or min(seed_list) < 0:
            raise UserError(f"seeds: expected distinct non-negative integers, got {seeds!r}")
    psettings = dict(problem_settings or {})
    clash = [k for k in ("length_max", "pivot_box") if k in psettings]
    if clash:
        raise UserError(f"problem setting(s) {', '.join(clash)} are set by the front "
                        "(use the bounds and the pivot ratio)")
    for L in Ls:
        if _pivot(L, pivot_ratio) <= 0:
            raise UserError(f"pivot box round(L·ratio, 2) is 0 mm at L = {_fmt_l(L)}; "
                            "raise --pivot-ratio")

    if isinstance(algorithm, str):
        if algorithm not in ALGORITHMS:
            raise UserError(f"unknown algorithm '{algorithm}'; known algorithms: "
                            f"{', '.join(ALGORITHMS)}")
        asettings = dict(algorithm_settings or {})
        if algorithm == "lshade" and asettings.get("max_evaluations") is None \
                and asettings.get("max_time") is None:
            asettings["max_evaluations"] = DEFAULT_MAX_EVALUATIONS
        try:
            alg = get_algorithm(algorithm, **asettings)
        except (TypeError, ValueError) as e:
            raise UserError(f"algorithm '{algorithm}': {e}") from None
    else:
        if algorithm_settings:
            raise UserError("algorithm_settings apply to an algorithm given by name")
        alg = algorithm

    problems = []
    for L in Ls:
        try:
            problems.append(get_problem(problem, **psettings, length_max=L,
                                        pivot_box=_pivot(L, pivot_ratio)))
        except (TypeError, ValueError) as e:
            raise UserError(f"problem '{problem}': {e}") from None
    base_settings = {k: v for k, v in problems[0].settings().items()
                     if k not in ("length_max", "pivot_box")}

    front_dir = Path(out_dir) / "front"
    emit = progress or (lambda _e: None)
    emit({"event": "start", "total": len(Ls), "bounds": list(Ls)})
    points: list[FrontPoint] = []
    t_all = time.perf_counter()
    try:
        for index, (L, prob) in enumerate(zip(Ls, problems, strict=True)):
            pb = _pivot(L, pivot_ratio)
            prev = points[-1] if (warm_start and points) else None
            key = {
                "schema": SCHEMA,
                "problem": prob.name,
                "problem_settings": prob.settings(),
                "algorithm": alg.name,
                "algorithm_settings": alg.settings(),
                "seeds": seed_list,
                "warm_start": warm_start,
                "carried_in": None if prev is None else prev.data.get("design"),
            }
            path = front_dir / f"L{_fmt_l(L)}.json"
            if resume and path.exists():
                old = _load(path)
                if old is not None and _canon(old["front"].get("key")) == _canon(key):
                    pt = _point_from(old, path, resumed=True)
                    points.append(pt)
                    emit({"event": "done", "index": index, "point": pt,
                          "best_rms": _best_rms(points)})
                    continue
            pt = _trace_one(prob, alg, L, pb, index, seed_list, prev, key, path, emit)
            points.append(pt)
            emit({"event": "done", "index": index, "point": pt, "best_rms": _best_rms(points)})
    finally:
        result = FrontResult(
            problem=problem,
            algorithm=alg.name,
            points=points,
            out_dir=Path(out_dir),
            pivot_ratio=float(pivot_ratio),
            warm_start=warm_start,
            seeds=seed_list,
            algorithm_settings=jsonable(alg.settings()),
            problem_settings=jsonable(base_settings),
            wall_time=time.perf_counter() - t_all,
        )
        if points:
            write_summaries(result, plot=plot)
    return result


def _best_rms(points: Sequence[FrontPoint]) -> float | None:
    vals = [p.rms for p in points if p.feasible and math.isfinite(p.rms)]
    return min(vals) if vals else None


def _accepts_x0(alg: Any) -> bool:
    """Whether ``alg.minimize`` takes ``x0`` (initial individuals, shape (k, d))."""
    import inspect

    try:
        return "x0" in inspect.signature(alg.minimize).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins
        return False


def _trace_one(
    prob: Any,
    alg: Any,
    L: float,
    pb: float,
    index: int,
    seeds: list[int],
    prev: FrontPoint | None,
    key: dict[str, Any],
    path: Path,
    emit: FrontProgress,
) -> FrontPoint:
    """Run every seed at one bound, keep the best, compare with the carried design."""
    import numpy as np

    from .run import jsonable, result_from, write_json

    t0 = time.perf_counter()

    def cb(info: dict[str, Any]) -> None:
        emit({"event": "gen", **info})

    x_prev = None if prev is None else prob.design_vector(prev.data["design"])
    seeded = x_prev is not None and _accepts_x0(alg)
    best: tuple[tuple, Any, np.random.SeedSequence] | None = None
    per_seed = []
    for seed in seeds:
        emit({"event": "run", "index": index, "length_max": L, "seed": seed, "seeds": seeds})
        ss = np.random.SeedSequence(seed)
        try:
            if seeded:
                res = alg.minimize(prob, seed=ss, callback=cb, x0=x_prev[None, :])
            else:
                res = alg.minimize(prob, seed=ss, callback=cb)
        except ValueError as e:  # settings an algorithm checks only at run time (budget)
            raise UserError(f"algorithm '{alg.name}': {e}") from None
        ev = res.evaluation
        r = _rank(bool(ev.feasible[0]), float(ev.f[0]), int(ev.n_violated[0]),
                  float(ev.total_violation()[0]))
        f = float(ev.f[0])
        per_seed.append({
            "seed": seed,
            "objective": f,
            "rms": math.sqrt(f / len(prob.targets)) if math.isfinite(f) else None,
            "feasible": bool(ev.feasible[0]),
            "n_violated": int(ev.n_violated[0]),
            "evaluations": int(res.nfev),
            "wall_time": float(res.wall_time),
            "message": res.message,
        })
        if best is None or r < best[0]:
            best = (r, res, ss)
    assert best is not None
    r_run, res, ss = best
    source = f"seed {ss.entropy}"
    carried = None
    if prev is not None and x_prev is not None:
        inside = bool(np.all((x_prev >= prob.lower) & (x_prev <= prob.upper)))
        ev_prev = prob.evaluate(x_prev[None, :])
        r_prev = _rank(bool(ev_prev.feasible[0]), float(ev_prev.f[0]),
                       int(ev_prev.n_violated[0]), float(ev_prev.total_violation()[0]))
        won = inside and r_prev < r_run
        carried = {
            "from_length_max": prev.length_max,
            "within_bounds": inside,
            "objective": float(ev_prev.f[0]),
            "feasible": bool(ev_prev.feasible[0]),
            "kept": won,
            "seeded_population": seeded,
        }
        if won:
            source = f"carried from L={_fmt_l(prev.length_max)}"
            res = replace(
                res,
                x=x_prev.copy(),
                f=float(ev_prev.f[0]),
                feasible=bool(ev_prev.feasible[0]),
                evaluation=ev_prev,
                message=(f"{res.message}; the design carried from L={_fmt_l(prev.length_max)} "
                         f"is better than this bound's best run (seed {ss.entropy}) and is kept"),
            )
    rr: RunResult = result_from(prob, alg, ss, res)
    data = rr.to_dict()
    wall = time.perf_counter() - t0
    data["front"] = jsonable({
        "schema": SCHEMA,
        "length_max": L,
        "pivot_box": pb,
        "source": source,
        "seeds_feasible": sum(1 for s in per_seed if s["feasible"]),
        "seeds_run": len(per_seed),
        "per_seed": per_seed,
        "carried": carried,
        "wall_time": wall,
        "evaluate_command": None,
        "key": key,
    })
    pt = _point_from(data, path, resumed=False)
    data["front"]["evaluate_command"] = pt.evaluate_command()
    write_json(path, data)
    return pt


# ------------------------------------------------------------------- outputs
_COLUMNS = ("L [mm]", "pivot box [mm]", "best RMS [mm]", "max distance [mm]", "feasible",
            "seeds feasible / run", "source", "wall time [s]")


def _cells(p: FrontPoint) -> list[str]:
    def mm(v: float) -> str:
        return f"{v:.3f}" if math.isfinite(v) else "—"

    return [
        _fmt_l(p.length_max),
        f"{p.pivot_box:.2f}",
        mm(p.rms),
        mm(p.max_distance),
        "yes" if p.feasible else "NO",
        f"{p.seeds_feasible}/{p.seeds_run}",
        p.source + (" (resumed)" if p.resumed else ""),
        f"{p.wall_time:.1f}",
    ]


def front_table(result: FrontResult) -> Any:
    """A rich table of the front."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=f"{result.problem} front: ICR error versus size envelope "
                    f"(pivot box = L × {result.pivot_ratio:.4g})",
              title_justify="left", header_style="bold")
    for i, c in enumerate(_COLUMNS):
        t.add_column(escape(c), justify="left" if i == 6 else "right", no_wrap=i != 6)
    for p in result.points:
        cells = _cells(p)
        if not p.feasible:
            cells[4] = "[red]NO[/red]"
        t.add_row(*(escape(c) if i != 4 else c for i, c in enumerate(cells)))
    return t


def _markdown(result: FrontResult) -> str:
    out = io.StringIO()
    w = out.write
    a = result.algorithm_settings
    budget = a.get("max_evaluations")
    limit = a.get("max_time")
    w(f"# {result.problem} front: ICR error versus size envelope\n\n")
    w(f"Link length bound L (every r1 … r10 in [0, L] mm), crank pivot within ±pivot box "
      f"(pivot box = round(L × {result.pivot_ratio:.6g}, 2) mm). Algorithm {result.algorithm}"
      + (f", {budget} evaluations" if budget else "")
      + (f", {limit:g} s" if limit else "")
      + f" per run; seeds {', '.join(map(str, result.seeds))} at every L; "
      + ("warm start on (each L also considers the previous L's best design)."
         if result.warm_start else "warm start off (each L independent).")
      + f" Table 2 of seed 000 is L = {_fmt_l(TABLE2_LENGTH)} mm, pivot box 50 mm.\n\n")
    w("| " + " | ".join(_COLUMNS) + " |\n")
    w("|" + "|".join("---:" if i != 6 else "---" for i in range(len(_COLUMNS))) + "|\n")
    for p in result.points:
        w("| " + " | ".join(_cells(p)) + " |\n")
    w("\n")
    infeasible = [p for p in result.points if not p.feasible]
    if infeasible:
        w("No feasible design was found at L = "
          + ", ".join(_fmt_l(p.length_max) for p in infeasible)
          + " mm; those rows report the least-violating design, not a feasible one.\n\n")
    w("No larger L reports a worse design (feasible first, then by RMS): "
      f"{'yes' if result.monotone() else 'NO'}"
      + ("" if result.warm_start else " (warm start off: each L is an independent run)")
      + ".\n\n")
    w(f"Wall time {result.wall_time:.1f} s (this invocation).\n\n")
    w("Re-evaluate a point:\n\n")
    for p in result.points:
        w(f"    {p.evaluate_command()}\n")
    nondefault = _non_default_settings(result.problem_settings)
    if nondefault:
        w(f"\n(Add the non-default problem settings {nondefault} when re-evaluating; "
          "the `evaluate` command sets only --length-max and --pivot-box.)\n")
    return out.getvalue()


def _non_default_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    from .problems import get_problem
    from .run import jsonable

    try:
        ref = get_problem("knee").settings()
    except Exception:  # pragma: no cover - problem layer unavailable
        return {}
    return {k: v for k, v in settings.items()
            if k not in ("length_max", "pivot_box") and jsonable(ref.get(k)) != jsonable(v)}


def _csv(result: FrontResult) -> str:
    out = io.StringIO()
    rows = result.rows()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in r.items()})
    return out.getvalue()


def plot_front(result: FrontResult, path: str | os.PathLike[str]) -> None:
    """RMS (and maximum distance) versus L; infeasible bounds as crosses on the top edge."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.transforms import blended_transform_factory

    pts = result.points
    feas = [p for p in pts if p.feasible and math.isfinite(p.rms)]
    fig, ax = plt.subplots(figsize=(7.5, 4.6), dpi=120)
    try:
        if feas:
            ax.plot([p.length_max for p in feas], [p.rms for p in feas], "-o", color="tab:blue",
                    label="best RMS (feasible)")
            ax.plot([p.length_max for p in feas], [p.max_distance for p in feas], ":s",
                    color="tab:cyan", ms=4, label="max distance (feasible)")
            car = [p for p in feas if p.carried]
            if car:
                ax.plot([p.length_max for p in car], [p.rms for p in car], "o", ms=11,
                        mfc="none", mec="tab:orange", label="carried from previous L")
        bad = [p for p in pts if not (p.feasible and math.isfinite(p.rms))]
        if bad:
            tr = blended_transform_factory(ax.transData, ax.transAxes)
            ax.plot([p.length_max for p in bad], [0.96] * len(bad), "x", color="tab:red",
                    ms=9, mew=2, transform=tr, label="no feasible design found")
        ax.axvline(TABLE2_LENGTH, color="0.5", ls="--", lw=1,
                   label=f"Table 2 bound (L = {_fmt_l(TABLE2_LENGTH)} mm, pivot box 50 mm)")
        at60 = [p for p in feas if p.length_max == TABLE2_LENGTH]
        if at60:
            p = at60[0]
            ax.annotate(f"measured here: {p.rms:.1f} mm RMS", (p.length_max, p.rms),
                        textcoords="offset points", xytext=(10, 12), fontsize=8,
                        arrowprops={"arrowstyle": "-", "color": "0.4", "lw": 0.8})
        ax.set_xlabel("link length bound L [mm] (pivot box = "
                      f"{result.pivot_ratio:.4g} L)")
        ax.set_ylabel("ICR error [mm]")
        if feas:
            ax.set_ylim(bottom=0)
        else:
            ax.set_yticks([])
            ax.text(0.5, 0.5, "no feasible design at any bound", transform=ax.transAxes,
                    ha="center", va="center", color="tab:red")
        ax.set_title(f"{result.problem}: ICR error versus size envelope "
                     f"({result.algorithm}, {len(result.seeds)} seed(s) per L)", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        fig.tight_layout()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        _atomic_bytes(path, buf.getvalue())
    finally:
        plt.close(fig)


def write_summaries(result: FrontResult, plot: bool = True) -> dict[str, Path]:
    """Write ``front.json``, ``front.csv``, ``front.md`` and (``plot``) ``front.png`` atomically."""
    d = result.front_dir
    files = {"json": d / "front.json", "csv": d / "front.csv", "md": d / "front.md"}
    _atomic_bytes(files["json"], json.dumps(result.to_dict(), indent=1).encode())
    _atomic_bytes(files["csv"], _csv(result).encode())
    _atomic_bytes(files["md"], _markdown(result).encode())
    if plot:
        files["png"] = d / "front.png"
        plot_front(result, files["png"])
    result.files = files
    return files


# ----------------------------------------------------------------------- CLI
class _Display:
    """Rich progress: bounds done / total, best RMS so far, and the current run."""

    def __init__(self, quiet: bool, budget: int | None) -> None:
        self.quiet = quiet
        self.budget = budget
        self.progress: Any = None
        self.outer: Any = None
        self.inner: Any = None

    def __call__(self, e: dict[str, Any]) -> None:
        if self.quiet:
            return
        kind = e["event"]
        if kind == "start":
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            self.progress = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("{task.fields[info]}"),
                console=Console(stderr=True, highlight=False),
                transient=True,
            )
            self.progress.start()
            self.outer = self.progress.add_task("bounds", total=e["total"],
                                                info="best RMS so far —")
            self.inner = self.progress.add_task("run", total=self.budget, info="")
        elif self.progress is None:
            return
        elif kind == "run":
            self.progress.reset(self.inner, total=self.budget,
                                description=f"L={_fmt_l(e['length_max'])} seed {e['seed']}",
                                info="")
        elif kind == "gen":
            best = e.get("best_f")
            info = "" if best is None or best != best else f"best Σd² {best:.5g} mm²"
            self.progress.update(self.inner, completed=e.get("nfev", 0), info=info)
        elif kind == "done":
            b = e.get("best_rms")
            self.progress.update(self.outer, completed=e["index"] + 1,
                                 info="best RMS so far " + ("—" if b is None else f"{b:.3f} mm"))

    def close(self) -> None:
        if self.progress is not None:
            self.progress.stop()


class _LevelsType(click.ParamType):
    """``--levels``: ``auto`` or an integer >= 0."""

    name = "auto|N"

    def convert(self, value: Any, param: Any, ctx: Any) -> int | str:
        if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
            return value
        text = str(value).strip().lower()
        if text == "auto":
            return "auto"
        if text.isdigit():
            return int(text)
        self.fail(f"{value!r} is not 'auto' or an integer >= 0", param, ctx)


@click.command("front", context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("problem_name", metavar="PROBLEM")
@click.option("--min", "minimum", type=float, help="Smallest link length bound L [mm] (40).")
@click.option("--max", "maximum", type=float, help="Largest L [mm] (150).")
@click.option("--step", type=float, help="Step of L [mm] (10).")
@click.option("--bounds", type=str, help="Explicit bounds, e.g. 40,60,80 (instead of a range).")
@click.option("--seeds", type=click.IntRange(min=1), default=1, show_default=True,
              help="Seeds 1..N at every L (best kept).")
@click.option("--max-evals", type=click.IntRange(min=1),
              help=f"Evaluations per run (default {DEFAULT_MAX_EVALUATIONS} unless --max-time).")
@click.option("--max-time", type=click.FloatRange(min=0, min_open=True),
              help="Seconds per run (alone: time-driven, not reproducible).")
@click.option("--pivot-ratio", type=click.FloatRange(min=0, min_open=True),
              default=DEFAULT_PIVOT_RATIO, show_default="50/60",
              help="Pivot box = L × ratio (Table 2: 50/60).")
@click.option("--out", type=click.Path(file_okay=False), default="out", show_default=True,
              help="Output folder (files in OUT/front/).")
@click.option("--resume", is_flag=True, help="Skip the bounds already written with these settings.")
@click.option("--no-warm-start", is_flag=True,
              help="Optimise every L independently (the front may then not be monotone).")
@click.option("--quiet", "-q", is_flag=True, help="No progress display or table.")
@click.option("--objectives", type=str,
              help="Instead of the size front: the Pareto set in these terms, e.g. "
                   "polode,stability,clearance (terms: polode, stability, zone, flexion, "
                   "clearance, toe_clearance, height, gait).")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True,
              help="With --objectives: the seed of the whole search.")
@click.option("--pop-size", type=click.IntRange(min=8),
              help="With --objectives: the multi-objective population.")
@click.option("--no-anchors", is_flag=True,
              help="With --objectives: no single-objective anchor runs first.")
@click.option("--formulation", type=click.Choice(["default", "paper", "fourbar"]),
              help="With --objectives: the knee formulation (fourbar: the plain four-bar "
                   "knee).")
@click.option("--levels", type=_LevelsType(), default="auto", show_default=True,
              help="With --objectives: epsilon-constraint levels between the polode end and "
                   "the first bounded term's anchor (one lshade run of the polode each, "
                   "--level-evals on top of --max-evals), to fill the front's middle; auto: "
                   "4 on the six-bar where the polode, a term a suite constraint bounds and "
                   "the anchors are there, else none.")
@click.option("--level-evals", type=click.IntRange(min=1000), default=40_000,
              show_default=True, help="With --levels: the evaluations of each level.")
@click.option("--stroke-ends", type=click.Choice(["variables", "solved"]),
              help="With --objectives: the six-bar knee's eqs. 9-14 as constraints on its "
                   "19 variables, or solved per design (17 variables)  [default: solved for "
                   "the six-bar: on the equalities alone the set collapses to copies of one "
                   "design]")
@click.option("--file", "problem_file", type=click.Path(dir_okay=False),
              help="With --objectives: knee settings (suite, suite_constraints, bounds) from "
                   "this problem file.")
def front_command(problem_name: str, minimum: float | None, maximum: float | None,
                  step: float | None, bounds: str | None, seeds: int, max_evals: int | None,
                  max_time: float | None, pivot_ratio: float, out: str, resume: bool,
                  no_warm_start: bool, quiet: bool, objectives: str | None, seed: int,
                  pop_size: int | None, no_anchors: bool, formulation: str | None,
                  levels: int | str, level_evals: int, stroke_ends: str | None,
                  problem_file: str | None) -> None:
    """Trade-off between ICR error and size envelope: optimise PROBLEM (knee) at each L.

    \b
    Writes OUT/front/L{L}.json (re-evaluate with `mechsynth evaluate knee
    --design OUT/front/L80.json --length-max 80 --pivot-box 66.67`),
    front.json, front.csv, front.md and front.png (`mechsynth report OUT/front`:
    one HTML page of them).

    \b
    With --objectives A,B[,C...]: the designs no other beats in every term
    (OUT/pareto/P001.json ..., pareto.json/.csv/.md/.png).
    """
    ctx = click.get_current_context()
    if objectives is not None:
        size_only = [f"--{n.replace('_', '-')}" for n in
                     ("minimum", "maximum", "step", "bounds", "seeds", "max_time", "pivot_ratio",
                      "resume", "no_warm_start")
                     if ctx.get_parameter_source(n) == click.core.ParameterSource.COMMANDLINE]
        if size_only:
            names = ", ".join(o.replace("--minimum", "--min").replace("--maximum", "--max")
                              for o in size_only)
            raise UserError(f"{names}: option(s) of the size front, not of --objectives")
        _pareto_command(problem_name, objectives, seed, max_evals, pop_size, no_anchors,
                        formulation, problem_file, out, quiet, stroke_ends, levels,
                        level_evals)
        return
    mo_only = [f"--{n.replace('_', '-')}" for n in ("seed", "pop_size", "no_anchors",
                                                    "formulation", "stroke_ends",
                                                    "levels", "level_evals",
                                                    "problem_file")
               if ctx.get_parameter_source(n) == click.core.ParameterSource.COMMANDLINE]
    if mo_only:
        raise UserError(f"{', '.join(mo_only).replace('--problem-file', '--file')}: "
                        "option(s) of --objectives (the size front takes --seeds)")
    if problem_name not in FRONT_PROBLEMS:
        raise UserError(f"mechsynth front supports problem(s) {', '.join(FRONT_PROBLEMS)} "
                        f"only, not '{problem_name}'")
    Ls = front_bounds(minimum, maximum, step, bounds)
    settings: dict[str, Any] = {}
    if max_evals is not None:
        settings["max_evaluations"] = max_evals
    if max_time is not None:
        settings["max_time"] = max_time
    budget = max_evals if max_evals is not None else (
        None if max_time is not None else DEFAULT_MAX_EVALUATIONS)
    display = _Display(quiet, budget)
    try:
        result = trace_front(
            bounds=Ls,
            seeds=seeds,
            algorithm="lshade",
            algorithm_settings=settings,
            pivot_ratio=pivot_ratio,
            out_dir=out,
            progress=display,
            problem=problem_name,
            resume=resume,
            warm_start=not no_warm_start,
        )
    finally:
        display.close()
    if quiet:
        return
    from .report.tables import make_console

    console = make_console()
    console.print(front_table(result))
    if not result.monotone():
        console.print("[yellow]note: a larger L reports a worse design than a smaller one "
                      "(warm start off).[/yellow]")
    n_res = sum(p.resumed for p in result.points)
    console.print(f"{len(result.points)} bound(s)"
                  + (f", {n_res} resumed" if n_res else "")
                  + f", {result.wall_time:.1f} s; wrote {result.front_dir}/L*.json, "
                  + ", ".join(str(p) for p in result.files.values()))


def _pareto_command(problem_name: str, objectives: str, seed: int, max_evals: int | None,
                    pop_size: int | None, no_anchors: bool, formulation: str | None,
                    problem_file: str | None, out: str, quiet: bool,
                    stroke_ends: str | None = None, levels: int | str = "auto",
                    level_evals: int = 40_000) -> None:
    """``front PROBLEM --objectives ...``: the Pareto set (:mod:`mechsynth.pareto`)."""
    from .pareto import DEFAULT_PARETO_EVALUATIONS, PARETO_PROBLEMS, trace_pareto
    from .report.tables import make_console

    if problem_name not in PARETO_PROBLEMS:
        raise UserError(f"mechsynth front --objectives supports problem(s) "
                        f"{', '.join(PARETO_PROBLEMS)} only, not '{problem_name}'")
    settings: dict[str, Any] = {}
    if problem_file is not None:
        from .problemfile import load_problem_file

        spec = load_problem_file(problem_file)
        if spec.problem_type != problem_name:
            raise UserError(f"--file {problem_file}: a '{spec.problem_type}' problem, not "
                            f"'{problem_name}'")
        settings = {k: v for k, v in spec.problem_settings.items() if k != "objective"}
    if formulation is not None:
        settings["formulation"] = formulation
    if stroke_ends is not None:
        settings["stroke_ends"] = stroke_ends
    elif (settings.get("formulation", "default") != "fourbar"
          and settings.get("inactive_joints", "collinear") == "collinear"):
        # the six-bar's eqs. 9-14 solved: as equalities to 1e-4 its feasible designs
        # form a thin set, and the search finds only copies of its first anchor (README)
        settings.setdefault("stroke_ends", "solved")
    budget = max_evals if max_evals is not None else DEFAULT_PARETO_EVALUATIONS
    console = make_console(stderr=True)
    state = {"last": 0.0}

    def progress(e: dict[str, Any]) -> None:
        if quiet:
            return
        if e["event"] == "anchor":
            console.print(f"anchor {e['index'] + 1}/{e['of']}: {e['term']} alone")
        elif e["event"] == "level":
            console.print(f"level {e['index'] + 1}/{e['of']}: the polode with "
                          f"{e['key']} = {e['level']:.4g}")
        elif e["event"] == "polode_end":
            console.print(f"the polode end: {', '.join(e['variables'])} around the "
                          "feasibility anchor (gde3)")
        elif e["event"] == "search":
            console.print("multi-objective search (gde3)")
        elif e["event"] == "gen" and time.perf_counter() - state["last"] > 5.0:
            state["last"] = time.perf_counter()
            console.print(f"  {e.get('nfev', 0)} evaluations", highlight=False)

    result = trace_pareto(objectives, problem=problem_name, problem_settings=settings,
                          seed=seed, max_evaluations=budget, pop_size=pop_size,
                          anchors=not no_anchors, out_dir=out, progress=progress,
                          levels=levels, level_evaluations=level_evals)
    if result.note:
        console.print(f"note: {result.note}")
    if quiet:
        return
    from rich.markup import escape
    from rich.table import Table

    from .problems import get_problem

    prob = get_problem(problem_name, **{k: v for k, v in result.problem_settings.items()})
    t = Table(title=f"{problem_name}: {len(result.points)} Pareto designs in "
                    f"{', '.join(result.objectives)} (seed {result.seed})",
              title_justify="left", header_style="bold")
    t.add_column("point", justify="right")
    for term in result.objectives:
        t.add_column(escape(f"{prob.term_label(term)} [{prob.term_unit(term)}] "
                            f"({prob.term_sense(term)} better)"), justify="right")
    for p in result.points:
        t.add_row(str(p.index), *(f"{p.shown[term]:.4g}" for term in result.objectives))
    out_console = make_console()
    out_console.print(t)
    if not result.feasible:
        out_console.print("[red]no feasible design was found: these are the least-violating "
                          "designs[/red]")
    out_console.print(f"{result.evaluations} evaluations, {result.wall_time:.1f} s; wrote "
                      f"{result.pareto_dir}/P*.json, "
                      + ", ".join(str(p) for p in result.files.values()))
