"""Statistics of result tables and claims: summaries and bootstrap intervals (domain-free)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "RowQuantile",
    "bootstrap_interval",
    "bootstrap_statistics",
    "median_rows",
    "p95_rows",
    "summary_stats",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.integer[Any]]


def summary_stats(x: FloatArray) -> dict[str, float]:
    """N, mean, sample std (ddof 1), median, quartiles (linear interpolation), min, max.

    An empty sample gives NaN for every statistic; a single value has a NaN std.

    Examples:
        >>> round(summary_stats(np.array([1.0, 2.0, 4.0]))["std"], 12)  # √(7/3)
        1.527525231652
    """
    if x.size == 0:
        return dict.fromkeys(("n", "mean", "std", "median", "q1", "q3", "min", "max"), math.nan)
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    return {
        "n": float(x.size),
        "mean": float(np.mean(x)),
        "std": float(np.std(x, ddof=1)) if x.size > 1 else math.nan,
        "median": float(med),
        "q1": float(q1),
        "q3": float(q3),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
    }


def bootstrap_interval(
    x: FloatArray, stat: Callable[[FloatArray], FloatArray], rng: np.random.Generator, n: int
) -> tuple[float, float]:
    """Percentile bootstrap 95% interval (2.5–97.5%) of ``stat``, over ``n`` resamples.

    ``stat`` maps an ``(r, len(x))`` array of resamples (drawn with replacement from ``rng``)
    to one value per row. The resamples are drawn in blocks of rows, which consumes the
    generator exactly as one ``(n, len(x))`` draw would (same numbers), in bounded memory.
    """
    values = bootstrap_statistics(x, stat, rng, n)
    lo, hi = np.percentile(values, [2.5, 97.5])
    return float(lo), float(hi)


def bootstrap_statistics(
    x: FloatArray, stat: Callable[[FloatArray], FloatArray], rng: np.random.Generator, n: int
) -> FloatArray:
    """``stat`` of ``n`` bootstrap resamples of ``x``, drawn in memory-bounded blocks of rows.

    The resamples are the rows of ``x[rng.integers(0, len(x), (n, len(x)))]``, drawn in blocks.
    For the order statistics of this module (:data:`median_rows`, :data:`p95_rows`) the rows
    are never materialised nor sorted: each draw is mapped to the rank of its element in ``x``
    (ties in index order), the ranks of each resample are counted, and the one or two order
    statistics the statistic needs are found from the cumulative counts (see
    :func:`_order_statistics`); the statistic is then computed from them with numpy's own
    arithmetic. The same numbers, bit for bit, as sorting, at a speed that does not depend on
    the CPU's SIMD sort (16-bit sorts are fast only with AVX-512, 32-bit ones only from AVX2).

    Examples:
        >>> g = np.random.default_rng(0)
        >>> bootstrap_statistics(np.array([1.0, 2.0]), median_rows, g, 3).shape
        (3,)
    """
    size = max(int(x.size), 1)
    block = max(1, _BLOCK_ELEMENTS // size)
    quantile = stat if isinstance(stat, RowQuantile) and 0 < x.size < 2**31 else None
    if quantile is not None:
        order = np.argsort(x, kind="stable")
        ordered = x[order]
        rank = np.empty(x.size, dtype=np.int32)
        rank[order] = np.arange(x.size, dtype=np.int32)  # x[i] is ordered[rank[i]]
        kth = quantile.order_statistics(x.size)
    parts = []
    for lo in range(0, n, block):
        # int32 draws are the same numbers as int64 ones (numpy draws both from the same 32-bit
        # stream for ranges below 2³²) and leave the generator in the same state, faster.
        idx = rng.integers(0, x.size, size=(min(block, n - lo), x.size), dtype=np.int32)
        if quantile is not None:
            values = ordered[_order_statistics(rank[idx], kth)]
            parts.append(quantile.of_order_statistics(values, x.size))
        else:
            parts.append(stat(x[idx]))
    return np.concatenate(parts) if parts else np.zeros(0)


_BLOCK_ELEMENTS = 2**21
"""Resampled values held at once by a bootstrap (8 MiB of int32 draws)."""

_BUCKET = 128
"""Ranks per bucket of :func:`_order_statistics`'s two-level count."""

