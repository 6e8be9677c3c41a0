"""Peer adapter: pylinkage's own four-bar motion and function synthesis on bench_tasks' targets.

pylinkage (1.3, optional benchmark dependency: ``pip install pylinkage==1.3.0``)
synthesises four-bars exactly through precision positions:

* :func:`pylinkage.synthesis.motion_generation` (``motion_generation.py``):
  Burmester theory for 3–5 poses.  For 5 poses its circle points are found by
  a grid search over body-frame points (16 radii × 72 angles, 1 % concyclicity
  tolerance), the dyads paired, duplicates removed and the pairs filtered
  (link ratio at most 10, Grashof unless ``require_grashof=False``).
* :func:`pylinkage.synthesis.function_generation` (``function_generation.py``):
  Freudenstein's equation, exact for 3 pairs, least squares on the equation's
  residual for 4 or more; the angles are absolute (from the ground line
  ``A → D``, ``D = A + (d, 0)``), a negative crank or rocker length is rejected.

Both are called with bench_tasks' targets of the four-bar cell (its
:func:`build`): the 5 poses (the tracked point and the coupler's angle) and the
5 input/output pairs (120° of crank, both angles measured from the first).
Each solution is written as a design vector of the cell's mechsynth problem and
scored by that problem's ``evaluate`` — the same error figure bench_tasks gives
mechsynth's runs (``f/scale²``, ``f`` in rad²) and the same feasibility (every
defect constraint of the problem):

motion
    ``A, D`` the centre points, ``B, C`` the circle points at pose 1, ``P`` the
    pose-1 origin: ``x0, y0 = A``, ``r1, θ0`` of ``A → D``, ``r2 = |AB|``,
    ``r3 = |BC|``, ``r4 = |DC|``, ``(rcx, rcy) = (P − B)/e`` with ``e`` the unit
    vector ``B → C``, ``σ = +1`` where ``C`` is left of ``B → D``,
    ``phi_offset = φ_1 − arg(C − B)``; the crank angle at pose ``k`` is
    ``arg(B_k − A)``, ``B_k = z_k + q_B·e^{iφ_k}`` the body point ``B`` carried
    to pose ``k`` (as ``MotionProblem.initial_designs`` does for its own
    Burmester four-bars), the increments in the direction of least travel.
function
    ``r2, r3, r4`` = crank, coupler, rocker (ground ``r1 = 1`` as the problem),
    ``σ`` from ``C`` at the first pair, ``theta2_start`` = the first input as
    given to pylinkage and ``psi0`` = the output offset given to it (0 for the
    targets as they are): pylinkage's angles are absolute, mechsynth's a free
    crank start and a free output reference.

Besides the figure, per solution: whether the four-bar assembles at every
target (on mechsynth's fixed circuit ``σ``), whether it stays on the circuit it
was built on (motion: the peer's ``C``, carried rigidly with the body, on the
same side of ``B → D`` at every pose; function: not checked apart — mechsynth
keeps ``σ``, where pylinkage's own ``verify_function_generation`` would pick the
nearer branch at each point), which of mechsynth's constraints it violates and
whether the vector lies within the problem's bounds.  Times are of the peer's
call alone, warm (its second call; the first loads pylinkage's modules).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PeerResult", "available", "function_peer", "motion_peer", "peer_lines", "version"]


def available() -> bool:
    """Tell whether pylinkage can be imported."""
    return importlib.util.find_spec("pylinkage") is not None


def version() -> str:
    """pylinkage's installed version."""
    return importlib.metadata.version("pylinkage")


@dataclass
class Scored:
    """One peer four-bar scored in the mechsynth problem of the cell."""

    error: float            # the cell's figure (f/scale² or f), finite where assembled
    feasible: bool          # every constraint of the mechsynth problem holds
    assembled: bool         # assembles at every target
    one_circuit: bool | None  # stays on the circuit it was built on (None: not checked)
    violated: list[str]     # mechsynth constraints it violates (families by name)
    in_bounds: bool         # the design vector lies within the problem's bounds


@dataclass
class PeerResult:
    """What one peer call gave on one cell."""

    call: str
    n_solutions: int
    time_s: float
    scored: list[Scored] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    note: str = ""

    @property
    def best(self) -> Scored | None:
        """The solution with the least error, feasible ones first."""
        if not self.scored:
            return None
        return min(self.scored, key=lambda s: (not s.feasible, s.error))


def _timed(fn: Any, *args: Any, **kw: Any) -> tuple[Any, float]:
    """``fn(*args, **kw)`` and the wall time of its second (warm) call."""
    fn(*args, **kw)
    t0 = time.perf_counter()
    r = fn(*args, **kw)
    return r, time.perf_counter() - t0


