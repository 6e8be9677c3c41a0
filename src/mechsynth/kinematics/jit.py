"""The compiled backend of a bound program's per-call placements (numba).

:class:`~mechsynth.kinematics.compile.BoundProgram` places, at every call, the
joints that move with the input: in numpy, one array operation per placement
step and arithmetic operation, each over the whole (positions, designs) array.
Here the same steps are one *instruction table* (built once per program)
interpreted by one compiled loop: blocks of one position and up to
:data:`CHUNK` designs, split over threads; in a block the steps run in placement
order, each as one branch-free loop over the block's designs that the compiler
vectorises.  No temporaries, one pass.

What stays in numpy, once per bound design set and shared with the reference
path: every per-design constant (``_Step.prepare``: dyad lengths squared, a
ternary link's frame factors, a fixed line's direction, the static joints).
The compiled loop performs, element by element, exactly the arithmetic of the
numpy kernels in :mod:`~mechsynth.kinematics.dyads` and
:func:`~mechsynth.kinematics.loops.cos_sin` in the same order (``+ − × ÷ √``,
each correctly rounded in IEEE 754, no fused multiply-add since numba compiles
without fast-math, and the C library's ``tan``, which numpy's float64 ``tan``
also calls), so its results equal the numpy program's **bit for bit**.
``tests/test_jit.py`` holds them equal on random designs of every library
linkage and on whole runs; a platform where they differ (e.g. numba given
Intel's SVML by the ``icc_rt`` package) fails that test.

Because the two backends agree to the bit, which one runs never changes a
result, and the default (``auto``) picks by cost: numba's import and the load
of its cached code cost about 0.6 s per process (the first compilation on a
machine about 2 s), more than a short run's whole kinematics, so a process
places with numpy until it has placed :data:`AUTO_AFTER` joint positions, then
with the compiled loop, counted per compiled kernel (:func:`use_compiled`: the
knee's fused pass, :mod:`~mechsynth.problems.knee_kernel`, and the biped's crank
and context passes, :mod:`~mechsynth.problems.biped_kernel`, have their own counts,
so a knee run never loads the placement loop for its few report calls).
``MECHSYNTH_BACKEND=numba`` or ``numpy`` (or
:func:`set_backend`) forces one; without numba installed it is always numpy.

Threads: one by default.  With ``MECHSYNTH_THREADS=N`` (N > 1) blocks are split
over N of numba's threads (``prange``) for calls of at least
:data:`PARALLEL_MIN` positions × designs made from the main thread (numba's
*workqueue* threading layer must not be entered from two threads at once, so a
call from any other thread, e.g. a Dask worker's, runs the serial loop, which
releases the GIL).  Each value is computed by one thread alone, so results do
not depend on the number of threads.  Measured (``benchmarks/bench_kernels.py``,
four-bar, batch 1000 × 20 inputs): the threaded loop alone 2.2× the serial one
on this 2-core machine; but with another process busy on the second core a
threaded kernel (numba's own ``prange``, OpenMP layer) fell to a fraction of its
serial speed, and a study already runs one process per core, hence the default.
Compiled code is cached on disk (``cache=True``: beside this file, or in the
user's cache folder where that is read-only); numba needs no C compiler (it
brings LLVM).
"""

from __future__ import annotations

import importlib.util
import os
import threading
import types
from typing import Any

import numpy as np

__all__ = ["AUTO_AFTER", "CHUNK", "FORECAST_SAMPLE", "PARALLEL_MIN", "available", "backend",
           "callee", "compiled", "np_positive", "np_remainder", "parallel_ok", "place",
           "set_backend", "set_progress", "summary", "threads", "use_compiled"]

#: Joint positions (designs × positions × moving placements) a kernel's calls place
#: with numpy before ``auto`` turns to its compiled code: about 0.5 s of numpy work
#: (25 ns a position), what loading numba and a kernel's cached code costs, the
#: rent-or-buy rule (a run never pays more than twice the better of the two).
AUTO_AFTER = 20_000_000
#: The share of a kernel's switch-over work after which ``auto`` forecasts the rest
#: of the run from its progress (:func:`set_progress`).
FORECAST_SAMPLE = 20
#: Smallest call (positions × designs) split over threads.
PARALLEL_MIN = 1280
#: Designs per block of work (a block: one position, up to CHUNK designs).
CHUNK = 256

