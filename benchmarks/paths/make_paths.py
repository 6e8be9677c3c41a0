"""Build the path-synthesis benchmark set ``problems.json`` (issue 15) and check it.

What it holds
-------------
A family of path problems (:class:`mechsynth.problems.path.PathProblem`) of known
structure, 5 to 20 target points each:

* targets sampled from the curve of a linkage at a known, assemblable and feasible
  design (a random Grashof crank-rocker four-bar, open and closed, free and
  prescribed timing; a four-bar curve through a cusp; a perturbed Stephenson III
  six-bar; a perturbed eight-bar leg): ``optimum_zero`` is true and
  ``best_known`` is 0;
* the same four-bar curves with Gaussian noise (``noise`` is the standard
  deviation, in the targets' length unit);
* curves of set shape: six collinear points (a Chebyshev/Hoeken-type straight
  line), a lemniscate of Gerono (figure-eight) and a five-pointed star (a
  hypotrochoid with five self-crossings: a four-bar coupler curve has at most
  three real double points, so no four-bar follows it).

The last two groups have no known exact optimum: ``best_known`` is the best
objective found by any method tried, ``best_known_by`` says which, and
``best_known_design`` is the design that reaches it (``bench_reliability.py
--update-best`` lowers it through :func:`update_best_known`, the best run's
design polished by :func:`polish_design` first).  For a noisy problem it starts
at the design the targets were sampled from, polished by :func:`polish_design`
(SLSQP keeping every constraint and bound); for a shape it starts null.

Each entry: ``name``, ``description``, ``linkage``, ``targets`` ([[x, y], ...]),
``closed``, ``timing`` (null: free; or ``{"start": s | null, "increments": [...]}``,
radians), ``constraints`` (switches of
:data:`mechsynth.problems.task.CONSTRAINT_SWITCHES`; {} keeps the defaults),
``source_design`` (null or ``{"name": ..., "design": {variable: value}}``: the
full design vector of the problem built from the entry, timing included),
``optimum_zero``, ``noise``, ``scale`` (``ptp(x) + ptp(y)`` of the targets),
``best_known``, ``best_known_by``, ``best_known_design`` (null or
``{variable: value}``).  :func:`build_problem` turns an entry into its
problem.

Generation is deterministic (fixed numpy seeds; a random design is drawn until one
is feasible in the problem built from its own targets and lies within that
problem's bounds).

Run
---
::

    python benchmarks/paths/make_paths.py           # (re)write problems.json
    python benchmarks/paths/make_paths.py --check   # rebuild every problem, verify, print a table

Rewriting keeps a ``best_known`` found by runs when the entry's problem is
unchanged.  ``--check`` regenerates every problem, compares it with the file,
and verifies that the source design of each exact problem has objective
<= 1e-20 scale², meets every constraint and lies within the bounds (and that
every ``best_known_design`` is feasible, within the bounds and reaches its
``best_known``); it exits non-zero when anything fails.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from mechsynth.kinematics.library import load_linkage
from mechsynth.problems.path import PathProblem

HERE = Path(__file__).resolve().parent
#: the benchmark set written by this script
PROBLEMS_JSON = HERE / "problems.json"
SCHEMA = "mechsynth.bench.paths/1"
#: an exact problem's source design must evaluate to at most this times scale²
EXACT_TOL = 1e-20
TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------- helpers
def target_scale(targets: Any) -> float:
    """``ptp(x) + ptp(y)`` of the targets: the length scale of a problem."""
    t = np.asarray(targets, dtype=float)
    return float(np.ptp(t[:, 0]) + np.ptp(t[:, 1]))


def build_problem(entry: dict[str, Any]) -> PathProblem:
    """The :class:`PathProblem` an entry of ``problems.json`` describes."""
    return PathProblem(entry["targets"], linkage=entry["linkage"], closed=entry["closed"],
                       timing=entry["timing"], constraints=entry.get("constraints") or None)


def _probe(linkage: str) -> PathProblem:
    """A throw-away problem of ``linkage``: its ``motion`` places designs at any inputs."""
    return PathProblem([[0.0, 0.0], [1.0, 0.3], [2.0, 1.0]], linkage=linkage, closed=False)


def curve(linkage: str, design: dict[str, float], q: np.ndarray) -> np.ndarray:
    """Tracked point of ``linkage`` (complex, shape ``(len(q),)``) at inputs ``q``.

    ``design`` names the linkage's design columns and its circuit signs.
    """
    probe = _probe(linkage)
    x = np.array([design.get(v, 0.0) for v in probe.variables])
    return probe.motion(x[None, :], np.asarray(q, dtype=float)[None, :]).point(probe.tracked)[0]


def design_vector(prob: PathProblem, design: dict[str, float], q: np.ndarray) -> np.ndarray:
    """The design vector of ``prob``: ``design``'s dimensions, the timing of inputs ``q``."""
    q = np.asarray(q, dtype=float)
    x = np.zeros(prob.dim)
    for i, v in enumerate(prob.variables):
        if v in design:
            x[i] = design[v]
        elif v in ("theta2_1", "theta2_start"):
            x[i] = q[0]
        elif v.startswith("dtheta2_"):
            k = int(v.split("_")[1])
            x[i] = abs(q[k - 1] - q[k - 2])
        elif v.startswith("theta2_"):
            x[i] = q[int(v.split("_")[1]) - 1]
        elif v == "rotation":
            x[i] = 1.0 if q[1] > q[0] else -1.0
        else:
            raise KeyError(f"design_vector: no value for variable {v!r}")
    return x


