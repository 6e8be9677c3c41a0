"""The ``mechsynth`` command line (thin: parses, calls run/study/report, prints).

Bad input of any kind (unknown problem or algorithm, malformed design JSON or
problem file, out-of-range settings) is reported as one ``error: ...`` line on
stderr with exit status 2, never a traceback (set ``MECHSYNTH_DEBUG=1`` to see
one).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from .errors import UserError
from .problems import PROBLEMS

if TYPE_CHECKING:
    from rich.console import Console

    from .problems import Problem

__all__ = ["cli", "main"]

#: default algorithm per built-in problem (the modern default when available).
DEFAULT_ALGORITHM = {"knee": "lshade", "biped": "lshade", "path": "lshade"}
#: the largest result / design JSON read (bytes): a biped result is ~2 MB.
MAX_JSON_BYTES = 64 * 1024 * 1024


def _console(quiet: bool = False, stderr: bool = False) -> Console:
    from .report.tables import make_console

    return make_console(quiet, stderr)


# ----------------------------------------------------------------- building
def _problem_settings(name: str, **opts: Any) -> dict[str, Any]:
    """CLI options that apply to a problem, as its constructor settings (the knee's
    ``--objective`` and ``--require`` as its ``objective`` and ``suite_constraints``,
    with the normative gait where a term or constraint needs one)."""
    allowed = {
        "knee": ("length_max", "pivot_box", "stroke_ends", "objective", "require"),
        "biped": ("length_max", "cranks"),
    }.get(name, ())
    out: dict[str, Any] = {}
    for k, v in opts.items():
        if v is None:
            continue
        if k not in allowed:
            flag = "--" + k.replace("_", "-")
            raise UserError(f"option {flag} does not apply to problem '{name}'")
        if k == "objective":
            out["objective"] = _pairs(v, "--objective", value_needed=False)
        elif k == "require":
            out["suite_constraints"] = _pairs(v, "--require", value_needed=True)
        else:
            out[k] = v
    from .problems.knee_suite import GAIT_TERMS

    if any(t in GAIT_TERMS for t in out.get("objective", {})) or any(
            c in ("toe_clearance_min_mm", "gait_rms_max_mm")
            for c in out.get("suite_constraints", {})):
        out["suite"] = {"gait": "schwartz2008"}
    return out


def _pairs(text: str, option: str, value_needed: bool) -> dict[str, float]:
    """``"a=1,b=2.5,c"`` as {name: value}; a bare name is 1.0 unless a value is needed."""
    out: dict[str, float] = {}
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        key, eq, val = part.partition("=")
        key = key.strip()
        if not key or (value_needed and not eq):
            form = "KEY=VALUE,..." if value_needed else "TERM[=WEIGHT],..."
            raise UserError(f"{option} {text!r}: expected {form}, got {part!r}")
        try:
            out[key] = float(val) if eq else 1.0
        except ValueError:
            raise UserError(f"{option} {text!r}: {val!r} is not a number") from None
    if not out:
        raise UserError(f"{option}: nothing given")
    return out


def _knee_targets(problem: str, targets: str | None) -> dict[str, Any]:
    """The knee's settings of ``--targets gait``: the same as a problem file's
    ``objective = "gait"`` with ``suite.gait = "schwartz2008"``; ``{}`` otherwise."""
    if problem != "knee" or targets is None:
        return {}
    if targets != "gait":
        raise UserError(f"--targets {targets!r}: the knee takes '--targets gait' (the ICR "
                        "through the stance load lines of the normative gait, Schwartz et "
                        "al. 2008) or no --targets (Radcliffe's six polode points, seed 000)")
    return {"objective": "gait", "suite": {"gait": "schwartz2008"}}


def _merge_gait(settings: dict[str, Any], knee_gait: dict[str, Any]) -> None:
    """``--targets gait``'s settings into the knee's CLI settings (one objective only)."""
    if not knee_gait:
        return
    if "objective" in settings:
        raise UserError("--targets gait sets the objective (the gait term): give --objective "
                        "gait=1,... instead of both")
    settings.update(knee_gait)


def build_problem(name: str, **settings: Any) -> Problem:
    """A built-in problem, with setting errors turned into :class:`UserError`."""
    if name not in PROBLEMS:
        raise UserError(
            f"unknown problem '{name}'; known problems: {', '.join(sorted(PROBLEMS))} "
            "(or a problem file ending in .toml)"
        )
    from .problems import get_problem

    try:
        return get_problem(name, **settings)
    except (TypeError, ValueError) as e:
        raise UserError(f"problem '{name}': {e}") from None


def algorithm_settings(
    name: str,
    population: int | None = None,
    generations: int | None = None,
    cr: float | None = None,
    max_evals: int | None = None,
    max_time: float | None = None,
) -> dict[str, Any]:
    """Map the common CLI options onto an algorithm's constructor settings."""
    from .algorithms.base import Termination

    out: dict[str, Any] = {}
    if population is not None:
        out["pop_size"] = population
    if generations is not None:
        out["max_generations" if name == "lshade" else "generations"] = generations
    if cr is not None:
        if name != "de":
            raise UserError(f"option --cr applies to --algorithm de (seed 002), not {name!r}")
        out["cr"] = cr
    if name == "lshade":
        if max_evals is not None:
            out["max_evaluations"] = max_evals
        if max_time is not None:
            out["max_time"] = max_time
    elif max_evals is not None or max_time is not None:
        out["termination"] = Termination(max_evaluations=max_evals, max_time=max_time)
    return out


def build_algorithm(name: str, **settings: Any):
    """An algorithm by name, with setting errors turned into :class:`UserError`."""
    from .algorithms import ALGORITHMS, get_algorithm

    if name not in ALGORITHMS:
        raise UserError(f"unknown algorithm '{name}'; known algorithms: {', '.join(ALGORITHMS)}")
    try:
        return get_algorithm(name, **settings)
    except (TypeError, ValueError) as e:
        raise UserError(f"algorithm '{name}': {e}") from None


def design_from(path: str, data: Any, problem: Problem) -> dict[str, Any]:
    """The design of a parsed design JSON: ``{name: value}`` or a result's ``design``."""
    if isinstance(data, dict) and "design" in data and isinstance(data["design"], dict):
        if data.get("problem") not in (None, problem.name):
            raise UserError(
                f"{path}: this result is for problem '{data.get('problem')}', not '{problem.name}'"
            )
        full = (data.get("report") or {}).get("full_design")
        design = data["design"]
        if isinstance(full, dict) and set(full) == set(problem.variables) != set(design):
            design = full  # e.g. a solved-cranks biped result evaluated with its crank angles
        data = design
    from .problems import DesignError

    try:
        problem.design_vector(data, where=path)
    except DesignError as e:
        raise UserError(str(e)) from None
    return data


