"""Targets from a drawing: one SVG path sampled by arc length.

``--targets drawing.svg`` (or ``[targets] svg = "drawing.svg"``) takes the
first ``<path>`` of the drawing, or the element named by its ``id`` (any shape
an SVG can draw: a path, polyline, polygon, circle, ellipse or rect), with
every transform of the document applied by `svgelements
<https://pypi.org/project/svgelements/>`_.  Its length unit is the drawing's
own: a document whose ``width``/``height`` carry a unit (``mm``, ``cm``,
``in``, ``pt``) and a ``viewBox`` maps user units onto it; without one, a user
unit is a CSS pixel (1/96 in).  SVG's y axis points down; the targets' points
up, so the drawing keeps its look.  The path is sampled densely, then at
``n`` points evenly spaced along its length (closed when the path ends with a
``Z`` or where it began).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .errors import UserError

__all__ = ["MM_PER_PX", "read_svg_targets"]

#: millimetres per pixel as svgelements converts a drawing's physical units (96 px per
#: inch, 0.0393701 inch per mm): a 200 mm wide drawing reads back as 200 mm to round-off
#: (with 25.4/96 it would read 200.0001; a CSS pixel is 25.4/96 mm, 5e-7 apart).
MM_PER_PX = 1.0 / (96.0 * 0.0393701)
#: most points a drawing is sampled at.
MAX_SVG_POINTS = 1000


def read_svg_targets(path: str | Path, *, n: int, unit: str = "mm",
                     element_id: str | None = None) -> tuple[NDArray[np.float64], bool]:
    """``n`` points ``(n, 2)`` along one path of an SVG file, in ``unit``, and closedness.

    Raises
    ------
    UserError
        When the file cannot be read or parsed, has no path (or none with
        ``element_id``), the path has no length, or ``n`` is out of range.
    """
    from svgelements import SVG, Close, Move, Shape
    from svgelements import Path as SvgPath

    from .problemfile import LENGTH_UNITS, MAX_FILE_BYTES, _read_text
    from .problems.curve import resample_curve

    p = Path(path)
    if unit not in LENGTH_UNITS:
        raise UserError(f"{p}: unknown length unit {unit!r}; allowed: mm, m")
    if isinstance(n, bool) or not isinstance(n, int) or not 3 <= n <= MAX_SVG_POINTS:
        raise UserError(f"{p}: the number of points sampled from the drawing must be an "
                        f"integer in [3, {MAX_SVG_POINTS}], got {n!r}")
    text = _read_text(p, "SVG drawing", MAX_FILE_BYTES)
    try:
        doc = SVG.parse(io.StringIO(text), reify=True)
    except Exception as e:  # a malformed drawing: one message, not a traceback
        raise UserError(f"{p}: not a readable SVG drawing ({type(e).__name__}: "
                        f"{str(e)[:80]})") from None
    shapes = [e for e in doc.elements() if isinstance(e, Shape)]
    if element_id is not None:
        chosen = [e for e in shapes if getattr(e, "id", None) == element_id]
        if not chosen:
            ids = [str(e.id) for e in shapes if getattr(e, "id", None)]
            raise UserError(f"{p}: no shape with id {element_id!r}; allowed: "
                            f"{', '.join(ids[:12]) or 'none has an id'}")
        shape = chosen[0]
    else:
        paths = [e for e in shapes if isinstance(e, SvgPath)]
        if not paths:
            raise UserError(f"{p}: the drawing has no <path>; allowed: an SVG with a <path> "
                            "(or name another shape with its id)")
        shape = paths[0]
    sp = SvgPath(shape) if not isinstance(shape, SvgPath) else shape
    segs = [s for s in sp if not isinstance(s, Move)]
    if not segs:
        raise UserError(f"{p}: the path {getattr(shape, 'id', None) or ''} draws nothing")
    moves = sum(isinstance(s, Move) for s in sp)
    if moves > 1:
        raise UserError(f"{p}: the path has {moves} separate pieces (moveto commands); "
                        "allowed: one connected path")
    closed = isinstance(segs[-1], Close)
    t = np.linspace(0.0, 1.0, max(2000, 50 * len(segs)))
    xy = np.asarray(sp.npoint(t), dtype=float)
    if not np.all(np.isfinite(xy)):
        raise UserError(f"{p}: the path has points that are not finite")
    k = MM_PER_PX / (LENGTH_UNITS[unit] / 1e-3)
    z = (xy[:, 0] - 1j * xy[:, 1]) * k  # y up
    size = float(np.ptp(z.real) + np.ptp(z.imag))
    if not size > 0.0:
        raise UserError(f"{p}: the path has no length")
    closed = closed or bool(abs(z[-1] - z[0]) <= 1e-9 * size)
    if closed and abs(z[-1] - z[0]) <= 1e-9 * size:
        z = z[:-1]
    try:
        pts = resample_curve(z, n, closed)
    except ValueError as e:
        raise UserError(f"{p}: {e}") from None
    return np.c_[pts.real, pts.imag], closed
