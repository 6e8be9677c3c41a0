"""The knee suite: a prosthetic knee judged as a prosthetist judges it (issue 12).

Seed 000 judges its knee only by how closely an instant centre passes six polode
points.  This module places any knee linkage description in a leg and measures,
for whole populations at once (arrays ``(designs, flexion samples)``, no Python
loop over designs), what decides whether a knee can be fitted:

* **stability** — the offset α of the knee's instant centre of rotation (ICR)
  from the TKA line (posterior positive = stable) and the ICR's height, over
  the flexion range, summarised at 0°, 5°, 10° and 15° (the stance range);
* **voluntary control** — Radcliffe's zone: the heel-contact load line (heel →
  hip) and the push-off line (toe → hip), each moved at the hip by the hip
  moment the amputee can apply over the body weight; the ICR's signed margin to
  the zone at each flexion;
* **the gait's load lines** — at each stance sample of a gait trajectory
  (``gait``), the ICR's offset from the load line (foot contact → hip) at the
  sample's knee flexion: the targets of ``objective = "gait"``
  (``mechsynth run knee --targets gait``), built from the knee-flexion curve
  instead of Radcliffe's six polode points (:func:`_stance_load_lines`);
* **toe clearance** — the hip-to-toe distance over flexion against a
  single-axis knee at the same alignment (the *shortening gain*), and the
  minimum toe clearance in swing for a hip/knee trajectory the user gives;
* **flexion range** — where the linkage stops assembling, a transmission angle
  leaves its bound or the flexion stops increasing (a dead point), and whether
  the flexions of walking, stairs, sitting and kneeling are reached;
* **envelope** — bounding box (and, in the report, convex hull) of every joint
  over the flexion in the shank frame, the height above and below the
  alignment reference point, and whether it fits a user rectangle or polygon;
* **ISO 10328 reference** — the effective knee centre (the ICR in full
  extension) and its lever arm to a load line (reported, not a structural test).

The leg and its frames
----------------------
Everything is measured in the *shank frame*, the frame of the link that
carries the foot (``shank_link``; for seed 000 the ground link A–D, "the tibia"):
if the shank is not the description's ground, every point is carried into the
shank's pose at full extension.  The *thigh* is the link that carries the hip
(``thigh_link``; seed 000's link E–G, "E y G definen el muslo", section 3.5.6).
Flexion φ is the rotation of the thigh relative to the shank since full
extension, times ``flexion_sign`` (seed 000: θ6 = angle(G − E) grows from 0° to
65°, so +1).

``proximal_deg`` is the direction of the shank's long axis (ankle → knee) in the
shank frame at full extension (seed 000: "the leg has the direction of the Y
axis", 90°).  The anterior direction is not a convention: in knee flexion the
hip moves posteriorly relative to the shank, so the anterior unit vector is
the proximal one turned by ``−flexion_sign·90°`` (seed 000: +x).  Coordinates
called *anatomical* are (anterior, proximal) components relative to the knee
reference point K.

The knee reference point K (``knee_reference``): ``"shank"`` (default: the mean
of the shank link's joints at full extension; seed 000: the midpoint of the
pivots A and D), a joint's name, or a point ``[x, y]`` of the shank frame.  The
TKA line (trochanter–knee–ankle) in full extension runs along the proximal axis
through ``T0 = K + alignment_offset_mm·anterior``: a positive offset sets the
knee behind the line (more stable).  The hip lies on it ``thigh_mm`` above the
knee level, the ankle ``shank_mm`` below; the sole is ``ankle_height_mm`` below
the ankle, perpendicular to the axis (the foot is rigid on the shank, as a
prosthetic foot without ankle motion), the heel ``heel_mm`` behind the ankle and
the toe ``foot_mm`` in front of the heel.  The hip moves with the thigh link.

Normative numbers and their sources
-----------------------------------
* Segment lengths (default; every one a setting): de Leva P. (1996), Adjustments
  to Zatsiorsky–Seluyanov's segment inertia parameters, J. Biomech. 29(9):
  1223–1230, Table 1, male sample (stature 1741 mm, mass 73.0 kg): thigh (hip
  joint centre – knee joint centre) 422.2 mm = 0.2425 H, shank (knee – lateral
  malleolus) 434.0 mm = 0.2493 H, foot (heel – tip of the longest toe)
  258.1 mm = 0.1482 H.  The defaults ``body_height_mm = 1741`` and
  ``body_mass_kg = 73`` are that sample's means.
* Ankle height 0.039 H: the segment-length figure of Winter D. A., Biomechanics
  and Motor Control of Human Movement (Wiley), Fig. 4.1, after Drillis R. and
  Contini R. (1966).
* Heel 0.25 × foot length behind the ankle: **an assumption of mechsynth**, no
  source; measure it for the patient's foot.
* Hip moment 20 N·m: **an assumption of mechsynth**, no source; the voluntary
  hip moment differs widely between amputees: set it for the patient.
* Zone of voluntary control: Radcliffe C. W. (1977), The Knud Jansen lecture:
  above-knee prosthetics, Prosthet. Orthot. Int. 1(3): 146–160 (seed 000's
  Figure 3): the heel-contact and push-off load lines through the hip, moved by
  the hip moment over the body weight (the moment arm ``M/(m·g)``,
  g = 9.80665 m/s²).  The construction here is that statics read literally (a
  load line through the heel whose moment arm about the hip is M/W, on the
  anterior side; through the toe, on the posterior side); Radcliffe's own
  figure is not reproduced from its pixels.
* Activity flexions (walking 65°, stairs 90°, sitting 115°, kneeling 140°): the
  figures issue 12 asks for ("walking ≈ 60–65°, stairs ≈ 90°, sitting ≈ 110–115°,
  kneeling ≈ 140°"), the upper end of each.  For comparison (not used): Laubenthal
  K. N., Smidt G. L., Kettelkamp D. B. (1972), A quantitative analysis of knee
  motion during activities of daily living, Phys. Ther. 52(1): 34–43, as it is
  commonly cited: level walking ≈ 67°, stairs ≈ 83–90°, sitting down ≈ 93°.
* Transmission angle bound [45°, 135°]: seed 000 eq. 6 (section 3.5.3, after
  Pantoja-García et al. 2017).
* Swing flexion 60° (where the shortening gain is summarised): peak knee
  flexion in swing, the lower end of issue 12's walking figure.
* Normative gait: ``suite.gait = "schwartz2008"`` is the mean free-speed
  trajectory of Schwartz, Rozumalski & Trost (2008), J. Biomech. 41(8):
  1639–1650, at 2 % steps (typically developing children; the table, how it
  was read and its limits are in :mod:`~mechsynth.problems.gait_data`); toe-off
  at 60 % (Perry 1992).  A trajectory the user gives (a table with its
  ``source``) replaces it.
* Load lines through the ICR: Radcliffe (1994) as seed 000 cites him (its
  section 1: "the load lines of the foot's support force must pass through the
  instant centre" of the coupler relative to the fixed link; the seed's
  reference list does not give the work, commonly cited as Radcliffe C. W.
  (1994), Four-bar linkage prosthetic knee mechanisms: kinematics, alignment
  and prescription criteria, Prosthet. Orthot. Int. 18(3): 159–173).  The
  contact rule (a rigid foot bears on its heel, then its toe) and the load line
  through the hip (as in the zone, with no hip moment) are mechsynth's reading,
  :func:`_stance_load_lines`; ``gait_margin_mm`` asks for the ICR that far
  posterior of each line instead of on it.
* ISO 10328 (structural testing of lower-limb prostheses): its test load lines'
  offsets are **not** typed in (the standard's text is not at hand).  The
  effective knee centre is read kinematically as the ICR in full extension, and
  its lever arm is measured to a load line given by anterior offsets from the
  TKA line at the knee and ankle levels (``load_line_offsets_mm``, default the
  TKA line itself).

How a flexion curve is computed
-------------------------------
From full extension (input ``q_ext``; seed 000: θ2¹) the input is stepped in the
direction in which flexion grows (seed 000: the stroke's direction) over
``input_samples`` steps of one turn (a slider: of its input range).  The motion
is valid while every dyad assembles, every RRR transmission angle lies within
its bound, the flexion grows and stays below ``flexion_cap_deg``; the boundary
is refined by bisection (14 steps, on the joints' velocities for a dead point).
That is the **maximum flexion** and its cause.  The uniform flexion grid (every
``flexion_step_deg``) is mapped to inputs by interpolation on the valid samples
and one Newton step on dφ/dq (closed-form velocities), so each grid value is
met to ~1e-9 rad; 0° is exactly ``q_ext``.  Beyond the maximum flexion a grid
column is NaN.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.compile import Motion, Program

__all__ = [
    "ACTIVITIES_DEG",
    "FOOT_RATIO",
    "GAIT_TERMS",
    "LIMITS",
    "NORMATIVE_GAITS",
    "OBJECTIVE_TERMS",
    "SHANK_RATIO",
    "SUITE_CONSTRAINTS",
    "TERM_CONSTRAINTS",
    "TERM_DISPLAY",
    "THIGH_RATIO",
    "Envelope",
    "GaitTrajectory",
    "KneeSuiteSettings",
    "SuiteResult",
    "knee_suite",
    "swing_toe_clearance",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
TWO_PI = 2.0 * math.pi
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore", "under": "ignore"}

#: de Leva (1996) Table 1, male: segment length / stature (thigh 422.2, shank
#: 434.0, foot 258.1 mm for a stature of 1741 mm).
THIGH_RATIO = 0.2425
SHANK_RATIO = 0.2493
FOOT_RATIO = 0.1482
#: de Leva (1996) Table 1, male sample means: stature (mm) and mass (kg).
DE_LEVA_STATURE_MM = 1741.0
DE_LEVA_MASS_KG = 73.0
#: Winter, Biomechanics and Motor Control of Human Movement, Fig. 4.1 (after
#: Drillis & Contini 1966): ankle height / stature.
ANKLE_HEIGHT_RATIO = 0.039
#: heel behind the ankle / foot length: an assumption of mechsynth (no source).
HEEL_FRACTION = 0.25
#: voluntary hip moment (N·m): an assumption of mechsynth (no source).
HIP_MOMENT_NM = 20.0
#: standard gravity (m/s²).
GRAVITY = 9.80665
#: the flexions issue 12 asks to check (deg; upper end of each of its ranges).
ACTIVITIES_DEG: dict[str, float] = {"walking": 65.0, "stairs": 90.0, "sitting": 115.0,
                                    "kneeling": 140.0}
#: seed 000 eq. 6's transmission-angle bound (deg).
TRANSMISSION_BOUND_DEG = (45.0, 135.0)
#: why the flexion stops, by code of :attr:`SuiteResult.limit`.
LIMITS = ("not assembled in extension", "assembly", "dead point", "flexion cap",
          "input range")

#: objective terms of :class:`~mechsynth.problems.knee.KneeProblem` (all minimised).
OBJECTIVE_TERMS: dict[str, str] = {
    "polode": "sum of squared ICR distances to the polode targets (mm^2), seed 000",
    "stability": "-(least ICR offset alpha over the stability range) (mm)",
    "zone": "-(least voluntary-control margin over the zone range) (mm)",
    "flexion": "-(maximum flexion) (deg)",
    "clearance": "-(shortening gain at the swing flexion) (mm)",
    "toe_clearance": "-(minimum toe clearance in swing) (mm), needs a gait trajectory",
    "height": "system height of the envelope, above plus below the reference (mm)",
    "gait": "RMS of the ICR's offset from the stance load lines of suite.gait, less "
            "suite.gait_margin_mm (mm), Radcliffe 1994; needs a gait trajectory",
}

#: the objective terms that need a gait trajectory (``suite.gait``)
GAIT_TERMS = ("toe_clearance", "gait")

#: how a designer reads each objective term: (label, unit, sign, better); the value
#: shown is ``sign × term`` (``polode``: the RMS distance, sqrt(term / points)).
TERM_DISPLAY: dict[str, tuple[str, str, float, str]] = {
    "polode": ("polode RMS", "mm", 1.0, "lower"),
    "stability": ("least alpha, stance", "mm", -1.0, "higher"),
    "zone": ("least zone margin", "mm", -1.0, "higher"),
    "flexion": ("maximum flexion", "deg", -1.0, "higher"),
    "clearance": ("shortening gain at swing", "mm", -1.0, "higher"),
    "toe_clearance": ("least toe clearance, swing", "mm", -1.0, "higher"),
    "height": ("system height", "mm", 1.0, "lower"),
    "gait": ("gait load-line RMS", "mm", 1.0, "lower"),
}

#: normative gait trajectories shipped with mechsynth (``suite.gait = NAME``).
NORMATIVE_GAITS = ("schwartz2008",)

#: knee-suite constraint settings of :class:`~mechsynth.problems.knee.KneeProblem`.
SUITE_CONSTRAINTS: dict[str, str] = {
    "alpha_min_mm": "alpha >= this (mm, posterior) over suite.stability_range_deg",
    "zone_margin_min_mm": "voluntary-control margin >= this (mm) over suite.zone_range_deg",
    "flexion_min_deg": "maximum flexion >= this (deg)",
    "clearance_gain_min_mm": "shortening gain at the swing flexion >= this (mm)",
    "toe_clearance_min_mm": "minimum toe clearance in swing >= this (mm); needs suite.gait",
    "gait_rms_max_mm": "RMS offset of the ICR from the stance load lines of suite.gait <= "
                       "this (mm)",
    "envelope": "true: every joint inside suite.envelope over the flexion",
}


#: the suite constraint that bounds each objective term from below (in the value a
#: designer reads, ``TERM_DISPLAY``: a term's shown value >= the setting); ``polode`` and
#: ``height`` have none.
TERM_CONSTRAINTS: dict[str, str] = {
    "stability": "alpha_min_mm",
    "zone": "zone_margin_min_mm",
    "flexion": "flexion_min_deg",
    "clearance": "clearance_gain_min_mm",
    "toe_clearance": "toe_clearance_min_mm",
}


class SuiteError(ValueError):
    """A knee-suite setting is invalid (one message: which, what was found, what is allowed)."""


# ------------------------------------------------------------------ settings
def _num(where: str, key: str, v: Any, *, positive: bool = False, nonneg: bool = False,
         lo: float | None = None, hi: float | None = None) -> float:
    allowed = ("a positive number" if positive else "a number >= 0" if nonneg
               else "a finite number")
    if lo is not None and hi is not None:
        allowed = f"a number in [{lo:g}, {hi:g}]"
    if isinstance(v, bool | np.bool_) or not isinstance(v, int | float | np.integer | np.floating):
        raise SuiteError(f"{where}: '{key}' must be {allowed}, got {v!r}")
    f = float(v)
    bad = (not math.isfinite(f) or (positive and f <= 0.0) or (nonneg and f < 0.0)
           or (lo is not None and f < lo) or (hi is not None and f > hi) or abs(f) > 1e6)
    if bad:
        raise SuiteError(f"{where}: '{key}' must be {allowed}, got {v!r}")
    return f


def _pair(where: str, key: str, v: Any, *, lo: float, hi: float) -> tuple[float, float]:
    ok = isinstance(v, Sequence) and not isinstance(v, str) and len(v) == 2
    if ok:
        try:
            a, b = (_num(where, key, e, lo=lo, hi=hi) for e in v)
        except SuiteError:
            ok = False
        else:
            ok = a < b
    if not ok:
        raise SuiteError(f"{where}: '{key}' must be [from, to] with {lo:g} <= from < to <= "
                         f"{hi:g}, got {v!r}")
    return (a, b)


def _floats(where: str, key: str, v: Any, n_min: int = 1) -> FloatArray:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        a = np.empty(0)
    if a.ndim != 1 or a.size < n_min or not np.all(np.isfinite(a)) or isinstance(v, str):
        raise SuiteError(f"{where}: '{key}' must be a list of at least {n_min} finite "
                         f"numbers, got {v!r}")
    return a


@dataclass(frozen=True)
class GaitTrajectory:
    """A hip/knee trajectory over the gait cycle, given by the user with its source.

    Attributes
    ----------
    cycle_pct : ndarray
        Gait cycle (%), strictly increasing within [0, 100].
    hip_flexion_deg, knee_flexion_deg : ndarray
        Hip flexion (thigh forward of vertical, deg) and knee flexion (deg) at
        each sample.
    swing_from_pct : float
        Where swing starts (toe-off, %); the minimum toe clearance is taken over
        the samples from it on.
    hip_height_mm : ndarray or None
        Height of the hip above the floor at each sample; None: the standing hip
        height of the leg (sole to hip in full extension).
    source : str
        Where the numbers come from (required: the report shows it).
    """

    cycle_pct: FloatArray
    hip_flexion_deg: FloatArray
    knee_flexion_deg: FloatArray
    swing_from_pct: float
    source: str
    hip_height_mm: FloatArray | None = None
    #: the name of a normative trajectory (:meth:`normative`), None for the user's own
    name: str | None = None

    KEYS = ("cycle_pct", "hip_flexion_deg", "knee_flexion_deg", "swing_from_pct",
            "hip_height_mm", "source")

    @classmethod
    def from_mapping(cls, m: Any, where: str) -> GaitTrajectory:
        """Validated from a mapping (the ``gait`` table of the suite settings)."""
        if isinstance(m, GaitTrajectory):
            return m
        if isinstance(m, str) and m in NORMATIVE_GAITS:
            return cls.normative(m)
        if not isinstance(m, Mapping):
            raise SuiteError(f"{where}: 'gait' must be a table with {', '.join(cls.KEYS)} "
                             f"or a normative trajectory ({', '.join(NORMATIVE_GAITS)}), "
                             f"got {m!r}")
        unknown = [k for k in m if k not in cls.KEYS]
        if unknown:
            raise SuiteError(f"{where}: 'gait' has unknown key {unknown[0]!r}; allowed: "
                             f"{', '.join(cls.KEYS)}")
        for k in ("cycle_pct", "hip_flexion_deg", "knee_flexion_deg", "source"):
            if k not in m:
                raise SuiteError(f"{where}: 'gait' needs '{k}' (keys: {', '.join(cls.KEYS)})")
        w = f"{where}: gait"
        pct = _floats(w, "cycle_pct", m["cycle_pct"], 2)
        if np.any(np.diff(pct) <= 0) or pct[0] < 0.0 or pct[-1] > 100.0:
            raise SuiteError(f"{w}: 'cycle_pct' must increase strictly within [0, 100], "
                             f"got {m['cycle_pct']!r}")
        arrays = {}
        for k in ("hip_flexion_deg", "knee_flexion_deg", "hip_height_mm"):
            if k not in m:
                continue
            a = _floats(w, k, m[k], 2)
            if a.size != pct.size:
                raise SuiteError(f"{w}: '{k}' has {a.size} values, 'cycle_pct' {pct.size}; "
                                 "allowed: one value per sample")
            arrays[k] = a
        if np.any(arrays["knee_flexion_deg"] < -30.0) or np.any(
                arrays["knee_flexion_deg"] > 180.0):
            raise SuiteError(f"{w}: 'knee_flexion_deg' must lie within [-30, 180] deg")
        if "hip_height_mm" in arrays and np.any(arrays["hip_height_mm"] <= 0.0):
            raise SuiteError(f"{w}: 'hip_height_mm' must be positive (mm)")
        src = m["source"]
        if not isinstance(src, str) or not src.strip():
            raise SuiteError(f"{w}: 'source' must name where the trajectory comes from, "
                             f"got {src!r}")
        swing = _num(w, "swing_from_pct", m.get("swing_from_pct", 60.0), lo=0.0, hi=100.0)
        if not np.any(pct >= swing):
            raise SuiteError(f"{w}: no sample at or after swing_from_pct = {swing:g} %")
        return cls(pct, arrays["hip_flexion_deg"], arrays["knee_flexion_deg"], swing,
                   src.strip(), arrays.get("hip_height_mm"))

    @classmethod
    def normative(cls, name: str = "schwartz2008") -> GaitTrajectory:
        """A normative trajectory shipped with mechsynth, by name (:data:`NORMATIVE_GAITS`).

        ``"schwartz2008"``: the means of Schwartz, Rozumalski & Trost (2008) at free
        speed (:mod:`~mechsynth.problems.gait_data`, where the source, the
        reading of the table and its limits are stated): the thigh's inclination
        is hip flexion minus anterior pelvic tilt, swing starts at 60 %.
        """
        if name not in NORMATIVE_GAITS:
            raise SuiteError(f"unknown normative gait {name!r}; allowed: "
                             f"{', '.join(NORMATIVE_GAITS)}")
        from .gait_data import SCHWARTZ2008_SOURCE, TOE_OFF_PCT, schwartz2008

        t = schwartz2008()
        return cls(t["cycle_pct"], t["thigh_deg"], t["knee_flexion_deg"], TOE_OFF_PCT,
                   SCHWARTZ2008_SOURCE, None, name)

    def to_dict(self) -> dict[str, Any] | str:
        """JSON-able: a normative trajectory's name, else the table."""
        if self.name is not None:
            return self.name
        d: dict[str, Any] = {"cycle_pct": self.cycle_pct.tolist(),
                             "hip_flexion_deg": self.hip_flexion_deg.tolist(),
                             "knee_flexion_deg": self.knee_flexion_deg.tolist(),
                             "swing_from_pct": self.swing_from_pct, "source": self.source}
        if self.hip_height_mm is not None:
            d["hip_height_mm"] = self.hip_height_mm.tolist()
        return d


