"""Start-up cost of the command line (issue 16): what ``import mechsynth.cli`` must not load.

No timing assertions (machines are noisy): ``benchmarks/bench_startup.py`` measures.
The heavy libraries are imported only by the commands that use them; the lazy
re-exports of the packages are checked against the modules that define them.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import pytest

#: never loaded by ``import mechsynth.cli`` (building the command tree)
HEAVY = ("matplotlib", "scipy", "rich", "dask", "distributed", "pandas", "numba", "llvmlite")


def loaded_after(code: str, names: tuple[str, ...] = HEAVY) -> list[str]:
    """Those of ``names`` (modules, or packages with any submodule) loaded by ``code`` afresh."""
    probe = (f"{code}\nimport json, sys\n"
             f"mods = set(sys.modules) | {{m.partition('.')[0] for m in sys.modules}}\n"
             f"print(json.dumps(sorted(mods & set({list(names)!r}))))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("module", ["mechsynth.cli", "mechsynth.study.cli", "mechsynth.study"])
def test_import_loads_no_heavy_library(module: str) -> None:
    assert loaded_after(f"import {module}") == []


def test_package_import_skips_metadata_until_version_is_read() -> None:
    assert loaded_after("import mechsynth", ("importlib.metadata",)) == []
    code = "import importlib.metadata as md, mechsynth; assert mechsynth.__version__ == " \
           "md.version('mechsynth')"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_version_option_prints_the_package_version(capsys) -> None:
    import mechsynth
    from mechsynth.cli import main

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"mechsynth, version {mechsynth.__version__}\n"


def test_study_lazy_names_match_the_submodules() -> None:
    import mechsynth.study as study

    assert set(study._LAZY) == set(study.__all__)
    for name, sub in study._LAZY.items():
        mod = importlib.import_module(f"mechsynth.study.{sub}")
        assert getattr(study, name) is getattr(mod, name), name
        assert name in getattr(mod, "__all__", [name]), f"{name} not public in {sub}"
    assert set(study.__all__) <= set(dir(study))
    with pytest.raises(AttributeError):
        _ = study.no_such_name


def test_problems_lazy_names_match_base() -> None:
    import mechsynth.problems as problems
    from mechsynth.problems import base

    assert set(problems._FROM_BASE) == set(problems.__all__) - {"PROBLEMS", "get_problem"}
    for name in problems._FROM_BASE:
        assert getattr(problems, name) is getattr(base, name)
        assert name in base.__all__
    with pytest.raises(AttributeError):
        _ = problems.no_such_name
