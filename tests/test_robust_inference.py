"""Robust robot models (SPEC §6.4): candidate lists, independent availability, a p prior."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.core.inference import Prior, posterior_values_batch
from csmisspec_theory.core.measures import ChoicePlanner
from csmisspec_theory.core.pipeline import ChoiceProblem, evaluate
from csmisspec_theory.errors import ImpossibleObservationError, InvalidArgumentError
from csmisspec_theory.models import (
    AvailabilityRobot,
    BoltzmannRobot,
    CandidateSetsRobot,
    MarginalAvailabilityRobot,
    OptimalHuman,
)
from csmisspec_theory.models.robust import (
    availability_log_likelihoods,
    candidate_log_likelihoods,
)


def _lse(a: np.ndarray) -> np.ndarray:
    top = a.max(axis=0)
    return top + np.log(np.exp(a - top).sum(axis=0))


def enumerated(u: np.ndarray, members: np.ndarray, i: int, p: np.ndarray, beta: float):
    """P(i | θ_k) by summing over every subset of C_R \\ {i} (the oracle), shape (K,)."""
    others = [j for j in np.flatnonzero(members) if j != i]
    total = np.zeros(u.shape[0])
    for r in range(len(others) + 1):
        for subset in itertools.combinations(others, r):
            weight = p[i]
            for j in others:
                weight *= p[j] if j in subset else 1.0 - p[j]
            if weight == 0.0:
                continue
            x = beta * u[:, [i, *subset]]
            total += weight * np.exp(x[:, 0] - _lse(x.T))
    return total


@st.composite
def availability_cases(draw):
    n = draw(st.integers(1, 12))
    k = draw(st.integers(1, 4))
    scale = draw(st.sampled_from([0.1, 1.0, 10.0, 300.0]))  # 300: huge gaps (e^{±600})
    u = (
        np.array(
            draw(st.lists(st.floats(-1, 1), min_size=k * n, max_size=k * n)), dtype=float
        ).reshape(k, n)
        * scale
    )
    probs = st.one_of(st.sampled_from([0.0, 1.0, 1e-6, 1 - 1e-6]), st.floats(0.0, 1.0))
    p = np.array(draw(st.lists(probs, min_size=n, max_size=n)))
    members = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    i = draw(st.integers(0, n - 1))
    members[i] = True
    p[i] = draw(st.sampled_from([1.0, 0.3, float(p[i]) or 0.5]))
    return u, members, i, p


@given(availability_cases())
def test_availability_integral_equals_enumeration(case) -> None:
    u, members, i, p = case
    ll = availability_log_likelihoods(u, members[None, :], [i], p, 1.0)[0]
    assert not np.any(np.isnan(ll))
    assert np.all(np.isfinite(ll))
    np.testing.assert_allclose(np.exp(ll), enumerated(u, members, i, p, 1.0), rtol=0, atol=1e-10)


def test_availability_with_p_one_is_the_ordinary_posterior_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    u = rng.normal(size=(30, 9)) * 5
    members = rng.random((20, 9)) < 0.6
    chosen = np.array([rng.choice(np.flatnonzero(m)) if m.any() else 0 for m in members])
    members[np.arange(20), chosen] = True
    prior = Prior(rng.normal(size=(30, 2)), rng.random(30))
    ours = AvailabilityRobot(1.0, 2.0).beliefs(u, members, chosen, prior).probs
    paper = posterior_values_batch(u, members, chosen, prior, 2.0).probs
    assert np.array_equal(ours, paper)


def test_availability_total_is_one_minus_prob_of_empty_set() -> None:
    rng = np.random.default_rng(4)
    u = rng.normal(size=(6, 7)) * 3
    p = rng.uniform(0.1, 0.9, size=7)
    members = np.ones((7, 7), dtype=bool)
    ll = availability_log_likelihoods(u, members, np.arange(7), p, 1.0)
    totals = np.exp(ll).sum(axis=0)  # over the choices, for each θ
    np.testing.assert_allclose(totals, 1.0 - np.prod(1.0 - p), rtol=0, atol=1e-12)


def test_availability_hand_value() -> None:
    # Two options of equal value, the other present with probability 1/2: 1/2 + 1/4 = 3/4.
    ll = availability_log_likelihoods([[0.0, 0.0]], [[True, True]], [0], [1.0, 0.5])
    assert math.isclose(float(np.exp(ll[0, 0])), 0.75, abs_tol=1e-13)


@given(st.integers(0, 2**32 - 1))
def test_single_candidate_is_the_paper_posterior_bit_for_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(1, 8)), int(rng.integers(1, 10))
    u = rng.normal(size=(k, n)) * 4
    members = rng.random(n) < 0.7
    chosen = int(rng.integers(n))
    members[chosen] = True
    prior = Prior(rng.normal(size=(k, 2)))
    robot = CandidateSetsRobot(members[None, :], beta=1.5)
    ours = robot.beliefs(u, members[None, :], np.array([chosen]), prior).probs
    paper = BoltzmannRobot(1.5).beliefs(u, members[None, :], np.array([chosen]), prior).probs
    assert np.array_equal(ours, paper)
    assert np.array_equal(
        ours, posterior_values_batch(u, members[None], [chosen], prior, 1.5).probs
    )


def test_single_candidate_through_the_pipeline_matches_the_paper() -> None:
    options = [[0.0], [1.0], [2.0], [0.5]]
    prior = Prior([[1.0], [-1.0], [0.3]])
    problem = ChoiceProblem.linear(options, prior, [1.0], ChoicePlanner(options))
    robot = np.array([[True, True, True, False]])
    human = np.array([[True, True, False, True]])
    paper = evaluate(problem, robot, human, human_model=OptimalHuman(),
                     robot_model=BoltzmannRobot())  # fmt: skip
    ours = evaluate(problem, robot, human, human_model=OptimalHuman(),
                    robot_model=CandidateSetsRobot(robot),
                    reference_model=BoltzmannRobot())  # fmt: skip
    assert np.array_equal(paper.probs_r, ours.probs_r)
    assert np.array_equal(paper.regret, ours.regret)


def test_candidate_mixture_against_brute_force_sum() -> None:
    rng = np.random.default_rng(5)
    u = rng.normal(size=(4, 5)) * 2
    sets = np.array([[1, 1, 0, 0, 1], [1, 1, 1, 1, 1], [0, 1, 1, 0, 0]], dtype=bool)
    w = np.array([0.2, 0.5, 0.3])
    ll = candidate_log_likelihoods(u, sets, w, [1, 0], 1.0)
    for row, c in enumerate([1, 0]):
        expected = sum(
            w[m] * np.exp(u[:, c] - _lse(u[:, sets[m]].T)) for m in range(3) if sets[m, c]
        )
        np.testing.assert_allclose(np.exp(ll[row]), expected, rtol=1e-13)


def test_candidate_outside_every_set_is_impossible() -> None:
    robot = CandidateSetsRobot(np.array([[True, False]]))
    with pytest.raises(ImpossibleObservationError, match="zero likelihood"):
        robot.beliefs(np.zeros((2, 2)), np.ones((1, 2), bool), np.array([1]), Prior([[0.0], [1.0]]))


def test_marginal_is_the_weighted_mixture_of_fixed_p() -> None:
    rng = np.random.default_rng(6)
    u = rng.normal(size=(5, 6))
    members = np.ones((2, 6), dtype=bool)
    chosen = [2, 4]
    robot = MarginalAvailabilityRobot((0.3, 0.8, 1.0), (1.0, 2.0, 1.0))
    lik = sum(
        w * np.exp(availability_log_likelihoods(u, members, chosen, p, 1.0))
        for p, w in ((0.3, 0.25), (0.8, 0.5), (1.0, 0.25))
    )
    np.testing.assert_allclose(np.exp(robot.log_likelihoods(u, members, chosen)), lik, rtol=1e-13)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: AvailabilityRobot(1.5), "probabilities"),
        (lambda: AvailabilityRobot(0.5, math.inf), "finite beta"),
        (lambda: CandidateSetsRobot(np.zeros((1, 3), bool)), "non-empty"),
        (lambda: CandidateSetsRobot(np.ones((2, 3), bool), (1.0, -1.0)), "non-negative"),
        (lambda: MarginalAvailabilityRobot(()), "grid"),
    ],
)
def test_bad_arguments_raise_the_package_errors(make, match) -> None:
    with pytest.raises(InvalidArgumentError, match=match):
        make()


@pytest.mark.parametrize("seed", range(8))
def test_availability_integral_equals_enumeration_at_twelve_elements(seed: int) -> None:
    rng = np.random.default_rng(seed)
    scale = [0.5, 3.0, 30.0, 400.0][seed % 4]  # 400: gaps up to e^{±1600} in β·r
    u = rng.normal(size=(6, 12)) * scale
    edges = rng.choice([0.0, 1.0, 1e-9, 1 - 1e-9], size=12)
    p = np.where(rng.random(12) < 0.5, edges, rng.uniform(size=12))
    members = np.ones(12, dtype=bool)
    for i in range(12):
        ll = availability_log_likelihoods(u, members[None, :], [i], p, 1.0)[0]
        assert not np.any(np.isnan(ll))
        np.testing.assert_allclose(np.exp(ll), enumerated(u, members, i, p, 1.0), atol=1e-10)


def test_a_bias_generator_as_the_robots_distribution_over_sets() -> None:
    """Independent availability as a generator (enumerated) is SPEC §6.4's integral robot."""
    from csmisspec_theory.models.biases import IndependentAvailability, generator_robot
    from csmisspec_theory.models.robust import AvailabilityRobot

    rng = np.random.default_rng(7)
    n, k = 6, 5
    values = rng.normal(size=(k, n)) * 3
    prior = Prior(rng.normal(size=(k, 2)))
    p = np.array([0.9, 0.2, 1.0, 0.5, 0.7, 0.05])
    members = np.ones((n, n), dtype=bool)
    chosen = np.arange(n)
    enumerated = generator_robot(IndependentAvailability(p), n, beta=1.0)
    integral = AvailabilityRobot(p, beta=1.0)
    np.testing.assert_allclose(
        enumerated.beliefs(values, members, chosen, prior).probs,
        integral.beliefs(values, members, chosen, prior).probs,
        atol=1e-10,
    )
