"""The README as a test: every command it shows runs, every Python block executes.

* Every shell command in the README's ``bash`` blocks and every ``mechsynth …``
  command in its tables and text (inline code) runs, in README order, in one
  temporary folder, and must exit 0.  Commands that search for minutes get a
  small budget appended (:func:`budgeted`: the flag a user would pass to shorten
  them); everything else runs exactly as written.  The files the README says a
  command writes must exist afterwards (:data:`WRITES`).
* The quick start's install-and-run line runs its ``mechsynth`` part (the
  install is what CI itself does on a fresh clone: ``.ci/run``).
* Every ``python`` block runs, in order, in one namespace; every ``toml`` block
  parses (a linkage description compiles).
* Every ``python benchmarks/…`` command is checked by its own argument parser
  (the arguments must be accepted; the benchmark itself is run by hand).

A command the README shows with a placeholder in capitals (``ID``, ``FILE``) is
a synopsis, not a command, and must be written so in inline code only.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
MECHSYNTH = Path(sys.executable).with_name("mechsynth")

#: files a command is said to write (checked after it ran), by command prefix.
WRITES: dict[str, list[str]] = {
    "mechsynth run knee": ["out/knee-lshade-seed1/result.json", "out/knee-lshade-seed1/result.png"],
    "mechsynth example path > path.toml": ["path.toml"],
    "mechsynth run path.toml": ["out/path/result.json"],
    "mechsynth study cr-sweep": ["out/cr-sweep/runs.sqlite", "out/cr-sweep/report.md",
                                 "out/cr-sweep/cells.csv", "out/cr-sweep/runs.csv",
                                 "out/cr-sweep/boxplot.png"],
    "mechsynth front knee": ["out/front/L80.json", "out/front/front.json",
                             "out/front/front.csv"],
    "mechsynth front knee --objectives": ["out/pareto/pareto.json", "out/pareto/P001.json"],
    "mechsynth export out/knee-lshade-seed1/result.json --dxf knee.dxf": ["knee.dxf"],
    "mechsynth animate out/knee-lshade-seed1/result.json": ["out/knee-lshade-seed1/result.gif"],
    "mechsynth animate out/knee-lshade-seed1/result.json --out knee.mp4": ["knee.mp4"],
    "mechsynth report out/knee-lshade-seed1/result.json": ["out/knee-lshade-seed1/result.html"],
    "mechsynth report out/cr-sweep/runs.sqlite": ["out/cr-sweep/runs.html"],
    "mechsynth report out/front": ["out/front/report.html"],
    "mechsynth report out/pareto": ["out/pareto/report.html"],
    "mechsynth export out/knee-lshade-seed1/result.json --dxf knee.dxf --svg knee.svg":
        ["knee.dxf", "knee.svg"],
    "mechsynth run function": ["out/function-lshade-seed1/result.json"],
    "mechsynth runs export --csv runs.csv": ["runs.csv"],
}

#: input files the README's commands read, as a user would have them.
FIXTURES: dict[str, str] = {
    "points.csv": "x_mm,y_mm\n0,0\n20,5\n40,15\n60,20\n80,15\n100,5\n",
    "poses.csv": "x_mm,y_mm,angle_deg\n0,0,0\n20,5,10\n40,15,20\n60,20,30\n80,15,40\n",
    "ankle.csv": "x_mm,y_mm,t_s,tol_mm\n0,0,0,1\n20,5,0.1,1\n40,15,0.2,1\n60,20,0.3,1\n"
                 "80,15,0.4,1\n100,5,0.5,2\n60,-5,0.6,2\n20,-5,0.7,2\n",
    "drawing.svg": '<svg xmlns="http://www.w3.org/2000/svg" width="120mm" height="80mm" '
                   'viewBox="0 0 120 80"><path d="M 10 40 C 10 0 110 0 110 40 '
                   'C 110 80 10 80 10 40 Z"/></svg>\n',
}


def _code_blocks(lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", README, flags=re.S | re.M)


def _strip_comment(line: str) -> str:
    """A shell line without its trailing ``# comment`` (outside quotes)."""
    out, quote = [], None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            break
        out.append(ch)
    return "".join(out).strip()


