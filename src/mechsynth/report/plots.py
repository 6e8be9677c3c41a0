"""Result pictures drawn from the typed design report.

Generic over :class:`~mechsynth.problems.report.DesignReport`, so every problem
gets the same two panels: (a) targets vs generated points (paired by index)
over the full-cycle curves (like Figure 6a of seed 000 / Figure 7 of seed
002), (b) the mechanism drawn at its named poses: bars, plates, the ground link
drawn as ground, ground pivots and the tracked point (Figure 6b / Figure 6).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..problems.report import DesignReport, Pose

__all__ = ["plot_report"]

_POSE_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def _xy(pts: Any) -> np.ndarray:
    a = np.array([[np.nan, np.nan] if p is None else [np.nan if v is None else v for v in p]
                  for p in pts or []], dtype=float)
    return a.reshape(-1, 2)


def _draw_points(ax: Any, rep: DesignReport) -> None:
    first = True
    for name, pts in rep.curves.items():
        xy = _xy(pts)
        if xy.size == 0 or name.startswith("flexion"):
            continue
        ax.plot(xy[:, 0], xy[:, 1], ":", color="0.4", lw=1.0, label=name if first else None)
        first = False
    for p in rep.points:  # each target joined to the point generated for it
        if p.generated is not None:
            ax.plot([p.target[0], p.generated[0]], [p.target[1], p.generated[1]], "-",
                    color="tab:red", lw=0.8, alpha=0.6)
    tg = _xy(rep.targets)
    gen = _xy([g for g in rep.generated if g is not None])
    if tg.size:
        ax.plot(tg[:, 0], tg[:, 1], "o", ms=7, mfc="none", mec="tab:red", label="targets")
        for p in rep.points:
            ax.annotate(str(p.index), p.target, textcoords="offset points", xytext=(4, 4),
                        fontsize=7)
    if gen.size:
        ax.plot(gen[:, 0], gen[:, 1], "s", ms=4, color="k", label="generated")


def _draw_pose(ax: Any, pose: Pose, colour: str, label: str, names: bool) -> None:
    """Bars as lines, plates as filled polygons, the ground link as ground."""
    js = pose.joints
    first = True
    for lname, members in pose.links.items():
        pts = [js[j] for j in members if j in js]
        if len(pts) < 2:
            continue
        xy = np.array(pts, dtype=float)
        if lname == "ground":
            ax.plot(xy[:, 0], xy[:, 1], "-", color="0.45", lw=4, alpha=0.35, zorder=1,
                    solid_capstyle="round")
            continue
        if len(pts) > 2:
            ax.fill(xy[:, 0], xy[:, 1], color=colour, alpha=0.18, lw=0)
            xy = np.vstack([xy, xy[:1]])
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=2, label=label if first else None)
        first = False
    span = np.ptp(np.array(list(js.values()), dtype=float), axis=0).max() if js else 0.0
    for j in pose.ground:
        if j in js:
            ax.plot(*js[j], marker="^", ms=10, color="0.3", zorder=2)
            if span > 0:
                _hatched_ground(ax, js[j], 0.035 * span)
    for name, p in js.items():
        mark = "*" if name in pose.tracked else "o"
        ax.plot(p[0], p[1], mark, ms=7 if mark == "*" else 4, mfc="white", mec=colour, zorder=3)
    if names and span > 0:
        for name, at in _label_places(js, 0.045 * span).items():
            ax.annotate(name, js[name], xytext=at, textcoords="data", fontsize=7,
                        ha="center", va="center", zorder=4)


def _label_places(joints: Mapping[str, Any], d: float) -> dict[str, tuple[float, float]]:
    """Where to write each joint's name: at distance ``d`` from it, in the one of eight
    directions farthest from every joint and every name already placed (greedy, in the
    order of the joints), so that names do not sit on each other or on a joint."""
    pts = np.array([[float(v[0]), float(v[1])] for v in joints.values()], dtype=float)
    ang = np.arange(8) * (np.pi / 4) + np.pi / 4  # up-right first
    dirs = d * np.c_[np.cos(ang), np.sin(ang)]
    placed: list[np.ndarray] = []
    out: dict[str, tuple[float, float]] = {}
    for name, p in zip(joints, pts, strict=True):
        cand = p[None, :] + dirs
        others = np.vstack([pts, *placed]) if placed else pts
        dist = np.linalg.norm(cand[:, None, :] - others[None, :, :], axis=2).min(axis=1)
        best = cand[int(np.argmax(dist))]
        placed.append(best[None, :])
        out[name] = (float(best[0]), float(best[1]))
    return out


def _hatched_ground(ax: Any, p: Any, s: float) -> None:
    """The usual ground symbol under a pivot: a base line with short hatches below."""
    x, y = float(p[0]), float(p[1]) - 0.8 * s
    ax.plot([x - s, x + s], [y, y], "-", color="0.3", lw=1.2, zorder=2)
    for k in range(5):
        u = x - s + k * (2 * s / 4)
        ax.plot([u, u - 0.45 * s], [y, y - 0.55 * s], "-", color="0.3", lw=0.8, zorder=2)


def _frame(ax: Any, xy: np.ndarray, pad: float) -> None:
    """Square, equal-aspect view of the finite points ``xy`` with ``pad`` around."""
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy) < 2:
        return
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = max(float((hi - lo).max()), 1e-12)
    c = 0.5 * (lo + hi)
    half = 0.5 * size * (1.0 + 2.0 * pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)


def plot_report(
    report: Mapping[str, Any] | DesignReport,
    path: str | os.PathLike[str],
    title: str = "",
    unit: str = "",
) -> None:
    """Write the two-panel result picture of one design to ``path`` (PNG).

    (a) frames the targets and generated points (a polode can run off to
    infinity); (b) frames the mechanism itself, so a small linkage is not lost
    in the frame of far targets.
    """
    rep = report if isinstance(report, DesignReport) else DesignReport.from_dict(report)
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.0))
    ax = axes[0]
    _draw_points(ax, rep)
    ax.set_title("(a) targets vs generated, full-cycle curve")
    _frame(ax, np.concatenate([_xy(rep.targets),
                               _xy([g for g in rep.generated if g is not None])]), 0.3)
    _legend_below(ax)
    ax = axes[1]
    joints = [p for pose in rep.poses.values() for p in pose.joints.values()]
    tg = _xy(rep.targets)
    for i, (name, pose) in enumerate(rep.poses.items()):
        _draw_pose(ax, pose, _POSE_COLOURS[i % len(_POSE_COLOURS)], name, names=i == 0)
    view = _xy(joints) if joints else tg
    _frame(ax, view, 0.15)
    if tg.size:
        ax.plot(tg[:, 0], tg[:, 1], "o", ms=5, mfc="none", mec="tab:red", alpha=0.5,
                label="targets")
    ax.set_title("(b) mechanism (ground ▲, tracked point ★)")
    _legend_below(ax)
    for ax in axes:
        ax.grid(True, lw=0.3)
        if unit:
            ax.set_xlabel(f"x [{unit}]")
            ax.set_ylabel(f"y [{unit}]")
    if title:
        fig.suptitle(title, fontsize=10)
    # fixed margins, legends below the axes: matplotlib's tight layout and its search
    # for the "best" legend place took 0.75 of 1.6 s (profiled), and a legend below
    # never hides a curve
    fig.subplots_adjust(left=0.07, right=0.99, top=0.9, bottom=0.2, wspace=0.2)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _legend_below(ax: Any) -> None:
    """The axes' legend under its x label, in up to three columns."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.11),
                  ncol=min(3, len(handles)), fontsize=8, frameon=False)
