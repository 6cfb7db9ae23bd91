"""Symmetric distributions D over pairs of choice sets and Theorem 1 (SPEC §2.6, paper §6.1)."""

from __future__ import annotations

import itertools
import math
import random
from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import csmisspec_theory as cs

REALS = st.floats(-3, 3, allow_nan=False, allow_infinity=False).map(lambda x: round(x, 4))


# --------------------------------------------------------------------------------------------
# Random worlds: a universe of choices with features, a prior, and pairs of subsets that all
# contain the human's choice c0 (Theorem 1's condition: the same choice from every set).
# --------------------------------------------------------------------------------------------


@st.composite
def worlds(draw: st.DrawFn):
    n = draw(st.integers(2, 6))
    d = draw(st.integers(1, 3))
    k = draw(st.integers(1, 6))
    features = draw(hnp.arrays(np.float64, (n, d), elements=REALS))
    prior = cs.Prior(
        draw(hnp.arrays(np.float64, (k, d), elements=REALS)),
        draw(hnp.arrays(np.float64, (k,), elements=st.floats(0.1, 3.0))),
    )
    theta_star = draw(hnp.arrays(np.float64, (d,), elements=REALS))
    beta = draw(st.sampled_from([0.5, 1.0, 2.0, math.inf]))
    c0 = draw(st.integers(0, n - 1))
    subset = st.lists(st.booleans(), min_size=n, max_size=n).map(
        lambda mask: tuple(j for j in range(n) if mask[j] or j == c0)
    )
    pairs = draw(st.lists(st.tuples(subset, subset), min_size=1, max_size=8))
    weights = draw(st.lists(st.floats(0.01, 10.0), min_size=len(pairs), max_size=len(pairs)))
    return features, prior, theta_star, beta, c0, pairs, weights


def _measures(features, prior, theta_star, beta, c0):
    """Entropy change and regret of the pair ``(C_R, C_H) = (x, y)`` with human choice c0."""
    plan = cs.choice_planner(features)
    cache: dict[tuple[int, ...], cs.Belief] = {}

    def belief(s: tuple[int, ...]) -> cs.Belief:
        if s not in cache:
            cache[s] = cs.posterior(features[list(s)], s.index(c0), prior, beta)
        return cache[s]

    def delta_h(x, y) -> float:
        return cs.entropy_change(belief(y), belief(x))

    def regret(x, y) -> float:
        return cs.regret(belief(y), belief(x), theta_star, plan)

    return delta_h, regret


def _explainable(features, prior, beta, c0, pairs) -> bool:
    if not math.isinf(beta):
        return True
    r = features @ prior.thetas.T  # (n, K)
    for x, y in pairs:
        for s in (x, y):
            top = r[list(s)].max(axis=0)
            if not np.any(r[c0] >= top - 1e-9):
                return False
    return True


@given(worlds())
def test_expectation_of_antisymmetric_measures_is_exactly_zero(world) -> None:
    """Theorem 1, and its analogue for entropy change: exactly ``0.0``, not approximately."""
    features, prior, theta_star, beta, c0, pairs, weights = world
    if not _explainable(features, prior, beta, c0, pairs):
        beta = 1.0
    d = cs.SymmetricDistribution.closure(pairs, weights)
    delta_h, regret = _measures(features, prior, theta_star, beta, c0)
    assert d.expectation(delta_h) == 0.0
    assert d.expectation(regret) == 0.0


@given(worlds(), st.data())
def test_expectation_of_a_generic_antisymmetric_function_is_exactly_zero(world, data) -> None:
    """``f(x, y) = g(x) − g(y)`` for an arbitrary set function g (random table of floats)."""
    *_, pairs, weights = world
    sets = sorted({s for p in pairs for s in p})
    g = dict(
        zip(
            sets,
            data.draw(st.lists(st.floats(-1e6, 1e6), min_size=len(sets), max_size=len(sets))),
            strict=True,
        )
    )
    d = cs.SymmetricDistribution.closure(pairs, weights)
    assert d.expectation(lambda x, y: g[x] - g[y]) == 0.0


@given(worlds())
def test_closure_is_half_of_d0_plus_its_transpose(world) -> None:
    *_, pairs, weights = world
    d = cs.SymmetricDistribution.closure(pairs, weights)
    # Naive ½(D₀ + D₀ᵀ), merging repeated pairs.
    total = math.fsum(weights)
    table: dict[tuple, float] = {}
    for (x, y), w in zip(pairs, weights, strict=True):
        table[(x, y)] = table.get((x, y), 0.0) + 0.5 * w / total
        table[(y, x)] = table.get((y, x), 0.0) + 0.5 * w / total
    assert {tuple(p) for p in d.support} == set(table)
    for (x, y), want in table.items():
        assert math.isclose(d.probability(x, y), want, rel_tol=1e-12)
        assert d.probability(x, y) == d.probability(y, x)
    assert math.isclose(math.fsum(d.weights), 1.0, rel_tol=1e-12)


