"""Detection of a wrong choice set (SPEC §6.4): evidence, Bayes factors, the rank check."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.inference import Observation
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models.detection import (
    auc,
    log_bayes_factor,
    log_evidence,
    observation_log_likelihoods,
    rank_check,
)


def brute_evidence(u: np.ndarray, sets: list[list[int]], chosen: list[int], w: np.ndarray) -> float:
    """Σ_k p_k Π_i P(c_i | θ_k, C_i) with plain floats and loops (the oracle)."""
    total = 0.0
    for k in range(u.shape[0]):
        lik = 1.0
        for s, c in zip(sets, chosen, strict=True):
            lik *= math.exp(u[k, c]) / math.fsum(math.exp(u[k, j]) for j in s)
        total += w[k] * lik
    return total


@given(st.integers(0, 2**32 - 1))
def test_bayes_factor_equals_brute_force_sums(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k, n, count = int(rng.integers(1, 6)), int(rng.integers(2, 6)), int(rng.integers(1, 5))
    u = rng.normal(size=(k, n)) * 2
    prior = Prior(rng.normal(size=(k, 2)), rng.random(k) + 0.1)
    chosen = [int(c) for c in rng.integers(n, size=count)]
    hyps = []
    for _ in range(2):
        sets = [sorted({c, *(j for j in range(n) if rng.random() < 0.5)}) for c in chosen]
        obs = [Observation(u[:, s], s.index(c)) for s, c in zip(sets, chosen, strict=True)]
        hyps.append((sets, observation_log_likelihoods(obs, 1.0)))
    e1 = brute_evidence(u, hyps[0][0], chosen, prior.weights)
    e0 = brute_evidence(u, hyps[1][0], chosen, prior.weights)
    assert log_evidence(hyps[0][1], prior) == pytest.approx(math.log(e1), abs=1e-12)
    assert log_bayes_factor(hyps[0][1], hyps[1][1], prior) == pytest.approx(
        math.log(e1) - math.log(e0), abs=1e-11
    )


@given(st.integers(0, 2**32 - 1))
def test_correct_set_wins_with_many_observations(seed: int) -> None:
    # A seeded world: 7 options with features in [-1, 1]^2, a circle prior of 8 directions,
    # θ* one of them; the human (Boltzmann, β = 1) chooses from C_true, the rival hypothesis
    # says C_alt ⊋ C_true. Every rival θ puts mass ≥ e^{-2√2}/(7 e^{√2}) > 0.002 on each extra
    # option, so the evidence ratio grows like n·KL: at n = 4000 the correct set wins.
    rng = np.random.default_rng(seed)
    angles = np.arange(8) * (2 * np.pi / 8)
    prior = Prior(np.stack([np.cos(angles), np.sin(angles)], axis=1))
    feats = rng.uniform(-1, 1, size=(7, 2))
    u = prior.thetas @ feats.T  # (8, 7)
    star = int(rng.integers(8))
    order = rng.permutation(7)
    true_set, alt_set = sorted(order[:4].tolist()), sorted(order[:6].tolist())
    logits = u[star, true_set]
    probs = np.exp(logits - logits.max())
    counts = rng.multinomial(4000, probs / probs.sum())

    def loglik(members: list[int]) -> np.ndarray:  # (1, K): the counts are sufficient
        x = u[:, members]
        top = x.max(axis=1, keepdims=True)
        lse = top[:, 0] + np.log(np.exp(x - top).sum(axis=1))
        per = u[:, true_set] - lse[:, None]  # log P(c | θ, C) for each c in C_true
        return (per * counts[None, :]).sum(axis=1)[None, :]

    assert log_bayes_factor(loglik(true_set), loglik(alt_set), prior) > 0.0


def test_rank_check_against_enumeration_of_replicates() -> None:
    rng = np.random.default_rng(2)
    u = rng.normal(size=(3, 4))
    prior = Prior(rng.normal(size=(3, 1)), [0.2, 0.5, 0.3])
    sets = np.array([[1, 1, 1, 0], [0, 1, 1, 1]], dtype=bool)
    chosen = np.array([2, 3])
    members = [np.flatnonzero(s).tolist() for s in sets]

    def rank(k: int, s: list[int], c: int) -> int:
        return sum(u[k, j] > u[k, c] + 1e-9 for j in s)

    lik = np.array(
        [
            np.prod(
                [
                    np.exp(u[k, c]) / np.exp(u[k, s]).sum()
                    for s, c in zip(members, chosen, strict=True)
                ]
            )
            for k in range(3)
        ]
    )
    post = prior.weights * lik / (prior.weights * lik).sum()
    expected = 0.0
    for k in range(3):
        t_obs = sum(rank(k, s, int(c)) for s, c in zip(members, chosen, strict=True))
        for reps in itertools.product(*members):
            p_rep = np.prod(
                [
                    np.exp(u[k, c]) / np.exp(u[k, s]).sum()
                    for s, c in zip(members, reps, strict=True)
                ]
            )
            if sum(rank(k, s, c) for s, c in zip(members, reps, strict=True)) >= t_obs:
                expected += post[k] * p_rep
    assert rank_check(u, sets, chosen, prior) == pytest.approx(expected, abs=1e-12)


def test_best_choices_are_never_suspicious() -> None:
    # Choosing the best element under every θ gives T_obs = 0, so p = 1.
    u = np.array([[0.0, 1.0, 3.0], [0.5, 0.0, 2.0]])
    p = rank_check(u, np.ones((3, 3), bool), np.array([2, 2, 2]), Prior([[0.0], [1.0]]))
    assert p == 1.0


def test_auc_counts_ties_as_half() -> None:
    assert auc([1.0, 1.0], [1.0, 1.0]) == 0.5
    assert auc([math.inf], [0.0]) == 1.0
    with pytest.raises(InvalidArgumentError, match="NaN"):
        auc([math.nan], [0.0])


def pairwise_auc(positive: list[float], negative: list[float]) -> float:
    """The all-pairs definition with plain Python: wins count 1, ties ½ (the oracle)."""
    score = 0.0
    for a in positive:
        for b in negative:
            score += 1.0 if a > b else 0.5 if a == b else 0.0
    return score / (len(positive) * len(negative))


_scores = st.lists(
    st.sampled_from([-math.inf, -1.0, 0.0, 0.5, 1.0, 2.0, math.inf])
    | st.floats(-3, 3, allow_nan=False),
    min_size=1,
    max_size=30,
)


@given(_scores, _scores)
def test_auc_equals_the_all_pairs_definition(positive: list[float], negative: list[float]) -> None:
    # Scores drawn from a small pool make ties and infinities common.
    assert auc(positive, negative) == pytest.approx(pairwise_auc(positive, negative), abs=1e-12)
    assert auc(positive, negative) + auc(negative, positive) == pytest.approx(1.0, abs=1e-12)


def test_auc_of_large_score_arrays_is_fast() -> None:
    # 2 × 10⁵ scores each: the all-pairs count would ask for 37 GiB (issue 25).
    rng = np.random.default_rng(0)
    pos = rng.integers(0, 1000, size=200_000).astype(float) + 1.0
    neg = rng.integers(0, 1000, size=200_000).astype(float)
    # For X, Y uniform on 0..999, P(X + 1 > Y) + ½ P(X + 1 = Y): of the 1000² equally likely
    # (x, y), 1000·1001/2 have y ≤ x and 999 have y = x + 1. The sample AUC is within 5e-3.
    exact = (1000 * 1001 / 2 + 0.5 * 999) / 1000**2
    assert auc(pos, neg) == pytest.approx(exact, abs=5e-3)


def test_bad_evidence_tables() -> None:
    prior = Prior([[0.0], [1.0]])
    with pytest.raises(InvalidArgumentError, match="array of log-likelihoods"):
        log_evidence(np.zeros((1, 3)), prior)
    with pytest.raises(InvalidArgumentError, match="zero evidence"):
        log_bayes_factor([[-math.inf, -math.inf]], [[-math.inf, -math.inf]], prior)
