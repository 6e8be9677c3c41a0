"""Animated GIF (or MP4) of one design moving through its motion cycle.

Draws the frames of a problem's ``cycle()`` (see e.g.
:meth:`mechsynth.problems.knee.KneeProblem.cycle`): ``{"angles": [...],
"frames": [{"joints", "links", "ternary", "point"}, ...], "unit": ...}``.
Every frame shows the links as lines, the ternary links as filled triangles,
the joints, the ground pivots (joints that never move) and the trace of the
tracked point (foot, coupler point, ICR) up to that frame; the precision
points, when given, are drawn as markers.  Joints missing from a frame (the
linkage does not assemble there) are simply not drawn.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon
from PIL import Image

__all__ = ["animate"]

_LINK_COLOUR = "tab:blue"
_TRACE_COLOUR = "tab:orange"
_TARGET_COLOUR = "tab:red"
#: trace points farther than this many times the mechanism's extent from its
#: centre do not widen the view (an ICR can run off to infinity).
_TRACE_REACH = 1.0
#: padding of the view, as a fraction of its size.
_PAD = 0.08
#: consecutive trace points farther apart than this fraction of the view are not
#: joined (an ICR passing through infinity jumps from one side to the other).
_JUMP = 0.5


def _xy(p: Any) -> tuple[float, float] | None:
    """``[x, y]`` as a finite pair, or None."""
    if p is None:
        return None
    try:
        x, y = (float(v) for v in p)
    except (TypeError, ValueError):
        return None
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def _frames(cycle: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    if not isinstance(cycle, Mapping) or not isinstance(cycle.get("frames"), Sequence):
        raise ValueError("animate: cycle must be a mapping with a 'frames' list (see cycle())")
    frames = list(cycle["frames"])
    if not frames:
        raise ValueError("animate: cycle has no frames")
    if not all(isinstance(f, Mapping) for f in frames):
        raise ValueError("animate: every frame must be a mapping (joints, links, ternary, point)")
    return frames


def _trace(
    points: list[tuple[float, float] | None], size: float
) -> tuple[np.ndarray, list[int]]:
    """The tracked point's polyline and, per frame, its number of rows so far.

    A NaN row breaks the line where the point is missing and where it jumps
    farther than :data:`_JUMP` times the view ``size``.
    """
    rows: list[tuple[float, float]] = []
    ends: list[int] = []
    prev: tuple[float, float] | None = None
    for q in points:
        if q is None:
            rows.append((math.nan, math.nan))
        else:
            if prev is not None and math.hypot(q[0] - prev[0], q[1] - prev[1]) > _JUMP * size:
                rows.append((math.nan, math.nan))
            rows.append(q)
        prev = q
        ends.append(len(rows))
    return np.array(rows, dtype=float).reshape(-1, 2), ends


def _limits(
    joints: list[tuple[float, float]],
    targets: list[tuple[float, float]],
    points: list[tuple[float, float]],
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Square view (equal aspect) covering every joint, target and nearby trace point."""
    core = np.array(joints + targets, dtype=float).reshape(-1, 2)
    if core.size == 0:
        core = np.array(points, dtype=float).reshape(-1, 2)
    if core.size == 0:
        return (-1.0, 1.0), (-1.0, 1.0)
    lo, hi = core.min(axis=0), core.max(axis=0)
    if points:  # trace points near the mechanism widen the view, far ones do not
        c = 0.5 * (lo + hi)
        reach = (1.0 + 2.0 * _TRACE_REACH) * 0.5 * max(float((hi - lo).max()), 1e-300)
        pts = np.array(points, dtype=float).reshape(-1, 2)
        near = pts[np.all(np.abs(pts - c) <= reach, axis=1)]
        if near.size:
            lo = np.minimum(lo, near.min(axis=0))
            hi = np.maximum(hi, near.max(axis=0))
    c = 0.5 * (lo + hi)
    size = float((hi - lo).max())
    if not size > 0.0:
        size = max(float(np.abs(c).max()), 1.0)
    half = 0.5 * size * (1.0 + 2.0 * _PAD)
    return (c[0] - half, c[0] + half), (c[1] - half, c[1] + half)


