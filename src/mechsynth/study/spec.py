"""Study definitions: problems × algorithms × a grid of parameter values × N seeded runs.

A study file is TOML::

    name = "cr-sweep"               # label (default: the file's stem)
    description = "..."             # optional
    seeds = 4                       # runs per grid cell, each with its own seed
    root_seed = 2017                # every run's seed is spawned from this one
    out = "cr-sweep"                # output folder (relative to the working directory)

    [[problems]]                    # one or more
    name = "biped"
    settings = { length_max = 0.2 }
    label = "biped"                 # optional

    [[algorithms]]                  # one or more
    name = "de"
    settings = { pop_size = 20, generations = 500 }

    [grid]                          # optional: each key a non-empty list of values
    "algorithm.cr" = [0, 0.01, 0.05]

    [report]                        # optional
    metrics = ["d_mean", "d_std"]   # run metrics shown per run and per cell
    published = "seed002-cr-sweep"  # put a paper's published table beside the measured one

Cells are the Cartesian product, in this order: problems (outer) × algorithms ×
grid values (the grid keys in file order, the last one varying fastest).  The
``k``-th run of cell ``c`` gets the seed
``numpy.random.SeedSequence(root_seed, spawn_key=(c, k))`` — the same
SeedSequence as ``SeedSequence(root_seed).spawn(n_cells)[c].spawn(seeds)[k]`` —
so it depends only on the run's place in the grid, never on the order in which
runs execute or on the machine that runs them.

Every mistake in a study file raises one :class:`~mechsynth.errors.UserError`
naming the file, the key and what is allowed, before any run starts.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from ..presets import paper_settings

__all__ = [
    "PRESETS",
    "AlgorithmSpec",
    "Cell",
    "ProblemSpec",
    "StudySpec",
    "apply_overrides",
    "load_study",
    "parse_study",
    "preset",
    "run_seed",
    "spec_from_definition",
]

#: top-level keys of a study file and what they hold.
TOP_KEYS: dict[str, str] = {
    "name": "a string",
    "description": "a string",
    "seeds": "an integer >= 1 (runs per grid cell)",
    "root_seed": "an integer >= 0",
    "out": "a string (output folder)",
    "problems": "an array of tables [[problems]] with name, settings, label",
    "algorithms": "an array of tables [[algorithms]] with name, settings, label",
    "grid": 'a table of "problem.SETTING" / "algorithm.SETTING" = [values, ...]',
    "report": "a table with metrics (list of strings) and published (string)",
}
ENTRY_KEYS = ("name", "settings", "label")
REPORT_KEYS = ("metrics", "published")
GRID_TARGETS = ("problem", "algorithm")


@dataclass(frozen=True)
class ProblemSpec:
    """A problem of the study: registry name, constructor settings, display label."""

    name: str
    settings: dict[str, Any] = field(default_factory=dict)
    label: str | None = None

    @property
    def display(self) -> str:
        return self.label or self.name


@dataclass(frozen=True)
class AlgorithmSpec:
    """An algorithm of the study: registry name, constructor settings, display label."""

    name: str
    settings: dict[str, Any] = field(default_factory=dict)
    label: str | None = None

    @property
    def display(self) -> str:
        return self.label or self.name


@dataclass(frozen=True)
class Cell:
    """One grid cell: a problem, an algorithm, and the grid values that apply to them."""

    index: int
    problem: ProblemSpec
    algorithm: AlgorithmSpec
    #: the grid values of this cell, ``{"algorithm.CR": 0.3, ...}`` (file order)
    params: dict[str, Any]
    #: problem settings with the grid values applied
    problem_settings: dict[str, Any]
    #: algorithm settings with the grid values applied
    algorithm_settings: dict[str, Any]
    label: str


@dataclass(frozen=True)
class StudySpec:
    """A whole study (see the module docstring for the file layout)."""

    name: str
    problems: tuple[ProblemSpec, ...]
    algorithms: tuple[AlgorithmSpec, ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    seeds: int = 1
    root_seed: int = 0
    out: str | None = None
    description: str = ""
    metrics: tuple[str, ...] | None = None
    published: str | None = None
    #: where the definition came from (a file path or "preset 'NAME'"), for messages
    source: str = "<study>"

    # ------------------------------------------------------------------ cells
    def cells(self) -> list[Cell]:
        """The grid cells, in their fixed order (their index decides their seeds)."""
        keys = [k for k, _ in self.grid]
        combos = list(itertools.product(*[vals for _, vals in self.grid])) if keys else [()]
        cells: list[Cell] = []
        for p in self.problems:
            for a in self.algorithms:
                for combo in combos:
                    params = dict(zip(keys, combo, strict=True))
                    ps, as_ = dict(p.settings), dict(a.settings)
                    for k, v in params.items():
                        target, setting = k.split(".", 1)
                        (ps if target == "problem" else as_)[setting] = v
                    cells.append(
                        Cell(
                            index=len(cells),
                            problem=p,
                            algorithm=a,
                            params=params,
                            problem_settings=ps,
                            algorithm_settings=as_,
                            label=self._label(p, a, params),
                        )
                    )
        return cells

    def _label(self, p: ProblemSpec, a: AlgorithmSpec, params: dict[str, Any]) -> str:
        parts = []
        if len(self.problems) > 1:
            parts.append(p.display)
        if len(self.algorithms) > 1:
            parts.append(a.display)
        parts += [f"{k.split('.', 1)[1]}={_fmt(v)}" for k, v in params.items()]
        return " ".join(parts) if parts else f"{p.display}/{a.display}"

    @property
    def n_cells(self) -> int:
        n = len(self.problems) * len(self.algorithms)
        for _, vals in self.grid:
            n *= len(vals)
        return n

    @property
    def n_runs(self) -> int:
        return self.n_cells * self.seeds

    # ----------------------------------------------------------- identity
    def definition(self) -> dict[str, Any]:
        """The JSON-able definition: everything that decides which runs exist and what they do."""
        return {
            "problems": [{"name": p.name, "settings": p.settings} for p in self.problems],
            "algorithms": [{"name": a.name, "settings": a.settings} for a in self.algorithms],
            "grid": [[k, list(v)] for k, v in self.grid],
            "seeds": self.seeds,
            "root_seed": self.root_seed,
        }

    def fingerprint(self) -> str:
        """SHA-256 of the canonical JSON of :meth:`definition` (labels, name, out excluded).

        Two studies with the same fingerprint have the same runs with the same seeds;
        a store refuses runs of a study with another fingerprint.
        """
        text = json.dumps(self.definition(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def to_dict(self) -> dict[str, Any]:
        """Everything, JSON-able (stored with the study, written as ``study.json``)."""
        return {
            "name": self.name,
            "description": self.description,
            **self.definition(),
            "problem_labels": [p.label for p in self.problems],
            "algorithm_labels": [a.label for a in self.algorithms],
            "out": self.out,
            "metrics": list(self.metrics) if self.metrics is not None else None,
            "published": self.published,
            "fingerprint": self.fingerprint(),
        }

    def to_toml(self) -> str:
        """The study as a study file (round-trips through :func:`parse_study`)."""
        lines = [f"name = {_toml(self.name)}"]
        if self.description:
            lines.append(f"description = {_toml(self.description)}")
        lines += [f"seeds = {self.seeds}", f"root_seed = {self.root_seed}"]
        if self.out:
            lines.append(f"out = {_toml(self.out)}")
        for key, entries in (("problems", self.problems), ("algorithms", self.algorithms)):
            for e in entries:
                lines += ["", f"[[{key}]]", f"name = {_toml(e.name)}"]
                if e.settings:
                    lines.append(f"settings = {_toml(e.settings)}")
                if e.label:
                    lines.append(f"label = {_toml(e.label)}")
        if self.grid:
            lines += ["", "[grid]"] + [f"{_toml(k)} = {_toml(list(v))}" for k, v in self.grid]
        if self.metrics is not None or self.published:
            lines += ["", "[report]"]
            if self.metrics is not None:
                lines.append(f"metrics = {_toml(list(self.metrics))}")
            if self.published:
                lines.append(f"published = {_toml(self.published)}")
        return "\n".join(lines) + "\n"


def run_seed(root_seed: int, cell: int, run: int) -> np.random.SeedSequence:
    """The seed of run ``run`` of cell ``cell``: ``SeedSequence(root_seed, spawn_key=(cell, run))``.

    Equal to ``SeedSequence(root_seed).spawn(n_cells)[cell].spawn(n_runs)[run]``.
    """
    return np.random.SeedSequence(root_seed, spawn_key=(cell, run))


# ------------------------------------------------------------------ parsing
def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return json.dumps(v) if not isinstance(v, str) else v


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        if isinstance(v, float) and not math.isfinite(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_toml_key(str(k))} = {_toml(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    return k if k and all((c.isalnum() and c.isascii()) or c in "_-" for c in k) else json.dumps(k)


def _err(source: str, key: str, msg: str) -> UserError:
    return UserError(f"{source}: key '{key}': {msg}")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def load_study(path: str | Path) -> StudySpec:
    """Read and validate a study file.

    Raises
    ------
    UserError
        If the file cannot be read, is not valid TOML, or breaks the layout
        (unknown key, wrong type, empty grid, unknown problem or algorithm, ...).
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise UserError(f"{p}: cannot read study file ({e.strerror or e})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise UserError(f"{p}: TOML syntax error: {e}") from None
    return parse_study(data, source=str(p), default_name=p.stem)


def _entries(data: Mapping[str, Any], key: str, source: str) -> tuple[Any, ...]:
    raw = data.get(key)
    if raw is None:
        raise _err(source, key, f"missing; expected {TOP_KEYS[key]}")
    if isinstance(raw, Mapping):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        raise _err(source, key, f"expected {TOP_KEYS[key]} (at least one), got {raw!r}")
    out = []
    for i, e in enumerate(raw):
        where = f"{key}[{i}]"
        if not isinstance(e, Mapping):
            raise _err(source, where, f"expected a table with {', '.join(ENTRY_KEYS)}")
        unknown = [k for k in e if k not in ENTRY_KEYS]
        if unknown:
            raise _err(
                source, f"{where}.{unknown[0]}",
                f"unknown key; allowed in [[{key}]]: {', '.join(ENTRY_KEYS)}",
            )
        name = e.get("name")
        if not isinstance(name, str) or not name:
            raise _err(source, f"{where}.name", f"expected a {key[:-1]} name, got {name!r}")
        settings = e.get("settings", {})
        if not isinstance(settings, Mapping):
            raise _err(source, f"{where}.settings", f"expected a table, got {settings!r}")
        label = e.get("label")
        if label is not None and not isinstance(label, str):
            raise _err(source, f"{where}.label", f"expected a string, got {label!r}")
        cls = ProblemSpec if key == "problems" else AlgorithmSpec
        out.append(cls(name=name, settings=dict(settings), label=label))
    return tuple(out)


def parse_study(
    data: Mapping[str, Any], source: str = "<study>", default_name: str = "study"
) -> StudySpec:
    """Validate a parsed study mapping (see :func:`load_study`) and build a :class:`StudySpec`."""
    if not isinstance(data, Mapping):
        raise UserError(f"{source}: expected a table of study keys")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise _err(source, unknown[0], f"unknown key; allowed: {', '.join(TOP_KEYS)}")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise _err(source, "name", f"expected {TOP_KEYS['name']}, got {name!r}")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise _err(source, "description", f"expected a string, got {desc!r}")
    seeds = data.get("seeds", 1)
    if not _is_int(seeds) or seeds < 1:
        raise _err(source, "seeds", f"expected {TOP_KEYS['seeds']}, got {seeds!r}")
    root = data.get("root_seed", 0)
    if not _is_int(root) or root < 0:
        raise _err(source, "root_seed", f"expected {TOP_KEYS['root_seed']}, got {root!r}")
    out = data.get("out")
    if out is not None and (not isinstance(out, str) or not out):
        raise _err(source, "out", f"expected {TOP_KEYS['out']}, got {out!r}")
    problems = _entries(data, "problems", source)
    algorithms = _entries(data, "algorithms", source)

    grid: list[tuple[str, tuple[Any, ...]]] = []
    if "grid" in data:
        g = data["grid"]
        if not isinstance(g, Mapping):
            raise _err(source, "grid", f"expected {TOP_KEYS['grid']}, got {g!r}")
        if not g:
            raise _err(source, "grid", "empty grid; give at least one "
                       '"algorithm.SETTING" or "problem.SETTING" = [values] (or leave out [grid])')
        for k, vals in g.items():
            target, _, setting = k.partition(".")
            if target not in GRID_TARGETS or not setting:
                raise _err(source, f"grid.{k}", 'expected "problem.SETTING" or '
                           '"algorithm.SETTING" (quote the key in TOML)')
            if not isinstance(vals, list) or not vals:
                raise _err(source, f"grid.{k}",
                           f"expected a non-empty list of values, got {vals!r}")
            if len({json.dumps(v, sort_keys=True) for v in vals}) != len(vals):
                raise _err(source, f"grid.{k}", f"values repeat in {vals!r}")
            entries = problems if target == "problem" else algorithms
            for i, e in enumerate(entries):
                if setting in e.settings:
                    raise _err(source, f"grid.{k}", f"'{setting}' is also set in "
                               f"{target}s[{i}].settings; set it in one place")
            grid.append((k, tuple(vals)))

    metrics: tuple[str, ...] | None = None
    published = None
    if "report" in data:
        r = data["report"]
        if not isinstance(r, Mapping):
            raise _err(source, "report", f"expected {TOP_KEYS['report']}")
        bad = [k for k in r if k not in REPORT_KEYS]
        if bad:
            raise _err(source, f"report.{bad[0]}",
                       f"unknown key; allowed: {', '.join(REPORT_KEYS)}")
        if "metrics" in r:
            m = r["metrics"]
            if not isinstance(m, list) or not all(isinstance(x, str) for x in m):
                raise _err(source, "report.metrics", f"expected a list of strings, got {m!r}")
            metrics = tuple(m)
        if "published" in r:
            from .stats import PUBLISHED

            published = r["published"]
            if published not in PUBLISHED:
                raise _err(source, "report.published",
                           f"unknown table {published!r}; known: {', '.join(PUBLISHED)}")

    spec = StudySpec(
        name=name.strip(),
        problems=problems,
        algorithms=algorithms,
        grid=tuple(grid),
        seeds=seeds,
        root_seed=root,
        out=out,
        description=desc,
        metrics=metrics,
        published=published,
        source=source,
    )
    check_names(spec)
    return spec


def spec_from_definition(data: Mapping[str, Any], source: str = "<store>") -> StudySpec:
    """The study that :meth:`StudySpec.to_dict` wrote (a store keeps it with the study).

    Parameters
    ----------
    data : mapping
        A ``study.json`` / the ``definition`` of a store's study row.
    source : str
        Where it came from, for messages.

    Returns
    -------
    StudySpec
        Its cells, metrics and published table are those of the study that
        wrote the store (the same :meth:`~StudySpec.fingerprint`).

    Raises
    ------
    UserError
        If the definition is not one this mechsynth reads.
    """
    if not isinstance(data, Mapping):
        raise UserError(f"{source}: the study definition is not an object")

    def entries(key: str) -> list[dict[str, Any]]:
        labels = data.get(f"{key[:-1]}_labels") or []
        out = []
        for i, e in enumerate(data.get(key) or []):
            if not isinstance(e, Mapping):
                raise UserError(f"{source}: {key}[{i}] is not an object")
            item: dict[str, Any] = {"name": e.get("name"), "settings": dict(e.get("settings")
                                                                            or {})}
            if i < len(labels) and labels[i]:
                item["label"] = labels[i]
            out.append(item)
        return out

    d: dict[str, Any] = {
        "name": data.get("name") or "study",
        "description": data.get("description") or "",
        "seeds": data.get("seeds", 1),
        "root_seed": data.get("root_seed", 0),
        "problems": entries("problems"),
        "algorithms": entries("algorithms"),
    }
    grid = data.get("grid") or []
    if grid:
        try:
            d["grid"] = {str(k): list(v) for k, v in grid}
        except (TypeError, ValueError):
            raise UserError(f"{source}: the study's grid is not a list of [key, values]") \
                from None
    report: dict[str, Any] = {}
    if data.get("metrics") is not None:
        report["metrics"] = list(data["metrics"])
    if data.get("published"):
        report["published"] = data["published"]
    if report:
        d["report"] = report
    return parse_study(d, source=source)


def check_names(spec: StudySpec) -> None:
    """Unknown problem or algorithm names raise :class:`UserError`."""
    from ..algorithms import ALGORITHMS
    from ..problems import PROBLEMS

    for key, entries, reg in (
        ("problems", spec.problems, PROBLEMS),
        ("algorithms", spec.algorithms, ALGORITHMS),
    ):
        for i, e in enumerate(entries):
            if e.name not in reg:
                raise _err(spec.source, f"{key}[{i}].name",
                           f"unknown {key[:-1]} '{e.name}'; known: {', '.join(sorted(reg))}")


def validate(spec: StudySpec) -> None:
    """Build every cell's problem and algorithm once, so bad settings fail before any run.

    Raises
    ------
    UserError
        Naming the study source, the cell's settings and the constructor's message.
    """
    from ..algorithms import get_algorithm
    from ..problems import get_problem

    check_names(spec)
    seen_p: dict[str, None] = {}
    seen_a: dict[str, None] = {}
    for cell in spec.cells():
        for kind, name, settings, seen, factory in (
            ("problem", cell.problem.name, cell.problem_settings, seen_p, get_problem),
            ("algorithm", cell.algorithm.name, cell.algorithm_settings, seen_a, get_algorithm),
        ):
            key = name + json.dumps(settings, sort_keys=True, default=str)
            if key in seen:
                continue
            seen[key] = None
            try:
                factory(name, **settings)
            except (TypeError, ValueError, KeyError) as e:
                msg = e.args[0] if isinstance(e, KeyError) and e.args else str(e)
                where = (
                    f"grid cell {cell.index} ({cell.label})" if cell.params else f"{kind}s"
                )
                raise UserError(
                    f"{spec.source}: {where}: {kind} '{name}' with settings "
                    f"{json.dumps(settings, default=str)}: {msg}"
                ) from None


# ----------------------------------------------------------------- overrides
def _parse_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(
    spec: StudySpec,
    sets: list[str] | tuple[str, ...] = (),
    seeds: int | None = None,
    root_seed: int | None = None,
    out: str | None = None,
) -> StudySpec:
    """Apply command-line overrides.

    ``sets`` are ``KEY=VALUE`` strings, VALUE read as TOML (``0.5``, ``true``,
    ``[0.3, 0.9]``; anything else is a string).  KEY is ``algorithm.SETTING`` or
    ``problem.SETTING`` (applied to every algorithm / problem of the study),
    ``seeds``, ``root_seed`` or ``name``.  Overriding changes the study's
    fingerprint: it is a different study.
    """
    src = f"{spec.source} (with --set)"
    problems, algorithms = list(spec.problems), list(spec.algorithms)
    changes: dict[str, Any] = {}
    for item in sets:
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise UserError(f"--set {item!r}: expected KEY=VALUE, e.g. algorithm.generations=50")
        value = _parse_value(text.strip())
        target, _, setting = key.partition(".")
        if target in GRID_TARGETS and setting:
            if any(k == key for k, _ in spec.grid):
                raise UserError(f"--set {key}: '{key}' is a grid key of this study; "
                                "it cannot also be fixed")
            if target == "problem":
                problems = [replace(p, settings={**p.settings, setting: value}) for p in problems]
            else:
                algorithms = [
                    replace(a, settings={**a.settings, setting: value}) for a in algorithms
                ]
        elif key in ("seeds", "root_seed", "name"):
            changes[key] = value
        else:
            raise UserError(f"--set {key}: unknown key; allowed: algorithm.SETTING, "
                            "problem.SETTING, seeds, root_seed, name")
    if seeds is not None:
        changes["seeds"] = seeds
    if root_seed is not None:
        changes["root_seed"] = root_seed
    if out is not None:
        changes["out"] = out
    data = {**_as_data(spec), **changes}
    data["problems"] = [_entry_data(p) for p in problems]
    data["algorithms"] = [_entry_data(a) for a in algorithms]
    return parse_study(data, source=src if sets else spec.source, default_name=spec.name)


def _entry_data(e: ProblemSpec | AlgorithmSpec) -> dict[str, Any]:
    d: dict[str, Any] = {"name": e.name, "settings": dict(e.settings)}
    if e.label:
        d["label"] = e.label
    return d


def _as_data(spec: StudySpec) -> dict[str, Any]:
    d: dict[str, Any] = {
        "name": spec.name,
        "description": spec.description,
        "seeds": spec.seeds,
        "root_seed": spec.root_seed,
        "problems": [_entry_data(p) for p in spec.problems],
        "algorithms": [_entry_data(a) for a in spec.algorithms],
    }
    if spec.out:
        d["out"] = spec.out
    if spec.grid:
        d["grid"] = {k: list(v) for k, v in spec.grid}
    report: dict[str, Any] = {}
    if spec.metrics is not None:
        report["metrics"] = list(spec.metrics)
    if spec.published:
        report["published"] = spec.published
    if report:
        d["report"] = report
    return d


# ------------------------------------------------------------------- presets
#: crossover rates of seed 002's ten case studies (section 5.1, Table 4).
CR_SWEEP_VALUES = (0, 0.01, 0.05, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1)

PRESETS: dict[str, dict[str, Any]] = {
    "cr-sweep": {
        "name": "cr-sweep",
        "description": (
            "Seed 002, section 5.1: DE/rand/1/bin with the paper's constraint handling on the "
            "eight-bar biped leg, NP = 20, G_max = 500, F drawn in (0.3, 0.9) each generation, "
            "ten crossover rates × four runs (Tables 4 and 5)."
        ),
        "seeds": 4,
        "root_seed": 2017,
        "problems": [{"name": "biped"}],
        "algorithms": [
            {
                "name": "de",
                "settings": {"pop_size": 20, "generations": 500, "f_range": [0.3, 0.9],
                             "rule": "seed002"},
            }
        ],
        "grid": {"algorithm.cr": list(CR_SWEEP_VALUES)},
        "report": {"published": "seed002-cr-sweep"},
    },
    "knee-ga": {
        "name": "knee-ga",
        "description": (
            "Seed 000: the binary GA with the paper's settings on the Watt I six-bar knee, "
            "a few seeds."
        ),
        "seeds": 3,
        "root_seed": 2021,
        "problems": [{"name": "knee"}],
        "algorithms": [{"name": "ga", "settings": paper_settings("knee", "ga")}],
    },
}


def preset(name: str) -> StudySpec:
    """A built-in study by name (see :data:`PRESETS`)."""
    if name not in PRESETS:
        raise UserError(f"unknown study preset '{name}'; presets: {', '.join(PRESETS)} "
                        "(or a study file ending in .toml)")
    data = json.loads(json.dumps(PRESETS[name]))
    return parse_study(data, source=f"preset '{name}'", default_name=name)
