"""Link bodies a workshop can cut: outlines, pivot holes, dimensions, collision-free layers.

A binary link is a slot-shaped bar (two half-circles joined by straight
sides), a link with three or more joints a rounded plate (the convex hull of
its joints offset by half the link width).  Each body is described in the
link's own frame (first joint at the origin, second on +x) as primitives —
``("line", p, q)`` and ``("arc", centre, radius, start°, end°)``
counter-clockwise — that the DXF and SVG writers draw alike.

Layering: links that share a pin overlap there, so they must lie on different
layers (z-levels); two links that do not share a pin must too if their bodies
overlap at any input over the cycle.  :func:`assign_layers` builds that
conflict graph from the motion and colours it greedily (largest degree first).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Part", "assign_layers", "bodies_overlap", "link_part"]

XY = tuple[float, float]
Prim = tuple[Any, ...]


def _hull(points: Sequence[XY]) -> list[XY]:
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return list(pts)

    def cross(o: XY, a: XY, b: XY) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[XY] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[XY] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _outline(hull: list[XY], r: float) -> list[Prim]:
    """The hull offset outwards by ``r``: edge lines and corner arcs (CCW)."""
    n = len(hull)
    if n == 1:
        return [("arc", hull[0], r, 0.0, 360.0)]
    prims: list[Prim] = []
    normals = []
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        L = math.hypot(dx, dy)
        normals.append((dy / L, -dx / L))  # outward for a CCW hull
    if n == 2:  # a bar: the two sides and the two end caps
        a, b = hull
        nx, ny = normals[0]
        ang = math.degrees(math.atan2(ny, nx))
        prims.append(("line", (a[0] + r * nx, a[1] + r * ny), (b[0] + r * nx, b[1] + r * ny)))
        prims.append(("arc", b, r, ang, ang + 180.0))
        prims.append(("line", (b[0] - r * nx, b[1] - r * ny), (a[0] - r * nx, a[1] - r * ny)))
        prims.append(("arc", a, r, ang + 180.0, ang + 360.0))
        return prims
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        nx, ny = normals[i]
        prims.append(("line", (a[0] + r * nx, a[1] + r * ny), (b[0] + r * nx, b[1] + r * ny)))
        px, py = normals[(i + 1) % n]
        start = math.degrees(math.atan2(ny, nx))
        end = math.degrees(math.atan2(py, px))
        while end < start:
            end += 360.0
        prims.append(("arc", b, r, start, end))
    return prims


@dataclass(frozen=True)
class Part:
    """One link as a part: pivots and outline in its own frame, with its dimensions.

    Attributes
    ----------
    name : str
    joints : dict of str to (x, y)
        Pivot centres in the part's frame (first joint at the origin, second on +x).
    outline : list of primitives
        ``("line", p, q)`` / ``("arc", centre, radius, start°, end°)``.
    width, hole : float
        Link width and pivot hole diameter.
    dimensions : list of (str, str, float)
        Centre distances between its pivots (joint, joint, length).
    """

    name: str
    joints: dict[str, XY]
    outline: list[Prim]
    width: float
    hole: float
    dimensions: list[tuple[str, str, float]]

    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the outline."""
        xs = [p[0] for p in self.joints.values()]
        ys = [p[1] for p in self.joints.values()]
        r = 0.5 * self.width
        return min(xs) - r, min(ys) - r, max(xs) + r, max(ys) + r


def link_part(name: str, joints: Mapping[str, XY], members: Sequence[str], width: float,
              hole: float) -> Part | None:
    """The part of link ``name`` from its joints' positions at one pose (None if unplaced)."""
    placed = [j for j in members if j in joints]
    if len(placed) < 2:
        return None
    o, e = joints[placed[0]], joints[placed[1]]
    ang = math.atan2(e[1] - o[1], e[0] - o[0])
    c, s = math.cos(-ang), math.sin(-ang)
    local = {j: ((joints[j][0] - o[0]) * c - (joints[j][1] - o[1]) * s,
                 (joints[j][0] - o[0]) * s + (joints[j][1] - o[1]) * c) for j in placed}
    hull = _hull(list(local.values()))
    dims = [(a, b, math.dist(local[a], local[b])) for a, b in itertools.combinations(placed, 2)]
    return Part(name, local, _outline(hull, 0.5 * width), width, hole, dims)


