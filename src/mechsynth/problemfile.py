"""Problem files (TOML) and CSV targets: parse, validate, build the problem and algorithm.

A problem file is data: it is parsed with :mod:`tomllib` and checked by the
explicit schema below; nothing in it is executed or imported.  Every defect is
reported as one :class:`~mechsynth.errors.UserError` that names the file, the
key (and its line where it can be found) or the CSV line, what was found and
what is allowed.  Loading writes nothing.

Layout
------
::

    [problem]                 # required
    type = "path"             # "path" | "knee" | "biped"   (required)
    mechanism = "fourbar"     # optional: "fourbar" (path), "watt1" (knee), "eightbar" (biped)
    title = "..."             # optional
    # knee / biped: the problem's own settings go here too (see below)

    [units]                   # required
    length = "mm"             # "mm" | "m": every length in the file (and the CSV)
    angle = "deg"             # "deg" | "rad": every angle in the file

    [linkage]                 # path, motion, function; default: the four-bar
    name = "stephenson3"      # a shipped linkage (mechsynth linkages), or
    file = "my_linkage.toml"  #   a description inside this file's folder
    tracked = "P"             # optional: the joint that passes the targets

    [targets]                 # path (required), knee (optional): one of
    points = [[x, y], ...]    #   inline points, or
    csv = "points.csv"        #   a CSV file inside this file's folder (at most MAX_TARGETS rows)
    closed = "auto"           # path: "auto" | true | false

    [timing]                  # path only; default mode "free"
    mode = "free"             # "free" | "absolute" | "increments"
    variables = "increments"  # free: "increments" | "angles" (crank-angle variables) |
                              # "solved" (path: each target's input solved per design) |
                              # "ordered" (path: solved in order within one turn)
    angles = [...]            # absolute: one crank angle per target row
    relative_to = "absolute"  # absolute, increments: "absolute" (from the x axis) |
                              # "ground" (from the ground link, as the literature writes it)
    start = "free"            # increments: a number or "free" (a design variable)
    increments = [...]        # increments: one per consecutive pair of rows …
    step = 30.0               # … or one value repeated

    [constraints]             # path only; every key optional
    grashof = true            # see mechsynth.problems.path
    crank_shortest = true
    full_rotation = false
    order = true
    motion_assembly = true
    transmission = true
    transmission_range = [30, 150]
    circuit = "free"          # 1 | -1 | "free"
    direction = "either"      # "either" | "ccw" | "cw"

    [bounds]                  # path only: [min, max] per variable or group
    lengths = [1, 400]        # r1..r4 (min >= 0); also r1, r2, r3, r4;
    r1 = 120                  #   one number (or min = max) fixes a variable: it leaves the search
    pivot = [-500, 500]       # x0 and y0; also x0, y0
    rcx = [-400, 400]         # also rcy, theta0, theta2 (the absolute crank
                              # angle variables), dtheta2 (all increments),
                              # theta2_1.., dtheta2_2.., theta2_start, sigma,
                              # rotation: any variable of the problem; theta2_2..
                              # (free timing as increments: each input angle, a constraint)

    [algorithm]
    name = "lshade"           # "ga" | "de" | "lshade" (default "lshade")
    seed = 1                  # integer >= 0, optional
    [algorithm.settings]      # keyword settings of the algorithm
    max_evaluations = 200000

    [output]
    dir = "out/path"          # optional, inside this file's folder

Knee and biped files put the problem's keyword settings (those of
:class:`~mechsynth.problems.knee.KneeProblem` /
:class:`~mechsynth.problems.biped.BipedProblem`) in ``[problem]`` next to
``type``; unknown names are rejected against the constructor's signature.  Their
length settings are given in ``[units].length`` and converted to the problem's
own unit (knee: mm, biped: m); angle settings (radian tolerances) in
``[units].angle``; a setting whose name ends in ``_deg`` is in degrees by its
name.

Paths and sizes
---------------
Every path a file names resolves inside the file's own folder (symbolic links
followed); an absolute path or one whose ``..`` leaves the folder is refused by
name unless it lies inside a root the caller allows (``mechsynth run FILE.toml
--allow-root DIR``).  Files larger than :data:`MAX_FILE_BYTES`, more than
:data:`MAX_TARGETS` target points and coordinates beyond :data:`MAX_COORDINATE`
are refused before any work; messages about a file's content echo at most a
short, sanitised excerpt of it.

Motion and function problems
----------------------------
``type = "motion"``: ``[targets]`` rows ``[x, y, angle]`` (a CSV with x, y and
angle columns; ``angle_deg`` in a header names its unit), ``[problem]`` keys
``link`` (the guided link) and ``length_scale``.  ``type = "function"``:
``[targets]`` rows ``[input, output]`` angles, or a ``[function]`` table::

    [function]
    expression = "log10(x)"   # y = f(x): numbers, x, pi, e, + - * / **, sin, log10, ...
    x_range = [1, 10]
    input_range = [0, 90]     # the crank angles x maps onto ([units].angle)
    output_range = [0, 60]    # the output angles f(x) maps onto
    points = 5                # Chebyshev-spaced precision points
    spacing = "chebyshev"     # or "even"

and ``[problem] output = "rocker"`` (the output link); no ``[timing]``.

CSV targets
-----------
Comma-, semicolon- or tab-separated; ``#`` comment lines and blank lines are
skipped.  Either exactly two numeric columns without a header, or a header
naming an ``x`` and a ``y`` column (other columns ignored), optionally with a
unit: ``x_mm``, ``x [m]``, ``x (mm)``; a unit in the header is converted to the
file's length unit.
"""

from __future__ import annotations

import csv
import inspect
import io
import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import import_module, resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import UserError
from .keywords import keyword_parameters
from .problems.base import DesignError, Problem

__all__ = [
    "ANGLE_UNITS",
    "EXAMPLES",
    "LENGTH_UNITS",
    "MECHANISMS",
    "PROBLEM_TYPES",
    "ProblemSpec",
    "example_names",
    "example_text",
    "linkage_example_text",
    "load_problem_file",
    "parse_problem_text",
    "parse_targets_csv",
    "parse_timing",
    "path_problem",
    "read_targets_csv",
    "unit_hint",
]

#: problem types a file may name -> "module:Class".
PROBLEM_TYPES: dict[str, str] = {
    "motion": "mechsynth.problems.motion:MotionProblem",
    "function": "mechsynth.problems.function:FunctionProblem",
    "path": "mechsynth.problems.path:PathProblem",
    "curve": "mechsynth.problems.curve:CurveProblem",
    "knee": "mechsynth.problems.knee:KneeProblem",
    "biped": "mechsynth.problems.biped:BipedProblem",
}
#: problem type -> the mechanism it synthesises (the optional ``[problem].mechanism``).
MECHANISMS: dict[str, str] = {"path": "fourbar", "motion": "fourbar", "function": "fourbar",
                              "curve": "fourbar", "knee": "watt1", "biped": "eightbar"}
#: length unit -> metres per unit.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "mm": 1e-3}
#: angle unit -> radians per unit.
ANGLE_UNITS: dict[str, float] = {"deg": math.pi / 180.0, "rad": 1.0}
#: shipped example files (package data ``mechsynth/examples/NAME.toml``).
EXAMPLES: tuple[str, ...] = ("path", "motion", "function", "curve", "knee", "biped")
#: default algorithm of a file that names none.
DEFAULT_ALGORITHM = "lshade"
#: the most target points a problem takes (inline or CSV): a synthesis problem with
#: free timing has one variable per target, and even prescribed timing gains
#: nothing from more points than a curve's shape needs.
MAX_TARGETS = 1000
#: the largest problem file or CSV read (bytes), checked before reading it.
MAX_FILE_BYTES = 2 * 1024 * 1024
#: the largest coordinate magnitude accepted in targets, in the file's length unit
#: (1 km in millimetres): beyond it a value is a typo or a unit mix-up, and its
#: squares would lose every digit of the problem's own scale.
MAX_COORDINATE = 1e6
#: how many characters of a line from a file that is not a valid targets file an
#: error message may echo (non-printable characters escaped).
EXCERPT_CHARS = 24

#: unit kind of the knee/biped settings converted from the file's units
#: (a problem class may instead declare a ``setting_units`` class attribute).
SETTING_UNITS: dict[str, dict[str, str]] = {
    "knee": {
        "length_max": "length",
        "pivot_box": "length",
        "grashof_margin": "length",
        "flexion_tol": "angle",
    },
    "biped": {
        "length_max": "length",
        "step_length": "length",
        "swing_height": "length",
        "y_ini": "length",
        "morphology_floor": "length",
    },
}

_PATH_SWITCHES = (
    "grashof",
    "crank_shortest",
    "full_rotation",
    "order",
    "motion_assembly",
    "transmission",
)


# =============================================================== the spec
@dataclass(frozen=True)
class ProblemSpec:
    """A validated problem file: the problem, the algorithm to run, the seed.

    Attributes
    ----------
    problem : Problem
        The problem instance (lengths in ``problem.length_unit``).
    algorithm : str
        Registered algorithm name (``"ga"``, ``"de"``, ``"lshade"``).
    algorithm_settings : dict
        Keyword settings of the algorithm (already validated by instantiating it).
    seed : int or None
        Seed of the run (``None``: the caller chooses).
    out_dir : Path or None
        Output folder (resolved against the file's folder), if the file names one.
    source : Path or None
        The file that was read (``None`` for text parsed directly).
    problem_type : str
        ``"path"``, ``"knee"`` or ``"biped"``.
    problem_settings : dict
        The keyword settings the problem was built with (internal units).
    title : str or None
        The file's ``[problem].title``.
    """

    problem: Problem
    algorithm: str
    algorithm_settings: dict[str, Any]
    seed: int | None
    out_dir: Path | None
    source: Path | None
    problem_type: str = "path"
    problem_settings: dict[str, Any] = field(default_factory=dict)
    title: str | None = None

    def make_algorithm(self) -> Any:
        """A fresh algorithm instance with :attr:`algorithm_settings`."""
        from .algorithms import get_algorithm

        return get_algorithm(self.algorithm, **self.algorithm_settings)


