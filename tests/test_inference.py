"""Boltzmann-rational (RRiC) inference (SPEC §2.3–2.4, paper Eq. 1–2).

Values are checked against hand derivations and against a naive oracle written here with
Python floats and ``math.exp`` (fine for the small rewards it is used on); the laws of the
posterior (normalisation, β = 0, shift invariance, duplication, the β → ∞ limit, overflow
safety, batched = single to the last bit) are hypothesis properties.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import csmisspec_theory as cs

# --------------------------------------------------------------------------------------------
# Naive oracles.
# --------------------------------------------------------------------------------------------


def _dot(a, b) -> float:
    return sum(float(x) * float(y) for x, y in zip(a, b, strict=True))


def _oracle_likelihood(features, chosen: int, theta, beta: float) -> float:
    """``P(c | θ, C)`` of Eq. 1, with Python floats; β = inf is the argmax limit."""
    r = [_dot(theta, phi) for phi in features]
    if math.isinf(beta):
        top = max(r)
        maximisers = [j for j, x in enumerate(r) if x >= top - 1e-9]
        return 1.0 / len(maximisers) if chosen in maximisers else 0.0
    return math.exp(beta * r[chosen]) / sum(math.exp(beta * x) for x in r)


def _oracle_posterior(features, chosen: int, thetas, weights, beta: float) -> list[float]:
    """Eq. 2: ``B(θ_k | c, C) ∝ P(c | θ_k, C) p_k``."""
    unnorm = [
        _oracle_likelihood(features, chosen, th, beta) * float(w)
        for th, w in zip(thetas, weights, strict=True)
    ]
    total = sum(unnorm)
    return [u / total for u in unnorm]


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


# --------------------------------------------------------------------------------------------
# Strategies.
# --------------------------------------------------------------------------------------------


@st.composite
def problems(
    draw: st.DrawFn,
    *,
    value: float = 3.0,
    max_n: int = 6,
    max_k: int = 8,
    integers: bool = False,
) -> tuple[np.ndarray, int, cs.Prior]:
    """A choice set's features ``(n, d)``, a chosen index and a prior, all finite."""
    n = draw(st.integers(1, max_n))
    d = draw(st.integers(1, 3))
    k = draw(st.integers(1, max_k))
    elems = st.integers(-3, 3).map(float) if integers else _reals(value)
    features = draw(hnp.arrays(np.float64, (n, d), elements=elems))
    thetas = draw(hnp.arrays(np.float64, (k, d), elements=elems))
    weights = draw(
        hnp.arrays(np.float64, (k,), elements=st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.25]))
    )
    if weights.sum() == 0:
        weights[draw(st.integers(0, k - 1))] = 1.0
    chosen = draw(st.integers(0, n - 1))
    return features, chosen, cs.Prior(thetas, weights)


def _reals(value: float) -> st.SearchStrategy[float]:
    """Finite floats in ``[-value, value]`` rounded to 4 decimals: no products underflow (benign
    underflow is covered separately, in the ``underflow`` tests below)."""
    return st.floats(-value, value, allow_nan=False, allow_infinity=False).map(
        lambda x: round(x, 4)
    )


FINITE_BETAS = st.sampled_from([0.0, 0.1, 0.5, 1.0, 2.0, 7.5])


# --------------------------------------------------------------------------------------------
# Hand-derived values.
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", [0.25, 0.5, 1.0, 2.0, 10.0])
def test_two_options_one_dimensional_posterior_is_sigmoid_beta(beta: float) -> None:
    """θ ∈ {1, −1}, φ ∈ {0, 1}, the second chosen: ``P(c|1) = σ(β)``, ``P(c|−1) = σ(−β)``.

    ``σ(β) + σ(−β) = 1``, so the posterior is ``(σ(β), σ(−β))``.
    """
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[1.0], [-1.0]]), beta)
    np.testing.assert_allclose(b.probs, [_sigmoid(beta), _sigmoid(-beta)], rtol=0, atol=1e-15)
    b0 = cs.posterior([[0.0], [1.0]], 0, cs.Prior([[1.0], [-1.0]]), beta)
    np.testing.assert_allclose(b0.probs, [_sigmoid(-beta), _sigmoid(beta)], rtol=0, atol=1e-15)


