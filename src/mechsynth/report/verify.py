"""Terminal reports of ``mechsynth verify``: the published designs re-evaluated."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.console import Console
from rich.markup import escape

from .tables import fmt, print_constraints, table_from_rows

__all__ = ["print_verify_biped", "print_verify_knee"]


def print_verify_knee(console: Console, d: Mapping[str, Any]) -> None:
    """Seed 000: Table 4's design against Tables 1 and 5."""
    console.print("[bold]Seed 000 (knee): Table 4's published design re-evaluated[/bold]")
    console.print(table_from_rows("Table 4 design", ["variable", "value"],
                                  list(d["design"].items())))
    for k, v in (d.get("notes") or {}).items():
        console.print(f"note ({k}): {escape(str(v))}")
    rows = []
    for p in d["points"]:
        c = p["circuits"]
        rows.append([
            p["point"], p["target"][0], p["target"][1], p["table5"][0], p["table5"][1],
            p["table5_distance"], c["+1"]["distance"], c["-1"]["distance"], p["better_circuit"],
        ])
    console.print(table_from_rows(
        "Closest ICR over a whole crank turn, per target (mm)",
        ["pt", "Table 1 x", "Table 1 y", "Table 5 x", "Table 5 y", "T5→T1",
         "σ=+1 dist", "σ=−1 dist", "better σ"], rows))
    summary = [
        ("RMS, better circuit per point [mm]", d["rms_best_circuit_mm"]),
        ("RMS, σ = +1 [mm]", d["rms_by_circuit_mm"]["+1"]),
        ("RMS, σ = −1 [mm]", d["rms_by_circuit_mm"]["-1"]),
        ("Table 5 vs Table 1 RMS [mm]", d["table5_rms_mm"]),
        (f"eq. 19 for Table 5 (n_i = {d['n_individuals']})", d["table5_eq19"]),
        ("printed error (Table 4)", d["printed_error"]),
        ("RMS implied by the printed error [mm]", d["printed_error_implied_rms_mm"]),
        ("transmission angle μ, eq. 6 [deg]", d["transmission_angle_deg"]),
        ("meets eq. 6 (45° ≤ μ ≤ 135°)", d["meets_eq6"]),
        ("flexion miss at point 1 [deg]", d["flexion_at_inactive_joints"]["point1_miss_deg"]),
        ("flexion miss at point 6 [deg]", d["flexion_at_inactive_joints"]["point6_miss_deg"]),
        ("eqs. 13–14 literal reading met", d["literal_eq13_14_both_met"]),
    ]
    for c in d.get("collinear_crank_angles", []):
        summary.append((f"A, B, E collinear ({c['kind']}) at θ2 [rad]", c["theta2"]))
    console.print(table_from_rows("What the published numbers say", ["", "value"], summary))
    rep = d.get("constraint_report_at_inactive_joints")
    if rep:
        t1, t6 = d.get("inactive_joint_crank_angles") or (None, None)
        print_constraints(
            console, rep, only_violated=True,
            title=(f"Constraints violated with points 1 and 6 at the inactive-joint crank angles "
                   f"(θ2 = {fmt(t1, 5)}, {fmt(t6, 5)} rad, A, B, E collinear) and points 2–5 "
                   "at the closest ICR"))
    console.print(f"[bold]Conclusion:[/bold] {escape(d['conclusion'])}")


def _largest(c: Mapping[str, Any]) -> str:
    worst = c.get("violated") or []
    if not worst:
        return "—"
    w = max(worst, key=lambda v: (v.get("value") is None, v.get("value") or 0.0))
    val = "NaN" if w.get("value") is None else fmt(w["value"], 3)
    return f"{w['name']} {val} {w.get('unit', '')}".strip()


def print_verify_biped(console: Console, d: Mapping[str, Any]) -> None:
    """Seed 002: every Table 6 design against Tables 4 and 5."""
    console.print("[bold]Seed 002 (biped): Table 6's published designs re-evaluated[/bold]")
    rows = []
    for c in d["cases"]:
        pub, rec = c["published"], c["recomputed"]
        label = f"{c['case']}/{c['run']}" + (" (as printed)" if c.get("known_misprint") else "")
        rel = c["rel_error"]["J"]
        rows.append([
            label, fmt(pub["J"], 5), fmt(rec["J"], 5),
            "—" if rel is None else f"{100 * rel:+.2f}", fmt(pub["d_mean"], 5),
            fmt(rec["d_mean"], 5), fmt(pub["d_std"], 5), fmt(rec["d_std"], 5),
            "yes" if c["reproduced"] else "NO", c["status"], _largest(c),
        ])
    console.print(table_from_rows(
        "Tables 4/5 published vs recomputed from Table 6 (J in m², d̄ and σd in m)",
        ["case/run", "J pub", "J ours", "ΔJ %", "d̄ pub", "d̄ ours", "σd pub", "σd ours",
         "repro.", "status", "largest violation"], rows))
    console.print(escape(f"criterion: {d.get('criterion', '')}"))
    for note in d.get("notes", []) or []:
        console.print(f"note: {escape(note)}")
    summ = d.get("summary", {})
    if summ:
        console.print(escape(
            f"Reproduced: {', '.join(summ.get('reproduced', []))}. "
            f"Not reproduced: {', '.join(summ.get('not_reproduced', [])) or 'none'}."))