# ============================================================ error helper
class _Ctx:
    """Where we are (file name and text) and how to say what is wrong."""

    def __init__(self, source: str, text: str = "",
                 allowed_roots: Sequence[str | Path] = ()) -> None:
        self.source = source
        self.lines = text.splitlines()
        self.allowed_roots = tuple(Path(r).resolve() for r in allowed_roots)

    def line_of(self, path: Sequence[str]) -> int | None:
        """Best-effort 1-based line of the key ``path`` (``("bounds", "r1")``)."""
        if not path or not self.lines:
            return None
        header = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")

        def keyre(k: str) -> re.Pattern[str]:
            q = re.escape(k)
            return re.compile(rf"^\s*(?:{q}|\"{q}\"|'{q}')\s*(?:=|\.)")

        # deepest table header that is a prefix of path, then the remaining key
        for depth in range(len(path), 0, -1):
            name = ".".join(path[:depth])
            for i, ln in enumerate(self.lines):
                m = header.match(ln)
                if m and re.sub(r"\s+", "", m.group(1).replace('"', "")) == name:
                    if depth == len(path):
                        return i + 1
                    rx = keyre(path[depth])
                    for j in range(i + 1, len(self.lines)):
                        if header.match(self.lines[j]):
                            break
                        if rx.match(self.lines[j]):
                            return j + 1
                    return i + 1
        rx = keyre(path[0])
        for i, ln in enumerate(self.lines):
            if header.match(ln):
                break
            if rx.match(ln):
                return i + 1
        return None

    def fail(
        self,
        path: Sequence[str],
        what: str,
        found: Any = None,
        allowed: str | None = None,
        *,
        show_found: bool = True,
    ) -> UserError:
        where = _where(path)
        line = self.line_of(path)
        loc = f"{self.source}: {where}" if where else self.source
        if line is not None:
            loc += f" (line {line})"
        msg = f"{loc}: {what}"
        if show_found:
            msg += f"; found {_show(found)}"
        if allowed:
            msg += f"; allowed: {allowed}"
        return UserError(msg)


def contained_path(ctx: _Ctx, path: Sequence[str], name: str, base: Path, what: str) -> Path:
    """A path named by a problem file, resolved inside the file's folder.

    Relative names resolve against ``base`` (the problem file's folder).  The
    resolved path (symbolic links followed) must lie inside ``base`` or inside one
    of the explicitly allowed roots (``--allow-root``); anything else, an absolute
    path or ``..`` that leaves the folder, is refused by name before it is opened.
    """
    base_r = base.resolve()
    target = (base / name).resolve()  # an absolute name replaces base
    roots = (base_r, *ctx.allowed_roots)
    if not any(target == r or target.is_relative_to(r) for r in roots):
        allowed = f"a {what} inside {base_r}"
        if ctx.allowed_roots:
            allowed += " or inside " + ", ".join(map(str, ctx.allowed_roots))
        else:
            allowed += " (or name another folder with --allow-root DIR)"
        raise ctx.fail(path, f"the {what} lies outside the problem file's folder", name, allowed)
    return base / name if not Path(name).is_absolute() else Path(name)


def _key(k: str) -> str:
    """A key as TOML would write it: bare if it can be, else quoted and escaped."""
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _where(path: Sequence[str]) -> str:
    if not path:
        return ""
    if len(path) == 1:
        return f"[{_key(path[0])}]"
    return f"[{'.'.join(map(_key, path[:-1]))}] key '{_key(path[-1])}'"


def _show(v: Any) -> str:
    if isinstance(v, dict):
        s = "a table {" + ", ".join(map(str, list(v)[:6])) + (", …}" if len(v) > 6 else "}")
        return s
    if isinstance(v, list):
        s = repr(v)
        return f"a list {s if len(s) <= 60 else s[:57] + '...'}"
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def excerpt(text: str, limit: int = EXCERPT_CHARS) -> str:
    """A short, printable excerpt of a line read from a file, quoted.

    Messages about a file that may not be what the user meant to pass (a CSV
    that is some other file) echo no more than ``limit`` characters of it, with
    control and other non-printable characters escaped.
    """
    clean = "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)
    if len(clean) > limit:
        clean = clean[: limit - 1] + "…"
    return repr(clean)


def _type_name(v: Any) -> str:
    return {
        bool: "boolean",
        int: "integer",
        float: "float",
        str: "string",
        list: "array",
        dict: "table",
    }.get(type(v), type(v).__name__)


# ========================================================== value checks
def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _table(ctx: _Ctx, v: Any, path: Sequence[str]) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ctx.fail(path, f"expected a table, got a {_type_name(v)}", v, "a TOML table")
    return v


def _keys(
    ctx: _Ctx,
    tbl: Mapping[str, Any],
    path: Sequence[str],
    allowed: Sequence[str],
    required: Sequence[str] = (),
) -> None:
    for k in tbl:
        if k not in allowed:
            raise ctx.fail(
                (*path, k),
                "unknown key",
                k,
                ", ".join(allowed) if allowed else "no keys here",
            )
    for k in required:
        if k not in tbl:
            raise ctx.fail(
                path, f"missing required key '{k}'", list(tbl), ", ".join(allowed), show_found=False
            )


def _number(ctx: _Ctx, v: Any, path: Sequence[str], what: str = "a number") -> float:
    if not _is_num(v):
        raise ctx.fail(path, f"expected {what}, got a {_type_name(v)}", v, what)
    x = float(v)
    if not math.isfinite(x):
        raise ctx.fail(path, "the number must be finite", v, what)
    return x


def _integer(ctx: _Ctx, v: Any, path: Sequence[str], low: int | None = None) -> int:
    allowed = "an integer" + (f" >= {low}" if low is not None else "")
    if isinstance(v, bool) or not isinstance(v, int):
        raise ctx.fail(path, f"expected an integer, got a {_type_name(v)}", v, allowed)
    if low is not None and v < low:
        raise ctx.fail(path, f"the integer is below {low}", v, allowed)
    return int(v)


def _boolean(ctx: _Ctx, v: Any, path: Sequence[str]) -> bool:
    if not isinstance(v, bool):
        raise ctx.fail(path, f"expected true or false, got a {_type_name(v)}", v, "true, false")
    return v


def _choice(ctx: _Ctx, v: Any, path: Sequence[str], choices: Sequence[Any]) -> Any:
    allowed = ", ".join(repr(c) if isinstance(c, str) else str(c) for c in choices)
    ok = any(type(v) is type(c) and v == c for c in choices)
    if not ok:
        raise ctx.fail(path, "not an allowed value", v, allowed)
    return v


def _string(ctx: _Ctx, v: Any, path: Sequence[str]) -> str:
    if not isinstance(v, str):
        raise ctx.fail(path, f"expected a string, got a {_type_name(v)}", v, "a string")
    return v


def _numbers(
    ctx: _Ctx, v: Any, path: Sequence[str], n: int | None = None, what: str = "numbers"
) -> list[float]:
    allowed = f"an array of {n} {what}" if n is not None else f"an array of {what}"
    if not isinstance(v, list):
        raise ctx.fail(path, f"expected an array, got a {_type_name(v)}", v, allowed)
    out = []
    for i, e in enumerate(v):
        if not _is_num(e):
            raise ctx.fail(path, f"element {i + 1} is a {_type_name(e)}, not a number", e, allowed)
        if not math.isfinite(float(e)):
            raise ctx.fail(path, f"element {i + 1} is not finite", e, allowed)
        out.append(float(e))
    if n is not None and len(out) != n:
        raise ctx.fail(path, f"expected {n} values, got {len(out)}", v, allowed)
    return out


def _interval(ctx: _Ctx, v: Any, path: Sequence[str], positive: bool = False,
              allow_fixed: bool = False) -> list[float]:
    """``[min, max]``; with ``allow_fixed`` also one number or ``min = max`` (a fixed
    variable); ``positive``: a length's bounds, ``min >= 0`` (a fixed one > 0)."""
    allowed = ("[min, max] numbers with min < max" + (" (or one number, or min = max, to fix "
               "the variable)" if allow_fixed else "") + (" and min >= 0" if positive else ""))
    if allow_fixed and isinstance(v, int | float) and not isinstance(v, bool):
        v = [v, v]
    lo, hi = _numbers(ctx, v, path, 2)
    if not (lo < hi or (allow_fixed and lo == hi)):
        raise ctx.fail(path, f"min {lo:g} is not below max {hi:g}", v, allowed)
    if positive and (lo < 0.0 or (lo == hi and lo <= 0.0)):
        raise ctx.fail(path, f"a length bound must not be negative (a fixed length positive), "
                       f"min is {lo:g}", v, allowed)
    if max(abs(lo), abs(hi)) > MAX_COORDINATE:
        raise ctx.fail(path, "a bound is out of range", v,
                       f"{allowed}, each of magnitude <= {MAX_COORDINATE:g}")
    return [lo, hi]


def _first_duplicate(pts: NDArray[np.float64]) -> int | None:
    """Index k of the first point equal to point k + 1 (relative 1e-12), or None."""
    if pts.shape[0] < 2:
        return None
    size = float(np.ptp(pts[:, 0]) + np.ptp(pts[:, 1]))
    tol = 1e-12 * size if math.isfinite(size) else 0.0
    same = np.all(np.abs(np.diff(pts, axis=0)) <= tol, axis=1)
    return int(np.argmax(same)) if np.any(same) else None