def test_two_options_with_a_non_uniform_prior() -> None:
    """Weights (1, 3): ``B(1) = σ(β) / (σ(β) + 3 σ(−β))``; at β = ln 3 that is exactly ½."""
    beta = math.log(3.0)
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[1.0], [-1.0]], [1.0, 3.0]), beta)
    np.testing.assert_allclose(b.probs, [0.5, 0.5], rtol=0, atol=1e-15)


def test_middle_of_three_options_is_uninformative() -> None:
    """φ ∈ {0, 1, 2}, the middle chosen: ``e/(1+e+e²)`` under both θ = 1 and θ = −1."""
    b = cs.posterior([[0.0], [1.0], [2.0]], 1, cs.Prior([[1.0], [-1.0]]), 1.0)
    np.testing.assert_allclose(b.probs, [0.5, 0.5], rtol=0, atol=1e-15)


def test_three_parameters_hand_value() -> None:
    """θ ∈ {2, 0, −1}, φ ∈ {0, 1}, φ = 1 chosen, β = 1: likelihoods σ(2), ½, σ(−1)."""
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[2.0], [0.0], [-1.0]]), 1.0)
    lik = [_sigmoid(2.0), 0.5, _sigmoid(-1.0)]
    np.testing.assert_allclose(b.probs, [x / sum(lik) for x in lik], rtol=1e-14, atol=0)


@given(problems(), FINITE_BETAS)
def test_posterior_matches_naive_oracle(problem, beta: float) -> None:
    features, chosen, prior = problem
    b = cs.posterior(features, chosen, prior, beta)
    want = _oracle_posterior(features, chosen, prior.thetas, prior.weights, beta)
    np.testing.assert_allclose(b.probs, want, rtol=1e-11, atol=1e-14)


# --------------------------------------------------------------------------------------------
# Laws of the posterior.
# --------------------------------------------------------------------------------------------


@given(problems(value=50.0), st.one_of(st.just(0.0), st.floats(1e-3, 100)))
def test_posterior_is_normalised(problem, beta: float) -> None:
    features, chosen, prior = problem
    probs = cs.posterior(features, chosen, prior, beta).probs
    assert probs.shape == (prior.k,)
    assert np.all(probs >= 0)
    assert math.isclose(math.fsum(probs.tolist()), 1.0, rel_tol=0, abs_tol=1e-12)
    assert np.all(probs[prior.weights == 0] == 0)


@given(problems())
def test_beta_zero_gives_the_prior_exactly(problem) -> None:
    features, chosen, prior = problem
    assert np.array_equal(cs.posterior(features, chosen, prior, 0.0).probs, prior.weights)


@given(
    problems(),
    FINITE_BETAS,
    hnp.arrays(np.float64, (3,), elements=_reals(5.0)),
)
def test_shifting_every_feature_row_by_a_constant_changes_nothing(problem, beta, u) -> None:
    """``φ'(c) = φ(c) + u`` shifts every reward of the set by ``θ·u``, the same for all c."""
    features, chosen, prior = problem
    u = u[: features.shape[1]]
    a = cs.posterior(features, chosen, prior, beta).probs
    b = cs.posterior(features + u[None, :], chosen, prior, beta).probs
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)


@given(
    problems(),
    FINITE_BETAS,
    _reals(10.0),
    st.data(),
)
def test_a_constant_feature_column_changes_nothing(problem, beta, const, data) -> None:
    """A feature column equal to ``const`` on every row adds ``θ_{k,d+1}·const`` to every reward
    of the set under ``θ_k``: a per-θ constant shift, whatever the extra θ coordinates are."""
    features, chosen, prior = problem
    extra = data.draw(hnp.arrays(np.float64, (prior.k, 1), elements=_reals(3.0)))
    wide = cs.Prior(np.hstack([prior.thetas, extra]), prior.weights)
    f_wide = np.hstack([features, np.full((features.shape[0], 1), const)])
    a = cs.posterior(features, chosen, prior, beta).probs
    b = cs.posterior(f_wide, chosen, wide, beta).probs
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)


