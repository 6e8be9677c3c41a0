"""One self-contained, interactive HTML report of a result: no network, opens from disk.

The page carries its data (the typed design report, the motion over one input
cycle, the convergence history, the provenance) as JSON inside the file and a
small inlined script that draws it as SVG: the linkage at the input chosen with
a slider (play, pause, speed), the ground link hatched, the tracked point's
full-cycle curve, the targets with the error of each drawn as a segment, and
tables of the design, the metrics, the precision points paired with the
targets, every constraint (value, kind, source, met) and the history as a plot.
Hovering a joint or a link names it and gives its length.  A knee result with
the knee suite (``report.knee_suite``) also shows its stability diagram
(:mod:`.knee_stability`: the TKA and load lines, the zone of voluntary control,
the ICR path coloured by its margin to the zone, and the ICR at the slider's
input while the knee flexes within the path's range); other pages have none.

The drawing's SVG coordinates are the model's own (lengths in the result's
unit, y up through one flipping transform), so a test can read each joint's
position at a given input straight from the DOM (``circle[data-joint]``).
``#frame=K`` in the URL opens the page at frame K.
"""

from __future__ import annotations

import html
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..problems.report import DesignReport
from .knee_stability import STABILITY_HTML, STABILITY_JS, stability_data

__all__ = ["CONTROLS_HTML", "ERRORS_JS", "LINKAGE_JS", "linkage_data", "write_html"]

_STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.2em auto;max-width:1200px;color:#222}
h1{font-size:1.3em} h2{font-size:1.1em;margin-top:1.6em}
#stage{border:1px solid #ccc;background:#fff;width:100%;height:560px}
.controls{margin:.5em 0;display:flex;gap:1em;align-items:center;flex-wrap:wrap}
.controls input[type=range]{flex:1;min-width:300px}
table{border-collapse:collapse;margin:.3em 0;font-size:13px}
td,th{border:1px solid #ddd;padding:2px 8px;text-align:right}
th{background:#f4f4f4} td:first-child,th:first-child{text-align:left}
tr.bad td{color:#b00;font-weight:600}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:1em}
.note{color:#555} #errors{color:#b00}
svg.stab{border:1px solid #ccc;background:#fff;width:100%;height:560px}
.legend{font-size:12px;display:flex;flex-wrap:wrap;gap:.2em 1.2em;margin:.4em 0}
.legend .item{display:inline-flex;align-items:center;gap:.3em}
"""

#: the linkage viewer, shared by every page that draws a design (this one, the study
#: and front pages of :mod:`.html_collections`): ``mechsynthLinkage(svg, L, ui)``
#: draws the design ``L`` (:func:`linkage_data`) into ``svg`` and wires the controls
#: ``ui`` (slider, play, speed, angle, missing; optional ``onframe(k)``, called after
#: each frame is drawn); it returns ``{draw(k), n}``.  Called again on the same
#: ``svg`` it starts afresh (the previous timer stopped).
LINKAGE_JS = r"""
function mechsynthLinkage(svg, L, ui){
const NS = 'http://www.w3.org/2000/svg';
if (svg._timer) { clearInterval(svg._timer); svg._timer = null; }
svg.innerHTML = '';
function el(tag, attrs, parent){ const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]); (parent||svg).appendChild(e); return e; }
function tip(e, text){ const t = document.createElementNS(NS, 'title'); t.textContent = text;
  e.appendChild(t); }
const frames = L.cycle.frames, n = frames.length;
const T = L.targets || [], G = L.generated || [];
// the view: every joint of every frame and the targets (a far polode does not set it)
let xs = [], ys = [];
frames.forEach(f => {
  for (const j in f.joints) { xs.push(f.joints[j][0]); ys.push(f.joints[j][1]); } });
T.forEach(p => { if (p) { xs.push(p[0]); ys.push(p[1]); } });
if (!xs.length) { xs = [0]; ys = [0]; }
const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
const size = Math.max(x1 - x0, y1 - y0, 1e-12), pad = 0.08 * size;
const W = (x1 - x0) + 2 * pad, H = (y1 - y0) + 2 * pad;
svg.setAttribute('viewBox', [x0 - pad, -(y1 + pad), W, H].join(' '));
const lw = size / 250, r = size / 120;
const world = el('g', {transform: 'scale(1,-1)', id: 'world'});
// hatched ground
const defs = el('defs', {});
const pat = el('pattern', {id: 'hatch', patternUnits: 'userSpaceOnUse', width: 4*lw, height: 4*lw,
  patternTransform: 'rotate(45)'}, defs);
el('line', {x1: 0, y1: 0, x2: 0, y2: 4*lw, stroke: '#777', 'stroke-width': lw}, pat);
// the full-cycle curve of the tracked point
const curve = frames.map(f => f.point).filter(p => p);
if (curve.length > 1) el('polyline', {points: curve.map(p => p.join(',')).join(' '),
  fill: 'none', stroke: '#999', 'stroke-dasharray': [3*lw, 2*lw].join(','), 'stroke-width': lw,
  id: 'curve'}, world);
// targets and their errors
T.forEach((p, i) => {
  if (!p) return;
  if (G[i]) el('line', {x1: p[0], y1: p[1], x2: G[i][0], y2: G[i][1], stroke: '#d33',
    'stroke-width': lw, class: 'error'}, world);
  const c = el('circle', {cx: p[0], cy: p[1], r: 1.4*r, fill: 'none', stroke: '#d33',
    'stroke-width': lw, 'data-target': i + 1}, world);
  tip(c, 'target ' + (i + 1) + ' (' + p[0].toPrecision(6) + ', ' + p[1].toPrecision(6) + ')' +
      (G[i] ? ', error ' + Math.hypot(G[i][0]-p[0], G[i][1]-p[1]).toPrecision(4) + ' ' +
       L.unit : ''));
});
const ground = new Set(L.ground || []);
const groundLink = L.groundLink || [];
const live = el('g', {id: 'live'}, world);
function len(a, b){ return Math.hypot(a[0]-b[0], a[1]-b[1]); }
let current = 0;
function draw(k){
  const f = frames[k]; live.innerHTML = '';
  if (groundLink.length > 1) {
    const g = groundLink.filter(j => f.joints[j]).map(j => f.joints[j]);
    if (g.length > 1) el('polyline', {points: g.map(p => p.join(',')).join(' '), fill: 'none',
      stroke: '#777', 'stroke-width': 3*lw, 'stroke-dasharray': [lw, lw].join(','),
      class: 'ground'}, live);
  }
  // a compact cycle keeps the links once (L.links) when every frame has them all
  (f.ternary || L.ternary || []).forEach(t => {
    const p = el('polygon', {points: t.map(j => f.joints[j].join(',')).join(' '),
      fill: '#4a7', 'fill-opacity': 0.25, stroke: '#396', 'stroke-width': lw,
      'data-link': t.join('')}, live);
    tip(p, 'plate ' + t.join('-'));
  });
  (f.links || L.links || []).forEach(l => {
    const a = f.joints[l[0]], b = f.joints[l[1]];
    const e = el('line', {x1: a[0], y1: a[1], x2: b[0], y2: b[1], stroke: '#27c',
      'stroke-width': 2*lw, 'stroke-linecap': 'round', 'data-link': l.join('')}, live);
    tip(e, 'link ' + l[0] + '-' + l[1] + ': ' + len(a, b).toPrecision(6) + ' ' + L.unit);
  });
  for (const j in f.joints) {
    const p = f.joints[j];
    if (ground.has(j)) el('rect', {x: p[0] - 1.6*r, y: p[1] - 2.6*r, width: 3.2*r, height: 1.2*r,
      fill: 'url(#hatch)', stroke: '#555', 'stroke-width': lw/2}, live);
    const c = el('circle', {cx: p[0], cy: p[1], r: r, fill: '#fff', stroke: '#135',
      'stroke-width': lw, 'data-joint': j}, live);
    tip(c, j + ' (' + p[0].toPrecision(6) + ', ' + p[1].toPrecision(6) + ') ' + L.unit);
  }
  if (f.point) el('circle', {cx: f.point[0], cy: f.point[1], r: 0.8*r, fill: '#e80',
    'data-point': 'tracked'}, live);
  const a = L.cycle.angles[k];
  ui.angle.textContent = (a * 180 / Math.PI).toFixed(2) + '°';
  ui.missing.textContent = Object.keys(f.joints).length < L.nJoints ? ' (not assembled here)'
    : '';
  ui.slider.value = k; current = k;
  if (ui.onframe) ui.onframe(k);
}
ui.slider.max = n - 1;
ui.slider.oninput = () => draw(+ui.slider.value);
ui.play.onclick = () => {
  if (svg._timer) { clearInterval(svg._timer); svg._timer = null; return; }
  const speed = +ui.speed.value;
  svg._timer = setInterval(() => draw((current + 1) % n), 1000 / (30 * speed));
};
return {draw: draw, n: n};
}
"""

#: the controls :data:`LINKAGE_JS` wires (ids ``play``, ``speed``, ``slider``, ``angle``,
#: ``missing``) as HTML, and the ``ui`` object that finds them.
CONTROLS_HTML = """<div class="controls"><button id="play">play / pause</button>
<label>speed <select id="speed"><option value="0.25">¼×</option><option value="0.5">½×</option>
<option value="1" selected>1×</option><option value="2">2×</option></select></label>
<input id="slider" type="range" min="0" value="0" step="1" aria-label="input angle">
<span>input <span id="angle"></span><span id="missing"></span></span></div>"""
CONTROLS_JS = ("{slider: document.getElementById('slider'), play: document.getElementById("
               "'play'), speed: document.getElementById('speed'), angle: "
               "document.getElementById('angle'), missing: document.getElementById('missing')}")

#: the first script of every page: a script error or a console error shows in
#: ``#errors`` (class ``js-error``), where a reader and a test see it.
ERRORS_JS = """<script>(function(){ function show(m){ const d = document.getElementById('errors');
  d.textContent += m + ' '; d.className = 'js-error'; }
  window.addEventListener('error', e => show('script error: ' + e.message));
  const ce = console.error; console.error = function(){ show('console error: ' +
    Array.from(arguments).join(' ')); ce.apply(console, arguments); }; })();</script>"""

_SCRIPT = r"""
(function(){
const D = JSON.parse(document.getElementById('data').textContent);
const NS = 'http://www.w3.org/2000/svg';
const ui = """ + CONTROLS_JS + r""";
if (D.stability) mechsynthStabilityPanel(D.stability, ui);
const V = mechsynthLinkage(document.getElementById('stage'), {cycle: D.cycle,
  targets: D.report.points.targets, generated: D.report.points.generated, unit: D.unit,
  ground: D.ground, groundLink: D.groundLink, nJoints: D.nJoints}, ui);
const m = /frame=(\d+)/.exec(location.hash);
V.draw(m ? Math.min(+m[1], V.n - 1) : 0);
// the convergence history
const h = D.history.filter(r => r.best_f > 0);
const hs = document.getElementById('history');
if (h.length > 1) {
  const fx = h.map(r => r.nfev), fy = h.map(r => Math.log10(r.best_f));
  const ax = Math.min(...fx), bx = Math.max(...fx), ay = Math.min(...fy), by = Math.max(...fy);
  const sx = v => 40 + 520 * (v - ax) / Math.max(bx - ax, 1e-300);
  const sy = v => 190 - 170 * (v - ay) / Math.max(by - ay, 1e-12);
  const pl = document.createElementNS(NS, 'polyline');
  pl.setAttribute('points', h.map((r, i) => sx(fx[i]) + ',' + sy(fy[i])).join(' '));
  pl.setAttribute('fill', 'none'); pl.setAttribute('stroke', '#27c'); hs.appendChild(pl);
  [[ay, 190], [by, 20]].forEach(([v, y]) => { const t = document.createElementNS(NS, 'text');
    t.setAttribute('x', 2); t.setAttribute('y', y); t.setAttribute('font-size', 10);
    t.textContent = Math.pow(10, v).toPrecision(3); hs.appendChild(t); });
}
})();
"""


def _table(head: list[str], rows: list[list[Any]], bad: list[bool] | None = None) -> str:
    def cell(v: Any) -> str:
        if v is None:
            return "—"
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, float):
            return f"{v:.6g}"
        return html.escape(str(v))

    out = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    for i, r in enumerate(rows):
        cls = ' class="bad"' if bad and bad[i] else ""
        out.append(f"<tr{cls}>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>")
    return "".join(out) + "</table>"


def _round_to(v: float, digits: int) -> float:
    r = round(v, digits)
    return r if r != 0 else 0.0


def linkage_data(result: Mapping[str, Any], cycle: Mapping[str, Any],
                 compact: bool = False) -> dict[str, Any]:
    """What :data:`LINKAGE_JS` draws of one design: its cycle, targets, ground, unit.

    Parameters
    ----------
    result : mapping
        A ``result.json``-layout object (its ``report`` and ``length_unit``).
    cycle : mapping
        The problem's ``cycle(x, n_frames)`` of the design.
    compact : bool
        Smaller, for pages that carry many designs: coordinates rounded to
        1e-9 of the drawing's size (far below the 1e-6 a reader or a test can
        see), angles to 1e-12 rad, and the links and plates kept once (``links``,
        ``ternary``) when every frame has all of them.

    Returns
    -------
    dict
        ``cycle`` (``angles``, ``frames``), ``targets``, ``generated``, ``unit``,
        ``ground`` (the ground pivots), ``groundLink`` (the ground's joints in
        order) and ``nJoints`` (the joints of the design, to mark frames where
        some do not assemble).
    """
    rep = DesignReport.from_dict(result["report"])
    unit = str(result.get("length_unit") or cycle.get("unit") or "")
    ground_link: list[str] = []
    ground: list[str] = []
    for pose in rep.poses.values():
        ground_link = list(pose.links.get("ground", ground_link))
        ground = sorted(set(ground) | set(pose.ground))
    frames = list(cycle["frames"])
    angles = [float(a) for a in cycle["angles"]]
    joints = set().union(*(f["joints"] for f in frames)) if frames else set()
    targets = [None if p is None else list(p) for p in rep.targets]
    generated = [None if p is None else list(p) for p in rep.generated]
    out: dict[str, Any] = {"cycle": {"angles": angles, "frames": frames}, "targets": targets,
                           "generated": generated, "unit": unit, "ground": ground,
                           "groundLink": ground_link, "nJoints": len(joints)}
    if not compact or not frames:
        return out
    xy = [v for f in frames for v in f["joints"].values()]
    xy += [p for p in targets if p is not None]
    finite = [c for p in xy for c in p if isinstance(c, int | float) and math.isfinite(c)]
    size = max(max(finite) - min(finite), 1e-300) if finite else 1.0
    digits = 9 - math.floor(math.log10(size))

    def pt(p: Any) -> Any:
        return None if p is None else [_round_to(float(c), digits) for c in p]

    links = [list(lk) for lk in frames[0].get("links") or []]
    plates = [list(t) for t in frames[0].get("ternary") or []]
    same = all([list(lk) for lk in f.get("links") or []] == links
               and [list(t) for t in f.get("ternary") or []] == plates for f in frames)
    small = []
    for f in frames:
        g: dict[str, Any] = {"joints": {j: pt(p) for j, p in f["joints"].items()},
                             "point": pt(f.get("point"))}
        if not same:
            g["links"], g["ternary"] = f.get("links") or [], f.get("ternary") or []
        small.append(g)
    out["cycle"] = {"angles": [_round_to(a, 12) for a in angles], "frames": small}
    if same:
        out["links"], out["ternary"] = links, plates
    out["targets"] = [pt(p) for p in targets]
    out["generated"] = [pt(p) for p in generated]
    return out


def write_html(result: Mapping[str, Any], cycle: Mapping[str, Any],
               path: str | os.PathLike[str]) -> Path:
    """Write the interactive report of ``result`` (a ``result.json`` dict) to ``path``.

    Parameters
    ----------
    result : mapping
        A ``result.json`` (or ``evaluate --json``) object.
    cycle : mapping
        The problem's ``cycle(x, n_frames)`` of the result's design.
    path : path-like
        The ``.html`` file to write.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    rep = DesignReport.from_dict(result["report"])
    drawing = linkage_data(result, cycle)
    unit = drawing["unit"]
    data = {
        "report": rep.to_dict(),
        "cycle": drawing["cycle"],
        "history": [{"nfev": r.get("nfev"), "best_f": r.get("best_f")}
                    for r in result.get("history") or [] if r.get("best_f") is not None],
        "unit": unit,
        "ground": drawing["ground"],
        "groundLink": drawing["groundLink"],
        "nJoints": drawing["nJoints"],
    }
    stability = stability_data(result, cycle)
    if stability is not None:
        data["stability"] = stability
    blob = json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    title = f"{result.get('problem')} / {result.get('algorithm', 'evaluate')}"
    choices = rep.details.get("choices") or {}
    design = [[k, v, choices.get(k, "")] for k, v in (result.get("design") or {}).items()]
    metrics = [[k, v, rep.metric_units.get(k, "")] for k, v in rep.metrics.items()]
    points = [[p.index, p.target[0], p.target[1],
               None if p.generated is None else p.generated[0],
               None if p.generated is None else p.generated[1], p.distance] for p in rep.points]
    cons = [[c.name, c.kind, c.source, c.unit, c.value, "met" if c.met else "VIOLATED"]
            for c in rep.constraints]
    prov = [["problem", result.get("problem")], ["algorithm", result.get("algorithm")],
            ["seed", result.get("seed")], ["mechsynth", result.get("version")],
            ["problem settings", json.dumps(result.get("problem_settings"))[:400]],
            ["algorithm settings", json.dumps(result.get("algorithm_settings"))[:400]],
            ["evaluations", result.get("evaluations")], ["wall time [s]",
                                                         result.get("wall_time")],
            ["stopped", result.get("message")]]
    headline = rep.headline_value
    summary = (f"{rep.headline} = {'—' if headline is None else f'{headline:.6g}'} "
               f"{rep.headline_unit}; {'feasible' if result.get('feasible') else 'NOT feasible'}")
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>{html.escape(title)}</title><style>{_STYLE}</style></head>
<body>
<div id="errors"></div>
{ERRORS_JS}
<h1>{html.escape(title)}</h1>
<p>{html.escape(summary)}</p>
<svg id="stage" xmlns="http://www.w3.org/2000/svg"></svg>
{CONTROLS_HTML}
<p class="note">Dashed: the tracked point over a full cycle; red: the targets and each error;
hatched: the ground. Hover a joint or a link for its name and size (lengths in
{html.escape(unit)}).</p>
{STABILITY_HTML if stability is not None else ""}
<div class="grid"><div><h2>Design</h2>{_table(["variable", "value", "meaning"], design)}</div>
<div><h2>Metrics</h2>{_table(["metric", "value", "unit"], metrics)}
<h2>Convergence (best feasible objective, log10, against evaluations)</h2>
<svg id="history" width="570" height="200" style="border:1px solid #ddd"></svg></div></div>
<h2>Precision points</h2>
{_table(["#", f"x target [{unit}]", f"y target [{unit}]", f"x gen [{unit}]",
         f"y gen [{unit}]", f"distance [{unit}]"], points)}
<h2>Constraints (g ≤ 0 met)</h2>
{_table(["constraint", "kind", "source", "unit", "g", "status"], cons,
        [not c.met for c in rep.constraints])}
<h2>Provenance</h2>{_table(["", "value"], prov)}
<script type="application/json" id="data">{blob}</script>
<script>{LINKAGE_JS}{STABILITY_JS if stability is not None else ""}{_SCRIPT}</script>
</body></html>
"""
    out = Path(path)
    out.write_text(page, encoding="utf-8")
    return out
