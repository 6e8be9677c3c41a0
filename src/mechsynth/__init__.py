"""mechsynth — optimal dimensional synthesis of planar linkages.

Layers (each imports only from those below it):

``kinematics``  pure vectorised geometry (arrays shaped (designs, positions));
``problems``    design vector -> objective and constraint arrays;
``algorithms``  see only bounds, objective and constraint arrays;
``run``, ``study``, ``report``, ``cli`` sit on top.
"""

from .memory import tune as _tune_allocator

__all__ = ["__version__"]

_tune_allocator()  # glibc's heap trimming off for repeated array work (mechsynth.memory)


def __getattr__(name: str) -> str:
    # ``__version__`` is looked up on first use: importlib.metadata costs ~50 ms at startup.
    if name != "__version__":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        __version__ = version("mechsynth")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        __version__ = "0.0.0+unknown"
    globals()["__version__"] = __version__
    return __version__