def load_design_file(path: str, problem: Problem) -> dict[str, Any]:
    """Read a design JSON: a ``{name: value}`` object or a ``result.json`` (its ``design``)."""
    return design_from(path, _read_json(path, "design file"), problem)


# ---------------------------------------------------------------- progress
class ProgressDisplay:
    """A progress bar that appears only for runs longer than a second."""

    def __init__(self, console: Console, quiet: bool, label: str) -> None:
        self.console, self.quiet, self.label = console, quiet, label
        self.progress: Any = None
        self.task: Any = None
        self.t0 = time.perf_counter()

    def __call__(self, info: dict[str, Any]) -> None:
        if self.quiet:
            return
        term = info.get("termination")
        if term is not None and term.max_generations:
            total, done, unit = term.max_generations, info["gen"], "gen"
        elif term is not None and term.max_evaluations:
            total, done, unit = term.max_evaluations, info["nfev"], "evals"
        else:
            total, done, unit = None, info["gen"], "gen"
        if self.progress is None:
            if time.perf_counter() - self.t0 < 1.0:
                return
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self.progress = Progress(
                TextColumn(f"{self.label} [{unit}]"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                TextColumn("best feasible {task.fields[best]}"),
                console=self.console,
                transient=True,
            )
            self.progress.start()
            self.task = self.progress.add_task("run", total=total, best="—")
        best = info.get("best_f")
        best_s = "—" if best is None or best != best else f"{best:.5g}"
        self.progress.update(self.task, completed=done, best=best_s)

    def close(self) -> None:
        if self.progress is not None:
            self.progress.stop()


# ----------------------------------------------------------------- commands
class _Version:
    """``mechsynth.__version__``, looked up only when ``--version`` prints it."""

    def __str__(self) -> str:
        from . import __version__

        return __version__


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(_Version(), prog_name="mechsynth")  # type: ignore[arg-type]
def cli() -> None:
    """mechsynth: optimal dimensional synthesis of planar linkages.

    \b
    Built-in problems:
      knee      seed 000: Watt I six-bar knee, ICR through six polode points
      biped     seed 002: eight-bar biped leg, foot through 20 gait points
      path      path generation through your points (--targets CSV, --linkage)
      motion    rigid-body guidance through your poses (x, y, angle)
      function  an output angle following a function of the crank angle
      curve     a shape: your curve up to position, orientation and size
    Every command writes under ./out/ unless told otherwise.
    """


_problem_options = [
    click.option("--length-max", type=click.FloatRange(min=0, min_open=True, max=1e6),
                 help="Upper bound of every link length (knee: mm, biped: m)."),
    click.option("--pivot-box", type=click.FloatRange(min=0, min_open=True, max=1e6),
                 help="Knee: crank pivot within ±this (mm)."),
    click.option("--cranks", type=click.Choice(["variables", "solved"]),
                 help="Biped: crank angles as design variables (the paper's 37) or solved "
                      "per point (17 variables). run: solved for lshade, else variables."),
    click.option("--stroke-ends", type=click.Choice(["variables", "solved"]),
                 help="Knee: eqs. 9-14 as constraints on the paper's 19 variables, or "
                      "solved per design (theta2_1, theta2_6 at the collinear crank angles, "
                      "r6, r7 in closed form: 17 variables)  [default: variables]"),
    click.option("--objective", metavar="TERM[=W],...",
                 help="Knee: the objective, a knee-suite term or a weighted sum, e.g. "
                      "'polode=1,stability=100' (polode, stability, zone, flexion, "
                      "clearance, toe_clearance, height, gait)  [default: polode]"),
    click.option("--require", metavar="KEY=VALUE,...",
                 help="Knee: knee-suite constraints, e.g. 'alpha_min_mm=10,flexion_min_deg="
                      "120' (alpha_min_mm, zone_margin_min_mm, flexion_min_deg, "
                      "clearance_gain_min_mm, toe_clearance_min_mm, gait_rms_max_mm; the "
                      "envelope needs a problem file)."),
]

_path_options = [
    click.option("--targets", type=str,
                 help="Path problem: CSV file of x,y target points; knee: 'gait' (the ICR "
                      "through the normative gait's stance load lines instead of "
                      "Radcliffe's six points)."),
    click.option("--timing", type=str,
                 help="Path problem: prescribed crank angles, e.g. 'step=30' (deg)."),
    click.option("--unit", type=click.Choice(["mm", "m"]),
                 help="Path problem: length unit of the CSV values  [default: m, or the "
                      "unit the CSV header names]"),
    click.option("--linkage", "linkage", metavar="NAME|FILE.toml",
                 help="Path problem: a shipped linkage (mechsynth linkages) or a description "
                      "file  [default: fourbar]"),
    click.option("--tracked", metavar="JOINT",
                 help="Path problem: the joint that must pass the targets  [default: the "
                      "linkage's first tracked joint]"),
]


_task_options = [
    click.option("--angle-unit", type=click.Choice(["deg", "rad"]),
                 help="Motion/function problems: unit of the CSV's angles  [default: deg, or "
                      "the unit the CSV header names]"),
    click.option("--link", metavar="LINK",
                 help="Motion problem: the guided link  [default: the link that carries the "
                      "tracked point]"),
    click.option("--output-link", "output_link", metavar="LINK",
                 help="Function problem: the output link  [default: the input four-bar's "
                      "rocker]"),
    click.option("--function", "function_expr", metavar="EXPR",
                 help="Function problem: y = f(x), e.g. 'log10(x)' (with --x-range, "
                      "--input-range, --output-range) instead of --targets"),
    click.option("--x-range", metavar="A,B", help="Function problem: the range of x."),
    click.option("--input-range", metavar="A,B",
                 help="Function problem: the crank angles x maps onto (deg)."),
    click.option("--output-range", metavar="A,B",
                 help="Function problem: the output angles f(x) maps onto (deg)."),
    click.option("--points", type=click.IntRange(3, 50),
                 help="Function problem: precision points, Chebyshev spaced  [default: 5]"),
    click.option("--match", type=click.Choice(["shape", "shape+scale", "points"]),
                 help="Curve problem: what the curve is matched up to  [default: shape "
                      "(position, orientation and size free)]"),
    click.option("--samples", type=click.IntRange(3, 200),
                 help="Curve problem: points the curve is resampled at by arc length  "
                      "[default: 24]"),
]


def _pair(text: str | None, option: str) -> tuple[float, float]:
    """``"A,B"`` as two finite numbers."""
    import math

    parts = (text or "").split(",")
    try:
        a, b = (float(v) for v in parts)
    except ValueError:
        raise UserError(f"{option} {text!r}: expected two numbers A,B") from None
    if not (math.isfinite(a) and math.isfinite(b)) or a == b:
        raise UserError(f"{option} {text!r}: expected two different finite numbers A,B")
    return a, b


def _task_from_cli(name: str, targets: str | None, timing: str | None, unit: str | None,
                   linkage: str | None, tracked: str | None, opts: dict[str, Any],
                   err: Console | None) -> Problem:
    """The motion, function or curve problem of the command line's task options."""
    import math

    from .kinematics.linkage import LinkageError
    from .problemfile import _read_text, parse_columns_csv, parse_timing
    from .problems.path import resolve_linkage

    angle_unit = opts.get("angle_unit") or "deg"
    k = math.pi / 180.0 if angle_unit == "deg" else 1.0
    settings: dict[str, Any] = {}
    if linkage is not None:
        try:
            lk = resolve_linkage(linkage)
        except LinkageError as e:
            raise UserError(f"--linkage {linkage}: {e}") from None
        settings["linkage"] = linkage if not Path(linkage).suffix else lk
    curve_opts = [o for o in ("match", "samples") if opts.get(o) is not None]
    if curve_opts and name != "curve":
        raise UserError(f"--{'/--'.join(curve_opts)} apply to the 'curve' problem only")
    if name == "curve":
        if timing or opts.get("link") or opts.get("output_link") or opts.get("function_expr"):
            raise UserError("--timing/--link/--output-link/--function do not apply to 'curve' "
                            "(its timing is free; it matches a shape)")
        if not targets:
            raise UserError("problem 'curve' needs --targets FILE.csv (x,y columns: the "
                            "curve's points in order) or FILE.svg (its first <path>)")
        lu = unit or "m"
        if targets.lower().endswith(".svg"):
            from .svgtargets import read_svg_targets

            pts, closed = read_svg_targets(targets, n=200, unit=lu)
            settings["closed"] = closed
        else:
            pts = parse_columns_csv(_read_text(Path(targets), "CSV file"), ("x", "y"),
                                    units={"x": lu, "y": lu}, source=targets, min_points=2)
        settings.update(targets=pts, length_unit=lu)
        if tracked:
            settings["tracked"] = tracked
        settings.update({o: opts[o] for o in curve_opts})
    elif name == "function":
        if tracked or opts.get("link") or timing:
            raise UserError("--tracked/--link/--timing do not apply to 'function' (its timing "
                            "is its input angles)")
        if opts.get("output_link"):
            settings["output"] = opts["output_link"]
        if opts.get("function_expr"):
            from .problems.function import mapped_function

            if targets:
                raise UserError("give --function or --targets, not both")
            try:
                pts, expr = mapped_function(
                    opts["function_expr"], _pair(opts.get("x_range"), "--x-range"),
                    tuple(v * k for v in _pair(opts.get("input_range"), "--input-range")),
                    tuple(v * k for v in _pair(opts.get("output_range"), "--output-range")),
                    opts.get("points") or 5)
            except ValueError as e:
                raise UserError(str(e)) from None
            settings.update(targets=pts, function=expr)
        else:
            if not targets:
                raise UserError("problem 'function' needs --targets FILE.csv (input,output "
                                "angle columns) or --function EXPR with its ranges")
            pts = parse_columns_csv(_read_text(Path(targets), "CSV file"), ("input", "output"),
                                    units={"input": angle_unit, "output": angle_unit},
                                    source=targets, min_points=3)
            settings["targets"] = pts * k
    else:
        if opts.get("output_link") or opts.get("function_expr"):
            raise UserError("--output-link/--function apply to the 'function' problem only")
        if not targets:
            raise UserError("problem 'motion' needs --targets FILE.csv (x,y,angle columns)")
        lu = unit or "m"
        pts = parse_columns_csv(_read_text(Path(targets), "CSV file"), ("x", "y", "angle"),
                                units={"x": lu, "y": lu, "angle": angle_unit}, source=targets,
                                min_points=3)
        pts[:, 2] *= k
        settings.update(targets=pts, length_unit=lu)
        if tracked:
            settings["tracked"] = tracked
        if opts.get("link"):
            settings["link"] = opts["link"]
        if timing:
            settings["timing"] = parse_timing(timing, n_rows=len(pts))
    if name == "function" and unit:
        raise UserError("--unit does not apply to 'function' (angles only)")
    return build_problem(name, **settings)


def _add(options: list) -> Any:
    def deco(f: Any) -> Any:
        for o in reversed(options):
            f = o(f)
        return f

    return deco


def _from_default(name: str) -> bool:
    """True when the current command's option ``name`` was not given by the user."""
    ctx = click.get_current_context()
    return ctx.get_parameter_source(name) in (click.core.ParameterSource.DEFAULT, None)


def _path_from_cli(targets: str | None, timing: str | None, unit: str | None,
                   warn: Console | None, linkage: str | None = None,
                   tracked: str | None = None) -> Problem:
    """The path problem of ``--targets/--timing/--unit/--linkage`` (a unit hint on stderr)."""
    from .kinematics.linkage import LinkageError
    from .problemfile import path_problem, unit_hint
    from .problems.path import resolve_linkage

    if not targets:
        raise UserError("problem 'path' needs --targets FILE.csv (x,y columns)")
    extra: dict[str, Any] = {}
    if linkage is not None:
        try:
            lk = resolve_linkage(linkage)
        except LinkageError as e:
            raise UserError(f"--linkage {linkage}: {e}") from None
        extra["linkage"] = linkage if not Path(linkage).suffix else lk
    if tracked is not None:
        extra["tracked"] = tracked
    problem = path_problem(targets, unit=unit or "m", timing=timing, **extra)
    if unit is None and warn is not None:
        hint = unit_hint(problem.settings()["targets"], "m", explicit=False)
        if hint:
            warn.print(f"warning: {targets}: {hint}")
    return problem


class StopOnInterrupt:
    """Ctrl-C during a run: finish the generation, keep the best design, then stop.

    The first SIGINT sets :attr:`requested` (a run's callback returns it, so the
    algorithm stops after the current generation and returns its best design);
    a second one raises :class:`KeyboardInterrupt` at once.
    """

    def __init__(self, console: Console | None) -> None:
        self.console = console
        self.requested = False
        self._prev: Any = None

    def _handler(self, signum: int, frame: Any) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        msg = ("interrupt: stopping after this generation; the best design so far will be "
               "reported and saved (Ctrl-C again aborts without saving)")
        if self.console is not None:
            self.console.print(msg)

    def __enter__(self) -> StopOnInterrupt:
        if threading.current_thread() is threading.main_thread():
            self._prev = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._prev is not None:
            signal.signal(signal.SIGINT, self._prev)


def _save_result(data: dict[str, Any], out_dir: Path,
                 name: str) -> tuple[Path | None, str | None]:
    """Write result.json; on failure save it to a fallback folder.

    Returns the folder it went to (None if none could be written) and, if the
    asked-for folder failed, a message that names the fallback folder.
    """
    from .outputs import fallback_dir
    from .run import write_json

    try:
        write_json(out_dir / "result.json", data)
        return out_dir, None
    except OSError as e:
        reason = e.strerror or str(e)
        fb = fallback_dir(name)
        try:
            write_json(fb / "result.json", data)
        except OSError as e2:
            return None, (f"cannot write the result to {out_dir} ({reason}) nor to {fb} "
                          f"({e2.strerror or e2}); the tables above are all that is left")
        return fb, f"cannot write the result to {out_dir} ({reason}); saved it to {fb}"


def _save_pictures(data: dict[str, Any], folder: Path, unit: str) -> list[Path]:
    """Draw result.png (and the knee suite's knee.png) into ``folder``.

    Drawn after the result is saved and its tables printed: importing matplotlib
    and drawing take about a second, longer than a short search.
    """
    from .report.plots import plot_report

    plot_report(data["report"], folder / "result.png", title=_title(data), unit=unit)
    return [folder / "result.png", *_plot_knee_suite(data, folder / "knee.png")]


@cli.command("run")
@click.argument("target")
@click.option("--algorithm", "-a", help="ga | de | lshade  [default: lshade]")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True,
              help="Random seed (an integer >= 0).")
