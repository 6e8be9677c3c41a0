"""Keyword settings checked against a constructor's signature, with a message a user can act on.

Problems and algorithms are configured by keyword settings (from the command
line, a problem file, a study file or ``--set``).  A name the constructor does
not take is reported as "unknown setting 'x' for algorithm 'de'; allowed: ..."
rather than Python's own ``__init__() got an unexpected keyword argument``,
which names internals.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

__all__ = ["check_keywords", "keyword_parameters"]


def keyword_parameters(cls: type) -> tuple[dict[str, inspect.Parameter], bool]:
    """Keyword parameters of ``cls.__init__`` and whether it takes ``**kwargs``."""
    sig = inspect.signature(cls.__init__)
    params = {}
    var_kw = False
    for n, p in sig.parameters.items():
        if n == "self":
            continue
        if p.kind is p.VAR_KEYWORD:
            var_kw = True
        elif p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            params[n] = p
    return params, var_kw


def check_keywords(cls: type, settings: Mapping[str, Any], what: str) -> None:
    """Raise ``ValueError`` for a setting ``cls`` does not take, or a required one missing.

    Parameters
    ----------
    cls : type
        The problem or algorithm class.
    settings : mapping
        The keyword settings about to be passed.
    what : str
        How to name the thing configured, e.g. ``"algorithm 'de'"``.
    """
    params, var_kw = keyword_parameters(cls)
    if not var_kw:
        unknown = [k for k in settings if k not in params]
        if unknown:
            names = ", ".join(repr(k) for k in unknown)
            raise ValueError(f"unknown setting{'s' if len(unknown) > 1 else ''} {names} for "
                             f"{what}; allowed: {', '.join(params) or 'none'}")
    missing = [n for n, p in params.items() if p.default is p.empty and n not in settings]
    if missing:
        raise ValueError(f"{what} needs the setting{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(repr(k) for k in missing)}")
