"""The typed report of one design: what every reader (tables, pictures, DXF, studies) uses.

A problem's :meth:`~mechsynth.problems.base.Problem.report` returns a
:class:`DesignReport`; ``result.json`` stores its :meth:`~DesignReport.to_dict`
and every reader rebuilds it with :meth:`DesignReport.from_dict`, so there is
one layout, checked when it is built:

* ``metrics`` with their units and one declared ``headline`` metric (the figure
  a study's tables and a picture's title show: RMS distance, J, …);
* ``points``: the targets and the generated points *paired by index* (a target
  whose point does not exist has ``generated = None``, never a shifted list);
* ``curves``: named polylines (full-cycle curve of the tracked point, polode);
* ``poses``: the linkage drawn at named inputs — every placed joint, every link
  by name with its joints (the ground link named ``ground`` and drawn as
  ground), the ground joints;
* ``constraints``: every column with its value, kind, source, unit, description
  and whether it is met;
* ``notes`` and ``details`` (problem-specific, JSON-able: a knee's flexion
  curve, a biped's expanded design).

All lengths are in the problem's ``length_unit``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["ConstraintRow", "DesignReport", "PointPair", "Pose", "constraint_rows"]

XY = tuple[float, float]
#: headline metrics of reports written before the headline was declared, by preference.
_LEGACY_HEADLINES = ("rms", "rms_distance", "J", "objective")


def _xy(p: Any) -> XY | None:
    if p is None:
        return None
    if isinstance(p, complex):
        x, y = p.real, p.imag
    else:
        try:
            x, y = (float(v) if v is not None else math.nan for v in p)
        except (TypeError, ValueError):
            return None
    return (float(x), float(y)) if math.isfinite(x) and math.isfinite(y) else None


def _num(v: Any) -> float | None:
    if v is None or isinstance(v, bool):
        return None
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


@dataclass(frozen=True)
class PointPair:
    """Target ``index`` (1-based) and the point the design generates for it."""

    index: int
    target: XY
    generated: XY | None
    distance: float | None

    @staticmethod
    def make(index: int, target: Any, generated: Any) -> PointPair:
        t = _xy(target)
        if t is None:
            raise ValueError(f"report: target {index} is not a finite point: {target!r}")
        g = _xy(generated)
        d = None if g is None else math.hypot(g[0] - t[0], g[1] - t[1])
        return PointPair(index, t, g, d)


@dataclass(frozen=True)
class Pose:
    """The linkage at one input: placed joints, links by name, ground joints.

    Attributes
    ----------
    joints : dict of str to (x, y)
        Every joint placed at this input (a joint that does not assemble is absent).
    links : dict of str to tuple of str
        Each rigid link with the joints it carries (two: a bar; three or more: a
        plate drawn as a polygon in the listed order); ``"ground"`` is the frame.
    ground : tuple of str
        The ground joints (pivots).
    tracked : tuple of str
        The joints whose paths matter (coupler point, foot, ICR).
    input : float or None
        The input value (crank angle, rad) of this pose.
    label : str
        What the pose is (``"target 1"``, ``"full flexion"``).
    """

    joints: dict[str, XY]
    links: dict[str, tuple[str, ...]]
    ground: tuple[str, ...] = ()
    tracked: tuple[str, ...] = ()
    input: float | None = None
    label: str = ""

    def segments(self) -> list[tuple[str, XY, XY]]:
        """(link, a, b) segments of the bars and the plates' edges that are placed."""
        out = []
        for name, members in self.links.items():
            pts = [self.joints[j] for j in members if j in self.joints]
            if len(pts) < 2:
                continue
            ring = pts if len(pts) == 2 else [*pts, pts[0]]
            for a, b in itertools.pairwise(ring):
                out.append((name, a, b))
        return out


@dataclass(frozen=True)
class ConstraintRow:
    """One constraint column of a design."""

    name: str
    kind: str
    source: str
    unit: str
    description: str
    value: float | None
    met: bool


