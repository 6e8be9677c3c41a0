"""Self-contained interactive HTML reports of a study and of a front: no network, opens from disk.

Three pages beside the single result's (:mod:`.html`), each one file with its
data as JSON inside it and a small inlined script that draws it as SVG:

* a **study** (its store, ``runs.sqlite``): the final objective of every run per
  grid cell as box plots (the axis in the objective's unit, logarithmic when the
  values span more than two decades, as ``boxplot.png``), the per-cell
  statistics of :mod:`mechsynth.study.stats` (best, median, mean, worst final
  objective, the feasible share and the time; the final population's figures
  in the layout of seed 002's Tables 4 and 5; the published comparison when the
  study has one), and every run, each clickable to its best design;
* a **size front** (``mechsynth front knee``, a folder with ``front.json``): the
  best RMS against the link length bound ``L``, each point clickable;
* a **Pareto set** (``front knee --objectives``, a folder with ``pareto.json``):
  two objective terms as a scatter (two selects pick the axes when there are
  three or more; the axis limits and the colour of a third term those of
  ``pareto.png``, a design beyond them drawn hollow at the edge, one whose term
  is not finite listed but not drawn), each point clickable, the anchors marked.

A selected design is drawn by the single-result page's own viewer
(:data:`.html.LINKAGE_JS`: the linkage at an input chosen with a slider, play,
pause, speed, the tracked point's curve, the targets and their errors) from its
stored result (``L80.json``, ``P001.json``, a run's ``result``) through the
problem's ``cycle(x, n_frames)``, with its design and metrics tables; a design
whose problem draws no linkage shows its tables only.  To keep the page small
each design carries ``n_frames`` inputs (default :data:`DEFAULT_FRAMES`, against
180 on the single-result page) in a compact form (:func:`.html.linkage_data`).

``#point=K`` (a front's K-th point, a Pareto set's point K) or ``#run=ID`` (a
study run's store id) in the URL, with ``&frame=F``, opens the page on that
design at that frame; the drawing's coordinates are the model's own, so a test
reads each joint from the DOM (``circle[data-joint]``).
"""

from __future__ import annotations

import html
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from contextlib import closing
from pathlib import Path
from typing import Any

from ..errors import UserError
from .html import CONTROLS_HTML, CONTROLS_JS, ERRORS_JS, LINKAGE_JS, linkage_data

__all__ = [
    "DEFAULT_FRAMES",
    "folder_kind",
    "front_page_data",
    "pareto_page_data",
    "study_page_data",
    "write_collection_html",
]

#: inputs per cycle of every design a study or front page carries.
DEFAULT_FRAMES = 60

_STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.2em auto;max-width:1280px;color:#222;
  padding:0 1em}
