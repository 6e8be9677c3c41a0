"""Statistics of a study, per run and per grid cell, like seed 002's Tables 4 and 5.

Per run (from the store): Table 4's figures of the final population —
``J_best`` (J of the best feasible individual), mean, sample standard deviation
(ddof = 1) and median of J over the feasible individuals, INF % (share of
non-feasible individuals) — computed by
:func:`mechsynth.algorithms.de.population_stats` for any algorithm, and
Table 5's d̄ and σ_d of the run's best design, read from the run's metrics.

Per cell, the "Promedio" rows of the paper: the mean over the cell's runs of
each of those figures (J_best, mean, std, median and the metrics over the runs
that have a value; INF % over all runs), plus the best J_best of the cell and
the number of runs that ended with a feasible individual.

Output: a rich table in the terminal, CSV and Markdown files, and a box plot of
the final J of every run per cell (PNG, matplotlib's Agg canvas).  For the
``cr-sweep`` preset the report puts the paper's published Tables 4/5 beside the
measured figures, labelled as published: they are shown, never used.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "DEFAULT_METRICS",
    "PUBLISHED",
    "StudyTables",
    "box_stats",
    "boxplot",
    "log_scale",
    "objective_summary",
    "objective_unit",
    "published_table",
    "study_tables",
    "write_csv",
    "write_markdown",
]

#: population-statistics keys (from population_stats) and their column headers
POP_COLUMNS: tuple[tuple[str, str], ...] = (
    ("J_best", "J_best"),
    ("J_mean", "mean"),
    ("J_std", "std"),
    ("J_median", "median"),
    ("inf_percent", "INF %"),
)

#: run metrics shown by default per problem instead of its report's headline metric
#: (d̄ and σ_d of Table 5 for the biped, whose headline J is the objective itself).
DEFAULT_METRICS: dict[str, tuple[str, ...]] = {
    "biped": ("d_mean", "d_std"),
}


def _headline(run: Mapping[str, Any]) -> str | None:
    """The headline metric a run's report declares (RMS distance, J, ...)."""
    result = run.get("result")
    if isinstance(result, Mapping):
        rep = result.get("report")
        if isinstance(rep, Mapping) and isinstance(rep.get("headline"), str):
            return rep["headline"]
    m = run.get("metrics") or {}
    return next((k for k in ("rms", "rms_distance", "J") if k in m), None)


def _f(v: Any) -> float | None:
    if v is None or isinstance(v, bool):
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _mean(vals: Sequence[float | None]) -> float | None:
    xs = [v for v in vals if v is not None]
    return sum(xs) / len(xs) if xs else None


@dataclass
class StudyTables:
    """Per-run and per-cell rows (flat dicts of scalars) and the metric columns used."""

    runs: list[dict[str, Any]]
    cells: list[dict[str, Any]]
    metrics: tuple[str, ...]
    grid_keys: tuple[str, ...]
    published: dict[str, Any] | None = None
    comparison: list[dict[str, Any]] = field(default_factory=list)


