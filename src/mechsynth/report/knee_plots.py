"""The knee suite's picture (``knee.png``): stability, voluntary control, toe clearance, envelope.

Drawn from the ``knee_suite`` details of a knee report
(:meth:`~mechsynth.problems.knee.KneeProblem.report`), so a stored
``result.json`` is enough.  Six panels, every length in mm in the anatomical
frame (x anterior, y proximal, about the knee reference point K):

(a) the leg in full extension and at heel strike, the TKA line, the
    heel-contact and push-off load lines (thin: through the hip; thick: moved by
    the hip moment) and Radcliffe's zone of voluntary control between them, the
    ICR path over 0 to ``icr_path_deg`` coloured by its margin to the zone;
(b) the same framed on the mechanism (full extension);
(c) α, the ICR height and the zone margin over flexion;
(d) the hip-to-toe distance against a single-axis knee, and the shortening gain
    (and, with a gait trajectory, the toe clearance over the gait cycle);
(e) the envelope: the links over the flexion, bounding box, convex hull, the
    user's envelope;
(f) the flexion range against the activities.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import TwoSlopeNorm

from ..problems.report import DesignReport
from .knee_stability import _arr, _at_height, _Frame, _intersect, _pts, _shifted

__all__ = ["plot_knee"]


def _line(ax: Any, p0: np.ndarray, p1: np.ndarray, lo: float, hi: float, **kw: Any) -> None:
    """Line through p0, p1 drawn between heights lo and hi."""
    d = p1 - p0
    if abs(d[1]) < 1e-12:
        return
    t = (np.array([lo, hi]) - p0[1]) / d[1]
    ax.plot(p0[0] + t * d[0], p0[1] + t * d[1], **kw)


def _draw_links(ax: Any, joints: Mapping[str, Any], links: Mapping[str, Any], colour: str,
                lw: float = 1.6, alpha: float = 1.0, label: str | None = None) -> None:
    first = True
    for name, members in links.items():
        xy = np.array([joints[j] for j in members if joints.get(j) is not None], dtype=float)
        if len(xy) < 2:
            continue
        if len(xy) > 2:
            ax.fill(xy[:, 0], xy[:, 1], color=colour, alpha=0.12 * alpha, lw=0)
            xy = np.vstack([xy, xy[:1]])
        ax.plot(xy[:, 0], xy[:, 1], linestyle=":" if name == "ground" else "-", color=colour,
                lw=lw, alpha=alpha, label=label if first else None)
        first = False


def _view(ax: Any, xy: np.ndarray, pad: float = 0.12, min_size: float = 1.0) -> None:
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy) == 0:
        return
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = max(float((hi - lo).max()), min_size)
    c = 0.5 * (lo + hi)
    half = 0.5 * size * (1 + 2 * pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)


def plot_knee(report: Mapping[str, Any] | DesignReport, path: str | os.PathLike[str],
              title: str = "") -> None:
    """Write the knee suite's six-panel picture of one design (PNG).

    Raises
    ------
    ValueError
        If the report has no ``knee_suite`` details (not a knee report).
    """
    rep = report if isinstance(report, DesignReport) else DesignReport.from_dict(report)
    ks = rep.details.get("knee_suite")
    if not isinstance(ks, Mapping):
        raise ValueError("plot_knee: the report has no 'knee_suite' details (not a knee report)")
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
    poses = ks["envelope"]["poses"]
    links = ks["envelope"]["links"]
    ext_joints = poses[0]["joints"] if poses else {}

    fig, axes = plt.subplots(2, 3, figsize=(18, 11.5))
    hip, knee, ankle = leg["hip"], np.array([0.0, 0.0]), leg["ankle"]
    heel, toe, tka = leg["heel"], leg["toe"], leg["tka"]
    hx_heel = _shifted(heel, hip, d, +1.0)
    hx_toe = _shifted(toe, hip, d, -1.0)
    apex = _intersect(heel, hx_heel, toe, hx_toe)
    top = hip[1]
    zone_poly = None
    if np.isfinite(apex).all() and apex[1] < top:
        zone_poly = np.array([apex, _at_height(heel, hx_heel, top), _at_height(toe, hx_toe, top)])
    vmax = float(np.nanmax(np.abs(zone[sel]))) if sel.any() else 1.0
    norm = TwoSlopeNorm(vmin=-max(vmax, 1e-6), vcenter=0.0, vmax=max(vmax, 1e-6))

    def stability_lines(ax: Any, lo: float, hi: float, labels: bool) -> None:
        _line(ax, tka, hip, lo, hi, color="k", lw=1.0, ls="-.",
              label="TKA line" if labels else None)
        _line(ax, heel, hip, lo, hi, color="tab:red", lw=0.8, ls="--",
              label="heel contact: heel → hip" if labels else None)
        _line(ax, heel, hx_heel, lo, hi, color="tab:red", lw=1.8,
              label=f"heel line moved by M/W = {d:.0f} mm" if labels else None)
        _line(ax, toe, hip, lo, hi, color="tab:blue", lw=0.8, ls="--",
              label="push-off: toe → hip" if labels else None)
        _line(ax, toe, hx_toe, lo, hi, color="tab:blue", lw=1.8,
              label=f"push-off line moved by {d:.0f} mm" if labels else None)
        if zone_poly is not None:
            ax.fill(zone_poly[:, 0], zone_poly[:, 1], color="tab:green", alpha=0.18,
                    label="zone of voluntary control" if labels else None)

    def icr_path(ax: Any) -> Any:
        if not sel.any():
            return None
        ax.plot(icr[sel, 0], icr[sel, 1], "-", color="0.5", lw=0.6)
        sc = ax.scatter(icr[sel, 0], icr[sel, 1], c=zone[sel], cmap="RdYlGn", norm=norm, s=22,
                        edgecolors="k", linewidths=0.3, zorder=4,
                        label=f"ICR 0–{path_deg:g}° flexion")
        ax.annotate("0°", icr[np.flatnonzero(sel)[0]], textcoords="offset points",
                    xytext=(5, 5), fontsize=8)
        return sc

    # (a) the whole leg
    ax = axes[0, 0]
    lo_y, hi_y = heel[1] - 420.0, hip[1] + 60.0
    stability_lines(ax, heel[1], hip[1] + 40.0, labels=True)
    chain = np.array([hip, knee, ankle, heel, toe, ankle])
    ax.plot(chain[:, 0], chain[:, 1], "-", color="0.35", lw=3.5, alpha=0.55,
            solid_capstyle="round", label="leg in full extension")
    # the same leg at heel strike: turned about the heel (illustrative inclination)
    inc = math.radians(float(st.get("heel_strike_deg", 20.0)) if "heel_strike_deg" in st
                       else 20.0)
    rot = np.array([[math.cos(inc), -math.sin(inc)], [math.sin(inc), math.cos(inc)]])
    off = np.array([-(heel[0]) + 2.2 * abs(toe[0] - heel[0]) + 250.0, 0.0])
    hs = (chain - heel) @ rot.T + heel + off
    ax.plot(hs[:, 0], hs[:, 1], "-", color="0.35", lw=3.0, alpha=0.35,
            solid_capstyle="round", label="at heel strike (leg 20° from vertical)")
    ax.plot([hs[3, 0], hs[0, 0]], [hs[3, 1], hs[0, 1]], "--", color="tab:red", lw=0.8)
    floor = min(heel[1], toe[1], hs[:, 1].min())
    ax.axhline(floor, color="0.6", lw=0.8)
    sc = icr_path(ax)
    for name, p in (("hip", hip), ("K", knee), ("ankle", ankle)):
        ax.plot(*p, "o", ms=5, color="k", zorder=5)
        ax.annotate(name, p, textcoords="offset points", xytext=(-22, 2), fontsize=8)
    xs = np.concatenate([chain[:, 0], hs[:, 0], icr[sel, 0] if sel.any() else []])
    x0_, x1_ = float(np.nanmin(xs)) - 80.0, float(np.nanmax(xs)) + 80.0
    w_ = max(x1_ - x0_, hi_y - lo_y)
    cx_ = 0.5 * (x0_ + x1_)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(cx_ - 0.5 * w_, cx_ + 0.5 * w_)
    ax.set_ylim(hi_y - w_, hi_y)
    ax.set_title("(a) stability diagram: full extension and heel strike")
    ax.legend(loc="lower center", fontsize=7, framealpha=0.9, ncol=2)
    if sc is not None:
        cb = fig.colorbar(sc, ax=ax, fraction=0.035, pad=0.02)
        cb.set_label("ICR margin to the zone [mm] (> 0 inside)", fontsize=8)

    # (b) framed on the mechanism
    ax = axes[0, 1]
    # the envelope's poses are anatomical already
    mech = np.array([v for v in ext_joints.values() if v is not None],
                    dtype=float).reshape(-1, 2)
    if ext_joints:
        _draw_links(ax, ext_joints, links, "tab:purple", label="mechanism, full extension")
    size = float(np.ptp(mech, axis=0).max()) if len(mech) else 50.0
    near = sel & (np.hypot(icr[:, 0], icr[:, 1]) <= 4.0 * max(size, 20.0))
    view = np.vstack([mech, icr[near], [[0.0, 0.0]]]) if len(mech) else icr[near]
    _view(ax, view, pad=0.25, min_size=40.0)
    y0, y1 = ax.get_ylim()
    stability_lines(ax, y0, y1, labels=False)
    ax.plot(0, 0, "+", ms=12, mew=1.5, color="k", label="K: alignment reference")
    if near.any():
        ax.plot(icr[near, 0], icr[near, 1], "-", color="0.5", lw=0.6)
        ax.scatter(icr[near, 0], icr[near, 1], c=zone[near], cmap="RdYlGn", norm=norm, s=26,
                   edgecolors="k", linewidths=0.3, zorder=4)
    a0 = alpha[0] if alpha.size else float("nan")
    ax.set_title(f"(b) at the knee: α(0°) = {a0:.1f} mm "
                 f"({'posterior' if a0 > 0 else 'anterior'} of the TKA line)"
                 if math.isfinite(a0) else "(b) at the knee")
    ax.set_ylim(y0, y1)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)

    # (c) the curves over flexion
    ax = axes[0, 2]
    ax.plot(fl, alpha, color="k", label="α: ICR posterior of the TKA line")
    ax.plot(fl, _arr(ks["zone_margin_mm"]), color="tab:green", label="margin to the zone")
    ax.plot(fl, _arr(ks["heel_margin_mm"]), color="tab:red", lw=0.8, ls="--",
            label="posterior of the moved heel line")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.axvspan(0.0, 15.0, color="0.9", zorder=0, label="stance 0–15°")
    lines = (rep.details.get("knee_suite", {}).get("gait") or {}).get("load_lines")
    if lines:
        gf = np.array(lines["flexion_deg"], dtype=float)
        go = _arr(lines["offset_mm"])
        heel_c = np.array([c == "heel" for c in lines["contact"]], dtype=bool)
        for m_, lab, col in ((heel_c, "heel", "tab:red"), (~heel_c, "toe", "tab:blue")):
            if m_.any():
                ax.scatter(gf[m_], go[m_], s=12, color=col, marker="x", lw=0.9, zorder=4,
                           label=f"ICR posterior of the gait's load line ({lab} on the floor)")
    cons = rep.details.get("settings", {}).get("suite_constraints", {}) or {}
    if "alpha_min_mm" in cons:
        ax.axhline(cons["alpha_min_mm"], color="k", ls=":", lw=1.0,
                   label=f"required α ≥ {cons['alpha_min_mm']:g} mm")
    ax.set_yscale("symlog", linthresh=10.0)
    ax.set_xlabel("flexion [deg]")
    ax.set_ylabel("[mm] (symmetric log beyond ±10)")
    ax.set_title("(c) stability over flexion")
    # see-through: the gait's markers may lie under it
    ax.legend(loc="best", fontsize=6.5, framealpha=0.55)
    ax2 = ax.twinx()
    ax2.plot(fl, _arr(ks["icr_height_mm"]), color="tab:orange", lw=0.9)
    ax2.set_yscale("symlog", linthresh=10.0)
    ax2.set_ylabel("ICR height above K [mm]", color="tab:orange")

    # (d) toe clearance
    ax = axes[1, 0]
    gait = rep.details.get("knee_suite", {}).get("gait")
    ax.plot(fl, _arr(ks["hip_toe_mm"]), color="tab:purple", label="this knee")
    ax.plot(fl, _arr(ks["hip_toe_single_axis_mm"]), color="0.4", ls="--",
            label="single-axis knee at K")
    sw = float(st.get("swing_flexion_deg", 60.0))
    ax.axvline(sw, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("flexion [deg]")
    ax.set_ylabel("hip to toe [mm]")
    ax2 = ax.twinx()
    ax2.plot(fl, _arr(ks["gain_mm"]), color="tab:green", lw=1.2, label="shortening gain")
    ax2.set_ylabel("shortening gain [mm]", color="tab:green")
    g = ks["summary"].get("clearance_gain_mm")
    ax.set_title("(d) toe clearance: hip–toe distance" + (
        f"; gain at {sw:g}° = {g:.1f} mm" if g is not None else ""))
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower left", fontsize=7)
    if gait:
        ins = ax.inset_axes([0.55, 0.55, 0.42, 0.4])
        pct = np.array(gait["cycle_pct"], dtype=float)
        ins.plot(pct, _arr(gait["toe_clearance_mm"]), color="tab:purple", lw=1.0)
        if gait.get("toe_clearance_single_axis_mm") is not None:
            ins.plot(pct, _arr(gait["toe_clearance_single_axis_mm"]), color="0.4", ls="--",
                     lw=0.8)
        ins.axvline(float(gait["swing_from_pct"]), color="0.6", lw=0.6)
        ins.axhline(0.0, color="0.5", lw=0.6)
        ins.set_xlabel("gait cycle [%]", fontsize=7)
        ins.set_ylabel("toe above floor [mm]", fontsize=7)
        ins.tick_params(labelsize=6)
        ins.set_title(f"trajectory: {gait['source'][:40]}", fontsize=7)

    # (e) envelope
    ax = axes[1, 1]
    env = ks["envelope"]
    for i, pose in enumerate(poses):
        js = {k: v for k, v in pose["joints"].items() if v is not None}
        _draw_links(ax, js, links, "tab:purple" if i == 0 else "tab:blue",
                    lw=1.6 if i == 0 else 0.6, alpha=1.0 if i == 0 else 0.35,
                    label="full extension" if i == 0 else ("every 5° of flexion" if i == 1
                                                           else None))
    box = env["box"]
    if None not in (*box["anterior"], *box["proximal"]):
        a0_, a1_ = box["anterior"]
        p0_, p1_ = box["proximal"]
        ax.plot([a0_, a1_, a1_, a0_, a0_], [p0_, p0_, p1_, p1_, p0_], "--", color="0.3",
                lw=1.0, label=f"box {a1_ - a0_:.0f} × {p1_ - p0_:.0f} mm")
        ax.annotate(f"{p1_:.0f} mm above K", (a1_, p1_), textcoords="offset points",
                    xytext=(4, -10), fontsize=8)
        ax.annotate(f"{-p0_:.0f} mm below K", (a1_, p0_), textcoords="offset points",
                    xytext=(4, 2), fontsize=8)
    hull = np.array(env["hull"], dtype=float).reshape(-1, 2)
    if len(hull) >= 3:
        hh = np.vstack([hull, hull[:1]])
        area = env.get("hull_area_mm2")
        ax.plot(hh[:, 0], hh[:, 1], "-", color="tab:orange", lw=1.2,
                label="convex hull" + (f" ({area:.0f} mm²)" if area else ""))
    user = env.get("user")
    upoly = None
    if user:
        if "rectangle" in user:
            (ua0, ua1), (up0, up1) = user["rectangle"]["anterior"], user["rectangle"]["proximal"]
            upoly = np.array([[ua0, up0], [ua1, up0], [ua1, up1], [ua0, up1]])
        else:
            upoly = np.array(user["polygon"], dtype=float)
        uu = np.vstack([upoly, upoly[:1]])
        fits = env.get("fits")
        ax.plot(uu[:, 0], uu[:, 1], "-", color="tab:green" if fits else "tab:red", lw=2.0,
                label="your envelope: " + ("fits" if fits else "does not fit"))
    ax.plot(0, 0, "+", ms=12, mew=1.5, color="k", label="K")
    allp = [hull, np.array([[0.0, 0.0]])] + ([upoly] if upoly is not None else [])
    _view(ax, np.vstack([p for p in allp if len(p)]), pad=0.15, min_size=40.0)
    ax.set_title(f"(e) envelope over 0–{env['flexion_to_deg'] or 0:.0f}° flexion (shank frame)")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)

    # (f) flexion range and activities
    ax = axes[1, 2]
    mf = ks.get("max_flexion_deg") or 0.0
    tf = ks.get("transmission_flexion_deg")
    ax.barh([1], [mf], color="tab:purple", alpha=0.7, height=0.5,
            label=f"assembles to {mf:.1f}° ({ks.get('max_flexion_limit')})")
    if tf is not None:
        j = ks.get("transmission_joint") or "-"
        ax.barh([0], [tf], color="tab:orange", alpha=0.7, height=0.5,
                label=f"transmission angles in bound to {tf:.1f}° (first out: {j})")
    for i, (name, a) in enumerate(ks["activities"].items()):
        need = float(a["needs_deg"])
        ax.axvline(need, color="tab:green" if a["met"] else "tab:red", lw=1.2)
        ax.annotate(f"{name} {need:g}°: {'met' if a['met'] else 'not met'}",
                    (need, 1.35 + 0.18 * i),
                    textcoords="offset points", xytext=(3, 0), fontsize=8,
                    color="tab:green" if a["met"] else "tab:red")
    ax.set_xlim(0, max(185.0, mf + 5))
    ax.set_ylim(-0.6, 2.3)
    ax.set_yticks([0, 1], ["transmission", "kinematic"])
    ax.set_xlabel("flexion [deg]")
    lever = ks["iso10328"].get("lever_arm_mm")
    ax.set_title("(f) flexion range" + (f"; ISO 10328 lever arm {lever:.1f} mm" if lever
                                        is not None else ""))
    ax.legend(loc="lower right", fontsize=7)

    for a_ in (axes[0, 0], axes[0, 1], axes[1, 1]):
        a_.set_xlabel("anterior [mm]")
        a_.set_ylabel("proximal [mm]")
        a_.grid(True, lw=0.3)
    for a_ in (axes[0, 2], axes[1, 0], axes[1, 2]):
        a_.grid(True, lw=0.3)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
