"""Binary-coded genetic algorithm of seed 000 (Annex B, Tables 2 and 3).

The seed (León Lescano et al. 2021) gives the coding (eqs. B1–B3), the fitness
(eq. 20: ``evalfit = 1/F``), the parameters of Table 3 and the convergence rule
of Annex B, but not the operators.  Where it is silent this module takes the
standard reading, documents it and makes it a setting (see :class:`BinaryGA`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from .base import Algorithm, Callback, OptimizeResult, OptProblem, Termination, Tracker
from .de import (
    _Best,
    _check_int,
    _result,
    budget_progress,
    make_rule,
    population_stats,
    problem_bounds,
    resolve_termination,
    rule_settings,
)
from .selection import Rule

__all__ = [
    "CONVERGENCE",
    "CROSSOVERS",
    "REPLACEMENTS",
    "SELECTIONS",
    "BinaryCoding",
    "BinaryGA",
    "bits_per_variable",
]

SELECTIONS: tuple[str, ...] = ("tournament", "rank", "roulette")
CROSSOVERS: tuple[str, ...] = ("single_point", "two_point", "uniform")
REPLACEMENTS: tuple[str, ...] = ("worst", "random")
CONVERGENCE: tuple[str, ...] = ("bit", "gene", "none")

#: largest gene: its integer must be exact in float64 (decoding by matrix product).
MAX_BITS = 52


def bits_per_variable(
    lower: Sequence[float] | NDArray[np.float64],
    upper: Sequence[float] | NDArray[np.float64],
    precision: int | Sequence[int] = 6,
    rounding: str = "floor",
) -> NDArray[np.int64]:
    """Bits per variable by eq. B1: ``nbits = log((max - min) 10^p) / log 2``.

    Eq. B1 is not an integer; Table 2's counts (25 bits for 0–60 mm, 26 for
    ±50 mm, 28 for the angles) are reproduced by rounding **down** with the
    angles coded over 0–360 degrees: ``floor(log2(60e6)) = 25``,
    ``floor(log2(100e6)) = 26``, ``floor(log2(360e6)) = 28``.  Rounding up
    (which guarantees a resolution of 10^-p) gives 26, 27 and 29; and an angle
    range of 2π rad gives 22 (floor) or 23 (ceil) — so Table 2's 28 means
    degrees.  The GA only sees the bounds it is given: to code a radian
    variable like the seed did, pass ``nbits`` explicitly (see
    :class:`BinaryGA`).

    Parameters
    ----------
    lower, upper : array (d,)
    precision : int or sequence of int
        Decimal digits p (Table 3: p = 6), one for all or one per variable.
    rounding : {"floor", "ceil"}

    Returns
    -------
    ndarray of int (d,)
        At least 1 bit per variable.
    """
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    p = np.broadcast_to(np.asarray(precision, dtype=float), lo.shape)
    if rounding not in ("floor", "ceil"):
        raise ValueError(f"bits rounding must be 'floor' or 'ceil', got {rounding!r}")
    span = (hi - lo) * 10.0**p
    with np.errstate(divide="ignore"):
        raw = np.log2(np.where(span > 0, span, 1.0))
    # a hair of slack so that exact powers of two are not pushed up by rounding error
    nb = np.floor(raw + 1e-12) if rounding == "floor" else np.ceil(raw - 1e-12)
    return np.maximum(nb, 1).astype(np.int64)


@dataclasses.dataclass(frozen=True)
class BinaryCoding:
    """The binary chromosome: genes of ``nbits`` bits each, in variable order.

    Decoding follows eq. B3, ``x_i = min_i + (Σ_j b_j 2^j) (max_i - min_i) /
    (2^nbits_i - 1)``: bit j of a gene (j = 0 first in the string) weighs 2^j.
    The gene integers are the product of the 0/1 population with the
    block-diagonal (L, d) matrix of powers of two (:attr:`weights`), computed
    as a segmented sum (``np.add.reduceat``) of the bits times their powers of
    two: exact in float64 (integer sums below 2^53) and, unlike a BLAS matrix
    product, free of thread start-up costs at small sizes.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    nbits: NDArray[np.int64]

    @property
    def length(self) -> int:
        """Chromosome length ``longcr`` (eq. B2)."""
        return int(self.nbits.sum())

    @functools.cached_property
    def starts(self) -> NDArray[np.int64]:
        """Position of each gene's first bit."""
        return np.concatenate([[0], np.cumsum(self.nbits)[:-1]]).astype(np.int64)

    @functools.cached_property
    def powers(self) -> NDArray[np.float64]:
        """(L,) weight 2^j of every bit position."""
        gene = np.repeat(np.arange(self.nbits.size), self.nbits)
        return 2.0 ** (np.arange(self.length) - self.starts[gene])

    @property
    def weights(self) -> NDArray[np.float64]:
        """(L, d) matrix with 2^j at (offset_i + j, i): ``integers = bits @ weights``."""
        gene = np.repeat(np.arange(self.nbits.size), self.nbits)
        W = np.zeros((self.length, self.nbits.size))
        W[np.arange(self.length), gene] = self.powers
        return W

    @property
    def step(self) -> NDArray[np.float64]:
        """Resolution ``(max - min)/(2^nbits - 1)`` of each variable."""
        return (self.upper - self.lower) / (2.0**self.nbits - 1.0)

    def integers(self, bits: NDArray[np.bool_]) -> NDArray[np.float64]:
        """Gene integers (n, d) of a (n, L) bit population, as exact float64."""
        bits = np.atleast_2d(bits)
        if bits.shape[0] == 0:
            return np.zeros((0, self.nbits.size))
        return np.add.reduceat(bits * self.powers, self.starts, axis=1)

    def decode(self, bits: NDArray[np.bool_]) -> NDArray[np.float64]:
        """Design vectors (n, d) of a (n, L) bit population (eq. B3)."""
        return self.lower + self.integers(bits) * self.step

    def encode(self, X: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Bits (n, L) of the grid points nearest to ``X`` (inverse of :meth:`decode`)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        k = np.rint(
            (np.clip(X, self.lower, self.upper) - self.lower)
            / np.where(self.step > 0, self.step, 1.0)
        )
        k = k.astype(np.int64)
        gene = np.repeat(np.arange(self.nbits.size), self.nbits)
        j = np.arange(self.length) - self.starts[gene]
        return ((k[:, gene] >> j) & 1).astype(bool)


class BinaryGA(Algorithm):
    """Binary GA of seed 000 (Annex B, Table 3), vectorised over the population.

    Chromosome.  Every variable of the design vector the problem gives is one
    gene of ``nbits`` bits (eq. B1, see :func:`bits_per_variable`), the genes
    concatenated (eq. B2) and decoded by eq. B3.  The seed's 358-bit chromosome
    adds up only if θ2 is coded once: ten lengths × 25 + x0, y0 × 26 + θ1 and
    one θ2 × 28 = 358, whereas its design vector has six crank angles θ2¹…θ2⁶
    (with six, 498 bits).  This implementation codes the full vector, so the
    knee's 19 variables make 498 bits when the angles get Table 2's 28 bits
    (pass ``nbits``: the GA, seeing radian bounds 0–2π, would give 22).

    Generation (each a setting; the seed names only the rates):

    * ranking — the population is ordered by a comparison rule (default Deb's
      feasibility rules).  Eq. 20's fitness ``1/F`` is a decreasing function of
      the error, so among feasible individuals ranking by F is ranking by
      fitness; the rule adds what the seed leaves open ("se puede agregar una
      penalización"): how non-feasible individuals compare.  Deb's rules are
      the standard parameter-free choice (no penalty weight to tune); the knee
      paper borrows its constraint forms from seed 002, whose rule
      (``"seed002"``) is selectable too;
    * selection (``selection``) — ``"tournament"`` (default, size
      ``tournament_size`` on the rank), ``"rank"`` (linear ranking with
      pressure ``rank_pressure``), or ``"roulette"`` (probability ∝ 1/F of
      eq. 20 over the feasible individuals, the others excluded; needs F ≥ 0;
      falls back to tournament while fewer than two are feasible);
    * crossover (``crossover``, probability ``crossover_prob``, Table 3's
      Prbc = 0.85) — pairs of parents exchange the part of the concatenated
      chromosome after one cut (``"single_point"``), between two cuts
      (``"two_point"``) or bit by bit (``"uniform"``); otherwise they are copied;
    * mutation (``mutation_prob``, Table 3's Prbm = 0.85, "probabilidad de
      error") — read **per individual**: a child is mutated with probability
      0.85 by flipping ``mutation_bits`` random bit positions (a per-bit rate
      of 0.85 would turn the GA into a random search);
    * regeneration (``regeneration``, Table 3's rege = 0.5) — read as the
      generation gap: each generation ``round(rege · pop)`` children are made
      and replace the worst (``replacement="worst"``, default) or randomly
      chosen (``"random"``) individuals; the other individuals survive, and the
      best ``elitism`` are never replaced (with ``"worst"`` the best
      ``pop − round(rege · pop)`` survive, so the population's best never gets
      worse).  The other reading — re-initialising half the population at
      random every generation — would discard half of the search each time
      and is not offered;
    * one ``problem.evaluate`` call per generation, on the children only.

    The population is a (pop, L) boolean array; selection, crossover (as XOR
    masks), mutation and decoding are whole-array operations, about 2 ms a
    generation at 1000 × 498 bits on this machine's CPUs.

    Stopping (Table 3 and Annex B), whichever comes first: ``generations``
    (maximogen = 1000); a feasible error ``F <= min_error`` (minimoerror =
    0.001, on the objective the problem gives, i.e. a Termination target);
    convergence — ``"bit"`` (default): for every bit position at least
    ``convergence_share`` (95 %) of the individuals have the same value;
    ``"gene"``: for every gene at least that share have the same decoded value
    (stricter); ``"none"``; and any criterion of ``termination``.

    Parameters
    ----------
    pop_size : int
        Individuals (Table 3: 1000).
    generations : int or None
        Generation limit (Table 3: 1000).
    crossover_prob, mutation_prob : float
        In [0, 1] (Table 3: 0.85 and 0.85).
    regeneration : float
        Generation gap in (0, 1] (Table 3: 0.5).
    elitism : int
        Individuals never replaced (>= 0; default 1).
    selection, tournament_size, rank_pressure, crossover, mutation_bits, replacement
        Operators, see above.
    precision : int or sequence of int
        Decimal digits p of eq. B1 (Table 3: 6).
    nbits : int or sequence of int, optional
        Bits per variable, overriding eq. B1.
    bits_rounding : {"floor", "ceil"}
        Rounding of eq. B1 (floor reproduces Table 2).
    convergence : {"bit", "gene", "none"}
    convergence_share : float
        Share for the convergence rule (Annex B: 0.95).
    min_error : float or None
        Stop when a feasible individual reaches F <= min_error (Table 3: 0.001).
    rule, rule_options
        Comparison rule used for ranking (default ``"deb"``).
    termination : Termination or mapping, optional
    """

    name: ClassVar[str] = "ga"

    def __init__(
        self,
        pop_size: int = 1000,
        generations: int | None = 1000,
        crossover_prob: float = 0.85,
        mutation_prob: float = 0.85,
        regeneration: float = 0.5,
        elitism: int = 1,
        selection: str = "tournament",
        tournament_size: int = 2,
        rank_pressure: float = 2.0,
        crossover: str = "single_point",
        mutation_bits: int = 1,
        replacement: str = "worst",
        precision: int | Sequence[int] = 6,
        nbits: int | Sequence[int] | None = None,
        bits_rounding: str = "floor",
        convergence: str = "bit",
        convergence_share: float = 0.95,
        min_error: float | None = 0.001,
        rule: str | Rule = "deb",
        rule_options: Mapping[str, Any] | None = None,
        termination: Termination | Mapping[str, Any] | None = None,
    ) -> None:
        who = "ga"
        self.pop_size = _check_int("pop_size", pop_size, 2, who)
        if generations is not None:
            generations = _check_int("generations", generations, 0, who)
        self.generations = generations
        for key, v in (
            ("crossover_prob", crossover_prob),
            ("mutation_prob", mutation_prob),
            ("convergence_share", convergence_share),
        ):
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1.0:
                raise ValueError(f"{who}: {key} must be a number in [0, 1], got {v!r}")
        self.crossover_prob = float(crossover_prob)
        self.mutation_prob = float(mutation_prob)
        self.convergence_share = float(convergence_share)
        if (
            isinstance(regeneration, bool)
            or not isinstance(regeneration, int | float)
            or not 0.0 < regeneration <= 1.0
        ):
            raise ValueError(
                f"{who}: regeneration must be a number in (0, 1], got {regeneration!r}"
            )
        self.regeneration = float(regeneration)
        self.elitism = _check_int("elitism", elitism, 0, who)
        if self.elitism >= self.pop_size:
            raise ValueError(
                f"{who}: elitism ({self.elitism}) must be smaller than pop_size ({self.pop_size})"
            )
        self.n_children = min(
            round(self.regeneration * self.pop_size), self.pop_size - self.elitism
        )
        if self.n_children < 1:
            raise ValueError(
                f"{who}: regeneration {regeneration} × pop_size {pop_size} replaces no individual"
            )
        for key, v, allowed in (
            ("selection", selection, SELECTIONS),
            ("crossover", crossover, CROSSOVERS),
            ("replacement", replacement, REPLACEMENTS),
            ("convergence", convergence, CONVERGENCE),
        ):
            if v not in allowed:
                raise ValueError(f"{who}: unknown {key} {v!r}; allowed: {', '.join(allowed)}")
        self.selection, self.crossover = selection, crossover
        self.replacement, self.convergence = replacement, convergence
        self.tournament_size = _check_int("tournament_size", tournament_size, 1, who)
        if isinstance(rank_pressure, bool) or not 1.0 <= float(rank_pressure) <= 2.0:
            raise ValueError(f"{who}: rank_pressure must be in [1, 2], got {rank_pressure!r}")
        self.rank_pressure = float(rank_pressure)
        self.mutation_bits = _check_int("mutation_bits", mutation_bits, 0, who)
        prec = np.atleast_1d(np.asarray(precision))
        if prec.dtype.kind not in "iu" or (prec < 0).any():
            raise ValueError(f"{who}: precision must be non-negative integer(s), got {precision!r}")
        self.precision = int(prec[0]) if np.ndim(precision) == 0 else [int(v) for v in prec]
        if nbits is not None:
            nb = np.atleast_1d(np.asarray(nbits))
            if nb.dtype.kind not in "iu" or (nb < 1).any() or (nb > MAX_BITS).any():
                raise ValueError(
                    f"{who}: nbits must be integer(s) in [1, {MAX_BITS}], got {nbits!r}"
                )
            nbits = int(nb[0]) if np.ndim(nbits) == 0 else [int(v) for v in nb]
        self.nbits = nbits
        if bits_rounding not in ("floor", "ceil"):
            raise ValueError(
                f"{who}: bits_rounding must be 'floor' or 'ceil', got {bits_rounding!r}"
            )
        self.bits_rounding = bits_rounding
        if min_error is not None and (
            isinstance(min_error, bool)
            or not isinstance(min_error, int | float)
            or math.isnan(min_error)
        ):
            raise ValueError(f"{who}: min_error must be a number or None, got {min_error!r}")
        self.min_error = None if min_error is None else float(min_error)
        self.rule = rule
        self.rule_options = dict(rule_options or {})
        make_rule(rule, self.rule_options)
        self.termination = resolve_termination(termination, generations, self.min_error)

    def settings(self) -> dict[str, Any]:
        return {
            "algorithm": self.name,
            "pop_size": self.pop_size,
            "generations": self.generations,
            "crossover_prob": self.crossover_prob,
            "mutation_prob": self.mutation_prob,
            "regeneration": self.regeneration,
            "elitism": self.elitism,
            "selection": self.selection,
            "tournament_size": self.tournament_size,
            "rank_pressure": self.rank_pressure,
            "crossover": self.crossover,
            "mutation_bits": self.mutation_bits,
            "replacement": self.replacement,
            "precision": self.precision,
            "nbits": self.nbits,
            "bits_rounding": self.bits_rounding,
            "convergence": self.convergence,
            "convergence_share": self.convergence_share,
            "min_error": self.min_error,
            "rule": rule_settings(self.rule, self.rule_options),
            "termination": dataclasses.asdict(self.termination),
        }

    def coding(self, problem: OptProblem) -> BinaryCoding:
        """The chromosome layout for ``problem``'s bounds."""
        lo, hi = problem_bounds(problem)
        if self.nbits is None:
            prec = np.asarray(self.precision)
            if prec.ndim and prec.size != lo.size:
                raise ValueError(f"ga: precision has {prec.size} entries for {lo.size} variables")
            nb = bits_per_variable(lo, hi, prec, self.bits_rounding)
            if (nb > MAX_BITS).any():
                raise ValueError(
                    f"ga: eq. B1 gives more than {MAX_BITS} bits for variable(s) "
                    f"{np.flatnonzero(nb > MAX_BITS).tolist()}; lower the precision"
                )
        else:
            given = np.asarray(self.nbits, dtype=np.int64)
            if given.ndim and given.size != lo.size:
                raise ValueError(f"ga: nbits has {given.size} entries for {lo.size} variables")
            nb = np.broadcast_to(given, lo.shape).copy()
        return BinaryCoding(lo, hi, nb)

    # ------------------------------------------------------------- operators
    def _select(
        self,
        rng: np.random.Generator,
        rank: NDArray[np.int64],
        order: NDArray[np.int64],
        ev: Evaluation,
        k: int,
    ) -> NDArray[np.int64]:
        """``k`` parent indices."""
        n = rank.size
        mode = self.selection
        if mode == "roulette":
            feas = ev.feasible
            if np.count_nonzero(feas) >= 2:
                f = ev.f[feas]
                if (f < 0).any():
                    raise ValueError(
                        "ga: roulette selection needs objectives F >= 0 (fitness 1/F, eq. 20); "
                        "use selection='tournament' or 'rank'"
                    )
                fmin = f.min()
                # weights ∝ 1/F, scaled by min F to stay finite; F = 0 takes all
                w = fmin / f if fmin > 0 else (f == 0).astype(float)
                cdf = np.cumsum(w)
                pick = np.searchsorted(cdf, rng.random(k) * cdf[-1], side="right")
                return np.flatnonzero(feas)[np.minimum(pick, f.size - 1)]
            mode = "tournament"
        if mode == "rank":
            s = self.rank_pressure
            p = (s - (2.0 * s - 2.0) * np.arange(n) / max(n - 1, 1)) / n  # best first
            cdf = np.cumsum(p)
            pick = np.searchsorted(cdf, rng.random(k) * cdf[-1], side="right")
            return order[np.minimum(pick, n - 1)]
        cand = rng.integers(0, n, size=(k, self.tournament_size))
        return cand[np.arange(k), np.argmin(rank[cand], axis=1)]

    def _crossover(
        self, rng: np.random.Generator, P1: NDArray[np.bool_], P2: NDArray[np.bool_]
    ) -> NDArray[np.bool_]:
        """Children (2·pairs, L) of parent pairs (pairs, L)."""
        m, L = P1.shape
        do = rng.random(m) < self.crossover_prob
        if self.crossover == "uniform":
            swap = rng.random((m, L)) < 0.5
        else:
            col = np.arange(L)
            if self.crossover == "single_point":
                cut = rng.integers(1, L, m) if L > 1 else np.ones(m, dtype=np.int64)
                swap = col >= cut[:, None]
            else:
                cuts = np.sort(rng.integers(1, L, (m, 2)) if L > 1 else np.ones((m, 2), int), 1)
                swap = (col >= cuts[:, :1]) & (col < cuts[:, 1:])
        d = (P1 ^ P2) & swap & do[:, None]  # bits that change hands
        return np.concatenate([P1 ^ d, P2 ^ d])

    def _mutate(self, rng: np.random.Generator, C: NDArray[np.bool_]) -> None:
        """Flip ``mutation_bits`` random bits of each child chosen with mutation_prob."""
        n, L = C.shape
        rows = np.flatnonzero(rng.random(n) < self.mutation_prob)
        if rows.size and self.mutation_bits:
            cols = rng.integers(0, L, size=(rows.size, self.mutation_bits))
            C[rows[:, None], cols] ^= True

    def _converged(self, bits: NDArray[np.bool_], ints: NDArray[np.float64]) -> tuple[bool, float]:
        """Annex B's convergence rule; returns (converged, smallest bitwise majority share)."""
        n = bits.shape[0]
        ones = bits.view(np.uint8).sum(axis=0, dtype=np.int64)
        share = float(np.maximum(ones, n - ones).min() / n)
        if self.convergence == "bit":
            return share >= self.convergence_share, share
        if self.convergence == "gene":
            # some value fills >= m consecutive slots of the sorted column
            m = max(math.ceil(self.convergence_share * n - 1e-9), 1)
            s = np.sort(ints, axis=0)
            return bool((s[m - 1 :] == s[: n - m + 1]).any(axis=0).all()), share
        return False, share

    # ------------------------------------------------------------------- run
    def minimize(
        self,
        problem: OptProblem,
        seed: int | np.random.SeedSequence | None = None,
        callback: Callback | None = None,
    ) -> OptimizeResult:
        """Run the GA once from ``seed``."""
        code = self.coding(problem)
        n_pop, L = self.pop_size, code.length
        t = self.termination
        if t.max_evaluations is not None and t.max_evaluations < n_pop:
            raise ValueError(
                f"ga: max_evaluations ({t.max_evaluations}) is smaller than the initial "
                f"population ({n_pop})"
            )
        rng = np.random.default_rng(seed)
        rule = make_rule(self.rule, self.rule_options)
        tr = Tracker(t, callback)
        best = _Best()
        n_child = self.n_children
        n_pairs = (n_child + 1) // 2
        rank = np.empty(n_pop, dtype=np.int64)
        positions = np.arange(n_pop)

        bits = rng.random((n_pop, L)) < 0.5
        ints = code.integers(bits)
        X = code.lower + ints * code.step
        ev = tr.evaluate(problem, X)
        rule.update(ev, 0.0)
        best.update(rule, X, ev)
        order = best.order
        converged, share = self._converged(bits, ints)
        tr.record(ev, improved=True, bit_share=share)
        if converged and not tr.message:
            tr.message = "population converged (Annex B rule)"

        while not tr.done():
            left = tr.budget_left()
            k = n_child if left is None else min(n_child, left)
            rank[order] = positions
            parents = self._select(rng, rank, order, ev, 2 * n_pairs)
            C = self._crossover(rng, bits[parents[0::2]], bits[parents[1::2]])[:n_child]
            self._mutate(rng, C)
            if self.replacement == "worst":
                slots = order[n_pop - n_child :][::-1]  # worst first
            else:
                slots = order[self.elitism :][rng.permutation(n_pop - self.elitism)[:n_child]]
            C, slots = C[:k], slots[:k]
            ints_c = code.integers(C)
            Xc = code.lower + ints_c * code.step
            evc = tr.evaluate(problem, Xc)
            bits[slots], ints[slots], X[slots] = C, ints_c, Xc
            f, g = ev.f.copy(), ev.g.copy()
            f[slots], g[slots] = evc.f, evc.g
            ev = Evaluation(f, g, ev.imaginary)
            tr.gen += 1
            rule.update(ev, budget_progress(tr))
            improved = best.update(rule, X, ev)
            order = best.order
            converged, share = self._converged(bits, ints)
            tr.record(ev, improved=improved, bit_share=share)
            if converged and not tr.message:
                tr.message = "population converged (Annex B rule)"

        i_best = int(order[0])
        extra = {
            **population_stats(ev),
            "nbits": code.nbits.tolist(),
            "chromosome_length": L,
            "bit_share": share,
            "converged": bool(converged),
            "best_population_bits": "".join("1" if b else "0" for b in bits[i_best]),
        }
        return _result(best, X, ev, tr, extra)
