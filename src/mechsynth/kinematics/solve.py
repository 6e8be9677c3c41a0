"""Solved inputs: per design and target, the input whose tracked point comes closest.

Path synthesis with *free timing* asks, for each design and each target point,
at which input (crank angle, slider travel) the tracked point comes closest to
the target.  The input then need not be a design variable: it is solved per
design and target.  :func:`solve_inputs` does it for any compiled linkage
program, vectorised over designs and targets (no Python loop over either)::

    from mechsynth.kinematics.library import load_linkage
    from mechsynth.kinematics.solve import solve_inputs

    program = load_linkage("fourbar").compile()
    res = solve_inputs(program, X, "P", targets)   # X (n, d); targets (m,) or (n, m) complex
    res.inputs      # (n, m): the solved input per design and target
    res.distance    # (n, m): |P − target| there (inf: the linkage assembles nowhere)
    res.motion      # the program's Motion at res.inputs, shape (n, m) (on first use)

The search, per design and target (the seed-002 biped's ``cranks = "solved"``
steps 1–3, made generic):

1. **Sampled cycle.**  The input range (:attr:`Program.input_range`; a crank's
   full turn by default) is sampled at ``samples`` inputs, in one program call
   for all designs (the designs are bound once, :meth:`Program.bind`); the
   squared distance of every sample to every target is one (n, m, samples)
   array.  The best sample is the closest *admissible* one (below), or, if none
   is, the least penalised.
2. **Parabola, then Newton.**  The vertex of the parabola through the best
   sample and its two neighbours (kept within one sample step), then
   ``newton`` Newton steps on central differences (step ``delta``); each
   proposal is evaluated for all (design, target) pairs at once and kept only
   where its score is lower (admissible and closer).
3. **The closest sample, unconstrained.**  Where the closest sample regardless
   of admissibility is not the best one, ``newton`` Newton steps on the
   distance alone from it; the result replaces the solution where it is
   admissible and closer (an optimum beside a narrow inadmissible band that the
   samples step over).
4. **Polish.**  Up to ``polish`` further Newton steps on the pairs that still
   move by more than ``tol``, each kept where lower, with central differences
   of ``delta/100`` shrinking tenfold a step (their bias is ∝ dp²): near a
   toggle of the linkage the distance is far from quadratic and two steps from
   a sample do not converge.

Admissibility (optional).  ``penalty(motion) -> (c, n, p)`` gives, for ``c``
classes of targets, a violation ``>= 0`` of whatever the caller requires at
each input (0: admissible; inf/NaN: not); ``classes`` (m,) says which class
each target belongs to.  A sample or proposal is scored by its squared
distance where admissible and ``offset + violation`` where not, so that every
admissible input beats every inadmissible one and among those the least
violating wins.  Without a penalty every assembled input is admissible.  A
constrained optimum lies on the edge of an inadmissible band; the result keeps
what a caller needs to search such edges itself (:attr:`SolvedInputs.edge`,
the proposals that came closer but were inadmissible, and
:attr:`SolvedInputs.samples`), and :func:`scores_at` scores inputs of chosen
(design, target) pairs.  The biped (:mod:`mechsynth.problems.biped`) declares
its penalty (radicands, morphology and the five-bar transmission at the
stance points) and its constraint-edge section beside itself.

The program can be a :class:`~mechsynth.kinematics.compile.Program` or any
object with the same protocol: ``bind(X)`` returning a callable ``bound(inputs)
-> motion`` whose ``motion.x[point]``, ``motion.y[point]`` are (n, p) arrays,
and ``input_kind``, ``input_range`` (e.g. the seed-002 leg,
:class:`~mechsynth.kinematics.legs.LegProgram`).

Accuracy: on random four-bars and targets the solved distance is at most that
of the best of a 0.01° scan plus 1e-9 wherever that minimum is unique (every
other local minimum farther than the distance varies within a sample step of
it) and the motion smooth there (no toggle within a sample step)
(``tests/test_solve.py``).  A minimum narrower than a sample step, two minima
closer than a sample step, or a minimum at a toggle's kink can be missed; more
``samples`` resolve the first two.  Cost: one program call for the samples, 3
for steps 1–2 (proposals of all pairs stacked), 2 per Newton step of steps 3–4
on the pairs concerned; the designs are bound once per set.

Use from a problem (the path and knee problems' free timing, later): solve once
per population, ``res = solve_inputs(program, X, tracked, targets, penalty=...)``,
then evaluate the constraints on ``res.motion`` (or on a full design vector with
``res.inputs`` as its timing, as :meth:`~mechsynth.problems.biped.BipedProblem.
full_design` does).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "OrderedInputs",
    "SampledInputs",
    "SolvedInputs",
    "input_grid",
    "scores_at",
    "solve_inputs",
    "solve_ordered_inputs",
]

FloatArray = NDArray[np.float64]
Penalty = Callable[[Any], ArrayLike]
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


@dataclass(frozen=True)
class SampledInputs:
    """The sampled input cycle of :func:`solve_inputs` (step 1).

    Attributes
    ----------
    inputs : ndarray (M,)
        The sampled inputs.
    step : float
        Their spacing ``h``.
    periodic : bool
        True for a crank's full turn (the first sample follows the last).
    x, y : ndarray (n, M)
        The tracked point at each sample.
    penalty : ndarray (c, n, M)
        The penalty of each class at each sample (zeros without a penalty).
    """

    inputs: FloatArray
    step: float
    periodic: bool
    x: FloatArray
    y: FloatArray
    penalty: FloatArray


@dataclass
class SolvedInputs:
    """What :func:`solve_inputs` found, per design and target (arrays (n, m)).

    Attributes
    ----------
    inputs : ndarray
        The solved inputs, within the input range (a crank angle in [lo, lo + 2π)).
    unwrapped : ndarray
        The same before the wrap into the range (continuous with the samples and
        :attr:`edge`).
    distance : ndarray
        ``|point − target|`` at :attr:`inputs`; inf where the linkage assembles
        at no sample.
    score : ndarray
        Squared distance where admissible, ``offset + violation`` where not.
    admissible : ndarray of bool
        Whether the solution meets the penalty (``score < offset``).
    edge : ndarray
        A refinement proposal that came closer than the solution but was
        inadmissible (NaN if none): a constrained optimum lies between it and the
        solution.
    samples : SampledInputs
    offset : float
        The score offset of an inadmissible input.
    """

    inputs: FloatArray
    unwrapped: FloatArray
    distance: FloatArray
    score: FloatArray
    admissible: NDArray[np.bool_]
    edge: FloatArray
    samples: SampledInputs
    offset: float
    _bound: Any = field(default=None, repr=False)
    _motion: Any = field(default=None, repr=False)

    @property
    def motion(self) -> Any:
        """The program's motion at :attr:`inputs` (n, m), computed on first use."""
        if self._motion is None:
            self._motion = self._bound(self.inputs)
        return self._motion


