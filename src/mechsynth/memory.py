"""The C allocator's heap trimming, tuned once per process for repeated array work.

An evaluation allocates and frees the same few megabytes of temporaries at every
call.  glibc hands freed memory at the top of its heap back to the system
(``M_TRIM_THRESHOLD``, 128 kB by default) and serves large blocks by ``mmap``
(``M_MMAP_THRESHOLD``), so the next call page-faults its temporaries back in:
about 630 faults and 1.5 ms of system time per four-bar call at batch 1000
(../shared/performance.md).  Raising both thresholds to 256 MiB keeps that
memory in the process; measured on the four-bar at batch 1000 (numpy path) it
made the placements 2.4× faster and the knee's full evaluation 1.4× faster, with
identical results (``benchmarks/bench_linkage.py --malloc``).  The cost: up to
256 MiB of freed memory may stay reserved by the process instead of going back
to the system.

:func:`tune` is called on ``import mechsynth``; it does nothing outside glibc,
or when the environment variable ``MECHSYNTH_MALLOC`` is ``default``.
"""

from __future__ import annotations

import os
import sys

__all__ = ["THRESHOLD", "tune", "tuned"]

#: Bytes of free heap kept before trimming, and the smallest block given its own mmap.
THRESHOLD = 256 * 1024 * 1024
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
_tuned = False


def tune() -> bool:
    """Raise glibc's trim and mmap thresholds to :data:`THRESHOLD` (once); True if set."""
    global _tuned
    if _tuned:
        return True
    if os.environ.get("MECHSYNTH_MALLOC", "").strip().lower() == "default":
        return False
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        ok = bool(libc.mallopt(_M_TRIM_THRESHOLD, THRESHOLD)) and \
            bool(libc.mallopt(_M_MMAP_THRESHOLD, THRESHOLD))
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    _tuned = ok
    return ok


def tuned() -> bool:
    """Whether :func:`tune` has set the thresholds in this process."""
    return _tuned