def study_tables(
    runs: Sequence[dict[str, Any]],
    metrics: Sequence[str] | None = None,
    cells: Sequence[Any] | None = None,
    published: str | None = None,
) -> StudyTables:
    """Build the per-run and per-cell tables from stored runs (:meth:`Store.runs`).

    Parameters
    ----------
    runs : list of dict
        Stored runs (decoded rows).
    metrics : sequence of str, optional
        Run metrics to show (default: :data:`DEFAULT_METRICS` of the problem(s),
        those the runs have).
    cells : sequence of Cell, optional
        The study's cells, so that cells without any finished run still appear.
    published : str, optional
        Key of :data:`PUBLISHED`: attach the published table and a comparison.
    """
    runs = sorted(runs, key=lambda r: (r["cell"], r["run_index"]))
    if metrics is None:
        seen: dict[str, None] = {}
        for r in runs:
            for m in DEFAULT_METRICS.get(r["problem"], (_headline(r),)):
                if m is not None and m in (r.get("metrics") or {}):
                    seen[m] = None
        metrics = tuple(seen)
    metrics = tuple(metrics)
    grid_keys: dict[str, None] = {}
    for r in runs:
        for k in r.get("params") or {}:
            grid_keys[k] = None
    if cells is not None:
        for c in cells:
            for k in c.params:
                grid_keys[k] = None

    run_rows = []
    for r in runs:
        pop = r.get("population_stats") or {}
        m = r.get("metrics") or {}
        row: dict[str, Any] = {
            "id": r.get("id"),
            "cell": r["cell"],
            "cell_label": r.get("cell_label"),
            **{f"param.{k}": (r.get("params") or {}).get(k) for k in grid_keys},
            "run": r["run_index"],
            **{key: _f(pop.get(key)) for key, _ in POP_COLUMNS},
            "objective": _f(r.get("objective")),
            "feasible": bool(r.get("feasible")),
            **{f"metric.{k}": _f(m.get(k)) if r.get("feasible") else None for k in metrics},
            "evaluations": r.get("evaluations"),
            "wall_time": _f(r.get("wall_time")),
        }
        run_rows.append(row)

    by_cell: dict[int, list[dict[str, Any]]] = {}
    labels: dict[int, str] = {}
    params: dict[int, dict[str, Any]] = {}
    if cells is not None:
        for c in cells:
            by_cell[c.index] = []
            labels[c.index] = c.label
            params[c.index] = dict(c.params)
    for r, row in zip(runs, run_rows, strict=True):
        by_cell.setdefault(r["cell"], []).append(row)
        labels.setdefault(r["cell"], r.get("cell_label") or str(r["cell"]))
        params.setdefault(r["cell"], dict(r.get("params") or {}))

    cell_rows = []
    for ci in sorted(by_cell):
        rows = by_cell[ci]
        jb = [row["J_best"] for row in rows]
        best_i = min(
            (i for i, v in enumerate(jb) if v is not None), key=lambda i: jb[i], default=None
        )
        crow: dict[str, Any] = {
            "cell": ci,
            "cell_label": labels[ci],
            **{f"param.{k}": params[ci].get(k) for k in grid_keys},
            "runs": len(rows),
            "feasible_runs": sum(1 for row in rows if row["feasible"]),
            **{key: _mean([row[key] for row in rows]) for key, _ in POP_COLUMNS},
            **{f"metric.{k}": _mean([row[f"metric.{k}"] for row in rows]) for k in metrics},
            "best_J_best": jb[best_i] if best_i is not None else None,
            "best_run": rows[best_i]["run"] if best_i is not None else None,
            **{
                f"best.metric.{k}": rows[best_i][f"metric.{k}"] if best_i is not None else None
                for k in metrics
            },
            "mean_wall_time": _mean([row["wall_time"] for row in rows]),
        }
        cell_rows.append(crow)

    tables = StudyTables(run_rows, cell_rows, metrics, tuple(grid_keys))
    if published:
        tables.published = published_table(published)
        if tables.published.get("available"):
            tables.comparison = _compare(tables, tables.published)
    return tables


# ------------------------------------------------------------------ published
def _seed002_cr_sweep() -> dict[str, Any]:
    """Seed 002's Tables 4 and 5 (published, per CR case and run), from ``problems.biped_data``.

    Per case: the published per-run values; ``average`` — their mean over the
    runs that have a value (the paper's "Promedio" rows, recomputed from the
    printed runs); ``best`` — the run with the lowest published J_best (the
    paper's bold row) with its Table 5 d̄ and σ_d.  Table 4's mean / std / median
    columns are used when ``biped_data`` carries them (``TABLE4_MEAN``,
    ``TABLE4_STD``, ``TABLE4_MEDIAN``), else left out.
    """
    from ..problems import biped_data as data

    extra = {
        "J_mean": getattr(data, "TABLE4_MEAN", None),
        "J_std": getattr(data, "TABLE4_STD", None),
        "J_median": getattr(data, "TABLE4_MEDIAN", None),
    }
    cases = []
    for case, cr in data.CROSSOVER.items():
        jb = data.TABLE4_J_BEST[case]
        inf = data.TABLE4_INF[case]
        t5 = data.TABLE5.get(case, {})
        runs = []
        for i in range(len(jb)):
            run = i + 1
            row: dict[str, Any] = {
                "run": run,
                "J_best": jb[i],
                "inf_percent": inf[i] if i < len(inf) else None,
                "d_mean": t5[run][1] if run in t5 else None,
                "d_std": t5[run][2] if run in t5 else None,
            }
            for key, table in extra.items():
                vals = table.get(case) if table is not None else None
                row[key] = vals[i] if vals is not None and i < len(vals) else None
            runs.append(row)
        keys = ("J_best", "J_mean", "J_std", "J_median", "inf_percent", "d_mean", "d_std")
        average = {k: _mean([_f(r[k]) for r in runs]) for k in keys}
        best_run = min((r for r in runs if r["J_best"] is not None),
                       key=lambda r: r["J_best"], default=None)
        cases.append({"case": case, "value": cr, "runs": runs, "average": average,
                      "best": dict(best_run) if best_run else {}})
    missing = [k for k, v in extra.items() if v is None]
    notes = ["Published: Pantoja-García et al. (2017), Table 4 (J_best, INF) and Table 5 "
             "(d̄, σ_d of each run's best design); NP = 20, G_max = 500, 4 runs per CR."]
    if missing:
        notes.append("Table 4's mean / std / median columns are not transcribed in "
                     "mechsynth.problems.biped_data, so they are not compared.")
    notes.append("Averages of published values are computed here from the printed runs.")
    return {
        "title": "seed 002, Tables 4 and 5 (published)",
        "source": "seed 002 (Pantoja-García et al. 2017), Tables 4 and 5",
        "grid_key": "algorithm.cr",
        "cases": cases,
        "notes": notes,
    }