def shell_commands() -> list[str]:
    """Every command of the README, in order: bash-block lines and inline commands."""
    cmds: list[tuple[int, str]] = []
    for m in re.finditer(r"^```bash\n(.*?)^```", README, flags=re.S | re.M):
        for k, line in enumerate(m.group(1).splitlines()):
            c = _strip_comment(line)
            if c:
                cmds.append((m.start() + k, c))
    blocks = [(m.start(), m.end()) for m in re.finditer(r"^```.*?^```", README, re.S | re.M)]
    for m in re.finditer(r"`((?:mechsynth|python benchmarks/)[^`]*)`", README):
        if any(a <= m.start() < b for a, b in blocks):
            continue
        cmds.append((m.start(), " ".join(m.group(1).split())))  # a span may wrap a line
    cmds.sort()
    seen, out = set(), []
    for _, c in cmds:
        if c not in seen:
            seen.add(c)
            out.append(c)
    return out


def is_synopsis(cmd: str) -> bool:
    """A command written with a capitalised placeholder (``runs show ID``)."""
    words = shlex.split(cmd)
    return any(re.fullmatch(r"[A-Z][A-Z_.]*(\.[a-z]+)?|<[^>]*>", w) for w in words[1:])


def budgeted(cmd: str) -> str:
    """The command with a small budget where it would search for minutes."""
    words = shlex.split(cmd.split(">")[0]) if ">" in cmd else shlex.split(cmd)
    if words[:2] == ["mechsynth", "run"] and not {"--max-evals", "--generations",
                                                  "--max-time"} & set(words):
        return cmd + " --max-evals 3000"  # the quick start too: its full run is timed by hand
    if words[:3] == ["mechsynth", "study", "cr-sweep"] and "--show" not in words:
        return cmd + " --generations 3 --seeds 2"
    if words[:2] == ["mechsynth", "study"] and words[2].endswith(".toml"):
        return cmd + " --generations 3 --seeds 2"
    if words[:3] == ["mechsynth", "front", "knee"] and "--levels" in words:
        return cmd + " --max-evals 14000 --level-evals 1000"  # the least budgets
    if words[:3] == ["mechsynth", "front", "knee"] and "--objectives" in words:
        # the term anchors' least budget (2,000 each out of their 0.3 share: 7,000 per
        # term other than the polode, whose anchor has its own), the least ε levels
        terms = words[words.index("--objectives") + 1].split(",")
        anchors = max(1, len([t for t in terms if t != "polode"]))
        return cmd + f" --max-evals {7000 * anchors} --level-evals 1000"
    if words[:3] == ["mechsynth", "front", "knee"]:
        return cmd + " --bounds 60,80 --max-evals 4000"
    if words[:2] == ["mechsynth", "animate"] and "--frames" not in words:
        return cmd + " --frames 8"
    return cmd


def _quick_start_part(cmd: str) -> str | None:
    """The mechsynth part of a quick-start line ``venv && pip install && CMD``."""
    if "pip install" not in cmd:
        return cmd
    last = cmd.split("&&")[-1].strip()
    if last.startswith(".venv/bin/mechsynth"):
        return last.replace(".venv/bin/mechsynth", "mechsynth", 1)
    return None  # the test-suite line: CI runs it (.ci/run)


COMMANDS = shell_commands()
BENCHMARKS = [c for c in COMMANDS if c.startswith("python benchmarks/")]
CLI = [c for c in COMMANDS if c not in BENCHMARKS]


def test_the_readme_has_commands_and_blocks():
    assert len(CLI) >= 20 and len(BENCHMARKS) >= 5 and _code_blocks("python")


def test_quick_start_is_two_commands():
    qs = README[README.index("## Quick start"):]
    block = re.search(r"```bash\n(.*?)```", qs, re.S).group(1)
    lines = [ln for ln in block.splitlines() if ln.strip()]
    assert len(lines) == 2
    assert lines[1].endswith(".venv/bin/pytest")
    ci = (ROOT / ".ci" / "run").read_text()
    assert "pip install -q '.[test]' && .venv/bin/pytest" in ci


