"""Burmester theory: the four-bars that guide a body exactly through 3, 4 or 5 poses.

A pose ``k`` is the body's reference point ``P_k`` and its orientation ``φ_k``.
A point fixed in the body at ``m`` (body coordinates, relative to ``P``) moves
through ``M_k = P_k + e^{iφ_k}·m``; it is a *circle point* if all ``M_k`` lie on
one circle, whose centre ``c`` (the *centre point*) is then a ground pivot of
an RR dyad guiding the body.  Two such dyads make a four-bar.  Writing
``|M_k − c|² = |M_1 − c|²`` for k = 2 … N gives, for each ``m``, N − 1
equations *linear* in ``c``::

    2·Re((M_k − M_1)·conj(c)) = |M_k|² − |M_1|²

* 3 poses: two equations, one centre for every ``m`` (∞² dyads);
* 4 poses: three equations for two unknowns: consistent where the 3×3
  determinant of ``[A | b]`` vanishes — the circle-point curve, a cubic in
  ``m`` (Burmester 1888; Sandor & Erdman, Advanced Mechanism Design, ch. 3;
  McCarthy & Soh, Geometric Design of Linkages, ch. 5);
* 5 poses: two determinants vanish at once: finitely many Burmester points
  (at most four real ones), found here by Newton's method from a grid of starts.

:func:`burmester_dyads` returns dyads ``(c, m)`` and :func:`dyads_to_fourbars`
pairs them into four-bars in the library's terms (crank pivot, ground link,
crank, coupler, rocker, coupler point, crank angles, circuit).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["FourBar", "burmester_dyads", "dyads_to_fourbars"]


def _system(P: NDArray[np.complex128], phi: NDArray[np.float64], m: NDArray[np.complex128]
            ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A (k, N−1, 2) and b (k, N−1) of the centre equations for body points m (k,)."""
    M = P[None, :] + np.exp(1j * phi)[None, :] * m[:, None]
    d = M[:, 1:] - M[:, :1]
    A = 2.0 * np.stack([d.real, d.imag], axis=-1)
    b = np.abs(M[:, 1:]) ** 2 - np.abs(M[:, :1]) ** 2
    return A, b


def _dets(P: NDArray[np.complex128], phi: NDArray[np.float64], m: NDArray[np.complex128],
          rows: tuple[int, int, int]) -> NDArray[np.float64]:
    A, b = _system(P, phi, m)
    Ab = np.concatenate([A, b[..., None]], axis=-1)[:, list(rows), :]
    return np.linalg.det(Ab)


def _centre(P: NDArray[np.complex128], phi: NDArray[np.float64],
            m: complex) -> tuple[complex, float]:
    """The least-squares centre of body point m and the largest radius spread."""
    A, b = _system(P, phi, np.array([m]))
    c, *_ = np.linalg.lstsq(A[0], b[0], rcond=None)
    cz = complex(c[0], c[1])
    M = P + np.exp(1j * phi) * m
    r = np.abs(M - cz)
    return cz, float(r.max() - r.min())