def _violated(prob: Any, ev: Any) -> list[str]:
    bad = ev.violation[0] > 0.0
    names = [c.name.split("[")[0] for c, b in zip(prob.constraints, bad, strict=True) if b]
    return list(dict.fromkeys(names))


def _score(prob: Any, x: NDArray[np.float64], divisor: float) -> tuple[Scored, Any]:
    X = x[None, :]
    ev = prob.evaluate(X)
    f = float(ev.f[0])
    m = prob.motion(X)
    assembled = bool(all(np.all(np.isfinite(m.x[j])) for j in prob.program.joints))
    in_bounds = bool(np.all((x >= prob.lower) & (x <= prob.upper)))
    return Scored(error=f / divisor if math.isfinite(f) else math.inf,
                  feasible=bool(ev.feasible[0]), assembled=assembled, one_circuit=None,
                  violated=_violated(prob, ev), in_bounds=in_bounds), m


def _sigma(b: complex, c: complex, d: complex) -> float:
    """mechsynth's circuit sign: +1 where C is left of the directed line B → D."""
    u, v = d - b, c - b
    return 1.0 if u.real * v.imag - u.imag * v.real > 0 else -1.0


def motion_design(prob: Any, sol: Any) -> tuple[NDArray[np.float64], bool]:
    """A pylinkage ``FourBarSolution`` of the poses as a design vector of the motion problem.

    Returns the vector and whether the peer's four-bar stays on one circuit:
    its ``C`` (carried rigidly with the body) on the same side of ``B → D`` at
    every pose as at the first.
    """
    col = {v: i for i, v in enumerate(prob.variables)}
    z, phi = prob.targets, prob.target_angles
    a, d = complex(*sol.ground_pivot_a), complex(*sol.ground_pivot_d)
    b, c = complex(*sol.crank_pivot_b), complex(*sol.coupler_pivot_c)
    p = complex(*sol.coupler_point)
    e = (c - b) / abs(c - b)
    u = (p - b) / e
    x = np.zeros(prob.dim)
    vals = {"x0": a.real, "y0": a.imag, "theta0": math.atan2((d - a).imag, (d - a).real),
            "r1": abs(d - a), "r2": abs(b - a), "r3": abs(c - b), "r4": abs(c - d),
            "rcx": u.real, "rcy": u.imag, "sigma": _sigma(b, c, d),
            "phi_offset": float(np.angle(np.exp(1j * (phi[0] - np.angle(c - b)))))}
    for k, v in vals.items():
        x[col[k]] = v
    rot = np.exp(1j * (phi - phi[0]))
    bk = z + (b - z[0]) * rot          # the body point B carried to every pose
    ck = z + (c - z[0]) * rot
    one = all(_sigma(bb, cc, d) == vals["sigma"] for bb, cc in zip(bk, ck, strict=True))
    th = np.angle(bk - a)
    x[col["theta2_1"]] = th[0]
    dth = np.diff(th)
    travel = {s: np.mod(s * dth, 2 * math.pi) for s in (1.0, -1.0)}
    s = min(travel, key=lambda k: travel[k].sum())
    x[col["rotation"]] = s
    for k in range(1, prob.n_points):
        x[col[f"dtheta2_{k + 1}"]] = travel[s][k - 1]
    return x, one


def _score_motion(prob: Any, sols: list[Any]) -> list[Scored]:
    z = prob.targets
    scale = float(np.ptp(z.real) + np.ptp(z.imag))
    out = []
    for sol in sols:
        x, one = motion_design(prob, sol)
        s = _score(prob, x, scale**2)[0]
        s.one_circuit = one
        out.append(s)
    return out


def motion_peer(prob: Any) -> tuple[PeerResult, PeerResult]:
    """pylinkage's motion generation on the poses of the motion problem ``prob``.

    Returns the public call (``motion_generation(poses, max_solutions=None,
    require_grashof=False)``: its most permissive settings) and, for a look
    inside, its own pipeline without its final filter (the candidate four-bars
    of ``compute_circle_point_curve`` → ``select_compatible_dyads`` →
    ``_dyads_to_motion_fourbar`` → duplicates removed), both scored.
    """
    from pylinkage.synthesis import Pose, motion_generation
    from pylinkage.synthesis.burmester import compute_circle_point_curve, select_compatible_dyads
    from pylinkage.synthesis.motion_generation import (
        _dyads_to_motion_fourbar,
        _remove_duplicate_solutions,
    )

    poses = [Pose(float(w.real), float(w.imag), float(a))
             for w, a in zip(prob.targets, prob.target_angles, strict=True)]
    r, dt = _timed(motion_generation, poses, max_solutions=None, require_grashof=False)
    pub = PeerResult("motion_generation (Burmester, 5 poses)", len(r.raw_solutions), dt,
                     _score_motion(prob, list(r.raw_solutions)), list(r.warnings))

    def candidates() -> tuple[Any, list[Any]]:
        curves = compute_circle_point_curve(poses)
        fbs = [s for s in (_dyads_to_motion_fourbar(lt, rt, poses[0])
                           for lt, rt in select_compatible_dyads(curves)) if s is not None]
        return curves, _remove_duplicate_solutions(fbs)

    (curves, cands), dt = _timed(candidates)
    raw = PeerResult("motion_generation's candidates before its final filter (internals)",
                     len(cands), dt, _score_motion(prob, cands),
                     note=f"{len(curves)} circle points")
    return pub, raw