def check_points(ctx: _Ctx, pts: NDArray[np.float64], path: Sequence[str], min_points: int) -> None:
    """Count and consecutive-duplicate checks on inline target points (N, 2)."""
    n = pts.shape[0]
    if n < min_points:
        raise ctx.fail(
            path,
            f"too few target points: the problem needs at least {min_points}",
            n,
            f">= {min_points} points",
        )
    k = _first_duplicate(pts)
    if k is not None:
        raise ctx.fail(
            path,
            f"points {k + 1} and {k + 2} coincide (consecutive duplicates)",
            pts[k].tolist(),
            "distinct consecutive points",
        )


# ================================================================= CSV
_UNIT_RX = re.compile(
    r"^\s*(?P<name>[A-Za-z]+)\s*(?:[_ ]\s*(?P<u1>mm|ms|m|s|deg|rad)|"
    r"\[\s*(?P<u2>mm|ms|m|s|deg|rad)\s*\]|\(\s*(?P<u3>mm|ms|m|s|deg|rad)\s*\))?\s*$",
    re.IGNORECASE,
)
#: the unit kind of a CSV column, by its name.
_COLUMN_KINDS = {"x": "length", "y": "length", "angle": "angle", "input": "angle",
                 "output": "angle", "tol": "length", "t": "time"}
#: time unit -> seconds per unit (a timed trajectory's ``t`` column).
TIME_UNITS: dict[str, float] = {"s": 1.0, "ms": 1e-3}
#: the units each kind of column may name.
_KIND_UNITS = {"length": LENGTH_UNITS, "angle": ANGLE_UNITS, "time": TIME_UNITS}


def _header_col(cell: str) -> tuple[str, str | None] | None:
    m = _UNIT_RX.match(cell)
    if not m:
        return None
    unit = m.group("u1") or m.group("u2") or m.group("u3")
    return m.group("name").lower(), unit.lower() if unit else None


def _parse_float(cell: str) -> float | None:
    s = cell.strip()
    if not s:
        return None
    try:
        return float(s)
    except ValueError:
        return None


def parse_columns_csv(
    text: str, names: Sequence[str], *, units: Mapping[str, str], source: str = "<csv>",
    min_points: int = 1, max_abs: Mapping[str, float] | None = None,
) -> NDArray[np.float64]:
    """Parse CSV text of named numeric columns (see :func:`_parse_columns`)."""
    return _parse_columns(text, names, units=units, source=source, min_points=min_points,
                          max_abs=max_abs)[0]


