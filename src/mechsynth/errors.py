"""User-facing errors: the CLI prints their message on one line and exits non-zero."""

from __future__ import annotations

__all__ = ["UserError"]


class UserError(Exception):
    """Bad input from a user (file, option, setting): the message says what, where, what is allowed.

    The CLI catches it (and :class:`~mechsynth.problems.base.DesignError`,
    ``ValueError`` raised by settings validation) and prints ``error: <message>``
    with exit status 2, never a traceback.
    """
