"""Statistics of the reproduction's tables and claims: summaries and bootstrap intervals."""

from __future__ import annotations

import math
from collections.abc import Callable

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
    are never materialised: each draw is mapped to the rank of its element in ``x`` (a 16-bit
    integer while ``len(x) ≤ 65,536``), the ranks are sorted, and the statistic is read off the
    sorted ranks with numpy's own interpolation; the same numbers, bit for bit, several times
    faster than partitioning the floats.

    Examples:
        >>> g = np.random.default_rng(0)
        >>> bootstrap_statistics(np.array([1.0, 2.0]), median_rows, g, 3).shape
        (3,)
    """
    size = max(int(x.size), 1)
    block = max(1, _BLOCK_ELEMENTS // size)
    quantile = stat if isinstance(stat, RowQuantile) and 0 < x.size <= 2**16 else None
    if quantile is not None:
        order = np.argsort(x, kind="stable")
        ordered = x[order]
        rank = np.empty(x.size, dtype=np.uint16)
        rank[order] = np.arange(x.size)  # x[i] is ordered[rank[i]] (ties in index order)
    parts = []
    for lo in range(0, n, block):
        # int32 draws are the same numbers as int64 ones (numpy draws both from the same 32-bit
        # stream for ranges below 2³²) and leave the generator in the same state, faster.
        idx = rng.integers(0, x.size, size=(min(block, n - lo), x.size), dtype=np.int32)
        if quantile is not None:
            ranks = rank[idx]
            ranks.sort(axis=1)
            parts.append(quantile.of_sorted(ordered, ranks))
        else:
            parts.append(stat(x[idx]))
    return np.concatenate(parts) if parts else np.zeros(0)


_BLOCK_ELEMENTS = 2**21
"""Resampled values held at once by a bootstrap (16 MiB of float64)."""


class RowQuantile:
    """A per-row order statistic of resamples: the median or a percentile (linear method).

    Calling it on an ``(r, m)`` array gives ``numpy.median`` or ``numpy.percentile`` of each
    row; :func:`bootstrap_statistics` reads the same numbers off sorted ranks instead.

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

    def of_sorted(self, ordered: FloatArray, ranks: npt.NDArray[np.uint16]) -> FloatArray:
        """The statistic of each resample ``ordered[ranks[r]]`` (each row of ranks sorted).

        Only the columns the statistic needs are read, with numpy's arithmetic.
        """
        m = ranks.shape[1]
        if self.q is None:  # numpy.median: the mean of the middle one or two
            half = m // 2
            middle = ordered[ranks[:, half - 1 + m % 2 : half + 1]]
            med: FloatArray = np.mean(middle, axis=1)
            return med
        virtual = (m - 1) * (self.q / 100)  # numpy.percentile, method "linear"
        below = int(np.floor(virtual))
        gamma = float(virtual - below)
        a = ordered[ranks[:, below]]
        b = ordered[ranks[:, min(below + 1, m - 1)]]
        diff = b - a
        out: FloatArray = a + diff * gamma
        if gamma >= 0.5:
            out = b - diff * (1 - gamma)
        return out


median_rows = RowQuantile(None)
"""The median of each row (the statistic of a bootstrap over resamples on axis 1)."""

p95_rows = RowQuantile(95)
"""The 95th percentile of each row (linear interpolation, as ``numpy.percentile``)."""