def _parse_columns(
    text: str, names: Sequence[str], *, units: Mapping[str, str], source: str = "<csv>",
    min_points: int = 1, max_abs: Mapping[str, float] | None = None,
    optional: Sequence[str] = (),
) -> tuple[NDArray[np.float64], list[int], list[str]]:
    """Parse CSV text of named numeric columns into an array ``(N, len(names) + p)``.

    Either exactly ``len(names)`` numeric columns without a header, or a header
    naming each of ``names`` once (other columns ignored), optionally with a
    unit (``x_mm``, ``angle [deg]``, ``input (rad)``, ``t_ms``) that is
    converted to the column's unit in ``units`` (lengths "m"/"mm", angles
    "deg"/"rad", times "s"/"ms").  Columns of ``optional`` that the header names
    follow, in that order (their names are the third value returned).  At most
    :data:`MAX_TARGETS` rows; every value finite and within ``max_abs``.

    Raises
    ------
    UserError
        On a bad header, a missing, non-numeric, non-finite or out-of-range
        value, or too few or too many rows (the message gives the CSV line and a
        short, sanitised excerpt).
    """
    k = len(names)

    def fail(line: int, what: str, found: Any, allowed: str) -> UserError:
        shown = excerpt(found) if isinstance(found, str) else _show(found)
        return UserError(f"{source} line {line}: {what}; found {shown}; allowed: {allowed}")

    text = text.removeprefix("\ufeff")
    if "\x00" in text:
        raise UserError(f"{source}: contains NUL bytes; allowed: CSV text of "
                        f"{', '.join(names)} numbers")
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())]
    body = [(i, ln) for i, ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise UserError(f"{source}: no data rows; allowed: rows of {', '.join(names)} numbers")
    first_no, first = body[0]
    delim = ","
    for d in (",", ";", "\t"):
        if d in first:
            delim = d
            break
    else:
        if len(first.split()) >= 2:
            delim = " "

    def cells(line: str) -> list[str]:
        if delim == " ":
            return line.split()
        try:
            return next(csv.reader(io.StringIO(line), delimiter=delim))
        except (csv.Error, StopIteration):
            return [line]

    head = cells(first)
    numeric = [_parse_float(c) for c in head]
    idx = list(range(k))
    src_units: list[str | None] = [None] * k
    present: list[str] = []
    rows = body
    has_header = not all(v is not None for v in numeric)
    header_eg = ",".join(names)
    if not has_header:
        if len(head) != k:
            raise fail(first_no, f"expected {k} columns ({', '.join(names)}) without a header, "
                       f"got {len(head)}", first, f"{header_eg} rows, or a header naming them")
    else:
        cols = [_header_col(c) for c in head]
        found = [c[0] if c else None for c in cols]
        if any(found.count(n) != 1 for n in names):
            raise fail(first_no, f"the header does not name one {' and one '.join(names)} "
                       "column", first, f"a header such as '{header_eg}' (units like "
                       f"'{names[0]}_mm' or 'angle_deg'), or no header")
        present = [o for o in optional if o not in names and found.count(o) == 1]
        names = [*names, *present]
        k = len(names)
        src_units = [None] * k
        idx = [found.index(n) for n in names]
        for j, n in enumerate(names):
            u = cols[idx[j]][1]  # type: ignore[index]
            kind = _COLUMN_KINDS.get(n, "length")
            if u is not None and u not in _KIND_UNITS[kind]:
                raise fail(first_no, f"column {n!r} has the unit {u!r}", first,
                           "mm or m for lengths (x, y, tol), deg or rad for angles, s or ms "
                           "for times (t)")
            src_units[j] = u
        kinds = {_COLUMN_KINDS.get(n, "length") for n in names}
        for kind in kinds:
            us = {src_units[j] for j, n in enumerate(names)
                  if _COLUMN_KINDS.get(n, "length") == kind and src_units[j] is not None}
            if len(us) > 1:
                what = "x and y columns" if kind == "length" else "angle columns"
                raise fail(first_no, f"{what} have different units", first, "one unit")
        rows = body[1:]
    if len(rows) > MAX_TARGETS:
        raise UserError(
            f"{source}: {len(rows)} target rows; allowed: at most {MAX_TARGETS} "
            "(thin the points, e.g. every k-th row)"
        )
    out = np.empty((len(rows), k))
    limits = max_abs or {}
    for r, (no, ln) in enumerate(rows):
        c = cells(ln)
        if (has_header and len(c) != len(head)) or (not has_header and len(c) != k):
            raise fail(no, f"expected {len(head) if has_header else k} columns, got {len(c)}",
                       ln, "one value per column of the header" if has_header
                       else f"{', '.join(names)} per row")
        for j, col in enumerate(names):
            sv = c[idx[j]].strip()
            if not sv:
                raise fail(no, f"missing {col} value", ln, "finite numbers")
            v = _parse_float(sv)
            if v is None:
                raise fail(no, f"non-numeric {col} value", sv, "finite numbers")
            if not math.isfinite(v):
                raise fail(no, f"{col} value is not finite", sv, "finite numbers")
            lim = limits.get(col, MAX_COORDINATE)
            if abs(v) > lim:
                raise fail(no, f"{col} value is out of range", sv,
                           f"|{col}| <= {lim:g} (in the file's unit)")
            out[r, j] = v
    for j, col in enumerate(names):
        u = src_units[j]
        want = units.get(col)
        if u is not None and want is not None and u != want:
            table = _KIND_UNITS[_COLUMN_KINDS.get(col, "length")]
            out[:, j] *= table[u] / table[want]
    if out.shape[0] < min_points:
        raise UserError(
            f"{source}: too few target points: the problem needs at least {min_points}; "
            f"found {out.shape[0]}; allowed: >= {min_points} rows"
        )
    return out, [no for no, _ in rows], present


def parse_targets_csv(
    text: str, *, unit: str = "m", source: str = "<csv>", min_points: int = 1
) -> NDArray[np.float64]:
    """Parse CSV text of target points into an array ``(N, 2)`` in ``unit``.

    Raises
    ------
    UserError
        On a bad header, a missing, non-numeric, NaN or infinite value, too few
        points or consecutive duplicates (the message gives the CSV line).
    """
    if unit not in LENGTH_UNITS:
        raise UserError(f"{source}: unknown length unit {unit!r}; allowed: mm, m")
    pts, line_nos, _ = _parse_columns(text, ("x", "y"), units={"x": unit, "y": unit},
                                      source=source, min_points=min_points)
    k = _first_duplicate(pts)
    if k is not None:
        raise UserError(
            f"{source} line {line_nos[k + 1]}: the point repeats the one on line "
            f"{line_nos[k]} (consecutive duplicates); found "
            f"{excerpt(f'{pts[k + 1, 0]:g},{pts[k + 1, 1]:g}')}; allowed: distinct "
            "consecutive points"
        )
    return pts


def parse_path_csv(
    text: str, *, unit: str = "m", source: str = "<csv>", min_points: int = 1
) -> tuple[NDArray[np.float64], dict[str, NDArray[np.float64]]]:
    """Target points ``(N, 2)`` in ``unit`` and the optional columns a header names.

    ``tol`` (a length, in the file's length unit or its own: ``tol_mm``): each
    point's tolerance radius, >= 0.  ``t`` (seconds, or ``t_ms``): the time of
    each point of a timed trajectory, strictly increasing (a repeated time is a
    duplicate sample).  The points are checked as :func:`parse_targets_csv` does.

    Raises
    ------
    UserError
        On any invalid value, with the CSV line.
    """
    if unit not in LENGTH_UNITS:
        raise UserError(f"{source}: unknown length unit {unit!r}; allowed: mm, m")
    arr, line_nos, present = _parse_columns(
        text, ("x", "y"), units={"x": unit, "y": unit, "tol": unit, "t": "s"},
        source=source, min_points=min_points, optional=("tol", "t"))
    pts = arr[:, :2].copy()
    extras = {name: arr[:, 2 + j].copy() for j, name in enumerate(present)}
    if "tol" in extras:
        bad = np.flatnonzero(extras["tol"] < 0.0)
        if bad.size:
            i = int(bad[0])
            v = float(extras["tol"][i])
            raise UserError(f"{source} line {line_nos[i]}: a negative tolerance; found "
                            f"{excerpt(f'{v:g}')}; allowed: tol >= 0")
    if "t" in extras:
        dt = np.diff(extras["t"])
        if np.any(dt <= 0.0):
            i = int(np.argmax(dt <= 0.0)) + 1
            what = ("repeats the time of" if dt[i - 1] == 0.0 else "comes before the time of")
            v = float(extras["t"][i])
            raise UserError(f"{source} line {line_nos[i]}: the sample's time {what} line "
                            f"{line_nos[i - 1]} (a duplicate or reordered sample); found "
                            f"{excerpt(f'{v:g}')}; allowed: strictly increasing t")
    k = _first_duplicate(pts)
    if k is not None and "t" not in extras:
        raise UserError(
            f"{source} line {line_nos[k + 1]}: the point repeats the one on line "
            f"{line_nos[k]} (consecutive duplicates); found "
            f"{excerpt(f'{pts[k + 1, 0]:g},{pts[k + 1, 1]:g}')}; allowed: distinct "
            "consecutive points"
        )
    return pts, extras


def timed_timing(t: NDArray[np.float64], *, closed: bool, repeated: bool,
                 period: float | None = None) -> tuple[dict[str, Any], float]:
    """The prescribed timing of a timed trajectory at constant crank speed, and its period.

    The crank turns ``2π (t_k − t_1) / period`` from the first sample; the start
    angle is a design variable.  ``period`` defaults to the trajectory's own:
    ``t_N − t_1`` when the last sample repeats the first (``repeated``), else
    ``t_N − t_1`` plus the median sample step (the samples cover one cycle).

    Raises
    ------
    UserError
        On a period shorter than the samples span (more than one turn).
    """
    span = float(t[-1] - t[0])
    if period is None:
        period = span if repeated else span + float(np.median(np.diff(t)))
    if not (math.isfinite(period) and period > 0.0):
        raise UserError(f"timed trajectory: the period must be a positive number, got {period}")
    if span > period * (1 + 1e-12) or (closed and not repeated and span >= period):
        raise UserError(f"timed trajectory: the samples span {span:g} s, more than one crank "
                        f"turn of the period {period:g} s; allowed: a period >= the span"
                        + ("" if repeated else " plus one step for a closed cycle"))
    inc = (2.0 * math.pi * np.diff(t) / period).tolist()
    return {"start": None, "increments": inc}, float(period)


def read_targets_csv(
    path: str | Path, unit: str = "m", *, min_points: int = 1
) -> NDArray[np.float64]:
    """Read target points ``(N, 2)`` from a CSV file, in ``unit`` (see the module docstring).

    Raises
    ------
    UserError
        If the file cannot be read or its content is invalid.
    """
    p = Path(path)
    text = _read_text(p, "CSV file")
    return parse_targets_csv(text, unit=unit, source=str(p), min_points=min_points)


def _read_text(p: Path, what: str, max_bytes: int = MAX_FILE_BYTES) -> str:
    try:
        size = p.stat().st_size
    except FileNotFoundError:
        raise UserError(f"{p}: {what} not found") from None
    except OSError as e:
        raise UserError(f"{p}: cannot read the {what}: {e.strerror or e}") from None
    if p.is_file() and size > max_bytes:
        raise UserError(
            f"{p}: the {what} is {size / 1e6:.1f} MB; allowed: at most "
            f"{max_bytes / 1e6:.1f} MB ({MAX_TARGETS} target points at most)"
        )
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise UserError(f"{p}: {what} not found") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a folder, not a {what}") from None
    except OSError as e:
        raise UserError(f"{p}: cannot read the {what}: {e.strerror or e}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise UserError(
            f"{p}: not UTF-8 text (invalid byte at offset {e.start}); allowed: a UTF-8 {what}"
        ) from None


# ================================================================ timing
def parse_timing(
    text: str | None, *, angle_unit: str = "deg", n_rows: int | None = None
) -> dict[str, Any] | None:
    """Parse a command-line timing option into the problem's ``timing`` setting.

    Forms (angles in ``angle_unit``; items separated by ``;``):

    * ``free`` (or empty): crank angles are design variables (returns ``None``);
    * ``angles=A1,A2,...``: absolute crank angles, one per target row;
    * ``increments=D1,D2,...`` with optional ``start=S`` (``start=free``, the
      default, makes the start a design variable);
    * ``step=D`` with optional ``start=S``: equal increments (needs ``n_rows``);
    * any prescribed form with ``relative_to=ground``: angles measured from the
      ground link instead of the x axis.

    Raises
    ------
    UserError
        On any other form.
    """
    if angle_unit not in ANGLE_UNITS:
        raise UserError(f"--timing: unknown angle unit {angle_unit!r}; allowed: deg, rad")
    allowed = ("free | angles=A1,A2,... | [start=S;]increments=D1,D2,... | [start=S;]step=D, "
               "each with an optional ;relative_to=ground")
    if text is None or not text.strip() or text.strip().lower() == "free":
        return None
    k = ANGLE_UNITS[angle_unit]
    items: dict[str, str] = {}
    for part in text.split(";"):
        if not part.strip():
            continue
        key, sep, val = part.partition("=")
        key = key.strip().lower()
        if not sep or key not in ("angles", "increments", "start", "step", "relative_to") or (
                key in items):
            raise UserError(f"--timing: cannot read {part.strip()!r}; allowed: {allowed}")
        items[key] = val.strip()

    def nums(key: str) -> list[float]:
        out = []
        for s in items[key].split(","):
            v = _parse_float(s)
            if v is None or not math.isfinite(v):
                raise UserError(
                    f"--timing: {key} value {s.strip()!r} is not a finite number; "
                    f"allowed: {allowed}"
                )
            out.append(v * k)
        return out

    rel = items.pop("relative_to", "absolute").lower()
    if rel not in ("absolute", "ground"):
        raise UserError(f"--timing: relative_to must be absolute or ground, got {rel!r}")
    extra = {"relative_to": "ground"} if rel == "ground" else {}
    keys = set(items)
    if keys == {"angles"}:
        return {"angles": nums("angles"), **extra}
    if keys in ({"increments"}, {"increments", "start"}, {"step"}, {"step", "start"}):
        start: float | None = None
        if "start" in items and items["start"].lower() != "free":
            (start,) = nums("start") if "," not in items["start"] else (None,)
            if start is None:
                raise UserError(f"--timing: start takes one value; allowed: {allowed}")
        if "step" in items:
            step = nums("step")
            if len(step) != 1:
                raise UserError(f"--timing: step takes one value; allowed: {allowed}")
            if n_rows is None:
                raise UserError("--timing: step=D needs the number of targets")
            inc = [step[0]] * (n_rows - 1)
        else:
            inc = nums("increments")
        return {"start": start, "increments": inc, **extra}
    raise UserError(f"--timing: cannot combine {', '.join(sorted(keys))}; allowed: {allowed}")


# ============================================================ problem types
def _problem_class(name: str) -> type[Problem]:
    from .problems import PROBLEMS  # the package registry wins once it lists the type

    mod, cls = PROBLEMS.get(name, PROBLEM_TYPES[name]).split(":")
    return getattr(import_module(mod), cls)


def _algorithm_names() -> list[str]:
    from .algorithms import ALGORITHMS

    return sorted(ALGORITHMS)


def _check_by_default(ctx: _Ctx, v: Any, path: Sequence[str], default: Any) -> Any:
    """Type check of a passed-through setting from the type of its default value."""
    if default is inspect.Parameter.empty or default is None:
        if isinstance(v, dict | list | str | bool | int | float):
            return v
        raise ctx.fail(
            path,
            f"unsupported value type {_type_name(v)}",
            v,
            "numbers, strings, booleans, arrays, tables",
        )
    if isinstance(default, bool):
        return _boolean(ctx, v, path)
    if isinstance(default, int):
        if _is_num(v) and isinstance(v, int):
            return v
        raise ctx.fail(path, f"expected an integer, got a {_type_name(v)}", v, "an integer")
    if isinstance(default, float):
        return _number(ctx, v, path)
    if isinstance(default, str):
        return _string(ctx, v, path)
    if isinstance(default, tuple | list):
        if not isinstance(v, list):
            raise ctx.fail(
                path,
                f"expected an array, got a {_type_name(v)}",
                v,
                f"an array like {list(default)}",
            )
        if all(_is_num(d) for d in default):
            return _numbers(ctx, v, path, len(default) if default else None)
        return v
    if isinstance(default, Mapping):
        return _table(ctx, v, path)
    return v


def _convert_kind(kind: str, x: Any, length: float, angle: float) -> Any:
    """Scale a number (or list of numbers) of unit ``kind`` by the given factors."""
    k = length if kind == "length" else angle if kind == "angle" else 1.0
    if isinstance(x, list):
        return [_convert_kind(kind, e, length, angle) for e in x]
    if _is_num(x):
        return float(x) * k
    return x


_CAUGHT = (ValueError, TypeError, DesignError, KeyError, IndexError, ArithmeticError)


# ====================================================== the file parser
def parse_problem_text(
    text: str,
    *,
    source: str = "<problem file>",
    base_dir: str | Path | None = None,
    allowed_roots: Sequence[str | Path] = (),
) -> ProblemSpec:
    """Parse and validate problem-file text (relative paths resolved in ``base_dir``).

    Every path the text names (``[targets].csv``, ``[output].dir``) must resolve
    inside ``base_dir`` (default: the current folder) or one of ``allowed_roots``.

    Raises
    ------
    UserError
        On the first defect found (see the module docstring).
    """
    ctx = _Ctx(source, text, allowed_roots)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        where = f" (line {m.group(1)}, column {m.group(2)})" if m else ""
        what = re.sub(r"\s*\(at [^)]*\)\s*$", "", msg)
        if not m and "end of document" in msg:
            where = f" (at the end, line {max(len(ctx.lines), 1)})"
        raise UserError(f"{source}{where}: TOML syntax error: {what}; allowed: TOML 1.0") from None
    except RecursionError:
        raise UserError(f"{source}: TOML nested too deeply; allowed: TOML 1.0") from None
    except ValueError as e:  # e.g. a lone surrogate
        raise UserError(f"{source}: cannot read TOML: {e}") from None
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    return _build(ctx, data, base)


def load_problem_file(path: str | Path, allowed_roots: Sequence[str | Path] = ()) -> ProblemSpec:
    """Read, validate and build a problem file (``mechsynth run FILE.toml``).

    Paths in the file resolve inside the file's folder (or ``allowed_roots``).

    Raises
    ------
    UserError
        If the file cannot be read or any part of it is invalid; nothing is written.
    """
    p = Path(path)
    text = _read_text(p, "problem file")
    spec = parse_problem_text(text, source=str(p), base_dir=p.parent,
                              allowed_roots=allowed_roots)
    return replace(spec, source=p)


_TOP_KEYS = (
    "problem",
    "units",
    "linkage",
    "targets",
    "function",
    "timing",
    "constraints",
    "bounds",
    "algorithm",
    "output",
)


def _build(ctx: _Ctx, data: dict[str, Any], base: Path) -> ProblemSpec:
    _keys(ctx, data, (), _TOP_KEYS, ("problem", "units"))
    prob = _table(ctx, data["problem"], ("problem",))
    if "type" not in prob:
        raise ctx.fail(
            ("problem",),
            "missing required key 'type'",
            None,
            ", ".join(map(repr, PROBLEM_TYPES)),
            show_found=False,
        )
    ptype = _choice(ctx, prob["type"], ("problem", "type"), tuple(PROBLEM_TYPES))
    if "mechanism" in prob and not (ptype == "path" and "linkage" in data):
        mech = _choice(ctx, prob["mechanism"], ("problem", "mechanism"), tuple(MECHANISMS.values()))
        if mech != MECHANISMS[ptype]:
            raise ctx.fail(
                ("problem", "mechanism"),
                f"problem type {ptype!r} synthesises a {MECHANISMS[ptype]!r} mechanism",
                mech,
                repr(MECHANISMS[ptype]),
            )
    title = None
    if "title" in prob:
        title = _string(ctx, prob["title"], ("problem", "title"))

    units = _table(ctx, data["units"], ("units",))
    _keys(ctx, units, ("units",), ("length", "angle"), ("length", "angle"))
    lunit = _choice(ctx, units["length"], ("units", "length"), tuple(LENGTH_UNITS))
    aunit = _choice(ctx, units["angle"], ("units", "angle"), tuple(ANGLE_UNITS))

    try:
        cls = _problem_class(ptype)
    except ImportError as e:  # pragma: no cover - a broken installation
        raise UserError(f"{ctx.source}: problem type {ptype!r} is not available: {e}") from None

    if ptype == "path":
        settings = _path_settings(ctx, data, prob, lunit, aunit, base, cls)
    elif ptype in ("motion", "function", "curve"):
        settings = _path_settings(ctx, data, prob, lunit, aunit, base, cls, ptype)
    else:
        settings = _generic_settings(ctx, data, prob, ptype, lunit, aunit, base, cls)
    try:
        problem = cls(**settings)
    except _CAUGHT as e:
        raise UserError(f"{ctx.source}: invalid problem settings for type {ptype!r}: {e}") from None

    alg_name, alg_settings, seed = _algorithm_section(ctx, data.get("algorithm", {}))
    out_dir = None
    if "output" in data:
        out = _table(ctx, data["output"], ("output",))
        _keys(ctx, out, ("output",), ("dir",))
        if "dir" in out:
            d = _string(ctx, out["dir"], ("output", "dir"))
            if not d.strip() or "\x00" in d:
                raise ctx.fail(
                    ("output", "dir"), "empty or invalid folder name", d, "a folder path"
                )
            out_dir = contained_path(ctx, ("output", "dir"), d, base, "output folder")
    return ProblemSpec(
        problem=problem,
        algorithm=alg_name,
        algorithm_settings=alg_settings,
        seed=seed,
        out_dir=out_dir,
        source=None,
        problem_type=ptype,
        problem_settings=settings,
        title=title,
    )


#: the target columns of each task type, and their unit kinds.
TASK_COLUMNS: dict[str, tuple[str, ...]] = {
    "path": ("x", "y"), "knee": ("x", "y"), "motion": ("x", "y", "angle"),
    "function": ("input", "output"), "curve": ("x", "y"),
}


def _targets_section(
    ctx: _Ctx,
    data: dict[str, Any],
    lunit: str,
    base: Path,
    min_points: int,
    extra_keys: Sequence[str] = (),
    columns: Sequence[str] = ("x", "y"),
    aunit: str = "deg",
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    """``[targets]``: inline rows or a CSV of ``columns``; lengths in ``lunit``, angles in rad."""
    tg = _table(ctx, data["targets"], ("targets",))
    svg_ok = tuple(columns) == ("x", "y")
    _keys(ctx, tg, ("targets",), ("points", "csv", *(("svg", "svg_id", "svg_points")
                                                     if svg_ok else ()), *extra_keys))
    if "svg" in tg:
        if "points" in tg or "csv" in tg:
            raise ctx.fail(("targets",), "give exactly one of 'points', 'csv' and 'svg'",
                           list(tg), 'points = [...], csv = "file.csv" or svg = "drawing.svg"',
                           show_found=False)
        from .svgtargets import read_svg_targets

        name = _string(ctx, tg["svg"], ("targets", "svg"))
        p = contained_path(ctx, ("targets", "svg"), name, base, "SVG drawing")
        sid = _string(ctx, tg["svg_id"], ("targets", "svg_id")) if "svg_id" in tg else None
        n = _integer(ctx, tg.get("svg_points", 200 if min_points <= 2 else 12),
                     ("targets", "svg_points"), 3)
        pts, closed = read_svg_targets(p, n=n, unit=lunit, element_id=sid)
        if "closed" not in tg:
            tg = {**tg, "closed": bool(closed)}
        return pts, tg
    if "svg_id" in tg or "svg_points" in tg:
        raise ctx.fail(("targets",), "svg_id and svg_points go with svg = \"drawing.svg\"",
                       list(tg), 'svg = "drawing.svg"', show_found=False)
    k = len(columns)
    row_eg = "[" + ", ".join(columns) + "]"
    what_row = "an [x, y] pair" if k == 2 and tuple(columns) == ("x", "y") else f"a {row_eg} row"
    if ("points" in tg) == ("csv" in tg):
        raise ctx.fail(
            ("targets",),
            "give exactly one of 'points' and 'csv'",
            list(tg),
            f'points = [{row_eg}, ...] or csv = "file.csv"',
            show_found=False,
        )
    angles = [j for j, c in enumerate(columns) if _COLUMN_KINDS.get(c) == "angle"]
    if "points" in tg:
        raw = tg["points"]
        path = ("targets", "points")
        allowed = ("an array of [x, y] number pairs" if what_row.endswith("pair")
                   else f"an array of {row_eg} rows of numbers")
        if not isinstance(raw, list):
            raise ctx.fail(path, f"expected an array, got a {_type_name(raw)}", raw, allowed)
        if len(raw) > MAX_TARGETS:
            raise ctx.fail(path, "too many target points", f"{len(raw)} points",
                           f"at most {MAX_TARGETS}", show_found=True)
        pts = np.empty((len(raw), k))
        for i, row in enumerate(raw):
            if not isinstance(row, list) or len(row) != k or not all(_is_num(v) for v in row):
                raise ctx.fail(path, f"point {i + 1} is not {what_row} of numbers", row,
                               allowed)
            if not all(math.isfinite(float(v)) for v in row):
                raise ctx.fail(path, f"point {i + 1} is not finite", row, allowed)
            if not all(abs(float(v)) <= MAX_COORDINATE for v in row):
                raise ctx.fail(path, f"point {i + 1} is out of range", row,
                               f"magnitudes <= {MAX_COORDINATE:g} (in [units])")
            pts[i] = [float(v) for v in row]
        if k == 2 and not angles:
            check_points(ctx, pts, path, min_points)
        elif pts.shape[0] < min_points:
            raise ctx.fail(path, f"too few targets: the problem needs at least {min_points}",
                           pts.shape[0], f">= {min_points} rows")
    else:
        name = _string(ctx, tg["csv"], ("targets", "csv"))
        if not name.strip() or "\x00" in name:
            raise ctx.fail(("targets", "csv"), "empty or invalid file name", name, "a CSV path")
        p = contained_path(ctx, ("targets", "csv"), name, base, "CSV file")
        if tuple(columns) == ("x", "y"):
            pts, extras = parse_path_csv(_read_text(p, "CSV file"), unit=lunit, source=str(p),
                                         min_points=min_points)
            if extras:
                tg = {**tg, "_csv": extras}
        else:
            units = {c: (aunit if _COLUMN_KINDS.get(c) == "angle" else lunit) for c in columns}
            pts = parse_columns_csv(_read_text(p, "CSV file"), columns, units=units,
                                    source=str(p), min_points=min_points)
    for j in angles:
        pts[:, j] *= ANGLE_UNITS[aunit]
    return pts, tg


def _timed(ctx: _Ctx, t: NDArray[np.float64], pts: NDArray[np.float64],
           settings: Mapping[str, Any], period: float | None) -> tuple[dict[str, Any], float]:
    """The timing of a timed trajectory (:func:`timed_timing`), errors as the file's."""
    size = float(np.ptp(pts[:, 0]) + np.ptp(pts[:, 1]))
    repeated = bool(np.all(np.abs(pts[-1] - pts[0]) <= 1e-9 * size))
    try:
        return timed_timing(t, closed=repeated or settings.get("closed") is True,
                            repeated=repeated, period=period)
    except UserError as e:
        raise UserError(f"{ctx.source}: [timing]: {e}") from None


def _linkage_section(ctx: _Ctx, v: Any, base: Path) -> dict[str, Any]:
    """``[linkage]``: a shipped linkage by ``name`` or a description ``file``, ``tracked``."""
    from .kinematics.library import list_linkages
    from .kinematics.linkage import LinkageError, read_linkage

    lk = _table(ctx, v, ("linkage",))
    _keys(ctx, lk, ("linkage",), ("name", "file", "tracked"))
    if ("name" in lk) == ("file" in lk):
        raise ctx.fail(("linkage",), "give exactly one of 'name' and 'file'", list(lk),
                       'name = "stephenson3" (mechsynth linkages) or file = "my.toml"',
                       show_found=False)
    out: dict[str, Any] = {}
    if "name" in lk:
        names = [e.name for e in list_linkages()]
        out["linkage"] = _choice(ctx, lk["name"], ("linkage", "name"), tuple(names))
    else:
        name = _string(ctx, lk["file"], ("linkage", "file"))
        p = contained_path(ctx, ("linkage", "file"), name, base, "linkage description")
        _read_text(p, "linkage description")  # size and existence, one message
        try:
            out["linkage"] = read_linkage(p).to_dict()
        except LinkageError as e:
            raise UserError(f"{ctx.source}: [linkage] key 'file': {e}") from None
    if "tracked" in lk:
        out["tracked"] = _string(ctx, lk["tracked"], ("linkage", "tracked"))
    return out


#: ``[problem]`` keys of each task type besides type, mechanism, title, curve_samples.
_TASK_KEYS: dict[str, tuple[str, ...]] = {
    "path": ("match",), "motion": ("link", "length_scale"), "function": ("output",),
    "curve": ("match", "samples"),
}


def _function_section(ctx: _Ctx, data: dict[str, Any], ak: float) -> dict[str, Any]:
    """``[function]``: ``y = f(x)`` mapped onto the input and output angles."""
    from .problems.function import mapped_function

    fn = _table(ctx, data["function"], ("function",))
    _keys(ctx, fn, ("function",), ("expression", "x_range", "input_range", "output_range",
                                   "points", "spacing"),
          ("expression", "x_range", "input_range", "output_range"))
    expr = _string(ctx, fn["expression"], ("function", "expression"))
    xr = _numbers(ctx, fn["x_range"], ("function", "x_range"), 2)
    ir = [v * ak for v in _numbers(ctx, fn["input_range"], ("function", "input_range"), 2)]
    orr = [v * ak for v in _numbers(ctx, fn["output_range"], ("function", "output_range"), 2)]
    n = _integer(ctx, fn.get("points", 5), ("function", "points"), 3)
    spacing = _choice(ctx, fn.get("spacing", "chebyshev"), ("function", "spacing"),
                      ("chebyshev", "even"))
    try:
        pts, expression = mapped_function(expr, (xr[0], xr[1]), (ir[0], ir[1]),
                                          (orr[0], orr[1]), n, spacing)
    except ValueError as e:
        raise ctx.fail(("function",), str(e), None, "a function of x over the ranges",
                       show_found=False) from None
    return {"targets": pts, "function": expression}


def _path_settings(
    ctx: _Ctx,
    data: dict[str, Any],
    prob: dict[str, Any],
    lunit: str,
    aunit: str,
    base: Path,
    cls: type,
    ptype: str = "path",
) -> dict[str, Any]:
    """The settings of a task on a linkage: path, motion or function generation."""
    _keys(ctx, prob, ("problem",), ("type", "mechanism", "title", "curve_samples",
                                    *_TASK_KEYS[ptype]))
    ak = ANGLE_UNITS[aunit]
    settings: dict[str, Any] = {} if ptype == "function" else {"length_unit": lunit}
    if "link" in prob:
        settings["link"] = _string(ctx, prob["link"], ("problem", "link"))
    if "output" in prob:
        settings["output"] = _string(ctx, prob["output"], ("problem", "output"))
    if "length_scale" in prob:
        settings["length_scale"] = _number(ctx, prob["length_scale"],
                                           ("problem", "length_scale"))
    if "match" in prob:
        from .problems.path import MATCHES

        settings["match"] = _choice(ctx, prob["match"], ("problem", "match"), MATCHES)
    if "samples" in prob:
        settings["samples"] = _integer(ctx, prob["samples"], ("problem", "samples"), 3)
        if settings["samples"] > 200:
            raise ctx.fail(("problem", "samples"), "too many samples", settings["samples"],
                           "an integer in [3, 200]")
    if ptype == "curve" and "timing" in data:
        raise ctx.fail(("timing",), "a curve's timing is free (its points are resampled)",
                       None, "no [timing] table", show_found=False)
    if ptype == "function" and "timing" in data:
        raise ctx.fail(("timing",), "a function problem's timing is its input angles", None,
                       "no [timing] table", show_found=False)
    if "curve_samples" in prob:
        settings["curve_samples"] = _integer(
            ctx, prob["curve_samples"], ("problem", "curve_samples"), 8
        )
    cols = TASK_COLUMNS[ptype]
    if ptype == "function" and "function" in data:
        settings.update(_function_section(ctx, data, ak))
        if "targets" in data:
            raise ctx.fail(("targets",), "give [function] or [targets], not both", None,
                           "one of them", show_found=False)
    elif "targets" not in data:
        raise ctx.fail(
            (),
            "missing required table [targets]",
            None,
            f'[targets] with points = [[{", ".join(cols)}], ...] or csv = "file.csv"'
            + (" (or a [function] table)" if ptype == "function" else ""),
            show_found=False,
        )
    if "linkage" in data:
        settings.update(_linkage_section(ctx, data["linkage"], base))
        if "mechanism" in prob:
            mech = _string(ctx, prob["mechanism"], ("problem", "mechanism"))
            name = settings["linkage"] if isinstance(settings["linkage"], str) else \
                settings["linkage"]["linkage"]["name"]
            if mech != name:
                raise ctx.fail(("problem", "mechanism"), "names another linkage than [linkage]",
                               mech, repr(name))
    min_pts = int(getattr(cls, "min_targets", 3))
    if "targets" in settings:  # from [function]
        pts, tg = settings["targets"], {}
    else:
        keys = {"path": ("closed", "tolerance"), "function": ()}.get(ptype, ("closed",))
        pts, tg = _targets_section(ctx, data, lunit, base, min_pts, keys, cols, aunit)
    settings["targets"] = pts
    n_rows = pts.shape[0]
    if "closed" in tg:
        c = _choice(ctx, tg["closed"], ("targets", "closed"), ("auto", True, False))
        settings["closed"] = None if c == "auto" else c
    extras = tg.get("_csv", {})
    if extras and ptype != "path":
        raise ctx.fail(("targets", "csv"), f"the CSV's {'/'.join(extras)} column(s) apply to "
                       "path problems", list(extras), "x, y columns", show_found=False)
    if "tolerance" in tg:
        if "tol" in extras:
            raise ctx.fail(("targets", "tolerance"), "the CSV has a tol column too", None,
                           "one of them", show_found=False)
        tv = tg["tolerance"]
        tl = [tv] if _is_num(tv) else tv
        vals = _numbers(ctx, tl, ("targets", "tolerance"), what="tolerances")
        if len(vals) not in (1, n_rows) or any(not (v >= 0.0) for v in vals):
            raise ctx.fail(("targets", "tolerance"), "not one radius >= 0 or one per target",
                           tv, f"a number >= 0, or {n_rows} of them ({lunit})")
        settings["tolerance"] = vals
    elif "tol" in extras:
        settings["tolerance"] = extras["tol"].tolist()

    # ------------------------------------------------------------- timing
    if "timing" in data:
        tm = _table(ctx, data["timing"], ("timing",))
        modes = ("free", "absolute", "increments", "timed") if ptype == "path" else (
            "free", "absolute", "increments")
        mode = _choice(ctx, tm.get("mode", "free"), ("timing", "mode"), modes)
        if "t" in extras and mode != "timed":
            raise ctx.fail(("timing", "mode"), "the CSV's t column times the targets", mode,
                           '"timed" (with an optional period), or a CSV without t')
        if mode == "timed":
            _keys(ctx, tm, ("timing",), ("mode", "period"))
            if "t" not in extras:
                raise ctx.fail(("timing", "mode"), "a timed trajectory needs a CSV with a t "
                               "column (the time of each point)", mode, "a [targets] csv with "
                               "x, y, t columns", show_found=False)
            period = None
            if "period" in tm:
                period = _number(ctx, tm["period"], ("timing", "period"), "a time in seconds")
            settings["timing"], _ = _timed(ctx, extras["t"], pts, settings, period)
        elif mode == "free":
            _keys(ctx, tm, ("timing",), ("mode", "variables"))
            if "variables" in tm:
                settings["crank_variables"] = _choice(
                    ctx, tm["variables"], ("timing", "variables"),
                    ("increments", "angles", "solved", "ordered") if ptype == "path"
                    else ("increments", "angles")
                )
        elif mode == "absolute":
            _keys(ctx, tm, ("timing",), ("mode", "angles", "relative_to"), ("angles",))
            ang = _numbers(ctx, tm["angles"], ("timing", "angles"), what="angles")
            if len(ang) != n_rows:
                raise ctx.fail(
                    ("timing", "angles"),
                    f"{len(ang)} crank angles for {n_rows} target points",
                    tm["angles"],
                    f"exactly {n_rows} angles, one per target",
                )
            settings["timing"] = {"angles": [a * ak for a in ang]}
        else:
            _keys(ctx, tm, ("timing",), ("mode", "start", "increments", "step", "relative_to"))
            if ("increments" in tm) == ("step" in tm):
                raise ctx.fail(
                    ("timing",),
                    "give exactly one of 'increments' and 'step'",
                    list(tm),
                    "increments = [...] or step = D",
                    show_found=False,
                )
            if "step" in tm:
                st = _number(ctx, tm["step"], ("timing", "step"), "a number (angle)")
                if st == 0.0:
                    raise ctx.fail(
                        ("timing", "step"), "the step must not be zero", st, "a non-zero angle"
                    )
                inc = [st] * (n_rows - 1)
            else:
                inc = _numbers(ctx, tm["increments"], ("timing", "increments"), what="angles")
                if len(inc) != n_rows - 1:
                    raise ctx.fail(
                        ("timing", "increments"),
                        f"{len(inc)} increments for {n_rows} target points",
                        tm["increments"],
                        f"exactly {n_rows - 1}, one per consecutive pair of targets",
                    )
            start: float | None = None
            s = tm.get("start", "free")
            if isinstance(s, str):
                _choice(ctx, s, ("timing", "start"), ("free",))
            else:
                start = _number(ctx, s, ("timing", "start"), 'a number (angle) or "free"') * ak
            settings["timing"] = {"start": start, "increments": [d * ak for d in inc]}
        if mode != "free" and "relative_to" in tm:
            rel = _choice(ctx, tm["relative_to"], ("timing", "relative_to"),
                          ("absolute", "ground"))
            if rel == "ground":
                settings["timing"]["relative_to"] = "ground"

    elif "t" in extras:
        settings["timing"], _ = _timed(ctx, extras["t"], pts, settings, None)

    # -------------------------------------------------------- constraints
    circuit: Any = "free"
    if "constraints" in data:
        cs = _table(ctx, data["constraints"], ("constraints",))
        _keys(
            ctx,
            cs,
            ("constraints",),
            (*_PATH_SWITCHES, "transmission_range", "circuit", "direction"),
        )
        sw = {k: _boolean(ctx, cs[k], ("constraints", k)) for k in _PATH_SWITCHES if k in cs}
        if sw:
            settings["constraints"] = sw
        if "transmission_range" in cs:
            lo, hi = _interval(ctx, cs["transmission_range"], ("constraints", "transmission_range"))
            top = math.pi / ak
            if lo < 0.0 or hi > top * (1 + 1e-12):
                raise ctx.fail(
                    ("constraints", "transmission_range"),
                    "the range must lie within [0, 180°]",
                    cs["transmission_range"],
                    f"0 <= min < max <= {top:g} {aunit}",
                )
            settings["transmission"] = (lo * ak, min(hi * ak, math.pi))
        if "circuit" in cs:
            circuit = _choice(ctx, cs["circuit"], ("constraints", "circuit"), (1, -1, "free"))
            settings["circuit"] = circuit
        if "direction" in cs:
            settings["direction"] = _choice(
                ctx, cs["direction"], ("constraints", "direction"), ("either", "ccw", "cw")
            )

    # ------------------------------------------------------------- bounds
    if "bounds" in data:
        bd = _table(ctx, data["bounds"], ("bounds",))
        try:
            probe = cls(**settings)  # to learn the variables these settings define
        except _CAUGHT as e:
            raise UserError(
                f"{ctx.source}: invalid problem settings for type 'path': {e}"
            ) from None
        allowed = list(probe.bound_keys())
        kinds = {v.name: v.kind for v in probe.program.variables}
        out: dict[str, list[float]] = {}
        for k, v in bd.items():
            if k not in allowed:
                raise ctx.fail(("bounds", k), "unknown bounds key", k, ", ".join(allowed))
            is_inc = k.startswith("dtheta2")
            iv = _interval(ctx, v, ("bounds", k),
                           positive=k == "lengths" or kinds.get(k) == "length",
                           allow_fixed=k not in ("lengths", "pivot", "theta2", "dtheta2"))
            if is_inc and iv[0] < 0.0:
                raise ctx.fail(
                    ("bounds", k),
                    "crank increment bounds need min >= 0",
                    v,
                    "[min, max] with 0 <= min < max (the direction is set apart)",
                )
            if kinds.get(k) == "angle" or (k not in kinds and re.match(r"d?theta2", k)):
                iv = [iv[0] * ak, iv[1] * ak]
            out[k] = iv
        if out:
            settings["bounds"] = out
    return settings


def _generic_settings(
    ctx: _Ctx,
    data: dict[str, Any],
    prob: dict[str, Any],
    ptype: str,
    lunit: str,
    aunit: str,
    base: Path,
    cls: type,
) -> dict[str, Any]:
    params, _ = keyword_parameters(cls)
    reserved = ("type", "mechanism", "title")
    passthrough = [k for k in params if k not in ("targets", "length_unit")]
    _keys(ctx, prob, ("problem",), (*reserved, *passthrough))
    for tbl in ("timing", "constraints", "bounds"):
        if tbl in data:
            raise ctx.fail(
                (tbl,),
                f"table [{tbl}] applies to problem type 'path' only",
                f"[{tbl}]",
                f"the settings of {ptype!r} in [problem]",
                show_found=False,
            )
    unit_kinds = dict(getattr(cls, "setting_units", None) or SETTING_UNITS.get(ptype, {}))
    to_unit = getattr(cls, "length_unit", "m")
    lk = LENGTH_UNITS[lunit] / LENGTH_UNITS.get(to_unit, 1.0)
    ak = ANGLE_UNITS[aunit]
    settings: dict[str, Any] = {}
    for k, v in prob.items():
        if k in reserved:
            continue
        val = _check_by_default(ctx, v, ("problem", k), params[k].default)
        kind = unit_kinds.get(k)
        if kind is not None:
            val = _convert_kind(kind, val, lk, ak)
        settings[k] = val
    if "length_unit" in params and "length_unit" not in settings:
        settings["length_unit"] = lunit
        lk = 1.0
    if "targets" in data:
        if "targets" not in params:
            raise ctx.fail(
                ("targets",),
                f"problem type {ptype!r} takes no [targets]",
                "[targets]",
                f"the settings of {ptype!r} in [problem]",
                show_found=False,
            )
        pts, _ = _targets_section(ctx, data, lunit, base, int(getattr(cls, "min_targets", 1)))
        settings["targets"] = (pts * lk).tolist()
    return settings


def _algorithm_section(ctx: _Ctx, alg: Any) -> tuple[str, dict[str, Any], int | None]:
    alg = _table(ctx, alg, ("algorithm",))
    _keys(ctx, alg, ("algorithm",), ("name", "seed", "settings"))
    names = _algorithm_names()
    name = DEFAULT_ALGORITHM
    if "name" in alg:
        name = _choice(ctx, alg["name"], ("algorithm", "name"), tuple(names))
    seed = None
    if "seed" in alg:
        seed = _integer(ctx, alg["seed"], ("algorithm", "seed"), 0)
    settings: dict[str, Any] = {}
    if "settings" in alg:
        settings = dict(_table(ctx, alg["settings"], ("algorithm", "settings")))
    from .algorithms import algorithm_class

    acls = algorithm_class(name)
    params, var_kw = keyword_parameters(acls)
    if not var_kw:
        _keys(ctx, settings, ("algorithm", "settings"), tuple(params))
    for k, v in settings.items():
        if k in params:
            settings[k] = _check_by_default(ctx, v, ("algorithm", "settings", k), params[k].default)
    try:
        acls(**settings)
    except _CAUGHT as e:
        line = ctx.line_of(("algorithm", "settings"))
        at = f" (line {line})" if line is not None else ""
        raise UserError(
            f"{ctx.source}: [algorithm.settings]{at}: invalid for {name!r}: {e}"
        ) from None
    return name, settings, seed


# ================================================== CLI helpers, examples
def path_problem(
    targets: str | Path | Sequence[Sequence[float]] | NDArray[np.float64],
    *,
    unit: str = "m",
    angle_unit: str = "deg",
    timing: str | Mapping[str, Any] | None = None,
    **settings: Any,
) -> Problem:
    """A :class:`~mechsynth.problems.path.PathProblem` for the command line.

    ``mechsynth run path --targets points.csv [--timing ...]``.

    Parameters
    ----------
    targets : path or (N, 2) array
        A CSV file (see :func:`read_targets_csv`) or the points, in ``unit``.
    unit : {"m", "mm"}
        Length unit of the targets (and of the results).
    angle_unit : {"deg", "rad"}
        Unit of the angles in a ``timing`` string.
    timing : str or mapping, optional
        A :func:`parse_timing` string, or the problem's ``timing`` mapping (rad).
    **settings
        Further :class:`~mechsynth.problems.path.PathProblem` settings.

    Raises
    ------
    UserError
        On a bad CSV, timing string or setting.
    """
    from .problems.path import PathProblem

    if unit not in LENGTH_UNITS:
        raise UserError(f"unknown length unit {unit!r}; allowed: mm, m")
    extras: dict[str, NDArray[np.float64]] = {}
    if isinstance(targets, str | Path) and str(targets).lower().endswith(".svg"):
        from .svgtargets import read_svg_targets

        pts, closed = read_svg_targets(targets, n=12, unit=unit)
        settings = {"closed": closed, **settings}
        where = str(targets)
    elif isinstance(targets, str | Path):
        pts, extras = parse_path_csv(_read_text(Path(targets), "CSV file"), unit=unit,
                                     source=str(targets), min_points=PathProblem.min_targets)
        where = str(targets)
    else:
        pts = np.asarray(targets, dtype=float)
        where = "targets"
    if "t" in extras:
        if timing is not None:
            raise UserError(f"{where}: its t column times the targets; --timing cannot be "
                            "given too (drop one of them)")
        repeated = bool(np.all(np.abs(pts[-1] - pts[0]) <= 1e-9 * np.ptp(pts, axis=0).sum()))
        tim, _ = timed_timing(extras["t"], closed=repeated or bool(settings.get("closed")),
                              repeated=repeated)
    elif isinstance(timing, str) or timing is None:
        tim = parse_timing(timing, angle_unit=angle_unit, n_rows=len(pts))
    else:
        tim = dict(timing)
    if "tol" in extras:
        settings = {**settings, "tolerance": extras["tol"].tolist()}
    try:
        return PathProblem(pts, timing=tim, length_unit=unit, **settings)
    except _CAUGHT as e:
        raise UserError(f"{where}: {e}") from None


#: target spans (largest of the x and y extents) that suggest the other length unit:
#: a linkage larger than this many metres, or smaller than this many millimetres.
UNIT_HINT_SPAN = {"m": 10.0, "mm": 1.0}


def unit_hint(
    targets: ArrayLike, unit: str, *, explicit: bool = True
) -> str | None:
    """A warning when the targets' size suggests the other length unit, else None.

    Targets spanning more than :data:`UNIT_HINT_SPAN` ``["m"]`` metres are
    probably millimetres; less than ``["mm"]`` millimetres, probably metres.
    ``explicit`` says whether the user named the unit (the hint then only says
    the size).
    """
    pts = np.asarray(targets, dtype=float).reshape(-1, 2)
    span = float(max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1])))
    if unit == "m" and span > UNIT_HINT_SPAN["m"]:
        other, what = "mm", "millimetres"
    elif unit == "mm" and span < UNIT_HINT_SPAN["mm"]:
        other, what = "m", "metres"
    else:
        return None
    how = (f"pass --unit {other} (or name the unit in the CSV header, e.g. x_{other},y_{other})"
           if not explicit else f"check [units].length = \"{other}\"")
    return (f"the targets span {span:.4g} {unit}{' (the default unit)' if not explicit else ''}"
            f"; if they are {what}, {how}")