@dataclass(frozen=True)
class Envelope:
    """A user envelope in anatomical coordinates (anterior, proximal) about K (mm).

    ``kind`` is ``"rectangle"`` (``points`` = the corners [a_min, p_min],
    [a_max, p_max]) or ``"polygon"`` (its vertices, in order).
    """

    kind: str
    points: FloatArray

    @classmethod
    def from_mapping(cls, m: Any, where: str) -> Envelope:
        if isinstance(m, Envelope):
            return m
        allowed = ("{rectangle = {anterior = [min, max], proximal = [min, max]}} or "
                   "{polygon = [[anterior, proximal], ...]} (mm about the knee reference)")
        if not isinstance(m, Mapping) or len(m) != 1 or next(iter(m)) not in (
                "rectangle", "polygon"):
            raise SuiteError(f"{where}: 'envelope' must be {allowed}, got {m!r}")
        kind, v = next(iter(m.items()))
        w = f"{where}: envelope"
        if kind == "rectangle":
            if not isinstance(v, Mapping) or set(v) != {"anterior", "proximal"}:
                raise SuiteError(f"{w}: 'rectangle' must be {{anterior = [min, max], proximal "
                                 f"= [min, max]}} (mm), got {v!r}")
            a0, a1 = _pair(w, "anterior", v["anterior"], lo=-1e4, hi=1e4)
            p0, p1 = _pair(w, "proximal", v["proximal"], lo=-1e4, hi=1e4)
            return cls("rectangle", np.array([[a0, p0], [a1, p1]]))
        try:
            pts = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            pts = np.empty((0, 2))
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.all(
                np.isfinite(pts)):
            raise SuiteError(f"{w}: 'polygon' must be at least three [anterior, proximal] "
                             f"points (mm), got {v!r}")
        area = 0.5 * np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1)
                            * pts[:, 1])
        if abs(area) <= 0.0:
            raise SuiteError(f"{w}: 'polygon' has no area")
        return cls("polygon", pts)

    @property
    def polygon(self) -> FloatArray:
        """The vertices (a rectangle's four corners, counter-clockwise)."""
        if self.kind == "rectangle":
            (a0, p0), (a1, p1) = self.points
            return np.array([[a0, p0], [a1, p0], [a1, p1], [a0, p1]])
        return self.points

    def to_dict(self) -> dict[str, Any]:
        if self.kind == "rectangle":
            (a0, p0), (a1, p1) = self.points.tolist()
            return {"rectangle": {"anterior": [a0, a1], "proximal": [p0, p1]}}
        return {"polygon": self.points.tolist()}

    def signed_distance(self, a: FloatArray, p: FloatArray) -> FloatArray:
        """Distance of points (a, p) from the envelope's boundary, positive outside (mm)."""
        if self.kind == "rectangle":
            (a0, p0), (a1, p1) = self.points
            return np.maximum(np.maximum(a0 - a, a - a1), np.maximum(p0 - p, p - p1))
        poly = self.points
        inside = np.zeros(np.shape(a), dtype=bool)
        dist = np.full(np.shape(a), np.inf)
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
            ex, ey = xb - xa, yb - ya
            t = np.clip(((a - xa) * ex + (p - ya) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
            dist = np.minimum(dist, np.hypot(a - xa - t * ex, p - ya - t * ey))
            crosses = (ya > p) != (yb > p)
            with np.errstate(**_QUIET):
                xint = xa + (p - ya) * ex / np.where(ey == 0.0, np.inf, ey)
            inside ^= crosses & (a < xint)
        return np.where(inside, -dist, dist)


@dataclass(frozen=True)
class KneeSuiteSettings:
    """The leg, the alignment and the metrics' settings (mm, deg, kg, N·m by name).

    Every length left ``None`` takes its anthropometric default from
    ``body_height_mm`` (module docstring: de Leva 1996, Winter); read the resolved
    values from :attr:`thigh`, :attr:`shank`, :attr:`foot`, :attr:`ankle_height`
    and :attr:`heel`.  Build from a mapping (a problem file's ``suite`` table)
    with :meth:`from_mapping`, which validates every key.
    """

    body_height_mm: float = DE_LEVA_STATURE_MM
    body_mass_kg: float = DE_LEVA_MASS_KG
    thigh_mm: float | None = None
    shank_mm: float | None = None
    foot_mm: float | None = None
    ankle_height_mm: float | None = None
    heel_mm: float | None = None
    alignment_offset_mm: float = 0.0
    hip_moment_Nm: float = HIP_MOMENT_NM
    proximal_deg: float = 90.0
    knee_reference: str | tuple[float, float] = "shank"
    thigh_link: str = "thigh"
    shank_link: str = "ground"
    flexion_sign: int = 1
    flexion_step_deg: float = 1.0
    flexion_cap_deg: float = 180.0
    input_samples: int = 360
    transmission_bound_deg: tuple[float, float] | None = TRANSMISSION_BOUND_DEG
    stance_deg: tuple[float, ...] = (0.0, 5.0, 10.0, 15.0)
    icr_path_deg: float = 20.0
    activities_deg: dict[str, float] = field(default_factory=lambda: dict(ACTIVITIES_DEG))
    swing_flexion_deg: float = 60.0
    stability_range_deg: tuple[float, float] = (0.0, 5.0)
    zone_range_deg: tuple[float, float] = (0.0, 15.0)
    envelope: Envelope | None = None
    envelope_flexion_deg: float | None = None
    load_line_offsets_mm: tuple[float, float] = (0.0, 0.0)
    gait: GaitTrajectory | None = None
    gait_margin_mm: float = 0.0

    # ------------------------------------------------------------ resolved
    @property
    def thigh(self) -> float:
        """Thigh length (mm): hip to knee level along the TKA line."""
        return self.thigh_mm if self.thigh_mm is not None else THIGH_RATIO * self.body_height_mm

    @property
    def shank(self) -> float:
        """Shank length (mm): knee level to the ankle."""
        return self.shank_mm if self.shank_mm is not None else SHANK_RATIO * self.body_height_mm

    @property
    def foot(self) -> float:
        """Foot length (mm): heel to toe."""
        return self.foot_mm if self.foot_mm is not None else FOOT_RATIO * self.body_height_mm

    @property
    def ankle_height(self) -> float:
        """Ankle above the sole (mm)."""
        return (self.ankle_height_mm if self.ankle_height_mm is not None
                else ANKLE_HEIGHT_RATIO * self.body_height_mm)

    @property
    def heel(self) -> float:
        """Heel behind the ankle (mm)."""
        return self.heel_mm if self.heel_mm is not None else HEEL_FRACTION * self.foot

    @property
    def moment_arm(self) -> float:
        """Hip moment over body weight (mm): how far the load lines move at the hip."""
        return 1000.0 * self.hip_moment_Nm / (self.body_mass_kg * GRAVITY)

    # --------------------------------------------------------------- build
    @classmethod
    def from_mapping(cls, m: Mapping[str, Any] | None, *, where: str = "knee: setting 'suite'",
                     **defaults: Any) -> KneeSuiteSettings:
        """Validated settings from a mapping (keys as the attributes), over ``defaults``.

        Raises
        ------
        SuiteError
            One message per defect: the key, what was found, what is allowed.
        """
        base = cls(**defaults)
        if m is None:
            return base
        if isinstance(m, KneeSuiteSettings):
            return m
        if not isinstance(m, Mapping):
            raise SuiteError(f"{where} must be a table of settings, got {m!r}")
        names = [f.name for f in fields(cls)]
        unknown = [k for k in m if k not in names]
        if unknown:
            raise SuiteError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(names)}")
        out: dict[str, Any] = {}
        for k, v in m.items():
            out[k] = cls._check(where, k, v)
        s = replace(base, **out)
        if s.envelope_flexion_deg is not None and s.envelope_flexion_deg > s.flexion_cap_deg:
            raise SuiteError(f"{where}: 'envelope_flexion_deg' ({s.envelope_flexion_deg:g}) "
                             f"exceeds 'flexion_cap_deg' ({s.flexion_cap_deg:g})")
        for key in ("stability_range_deg", "zone_range_deg"):
            if getattr(s, key)[1] > s.flexion_cap_deg:
                raise SuiteError(f"{where}: '{key}' ends beyond 'flexion_cap_deg' "
                                 f"({s.flexion_cap_deg:g})")
        return s

    @staticmethod
    def _check(where: str, k: str, v: Any) -> Any:
        if k in ("body_height_mm", "body_mass_kg", "thigh_mm", "shank_mm", "foot_mm",
                 "ankle_height_mm"):
            if v is None and k not in ("body_height_mm", "body_mass_kg"):
                return None
            return _num(where, k, v, positive=True)
        if k in ("heel_mm", "hip_moment_Nm"):
            return None if (v is None and k == "heel_mm") else _num(where, k, v, nonneg=True)
        if k in ("alignment_offset_mm", "gait_margin_mm"):
            return _num(where, k, v, lo=-500.0, hi=500.0)
        if k == "proximal_deg":
            return _num(where, k, v, lo=-360.0, hi=360.0)
        if k == "knee_reference":
            if isinstance(v, str) and v.strip():
                return v
            if isinstance(v, Sequence) and not isinstance(v, str) and len(v) == 2:
                return tuple(_num(where, k, e) for e in v)
            raise SuiteError(f"{where}: 'knee_reference' must be 'shank', a joint's name or a "
                             f"point [x, y] (mm), got {v!r}")
        if k in ("thigh_link", "shank_link"):
            if not isinstance(v, str) or not v.strip():
                raise SuiteError(f"{where}: '{k}' must be a link's name, got {v!r}")
            return v
        if k == "flexion_sign":
            if isinstance(v, bool) or v not in (1, -1):
                raise SuiteError(f"{where}: 'flexion_sign' must be +1 or -1, got {v!r}")
            return int(v)
        if k == "flexion_step_deg":
            return _num(where, k, v, lo=0.05, hi=10.0)
        if k == "flexion_cap_deg":
            return _num(where, k, v, lo=10.0, hi=180.0)
        if k == "input_samples":
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 36 <= v <= 7200:
                raise SuiteError(f"{where}: 'input_samples' must be an integer in [36, 7200], "
                                 f"got {v!r}")
            return int(v)
        if k == "transmission_bound_deg":
            if v is None or v is False:
                return None
            return _pair(where, k, v, lo=0.0, hi=180.0)
        if k == "stance_deg":
            a = _floats(where, k, v)
            if np.any(a < 0) or np.any(a > 180) or np.any(np.diff(a) <= 0):
                raise SuiteError(f"{where}: 'stance_deg' must be increasing flexions in "
                                 f"[0, 180] deg, got {v!r}")
            return tuple(float(e) for e in a)
        if k in ("icr_path_deg", "swing_flexion_deg"):
            return _num(where, k, v, lo=0.0, hi=180.0)
        if k == "envelope_flexion_deg":
            return None if v is None else _num(where, k, v, lo=0.0, hi=180.0)
        if k in ("stability_range_deg", "zone_range_deg"):
            return _pair(where, k, v, lo=0.0, hi=180.0)
        if k == "activities_deg":
            if not isinstance(v, Mapping) or not v:
                raise SuiteError(f"{where}: 'activities_deg' must be a table {{name = flexion "
                                 f"deg}}, got {v!r}")
            return {str(n): _num(where, f"activities_deg.{n}", e, lo=0.0, hi=180.0)
                    for n, e in v.items()}
        if k == "envelope":
            return None if v is None else Envelope.from_mapping(v, where)
        if k == "load_line_offsets_mm":
            if not (isinstance(v, Sequence) and not isinstance(v, str) and len(v) == 2):
                raise SuiteError(f"{where}: 'load_line_offsets_mm' must be [at knee level, at "
                                 f"ankle level] (mm anterior of the TKA line), got {v!r}")
            return tuple(_num(where, k, e, lo=-500.0, hi=500.0) for e in v)
        if k == "gait":
            return None if v is None else GaitTrajectory.from_mapping(v, where)
        raise SuiteError(f"{where}: unknown key {k!r}")  # pragma: no cover - guarded above

    def to_dict(self) -> dict[str, Any]:
        """JSON-able, with the resolved lengths (``from_mapping`` of it rebuilds it)."""
        d: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, Envelope | GaitTrajectory):
                v = v.to_dict()
            elif isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, dict):
                v = dict(v)
            d[f.name] = v
        d.update(thigh_mm=self.thigh, shank_mm=self.shank, foot_mm=self.foot,
                 ankle_height_mm=self.ankle_height, heel_mm=self.heel)
        return d


