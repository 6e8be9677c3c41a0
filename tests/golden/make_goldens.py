"""Regenerate the golden results of ``tests/test_golden.py``: ``tests/golden/results.json``.

Run it from the repository root::

    .venv/bin/python tests/golden/make_goldens.py            # rewrite results.json
    .venv/bin/python tests/golden/make_goldens.py --dry-run  # only show what would change

It runs every case below (each problem x ``ga``, ``de``, ``lshade`` x seeds 1
and 2, at small explicit budgets) and pins, bit for bit, what today's code
computes: the objective and every design value (as ``float.hex``), feasibility,
the number of violated constraints and the evaluation count; and per problem
``problem.evaluate(X)`` on 64 fixed random designs uniform in the bounds and on
64 fixed designs near a fixed anchor design (sha256 of the float64 bytes of f
and g, every f and some g values as hex).  Then it prints every difference
against the old file and writes the new one.

The goldens exist to prove that a refactor changes no result.  **A commit that
changes a golden must say in its commit message why that result changed**
(which change moved which cases, and why the new value is right, e.g. "fixed
the sign of eq. 28: every biped case moves"); a golden that changes without a
stated reason is a regression.  Paste this script's output into the message.

The settings of every case are explicit and stored in results.json beside the
case (nothing comes from :mod:`mechsynth.presets`), so a change of a preset moves
no golden; a change of an algorithm's or problem's own default does move the
cases that rely on it, and the resolved settings stored with each case (``info``)
show which default changed.

Every golden is computed with one BLAS thread (:data:`PINNED_ENV`; this script
re-executes itself with it, the test runs it as a subprocess with it): scipy's
SLSQP, the polish of every ``lshade`` case, gives different last bits with one
and with several OpenBLAS threads, so without the pin the lshade goldens would
depend on the machine's core count (or on ``OPENBLAS_NUM_THREADS``).

Bit-identity still holds for one platform only: CPU (numpy's SIMD loops and
OpenBLAS's kernels depend on it), numpy and scipy (results.json records them
under ``environment``); on another machine the goldens may differ by round-off
and must be regenerated there, with that reason.

The test runs ``make_goldens.py --emit ID ...`` (the selected cases, computed by
this file's :func:`compute`, as JSON on stdout) and compares with this file's
:func:`compare_run` and :func:`compare_evaluate`, so the test and this script
compute and compare every golden the same way.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results.json"
SCHEMA = "mechsynth.golden/1"

#: environment of every golden computation: one BLAS / OpenMP thread (see the docstring).
PINNED_ENV: dict[str, str] = {
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "BLIS_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
}

SEEDS = (1, 2)
#: seed and size of the fixed random designs of :func:`pin_evaluate`.
EVAL_SEED = 12345
EVAL_N = 64
#: relative size (of each variable's bound span) of the perturbations around the anchor.
NEAR_SCALE = 1e-3
#: rows of g whose first :data:`G_SAMPLES_PER_ROW` finite entries are pinned as hex.
G_SAMPLE_ROWS = (0, 31, 63)
G_SAMPLES_PER_ROW = 6

#: 8 points on the ellipse x = cos t, y = 0.5 sin t, t = 0°, 45°, ..., 315°, and the
#: first point again: a closed path, in metres.
ELLIPSE: list[list[float]] = [
    [1.0, 0.0],
    [0.7071067811865476, 0.3535533905932738],
    [0.0, 0.5],
    [-0.7071067811865476, 0.3535533905932738],
    [-1.0, 0.0],
    [-0.7071067811865476, -0.3535533905932738],
    [0.0, -0.5],
    [0.7071067811865476, -0.3535533905932738],
    [1.0, 0.0],
]

#: problem id -> {"name", "settings"}; ``path`` problems are built with
#: :func:`mechsynth.problemfile.path_problem`, the others with
#: :func:`mechsynth.problems.get_problem`.
PROBLEMS: dict[str, dict[str, Any]] = {
    "knee": {"name": "knee", "settings": {}},
    "knee-fourbar": {"name": "knee", "settings": {"formulation": "fourbar"}},
    "biped-variables": {"name": "biped", "settings": {"cranks": "variables"}},
    "biped-solved": {"name": "biped", "settings": {"cranks": "solved"}},
    "path-free": {"name": "path", "settings": {"targets": ELLIPSE, "unit": "m"}},
    # 8 increments of 45°: one crank turn through the closed path, start free
    "path-timed": {
        "name": "path",
        "settings": {"targets": ELLIPSE, "unit": "m", "timing": "step=45"},
    },
}

#: per problem a fixed design (the variables in order, as float.hex: the lshade
#: seed-1 result of the first goldens), around which :func:`pin_evaluate` puts its
#: second set of designs: uniform random designs rarely assemble (every biped and
#: path one gives f = inf), designs near a synthesised one mostly do.
# fmt: off
ANCHORS: dict[str, list[str]] = {
    "knee": [
        "0x1.3967403970d6cp+5", "0x1.71075ef08ef49p+2", "0x1.1f1ab3e56892ap+5",
        "0x1.330bee25dadd2p+5", "0x1.7a662d6cfa74ap+4", "0x1.9ccd1af559a54p+5",
        "0x1.b3400e0ab4a0bp+4", "0x1.b6614d3edfb6dp+5", "0x1.86dfdac2e0c08p+5",
        "0x1.f53303ee573e7p+4", "0x1.d2c413b5bc938p+2", "-0x1.108b4d32c4d0dp+5",
        "0x1.fd58028291956p-2", "0x1.e7d8f59683794p+0", "0x1.2641ed784eef7p+2",
        "0x1.e35de956278a2p+1", "0x1.6e21de622842fp+1", "0x1.031b8e13c40b0p+1",
        "0x1.e7e1f6856c601p+0",
    ],
    "knee-fourbar": [
        "0x1.c4938c0f0146cp+5", "0x1.74ef1f7c16c51p+4", "0x1.144d547298188p+5",
        "0x1.7c39cfa892698p+5", "0x1.157b629c12a5ap+5", "-0x1.a006eb5ab5c7fp+4",
        "0x1.365c2adc31e99p+2", "0x1.46e014157d510p+0", "0x1.3f9f0e08b25b7p+0",
        "0x1.31b48e009a238p+0", "0x1.9c49cd2cce646p-1", "0x1.0a34f147c00cdp+2",
        "0x1.a63ccb4927ca0p+0",
    ],
    "biped-variables": [
        "0x1.36f2283f282a4p-3", "0x1.9f2d56b8cc954p-6", "0x1.b1327065e930fp-4",
        "0x1.4e873e78fd11ap-3", "0x1.2038adfdcaaa4p-3", "0x1.c1c4f5d8662efp-6",
        "0x1.03efbdf73ec81p-3", "0x1.e21375fdad658p-4", "0x1.3b8d3a553447cp-3",
        "0x1.0d68d799d5c9fp-4", "0x1.bb2f7614aed8fp-4", "0x1.b3eb73fbcf17cp-4",
        "0x1.73d5e743f9509p-4", "0x1.73ba2ec7bb870p-3", "0x1.2497f6766f8b5p+2",
        "0x1.e930de2b41297p+1", "0x1.6c13155a4bfa0p-5", "0x1.f419d369c4521p-3",
        "0x1.27925fdc139fdp-4", "0x1.82ef0b97a754ep+2", "0x1.025263b94c7acp+1",
        "0x1.52ce45760b13fp+2", "0x1.8358aac3f937fp+2", "0x1.4fa94f6ab8defp+2",
        "0x1.398219634260ap+2", "0x1.3bd311b287e0dp+2", "0x1.2824207b5100dp+2",
        "0x1.28a764d1dce9ep+2", "0x1.def55b549eb91p+1", "0x1.11ce947421055p+2",
        "0x1.21e4f0c3c8154p+2", "0x1.bd3e6d14d4421p+1", "0x1.62ab138f59d65p+1",
        "0x1.132996132a796p+1", "0x1.f53a339a546cap+0", "0x1.ae8d4571a6ad4p+0",
        "0x1.8e8a943c0af3bp+2",
    ],
    "biped-solved": [
        "0x1.3ba64d5d6582cp-3", "0x1.3e57925301f59p-5", "0x1.7582b00e63ba1p-4",
        "0x1.e5e934e3cc260p-4", "0x1.0907070160df1p-3", "0x1.3dc11bc18358dp-6",
        "0x1.0711c58e60c2ap-4", "0x1.a76a8c0210d5fp-4", "0x1.e6f4c9452072ap-5",
        "0x1.96ea56b583410p-4", "0x1.11c012096fca4p-4", "0x1.eceb40151f3b7p-4",
        "0x1.bfd9071553ffdp-5", "0x1.33dcb560d1c10p-3", "0x1.079ea0d76520fp-3",
        "0x1.6a19ff226ab58p-1", "0x1.2d09542ce68e6p-2",
    ],
    "path-free": [
        "0x1.9507c5e8bcd4cp+1", "-0x1.9c70b49a23863p+1", "-0x1.7a585be3833bdp+1",
        "0x1.f4c1978ef31aap+2", "0x1.253b4fc1fadbdp-1", "0x1.47f66a0dd68a8p+2",
        "0x1.b5accf3544397p+2", "-0x1.306157f381f66p+1", "-0x1.fdbff1cb7ae04p+1",
        "-0x1.0cbcbb896c81ep+0", "0x1.9eb6e6fe43e0fp-4", "0x1.e2b6593809695p-1",
        "0x1.4d4682b65f46cp-1", "0x1.329a7a43515c6p-3", "0x1.3d718b6b88b67p-7",
        "0x1.7d7fef83a92edp-4", "0x1.14f2cef4316dap+2", "-0x1.8507057b72205p-1",
        "0x1.bd92f1054ea04p-1",
    ],
    "path-timed": [
        "0x1.5a6ff9eddfcbcp+1", "-0x1.e11bab4000118p+1", "0x1.8b7a0fac2726cp+1",
        "0x1.093081ec8b5a6p+3", "0x1.6dc1f4555e8d1p-1", "0x1.aa9ce9ee9797cp+2",
        "0x1.10df58b0c9e74p+2", "0x1.556b8df7ca0b0p-1", "-0x1.262139be823f9p+2",
        "0x1.7c66473cb8018p+2", "0x1.f49c8f15a4d48p-2",
    ],
}
# fmt: on

#: algorithm settings of every problem (budgets small enough for the test to be fast).
_GA = {"pop_size": 40, "generations": 30}
_DE = {"pop_size": 20, "generations": 100}
_LSHADE = {"max_evaluations": 4000, "restarts": 1}
ALGORITHMS: dict[str, dict[str, dict[str, Any]]] = {
    "knee": {"ga": _GA, "de": _DE, "lshade": _LSHADE},
    "knee-fourbar": {"ga": _GA, "de": _DE, "lshade": _LSHADE},
    # pop_size 20 makes the sector runs long enough for lshade to stratify on
    # theta1 (4 sector runs + 1 restart + the refine run + the polish)
    "biped-variables": {
        "ga": _GA,
        "de": _DE,
        "lshade": {"max_evaluations": 8000, "restarts": 1, "pop_size": 20},
    },
    # about 4e3 evaluations/s: a few hundred evaluations each
    "biped-solved": {
        "ga": {"pop_size": 20, "generations": 10},
        "de": {"pop_size": 20, "generations": 10},
        "lshade": {"max_evaluations": 400, "restarts": 1},
    },
    "path-free": {"ga": _GA, "de": _DE, "lshade": _LSHADE},
    "path-timed": {"ga": _GA, "de": _DE, "lshade": _LSHADE},
}


# ------------------------------------------------------------------ helpers
def hexf(v: float) -> str:
    """``float.hex`` of a Python or numpy float (bit-exact, NaN as ``nan``)."""
    return float(v).hex()


def unhex(s: str) -> float:
    return float.fromhex(s)


def rel_diff(a: float, b: float) -> float:
    """|a − b| / max(|a|, |b|) (0 for equal values, NaN where either is NaN)."""
    if a == b:
        return 0.0
    if math.isnan(a) or math.isnan(b):
        return math.nan
    den = max(abs(a), abs(b))
    return abs(a - b) / den if den > 0 and math.isfinite(den) else math.inf


def build_problem(spec: dict[str, Any]) -> Any:
    """The problem of a stored ``{"name", "settings"}`` spec."""
    settings = dict(spec["settings"])
    if spec["name"] == "path":
        from mechsynth.problemfile import path_problem

        targets = settings.pop("targets")
        return path_problem(targets, **settings)
    from mechsynth.problems import get_problem

    return get_problem(spec["name"], **settings)


def _sha(a: np.ndarray) -> str:
    """sha256 of float64 bytes; every NaN made the same quiet NaN first (its sign and
    payload are not results)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    a = np.where(np.isnan(a), np.nan, a)
    return hashlib.sha256(a.tobytes()).hexdigest()