# opcodes of the instruction table
CRANK, SLIDER, RRR, RRP_FIXED, RRP_ALONG, RIGID_KNOWN, RIGID_TRIANGLE, RIGID_FRAME = range(8)
# instruction columns: opcode, the joint placed (its index), the joints read (a, b,
# c), the first constant row, the radicand and direction output rows, a flag (an
# RRP line at an angle)
OP, OUT, A, B, C, K, RAD, AUX, FLAG = range(9)
WIDTH = 9

_MODES = ("auto", "numba", "numpy")
_mode: str | None = None
_placed: dict[str, int] = {}  # per kernel: positions placed with numpy (auto mode)
_progress: float | None = None  # the running search's budget fraction (set_progress)
_threads: int | None = None
_kernels: tuple[Any, Any] | None = None
_compiled: dict[Any, tuple[Any, Any]] = {}
_lock = threading.Lock()
prange = range  # numba.prange once compiled (the loop's global; plain Python: range)


def available() -> bool:
    """Whether numba is installed (found without importing it)."""
    return importlib.util.find_spec("numba") is not None


def backend() -> str:
    """The backend mode of this process: ``"auto"``, ``"numba"`` or ``"numpy"``.

    Read once from ``MECHSYNTH_BACKEND`` (default ``auto``); ``numpy`` where numba
    is not installed.

    Raises
    ------
    ValueError
        ``MECHSYNTH_BACKEND`` names no backend.
    """
    global _mode
    if _mode is None:
        want = os.environ.get("MECHSYNTH_BACKEND", "auto").strip().lower() or "auto"
        if want not in _MODES:
            raise ValueError(f"MECHSYNTH_BACKEND={want!r}: not a backend (allowed: "
                             f"{', '.join(_MODES)})")
        _mode = want if available() else "numpy"
        threads()
    return _mode


def set_backend(name: str | None) -> str:
    """Set the mode (``"auto"``, ``"numba"``, ``"numpy"``; None: from the environment
    again); returns the previous one.

    Raises
    ------
    ValueError
        An unknown name, or ``"numba"`` where numba is not installed.
    """
    global _mode
    prev = backend()
    if name is None:
        _mode = None
        backend()
        return prev
    if name not in _MODES:
        raise ValueError(f"backend {name!r}: not a backend (allowed: {', '.join(_MODES)})")
    if name == "numba" and not available():
        raise ValueError("backend 'numba': numba is not installed (pip install numba)")
    _mode = name
    return prev


def use_compiled(work: int, kernel: str = "place") -> bool:
    """Whether a call about to place ``work`` joint positions uses the compiled code of
    ``kernel``; counts the work it leaves to numpy.

    ``auto`` counts per kernel (the program's placement loop ``"place"``, a
    problem's own fused pass, L-SHADE's step, the ordered-input assignment).  The
    first compiled kernel of a process costs numba's start, about 0.5 s (its
    import and first cached code), paid once a kernel has done
    :data:`AUTO_AFTER` worth of numpy work; after that a kernel's cached code
    loads in about 10 ms, so a kernel switches after a fiftieth of that.  A run
    whose hot path is one kernel thus never starts numba for a few calls of
    another (a knee run's report, say).
    """
    mode = _mode if _mode is not None else backend()
    if mode == "numba":
        return True
    if mode == "numpy":
        return False
    done = _placed.get(kernel, 0)
    # numba's start (its import and first cached code, ~0.5 s) is paid once a
    # process; a further kernel's cached code then loads in ~10 ms
    limit = AUTO_AFTER // 50 if _compiled else AUTO_AFTER
    if done >= limit:
        return True
    p = _progress
    # a forecast: at this rate the run still has done·(1 − p)/p to do in numpy
    if p and done >= limit // FORECAST_SAMPLE and done * (1.0 - p) >= limit * p:
        _placed[kernel] = limit
        return True
    _placed[kernel] = done + work
    return False


def set_progress(fraction: float | None) -> None:
    """The running search's budget fraction used (0..1), or None where its length is
    not known: lets ``auto`` buy a kernel's compiled code early (:func:`use_compiled`).

    Rent-or-buy with a forecast: once a kernel has done a :data:`FORECAST_SAMPLE`-th
    of its switch-over work in numpy at fraction ``p`` of the run, it turns to its
    compiled code if, at that rate, the rest of the run would do more numpy work in
    it than the switch-over (``done·(1 − p)/p >= limit``).  A run too short to pay
    for numba's start (a test's, a small budget's) thus never loads it, and a long
    one (the default knee run: about 0.4 s) does not pay the numpy rate first.  The
    algorithms' :class:`~mechsynth.algorithms.base.Tracker` sets it at each
    evaluation; results do not depend on it (the backends agree to the bit).
    """
    global _progress
    _progress = None if fraction is None else min(max(float(fraction), 0.0), 1.0)