# ------------------------------------------------------------------ results
@dataclass
class SuiteResult:
    """The suite's metrics of a population: curves ``(n, J)`` over :attr:`flexion_deg`.

    Complex arrays are points ``x + j·y`` of the shank frame (mm).  Columns beyond
    a design's maximum flexion are NaN.
    """

    settings: KneeSuiteSettings
    flexion_deg: FloatArray  #: (J,) the flexion grid
    valid: NDArray[np.bool_]  #: (n, J)
    max_flexion_deg: FloatArray  #: (n,)
    limit: NDArray[np.int64]  #: (n,) index into :data:`LIMITS`
    limit_joint: list[str]  #: (n,) the placement whose assembly stops it
    direction: FloatArray  #: (n,) the input's direction of flexion (+1 / -1)
    transmission_flexion_deg: FloatArray  #: (n,) flexion with every RRR angle in its bound
    transmission_joint: list[str]  #: (n,) the RRR joint whose angle leaves its bound first
    knee_ref: ComplexArray  #: (n,) K
    anterior: complex
    proximal: complex
    tka: ComplexArray  #: (n,) T0, the TKA line's point at the knee level
    hip0: ComplexArray
    ankle: ComplexArray
    heel: ComplexArray
    toe: ComplexArray
    icr: ComplexArray  #: (n, J)
    alpha: FloatArray  #: (n, J) posterior offset of the ICR from the TKA line (mm)
    height: FloatArray  #: (n, J) ICR above K along the proximal axis (mm)
    hip: ComplexArray  #: (n, J)
    heel_margin: FloatArray  #: (n, J) ICR posterior of the heel-contact line (mm)
    toe_margin: FloatArray  #: (n, J) ICR anterior of the push-off line (mm)
    zone_margin: FloatArray  #: (n, J) min of the two: > 0 inside the zone
    hip_toe: FloatArray  #: (n, J)
    hip_toe_single: FloatArray  #: (n, J) single-axis knee at K
    gain: FloatArray  #: (n, J) hip_toe_single - hip_toe
    thigh_origin: ComplexArray  #: (n, J) the thigh link's first joint
    env_box: FloatArray  #: (n, 4) anterior min, max, proximal min, max (about K)
    env_fit: FloatArray  #: (n,) largest signed distance outside the user envelope (mm)
    iso_centre: ComplexArray  #: (n,) the ICR in extension
    iso_lever: FloatArray  #: (n,) its posterior distance from the load line (mm)
    joints: dict[str, ComplexArray] | None = None  #: (n, J) every joint, when kept
    toe_clearance_min: FloatArray | None = None  #: (n,)
    toe_clearance_single_min: FloatArray | None = None  #: (n,)
    toe_clearance: FloatArray | None = None  #: (n, T) over the trajectory
    toe_clearance_single: FloatArray | None = None  #: (n, T)
    #: the stance samples of the gait (S,) and the ICR against their load lines
    #: (:func:`_stance_load_lines`), when ``settings.gait`` is set
    gait_cycle_pct: FloatArray | None = None  #: (S,)
    gait_flexion_deg: FloatArray | None = None  #: (S,)
    gait_heel_contact: NDArray[np.bool_] | None = None  #: (S,) heel (True) or toe on the floor
    gait_icr: ComplexArray | None = None  #: (n, S)
    gait_hip: ComplexArray | None = None  #: (n, S)
    gait_offset: FloatArray | None = None  #: (n, S) ICR posterior of the load line (mm)
    gait_rms: FloatArray | None = None  #: (n,) RMS of gait_offset - gait_margin_mm (mm)

    @property
    def n(self) -> int:
        return int(self.max_flexion_deg.shape[0])

    def at(self, curve: FloatArray, deg: float) -> FloatArray:
        """A curve (n, J) at flexion ``deg`` (linear between grid points), NaN beyond reach
        (and beyond a grid computed only part of the way, ``knee_suite(upto_deg=…)``)."""
        step = float(self.flexion_deg[1] - self.flexion_deg[0])
        u = deg / step
        if u > self.flexion_deg.size - 1 + 1e-9:
            return np.full(curve.shape[0], np.nan)
        i = int(min(math.floor(u + 1e-9), self.flexion_deg.size - 1))
        t = u - i
        if t <= 1e-9 or i + 1 >= self.flexion_deg.size:
            return curve[:, i].copy()
        return (1.0 - t) * curve[:, i] + t * curve[:, i + 1]

    def least(self, curve: FloatArray, lo: float, hi: float) -> FloatArray:
        """Smallest value of a curve over [lo, hi] deg (grid points and both ends); NaN
        where the range is not reached."""
        f = self.flexion_deg
        inner = (f > lo + 1e-9) & (f < hi - 1e-9)
        with np.errstate(**_QUIET):
            ends = np.minimum(self.at(curve, lo), self.at(curve, hi))
            if inner.any():
                part = curve[:, inner]
                ends = np.minimum(ends, np.where(np.isnan(part), -np.inf, part).min(axis=1))
            return np.where(np.isfinite(ends), ends, np.nan)

    def stability(self) -> FloatArray:
        """Least α over ``stability_range_deg`` (mm)."""
        return self.least(self.alpha, *self.settings.stability_range_deg)

    def zone(self) -> FloatArray:
        """Least voluntary-control margin over ``zone_range_deg`` (mm)."""
        return self.least(self.zone_margin, *self.settings.zone_range_deg)

    def clearance_gain(self) -> FloatArray:
        """Shortening gain at ``swing_flexion_deg`` (mm)."""
        return self.at(self.gain, self.settings.swing_flexion_deg)

    def system_height(self) -> FloatArray:
        """Envelope height: above plus below the reference point (mm)."""
        return self.env_box[:, 3] - self.env_box[:, 2]

    def summary(self) -> dict[str, FloatArray]:
        """Scalar metrics per design (n,), named with their unit."""
        s = self.settings
        out: dict[str, FloatArray] = {}
        for d in s.stance_deg:
            tag = f"{d:g}"
            out[f"alpha_{tag}_mm"] = self.at(self.alpha, d)
            out[f"icr_height_{tag}_mm"] = self.at(self.height, d)
            out[f"zone_margin_{tag}_mm"] = self.at(self.zone_margin, d)
        out["stability_mm"] = self.stability()
        out["zone_min_mm"] = self.zone()
        out["max_flexion_deg"] = self.max_flexion_deg
        out["transmission_flexion_deg"] = self.transmission_flexion_deg
        out["clearance_gain_mm"] = self.clearance_gain()
        with np.errstate(**_QUIET):
            g = np.where(self.valid, self.gain, -np.inf).max(axis=1)
        out["clearance_gain_max_mm"] = np.where(np.isfinite(g), g, np.nan)
        out["envelope_above_mm"] = self.env_box[:, 3]
        out["envelope_below_mm"] = -self.env_box[:, 2]
        out["envelope_anterior_mm"] = self.env_box[:, 1]
        out["envelope_posterior_mm"] = -self.env_box[:, 0]
        out["system_height_mm"] = self.system_height()
        if s.envelope is not None:
            out["envelope_outside_mm"] = self.env_fit
        out["iso_lever_arm_mm"] = self.iso_lever
        k = self.iso_centre - self.knee_ref
        out["iso_centre_anterior_mm"] = (k * np.conj(self.anterior)).real
        out["iso_centre_proximal_mm"] = (k * np.conj(self.proximal)).real
        if self.toe_clearance_min is not None and self.toe_clearance_single_min is not None:
            out["toe_clearance_min_mm"] = self.toe_clearance_min
            out["toe_clearance_single_axis_mm"] = self.toe_clearance_single_min
        if self.gait_rms is not None and self.gait_offset is not None:
            out["gait_rms_mm"] = self.gait_rms
            with np.errstate(**_QUIET):
                bad = np.isnan(self.gait_offset).any(axis=1)
                lo = self.gait_offset.min(axis=1) if self.gait_offset.shape[1] else self.gait_rms
                hi = self.gait_offset.max(axis=1) if self.gait_offset.shape[1] else self.gait_rms
            out["gait_offset_min_mm"] = np.where(bad, np.nan, lo)
            out["gait_offset_max_mm"] = np.where(bad, np.nan, hi)
        return out

    def anatomical(self, z: ArrayLike, i: int | slice = slice(None)) -> ComplexArray:
        """Points of the shank frame as ``anterior + j·proximal`` about K (mm)."""
        k = self.knee_ref[i]
        z = np.asarray(z) - (k if np.ndim(z) <= np.ndim(k) else np.asarray(k)[..., None])
        return (z * np.conj(self.anterior)).real + 1j * (z * np.conj(self.proximal)).real