@given(problems(), st.sampled_from([0.1, 0.5, 1.0, 2.0, 7.5]), st.data())
def test_duplicating_an_unchosen_element_lowers_the_chosen_likelihood(problem, beta, data):
    """``P(c | θ, C + [φ_u]) = e^{βr_c} / (Z + e^{βr_u}) < P(c | θ, C)``.

    The likelihood is read off a two-point prior ``{θ, 0}``: under ``θ = 0`` every element has
    likelihood ``1/n`` exactly, so ``P(c | θ, C) = (B(θ) / B(0)) / n`` for uniform weights.
    """
    features, chosen, prior = problem
    n, d = features.shape
    theta = prior.thetas[0]
    dup = data.draw(st.integers(0, n - 1).filter(lambda j: j != chosen) if n > 1 else st.just(0))
    ref = cs.Prior(np.vstack([theta, np.zeros(d)]))

    def likelihood(f: np.ndarray) -> float:
        b = cs.posterior(f, chosen, ref, beta).probs
        return float(b[0] / b[1]) / f.shape[0]

    dup_row = features[dup]  # when n == 1, dup == chosen == 0: an unchosen copy of it
    duplicated = np.vstack([features, dup_row])
    before, after = likelihood(features), likelihood(duplicated)
    # after / before = Z / (Z + e^{β r_u}) < 1; strictly visible unless e^{β r_u} ≪ ε·Z.
    r = [beta * _dot(theta, phi) for phi in features]
    share = math.exp(beta * _dot(theta, dup_row) - max(r)) / sum(math.exp(x - max(r)) for x in r)
    assert math.isclose(after / before, 1.0 / (1.0 + share), rel_tol=1e-11)
    if share > 1e-9:
        assert after < before
    else:
        assert after <= before * (1 + 1e-12)
    # And both agree with Eq. 1 computed naively.
    assert math.isclose(before, _oracle_likelihood(features, chosen, theta, beta), rel_tol=1e-11)
    assert math.isclose(after, _oracle_likelihood(duplicated, chosen, theta, beta), rel_tol=1e-11)


def test_rows_with_equal_features_count_separately() -> None:
    """Two copies of the unchosen option double its weight in the normaliser (SPEC §2.3)."""
    prior = cs.Prior([[1.0], [-1.0]])
    b = cs.posterior([[0.0], [1.0], [1.0]], 0, prior, 1.0)
    lik = [1 / (1 + 2 * math.e), 1 / (1 + 2 / math.e)]
    np.testing.assert_allclose(b.probs, [x / sum(lik) for x in lik], rtol=1e-14, atol=0)


@st.composite
def explainable_problems(draw: st.DrawFn) -> tuple[np.ndarray, int, cs.Prior]:
    """Integer rewards (gaps ≥ 1 or exactly 0), with the chosen element a maximiser of the
    reward of some parameter with prior mass: the β = ∞ observation is possible."""
    features, _, prior = draw(problems(integers=True))
    supported = np.flatnonzero(prior.weights > 0)
    k = int(draw(st.sampled_from(supported.tolist())))
    rewards = features @ prior.thetas[k]
    chosen = int(draw(st.sampled_from(np.flatnonzero(rewards == rewards.max()).tolist())))
    return features, chosen, prior


@given(explainable_problems())
def test_beta_to_infinity_converges_to_the_argmax_limit(problem) -> None:
    features, chosen, prior = problem
    limit = cs.posterior(features, chosen, prior, math.inf).probs
    want = _oracle_posterior(features, chosen, prior.thetas, prior.weights, math.inf)
    np.testing.assert_allclose(limit, want, rtol=1e-14, atol=0)
    errors = [
        np.abs(cs.posterior(features, chosen, prior, beta).probs - limit).max()
        for beta in (1.0, 10.0, 100.0, 1e4)
    ]
    assert errors[-1] < 1e-12
    assert errors[-2] < 1e-12
    assert errors[2] <= errors[0] + 1e-12