def _pin_set(problem: Any, X: np.ndarray) -> dict[str, Any]:
    with np.errstate(all="ignore"):
        ev = problem.evaluate(X)
    f, g = np.asarray(ev.f, dtype=float), np.asarray(ev.g, dtype=float)
    g_samples = {}
    for i in G_SAMPLE_ROWS:
        for j in np.flatnonzero(np.isfinite(g[i]))[:G_SAMPLES_PER_ROW]:
            g_samples[f"{i},{j}"] = hexf(g[i, j])
    return {
        "x_sha256": _sha(X),
        "f_shape": list(f.shape),
        "g_shape": list(g.shape),
        "f_sha256": _sha(f),
        "g_sha256": _sha(g),
        "f": [hexf(v) for v in f],
        "g_samples": g_samples,
        "n_finite_f": int(np.count_nonzero(np.isfinite(f))),
        "n_feasible": int(np.count_nonzero(ev.feasible)),
        "n_nonfinite_g": int(np.count_nonzero(~np.isfinite(g))),
    }


def pin_evaluate(problem: Any, anchor: list[str]) -> dict[str, Any]:
    """``problem.evaluate`` on two fixed sets of :data:`EVAL_N` designs.

    ``uniform``: uniform in the bounds (``default_rng(EVAL_SEED)``); ``near``: the
    ``anchor`` design (float.hex strings) and ``EVAL_N − 1`` normal perturbations of
    it (:data:`NEAR_SCALE` of each bound span, the same generator continued),
    clipped to the bounds.
    """
    rng = np.random.default_rng(EVAL_SEED)
    lo = np.asarray(problem.lower, dtype=float)
    hi = np.asarray(problem.upper, dtype=float)
    uniform = rng.uniform(lo, hi, size=(EVAL_N, problem.dim))
    x0 = np.array([unhex(h) for h in anchor])
    if x0.shape != lo.shape:
        raise ValueError(f"anchor has {x0.size} values, the problem {lo.size} variables")
    step = NEAR_SCALE * (hi - lo) * rng.standard_normal((EVAL_N - 1, problem.dim))
    near = np.clip(np.vstack([x0, x0 + step]), lo, hi)
    return {
        "dim": int(problem.dim),
        "uniform": _pin_set(problem, uniform),
        "near": _pin_set(problem, near),
    }