# -------------------------------------------------------------- collisions
def _seg_dist(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance between segments p–q and a–b, vectorised over a leading axis (k, 2)."""

    def pt_seg(x: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        d = v - u
        dd = np.einsum("ij,ij->i", d, d)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.clip(np.einsum("ij,ij->i", x - u, d) / dd, 0.0, 1.0)
        t = np.where(dd > 0, t, 0.0)
        return np.hypot(*(x - (u + t[:, None] * d)).T)

    def crosses(u: np.ndarray, v: np.ndarray, w: np.ndarray, z: np.ndarray) -> np.ndarray:
        def orient(a_: np.ndarray, b_: np.ndarray, c_: np.ndarray) -> np.ndarray:
            return np.sign((b_[:, 0] - a_[:, 0]) * (c_[:, 1] - a_[:, 1])
                           - (b_[:, 1] - a_[:, 1]) * (c_[:, 0] - a_[:, 0]))
        return (orient(u, v, w) * orient(u, v, z) < 0) & (orient(w, z, u) * orient(w, z, v) < 0)

    d = np.minimum(np.minimum(pt_seg(p, a, b), pt_seg(q, a, b)),
                   np.minimum(pt_seg(a, p, q), pt_seg(b, p, q)))
    return np.where(crosses(p, q, a, b), 0.0, d)


def bodies_overlap(frames: Sequence[Mapping[str, Any]], a: Sequence[str], b: Sequence[str],
                   width: float) -> bool:
    """Whether links ``a`` and ``b`` (joint lists) overlap at any frame.

    Each body is its joints' convex hull grown by ``width/2``; two bodies overlap
    where the hulls come closer than ``width`` (edges within, or one inside the
    other).  Frames where a joint is missing are skipped.
    """
    ea = list(itertools.combinations(a, 2)) if len(a) > 2 else [tuple(a)]
    eb = list(itertools.combinations(b, 2)) if len(b) > 2 else [tuple(b)]
    rows = [f["joints"] for f in frames if all(j in f["joints"] for j in (*a, *b))]
    if not rows:
        return False
    for (p1, p2), (q1, q2) in itertools.product(ea, eb):
        P = np.array([r[p1] for r in rows], dtype=float)
        Q = np.array([r[p2] for r in rows], dtype=float)
        A = np.array([r[q1] for r in rows], dtype=float)
        B = np.array([r[q2] for r in rows], dtype=float)
        if np.any(_seg_dist(P, Q, A, B) < width):
            return True
    return False


def assign_layers(frames: Sequence[Mapping[str, Any]], links: Mapping[str, Sequence[str]],
                  width: float, max_layers: int = 8) -> tuple[dict[str, int] | None,
                                                               list[tuple[str, str, str]]]:
    """Layers (z-levels, 0 = nearest the ground) so that no two links on one layer collide.

    Parameters
    ----------
    frames : sequence of mapping
        The motion over the cycle (each with ``joints``), e.g. a problem's ``cycle()``.
    links : mapping
        Link name -> its joints; the ``ground`` link (the frame) is left out.
    width : float
        Link width.
    max_layers : int
        The most layers allowed.

    Returns
    -------
    layers : dict or None
        Link -> layer, or None if ``max_layers`` do not suffice.
    conflicts : list of (str, str, str)
        Every pair that may not share a layer and why (``"pin"`` or ``"collision"``).
    """
    names = [n for n in links if n != "ground"]
    conflicts: list[tuple[str, str, str]] = []
    adj: dict[str, set[str]] = {n: set() for n in names}
    for u, v in itertools.combinations(names, 2):
        why = None
        if set(links[u]) & set(links[v]):
            why = "pin"
        elif bodies_overlap(frames, links[u], links[v], width):
            why = "collision"
        if why:
            conflicts.append((u, v, why))
            adj[u].add(v)
            adj[v].add(u)
    layers: dict[str, int] = {}
    for n in sorted(names, key=lambda k: (-len(adj[k]), names.index(k))):
        used = {layers[m] for m in adj[n] if m in layers}
        k = next(i for i in itertools.count() if i not in used)
        if k >= max_layers:
            return None, conflicts
        layers[n] = k
    return layers, conflicts