#: published tables a study report can show beside its own figures
PUBLISHED: dict[str, Callable[[], dict[str, Any]]] = {
    "seed002-cr-sweep": _seed002_cr_sweep,
}


def published_table(key: str) -> dict[str, Any]:
    """A published table by key, or ``{"available": False, "reason": ...}``."""
    try:
        out = dict(PUBLISHED[key]())
    except (ImportError, AttributeError) as e:
        return {"available": False, "key": key, "reason": f"published data not found ({e})"}
    out.setdefault("available", True)
    out["key"] = key
    return out


def _compare(tables: StudyTables, pub: dict[str, Any]) -> list[dict[str, Any]]:
    """Measured cell averages beside the published ones, matched on the grid value."""
    gk = pub["grid_key"]
    cases = pub["cases"]
    out = []
    for c in tables.cells:
        v = c.get(f"param.{gk}")
        case = next((cs for cs in cases if _same(cs["value"], v)), None)
        if case is None:
            continue
        avg = case.get("average", {})
        best = case.get("best", {})
        row: dict[str, Any] = {"cell": c["cell"], f"param.{gk}": v, "case": case.get("case")}
        for key, _ in POP_COLUMNS:
            row[f"measured.{key}"] = c.get(key)
            row[f"published.{key}"] = _f(avg.get(key))
        row["measured.best_J_best"] = c.get("best_J_best")
        row["published.best_J_best"] = _f(best.get("J_best"))
        for k in tables.metrics:
            row[f"measured.best.{k}"] = c.get(f"best.metric.{k}")
            row[f"published.best.{k}"] = _f(best.get(k))
        out.append(row)
    return out


def _same(a: Any, b: Any) -> bool:
    fa, fb = _f(a), _f(b)
    if fa is not None and fb is not None:
        return abs(fa - fb) <= 1e-12 * max(1.0, abs(fa))
    return a == b


# --------------------------------------------------------------------- output
def fmt(v: Any, key: str = "", digits: int = 4) -> str:
    """A table cell: floats in scientific notation, '–' for missing values.

    Grid values (``param.*``) and percentages print as ``g``, times with 3 digits.
    """
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if "percent" in key or key.startswith("param.") or key.endswith("INF %"):
            return f"{v:.4g}"
        if "wall_time" in key:
            return f"{v:.3g}"
        return f"{v:.{digits}e}" if v != 0 else "0"
    if isinstance(v, list | dict):
        return json.dumps(v)
    return str(v)


def write_csv(rows: Sequence[dict[str, Any]], path: str | Path) -> Path:
    """Write rows (dicts) as CSV, columns in first-seen order; missing values empty."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols: dict[str, None] = {}
    for r in rows:
        for k in r:
            cols[k] = None
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(cols), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else (json.dumps(v) if isinstance(v, list | dict)
                                                   else v)) for k, v in r.items()})
    return path


def _headers(tables: StudyTables, per_run: bool, compact: bool = False
             ) -> list[tuple[str, str]]:
    cols: list[tuple[str, str]] = [("cell", "cell")]
    cols += [(f"param.{k}", k.split(".", 1)[1]) for k in tables.grid_keys]
    if not tables.grid_keys:
        cols.append(("cell_label", "cell"))
    cols += [("run", "run")] if per_run else [("runs", "runs"), ("feasible_runs", "feasible")]
    cols += list(POP_COLUMNS)
    cols += [(f"metric.{k}", k) for k in tables.metrics]
    if per_run:
        cols += [("evaluations", "evals"), ("wall_time", "time [s]")]
    else:
        cols += [("best_J_best", "best J_best")]
        if not compact:
            cols += [(f"best.metric.{k}", f"{k} (best)") for k in tables.metrics]
    return cols


def markdown_table(rows: Sequence[dict[str, Any]], cols: Sequence[tuple[str, str]]) -> str:
    """Rows as a GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(h for _, h in cols) + " |",
             "|" + "|".join("---" for _ in cols) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(k), k) for k, _ in cols) + " |")
    return "\n".join(lines)


