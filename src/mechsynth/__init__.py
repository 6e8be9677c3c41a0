"""mechsynth — optimal dimensional synthesis of planar linkages.

Layers (each imports only from those below it):

``kinematics``  pure vectorised geometry (arrays shaped (designs, positions));
``problems``    design vector -> objective and constraint arrays;
``algorithms``  see only bounds, objective and constraint arrays;
``run``, ``study``, ``report``, ``cli`` sit on top.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("mechsynth")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