@click.option("--population", type=click.IntRange(min=1), help="Population size.")
@click.option("--generations", type=click.IntRange(min=1), help="Generation limit.")
@click.option("--cr", type=click.FloatRange(0, 1), help="DE crossover rate (seed 002).")
@click.option("--max-evals", type=click.IntRange(min=1), help="Evaluation budget.")
@click.option("--max-time", type=click.FloatRange(min=0, min_open=True), help="Seconds.")
@_add(_problem_options)
@_add(_path_options)
@_add(_task_options)
@click.option("--out", type=click.Path(file_okay=False),
              help="Output folder  [default: the problem file's [output] dir, else "
                   "out/PROBLEM-ALGORITHM-seedN]")
@click.option("--force", is_flag=True,
              help="Overwrite a result already in the output folder (default: write to "
                   "the next free numbered folder, e.g. out/knee-lshade-seed1-2).")
@click.option("--allow-root", "allow_roots", multiple=True, type=click.Path(file_okay=False),
              metavar="DIR",
              help="Problem file: also allow paths inside DIR (default: only inside the "
                   "file's own folder). Repeatable.")
@click.option("--quiet", "-q", is_flag=True, help="No progress display or tables.")
@click.option("--json", "as_json", is_flag=True, help="Print result.json to stdout.")
@click.option("--no-plot", is_flag=True, help="Do not write result.png.")
def run_cmd(target: str, algorithm: str | None, seed: int, population: int | None,
            generations: int | None, cr: float | None, max_evals: int | None,
            max_time: float | None, length_max: float | None, pivot_box: float | None,
            cranks: str | None, stroke_ends: str | None, objective: str | None,
            require: str | None, targets: str | None,
            timing: str | None, unit: str | None,
            linkage: str | None, tracked: str | None,
            out: str | None, force: bool, allow_roots: tuple[str, ...], quiet: bool,
            as_json: bool, no_plot: bool, **task_opts: Any) -> None:
    """Synthesise a mechanism: TARGET is knee, biped, path, motion, function, curve or a FILE.toml.

    The output folder is created and checked before the search.  Ctrl-C stops
    the search after the current generation and saves the best design so far
    (marked interrupted in result.json; exit status 130).
    """
    from .outputs import prepare_output_dir
    from .run import run

    console = _console(quiet or as_json)
    err = _console(quiet, stderr=True)
    alg_settings_file: dict[str, Any] = {}
    out_option = "--out"
    if target.endswith(".toml"):
        from .problemfile import load_problem_file

        given = [f for f, v in (("--length-max", length_max), ("--pivot-box", pivot_box),
                                 ("--cranks", cranks), ("--stroke-ends", stroke_ends),
                                 ("--objective", objective), ("--require", require),
                                 ("--targets", targets),
                                 ("--timing", timing), ("--unit", unit),
                                 ("--linkage", linkage), ("--tracked", tracked),
                                 *(("--" + k.replace("_", "-"), v)
                                   for k, v in task_opts.items()))
                 if v is not None]
        if given:
            raise UserError(f"{'/'.join(given)}: a problem file sets the problem's settings in "
                            "its own tables (see mechsynth example knee|biped|path)")
        spec = load_problem_file(target, allowed_roots=allow_roots)
        problem = spec.problem
        algorithm = algorithm or spec.algorithm
        alg_settings_file = dict(spec.algorithm_settings)
        if spec.seed is not None and _from_default("seed"):
            seed = spec.seed
        if out is None and spec.out_dir is not None:
            out, out_option = str(spec.out_dir), f"{target}: [output] dir"
    elif allow_roots:
        raise UserError("--allow-root applies to a problem FILE.toml only")
    elif target == "path":
        if length_max is not None or pivot_box is not None or cranks is not None or (
                stroke_ends is not None or objective is not None or require is not None):
            raise UserError("--length-max/--pivot-box/--cranks/--stroke-ends/--objective/"
                            "--require do not apply to 'path'; use a "
                            "problem file's [bounds] (mechsynth example path)")
        if any(v is not None for v in task_opts.values()):
            raise UserError("--angle-unit/--link/--output-link/--function/--match/... apply to "
                            "the 'motion', 'function' and 'curve' problems")
        problem = _path_from_cli(targets, timing, unit, err, linkage, tracked)
    elif target in ("motion", "function", "curve"):
        if length_max is not None or pivot_box is not None or cranks is not None or (
                stroke_ends is not None or objective is not None or require is not None):
            raise UserError(f"--length-max/--pivot-box/--cranks/--stroke-ends/--objective/"
                            f"--require do not apply to '{target}'")
        problem = _task_from_cli(target, targets, timing, unit, linkage, tracked, task_opts,
                                 err)
    else:
        knee_gait = _knee_targets(target, targets)
        if (targets and not knee_gait) or timing or unit or linkage or tracked or any(
                v is not None for v in task_opts.values()):
            raise UserError("--targets/--timing/--unit/--linkage/--tracked and the task "
                            "options apply to the path, motion, function and curve problems "
                            "(and --targets gait to the knee)")
        if target not in PROBLEMS:
            build_problem(target)  # the unknown-problem message
        algorithm = algorithm or DEFAULT_ALGORITHM.get(target, "lshade")
        from .presets import problem_defaults

        settings = _problem_settings(target, length_max=length_max, pivot_box=pivot_box,
                                     cranks=cranks, stroke_ends=stroke_ends,
                                     objective=objective, require=require)
        _merge_gait(settings, knee_gait)
        problem = build_problem(target, **{**problem_defaults(target, algorithm), **settings})
    algorithm = algorithm or DEFAULT_ALGORITHM.get(problem.name, "lshade")
    from .presets import algorithm_defaults

    preset = algorithm_defaults(problem.name, algorithm, problem.dim,
                                suite=bool(getattr(problem, "suite_active", False)))
    if max_time is not None and max_evals is None:
        preset.pop("max_evaluations", None)  # --max-time alone: a run on the clock
    settings = {**preset,
                **alg_settings_file, **algorithm_settings(
        algorithm, population, generations, cr, max_evals, max_time)}
    alg = build_algorithm(algorithm, **settings)
    # the output folder is created and checked before any work
    out_dir = prepare_output_dir(out or f"out/{problem.name}-{alg.name}-seed{seed}",
                                 option=out_option, force=force)
    if out_dir.note:
        err.print(f"note: {out_dir.note}")
    progress = ProgressDisplay(_console(quiet or as_json, stderr=True), quiet or as_json,
                               f"{problem.name}/{alg.name}")
    with StopOnInterrupt(err) as stop:
        def callback(info: dict[str, Any]) -> bool:
            progress(info)
            return stop.requested

        try:
            result = run(problem, alg, seed=seed, callback=callback)
        finally:
            progress.close()
    if stop.requested:
        result.interrupted = True
        result.message = (f"interrupted by the user (Ctrl-C) after {result.evaluations} "
                          f"evaluations; the best design so far")
    data = result.to_dict()
    # the result first, then its tables, then the pictures (the slow part)
    folder, failure = _save_result(data, out_dir.path, problem.name)
    files = [folder / "result.json"] if folder is not None else []
    if as_json:
        click.echo(json.dumps(data, indent=2))
    else:
        from .report.tables import print_result

        print_result(console, data, constraints="all")
        _print_notes(console, data)
    if folder is not None and not no_plot:
        try:
            files += _save_pictures(data, folder, problem.length_unit)
        except OSError as e:
            failure = failure or (f"cannot write the pictures to {folder} "
                                  f"({e.strerror or e}); result.json is saved")
    if not as_json and files and failure is None:
        console.print("wrote " + " and ".join(str(f) for f in files))
    if failure is not None:
        click.echo(f"error: {failure}", err=True)
        raise click.exceptions.Exit(1)
    if stop.requested:
        err.print("interrupted: the best design so far is saved (result.json says "
                  "\"interrupted\": true)")
        raise click.exceptions.Exit(130)


