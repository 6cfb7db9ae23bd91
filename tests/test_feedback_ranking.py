"""Top-m rankings (Plackett–Luce): m = 1 is a comparison, stage-wise classes, swaps, bad input."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError, UndefinedMeasureError
from csmisspec_theory.feedback import FEEDBACK_TYPES
from csmisspec_theory.feedback.comparison import comparison_problem, evaluate_comparisons, stay_put
from csmisspec_theory.feedback.ranking import RANKING, evaluate_rankings, optimal_rankings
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
def paper_problem():
    world = paper_gridworlds()[1]
    pool = [*master_choice_set(world, PRIOR), stay_put(world)]
    return comparison_problem(world, pool, PRIOR, THETA_STAR)


def _masks(n: int, sets: list[list[int]]) -> np.ndarray:
    out = np.zeros((len(sets), n), dtype=bool)
    for p, s in enumerate(sets):
        out[p, s] = True
    return out


def test_registered() -> None:
    assert FEEDBACK_TYPES["ranking"] is RANKING


def test_a_ranking_of_length_one_is_a_comparison_exactly() -> None:
    problem = paper_problem()
    n = problem.size
    rng = np.random.default_rng(11)
    human = rng.random((40, n)) < 0.6
    human[:, 0] = True
    robot = human | (rng.random((40, n)) < 0.3)  # C_R ⊇ C_H: never DETECTABLE
    for beta in (0.5, 1.0, 2.0):
        rank = evaluate_rankings(problem, robot, human, 1, beta)
        comp = evaluate_comparisons(problem, robot, human, beta)
        assert rank.rankings[:, 0].tolist() == comp.human_choice.tolist()
        assert rank.batch.code.tolist() == comp.code.tolist()
        assert rank.stage_codes[:, 0].tolist() == comp.code.tolist()
        assert rank.batch.probs_h.tobytes() == comp.probs_h.tobytes()
        assert rank.batch.probs_r.tobytes() == comp.probs_r.tobytes()
        assert rank.batch.entropy_change.tobytes() == comp.entropy_change.tobytes()
        assert rank.batch.regret.tobytes() == comp.regret.tobytes()


def test_top_three_belief_is_the_plackett_luce_product_by_hand() -> None:
    problem = paper_problem()
    n = problem.size
    everything = np.ones((1, n), dtype=bool)
    out = evaluate_rankings(problem, everything, everything, 3, beta=1.0)
    listed = out.rankings[0].tolist()
    v = problem.true_values
    assert listed == sorted(range(n), key=lambda i: (-v[i], i))[:3]  # the optimal human's top 3
    logs = []
    for k in range(PRIOR.k):
        u = problem.values[k].tolist()
        left = list(range(n))
        total = 0.0
        for c in listed:
            total += u[c] - math.log(sum(math.exp(u[i]) for i in left))
            left.remove(c)
        logs.append(total)
    top = max(logs)
    by_hand = np.exp(np.array(logs) - top)
    np.testing.assert_allclose(out.batch.probs_h[0], by_hand / by_hand.sum(), rtol=1e-10)


def test_stage_wise_classes_and_a_detectable_later_stage() -> None:
    problem = paper_problem()
    v = problem.true_values
    a, b, c = (int(i) for i in np.argsort(-v, kind="stable")[:3])
    n = problem.size
    # C_R = C_H: every stage EXACT.
    same = _masks(n, [[a, b, c]])
    out = evaluate_rankings(problem, same, same, 3)
    exact = MisspecificationClass.EXACT.int_code
    assert out.stage_codes.tolist() == [[exact] * 3]
    # C_R = {a, b, c}, C_H = {a, c}: stage 1 is A2 (a from a smaller set), stage 2 (c from
    # {b, c} against {c}) is B2: the robot's remaining optimum b is not the human's.
    out = evaluate_rankings(problem, same, _masks(n, [[a, c]]), 2)
    a2, b2 = MisspecificationClass.A2.int_code, MisspecificationClass.B2.int_code
    assert out.stage_codes.tolist() == [[a2, b2]]
    assert out.batch.where("A2").tolist() == [True]  # the ranking's class: its first stage
    assert out.rankings.tolist() == [[a, c]]
    # C_H = {a, b, c}, C_R = {a, c}: stage 2 lists b, which the robot's {c} lacks.
    with pytest.raises(UndefinedMeasureError, match="stage 2 is DETECTABLE"):
        evaluate_rankings(problem, _masks(n, [[a, c]]), same, 2)
    # The robot's set runs out: C_R = {a}, C_H = {a, b}, m = 2.
    with pytest.raises(UndefinedMeasureError, match="stage 2 is DETECTABLE"):
        evaluate_rankings(problem, _masks(n, [[a]]), _masks(n, [[a, b]]), 2)


def _pool(world: Gridworld) -> list:
    master = master_choice_set(world, PRIOR)
    decline = stay_put(world)
    return [*master, decline] if decline not in master else master


@given(world=worlds, data=st.data(), beta=st.sampled_from([0.5, 1.0, 4.0]))
def test_swap_negates_entropy_change_and_regret_when_the_ranking_is_shared(
    world, data, beta
) -> None:
    """A tuple and its swap, wherever the human lists the same ranking in both orientations
    and neither is DETECTABLE: ΔH and regret negate exactly, and E_D = 0 for the symmetric D."""
    pool = _pool(world)
    n = len(pool)
    assume(n >= 2)
    idx = st.sets(st.integers(0, n - 1), min_size=1, max_size=n).map(sorted)
    x, y = data.draw(idx), data.draw(idx)
    m = data.draw(st.integers(1, min(len(x), len(y))))
    problem = comparison_problem(world, pool, PRIOR, THETA_STAR)
    robot, human = _masks(n, [x, y]), _masks(n, [y, x])
    ranks = optimal_rankings(problem, robot, human, m)
    assume(ranks[0].tolist() == ranks[1].tolist())
    try:
        out = evaluate_rankings(problem, robot, human, m, beta)
    except UndefinedMeasureError:
        event("DETECTABLE")
        return
    event(f"m={m}")
    assert out.batch.regret[1] == -out.batch.regret[0]
    assert out.batch.entropy_change[1] == -out.batch.entropy_change[0]
    pair = (tuple(x), tuple(y))
    regret = {pair: float(out.batch.regret[0]), (pair[1], pair[0]): float(out.batch.regret[1])}
    if pair[0] != pair[1]:
        d = SymmetricDistribution.closure([pair])
        assert d.expectation(lambda a, b: regret[(a, b)]) == 0.0


def test_bad_input() -> None:
    problem = paper_problem()
    n = problem.size
    s = _masks(n, [[0, 1, 2]])
    with pytest.raises(InvalidArgumentError, match=r"m must be in 1\.\.\|C_H\| = 1\.\.3"):
        evaluate_rankings(problem, s, s, 4)
    with pytest.raises(InvalidArgumentError, match="m must be"):
        evaluate_rankings(problem, s, s, 0)
    with pytest.raises(InvalidArgumentError, match="twice"):
        evaluate_rankings(problem, s, s, 2, rankings=[[1, 1]])
    with pytest.raises(InvalidArgumentError, match="not in C_H"):
        evaluate_rankings(problem, s, s, 2, rankings=[[1, 3]])
    with pytest.raises(InvalidArgumentError, match="not in C_H"):
        evaluate_rankings(problem, s, s, 2, rankings=[[1, -1]])
    with pytest.raises(InvalidArgumentError, match=r"\(1, 2\) integer"):
        evaluate_rankings(problem, s, s, 2, rankings=[[1, 2, 0]])
    with pytest.raises(InvalidArgumentError, match="shape"):
        evaluate_rankings(problem, s[:, :-1], s, 1)
    with pytest.raises(InvalidArgumentError, match="beta"):
        evaluate_rankings(problem, s, s, 1, beta=float("nan"))