def animate(
    cycle: Mapping[str, Any],
    path: str | os.PathLike[str],
    fps: int = 30,
    title: str | None = None,
    targets: Sequence[Any] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write the animation of one design's motion cycle as a GIF (or an MP4).

    Parameters
    ----------
    cycle : mapping
        The output of a problem's ``cycle(x, n_frames)``: ``frames`` (each with
        ``joints`` ``{name: [x, y]}``, ``links`` ``[[a, b], ...]``, ``ternary``
        ``[[a, b, c], ...]`` and ``point`` ``[x, y]`` or None), optionally
        ``angles`` (crank angles, rad; shown per frame) and ``unit``.
    path : str or path-like
        File to write (its folder must exist): a GIF, or with the suffix
        ``.mp4`` an H.264 video through imageio-ffmpeg (the optional extra
        ``pip install 'mechsynth[video]'``, which brings its own ffmpeg).
    fps : int
        Frames per second of the GIF (it loops forever).
    title : str, optional
        Title drawn above the mechanism.
    targets : sequence of [x, y], optional
        Precision points to mark (e.g. a result's
        ``report["points"]["targets"]``); entries that are None or not finite
        are skipped.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame is drawn.

    Returns
    -------
    pathlib.Path
        ``path``.  The GIF has one image per frame of ``cycle``, on fixed axes
        (equal aspect) that cover every joint of every frame, the targets and
        the tracked point's trace where it stays near the mechanism.

    Raises
    ------
    ValueError
        If ``cycle`` has no frames or ``fps`` is not a positive integer.
    UserError
        For an MP4 without imageio-ffmpeg installed.
    """
    video = str(path).lower().endswith(".mp4")
    if video:
        try:
            import imageio_ffmpeg
        except ImportError:
            from ..errors import UserError

            raise UserError(f"{path}: an MP4 needs the optional extra imageio-ffmpeg (pip "
                            "install 'mechsynth[video]'); a .gif needs nothing more") from None
    frames = _frames(cycle)
    if isinstance(fps, bool) or not isinstance(fps, int | np.integer) or fps < 1:
        raise ValueError(f"animate: fps must be an integer >= 1, got {fps!r}")
    path = Path(path)
    n = len(frames)
    angles = list(cycle.get("angles") or [])
    unit = str(cycle.get("unit") or "")

    joint_xy: list[dict[str, tuple[float, float]]] = []
    for f in frames:
        js = {}
        for name, p in (f.get("joints") or {}).items():
            q = _xy(p)
            if q is not None:
                js[str(name)] = q
        joint_xy.append(js)
    point_xy = [_xy(f.get("point")) for f in frames]
    tg = [q for q in (_xy(p) for p in (targets or [])) if q is not None]
    all_joints = [q for js in joint_xy for q in js.values()]
    all_points = [q for q in point_xy if q is not None]
    xlim, ylim = _limits(all_joints, tg, all_points)
    size = xlim[1] - xlim[0]

    # the union of the links and ternary links over the frames, one artist each
    links: list[tuple[str, str]] = []
    tris: list[tuple[str, ...]] = []
    for f in frames:
        for lk in f.get("links") or []:
            t = tuple(str(j) for j in lk)
            if len(t) == 2 and t not in links:
                links.append(t)
        for tri in f.get("ternary") or []:
            t = tuple(str(j) for j in tri)
            if len(t) >= 3 and t not in tris:
                tris.append(t)
    # ground pivots: joints present in every frame at one place
    names = set().union(*joint_xy)
    ground = []
    for name in sorted(names):
        pos = [js[name] for js in joint_xy if name in js]
        if len(pos) == n and np.ptp(np.array(pos), axis=0).max() <= 1e-9 * size:
            ground.append(pos[0])

    fig, ax = plt.subplots(figsize=(6.0, 6.0), dpi=80)
    try:
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal", adjustable="box")
        ax.set_autoscale_on(False)
        ax.grid(True, lw=0.3)
        if unit:
            ax.set_xlabel(f"x [{unit}]")
            ax.set_ylabel(f"y [{unit}]")
        if title:
            ax.set_title(title, fontsize=9)
        if tg:
            t = np.array(tg)
            ax.plot(t[:, 0], t[:, 1], "o", ms=7, mfc="none", mec=_TARGET_COLOUR,
                    label="targets", zorder=5)
        if ground:
            g = np.array(ground)
            ax.plot(g[:, 0], g[:, 1], "^", ms=8, color="0.3", zorder=1, label="ground pivots")
        tri_art = [
            ax.add_patch(Polygon(np.zeros((len(t), 2)), closed=True, fc=_LINK_COLOUR,
                                 ec=_LINK_COLOUR, alpha=0.25, lw=1.0, visible=False))
            for t in tris
        ]
        link_art = [ax.plot([], [], "-", color=_LINK_COLOUR, lw=2.0, zorder=3)[0]
                    for _ in links]
        (joint_art,) = ax.plot([], [], "o", ms=5, mfc="white", mec=_LINK_COLOUR, zorder=4)
        (trace_art,) = ax.plot([], [], ".-", ms=3, color=_TRACE_COLOUR, lw=1.2, zorder=2,
                               label="tracked point")
        (point_art,) = ax.plot([], [], "o", ms=6, color=_TRACE_COLOUR, zorder=6)
        label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
        if tg or ground or all_points:
            ax.legend(loc="lower right", fontsize=7)
        trace, ends = _trace(point_xy, size)

        def update(i: int) -> list[Any]:
            js = joint_xy[i]
            for art, tri in zip(tri_art, tris, strict=True):
                if all(j in js for j in tri):
                    art.set_xy(np.array([js[j] for j in tri]))
                    art.set_visible(True)
                else:
                    art.set_visible(False)
            for art, (a, b) in zip(link_art, links, strict=True):
                if a in js and b in js:
                    art.set_data([js[a][0], js[b][0]], [js[a][1], js[b][1]])
                else:
                    art.set_data([], [])
            pts = np.array(list(js.values()), dtype=float).reshape(-1, 2)
            joint_art.set_data(pts[:, 0], pts[:, 1])
            trace_art.set_data(trace[: ends[i], 0], trace[: ends[i], 1])
            q = point_xy[i]
            point_art.set_data([q[0]] if q else [], [q[1]] if q else [])
            text = f"frame {i + 1}/{n}"
            if i < len(angles) and angles[i] is not None:
                text += f", θ2 = {math.degrees(float(angles[i])):.1f}°"
            if len(js) < len(names):
                text += " (not assembled)"
            label.set_text(text)
            return [*tri_art, *link_art, joint_art, trace_art, point_art, label]

        # blitting: the static part (axes, grid, ticks, targets, pivots, legend) is
        # rendered once; each frame restores it and draws only the moving artists
        # into the same Agg buffer, which goes straight to Pillow (no re-layout of
        # the axes per frame: ~10x faster than FuncAnimation's full redraws).
        moving = [*tri_art, *link_art, joint_art, trace_art, point_art, label]
        for art in moving:
            art.set_animated(True)
        canvas = fig.canvas
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        images = []
        palette: Image.Image | None = None
        writer = None
        if video:
            h, w = np.asarray(canvas.buffer_rgba()).shape[:2]
            h2, w2 = h - h % 2, w - w % 2  # yuv420p wants even sides
            writer = imageio_ffmpeg.write_frames(str(path), (w2, h2), fps=fps,
                                                 codec="libx264", macro_block_size=1,
                                                 ffmpeg_log_level="error")
            writer.send(None)
        try:
            for i in range(n):
                update(i)
                canvas.restore_region(background)
                for art in moving:
                    ax.draw_artist(art)
                buf = np.asarray(canvas.buffer_rgba())[..., :3]
                if writer is not None:
                    writer.send(np.ascontiguousarray(buf[:h2, :w2]).tobytes())
                else:
                    rgb = Image.fromarray(buf.copy())
                    if palette is None:  # one palette for every frame (same colours)
                        palette = rgb.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
                    images.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
                if progress is not None:
                    progress(i + 1, n)
        finally:
            if writer is not None:
                writer.close()
        if writer is None:
            images[0].save(path, save_all=True, append_images=images[1:], loop=0,
                           duration=max(round(1000.0 / fps), 10), optimize=False)
    finally:
        plt.close(fig)
    return path