def polish_design(prob: PathProblem, x0: np.ndarray, maxiter: int = 1000
                  ) -> tuple[float, np.ndarray] | None:
    """A local descent from ``x0`` that keeps every constraint: scipy SLSQP on the
    objective, the constraints ``g <= 0`` and the bounds (forward differences, one
    vectorised evaluation per gradient), circuit signs and the rotation fixed.

    Returns ``(f, x)`` when it ends feasible, within the bounds and below ``x0``'s
    objective, else None.
    """
    from scipy.optimize import minimize

    x0 = np.asarray(x0, dtype=float).copy()
    fixed = {v.name for v in prob.program.variables if v.kind == "sign"} | {"rotation"}
    free = np.flatnonzero([v not in fixed for v in prob.variables])
    lo, hi = prob.lower[free], prob.upper[free]
    n = free.size
    cache: dict[bytes, tuple[float, np.ndarray, np.ndarray, np.ndarray]] = {}

    def analyse(v: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        key = v.tobytes()
        if key not in cache:
            h = 1e-8 * np.maximum(1.0, np.abs(v))
            h = np.where(v + h > hi, -h, h)  # stay within the bounds
            X = np.repeat(x0[None, :], n + 1, axis=0)
            X[:, free] = v
            X[1 + np.arange(n), free] += h
            ev = prob.evaluate(X)
            f = np.where(np.isfinite(ev.f), ev.f, 1e30)
            g = np.nan_to_num(np.asarray(ev.g, dtype=float), nan=1e3, posinf=1e3,
                              neginf=-1e3)
            cache.clear()
            cache[key] = (float(f[0]), (f[1:] - f[0]) / h, -g[0],
                          -((g[1:] - g[0]) / h[:, None]).T)
        return cache[key]

    f0 = float(prob.evaluate(x0[None, :]).f[0])
    with np.errstate(all="ignore"):
        sol = minimize(lambda v: analyse(v)[0], np.clip(x0[free], lo, hi),
                       jac=lambda v: analyse(v)[1], method="SLSQP",
                       bounds=list(zip(lo, hi, strict=True)),
                       constraints=[{"type": "ineq", "fun": lambda v: analyse(v)[2],
                                     "jac": lambda v: analyse(v)[3]}],
                       options={"maxiter": maxiter, "ftol": 1e-16})
    x = x0.copy()
    x[free] = np.clip(sol.x, lo, hi)
    ev = prob.evaluate(x[None, :])
    f = float(ev.f[0])
    if bool(ev.feasible[0]) and np.all((x >= prob.lower) & (x <= prob.upper)) and f < f0:
        return f, x
    return None


def _rows(z: np.ndarray) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in z]