def _comparison_cols(tables: StudyTables, compact: bool = False) -> list[tuple[str, str]]:
    """Measured / published column pairs; ``compact`` drops pairs never published."""
    pub = tables.published or {}
    gk = pub.get("grid_key", "")
    cols = [(f"param.{gk}", gk.split(".", 1)[-1])]
    pairs = [(key, head) for key, head in POP_COLUMNS]
    pairs.append(("best_J_best", "best J_best"))
    metrics = tables.metrics[:1] if compact else tables.metrics
    pairs += [(f"best.{k}", f"{k} (best)") for k in metrics]
    for key, head in pairs:
        if compact and all(r.get(f"published.{key}") is None for r in tables.comparison):
            continue
        cols += [(f"measured.{key}", head),
                 (f"published.{key}", f"{head} (pub.)" if compact else f"{head} PUBLISHED")]
    return cols


def write_markdown(tables: StudyTables, path: str | Path, title: str = "Study",
                   notes: Sequence[str] = ()) -> Path:
    """The report as Markdown: per-cell averages, per-run figures, published comparison."""
    path = Path(path)
    parts = [f"# {title}", ""]
    parts += [*notes, ""] if notes else []
    parts += [
        "## Per cell (mean over the cell's runs; J_best, mean, std, median over the feasible "
        "individuals of each run's final population; INF % the non-feasible share)",
        "",
        markdown_table(tables.cells, _headers(tables, per_run=False)),
        "",
        "## Per run",
        "",
        markdown_table(tables.runs, _headers(tables, per_run=True)),
        "",
    ]
    pub = tables.published
    if pub is not None:
        if pub.get("available"):
            parts += [
                f"## Measured beside published: {pub.get('title', pub['key'])}",
                "",
                f"Published values are copied from {pub.get('source', 'the paper')} for "
                "comparison only (averages over the paper's runs; 'best' is the paper's best "
                "run of each case). They are not produced by this software.",
                "",
                markdown_table(tables.comparison, _comparison_cols(tables)),
                "",
            ]
            for n in pub.get("notes", []):
                parts.append(f"- {n}")
            parts.append("")
        else:
            parts += [f"Published table '{pub['key']}' not shown: {pub.get('reason')}", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(parts))
    return path


def print_tables(console: Any, tables: StudyTables, title: str = "Study",
                 per_run: bool = False) -> None:
    """Print the per-cell table (and optionally per-run) with rich."""
    from rich.table import Table

    def table(rows: Sequence[dict[str, Any]], cols: Sequence[tuple[str, str]], t: str) -> Any:
        tb = Table(title=t, show_lines=False)
        for _, h in cols:
            tb.add_column(h, justify="right")
        for r in rows:
            tb.add_row(*(fmt(r.get(k), k, digits=3) for k, _ in cols))
        return tb

    console.print(table(tables.cells, _headers(tables, per_run=False, compact=True),
                        f"{title}: per cell (means over runs)"))
    if per_run:
        console.print(table(tables.runs, _headers(tables, per_run=True), f"{title}: per run"))
    if tables.published is not None and tables.published.get("available") and tables.comparison:
        console.print(table(tables.comparison, _comparison_cols(tables, compact=True),
                            "measured beside PUBLISHED "
                            f"({tables.published.get('source', '')}; published = the paper's)"))


def objective_unit(run: Mapping[str, Any]) -> str:
    """The unit of a run's objective (a flat run row): the squared length unit of its
    problem's settings or class (``mm²`` for the knee, ``m²`` for the biped), ``rad²``
    for function generation; ``""`` when unknown."""
    problem = str(run.get("problem") or "")
    if problem == "function":
        return "rad²"
    unit = run.get("problem.length_unit")
    if not unit:
        from importlib import import_module

        from ..problems import PROBLEMS

        target = PROBLEMS.get(problem)
        if target is None:
            return ""
        mod, cls = target.split(":")
        unit = getattr(getattr(import_module(mod), cls), "length_unit", "")
    return f"{unit}²" if unit else ""


