"""Malformed input to every command: one ``error:`` line, exit 2, no traceback, nothing written.

Hypothesis picks a command (every command of the CLI, found by walking the
click group, so a new command is fuzzed without editing this file), then an
input that is malformed by construction — an option value outside its type or
range, an unknown option, a missing file, or a file of garbage where a data
file is expected — plus a few valid-looking flags around it.  Whatever it
picks, the command must print exactly one line starting with ``error:`` on
stderr, exit with status 2, print no traceback and leave the folder as it was.
"""

from __future__ import annotations

import os
from pathlib import Path

import click
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mechsynth.cli import cli, main


def _commands(group: click.Group,
              prefix: tuple[str, ...] = ()) -> dict[tuple[str, ...], click.Command]:
    out: dict[tuple[str, ...], click.Command] = {}
    for name, cmd in group.commands.items():
        path = (*prefix, name)
        if isinstance(cmd, click.Group):
            out.update(_commands(cmd, path))
        else:
            out[path] = cmd
    return out


COMMANDS = _commands(cli)
#: a valid first argument per command, so that the malformed part is what fails.
FIRST_ARG = {
    ("run",): "knee", ("evaluate",): "knee", ("verify",): "knee", ("example",): "path",
    ("study",): "cr-sweep", ("front",): "knee", ("export",): "r.json", ("animate",): "r.json",
    ("runs", "show"): "1",
}


def test_every_command_is_fuzzed():
    assert {("run",), ("evaluate",), ("verify",), ("example",), ("export",), ("animate",),
            ("study",), ("front",), ("runs", "list"), ("runs", "show"),
            ("runs", "export")} <= set(COMMANDS)


def _bad_values(param: click.Parameter) -> st.SearchStrategy[str]:
    """Values that ``param`` must refuse."""
    t = param.type
    junk = st.text(alphabet="abcxyz!@%", min_size=1, max_size=6)
    if isinstance(t, click.Choice):
        return junk.filter(lambda s: s not in t.choices)
    if isinstance(t, click.IntRange):
        lo, hi = t.min, t.max
        cands = [junk]
        if lo is not None:
            cands.append(st.integers(min_value=-10**6, max_value=int(lo) - 1).map(str))
        if hi is not None:
            cands.append(st.integers(min_value=int(hi) + 1, max_value=10**7).map(str))
        return st.one_of(*cands)
    if isinstance(t, click.FloatRange):
        cands = [junk, st.just("nan-ish"), st.just("1e400x")]
        if t.min is not None:
            cands.append(st.just(str(t.min - 1.0)))
            if t.min_open:
                cands.append(st.just(str(t.min)))
        if t.max is not None:
            cands.append(st.just(str(t.max * 10 + 1)))
        return st.one_of(*cands)
    if t in (click.INT,) or isinstance(t, click.types.IntParamType):
        return junk
    if t in (click.FLOAT,) or isinstance(t, click.types.FloatParamType):
        return junk
    return st.nothing()


def _malformed(path: tuple[str, ...]) -> st.SearchStrategy[tuple[list[str], dict[str, bytes]]]:
    """(argv, files to create) for one command, malformed by construction."""
    cmd = COMMANDS[path]
    opts = [p for p in cmd.params if isinstance(p, click.Option) and not p.is_flag
            and not p.multiple and p.name not in ("help",)]
    strategies = []
    bad_opts = [(o, _bad_values(o)) for o in opts]
    bad_opts = [(o, s) for o, s in bad_opts if not s.is_empty]
    if bad_opts:
        strategies.append(st.sampled_from(bad_opts).flatmap(
            lambda os_: os_[1].map(lambda v, o=os_[0]: ([o.opts[0], v], {}))))
    strategies.append(st.text(alphabet="abcdefgh-", min_size=2, max_size=8).map(
        lambda s: ([f"--zz{s}"], {})))
    # garbage where a data file is read
    garbage = st.binary(min_size=1, max_size=200).map(lambda b: b"\x00" + b)
    file_args = {
        ("run",): ["bad.toml"], ("evaluate",): ["knee", "--design", "bad.json"],
        ("export",): ["bad.json", "--dxf", "o.dxf"], ("animate",): ["bad.json"],
        ("study",): ["bad.toml"], ("runs", "list"): ["--db", "bad.sqlite"],
        ("runs", "show"): ["1", "--db", "bad.sqlite"],
        ("runs", "export"): ["--db", "bad.sqlite", "--csv", "o.csv"],
    }
    if path in file_args:
        argv = file_args[path]
        name = next(a for a in argv if a.startswith("bad."))
        strategies.append(garbage.map(lambda b, argv=argv, name=name: (list(argv), {name: b})))
        missing = [a.replace("bad.", "missing.") for a in argv]
        strategies.append(st.just((missing, {})))
    if path == ("run",):
        strategies.append(garbage.map(lambda b: (["path", "--targets", "bad.csv"],
                                                 {"bad.csv": b})))
    return st.one_of(*strategies)


@st.composite
def invocations(draw: st.DrawFn) -> tuple[list[str], dict[str, bytes]]:
    path = draw(st.sampled_from(sorted(COMMANDS)))
    argv, files = draw(_malformed(path))
    first = FIRST_ARG.get(path)
    has_first = bool(argv) and not argv[0].startswith("-")
    lead = [first] if first is not None and not has_first else []
    return [*path, *lead, *argv], files


@settings(max_examples=160, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(inv=invocations())
def test_malformed_input_gives_one_error_line(inv, tmp_path_factory, capsys):
    argv, files = inv
    d = tmp_path_factory.mktemp("fuzz")
    (d / "r.json").write_text('{"problem": "knee", "design": {}, "report": {}}')
    for name, data in files.items():
        (d / name).write_bytes(data)
    before = sorted(p.relative_to(d) for p in d.rglob("*"))
    old = Path.cwd()
    os.chdir(d)
    try:
        rc = main(argv)
    finally:
        os.chdir(old)
    out, err = capsys.readouterr()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2, (argv, rc, err)
    assert len(lines) == 1 and lines[0].startswith("error: "), (argv, err)
    assert "Traceback" not in err and "Traceback" not in out
    after = sorted(p.relative_to(d) for p in d.rglob("*"))
    assert after == before, (argv, set(after) - set(before))


@pytest.mark.parametrize("path", sorted(COMMANDS))
def test_help_of_every_command(path, capsys):
    assert main([*path, "--help"]) == 0
    out, _ = capsys.readouterr()
    assert "Usage:" in out
