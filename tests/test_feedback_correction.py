"""Corrections (tubes): the DPs against brute-force enumeration, classes, swaps, bad input.

The oracle enumerates every action sequence of ``horizon`` moves on a tiny grid, cuts each at
the goal (SPEC §3 episodes), de-duplicates by cells, and keeps the members of a tube by
checking the definition directly (distance to the extended centre at every step).
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.choices import classify
from csmisspec_theory.core.inference import posterior
from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback import FEEDBACK_TYPES
from csmisspec_theory.feedback.correction import (
    CORRECTION,
    Tube,
    classify_corrections,
    evaluate_corrections,
    log_partition,
    tube_max,
    tube_optimum,
)
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    Trajectory,
    circle_prior,
    default_theta_star,
    rollout,
)

K = 8
PRIOR = circle_prior(K)
THETA_STAR = default_theta_star(K)
tiny = gridworlds(min_rows=2, max_rows=3, min_cols=2, max_cols=3, min_horizon=1, max_horizon=4)
thetas = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3)


@functools.cache
def _episodes(world: Gridworld) -> tuple[Trajectory, ...]:
    succ = world.successor_table()
    goal, start = world.state_index(world.goal), world.state_index(world.start)
    seen: dict[tuple[int, ...], list[int]] = {}
    for acts in itertools.product(range(8), repeat=world.horizon):
        states, used = [start], []
        for a in acts:
            states.append(int(succ[states[-1], a]))
            used.append(a)
            if states[-1] == goal:
                break
        seen.setdefault(tuple(states), used)
    return tuple(rollout(world, used) for used in seen.values())


def _members(world: Gridworld, centre: Trajectory, k: int) -> list[Trajectory]:
    c = centre.cells
    return [
        e
        for e in _episodes(world)
        if all(
            max(abs(r - c[min(t, len(c) - 1)][0]), abs(q - c[min(t, len(c) - 1)][1])) <= k
            for t, (r, q) in enumerate(e.cells)
        )
    ]


def _centre(world: Gridworld, actions: list[int]) -> Trajectory:
    """The episode that plays ``actions`` from the start, cut at the goal."""
    succ, goal = world.successor_table(), world.state_index(world.goal)
    s, used = world.state_index(world.start), []
    for a in actions[: world.horizon]:
        s = int(succ[s, a])
        used.append(a)
        if s == goal:
            break
    return rollout(world, used)


centres = st.lists(st.integers(0, 7), min_size=5, max_size=5)


def _brute_log_partition(members: list[Trajectory], theta: np.ndarray, beta: float) -> float:
    vals = [beta * float(theta @ m.features) for m in members]
    top = max(vals)
    return top + math.log(sum(math.exp(v - top) for v in vals))


def test_registered() -> None:
    assert FEEDBACK_TYPES["correction"] is CORRECTION


@given(
    world=tiny, acts=centres, k=st.integers(0, 3), theta=thetas, beta=st.sampled_from([0.5, 2.0])
)
def test_log_partition_max_and_count_equal_brute_force(world, acts, k, theta, beta) -> None:
    centre = _centre(world, acts)
    tube = Tube(world, centre, k)
    members = _members(world, centre, k)
    th = np.array(theta)
    assert tube.count() == len(members)
    assert centre in members
    for m in members:
        assert tube.contains(m)
    z = log_partition(tube, th[None, :], beta)[0]
    assert math.isclose(z, _brute_log_partition(members, th, beta), rel_tol=1e-12, abs_tol=1e-12)
    best = max(float(th @ m.features) for m in members)
    assert math.isclose(tube_max(tube, th[None, :])[0], best, rel_tol=1e-12, abs_tol=1e-12)
    opt = tube_optimum(tube, th)
    assert opt in members
    assert math.isclose(float(th @ opt.features), best, rel_tol=1e-12, abs_tol=1e-12)


@pytest.mark.parametrize(("shape", "horizon"), [((3, 3), 5), ((4, 4), 5), ((4, 4), 4)])
def test_log_partition_on_the_issue_sizes(shape, horizon) -> None:
    """3 × 3 and 4 × 4, horizon 5, random lava, random θ with positive weights, every radius."""
    rng = np.random.default_rng(sum(shape) * 10 + horizon)
    world = Gridworld(rng.random(shape), horizon=horizon)
    centre = _centre(world, rng.integers(0, 8, size=horizon).tolist())
    ths = rng.normal(scale=2.0, size=(6, 3))
    ths[0] = [1.5, 2.0, 0.7]  # every weight positive
    for k in range(max(shape)):
        tube = Tube(world, centre, k)
        members = _members(world, centre, k)
        brute = [_brute_log_partition(members, th, 1.0) for th in ths]
        np.testing.assert_allclose(log_partition(tube, ths), brute, rtol=1e-12)
        maxes = [max(float(th @ m.features) for m in members) for th in ths]
        np.testing.assert_allclose(tube_max(tube, ths), maxes, rtol=1e-12, atol=1e-12)


@given(world=tiny, acts=centres, theta=thetas)
def test_radius_zero_is_the_robot_trajectory_and_a_large_radius_is_everything(
    world, acts, theta
) -> None:
    centre = _centre(world, acts)
    th = np.array(theta)
    zero = Tube(world, centre, 0)
    assert zero.count() == 1
    assert tube_optimum(zero, th) == centre
    assert math.isclose(log_partition(zero, th[None, :], 1.0)[0], float(th @ centre.features))
    everything = Tube(world, centre, max(world.shape))
    assert everything.count() == len(_episodes(world))
    assert bool(everything.allowed.all())


def test_relation_from_exact_counts_equal_tubes_are_exact() -> None:
    world = Gridworld(np.zeros((3, 3)), horizon=3)
    centre = rollout(world, ["E", "S", "S"])
    cls, _, counts = classify_corrections(world, centre, [(2, 5), (1, 2), (2, 1)], THETA_STAR)
    assert counts[0][0] == counts[0][1] == len(_episodes(world))
    assert [str(c) for c in cls.classes()] == ["EXACT", "A1", "A2"]
    assert counts[1] == (len(_members(world, centre, 1)), len(_members(world, centre, 2)))


radii = st.integers(0, 2)
stars = st.integers(0, K - 1)
varied = gridworlds(min_rows=3, max_rows=4, min_cols=3, max_cols=4, min_horizon=2, max_horizon=4)


@given(world=varied, acts=centres, k_r=radii, k_h=radii, j=stars)
def test_classes_and_beliefs_equal_the_explicit_sets(world, acts, k_r, k_h, j) -> None:
    """The implicit pipeline against the object classifier and the demonstration posterior on
    the enumerated members."""
    centre = _centre(world, acts)
    theta_star = PRIOR.thetas[j]
    robot, human = _members(world, centre, k_r), _members(world, centre, k_h)
    values = {t: float(theta_star @ t.features) for t in set(robot) | set(human)}
    expected = classify(robot, human, values, tol=1e-9)
    cls, elements, _ = classify_corrections(world, centre, [(k_r, k_h)], theta_star)
    assert str(cls.classes()[0]) == str(expected.code)
    event(str(expected.code))
    if expected.detectable:
        with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
            evaluate_corrections(world, centre, [(k_r, k_h)], PRIOR, theta_star)
        return
    out = evaluate_corrections(world, centre, [(k_r, k_h)], PRIOR, theta_star, beta=1.5)
    c_h = elements[int(out.batch.human_choice[0])]
    assert math.isclose(values[c_h], values[expected.human_choice], abs_tol=1e-9)
    for members, probs in ((human, out.batch.probs_h[0]), (robot, out.batch.probs_r[0])):
        feats = np.stack([t.features for t in members])
        direct = posterior(feats, members.index(c_h), PRIOR, 1.5).probs
        np.testing.assert_allclose(probs, direct, rtol=1e-10, atol=1e-15)


@given(world=varied, acts=centres, k_r=radii, k_h=radii, j=stars)
def test_swap_negates_the_measures_when_the_correction_is_shared(world, acts, k_r, k_h, j) -> None:
    """⟨k_R, k_H⟩ and its swap: where the human corrects to the same trajectory in both, ΔH and
    regret negate exactly and the symmetric D on the pair has expected regret exactly 0."""
    centre = _centre(world, acts)
    theta_star = PRIOR.thetas[j]
    cls, elements, _ = classify_corrections(world, centre, [(k_r, k_h), (k_h, k_r)], theta_star)
    if cls.where("DETECTABLE").any():
        event("DETECTABLE")
        return
    out = evaluate_corrections(world, centre, [(k_r, k_h), (k_h, k_r)], PRIOR, theta_star)
    choice = out.batch.human_choice
    if elements[int(choice[0])] != elements[int(choice[1])]:
        event("different corrections")
        return
    event(str(out.batch.classification.classes()[0]))
    assert out.batch.regret[1] == -out.batch.regret[0]
    assert out.batch.entropy_change[1] == -out.batch.entropy_change[0]
    if k_r != k_h:
        reg = {((k_r,), (k_h,)): float(out.batch.regret[0]), ((k_h,), (k_r,)): out.batch.regret[1]}
        d = SymmetricDistribution.closure([((k_r,), (k_h,))])
        assert d.expectation(lambda x, y: float(reg[(x, y)])) == 0.0


def test_bad_input() -> None:
    world = Gridworld(np.zeros((3, 3)), horizon=3)
    centre = rollout(world, ["E", "S", "S"])
    with pytest.raises(InvalidArgumentError, match="radius must be an integer >= 0, got -1"):
        Tube(world, centre, -1)
    with pytest.raises(InvalidArgumentError, match="radius must be >= 0"):
        evaluate_corrections(world, centre, [(1, -2)], PRIOR, THETA_STAR)
    other = Gridworld(np.zeros((3, 3)), horizon=3, goal=(1, 1))  # centre would pass its goal
    with pytest.raises(InvalidArgumentError, match="not an episode of this world"):
        Tube(other, centre, 1)
    forged = Trajectory(centre.cells, centre.actions, centre.features * 2, centre.ends_at_goal)
    with pytest.raises(InvalidArgumentError, match="not an episode of this world"):
        Tube(world, forged, 1)
    with pytest.raises(InvalidTypeError, match="Trajectory"):
        Tube(world, "centre", 1)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="beta = inf"):
        log_partition(Tube(world, centre, 1), PRIOR.thetas, math.inf)
    with pytest.raises(InvalidArgumentError, match="beta = inf"):
        evaluate_corrections(world, centre, [(1, 1)], PRIOR, THETA_STAR, beta=math.inf)
    with pytest.raises(InvalidArgumentError, match="empty"):
        evaluate_corrections(world, centre, [], PRIOR, THETA_STAR)
    with pytest.raises(InvalidArgumentError, match="shape"):
        log_partition(Tube(world, centre, 1), [1.0, 2.0])
    with pytest.raises(InvalidTypeError, match="Prior"):
        evaluate_corrections(world, centre, [(1, 1)], "prior", THETA_STAR)  # type: ignore[arg-type]
    assert isinstance(PRIOR, Prior)