@given(worlds())
def test_expectation_equals_the_weighted_average(world) -> None:
    """For measures that are not anti-symmetric, the expectation is the plain weighted sum."""
    *_, pairs, weights = world
    d = cs.SymmetricDistribution.closure(pairs, weights)

    def f(x, y) -> float:
        return len(x) + 2.0 * sum(y)

    want = math.fsum(w * f(x, y) for (x, y), w in zip(d.support, d.weights, strict=True))
    assert math.isclose(d.expectation(f), want, rel_tol=1e-12, abs_tol=1e-12)


def test_a1_a2_mixture_has_exactly_zero_expected_regret() -> None:
    """Claim C3 on a small finite world: every A1 pair and its swap (an A2 pair), uniform."""
    rng = np.random.default_rng(3)
    features = rng.normal(size=(5, 2))
    prior = cs.Prior(rng.normal(size=(7, 2)))
    theta_star = np.array([0.7, -0.4])
    v = dict(enumerate((features @ theta_star).tolist()))
    subsets = [
        tuple(j for j in range(5) if mask[j])
        for mask in itertools.product([0, 1], repeat=5)
        if any(mask)
    ]
    # The theorem needs one human choice for every set: keep the A1 pairs holding the
    # universe's optimum c*, which the optimal human then picks from both sets.
    c_star = max(v, key=v.__getitem__)
    a1 = []
    for r, h in itertools.product(subsets, repeat=2):
        c = cs.classify(r, h, v)
        if c.code.name == "A1" and c.human_choice == c_star:
            a1.append((r, h))
            swapped = cs.classify(h, r, v)
            assert (swapped.code.name, swapped.human_choice) == ("A2", c_star)
    assert len(a1) > 20
    delta_h, regret = _measures(features, prior, theta_star, 1.0, c_star)
    d = cs.SymmetricDistribution.closure(a1)
    assert d.expectation(regret) == 0.0
    assert d.expectation(delta_h) == 0.0
    # Over A1 alone the expected entropy change is not zero (the mixture is what cancels).
    only_a1 = math.fsum(delta_h(r, h) for r, h in a1) / len(a1)
    assert only_a1 != 0.0


# --------------------------------------------------------------------------------------------
# Building from explicit weights.
# --------------------------------------------------------------------------------------------


def test_symmetric_table_is_accepted_and_normalised() -> None:
    x, y, z = ("a",), ("a", "b"), ("a", "c")
    d = cs.SymmetricDistribution([(x, y), (y, x), (z, z)], [2.0, 2.0, 4.0])
    assert d.weights.tolist() == [0.25, 0.25, 0.5]
    assert d.probability(x, y) == 0.25
    assert d.probability(z, z) == 0.5
    assert d.probability(x, z) == 0.0
    assert len(d) == 3
    assert d.support == ((x, y), (y, x), (z, z))


def test_uniform_weights_by_default() -> None:
    d = cs.SymmetricDistribution([(("a",), ("b",)), (("b",), ("a",))])
    assert d.weights.tolist() == [0.5, 0.5]


def test_non_symmetric_table_is_rejected() -> None:
    x, y = ("a",), ("a", "b")
    with pytest.raises(cs.InvalidArgumentError, match="symmetr"):
        cs.SymmetricDistribution([(x, y), (y, x)], [1.0, 2.0])
    with pytest.raises(cs.InvalidArgumentError, match="symmetr"):
        cs.SymmetricDistribution([(x, y)])  # the swap is missing
    with pytest.raises(ValueError, match="symmetr"):
        cs.SymmetricDistribution([(x, y), (y, x)], [1.0, 1.0 + 1e-9])


def test_zero_weight_pair_needs_no_swap() -> None:
    x, y = ("a",), ("a", "b")
    d = cs.SymmetricDistribution([(x, y), (y, y)], [0.0, 1.0])
    assert d.probability(x, y) == 0.0
    assert d.expectation(lambda p, q: 1.0 / 0.0 if p == x else 2.0) == 2.0


def test_sets_are_compared_as_sets() -> None:
    """(a, b) and (b, a) are one set: a table listing the swap in another order is symmetric."""
    d = cs.SymmetricDistribution([(("a", "b"), ("c",)), (("c",), ("b", "a"))])
    assert d.probability(("b", "a"), ("c",)) == 0.5


# --------------------------------------------------------------------------------------------
# Sampling.
# --------------------------------------------------------------------------------------------


def _three_pair_distribution() -> cs.SymmetricDistribution:
    x, y, z = (1,), (1, 2), (1, 3)
    return cs.SymmetricDistribution([(x, y), (y, x), (z, z), (x, z), (z, x)], [1, 1, 4, 2, 2])