def _plot_knee_suite(data: dict[str, Any], path: Path) -> list[Path]:
    """A knee result's suite picture (stability, toe clearance, envelope): ``[path]``."""
    report = data.get("report")
    if data.get("problem") != "knee" or not isinstance(report, dict) \
            or not isinstance(report.get("knee_suite"), dict):
        return []
    from .report.knee_plots import plot_knee

    plot_knee(report, path, title=_title(data))
    return [path]


def _title(data: dict[str, Any]) -> str:
    m = data.get("metrics", {})
    bits = [f"{data['problem']} / {data.get('algorithm', 'evaluate')}"]
    if "seed" in data:
        bits.append(f"seed {data['seed']}")
    bits.append(f"objective {data['objective']:.4g}" if data.get("objective") is not None
                else "objective —")
    head = (data.get("report") or {}).get("headline") or "rms"
    if head != "rms" and m.get(head) is not None:  # the report's own headline metric
        unit = ((data.get("report") or {}).get("metric_units") or {}).get(head, "")
        bits.append(f"{head} {m[head]:.4g} {unit}".rstrip())
    elif m.get("rms") is not None:  # null when the design's RMS is not finite
        bits.append(f"RMS {m['rms']:.4g} {data.get('length_unit', '')}")
    bits.append("feasible" if data.get("feasible") else "NOT feasible")
    if data.get("interrupted"):
        bits.append("interrupted")
    return ", ".join(bits)