def input_grid(program: Any, samples: int) -> tuple[FloatArray, float, bool, float]:
    """``samples`` inputs over the program's input range: inputs, step, periodicity, span.

    A crank's full turn is sampled at ``lo + k·(2π/samples)``, k = 0 … samples − 1
    (periodic); any other range at ``samples`` evenly spaced inputs, ends included.
    """
    if program.input_range is None:
        raise ValueError("solve_inputs: the program declares no input range")
    lo, hi = (float(v) for v in program.input_range)
    span = hi - lo
    if program.input_kind == "crank" and abs(span - 2.0 * np.pi) <= 1e-12:
        step = span / samples
        return lo + np.arange(samples) * step, step, True, span
    grid = np.linspace(lo, hi, samples)
    return grid, span / (samples - 1), False, span


def _targets(targets: Any, n: int) -> tuple[FloatArray, FloatArray]:
    if isinstance(targets, tuple):
        tx, ty = (np.asarray(t, dtype=float) for t in targets)
    else:
        z = np.asarray(targets)
        tx, ty = np.asarray(z.real, dtype=float), np.asarray(z.imag, dtype=float)
    tx, ty = np.broadcast_arrays(tx, ty)
    if tx.ndim == 1:
        tx = tx[None, :]
        ty = ty[None, :]
    if tx.ndim != 2 or tx.shape[0] not in (1, n):
        raise ValueError(f"targets must have shape (m,) or ({n}, m), got {tx.shape}")
    return np.broadcast_to(tx, (n, tx.shape[1])), np.broadcast_to(ty, (n, ty.shape[1]))