def threads() -> int:
    """Threads of the compiled loop: ``MECHSYNTH_THREADS`` (default 1, read once).

    One by default: a threaded kernel lost several-fold on a busy machine (a
    thread waiting for a core that another process holds), see the module
    docstring.  Checked with the backend's mode (:func:`backend`), so a bad value
    is reported before any work, not when the compiled loop first runs.

    Raises
    ------
    ValueError
        ``MECHSYNTH_THREADS`` is not an integer >= 1.
    """
    global _threads
    if _threads is None:
        raw = os.environ.get("MECHSYNTH_THREADS", "1").strip() or "1"
        try:
            val = int(raw)
        except ValueError:
            val = 0
        if val < 1:
            raise ValueError(f"MECHSYNTH_THREADS={raw!r}: not a thread count (allowed: an "
                             "integer >= 1)")
        _threads = val
        if val > 1:
            import numba

            numba.set_num_threads(min(val, numba.config.NUMBA_NUM_THREADS))
    return _threads


def summary() -> str:
    """What placed the joints in this process so far, for a result's provenance, e.g.
    ``"auto: numpy, then numba 0.68.1 (1 thread)"``."""
    mode = backend()
    if mode == "numpy":
        return "numpy"
    if not _compiled:
        return f"{mode}: numpy"
    import numba

    what = f"numba {numba.__version__} ({threads()} thread{'s' if threads() > 1 else ''})"
    return f"auto: numpy, then {what}" if mode == "auto" else f"numba: {what}"


def compiled(fn: Any) -> tuple[Any, Any]:
    """The serial and the threaded compiled versions of ``fn`` (built once, cached on
    disk), with this backend's options: NaN/inf as numpy gives them (no Python
    exceptions on division), no fast-math, the GIL released."""
    global prange
    with _lock:
        got = _compiled.get(fn)
        if got is None:
            import numba

            prange = numba.prange
            opts = {"cache": True, "error_model": "numpy", "nogil": True}
            serial = numba.njit(**opts)(fn)
            # numba's cache is keyed by the function's name, not by its options: the
            # threaded variant is a copy under its own name, or it would load the serial one
            twin = types.FunctionType(fn.__code__, fn.__globals__, f"{fn.__name__}_threaded")
            twin.__qualname__ = f"{fn.__qualname__}_threaded"
            got = _compiled[fn] = (serial, numba.njit(parallel=True, **opts)(twin))
    return got


def np_remainder(a: float, b: float) -> float:  # pragma: no cover - compiled
    """numpy's float ``np.remainder`` (``npy_divmod``: the sign of the divisor), for a
    kernel that must give numpy's values (:func:`callee`)."""
    mod = np.fmod(a, b)
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            mod += b
    else:
        mod = np.copysign(0.0, b)
    return mod


def np_positive(x: float) -> float:  # pragma: no cover - compiled
    """numpy's ``np.maximum(x, 0.0)`` (NaN propagates), for a kernel (:func:`callee`)."""
    return x if (x > 0.0 or x != x) else 0.0


def callee(fn: Any) -> Any:
    """The serial compiled ``fn``, for a kernel to call (set as the kernel module's
    global before the kernel's first call: numba reads globals when it compiles)."""
    return compiled(fn)[0]


def _compile() -> tuple[Any, Any]:
    global _kernels
    if _kernels is None:
        _kernels = compiled(_place_loop)
    return _kernels


def parallel_ok(work: int) -> bool:
    """Whether a call of ``work`` elements runs the threaded variant (see the module
    docstring: more than one thread asked for, a large enough call, the main thread)."""
    return (work >= PARALLEL_MIN and threads() > 1
            and threading.current_thread() is threading.main_thread())