# ------------------------------------------------------------------ kernel
def _rel(m: Motion, thigh: str, shank: str) -> FloatArray:
    if shank == "ground":
        return m.link_angle(thigh)
    return m.link_angle(thigh) - m.link_angle(shank)


def _omega(m: Motion, thigh: str, shank: str) -> FloatArray:
    if shank == "ground":
        return m.angular_velocity(thigh)
    return m.angular_velocity(thigh) - m.angular_velocity(shank)


def _wrap(t: ArrayLike) -> FloatArray:
    return (np.asarray(t, dtype=float) + np.pi) % TWO_PI - np.pi


def _transmission_ok(m: Motion, bound: tuple[float, float] | None,
                     joints: Sequence[str]) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """Every RRR transmission angle within the bound; and the first joint that is not (−1)."""
    n, p = m.shape
    if bound is None or not joints:
        return np.ones((n, p), dtype=bool), np.full((n, p), -1)
    lo, hi = math.radians(bound[0]), math.radians(bound[1])
    ok = np.ones((n, p), dtype=bool)
    first = np.full((n, p), -1)
    with np.errstate(**_QUIET):
        for i, j in enumerate(joints):
            mu = m.transmission_angle(j)
            good = (mu >= lo) & (mu <= hi)
            first = np.where(~good & ok & (first < 0), i, first)
            ok &= good
    return ok, first