def _print_notes(console: Console, data: dict[str, Any]) -> None:
    from rich.markup import escape

    for note in (data.get("report", {}) or {}).get("notes", []) or []:
        console.print(f"note: {escape(str(note))}")
    if not data.get("feasible"):
        if data.get("within_bounds") is False:
            console.print("[red]The design lies outside the problem's bounds (listed above)."
                          "[/red]")
        if data.get("constraints_met") is False or "constraints_met" not in data:
            console.print("[red]The design violates constraints (listed above).[/red]")


def _read_json(path: str, what: str = "result file") -> Any:
    p = Path(path)
    try:
        size = p.stat().st_size
    except OSError as e:
        raise UserError(f"{path}: cannot read the {what} ({e.strerror})") from None
    if p.is_dir():
        raise UserError(f"{path}: is a folder; allowed: a JSON {what}")
    if size > MAX_JSON_BYTES:
        raise UserError(f"{path}: the {what} is {size / 1e6:.0f} MB; allowed: at most "
                        f"{MAX_JSON_BYTES / 1e6:.0f} MB")
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise UserError(f"{path}: cannot read the {what} ({e.strerror})") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text; allowed: a JSON {what}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise UserError(f"{path}: not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})") \
            from None
    except RecursionError:
        raise UserError(f"{path}: JSON nested too deeply") from None


def _settings_for_evaluate(path: str, data: Any, name: str,
                           cli_settings: dict[str, Any], err: Console) -> dict[str, Any]:
    """The problem settings a design file carries, with the command line's overrides."""
    if not (isinstance(data, dict) and isinstance(data.get("design"), dict)):
        return cli_settings
    if data.get("problem") not in (None, name):
        raise UserError(f"{path}: this result is for problem '{data.get('problem')}', "
                        f"not '{name}'")
    stored = data.get("problem_settings")
    if stored is None:
        return cli_settings
    if not isinstance(stored, dict):
        raise UserError(f"{path}: 'problem_settings' must be an object")
    for k, v in cli_settings.items():
        if k in stored and stored[k] != v:
            err.print(f"note: --{k.replace('_', '-')} {v} overrides {k} = {stored[k]} "
                      f"stored in {path}")
    return {**stored, **cli_settings}


@cli.command("evaluate")
@click.argument("problem_name", metavar="PROBLEM")
@click.option("--design", "design_file", required=True, type=str,
              help="JSON file: {name: value}, a result.json or a front design (their "
                   "stored problem settings are used; options given here override them).")