def test_sampling_with_a_seeded_rng_is_deterministic() -> None:
    d = _three_pair_distribution()
    a = d.sample(np.random.default_rng(11), 500)
    b = d.sample(np.random.default_rng(11), 500)
    assert a == b
    assert d.sample(np.random.default_rng(11), 0) == []
    assert all(p in d.support for p in a)


def test_sample_frequencies_approach_the_weights() -> None:
    """Fixed seed, 40 000 draws: each frequency within 0.01 (≈ 4 standard deviations)."""
    d = _three_pair_distribution()
    n = 40_000
    counts = Counter(d.sample(np.random.default_rng(12345), n))
    for pair, w in zip(d.support, d.weights, strict=True):
        assert abs(counts[pair] / n - w) < 0.01, (pair, counts[pair] / n, w)


def _global_state() -> np.ndarray:
    """numpy's legacy global generator state, to check that nothing touched it."""
    return np.random.get_state()[1].copy()  # noqa: NPY002


def test_sampling_uses_only_the_rng_passed() -> None:
    d = _three_pair_distribution()
    np_state = _global_state()
    py_state = random.getstate()
    d.sample(np.random.default_rng(1), 100)
    assert np.array_equal(_global_state(), np_state)
    assert random.getstate() == py_state


# --------------------------------------------------------------------------------------------
# Symmetrising a sampler.
# --------------------------------------------------------------------------------------------


def test_symmetrized_sampler_gives_both_orientations_with_frequency_one_half() -> None:
    x, y = ("a",), ("a", "b")
    s = cs.symmetrized(lambda rng: (x, y))
    n = 20_000
    draws = [s(np.random.default_rng(99)) for _ in range(3)]
    assert len(set(draws)) == 1  # a fresh generator with the same seed: the same draw
    rng = np.random.default_rng(2024)
    counts = Counter(s(rng) for _ in range(n))
    assert set(counts) == {(x, y), (y, x)}
    assert abs(counts[(y, x)] / n - 0.5) < 0.015


def test_symmetrized_sampler_is_symmetric_for_a_non_symmetric_base() -> None:
    """Base D₀ puts ¾ on (x, y) and ¼ on (y, y); the result puts ⅜ on (x, y) and (y, x)."""
    x, y = ("a",), ("a", "b")

    def base(rng: np.random.Generator):
        return (x, y) if rng.random() < 0.75 else (y, y)

    s = cs.symmetrized(base)
    rng = np.random.default_rng(5)
    n = 40_000
    counts = Counter(s(rng) for _ in range(n))
    assert abs(counts[(x, y)] / n - 0.375) < 0.015
    assert abs(counts[(y, x)] / n - 0.375) < 0.015
    assert abs(counts[(y, y)] / n - 0.25) < 0.015


def test_symmetrized_uses_only_the_rng_passed() -> None:
    seen = []

    def base(rng: np.random.Generator):
        seen.append(rng)
        return (rng.integers(10),), (rng.integers(10),)

    s = cs.symmetrized(base)
    np_state = _global_state()
    py_state = random.getstate()
    rng = np.random.default_rng(8)
    first = [s(rng) for _ in range(50)]
    assert all(r is rng for r in seen)
    assert np.array_equal(_global_state(), np_state)
    assert random.getstate() == py_state
    rng2 = np.random.default_rng(8)
    assert [s(rng2) for _ in range(50)] == first


def test_swap_listed_in_another_element_order_still_gives_zero_for_antisymmetric_f() -> None:
    """The table is accepted as symmetric because ``(2, 1)`` and ``(1, 2)`` are one set, so the
    expectation must treat it as such: ``f(x, y) = x[0] − y[0]`` satisfies
    ``f(y, x) == −f(x, y)`` exactly, yet the stored swap ``((3,), (2, 1))`` is not the literal
    swap of ``((1, 2), (3,))`` and the expectation comes out as ½((1 − 3) + (3 − 2)) = −½.

    Order matters to the package's own measures (tie-breaking in the classifier and planner,
    summation order in the posterior), so the same happens with regret.
    """
    d = cs.SymmetricDistribution([((1, 2), (3,)), ((3,), (2, 1))])
    assert d.expectation(lambda x, y: float(x[0] - y[0])) == 0.0


def test_huge_finite_weights_are_normalised_not_nan() -> None:
    """``1e308`` is a valid weight; averaging a pair's weight with its swap's must not overflow
    to ``inf`` (and the normalised weights to NaN)."""
    pairs = [(("a",), ("b",)), (("b",), ("a",))]
    d = cs.SymmetricDistribution(pairs, [1e308, 1e308])
    assert d.weights.tolist() == [0.5, 0.5]
    d = cs.SymmetricDistribution.closure(pairs, [1.7e308, 1.7e308])
    assert d.weights.tolist() == [0.5, 0.5]