def verify(entry: dict[str, Any]) -> dict[str, Any]:
    """Evaluate the source design of an entry in the problem built from it.

    Returns ``objective``, ``ratio`` (objective / scale²), ``feasible`` (every
    constraint met), ``within_bounds``, ``violated`` (constraint names) and ``ok``
    (for an exact entry: all of them hold with ratio <= :data:`EXACT_TOL`).
    """
    prob = build_problem(entry)
    scale = target_scale(entry["targets"])
    best_ok = _best_design_ok(prob, entry)
    src = entry.get("source_design")
    if not src:
        return {"objective": None, "ratio": None, "feasible": None, "within_bounds": None,
                "violated": [], "ok": not entry["optimum_zero"] and best_ok, "dim": prob.dim,
                "best_ok": best_ok}
    d = src["design"]
    missing = [v for v in prob.variables if v not in d]
    if missing:
        raise KeyError(f"{entry['name']}: the source design lacks {missing}")
    x = np.array([d[v] for v in prob.variables])
    ev = prob.evaluate(x[None, :])
    f = float(ev.f[0])
    within = bool(np.all((x >= prob.lower) & (x <= prob.upper)))
    violated = [c for c, g in zip(prob.constraint_names, ev.g[0], strict=True) if not g <= 0]
    ratio = f / scale**2
    ok = bool(ev.feasible[0]) and within and best_ok
    if entry["optimum_zero"]:
        ok = ok and ratio <= EXACT_TOL
    return {"objective": f, "ratio": ratio, "feasible": bool(ev.feasible[0]),
            "within_bounds": within, "violated": violated, "ok": ok, "dim": prob.dim,
            "best_ok": best_ok}


def _best_design_ok(prob: PathProblem, entry: dict[str, Any]) -> bool:
    """True when the entry's ``best_known_design`` (if any) is feasible, within the bounds
    and reaches ``best_known`` (relative 1e-9)."""
    d = entry.get("best_known_design")
    if not d:
        return True
    if any(v not in d for v in prob.variables):
        return False
    x = np.array([d[v] for v in prob.variables])
    ev = prob.evaluate(x[None, :])
    f, best = float(ev.f[0]), entry["best_known"]
    return bool(ev.feasible[0] and np.all((x >= prob.lower) & (x <= prob.upper))
                and best is not None and abs(f - best) <= 1e-9 * max(abs(best), 1e-300))


def _entry(name: str, description: str, linkage: str, z: np.ndarray, *, closed: bool,
           timing: dict[str, Any] | None = None, constraints: dict[str, bool] | None = None,
           source: tuple[str, dict[str, float], np.ndarray] | None = None,
           optimum_zero: bool = False, noise: float = 0.0) -> dict[str, Any]:
    """One benchmark entry; the source design's vector is filled in from the problem."""
    e: dict[str, Any] = {
        "name": name, "description": description, "linkage": linkage, "targets": _rows(z),
        "closed": closed, "timing": timing, "constraints": constraints or {},
        "source_design": None, "optimum_zero": optimum_zero, "noise": float(noise),
        "scale": target_scale(_rows(z)),
        "best_known": 0.0 if optimum_zero else None,
        "best_known_by": "exact: sampled from source_design" if optimum_zero else None,
        "best_known_design": None,
    }
    if source is not None:
        label, design, q = source
        prob = build_problem(e)
        x = design_vector(prob, design, q)
        e["source_design"] = {"name": label, "design": prob.design_dict(x)}
        if not optimum_zero:
            e["best_known"] = float(prob.evaluate(x[None, :]).f[0])
            e["best_known_by"] = "source_design (the design before the noise)"
            e["best_known_design"] = e["source_design"]["design"]
            polished = polish_design(prob, x)
            if polished is not None:
                e["best_known"] = polished[0]
                e["best_known_by"] = ("source_design polished by scipy SLSQP (constraints "
                                      "and bounds kept)")
                e["best_known_design"] = prob.design_dict(polished[1])
    return e