@_add(_problem_options)
@_add(_path_options)
@click.option("--json", "as_json", is_flag=True, help="Print the evaluation as JSON.")
@click.option("--plot", type=click.Path(dir_okay=False), help="Write the picture to this PNG.")
def evaluate_cmd(problem_name: str, design_file: str, length_max: float | None,
                 pivot_box: float | None, cranks: str | None, stroke_ends: str | None,
                 objective: str | None, require: str | None, targets: str | None,
                 timing: str | None, unit: str | None, linkage: str | None,
                 tracked: str | None, as_json: bool, plot: str | None) -> None:
    """Evaluate a given design (named variables) and print its report.

    A result.json (or a front's L*.json) carries the problem's settings (bounds,
    targets, ...): the design is evaluated under them, so a stored run is
    reproduced; options given on the command line override them (and say so).
    """
    from .run import evaluate_design

    err = _console(stderr=True)
    if plot:
        from .outputs import check_output_file

        check_output_file(plot, "--plot")
    if problem_name not in PROBLEMS:
        build_problem(problem_name)  # the unknown-problem message
    data = _read_json(design_file, "design file")
    if problem_name == "path":
        if length_max is not None or pivot_box is not None or cranks is not None or (
                stroke_ends is not None or objective is not None or require is not None):
            raise UserError("--length-max/--pivot-box/--cranks/--stroke-ends/--objective/"
                            "--require do not apply to 'path'")
        stored = isinstance(data, dict) and isinstance(data.get("problem_settings"), dict)
        if targets or not stored:
            if not targets:
                raise UserError(f"{design_file}: a path design needs its targets: pass a "
                                "result.json (it carries them) or --targets FILE.csv")
            problem = _path_from_cli(targets, timing, unit, err, linkage, tracked)
        else:
            if timing or unit or linkage or tracked:
                raise UserError("--timing/--unit/--linkage/--tracked need --targets (a "
                                "result.json carries its own)")
            settings = _settings_for_evaluate(design_file, data, "path", {}, err)
            problem = build_problem("path", **settings)
    else:
        knee_gait = _knee_targets(problem_name, targets)
        if (targets and not knee_gait) or timing or unit or linkage or tracked:
            raise UserError("--targets/--timing/--unit/--linkage/--tracked apply to the "
                            "'path' problem only (and --targets gait to the knee)")
        cli_settings = _problem_settings(problem_name, length_max=length_max,
                                         pivot_box=pivot_box, cranks=cranks,
                                         stroke_ends=stroke_ends, objective=objective,
                                         require=require)
        _merge_gait(cli_settings, knee_gait)
        gait_suite = cli_settings.pop("suite", None)
        settings = _settings_for_evaluate(design_file, data, problem_name, cli_settings, err)
        if gait_suite is not None:  # the stored suite, with a gait trajectory if it had none
            settings["suite"] = {**gait_suite, **(settings.get("suite") or {})}
        problem = build_problem(problem_name, **settings)
    design = design_from(design_file, data, problem)
    result = evaluate_design(problem, design)
    if plot:
        from .report.plots import plot_report

        plot_report(result["report"], plot, title=_title(result), unit=problem.length_unit)
        stem = Path(plot).stem
        for f in _plot_knee_suite(result, Path(plot).with_name(
                "knee.png" if stem == "result" else f"{stem}-knee.png")):
            err.print(f"wrote {f}")
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    from .report.tables import print_result

    console = _console()
    print_result(console, result)
    _print_notes(console, result)


@cli.command("verify")
@click.argument("problem_name", metavar="PROBLEM", type=click.Choice(["knee", "biped"]))
@click.option("--json", "as_json", is_flag=True, help="Print the re-evaluation as JSON.")
def verify_cmd(problem_name: str, as_json: bool) -> None:
    """Re-evaluate the paper's published design(s) and say what reproduces."""
    from .report.verify import print_verify_biped, print_verify_knee
    from .run import jsonable

    if problem_name == "knee":
        from .problems.knee import verify_published

        data = jsonable(verify_published())
        printer = print_verify_knee
    else:
        from .problems.biped import verify_published

        data = jsonable(verify_published())
        printer = print_verify_biped
    if as_json:
        click.echo(json.dumps(data, indent=2))
        return
    printer(_console(), data)


@cli.command("example")
@click.argument("name")
@click.option("--linkage", metavar="NAME",
              help="path: a problem file for this shipped linkage (mechsynth linkages), its "
                   "targets taken from the linkage's own curve.")
def example_cmd(name: str, linkage: str | None) -> None:
    """Print a built-in problem file (knee, biped, path) to stdout."""
    from .problemfile import example_text

    click.echo(example_text(name, linkage=linkage), nl=False)


@cli.command("linkages")
@click.option("--json", "as_json", is_flag=True, help="One JSON object per linkage.")
def linkages_cmd(as_json: bool) -> None:
    """List the shipped linkages (use one with run path --linkage NAME)."""
    from .kinematics.library import list_linkages, load_linkage

    rows = []
    for e in list_linkages():
        lk = load_linkage(e.name)
        prog = lk.compile()
        rows.append({"name": e.name, "title": e.title, "links": len(lk.links),
                     "joints": len(lk.joints), "variables": prog.dim,
                     "tracked": list(lk.tracked), "source": e.source})
    if as_json:
        for r in rows:
            click.echo(json.dumps(r))
        return
    from .report.tables import table_from_rows

    _console().print(table_from_rows(
        "Shipped linkages (mechsynth run path --linkage NAME; mechsynth example path "
        "--linkage NAME)", ["name", "title", "links", "variables", "tracked"],
        [[r["name"], r["title"], r["links"], r["variables"], ", ".join(r["tracked"])]
         for r in rows], justify_right=False))


@cli.command("export")
@click.argument("result_file", metavar="RESULT.json")
@click.option("--dxf", "dxf_path", type=click.Path(dir_okay=False),
              help="Write the drawing as DXF: the poses, ground, curve, targets and the parts.")
@click.option("--svg", "svg_path", type=click.Path(dir_okay=False),
              help="Write the same drawing as SVG.")
@click.option("--link-width", type=click.FloatRange(min=0, min_open=True),
              help="Width of the parts' bars and plates (the result's unit)  [default: 8 % "
                   "of the mean pivot distance]")
@click.option("--hole", type=click.FloatRange(min=0, min_open=True),
              help="Pivot hole diameter  [default: 40 % of the link width]")