def burmester_dyads(points: ArrayLike, angles: ArrayLike, *, scale: float | None = None,
                    n: int = 24, rng: np.random.Generator | None = None) -> list[tuple[complex,
                                                                                 complex]]:
    """RR dyads ``(centre c, body point m)`` that guide the body through every pose.

    Parameters
    ----------
    points : array_like of complex or (N, 2)
        The poses' reference points ``P_k``, N in {3, 4, 5}.
    angles : array_like (N,)
        Their orientations ``φ_k`` (radians).
    scale : float, optional
        Size of the region searched for body points (default: the poses' spread).
    n : int
        Body points sampled (3 poses), curve samples (4 poses) or Newton starts
        per side (5 poses).
    rng : Generator, optional
        For the 3-pose samples.

    Returns
    -------
    list of (complex, complex)
        Dyads whose circle point stays on its circle to 1e-9 of the scale.
    """
    P = np.asarray(points)
    P = P[:, 0] + 1j * P[:, 1] if not np.iscomplexobj(P) else P.astype(complex)
    phi = np.asarray(angles, dtype=float)
    N = P.size
    if N not in (3, 4, 5) or phi.size != N:
        raise ValueError(f"burmester: 3, 4 or 5 poses, got {N} points and {phi.size} angles")
    L = scale if scale is not None else max(float(np.ptp(P.real) + np.ptp(P.imag)), 1e-12)
    rng = rng if rng is not None else np.random.default_rng(0)
    tol = 1e-9 * L
    cands: list[complex] = []
    if N == 3:
        cands = list((rng.uniform(-2, 2, n) + 1j * rng.uniform(-2, 2, n)) * L)
    elif N == 4:
        # the circle-point curve: along vertical lines m = x + iy, det(y) is a cubic in y
        for x in np.linspace(-2.0 * L, 2.0 * L, n):
            ys = np.linspace(-2.0 * L, 2.0 * L, 4)
            d = _dets(P, phi, x + 1j * ys, (0, 1, 2))
            coef = np.polyfit(ys / L, d, 3)
            for r in np.roots(coef):
                if abs(r.imag) < 1e-9 and abs(r.real) <= 2.0:
                    cands.append(complex(x, r.real * L))
    else:
        # Newton's method on both determinants, from a grid of starts at once
        g = np.linspace(-2.0 * L, 2.0 * L, n)
        m = (g[:, None] + 1j * g[None, :]).ravel()
        h = 1e-7 * L

        def F(z: NDArray[np.complex128]) -> NDArray[np.float64]:
            return np.stack([_dets(P, phi, z, (0, 1, 2)), _dets(P, phi, z, (0, 1, 3))], -1)

        with np.errstate(all="ignore"):
            for _ in range(40):
                f = F(m)
                J = np.stack([(F(m + h) - f) / h, (F(m + 1j * h) - f) / h], axis=-1)
                det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
                ok = np.abs(det) > 0
                sx = np.where(ok, (-f[:, 0] * J[:, 1, 1] + f[:, 1] * J[:, 0, 1]) / det, 0.0)
                sy = np.where(ok, (-f[:, 1] * J[:, 0, 0] + f[:, 0] * J[:, 1, 0]) / det, 0.0)
                m = m + sx + 1j * sy
                m = np.where(np.isfinite(m) & (np.abs(m) <= 10 * L), m, np.nan)
        sols: list[complex] = []
        for z in m[np.isfinite(m)]:
            if all(abs(z - t) > 1e-6 * L for t in sols):
                sols.append(complex(z))
        cands = sols
    out = []
    for m in cands:
        c, spread = _centre(P, phi, m)
        if spread <= tol and np.isfinite(c):
            out.append((c, m))
    return out


@dataclass(frozen=True)
class FourBar:
    """A four-bar in the library's terms (see ``library/fourbar.toml``)."""

    x0: float
    y0: float
    theta0: float
    r1: float
    r2: float
    r3: float
    r4: float
    rcx: float
    rcy: float
    sigma: float
    crank_angles: tuple[float, ...]
    phi_offset: float


def dyads_to_fourbars(points: ArrayLike, angles: ArrayLike,
                      dyads: list[tuple[complex, complex]], limit: int = 40) -> list[FourBar]:
    """Pairs of dyads as four-bars: crank pivot ``c1``, rocker pivot ``c2``, body point P.

    The body's reference point is the coupler point; the coupler frame is
    (B, B → C) with ``B`` the first dyad's circle point and ``C`` the second's.
    """
    P = np.asarray(points)
    P = P[:, 0] + 1j * P[:, 1] if not np.iscomplexobj(P) else P.astype(complex)
    phi = np.asarray(angles, dtype=float)
    e = np.exp(1j * phi)
    out: list[FourBar] = []
    for (c1, m1), (c2, m2) in itertools.permutations(dyads, 2):
        if abs(c1 - c2) < 1e-9 or abs(m1 - m2) < 1e-9:
            continue
        B = P + e * m1
        C = P + e * m2
        A, D = c1, c2
        r1, r2, r4 = abs(D - A), abs(B[0] - A), abs(C[0] - D)
        r3 = abs(C[0] - B[0])
        u = (C[0] - B[0]) / r3
        rc = (P[0] - B[0]) * np.conj(u)
        side = ((D - B[0]) * np.conj(C[0] - B[0])).imag  # > 0: C left of B -> D
        sigma = 1.0 if side < 0 else -1.0
        out.append(FourBar(A.real, A.imag, math.atan2((D - A).imag, (D - A).real), r1, r2,
                           r3, r4, float(rc.real), float(rc.imag), sigma,
                           tuple(float(np.angle(b - A)) for b in B),
                           float(phi[0] - np.angle(C[0] - B[0]))))
        if len(out) >= limit:
            break
    return out