def example_names() -> tuple[str, ...]:
    """Names accepted by :func:`example_text`."""
    return EXAMPLES


def example_text(name: str, linkage: str | None = None) -> str:
    """The text of a shipped example problem file (``mechsynth example NAME``).

    ``linkage`` (path only) gives a path problem for that shipped linkage
    (:func:`linkage_example_text`).

    Raises
    ------
    UserError
        For an unknown name, or a linkage with a problem other than path.
    """
    if name not in EXAMPLES:
        raise UserError(f"unknown example {name!r}; allowed: {', '.join(EXAMPLES)}")
    if linkage is not None:
        if name != "path":
            raise UserError(f"--linkage applies to 'example path', not {name!r}")
        return linkage_example_text(linkage)
    return resources.files("mechsynth.examples").joinpath(f"{name}.toml").read_text("utf-8")


def _true_design(problem: Any, program: Any, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The design vector of ``problem`` that is ``program``'s default design at inputs ``q``."""
    d = dict(zip(program.columns, program.default_design(), strict=True))
    fixed = {v.name: v.value for v in program.variables if v.value is not None}
    x = np.zeros(problem.dim)
    for i, v in enumerate(problem.variables):
        if v in d:
            x[i] = d[v]
        elif v.startswith("dtheta2_"):
            x[i] = q[1] - q[0]
        elif v == "theta2_1":
            x[i] = q[0]
        elif v == "rotation":
            x[i] = 1.0
        else:  # a circuit sign made free
            x[i] = fixed.get(v, 1.0) or 1.0
    return x


def linkage_example_text(name: str, n_points: int = 12) -> str:
    """A commented path problem file for the shipped linkage ``name``.

    Its targets are ``n_points`` points of the linkage's own tracked-point curve
    at its default design (inputs evenly over its declared range), so the file
    runs as printed and has an exact solution (objective 0): the constraints
    and bounds it sets are those the default design meets (a double-rocker is
    not asked to be a crank-rocker; Jansen's linkage gets its own transmission
    range).

    Raises
    ------
    UserError
        For a name that is not a shipped linkage.
    """
    from .kinematics.library import list_linkages, load_linkage
    from .problems.path import PathProblem

    if name not in {e.name for e in list_linkages()}:
        raise UserError(f"unknown linkage {name!r}; shipped: "
                        f"{', '.join(e.name for e in list_linkages())} (mechsynth linkages)")
    lk = load_linkage(name)
    prog = lk.compile()
    lo, hi = prog.input_range or (0.0, 2 * math.pi)
    full = prog.input_kind == "crank" and math.isclose(hi - lo, 2 * math.pi)
    q = np.linspace(lo, hi, n_points, endpoint=not full)
    tracked = lk.tracked[0] if lk.tracked else prog.joints[-1]
    z = prog(prog.default_design()[None, :], q).point(tracked)[0]
    if not np.all(np.isfinite(z)):  # pragma: no cover - the library tests forbid it
        raise UserError(f"linkage {name!r}: its default design does not assemble over its range")
    pts = np.c_[z.real, z.imag]
    closed = bool(full)
    probe = PathProblem(pts, linkage=name, tracked=tracked, closed=closed)
    x = _true_design(probe, prog, q)
    # bounds that hold the default design (a pivot can lie far from its curve)
    extra: dict[str, tuple[float, float]] = {}
    for i, v in enumerate(probe.variables):
        if not probe.lower[i] <= x[i] <= probe.upper[i]:
            span = max(probe.upper[i] - probe.lower[i], 2.0 * abs(x[i]))
            extra[v] = (min(probe.lower[i], x[i] - 0.5 * span),
                        max(probe.upper[i], x[i] + 0.5 * span))
            if probe.program.variable(v).kind == "length":
                extra[v] = (min(probe.lower[i], 0.5 * x[i]), max(probe.upper[i], 2.0 * x[i]))
    probe = PathProblem(pts, linkage=name, tracked=tracked, closed=closed, bounds=extra)
    g = dict(zip(probe.constraint_names, probe.evaluate(x).g[0], strict=True))
    rep = probe.report(x)
    switch = {k: all(v <= 0 for c, v in g.items() if c.split("[")[0] == k)
              for k in ("grashof", "crank_shortest")}
    mu_lo = math.floor(min(20.0, rep.metrics["transmission_min_deg"] or 20.0) - 2.0)
    mu_hi = math.ceil(max(160.0, rep.metrics["transmission_max_deg"] or 160.0) + 2.0)
    mu_lo, mu_hi = max(mu_lo, 0), min(mu_hi, 180)
    kinds = {v.name: v.kind for v in probe.program.variables}
    bounds = "\n".join(
        f"{k} = [{(math.degrees(a) if kinds.get(k) == 'angle' else a):.12g}, "
        f"{(math.degrees(b) if kinds.get(k) == 'angle' else b):.12g}]"
        for k, (a, b) in extra.items())
    rows = ",\n".join("  " + ", ".join(f"[{v.real:.12g}, {v.imag:.12g}]" for v in z[i:i + 3])
                      for i in range(0, z.size, 3))
    title = lk.title or lk.name
    unit = lk.length_unit if lk.length_unit in LENGTH_UNITS else "m"
    return f"""# mechsynth problem file: path generation with the shipped linkage '{lk.name}'.
#
# {title}
# Source: {lk.source or "mechsynth"}
#
# Find the dimensions of this linkage (every design variable of its
# description, with bounds scaled to the targets) and the crank angles at
# which its tracked point {tracked} passes the {z.size} target points below.  The
# targets are points of the linkage's own curve at its default design, so an
# exact solution exists (objective 0).  `mechsynth linkages` lists the shipped
# linkages; [linkage] file = "my.toml" takes your own description.
#
# Run it with:   mechsynth run this-file.toml

[problem]
type = "path"
title = "{title}: {z.size} points of its own curve"

[linkage]
name = "{lk.name}"
tracked = "{tracked}"

[units]
length = "{unit}"
angle = "deg"

[targets]
points = [
{rows},
]
closed = {"true" if closed else "false"}

[timing]
mode = "free"

[constraints]
# Grashof and the crank as shortest link make the input four-bar a
# crank-rocker (off where the default design is not one); every dyad must stay
# assembled between the targets, with its transmission angle in the range.
grashof = {"true" if switch["grashof"] else "false"}
crank_shortest = {"true" if switch["crank_shortest"] else "false"}
motion_assembly = true
transmission = true
transmission_range = [{mu_lo}, {mu_hi}]
circuit = "free"
{"" if not extra else chr(10) + "[bounds]  # widened to hold the default design" + chr(10) + bounds}

[algorithm]
name = "lshade"
seed = 1
[algorithm.settings]
max_evaluations = 200000

[output]
dir = "out/path-{lk.name}"
"""