@dataclass
class DesignReport:
    """Everything a reader needs about one design (see the module docstring)."""

    metrics: dict[str, float | None]
    headline: str
    metric_units: dict[str, str] = field(default_factory=dict)
    points: list[PointPair] = field(default_factory=list)
    curves: dict[str, list[XY]] = field(default_factory=dict)
    poses: dict[str, Pose] = field(default_factory=dict)
    constraints: list[ConstraintRow] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    details: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.headline not in self.metrics:
            raise ValueError(f"report: headline metric {self.headline!r} is not among the "
                             f"metrics {list(self.metrics)}")
        idx = [p.index for p in self.points]
        if idx != list(range(1, len(idx) + 1)):
            raise ValueError("report: points must be paired with targets 1..N in order")

    # --------------------------------------------------------------- access
    @property
    def headline_value(self) -> float | None:
        return self.metrics.get(self.headline)

    @property
    def headline_unit(self) -> str:
        return self.metric_units.get(self.headline, "")

    @property
    def targets(self) -> list[XY]:
        return [p.target for p in self.points]

    @property
    def generated(self) -> list[XY | None]:
        return [p.generated for p in self.points]

    # ---------------------------------------------------------------- JSON
    def to_dict(self) -> dict[str, Any]:
        """The ``report`` object of ``result.json``."""

        def pt(p: XY | None) -> list[float] | None:
            return None if p is None else [p[0], p[1]]

        return {
            "metrics": dict(self.metrics),
            "metric_units": dict(self.metric_units),
            "headline": self.headline,
            "points": {
                "targets": [pt(p.target) for p in self.points],
                "generated": [pt(p.generated) for p in self.points],
                "distances": [p.distance for p in self.points],
            },
            "curves": {k: [pt(p) for p in v] for k, v in self.curves.items()},
            "poses": {
                k: {
                    "label": v.label,
                    "input": v.input,
                    "joints": {j: pt(p) for j, p in v.joints.items()},
                    "links": {n: list(m) for n, m in v.links.items()},
                    "ground": list(v.ground),
                    "tracked": list(v.tracked),
                }
                for k, v in self.poses.items()
            },
            "constraints": [
                {"name": c.name, "kind": c.kind, "equation": c.source, "unit": c.unit,
                 "description": c.description, "value": c.value, "met": c.met}
                for c in self.constraints
            ],
            "notes": list(self.notes),
            **self.details,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DesignReport:
        """Rebuild a report from its ``to_dict`` (``result.json``'s ``report``).

        Raises
        ------
        ValueError
            If the object is not a report.
        """
        if not isinstance(d, Mapping) or not isinstance(d.get("metrics"), Mapping):
            raise ValueError("not a mechsynth report (no 'metrics' object)")
        metrics = {str(k): _num(v) for k, v in d["metrics"].items()}
        headline = d.get("headline")
        if headline not in metrics:  # a report written before headlines were declared
            headline = next((h for h in _LEGACY_HEADLINES if h in metrics),
                            next(iter(metrics), "objective"))
            metrics.setdefault(headline, None)
        pts = d.get("points") or {}
        tg = list(pts.get("targets") or [])
        gen = list(pts.get("generated") or [])
        points = [PointPair.make(i + 1, t, gen[i] if i < len(gen) else None)
                  for i, t in enumerate(tg) if _xy(t) is not None]
        points = [PointPair(k + 1, p.target, p.generated, p.distance)
                  for k, p in enumerate(points)]
        curves = {str(k): [q for q in (_xy(p) for p in v or []) if q is not None]
                  for k, v in (d.get("curves") or {}).items()}
        poses = {}
        for k, v in (d.get("poses") or {}).items():
            if not isinstance(v, Mapping):
                continue
            joints = {str(j): q for j, p in (v.get("joints") or {}).items()
                      if (q := _xy(p)) is not None}
            raw = v.get("links") or {}
            ground = []
            for g in v.get("ground") or ():
                for j in ([g] if isinstance(g, str) else g):  # names, or pairs of names
                    if str(j) not in ground:
                        ground.append(str(j))
            if isinstance(raw, Mapping):
                links = {str(n): tuple(map(str, m)) for n, m in raw.items()}
            else:  # a report written before links were named: lists of joints
                links = {f"link{i + 1}": tuple(map(str, m)) for i, m in enumerate(raw)}
                for i, m in enumerate(v.get("ternary") or []):
                    links[f"plate{i + 1}"] = tuple(map(str, m))
                if len(ground) >= 2:
                    links["ground"] = tuple(ground)
            poses[str(k)] = Pose(joints, links, tuple(ground),
                                 tuple(map(str, v.get("tracked") or ())), _num(v.get("input")),
                                 str(v.get("label") or k))
        cons = [
            ConstraintRow(str(c.get("name")), str(c.get("kind", "")),
                          str(c.get("equation", "")), str(c.get("unit", "")),
                          str(c.get("description", "")), _num(c.get("value")),
                          bool(c.get("met")))
            for c in d.get("constraints") or [] if isinstance(c, Mapping)
        ]
        known = {"metrics", "metric_units", "headline", "points", "curves", "poses",
                 "constraints", "notes"}
        return cls(metrics=metrics, headline=str(headline),
                   metric_units={str(k): str(v) for k, v in (d.get("metric_units") or {}).items()},
                   points=points, curves=curves, poses=poses, constraints=cons,
                   notes=[str(n) for n in d.get("notes") or []],
                   details={k: v for k, v in d.items() if k not in known})


def constraint_rows(columns: Sequence[Any], values: Sequence[float]) -> list[ConstraintRow]:
    """Rows from a problem's constraint columns and one design's ``g`` values."""
    rows = []
    for c, g in zip(columns, values, strict=True):
        v = _num(g)
        rows.append(ConstraintRow(c.name, c.kind, c.equation, getattr(c, "unit", ""),
                                  c.description, v, v is not None and v <= 0.0))
    return rows
