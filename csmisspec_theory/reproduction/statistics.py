"""Statistics of the reproduction's tables and claims: summaries and bootstrap intervals."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

__all__ = [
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

    Examples:
        >>> g = np.random.default_rng(0)
        >>> bootstrap_statistics(np.array([1.0, 2.0]), median_rows, g, 3).shape
        (3,)
    """
    size = max(int(x.size), 1)
    block = max(1, _BLOCK_ELEMENTS // size)
    parts = []
    for lo in range(0, n, block):
        idx = rng.integers(0, x.size, size=(min(block, n - lo), x.size))
        parts.append(stat(x[idx]))
    return np.concatenate(parts) if parts else np.zeros(0)


_BLOCK_ELEMENTS = 2**21
"""Resampled values held at once by a bootstrap (16 MiB of float64)."""


def median_rows(a: FloatArray) -> FloatArray:
    """The median of each row (the statistic of a bootstrap over resamples on axis 1)."""
    out: FloatArray = np.median(a, axis=1)
    return out


def p95_rows(a: FloatArray) -> FloatArray:
    """The 95th percentile of each row."""
    out: FloatArray = np.percentile(a, 95, axis=1)
    return out