@given(
    explainable_problems(),
    st.sampled_from([1e3, 1e5, 1e6]),
    st.sampled_from([2.0**10, 2.0**17]),
)
def test_huge_beta_and_huge_rewards_equal_the_limit(problem, beta, scale) -> None:
    """``β·reward`` up to ``~1e12``: log-sum-exp neither overflows nor produces NaN.

    Features are scaled by a power of two, so integer ties stay exact ties and every other gap
    is at least ``scale``: the finite-β posterior equals the argmax limit to rounding.
    """
    features, chosen, prior = problem
    big = features * scale  # |reward| ≤ 27·2^17 ≈ 3.5e6
    b = cs.posterior(big, chosen, prior, beta).probs
    assert np.all(np.isfinite(b))
    limit = cs.posterior(big, chosen, prior, math.inf).probs
    np.testing.assert_allclose(b, limit, rtol=0, atol=1e-12)


@given(
    problems(value=1e6),
    # No subnormal β here: see test_underflow_tiny_beta_is_not_reported_as_overflow.
    st.one_of(st.just(0.0), st.floats(1e-3, 1e6), st.sampled_from([1e6, 1e5, 1.0])),
)
def test_no_overflow_or_nan_for_large_beta_and_rewards(problem, beta) -> None:
    features, chosen, prior = problem
    thetas = np.clip(prior.thetas, -1.0, 1.0)  # |θ·φ| ≤ 3e6
    prior = cs.Prior(thetas, prior.weights)
    probs = cs.posterior(features, chosen, prior, beta).probs
    assert np.all(np.isfinite(probs))
    assert np.all(probs >= 0)
    assert math.isclose(math.fsum(probs.tolist()), 1.0, abs_tol=1e-12)


# --------------------------------------------------------------------------------------------
# β = ∞.
# --------------------------------------------------------------------------------------------


def test_beta_inf_ties_give_one_over_m() -> None:
    """θ = 1: the chosen element is one of 3 tied maximisers (likelihood ⅓); θ = −1: the unique
    maximiser (likelihood 1). Posterior ∝ (⅓, 1) = (¼, ¾)."""
    features = [[2.0], [2.0], [2.0], [-1.0]]
    b = cs.posterior(features, 3, cs.Prior([[1.0], [-1.0]]), math.inf)
    assert b.probs.tolist() == [0.0, 1.0]
    b = cs.posterior(features, 1, cs.Prior([[1.0], [-1.0]]), math.inf)
    assert b.probs.tolist() == [1.0, 0.0]
    b = cs.posterior([[2.0], [2.0], [2.0], [5.0]], 1, cs.Prior([[0.0], [-1.0]]), math.inf)
    # θ = 0: all four tie (¼); θ = −1: the three 2.0s tie (⅓).
    np.testing.assert_allclose(b.probs, [0.25 / (0.25 + 1 / 3), (1 / 3) / (0.25 + 1 / 3)])


def test_beta_inf_tie_tolerance_is_1e_9() -> None:
    prior = cs.Prior([[1.0]])
    near = cs.posterior([[1.0], [1.0 + 5e-10], [0.0]], 0, cs.Prior([[1.0], [-1.0]]), math.inf)
    # θ = 1: elements 0 and 1 tie within 1e-9 (½); θ = −1: element 0 is not a maximiser.
    assert near.probs.tolist() == [1.0, 0.0]
    with pytest.raises(cs.ImpossibleObservationError):
        cs.posterior([[1.0], [1.0 + 2e-9]], 0, prior, math.inf)
    tie = cs.posterior([[1.0], [1.0 + 5e-10], [1.0]], 0, cs.Prior([[1.0], [0.0]]), math.inf)
    np.testing.assert_allclose(tie.probs, [0.5, 0.5])  # 1/3 under both parameters


