"""The knee suite (issue 12) measured for seed 000's published design and a run's result.

Usage::

    python benchmarks/knee_suite_table.py [RESULT.json ...]

prints a markdown table of every knee-suite metric: column 1 is seed 000's
published design (Table 4, the crank angles of ``mechsynth verify knee``: full
extension at A, B, E parallel, θ2 = 1.4239 rad), then one column per result
file given (e.g. ``out/knee-lshade-seed1/result.json`` of ``mechsynth run
knee``), each evaluated with the default suite settings (de Leva 1996 male leg,
TKA line through the knee reference point, hip moment 20 N·m, body 73 kg) and
the swing toe clearance over the normative gait ``--gait`` (default
``schwartz2008``: Schwartz et al. 2008, free speed; ``none`` leaves it out).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from mechsynth.problems.knee import KneeProblem, verify_published
from mechsynth.problems.knee_data import TABLE4_DESIGN

ROWS = [
    ("alpha_0_mm", "α at 0° (ICR posterior of TKA) [mm]"),
    ("alpha_5_mm", "α at 5° [mm]"),
    ("alpha_10_mm", "α at 10° [mm]"),
    ("alpha_15_mm", "α at 15° [mm]"),
    ("icr_height_0_mm", "ICR height at 0° [mm]"),
    ("icr_height_5_mm", "ICR height at 5° [mm]"),
    ("icr_height_10_mm", "ICR height at 10° [mm]"),
    ("icr_height_15_mm", "ICR height at 15° [mm]"),
    ("zone_margin_0_mm", "zone margin at 0° [mm]"),
    ("zone_margin_5_mm", "zone margin at 5° [mm]"),
    ("zone_margin_10_mm", "zone margin at 10° [mm]"),
    ("zone_margin_15_mm", "zone margin at 15° [mm]"),
    ("stability_mm", "least α over 0–5° [mm]"),
    ("zone_min_mm", "least zone margin over 0–15° [mm]"),
    ("max_flexion_deg", "maximum flexion [deg]"),
    ("transmission_flexion_deg", "flexion with μ in [45°, 135°] [deg]"),
    ("clearance_gain_mm", "shortening gain at 60° [mm]"),
    ("clearance_gain_max_mm", "largest shortening gain [mm]"),
    ("envelope_above_mm", "envelope above K [mm]"),
    ("envelope_below_mm", "envelope below K [mm]"),
    ("envelope_anterior_mm", "envelope anterior of K [mm]"),
    ("envelope_posterior_mm", "envelope posterior of K [mm]"),
    ("system_height_mm", "system height [mm]"),
    ("iso_lever_arm_mm", "ISO 10328 lever arm of the ICR in extension [mm]"),
    ("toe_clearance_min_mm", "least toe clearance in swing (gait) [mm]"),
    ("toe_clearance_single_axis_mm", "the same, single-axis knee at K [mm]"),
    ("gait_rms_mm", "ICR off the stance load lines (gait), RMS [mm]"),
    ("gait_offset_min_mm", "the same, least offset (posterior +) [mm]"),
    ("gait_offset_max_mm", "the same, largest offset [mm]"),
]


def column(problem: KneeProblem, x: np.ndarray) -> dict[str, str]:
    rep = problem.report(x)
    ks = rep.details["knee_suite"]
    s = ks["summary"]
    out = {k: ("—" if s.get(k) is None else f"{s[k]:.1f}") for k, _ in ROWS}
    out["limit"] = f"{ks['max_flexion_limit']}"
    out["transmission_joint"] = ks["transmission_joint"] or "—"
    out["activities"] = ", ".join(f"{k} {'yes' if v['met'] else 'no'}"
                                  for k, v in ks["activities"].items())
    out["hull"] = f"{ks['envelope']['hull_area_mm2']:.0f}" if ks["envelope"][
        "hull_area_mm2"] else "—"
    out["rms"] = f"{rep.metrics['rms']:.2f}"
    out["hyper"] = f"{ks['stroke']['hyperextension_along_stroke_deg']:.2f}"
    st = ks["stroke"]
    out["dirs"] = f"{st['flexion_input_direction']:+d} / {st['stroke_direction']:+d}"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", nargs="*", metavar="RESULT.json",
                    help="knee results to tabulate beside the published design")
    ap.add_argument("--gait", default="schwartz2008",
                    help="normative gait for the toe clearance (schwartz2008, or none)")
    args = ap.parse_args(argv)
    suite = {} if args.gait == "none" else {"gait": args.gait}
    p = KneeProblem(suite=suite or None)
    v = verify_published(p)
    t1, t6 = v["inactive_joint_crank_angles"]
    th = [t1] + [r["circuits"]["+1"]["theta2"] for r in v["points"][1:5]] + [t6]
    pub = {**TABLE4_DESIGN, **{f"theta2_{i + 1}": float(t % (2 * math.pi))
                               for i, t in enumerate(th)}}
    cols = {"seed 000, Table 4": column(p, p.design_vector({k: pub[k] for k in p.variables}))}
    for path in args.results:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        settings = dict(data["problem_settings"])
        settings["suite"] = {**settings.get("suite", {}), **suite} or None
        q = KneeProblem(**settings)
        cols[path] = column(q, q.design_vector(data["design"]))
    names = list(cols)
    print("| metric | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    extra = [
        ("rms", "polode RMS (seed 000 objective) [mm]"), *ROWS,
        ("limit", "what stops the flexion"), ("transmission_joint", "first μ out of bound"),
        ("activities", "walking 65° / stairs 90° / sitting 115° / kneeling 140°"),
        ("hull", "convex hull area [mm²]"),
        ("hyper", "hyperextension along the designed stroke [deg]"),
        ("dirs", "crank direction of flexion / of the stroke"),
    ]
    for k, label in extra:
        print(f"| {label} | " + " | ".join(cols[n][k] for n in names) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