def _assembly_fail(m: Motion) -> tuple[NDArray[np.bool_], NDArray[np.int64], list[str]]:
    """Assembled mask and the first placement (index into the names) that does not assemble."""
    names = list(m.radicand)
    n, p = m.shape
    ok = np.ones((n, p), dtype=bool)
    first = np.full((n, p), -1)
    with np.errstate(**_QUIET):
        for i, k in enumerate(names):
            good = m.radicand[k] >= 0.0
            first = np.where(~good & ok & (first < 0), i, first)
            ok &= good
    return ok, first, names


def knee_suite(program: Program, X: ArrayLike, q_ext: ArrayLike,
               settings: KneeSuiteSettings | None = None, *,
               direction: ArrayLike | None = None, keep_joints: bool = False,
               upto_deg: float | None = None, transmission: bool = True) -> SuiteResult:
    """The knee suite of a population of designs of a knee description.

    Parameters
    ----------
    program : Program
        The compiled knee description (it must have the links ``thigh_link`` and
        ``shank_link`` of the settings).
    X : array_like (n, d)
        Designs (the program's columns).
    q_ext : array_like (n,) or scalar
        The input at full extension, per design.
    settings : KneeSuiteSettings, optional
        Default :class:`KneeSuiteSettings`.
    direction : array_like of ±1 (n,), optional
        The input's direction of flexion; default: per design, the one in which
        the flexion is larger one input step away from extension.
    keep_joints : bool
        Keep every joint over the flexion grid (:attr:`SuiteResult.joints`; for a
        report of a few designs).
    upto_deg : float, optional
        Compute the flexion grid only up to this flexion (and one step beyond),
        for an evaluation that reads no metric past it: the curves then end there
        and the envelope covers only those columns.  Every value computed is the
        full grid's, to the bit (each grid column is mapped on its own).
    transmission : bool
        Refine where a transmission angle leaves its bound
        (:attr:`SuiteResult.transmission_flexion_deg`); False: NaN, for an
        evaluation that does not read it.

    Returns
    -------
    SuiteResult

    Raises
    ------
    SuiteError
        If a link or joint the settings name is not in the description.
    """
    s = settings if settings is not None else KneeSuiteSettings()
    for key in ("thigh_link", "shank_link"):
        if getattr(s, key) not in program.links:
            raise SuiteError(f"knee suite: '{key}' = {getattr(s, key)!r} is not a link of "
                             f"{program.linkage.name!r} (links: {', '.join(program.links)})")
    if isinstance(s.knee_reference, str) and s.knee_reference != "shank" and (
            s.knee_reference not in program.joints):
        raise SuiteError(f"knee suite: 'knee_reference' = {s.knee_reference!r} is neither "
                         f"'shank' nor a joint of {program.linkage.name!r} (joints: "
                         f"{', '.join(program.joints)})")
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n = X.shape[0]
    q0 = np.broadcast_to(np.asarray(q_ext, dtype=float), (n,)).astype(float)
    with np.errstate(**_QUIET):
        return _suite(program, X, q0, s, direction, keep_joints, upto_deg, transmission)


