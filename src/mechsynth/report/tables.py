"""Terminal tables (rich) for run results, design evaluations and constraint reports."""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping, Sequence
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

__all__ = [
    "fmt",
    "make_console",
    "print_constraints",
    "print_points",
    "print_result",
    "table_from_rows",
]

#: tables are wide; narrower terminals get them wrapped rather than truncated.
MIN_WIDTH = 150


def make_console(quiet: bool = False, stderr: bool = False) -> Console:
    """The console every command prints through (no markup guessing, wide tables)."""
    width = max(shutil.get_terminal_size((MIN_WIDTH, 24)).columns, MIN_WIDTH)
    return Console(stderr=stderr, quiet=quiet, highlight=False, soft_wrap=False, width=width)


def fmt(v: Any, digits: int = 6) -> str:
    """Compact number formatting; None/NaN shown as '—'."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "—" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e6):
            return f"{v:.{digits - 2}e}"
        return f"{v:.{digits}g}"
    return str(v)


def table_from_rows(
    title: str, columns: Sequence[str], rows: Sequence[Sequence[Any]], justify_right: bool = True
) -> Table:
    """A rich table from plain rows (values formatted with :func:`fmt`)."""
    t = Table(title=escape(title), title_justify="left", header_style="bold")
    for i, c in enumerate(columns):
        t.add_column(escape(c), justify="right" if (justify_right and i > 0) else "left",
                     no_wrap=True, overflow="fold")
    for r in rows:
        t.add_row(*(Text(fmt(v)) for v in r))
    return t


def print_points(console: Console, report: Mapping[str, Any], unit: str) -> None:
    """Targets, generated points (paired by index) and their distances."""
    from ..problems.report import DesignReport

    try:
        rep = DesignReport.from_dict(report)
    except ValueError:
        return
    if not rep.points:
        return
    rows = []
    for p in rep.points:
        g = p.generated or (None, None)
        rows.append([p.index, p.target[0], p.target[1], g[0], g[1], p.distance])
    console.print(
        table_from_rows(
            "Precision points",
            ["#", f"x target [{unit}]", f"y target [{unit}]", f"x gen [{unit}]",
             f"y gen [{unit}]", f"distance [{unit}]"],
            rows,
        )
    )


def print_constraints(console: Console, constraints: Sequence[Mapping[str, Any]],
                      only_violated: bool = False, title: str | None = None) -> None:
    """Each constraint: its value (g <= 0 met), kind, source, met or not."""
    rows = []
    for c in constraints:
        if only_violated and c.get("met"):
            continue
        rows.append([c["name"], c.get("kind", ""), c.get("equation", ""), c.get("value"),
                     "met" if c.get("met") else "VIOLATED"])
    n_bad = sum(1 for c in constraints if not c.get("met"))
    counts = f"{len(constraints) - n_bad} met, {n_bad} violated"
    title = f"{title}: {counts}" if title else f"Constraints (g <= 0 met): {counts}"
    # cells as Text (no markup to parse) that fold instead of wrapping at words: a
    # biped's 222 rows print in 0.1 s instead of 0.28 s
    t = Table(title=escape(title), title_justify="left", header_style="bold")
    for col in ("constraint", "kind", "source", "g", "status"):
        t.add_column(col, justify="right" if col == "g" else "left", no_wrap=True,
                     overflow="fold")
    for r in rows:
        style = None if r[-1] == "met" else "red"
        t.add_row(*(Text(fmt(v)) for v in r), style=style)
    console.print(t)


def print_result(console: Console, res: Mapping[str, Any], constraints: str = "all") -> None:
    """The result of a run or an evaluation: summary, design, metrics, points, constraints.

    Parameters
    ----------
    constraints : {"all", "violated", "none"}
    """
    unit = res.get("length_unit", "")
    head = [("problem", res.get("problem"))]
    if "algorithm" in res:
        head += [("algorithm", res.get("algorithm")), ("seed", res.get("seed"))]
    head += [
        ("objective", res.get("objective")),
        ("feasible", res.get("feasible")),
        ("imaginary", res.get("imaginary")),
        ("constraints violated", res.get("n_violated")),
    ]
    if "evaluations" in res:
        head += [("evaluations", res.get("evaluations")), ("generations", res.get("generations")),
                 ("wall time [s]", res.get("wall_time")), ("stopped", res.get("message"))]
    if "constraints_met" in res:
        head.append(("constraints met", res.get("constraints_met")))
    if "within_bounds" in res:
        head.append(("within bounds", res.get("within_bounds")))
    if res.get("interrupted"):
        head.append(("interrupted", True))
    if unit:
        head.append(("length unit", unit))
    console.print(table_from_rows("Result", ["", "value"], head))
    design = res.get("design", {})
    choices = (res.get("report") or {}).get("choices") or {}
    if choices:  # discrete choices printed as their meaning, beside the variable
        console.print(table_from_rows("Design", ["variable", "value", "meaning"],
                                      [[k, v, choices.get(k, "")] for k, v in design.items()]))
    else:
        console.print(table_from_rows("Design", ["variable", "value"], list(design.items())))
    metrics = res.get("metrics", {})
    if metrics:
        console.print(table_from_rows("Metrics", ["metric", "value"], list(metrics.items())))
    print_points(console, res.get("report", {}), unit)
    if constraints != "none":
        print_constraints(console, res.get("constraints", []),
                          only_violated=constraints == "violated")