def _accept(make: Callable[[dict[str, float]], dict[str, Any] | None],
            designs: Iterator[dict[str, float]], tries: int = 2000) -> dict[str, Any]:
    """The entry of the first design whose entry exists and verifies (feasible, in bounds)."""
    for _ in range(tries):
        d = next(designs)
        try:
            e = make(d)
        except ValueError:  # targets that coincide, a timing the problem refuses
            continue
        if e is None:
            continue
        if verify(e)["ok"] if e["optimum_zero"] else _feasible_source(e):
            return e
    raise RuntimeError("no acceptable design found")


def _feasible_source(e: dict[str, Any]) -> bool:
    v = verify(e)
    return bool(v["feasible"] and v["within_bounds"])


# ------------------------------------------------------------ random designs
def fourbar_designs(seed: int) -> Iterator[dict[str, float]]:
    """Random Grashof crank-rocker four-bars (crank shortest), ground link 1."""
    rng = np.random.default_rng(seed)
    while True:
        r1, r2 = 1.0, float(rng.uniform(0.15, 0.45))
        r3, r4 = float(rng.uniform(0.5, 1.6)), float(rng.uniform(0.5, 1.4))
        lengths = sorted([r1, r2, r3, r4])
        if lengths[0] != r2 or lengths[0] + lengths[3] >= lengths[1] + lengths[2]:
            continue
        yield {"x0": float(rng.uniform(-0.5, 0.5)), "y0": float(rng.uniform(-0.5, 0.5)),
               "theta0": float(rng.uniform(0.0, TWO_PI)), "r1": r1, "r2": r2, "r3": r3,
               "r4": r4, "rcx": float(rng.uniform(-0.5, 1.5)),
               "rcy": float(rng.uniform(-1.0, 1.0)), "sigma": float(rng.choice([-1.0, 1.0]))}


def perturbed_designs(linkage: str, seed: int, rel: float = 0.12,
                      turn: float = 0.15) -> Iterator[dict[str, float]]:
    """The linkage's default design, each length/coordinate scaled by ``1 ± rel`` and each
    angle turned by up to ``± turn`` rad; circuit signs as the description fixes them."""
    prog = load_linkage(linkage).compile()
    base = dict(zip(prog.columns, prog.default_design(), strict=True))
    kinds = {v.name: v.kind for v in prog.variables}
    signs = {v.name: float(v.value) for v in prog.variables if v.kind == "sign"}
    rng = np.random.default_rng(seed)
    while True:
        d = dict(signs)
        for k, v in base.items():
            if kinds[k] == "angle":
                d[k] = float(v + rng.uniform(-turn, turn))
            else:
                d[k] = float(v * (1.0 + rng.uniform(-rel, rel)))
        yield d


def uneven_inputs(rng: np.random.Generator, n: int, span: float, start: float,
                  closed: bool) -> np.ndarray:
    """``n`` increasing inputs from ``start``: random steps over ``span`` (one turn for a
    closed path, whose return step is the n-th)."""
    w = rng.uniform(0.6, 1.4, n if closed else n - 1)
    steps = span * w / w.sum()
    return start + np.concatenate([[0.0], np.cumsum(steps[: n - 1])])


# ----------------------------------------------------------------- problems
def _fourbar_sampled(name: str, seed: int, n: int, closed: bool, timing: str,
                     noise_rel: float = 0.0) -> dict[str, Any]:
    """A four-bar curve at a random design, ``timing`` "free", "prescribed" (start
    given) or "phase" (increments given, start a variable); noise std ``noise_rel·scale``."""
    rng = np.random.default_rng(seed + 1000)

    def make(d: dict[str, float]) -> dict[str, Any] | None:
        span = TWO_PI if closed else float(rng.uniform(3.5, 5.0))
        q = uneven_inputs(rng, n, span, float(rng.uniform(0.0, TWO_PI)), closed)
        z = curve("fourbar", d, q)
        if not np.all(np.isfinite(z)):
            return None
        sigma = noise_rel * target_scale(_rows(z))
        if sigma:
            z = z + rng.normal(0.0, sigma, n) + 1j * rng.normal(0.0, sigma, n)
        tm = None
        if timing != "free":
            tm = {"start": float(q[0]) if timing == "prescribed" else None,
                  "increments": [float(v) for v in np.diff(q)]}
        how = {"free": "free timing",
               "prescribed": "prescribed timing (start and increments)",
               "phase": "prescribed increments, start angle free"}[timing]
        kind = "closed (one crank turn)" if closed else f"open ({math.degrees(span):.0f}° arc)"
        desc = (f"{n} points of the coupler curve of a random Grashof crank-rocker "
                f"(numpy seed {seed}), {kind}, uneven input steps, {how}")
        if sigma:
            desc += f"; Gaussian noise, std {noise_rel:g} × scale"
        return _entry(name, desc, "fourbar", z, closed=closed, timing=tm,
                      source=(f"random crank-rocker, seed {seed}", d, q),
                      optimum_zero=not sigma, noise=sigma)

    return _accept(make, fourbar_designs(seed))