def _suite(program: Program, X: FloatArray, q0: FloatArray, s: KneeSuiteSettings,
           direction: ArrayLike | None, keep_joints: bool, upto_deg: float | None = None,
           transmission: bool = True) -> SuiteResult:
    n = X.shape[0]
    thigh, shank = s.thigh_link, s.shank_link
    sg = float(s.flexion_sign)
    K = s.input_samples
    crank = program.input_kind == "crank"
    if crank:
        dq = TWO_PI / K
        lo_in = hi_in = None
    else:
        lo_in, hi_in = program.input_range if program.input_range is not None else (
            -np.inf, np.inf)
        span = (hi_in - lo_in) if np.isfinite(hi_in - lo_in) else 1.0
        dq = span / K
    cap = math.radians(s.flexion_cap_deg)
    rrr = program.rrr_joints

    # ---- direction of flexion
    if direction is None:
        m = program(X, q0[:, None] + np.array([0.0, dq, -dq])[None, :])
        r = _rel(m, thigh, shank)
        fp = sg * _wrap(r[:, 1] - r[:, 0])
        fm = sg * _wrap(r[:, 2] - r[:, 0])
        dirs = np.where(np.nan_to_num(fm, nan=-np.inf) > np.nan_to_num(fp, nan=-np.inf),
                        -1.0, 1.0)
    else:
        dirs = np.broadcast_to(np.asarray(direction, dtype=float), (n,)).astype(float)
        dirs = np.where(dirs < 0, -1.0, 1.0)

    # ---- trace from extension
    t = dq * np.arange(K + 1)
    Q = q0[:, None] + dirs[:, None] * t[None, :]
    m = program(X, Q)
    rel = _rel(m, thigh, shank)
    rel0 = rel[:, 0].copy()
    phi = sg * np.unwrap(rel - rel0[:, None], axis=1)
    asm, asm_first, rad_names = _assembly_fail(m)
    mu_ok, mu_first = _transmission_ok(m, s.transmission_bound_deg, rrr)
    inrange = np.ones_like(asm)
    if not crank:
        inrange = (Q >= lo_in) & (Q <= hi_in)
    inc = np.ones_like(asm)
    inc[:, 1:] = phi[:, 1:] > phi[:, :-1]
    # at the cap within round-off is at the cap (a sample a few ulps past it would
    # otherwise end the trace and leave the cap's grid point invalid, by chance)
    cap_tol = cap + 1e-9
    under = phi <= cap_tol
    ok = asm & inrange & inc & under
    prefix = np.logical_and.accumulate(ok, axis=1)
    kstar = prefix.sum(axis=1) - 1  # last valid sample; -1: not even at extension
    rows = np.arange(n)
    nxt = np.minimum(kstar + 1, K)
    partial = (kstar >= 0) & (kstar < K)
    code = np.select([~inrange[rows, nxt], ~asm[rows, nxt], ~inc[rows, nxt],
                      ~under[rows, nxt]], [4, 1, 2, 3], 4)
    limit = np.where(partial, code, 4)
    limit = np.where(kstar < 0, 0, limit).astype(np.int64)
    mu_prefix = np.logical_and.accumulate(prefix & mu_ok, axis=1)
    kmu = mu_prefix.sum(axis=1) - 1
    mu_partial = (kmu >= 0) & (kmu < kstar)
    limit_joint: list[str] = []
    mu_joint: list[str] = []
    for i in range(n):  # names only (strings), no arithmetic
        j = int(asm_first[i, nxt[i]]) if limit[i] == 1 else (
            int(asm_first[i, 0]) if limit[i] == 0 else -1)
        limit_joint.append(rad_names[j] if j >= 0 else "")
        jm = int(mu_first[i, min(kmu[i] + 1, K)]) if (kmu[i] < kstar[i]) else -1
        mu_joint.append(rrr[jm] if jm >= 0 and kstar[i] >= 0 else "")

    def refine(kk: NDArray[np.int64], active: NDArray[np.bool_],
               with_mu: bool) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Bisect between sample kk and kk + 1: (t, phi, rel) at the last valid input."""
        ks = np.clip(kk, 0, K)
        t_lo = t[ks].copy()
        t_hi = np.where(active, t[np.minimum(ks + 1, K)], t_lo)
        phi_lo = phi[rows, ks].copy()
        rel_lo = rel[rows, ks].copy()
        for _ in range(14 if active.any() else 0):
            tm = 0.5 * (t_lo + t_hi)
            qm = q0 + dirs * tm
            mm = program(X, qm[:, None])
            r_m = _rel(mm, thigh, shank)[:, 0]
            f_m = phi_lo + sg * _wrap(r_m - rel_lo)
            a_m, _, _ = _assembly_fail(mm)
            w_m = sg * dirs * _omega(mm, thigh, shank)[:, 0]
            good = a_m[:, 0] & (w_m > 0.0) & (f_m <= cap_tol) & (f_m > phi_lo) & active
            if with_mu:
                good &= _transmission_ok(mm, s.transmission_bound_deg, rrr)[0][:, 0]
            if not crank:
                good &= (qm >= lo_in) & (qm <= hi_in)
            t_lo = np.where(good, tm, t_lo)
            phi_lo = np.where(good, f_m, phi_lo)
            rel_lo = np.where(good, r_m, rel_lo)
            t_hi = np.where(good | ~active, t_hi, tm)
        return t_lo, phi_lo, rel_lo

    t_lo, phi_lo, _ = refine(kstar, partial, False)
    phi_star = np.where(kstar >= 0, np.minimum(phi_lo, cap), np.nan)
    max_flex = phi_star
    if not transmission:
        mu_flex = np.full(n, np.nan)
    elif s.transmission_bound_deg is not None and rrr:
        _, phi_mu, _ = refine(kmu, mu_partial, True)
        mu_flex = np.where(kmu >= kstar, phi_star, np.where(kmu >= 0, phi_mu, 0.0))
        mu_flex = np.where(kstar >= 0, np.minimum(mu_flex, phi_star), np.nan)
    else:
        mu_flex = phi_star.copy()

    # ---- the flexion grid -> inputs
    step = math.radians(s.flexion_step_deg)
    J = math.floor(s.flexion_cap_deg / s.flexion_step_deg + 1e-9) + 1
    if upto_deg is not None:
        J = min(J, max(math.ceil(upto_deg / s.flexion_step_deg - 1e-9), 0) + 2)
    fgrid = step * np.arange(J)
    BIG = 100.0
    Phi = np.where(prefix, phi, BIG)
    Phi = np.concatenate([Phi, np.full((n, 1), BIG)], axis=1)
    T = np.concatenate([np.broadcast_to(t, (n, K + 1)), np.zeros((n, 1))], axis=1).copy()
    put = np.clip(kstar + 1, 0, K + 1)
    has = kstar >= 0
    Phi[rows[has], put[has]] = np.where(np.isfinite(phi_star[has]), phi_star[has], BIG)
    T[rows[has], put[has]] = t_lo[has]
    Phi[rows[has], np.minimum(put[has] + 1, K + 1)] = np.maximum(
        Phi[rows[has], np.minimum(put[has] + 1, K + 1)], Phi[rows[has], put[has]])
    OFF = 4.0 * BIG
    flat = (Phi + OFF * rows[:, None]).ravel()

    def inputs_at(fq: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Inputs (from ``q0``, along ``dirs``) at the flexions ``fq`` (F,) rad, and
        where they are reached: interpolation on the valid samples and one Newton
        step on dphi/dt; flexion 0 is exactly ``q0``."""
        F = fq.size
        qry = fq[None, :] + OFF * rows[:, None]
        pos = np.searchsorted(flat, qry.ravel(), side="right").reshape(n, F) - 1
        pos -= (K + 2) * rows[:, None]
        i0 = np.clip(pos, 0, K)
        i1 = i0 + 1
        P0 = np.take_along_axis(Phi, i0, axis=1)
        P1 = np.take_along_axis(Phi, i1, axis=1)
        T0_ = np.take_along_axis(T, i0, axis=1)
        T1_ = np.take_along_axis(T, i1, axis=1)
        den = P1 - P0
        frac = np.where((den > 0) & (P1 < BIG),
                        (fq[None, :] - P0) / np.where(den > 0, den, 1.0), 0.0)
        frac = np.clip(frac, 0.0, 1.0)
        tq = T0_ + frac * (T1_ - T0_)
        ok = has[:, None] & (fq[None, :] >= 0.0) & (fq[None, :] <= phi_star[:, None] + 1e-12)
        tq = np.where(ok, tq, 0.0)
        # one Newton step on dphi/dt
        m1 = program(X, q0[:, None] + dirs[:, None] * tq)
        r1 = _rel(m1, thigh, shank)
        f1 = fq[None, :] + _wrap(sg * (r1 - rel0[:, None]) - fq[None, :])
        w1 = sg * dirs[:, None] * _omega(m1, thigh, shank)
        corr = (fq[None, :] - f1) / w1
        tn = np.where(np.isfinite(corr), tq + corr, tq)
        tn = np.clip(tn, np.minimum(T0_, T1_), np.maximum(T0_, T1_))
        tn[:, fq == 0.0] = 0.0
        return np.where(ok, tn, 0.0), ok

    tn, valid = inputs_at(fgrid)
    mf = program(X, q0[:, None] + dirs[:, None] * tn)
    relf = _rel(mf, thigh, shank)
    rot = np.exp(1j * (relf - rel0[:, None]))  # the thigh's rotation relative to the shank

    # ---- into the shank frame (at full extension: column 0 of the grid)
    if shank == "ground":
        def shank_map(mm: Motion) -> Any:
            return lambda z: z
    else:
        s1 = program._link_frame(shank)[0]
        zs0 = mf.point(s1)[:, :1]
        ps0 = mf.link_angle(shank)[:, :1]

        def shank_map(mm: Motion) -> Any:
            zs = mm.point(s1)
            turn = np.exp(1j * (ps0 - mm.link_angle(shank)))
            return lambda z: zs0 + turn * (z - zs)
    to_shank = shank_map(mf)

    nan_c = complex(np.nan, np.nan)

    def masked(z: ComplexArray) -> ComplexArray:
        return np.where(valid, z, nan_c)

    # reference point, axes, the leg in extension
    if s.knee_reference == "shank":
        kr = np.mean([to_shank(mf.point(j))[:, 0] for j in program.links[shank]], axis=0)
    elif isinstance(s.knee_reference, str):
        kr = to_shank(mf.point(s.knee_reference))[:, 0]
    else:
        kr = np.full(n, complex(*s.knee_reference))
    kr = np.where(has, kr, nan_c)
    u = complex(np.exp(1j * math.radians(s.proximal_deg)))
    a = u * complex(np.exp(-1j * sg * 0.5 * math.pi))
    a = complex(round(a.real, 15), round(a.imag, 15))
    u = complex(round(u.real, 15), round(u.imag, 15))
    tka = kr + s.alignment_offset_mm * a
    hip0 = tka + s.thigh * u
    ankle = tka - s.shank * u
    heel = ankle - s.ankle_height * u - s.heel * a
    toe = heel + s.foot * a

    icr = masked(to_shank(mf.instant_centre(thigh, shank)))
    d_icr = tka[:, None] - icr
    alpha = (d_icr * np.conj(a)).real
    height = ((icr - kr[:, None]) * np.conj(u)).real
    j1 = program._link_frame(thigh)[0]
    th0 = masked(to_shank(mf.point(j1)))
    hip = th0 + rot * (hip0[:, None] - th0[:, :1])
    hip = masked(hip)

    # Radcliffe's lines
    d = s.moment_arm

    def line(foot: ComplexArray, side: float) -> ComplexArray:
        r = hip - foot[:, None]
        L = np.abs(r)
        beta = np.arcsin(np.clip(d / L, 0.0, 1.0))
        return r / L * np.exp(-1j * sg * side * beta)

    eh = line(heel, 1.0)
    et = line(toe, -1.0)
    heel_m = sg * ((icr - heel[:, None]) * np.conj(eh)).imag
    toe_m = -sg * ((icr - toe[:, None]) * np.conj(et)).imag
    zone = np.minimum(heel_m, toe_m)

    # the stance load lines of the gait (Radcliffe 1994, as seed 000 cites him)
    gait_parts: dict[str, Any] = {}
    if s.gait is not None:
        gait_parts = _stance_load_lines(program, X, q0, dirs, s, inputs_at, shank_map,
                                        rel0, th0[:, :1], hip0, heel, toe)

    # toe clearance against a single-axis knee at K
    hip_sa = masked(kr[:, None] + rot * (hip0 - kr)[:, None])
    hip_toe = np.abs(toe[:, None] - hip)
    hip_toe_sa = np.abs(toe[:, None] - hip_sa)
    gain = hip_toe_sa - hip_toe

    # envelope of every joint in the shank frame
    env_lim = max_flex if s.envelope_flexion_deg is None else np.minimum(
        max_flex, math.radians(s.envelope_flexion_deg))
    in_env = valid & (fgrid[None, :] <= env_lim[:, None] + 1e-12)
    joints = {j: to_shank(mf.point(j)) for j in program.joints}
    box = np.full((n, 4), np.nan)
    amin = np.full(n, np.inf)
    amax = np.full(n, -np.inf)
    pmin = np.full(n, np.inf)
    pmax = np.full(n, -np.inf)
    worst = np.full(n, -np.inf)
    for z in joints.values():
        w = z - kr[:, None]
        aa = (w * np.conj(a)).real
        pp = (w * np.conj(u)).real
        good = in_env & np.isfinite(aa) & np.isfinite(pp)
        amin = np.minimum(amin, np.where(good, aa, np.inf).min(axis=1))
        amax = np.maximum(amax, np.where(good, aa, -np.inf).max(axis=1))
        pmin = np.minimum(pmin, np.where(good, pp, np.inf).min(axis=1))
        pmax = np.maximum(pmax, np.where(good, pp, -np.inf).max(axis=1))
        if s.envelope is not None:
            sd = s.envelope.signed_distance(np.where(good, aa, 0.0), np.where(good, pp, 0.0))
            worst = np.maximum(worst, np.where(good, sd, -np.inf).max(axis=1))
    found = np.isfinite(amin)
    box[found] = np.stack([amin, amax, pmin, pmax], axis=1)[found]
    fit = np.where(found & np.isfinite(worst), worst, np.nan)

    # ISO 10328 reference: the ICR in extension and its lever arm to the load line
    o_k, o_a = s.load_line_offsets_mm
    lk = tka + o_k * a
    la = ankle + o_a * a
    el = (lk - la) / np.abs(lk - la)
    iso_c = icr[:, 0]
    lever = sg * ((iso_c - la) * np.conj(el)).imag

    res = SuiteResult(
        settings=s, flexion_deg=np.degrees(fgrid), valid=valid,
        max_flexion_deg=np.degrees(max_flex), limit=limit, limit_joint=limit_joint,
        direction=dirs,
        transmission_flexion_deg=np.degrees(mu_flex), transmission_joint=mu_joint,
        knee_ref=kr, anterior=a, proximal=u, tka=tka, hip0=hip0, ankle=ankle, heel=heel,
        toe=toe, icr=icr, alpha=np.where(valid, alpha, np.nan),
        height=np.where(valid, height, np.nan), hip=hip,
        heel_margin=np.where(valid, heel_m, np.nan), toe_margin=np.where(valid, toe_m, np.nan),
        zone_margin=np.where(valid, zone, np.nan), hip_toe=np.where(valid, hip_toe, np.nan),
        hip_toe_single=np.where(valid, hip_toe_sa, np.nan), gain=np.where(valid, gain, np.nan),
        thigh_origin=th0, env_box=box, env_fit=fit, iso_centre=iso_c, iso_lever=lever,
        joints={k: masked(v) for k, v in joints.items()} if keep_joints else None,
        **gait_parts,
    )
    if s.gait is not None and (upto_deg is None or np.degrees(fgrid[-1]) >= float(
            np.max(s.gait.knee_flexion_deg))):
        # (a grid cut short, upto_deg, may not reach the trajectory: then not computed)
        tc, tcs = swing_toe_clearance(res, s.gait)
        swing = s.gait.cycle_pct >= s.gait.swing_from_pct
        res.toe_clearance, res.toe_clearance_single = tc, tcs
        res.toe_clearance_min = _min_or_nan(tc[:, swing])
        res.toe_clearance_single_min = _min_or_nan(tcs[:, swing])
    return res


