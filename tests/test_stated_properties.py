"""Properties the suite did not state before issue 25, each derived independently.

Each behaviour below could change with every other test still passing. The expected values come
from the definition (SPEC), by hand or by brute force with plain Python, never from the code
under test: regret scores both plans with ``θ*``; the master set merges feature counts within the
package's ``1e-9`` and no coarser; a ranking's first stage reads the first-ranked option as the
human's choice; satisficing's sampler and its probabilities agree at the threshold itself; and
claim C6 holds only when B3's tail is heavier than both A3's and B2's.
"""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.measures import ChoicePlanner
from csmisspec_theory.feedback.ranking import evaluate_rankings
from csmisspec_theory.models.biases import RandomOrderSatisficing, satisficing
from csmisspec_theory.reproduction.claims import CLAIMS

# --- regret scores both plans with θ* -------------------------------------------------------


def _dot(a: Any, b: Any) -> float:
    return math.fsum(float(x) * float(y) for x, y in zip(a, b, strict=True))


def _brute_plan(options: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The first option whose reward is within 1e-9 of the best (SPEC's tie rule), by loops."""
    values = [_dot(theta, row) for row in options]
    best = max(values)
    return options[next(i for i, v in enumerate(values) if v >= best - 1e-9)]


@given(st.integers(0, 2**32 - 1))
def test_regret_scores_both_plans_with_the_true_parameters(seed: int) -> None:
    """``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))``: both plans are scored with θ*, never with the mean
    each was planned for, through a Planner and through a plain plan function alike."""
    rng = np.random.default_rng(seed)
    options = rng.normal(size=(5, 2))
    prior = cs.Prior(rng.normal(size=(4, 2)))
    belief_h = cs.posterior(options, 0, prior, 2.0)
    belief_r = cs.posterior(options[[0, 3, 4]], 0, prior, 2.0)
    star = rng.normal(size=2)
    expected = _dot(star, _brute_plan(options, belief_h.mean())) - _dot(
        star, _brute_plan(options, belief_r.mean())
    )
    planner = ChoicePlanner(options)
    assert cs.regret(belief_h, belief_r, star, planner) == pytest.approx(expected, abs=1e-9)
    plan_function = planner.__call__  # the plain-callable path of regret
    assert cs.regret(belief_h, belief_r, star, plan_function) == pytest.approx(expected, abs=1e-9)


# --- the master set's de-duplication tolerance ---------------------------------------------


def _two_cell_world(delta: float) -> tuple[cs.Gridworld, cs.Prior]:
    """A 2 × 2 world of horizon 1 where lava-seeking and lava-avoiding parameters part ways.

    Staying put (action N, first in order) enters the start, lava 0.5; moving E enters lava
    0.5 + delta; S enters lava 0.5; the goal is made so costly that no one enters it. So
    ``θ = (+1e4, −1e5, 0)`` moves E and ``θ = (−1e4, −1e5, 0)`` stays, with feature counts
    ``(0.5 + delta, 0, 1)`` and ``(0.5, 0, 1)``: largest difference ``delta``.
    """
    lava = np.array([[0.5, 0.5 + delta], [0.5, 0.0]])
    world = cs.Gridworld(lava, horizon=1)
    return world, cs.Prior([[1e4, -1e5, 0.0], [-1e4, -1e5, 0.0]])


def test_master_set_keeps_choices_further_apart_than_1e_9() -> None:
    # delta = 1e-6 > 1e-9: two choices (a coarse tolerance such as 1e-3 would merge them).
    world, prior = _two_cell_world(1e-6)
    master = cs.master_choice_set(world, prior)
    assert [t.cells for t in master] == [((0, 0), (0, 1)), ((0, 0), (0, 0))]


def test_master_set_merges_choices_within_1e_9_and_keeps_the_first() -> None:
    # delta = 5e-10 ≤ 1e-9: one choice, the first parameter's; the planner still tells the two
    # paths apart (their values differ by 1e4 · 5e-10 = 5e-6, over the action tie tolerance).
    world, prior = _two_cell_world(5e-10)
    plans = cs.optimal_trajectories(world, prior.thetas)
    assert [t.cells for t in plans] == [((0, 0), (0, 1)), ((0, 0), (0, 0))]
    assert [t.cells for t in cs.master_choice_set(world, prior)] == [((0, 0), (0, 1))]


# --- a ranking's first stage ----------------------------------------------------------------


def test_a_rankings_first_stage_reads_the_first_ranked_option() -> None:
    """SPEC §6.2: the robot reads a ranking as successive choices, the first-ranked first; the
    tuple's classification and ``human_choice`` are the first stage's (option 1 here, neither
    the best option 2 nor the last-ranked 0), as the object classifier says."""
    options = [[0.0], [1.0], [2.0], [3.0]]
    prior = cs.Prior([[1.0], [-1.0]])
    problem = cs.ChoiceProblem.linear(options, prior, [1.0], ChoicePlanner(options))
    robot = np.array([[True, True, True, False]])
    human = np.array([[True, True, True, True]])
    out = evaluate_rankings(problem, robot, human, 3, rankings=[[1, 2, 0]])
    assert out.batch.human_choice.tolist() == [1]
    reward = {i: float(options[i][0]) for i in range(4)}
    expected = cs.classify([0, 1, 2], [0, 1, 2, 3], reward, human_choice=1, tol=1e-9)
    assert str(out.batch.classification.classes()[0]) == str(expected.code)
    optimal = evaluate_rankings(problem, human, robot, 2)  # C_H = {0, 1, 2} ⊊ C_R
    assert optimal.rankings.tolist() == [[2, 1]]  # the best of C_H first, then the next
    assert optimal.batch.human_choice.tolist() == [2]


# --- satisficing at the threshold itself ----------------------------------------------------


def _prefix(values: list[float], threshold: float, order: tuple[int, ...]) -> tuple[bool, ...]:
    """The options seen in ``order`` up to and including the first that reaches the threshold
    (value ≥ threshold, the bound itself included), by a plain loop."""
    seen = [False] * len(values)
    for i in order:
        seen[i] = True
        if values[i] >= threshold:
            break
    return tuple(seen)


@given(st.lists(st.integers(-2, 2), min_size=1, max_size=5), st.data())
def test_satisficing_sampler_and_probabilities_agree_at_the_threshold(
    values: list[int], data: st.DataObject
) -> None:
    """With the threshold equal to some option's value, ``log_prob`` is the share of orders
    whose prefix is the set, and the sampler's prefix is the brute-force one, for every order."""
    threshold = float(data.draw(st.sampled_from(values), label="threshold"))
    v = [float(x) for x in values]
    dist = RandomOrderSatisficing(np.array(v), threshold)
    counts: dict[tuple[bool, ...], int] = {}
    orders = list(itertools.permutations(range(len(v))))
    for order in orders:
        expected = _prefix(v, threshold, order)
        assert tuple(satisficing(v, threshold, list(order)).tolist()) == expected
        counts[expected] = counts.get(expected, 0) + 1
    for mask in itertools.product([False, True], repeat=len(v)):
        share = counts.get(mask, 0) / len(orders)
        assert math.exp(dist.log_prob(np.array(mask))) == pytest.approx(share, abs=1e-12)


# --- claim C6's verdict ---------------------------------------------------------------------


def _c6(tails: dict[str, np.ndarray]) -> Any:
    """Claim C6 decided on constructed regret samples (the claim reads only these fields)."""
    big = SimpleNamespace(pooled=lambda attr, cls: tails[str(cls)])
    inputs = SimpleNamespace(
        big=big, rng=np.random.default_rng(0), config=SimpleNamespace(bootstrap=400)
    )
    return CLAIMS["C6"](inputs)  # type: ignore[arg-type]


_LIGHT = np.zeros(400)
_HEAVY = np.concatenate([np.zeros(320), np.full(80, 10.0)])  # p95 = 10, a fifth in the tail


@pytest.mark.parametrize(
    ("a3", "b2", "holds", "parts"),
    [
        (_LIGHT, _LIGHT, True, {"heavier than A3": True, "heavier than B2": True}),
        (_LIGHT, _HEAVY, False, {"heavier than A3": True, "heavier than B2": False}),
        (_HEAVY, _LIGHT, False, {"heavier than A3": False, "heavier than B2": True}),
        (_HEAVY, _HEAVY, False, {"heavier than A3": False, "heavier than B2": False}),
    ],
)
def test_c6_holds_only_when_b3s_tail_is_heavier_than_both(
    a3: np.ndarray, b2: np.ndarray, holds: bool, parts: dict[str, bool]
) -> None:
    claim = _c6({"A3": a3, "B2": b2, "B3": _HEAVY})
    assert claim.holds is holds
    assert dict(claim.parts) == parts