def fourbar_cusp(name: str, seed: int, n: int = 9) -> dict[str, Any]:
    """A four-bar coupler curve through a cusp: the coupler point placed at the
    coupler's instant centre at one crank angle (zero velocity there)."""
    rng = np.random.default_rng(seed + 1000)
    probe = _probe("fourbar")

    def make(d: dict[str, float]) -> dict[str, Any] | None:
        qc = float(rng.uniform(0.0, TWO_PI))
        x = np.array([d.get(v, 0.0) for v in probe.variables])
        m = probe.motion(x[None, :], np.array([[qc]]))
        ic, b, c = (m.instant_centre("coupler")[0, 0], m.point("B")[0, 0], m.point("C")[0, 0])
        if not np.isfinite(ic):
            return None
        u = (c - b) / abs(c - b)
        rc = (ic - b) / u  # the coupler point's coordinates in the frame (B, B -> C)
        if abs(rc) > 1.5:
            return None
        d = {**d, "rcx": float(rc.real), "rcy": float(rc.imag)}
        half = float(rng.uniform(0.8, 1.4))
        jitter = rng.uniform(-0.03, 0.03, n) * (2 * half / n)
        jitter[n // 2] = 0.0  # the middle target is the cusp itself
        q = qc + np.linspace(-half, half, n) + jitter
        v = curve("fourbar", d, np.array([qc]))
        if abs(v[0] - ic) > 1e-9:  # the rigid-point convention is not what it was thought
            raise RuntimeError("cusp: the coupler point is not at the instant centre")
        z = curve("fourbar", d, q)
        if not np.all(np.isfinite(z)):
            return None
        desc = (f"{n} points of a four-bar coupler curve with a cusp: a random crank-rocker "
                f"(numpy seed {seed}) with its coupler point at the coupler's instant centre "
                f"at crank angle {qc:.4f} rad (the middle target is the cusp), open "
                f"({math.degrees(2 * half):.0f}° arc), free timing")
        return _entry(name, desc, "fourbar", z, closed=False,
                      source=(f"crank-rocker seed {seed}, coupler point at the instant centre",
                              d, q), optimum_zero=True)

    return _accept(make, fourbar_designs(seed))


def linkage_sampled(name: str, linkage: str, seed: int, n: int) -> dict[str, Any]:
    """``n`` points, one turn, of ``linkage``'s curve at a perturbed default design."""
    rng = np.random.default_rng(seed + 1000)

    def make(d: dict[str, float]) -> dict[str, Any] | None:
        q = uneven_inputs(rng, n, TWO_PI, float(rng.uniform(0.0, TWO_PI)), True)
        z = curve(linkage, d, q)
        if not np.all(np.isfinite(z)):
            return None
        desc = (f"{n} points of the tracked-point curve of {linkage} at its default design "
                f"perturbed (lengths ±12 %, angles ±0.15 rad, numpy seed {seed}), closed "
                "(one crank turn), uneven input steps, free timing")
        return _entry(name, desc, linkage, z, closed=True,
                      source=(f"{linkage} default design perturbed, seed {seed}", d, q),
                      optimum_zero=True)

    return _accept(make, perturbed_designs(linkage, seed))


def shape(name: str, description: str, z: np.ndarray, closed: bool) -> dict[str, Any]:
    return _entry(name, description, "fourbar", z, closed=closed)


def generate() -> list[dict[str, Any]]:
    """Every benchmark entry, in order (deterministic)."""
    out = [
        _fourbar_sampled("fourbar-open-free", 11, 8, closed=False, timing="free"),
        _fourbar_sampled("fourbar-closed-free", 12, 12, closed=True, timing="free"),
        _fourbar_sampled("fourbar-closed-prescribed", 13, 12, closed=True, timing="prescribed"),
        _fourbar_sampled("fourbar-open-phase", 14, 7, closed=False, timing="phase"),
        _fourbar_sampled("fourbar-closed-noise", 15, 15, closed=True, timing="free",
                         noise_rel=0.01),
        _fourbar_sampled("fourbar-open-prescribed-noise", 16, 12, closed=False,
                         timing="prescribed", noise_rel=0.01),
        fourbar_cusp("fourbar-cusp", 17),
        linkage_sampled("stephenson3-closed", "stephenson3", 18, 12),
        linkage_sampled("eightbar_leg-closed", "eightbar_leg", 19, 12),
    ]
    x = np.linspace(0.0, 1.0, 6)
    out.append(shape(
        "straight-line",
        "six evenly spaced collinear points (a unit segment), open, free timing: a "
        "Chebyshev/Hoeken-type four-bar passes them approximately; no exact solution known",
        x + 0j, closed=False))
    t = np.linspace(0.0, TWO_PI, 16, endpoint=False)
    out.append(shape(
        "lemniscate",
        "16 points of the lemniscate of Gerono x = cos t, y = sin t cos t (a figure-eight, "
        "one crossing), closed, free timing; no exact solution known",
        np.cos(t) + 1j * np.sin(t) * np.cos(t), closed=True))
    t = np.linspace(0.0, TWO_PI, 20, endpoint=False)
    star = 0.5 * (np.exp(2j * t) + 0.7 * np.exp(-3j * t))
    out.append(shape(
        "star",
        "20 points of the five-pointed star z = (e^{2it} + 0.7 e^{-3it}) / 2 (a "
        "hypotrochoid with five self-crossings), closed, free timing: a four-bar coupler "
        "curve has at most three real double points, so no four-bar follows it",
        star, closed=True))
    return out


# --------------------------------------------------------------------- file
def load_problems(path: str | os.PathLike[str] = PROBLEMS_JSON) -> list[dict[str, Any]]:
    """The entries of ``problems.json``."""
    with open(path, encoding="utf-8") as fh:
        return list(json.load(fh)["problems"])


def _same_problem(a: dict[str, Any], b: dict[str, Any]) -> bool:
    keys = ("linkage", "targets", "closed", "timing", "constraints")
    return all(a.get(k) == b.get(k) for k in keys)


_NUM = r"(-?[0-9][0-9.eE+-]*)"
_PAIR = re.compile(r"\[\s+" + _NUM + r",\s+" + _NUM + r"\s+\]")


def write_problems(entries: list[dict[str, Any]],
                   path: str | os.PathLike[str] = PROBLEMS_JSON) -> None:
    """Write the entries (atomically: a temporary file and a rename)."""
    path = Path(path)
    text = json.dumps({"schema": SCHEMA, "generator": "benchmarks/paths/make_paths.py",
                       "problems": entries}, indent=1, allow_nan=False, ensure_ascii=False)
    text = _PAIR.sub(r"[\1, \2]", text)  # one [x, y] pair a line
    tmp = path.with_suffix(".json.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text + "\n")
    os.replace(tmp, path)


def update_best_known(name: str, value: float, by: str,
                      path: str | os.PathLike[str] = PROBLEMS_JSON,
                      design: dict[str, float] | None = None) -> bool:
    """Lower ``best_known`` of problem ``name`` to ``value`` (found ``by``) if it beats it.

    ``design`` (variable -> value) is the design that reaches it, stored as
    ``best_known_design``.  Never for an ``optimum_zero`` problem (its best known
    is exact).  Returns True when the file was changed.
    """
    entries = load_problems(path)
    for e in entries:
        if e["name"] != name:
            continue
        if e["optimum_zero"] or not math.isfinite(value):
            return False
        if e["best_known"] is not None and value >= e["best_known"]:
            return False
        e["best_known"], e["best_known_by"] = float(value), by
        e["best_known_design"] = None if design is None else dict(design)
        write_problems(entries, path)
        return True
    raise KeyError(f"no problem named {name!r} in {path}")


def merge_best(new: list[dict[str, Any]], old: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Keep an old entry's lower ``best_known`` where its problem is unchanged."""
    by_name = {e["name"]: e for e in old}
    for e in new:
        o = by_name.get(e["name"])
        if (o is None or e["optimum_zero"] or not _same_problem(e, o)
                or o.get("best_known") is None):
            continue
        if e["best_known"] is None or o["best_known"] < e["best_known"]:
            for k in ("best_known", "best_known_by", "best_known_design"):
                e[k] = o.get(k)
    return new


# --------------------------------------------------------------------- main
def check(path: Path) -> int:
    """Regenerate, compare with ``path`` and verify; print a table; the number of failures."""
    entries = generate()
    stored = {e["name"]: e for e in load_problems(path)} if path.exists() else {}
    fails = 0
    head = (f"{'name':30s} {'linkage':13s} {'N':>3s} {'D':>3s} {'closed':6s} {'timing':10s} "
            f"{'zero':4s} {'noise':>8s} {'src f/scale²':>12s} {'feas':4s} {'bnds':4s} "
            f"{'best_known':>11s} {'file':5s} ok")
    print(head)
    print("-" * len(head))
    for e in entries:
        v = verify(e)
        s = stored.get(e["name"])
        if s is None:
            infile = "NEW" if path.exists() else "-"
        else:
            infile = "same" if _same_problem(e, s) else "DIFF"
            v["ok"] = v["ok"] and verify(s)["ok"]  # the stored entry, its own source design
        ok = v["ok"] and infile not in ("DIFF", "NEW")
        fails += not ok
        tm = e["timing"]
        tdesc = "free" if tm is None else ("phase" if tm["start"] is None else "prescribed")
        best = (s or e)["best_known"]
        ratio = "-" if v["ratio"] is None else f"{v['ratio']:.2e}"
        yn = {True: "yes", False: "NO", None: "-"}
        print(f"{e['name']:30s} {e['linkage']:13s} {len(e['targets']):3d} {v['dim']:3d} "
              f"{e['closed']!s:6s} {tdesc:10s} {'yes' if e['optimum_zero'] else 'no':4s} "
              f"{e['noise']:8.2g} {ratio:>12s} {yn[v['feasible']]:4s} "
              f"{yn[v['within_bounds']]:4s} "
              f"{'null' if best is None else f'{best:.4g}':>11s} {infile:5s} "
              f"{'ok' if ok else 'FAIL ' + ','.join(v['violated'])}")
    missing = sorted(set(stored) - {e["name"] for e in entries})
    if missing:
        print(f"in the file but not generated: {', '.join(missing)}")
        fails += len(missing)
    print(f"{len(entries)} problems, {sum(e['optimum_zero'] for e in entries)} exact; "
          f"{'all checks passed' if not fails else f'{fails} FAILED'}"
          + ("" if path.exists() else f" ({path} not written yet)"))
    return fails


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--check", action="store_true",
                    help="rebuild every problem, verify the exact ones, print a table")
    ap.add_argument("--out", type=Path, default=PROBLEMS_JSON, help="the json file")
    a = ap.parse_args(argv)
    if a.check:
        return 1 if check(a.out) else 0
    entries = generate()
    bad = [e["name"] for e in entries if not verify(e)["ok"]]
    if bad:
        print(f"not written: these problems do not verify: {', '.join(bad)}", file=sys.stderr)
        return 1
    if a.out.exists():
        entries = merge_best(entries, load_problems(a.out))
    write_problems(entries, a.out)
    print(f"wrote {a.out}: {len(entries)} problems")
    return 0


if __name__ == "__main__":
    sys.exit(main())
