"""Function generation: the angle of an output link follows a function of the crank angle.

Targets are input/output angle pairs ``(x_k, y_k)`` (radians), or a function
``y = f(x)`` sampled at precision points over a range (Chebyshev spacing by
default, :func:`chebyshev_points`).  The crank turns from a free start ``θ_s``
by the prescribed increments, ``θ_k = θ_s + (x_k − x_1)``; the output link's
angle (the direction of its first two joints) must equal ``ψ_0 + y_k`` with a
free reference ``psi0``.  Everything else — the linkage's variables and
defects — is :mod:`~mechsynth.problems.task`'s.  Function generation is free of
scale, so the bounds scale with a unit square (lengths in [0.02, 4]) unless
the user's bounds say otherwise.

Objective
---------
``J = Σ_k wrap(ψ(θ_k) − ψ_0 − y_k)²`` (rad²).  The structural error is reported
at the precision points and over the whole range (``range_samples`` inputs):
against the given ``function`` if one was given, else against the targets
joined piecewise linearly.

:func:`freudenstein_fourbar` solves Freudenstein's equation exactly through
three precision points (a check of the problem and a starting design);
:func:`fit_freudenstein` fits it to all the points with the angle references
of the crank and the rocker unknown (exact on targets from a four-bar), and
the problem's starting designs come from both.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics.linkage import RRR, Ground, GroundPolar, Linkage, LinkageError, Rigid
from .motion import wrap
from .report import DesignReport, PointPair, constraint_rows
from .task import (
    DEFAULT_TRANSMISSION,
    LinkageTask,
    TaskContext,
    frame_normalisation,
    resolve_linkage,
)

__all__ = [
    "FunctionProblem",
    "chebyshev_points",
    "fit_freudenstein",
    "freudenstein_fourbar",
    "mapped_function",
    "parse_function",
    "scale_free_normalisation",
]

#: the functions and constants an expression ``y = f(x)`` may use.
_FUNCS: dict[str, Callable[..., Any]] = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log,
    "log10": np.log10, "sqrt": np.sqrt, "abs": np.abs, "arcsin": np.arcsin,
    "arccos": np.arccos, "arctan": np.arctan, "sinh": np.sinh, "cosh": np.cosh,
    "tanh": np.tanh,
}
_CONSTS = {"pi": math.pi, "e": math.e}
_OPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide,
        ast.Pow: np.power}


def parse_function(text: str) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """A function of ``x`` from an expression such as ``"log10(x)"`` or ``"x**2 + 1"``.

    The expression is parsed, never executed: only numbers, ``x``, ``pi``, ``e``,
    ``+ - * / **`` and the functions of :data:`_FUNCS` are accepted.

    Raises
    ------
    ValueError
        Naming what is not allowed.
    """
    if not isinstance(text, str) or not text.strip() or len(text) > 2000:
        raise ValueError("function: an expression in x of at most 2000 characters, "
                         f"got {text!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as e:
        raise ValueError(f"function {text!r}: cannot read it ({e.msg})") from None
    allowed = ", ".join(sorted(_FUNCS))

    def check(node: ast.AST) -> None:
        if isinstance(node, ast.Expression):
            check(node.body)
        elif isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            check(node.left)
            check(node.right)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd | ast.USub):
            check(node.operand)
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and \
                node.func.id in _FUNCS and len(node.args) == 1 and not node.keywords:
            check(node.args[0])
        elif isinstance(node, ast.Name) and (node.id == "x" or node.id in _CONSTS):
            pass
        elif isinstance(node, ast.Constant) and isinstance(node.value, int | float) and \
                not isinstance(node.value, bool):
            pass
        else:
            raise ValueError(f"function {text!r}: {ast.dump(node)[:40]}… is not allowed; "
                             f"allowed: numbers, x, pi, e, + - * / ** and {allowed}")

    check(tree)

    def ev(node: ast.AST, x: NDArray[np.float64]) -> Any:
        if isinstance(node, ast.Expression):
            return ev(node.body, x)
        if isinstance(node, ast.BinOp):
            return _OPS[type(node.op)](ev(node.left, x), ev(node.right, x))
        if isinstance(node, ast.UnaryOp):
            v = ev(node.operand, x)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.Call):
            return _FUNCS[node.func.id](ev(node.args[0], x))  # type: ignore[attr-defined]
        if isinstance(node, ast.Name):
            return x if node.id == "x" else _CONSTS[node.id]
        return float(node.value)  # type: ignore[attr-defined]

    def f(x: NDArray[np.float64]) -> NDArray[np.float64]:
        with np.errstate(all="ignore"):
            return np.broadcast_to(np.asarray(ev(tree, np.asarray(x, dtype=float)),
                                              dtype=float), np.shape(x)).copy()

    return f


def mapped_function(text: str, x_range: tuple[float, float], input_range: tuple[float, float],
                    output_range: tuple[float, float], n: int = 5,
                    spacing: str = "chebyshev") -> tuple[NDArray[np.float64], str]:
    """Precision points and the input-angle expression of ``y = f(x)`` mapped onto angles.

    ``x`` in ``x_range`` maps linearly onto the crank's ``input_range`` and
    ``f(x)`` from ``f(x_lo)`` to ``f(x_hi)`` onto the output link's
    ``output_range`` (radians): the classic function generator (Freudenstein &
    Sandor; Norton, Design of Machinery, ch. 5).

    Returns
    -------
    targets : ndarray (n, 2)
        (input, output) angles of the precision points, ``spacing``
        ``"chebyshev"`` (:func:`chebyshev_points`) or ``"even"``.
    expression : str
        The output angle as an expression of the input angle ``x`` (radians),
        for the structural error over the range.
    """
    f = parse_function(text)
    (x0, x1), (ta, tb), (pa, pb) = x_range, input_range, output_range
    if not (math.isfinite(x0) and math.isfinite(x1) and x0 != x1 and ta != tb and pa != pb):
        raise ValueError("function: the x range, input range and output range need two "
                         "different finite ends each")
    f0, f1 = (float(v) for v in f(np.array([x0, x1])))
    if not (math.isfinite(f0) and math.isfinite(f1)) or f0 == f1:
        raise ValueError(f"function {text!r}: f(x) must be finite and differ at the ends of "
                         f"the x range, got f({x0:g}) = {f0:g}, f({x1:g}) = {f1:g}")
    if spacing not in ("chebyshev", "even"):
        raise ValueError(f"function: spacing must be 'chebyshev' or 'even', got {spacing!r}")
    if isinstance(n, bool) or not isinstance(n, int) or not 3 <= n <= 50:
        raise ValueError(f"function: points must be an integer in [3, 50], got {n!r}")
    xs = chebyshev_points(x0, x1, n) if spacing == "chebyshev" else np.linspace(x0, x1, n)
    sx = (x1 - x0) / (tb - ta)
    k = (pb - pa) / (f1 - f0)
    th = ta + (xs - x0) / sx
    psi = pa + (f(xs) - f0) * k

    class _Sub(ast.NodeTransformer):
        def visit_Name(self, node: ast.Name) -> ast.AST:
            if node.id == "x":
                return ast.parse(f"({x0!r} + (x - {ta!r}) * {sx!r})", mode="eval").body
            return node

    inner = ast.unparse(_Sub().visit(ast.parse(text.strip(), mode="eval")))
    expr = f"{pa!r} + (({inner}) - {f0!r}) * {k!r}"
    return np.c_[th, psi], expr


def chebyshev_points(lo: float, hi: float, n: int) -> NDArray[np.float64]:
    """Chebyshev spacing of ``n`` precision points in ``[lo, hi]``.

    ``x_k = (lo + hi)/2 − (hi − lo)/2 · cos((2k − 1)π/(2n))``, k = 1 … n: the
    spacing that minimises the largest structural error of an interpolating
    generator (Freudenstein & Sandor; Norton, Design of Machinery, §5.x).
    """
    k = np.arange(1, n + 1)
    return 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos((2 * k - 1) * math.pi / (2 * n))


def freudenstein_fourbar(theta: ArrayLike, psi: ArrayLike, ground: float = 1.0
                         ) -> dict[str, float]:
    """The four-bar through three input/output pairs, by Freudenstein's equation.

    With ground ``d``, crank ``a``, coupler ``b``, rocker ``c`` and both angles
    measured from the ground line (``θ`` the crank's, ``ψ`` the rocker's):
    ``K1·cos ψ − K2·cos θ + K3 = cos(θ − ψ)``, ``K1 = d/a``, ``K2 = d/c``,
    ``K3 = (a² − b² + c² + d²)/(2ac)``: three linear equations in K1, K2, K3.

    Returns
    -------
    dict
        ``r1`` (ground), ``r2`` (crank), ``r3`` (coupler), ``r4`` (rocker), in the
        library four-bar's names; NaN where the pairs admit no real four-bar.
    """
    th = np.asarray(theta, dtype=float).reshape(-1)
    ps = np.asarray(psi, dtype=float).reshape(-1)
    if th.size != 3 or ps.size != 3:
        raise ValueError("freudenstein_fourbar: exactly three (theta, psi) pairs")
    A = np.c_[np.cos(ps), -np.cos(th), np.ones(3)]
    K1, K2, K3 = np.linalg.solve(A, np.cos(th - ps))
    d = float(ground)
    a, c = d / K1, d / K2
    b2 = a * a + c * c + d * d - 2.0 * a * c * K3
    b = math.sqrt(b2) if b2 > 0 else math.nan
    return {"r1": d, "r2": float(a), "r3": b, "r4": float(c)}


def _freudenstein_k(theta: NDArray[np.float64], psi: NDArray[np.float64]
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """K1, K2, K3 of Freudenstein's equation through ``(M, N)`` pairs, least squares.

    Returns ``K`` (M, 3) and the residual ``K1·cos ψ − K2·cos θ + K3 − cos(θ − ψ)``
    (M, N); with three pairs the solve is exact (residual zero).
    """
    A = np.stack([np.cos(psi), -np.cos(theta), np.ones_like(theta)], axis=-1)
    rhs = np.cos(theta - psi)
    with np.errstate(all="ignore"):
        K = np.einsum("mij,mj->mi", np.linalg.pinv(A), rhs)
    return K, np.einsum("mni,mi->mn", A, K) - rhs


def fit_freudenstein(inputs: ArrayLike, outputs: ArrayLike, alpha: ArrayLike,
                     beta: ArrayLike, iterations: int = 40
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                NDArray[np.float64], NDArray[np.float64]]:
    """Angle references and Freudenstein's K1, K2, K3 fitted to all the pairs.

    The crank at ``θ_k = x_k + α`` and the rocker at ``ψ_k = y_k + β`` with the
    references α and β unknown: over all N pairs,
    ``min Σ_k (K1·cos ψ_k − K2·cos θ_k + K3 − cos(θ_k − ψ_k))²``.  K1, K2, K3
    enter linearly and are solved by least squares for given (α, β) (variable
    projection); (α, β) by a damped Gauss–Newton search (Levenberg–Marquardt,
    Kaufman's Jacobian) from each start, all starts at once.  With five pairs
    the exact four-bars are isolated roots (residual at rounding level at
    convergence); with four, a curve of them; with more, the least-squares fit.

    Parameters
    ----------
    inputs, outputs : array_like (N,)
        The pairs (radians), N >= 3.
    alpha, beta : array_like (M,)
        Starting references (radians).
    iterations : int
        Gauss–Newton steps.

    Returns
    -------
    alpha, beta : ndarray (M,)
        The references reached.
    K : ndarray (M, 3)
        K1, K2, K3 there; the four-bar (ground ``d``) is ``a = d/K1``,
        ``c = d/K2``, ``b² = a² + c² + d² − 2ac·K3``, a negative ``a`` or ``c``
        the link turned by π.
    cost : ndarray (M,)
        The sum of squared residuals.
    """
    x = np.asarray(inputs, dtype=float).reshape(1, -1)
    y = np.asarray(outputs, dtype=float).reshape(1, -1)
    al = np.array(alpha, dtype=float).reshape(-1)
    be = np.array(beta, dtype=float).reshape(-1)
    if al.shape != be.shape or x.shape != y.shape or x.size < 3:
        raise ValueError("fit_freudenstein: N >= 3 pairs and as many alphas as betas")

    def parts(al: NDArray[np.float64], be: NDArray[np.float64]) -> tuple[Any, ...]:
        th, ps = x + al[:, None], y + be[:, None]
        A = np.stack([np.cos(ps), -np.cos(th), np.ones_like(th)], axis=-1)
        rhs = np.cos(th - ps)
        P = np.linalg.pinv(A)
        K = np.einsum("mij,mj->mi", P, rhs)
        r = np.einsum("mni,mi->mn", A, K) - rhs

        def perp(v: NDArray[np.float64]) -> NDArray[np.float64]:
            return v - np.einsum("mni,mi->mn", A, np.einsum("mij,mj->mi", P, v))

        s = np.sin(th - ps)
        ja = perp(K[:, 1:2] * np.sin(th) + s)
        jb = perp(-K[:, 0:1] * np.sin(ps) - s)
        return r, ja, jb, K

    with np.errstate(all="ignore"):
        r, ja, jb, K = parts(al, be)
        cost = np.sum(r * r, axis=1)
        lam = np.full(al.size, 1e-3)
        floor = 1e-26 * x.size  # rounding level: converged
        for _ in range(iterations):
            live = np.isfinite(cost) & (cost > floor) & (lam < 1e12)
            if not np.any(live):
                break
            h11, h12, h22 = (np.sum(u * v, axis=1) for u, v in ((ja, ja), (ja, jb), (jb, jb)))
            g1, g2 = np.sum(ja * r, axis=1), np.sum(jb * r, axis=1)
            a11, a22 = h11 * (1 + lam) + 1e-300, h22 * (1 + lam) + 1e-300
            det = a11 * a22 - h12 * h12
            an = al - (a22 * g1 - h12 * g2) / det
            bn = be - (a11 * g2 - h12 * g1) / det
            an, bn = np.where(live, an, al), np.where(live, bn, be)
            rn, jan, jbn, Kn = parts(np.nan_to_num(an), np.nan_to_num(bn))
            cn = np.sum(rn * rn, axis=1)
            ok = live & np.isfinite(cn) & (cn < cost)
            al, be, cost = np.where(ok, an, al), np.where(ok, bn, be), np.where(ok, cn, cost)
            r, ja, jb = (np.where(ok[:, None], u, v) for u, v in ((rn, r), (jan, ja), (jbn, jb)))
            K = np.where(ok[:, None], Kn, K)
            lam = np.where(ok, lam * 0.2, np.where(live, lam * 10.0, lam))
    return al, be, K, cost


def scale_free_normalisation(linkage: Linkage) -> dict[str, float]:
    """The variables a task on angles alone fixes: position, orientation, scale, and points.

    Angles do not change when the whole linkage moves, turns or scales, nor
    with a rigid point that no dyad is placed from.  Fixed: the frame of
    :func:`~mechsynth.problems.task.frame_normalisation` (the crank pivot at 0,
    the input four-bar's ground link along x with length 1), and the
    coordinates of rigid points on which nothing depends.
    """
    out = frame_normalisation(linkage, 1.0)
    used = {d for j in linkage.joints for d in j.depends_on}
    for j in linkage.joints:
        p = j.placement
        if isinstance(p, Rigid) and p.form in ("coords", "polar") and j.name not in used:
            for ref in (p.a, p.b):
                if isinstance(ref, str) and not linkage.variable(ref).fixed:
                    out.setdefault(ref, 0.0 if p.form == "coords" else 1.0)
    return out


class FunctionProblem(LinkageTask):
    """Function generation with a one-input linkage (module docstring).

    Parameters
    ----------
    targets : array_like
        ``(N, 2)`` rows of ``[x, y]``: input and output angles (radians), N >= 3,
        the inputs strictly increasing or decreasing within one turn.
    linkage : str, path, mapping or Linkage
        As for the path problem (default the four-bar).
    output : str, optional
        The output link (default: the link other than the ground at the input
        four-bar's ground pivot, the four-bar's rocker).
    function : str, optional
        The expression ``y = f(x)`` the targets were taken from (see
        :func:`parse_function`); the structural error over the range is then
        measured against it.
    range_samples : int
        Inputs over the range for the structural error.
    circuit, constraints, transmission, bounds, curve_samples, motion_samples
        As for the path problem (timing is given by the inputs).  The crank turns
        only over the input range, so Grashof's and the crank-rocker conditions
        are off by default; the input four-bar stays assembled and its
        transmission angle within range along the range (exactly).
    """

    name: ClassVar[str] = "function"
    min_targets: ClassVar[int] = 3

    def __init__(
        self,
        targets: ArrayLike,
        *,
        linkage: str | Path | Mapping[str, Any] | Linkage = "fourbar",
        output: str | None = None,
        function: str | None = None,
        range_samples: int = 181,
        circuit: int | str = "free",
        constraints: Mapping[str, bool] | None = None,
        transmission: tuple[float, float] | list[float] = DEFAULT_TRANSMISSION,
        bounds: Mapping[str, Any] | None = None,
        curve_samples: int = 360,
        motion_samples: int = 48,
    ) -> None:
        t = np.asarray(targets, dtype=float)
        if t.ndim != 2 or t.shape[1] != 2 or t.shape[0] < self.min_targets:
            raise ValueError(f"function: targets must be at least {self.min_targets} rows of "
                             f"[input, output] angles, got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            raise ValueError("function: targets must be finite numbers")
        dx = np.diff(t[:, 0])
        if not (np.all(dx > 0) or np.all(dx < 0)):
            raise ValueError("function: the input angles must strictly increase or decrease")
        if abs(t[-1, 0] - t[0, 0]) >= 2 * math.pi:
            raise ValueError("function: the input angles span a full turn or more")
        if isinstance(range_samples, bool) or not isinstance(range_samples, int) or \
                not 8 <= range_samples <= 100_000:
            raise ValueError(f"function: range_samples must be an integer in [8, 100000], "
                             f"got {range_samples!r}")
        self.function = function
        self._f = parse_function(function) if function is not None else None
        self.range_samples = range_samples
        self.length_unit = "m"
        self._rows = t
        self.inputs, self.outputs = t[:, 0].copy(), t[:, 1].copy()
        self.closed, self.dropped_last, self.n_points = False, False, int(t.shape[0])
        base = resolve_linkage(linkage)
        self._base_linkage = base  # its default design, unscaled: for the seeds
        self._setup_task(
            fixed=scale_free_normalisation(base),
            n_rows=t.shape[0], scale_points=[[0.0, 0.0], [1.0 / math.sqrt(2)] * 2],
            linkage=linkage, tracked=None, timing={"start": None, "increments": list(dx)},
            circuit=circuit, direction="either", crank_variables="increments",
            constraints={"grashof": False, "crank_shortest": False, **(constraints or {})},
            transmission=transmission, bounds=bounds,
            curve_samples=curve_samples, motion_samples=motion_samples,
            extra_variables=(("psi0", -2 * math.pi, 2 * math.pi),))
        if output is None:
            if not self._loops:
                raise ValueError("function: name the output link (output = ...): the linkage "
                                 "has no input four-bar whose rocker would be the default")
            lp = self._loops[0]
            output = next((n for n, m in self.program.links.items()
                           if n != "ground" and lp.ground in m and lp.joint in m), None)
        if output not in self.program.links or output == "ground":
            raise ValueError(f"function: output link {output!r} is not a moving link "
                             f"(links: {', '.join(self.program.links)})")
        self.output = output
        self._psi = self.variables.index("psi0")

    def initial_designs(self, keep: int = 40) -> NDArray[np.float64] | None:
        """Four-bars from Freudenstein's equation through the precision points, as starts.

        For an output that is the rocker of the input four-bar loop (the four-bar,
        and the default output of the Watt II and Stephenson III six-bars: the
        rest of the linkage hangs on that loop and moves nothing of it).  The
        angle references α (the crank's angle from the ground line when x is
        zero) and β (the rocker's when y is zero) are unknowns, as the problem's
        ``theta2_start`` and ``psi0`` are.  Two kinds of start:

        * all the points, references solved (four points or more): from a grid
          of (α, β) every 15° over [0, π)² (the equation is π-periodic in each
          once the signs of K1, K2, K3 are free), a damped Gauss–Newton search
          on (α, β) with K1, K2, K3 solved by least squares over all pairs
          inside (:func:`fit_freudenstein`).  On targets from a four-bar it ends
          on the exact four-bars (the equation's residual at rounding level);
          on others, at the best four-bars of the equation;
        * triples of the points (first–middle–last first), exact through three
          of them for a grid of α and β every 30°.

        The ground link is the problem's (length 1 where the scale is
        normalised; a ground pivot given by free coordinates is put at length 1
        in the library design's direction).  The other variables — the rest of
        a six-bar — take the library design's defaults scaled and turned into
        that frame (:meth:`_scaled_defaults`), and, as a second copy of each
        start, every further dyad from a moving joint to a ground pivot is
        placed anew (:meth:`_place_dyads`): assembled, its transmission angle
        in range along the arc.  A negative length means the link points the
        other way (its angle + π); both circuits are tried.  The ``keep`` best
        by the objective (one vectorised evaluation, feasible first, duplicates
        dropped) are returned; None otherwise.
        """
        if not self._loops:
            return None
        lp = self._loops[0]
        if lp.ground not in self.program.links[self.output] or \
                lp.joint not in self.program.links[self.output]:
            return None
        names = {"r2": lp.r2, "r3": lp.l_bc, "r4": lp.l_dc}
        if not all(isinstance(v, str) and v in self.variables for v in names.values()):
            return None
        frame = self._ground_frame(lp)
        if frame is None:
            return None
        d, phi, ground_cols = frame
        import itertools

        n = self.n_points
        xs, ys = self.inputs, self.outputs
        triples = list(itertools.combinations(range(n), 3))
        triples.sort(key=lambda t: -(t[2] - t[0]) - 0.01 * min(t[1] - t[0], t[2] - t[1]))
        alphas, betas, ks = [], [], []
        # triples of the points, exact through three, on a 30° grid of references
        g = np.radians(np.arange(0, 360, 30))
        a0, b0 = (v.ravel() for v in np.meshgrid(g, g))
        for t in triples[:4]:
            ti = list(t)
            k, _ = _freudenstein_k(xs[ti][None, :] + a0[:, None], ys[ti][None, :] + b0[:, None])
            alphas.append(a0)
            betas.append(b0)
            ks.append(k)
        # all the points, the references solved
        if n >= 4:
            g = np.radians(np.arange(0, 180, 15))
            a1, b1 = (v.ravel() for v in np.meshgrid(g, g))
            a1, b1, k, _ = fit_freudenstein(xs, ys, a1, b1)
            alphas.append(a1)
            betas.append(b1)
            ks.append(k)
        alpha, beta, K = np.concatenate(alphas), np.concatenate(betas), np.concatenate(ks)
        with np.errstate(all="ignore"):
            a, c = d / K[:, 0], d / K[:, 1]
            b2 = a * a + c * c + d * d - 2.0 * a * c * K[:, 2]
            ok = np.isfinite(a) & np.isfinite(c) & (a != 0) & (c != 0) & (b2 > 0)
        a, c, b2, alpha, beta = a[ok], c[ok], b2[ok], alpha[ok], beta[ok]
        if a.size == 0:
            return None
        base = np.clip(self._scaled_defaults(d, phi), self.lower, self.upper)
        col = {v: i for i, v in enumerate(self.variables)}
        signs = [col[v.name] for v in self.program.variables
                 if v.kind == "sign" and v.name in col]
        X = np.repeat(base[None, :], a.size, axis=0)
        for j, v in ground_cols.items():
            X[:, j] = v
        X[:, col[names["r2"]]] = np.abs(a)
        X[:, col[names["r3"]]] = np.sqrt(b2)
        X[:, col[names["r4"]]] = np.abs(c)
        # the crank's angle from the ground line, and the rocker's (D -> C)
        th0 = xs[0] + alpha + np.where(a < 0, math.pi, 0.0)
        ps0 = beta + np.where(c < 0, math.pi, 0.0)
        phase = self._ref(base[None, self._prog_idx], lp.phase)
        turn = phi - float(np.asarray(phase).reshape(-1)[0])
        if turn != 0.0:
            th0 = th0 + turn
        if phi != 0.0:
            ps0 = ps0 + phi
        frame_out = self.program._link_frame(self.output)
        if frame_out == (lp.joint, lp.ground):
            ps0 = ps0 + math.pi
        # the crank's start in [0, 2π), the output's reference in (−π, π], by turns
        # into the bounds if they exclude that
        tau = 2 * math.pi
        for j, v in ((col["theta2_start"], np.mod(th0, tau)), (self._psi, wrap(ps0))):
            lo, hi = self.lower[j], self.upper[j]
            v = np.where(v < lo, v + tau * np.ceil((lo - v) / tau), v)
            X[:, j] = np.where(v > hi, v - tau * np.ceil((v - hi) / tau), v)
        Xs = []
        for sign in (1.0, -1.0):
            Y = X.copy()
            Y[:, signs] = sign
            Xs.append(Y)
        X = np.concatenate(Xs)
        if frame_out not in ((lp.ground, lp.joint), (lp.joint, lp.ground)):
            X = self._fit_psi0(X)  # another frame on the output link: the offset measured
        X = X[np.all((X >= self.lower) & (X <= self.upper), axis=1)]
        if X.shape[0] == 0:
            return None
        placed = self._place_dyads(X, d)
        if placed is not None:
            X = np.concatenate([X, placed])
        ev = self.evaluate(X)
        order = np.lexsort((ev.f, ~ev.feasible))
        X = X[order]
        _, first = np.unique(np.round(X, 6), axis=0, return_index=True)
        return X[np.sort(first)[:keep]]

    def _ground_frame(self, lp: Any) -> tuple[float, float, dict[int, float]] | None:
        """The input four-bar's ground link for the seeds: ``(length, angle, columns)``.

        The length and direction of A -> D, and the design columns (index ->
        value) that put D there.  D in polar form from A: its length and angle
        as fixed (the scale-free normalisation fixes them at 1 and 0), or 1
        and 0 where they are free.  D at coordinates: as fixed, or, where they
        are free, at length 1 from A in the library design's direction (clipped
        into the bounds).  None where the ground link cannot be read.
        """
        col = {v: i for i, v in enumerate(self.variables)}
        gp = self.linkage.joint(lp.ground).placement
        cols: dict[int, float] = {}

        def value(ref: Any, free: float) -> float | None:
            if not isinstance(ref, str):
                return float(ref)
            v = self.program.variable(ref)
            if v.column is None:
                return None if v.value is None else float(v.value)
            if ref not in col:
                return None
            j = col[ref]
            cols[j] = float(np.clip(free, self.lower[j], self.upper[j]))
            return cols[j]

        if isinstance(gp, GroundPolar):
            if lp.r1 is None:
                return None
            d, phi = value(lp.r1, 1.0), value(lp.phi, 0.0)
        elif isinstance(gp, Ground):
            pa = self._crank_pivot()
            u = self._base_direction()
            x, y = value(gp.x, pa.real + math.cos(u)), value(gp.y, pa.imag + math.sin(u))
            if x is None or y is None:
                return None
            w = complex(x, y) - pa
            d, phi = abs(w), math.atan2(w.imag, w.real)
        else:
            return None
        if d is None or phi is None or not (math.isfinite(d) and d > 0.0 and
                                            math.isfinite(phi)):
            return None
        return d, phi, cols

    def _base_ground(self) -> tuple[complex, complex] | None:
        """Crank pivot A and ground pivot D of the library design (as given, unscaled)."""
        lp = self._loops[0]
        try:
            prog = self._base_linkage.compile()
            m = prog(prog.default_design()[None, :], np.zeros((1, 1)))
            pa, pd = complex(m.point(lp.pivot)[0, 0]), complex(m.point(lp.ground)[0, 0])
        except LinkageError:  # no defaults to read a frame from
            return None
        if not (np.isfinite(pa) and np.isfinite(pd)) or pa == pd:
            return None
        return pa, pd

    def _crank_pivot(self) -> complex:
        """The crank pivot A in the problem (the frame normalisation fixes it)."""
        x = np.array([v.default or 0.0 for v in (self.program.variable(c)
                                                 for c in self.program.columns)])
        x = np.clip(x, self.program.lower, self.program.upper)
        m = self.program(x[None, :], np.zeros((1, 1)))
        return complex(m.point(self._loops[0].pivot)[0, 0])

    def _base_direction(self) -> float:
        """The direction of the library design's ground link A -> D (0 if none)."""
        g = self._base_ground()
        if g is None:
            return 0.0
        w = g[1] - g[0]
        return math.atan2(w.imag, w.real)

    def _scaled_defaults(self, d: float, phi: float) -> NDArray[np.float64]:
        """The library design's values of the variables, moved into the seeds' frame.

        The similarity that takes the library design's ground link A -> D onto
        the seeds' (length ``d``, angle ``phi``, A where the problem fixes it):
        lengths and coordinates in a link's frame scale by ``d / |AD|``, ground
        pivots map through it, angles stay.  Where the library design gives no
        frame (or it is the seeds' already) the defaults as they are.
        """
        x = np.array([self.program.variable(v).default or 0.0
                      if v in self.program.columns else 0.0 for v in self.variables])
        g = self._base_ground()
        if g is None:
            return x
        pa0, pd0 = g
        pa = self._crank_pivot()
        w = pd0 - pa0
        rot = d / abs(w) * complex(math.cos(phi), math.sin(phi)) / (w / abs(w))
        if rot == 1.0 and pa == pa0:
            return x
        col = {v: i for i, v in enumerate(self.variables)}
        raw = {v.name: (v.value if v.fixed else v.default)
               for v in self._base_linkage.variables}
        pivots: dict[str, tuple[str, int]] = {}
        for j in self._base_linkage.joints:
            p = j.placement
            if isinstance(p, Ground) and isinstance(p.x, str) and isinstance(p.y, str):
                pivots[p.x], pivots[p.y] = (p.y, 0), (p.x, 1)
        for v in self._base_linkage.variables:
            if v.name not in col or raw.get(v.name) is None:
                continue
            r = float(raw[v.name])  # type: ignore[arg-type]
            if v.name in pivots:
                other, axis = pivots[v.name]
                q = raw.get(other)
                if q is None:
                    continue
                z = complex(r, float(q)) if axis == 0 else complex(float(q), r)
                z = pa + rot * (z - pa0)
                x[col[v.name]] = z.real if axis == 0 else z.imag
            elif v.kind in ("length", "coordinate"):
                x[col[v.name]] = r * abs(rot)
        return x

    def _fit_psi0(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """``psi0`` set to the mean offset of the output's angles from the targets."""
        X = X.copy()
        X[:, self._psi] = 0.0
        e = self._errors(X, TaskContext(self, X).motion, self.outputs)
        z = np.where(np.isfinite(e), np.exp(1j * np.nan_to_num(e)), 0.0).sum(axis=1)
        X[:, self._psi] = np.clip(np.angle(z), self.lower[self._psi], self.upper[self._psi])
        return X

    def _place_dyads(self, X: NDArray[np.float64], ground: float
                     ) -> NDArray[np.float64] | None:
        """Copies of the starts with each further dyad to a ground pivot placed anew.

        The seeds' four-bar moves the rest of a six-bar otherwise than the
        library design does, so that dyad (E-G-F: E on the moving side, F a
        ground pivot at free coordinates, both lengths free) may not assemble
        or transmit along the arc.  For the arc of E (the ``motion_samples``
        inputs of the transmission constraints and the precision points), F
        is put at a few distances (2, 3, 5 times the arc's radius, the radius
        taken at least 1/20 of the ground link ``ground``) in 8 directions from
        the arc's centre, and both lengths at ``L = sqrt(m² + M²)/2`` (``m``,
        ``M`` the least and greatest ``|EF|``: the transmission angle then runs
        symmetrically about 90°), times 0.85, 1 or 1.2; the F and L whose
        transmission angles stay farthest inside the range (within the bounds)
        are kept, where any is.  Dyads in joint order, each after the ones it
        hangs on.  Vectorised over the starts.  None where the linkage has no
        such dyad.
        """
        col = {v: i for i, v in enumerate(self.variables)}
        gjoints = set(self.linkage.ground_joints)
        todo: list[tuple[str, int, int, int, int]] = []
        for name in self._others:
            p = self.linkage.joint(name).placement
            if not isinstance(p, RRR):
                continue
            ends = [(p.p1, p.p2), (p.p2, p.p1)]
            for moving, fixed in ends:
                gp = self.linkage.joint(fixed).placement
                if moving in gjoints or fixed not in gjoints or not isinstance(gp, Ground):
                    continue
                refs = [r for r in (gp.x, gp.y, p.l1, p.l2) if isinstance(r, str) and r in col]
                if len(refs) == 4:
                    todo.append((moving, col[refs[0]], col[refs[1]], col[refs[2]],
                                 col[refs[3]]))
                break
        if not todo:
            return None
        X = X.copy()
        lo_mu, hi_mu = self.mu_range
        gam = np.exp(1j * np.radians(np.arange(0, 360, 45)))
        rho = np.array([2.0, 3.0, 5.0])
        fac = np.array([0.85, 1.0, 1.2])
        for moving, jx, jy, j1, j2 in todo:
            ctx = TaskContext(self, X)
            E = np.concatenate([ctx.arc.point(moving), ctx.motion.point(moving)], axis=1)
            fin = np.isfinite(E)
            with np.errstate(all="ignore"):
                cen = np.where(fin, E, 0.0).sum(axis=1) / fin.sum(axis=1)  # NaN: none
                R = np.max(np.where(fin, np.abs(E - cen[:, None]), 0.0), axis=1)
                R = np.maximum(R, 0.05 * ground)
                F = (cen[:, None, None] + (R[:, None, None] * rho[None, :, None])
                     * gam[None, None, :]).reshape(X.shape[0], -1)  # (n, f)
                dist = np.abs(E[:, None, :] - F[:, :, None])  # (n, f, k)
                m, M = np.min(dist, axis=2), np.max(dist, axis=2)  # NaN where E fails
                L = (np.sqrt(m * m + M * M) / 2.0)[:, :, None] * fac[None, None, :]
                mu_lo = 2.0 * np.arcsin(np.minimum(m[:, :, None] / (2.0 * L), 1.0))
                mu_hi = 2.0 * np.arcsin(np.minimum(M[:, :, None] / (2.0 * L), 1.0))
                score = np.minimum(mu_lo - lo_mu, hi_mu - mu_hi)
                Fx = np.broadcast_to(F.real[:, :, None], L.shape)
                Fy = np.broadcast_to(F.imag[:, :, None], L.shape)
                inside = np.ones(L.shape, dtype=bool)
                for j, v in ((jx, Fx), (jy, Fy), (j1, L), (j2, L)):
                    inside &= (v >= self.lower[j]) & (v <= self.upper[j])
                score = np.where(inside & np.isfinite(score), score, -np.inf)
            flat = score.reshape(X.shape[0], -1)
            best = np.argmax(flat, axis=1)
            good = np.isfinite(flat[np.arange(X.shape[0]), best])
            rows = np.flatnonzero(good)
            pick = best[rows]
            for j, v in ((jx, Fx), (jy, Fy), (j1, L), (j2, L)):
                X[rows, j] = v.reshape(X.shape[0], -1)[rows, pick]
        return X

    def settings(self) -> dict[str, Any]:
        """JSON-able settings that rebuild this problem."""
        s = self.task_settings()
        for k in ("tracked", "closed", "timing", "direction", "crank_variables",
                  "length_unit"):
            s.pop(k, None)
        return {"targets": self._rows.tolist(), "output": self.output,
                "function": self.function, "range_samples": self.range_samples, **s}

    def _errors(self, X: NDArray[np.float64], motion: Any, y: NDArray[np.float64]
                ) -> NDArray[np.float64]:
        return wrap(motion.link_angle(self.output) - X[:, self._psi, None] - y[None, :])

    def _residuals(self, ctx: TaskContext) -> NDArray[np.float64]:
        """``(n, N, 1)``: the output-angle error at each precision point, radians."""
        return self._errors(ctx.X, ctx.motion, self.outputs)[:, :, None]

    def report(self, x: ArrayLike) -> DesignReport:
        """Metrics (RMS and max error at the points and over the range), curves, poses."""
        x = np.asarray(x, dtype=float).reshape(-1)
        X = x[None, :]
        ctx = TaskContext(self, X)
        ev = self.evaluate(X)
        e = self._errors(X, ctx.motion, self.outputs)[0]
        # over the whole range: the crank from the first to the last input
        xs = np.linspace(self.inputs[0], self.inputs[-1], self.range_samples)
        q = ctx.th[0, 0] + (xs - self.inputs[0])
        m = self.motion(X, q[None, :])
        ref = self._f(xs) if self._f is not None else np.interp(
            xs, *(np.sort(self.inputs), self.outputs[np.argsort(self.inputs)]))
        er = self._errors(X, m, ref)[0]
        ok = bool(np.all(np.isfinite(e)))
        okr = bool(np.all(np.isfinite(er)))
        deg = math.degrees
        metrics: dict[str, float | None] = {
            "objective": float(ev.f[0]),
            "rms_error_deg": deg(float(np.sqrt(np.mean(e * e)))) if ok else math.inf,
            "max_error_deg": deg(float(np.max(np.abs(e)))) if ok else math.inf,
            "structural_error_max_deg": deg(float(np.max(np.abs(er)))) if okr else math.inf,
            "structural_error_rms_deg": deg(float(np.sqrt(np.mean(er * er)))) if okr
            else math.inf,
        }
        units = {"objective": "rad²", **{k: "deg" for k in metrics if k != "objective"}}
        # generated angles shown on the turn of their targets (the errors are wrapped)
        psi = _near(ctx.motion.link_angle(self.output)[0] - x[self._psi], self.outputs)
        points = [PointPair.make(k + 1, (deg(self.inputs[k]), deg(self.outputs[k])),
                                 (deg(self.inputs[k]), deg(float(psi[k])))
                                 if np.isfinite(psi[k]) else None)
                  for k in range(self.n_points)]
        gen = _near(m.link_angle(self.output)[0] - x[self._psi], ref)
        curves = {"output": [(deg(a), deg(b)) for a, b in zip(xs, gen, strict=True)
                             if np.isfinite(b)],
                  "function": [(deg(a), deg(b)) for a, b in zip(xs, ref, strict=True)
                               if np.isfinite(b)]}
        picks = {"first": 0, "middle": self.n_points // 2, "last": self.n_points - 1}
        poses = {nm: self._pose(ctx.motion, k, f"precision point {k + 1}",
                                float(ctx.th[0, k])) for nm, k in picks.items()}
        details = {"function": {
            "linkage": self.linkage.name, "output": self.output,
            "expression": self.function,
            "inputs_deg": [deg(v) for v in self.inputs],
            "outputs_deg": [deg(v) for v in self.outputs],
            "generated_deg": [None if not np.isfinite(v) else deg(float(v)) for v in psi],
            "crank_start_deg": deg(float(ctx.th[0, 0])),
            "note": "points and curves are (input, output) angles in degrees",
        }}
        return DesignReport(metrics=metrics, headline="max_error_deg", metric_units=units,
                            points=points, curves=curves, poses=poses,
                            constraints=constraint_rows(self.constraints, ev.g[0]),
                            details=details)


def _near(angle: NDArray[np.float64], ref: ArrayLike) -> NDArray[np.float64]:
    """``angle`` moved by whole turns to within half a turn of ``ref`` (NaN stays NaN)."""
    ref = np.asarray(ref, dtype=float)
    return ref + (np.remainder(angle - ref + np.pi, 2.0 * np.pi) - np.pi)
