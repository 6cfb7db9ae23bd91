"""The bootstrap's order statistics: counted from ranks, the same numbers as numpy's."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.core import statistics
from csmisspec_theory.core.statistics import (
    RowQuantile,
    _order_statistics,
    bootstrap_statistics,
    median_rows,
    p95_rows,
)

samples = st.lists(
    st.one_of(st.sampled_from([0.0, -0.0, 1.0, -2.5]), st.floats(-1e6, 1e6)),
    min_size=1,
    max_size=300,
)
stats = st.sampled_from([median_rows, p95_rows, RowQuantile(2.5), RowQuantile(97.5),
                         RowQuantile(0), RowQuantile(100), RowQuantile(50)])  # fmt: skip


@given(x=samples, stat=stats, seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40))
def test_rank_path_is_bit_identical_to_numpy_on_the_resamples(
    x: list[float], stat: RowQuantile, seed: int, n: int
) -> None:
    """The fast path gives numpy.median / numpy.percentile of ``x[idx]``, bit for bit."""
    a = np.array(x)
    fast = bootstrap_statistics(a, stat, np.random.default_rng(seed), n)
    g = np.random.default_rng(seed)
    idx = g.integers(0, a.size, size=(n, a.size))  # the documented resamples, int64 draws
    direct = np.median(a[idx], axis=1) if stat.q is None else np.percentile(a[idx], stat.q, axis=1)
    np.testing.assert_array_equal(fast, direct)
    # Both paths leave the generator in the same state.
    h = np.random.default_rng(seed)
    bootstrap_statistics(a, stat, h, n)
    assert h.random() == g.random()


def test_generic_statistics_still_see_the_resamples() -> None:
    x = np.array([1.0, 2.0, 3.0])
    means = bootstrap_statistics(x, lambda a: a.mean(axis=1), np.random.default_rng(0), 5)
    idx = np.random.default_rng(0).integers(0, 3, size=(5, 3))
    np.testing.assert_array_equal(means, x[idx].mean(axis=1))


def test_median_by_hand() -> None:
    """The median of two values is their mean; of three, the middle one."""
    assert median_rows(np.array([[1.0, 4.0], [3.0, 3.0]])).tolist() == [2.5, 3.0]
    assert median_rows(np.array([[5.0, 1.0, 2.0]])).tolist() == [2.0]


@given(
    m=st.integers(1, 700),
    rows=st.integers(1, 20),
    seed=st.integers(0, 2**32 - 1),
    data=st.data(),
)
def test_counted_order_statistics_are_the_sorted_columns(
    m: int, rows: int, seed: int, data: st.DataObject
) -> None:
    """Counting finds the k-th smallest of each row: the k-th column of the sorted rows."""
    ranks = np.random.default_rng(seed).integers(0, m, size=(rows, m), dtype=np.int32)
    kth = tuple(data.draw(st.lists(st.integers(0, m - 1), min_size=1, max_size=3)))
    got = _order_statistics(ranks, kth)
    np.testing.assert_array_equal(got, np.sort(ranks, axis=1)[:, list(kth)])


def test_blocks_of_draws_are_the_one_draw(monkeypatch: pytest.MonkeyPatch) -> None:
    """Resamples drawn in many small blocks are the rows of one ``(n, m)`` draw."""
    monkeypatch.setattr(statistics, "_BLOCK_ELEMENTS", 7)  # 2 rows of 3 values per block
    x = np.array([2.0, -1.0, 2.0])
    got = bootstrap_statistics(x, p95_rows, np.random.default_rng(1), 9)
    idx = np.random.default_rng(1).integers(0, 3, size=(9, 3))
    np.testing.assert_array_equal(got, np.percentile(x[idx], 95, axis=1))