def test_beta_inf_impossible_observation_raises() -> None:
    with pytest.raises(cs.ImpossibleObservationError, match="impossible"):
        cs.posterior([[0.0], [1.0]], 0, cs.Prior([[1.0], [2.0]]), math.inf)


def test_beta_inf_only_parameters_with_prior_mass_count() -> None:
    """θ = −1 would explain the choice, but it has zero prior weight."""
    prior = cs.Prior([[1.0], [-1.0]], [1.0, 0.0])
    with pytest.raises(cs.ImpossibleObservationError):
        cs.posterior([[0.0], [1.0]], 0, prior, math.inf)
    assert isinstance(cs.ImpossibleObservationError("x"), ValueError)


# --------------------------------------------------------------------------------------------
# Prior weights.
# --------------------------------------------------------------------------------------------


def test_prior_weights_are_normalised_and_zero_weights_allowed() -> None:
    p = cs.Prior([[1.0], [0.0], [-1.0]], [2.0, 0.0, 6.0])
    assert p.weights.tolist() == [0.25, 0.0, 0.75]
    assert (p.k, p.dim, len(p)) == (3, 1, 3)
    assert np.array_equal(cs.Prior([[1.0], [2.0]]).weights, [0.5, 0.5])


@given(problems(), FINITE_BETAS)
def test_zero_weight_points_get_zero_mass_and_do_not_affect_the_others(problem, beta) -> None:
    features, chosen, prior = problem
    keep = prior.weights > 0
    full = cs.posterior(features, chosen, prior, beta).probs
    reduced = cs.posterior(
        features, chosen, cs.Prior(prior.thetas[keep], prior.weights[keep]), beta
    ).probs
    assert np.all(full[~keep] == 0)
    np.testing.assert_allclose(full[keep], reduced, rtol=1e-13, atol=1e-15)


def test_prior_arrays_are_read_only_copies() -> None:
    thetas = np.array([[1.0], [2.0]])
    p = cs.Prior(thetas, np.array([1.0, 1.0]))
    thetas[0, 0] = 99.0
    assert p.thetas[0, 0] == 1.0
    with pytest.raises(ValueError, match="read-only"):
        p.thetas[0, 0] = 5.0


# --------------------------------------------------------------------------------------------
# Batched = single, to the last bit.
# --------------------------------------------------------------------------------------------


@st.composite
def batches(draw: st.DrawFn):
    n = draw(st.integers(1, 7))
    d = draw(st.integers(1, 3))
    k = draw(st.integers(1, 9))
    elems = _reals(4.0)
    features = draw(hnp.arrays(np.float64, (n, d), elements=elems))
    thetas = draw(hnp.arrays(np.float64, (k, d), elements=elems))
    weights = draw(hnp.arrays(np.float64, (k,), elements=st.floats(0.1, 5.0)))
    n_cases = draw(st.integers(1, 12))
    masks, chosen = [], []
    for _ in range(n_cases):
        mask = draw(st.lists(st.booleans(), min_size=n, max_size=n))
        c = draw(st.integers(0, n - 1))
        mask[c] = True
        masks.append(mask)
        chosen.append(c)
    beta = draw(st.sampled_from([0.0, 0.3, 1.0, 4.0, 1e3]))
    return features, np.array(masks), np.array(chosen), cs.Prior(thetas, weights), beta


def _single(features, mask, c, prior, beta) -> np.ndarray:
    rows = np.flatnonzero(mask)
    return cs.posterior(features[rows], int(np.flatnonzero(rows == c)[0]), prior, beta).probs


@given(batches(), st.data())
def test_batch_equals_single_bitwise_in_any_composition_and_order(batch, data) -> None:
    features, masks, chosen, prior, beta = batch
    # β = 1e3 makes subnormal probabilities; their (benign) underflow is exposed by the
    # underflow tests below, and is not what this property is about.
    with np.errstate(under="ignore"):
        _check_batch_bitwise(features, masks, chosen, prior, beta, data)