def place(ops: np.ndarray, static_rows: np.ndarray, static_xy: np.ndarray,
          const: np.ndarray, q: np.ndarray, phase: np.ndarray | None, p: int, n_rad: int,
          n_aux: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the instruction table ``ops`` over ``n`` designs and ``p`` positions.

    Parameters
    ----------
    ops : int64 (s, WIDTH)
        One row per moving placement, in placement order.
    static_rows : int64 (k,)
        The joints placed per design (their rows of ``static_xy``), copied into
        the output at every position.
    static_xy : float64 (J, 2, n)
        The positions of the joints placed per design (J: every joint).
    const : float64 (m, n)
        Per-design constants; an instruction's first row is its column ``K``.
    q : float64 (p, 1) or (p, n)
        The input at each position: a crank's angle (before its phase), a
        linear input's travel.
    phase : float64 (n,) or None
        The crank's phase per design (None: no phase).
    p, n_rad, n_aux : int
        Positions, and the rows of the radicand and direction outputs.

    Returns
    -------
    xy : float64 (J, 2, p, n)
        Every joint's position (static ones repeated at each position).
    rad : float64 (n_rad, p, n)
    aux : float64 (n_aux, 2, p, n)
        Radicands and line directions (an RRP joint on a moving line), in the
        (positions, designs) layout of the numpy program.
    """
    serial, parallel = _compile()
    n = static_xy.shape[2]
    xy = np.empty((static_xy.shape[0], 2, p, n))
    rad = np.empty((n_rad, p, n))
    aux = np.empty((n_aux, 2, p, n))
    ci = 1 if q.shape[1] == n and n > 1 else 0
    has_phase = phase is not None
    ph = phase if phase is not None else np.zeros(1)
    kernel = parallel if parallel_ok(n * p) else serial
    kernel(ops, static_rows, static_xy, const, q, ci, ph, has_phase, xy, rad, aux, CHUNK)
    return xy, rad, aux


def _place_loop(ops, static_rows, stat, const, q, ci, phase, has_phase, P, rad, aux,
                chunk):  # pragma: no cover - compiled
    """The interpreter (compiled by numba; plain Python runs it too, slowly).

    Work is split in blocks of one position and up to ``chunk`` designs; in a
    block the joints placed per design are copied in, then the steps run in
    placement order, each as one loop over the block's designs with no branch
    inside (contiguous rows of ``P``, ``const``).  Every expression mirrors the
    numpy kernel it replaces, operation for operation (see
    :mod:`~mechsynth.kinematics.dyads`).
    """
    p = P.shape[2]
    n = stat.shape[2]
    nb = (n + chunk - 1) // chunk
    s = ops.shape[0]
    for blk in prange(p * nb):
        k = blk // nb
        i0 = (blk % nb) * chunk
        i1 = min(n, i0 + chunk)
        for t in range(static_rows.shape[0]):
            j = static_rows[t]
            for i in range(i0, i1):
                P[j, 0, k, i] = stat[j, 0, i]
                P[j, 1, k, i] = stat[j, 1, i]
        for r in range(s):
            op = ops[r, OP]
            kk = ops[r, K]
            o = ops[r, OUT]
            ja = ops[r, A]
            jb = ops[r, B]
            if op == CRANK:  # dyads.crank with loops.cos_sin: one tan
                if ci == 0 and not has_phase:  # the same input for every design
                    tq = np.tan(0.5 * q[k, 0])
                    t2 = tq * tq
                    inv = 1.0 / (1.0 + t2)
                    cq = (1.0 - t2) * inv
                    sq = 2.0 * tq * inv
                    for i in range(i0, i1):
                        P[o, 0, k, i] = const[kk, i] * cq + P[ja, 0, k, i]
                        P[o, 1, k, i] = const[kk, i] * sq + P[ja, 1, k, i]
                else:
                    for i in range(i0, i1):
                        ang = q[k, i * ci]
                        if has_phase:
                            ang = ang + phase[i]
                        tq = np.tan(0.5 * ang)
                        t2 = tq * tq
                        inv = 1.0 / (1.0 + t2)
                        P[o, 0, k, i] = const[kk, i] * ((1.0 - t2) * inv) + P[ja, 0, k, i]
                        P[o, 1, k, i] = const[kk, i] * (2.0 * tq * inv) + P[ja, 1, k, i]
            elif op == SLIDER:  # dyads.slider
                for i in range(i0, i1):
                    qq = q[k, i * ci]
                    P[o, 0, k, i] = qq * const[kk, i] + P[ja, 0, k, i]
                    P[o, 1, k, i] = qq * const[kk + 1, i] + P[ja, 1, k, i]
            elif op == RRR:  # dyads._rrr_kernel
                ro = ops[r, RAD]
                for i in range(i0, i1):
                    x2 = P[jb, 0, k, i]
                    y2 = P[jb, 1, k, i]
                    dx = x2 - P[ja, 0, k, i]
                    dy = y2 - P[ja, 1, k, i]
                    dd = dx * dx + dy * dy
                    kq = dd + const[kk, i]
                    rd = const[kk + 1, i] * dd - kq * kq
                    sh = np.sqrt(rd) * const[kk + 2, i]
                    inv = -0.5 / dd
                    P[o, 0, k, i] = (dx * kq + dy * sh) * inv + x2
                    P[o, 1, k, i] = (dy * kq - dx * sh) * inv + y2
                    rad[ro, k, i] = rd
            elif op == RRP_FIXED or op == RRP_ALONG:  # dyads._rrp_kernel
                ro = ops[r, RAD]
                jc = ops[r, C]
                ax = ops[r, AUX]
                turned = ops[r, FLAG] == 1
                along = op == RRP_ALONG
                for i in range(i0, i1):
                    ox = P[jb, 0, k, i]
                    oy = P[jb, 1, k, i]
                    if along:  # the line through → along of a moving link
                        ux = P[jc, 0, k, i] - ox
                        uy = P[jc, 1, k, i] - oy
                        inv = 1.0 / np.sqrt(ux * ux + uy * uy)
                        ux = ux * inv
                        uy = uy * inv
                        if turned:  # at an angle to through → along
                            vx = ux * const[kk + 4, i] - uy * const[kk + 5, i]
                            uy = ux * const[kk + 5, i] + uy * const[kk + 4, i]
                            ux = vx
                        aux[ax, 0, k, i] = ux
                        aux[ax, 1, k, i] = uy
                    else:
                        ux = const[kk, i]
                        uy = const[kk + 1, i]
                    wx = ox - P[ja, 0, k, i]
                    wy = oy - P[ja, 1, k, i]
                    dot = wx * ux + wy * uy
                    cr = wy * ux - wx * uy
                    rd = const[kk + 2, i] - cr * cr
                    sl = np.sqrt(rd) * const[kk + 3, i] - dot
                    P[o, 0, k, i] = sl * ux + ox
                    P[o, 1, k, i] = sl * uy + oy
                    rad[ro, k, i] = rd
            elif op == RIGID_KNOWN:  # dyads._frame_point_kernel, factors per design
                for i in range(i0, i1):
                    x1 = P[ja, 0, k, i]
                    y1 = P[ja, 1, k, i]
                    dx = P[jb, 0, k, i] - x1
                    dy = P[jb, 1, k, i] - y1
                    fx = const[kk, i]
                    fy = const[kk + 1, i]
                    P[o, 0, k, i] = dx * fx - dy * fy + x1
                    P[o, 1, k, i] = dy * fx + dx * fy + y1
            elif op == RIGID_TRIANGLE:  # dyads._triangle_factors_kernel at |J2 − J1|
                ro = ops[r, RAD]
                for i in range(i0, i1):
                    x1 = P[ja, 0, k, i]
                    y1 = P[ja, 1, k, i]
                    dx = P[jb, 0, k, i] - x1
                    dy = P[jb, 1, k, i] - y1
                    L = np.sqrt(dx * dx + dy * dy)
                    ta = const[kk, i]
                    tb = const[kk + 1, i]
                    kq = L * L + ta * ta - tb * tb
                    rd = 4.0 * L * L * ta * ta - kq * kq
                    h = np.sqrt(rd) * const[kk + 2, i]
                    scl = 1.0 / (2.0 * L * L)
                    fx = kq * scl
                    fy = h * scl
                    P[o, 0, k, i] = dx * fx - dy * fy + x1
                    P[o, 1, k, i] = dy * fx + dx * fy + y1
                    rad[ro, k, i] = rd
            else:  # RIGID_FRAME: dyads.coords at |J2 − J1|
                for i in range(i0, i1):
                    x1 = P[ja, 0, k, i]
                    y1 = P[ja, 1, k, i]
                    dx = P[jb, 0, k, i] - x1
                    dy = P[jb, 1, k, i] - y1
                    inv = 1.0 / np.sqrt(dx * dx + dy * dy)
                    fx = const[kk, i] * inv
                    fy = const[kk + 1, i] * inv
                    P[o, 0, k, i] = dx * fx - dy * fy + x1
                    P[o, 1, k, i] = dy * fx + dx * fy + y1
