"""Peer adapter: pylinkage's numba batch simulation of mechsynth's library four-bar.

pylinkage (>= 1.3, optional benchmark dependency) simulates a population of
parameter variants of one topology with
:func:`pylinkage.population._batch_sim.simulate_batch` (what
``pylinkage.population.Ensemble.simulate`` calls): a Python loop over the
members, each running the numba-compiled ``pylinkage.solver.simulation.simulate``
kernel over all steps.  This module builds mechsynth's four-bar
(``src/mechsynth/kinematics/library/fourbar.toml``) in pylinkage's component API

* ``A``: :class:`~pylinkage.components.Ground` at ``(x0, y0)``;
* ``D``: :class:`~pylinkage.components.Ground` at ``A + r1·(cos θ0, sin θ0)``;
* ``B``: :class:`~pylinkage.actuators.Crank` about ``A``, radius ``r2``;
* ``C``: :class:`~pylinkage.dyads.RRRDyad` on ``(B, D)``, distances ``(r3, r4)``;
* ``P``: :class:`~pylinkage.dyads.FixedDyad` on ``(B, C)``, distance
  ``hypot(rcx, rcy)`` and angle ``atan2(rcy, rcx)`` from the direction
  ``B → C`` (i.e. ``P = B + rcx·e + rcy·(j·e)``, ``e`` the unit vector ``B → C``),

and exposes it as a timed callable for the kinematics speed benchmark.

pylinkage's RRR solver keeps the circle intersection nearest to the previous
position (hysteresis), so the circuit is fixed by the initial position of ``C``:
it is set to mechsynth's ``sigma = +1`` solution (``C`` left of the directed
line ``B → D``).  pylinkage's ``simulate`` advances the crank *before* it records
a step, so the crank starts at ``-2π/positions`` and step ``k`` is at
``q_k = 2π·k/positions``.
"""

from __future__ import annotations

import importlib.util
import math
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["DESIGN_KEYS", "available", "fourbar_batch"]

#: The design arrays :func:`fourbar_batch` reads (lengths, pivot, θ0 in radians, coupler point).
DESIGN_KEYS: tuple[str, ...] = ("r1", "r2", "r3", "r4", "x0", "y0", "theta0", "rcx", "rcy")


def available() -> bool:
    """Tell whether pylinkage can be imported.

    Returns
    -------
    bool
        True when the ``pylinkage`` package is installed.
    """
    return importlib.util.find_spec("pylinkage") is not None


