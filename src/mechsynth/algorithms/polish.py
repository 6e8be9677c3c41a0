"""Local polish of one design with SLSQP (or trust-constr), on a fixed evaluation budget.

The final stage of :class:`~mechsynth.algorithms.lshade.LShade`: from the best
point a population search found, a gradient-based local solver tightens the
last digits.  The problem is seen only through the
:class:`~mechsynth.algorithms.base.OptProblem` view (bounds and a vectorised
``evaluate``); gradients are forward (or central) finite differences whose
``d + 1`` (or ``2d + 1``) points are evaluated in **one** ``problem.evaluate``
call, and ``f`` and ``g`` of a point are computed together once and cached.

The local solver works on scaled variables ``z = (x − lower) / (upper − lower)``
in the unit box, with the objective divided by ``|f(x0)|`` and each constraint
divided by the norm of its gradient at the start (so a constraint value is
roughly a distance in the unit box).  Constraints are handed to SLSQP as
``c(z) = −g/scale − margin >= 0``.  SLSQP typically stops 1e-10 outside an
active constraint; a final Gauss-Newton projection onto the near-active
constraints (:meth:`_Model.restore`, a few evaluations) moves it just inside.

Least squares.  A problem whose objective is a sum of squares may offer its
residuals: an optional method ``evaluate_residuals(X) -> (Evaluation, R)``
(read with ``getattr``, the :class:`~mechsynth.algorithms.base.OptProblem`
protocol stays minimal) with ``R`` of shape (n, m) and ``f = Σ_j R_j²``.  The
polish then starts with :func:`scipy.optimize.least_squares` (dogbox: a
rectangular trust region, bounds in the unit box, forward-difference Jacobian of the ``m``
residuals evaluated in one batched call, violated constraints appended as
penalty residuals ``w·max(g/scale, 0)``) before SLSQP: a Gauss–Newton model
of the residuals converges quadratically where the optimum is a zero of them
(a path through exactly reachable targets), to round-off rather than to the
1e-7 that a quasi-Newton model of ``f`` reaches.  It gets at most half the
budget; SLSQP then starts from the best point so far (measured: ``benchmarks/
bench_reliability.py``).  Like every other point its iterates are judged by
the rule, so a penalty that ends infeasible costs only its evaluations.
Why dogbox: from the same start (a Stephenson I six-bar through ten points of
its own curve, J = 9.7e-6, no bound active) it reached J = 4.7e-30 in 28
evaluations, unbounded trust-region reflective 4.7e-30 in 85, while the
bounded trust-region reflective stalled at 8.8e-6 after 2,000 and SLSQP stopped
at 3.7e-13 after 2,384.

Guarantee: every evaluated point, finite-difference points included, is
compared with the best so far by the comparison ``rule`` (Deb's rules by
default) and the best is returned, so the result is never worse or less
feasible than the start, whatever the local solver does (fails, diverges,
meets NaNs, or runs out of budget mid-iteration).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import Bounds, NonlinearConstraint, minimize

from ..evaluation import Evaluation
from .base import OptProblem
from .selection import DebRule, Rule

__all__ = ["POLISH_METHODS", "PolishResult", "polish"]

POLISH_METHODS = ("SLSQP", "trust-constr")

#: value handed to the local solver for a non-finite objective (scaled units).
_BIG_F = 1e10
#: value handed to the local solver for a NaN constraint (scaled units, violated).
_BIG_G = 1e6


class _Stop(Exception):
    """Raised inside the scipy callbacks when the budget (evaluations or time) is spent."""


class _Patience(Exception):
    """Raised by the iteration callback when the best point has stopped improving."""


@dataclass
class PolishResult:
    """Outcome of :func:`polish`.

    Attributes
    ----------
    x : ndarray (d,)
        The best point evaluated (by ``rule``); ``x0`` itself if nothing beat it.
    evaluation : Evaluation
        Its one-row evaluation.
    x0 : ndarray (d,)
        The start point (clipped to the bounds).
    start_evaluation : Evaluation
        The start point's evaluation.
    nfev : int
        Individuals evaluated by the polish (the start included unless it was
        passed in as ``start``).
    nit : int
        Local-solver iterations completed.
    improved : bool
        True when ``x`` is strictly better than ``x0`` under ``rule``.
    success : bool
        Whether the local solver reported convergence.
    message : str
        The solver's message, or why it was stopped.
    method : str
        ``"SLSQP"`` or ``"trust-constr"``.
    least_squares : dict or None
        The least-squares stage (evaluations, iterations, start and end
        objective, message) when the problem offered residuals, else None.
    """

    x: NDArray[np.float64]
    evaluation: Evaluation
    x0: NDArray[np.float64]
    start_evaluation: Evaluation
    nfev: int
    nit: int
    improved: bool
    success: bool
    message: str
    method: str
    least_squares: dict[str, Any] | None = None

    @property
    def f(self) -> float:
        """Objective of :attr:`x`."""
        return float(self.evaluation.f[0])

    def summary(self) -> dict[str, Any]:
        """JSON-able summary (for ``OptimizeResult.extra``)."""
        return {
            "method": self.method,
            "nfev": self.nfev,
            "nit": self.nit,
            "improved": self.improved,
            "success": self.success,
            "message": self.message,
            "f_start": float(self.start_evaluation.f[0]),
            "f": self.f,
            "feasible_start": bool(self.start_evaluation.feasible[0]),
            "feasible": bool(self.evaluation.feasible[0]),
            "least_squares": self.least_squares,
        }


class _Model:
    """Cached, counted, scaled view of the problem for the local solver."""

    def __init__(
        self,
        problem: OptProblem,
        rule: Rule,
        max_evaluations: int | None,
        max_time: float | None,
        fd_step: float,
        central: bool,
        margin: float,
        periodic: NDArray[np.bool_] | None = None,
        should_stop: Callable[[int], bool] | None = None,
    ) -> None:
        self.problem = problem
        self.should_stop = should_stop
        self.rule = rule
        lo = np.asarray(problem.lower, dtype=float)
        hi = np.asarray(problem.upper, dtype=float)
        finite = np.isfinite(lo) & np.isfinite(hi)
        self.offset = np.where(finite, lo, 0.0)
        self.span = np.where(finite, hi - lo, 1.0)
        self.fixed = finite & (self.span <= 0)
        self.span = np.where(self.fixed, 1.0, self.span)
        with np.errstate(invalid="ignore"):
            self.zlo = np.where(np.isfinite(lo), (lo - self.offset) / self.span, -np.inf)
            self.zhi = np.where(np.isfinite(hi), (hi - self.offset) / self.span, np.inf)
        self.zhi = np.where(self.fixed, self.zlo, self.zhi)
        # periodic variables (period upper − lower): unbounded in z, wrapped into the box
        per = np.zeros(lo.shape, dtype=bool) if periodic is None else periodic & finite
        self.periodic = per & ~self.fixed
        self.any_periodic = bool(self.periodic.any())
        self.zlo = np.where(self.periodic, -np.inf, self.zlo)
        self.zhi = np.where(self.periodic, np.inf, self.zhi)
        self.max_evaluations = max_evaluations
        self.deadline = None if max_time is None else time.perf_counter() + max_time
        self.fd_step = fd_step
        self.central = central
        self.margin = margin
        self.nfev = 0
        self.n_improved = 0
        self.best_x: NDArray[np.float64] | None = None
        self.best_ev: Evaluation | None = None
        self._values: dict[bytes, tuple[float, NDArray[np.float64]]] = {}
        self._jac_key: bytes | None = None
        self._jac: tuple[NDArray[np.float64], NDArray[np.float64]] = (np.empty(0), np.empty(0))
        self.fscale = 1.0
        self.fref = 1.0
        self.gscale: NDArray[np.float64] = np.ones(0)
        self.cols: NDArray[np.intp] = np.zeros(0, dtype=np.intp)
        self.residual_fn: Callable[[NDArray[np.float64]], tuple[Evaluation, NDArray]] | None = None
        self.last_R: NDArray[np.float64] = np.empty((0, 0))

    # ----------------------------------------------------------- mapping
    def to_x(self, Z: NDArray[np.float64]) -> NDArray[np.float64]:
        Z = np.clip(Z, self.zlo, self.zhi)
        if self.any_periodic:
            Z = np.where(self.periodic, np.mod(Z, 1.0), Z)
        return self.offset + Z * self.span

    def to_z(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip((x - self.offset) / self.span, self.zlo, self.zhi)

    def clip(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(z, self.zlo, self.zhi)

    # -------------------------------------------------------- evaluation
    def offer(self, X: NDArray[np.float64], ev: Evaluation) -> None:
        """Keep the best of ``ev`` if it is strictly better than the best so far."""
        i = int(self.rule.order(ev)[0])
        cand = ev.take(np.array([i]))
        if self.best_ev is None:
            self.best_x, self.best_ev = X[i].copy(), cand
            return
        if self.rule.better(cand, self.best_ev)[0] and not self.rule.better(self.best_ev, cand)[0]:
            self.best_x, self.best_ev = X[i].copy(), cand
            self.n_improved += 1

    def evaluate(self, Z: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Evaluate rows of ``Z`` in one call (raises :class:`_Stop` if over budget)."""
        n = Z.shape[0]
        if self.max_evaluations is not None and self.nfev + n > self.max_evaluations:
            raise _Stop(f"evaluation budget spent ({self.nfev} of {self.max_evaluations})")
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise _Stop("time limit reached")
        if self.should_stop is not None and self.should_stop(self.nfev):
            raise _Stop("stopped by callback")
        X = self.to_x(Z)
        if self.residual_fn is not None:
            ev, R = self.residual_fn(X)
            self.last_R = np.asarray(R, dtype=float).reshape(n, -1)
        else:
            ev = self.problem.evaluate(X)
        self.nfev += n
        self.offer(X, ev)
        return ev.f, ev.g

    def point(self, z: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        """Raw ``(f, g)`` at ``z`` (cached)."""
        z = self.clip(np.asarray(z, dtype=float))
        key = z.tobytes()
        hit = self._values.get(key)
        if hit is None:
            f, g = self.evaluate(z[None, :])
            hit = (float(f[0]), g[0].copy())
            if len(self._values) > 8:
                self._values.clear()
            self._values[key] = hit
        return hit

    def derivatives(self, z: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Raw finite-difference gradient of f (d,) and Jacobian of g (m, d) in z."""
        z = self.clip(np.asarray(z, dtype=float))
        key = z.tobytes()
        if key == self._jac_key:
            return self._jac
        f0, g0 = self.point(z)
        d = z.shape[0]
        h = np.full(d, self.fd_step)
        up_ok = z + h <= self.zhi
        dn_ok = z - h >= self.zlo
        sign = np.where(up_ok | ~dn_ok, 1.0, -1.0)
        two = (up_ok & dn_ok) if self.central else np.zeros(d, dtype=bool)
        free = ~self.fixed
        rows = [z + np.diag(sign * h)]
        idx2 = np.flatnonzero(two & free)
        if idx2.size:
            rows.append(z - np.diag(h)[idx2])
        P = np.vstack(rows)
        # fixed variables have no derivative: do not spend evaluations on them
        use = np.r_[free, np.ones(idx2.size, dtype=bool)]
        fP = np.full(P.shape[0], np.nan)
        gP = np.full((P.shape[0], g0.shape[0]), np.nan)
        if use.any():
            fu, gu = self.evaluate(P[use])
            fP[use], gP[use] = fu, gu
        with np.errstate(invalid="ignore", over="ignore"):
            df = (fP[:d] - f0) / (sign * h)
            dg = (gP[:d] - g0[None, :]) / (sign * h)[:, None]
            if idx2.size:
                df[idx2] = (fP[:d][idx2] - fP[d:]) / (2 * h[idx2])
                dg[idx2] = (gP[:d][idx2] - gP[d:]) / (2 * h[idx2])[:, None]
        df = np.where(np.isfinite(df) & free, df, 0.0)
        dg = np.where(np.isfinite(dg) & free[:, None], dg, 0.0).T
        self._jac_key, self._jac = key, (df, dg)
        return df, dg

    def set_scales(self, z0: NDArray[np.float64], initial_step: float | None) -> None:
        """Objective and constraint scales from the start point (costs one gradient).

        The objective is divided by ``|∇_z f(z0)| / initial_step``, so that the
        solver's first (identity-Hessian) step has length ``initial_step`` in the
        unit box; ``None`` divides by ``|f(z0)|`` instead.  :attr:`fref` is the
        scaled size of ``|f(z0)|``, against which ``ftol`` is relative.
        """
        f0, g0 = self.point(z0)
        df, dg = self.derivatives(z0)
        fn = float(np.linalg.norm(df))
        f_ok = bool(np.isfinite(f0) and f0 != 0)
        if initial_step is not None and np.isfinite(fn) and fn > 0:
            self.fscale = fn / initial_step
        elif f_ok:
            self.fscale = abs(f0)
        else:
            self.fscale = fn if np.isfinite(fn) and fn > 0 else 1.0
        self.fref = abs(f0) / self.fscale if f_ok else 1.0 / self.fscale
        gn = np.linalg.norm(dg, axis=1)
        absg = np.abs(g0)
        fallback = np.where(np.isfinite(absg) & (absg > 0), absg, 1.0)
        self.gscale = np.where(np.isfinite(gn) & (gn > 0), gn, fallback)
        # "flat" constraints: a gradient at finite-difference noise level (e.g. an
        # identity such as a triangle's angle sum held within 1e-10) would only feed
        # noise to the local model; they stay in every comparison by the rule.
        noise = 100.0 * np.sqrt(z0.size) * np.finfo(float).eps / self.fd_step
        flat = np.isfinite(g0) & (gn <= noise * np.maximum(np.abs(g0), 1.0)) & (g0 <= 0)
        self.cols = np.flatnonzero(~flat)

    # ------------------------------------------------- scaled for scipy
    def fun(self, z: NDArray[np.float64]) -> float:
        f, _ = self.point(z)
        return f / self.fscale if np.isfinite(f) else _BIG_F

    def grad(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.derivatives(z)[0] / self.fscale

    def cons(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """``c(z) = −g/scale − margin`` (>= 0 satisfied); NaN g -> large violation."""
        _, g = self.point(z)
        c = -g[self.cols] / self.gscale[self.cols] - self.margin
        return np.where(np.isnan(c), -_BIG_G, np.clip(c, -_BIG_G, _BIG_G))

    def cons_jac(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return -self.derivatives(z)[1][self.cols] / self.gscale[self.cols, None]

    def restore(self, z: NDArray[np.float64], tries: int = 6) -> None:
        """Project a slightly infeasible ``z`` onto its near-active constraints.

        A minimum-norm Gauss-Newton step ``dz = −J⁺ (g_A/scale + δ)`` on the
        constraints with ``g/scale > −1e-8`` (variables at a bound held fixed),
        for ``δ = 1e-12, 1e-11, …`` until the projected point is feasible; each
        try costs one evaluation and every point is offered to the best-so-far.
        """
        z = self.clip(np.asarray(z, dtype=float))
        _, g = self.point(z)
        if not np.all(np.isfinite(g)) or np.all(g <= 0):
            return
        _, dg = self.derivatives(z)
        gs = g[self.cols] / self.gscale[self.cols]
        J = dg[self.cols] / self.gscale[self.cols, None]
        act = gs > -1e-8
        span = np.where(self.periodic, 1.0, self.zhi - self.zlo)
        with np.errstate(invalid="ignore"):
            inside = (z > self.zlo + 1e-12 * span) & (z < self.zhi - 1e-12 * span)
        movable = ~self.fixed & (self.periodic | inside)
        JA = J[act][:, movable]
        if JA.size == 0:
            return
        for k in range(tries):
            delta = 1e-12 * 10.0**k
            step, *_ = np.linalg.lstsq(JA, -(gs[act] + delta), rcond=None)
            zn = z.copy()
            zn[movable] += step
            _, gn = self.point(zn)
            if np.all(gn <= 0):
                return


def _least_squares(
    model: _Model,
    z0: NDArray[np.float64],
    residual_fn: Callable[[NDArray[np.float64]], tuple[Evaluation, NDArray]],
    maxiter: int,
    step: float,
) -> dict[str, Any]:
    """The least-squares stage (module docstring, "Least squares"), from ``z0``.

    Works on the non-fixed variables; residuals and violated constraints of a
    point and its ``d`` forward-difference neighbours come from one batched
    call.  A point whose residuals are not finite (a design that does not
    assemble) gets residuals of ``1e3`` times the start's norm, so that the
    trust region shrinks away from it.  The Jacobian is a forward difference of
    ``step`` in the unit box (sqrt(eps) by default, also when the SLSQP stage takes
    central differences: the central step eps^(1/3) in a forward difference is an
    O(step) error, which held a cusp's residual, whose Jacobian is singular at the
    zero, near 1e-17 after 400 iterations where sqrt(eps) reached 1e-30 in 184).
    Returns a JSON-able summary.
    """
    from scipy.optimize import least_squares
    from threadpoolctl import threadpool_limits

    free = np.flatnonzero(~model.fixed)
    base = model.clip(np.asarray(z0, dtype=float)).copy()
    cache: dict[bytes, NDArray[np.float64]] = {}
    nfev0 = model.nfev
    state: dict[str, Any] = {"big": None, "gs": None}

    def rows(U: NDArray[np.float64]) -> NDArray[np.float64]:
        Z = np.repeat(base[None, :], U.shape[0], axis=0)
        Z[:, free] = U
        model.residual_fn = residual_fn
        try:
            _, g = model.evaluate(Z)
            R = model.last_R
        finally:
            model.residual_fn = None
        if state["gs"] is None:
            gn = np.abs(g[0])
            state["gs"] = np.where(np.isfinite(gn) & (gn > 0), gn, 1.0)
            r0 = float(np.linalg.norm(R[0])) if np.all(np.isfinite(R[0])) else 1.0
            state["big"] = 1e3 * max(r0, 1e-300)
        with np.errstate(invalid="ignore"):
            pen = np.where(np.isnan(g), 1.0, np.maximum(g / state["gs"], 0.0))
        out = np.concatenate([R, state["big"] * pen], axis=1)
        bad = ~np.all(np.isfinite(out), axis=1)
        out[bad] = state["big"] / np.sqrt(out.shape[1])
        return out

    def fun(u: NDArray[np.float64]) -> NDArray[np.float64]:
        key = u.tobytes()
        hit = cache.get(key)
        if hit is None:
            hit = rows(u[None, :])[0]
            if len(cache) > 8:
                cache.clear()
            cache[key] = hit
        return hit

    def jac(u: NDArray[np.float64]) -> NDArray[np.float64]:
        r0 = fun(u)
        h = np.full(u.size, step)
        lo, hi = model.zlo[free], model.zhi[free]
        sign = np.where(u + h <= hi, 1.0, -1.0)
        sign = np.where((sign < 0) & (u - h < lo), 1.0, sign)
        U = u[None, :] + np.diag(sign * h)
        J = (rows(U) - r0[None, :]).T / (sign * h)[None, :]
        return np.where(np.isfinite(J), J, 0.0)

    u0 = base[free]
    lo, hi = model.zlo[free], model.zhi[free]
    info: dict[str, Any] = {"f_start": None, "f": None}
    try:
        info["f_start"] = float(np.sum(fun(u0) ** 2))
        with warnings.catch_warnings(), np.errstate(all="ignore"), \
                threadpool_limits(limits=1, user_api="blas"):
            warnings.simplefilter("ignore")
            res = least_squares(fun, np.clip(u0, lo, hi), jac=jac, bounds=(lo, hi),
                                method="dogbox", x_scale="jac", ftol=1e-15, xtol=1e-15,
                                gtol=1e-15, max_nfev=maxiter)
        fun(res.x)
        info.update(f=float(2.0 * res.cost), nit=int(res.nfev), message=str(res.message),
                    success=bool(res.success))
    except _Stop as stop:
        info.update(message=str(stop), success=False)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as err:  # breakdown
        info.update(message=f"least squares failed: {type(err).__name__}: {err}",
                    success=False)
    info["nfev"] = model.nfev - nfev0
    return info


def _solve(
    model: _Model,
    z0: NDArray[np.float64],
    method: str,
    ftol: float,
    maxiter: int,
    callback: Any,
) -> Any:
    """One :func:`scipy.optimize.minimize` run on the scaled model.

    BLAS is held to one thread for the run: SLSQP's small matrix products give
    different last bits with one and with several OpenBLAS threads, which would
    make a run depend on the machine's core count (the problems here have at
    most a few dozen variables, where one thread is also the fastest).
    """
    from threadpoolctl import threadpool_limits

    bounds = Bounds(model.zlo, model.zhi)
    with warnings.catch_warnings(), np.errstate(all="ignore"), \
            threadpool_limits(limits=1, user_api="blas"):
        warnings.simplefilter("ignore")
        if method == "SLSQP":
            cons: list[Any] = (
                [{"type": "ineq", "fun": model.cons, "jac": model.cons_jac}]
                if model.cols.size
                else []
            )
            return minimize(
                model.fun,
                z0,
                jac=model.grad,
                method="SLSQP",
                bounds=bounds,
                constraints=cons,
                options={"ftol": ftol * model.fref, "maxiter": maxiter},
                callback=callback,
            )
        cons = (
            [
                NonlinearConstraint(
                    lambda z: -model.cons(z), -np.inf, 0.0, jac=lambda z: -model.cons_jac(z)
                )
            ]
            if model.cols.size
            else []
        )
        return minimize(
            model.fun,
            z0,
            jac=model.grad,
            method="trust-constr",
            bounds=bounds,
            constraints=cons,
            options={"gtol": ftol * model.fref, "xtol": ftol, "maxiter": maxiter},
            callback=callback,
        )


def polish(
    problem: OptProblem,
    x0: ArrayLike,
    *,
    max_evaluations: int | None,
    method: Literal["SLSQP", "trust-constr"] = "SLSQP",
    rule: Rule | None = None,
    ftol: float = 1e-10,
    maxiter: int = 1000,
    fd_step: float | None = None,
    central: bool = False,
    margin: float = 0.0,
    restore: bool = True,
    initial_step: float | None = None,
    rounds: int = 3,
    patience: int | None = 50,
    max_time: float | None = None,
    start: Evaluation | None = None,
    periodic: ArrayLike | None = None,
    should_stop: Callable[[int], bool] | None = None,
    least_squares: bool | None = None,
) -> PolishResult:
    """Polish ``x0`` with a gradient-based local solver, never returning a worse point.

    Parameters
    ----------
    problem : OptProblem
        Bounds and a vectorised ``evaluate`` (``g <= 0`` feasible).
    x0 : array_like (d,)
        Start point (clipped to the bounds).
    max_evaluations : int or None
        Budget of individuals evaluated, finite-difference points included
        (``None``: unlimited, then ``maxiter`` or ``max_time`` bound the run).
        A forward-difference gradient costs ``d`` evaluations (``2d`` central).
    method : {"SLSQP", "trust-constr"}
        The :func:`scipy.optimize.minimize` method.
    rule : Rule, optional
        Comparison rule deciding which evaluated point is best; used as is (its
        current state, e.g. ε, applies).  Default: a fresh :class:`DebRule`
        normalised by the start point's violations.
    ftol : float
        Stopping tolerance relative to ``|f(x0)|`` (absolute if ``f(x0) = 0``):
        SLSQP's ``ftol``, trust-constr's ``gtol``/``xtol``.
    maxiter : int
        Iteration limit of the local solver.
    fd_step : float, optional
        Finite-difference step in the unit box (default ``sqrt(eps)`` forward,
        ``eps**(1/3)`` central; the least-squares stage's forward-difference
        Jacobian takes ``sqrt(eps)`` unless a step is given).
    central : bool
        Central differences (``2d`` points per gradient) instead of forward.
    margin : float
        Constraints are imposed as ``g/scale <= −margin`` (scaled units).
    initial_step : float or None
        If given, the length (in the unit box) of the solver's first step: the
        objective is scaled by ``|∇f(x0)| / initial_step``.  ``None`` (default)
        scales it by ``|f(x0)|``.
    rounds : int
        Local-solver runs: after a run that improved the best point, another
        starts from it (fresh quasi-Newton model), up to ``rounds`` runs.
    patience : int or None
        End a run after this many iterations without a strictly better point.
    restore : bool
        If the solver's final iterate is (slightly) infeasible, project it onto
        its near-active constraints (a few evaluations) so that the polished
        optimum is feasible to the last digits rather than replaced by the best
        feasible finite-difference point.
    max_time : float, optional
        Wall-clock limit in seconds.
    start : Evaluation, optional
        The one-row evaluation of ``x0`` if already known (saves one evaluation).
    periodic : array_like of bool (d,), optional
        Variables periodic with period ``upper − lower`` (e.g. angles in
        ``[0, 2π]``): the local solver moves them freely and every point is
        wrapped back into the box, so a bound of such a variable never stops
        the solver.  Default: the problem's optional ``periodic`` attribute
        (none when it has none).
    should_stop : callable, optional
        Called with the evaluations used so far before each evaluation; True
        ends the polish there (with the best point so far), e.g. when the user
        interrupts a run.
    least_squares : bool or None
        Run the least-squares stage first (module docstring, "Least
        squares").  ``None`` (default): when the problem offers
        ``evaluate_residuals``; True without it is an error.

    Returns
    -------
    PolishResult
        The best point seen; never worse or less feasible than ``x0`` under ``rule``.

    Raises
    ------
    ValueError
        On a bad method, budget, tolerance, or a start of the wrong shape.
    """
    if method not in POLISH_METHODS:
        raise ValueError(
            f"polish: method must be one of {', '.join(POLISH_METHODS)}, got {method!r}"
        )
    if max_evaluations is not None and (
        isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int | np.integer)
    ):
        raise ValueError(f"polish: max_evaluations must be an int or None, got {max_evaluations!r}")
    if max_evaluations is not None and max_evaluations < 0:
        raise ValueError(f"polish: max_evaluations must be >= 0, got {max_evaluations}")
    if not ftol > 0:
        raise ValueError(f"polish: ftol must be > 0, got {ftol}")
    if maxiter < 1:
        raise ValueError(f"polish: maxiter must be >= 1, got {maxiter}")
    if fd_step is not None and not 0 < fd_step < 0.5:
        raise ValueError(f"polish: fd_step must be in (0, 0.5), got {fd_step}")
    if initial_step is not None and not 0 < initial_step <= 10:
        raise ValueError(f"polish: initial_step must be in (0, 10] or None, got {initial_step}")
    if rounds < 1:
        raise ValueError(f"polish: rounds must be >= 1, got {rounds}")
    if patience is not None and patience < 1:
        raise ValueError(f"polish: patience must be >= 1 or None, got {patience}")
    if margin < 0:
        raise ValueError(f"polish: margin must be >= 0, got {margin}")
    lo = np.asarray(problem.lower, dtype=float)
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.shape != lo.shape:
        raise ValueError(f"polish: x0 has {x0.shape[0]} entries, the problem {lo.shape[0]}")
    if not np.all(np.isfinite(x0)):
        raise ValueError("polish: x0 must be finite")
    # the least-squares stage's Jacobian is a forward difference whatever ``central``
    # says (module docstring, "Least squares"): its step is sqrt(eps) unless given
    ls_step = float(np.sqrt(np.finfo(float).eps)) if fd_step is None else fd_step
    if fd_step is None:
        eps = np.finfo(float).eps
        fd_step = eps ** (1 / 3) if central else np.sqrt(eps)

    residual_fn = getattr(problem, "evaluate_residuals", None)
    residual_fn = residual_fn if callable(residual_fn) else None
    if least_squares is None:
        least_squares = residual_fn is not None
    elif least_squares and residual_fn is None:
        raise ValueError("polish: least_squares=True needs a problem with evaluate_residuals")
    own_rule = rule is None
    rule = DebRule() if rule is None else rule
    per = getattr(problem, "periodic", None) if periodic is None else periodic
    if per is not None:
        per = np.asarray(per)
        if per.dtype != bool or per.shape != lo.shape:
            raise ValueError(
                f"polish: periodic must be a boolean mask of shape {lo.shape}, "
                f"got {per.dtype} {per.shape}"
            )
    model = _Model(problem, rule, max_evaluations, max_time, fd_step, central, margin, per,
                   should_stop)
    z0 = model.to_z(x0)
    x0c = model.to_x(z0[None, :])[0]

    if start is not None and not np.array_equal(x0c, x0):
        start = None  # x0 was outside the bounds: its evaluation does not match x0c
    if start is None:
        if max_evaluations is not None and max_evaluations < 1:
            raise ValueError(
                "polish: max_evaluations must be >= 1 when no start evaluation is given"
            )
        ev0 = problem.evaluate(x0c[None, :])
        model.nfev += 1
    else:
        ev0 = start.take(np.array([0]))
    if own_rule:
        rule.update(ev0, 0.0)
    model.best_x, model.best_ev = x0c.copy(), ev0
    model._values[z0.tobytes()] = (float(ev0.f[0]), ev0.g[0].copy())

    nit = 0
    success = False
    message = "not started"
    last_gain = 0  # iteration count at the last improvement of the best

    def _count(*_: Any) -> bool:
        nonlocal nit, last_gain, seen
        nit += 1
        if model.n_improved != seen:
            seen, last_gain = model.n_improved, nit
        elif patience is not None and nit - last_gain >= patience:
            raise _Patience(f"no improvement in {patience} iterations")
        return False

    lsq_info: dict[str, Any] | None = None
    if least_squares and residual_fn is not None:
        # at most half the budget: where the residuals' zero is not near, SLSQP gets the rest
        cap = model.max_evaluations
        if cap is not None:
            model.max_evaluations = model.nfev + (cap - model.nfev) // 2
        try:
            lsq_info = _least_squares(model, z0, residual_fn, maxiter, ls_step)
        finally:
            model.max_evaluations = cap
    seen = model.n_improved
    for _round in range(rounds):
        round_start = model.n_improved
        seen, last_gain = model.n_improved, nit
        assert model.best_x is not None
        zs = model.to_z(model.best_x)
        try:
            model.set_scales(zs, initial_step)
            res = _solve(model, zs, method, ftol, maxiter, _count)
            success = bool(res.success)
            message = str(res.message)
            final = np.asarray(res.x, dtype=float)
            # the final iterate is normally cached already; make sure it was offered
            model.point(final)
            if restore:
                model.restore(final)
        except _Patience as stop:
            success, message = False, str(stop)
        except _Stop as stop:
            success, message = False, str(stop)
            break
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as err:  # breakdown
            success, message = False, f"local solver failed: {type(err).__name__}: {err}"
        if model.n_improved == round_start:
            break  # this round found nothing: another from the same point would not either

    assert model.best_x is not None and model.best_ev is not None
    improved = bool(
        rule.better(model.best_ev, ev0)[0] and not rule.better(ev0, model.best_ev)[0]
    )
    return PolishResult(
        x=model.best_x,
        evaluation=model.best_ev,
        x0=x0c,
        start_evaluation=ev0,
        nfev=model.nfev,
        nit=nit,
        improved=improved,
        success=success,
        message=message,
        method=method,
        least_squares=lsq_info,
    )