def _d2(px: FloatArray, py: FloatArray, tx: FloatArray, ty: FloatArray) -> FloatArray:
    """Squared distances (inf where not finite)."""
    d = px - tx
    d *= d
    d += np.square(py - ty)
    d[~np.isfinite(d)] = np.inf
    return d


def _score(motion: Any, point: str, tx: FloatArray, ty: FloatArray, penalty: Penalty | None,
           cls: NDArray[np.intp] | None, offset: float) -> tuple[FloatArray, FloatArray]:
    d = _d2(motion.x[point], motion.y[point], tx, ty)
    if penalty is None:
        return d, d
    pen = np.asarray(penalty(motion), dtype=float)
    viol = pen[0] if pen.shape[0] == 1 else np.choose(np.broadcast_to(cls, d.shape), pen)
    return np.where(viol > 0.0, offset + viol, d), d


def scores_at(bound: Any, point: str, targets: tuple[FloatArray, FloatArray],
              inputs: ArrayLike, penalty: Penalty | None = None,
              classes: ArrayLike | None = None,
              offset: float = 1e6) -> tuple[FloatArray, FloatArray]:
    """Score and squared distance of inputs (n, p) against targets (n, p).

    Parameters
    ----------
    bound : callable
        Bound designs (``program.bind(X)``), n of them.
    point : str
        The tracked joint.
    targets : (tx, ty)
        Target coordinates, broadcastable to (n, p).
    inputs : array_like (n, p)
    penalty, classes, offset
        As :func:`solve_inputs`; ``classes`` broadcastable to (n, p).

    Returns
    -------
    score, d2 : ndarray (n, p)
    """
    with np.errstate(**_QUIET):
        m = bound(inputs)
        tx, ty = targets
        cls = None if classes is None else np.asarray(classes, dtype=np.intp)
        return _score(m, point, tx, ty, penalty, cls, offset)