def export_cmd(result_file: str, dxf_path: str | None, svg_path: str | None,
               link_width: float | None, hole: float | None) -> None:
    """Export a result (result.json, or an `evaluate --json` output) to CAD.

    Besides the assembled linkage at its poses, the drawing holds each link as
    a part at true scale (a slot-shaped bar, a rounded plate), its pivot holes,
    names and centre distances, and the layer (z-level) each link goes on so
    that no two links on one layer collide over the cycle.
    """
    from .outputs import check_output_file
    from .report.bodies import assign_layers
    from .report.sheet import workshop_sheet

    if not dxf_path and not svg_path:
        raise UserError("export needs --dxf FILE and/or --svg FILE")
    for opt, p in (("--dxf", dxf_path), ("--svg", svg_path)):
        if p:
            check_output_file(p, opt)
    data = _read_json(result_file)
    if not isinstance(data, dict) or not isinstance(data.get("report"), dict):
        raise UserError(f"{result_file}: not a mechsynth result (no 'report' object)")
    unit = data.get("length_unit", "mm")
    sheet = workshop_sheet(data["report"], unit, width=link_width, hole=hole)
    layers_note = ""
    if sheet.parts and isinstance(data.get("problem"), str) and data["problem"] in PROBLEMS:
        _, problem, x = _result_problem(result_file)
        cyc = problem.cycle(x, n_frames=90)
        links = next(iter(workshop_pose_links(data["report"]).values()), {})
        assignment, conflicts = assign_layers(cyc["frames"], links, sheet.parts[0].width)
        if assignment is None:
            layers_note = "; no layering within 8 layers avoids every collision"
        else:
            sheet = workshop_sheet(data["report"], unit, width=link_width, hole=hole,
                                   part_layers=assignment)
            n = 1 + max(assignment.values(), default=0)
            hits = sum(1 for c in conflicts if c[2] == "collision")
            layers_note = (f"; {n} layer(s), no two links on one collide over the cycle "
                           f"({hits} colliding pair(s) kept apart)")
    written = []
    if dxf_path:
        from .report.cad import write_dxf

        layers = write_dxf(sheet, dxf_path)
        written.append(f"{dxf_path} (layers: {', '.join(layers)})")
    if svg_path:
        from .report.svg import write_svg

        write_svg(sheet, svg_path)
        written.append(str(svg_path))
    click.echo("wrote " + " and ".join(written) + layers_note)


