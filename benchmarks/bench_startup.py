"""Start-up time of the ``mechsynth`` command line (issue 16: a command that answers at once).

Run from the repository root with the project's virtual environment::

    .venv/bin/python benchmarks/bench_startup.py            # N = 7 runs per command
    .venv/bin/python benchmarks/bench_startup.py -n 15 --top 40

Each command runs N times in a fresh subprocess (the installed ``mechsynth``
script beside this Python, else ``python -c "from mechsynth.cli import main"``);
the best and the median wall time are printed.  ``python -c pass`` (the
interpreter alone) and ``python -c "import numpy"`` are measured in the same run
as reference lines, because absolute figures depend on the machine and its
load.  Last comes the ``python -X importtime -c "import mechsynth.cli"`` table:
the modules with the largest cumulative import time.

Set ``PYTHONPATH=/some/other/src`` to time another source tree with the same
interpreter (e.g. a checkout of the previous commit).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: the commands timed, as the arguments given to ``mechsynth``.
COMMANDS: list[list[str]] = [
    ["--help"],
    ["--version"],
    ["linkages"],
    ["example", "path"],
    ["run", "--help"],
]


def _mechsynth() -> list[str]:
    """The argv prefix that starts the command line."""
    script = Path(sys.executable).with_name("mechsynth")
    if script.is_file() and not os.environ.get("MECHSYNTH_BENCH_NO_SCRIPT"):
        return [sys.executable, str(script)]
    return [sys.executable, "-c", "import sys; from mechsynth.cli import main; sys.exit(main())"]


def wall_times(argv: list[str], n: int) -> list[float]:
    """Wall-clock seconds of ``n`` runs of ``argv`` (stdout and stderr discarded)."""
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        rc = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
        out.append(time.perf_counter() - t0)
        if rc != 0:
            raise SystemExit(f"{' '.join(argv)}: exit status {rc}")
    return out


def import_table(top: int) -> list[tuple[int, int, str]]:
    """The ``top`` largest ``-X importtime`` entries of ``import mechsynth.cli``."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", "import mechsynth.cli"],
                          capture_output=True, text=True, check=True)
    rows = []
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, cumul_us, name = line.removeprefix("import time:").split("|")
        rows.append((int(self_us), int(cumul_us), name.rstrip()))
    rows.sort(key=lambda r: r[1], reverse=True)
    return rows[:top]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=7, help="runs per command (default 7)")
    ap.add_argument("--top", type=int, default=25, help="import-time entries shown (default 25)")
    args = ap.parse_args()

    prefix = _mechsynth()
    lines: list[tuple[str, list[str]]] = [
        ("python -c pass", [sys.executable, "-c", "pass"]),
        ('python -c "import numpy"', [sys.executable, "-c", "import numpy"]),
    ]
    lines += [("mechsynth " + " ".join(c), prefix + c) for c in COMMANDS]
    print(f"python {sys.version.split()[0]} at {sys.executable}; {args.n} runs each; "
          f"PYTHONPATH={os.environ.get('PYTHONPATH', '')!r}")
    print(f"{'command':<32} {'best [s]':>9} {'median [s]':>11}")
    for label, argv in lines:
        wall_times(argv, 1)  # a warm-up run (page cache, .pyc files)
        t = wall_times(argv, args.n)
        print(f"{label:<32} {min(t):9.3f} {statistics.median(t):11.3f}")
    print(f"\nimport mechsynth.cli: the {args.top} largest cumulative import times")
    print(f"{'cumul [ms]':>10} {'self [ms]':>10}  module")
    for self_us, cumul_us, name in import_table(args.top):
        print(f"{cumul_us / 1e3:10.1f} {self_us / 1e3:10.1f}  {name}")


if __name__ == "__main__":
    main()
