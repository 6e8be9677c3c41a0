"""Where a command writes: output folders and files checked before the work, kept after it.

Every command that writes finds out *before* it searches whether it can: the
output folder is created and a probe file written and removed in it, an output
file's folder must exist and be writable.  A folder that already holds a result
is never overwritten silently: the next free numbered sibling (``out/knee-2``)
is used instead, unless the caller forces it.  If writing still fails at the
end (a full disk, a folder removed meanwhile), :func:`fallback_dir` names a
fresh folder under the system's temporary directory where the result is saved
instead, so that a long run loses nothing.

All problems are reported as :class:`~mechsynth.errors.UserError` naming the
option, the path and the reason.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from .errors import UserError

__all__ = [
    "DEFAULT_ROOT",
    "OutputDir",
    "check_output_file",
    "fallback_dir",
    "prepare_output_dir",
]

#: the one default place of every command's output, relative to the current folder.
DEFAULT_ROOT = Path("out")


class OutputDir(os.PathLike[str]):
    """A checked output folder, and a note when it is not the one asked for."""

    def __init__(self, path: Path, requested: Path, note: str | None) -> None:
        self.path = path
        self.requested = requested
        self.note = note

    def __fspath__(self) -> str:
        return str(self.path)

    def __truediv__(self, other: str) -> Path:
        return self.path / other

    def __str__(self) -> str:
        return str(self.path)


def _reason(e: OSError) -> str:
    return e.strerror or str(e)


def _writable(folder: Path, option: str) -> None:
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".mechsynth-probe-")
    except OSError as e:
        raise UserError(f"{option} {folder}: the folder is not writable ({_reason(e)})") from None
    os.close(fd)
    Path(probe).unlink(missing_ok=True)


def _holds_result(p: Path, marker: str) -> bool:
    return (p / marker).exists()


def prepare_output_dir(
    path: str | os.PathLike[str],
    *,
    option: str = "--out",
    force: bool = False,
    marker: str = "result.json",
) -> OutputDir:
    """Create and check an output folder before any work is done.

    Parameters
    ----------
    path : path-like
        The folder asked for.
    option : str
        How the user named it (``--out``, ``[output] dir``), for messages.
    force : bool
        Write into the folder even if it already holds ``marker`` (overwrite).
    marker : str
        The file whose presence means the folder holds an earlier result.

    Returns
    -------
    OutputDir
        The folder to write to: ``path``, or its first numbered sibling
        ``path-2``, ``path-3``, … that holds no result (with a note saying so).

    Raises
    ------
    UserError
        If the path is a file, or the folder cannot be created or written.
    """
    req = Path(path)
    p, note = req, None
    if not force and _holds_result(req, marker):
        k = 2
        while _holds_result(req.with_name(f"{req.name}-{k}"), marker):
            k += 1
        p = req.with_name(f"{req.name}-{k}")
        note = (f"{req} already holds a result ({marker}); writing to {p} instead "
                "(--force overwrites)")
    if p.exists() and not p.is_dir():
        raise UserError(f"{option} {p}: exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UserError(f"{option} {p}: cannot create the output folder ({_reason(e)})") from None
    _writable(p, option)
    return OutputDir(p, req, note)


def check_output_file(path: str | os.PathLike[str], option: str) -> Path:
    """Check, before the work, that ``path`` can be written (its folder exists and is writable).

    Raises
    ------
    UserError
        If the path is a folder, its folder does not exist, or it cannot be written.
    """
    p = Path(path)
    if p.is_dir():
        raise UserError(f"{option} {p}: is a folder; allowed: a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise UserError(f"{option} {p}: the folder {parent} does not exist")
    if p.exists() and not os.access(p, os.W_OK):
        raise UserError(f"{option} {p}: the file is not writable")
    _writable(parent, option)
    return p


def fallback_dir(name: str) -> Path:
    """A fresh folder under the temporary directory for a result that could not be written."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path(tempfile.mkdtemp(prefix=f"mechsynth-{name}-{stamp}-"))