def boxplot(tables: StudyTables, path: str | Path, title: str = "Study",
            log: bool | None = None) -> Path | None:
    """Box plot of the final J of every run per cell (runs whose best is feasible).

    The y axis is logarithmic when the values span more than two decades (or
    ``log=True``).  Each label carries the count of feasible runs.  Returns the
    path, or None when no run has a feasible final J.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    data, labels = [], []
    for c in tables.cells:
        vals = [r["objective"] for r in tables.runs
                if r["cell"] == c["cell"] and r["feasible"] and r["objective"] is not None]
        data.append(vals)
        head = (", ".join(fmt(c.get(f"param.{k}"), f"param.{k}") for k in tables.grid_keys)
                or c["cell_label"])
        labels.append(f"{head}\n{len(vals)}/{c['runs']}")
    flat = [v for vs in data for v in vs]
    if not flat:
        return None
    if log is None:
        log = log_scale(flat)
    fig = Figure(figsize=(max(6.0, 0.7 * len(data) + 2.0), 4.5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    positions = list(range(1, len(data) + 1))
    present = [(p, d) for p, d in zip(positions, data, strict=True) if d]
    ax.boxplot([d for _, d in present], positions=[p for p, _ in present], widths=0.6)
    for p, d in present:
        ax.plot([p] * len(d), d, "o", ms=3, alpha=0.5, color="tab:blue")
    ax.set_xticks(positions)
    ax.set_xticklabels(labels, fontsize=8)
    if log:
        ax.set_yscale("log")
    keys = ", ".join(k.split(".", 1)[1] for k in tables.grid_keys) or "cell"
    ax.set_xlabel(f"{keys}   (feasible runs / runs)")
    units = {objective_unit(r) for r in tables.runs}
    unit = units.pop() if len(units) == 1 else ""
    ax.set_ylabel(f"final J [{unit}] (feasible runs)" if unit else "final J (feasible runs)")
    ax.set_title(title)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def log_scale(values: Sequence[float]) -> bool:
    """Whether a box plot of ``values`` takes a logarithmic axis: every value positive
    and the largest more than 100 times the smallest (more than two decades)."""
    pos = [v for v in values if v > 0]
    return bool(values) and len(pos) == len(values) and max(pos) / min(pos) > 100.0


def box_stats(values: Sequence[float], whis: float = 1.5) -> dict[str, Any] | None:
    """The figures of one box of a box plot, as matplotlib's ``boxplot`` draws them.

    Quartiles by linear interpolation (``numpy.percentile``), whiskers at the
    most extreme values within ``whis`` interquartile ranges of the box, the
    values beyond them as fliers.  None for no values.
    """
    import numpy as np

    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return None
    q1, med, q3 = (float(v) for v in np.percentile(x, [25.0, 50.0, 75.0]))
    iqr = q3 - q1
    lo = x[x >= q1 - whis * iqr]
    hi = x[x <= q3 + whis * iqr]
    wlo = float(lo.min()) if lo.size else q1
    whi = float(hi.max()) if hi.size else q3
    return {"q1": q1, "median": med, "q3": q3, "whislo": wlo, "whishi": whi,
            "fliers": [float(v) for v in x if v < wlo or v > whi]}


def objective_summary(tables: StudyTables) -> list[dict[str, Any]]:
    """Per cell, the final objective of its runs: the figures the box plot draws.

    Over the runs whose best design is feasible (as :func:`boxplot`): ``runs``,
    ``feasible_runs``, ``feasible_share`` (0–1), ``best``, ``median``,
    ``mean``, ``worst`` of the final objective, ``values`` (per run, in run
    order; ``run_ids`` their store ids), ``box`` (:func:`box_stats`, or None
    without a feasible run) and ``mean_wall_time`` (s, over every run).
    """
    out = []
    for c in tables.cells:
        rows = [r for r in tables.runs if r["cell"] == c["cell"]]
        ok = [r for r in rows if r["feasible"] and r["objective"] is not None]
        vals = [float(r["objective"]) for r in ok]
        box = box_stats(vals)
        out.append({
            "cell": c["cell"],
            "cell_label": c["cell_label"],
            "runs": len(rows),
            "feasible_runs": len(ok),
            "feasible_share": len(ok) / len(rows) if rows else None,
            "best": min(vals) if vals else None,
            "median": box["median"] if box else None,
            "mean": sum(vals) / len(vals) if vals else None,
            "worst": max(vals) if vals else None,
            "values": vals,
            "run_ids": [r["id"] for r in ok],
            "box": box,
            "mean_wall_time": _mean([r["wall_time"] for r in rows]),
        })
    return out