def run_case(case: dict[str, Any]) -> dict[str, Any]:
    """Run one stored case; the pinned fields (hex strings) and some information."""
    from mechsynth.algorithms import get_algorithm
    from mechsynth.run import jsonable, run

    problem = build_problem(case["problem"])
    algorithm = get_algorithm(case["algorithm"]["name"], **case["algorithm"]["settings"])
    with np.errstate(all="ignore"):
        r = run(problem, algorithm, seed=case["seed"])
    info: dict[str, Any] = {
        "objective": r.objective,
        "message": r.message,
        "problem_settings": r.problem_settings,
        "algorithm_settings": r.algorithm_settings,
    }
    ex = r.algorithm_extra
    if case["algorithm"]["name"] == "lshade":
        info["lshade"] = {
            "runs": len(ex.get("runs") or []),
            "stratified_runs": ex.get("stratified_runs"),
            "stratify_note": ex.get("stratify_note"),
            "refine": ex.get("refine"),
            "polish_budget": ex.get("polish_budget"),
            "polish": {
                k: v
                for k, v in (ex.get("polish") or {}).items()
                if k in ("nfev", "improved", "skipped", "message")
            },
        }
    return {
        "objective": hexf(r.objective),
        "design": {k: hexf(v) for k, v in r.design.items()},
        "feasible": bool(r.feasible),
        "n_violated": int(r.n_violated),
        "evaluations": int(r.evaluations),
        "info": jsonable(info),
    }