def _stance_load_lines(program: Program, X: FloatArray, q0: FloatArray, dirs: FloatArray,
                       s: KneeSuiteSettings, inputs_at: Any, shank_map: Any,
                       rel0: FloatArray, th0_ext: ComplexArray, hip0: ComplexArray,
                       heel: ComplexArray, toe: ComplexArray) -> dict[str, Any]:
    """The ICR's offset from the load line at each stance sample of ``s.gait``.

    At each sample of the gait cycle before toe-off the knee is flexed by the
    trajectory's knee flexion φ_k and the shank inclined by γ_k = (thigh forward
    of vertical) − φ_k (distal end forward for γ_k > 0).  The foot is rigid on
    the shank (as everywhere in the suite), so it bears on the floor at its
    heel while γ_k ≥ 0 and at its toe while γ_k < 0.  The load line runs from
    that contact point to the hip (the line Radcliffe's zone is drawn from,
    with no hip moment); the hip is the design's, carried by the thigh link to
    φ_k (inputs at the exact flexions, :func:`_suite`'s ``inputs_at``).  The
    offset is the ICR's distance from that line, posterior positive (the load
    then extends the knee), in the shank frame.  A sample in hyperextension
    (φ_k < 0) is read at full extension, the knee on its extension stop.

    Returns
    -------
    dict
        The :class:`SuiteResult` fields ``gait_cycle_pct``, ``gait_flexion_deg``,
        ``gait_heel_contact`` (S,), ``gait_icr``, ``gait_hip``, ``gait_offset``
        (n, S; NaN where φ_k is not reached) and ``gait_rms`` (n,): the RMS of
        ``gait_offset − s.gait_margin_mm`` (NaN if any sample is not reached).
    """
    g = s.gait
    assert g is not None
    sg = float(s.flexion_sign)
    thigh, shank = s.thigh_link, s.shank_link
    stance = g.cycle_pct < g.swing_from_pct
    # a knee cannot extend past full extension: there it rests on its extension stop
    phi = np.maximum(np.radians(g.knee_flexion_deg[stance]), 0.0)
    gamma = np.radians(g.hip_flexion_deg[stance]) - phi
    heel_contact = gamma >= 0.0
    tg, reached = inputs_at(phi)
    mg = program(X, q0[:, None] + dirs[:, None] * tg)
    to_g = shank_map(mg)
    rot = np.exp(1j * (_rel(mg, thigh, shank) - rel0[:, None]))
    icr = to_g(mg.instant_centre(thigh, shank))
    j1 = program._link_frame(thigh)[0]
    hip = to_g(mg.point(j1)) + rot * (hip0[:, None] - th0_ext)
    contact = np.where(heel_contact[None, :], heel[:, None], toe[:, None])
    nan_c = complex(np.nan, np.nan)
    with np.errstate(**_QUIET):
        r = hip - contact
        e = r / np.abs(r)
        off = sg * ((icr - contact) * np.conj(e)).imag
        off = np.where(reached, off, np.nan)
        rms = (np.sqrt(np.mean((off - s.gait_margin_mm) ** 2, axis=1)) if phi.size
               else np.full(X.shape[0], np.nan))
    return {"gait_cycle_pct": g.cycle_pct[stance], "gait_flexion_deg": np.degrees(phi),
            "gait_heel_contact": heel_contact,
            "gait_icr": np.where(reached, icr, nan_c), "gait_hip": np.where(reached, hip, nan_c),
            "gait_offset": off, "gait_rms": rms}