def function_design(prob: Any, sol: Any, alpha: float, beta: float) -> NDArray[np.float64]:
    """A pylinkage ``FourBarSolution`` of pairs ``(x_k + α, y_k + β)`` as a design vector."""
    col = {v: i for i, v in enumerate(prob.variables)}
    a, d = complex(*sol.ground_pivot_a), complex(*sol.ground_pivot_d)
    b, c = complex(*sol.crank_pivot_b), complex(*sol.coupler_pivot_c)
    x = np.zeros(prob.dim)
    # scale-free: the problem's ground link is 1 (pylinkage's is ground_length = 1 too)
    g = abs(d - a)
    vals = {"r2": sol.crank_length / g, "r3": sol.coupler_length / g,
            "r4": sol.rocker_length / g, "sigma": _sigma(b, c, d),
            "theta2_start": float(prob.inputs[0] + alpha), "psi0": beta}
    for k, v in vals.items():
        x[col[k]] = v
    return x


def function_peer(prob: Any, references: tuple[float, float] = (0.0, 0.0),
                  label: str = "function_generation (Freudenstein, 5 pairs)") -> PeerResult:
    """pylinkage's function generation on the pairs of the function problem ``prob``.

    ``references`` ``(α, β)`` are added to the inputs and the outputs before
    they are given to pylinkage (whose angles are absolute); (0, 0): the
    targets as they are.  Called as ``function_generation(pairs,
    ground_length=1.0, require_grashof=False)``.
    """
    from pylinkage.synthesis import function_generation

    al, be = references
    pairs = [(float(x + al), float(y + be))
             for x, y in zip(prob.inputs, prob.outputs, strict=True)]
    r, dt = _timed(function_generation, pairs, ground_length=1.0, require_grashof=False)
    scored = [_score(prob, function_design(prob, s, al, be), 1.0)[0] for s in r.raw_solutions]
    return PeerResult(label, len(r.raw_solutions), dt, scored, list(r.warnings))


def _line(p: PeerResult, what: str) -> str:
    s = p.best
    if s is None:
        head = f"{'':9s} {'  peer':12s} {'':3s} {p.n_solutions:>4d} sol {'-':>10s} {'':10s} "
        valid = "no solution"
    else:
        head = (f"{'':9s} {'  peer':12s} {'':3s} {p.n_solutions:>4d} sol {s.error:10.2e} "
                f"{'':10s} ")
        if s.feasible:
            valid = "valid (feasible in mechsynth's problem)"
        else:
            bits = ["assembled" if s.assembled else "NOT assembled at every target"]
            if s.one_circuit is not None:
                bits.append("one circuit" if s.one_circuit else "CHANGES circuit")
            if s.violated:
                bits.append("violates " + ", ".join(s.violated))
            valid = "; ".join(bits)
        if not s.in_bounds:
            valid += "; outside the problem's bounds"
    out = f"{head}{p.time_s:9.3f}  {what}  pylinkage {p.call}: {valid}"
    if p.note:
        out += f" ({p.note})"
    if s is None and p.warnings:
        out += " — " + " / ".join(w.strip().splitlines()[0] for w in p.warnings)
    return out


def peer_lines(task: str, prob: Any, what: str, start: float | None = None) -> list[str]:
    """Lines for bench_tasks beside its four-bar ``task`` cell (``motion`` or ``function``).

    For ``function`` with ``start`` (the crank angle of the default design at
    the first target), a second line: the same pairs with the default design's
    own absolute angle references — information the cell does not give
    mechsynth (which searches both references), shown to tell the method apart
    from its angle convention.
    """
    if task == "motion":
        pub, raw = motion_peer(prob)
        return [_line(pub, what), _line(raw, what)]
    if task == "function":
        lines = [_line(function_peer(prob), what)]
        if start is not None:
            from mechsynth.kinematics.library import load_linkage

            prog = load_linkage(prob.linkage.name).compile()
            m = prog(prog.default_design()[None, :], np.array([start]))
            refs = (start, float(m.link_angle(prob.output)[0][0]))
            lines.append(_line(function_peer(
                prob, refs, "function_generation given the design's absolute angles "
                "(references the cell leaves free; not the cell's targets)"), what))
        return lines
    return []