def _check_batch_bitwise(features, masks, chosen, prior, beta, data) -> None:
    out = cs.posterior_batch(features, masks, chosen, prior, beta)
    assert out.probs.shape == (len(chosen), prior.k)
    assert len(out) == len(chosen)
    for p in range(len(chosen)):
        assert np.array_equal(out.probs[p], _single(features, masks[p], chosen[p], prior, beta))
    order = data.draw(st.permutations(range(len(chosen))))
    sub = data.draw(st.lists(st.sampled_from(order), min_size=1))  # with repeats
    for picks in (list(order), sub):
        again = cs.posterior_batch(features, masks[picks], chosen[picks], prior, beta)
        assert np.array_equal(again.probs, out.probs[picks])


@given(batches())
def test_batch_entropies_and_means_equal_single_bitwise(batch) -> None:
    features, masks, chosen, prior, beta = batch
    beta = min(beta, 4.0)  # no subnormal probabilities (see the underflow tests)
    out = cs.posterior_batch(features, masks, chosen, prior, beta)
    entropies, means = out.entropies(), out.means()
    for p, belief in enumerate(out):
        assert entropies[p] == belief.entropy()
        assert np.array_equal(means[p], belief.mean())


def test_batch_equals_single_bitwise_at_beta_inf() -> None:
    features = np.array([[0.0, 1.0], [1.0, 0.0], [1.0, 0.0], [0.5, 0.5]])
    prior = cs.Prior(cs.circle_prior(8).thetas[:, [0, 2]])  # (cos φ_k, sin φ_k)
    masks = np.array([[1, 1, 1, 1], [1, 0, 1, 1], [0, 1, 1, 0], [1, 1, 0, 1]], dtype=bool)
    chosen = np.array([0, 2, 1, 3])
    out = cs.posterior_batch(features, masks, chosen, prior, math.inf)
    for p in range(4):
        assert np.array_equal(out.probs[p], _single(features, masks[p], chosen[p], prior, math.inf))


def test_batch_equals_single_bitwise_across_chunks() -> None:
    """Large enough that the batch is processed in several memory-bounded chunks."""
    rng = np.random.default_rng(7)
    n, k, cases = 150, 300, 200
    features = rng.normal(size=(n, 3)) * 10
    prior = cs.Prior(rng.normal(size=(k, 3)), rng.random(k) + 0.1)
    masks = rng.random((cases, n)) < 0.3
    chosen = np.array([rng.choice(np.flatnonzero(m)) if m.any() else 0 for m in masks])
    masks[np.arange(cases), chosen] = True
    out = cs.posterior_batch(features, masks, chosen, prior, 1.3)
    for p in range(0, cases, 7):
        assert np.array_equal(out.probs[p], _single(features, masks[p], chosen[p], prior, 1.3))
    rev = cs.posterior_batch(features, masks[::-1], chosen[::-1], prior, 1.3)
    assert np.array_equal(rev.probs, out.probs[::-1])


def test_empty_batch() -> None:
    prior = cs.Prior([[1.0]])
    out = cs.posterior_batch([[1.0]], np.zeros((0, 1), dtype=bool), np.zeros(0, int), prior)
    assert out.probs.shape == (0, 1)


# --------------------------------------------------------------------------------------------
# Entropy and mean.
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [1, 2, 3, 7, 72, 1000])
def test_entropy_of_uniform_is_ln_k_nats(k: int) -> None:
    b = cs.posterior([[0.0]], 0, cs.Prior(np.arange(k, dtype=float)[:, None]), 1.0)
    assert math.isclose(b.entropy(), math.log(k), rel_tol=1e-12, abs_tol=1e-15)


def test_entropy_of_a_point_mass_is_zero() -> None:
    prior = cs.Prior([[1.0], [2.0], [3.0]], [0.0, 1.0, 0.0])
    b = cs.posterior([[0.0], [1.0]], 1, prior, 2.0)
    assert b.probs.tolist() == [0.0, 1.0, 0.0]
    assert b.entropy() == 0.0