def case_specs() -> list[dict[str, Any]]:
    """Every case: id, problem spec, algorithm name and settings, seed."""
    out = []
    for pid, pspec in PROBLEMS.items():
        for alg, settings in ALGORITHMS[pid].items():
            for seed in SEEDS:
                out.append(
                    {
                        "id": f"{pid}/{alg}/seed{seed}",
                        "problem": pspec,
                        "algorithm": {"name": alg, "settings": settings},
                        "seed": seed,
                    }
                )
    return out


PINNED = ("objective", "design", "feasible", "n_violated", "evaluations")


def compare_run(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """Human-readable differences of the pinned fields of one case (empty: identical)."""
    out = []
    if old["objective"] != new["objective"]:
        a, b = unhex(old["objective"]), unhex(new["objective"])
        out.append(f"objective {a!r} -> {b!r} (rel. diff {rel_diff(a, b):.3g})")
    od, nd = old["design"], new["design"]
    if list(od) != list(nd):
        out.append(f"design variables {list(od)} -> {list(nd)}")
    for k in od:
        if k in nd and od[k] != nd[k]:
            a, b = unhex(od[k]), unhex(nd[k])
            out.append(f"design {k} {a!r} -> {b!r} (rel. diff {rel_diff(a, b):.3g})")
    for k in ("feasible", "n_violated", "evaluations"):
        if old[k] != new[k]:
            out.append(f"{k} {old[k]!r} -> {new[k]!r}")
    return out


def compare_evaluate(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """Differences of two :func:`pin_evaluate` records (empty: identical)."""
    out = []
    if set(old) != set(new) or any(set(old[n]) != set(new[n]) for n in ("uniform", "near")):
        return [f"record layout changed: {sorted(old)} -> {sorted(new)}"]
    if old["dim"] != new["dim"]:
        return [f"dim {old['dim']} -> {new['dim']}"]
    for name in ("uniform", "near"):
        o, w = old[name], new[name]
        for k, v in o.items():
            u = w.get(k)
            if v == u:
                continue
            if k == "f":
                bad = [i for i, (a, b) in enumerate(zip(v, u, strict=True)) if a != b]
                for i in bad[:8]:
                    a, b = unhex(v[i]), unhex(u[i])
                    out.append(f"{name} f[{i}] {a!r} -> {b!r} (rel. diff {rel_diff(a, b):.3g})")
                if len(bad) > 8:
                    out.append(f"{name} f: {len(bad)} of {len(v)} values differ")
            elif k == "g_samples":
                for s, h in v.items():
                    a = unhex(h)
                    b = unhex(u[s]) if s in u else math.nan
                    if s not in u or u[s] != h:
                        out.append(f"{name} g[{s}] {a!r} -> {b!r} (rel. diff {rel_diff(a, b):.3g})")
            else:
                out.append(f"{name} {k} {v!r} -> {u!r}")
    return out


def environment() -> dict[str, Any]:
    """What the bits depend on besides the code (recorded, not compared)."""
    import scipy

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:  # pragma: no cover - other numpy layouts
        feats = {}
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_features": sorted(k for k, v in feats.items() if v),
        "threads": {k: os.environ.get(k) for k in PINNED_ENV},
    }


def compute(ids: list[str] | None = None) -> dict[str, Any]:
    """The goldens of the given evaluation/run ids (None: all), and the environment."""
    want = None if ids is None else set(ids)
    evaluations = []
    for pid, pspec in PROBLEMS.items():
        if want is None or pid in want:
            rec = pin_evaluate(build_problem(pspec), ANCHORS[pid])
            evaluations.append({"id": pid, "problem": pspec, **rec})
    runs = []
    for spec in case_specs():
        if want is None or spec["id"] in want:
            t = time.perf_counter()
            res = run_case(spec)
            res["info"]["seconds"] = round(time.perf_counter() - t, 3)
            runs.append({**spec, **res})
    return {"environment": environment(), "evaluations": evaluations, "runs": runs}


def make() -> dict[str, Any]:
    """Compute every golden (the content of results.json)."""
    got = compute()
    return {
        "schema": SCHEMA,
        "note": (
            "Golden results of today's code, pinned bit for bit by tests/test_golden.py. "
            "Regenerate with .venv/bin/python tests/golden/make_goldens.py; a commit that "
            "changes a golden must state the reason in its commit message."
        ),
        "environment": got["environment"],
        "eval_seed": EVAL_SEED,
        "eval_n": EVAL_N,
        "near_scale": NEAR_SCALE,
        "evaluations": got["evaluations"],
        "runs": got["runs"],
    }


def report_changes(old: dict[str, Any] | None, new: dict[str, Any]) -> int:
    """Print what changed from ``old`` to ``new``; the number of changed/added/removed items."""
    if old is None:
        print(
            f"no old {RESULTS.name}: {len(new['runs'])} runs and "
            f"{len(new['evaluations'])} evaluations pinned"
        )
        return len(new["runs"]) + len(new["evaluations"])
    n = 0
    if old.get("environment") != new["environment"]:
        print(f"environment: {old.get('environment')} -> {new['environment']}")
    for section, cmp in (("evaluations", compare_evaluate), ("runs", compare_run)):
        o = {c["id"]: c for c in old.get(section, [])}
        w = {c["id"]: c for c in new[section]}
        for cid in w:
            if cid not in o:
                print(f"{section} {cid}: new")
                n += 1
                continue
            diffs = []
            if section == "runs":
                for k in ("problem", "algorithm", "seed"):
                    if o[cid][k] != w[cid][k]:
                        diffs.append(f"{k} {o[cid][k]!r} -> {w[cid][k]!r}")
            elif o[cid]["problem"] != w[cid]["problem"]:
                diffs.append(f"problem {o[cid]['problem']!r} -> {w[cid]['problem']!r}")
            diffs += cmp(o[cid], w[cid])
            if diffs:
                n += 1
                print(f"{section} {cid}: CHANGED")
                for d in diffs:
                    print(f"    {d}")
        for cid in o:
            if cid not in w:
                print(f"{section} {cid}: removed")
                n += 1
    print(f"{n} golden(s) changed" if n else "no golden changed")
    return n


def pinned() -> bool:
    """True when this process runs with :data:`PINNED_ENV`."""
    return all(os.environ.get(k) == v for k, v in PINNED_ENV.items())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dry-run", action="store_true", help="compare only; do not write")
    ap.add_argument(
        "--emit",
        nargs="*",
        metavar="ID",
        help="print the goldens of these ids (all if none) as JSON on stdout; write nothing",
    )
    args = ap.parse_args(argv)
    if not pinned():
        # BLAS reads its thread count when it is loaded: start again with it pinned
        sys.stdout.flush()
        script = str(Path(__file__).resolve())
        argv = sys.argv[1:] if argv is None else argv
        os.execve(sys.executable, [sys.executable, script, *argv], {**os.environ, **PINNED_ENV})
    if args.emit is not None:
        json.dump(compute(args.emit or None), sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
        return 0
    old = json.loads(RESULTS.read_text()) if RESULTS.exists() else None
    t = time.perf_counter()
    new = make()
    print(f"computed {len(new['runs'])} runs in {time.perf_counter() - t:.1f} s")
    n = report_changes(old, new)
    for c in new["runs"]:
        if not c["feasible"]:
            print(f"note: {c['id']} ends infeasible ({c['n_violated']} violated)")
    if not args.dry_run:
        RESULTS.write_text(json.dumps(new, indent=1, allow_nan=False) + "\n")
        print(f"wrote {RESULTS}")
    return 1 if (args.dry_run and n) else 0


if __name__ == "__main__":
    sys.exit(main())
