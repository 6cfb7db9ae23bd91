"""Pair evaluation: hand-derived values, anti-symmetry, batch invariance and bad input."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.results import PairEvaluation
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback import evaluate_pair, evaluate_pairs
from csmisspec_theory.strategies._grid import gridworlds
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    circle_prior,
    default_theta_star,
    goal_bias_gridworld,
    master_choice_set,
    optimal_trajectory,
    paper_gridworlds,
)


@functools.cache
def paper_setup(i: int) -> tuple[Gridworld, list]:
    world = paper_gridworlds()[i]
    return world, master_choice_set(world, circle_prior(72))


def same(a: PairEvaluation, b: PairEvaluation) -> None:
    """Every field equal to the last bit (human_choice_index is relative to the master)."""
    assert a.entropy_change == b.entropy_change
    assert a.regret == b.regret
    assert a.classification == b.classification
    assert a.human_choice == b.human_choice
    assert a.belief_h.probs.tobytes() == b.belief_h.probs.tobytes()
    assert a.belief_r.probs.tobytes() == b.belief_r.probs.tobytes()
    assert a.mean_h.tobytes() == b.mean_h.tobytes()
    assert a.mean_r.tobytes() == b.mean_r.tobytes()
    assert a.plan_h == b.plan_h
    assert a.plan_r == b.plan_r
    assert a.return_h == b.return_h
    assert a.return_r == b.return_r


def posterior_by_hand(features: list, chosen: int, thetas: np.ndarray) -> np.ndarray:
    """Eq. 2 with a uniform prior, in plain Python floats."""
    logs = []
    for th in thetas:
        rewards = [sum(t * f for t, f in zip(th, row, strict=True)) for row in features]
        top = max(rewards)
        logs.append(rewards[chosen] - top - math.log(sum(math.exp(r - top) for r in rewards)))
    top = max(logs)
    weights = [math.exp(v - top) for v in logs]
    total = sum(weights)
    return np.array([w / total for w in weights])


def test_values_by_hand() -> None:
    world = paper_gridworlds()[1]
    prior = circle_prior(24)
    ts = default_theta_star(24)
    master = master_choice_set(world, prior)
    values = [t.return_under(ts) for t in master]
    best = int(np.argmax(values))
    others = [i for i in range(len(master)) if i != best]
    robot = sorted([best, others[0]])
    human = sorted([best, others[0], others[1]])
    ev = evaluate_pairs(world, master, [(robot, human)], ts, prior)[0]
    assert ev.classification.code is MisspecificationClass.A1
    assert ev.human_choice == master[best]
    assert ev.human_choice_index == best
    feats_h = [master[i].features.tolist() for i in human]
    feats_r = [master[i].features.tolist() for i in robot]
    b_h = posterior_by_hand(feats_h, human.index(best), prior.thetas)
    b_r = posterior_by_hand(feats_r, robot.index(best), prior.thetas)
    np.testing.assert_allclose(ev.belief_h.probs, b_h, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ev.belief_r.probs, b_r, rtol=1e-12, atol=1e-15)

    def entropy(p: np.ndarray) -> float:
        return -sum(x * math.log(x) for x in p if x > 0)

    assert ev.entropy_change == pytest.approx(entropy(b_h) - entropy(b_r), abs=1e-12)
    mean_h, mean_r = b_h @ prior.thetas, b_r @ prior.thetas
    np.testing.assert_allclose(ev.mean_h, mean_h, atol=1e-12)
    np.testing.assert_allclose(ev.mean_r, mean_r, atol=1e-12)
    plan_h = optimal_trajectory(world, ev.mean_h)
    plan_r = optimal_trajectory(world, ev.mean_r)
    assert ev.plan_h == plan_h
    assert ev.plan_r == plan_r
    expected = float(ts @ plan_h.features - ts @ plan_r.features)
    assert ev.regret == pytest.approx(expected, abs=1e-12)


def a1_tuple(draw: st.DrawFn, master: list, theta_star: np.ndarray) -> tuple[list, list]:
    """An A1 tuple built from the definition: C_R ⊊ C_H, both holding an optimal element."""
    values = [t.return_under(theta_star) for t in master]
    best = int(np.argmax(values))
    rest = [i for i in range(len(master)) if i != best]
    extra = draw(st.lists(st.sampled_from(rest), min_size=1, unique=True))
    split = draw(st.integers(0, len(extra) - 1))
    robot = sorted([best, *extra[:split]])
    human = sorted([best, *extra])
    return robot, human


@given(
    gridworlds(min_rows=2, max_rows=5, min_cols=2, max_cols=5, min_horizon=2, max_horizon=7),
    st.integers(6, 36),
    st.data(),
)
def test_swap_negates_regret_and_entropy_change_exactly(
    world: Gridworld, k: int, data: st.DataObject
) -> None:
    prior = circle_prior(k)
    ts = default_theta_star(k)
    master = master_choice_set(world, prior)
    assume(len(master) >= 2)
    robot, human = a1_tuple(data.draw, master, ts)
    a1, a2 = evaluate_pairs(world, master, [(robot, human), (human, robot)], ts, prior)
    assert a1.classification.code is MisspecificationClass.A1
    assert a2.classification.code is MisspecificationClass.A2
    assert a1.human_choice == a2.human_choice
    assert a2.regret == -a1.regret
    assert a2.entropy_change == -a1.entropy_change
    single = evaluate_pair(world, [master[i] for i in human], [master[i] for i in robot], ts, prior)
    same(single, a2)


@given(st.data())
def test_batching_never_changes_a_row(data: st.DataObject) -> None:
    world, master = paper_setup(data.draw(st.integers(0, 3)))
    prior = circle_prior(72)
    ts = default_theta_star()
    n = len(master)
    values = [t.return_under(ts) for t in master]
    pairs = []
    for _ in range(data.draw(st.integers(1, 8))):
        human = data.draw(st.lists(st.integers(0, n - 1), min_size=1, unique=True))
        c_h = max(human, key=lambda i: (values[i], -i))  # contains the human's choice
        robot = data.draw(st.lists(st.integers(0, n - 1), unique=True))
        pairs.append((sorted({c_h, *robot}), sorted(human)))
    batch = evaluate_pairs(world, master, pairs, ts, prior)
    order = data.draw(st.permutations(range(len(pairs))))
    shuffled = evaluate_pairs(
        world, master, [pairs[i] for i in order], ts, prior, chunk_size=data.draw(st.integers(1, 4))
    )
    masks = []
    for robot, human in pairs:
        r, h = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        r[robot], h[human] = True, True
        masks.append((r, h))
    by_mask = evaluate_pairs(world, master, masks, ts, prior)
    for p, (robot, human) in enumerate(pairs):
        single = evaluate_pair(
            world, [master[i] for i in robot], [master[i] for i in human], ts, prior
        )
        same(batch[p], single)
        same(batch[p], by_mask[p])
        same(shuffled[order.index(p)], batch[p])
        assert batch[p].human_choice_index == master.index(batch[p].human_choice)


def test_goal_bias_gives_claim_c8_by_direct_computation() -> None:
    """Claim C8 in the fifth world, recomputed from SPEC §2.3 and §2.5 with plain numpy."""
    world = goal_bias_gridworld()
    prior = circle_prior()
    ts = default_theta_star()
    master = master_choice_set(world, prior)
    human = [t for t in master if t.ends_at_goal]
    c_h = max(human, key=lambda t: t.return_under(ts))
    thetas = prior.thetas

    def belief(choice_set: list) -> np.ndarray:  # β = 1
        feats = np.stack([t.features for t in choice_set])
        log_lik = thetas @ c_h.features - np.logaddexp.reduce(thetas @ feats.T, axis=1)
        unnorm = prior.weights * np.exp(log_lik - log_lik.max())
        return unnorm / unnorm.sum()

    def entropy(p: np.ndarray) -> float:
        q = p[p > 0]
        return float(-(q * np.log(q)).sum())

    b_h, b_r = belief(human), belief(master)
    plan_h = optimal_trajectory(world, b_h @ thetas)
    plan_r = optimal_trajectory(world, b_r @ thetas)
    entropy_change = entropy(b_h) - entropy(b_r)
    regret = plan_h.return_under(ts) - plan_r.return_under(ts)

    ev = evaluate_pair(world, master, human, ts, prior)
    assert ev.classification.code is MisspecificationClass.B2
    assert ev.human_choice == c_h
    assert ev.entropy_change == pytest.approx(entropy_change, abs=1e-12)
    assert ev.regret == pytest.approx(regret, abs=1e-12)
    assert entropy_change < 0  # C8: the misspecified robot is underconfident ...
    assert regret > 0  # ... and does worse
    # The mechanism the docs describe: with the correct C_H the mean parameters keep to the
    # lava-free start; the robot that assumed the human could have done so follows c_H instead.
    assert not plan_h.ends_at_goal
    assert plan_h.features[0] == 0.0
    assert plan_r == c_h


def test_detectable_tuple_is_an_error() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior()
    ts = default_theta_star()
    master = master_choice_set(world, prior)
    values = [t.return_under(ts) for t in master]
    best = int(np.argmax(values))
    other = next(i for i in range(len(master)) if i != best)
    ok = ([best], [best, other])
    with pytest.raises(UndefinedMeasureError, match=r"pairs\[1\] is DETECTABLE"):
        evaluate_pairs(world, master, [ok, ([other], [best, other])], ts, prior)
    with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
        evaluate_pair(world, [master[other]], [master[best]], ts, prior)


def test_bad_input() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior()
    ts = default_theta_star()
    master = master_choice_set(world, prior)
    n = len(master)
    cases = [
        ((world, master, [([0], [n])], ts, prior), InvalidArgumentError, "outside the master"),
        ((world, master, [([0, 0], [0])], ts, prior), InvalidArgumentError, "more than once"),
        ((world, master, [([], [0])], ts, prior), InvalidArgumentError, "robot set is empty"),
        (
            (world, master, [(np.ones(n + 1, dtype=bool), [0])], ts, prior),
            InvalidArgumentError,
            "shape",
        ),
        ((world, master, [([0.5], [0])], ts, prior), InvalidTypeError, "integer"),
        ((world, master, [([0],)], ts, prior), InvalidTypeError, r"\(robot, human\)"),
        ((world, [], [], ts, prior), InvalidArgumentError, "master is empty"),
        ((world, ["x"], [], ts, prior), InvalidTypeError, "Trajectory"),
        ((world, master, [], [1.0, 2.0], prior), InvalidArgumentError, "theta_star"),
        ((world, master, [], ts, "prior"), InvalidTypeError, "Prior"),
        (("world", master, [], ts, prior), InvalidTypeError, "Gridworld"),
    ]
    for args, error, match in cases:
        with pytest.raises(error, match=match):
            evaluate_pairs(*args)
    with pytest.raises(InvalidArgumentError, match="beta"):
        evaluate_pairs(world, master, [([0], [0])], ts, prior, beta=-1.0)
    with pytest.raises(InvalidArgumentError, match="human is empty"):
        evaluate_pair(world, master[:1], [], ts, prior)
    with pytest.raises(InvalidTypeError, match="robot"):
        evaluate_pair(world, [1], master[:1], ts, prior)  # type: ignore[list-item]
    with pytest.raises(InvalidArgumentError, match="more than once"):
        evaluate_pair(world, [master[0], master[0]], master[:1], ts, prior)
    assert evaluate_pairs(world, master, [], ts, prior) == []
