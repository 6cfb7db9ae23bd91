"""World state: reachable cells and θ-dependent values against brute force, T_R ≠ T_H, swaps."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from csmisspec_theory.core.choices import classify
from csmisspec_theory.core.inference import posterior_values
from csmisspec_theory.core.symmetry import SymmetricDistribution
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback import FEEDBACK_TYPES
from csmisspec_theory.feedback.world_state import (
    WORLD_STATE,
    cell_values,
    evaluate_world_state,
    reachable_cells,
    world_state_problem,
)
from csmisspec_theory.strategies import gridworlds
from csmisspec_theory.worlds.gridworld import Gridworld, circle_prior, default_theta_star

K = 12
PRIOR = circle_prior(K)
THETA_STAR = default_theta_star(K)
tiny = gridworlds(min_rows=1, max_rows=3, min_cols=2, max_cols=4, min_horizon=1, max_horizon=2)
moves = st.integers(1, 4)
thetas = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3)


@functools.cache
def _brute(world: Gridworld, t: int) -> dict[tuple[int, int], list[np.ndarray]]:
    """End cell -> feature counts of every episode of ``t`` moves (cut at the goal)."""
    succ = world.successor_table()
    goal, start = world.state_index(world.goal), world.state_index(world.start)
    feats = world.features.reshape(-1, 3)
    out: dict[tuple[int, int], list[np.ndarray]] = {}
    for acts in itertools.product(range(8), repeat=t):
        s, phi = start, np.zeros(3)
        for a in acts:
            s = int(succ[s, a])
            phi = phi + feats[s]
            if s == goal:
                break
        out.setdefault(world.cell(s), []).append(phi)
    return out


def _brute_values(world: Gridworld, t: int, theta: np.ndarray) -> dict[tuple[int, int], float]:
    return {c: max(float(theta @ f) for f in fs) for c, fs in _brute(world, t).items()}


def test_registered() -> None:
    assert FEEDBACK_TYPES["world_state"] is WORLD_STATE


@given(world=tiny, t=moves, theta=thetas)
def test_reachable_set_and_values_equal_brute_force(world, t, theta) -> None:
    th = np.array(theta)
    brute = _brute_values(world, t, th)
    cells = reachable_cells(world, t)
    assert cells == sorted(brute)  # exactly the brute-force set, in row-major order
    got = cell_values(world, t, th[None, :])[0]
    np.testing.assert_allclose(got, [brute[c] for c in cells], rtol=1e-12, atol=1e-12)


def test_a_hand_example() -> None:
    """1 × 3 corridor, start left, goal right (two cells away): one move stays or steps right;
    two moves can also enter the goal."""
    world = Gridworld(np.array([[0.0, 0.5, 0.0]]), horizon=3)
    assert reachable_cells(world, 1) == [(0, 0), (0, 1)]
    assert reachable_cells(world, 2) == [(0, 0), (0, 1), (0, 2)]
    th = np.array([[-1.0, 2.0, -0.5]])
    # By hand, θ = (-1, 2, -0.5), cell rewards (0,0): -0.5, (0,1): -1.0, goal: 1.5:
    #   (0,0): stay,stay = 2(-0.5) = -1.0; E,W = (-0.5 - 0.5) + (-0.5) = -1.5 -> -1.0
    #   (0,1): stay,E = -0.5 + (-1.0) = -1.5; E,stay = 2(-1.0) = -2.0 -> -1.5
    #   (0,2): E,E = -1.0 + (2 - 0.5) = 0.5
    np.testing.assert_allclose(cell_values(world, 2, th)[0], [-1.0, -1.5, 0.5])


shifts = st.integers(1, 3)


@given(world=tiny, t_r=moves, shift=shifts, j=st.integers(0, K - 1))
def test_tuples_match_the_explicit_computation(world, t_r, shift, j) -> None:
    """Classes from the classifier on brute-force cells and values; beliefs from
    ``posterior_values`` on brute-force value matrices (the human's and the robot's horizon)."""
    t_h = 1 + (t_r - 1 + shift) % 4  # T_H != T_R, by construction
    theta_star = PRIOR.thetas[j]
    c_r, c_h = sorted(_brute(world, t_r)), sorted(_brute(world, t_h))
    v_h, v_r = _brute_values(world, t_h, theta_star), _brute_values(world, t_r, theta_star)
    reward = {c: v_h[c] if c in v_h else v_r[c] for c in set(c_r) | set(c_h)}
    expected = classify(c_r, c_h, reward, tol=1e-9)
    event(str(expected.code))
    if expected.detectable:
        with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
            evaluate_world_state(world, PRIOR, theta_star, t_robot=t_r, t_human=t_h)
        return
    batch = evaluate_world_state(world, PRIOR, theta_star, t_robot=t_r, t_human=t_h, beta=1.3)
    assert str(batch.classification.classes()[0]) == str(expected.code)
    chosen = expected.human_choice
    for cells, t, probs in ((c_h, t_h, batch.probs_h[0]), (c_r, t_r, batch.probs_r[0])):
        u = np.array([[_brute_values(world, t, th)[c] for c in cells] for th in PRIOR.thetas])
        direct = posterior_values(u, cells.index(chosen), PRIOR, 1.3).probs
        np.testing.assert_allclose(probs, direct, rtol=1e-10, atol=1e-15)


@given(world=tiny, t_r=moves, shift=shifts, j=st.integers(0, K - 1))
def test_swap_negates_the_measures_when_the_final_cell_is_shared(world, t_r, shift, j) -> None:
    """⟨T_R, T_H⟩ and its swap: where the human ends in the same cell in both, ΔH and regret
    negate exactly (even when the sets are EQUAL and only the grounding differs)."""
    t_h = 1 + (t_r - 1 + shift) % 4
    theta_star = PRIOR.thetas[j]
    try:
        one = evaluate_world_state(world, PRIOR, theta_star, t_robot=t_r, t_human=t_h)
        two = evaluate_world_state(world, PRIOR, theta_star, t_robot=t_h, t_human=t_r)
    except UndefinedMeasureError:
        event("DETECTABLE")
        return
    p1, _, _, _ = world_state_problem(world, PRIOR, theta_star, t_robot=t_r, t_human=t_h)
    p2, _, _, _ = world_state_problem(world, PRIOR, theta_star, t_robot=t_h, t_human=t_r)
    assert p1.elements == p2.elements  # the same cells: the union of the two reachable sets
    if int(one.human_choice[0]) != int(two.human_choice[0]):
        event("different cells")
        return
    event(str(one.classification.classes()[0]))
    assert two.regret[0] == -one.regret[0]
    assert two.entropy_change[0] == -one.entropy_change[0]
    reg = {((t_r,), (t_h,)): float(one.regret[0]), ((t_h,), (t_r,)): float(two.regret[0])}
    d = SymmetricDistribution.closure([((t_r,), (t_h,))])
    assert d.expectation(lambda x, y: reg[(x, y)]) == 0.0


def test_bad_input() -> None:
    world = Gridworld(np.zeros((1, 4)), horizon=4)
    with pytest.raises(InvalidArgumentError, match="moves must be an integer >= 1, got 0"):
        reachable_cells(world, 0)
    with pytest.raises(InvalidArgumentError, match="moves must be"):
        evaluate_world_state(world, PRIOR, THETA_STAR, t_robot=-1, t_human=2)
    with pytest.raises(InvalidTypeError, match="Gridworld"):
        reachable_cells("world", 2)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="shape"):
        cell_values(world, 2, [1.0, 2.0])
    # The goal (0, 3) is three moves away: a human with T_H = 3 who reaches it is DETECTABLE
    # to a robot assuming one move (the goal is worth 2 under θ*, so the human goes there).
    assert (0, 3) not in reachable_cells(world, 1)
    with pytest.raises(UndefinedMeasureError, match="DETECTABLE"):
        evaluate_world_state(world, PRIOR, THETA_STAR, t_robot=1, t_human=3)
    assert math.isfinite(THETA_STAR[0])


def _predecessor_best(world: Gridworld, t: int, thetas: np.ndarray) -> np.ndarray:
    """The best-return DP over each cell's predecessor list (the graph's edges), move by move."""
    from csmisspec_theory.feedback.correction import pred_table

    table = pred_table(world)  # distinct predecessors, padded with a column of -inf
    goal, start = world.state_index(world.goal), world.state_index(world.start)
    reward = thetas @ world.features.reshape(-1, 3).T
    m, n = thetas.shape[0], world.n_states
    alive = np.full((m, n + 1), -np.inf)
    alive[:, start] = 0.0
    at_goal = np.full(m, -np.inf)
    for _ in range(t):
        nxt = alive[:, table].max(axis=2) + reward
        at_goal = np.maximum(at_goal, nxt[:, goal])
        nxt[:, goal] = -np.inf
        alive = np.concatenate([nxt, np.full((m, 1), -np.inf)], axis=1)
    alive = alive[:, :n]
    alive[:, goal] = at_goal
    return alive


@pytest.mark.parametrize(
    ("shape", "start", "goal", "t"),
    [
        ((30, 30), (0, 0), (29, 29), 45),
        ((9, 40), (4, 20), (0, 0), 30),
        ((1, 12), (0, 5), (0, 0), 9),
    ],
)
def test_values_equal_the_predecessor_list_dp_on_larger_grids(
    shape: tuple[int, int], start: tuple[int, int], goal: tuple[int, int], t: int
) -> None:
    """The shifted-view DP (fast on 200 × 200 grids, issue 25) takes its maximum over exactly
    the graph's predecessors, so it matches the predecessor-list DP: reachable cells and values,
    while the reachable box grows and after it covers the grid."""
    rng = np.random.default_rng(1)
    world = Gridworld(rng.random(shape), start=start, goal=goal)
    thetas = np.vstack([PRIOR.thetas, rng.normal(size=(3, 3))])
    ref = _predecessor_best(world, t, thetas)
    reach = np.isfinite(ref[0])
    assert reachable_cells(world, t) == [world.cell(int(s)) for s in np.flatnonzero(reach)]
    np.testing.assert_allclose(cell_values(world, t, thetas), ref[:, reach], rtol=1e-12, atol=0)