def _named_toml_blocks() -> dict[str, str]:
    """The README's TOML blocks whose first line names their file (``# stable.toml: …``),
    written as that file for the commands that read it."""
    out = {}
    for block in _code_blocks("toml"):
        m = re.match(r"# ([\w.-]+\.toml):", block)
        if m:
            out[m.group(1)] = block
    return out


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    for name, text in {**FIXTURES, **_named_toml_blocks()}.items():
        (d / name).write_text(text)
    return d


def _run(cmd: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PATH": f"{MECHSYNTH.parent}{os.pathsep}{os.environ.get('PATH', '')}",
           "COLUMNS": "200"}
    return subprocess.run(cmd, shell=True, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600, executable=shutil.which("bash"))


@pytest.mark.skipif(not MECHSYNTH.exists(), reason=f"no mechsynth script beside {sys.executable}")
def test_every_readme_command_runs(workdir):
    ran = []
    for cmd in CLI:
        part = _quick_start_part(cmd)
        if part is None:
            continue
        if is_synopsis(part):
            pytest.fail(f"README command with a placeholder in a runnable place: {part!r}")
        full = budgeted(part)
        p = _run(full, workdir)
        assert p.returncode == 0, f"README command failed: {full}\n{p.stdout[-2000:]}\n" \
                                  f"{p.stderr[-2000:]}"
        assert "Traceback" not in p.stderr, full
        for prefix, files in WRITES.items():
            if part == prefix or (part.startswith(prefix + " ") and prefix != "mechsynth run knee"):
                for f in files:
                    assert (workdir / f).exists(), f"{part!r} did not write {f}"
        ran.append(part)
    assert len(ran) >= 20


def _parse_only(script: Path, argv: list[str]) -> argparse.Namespace:
    """Run ``script``'s ``main()`` until its parser has accepted ``argv``."""

    class Parsed(Exception):
        pass

    captured: dict[str, Any] = {}
    real = argparse.ArgumentParser.parse_args

    def fake(self, args=None, namespace=None):
        captured["ns"] = real(self, args, namespace)
        raise Parsed

    spec = importlib.util.spec_from_file_location(f"_readme_{script.stem}", script)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    old_argv, old_path = sys.argv, list(sys.path)
    sys.path.insert(0, str(script.parent))
    sys.modules[spec.name] = mod
    try:
        spec.loader.exec_module(mod)
        argparse.ArgumentParser.parse_args = fake  # type: ignore[method-assign]
        sys.argv = [str(script), *argv]
        with pytest.raises(Parsed):
            mod.main()
    finally:
        argparse.ArgumentParser.parse_args = real  # type: ignore[method-assign]
        sys.argv, sys.path[:] = old_argv, old_path
        sys.modules.pop(spec.name, None)
    return captured["ns"]


@pytest.mark.parametrize("cmd", BENCHMARKS)
def test_benchmark_commands_are_accepted(cmd):
    words = shlex.split(cmd)
    script = ROOT / words[1]
    assert script.exists(), cmd
    try:
        _parse_only(script, words[2:])
    except SystemExit as e:  # argparse refused the README's arguments
        pytest.fail(f"{cmd}: the script's parser refused its arguments (exit {e.code})")


def test_python_blocks_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ns: dict[str, Any] = {"__name__": "__readme__"}
    for block in _code_blocks("python"):
        exec(compile(block, "README.md", "exec"), ns)


def test_toml_blocks_parse():
    """Every TOML block is a valid linkage description (or problem file) as written."""
    from mechsynth.kinematics.linkage import linkage_from_toml
    from mechsynth.problemfile import parse_problem_text

    blocks = _code_blocks("toml")
    assert blocks
    for block in blocks:
        if "[joints]" in block:
            prog = linkage_from_toml(block).compile()
            assert prog.mobility == 1
        else:
            parse_problem_text(block)
