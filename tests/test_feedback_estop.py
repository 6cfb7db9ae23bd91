"""E-stops: prefix grounding, the off-switch, a reaction delay and its swap, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback import FEEDBACK_TYPES
from csmisspec_theory.feedback.comparison import evaluate_comparisons
from csmisspec_theory.feedback.estop import (
    ESTOP,
    check_episode,
    delay_masks,
    estop_choices,
    estop_masks,
    estop_problem,
)
from csmisspec_theory.models import OptimalHuman
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    Trajectory,
    circle_prior,
    default_theta_star,
    optimal_trajectory,
    rollout,
)

K = 16
PRIOR = circle_prior(K)
THETA_STAR = default_theta_star(K)
worlds = gridworlds(min_rows=2, max_rows=4, min_cols=2, max_cols=4, min_horizon=1, max_horizon=6)
angles = st.integers(0, K - 1)


def test_registered() -> None:
    assert FEEDBACK_TYPES["estop"] is ESTOP


@given(world=worlds, k=angles)
def test_stop_at_the_last_move_then_the_move_is_no_stop(world, k) -> None:
    """Exact identity: the grounding of "stop after T − 1" plus the last cell entered is the
    grounding of "no stop", to the last bit; every prefix is the sum of the cells entered."""
    xi = optimal_trajectory(world, PRIOR.thetas[k])
    choices = estop_choices(world, xi)
    t_len = xi.length
    assert len(choices) == t_len + 1
    assert choices[-1] is xi
    last = world.features[xi.cells[-1]]
    assert (choices[t_len - 1].features + last).tobytes() == xi.features.tobytes()
    for t, c in enumerate(choices[:-1]):
        assert c.cells == xi.cells[: t + 1]
        by_hand = [
            sum(float(world.features[cell][i]) for cell in xi.cells[1 : t + 1]) for i in (0, 1, 2)
        ]
        np.testing.assert_allclose(c.features, by_hand, rtol=0, atol=1e-12)


def test_off_switch_is_the_two_choice_e_stop_with_a_logistic_posterior() -> None:
    """Off-switch: stop now (zero features) or let ξ_R run; by hand the belief after "no stop"
    is p_k σ(β θ_k·φ(ξ_R)) normalised."""
    world = Gridworld(np.array([[0.0, 0.9, 0.0], [0.0, 0.9, 0.0], [0.0, 0.0, 0.0]]), horizon=4)
    xi = rollout(world, ["E", "E", "S", "S"])  # through lava, ends at the goal
    problem = estop_problem(world, xi, PRIOR, THETA_STAR)
    off = estop_masks(xi.length, [0])
    beta = 1.5
    batch = evaluate_comparisons(problem, off, off, beta)
    v = problem.true_values
    chosen = int(batch.human_choice[0])
    assert chosen == (xi.length if v[-1] > 0.0 else 0)
    sign = 1.0 if chosen == xi.length else -1.0
    lik = [1.0 / (1.0 + math.exp(-sign * beta * float(th @ xi.features))) for th in PRIOR.thetas]
    np.testing.assert_allclose(batch.probs_h[0], np.array(lik) / sum(lik), rtol=1e-12)


@given(world=worlds, k=angles, j=angles, data=st.data(), beta=st.sampled_from([0.5, 1.0, 4.0]))
def test_delay_swap_negates_the_measures_when_the_stop_is_shared(world, k, j, data, beta) -> None:
    """A delayed human against a robot assuming any stop, and the reverse (the swap): where the
    optimal human stops at the same time in both, ΔH and regret negate exactly, E_D = 0."""
    xi = optimal_trajectory(world, PRIOR.thetas[k])
    d = data.draw(st.integers(1, xi.length))
    problem = estop_problem(world, xi, PRIOR, PRIOR.thetas[j])  # any true θ*
    r1, h1 = delay_masks(xi.length, d)
    r2, h2 = delay_masks(xi.length, d, robot_assumes_delay=True)
    assert (r1 == h2).all()
    assert (h1 == r2).all()
    human = OptimalHuman(1e-9)
    stop_2 = int(human.choose(problem.true_values, r2, h2)[0])
    if not r2[0, stop_2]:  # the human stopped before the robot thinks it can react
        event("reverse DETECTABLE")
        with pytest.raises(UndefinedMeasureError):
            evaluate_comparisons(problem, r2, h2, beta)
        return
    batch = evaluate_comparisons(problem, np.vstack([r1, r2]), np.vstack([h1, h2]), beta)
    if int(batch.human_choice[0]) != int(batch.human_choice[1]):
        event("different stops")
        return
    event(str(batch.classification.classes()[0]))
    assert batch.regret[1] == -batch.regret[0]
    assert batch.entropy_change[1] == -batch.entropy_change[0]
    x, y = tuple(np.flatnonzero(r1[0])), tuple(np.flatnonzero(h1[0]))
    reg = {(x, y): float(batch.regret[0]), (y, x): float(batch.regret[1])}
    dist = SymmetricDistribution.closure([(x, y)])
    assert dist.expectation(lambda a, b: reg[(a, b)]) == 0.0


def test_masks() -> None:
    assert estop_masks(2, [1], no_stop=False).tolist() == [[False, True, False]]
    r, h = delay_masks(2, 0)
    assert r.tolist() == h.tolist() == [[True, True, True]]  # no delay: no misspecification
    r, h = delay_masks(2, 2)
    assert h.tolist() == [[False, False, True]]  # only "no stop" is left


def test_bad_input() -> None:
    world = Gridworld(np.zeros((3, 3)), horizon=4)
    xi = rollout(world, ["SE", "SE"])
    with pytest.raises(InvalidArgumentError, match=r"stop time t must be in 0\.\.1 for T = 2"):
        estop_masks(2, [2])
    with pytest.raises(InvalidArgumentError, match="stop time t must be in"):
        estop_masks(2, [-1])
    with pytest.raises(InvalidArgumentError, match=r"delay d must be in 0\.\.2"):
        delay_masks(2, 3)
    with pytest.raises(InvalidArgumentError, match="empty"):
        estop_masks(2, [], no_stop=False)
    with pytest.raises(InvalidArgumentError, match="length must be >= 1"):
        estop_masks(0, [])
    other = Gridworld(np.zeros((3, 3)), horizon=4, start=(0, 1))
    with pytest.raises(InvalidArgumentError, match="not an episode of this world"):
        estop_choices(other, xi)
    forged = Trajectory(xi.cells, xi.actions, xi.features + 1.0, xi.ends_at_goal)
    with pytest.raises(InvalidArgumentError, match="not an episode of this world"):
        estop_problem(world, forged, PRIOR, THETA_STAR)
    short = Gridworld(np.zeros((3, 3)), horizon=1)
    with pytest.raises(InvalidArgumentError, match="not an episode of this world"):
        check_episode(short, xi)
    with pytest.raises(InvalidTypeError, match="Trajectory"):
        estop_choices(world, "xi")  # type: ignore[arg-type]


def test_zero_expected_regret_over_every_delay_where_the_stop_is_shared() -> None:
    """Theorem 1, exactly, on an enumerable support: every delay d whose delayed set still holds
    the human's stop, on both sides (the delay on the human or assumed by the robot)."""
    world = Gridworld(np.array([[0.0, 0.2, 0.9], [0.1, 0.8, 0.3], [0.0, 0.4, 0.0]]), horizon=6)
    xi = rollout(world, ["S", "E", "N", "E", "S", "S"])  # wanders, then reaches the goal
    theta_star = np.array([-0.3, 2.0, 0.2])  # living pays: the human lets the robot run on
    problem = estop_problem(world, xi, PRIOR, theta_star)
    human = OptimalHuman(1e-9)
    every = estop_masks(xi.length, range(xi.length))
    stop = int(human.choose(problem.true_values, every, every)[0])
    delays = [d for d in range(1, xi.length + 1) if d <= stop]
    assert delays  # the human's stop is late enough for some delay
    r = np.vstack([delay_masks(xi.length, d)[0] for d in delays])
    h = np.vstack([delay_masks(xi.length, d)[1] for d in delays])
    batch = evaluate_comparisons(problem, np.vstack([r, h]), np.vstack([h, r]))
    assert set(batch.human_choice.tolist()) == {stop}
    m = len(delays)
    pairs = [(tuple(np.flatnonzero(r[i])), tuple(np.flatnonzero(h[i]))) for i in range(m)]
    reg = {p: float(batch.regret[i]) for i, p in enumerate(pairs)}
    reg.update({(p[1], p[0]): float(batch.regret[m + i]) for i, p in enumerate(pairs)})
    dh = {p: float(batch.entropy_change[i]) for i, p in enumerate(pairs)}
    dh.update({(p[1], p[0]): float(batch.entropy_change[m + i]) for i, p in enumerate(pairs)})
    d = SymmetricDistribution.closure(pairs)
    assert d.expectation(lambda x, y: reg[(x, y)]) == 0.0
    assert d.expectation(lambda x, y: dh[(x, y)]) == 0.0
    assert any(x != 0.0 for x in dh.values())