_ROWS = 8
"""Resamples counted at once by :func:`_order_statistics` (their counts stay in the L2 cache)."""


def _order_statistics(ranks: IntArray, kth: tuple[int, ...]) -> IntArray:
    """The ``k``-th smallest entry (from 0) of each row of ``ranks``, for each ``k`` in ``kth``.

    The same numbers as ``numpy.sort(ranks, axis=1)[:, kth]``, found by counting: each row's
    entries, all in ``[0, m)``, are counted per value (``numpy.bincount``); the cumulative
    counts of buckets of :data:`_BUCKET` values locate the bucket holding the ``k``-th entry,
    and the cumulative counts inside that bucket locate the entry. A few passes over
    ``m`` counts per row, whatever the CPU; no sort.

    Args:
        ranks: ``(r, m)`` integers in ``[0, m)``.
        kth: Order statistics to read, each in ``[0, m)``.

    Returns:
        ``(r, len(kth))`` integers: ``out[i, j]`` is the ``kth[j]``-th smallest of ``ranks[i]``.
    """
    r, m = ranks.shape
    buckets = -(-m // _BUCKET)
    width = buckets * _BUCKET
    out = np.empty((r, len(kth)), dtype=np.intp)
    for lo in range(0, r, _ROWS):
        part = ranks[lo : lo + _ROWS]
        rows = part.shape[0]
        at = np.arange(rows)
        flat = (part + (at * width)[:, None]).ravel()
        counts = np.bincount(flat, minlength=rows * width).reshape(rows, buckets, _BUCKET)
        cumulative = np.cumsum(counts.sum(axis=2), axis=1)  # entries in buckets 0..b
        for j, k in enumerate(kth):
            bucket = np.count_nonzero(cumulative <= k, axis=1)  # the bucket holding entry k
            before = np.where(bucket > 0, cumulative[at, bucket - 1], 0)
            inside = np.cumsum(counts[at, bucket], axis=1) + before[:, None]
            out[lo : lo + rows, j] = bucket * _BUCKET + np.count_nonzero(inside <= k, axis=1)
    return out


class RowQuantile:
    """A per-row order statistic of resamples: the median or a percentile (linear method).

    Calling it on an ``(r, m)`` array gives ``numpy.median`` or ``numpy.percentile`` of each
    row; :func:`bootstrap_statistics` computes the same numbers from counted ranks instead.

    Args:
        q: The percentile in ``[0, 100]``, or ``None`` for the median.
    """

    def __init__(self, q: float | None) -> None:
        self.q = q

    def __call__(self, a: FloatArray) -> FloatArray:
        """The statistic of each row of ``a``."""
        out: FloatArray = (
            np.median(a, axis=1) if self.q is None else np.percentile(a, self.q, axis=1)
        )
        return out

    def order_statistics(self, m: int) -> tuple[int, ...]:
        """The order statistics (from 0) of a sample of ``m`` that the statistic reads."""
        if self.q is None:  # numpy.median: the mean of the middle one or two
            half = m // 2
            return tuple(range(half - 1 + m % 2, half + 1))
        below, _ = self._linear(m)
        return below, min(below + 1, m - 1)

    def of_order_statistics(self, values: FloatArray, m: int) -> FloatArray:
        """The statistic of each row from its :meth:`order_statistics`, with numpy's arithmetic.

        Args:
            values: ``(r, len(self.order_statistics(m)))``: row ``i`` holds the order
                statistics of resample ``i``.
            m: The size of each resample.
        """
        if self.q is None:
            med: FloatArray = np.mean(values, axis=1)
            return med
        a, b = values[:, 0], values[:, 1]
        diff = b - a
        _, gamma = self._linear(m)
        out: FloatArray = a + diff * gamma
        if gamma >= 0.5:
            out = b - diff * (1 - gamma)
        return out

    def _linear(self, m: int) -> tuple[int, float]:
        """numpy.percentile's "linear" method: the index below the percentile and the weight."""
        assert self.q is not None
        virtual = (m - 1) * (self.q / 100)
        below = int(np.floor(virtual))
        return below, float(virtual - below)


median_rows = RowQuantile(None)
"""The median of each row (the statistic of a bootstrap over resamples on axis 1)."""

p95_rows = RowQuantile(95)
"""The 95th percentile of each row (linear interpolation, as ``numpy.percentile``)."""
