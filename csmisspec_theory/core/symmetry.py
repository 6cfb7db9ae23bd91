r"""Symmetric distributions over pairs of choice sets (paper, Section 6.1; SPEC §2.6).

A distribution ``D`` over ordered pairs ``(C_x, C_y)`` of subsets of a master set is *symmetric*
when ``D(C_x, C_y) = D(C_y, C_x)``. The paper's Theorem 1: if the human picks the same choice
from every set in the support, then the expected regret (and the expectation of any
anti-symmetric measure, such as entropy change) under ``D`` is exactly zero.

:meth:`SymmetricDistribution.expectation` computes expectations by enumeration, adding each
pair and its swap together, so that an anti-symmetric measure that is exactly anti-symmetric in
floating point (as the package's regret and entropy change are) has expectation exactly ``0.0``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import as_choice_set
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_sequence, check_rng, check_size, float_array

__all__ = ["MAX_SAMPLE_SIZE", "PairSampler", "SymmetricDistribution", "symmetrized"]

T = TypeVar("T", bound=Hashable)
Pair = tuple[tuple[T, ...], tuple[T, ...]]
PairSampler = Callable[["np.random.Generator"], tuple[Any, Any]]
"""A pair sampler: ``rng -> (C_x, C_y)``."""

_REL_TOL = 1e-12

MAX_SAMPLE_SIZE = 10**7
"""The most pairs :meth:`SymmetricDistribution.sample` draws in one call (about 1 GB of list)."""


def _key(pair: Pair[T]) -> tuple[frozenset[T], frozenset[T]]:
    return frozenset(pair[0]), frozenset(pair[1])


@dataclass(frozen=True, eq=False)
class SymmetricDistribution(Generic[T]):
    """A symmetric distribution ``D`` on a finite support of ordered pairs ``(C_x, C_y)``.

    Args:
        pairs: The support: ordered pairs of choice sets (each an ordered collection of distinct
            hashable choices). Sets are compared as sets: ``(a, b)`` and ``(b, a)`` are one set.
        weights: Non-negative weights, one per pair; uniform when ``None``. They are normalised.
            The swap of every pair with positive weight must be in the support with the same
            weight (relative tolerance ``1e-12``; the two are then made exactly equal, and the
            swap is stored as the literal swap ``(C_y, C_x)`` of the first-listed pair, in that
            pair's element order).

    Raises:
        InvalidArgumentError: For an empty support, a pair listed twice, weights of the wrong
            length, negative or non-finite weights, a zero total, or a table that is not
            symmetric (the message names a pair whose swap has another weight).

    Examples:
        >>> d = SymmetricDistribution([(("a",), ("a", "b")), (("a", "b"), ("a",))])
        >>> d.expectation(lambda x, y: len(y) - len(x))
        0.0
    """

    pairs: Sequence[Pair[T]]
    weights: npt.NDArray[np.float64] | Sequence[float] | None = None

    def __post_init__(self) -> None:
        pairs = [self._as_pair(p, i) for i, p in enumerate(as_sequence(self.pairs, "pairs"))]
        if not pairs:
            raise InvalidArgumentError("the support is empty; give at least one pair")
        if self.weights is None:
            raw = np.ones(len(pairs))
        else:
            raw = float_array(self.weights, "weights", 1)
            if raw.shape != (len(pairs),):
                raise InvalidArgumentError(
                    f"weights must have one entry per pair ({len(pairs)}), got shape {raw.shape}"
                )
        if not np.all(np.isfinite(raw)) or np.any(raw < 0):
            raise InvalidArgumentError("weights must be finite and non-negative")
        index: dict[tuple[frozenset[T], frozenset[T]], int] = {}
        for i, p in enumerate(pairs):
            k = _key(p)
            if k in index:
                raise InvalidArgumentError(
                    f"pair {i} repeats pair {index[k]} ({p[0]!r}, {p[1]!r}); list each once"
                )
            index[k] = i
        w = raw.copy()
        for i, p in enumerate(pairs):
            k = _key(p)
            j = index.get((k[1], k[0]))
            w_swap = 0.0 if j is None else float(raw[j])
            if not math.isclose(raw[i], w_swap, rel_tol=_REL_TOL, abs_tol=0.0):
                raise InvalidArgumentError(
                    f"not symmetric: D({p[0]!r}, {p[1]!r}) = {raw[i]!r} but its swap has "
                    f"weight {w_swap!r}; use SymmetricDistribution.closure() to symmetrise"
                )
            if j is not None and j > i:
                # Make the two weights exactly equal (halves first: no overflow near 1e308),
                # and store the swap as the literal swap of the first-listed orientation, so
                # element order within a set cannot break exact cancellation.
                w[i] = w[j] = 0.5 * raw[i] + 0.5 * raw[j]
                pairs[j] = (p[1], p[0])
        top = float(w.max())
        if top <= 0:
            raise InvalidArgumentError("weights must have a positive sum")
        scaled = w / top
        normalised = scaled / math.fsum(scaled.tolist())
        normalised.setflags(write=False)
        object.__setattr__(self, "pairs", tuple(pairs))
        object.__setattr__(self, "weights", normalised)
        object.__setattr__(self, "_index", index)

    @staticmethod
    def _as_pair(p: Any, i: int) -> Pair[T]:
        try:
            x, y = p
        except (TypeError, ValueError):
            raise InvalidTypeError(f"pair {i} must be a pair (C_x, C_y), got {p!r}") from None
        return as_choice_set(x, f"pair {i}, C_x"), as_choice_set(y, f"pair {i}, C_y")

    @classmethod
    def closure(
        cls,
        pairs: Iterable[tuple[Iterable[T], Iterable[T]]],
        weights: Iterable[float] | None = None,
    ) -> SymmetricDistribution[T]:
        """The symmetrisation ``½(D₀ + D₀ᵀ)`` of any finite distribution ``D₀`` over pairs.

        Each pair keeps half its weight and gives the other half to its swap (which is added
        to the support when missing).

        Raises:
            InvalidTypeError: For pairs that are not an ordered collection of pairs of choice
                sets, or weights that are not real numbers.
            InvalidArgumentError: For weights that are not a finite, non-negative ``(n,)``
                array with a positive sum.

        Examples:
            >>> d = SymmetricDistribution.closure([(("a",), ("a", "b"))])
            >>> [(x, y) for x, y in d.pairs], d.weights.tolist()
            ([(('a',), ('a', 'b')), (('a', 'b'), ('a',))], [0.5, 0.5])
        """
        given = [cls._as_pair(p, i) for i, p in enumerate(as_sequence(pairs, "pairs"))]
        w0 = [1.0] * len(given) if weights is None else float_array(weights, "weights", 1).tolist()
        if len(w0) != len(given):
            raise InvalidArgumentError(
                f"weights must have one entry per pair ({len(given)}), got {len(w0)}"
            )
        order: list[Pair[T]] = []
        acc: dict[tuple[frozenset[T], frozenset[T]], float] = {}
        for p, wi in zip(given, w0, strict=True):
            for q in (p, (p[1], p[0])):
                k = _key(q)
                if k not in acc:
                    acc[k] = 0.0
                    order.append(q)
                acc[k] += 0.5 * wi
        return cls(order, [acc[_key(q)] for q in order])

    @property
    def support(self) -> tuple[Pair[T], ...]:
        """The ordered pairs of the support."""
        return tuple(self.pairs)

    def __len__(self) -> int:
        return len(self.pairs)

    def probability(self, x: Iterable[T], y: Iterable[T]) -> float:
        """``D(C_x, C_y)`` (zero outside the support)."""
        index: dict[tuple[frozenset[T], frozenset[T]], int] = self._index  # type: ignore[attr-defined]
        i = index.get((frozenset(x), frozenset(y)))
        return 0.0 if i is None else float(np.asarray(self.weights)[i])

    def sample(self, rng: np.random.Generator, size: int) -> list[Pair[T]]:
        """Draw ``size`` pairs independently from ``D``.

        Args:
            rng: The random generator (the only source of randomness).
            size: How many pairs, ``0 ≤ size ≤`` :data:`MAX_SAMPLE_SIZE` (a list of pairs
                costs about 100 bytes a pair; draw larger samples in batches).

        Returns:
            A list of ``size`` pairs from the support.

        Raises:
            InvalidTypeError: If ``rng`` is not a Generator or ``size`` not an integer.
            InvalidArgumentError: If ``size`` is negative or over :data:`MAX_SAMPLE_SIZE`.
        """
        check_rng(rng)
        n = check_size(size, "size", low=0, limit=MAX_SAMPLE_SIZE)
        idx = rng.choice(len(self.pairs), size=n, p=np.asarray(self.weights))
        return [self.pairs[int(i)] for i in idx]

    def expectation(self, f: Callable[[tuple[T, ...], tuple[T, ...]], float]) -> float:
        """The exact expectation ``E_D[f(C_x, C_y)]`` by enumeration of the support.

        Each pair is added together with its swap, ``w·(f(x, y) + f(y, x))``, and the terms are
        summed with :func:`math.fsum`; so for a measure with ``f(y, x) == -f(x, y)`` exactly the
        result is exactly ``0.0`` (Theorem 1).

        Args:
            f: A function of the pair ``(C_x, C_y)`` returning a real number.

        Returns:
            The expectation.
        """
        index: dict[tuple[frozenset[T], frozenset[T]], int] = self._index  # type: ignore[attr-defined]
        w = np.asarray(self.weights)
        terms: list[float] = []
        done: set[int] = set()
        for i, p in enumerate(self.pairs):
            if i in done or w[i] == 0:
                continue
            k = _key(p)
            j = index[(k[1], k[0])]
            done.update((i, j))
            if j == i:
                terms.append(float(w[i]) * float(f(p[0], p[1])))
            else:
                q = self.pairs[j]
                terms.append(float(w[i]) * (float(f(p[0], p[1])) + float(f(q[0], q[1]))))
        return math.fsum(terms) / math.fsum(w.tolist())


def symmetrized(sampler: PairSampler) -> PairSampler:
    """Make any pair sampler symmetric: swap its pair with probability ½.

    If ``sampler`` draws from ``D₀``, the result draws from ``½(D₀ + D₀ᵀ)``, which is symmetric.

    Args:
        sampler: A function ``rng -> (C_x, C_y)``.

    Returns:
        A sampler ``rng -> (C_x, C_y)`` using the same ``rng`` for the swap.

    Examples:
        >>> rng = np.random.default_rng(0)
        >>> s = symmetrized(lambda rng: (("a",), ("a", "b")))
        >>> sorted({s(rng) for _ in range(20)})
        [(('a',), ('a', 'b')), (('a', 'b'), ('a',))]
    """
    if not callable(sampler):
        raise InvalidTypeError(f"sampler must be callable, got {type(sampler).__name__}")

    def sample(rng: np.random.Generator) -> tuple[Any, Any]:
        check_rng(rng)
        drawn = sampler(rng)
        try:
            x, y = drawn
        except (TypeError, ValueError):
            raise InvalidTypeError(
                f"the sampler must return a pair (C_x, C_y), got {drawn!r}"
            ) from None
        return (y, x) if rng.integers(2) == 1 else (x, y)

    return sample
