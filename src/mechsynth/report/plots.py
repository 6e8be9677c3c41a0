"""Result pictures drawn from a problem's ``describe()`` report.

The report contract (see :meth:`mechsynth.problems.base.Problem.describe`):
``points`` (targets, generated), ``curves`` (named polylines), ``poses``
(named mechanism positions: joints, links, ternary links).  Plotting is generic
over it, so every problem gets the same two panels: (a) targets vs generated
points over the full-cycle curves (like Figure 6a of seed 000 / Figure 7 of
seed 002), (b) the mechanism drawn at its named positions (Figure 6b / Figure 6).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_report"]

_POSE_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def _xy(pts: Any) -> np.ndarray:
    a = np.array([[np.nan if v is None else v for v in p] for p in pts or []], dtype=float)
    return a.reshape(-1, 2)


def _draw_points(ax: Any, report: Mapping[str, Any]) -> None:
    curves = report.get("curves", {}) or {}
    first = True
    for name, pts in curves.items():
        xy = _xy(pts)
        if xy.size == 0 or name.startswith("flexion"):
            continue
        ax.plot(xy[:, 0], xy[:, 1], ":", color="0.4", lw=1.0, label=name if first else None)
        first = False
    points = report.get("points", {}) or {}
    tg = _xy(points.get("targets"))
    gen = _xy(points.get("generated"))
    if gen.size and tg.size and len(gen) == len(tg):
        for (x1, y1), (x2, y2) in zip(tg, gen, strict=True):
            ax.plot([x1, x2], [y1, y2], "-", color="tab:red", lw=0.8, alpha=0.6)
    if tg.size:
        ax.plot(tg[:, 0], tg[:, 1], "o", ms=7, mfc="none", mec="tab:red", label="targets")
        for i, (x, y) in enumerate(tg, 1):
            ax.annotate(str(i), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    if gen.size:
        ax.plot(gen[:, 0], gen[:, 1], "s", ms=4, color="k", label="generated")


def _draw_pose(ax: Any, pose: Mapping[str, Any], colour: str, label: str) -> None:
    joints = {k: v for k, v in (pose.get("joints") or {}).items() if v is not None}
    for tri in pose.get("ternary", []) or []:
        if all(j in joints and None not in joints[j] for j in tri):
            xy = np.array([joints[j] for j in tri], dtype=float)
            ax.fill(xy[:, 0], xy[:, 1], color=colour, alpha=0.18, lw=0)
    first = True
    for a, b in pose.get("links", []) or []:
        if a in joints and b in joints and None not in joints[a] and None not in joints[b]:
            (x1, y1), (x2, y2) = joints[a], joints[b]
            ax.plot([x1, x2], [y1, y2], "-", color=colour, lw=2, label=label if first else None)
            first = False
    for name, p in joints.items():
        if None in p:
            continue
        ax.plot(p[0], p[1], "o", ms=4, mfc="white", mec=colour)
        ax.annotate(name, (p[0], p[1]), textcoords="offset points", xytext=(3, 3), fontsize=7)


def _focus(ax: Any, report: Mapping[str, Any]) -> None:
    """Frame the precision points (a polode can run off to infinity)."""
    pts = report.get("points", {}) or {}
    xy = np.concatenate([_xy(pts.get("targets")), _xy(pts.get("generated"))])
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy) < 2:
        return
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = max(float((hi - lo).max()), 1e-12)
    c = 0.5 * (lo + hi)
    half = 0.5 * size * 1.6
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)


def plot_report(
    report: Mapping[str, Any],
    path: str | os.PathLike[str],
    title: str = "",
    unit: str = "",
) -> None:
    """Write the two-panel result picture of one design to ``path`` (PNG)."""
    poses = report.get("poses", {}) or {}
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6))
    ax = axes[0]
    _draw_points(ax, report)
    ax.set_title("(a) targets vs generated, full-cycle curve")
    ax.set_aspect("equal", adjustable="datalim")
    _focus(ax, report)
    ax.legend(loc="best", fontsize=8)
    ax = axes[1]
    tg = _xy((report.get("points", {}) or {}).get("targets"))
    if tg.size:
        ax.plot(tg[:, 0], tg[:, 1], "o", ms=5, mfc="none", mec="tab:red", alpha=0.5,
                label="targets")
    for i, (name, pose) in enumerate(poses.items()):
        _draw_pose(ax, pose, _POSE_COLOURS[i % len(_POSE_COLOURS)], name)
    ax.set_title("(b) mechanism")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(True, lw=0.3)
        if unit:
            ax.set_xlabel(f"x [{unit}]")
            ax.set_ylabel(f"y [{unit}]")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
