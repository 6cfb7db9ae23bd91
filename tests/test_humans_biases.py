"""Bias models as choice-set generators (SPEC §6.3)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.models.biases import (
    IndependentAvailability,
    RandomOrderSatisficing,
    goal_termination,
    limited_attention,
    myopia,
    myopic_trajectories,
    satisficing,
)
from csmisspec_theory.reproduction import evaluate_setup, goal_bias_tuple, setup_world
from csmisspec_theory.worlds.gridworld.world import ACTION_NAMES


def all_masks(n: int) -> list[np.ndarray]:
    return [np.array(bits, dtype=bool) for bits in itertools.product([False, True], repeat=n)]


def logsumexp(xs: list[float]) -> float:
    finite = [x for x in xs if x > -math.inf]
    top = max(finite)
    return top + math.log(sum(math.exp(x - top) for x in finite))


def test_goal_termination_reproduces_the_goal_bias_tuple() -> None:
    prior = cs.circle_prior(72)
    setup = setup_world("goal bias", cs.goal_bias_gridworld(), prior, cs.default_theta_star())
    robot, human = goal_bias_tuple(setup)
    mask = goal_termination(setup.master)
    np.testing.assert_array_equal(mask, human[0])
    ours = evaluate_setup(setup, np.ones_like(robot), mask[None], 1.0)
    ref = evaluate_setup(setup, robot, human, 1.0)
    assert ours.regret.tolist() == ref.regret.tolist()
    assert ours.entropy_change.tolist() == ref.entropy_change.tolist()
    assert str(ours.classification.classes()[0]) == "B2"


def test_goal_termination_needs_a_goal_ending_trajectory() -> None:
    w = cs.Gridworld(np.zeros((1, 3)), horizon=2)
    with pytest.raises(cs.InvalidArgumentError, match="goal"):
        goal_termination([cs.rollout(w, ["N", "N"])])


def hand_world() -> tuple[cs.Gridworld, list[cs.Trajectory]]:
    """1 × 4 corridor to the goal at (0, 3), lava 0.8 on (0, 2), horizon 5."""
    lava = np.array([[0.0, 0.0, 0.8, 0.0]])
    w = cs.Gridworld(lava, horizon=5)
    ts = [cs.rollout(w, list(a)) for a in ("EEE", "NNNNN", "ENNNN", "WWEEE")]
    return w, ts


def test_limited_attention_on_a_hand_built_world() -> None:
    _, ts = hand_world()
    # alive counts 3, 5, 5, 5: the two longest are 1 and 2 (ties in master order).
    assert limited_attention(ts, 2, "alive").tolist() == [False, True, True, False]
    assert limited_attention(ts, 1, "alive", most=False).tolist() == [True, False, False, False]
    # lava counts 0.8, 0, 0, 0.8: the lava-heaviest first in master order is EEE.
    assert limited_attention(ts, 1, "lava").tolist() == [True, False, False, False]
    assert limited_attention(ts, 2, 0, most=False).tolist() == [False, True, True, False]
    assert limited_attention(ts, 9, "goal").all()
    with pytest.raises(cs.InvalidArgumentError, match="feature"):
        limited_attention(ts, 1, "speed")
    with pytest.raises(cs.InvalidArgumentError, match="at least 1"):
        limited_attention(ts, 0, "alive")


@given(
    st.lists(st.integers(-5, 5), min_size=1, max_size=7).flatmap(
        lambda v: st.tuples(st.just(v), st.permutations(range(len(v))), st.integers(-6, 6))
    )
)
def test_satisficing_is_the_prefix_up_to_the_first_good_option(case) -> None:  # type: ignore[no-untyped-def]
    values, order, threshold = case
    mask = satisficing(np.array(values, float), threshold, order)
    good = [i for i in order if values[i] >= threshold]
    stop = order.index(good[0]) + 1 if good else len(order)
    expected = np.zeros(len(values), bool)
    expected[list(order[:stop])] = True
    np.testing.assert_array_equal(mask, expected)


def test_satisficing_rejects_a_bad_order() -> None:
    with pytest.raises(cs.InvalidArgumentError, match="permutation"):
        satisficing([1.0, 2.0], 1.0, order=[0, 0])


@given(st.lists(st.integers(-3, 3), min_size=1, max_size=6), st.integers(-4, 4))
def test_random_order_satisficing_log_prob_sums_to_one(values, threshold) -> None:  # type: ignore[no-untyped-def]
    d = RandomOrderSatisficing(np.array(values, float), float(threshold))
    lps = [d.log_prob(m) for m in all_masks(len(values))]
    assert abs(logsumexp(lps)) < 1e-12


def test_random_order_satisficing_matches_permutation_enumeration() -> None:
    """The closed form against all 4! orders, and samples lie in the support."""
    values, threshold = np.array([1.0, 4.0, 0.0, 5.0]), 3.0
    d = RandomOrderSatisficing(values, threshold)
    counts: dict[bytes, int] = {}
    perms = list(itertools.permutations(range(4)))
    for order in perms:
        key = satisficing(values, threshold, list(order)).tobytes()
        counts[key] = counts.get(key, 0) + 1
    for m in all_masks(4):
        expected = counts.get(m.tobytes(), 0) / len(perms)
        assert math.exp(d.log_prob(m)) == pytest.approx(expected, abs=1e-15)
    rng = np.random.default_rng(0)
    assert all(d.log_prob(d.sample(rng)) > -math.inf for _ in range(50))


@given(st.lists(st.sampled_from([0.0, 0.1, 0.5, 0.9, 1.0]), min_size=1, max_size=7))
def test_independent_availability_log_prob_sums_to_one(p) -> None:  # type: ignore[no-untyped-def]
    d = IndependentAvailability(np.array(p))
    assert abs(logsumexp([d.log_prob(m) for m in all_masks(len(p))])) < 1e-12


def test_independent_availability_samples_have_the_right_frequencies() -> None:
    p = np.array([0.2, 0.5, 1.0, 0.0])
    d = IndependentAvailability(p)
    rng = np.random.default_rng(4)
    draws = np.array([d.sample(rng) for _ in range(4000)])
    se = np.sqrt(p * (1 - p) / 4000)
    assert np.all(np.abs(draws.mean(axis=0) - p) <= 4 * se + 1e-15)
    with pytest.raises(cs.InvalidArgumentError, match=r"\[0, 1\]"):
        IndependentAvailability(np.array([1.5]))


def tiny_world() -> tuple[cs.Gridworld, cs.Prior]:
    lava = np.array([[0.0, 0.9, 0.2], [0.1, 0.6, 0.0], [0.7, 0.0, 0.0]])
    return cs.Gridworld(lava, horizon=4), cs.circle_prior(12)


def test_myopia_with_the_full_horizon_is_the_master_set() -> None:
    w, prior = tiny_world()
    assert myopic_trajectories(w, prior, w.horizon) == cs.master_choice_set(w, prior)
    assert myopic_trajectories(w, prior, 10) == cs.master_choice_set(w, prior)


def greedy(world: cs.Gridworld, theta: np.ndarray) -> cs.Trajectory:
    """h = 1 by hand: each move takes the first action with the best immediate reward."""
    cell, moves = world.start, []
    for _ in range(world.horizon):
        gains = []
        for a in ACTION_NAMES:
            nxt = world.step(cell, a)
            gains.append(float(theta @ world.features[nxt]))
        best = max(gains)
        a = next(i for i, g in enumerate(gains) if g >= best - 1e-9)
        moves.append(a)
        cell = world.step(cell, ACTION_NAMES[a])
        if cell == world.goal:
            break
    return cs.rollout(world, moves)


def test_myopia_with_horizon_one_is_greedy() -> None:
    w, prior = tiny_world()
    expected: list[cs.Trajectory] = []
    for theta in prior.thetas:
        t = greedy(w, theta)
        if not any(np.abs(o.features - t.features).max() <= 1e-9 for o in expected):
            expected.append(t)
    assert myopic_trajectories(w, prior, 1) == expected


def test_myopia_tuple_extends_the_master_set() -> None:
    w, prior = tiny_world()
    master = cs.master_choice_set(w, prior)
    elements, robot, human = myopia(w, master, prior, 1)
    assert elements[: len(master)] == master
    assert robot.tolist() == [True] * len(master) + [False] * (len(elements) - len(master))
    assert [elements[i] for i in np.flatnonzero(human)] == sorted(
        myopic_trajectories(w, prior, 1), key=elements.index
    )
    with pytest.raises(cs.InvalidArgumentError, match="at least 1"):
        myopic_trajectories(w, prior, 0)