def _min_or_nan(a: FloatArray) -> FloatArray:
    """Row minimum; NaN where any value is NaN (a trajectory the knee cannot follow)."""
    out = a.min(axis=1) if a.shape[1] else np.full(a.shape[0], np.nan)
    return np.where(np.isnan(a).any(axis=1), np.nan, out)


def swing_toe_clearance(res: SuiteResult, gait: GaitTrajectory) -> tuple[FloatArray, FloatArray]:
    """Toe height above the floor over a hip/knee trajectory, this knee and a single-axis one.

    The hip is at ``hip_height_mm`` (default: the leg's standing hip height, sole
    to hip in full extension) above the floor; the thigh is turned forward by the
    hip flexion, the knee flexed by the knee flexion (positions between grid
    points from the thigh link's origin interpolated linearly, the rotation
    exact); the foot is rigid on the shank.  The single-axis knee turns about K.

    Returns
    -------
    clearance, single_axis : ndarray (n, T)
        Toe above the floor (mm); NaN where the knee flexion exceeds the design's
        maximum flexion (or is negative).
    """
    s = res.settings
    sg = float(s.flexion_sign)
    phi = np.radians(gait.knee_flexion_deg)  # (T,)
    hipf = np.radians(gait.hip_flexion_deg)
    step = math.radians(s.flexion_step_deg)
    J = res.flexion_deg.size
    u_ = np.clip(phi / step, 0.0, J - 1.0)
    i0 = np.minimum(np.floor(u_).astype(int), J - 2)
    w = u_ - i0
    org = res.thigh_origin  # (n, J)
    o = (1.0 - w)[None, :] * org[:, i0] + w[None, :] * org[:, i0 + 1]
    reach = (phi[None, :] >= 0.0) & (phi[None, :] <= np.radians(res.max_flexion_deg)[:, None]
                                     + 1e-9)
    rot = np.exp(1j * sg * phi)[None, :]
    hip = o + rot * (res.hip0 - org[:, 0])[:, None]
    hip_sa = res.knee_ref[:, None] + rot * (res.hip0 - res.knee_ref)[:, None]
    if gait.hip_height_mm is not None:
        hh = np.broadcast_to(gait.hip_height_mm[None, :], hip.shape)
    else:
        stand = ((res.hip0 - res.heel) * np.conj(res.proximal)).real  # (n,)
        hh = np.broadcast_to(stand[:, None], hip.shape)
    gamma = (hipf - phi)[None, :]

    def height(h: ComplexArray) -> FloatArray:
        v = res.toe[:, None] - h
        va = (v * np.conj(res.anterior)).real + 1j * (v * np.conj(res.proximal)).real
        return hh + (np.exp(1j * gamma) * va).imag

    with np.errstate(**_QUIET):
        tc = np.where(reach, height(hip), np.nan)
        tcs = np.where(phi[None, :] >= 0.0, height(hip_sa), np.nan)
    return tc, tcs
