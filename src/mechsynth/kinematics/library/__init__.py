"""The shipped linkage descriptions (data, not code): ``library/NAME.toml``.

>>> from mechsynth.kinematics.library import list_linkages, load_linkage
>>> [e.name for e in list_linkages()][:2]  # doctest: +SKIP
['chebyshev', 'eightbar_leg']
>>> program = load_linkage("fourbar").compile()  # doctest: +SKIP

Each description declares default bounds and a working default design
(``program.default_design()``) and the input range over which that design
assembles (``program.input_samples()``).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..linkage import Linkage, LinkageError, read_linkage

__all__ = ["LIBRARY_DIR", "LinkageEntry", "list_linkages", "load_linkage"]

#: the folder holding the shipped ``*.toml`` descriptions.
LIBRARY_DIR = Path(__file__).resolve().parent


@dataclass(frozen=True)
class LinkageEntry:
    """One shipped linkage: its name, title and source."""

    name: str
    title: str
    source: str


def _files() -> dict[str, Path]:
    return {p.stem: p for p in sorted(LIBRARY_DIR.glob("*.toml"))}


def list_linkages() -> list[LinkageEntry]:
    """The shipped linkages, sorted by name (read from the files' ``[linkage]`` tables)."""
    out = []
    for name, path in _files().items():
        with path.open("rb") as fh:
            head = tomllib.load(fh).get("linkage", {})
        out.append(LinkageEntry(name, str(head.get("title", "")), str(head.get("source", ""))))
    return out


def load_linkage(name_or_path: str | Path) -> Linkage:
    """A shipped linkage by name (``"fourbar"``), or a description file by path.

    Raises
    ------
    LinkageError
        An unknown name (the message lists the shipped ones) or a malformed file.
    """
    files = _files()
    if isinstance(name_or_path, str) and name_or_path in files:
        return read_linkage(files[name_or_path])
    p = Path(name_or_path)
    if p.suffix.lower() in (".toml", ".json") and p.exists():
        return read_linkage(p)
    raise LinkageError(f"linkage {str(name_or_path)!r}: neither a shipped linkage (shipped: "
                       f"{', '.join(files)}) nor an existing .toml/.json file")