def _newton(fm: FloatArray, f0: FloatArray, fp: FloatArray, ok: NDArray[np.bool_], dl: float,
            h: float) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Newton step on a function sampled at −dl, 0, +dl (0 where not ok), within ±h."""
    g2 = (fm - 2.0 * f0 + fp) / (dl * dl)
    ok = ok & (g2 > 0.0) & np.isfinite(g2)
    g1 = (fp - fm) / (2.0 * dl)
    return np.clip(np.where(ok, -g1 / np.where(ok, g2, 1.0), 0.0), -h, h), ok


def solve_inputs(
    program: Any,
    X: ArrayLike,
    point: str,
    targets: Any,
    *,
    samples: int = 72,
    penalty: Penalty | None = None,
    classes: ArrayLike | None = None,
    offset: float | None = None,
    newton: int = 2,
    delta: float = 1e-3,
    polish: int = 4,
    tol: float = 1e-10,
) -> SolvedInputs:
    """Per design and target, the input whose tracked point is closest to the target.

    Parameters
    ----------
    program : Program
        A compiled linkage program (or an object with its protocol, module docstring).
    X : array_like (n, d)
        Designs (the program's columns).
    point : str
        The tracked joint (e.g. ``program.tracked[0]``).
    targets : array_like of complex (m,) or (n, m), or (tx, ty)
        The targets, per design or shared.
    samples : int
        Inputs sampled over the range (72: 5° steps of a crank turn), >= 4.
    penalty : callable, optional
        ``penalty(motion) -> (c, n, p)`` violations (0: admissible) of ``c``
        classes of targets (module docstring).
    classes : array_like of int (m,), optional
        The class of each target (default all 0).
    offset : float, optional
        Score offset of an inadmissible input; must exceed every squared distance
        (default ``max(1e6, 1e3 × the largest sampled squared distance)``).
    newton : int
        Newton steps of step 2 (and of step 3).
    delta : float
        Finite-difference step of the Newton steps (in the input's unit).
    polish : int
        At most this many further Newton steps (step 4) on the (design, target)
        pairs whose last step exceeded ``tol``; 0 leaves the result of steps 1–3.
    tol : float
        Convergence tolerance of the polish, in the input's unit.

    Returns
    -------
    SolvedInputs
        Deterministic in ``X`` and ``targets``.

    Raises
    ------
    ValueError
        On a wrong shape or ``samples < 4``.
    """
    if isinstance(samples, bool) or int(samples) != samples or samples < 4:
        raise ValueError(f"solve_inputs: samples must be an integer >= 4, got {samples!r}")
    samples = int(samples)
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n = X.shape[0]
    tx, ty = _targets(targets, n)
    m = tx.shape[1]
    cls = np.zeros(m, dtype=np.intp) if classes is None else np.asarray(classes, dtype=np.intp)
    if cls.shape != (m,):
        raise ValueError(f"solve_inputs: classes must have shape ({m},), got {cls.shape}")
    grid, h, periodic, span = input_grid(program, samples)
    lo, hi = (float(v) for v in program.input_range)
    M = samples

    def clamp(t: FloatArray) -> FloatArray:
        """A proposal kept within a bounded input range (a full turn: as is)."""
        return t if periodic else np.clip(t, lo, hi)

    dl = float(delta)
    bound = program.bind(X)
    with np.errstate(**_QUIET):
        # 1. The cycle sampled: squared distances (n, m, M), penalties, the best sample.
        ms = bound(grid)
        px, py = ms.x[point], ms.y[point]
        # the (n, m, M) arrays are the search's largest: few, and reused in place
        D = px[:, None, :] - tx[:, :, None]
        D *= D
        t = py[:, None, :] - ty[:, :, None]
        t *= t
        D += t
        del t
        D[~np.isfinite(D)] = np.inf
        if offset is None:
            fin = D[np.isfinite(D)]
            offset = max(1e6, 1e3 * float(fin.max())) if fin.size else 1e6
        OFF = float(offset)
        if penalty is None:
            pen = np.zeros((1, n, M))
            S = D
        else:
            pen = np.asarray(penalty(ms), dtype=float)
            if pen.ndim != 3 or pen.shape[1:] != (n, M):
                raise ValueError(f"solve_inputs: penalty returned shape {pen.shape}, "
                                 f"expected (classes, {n}, {M})")
            S = pen[cls].transpose(1, 0, 2)  # (n, m, M): the penalty of each target's class
            adm = S == 0.0
            S += OFF
            np.copyto(S, D, where=adm)  # = where(penalty == 0, D, OFF + penalty)
            del adm
        j = np.argmin(S, axis=2)

        def take(A: FloatArray, jj: NDArray[np.intp]) -> FloatArray:
            return np.take_along_axis(A, jj[..., None], axis=2)[..., 0]

        if periodic:
            jm, jp = (j - 1) % M, (j + 1) % M
        else:
            jm, jp = np.maximum(j - 1, 0), np.minimum(j + 1, M - 1)
        s0, sm, sp = take(S, j), take(S, jm), take(S, jp)
        T = grid[j]
        best = s0
        dbest = take(D, j)
        pn = penalty

        def scores(*Ts: FloatArray) -> list[tuple[FloatArray, FloatArray]]:
            """(score, d²) at each (n, m) input array, in one program call."""
            r = len(Ts)
            sc, d = _score(bound(np.hstack(Ts)), point, np.tile(tx, (1, r)),
                           np.tile(ty, (1, r)), pn, np.tile(cls, r), OFF)
            return [(sc[:, i * m : (i + 1) * m], d[:, i * m : (i + 1) * m]) for i in range(r)]

        def accept(T_new: FloatArray, s_new: FloatArray, d_new: FloatArray) -> None:
            nonlocal T, best, dbest
            better = s_new < best
            T = np.where(better, T_new, T)
            best = np.where(better, s_new, best)
            dbest = np.where(better, d_new, dbest)

        # 2. From the best sample: the parabola's vertex, then Newton steps (the
        # derivatives evaluated with each proposal), each kept where lower; a closer
        # inadmissible proposal marks a constraint edge.
        den = sm - 2.0 * s0 + sp
        ok = (s0 < OFF) & (sm < OFF) & (sp < OFF) & (den > 0.0)
        if not periodic:
            ok &= (j > 0) & (j < M - 1)
        V0 = clamp(T + np.clip(np.where(ok, 0.5 * h * (sm - sp) / np.where(ok, den, 1.0), 0.0),
                               -h, h))
        (vm, _), (sv, dv), (vp, _), (tm, _), (tp, _) = scores(V0 - dl, V0, V0 + dl,
                                                              T - dl, T + dl)
        took = sv < best
        accept(V0, sv, dv)
        fm, fp = np.where(took, vm, tm), np.where(took, vp, tp)
        edge = np.full((n, m), np.nan)
        for i in range(newton):
            last = i == newton - 1
            step, ok = _newton(fm, best, fp, (best < OFF) & (fm < OFF) & (fp < OFF), dl, h)
            P = clamp(T + step)
            if not last:
                (pm, _), (ps, pd), (pp, _) = scores(P - dl, P, P + dl)
            else:
                ((ps, pd),) = scores(P)
            edge = np.where(ok & (ps >= OFF) & (pd < best), P, edge)
            took = ps < best
            accept(P, ps, pd)
            if not last:  # derivatives at the point kept (none needed where P was not)
                fm, fp = np.where(took, pm, fm), np.where(took, pp, fp)
        # 3. Where the closest sample is not the best one (it is inadmissible): Newton
        # steps on the distance alone from it, on the compressed (design, target) pairs.
        jA = np.argmin(D, axis=2)
        rows, pts = np.nonzero((jA != j) & np.isfinite(take(D, jA)))
        if rows.size:
            bc = program.bind(X[rows])
            tgt = (tx[rows, pts, None], ty[rows, pts, None])
            cc = cls[pts, None]

            def at(Tc: FloatArray) -> tuple[FloatArray, FloatArray]:
                return _score(bc(Tc), point, tgt[0], tgt[1], pn, cc, OFF)

            TA = grid[jA[rows, pts]][:, None]
            for _ in range(newton):
                dA3 = at(TA + np.array([-dl, 0.0, dl]))[1]
                stepA, _ = _newton(dA3[:, :1], dA3[:, 1:2], dA3[:, 2:],
                                   np.ones((rows.size, 1), dtype=bool), dl, h)
                TA = clamp(TA + stepA)
            sA, dA = (a[:, 0] for a in at(TA))
            TA = TA[:, 0]
            gap = TA - T[rows, pts]
            if periodic:
                gap -= span * np.round(gap / span)
            b0 = best[rows, pts]
            near = (sA >= OFF) & (dA < b0) & (np.abs(gap) <= 2.0 * h) & np.isnan(edge[rows, pts])
            edge[rows[near], pts[near]] = (T[rows, pts] + gap)[near]
            s_full = np.full((n, m), np.inf)
            s_full[rows, pts] = sA
            d_full = np.full((n, m), np.inf)
            d_full[rows, pts] = dA
            t_full = T.copy()
            t_full[rows, pts] = TA
            accept(t_full, s_full, d_full)
        # 4. Polish: Newton steps with a smaller difference on the pairs still moving
        # (an optimum near a toggle, where the distance is far from quadratic).
        # The central difference's bias (∝ dp²) shrinks with the steps: dp follows them.
        if polish:
            rows, pts = np.nonzero(np.isfinite(best))
            dp = np.full((rows.size, 1), dl * 1e-2)
        for _ in range(polish):
            if not rows.size:
                break
            bc = program.bind(X[rows])
            tgt = (tx[rows, pts, None], ty[rows, pts, None])
            cc = cls[pts, None]
            T0 = T[rows, pts][:, None]
            sc3 = _score(bc(T0 + dp * np.array([-1.0, 0.0, 1.0])), point, tgt[0], tgt[1], pn,
                         cc, OFF)[0]
            stepP, okP = _newton(sc3[:, :1], sc3[:, 1:2], sc3[:, 2:],
                                 (sc3 < OFF).all(axis=1, keepdims=True), dp, h)
            P1 = clamp(T0 + stepP)
            sP, dP = (a[:, 0] for a in _score(bc(P1), point, tgt[0], tgt[1], pn, cc, OFF))
            better = sP < best[rows, pts]
            r, q = rows[better], pts[better]
            T[r, q] = P1[better, 0]
            best[r, q] = sP[better]
            dbest[r, q] = dP[better]
            # go on where the step was large; a rejected step again with a smaller dp
            moving = (np.abs(stepP[:, 0]) > tol) & okP[:, 0] & (better | (dp[:, 0] > 1e-8))
            dp = np.maximum(np.minimum(0.1 * dp, 10.0 * np.abs(stepP)), 1e-8)[moving]
            rows, pts = rows[moving], pts[moving]
        inputs = np.mod(T - lo, span) + lo if periodic else T
        dist = np.sqrt(dbest)
    return SolvedInputs(
        inputs=inputs, unwrapped=T, distance=dist, score=best, admissible=best < OFF,
        edge=edge, samples=SampledInputs(grid, float(h), periodic, px, py, pen), offset=OFF,
        _bound=bound,
    )


# ====================================================== ordered (monotone) inputs
@dataclass
class OrderedInputs:
    """What :func:`solve_ordered_inputs` found, per design (arrays (n, m) or (n,)).

    Attributes
    ----------
    inputs : ndarray (n, m)
        The inputs, unwrapped: monotone in :attr:`direction` from the first target
        and spanning less than one turn (a closed path) or at most one turn.
    direction : ndarray (n,)
        +1 (counter-clockwise) or −1.
    d2 : ndarray (n, m)
        Squared distance of the tracked point to each target there (inf where the
        linkage does not assemble at the sampled assignment).
    """

    inputs: FloatArray
    direction: FloatArray
    d2: FloatArray
    _bound: Any = field(default=None, repr=False)
    _motion: Any = field(default=None, repr=False)

    @property
    def motion(self) -> Any:
        """The program's motion at :attr:`inputs` (n, m), computed on first use."""
        if self._motion is None:
            self._motion = self._bound(self.inputs)
        return self._motion


def _use_compiled(work: int) -> bool:
    from .jit import use_compiled

    return use_compiled(work, "ordered")


def _ordered_dp(E: FloatArray) -> FloatArray:
    """The dynamic programme of a monotone assignment of m targets to W window samples.

    ``E`` (m, ..., W): the cost of target k at window sample w.  The assignment
    ``0 = w_1 <= w_2 <= … <= w_m < W`` (the first target at the window's start)
    of least ``Σ_k E[k, w_k]`` has cost ``min_w C[m − 1, ..., w]`` of the table
    ``C[k, ..., w]`` returned (the cheapest assignment of targets 1 … k + 1 with
    target k + 1 at w): running minima along the window, O(m·W), vectorised over
    the middle axes; :func:`_backtrack` recovers the assignment.
    """
    C = np.empty_like(E)
    C[0] = np.inf
    C[0, ..., 0] = E[0, ..., 0]
    for k in range(1, E.shape[0]):  # a loop over one population's targets, not its designs
        np.minimum.accumulate(C[k - 1], axis=-1, out=C[k])
        C[k] += E[k]
    return C


def _backtrack(C: FloatArray) -> NDArray[np.intp]:
    """The window indices (..., m) of the assignment whose table is ``C`` (m, ..., W)."""
    m, W = C.shape[0], C.shape[-1]
    idx = np.empty((*C.shape[1:-1], m), dtype=np.intp)
    idx[..., m - 1] = np.argmin(C[m - 1], axis=-1)
    w = np.arange(W)
    for k in range(m - 2, -1, -1):
        idx[..., k] = np.argmin(np.where(w <= idx[..., k + 1, None], C[k], np.inf), axis=-1)
    return idx


def solve_ordered_inputs(
    program: Any,
    X: ArrayLike,
    point: str,
    targets: ArrayLike,
    *,
    closed: bool,
    direction: str = "either",
    samples: int = 72,
    starts: int = 4,
    newton: int = 4,
    delta: float = 1e-4,
) -> OrderedInputs:
    """Per design, inputs that reach the targets *in order* within one turn, closest.

    Free timing with the order condition kept exact: each design's tracked
    point is sampled over a crank turn (``samples`` inputs, one program call),
    and the inputs at the targets are the monotone assignment of least total
    squared distance (:func:`_ordered_dp`), from each of the ``starts`` best
    local minima of the first target's distance and in each allowed direction;
    then ``newton`` Newton steps on each target's distance (central differences
    of step ``delta``, each step within one sample and kept where closer), after
    which the inputs are made monotone again by a running maximum (a pair that
    crossed shares one input).  So every design gets an admissible timing: one
    direction, the targets in their order, less than a turn.

    Parameters
    ----------
    program : Program
        A compiled linkage program with a crank input over a full turn.
    X : array_like (n, d)
    point : str
        The tracked joint.
    targets : array_like of complex (m,)
    closed : bool
        The targets are cyclic: the input returns to the first after the last.
    direction : {"either", "ccw", "cw"}
    samples, starts, newton, delta
        As above.

    Returns
    -------
    OrderedInputs
        Deterministic in ``X`` and ``targets``.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n = X.shape[0]
    z = np.asarray(targets, dtype=complex).reshape(-1)
    m = z.size
    grid, h, periodic, span = input_grid(program, samples)
    if not periodic:
        raise ValueError("solve_ordered_inputs: needs a crank input over a full turn")
    M = grid.size
    dirs = {"either": (1.0, -1.0), "ccw": (1.0,), "cw": (-1.0,)}[direction]
    bound = program.bind(X)
    compiled = _use_compiled(n * m * M * len(dirs))  # the assignment (jit_ordered)
    with np.errstate(**_QUIET):
        ms = bound(grid)
        best_cost = np.full(n, np.inf)
        best_T = np.zeros((n, m))
        best_dir = np.ones(n)
        ar = np.arange(n)
        if compiled:  # the distance table, the starts and the assignment per design, to the bit
            from .jit_ordered import ordered_assignment

            best_cost, best_T, best_dir = ordered_assignment(ms.x[point], ms.y[point], z,
                                                             starts, dirs, grid, h)
            dirs = ()
        else:
            D = _d2(ms.x[point][:, None, :], ms.y[point][:, None, :],
                    z.real[None, :, None], z.imag[None, :, None])  # (n, m, M)
            d0 = D[:, 0, :]
            # start candidates: the best local minima of the first target's distance
            local = ((d0 <= np.roll(d0, 1, axis=1)) & (d0 <= np.roll(d0, -1, axis=1))
                     & np.isfinite(d0))
            key = np.where(local, d0, np.inf)
            cand = np.argsort(key, axis=1, kind="stable")[:, :min(int(starts), M)]  # (n, c)
        for s in dirs:
            # window sample w of start j is grid index (j + s·w) mod M: a slice of the
            # doubled cycle (reversed for clockwise), gathered per design and candidate
            Ds = D if s > 0 else np.roll(D[:, :, ::-1], 1, axis=2)
            js = cand if s > 0 else np.mod(-cand, M)
            view = np.lib.stride_tricks.sliding_window_view(
                np.concatenate([Ds, Ds], axis=2), M, axis=2)  # (n, m, M + 1, M)
            E = np.ascontiguousarray(view[ar[:, None], :, js].transpose(2, 0, 1, 3))
            C = _ordered_dp(E)  # (m, n, c, M)
            cost = C[-1].min(axis=-1)  # (n, c)
            ic = np.argmin(cost, axis=1)
            cst = cost[ar, ic]
            wk = _backtrack(np.ascontiguousarray(C[:, ar, ic]))  # (n, m) window offsets
            T = grid[cand[ar, ic]][:, None] + s * h * wk
            take = cst < best_cost
            best_cost = np.where(take, cst, best_cost)
            best_T = np.where(take[:, None], T, best_T)
            best_dir = np.where(take, s, best_dir)
        T = best_T
        tx, ty = np.broadcast_to(z.real, (n, m)), np.broadcast_to(z.imag, (n, m))
        # Newton steps: ``newton`` at ``delta``, then two at delta/100 (the central
        # difference's bias ∝ delta² would hold the squared distance near 1e-18)
        deltas = [float(delta)] * int(newton) + ([float(delta) * 1e-2] * 2 if newton else [])
        if compiled and deltas:  # the same steps in one compiled loop, to the bit
            from .jit_ordered import ordered_newton

            got = ordered_newton(bound, point, T, z.real, z.imag, deltas, h)
            if got is not None:
                T, deltas = got, []
        f0 = None  # the distance at T: placed once, then carried from each step's check
        for dl in deltas:
            if f0 is None:
                mt = bound(np.hstack([T - dl, T, T + dl]))
                P3 = _d2(mt.x[point], mt.y[point], np.tile(tx, 3), np.tile(ty, 3))
                fm, f0, fp = P3[:, :m], P3[:, m:2 * m], P3[:, 2 * m:]
            else:
                mt = bound(np.hstack([T - dl, T + dl]))
                P2 = _d2(mt.x[point], mt.y[point], np.tile(tx, 2), np.tile(ty, 2))
                fm, fp = P2[:, :m], P2[:, m:]
            step, ok = _newton(fm, f0, fp, np.isfinite(fm) & np.isfinite(f0) & np.isfinite(fp),
                               dl, h)
            if not ok.any():
                break
            P = T + step
            mt = bound(P)
            q0 = _d2(mt.x[point], mt.y[point], tx, ty)
            take = ok & (q0 < f0)
            T = np.where(take, P, T)
            f0 = np.where(take, q0, f0)  # the distance at the new T, to the bit
        # monotone again in the direction of rotation (a crossed pair shares an input)
        sgn = best_dir[:, None]
        T = sgn * np.maximum.accumulate(sgn * T, axis=1)
        # within one turn of the first target (a closed path: strictly, to return to it)
        T = sgn * np.minimum(sgn * T, sgn * T[:, :1] + (span - (1e-9 if closed else 0.0)))
        if not closed:  # where T₁ + span − T₁ rounds above span: the next double inside
            for _ in range(4):
                over = sgn * (T - T[:, :1]) > span
                if not over.any():
                    break
                T = np.where(over, np.nextafter(T, T[:, :1]), T)
        mt = bound(T)
        d2 = _d2(mt.x[point], mt.y[point], tx, ty)
    return OrderedInputs(T, best_dir, d2, bound, mt)