def _initial_state(
    d: dict[str, NDArray[np.float64]], q_start: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Joint positions and user constraints of every design at crank angle ``q_start``.

    Parameters
    ----------
    d : dict of str to ndarray
        The (n,) design arrays named in :data:`DESIGN_KEYS`.
    q_start : float
        Crank angle (radians) of the initial configuration.

    Returns
    -------
    positions : ndarray, shape (n, 5, 2)
        ``A, D, B, C, P`` (pylinkage's component order), ``C`` on the
        ``sigma = +1`` circuit; NaN where the loop does not close at ``q_start``.
    constraints : ndarray, shape (n, 5)
        pylinkage's user constraint vector ``(r2, r3, r4, |P - B|, angle)``.
    """
    a = d["x0"] + 1j * d["y0"]
    pd = a + d["r1"] * np.exp(1j * d["theta0"])
    b = a + d["r2"] * np.exp(1j * q_start)
    u = pd - b
    dist = np.abs(u)
    along = (d["r3"] ** 2 - d["r4"] ** 2 + dist**2) / (2.0 * dist)
    with np.errstate(invalid="ignore"):
        left = np.sqrt(d["r3"] ** 2 - along**2)
    c = b + u / dist * (along + 1j * left)
    e = (c - b) / np.abs(c - b)
    p = b + (d["rcx"] + 1j * d["rcy"]) * e
    pts = np.stack([a, pd, b, c, p], axis=1)
    positions = np.stack([pts.real, pts.imag], axis=-1)
    constraints = np.stack(
        [
            d["r2"],
            d["r3"],
            d["r4"],
            np.hypot(d["rcx"], d["rcy"]),
            np.arctan2(d["rcy"], d["rcx"]),
        ],
        axis=1,
    )
    return np.ascontiguousarray(positions), np.ascontiguousarray(constraints)


def fourbar_batch(
    designs: dict[str, np.ndarray], positions: int
) -> Callable[[], NDArray[np.complex128]]:
    """Prepare pylinkage's batch simulation of many four-bar designs.

    Parameters
    ----------
    designs : dict of str to ndarray
        (n,) arrays ``r1, r2, r3, r4, x0, y0, theta0`` (radians), ``rcx, rcy``.
    positions : int
        Crank positions per design, ``q_k = 2π·k/positions`` for ``k = 0 .. positions - 1``.

    Returns
    -------
    callable
        ``run() -> P``, ``P`` the coupler point as a complex array (n, positions)
        (NaN where pylinkage finds the loop open).

    Notes
    -----
    Outside the timed callable (done here, once): importing pylinkage, building
    the template :class:`pylinkage.simulation.Linkage` from the first design and
    converting it to ``SolverData`` (``linkage_to_solver_data``), and computing
    every design's initial joint positions (n, 5, 2) and user constraint vector
    (n, 5) with numpy.  Inside the timed callable: one
    ``simulate_batch(template, constraints, initial_positions, positions, 1.0)``
    call (its per-member constraint expansion and copies, and the numba
    ``simulate`` kernel for each member) and slicing ``P`` out of the
    (n, positions, 5, 2) trajectory into a complex array.  The first call also
    pays numba's compilation or cache load; warm it up before timing.
    """
    from pylinkage.actuators import Crank
    from pylinkage.bridge.solver_conversion import linkage_to_solver_data
    from pylinkage.components import Ground
    from pylinkage.dyads import FixedDyad, RRRDyad
    from pylinkage.population._batch_sim import simulate_batch
    from pylinkage.simulation import Linkage

    d = {k: np.atleast_1d(np.asarray(designs[k], dtype=np.float64)) for k in DESIGN_KEYS}
    step = 2.0 * math.pi / positions
    q_start = -step
    init, cons = _initial_state(d, q_start)

    # Template topology from design 0 (its numbers are overwritten per member).
    g_a = Ground(float(init[0, 0, 0]), float(init[0, 0, 1]), name="A")
    g_d = Ground(float(init[0, 1, 0]), float(init[0, 1, 1]), name="D")
    crank = Crank(
        anchor=g_a,
        radius=float(d["r2"][0]),
        angular_velocity=step,
        initial_angle=q_start,
        name="B",
    )
    rocker = RRRDyad(
        anchor1=crank.output,
        anchor2=g_d,
        distance1=float(d["r3"][0]),
        distance2=float(d["r4"][0]),
        x=float(init[0, 3, 0]),
        y=float(init[0, 3, 1]),
        name="C",
    )
    point = FixedDyad(
        anchor1=crank.output,
        anchor2=rocker,
        distance=float(cons[0, 3]),
        angle=float(cons[0, 4]),
        name="P",
    )
    linkage = Linkage([g_a, g_d, crank, rocker, point], name="fourbar")
    template = linkage_to_solver_data(linkage)
    if not (
        np.allclose(np.asarray(linkage.get_constraints(), dtype=np.float64), cons[0])
        and np.allclose(template.positions, init[0], equal_nan=True)
    ):
        raise RuntimeError("pylinkage's component order or constraint layout is not A, D, B, C, P")
    ip = linkage.components.index(point)

    def run() -> NDArray[np.complex128]:
        traj = simulate_batch(template, cons, init, positions, 1.0)
        return traj[:, :, ip, 0] + 1j * traj[:, :, ip, 1]

    return run


# ------------------------------------------------------------------ self-check
def _near_default(n: int, seed: int = 0) -> dict[str, NDArray[np.float64]]:
    """Designs near the library default, each value scaled by ``1 + 0.02·U(-1, 1)``.

    Parameters
    ----------
    n : int
        Number of designs.
    seed : int
        Random seed.

    Returns
    -------
    dict of str to ndarray
        (n,) arrays keyed by :data:`DESIGN_KEYS`; ``theta0 = 0.02·U(-1, 1)`` rad.
    """
    rng = np.random.default_rng(seed)
    base = {
        "r1": 1.0,
        "r2": 0.4,
        "r3": 1.0,
        "r4": 0.8,
        "x0": 0.0,
        "y0": 0.0,
        "rcx": 0.5,
        "rcy": 0.3,
    }
    out = {k: v * (1.0 + 0.02 * rng.uniform(-1.0, 1.0, n)) for k, v in base.items()}
    out["theta0"] = 0.02 * rng.uniform(-1.0, 1.0, n)
    return out


def _best_of(fn: Callable[[], object], repeats: int = 5) -> float:
    """Best wall time of ``repeats`` calls of ``fn``, in seconds."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _main() -> None:
    """Check pylinkage's coupler curve against mechsynth's program and time both."""
    from mechsynth.kinematics.library import load_linkage

    prog = load_linkage("fourbar").compile()
    cols = tuple(prog.columns)
    print("mechsynth columns:", cols, "default:", np.asarray(prog.default_design()).tolist())

    def mechsynth_batch(
        d: dict[str, NDArray[np.float64]], positions: int
    ) -> Callable[[], NDArray[np.complex128]]:
        x = np.stack([d[c] for c in cols], axis=1)
        q = 2.0 * np.pi * np.arange(positions) / positions

        def run() -> NDArray[np.complex128]:
            m = prog(x, q)
            return np.asarray(m.x["P"]) + 1j * np.asarray(m.y["P"])

        return run

    positions = 20
    d = _near_default(200)
    p_pl = fourbar_batch(d, positions)()
    p_ms = mechsynth_batch(d, positions)()
    err = np.abs(p_pl - p_ms)
    print(
        f"200 designs x {positions} positions: NaN pylinkage {int(np.isnan(p_pl).sum())}, "
        f"mechsynth {int(np.isnan(p_ms).sum())}; max |P_pylinkage - P_mechsynth| = "
        f"{np.nanmax(err):.3e}"
    )

    for n in (20, 1000):
        dn = _near_default(n, seed=1)
        run_pl = fourbar_batch(dn, positions)
        run_ms = mechsynth_batch(dn, positions)
        run_pl()
        run_ms()
        t_pl = _best_of(run_pl)
        t_ms = _best_of(run_ms)
        print(
            f"batch {n:5d}, {positions} positions: pylinkage {n / t_pl:12.0f} designs/s, "
            f"mechsynth {n / t_ms:12.0f} designs/s, pylinkage/mechsynth {t_ms / t_pl:.3f}"
        )


if __name__ == "__main__":
    _main()
