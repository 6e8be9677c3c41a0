"""The knee's stability diagram for the HTML report: the data (Python) and its drawing (JS).

The same construction as panels (a) and (b) of :mod:`.knee_plots`
(``knee.png``), drawn from the ``knee_suite`` details of a knee report, every
length in mm in the anatomical frame (x anterior, y proximal, about the knee
reference point K): the leg in full extension and (illustrative) at heel
strike, the TKA line, the heel-contact and push-off load lines (thin: through
the hip; thick: moved by the hip moment), Radcliffe's zone of voluntary control
between the moved lines, and the ICR path over 0 to ``icr_path_deg`` of flexion
coloured by its margin to the zone.  Two views: the whole leg, and framed on
the mechanism in full extension (a far ICR is clipped, it does not set a view).

Every coordinate is computed here, once, and embedded in the page
(:func:`stability_data`); the page's script (:data:`STABILITY_JS`) only draws
them.  The frame and load-line construction lives here, free of matplotlib
(importing it costs about 0.6 s, more than ``mechsynth report`` of a knee result
takes in all, 0.2 s), and :mod:`.knee_plots` imports it, so the page and
``knee.png`` draw the same lines.

The slider of the page steps over the crank's cycle (``problem.cycle``), not
over flexion: a frame gets the ICR marker when the crank, turned from full
extension in the direction in which the knee flexes (the suite's
``stroke.flexion_input_direction``), reaches it with the flexion rising all the
way (as the suite traces it) and at most ``icr_path_deg`` (and the maximum
flexion).  The flexion of a frame is the thigh link's rotation relative to the
shank link since full extension (the suite's definition, read off the frame's
joints); the marker is the ICR path interpolated linearly at that flexion
between its grid points (``flexion_step_deg`` apart), so it lies on the drawn
path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["STABILITY_HTML", "STABILITY_JS", "stability_data"]

_TWO_PI = 2.0 * math.pi


def _arr(v: Any) -> np.ndarray:
    return np.array([np.nan if e is None else e for e in (v or [])], dtype=float)


def _pts(v: Any) -> np.ndarray:
    out = np.array([[np.nan, np.nan] if p is None else p for p in (v or [])], dtype=float)
    return out.reshape(-1, 2)


class _Frame:
    """Shank-frame points to the anatomical frame (anterior, proximal) about K
    (``knee.png`` draws with the same: :mod:`.knee_plots` imports these helpers)."""

    def __init__(self, ks: Mapping[str, Any]) -> None:
        self.k = np.array(ks["leg"]["knee_reference"], dtype=float)
        self.a = np.array(ks["anterior"], dtype=float)
        self.u = np.array(ks["proximal"], dtype=float)

    def __call__(self, p: Any) -> np.ndarray:
        q = np.asarray(p, dtype=float).reshape(-1, 2) - self.k
        return np.stack([q @ self.a, q @ self.u], axis=1)


def _shifted(foot: np.ndarray, hip: np.ndarray, d: float, side: float) -> np.ndarray:
    """A point of the load line through ``foot`` passing ``d`` anterior (side +1) or
    posterior (-1) of ``hip`` (anatomical frame: anterior is +x)."""
    r = hip - foot
    L = float(np.hypot(*r))
    b = math.asin(min(d / L, 1.0)) if L > 0 else 0.0
    c, s = math.cos(-side * b), math.sin(-side * b)
    e = np.array([r[0] * c - r[1] * s, r[0] * s + r[1] * c]) / L
    return foot + e * L


def _intersect(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    d1, d2 = p1 - p0, q1 - q0
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-12:
        return np.array([np.nan, np.nan])
    t = ((q0[0] - p0[0]) * d2[1] - (q0[1] - p0[1]) * d2[0]) / den
    return p0 + t * d1


def _at_height(p0: np.ndarray, p1: np.ndarray, y: float) -> np.ndarray:
    d = p1 - p0
    t = (y - p0[1]) / d[1] if abs(d[1]) > 1e-12 else np.nan
    return p0 + t * d


def _segment(p0: np.ndarray, p1: np.ndarray, lo: float, hi: float) -> list[list[float]] | None:
    """The line through p0, p1 between heights lo and hi (as :func:`.knee_plots._line`)."""
    d = p1 - p0
    if not (abs(d[1]) >= 1e-12 and np.isfinite(p0).all() and math.isfinite(lo + hi)):
        return None
    t = (np.array([lo, hi]) - p0[1]) / d[1]
    return [[float(p0[0] + t[i] * d[0]), float(p0[1] + t[i] * d[1])] for i in range(2)]


def _xy(p: np.ndarray) -> list[float] | None:
    return [float(p[0]), float(p[1])] if np.isfinite(p).all() else None


def _square(xy: np.ndarray, pad: float, min_size: float) -> list[float]:
    """A square box about the points (as :func:`.knee_plots._view`): [x0, y0, x1, y1]."""
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy) == 0:
        return [-0.5 * min_size, -0.5 * min_size, 0.5 * min_size, 0.5 * min_size]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = max(float((hi - lo).max()), min_size)
    c = 0.5 * (lo + hi)
    half = 0.5 * size * (1 + 2 * pad)
    return [float(c[0] - half), float(c[1] - half), float(c[0] + half), float(c[1] + half)]


def _inside(p: Sequence[float], box: Sequence[float]) -> bool:
    return box[0] <= p[0] <= box[2] and box[1] <= p[1] <= box[3]


def _wrap(t: float) -> float:
    return (t + math.pi) % _TWO_PI - math.pi


def _link_angle(joints: Mapping[str, Any], members: Sequence[str]) -> float | None:
    if len(members) < 2 or any(joints.get(j) is None for j in members[:2]):
        return None
    (x1, y1), (x2, y2) = joints[members[0]], joints[members[1]]
    return math.atan2(y2 - y1, x2 - x1)


def _cycle_marks(report: Mapping[str, Any], ks: Mapping[str, Any], cycle: Mapping[str, Any],
                 fl: np.ndarray, icr: np.ndarray, zone: np.ndarray, sel: np.ndarray,
                 upto: float) -> dict[str, Any] | None:
    """Per cycle frame: the flexion, and the ICR (and its zone margin) where the frame
    lies on the suite's trace from full extension within the ICR path; None when the
    report lacks what the mapping needs."""
    st = ks["settings"]
    ext = (report.get("poses") or {}).get("full extension") or {}
    links = ext.get("links") or {}
    thigh, shank = links.get(st.get("thigh_link")), links.get(st.get("shank_link"))
    q_ext = ext.get("input")
    direction = (ks.get("stroke") or {}).get("flexion_input_direction")
    frames, angles = cycle.get("frames") or [], cycle.get("angles") or []
    if not (thigh and shank and isinstance(q_ext, int | float) and direction in (1, -1)
            and frames and len(angles) == len(frames)):
        return None
    sg = float(st.get("flexion_sign", 1))

    def rel(joints: Mapping[str, Any]) -> float | None:
        a, b = _link_angle(joints, thigh), _link_angle(joints, shank)
        return None if a is None or b is None else a - b

    rel0 = rel(ext.get("joints") or {})
    if rel0 is None:
        return None
    n_joints = len(set().union(*(f["joints"] for f in frames)))
    n = len(frames)
    flexion: list[float | None] = []
    for f in frames:
        r = rel(f["joints"])
        # shown to 0.01° off the path (on it, the walk below writes the full value)
        flexion.append(None if r is None else round(sg * _wrap(r - rel0) * 180.0 / math.pi, 4))
    # the frames in the order the suite meets them: from full extension, flexing
    s = [((direction * (float(a) - q_ext)) % _TWO_PI) for a in angles]
    s = [0.0 if v > _TWO_PI - 1e-9 else v for v in s]
    order = sorted(range(n), key=lambda k: s[k])
    icr_at: list[list[float] | None] = [None] * n
    margin_at: list[float | None] = [None] * n
    idx = np.flatnonzero(sel)
    phi, rel_prev, prev = 0.0, rel0, None
    for k in order:
        f = frames[k]
        r = rel(f["joints"])
        if r is None or len(f["joints"]) < n_joints:
            break
        phi += sg * _wrap(r - rel_prev) * 180.0 / math.pi
        rel_prev = r
        if (prev is not None and phi <= prev) or phi > upto + 1e-9 or phi < -1e-9:
            break
        prev = phi
        flexion[k] = phi
        # the grid interval [fl[i], fl[i + 1]] holding phi, both ends on the path
        at = max(phi, 0.0)
        j = int(np.searchsorted(fl[idx], at, side="right")) - 1
        if j < 0:
            continue
        i = int(idx[j])
        if abs(fl[i] - at) <= 1e-9:
            w, i1 = 0.0, i
        elif j + 1 < len(idx) and idx[j + 1] == i + 1:
            i1 = i + 1
            w = (at - fl[i]) / (fl[i1] - fl[i])
        else:
            continue
        p = (1.0 - w) * icr[i] + w * icr[i1]
        icr_at[k] = [float(p[0]), float(p[1])]
        margin_at[k] = float((1.0 - w) * zone[i] + w * zone[i1])
    return {"flexion_deg": flexion, "icr": icr_at, "zone_margin_mm": margin_at}


def stability_data(result: Mapping[str, Any],
                   cycle: Mapping[str, Any] | None = None) -> dict[str, Any] | None:
    """What :data:`STABILITY_JS` draws of a knee result; None without ``report.knee_suite``.

    Parameters
    ----------
    result : mapping
        A ``result.json``-layout object.
    cycle : mapping, optional
        The problem's ``cycle(x, n_frames)`` the page's slider steps through: with
        it, ``cycle`` holds per frame its flexion and, within the ICR path, the
        ICR (the marker).

    Returns
    -------
    dict or None
        ``unit`` (mm), ``leg`` (hip, knee = K = [0, 0], ankle, heel, toe, tka: the
        anatomical frame's points), ``moment_arm_mm``, ``chain`` (the leg in full
        extension as a polyline) and ``heel_strike`` (the same leg turned 20° about
        its heel and set aside: illustrative, as in ``knee.png``), ``zone`` (the
        zone of voluntary control: apex and the moved lines at the hip's height;
        None when the moved lines do not meet below the hip), ``lines`` (the TKA
        line and the four load lines, each with the two points defining it),
        ``icr`` (the path: ``flexion_deg``, ``points``, ``zone_margin_mm``,
        ``alpha_mm``, the grid ``index`` of each point and ``segments`` between
        neighbours on the grid), ``vmax`` (the colour scale's half range, mm: the largest
        margin of the ICR points within the leg's view; a margin beyond takes the end
        colour), ``margin_range_mm`` (the path's least and largest margin),
        ``views`` (``leg`` and ``knee``: the ``box`` [x0, y0, x1, y1], each line's
        drawn ``segments`` and the ICR points ``outside`` the box) and ``cycle``
        (see ``cycle`` above; None when the report lacks what the mapping needs).
    """
    report = result.get("report") or {}
    ks = report.get("knee_suite") if isinstance(report, Mapping) else None
    if not isinstance(ks, Mapping):
        return None
    fr = _Frame(ks)
    leg = {k: fr(v)[0] if v is not None else np.array([np.nan, np.nan])
           for k, v in ks["leg"].items() if k != "moment_arm_mm"}
    d = float(ks["leg"]["moment_arm_mm"])
    st = ks["settings"]
    fl = _arr(ks["flexion_deg"])
    icr = fr(_pts(ks["icr"]))
    zone = _arr(ks["zone_margin_mm"])
    alpha = _arr(ks["alpha_mm"])
    path_deg = float(st.get("icr_path_deg", 20.0))
    sel = (fl <= path_deg + 1e-9) & np.isfinite(icr).all(axis=1) & np.isfinite(zone)
    hip, knee, ankle = leg["hip"], np.array([0.0, 0.0]), leg["ankle"]
    heel, toe, tka = leg["heel"], leg["toe"], leg["tka"]
    hx_heel = _shifted(heel, hip, d, +1.0)
    hx_toe = _shifted(toe, hip, d, -1.0)
    apex = _intersect(heel, hx_heel, toe, hx_toe)
    top = hip[1]
    zone_poly = None
    if np.isfinite(apex).all() and apex[1] < top:
        zone_poly = [apex, _at_height(heel, hx_heel, top), _at_height(toe, hx_toe, top)]

    chain = np.array([hip, knee, ankle, heel, toe, ankle])
    inc = math.radians(20.0)
    rot = np.array([[math.cos(inc), -math.sin(inc)], [math.sin(inc), math.cos(inc)]])
    off = np.array([-(heel[0]) + 2.2 * abs(toe[0] - heel[0]) + 250.0, 0.0])
    hs = (chain - heel) @ rot.T + heel + off
    floor = float(min(heel[1], toe[1], hs[:, 1].min()))

    lines = [
        {"id": "tka", "name": "TKA line (trochanter–knee–ankle, full extension)",
         "through": [tka, hip]},
        {"id": "heel", "name": "heel contact load line: heel → hip", "through": [heel, hip]},
        {"id": "heel-moved", "name": f"heel contact line moved by M/W = {d:.1f} mm "
         "(anterior of the hip)", "through": [heel, hx_heel]},
        {"id": "toe", "name": "push-off load line: toe → hip", "through": [toe, hip]},
        {"id": "toe-moved", "name": f"push-off line moved by M/W = {d:.1f} mm "
         "(posterior of the hip)", "through": [toe, hx_toe]},
    ]

    # the views: the whole leg (panel a) and framed on the mechanism (panel b)
    env = ks.get("envelope") or {}
    poses = env.get("poses") or []
    ext_joints = {k: v for k, v in (poses[0]["joints"] if poses else {}).items()
                  if v is not None}
    mech = np.array(list(ext_joints.values()), dtype=float).reshape(-1, 2)
    leg_pts = [chain, hs, np.array([[float(chain[:, 0].min()), floor],
                                    [float(chain[:, 0].max()), top + 60.0]])]
    if zone_poly is not None:
        leg_pts.append(np.array(zone_poly, dtype=float))
    if len(mech):
        leg_pts.append(mech)
    allp = np.vstack(leg_pts)
    allp = allp[np.isfinite(allp).all(axis=1)]
    leg_box = [float(allp[:, 0].min()) - 80.0, floor - 40.0,
               float(allp[:, 0].max()) + 80.0, float(allp[:, 1].max()) + 20.0]
    size = float(np.ptp(mech, axis=0).max()) if len(mech) else 50.0
    near = sel & (np.hypot(icr[:, 0], icr[:, 1]) <= 4.0 * max(size, 20.0))
    view = np.vstack([mech, icr[near], [[0.0, 0.0]]]) if len(mech) else np.vstack(
        [icr[near], [[0.0, 0.0]]])
    knee_box = _square(view, pad=0.25, min_size=40.0)
    views: dict[str, Any] = {}
    for name, box, lo, hi in (("leg", leg_box, heel[1], hip[1] + 40.0),
                              ("knee", knee_box, knee_box[1], knee_box[3])):
        views[name] = {
            "box": box,
            "segments": {ln["id"]: _segment(ln["through"][0], ln["through"][1], lo, hi)
                         for ln in lines},
            "outside": int(sum(1 for i in np.flatnonzero(sel)
                               if not _inside(icr[i], box))),
        }
    views["leg"]["floor"] = [[leg_box[0], floor], [leg_box[2], floor]]

    # the colour scale: the margins of the ICR points in the leg's view (a far ICR, and
    # its margin of metres, does not wash the others out; it takes the end colour)
    mf = ks.get("max_flexion_deg")
    mf = float(mf) if isinstance(mf, int | float) and math.isfinite(mf) else None
    idx = np.flatnonzero(sel)
    shown = [i for i in idx if _inside(icr[i], leg_box)] or list(idx)
    vmax = max(float(np.max(np.abs(zone[shown]))), 1e-6) if shown else 1.0
    segments = [[j, j + 1] for j in range(len(idx) - 1) if idx[j + 1] == idx[j] + 1]
    out: dict[str, Any] = {
        "unit": "mm",
        "leg": {k: _xy(v) for k, v in leg.items()},
        "moment_arm_mm": d,
        "chain": [_xy(p) for p in chain],
        "heel_strike": [_xy(p) for p in hs],
        "zone": None if zone_poly is None else [_xy(p) for p in zone_poly],
        "lines": [{"id": ln["id"], "name": ln["name"],
                   "through": [_xy(p) for p in ln["through"]]} for ln in lines],
        "mechanism": {"joints": ext_joints, "links": env.get("links") or {}},
        "icr": {"flexion_deg": [float(fl[i]) for i in idx],
                "points": [_xy(icr[i]) for i in idx],
                "zone_margin_mm": [float(zone[i]) for i in idx],
                "alpha_mm": [None if not math.isfinite(alpha[i]) else float(alpha[i])
                             for i in idx],
                "index": [int(i) for i in idx],
                "segments": segments},
        "icr_path_deg": path_deg,
        "max_flexion_deg": mf,
        "vmax": vmax,
        "margin_range_mm": [float(zone[idx].min()), float(zone[idx].max())] if len(idx)
        else None,
        "views": views,
        "cycle": None,
    }
    if cycle is not None:
        upto = min(path_deg, mf) if mf is not None else path_deg
        out["cycle"] = _cycle_marks(report, ks, cycle, fl, icr, zone, sel, upto)
    return out


#: the stability section of the page (filled by :data:`STABILITY_JS`).
STABILITY_HTML = """<h2 id="stability">Stability diagram (anatomical frame: anterior, proximal
about the knee reference point K; mm)</h2>
<div class="grid"><svg id="stab-leg" class="stab" xmlns="http://www.w3.org/2000/svg"></svg>
<svg id="stab-knee" class="stab" xmlns="http://www.w3.org/2000/svg"></svg></div>
<div id="stab-legend" class="legend"></div>
<p class="note" id="stab-status"></p>
<p class="note">As panels (a) and (b) of knee.png: left the whole leg in full extension
(and, illustrative, at heel strike), right framed on the mechanism in full extension.
The zone of voluntary control lies between the heel-contact and push-off load lines moved
by the hip moment over the body weight; the ICR path over flexion is coloured by its margin
to the zone (&gt; 0 inside).  A far ICR is clipped at the frame.  The ring marks the ICR
at the slider's input while the knee is flexed from full extension within the path's range
(interpolated between the path's points).  Hover an element for its name and values.</p>"""

#: the stability diagram's drawing: ``mechsynthStability(svg, S, view)`` draws the
#: view ``view`` (``'leg'`` or ``'knee'``) of ``S`` (:func:`stability_data`) into
#: ``svg`` and returns ``{mark(k)}``, which draws the ICR marker of cycle frame ``k``;
#: ``mechsynthStabilityLegend(div, S)`` writes the legend.
STABILITY_JS = r"""
const RDYLGN = ['#a50026','#d73027','#f46d43','#fdae61','#fee08b','#ffffbf','#d9ef8b',
  '#a6d96a','#66bd63','#1a9850','#006837'];
function mechsynthMarginColour(v, vmax){
  let t = (v / vmax + 1) / 2; t = Math.min(Math.max(t, 0), 1) * (RDYLGN.length - 1);
  const i = Math.min(Math.floor(t), RDYLGN.length - 2), w = t - i;
  const a = RDYLGN[i], b = RDYLGN[i + 1], c = [1, 3, 5].map(k =>
    Math.round((1 - w) * parseInt(a.substr(k, 2), 16) + w * parseInt(b.substr(k, 2), 16)));
  return 'rgb(' + c.join(',') + ')';
}
const STAB_STYLE = {
  tka: {stroke: '#000', dash: [6, 3, 1, 3], w: 1.2},
  heel: {stroke: '#d62728', dash: [5, 3], w: 0.9},
  'heel-moved': {stroke: '#d62728', dash: null, w: 2.2},
  toe: {stroke: '#1f77b4', dash: [5, 3], w: 0.9},
  'toe-moved': {stroke: '#1f77b4', dash: null, w: 2.2}};
function mechsynthStability(svg, S, name){
const NS = 'http://www.w3.org/2000/svg', V = S.views[name];
svg.innerHTML = '';
function el(tag, attrs, parent){ const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]); (parent||svg).appendChild(e); return e; }
function tip(e, text){ const t = document.createElementNS(NS, 'title'); t.textContent = text;
  e.appendChild(t); }
function fmt(p){ return '(' + p[0].toFixed(1) + ', ' + p[1].toFixed(1) + ') mm'; }
const [x0, y0, x1, y1] = V.box, w = x1 - x0, h = y1 - y0, size = Math.max(w, h);
const ml = 0.13 * size, mb = 0.1 * size, mt = 0.02 * size, mr = 0.02 * size;
svg.setAttribute('viewBox', [x0 - ml, -(y1 + mt), w + ml + mr, h + mb + mt].join(' '));
svg.setAttribute('data-size', size);
const lw = size / 400, r = size / 110, fs = size / 32;
const defs = el('defs', {});
const cw = el('clipPath', {id: 'clip-w-' + name}, defs);
el('rect', {x: x0, y: y0, width: w, height: h}, cw);
const cs = el('clipPath', {id: 'clip-s-' + name}, defs);
el('rect', {x: x0, y: -y1, width: w, height: h}, cs);
// axes: grid, ticks, labels (unflipped: screen y = -proximal)
const axes = el('g', {class: 'axes'});
function step(span){ const s = Math.pow(10, Math.floor(Math.log10(span / 5)));
  const m = span / s; return s * (m >= 25 ? 5 : m >= 10 ? 2 : 1); }
const st = step(size);
for (let v = Math.ceil(x0 / st) * st; v <= x1 + 1e-9 * size; v += st) {
  el('line', {x1: v, x2: v, y1: -y1, y2: -y0, stroke: '#eee', 'stroke-width': lw}, axes);
  const t = el('text', {x: v, y: -y0 + 1.3 * fs, 'font-size': fs, 'text-anchor': 'middle'},
    axes); t.textContent = +v.toFixed(6); }
for (let v = Math.ceil(y0 / st) * st; v <= y1 + 1e-9 * size; v += st) {
  el('line', {x1: x0, x2: x1, y1: -v, y2: -v, stroke: '#eee', 'stroke-width': lw}, axes);
  const t = el('text', {x: x0 - 0.3 * fs, y: -v + 0.35 * fs, 'font-size': fs,
    'text-anchor': 'end'}, axes); t.textContent = +v.toFixed(6); }
el('rect', {x: x0, y: -y1, width: w, height: h, fill: 'none', stroke: '#999',
  'stroke-width': lw}, axes);
const xl = el('text', {x: x0 + w / 2, y: -y0 + 2.7 * fs, 'font-size': fs,
  'text-anchor': 'middle'}, axes);
xl.textContent = 'anterior [mm]';
const yl = el('text', {x: 0, y: 0, 'font-size': fs, 'text-anchor': 'middle',
  transform: 'translate(' + (x0 - ml + 1.1 * fs) + ',' + (-(y0 + h / 2)) + ') rotate(-90)'},
  axes);
yl.textContent = 'proximal [mm]';
const world = el('g', {transform: 'scale(1,-1)'});
const plot = el('g', {'clip-path': 'url(#clip-w-' + name + ')', class: 'plot'}, world);
const labels = el('g', {'clip-path': 'url(#clip-s-' + name + ')'});
function label(p, text, dx, dy){ const t = el('text', {x: p[0] + dx * fs, y: -p[1] + dy * fs,
  'font-size': 0.85 * fs, fill: '#333'}, labels); t.textContent = text; return t; }
function poly(pts){ return pts.map(p => p.join(',')).join(' '); }
// the zone, the floor, the leg
if (S.zone) tip(el('polygon', {points: poly(S.zone), fill: '#2ca02c', 'fill-opacity': 0.18,
  stroke: 'none', 'data-zone': 'voluntary control'}, plot),
  'zone of voluntary control (Radcliffe): between the moved load lines; apex ' +
  fmt(S.zone[0]));
if (V.floor) el('line', {x1: V.floor[0][0], y1: V.floor[0][1], x2: V.floor[1][0],
  y2: V.floor[1][1], stroke: '#999', 'stroke-width': lw, 'data-floor': 1}, plot);
if (name === 'leg') {
  tip(el('polyline', {points: poly(S.chain), fill: 'none', stroke: '#595959',
    'stroke-opacity': 0.55, 'stroke-width': 6 * lw, 'stroke-linecap': 'round',
    'stroke-linejoin': 'round', 'data-leg': 'full extension'}, plot),
    'the leg in full extension: hip ' + fmt(S.leg.hip) + ', K (0, 0), ankle ' +
    fmt(S.leg.ankle) + ', heel ' + fmt(S.leg.heel) + ', toe ' + fmt(S.leg.toe));
  const hs = S.heel_strike;
  tip(el('polyline', {points: poly(hs), fill: 'none', stroke: '#595959',
    'stroke-opacity': 0.35, 'stroke-width': 5 * lw, 'stroke-linecap': 'round',
    'stroke-linejoin': 'round', 'data-leg': 'heel strike'}, plot),
    'the leg at heel strike (20° from vertical; illustrative, set aside)');
  el('line', {x1: hs[3][0], y1: hs[3][1], x2: hs[0][0], y2: hs[0][1], stroke: '#d62728',
    'stroke-width': lw, 'stroke-dasharray': [5 * lw, 3 * lw].join(',')}, plot);
}
// the mechanism in full extension
const MJ = S.mechanism.joints, ML = S.mechanism.links;
for (const ln in ML) {
  const js = ML[ln].filter(j => MJ[j]);
  if (js.length < 2) continue;
  const pts = js.map(j => MJ[j]);
  let e;
  if (js.length > 2) e = el('polygon', {points: poly(pts), fill: '#9467bd', 'fill-opacity': 0.12,
    stroke: '#9467bd', 'stroke-width': 1.5 * lw, 'data-mech': ln}, plot);
  else e = el('line', {x1: pts[0][0], y1: pts[0][1], x2: pts[1][0], y2: pts[1][1],
    stroke: '#9467bd', 'stroke-width': 1.5 * lw, 'stroke-linecap': 'round', 'data-mech': ln,
    'stroke-dasharray': ln === 'ground' ? [lw, lw].join(',') : 'none'}, plot);
  tip(e, 'mechanism in full extension, link ' + ln + ' (' + js.join('-') + ')' +
    (js.length === 2 ? ': ' + Math.hypot(pts[1][0] - pts[0][0], pts[1][1] - pts[0][1])
      .toFixed(2) + ' mm' : ''));
}
if (name === 'knee') for (const j in MJ) tip(el('circle', {cx: MJ[j][0], cy: MJ[j][1],
  r: 0.45 * r, fill: '#fff', stroke: '#9467bd', 'stroke-width': lw, 'data-mech-joint': j},
  plot), 'joint ' + j + ' ' + fmt(MJ[j]));
// the lines
S.lines.forEach(L => {
  const sg = V.segments[L.id]; if (!sg) return;
  const s = STAB_STYLE[L.id];
  tip(el('line', {x1: sg[0][0], y1: sg[0][1], x2: sg[1][0], y2: sg[1][1], stroke: s.stroke,
    'stroke-width': s.w * lw, 'stroke-dasharray': s.dash ? s.dash.map(v => v * lw).join(',')
    : 'none', 'data-line': L.id}, plot), L.name + ': through ' + fmt(L.through[0]) +
    ' and ' + fmt(L.through[1]));
});
// the ICR path
const I = S.icr, P = I.points;
I.segments.forEach(([a, b]) => { const m = 0.5 * (I.zone_margin_mm[a] + I.zone_margin_mm[b]);
  tip(el('line', {x1: P[a][0], y1: P[a][1], x2: P[b][0], y2: P[b][1],
    stroke: mechsynthMarginColour(m, S.vmax), 'stroke-width': 2 * lw, 'data-icr-segment': a},
    plot), 'ICR path ' + I.flexion_deg[a].toFixed(1) + '°–' + I.flexion_deg[b].toFixed(1) +
    '° flexion'); });
P.forEach((p, i) => tip(el('circle', {cx: p[0], cy: p[1], r: 0.6 * r,
  fill: mechsynthMarginColour(I.zone_margin_mm[i], S.vmax), stroke: '#000',
  'stroke-width': 0.4 * lw, 'data-icr': i, 'data-flexion': I.flexion_deg[i]}, plot),
  'ICR at ' + I.flexion_deg[i].toFixed(1) + '° flexion: ' + fmt(p) + '; margin to the zone ' +
  I.zone_margin_mm[i].toFixed(2) + ' mm (> 0 inside)' + (I.alpha_mm[i] === null ? '' :
  '; α = ' + I.alpha_mm[i].toFixed(2) + ' mm (> 0 posterior of the TKA line)')));
if (P.length) label(P[0], '0°', 0.4, -0.4);
// hip, K, ankle
[['hip', S.leg.hip], ['K', [0, 0]], ['ankle', S.leg.ankle]].forEach(([n, p]) => {
  if (name === 'knee' && n !== 'K') return;
  if (n === 'K') tip(el('path', {d: 'M' + (p[0] - 1.5 * r) + ',' + p[1] + 'h' + 3 * r + 'M' +
    p[0] + ',' + (p[1] - 1.5 * r) + 'v' + 3 * r, stroke: '#000', 'stroke-width': 1.5 * lw,
    'data-point': 'K'}, plot), 'K: the knee reference point (0, 0) mm');
  else tip(el('circle', {cx: p[0], cy: p[1], r: 0.6 * r, fill: '#000', 'data-point': n}, plot),
    n + ' ' + fmt(p));
  label(p, n, 0.5, -0.3);
});
if (V.outside) { const t = el('text', {x: x1 - 0.3 * fs, y: -y1 + 1.2 * fs, 'font-size': 0.85 *
  fs, 'text-anchor': 'end', fill: '#b00', 'data-clipped': V.outside});
  t.textContent = V.outside + ' ICR point' + (V.outside > 1 ? 's' : '') + ' outside (clipped)'; }
const mark = el('g', {class: 'marker'}, plot);
return {mark: function(k){
  mark.innerHTML = '';
  const C = S.cycle, p = C && C.icr[k];
  if (!p) return;
  const e = el('circle', {cx: p[0], cy: p[1], r: 1.4 * r, fill: 'none', stroke: '#000',
    'stroke-width': 2 * lw, 'data-marker': 'icr'}, mark);
  tip(e, 'ICR at the slider\'s input: ' + C.flexion_deg[k].toFixed(2) + '° flexion, ' + fmt(p) +
    '; margin to the zone ' + C.zone_margin_mm[k].toFixed(2) + ' mm');
}};
}
function mechsynthStabilityLegend(div, S){
  const NS = 'http://www.w3.org/2000/svg';
  div.innerHTML = '';
  function item(draw, text){ const s = document.createElement('span'); s.className = 'item';
    const g = document.createElementNS(NS, 'svg'); g.setAttribute('width', 34);
    g.setAttribute('height', 12); draw(g); s.appendChild(g);
    s.appendChild(document.createTextNode(' ' + text)); div.appendChild(s); }
  function ln(g, a){ const e = document.createElementNS(NS, 'line');
    const b = {x1: 2, y1: 6, x2: 32, y2: 6}; for (const k in b) e.setAttribute(k, b[k]);
    for (const k in a) e.setAttribute(k, a[k]); g.appendChild(e); }
  function box(g, a){ const e = document.createElementNS(NS, 'rect');
    const b = {x: 2, y: 1, width: 30, height: 10}; for (const k in b) e.setAttribute(k, b[k]);
    for (const k in a) e.setAttribute(k, a[k]); g.appendChild(e); }
  S.lines.forEach(L => { const s = STAB_STYLE[L.id]; item(g => ln(g, {stroke: s.stroke,
    'stroke-width': s.w * 1.3, 'stroke-dasharray': s.dash ? s.dash.join(',') : 'none'}),
    L.name); });
  if (S.zone) item(g => box(g, {fill: '#2ca02c', 'fill-opacity': 0.25}),
    'zone of voluntary control');
  item(g => ln(g, {stroke: '#595959', 'stroke-opacity': 0.55, 'stroke-width': 5}),
    'leg in full extension (grey, lighter: at heel strike)');
  item(g => ln(g, {stroke: '#9467bd', 'stroke-width': 2}), 'mechanism in full extension');
  item(g => { const c = document.createElementNS(NS, 'circle'); c.setAttribute('cx', 17);
    c.setAttribute('cy', 6); c.setAttribute('r', 5); c.setAttribute('fill', 'none');
    c.setAttribute('stroke', '#000'); c.setAttribute('stroke-width', 2); g.appendChild(c); },
    'ICR at the slider\'s input');
  // the colour scale
  const s = document.createElement('span'); s.className = 'item'; div.appendChild(s);
  const g = document.createElementNS(NS, 'svg'); g.setAttribute('width', 300);
  g.setAttribute('height', 34); g.setAttribute('id', 'stab-colourbar'); s.appendChild(g);
  const defs = document.createElementNS(NS, 'defs'); g.appendChild(defs);
  const lg = document.createElementNS(NS, 'linearGradient'); lg.setAttribute('id', 'stab-grad');
  defs.appendChild(lg);
  RDYLGN.forEach((c, i) => { const st = document.createElementNS(NS, 'stop');
    st.setAttribute('offset', i / (RDYLGN.length - 1)); st.setAttribute('stop-color', c);
    lg.appendChild(st); });
  const r = document.createElementNS(NS, 'rect'); const ra = {x: 10, y: 2, width: 280,
    height: 12, fill: 'url(#stab-grad)', stroke: '#999'};
  for (const k in ra) r.setAttribute(k, ra[k]); g.appendChild(r);
  const R = S.margin_range_mm || [0, 0];
  [[-S.vmax, 10, 'start', R[0] < -S.vmax ? '≤ ' : ''], [0, 150, 'middle', ''],
   [S.vmax, 290, 'end', R[1] > S.vmax ? '≥ ' : '']].forEach(([v, x, a, pre]) => {
    const t = document.createElementNS(NS, 'text'); t.setAttribute('x', x);
    t.setAttribute('y', 28); t.setAttribute('font-size', 11); t.setAttribute('text-anchor', a);
    t.textContent = pre + (+v.toPrecision(3)) + ' mm'; g.appendChild(t); });
  s.appendChild(document.createTextNode(' ICR path (0–' + S.icr_path_deg + '° flexion) ' +
    'coloured by its margin to the zone [mm] (> 0 inside)'));
}
function mechsynthStabilityPanel(S, ui){
  const views = ['leg', 'knee'].map(v => [v, mechsynthStability(document.getElementById(
    'stab-' + v), S, v)]);
  mechsynthStabilityLegend(document.getElementById('stab-legend'), S);
  const status = document.getElementById('stab-status'), C = S.cycle;
  const range = 'the ICR path runs over 0–' + S.icr_path_deg + '° of flexion from full ' +
    'extension' + (S.max_flexion_deg === null ? '' : ' (maximum flexion ' +
    S.max_flexion_deg.toFixed(1) + '°)');
  ui.onframe = function(k){
    views.forEach(([n, v]) => v.mark(k));
    if (!C) { status.textContent = 'No ICR marker: this result\'s cycle carries no mapping ' +
      'to flexion.'; return; }
    const f = C.flexion_deg[k], p = C.icr[k];
    if (p) {
      const out = views.filter(([n]) => { const b = S.views[n].box;
        return p[0] < b[0] || p[0] > b[2] || p[1] < b[1] || p[1] > b[3]; }).map(([n]) => n);
      status.textContent = 'At the slider\'s input: ' + f.toFixed(2) + '° flexion; ICR (' +
        p[0].toFixed(1) + ', ' + p[1].toFixed(1) + ') mm, margin to the zone ' +
        C.zone_margin_mm[k].toFixed(2) + ' mm' + (out.length ? ' (outside the ' +
        out.join(' and ') + ' view)' : '') + '.';
    } else if (f === null) status.textContent = 'At the slider\'s input the knee does not ' +
      'assemble; ' + range + '.';
    else status.textContent = 'At the slider\'s input the thigh is turned ' + f.toFixed(2) +
      '° from full extension, outside the ICR path: ' + range + ', the crank turned the way ' +
      'the knee flexes.';
    status.setAttribute('data-frame', k);
  };
}
"""