def test_entropy_uses_zero_log_zero_equals_zero() -> None:
    b = cs.Belief(np.array([0.0, 0.5, 0.0, 0.5]), np.zeros((4, 1)))
    assert math.isclose(b.entropy(), math.log(2.0), rel_tol=1e-15)
    b = cs.Belief(np.array([0.25, 0.0, 0.75]), np.zeros((3, 1)))
    want = -(0.25 * math.log(0.25) + 0.75 * math.log(0.75))
    assert math.isclose(b.entropy(), want, rel_tol=1e-15)


@given(problems(), FINITE_BETAS)
def test_entropy_and_mean_match_their_definitions(problem, beta) -> None:
    features, chosen, prior = problem
    b = cs.posterior(features, chosen, prior, beta)
    p = b.probs.tolist()
    want_h = -math.fsum(x * math.log(x) for x in p if x > 0)
    assert math.isclose(b.entropy(), want_h, rel_tol=1e-12, abs_tol=1e-14)
    assert 0.0 <= b.entropy() <= math.log(prior.k) + 1e-12
    want_mean = [
        math.fsum(pk * th[j] for pk, th in zip(p, prior.thetas, strict=True))
        for j in range(prior.dim)
    ]
    np.testing.assert_allclose(b.mean(), want_mean, rtol=1e-12, atol=1e-12)
    assert b.mean().shape == (prior.dim,)


# --------------------------------------------------------------------------------------------
# The paper's prior and default θ* (SPEC §2.4).
# --------------------------------------------------------------------------------------------


def test_circle_prior_default() -> None:
    p = cs.circle_prior()
    assert p.thetas.shape == (72, 3)
    np.testing.assert_allclose(p.thetas[:, 0] ** 2 + p.thetas[:, 2] ** 2, 1.0, atol=1e-15)
    assert np.all(p.thetas[:, 1] == 2.0)
    assert np.all(p.weights == 1 / 72)
    # φ_k = 2πk/K: (w_lava, w_alive) = (cos φ_k, sin φ_k).
    np.testing.assert_allclose(p.thetas[18], [0.0, 2.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(p.thetas[36], [-1.0, 2.0, 0.0], atol=1e-15)


def test_circle_prior_custom_goal_weight() -> None:
    p = cs.circle_prior(8, w_goal=-0.5)
    assert np.all(p.thetas[:, 1] == -0.5)
    np.testing.assert_allclose(p.thetas[1], [math.sqrt(0.5), -0.5, math.sqrt(0.5)], atol=1e-15)


def test_default_theta_star_is_225_degrees() -> None:
    h = math.sqrt(0.5)
    np.testing.assert_allclose(cs.default_theta_star(), [-h, 2.0, -h], rtol=0, atol=1e-15)
    assert cs.default_theta_star_index() == 45
    np.testing.assert_array_equal(cs.default_theta_star(), cs.circle_prior().thetas[45])


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 16, 36, 72, 100, 101])
def test_default_theta_star_index_formula(k: int) -> None:
    """``k* = ⌊5K/8 + ½⌋ mod K`` with exact rationals, and it is a grid point nearest 225°."""
    want = math.floor(Fraction(5 * k, 8) + Fraction(1, 2)) % k
    assert cs.default_theta_star_index(k) == want
    # Angular distance (in units of 2π/K) from 225° = 5K/8 steps, on the circle.
    dist = [min((j - Fraction(5 * k, 8)) % k, (Fraction(5 * k, 8) - j) % k) for j in range(k)]
    assert dist[want] == min(dist)


def test_linear_rewards_values() -> None:
    out = cs.linear_rewards([[1.0, 2.0], [-1.0, 0.5]], [[1.0, 1.0], [0.0, 3.0], [2.0, -2.0]])
    assert out.tolist() == [[3.0, 6.0, -2.0], [-0.5, 1.5, -3.0]]


