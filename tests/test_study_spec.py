"""Study definitions: TOML parsing and validation, cells, seeds, fingerprints, presets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mechsynth.cli import main
from mechsynth.errors import UserError
from mechsynth.study.spec import (
    CR_SWEEP_VALUES,
    apply_overrides,
    load_study,
    parse_study,
    preset,
    run_seed,
    validate,
)
from test_study_fakes import register, study_toml


@pytest.fixture(autouse=True)
def _fakes(monkeypatch: pytest.MonkeyPatch) -> None:
    register(monkeypatch)


def write(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_cells_order_labels_and_counts(tmp_path: Path) -> None:
    text = study_toml(seeds=3, values=(0.1, 0.2, 0.4)) + '"algorithm.sigma" = [0.05, 0.2]\n'
    spec = load_study(write(tmp_path, text))
    cells = spec.cells()
    assert spec.n_cells == len(cells) == 6 and spec.n_runs == 18
    # last grid key varies fastest
    assert [c.params for c in cells[:3]] == [
        {"problem.shift": 0.1, "algorithm.sigma": 0.05},
        {"problem.shift": 0.1, "algorithm.sigma": 0.2},
        {"problem.shift": 0.2, "algorithm.sigma": 0.05},
    ]
    assert cells[1].problem_settings == {"shift": 0.1}
    assert cells[1].algorithm_settings["sigma"] == 0.2
    assert cells[1].algorithm_settings["generations"] == 5
    assert cells[1].label == "shift=0.1 sigma=0.2"
    assert [c.index for c in cells] == list(range(6))


def test_seed_depends_only_on_grid_position() -> None:
    root = 1234
    tree = np.random.SeedSequence(root).spawn(5)
    for cell in range(5):
        kids = tree[cell].spawn(4)
        for run in range(4):
            assert np.array_equal(run_seed(root, cell, run).generate_state(4),
                                  kids[run].generate_state(4))
    assert not np.array_equal(run_seed(root, 0, 1).generate_state(4),
                              run_seed(root, 1, 0).generate_state(4))


def test_fingerprint_and_toml_round_trip(tmp_path: Path) -> None:
    spec = load_study(write(tmp_path, study_toml()))
    again = parse_study(__import__("tomllib").loads(spec.to_toml()))
    assert again.fingerprint() == spec.fingerprint()
    assert again.cells()[1].params == spec.cells()[1].params
    # the name, labels and output folder do not change the study; settings do
    renamed = load_study(write(tmp_path, study_toml(name="other"), "o.toml"))
    assert renamed.fingerprint() == spec.fingerprint()
    changed = load_study(write(tmp_path, study_toml(generations=6), "c.toml"))
    assert changed.fingerprint() != spec.fingerprint()
    more = load_study(write(tmp_path, study_toml(seeds=3), "m.toml"))
    assert more.fingerprint() != spec.fingerprint()


def test_overrides(tmp_path: Path) -> None:
    spec = load_study(write(tmp_path, study_toml()))
    s2 = apply_overrides(spec, ["algorithm.generations=2", "algorithm.sigma=0.3"], seeds=5)
    assert s2.seeds == 5
    assert s2.cells()[0].algorithm_settings == {"generations": 2, "sleep": 0.0, "sigma": 0.3}
    assert s2.fingerprint() != spec.fingerprint()
    with pytest.raises(UserError, match="grid key"):
        apply_overrides(spec, ["problem.shift=0.1"])
    with pytest.raises(UserError, match="KEY=VALUE"):
        apply_overrides(spec, ["generations"])
    with pytest.raises(UserError, match="unknown key"):
        apply_overrides(spec, ["colour=1"])


BAD = [
    ('bogus = 1\n', "'bogus'", "allowed"),
    ('seeds = "4"\n', "'seeds'", "integer >= 1"),
    ("seeds = -2\n", "'seeds'", "integer >= 1"),
    ("seeds = 0\n", "'seeds'", "integer >= 1"),
    ("root_seed = -1\n", "'root_seed'", "integer >= 0"),
    ("[grid]\n", "'grid'", "empty grid"),
    ('[grid]\n"algorithm.sigma" = []\n', "'grid.algorithm.sigma'", "non-empty list"),
    ('[grid]\n"algorithm.sigma" = 0.1\n', "'grid.algorithm.sigma'", "non-empty list"),
    ('[grid]\n"sigma" = [0.1]\n', "'grid.sigma'", '"algorithm.SETTING"'),
    ('[grid]\n"algorithm.sigma" = [0.1, 0.1]\n', "'grid.algorithm.sigma'", "repeat"),
    ('[grid]\n"algorithm.generations" = [1, 2]\n', "'grid.algorithm.generations'",
     "also set"),
    ('[report]\ncolour = 1\n', "'report.colour'", "allowed: metrics, published"),
    ('[report]\npublished = "nope"\n', "'report.published'", "known: seed002-cr-sweep"),
]


def _base(problem: str = "fake", algorithm: str = "fakesearch", extra: str = "") -> str:
    return (f'seeds = 2\n{extra}[[problems]]\nname = "{problem}"\n\n'
            f'[[algorithms]]\nname = "{algorithm}"\nsettings = {{ generations = 2 }}\n\n')


@pytest.mark.parametrize(("snippet", "key", "allowed"), BAD)
def test_malformed_study_file(tmp_path: Path, snippet: str, key: str, allowed: str) -> None:
    # top-level keys must precede the tables
    text = (snippet + _base()) if not snippet.startswith("[") else (_base() + snippet)
    if snippet.startswith(("seeds", "root_seed")):
        text = snippet + _base().replace("seeds = 2\n", "")
    p = write(tmp_path, text)
    with pytest.raises(UserError) as ei:
        load_study(p)
    msg = str(ei.value)
    assert str(p) in msg and key in msg and allowed in msg, msg


def test_unknown_problem_and_algorithm(tmp_path: Path) -> None:
    p = write(tmp_path, _base(problem="nope"))
    with pytest.raises(UserError, match=r"problems\[0\]\.name.*unknown problem 'nope'.*fake"):
        load_study(p)
    p = write(tmp_path, _base(algorithm="nope"))
    with pytest.raises(UserError, match=r"algorithms\[0\]\.name.*unknown algorithm.*fakesearch"):
        load_study(p)


def test_missing_sections_and_entry_keys(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="'problems': missing"):
        load_study(write(tmp_path, 'seeds = 1\n[[algorithms]]\nname = "fakesearch"\n'))
    text = _base().replace('name = "fake"', 'name = "fake"\nsetting = {}')
    with pytest.raises(UserError, match=r"problems\[0\]\.setting.*allowed.*settings"):
        load_study(write(tmp_path, text))
    text = _base().replace("settings = { generations = 2 }", "settings = 3")
    with pytest.raises(UserError, match=r"algorithms\[0\]\.settings.*table"):
        load_study(write(tmp_path, text))


def test_toml_syntax_error(tmp_path: Path) -> None:
    p = write(tmp_path, "seeds = = 3\n")
    with pytest.raises(UserError, match=rf"{p}: TOML syntax error"):
        load_study(p)
    with pytest.raises(UserError, match="cannot read"):
        load_study(tmp_path / "missing.toml")


def test_bad_settings_fail_before_any_run(tmp_path: Path) -> None:
    spec = load_study(write(tmp_path, study_toml(values=(0.2, "x"))))
    with pytest.raises(UserError, match=r"grid cell 1 \(shift=x\).*problem 'fake'.*shift must"):
        validate(spec)
    text = _base().replace("generations = 2", "generations = -1")
    spec = load_study(write(tmp_path, text))
    with pytest.raises(UserError, match="generations must be an integer >= 0"):
        validate(spec)


def test_cli_bad_file_exits_2_and_runs_nothing(tmp_path: Path, capsys: pytest.CaptureFixture,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path, _base() + '[grid]\n"algorithm.sigma" = []\n')
    assert main(["study", str(p), "--serial", "--out", "o", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "grid.algorithm.sigma" in err[0]
    assert not (tmp_path / "o").exists()
    p = write(tmp_path, _base().replace("generations = 2", "generations = -1"), "g.toml")
    assert main(["study", str(p), "--serial", "--out", "o", "-q"]) == 2
    assert not (tmp_path / "o").exists()
    assert main(["study", "no-such-preset", "-q"]) == 2
    assert "neither a study file" in capsys.readouterr().err


def test_cli_show_and_dry_run(tmp_path: Path, capsys: pytest.CaptureFixture,
                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path, study_toml())
    assert main(["study", str(p), "--show", "--generations", "3"]) == 0
    out = capsys.readouterr().out
    spec = parse_study(__import__("tomllib").loads(out))
    assert spec.cells()[0].algorithm_settings["generations"] == 3
    assert main(["study", str(p), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "2 cell(s) × 2 seed(s) = 4 run(s)" in out and "new" in out
    assert not (tmp_path / "fake-study").exists()


def test_presets() -> None:
    pytest.importorskip("mechsynth.algorithms.de")
    spec = preset("cr-sweep")
    assert spec.n_cells == 10 and spec.seeds == 4 and spec.n_runs == 40
    cells = spec.cells()
    assert [c.params["algorithm.cr"] for c in cells] == list(CR_SWEEP_VALUES)
    assert all(c.problem.name == "biped" and c.algorithm.name == "de" for c in cells)
    s = cells[5].algorithm_settings
    assert (s["pop_size"], s["generations"], s["cr"], s["f_range"]) == (20, 500, 0.45, [0.3, 0.9])
    assert spec.published == "seed002-cr-sweep"
    try:
        validate(spec)
    except ImportError:  # pragma: no cover - biped not there yet
        pytest.skip("biped problem not available")
    knee = preset("knee-ga")
    assert knee.cells()[0].problem.name == "knee" and knee.cells()[0].algorithm.name == "ga"
    with pytest.raises(UserError, match="presets: cr-sweep, knee-ga"):
        preset("nope")
