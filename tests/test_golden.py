"""Golden results: today's numbers, pinned bit for bit, so that a refactor can prove it
changed no result.

Every case of ``tests/golden/results.json`` (each problem x ``ga``, ``de``,
``lshade`` x seeds 1 and 2, at small explicit budgets) is rebuilt from the
settings stored with it and run again; its objective and every design value must
be bit-identical (compared as ``float.hex``), and so must its feasibility,
number of violated constraints and evaluation count.  Per problem,
``problem.evaluate`` on 64 fixed random designs (uniform in the bounds) and on
64 fixed designs near a synthesised one must give the same f and g bytes
(sha256), so a kinematics change that alters round-off is caught even
where no optimiser run notices it.

The cases are computed by ``tests/golden/make_goldens.py --emit`` in one
subprocess with one BLAS thread (its ``PINNED_ENV``: scipy's SLSQP, lshade's
polish, gives different last bits with one and with several OpenBLAS threads),
so the result does not depend on this machine's core count or on the test
process's own BLAS; only the selected cases are computed.

A failing case means a result changed.  If the change is intended, regenerate
with ``.venv/bin/python tests/golden/make_goldens.py`` (it prints what changed)
and state the reason in the commit message; see that script's docstring.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"


def _load_maker() -> Any:
    name = "_mechsynth_make_goldens"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, GOLDEN_DIR / "make_goldens.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


mg = _load_maker()
GOLDEN: dict[str, Any] = json.loads((GOLDEN_DIR / "results.json").read_text())
RUNS = GOLDEN["runs"]
EVALUATIONS = GOLDEN["evaluations"]

REGENERATE = (
    "if this change is intended, run `.venv/bin/python tests/golden/make_goldens.py` "
    "and state the reason for the changed golden(s) in the commit message"
)


def _short(problem: dict[str, Any]) -> dict[str, Any]:
    """A problem spec without its (long) target list."""
    if "targets" not in problem["settings"]:
        return problem
    return {**problem, "settings": {**problem["settings"], "targets": "<see results.json>"}}


def _header(case: dict[str, Any]) -> str:
    lines = [f"golden case {case['id']} changed:"]
    for k in ("problem", "algorithm", "seed"):
        v = _short(case[k]) if k == "problem" else case[k]
        lines.append(f"  {k}: {json.dumps(v)}")
    return "\n".join(lines)


def _settings_diff(old: dict[str, Any], new: dict[str, Any], what: str) -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        if k == "targets":
            continue
        if old.get(k, "<absent>") != new.get(k, "<absent>"):
            out.append(
                f"  resolved {what} setting {k}: {old.get(k, '<absent>')!r} -> "
                f"{new.get(k, '<absent>')!r}"
            )
    return out


def test_golden_file_is_complete() -> None:
    """results.json holds exactly the cases make_goldens.py defines (none dropped)."""
    assert [c["id"] for c in RUNS] == [c["id"] for c in mg.case_specs()]
    for stored, spec in zip(RUNS, mg.case_specs(), strict=True):
        for k in ("problem", "algorithm", "seed"):
            assert stored[k] == spec[k], (stored["id"], k)
    assert [e["id"] for e in EVALUATIONS] == list(mg.PROBLEMS)
    assert len(RUNS) == len(mg.PROBLEMS) * 3 * 2


@pytest.fixture(scope="module")
def computed(request: pytest.FixtureRequest) -> dict[str, dict[str, Any]]:
    """The selected golden cases, computed now: id -> record."""
    ids = sorted(
        {
            item.callspec.params["golden"]["id"]
            for item in request.session.items
            if item.module is sys.modules[__name__]
            and hasattr(item, "callspec")
            and "golden" in item.callspec.params
        }
    )
    cmd = [sys.executable, str(GOLDEN_DIR / "make_goldens.py"), "--emit", *ids]
    proc = subprocess.run(
        cmd,
        env={**os.environ, **mg.PINNED_ENV},
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd[:3])} failed ({proc.returncode}):\n{proc.stderr[-4000:]}")
    out = json.loads(proc.stdout)
    env = out["environment"]
    assert env["threads"] == mg.PINNED_ENV, env["threads"]
    got = {c["id"]: c for c in (*out["evaluations"], *out["runs"])}
    missing = set(ids) - set(got)
    assert not missing, f"make_goldens.py --emit did not compute {sorted(missing)}"
    got["environment"] = env
    return got


def _env_note(env: dict[str, Any]) -> str:
    gold = GOLDEN["environment"]
    keys = ("numpy", "scipy", "python", "machine", "cpu_features")
    diff = [k for k in keys if gold.get(k) != env.get(k)]
    if not diff:
        return ""
    return (
        "\n  note: the goldens were made in another environment "
        + "; ".join(f"{k}: {gold.get(k)} -> {env.get(k)}" for k in diff)
        + " (round-off may differ there; regenerate with that reason)"
    )


@pytest.mark.parametrize("golden", EVALUATIONS, ids=[e["id"] for e in EVALUATIONS])
def test_golden_evaluate(golden: dict[str, Any], computed: dict[str, Any]) -> None:
    """f and g of 64 fixed random designs are bit-identical."""
    new = computed[golden["id"]]
    for name in ("uniform", "near"):
        if new["dim"] != golden["dim"] or new[name]["x_sha256"] != golden[name]["x_sha256"]:
            pytest.fail(
                f"evaluate golden {golden['id']}: the {name} designs themselves changed "
                f"(numpy's default_rng, or the problem's bounds or dimension "
                f"{golden['dim']} -> {new['dim']}){_env_note(computed['environment'])}"
            )
    diffs = mg.compare_evaluate(golden, new)
    if diffs:
        pytest.fail(
            f"evaluate golden {golden['id']} changed:\n"
            f"  problem: {json.dumps(_short(golden['problem']))}\n    "
            + "\n    ".join(diffs)
            + _env_note(computed["environment"])
            + f"\n{REGENERATE}"
        )


@pytest.mark.parametrize("golden", RUNS, ids=[c["id"] for c in RUNS])
def test_golden_run(golden: dict[str, Any], computed: dict[str, Any]) -> None:
    """Objective, design, feasibility, violations and evaluations are bit-identical."""
    new = computed[golden["id"]]
    diffs = mg.compare_run(golden, new)
    if diffs:
        info = golden.get("info", {})
        lines = [_header(golden), *(f"  {d}" for d in diffs)]
        lines += _settings_diff(
            info.get("algorithm_settings", {}), new["info"]["algorithm_settings"], "algorithm"
        )
        lines += _settings_diff(
            info.get("problem_settings", {}), new["info"]["problem_settings"], "problem"
        )
        lines.append(f"  message: {info.get('message')!r} -> {new['info']['message']!r}")
        note = _env_note(computed["environment"])
        if note:
            lines.append(note.lstrip("\n"))
        lines.append(REGENERATE)
        pytest.fail("\n".join(lines))