# --------------------------------------------------------------------------------------------
# Benign underflow. Tests run under ``numpy.errstate(all="raise")`` (conftest; STYLE "Numerics"),
# so an underflow to zero that the kernels do not guard surfaces as a bare FloatingPointError.
# Underflow is harmless here (a subnormal or zero term is the right answer), and the Boltzmann
# kernel already guards its own ``exp``; these inputs are valid and must just work.
# --------------------------------------------------------------------------------------------


def test_underflow_tiny_beta_is_not_reported_as_overflow() -> None:
    """β = 1e−320 (subnormal): ``β·reward`` underflows, which is not an overflow; B ≈ prior."""
    prior = cs.Prior([[1.0], [-1.0]], [1.0, 3.0])
    b = cs.posterior([[0.0], [0.3]], 1, prior, 1e-320)
    np.testing.assert_allclose(b.probs, [0.25, 0.75], rtol=1e-15)


def test_underflow_tiny_features_give_a_posterior() -> None:
    """``θ·φ = 1e-200 · 1e-200`` underflows to 0 in ``linear_rewards``; the reward is ~0.

    Under both parameters the two options' rewards differ by at most 1e-200, so each
    likelihood is ½ (to double precision) and the posterior is the uniform prior.
    """
    b = cs.posterior([[1e-200], [0.0]], 0, cs.Prior([[1e-200], [1.0]]), 1.0)
    np.testing.assert_allclose(b.probs, [0.5, 0.5])


def test_underflow_entropy_of_a_posterior_with_a_subnormal_probability() -> None:
    """β = 715: ``B(−1) = e^{−715} ≈ 3e−311`` (subnormal), and ``B ln B`` underflows."""
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[1.0], [-1.0]]), 715.0)
    assert 0.0 < b.probs[1] < 1e-300
    assert 0.0 <= b.entropy() < 1e-300


def test_underflow_normalising_a_subnormal_probability() -> None:
    """θ ∈ {1, 0, −1}, β = 715: the unnormalised mass of θ = −1 is ``≈ e^{−715}`` and dividing
    it by the total (≈ 1.5) rounds a subnormal."""
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[1.0], [0.0], [-1.0]]), 715.0)
    np.testing.assert_allclose(b.probs[:2], [2 / 3, 1 / 3], rtol=1e-15)
    assert 0.0 <= b.probs[2] < 1e-300


def test_underflow_mean_of_a_posterior_with_a_subnormal_probability() -> None:
    b = cs.posterior([[0.0], [1.0]], 1, cs.Prior([[1.0], [-0.3]]), 2400.0)
    assert 0.0 < b.probs[1] < 1e-308  # ≈ e^{−720}
    np.testing.assert_allclose(b.mean(), [1.0], rtol=1e-15)


# --------------------------------------------------------------------------------------------
# Extreme but valid magnitudes.
# --------------------------------------------------------------------------------------------


def test_prior_with_huge_finite_weights_is_normalised() -> None:
    """SPEC §2.3: weights are finite, non-negative, with a positive sum; ``1e308`` twice is
    valid (its sum overflows float64, but the normalised weights are plainly ½, ½)."""
    p = cs.Prior([[1.0], [2.0]], [1e308, 1e308])
    assert p.weights.tolist() == [0.5, 0.5]


def test_beta_inf_with_rewards_beyond_float64_is_a_clear_error() -> None:
    """``θ·φ = 1e10 · 1e300`` is not representable. Finite β reports the overflow; β = ∞ must
    too, rather than treating ``inf`` rewards as ordinary maximisers (or, when ``inf − inf``
    appears, calling the observation impossible)."""
    features = [[1e300, 1e300], [0.0, 0.0]]
    prior = cs.Prior([[1e10, -1e10], [-1.0, 0.0]])
    with pytest.raises(cs.InvalidArgumentError, match="overflow"):
        cs.posterior(features, 0, prior, 1.0)
    with pytest.raises(cs.InvalidArgumentError, match="overflow"):
        cs.posterior(features, 0, prior, math.inf)