def workshop_pose_links(report: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Each pose's named links (the layering needs which joints each link holds)."""
    from .problems.report import DesignReport

    rep = DesignReport.from_dict(report)
    return {k: dict(p.links) for k, p in rep.poses.items()}


@cli.command("animate")
@click.argument("result_file", metavar="RESULT.json")
@click.option("--out", type=click.Path(dir_okay=False),
              help="GIF (or .mp4, with the optional extra imageio-ffmpeg) to write "
                   "(default: RESULT.gif beside RESULT.json).")
@click.option("--frames", "n_frames", type=click.IntRange(2, 3600), default=120,
              show_default=True, help="Frames over one crank turn.")
@click.option("--fps", type=click.IntRange(1, 100), default=30, show_default=True,
              help="Frames per second.")
def animate_cmd(result_file: str, out: str | None, n_frames: int, fps: int) -> None:
    """Animate a result's mechanism through one crank turn (a GIF, or an MP4).

    RESULT.json is a result.json or an `evaluate --json` output: the problem is
    rebuilt from its `problem` and `problem_settings`, the design from `design`.
    """
    data, problem, x = _result_problem(result_file)
    name = problem.name
    gif = Path(out) if out else Path(result_file).with_suffix(".gif")
    from .outputs import check_output_file

    check_output_file(gif, "--out" if out else "the GIF")
    from .report.animate import animate

    cycle = problem.cycle(x, n_frames=n_frames)
    report = data.get("report") if isinstance(data.get("report"), dict) else {}
    points = report.get("points") if isinstance(report.get("points"), dict) else {}
    targets = points.get("targets") if isinstance(points.get("targets"), list) else None
    try:
        title = _title(data)
    except (TypeError, ValueError, KeyError):  # a hand-edited result: keep going untitled
        title = name
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    with Progress(TextColumn("animate [frames]"), BarColumn(), MofNCompleteColumn(),
                  console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task("frames", total=n_frames)
        animate(cycle, gif, fps=fps, title=title, targets=targets,
                progress=lambda done, total: bar.update(task, completed=done))
    names = set().union(*(f["joints"] for f in cycle["frames"]))
    missing = sum(1 for f in cycle["frames"] if len(f["joints"]) < len(names))
    click.echo(f"wrote {gif} ({n_frames} frames, {fps} fps"
               + (f"; {missing} frames not assembled)" if missing else ")"))


def _result_problem(result_file: str) -> tuple[dict[str, Any], Problem, Any]:
    """A result file's data, its problem rebuilt from its settings, and its design vector."""
    data = _read_json(result_file)
    problem, x = problem_of_result(data, result_file)
    return data, problem, x


def problem_of_result(data: Any, where: str) -> tuple[Problem, Any]:
    """The problem of a ``result.json``-layout object, rebuilt from its settings, and its design.

    Parameters
    ----------
    data : object
        A parsed result (a ``result.json``, a front's ``L80.json``, a Pareto
        ``P001.json``, a study run's stored result).
    where : str
        What it is, for messages (a file name, ``run 7 of runs.sqlite``).

    Returns
    -------
    tuple
        The problem and the design vector.

    Raises
    ------
    UserError
        If it is not a result, names an unknown problem or holds bad settings.
    """
    if not isinstance(data, dict) or not isinstance(data.get("problem"), str) \
            or not isinstance(data.get("design"), dict):
        raise UserError(f"{where}: not a mechsynth result (no 'problem' and 'design')")
    name = data["problem"]
    if name not in PROBLEMS:
        raise UserError(f"{where}: unknown problem '{name}'; known problems: "
                        f"{', '.join(sorted(PROBLEMS))}")
    settings = data.get("problem_settings") or {}
    if not isinstance(settings, dict):
        raise UserError(f"{where}: 'problem_settings' must be an object")
    try:
        problem = build_problem(name, **settings)
    except UserError as e:
        raise UserError(f"{where}: {e}") from None
    x = problem.design_vector(design_from(where, data, problem), where=where)
    return problem, x


#: the first bytes of every SQLite database file
_SQLITE_MAGIC = b"SQLite format 3\x00"
_REPORT_ALLOWED = ("allowed: a result (RESULT.json), a study store (runs.sqlite, or the study's "
                   "folder), or a folder written by `mechsynth front knee` (front.json) or "
                   "`front knee --objectives` (pareto.json)")


def _report_source(path: str) -> tuple[str, Path]:
    """What ``mechsynth report PATH`` was given (result, study, front or pareto) and where.

    A study's folder stands for its ``runs.sqlite``; a ``front.json`` or
    ``pareto.json`` for its folder.
    """
    from .report.html_collections import folder_kind

    p = Path(path)
    if p.is_file() and p.name in ("front.json", "pareto.json"):
        p = p.parent
    if p.is_dir():
        kind = folder_kind(p)
        if kind is None:
            raise UserError(f"{path}: a folder with neither front.json, pareto.json nor "
                            f"runs.sqlite; {_REPORT_ALLOWED}")
        return kind, (p / "runs.sqlite" if kind == "study" else p)
    if not p.exists():
        raise UserError(f"{path}: no such file or folder; {_REPORT_ALLOWED}")
    try:
        with p.open("rb") as fh:
            head = fh.read(len(_SQLITE_MAGIC))
    except OSError as e:
        raise UserError(f"{path}: cannot read it ({e.strerror})") from None
    if head == _SQLITE_MAGIC:
        return "study", p
    if p.suffix.lower() in (".sqlite", ".sqlite3", ".db"):
        raise UserError(f"{path}: not an SQLite database; {_REPORT_ALLOWED}")
    if p.suffix.lower() != ".json" and head.lstrip()[:1] not in (b"{", b""):
        raise UserError(f"{path}: neither a JSON result nor an SQLite study store; "
                        f"{_REPORT_ALLOWED}")
    return "result", p


@cli.command("report")
@click.argument("source", metavar="PATH")
@click.option("--out", type=click.Path(dir_okay=False),
              help="HTML file to write (default: RESULT.html beside RESULT.json, runs.html "
                   "beside a study's runs.sqlite, report.html inside a front's folder).")
@click.option("--frames", "n_frames", type=click.IntRange(8, 3600), default=None,
              help="Inputs over one cycle the slider steps through (default: 180 for a result; "
                   "60 for each design of a study or a front, to keep the page small).")
def report_cmd(source: str, out: str | None, n_frames: int | None) -> None:
    """One self-contained interactive HTML report (opens from disk, no network).

    \b
    PATH is one of
      RESULT.json      a result: the linkage at an input chosen with a slider (play,
                       pause, speed), its tracked point's full-cycle curve, the targets
                       with their errors, and the tables: design, metrics, precision
                       points, constraints, convergence history, provenance
      runs.sqlite      a study's store (or its folder): per-cell statistics and box
                       plots of the final objective, every run clickable to its design
      OUT/front        a size front (front.json): best RMS against L, each point
                       clickable to its design's drawing
      OUT/pareto       a Pareto set (pareto.json): two objective terms as a scatter (a
                       select per axis with three or more), each point clickable
    """
    from .outputs import check_output_file

    kind, src = _report_source(source)
    t0 = time.perf_counter()
    if kind == "result":
        from .report.html import write_html

        data, problem, x = _result_problem(source)
        if not isinstance(data.get("report"), dict):
            raise UserError(f"{source}: not a mechsynth result (no 'report' object)")
        page = Path(out) if out else Path(source).with_suffix(".html")
        check_output_file(page, "--out" if out else "the report")
        write_html(data, problem.cycle(x, n_frames=n_frames or 180), page)
        click.echo(f"wrote {page} ({page.stat().st_size / 1e3:.0f} kB, "
                   f"{time.perf_counter() - t0:.2f} s)")
        return
    from .report.html_collections import DEFAULT_FRAMES, write_collection_html

    if out:
        page = Path(out)
    elif kind == "study":
        page = src.with_suffix(".html")
    else:
        page = src / "report.html"
    check_output_file(page, "--out" if out else "the report")
    frames = n_frames or DEFAULT_FRAMES
    data = write_collection_html(kind, src, page, frames)
    if kind == "study":
        what = (f"study {data['study']['name']}: {len(data['runs'])} run(s) in "
                f"{len(data['cells'])} cell(s)")
    elif kind == "front":
        what = f"size front: {len(data['points'])} bound(s)"
    else:
        what = f"Pareto set: {len(data['points'])} design(s)"
    drawn = sum(1 for d in data["designs"].values() if d.get("drawing"))
    click.echo(f"wrote {page} ({what}, {drawn} drawn at {frames} inputs; "
               f"{page.stat().st_size / 1e3:.0f} kB, {time.perf_counter() - t0:.2f} s)")


def _register_optional() -> None:
    """Attach command groups that live in their own layers (studies, fronts)."""
    from .front import front_command

    cli.add_command(front_command, "front")
    try:
        from .study.cli import runs_group, study_command
    except ImportError:  # pragma: no cover - study layer missing
        return
    cli.add_command(study_command, "study")
    cli.add_command(runs_group, "runs")


_register_optional()


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the CLI, turning bad input into one error line and exit 2.

    Every error (a bad option value, an unknown option, a malformed file, a
    setting out of range) is one ``error: ...`` line on stderr naming what is
    wrong and what is allowed, with exit status 2; an interrupted command exits
    with 130.  ``MECHSYNTH_DEBUG=1`` shows tracebacks instead.
    """
    debug = bool(os.environ.get("MECHSYNTH_DEBUG"))
    if not debug:
        # numerical warnings are the problems' business (NaN/inf are values there),
        # never the user's: none may reach the terminal.
        warnings.simplefilter("ignore", RuntimeWarning)
    try:
        rc = cli.main(args=argv, prog_name="mechsynth", standalone_mode=False)
        if isinstance(rc, int):
            return rc
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        return 130
    except click.exceptions.Exit as e:
        return int(e.exit_code or 0)
    except click.exceptions.NoArgsIsHelpError as e:  # `mechsynth`, `mechsynth runs`: help
        click.echo(e.ctx.get_help() if e.ctx is not None else cli.get_help(click.Context(cli)))
        return 0
    except click.UsageError as e:
        cmd = e.ctx.command_path if e.ctx is not None else "mechsynth"
        click.echo(f"error: {_one_line(e.format_message())} (see '{cmd} --help')", err=True)
        return 2
    except click.ClickException as e:
        click.echo(f"error: {_one_line(e.format_message())}", err=True)
        return 2
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        return 130
    except UserError as e:  # a DesignError is a ValueError: the clause below says the same
        if debug:
            raise
        click.echo(f"error: {_one_line(str(e))}", err=True)
        return 2
    except (ValueError, KeyError, OSError) as e:
        if debug:
            raise
        msg = e.args[0] if isinstance(e, KeyError) and e.args else str(e)
        if isinstance(e, OSError) and e.filename is not None:
            msg = f"{e.filename}: {e.strerror or e}"
        click.echo(f"error: {_one_line(msg)}", err=True)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