h1{font-size:1.3em} h2{font-size:1.1em;margin-top:1.4em} h3{font-size:1em;margin:.6em 0 .2em}
.top{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:1.2em}
svg.plot{border:1px solid #ccc;background:#fff;width:100%}
#stage{border:1px solid #ccc;background:#fff;width:100%;height:430px}
.controls{margin:.5em 0;display:flex;gap:1em;align-items:center;flex-wrap:wrap}
.controls input[type=range]{flex:1;min-width:200px}
table{border-collapse:collapse;margin:.3em 0;font-size:13px}
td,th{border:1px solid #ddd;padding:2px 8px;text-align:right}
th{background:#f4f4f4} td:first-child,th:first-child{text-align:left}
tr.pick{cursor:pointer} tr.pick:hover td{background:#f0f6ff} tr.sel td{background:#fff3c4}
tr.bad td{color:#b00}
.pt{cursor:pointer} .pt.sel{stroke:#e80;stroke-width:3}
.grid{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:1em}
.note{color:#555} #errors{color:#b00} .wide{overflow-x:auto}
"""

_SCRIPT = r"""
(function(){
const D = JSON.parse(document.getElementById('data').textContent);
const NS = 'http://www.w3.org/2000/svg';
function el(tag, attrs, parent){ const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]); if (parent) parent.appendChild(e);
  return e; }
function tip(e, text){ const t = document.createElementNS(NS, 'title'); t.textContent = text;
  e.appendChild(t); }
function num(v){ if (v === null || v === undefined) return '—';
  if (typeof v === 'boolean') return v ? 'yes' : 'no';
  if (typeof v !== 'number') return String(v);
  return Number.isInteger(v) ? String(v) : String(+v.toPrecision(6)); }
// ---------------------------------------------------------------- axes
function span(vals, log){
  let lo = Math.min(...vals), hi = Math.max(...vals);
  if (log) { let a = Math.log10(lo), b = Math.log10(hi); const p = 0.06 * Math.max(b - a, 0.5);
    return [Math.pow(10, a - p), Math.pow(10, b + p)]; }
  if (hi === lo) { const d = Math.abs(hi) * 0.1 || 1; lo -= d; hi += d; }
  const p = 0.06 * (hi - lo); return [lo - p, hi + p];
}
function ticks(lo, hi, log){
  if (log) { const out = [];
    for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++)
      for (const m of [1, 2, 5]) { const v = m * Math.pow(10, e);
        if (v >= lo && v <= hi) out.push({v: v, major: m === 1}); }
    const major = out.filter(t => t.major);
    return major.length >= 2 ? major : out; }
  const step0 = (hi - lo) / 5, mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map(m => m * mag).find(s => (hi - lo) / s <= 6);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    out.push({v: +v.toPrecision(12), major: true});
  return out;
}
function scale(lo, hi, a, b, log){
  if (log) { const l0 = Math.log10(lo), l1 = Math.log10(hi);
    return v => a + (b - a) * (Math.log10(v) - l0) / (l1 - l0); }
  return v => a + (b - a) * (v - lo) / (hi - lo);
}
// an SVG plot area: x from L to R, y from B (bottom) to T
function frame(svg, W, H, xl, yl){
  svg.innerHTML = ''; svg.setAttribute('viewBox', [0, 0, W, H].join(' '));
  const P = {L: 78, R: W - 14, T: 14, B: H - 52};
  el('rect', {x: P.L, y: P.T, width: P.R - P.L, height: P.B - P.T, fill: 'none',
    stroke: '#888'}, svg);
  if (xl) { const t = el('text', {x: (P.L + P.R) / 2, y: H - 8, 'text-anchor': 'middle',
    'font-size': 12, class: 'xlabel'}, svg); t.textContent = xl; }
  const t = el('text', {x: 14, y: (P.T + P.B) / 2, 'text-anchor': 'middle', 'font-size': 12,
    transform: 'rotate(-90 14 ' + (P.T + P.B) / 2 + ')', class: 'ylabel'}, svg);
  t.textContent = yl; return P;
}
function yaxis(svg, P, lo, hi, log){
  const sy = scale(lo, hi, P.B, P.T, log);
  ticks(lo, hi, log).forEach(t => { const y = sy(t.v);
    el('line', {x1: P.L, x2: P.R, y1: y, y2: y, stroke: '#eee'}, svg);
    const e = el('text', {x: P.L - 4, y: y + 4, 'text-anchor': 'end', 'font-size': 10}, svg);
    e.textContent = log ? t.v.toExponential(0) : num(t.v); });
  return sy;
}
function xaxis(svg, P, lo, hi, log){
  const sx = scale(lo, hi, P.L, P.R, log);
  ticks(lo, hi, log).forEach(t => { const x = sx(t.v);
    el('line', {x1: x, x2: x, y1: P.T, y2: P.B, stroke: '#eee'}, svg);
    const e = el('text', {x: x, y: P.B + 14, 'text-anchor': 'middle', 'font-size': 10}, svg);
    e.textContent = log ? t.v.toExponential(0) : num(t.v); });
  return sx;
}
// ---------------------------------------------------------------- selection
const stage = document.getElementById('stage');
const ui = """ + CONTROLS_JS + r""";
function fill(id, head, rows){
  const t = document.getElementById(id); t.innerHTML = '';
  const tr = document.createElement('tr'); t.appendChild(tr);
  head.forEach(h => { const th = document.createElement('th'); th.textContent = h;
    tr.appendChild(th); });
  rows.forEach(r => { const row = document.createElement('tr'); t.appendChild(row);
    r.forEach(v => { const td = document.createElement('td'); td.textContent = num(v);
      row.appendChild(td); }); });
}
const KEY = D.kind === 'study' ? 'run' : 'point';
function select(key, f){
  const d = D.designs[key]; if (!d) return false;
  document.getElementById('sel-title').textContent = d.title;
  document.getElementById('sel-note').textContent = d.note || '';
  fill('sel-design', ['variable', 'value', 'meaning'], d.design);
  fill('sel-metrics', ['metric', 'value', 'unit'], d.metrics);
  const show = d.drawing ? '' : 'none';
  stage.style.display = show; document.getElementById('sel-controls').style.display = show;
  if (d.drawing) { const V = mechsynthLinkage(stage, d.drawing, ui);
    V.draw(Math.min(f || 0, V.n - 1)); }
  else if (stage._timer) { clearInterval(stage._timer); stage._timer = null; }
  document.querySelectorAll('[data-key]').forEach(e =>
    e.classList.toggle('sel', e.getAttribute('data-key') === String(key)));
  document.getElementById('selected').setAttribute('data-selected', key);
  return true;
}
function pick(e, key){ e.addEventListener('click', () => { location.hash = KEY + '=' + key; }); }
document.querySelectorAll('tr[data-key]').forEach(tr => pick(tr, tr.getAttribute('data-key')));
function fromHash(){
  const k = new RegExp('(?:^|[#&])' + KEY + '=(\\d+)').exec(location.hash);
  const f = /(?:^|[#&])frame=(\d+)/.exec(location.hash);
  if (!(k && select(k[1], f ? +f[1] : 0)) && D.first !== null) select(String(D.first), 0);
}
// ---------------------------------------------------------------- study
function boxes(){
  const svg = document.getElementById('plot'), S = D.summary, n = S.length;
  const W = Math.max(640, 70 + 64 * n), H = 400;
  const P = frame(svg, W, H, D.xlabel, D.ylabel);
  const vals = [].concat(...S.map(c => c.values));
  if (!vals.length) { const t = el('text', {x: W / 2, y: H / 2, 'text-anchor': 'middle'}, svg);
    t.textContent = 'no run ended feasible'; return; }
  const [lo, hi] = span(vals, D.log), sy = yaxis(svg, P, lo, hi, D.log);
  const cw = (P.R - P.L) / n, bw = Math.min(40, 0.6 * cw);
  S.forEach((c, i) => {
    const cx = P.L + (i + 0.5) * cw;
    D.cellHeads[i].forEach((line, k) => { const t = el('text', {x: cx, y: P.B + 14 + 12 * k,
      'text-anchor': 'middle', 'font-size': 10}, svg); t.textContent = line; });
    if (!c.box) return;
    const b = c.box, g = el('g', {class: 'box', 'data-cell': c.cell}, svg);
    tip(g, D.cellHeads[i].join(' ') + ': median ' + num(b.median) + ' ' + D.unit);
    el('line', {x1: cx, x2: cx, y1: sy(b.whislo), y2: sy(b.q1), stroke: '#333'}, g);
    el('line', {x1: cx, x2: cx, y1: sy(b.q3), y2: sy(b.whishi), stroke: '#333'}, g);
    [b.whislo, b.whishi].forEach(v => el('line', {x1: cx - bw / 4, x2: cx + bw / 4, y1: sy(v),
      y2: sy(v), stroke: '#333'}, g));
    el('rect', {x: cx - bw / 2, y: sy(b.q3), width: bw, height: Math.max(sy(b.q1) - sy(b.q3), 0.5),
      fill: '#dde8f6', stroke: '#333'}, g);
    el('line', {x1: cx - bw / 2, x2: cx + bw / 2, y1: sy(b.median), y2: sy(b.median),
      stroke: '#e80', 'stroke-width': 2, class: 'median'}, g);
    b.fliers.forEach(v => el('circle', {cx: cx, cy: sy(v), r: 3, fill: 'none', stroke: '#333'},
      g));
    c.values.forEach((v, k) => {
      const id = c.run_ids[k];
      const dot = el('circle', {cx: cx + ((k % 5) - 2) * 2.5, cy: sy(v), r: 3.2,
        fill: '#27c', 'fill-opacity': 0.6, class: 'pt', 'data-run': id, 'data-key': id}, svg);
      tip(dot, 'run ' + id + ': ' + num(v) + ' ' + D.unit); pick(dot, id);
    });
  });
}
// ---------------------------------------------------------------- size front
function sizeFront(){
  const svg = document.getElementById('plot'), pts = D.points;
  const P = frame(svg, 640, 420, D.xlabel, D.ylabel);
  const xs = pts.map(p => p.length_max_mm), ok = pts.filter(p => p.feasible &&
    p.best_rms_mm !== null);
  const ys = ok.map(p => p.best_rms_mm);
  const [xlo, xhi] = span(xs, false), [ylo, yhi] = span(ys.length ? ys : [0, 1], D.log);
  const sx = xaxis(svg, P, xlo, xhi, false), sy = yaxis(svg, P, ylo, yhi, D.log);
  if (D.table2 >= xlo && D.table2 <= xhi) {
    el('line', {x1: sx(D.table2), x2: sx(D.table2), y1: P.T, y2: P.B, stroke: '#d33',
      'stroke-dasharray': '4,3'}, svg);
    const t = el('text', {x: sx(D.table2) + 3, y: P.T + 12, 'font-size': 10, fill: '#d33'}, svg);
    t.textContent = 'Table 2'; }
  if (ok.length > 1) el('polyline', {points: ok.map(p => sx(p.length_max_mm) + ',' +
    sy(p.best_rms_mm)).join(' '), fill: 'none', stroke: '#27c'}, svg);
  pts.forEach(p => {
    const x = sx(p.length_max_mm), good = p.feasible && p.best_rms_mm !== null;
    const y = good ? sy(p.best_rms_mm) : P.T + 6;
    const e = good ? el('circle', {cx: x, cy: y, r: 5, fill: '#27c', class: 'pt',
      'data-front': p.key, 'data-key': p.key}, svg)
      : el('path', {d: 'M' + (x-5) + ',' + (y-5) + 'l10,10m0,-10l-10,10', stroke: '#b00',
        'stroke-width': 2, class: 'pt', 'data-front': p.key, 'data-key': p.key,
        'data-infeasible': 1}, svg);
    tip(e, 'L = ' + num(p.length_max_mm) + ' mm: ' + (good ? 'best RMS ' +
      num(p.best_rms_mm) + ' ' + D.unit : 'no feasible design') + ' (' + p.file + ')');
    pick(e, p.key);
  });
}
// ---------------------------------------------------------------- pareto
const RAMP = ['#440154', '#3b528b', '#21918c', '#5ec962', '#fde725'];
function ramp(t){ t = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(t), RAMP.length - 2), f = t - i;
  const c = k => parseInt(RAMP[i].substr(1 + 2 * k, 2), 16) * (1 - f) +
    parseInt(RAMP[i + 1].substr(1 + 2 * k, 2), 16) * f;
  return 'rgb(' + [0, 1, 2].map(k => Math.round(c(k))).join(',') + ')'; }
function pareto(){
  const xs = document.getElementById('xaxis'), ys = document.getElementById('yaxis');
  const O = D.objectives, byTerm = {}; O.forEach(o => byTerm[o.term] = o);
  const a = xs ? xs.value : O[0].term, b = ys ? ys.value : O[1].term;
  const c = O.map(o => o.term).filter(t => t !== a && t !== b).pop();
  const lab = t => byTerm[t].label + ' [' + byTerm[t].unit + '] (' + byTerm[t].sense + ')';
  const svg = document.getElementById('plot');
  const P = frame(svg, 640, 440, lab(a), lab(b));
  const [xlo, xhi] = D.lims[a], [ylo, yhi] = D.lims[b];
  const sx = xaxis(svg, P, xlo, xhi, false), sy = yaxis(svg, P, ylo, yhi, false);
  const clip = (v, lo, hi) => Math.min(Math.max(v, lo), hi);
  // the colour spans the third term's axis limits (a far anchor does not wash it out)
  const [clo, chi] = c ? D.lims[c] : [0, 1];
  const legend = document.getElementById('colour');
  if (legend) legend.textContent = c ? 'colour: ' + lab(c) + ', dark ' + num(clo) +
    ' … light ' + num(chi) : '';
  D.anchors.forEach(an => {
    if (an.shown[a] === null || an.shown[b] === null) return;
    const x = sx(clip(an.shown[a], xlo, xhi)), y = sy(clip(an.shown[b], ylo, yhi));
    const s = el('path', {d: 'M' + x + ',' + (y - 7) + 'l2,5h5l-4,3l2,5l-5,-3l-5,3l2,-5l-4,-3h5z',
      fill: '#d33', stroke: '#000', 'stroke-width': 0.5, 'data-anchor': an.term}, svg);
    tip(s, an.term + ' anchor' + (an.feasible ? '' : ' (not feasible)'));
  });
  D.points.forEach(p => {
    const u = p.shown[a], v = p.shown[b];
    if (u === null || v === null) return;
    const cu = clip(u, xlo, xhi), cv = clip(v, ylo, yhi), out = cu !== u || cv !== v;
    const col = c && p.shown[c] !== null ? ramp((p.shown[c] - clo) / ((chi - clo) || 1))
      : '#27c';
    const e = el('circle', {cx: sx(cu), cy: sy(cv), r: 5, fill: out ? '#fff' : col,
      stroke: out ? col : '#333', 'stroke-width': out ? 2 : 0.6, class: 'pt',
      'data-front': p.key, 'data-key': p.key}, svg);
    if (out) e.setAttribute('data-clipped', 1);
    tip(e, 'P' + String(p.index).padStart(3, '0') + ': ' + O.map(o => o.label + ' ' +
      num(p.shown[o.term]) + ' ' + o.unit).join(', ') + (out ? ' (beyond the axes)' : ''));
    pick(e, p.key);
  });
  const sel = document.getElementById('selected').getAttribute('data-selected');
  svg.querySelectorAll('[data-key]').forEach(e =>
    e.classList.toggle('sel', e.getAttribute('data-key') === sel));
}
if (D.kind === 'study') boxes();
else if (D.kind === 'front') sizeFront();
else { pareto();
  ['xaxis', 'yaxis'].forEach(id => { const s = document.getElementById(id);
    if (s) s.addEventListener('change', pareto); }); }
window.addEventListener('hashchange', fromHash);
fromHash();
})();
"""


# ------------------------------------------------------------------ helpers
def _clean(obj: Any) -> Any:
    from ..run import jsonable

    return jsonable(obj)


def _esc(v: Any) -> str:
    return html.escape(str(v))


def _cell(v: Any, spec: str = ".6g") -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return format(v, spec) if math.isfinite(v) else "—"
    return _esc(v)


def _table(head: Sequence[str], rows: Sequence[Sequence[Any]],
           keys: Sequence[Any] | None = None, bad: Sequence[bool] | None = None,
           ident: str = "") -> str:
    """An HTML table; a row with a key (``data-key``) selects that design when clicked."""
    tid = f' id="{_esc(ident)}"' if ident else ""
    out = [f"<div class=\"wide\"><table{tid}><tr>"
           + "".join(f"<th>{_esc(h)}</th>" for h in head) + "</tr>"]
    for i, r in enumerate(rows):
        cls = []
        attrs = ""
        if keys is not None and keys[i] is not None:
            cls.append("pick")
            attrs = f' data-key="{_esc(keys[i])}"'
        if bad is not None and bad[i]:
            cls.append("bad")
        c = f' class="{" ".join(cls)}"' if cls else ""
        out.append(f"<tr{c}{attrs}>" + "".join(
            f"<td>{v if isinstance(v, _Raw) else _cell(v)}</td>" for v in r) + "</tr>")
    return "".join(out) + "</table></div>"


class _Raw(str):
    """Table cell text that is already HTML."""


def _design_entry(result: Any, where: str, title: str, n_frames: int) -> dict[str, Any]:
    """One selectable design: its tables and, where its problem draws one, its linkage."""
    from ..cli import problem_of_result
    from ..problems.report import DesignReport

    entry: dict[str, Any] = {"title": title, "design": [], "metrics": [], "drawing": None,
                             "note": None}
    if not isinstance(result, dict) or not isinstance(result.get("design"), dict):
        entry["note"] = f"{where}: no stored result to draw (no 'design')"
        return entry
    rep = None
    if isinstance(result.get("report"), dict):
        try:
            rep = DesignReport.from_dict(result["report"])
        except (TypeError, ValueError, KeyError) as e:
            entry["note"] = f"{where}: the stored report cannot be read ({e})"
    choices = (rep.details.get("choices") or {}) if rep is not None else {}
    units = rep.metric_units if rep is not None else {}
    entry["design"] = [[k, v, choices.get(k, "")] for k, v in result["design"].items()]
    metrics = rep.metrics if rep is not None else (result.get("metrics") or {})
    entry["metrics"] = [[k, v, units.get(k, "")] for k, v in metrics.items()]
    if rep is None:
        entry["note"] = entry["note"] or f"{where}: no design report stored, no drawing"
        return entry
    try:
        problem, x = problem_of_result(result, where)
    except (UserError, ValueError, TypeError) as e:
        entry["note"] = f"no drawing: {e}"
        return entry
    if not callable(getattr(problem, "cycle", None)):
        entry["note"] = f"problem '{problem.name}' draws no linkage: its design is listed only"
        return entry
    try:
        entry["drawing"] = linkage_data(result, problem.cycle(x, n_frames=n_frames),
                                        compact=True)
    except (ValueError, TypeError, KeyError) as e:
        entry["note"] = f"no drawing: {e}"
    return entry


def _first_key(keys: Sequence[Any]) -> Any:
    return keys[0] if keys else None


# ------------------------------------------------------------------ kinds
def folder_kind(path: str | os.PathLike[str]) -> str | None:
    """What a folder holds for ``mechsynth report``.

    Returns
    -------
    str or None
        ``"pareto"`` (``pareto.json``), ``"front"`` (``front.json``, or the
        ``L*.json`` files of a front written before ``front.json`` existed),
        ``"study"`` (``runs.sqlite``), or None.
    """
    d = Path(path)
    if (d / "pareto.json").is_file():
        return "pareto"
    if (d / "front.json").is_file() or _front_files(d):
        return "front"
    if (d / "runs.sqlite").is_file():
        return "study"
    return None


def _front_files(d: Path) -> list[tuple[Path, dict[str, Any]]]:
    """The ``L*.json`` files of a front (those with a ``front`` block), ascending in L."""
    out = []
    for f in d.glob("L*.json"):
        try:
            data = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and isinstance(data.get("front"), dict) \
                and "length_max" in data["front"]:
            out.append((f, data))
    return sorted(out, key=lambda fd: float(fd[1]["front"]["length_max"]))


def _read(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise UserError(f"{path}: cannot read the {what} ({e.strerror})") from None
    except (UnicodeDecodeError, ValueError) as e:
        raise UserError(f"{path}: the {what} is not valid JSON ({e})") from None


# ------------------------------------------------------------------ study
def study_page_data(db: str | os.PathLike[str], n_frames: int = DEFAULT_FRAMES
                    ) -> dict[str, Any]:
    """The data of a study's page, from its store (see the module docstring).

    Parameters
    ----------
    db : path-like
        A study store (``runs.sqlite``).
    n_frames : int
        Inputs per cycle of each run's drawing.

    Returns
    -------
    dict
        ``kind`` ("study"), ``study`` (name, fingerprint, description, counts),
        ``cells``, ``runs`` and ``comparison`` (:func:`~mechsynth.study.stats.study_tables`
        of the stored runs with the study's own cells, metrics and published
        table), ``summary`` (:func:`~mechsynth.study.stats.objective_summary`),
        ``unit``, ``log``, axis labels, ``designs`` (per run id) and ``first``.

    Raises
    ------
    UserError
        If ``db`` is not a study store or holds no study.
    """
    from ..study.spec import spec_from_definition
    from ..study.stats import log_scale, objective_summary, objective_unit, study_tables
    from ..study.store import Store

    path = Path(db)
    info = Store.peek(path)
    if info is None:
        raise UserError(f"{path}: an SQLite file holding no study; allowed: a store written by "
                        "`mechsynth study` (OUT/runs.sqlite)")
    with closing(Store.read(path)) as st:
        runs = st.runs(info["fingerprint"])
    spec = None
    try:
        spec = spec_from_definition(info["definition"], source=str(path))
    except UserError:
        pass  # a definition this mechsynth cannot rebuild: the runs' own cells
    tables = study_tables(runs, metrics=spec.metrics if spec else None,
                          cells=spec.cells() if spec else None,
                          published=spec.published if spec else None)
    summary = objective_summary(tables)
    units = {objective_unit({"problem": r["problem"], "problem.length_unit":
                             (r.get("problem_settings") or {}).get("length_unit")})
             for r in runs}
    unit = units.pop() if len(units) == 1 else ""
    values = [v for c in summary for v in c["values"]]
    keys = ", ".join(k.split(".", 1)[1] for k in tables.grid_keys) or "cell"
    heads = []
    for c, s in zip(tables.cells, summary, strict=True):
        head = [f"{k.split('.', 1)[1]}={_short(c.get(f'param.{k}'))}" for k in tables.grid_keys]
        heads.append([*(head or [str(c["cell_label"])]), f"{s['feasible_runs']}/{s['runs']}"])
    designs: dict[str, Any] = {}
    for r in runs:
        title = (f"run {r['id']}: cell {r['cell']} ({r['cell_label']}), run {r['run_index']} — "
                 f"final J {_cell(r.get('objective'), '.6g')} {unit}, "
                 f"{'feasible' if r.get('feasible') else 'NOT feasible'}")
        designs[str(r["id"])] = _design_entry(r.get("result"), f"run {r['id']} of {path}",
                                              title, n_frames)
    feasible = [r for r in runs if r.get("feasible") and r.get("objective") is not None]
    best = min(feasible, key=lambda r: r["objective"]) if feasible else None
    first = best["id"] if best is not None else _first_key([r["id"] for r in runs])
    pub = tables.published
    return _clean({
        "kind": "study",
        "study": {"name": info["name"], "fingerprint": info["fingerprint"],
                  "description": (spec.description if spec else "") or "",
                  "n_runs": info["n_runs"], "n_cells": info["n_cells"], "done": info["done"],
                  "seeds": spec.seeds if spec else None,
                  "root_seed": spec.root_seed if spec else None, "store": str(path)},
        "grid_keys": list(tables.grid_keys),
        "metrics": list(tables.metrics),
        "cells": tables.cells,
        "runs": tables.runs,
        "comparison": tables.comparison,
        "published": None if pub is None else {k: pub.get(k) for k in (
            "key", "available", "title", "source", "notes", "reason")},
        "summary": summary,
        "unit": unit,
        "log": log_scale(values) if values else False,
        "xlabel": f"{keys}   (feasible runs / runs)",
        "ylabel": f"final J [{unit}] (feasible runs)" if unit else "final J (feasible runs)",
        "cellHeads": heads,
        "designs": designs,
        "first": first,
        "frames": n_frames,
    })


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return json.dumps(v) if isinstance(v, list | dict) else str(v)


def _study_body(D: dict[str, Any]) -> tuple[str, str]:
    from ..study.stats import POP_COLUMNS, StudyTables, _comparison_cols, _headers, fmt

    s = D["study"]
    tables = StudyTables(D["runs"], D["cells"], tuple(D["metrics"]), tuple(D["grid_keys"]),
                         D["published"], D["comparison"])
    unit = D["unit"]
    u = f" [{unit}]" if unit else ""
    title = f"Study {s['name']}"
    lines = [f"<h1>{_esc(title)}</h1>"]
    if s["description"]:
        lines.append(f"<p>{_esc(s['description'])}</p>")
    seeds = "" if s["seeds"] is None else f" × {s['seeds']} seed(s), root seed {s['root_seed']}"
    lines.append(
        f"<p class=\"note\">{s['done']} of {s['n_runs']} run(s) stored in {s['n_cells']} "
        f"cell(s){seeds}; fingerprint {_esc(s['fingerprint'][:12])}; store {_esc(s['store'])}. "
        f"Click a run (a dot, a row) to draw its best design ({D['frames']} inputs per "
        "cycle).</p>")
    # per-cell final objective
    best_run = {c["cell"]: (c["run_ids"][c["values"].index(c["best"])] if c["values"] else None)
                for c in D["summary"]}
    head = ["cell", *(k.split(".", 1)[1] for k in D["grid_keys"])]
    if not D["grid_keys"]:
        head.append("label")
    head += ["runs", "feasible", "feasible share", f"best J{u}", f"median J{u}",
             f"mean J{u}", f"worst J{u}", "mean time [s]"]
    rows, keys = [], []
    for c, sm in zip(D["cells"], D["summary"], strict=True):
        share = sm["feasible_share"]
        rows.append([c["cell"], *(c.get(f"param.{k}") for k in D["grid_keys"]),
                     *([c["cell_label"]] if not D["grid_keys"] else []), sm["runs"],
                     sm["feasible_runs"], None if share is None else f"{100 * share:.0f} %",
                     sm["best"], sm["median"], sm["mean"], sm["worst"], sm["mean_wall_time"]])
        keys.append(best_run[c["cell"]])
    per_cell = _table(head, rows, keys, ident="cells")
    # the Tables 4/5 layout of stats.py
    cols = _headers(tables, per_run=False)
    pop = _table([h for _, h in cols], [[_Raw(_esc(fmt(c.get(k), k))) for k, _ in cols]
                                        for c in D["cells"]], ident="population")
    comp = ""
    pub = D["published"]
    if D["comparison"] and pub and pub.get("available"):
        ccols = _comparison_cols(tables)
        comp = (f"<h2>Measured beside published: {_esc(pub.get('title') or pub.get('key'))}"
                "</h2><p class=\"note\">Published values are copied from "
                f"{_esc(pub.get('source') or 'the paper')} for comparison only (averages over "
                "the paper's runs; 'best' is the paper's best run of each case). They are not "
                "produced by this software.</p>"
                + _table([h for _, h in ccols], [[_Raw(_esc(fmt(r.get(k), k))) for k, _ in ccols]
                                                 for r in D["comparison"]], ident="comparison")
                + "".join(f"<p class=\"note\">{_esc(n)}</p>" for n in pub.get("notes") or []))
    elif pub and not pub.get("available"):
        comp = (f"<p class=\"note\">Published table '{_esc(pub.get('key'))}' not shown: "
                f"{_esc(pub.get('reason'))}</p>")
    # per run
    mcols = [f"metric.{k}" for k in D["metrics"]]
    rhead = ["id", "cell", "label", "run", f"final J{u}", "feasible",
             *(h for k, h in POP_COLUMNS), *D["metrics"], "evaluations", "time [s]", "drawn"]
    rrows, rkeys, bad = [], [], []
    for r in D["runs"]:
        d = D["designs"].get(str(r["id"])) or {}
        rrows.append([r["id"], r["cell"], r["cell_label"], r["run"], r["objective"],
                      r["feasible"], *(_Raw(_esc(fmt(r.get(k), k))) for k, _ in POP_COLUMNS),
                      *(r.get(k) for k in mcols), r["evaluations"], r["wall_time"],
                      "linkage" if d.get("drawing") else "table"])
        rkeys.append(r["id"])
        bad.append(not r["feasible"])
    per_run = _table(rhead, rrows, rkeys, bad, ident="runs")
    left = (f"<h2>Final objective per cell</h2><svg id=\"plot\" class=\"plot\" "
            f"xmlns=\"http://www.w3.org/2000/svg\" data-kind=\"boxes\"></svg>"
            f"<p class=\"note\">Box: quartiles and median (orange) of the final J of the runs "
            f"that ended feasible, whiskers to 1.5 IQR; dots: the runs"
            f"{'; logarithmic axis (the values span more than two decades)' if D['log'] else ''}"
            ".</p>" + per_cell)
    body = ("\n".join(lines) + _top(left)
            + "<h2>Final population per cell (means over the cell's runs; J_best, mean, std, "
              "median over the feasible individuals of each run's final population; INF % "
              "the non-feasible share), as report.md</h2>" + pop + comp
            + "<h2>Runs (click one to draw it)</h2>" + per_run)
    return title, body


def _top(left: str) -> str:
    return (f"<div class=\"top\"><div>{left}</div><div id=\"selected\" data-selected=\"\">"
            "<h2 id=\"sel-title\"></h2><p id=\"sel-note\" class=\"note\"></p>"
            "<svg id=\"stage\" xmlns=\"http://www.w3.org/2000/svg\"></svg>"
            f"<div id=\"sel-controls\">{CONTROLS_HTML}</div>"
            "<div class=\"grid\"><div class=\"wide\"><h3>Design</h3><table id=\"sel-design\">"
            "</table></div><div class=\"wide\"><h3>Metrics</h3><table id=\"sel-metrics\">"
            "</table></div></div></div></div>")


# ------------------------------------------------------------------ fronts
def front_page_data(folder: str | os.PathLike[str], n_frames: int = DEFAULT_FRAMES
                    ) -> dict[str, Any]:
    """The data of a size front's page (``mechsynth front knee``'s folder).

    Parameters
    ----------
    folder : path-like
        The front's folder (``front.json`` and its ``L*.json``; a folder of
        ``L*.json`` alone, written before ``front.json`` existed, too).
    n_frames : int
        Inputs per cycle of each design's drawing.

    Returns
    -------
    dict
        ``kind`` ("front"), ``front`` (``front.json`` without its points),
        ``points`` (``front.json``'s rows, each with its 1-based ``key``),
        ``designs`` (per key), axis labels, ``unit``, ``log`` and ``first``.

    Raises
    ------
    UserError
        If the folder holds no front, or a file of it cannot be read.
    """
    from ..front import TABLE2_LENGTH, _point_from
    from ..study.stats import log_scale

    d = Path(folder)
    summary: dict[str, Any] = {}
    files: list[tuple[Path, Any]] = []
    if (d / "front.json").is_file():
        summary = _read(d / "front.json", "front summary")
        if not isinstance(summary, dict) or not isinstance(summary.get("points"), list):
            raise UserError(f"{d / 'front.json'}: not a front summary (no 'points' list)")
        rows = summary["points"]
        for r in rows:
            if not isinstance(r, dict) or not isinstance(r.get("file"), str):
                raise UserError(f"{d / 'front.json'}: a point without its 'file'")
            f = d / r["file"]
            files.append((f, _read(f, "front design") if f.is_file() else None))
    else:
        found = _front_files(d)
        if not found:
            raise UserError(f"{d}: no front.json and no L*.json of a front")
        files = [(f, data) for f, data in found]
        rows = [_point_from(data, f, resumed=False).row() for f, data in found]
    unit = "mm"
    points, designs = [], {}
    for i, (r, (f, data)) in enumerate(zip(rows, files, strict=True), start=1):
        points.append({"key": i, **r})
        if isinstance(data, dict):
            unit = str(data.get("length_unit") or unit)
        rms = r.get("best_rms_mm")
        title = (f"L = {_short(r.get('length_max_mm'))} mm ({f.name}): best RMS "
                 f"{'—' if rms is None else f'{rms:.6g}'} mm, "
                 f"{'feasible' if r.get('feasible') else 'NOT feasible'}, {r.get('source')}")
        entry = _design_entry(data, str(f), title, n_frames) if data is not None else {
            "title": title, "design": [], "metrics": [], "drawing": None,
            "note": f"{f}: missing"}
        designs[str(i)] = entry
    ys = [p["best_rms_mm"] for p in points if p.get("feasible") and p.get("best_rms_mm")]
    return _clean({
        "kind": "front",
        "front": {k: v for k, v in summary.items() if k != "points"},
        "points": points,
        "designs": designs,
        "unit": unit,
        "log": log_scale(ys) if ys else False,
        "xlabel": f"link length bound L [{unit}] (pivot box scaled with it)",
        "ylabel": f"best RMS ICR error [{unit}]",
        "table2": TABLE2_LENGTH,
        "first": _first_key([p["key"] for p in points]),
        "frames": n_frames,
        "folder": str(d),
    })


def _front_body(D: dict[str, Any]) -> tuple[str, str]:
    fr = D["front"]
    title = f"{fr.get('problem', 'knee')}: ICR error against the size envelope"
    u = D["unit"]
    about = ""
    if fr:
        about = (f"{_esc(fr.get('algorithm'))}, seeds {_esc(fr.get('seeds'))}, pivot box = "
                 f"L × {_cell(fr.get('pivot_ratio'), '.4g')}, warm start "
                 f"{'on' if fr.get('warm_start') else 'off'}, "
                 f"{_cell(fr.get('wall_time'), '.1f')} s; ")
    lines = [f"<h1>{_esc(title)}</h1>",
             f"<p class=\"note\">{len(D['points'])} bound(s) in {_esc(D['folder'])}: {about}"
             f"each point is the best design found at that bound; a cross on the top edge: "
             f"no feasible design. Click a point (or a row) to draw its design "
             f"({D['frames']} inputs per cycle).</p>"]
    head = ["#", f"L [{u}]", f"pivot box [{u}]", f"best RMS [{u}]", f"max distance [{u}]",
            f"objective [{u}²]", "feasible", "seeds feasible", "source", "file"]
    rows = [[p["key"], p.get("length_max_mm"), p.get("pivot_box_mm"), p.get("best_rms_mm"),
             p.get("max_distance_mm"), p.get("objective_mm2"), p.get("feasible"),
             f"{p.get('seeds_feasible')}/{p.get('seeds_run')}", p.get("source"), p.get("file")]
            for p in D["points"]]
    table = _table(head, rows, [p["key"] for p in D["points"]],
                   [not p.get("feasible") for p in D["points"]], ident="points")
    left = ("<h2>The front</h2><svg id=\"plot\" class=\"plot\" "
            "xmlns=\"http://www.w3.org/2000/svg\" data-kind=\"front\"></svg>" + table)
    return title, "\n".join(lines) + _top(left)


def pareto_page_data(folder: str | os.PathLike[str], n_frames: int = DEFAULT_FRAMES
                     ) -> dict[str, Any]:
    """The data of a Pareto set's page (``front knee --objectives``'s folder).

    Parameters
    ----------
    folder : path-like
        The folder with ``pareto.json`` and its ``P001.json`` ….
    n_frames : int
        Inputs per cycle of each design's drawing.

    Returns
    -------
    dict
        ``kind`` ("pareto"), ``pareto`` (``pareto.json`` without points and
        anchors), ``objectives`` (term, label, unit, sense), ``points``
        (``pareto.json``'s, each with ``key`` = its index and ``feasible`` from
        its file), ``anchors``, ``lims`` (the axis limits of each term, as
        ``pareto.png`` sets them), ``designs`` and ``first``.

    Raises
    ------
    UserError
        If ``pareto.json`` cannot be read or is not a Pareto summary.
    """
    import numpy as np

    from ..cli import build_problem
    from ..pareto import _limits

    d = Path(folder)
    summary = _read(d / "pareto.json", "Pareto summary")
    if not isinstance(summary, dict) or not isinstance(summary.get("points"), list) \
            or not isinstance(summary.get("objectives"), list) or len(summary["objectives"]) < 2:
        raise UserError(f"{d / 'pareto.json'}: not a Pareto summary (no 'objectives' and "
                        "'points')")
    obj = [str(t) for t in summary["objectives"]]
    prob = None
    try:
        prob = build_problem(str(summary.get("problem")), **(summary.get("problem_settings")
                                                              or {}))
    except (UserError, TypeError):
        pass  # the labels fall back to the terms' names
    objectives = []
    for t in obj:
        try:
            objectives.append({"term": t, "label": prob.term_label(t), "unit": prob.term_unit(t),
                               "sense": f"{prob.term_sense(t)} is better"})
        except (AttributeError, KeyError, ValueError):
            objectives.append({"term": t, "label": t, "unit": "", "sense": ""})
    points, designs = [], {}
    for p in summary["points"]:
        if not isinstance(p, dict) or not isinstance(p.get("file"), str):
            raise UserError(f"{d / 'pareto.json'}: a point without its 'file'")
        f = d / p["file"]
        data = _read(f, "Pareto design") if f.is_file() else None
        key = int(p.get("index", len(points) + 1))
        feasible = bool(data.get("feasible")) if isinstance(data, dict) else None
        points.append({"key": key, **p, "feasible": feasible})
        shown = p.get("shown") or {}
        title = (f"P{key:03d} ({f.name}): " + ", ".join(
            f"{o['label']} {_cell(shown.get(o['term']), '.5g')} {o['unit']}"
            for o in objectives) + ("" if feasible else ", NOT feasible"))
        designs[str(key)] = _design_entry(data, str(f), title, n_frames) if data is not None \
            else {"title": title, "design": [], "metrics": [], "drawing": None,
                  "note": f"{f}: missing"}
    anchors = [a for a in summary.get("anchors") or [] if isinstance(a, dict)]

    def val(v: Any) -> float:
        return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else np.nan

    V = np.array([[val((p.get("shown") or {}).get(t)) for t in obj] for p in points],
                 dtype=float).reshape(-1, len(obj))
    A = np.array([[val((a.get("shown") or {}).get(t)) for t in obj] for a in anchors],
                 dtype=float).reshape(-1, len(obj))
    lims = _limits(V, A) if (V.size or A.size) else np.tile([0.0, 1.0], (len(obj), 1))
    return _clean({
        "kind": "pareto",
        "pareto": {k: v for k, v in summary.items() if k not in ("points", "anchors")},
        "objectives": objectives,
        "points": points,
        "anchors": [{"term": a.get("term"), "feasible": a.get("feasible"),
                     "shown": a.get("shown") or {}} for a in anchors],
        "lims": {t: [float(lims[i][0]), float(lims[i][1])] for i, t in enumerate(obj)},
        "designs": designs,
        "first": _first_key([p["key"] for p in points]),
        "frames": n_frames,
        "folder": str(d),
    })


def _pareto_body(D: dict[str, Any]) -> tuple[str, str]:
    pa, O = D["pareto"], D["objectives"]
    title = f"{pa.get('problem', 'knee')}: Pareto set in {', '.join(o['term'] for o in O)}"
    senses = ", ".join(f"{o['label']} ({o['sense']})" for o in O)
    lines = [f"<h1>{_esc(title)}</h1>",
             f"<p class=\"note\">{len(D['points'])} design(s) in {_esc(D['folder'])} that no "
             f"other design found beats in every objective ({_esc(senses)}); seed "
             f"{_esc(pa.get('seed'))}, {_esc(pa.get('evaluations'))} evaluations, "
             f"{_cell(pa.get('wall_time'), '.1f')} s. Stars: the anchors (each term optimised "
             f"alone); hollow: a design beyond the axes, drawn at their edge. Click a point (or "
             f"a row) to draw its design ({D['frames']} inputs per cycle).</p>"]
    if not pa.get("feasible", True):
        lines.append("<p><b>No feasible design was found</b>: the rows below are the "
                     "least-violating designs, not a front.</p>")
    selects = ""
    if len(O) > 2:
        def opts(k: int) -> str:
            return "".join(f"<option value=\"{_esc(o['term'])}\"{' selected' if i == k else ''}>"
                           f"{_esc(o['label'])}</option>" for i, o in enumerate(O))

        selects = (f"<div class=\"controls\"><label>x <select id=\"xaxis\">{opts(0)}</select>"
                   f"</label><label>y <select id=\"yaxis\">{opts(1)}</select></label>"
                   "<span id=\"colour\" class=\"note\"></span></div>")
    head = ["point", *(f"{o['label']} [{o['unit']}]" for o in O), "feasible", "file"]
    rows = [[f"P{p['key']:03d}", *((p.get("shown") or {}).get(o["term"]) for o in O),
             p.get("feasible"), p.get("file")] for p in D["points"]]
    table = _table(head, rows, [p["key"] for p in D["points"]],
                   [p.get("feasible") is False for p in D["points"]], ident="points")
    left = ("<h2>The set</h2>" + selects + "<svg id=\"plot\" class=\"plot\" "
            "xmlns=\"http://www.w3.org/2000/svg\" data-kind=\"pareto\"></svg>" + table)
    return title, "\n".join(lines) + _top(left)


# ------------------------------------------------------------------ writing
def _page(title: str, body: str, data: Mapping[str, Any]) -> str:
    blob = json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>{_esc(title)}</title><style>{_STYLE}</style></head>
<body>
<div id="errors"></div>
{ERRORS_JS}
{body}
<script type="application/json" id="data">{blob}</script>
<script>{LINKAGE_JS}{_SCRIPT}</script>
</body></html>
"""


_BUILDERS: dict[str, tuple[Callable[..., dict[str, Any]],
                           Callable[[dict[str, Any]], tuple[str, str]]]] = {
    "study": (study_page_data, _study_body),
    "front": (front_page_data, _front_body),
    "pareto": (pareto_page_data, _pareto_body),
}


def write_collection_html(kind: str, source: str | os.PathLike[str],
                          path: str | os.PathLike[str], n_frames: int = DEFAULT_FRAMES
                          ) -> dict[str, Any]:
    """Write the page of a study store, a size front or a Pareto set folder.

    Parameters
    ----------
    kind : {"study", "front", "pareto"}
        What ``source`` is (:func:`folder_kind`; a store is a ``"study"``).
    source : path-like
        The store (``runs.sqlite``) or the folder.
    path : path-like
        The ``.html`` file to write.
    n_frames : int
        Inputs per cycle of each design's drawing.

    Returns
    -------
    dict
        The page's data (as embedded in it).

    Raises
    ------
    UserError
        On a source that is not what ``kind`` says.
    """
    if kind not in _BUILDERS:
        raise UserError(f"unknown report kind {kind!r}; allowed: {', '.join(_BUILDERS)}")
    build, body = _BUILDERS[kind]
    data = build(source, n_frames)
    title, text = body(data)
    Path(path).write_text(_page(title, text, data), encoding="utf-8")
    return data
