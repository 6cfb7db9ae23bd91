"""Comparison (best-of-K) feedback: identities, anti-symmetry, the theorem, bad input."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback import FEEDBACK_TYPES, evaluate_pair
from csmisspec_theory.feedback.comparison import (
    COMPARISON,
    comparison_problem,
    evaluate_comparisons,
    inattention_masks,
    stay_put,
    unshown_masks,
)
from csmisspec_theory.models import OptimalHuman
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    circle_prior,
    default_theta_star,
    master_choice_set,
    paper_gridworlds,
)

K = 16
PRIOR = circle_prior(K)
THETA_STAR = default_theta_star(K)
worlds = gridworlds(min_rows=2, max_rows=4, min_cols=2, max_cols=4, min_horizon=2, max_horizon=6)


@functools.cache
def paper_pool() -> tuple[Gridworld, list]:
    world = paper_gridworlds()[0]
    return world, [*master_choice_set(world, PRIOR), stay_put(world)]


def test_registered() -> None:
    assert FEEDBACK_TYPES["comparison"] is COMPARISON


def test_stay_put_is_the_zero_move_option() -> None:
    world = Gridworld(np.zeros((3, 3)), start=(1, 1))
    t = stay_put(world)
    assert t.cells == ((1, 1),)
    assert t.length == 0
    assert not t.ends_at_goal
    assert t.features.tolist() == [0.0, 0.0, 0.0]
    assert t.return_under(THETA_STAR) == 0.0


@pytest.mark.parametrize("beta", [0.5, 1.0, 3.0])
def test_best_of_two_is_the_demonstration_posterior_on_a_two_element_set(beta: float) -> None:
    """Exact identity: the comparison of a, b is a demonstration from {a, b}, bit for bit, and
    its belief is the logistic posterior ``p_k σ(±β θ_k·(φ_a − φ_b))`` normalised (by hand)."""
    world, pool = paper_pool()
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    for a, b in [(0, 1), (1, len(pool) - 1), (0, len(pool) - 1)]:
        shown = np.zeros((1, len(pool)), dtype=bool)
        shown[0, [a, b]] = True
        batch = evaluate_comparisons(problem, shown, shown, beta)
        demo = evaluate_pair(world, [pool[a], pool[b]], [pool[a], pool[b]], THETA_STAR, PRIOR, beta)
        assert batch.probs_h[0].tobytes() == demo.belief_h.probs.tobytes()
        assert batch.probs_r[0].tobytes() == demo.belief_r.probs.tobytes()
        assert float(batch.regret[0]) == 0.0 == demo.regret
        chosen = int(batch.human_choice[0])
        other = b if chosen == a else a
        diff = pool[chosen].features - pool[other].features
        lik = [1.0 / (1.0 + math.exp(-beta * float(th @ diff))) for th in PRIOR.thetas]
        by_hand = np.array(lik) / sum(lik)
        np.testing.assert_allclose(batch.probs_h[0], by_hand, rtol=1e-12, atol=0)


def _pool(world: Gridworld) -> list:
    master = master_choice_set(world, PRIOR)
    decline = stay_put(world)
    return [*master, decline] if decline not in master else master


@given(world=worlds, data=st.data(), beta=st.sampled_from([0.5, 1.0, 4.0]))
def test_swapping_the_two_scenarios_negates_entropy_change_and_regret(world, data, beta) -> None:
    """Inattention ⟨Q, A⟩ and its swap ⟨A, Q⟩ (an unshown option): wherever the human picks the
    same option in both orientations, ΔH and regret negate exactly, and the symmetric D on the
    pair has expected regret and ΔH exactly 0 (Theorem 1)."""
    pool = _pool(world)
    n = len(pool)
    assume(n >= 2)
    shown = data.draw(st.sets(st.integers(0, n - 1), min_size=2, max_size=n).map(sorted))
    attended = data.draw(st.sets(st.sampled_from(shown), min_size=1, max_size=len(shown) - 1))
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    r1, h1 = inattention_masks(n, shown, attended)
    r2, h2 = unshown_masks(n, sorted(attended), sorted(set(shown) - attended))
    assert (r2 == h1).all()  # the swap, by construction
    assert (h2 == r1).all()
    human = OptimalHuman(1e-9)
    from_q = int(human.choose(problem.true_values, r2, h2)[0])
    if from_q not in attended:  # the human's choice from Q is unknown to a robot assuming A
        with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
            evaluate_comparisons(problem, r2, h2, beta)
        event("swap DETECTABLE")
        return
    batch = evaluate_comparisons(problem, np.concatenate([r1, r2]), np.concatenate([h1, h2]), beta)
    assume(int(batch.human_choice[0]) == int(batch.human_choice[1]))
    event(str(batch.classification.classes()[0]))
    assert batch.regret[1] == -batch.regret[0]
    assert batch.entropy_change[1] == -batch.entropy_change[0]
    q, a = tuple(shown), tuple(sorted(attended))
    regret = {(q, a): float(batch.regret[0]), (a, q): float(batch.regret[1])}
    dh = {(q, a): float(batch.entropy_change[0]), (a, q): float(batch.entropy_change[1])}
    d = SymmetricDistribution.closure([(q, a)])
    assert d.expectation(lambda x, y: regret[(x, y)]) == 0.0
    assert d.expectation(lambda x, y: dh[(x, y)]) == 0.0


def test_inattention_to_the_best_shown_option_is_b2_with_positive_regret_possible() -> None:
    """A worked case: the human missed the option it would have preferred (class B2)."""
    world, pool = paper_pool()
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    v = problem.true_values
    order = np.argsort(-v, kind="stable")
    best, worse = int(order[0]), int(order[1])
    r, h = inattention_masks(len(pool), [best, worse], [worse])
    batch = evaluate_comparisons(problem, r, h)
    assert [str(c) for c in batch.classification.classes()] == ["B2"]
    assert int(batch.human_choice[0]) == worse


def test_an_unshown_better_option_is_detectable() -> None:
    world, pool = paper_pool()
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    order = np.argsort(-problem.true_values, kind="stable")
    r, h = unshown_masks(len(pool), [int(order[1]), int(order[2])], [int(order[0])])
    with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
        evaluate_comparisons(problem, r, h)


def test_bad_input() -> None:
    world, pool = paper_pool()
    n = len(pool)
    with pytest.raises(InvalidArgumentError, match="more than once"):
        comparison_problem(world, [pool[0], pool[0]], PRIOR, THETA_STAR)
    with pytest.raises(InvalidArgumentError, match="proper subset"):
        inattention_masks(n, [0, 1], [0, 1])
    with pytest.raises(InvalidArgumentError, match="proper subset"):
        inattention_masks(n, [0, 1], [2])
    with pytest.raises(InvalidArgumentError, match="at least 2"):
        inattention_masks(n, [0], [0])
    with pytest.raises(InvalidArgumentError, match="must not meet"):
        unshown_masks(n, [0, 1], [1])
    with pytest.raises(InvalidArgumentError, match="more than once"):
        unshown_masks(n, [0, 0, 1], [2])
    with pytest.raises(InvalidArgumentError, match=r"0\.\."):
        unshown_masks(n, [0, n], [1])
    with pytest.raises(InvalidArgumentError, match="empty"):
        unshown_masks(n, [], [1])
    with pytest.raises(InvalidTypeError):
        unshown_masks(n, [0, 1.5], [2])
    with pytest.raises(InvalidTypeError, match="Gridworld"):
        stay_put("world")  # type: ignore[arg-type]
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    r, h = inattention_masks(n, [0, 1], [0])
    with pytest.raises(InvalidArgumentError, match="beta"):
        evaluate_comparisons(problem, r, h, beta=-1.0)


def test_zero_expected_regret_over_every_inattention_pair_of_a_query() -> None:
    """Theorem 1, exactly, on an enumerable support: D uniform over every ⟨Q, A⟩ with A ⊊ Q
    holding Q's best (so the human's choice is the same from A and from Q) and the swaps."""
    world, pool = paper_pool()
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    n = len(pool)
    shown = list(range(n))
    v = problem.true_values
    best = max(shown, key=lambda i: (v[i], -i))
    others = [i for i in shown if i != best]
    pairs = []
    for size in range(len(others)):
        for rest in itertools.combinations(others, size):
            pairs.append((tuple(shown), tuple(sorted((best, *rest)))))
    masks = [inattention_masks(n, q, a) for q, a in pairs]
    robot = np.vstack([np.vstack([r, h]) for r, h in masks])  # each pair, then its swap
    human = np.vstack([np.vstack([h, r]) for r, h in masks])
    batch = evaluate_comparisons(problem, robot, human)
    assert len(set(batch.human_choice.tolist())) == 1
    regret, dh = {}, {}
    for p, (q, a) in enumerate(pairs):
        regret[(q, a)], regret[(a, q)] = float(batch.regret[2 * p]), float(batch.regret[2 * p + 1])
        dh[(q, a)], dh[(a, q)] = (float(x) for x in batch.entropy_change[2 * p : 2 * p + 2])
    d = SymmetricDistribution.closure(pairs)
    assert len(d.pairs) == 2 * len(pairs) == 2 * (2 ** (n - 1) - 1)
    assert d.expectation(lambda x, y: regret[(x, y)]) == 0.0
    assert d.expectation(lambda x, y: dh[(x, y)]) == 0.0
    assert any(r != 0.0 for r in regret.values())  # not a trivial zero
