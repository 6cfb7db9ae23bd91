"""Exact DP: brute-force enumeration and shortest paths as oracles, rollout invariants, batching."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.strategies._grid import gridworlds
from csmisspec_theory.worlds.gridworld import (
    MASTER_SET_TOL,
    Gridworld,
    Trajectory,
    circle_prior,
    master_choice_set,
    optimal_trajectories,
    optimal_trajectory,
    optimal_values,
    rollout,
)

# Independent re-statement of SPEC §3's action list (not imported from the package).
MOVES = [(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)]

tiny_worlds = st.one_of(
    gridworlds(min_rows=3, max_rows=3, min_cols=3, max_cols=3, max_horizon=5),
    gridworlds(min_rows=4, max_rows=4, min_cols=3, max_cols=3, max_horizon=5),
    gridworlds(min_rows=3, max_rows=3, min_cols=4, max_cols=4, max_horizon=5),
    gridworlds(min_rows=4, max_rows=4, min_cols=4, max_cols=4, max_horizon=4),
)
real_thetas = st.lists(
    st.floats(-3.0, 3.0, allow_nan=False, allow_subnormal=False), min_size=3, max_size=3
)
integer_thetas = st.lists(st.integers(-2, 2), min_size=3, max_size=3).map(
    lambda v: [float(x) for x in v]
)


def brute_force(world: Gridworld, theta: list[float]) -> tuple[float, tuple]:
    """Enumerate every action sequence of length ``horizon``; return the optimal return and
    the trajectory chosen by the tie rule (first action within 1e-9 of the best continuation).

    The dynamics are re-implemented here from SPEC §3 (geometry, not the world's graph).
    """
    n_rows, n_cols = world.shape
    horizon = world.horizon
    lava = world.lava.tolist()  # Python floats: the oracle shares no numpy code

    def phi(cell):
        return (lava[cell[0]][cell[1]], 1.0 if cell == world.goal else 0.0, 1.0)

    episodes = []  # (action sequence, cells, return)
    for seq in itertools.product(range(8), repeat=horizon):
        cell = world.start
        cells = [cell]
        total = 0.0
        for a in seq:
            r, c = cell[0] + MOVES[a][0], cell[1] + MOVES[a][1]
            cell = (r, c) if 0 <= r < n_rows and 0 <= c < n_cols else cell
            cells.append(cell)
            f = phi(cell)
            total += theta[0] * f[0] + theta[1] * f[1] + theta[2] * f[2]
            if cell == world.goal:
                break
        episodes.append((seq, tuple(cells), total))
    best = max(e[2] for e in episodes)

    # Tie rule, decided on totals: at each step keep the first action whose best completion is
    # within 1e-9 of the best completion of the current prefix.
    candidates = episodes
    for t in range(horizon):
        if len(candidates[0][1]) <= t + 1:  # the episode has ended (goal reached)
            break
        by_action = {}
        for e in candidates:
            by_action.setdefault(e[0][t], []).append(e)
        top = max(max(e[2] for e in group) for group in by_action.values())
        first = min(a for a, group in by_action.items() if max(e[2] for e in group) >= top - 1e-9)
        candidates = by_action[first]
    return best, candidates[0][1]


@given(tiny_worlds, st.one_of(real_thetas, integer_thetas))
def test_dp_matches_brute_force(world: Gridworld, theta: list[float]) -> None:
    best, cells = brute_force(world, theta)
    traj = optimal_trajectory(world, theta)
    assert optimal_values(world, [theta])[0] == pytest.approx(best, abs=1e-9)
    # The tie rule accepts, at each step, an action up to 1e-9 below the best, so the rolled-out
    # return may trail the optimum by up to horizon · 1e-9 (plus rounding).
    assert traj.return_under(theta) == pytest.approx(best, abs=1e-9 * world.horizon + 1e-12)
    assert traj.cells == cells


@given(
    tiny_worlds,
    st.floats(0.05, 3.0),
    st.floats(-3.0, 3.0),
    st.floats(0.05, 3.0),
)
def test_positive_alive_and_lava_weights_match_brute_force(
    world: Gridworld, w_lava: float, w_goal: float, w_alive: float
) -> None:
    theta = [w_lava, w_goal, w_alive]
    best, cells = brute_force(world, theta)
    assert optimal_trajectory(world, theta).cells == cells
    assert optimal_values(world, [theta])[0] == pytest.approx(best, abs=1e-9)


@pytest.mark.parametrize(
    "theta",
    [
        [-1.0, 2.0, -1.0],
        [1.0, 0.0, 1.0],  # lava and living both pay: avoid the goal, seek lava
        [0.6, -2.0, 0.3],
        [0.0, 1.0, 0.0],  # exact ties everywhere except the goal
        [-2.0, 1.0, 1.0],
        [1.0, 2.0, -1.0],
    ],
)
@pytest.mark.parametrize("shape", [(3, 3), (4, 3), (3, 4)])
def test_dp_matches_brute_force_at_horizon_five(theta: list[float], shape: tuple) -> None:
    lava = np.random.default_rng(7).choice([0.0, 0.25, 0.5, 1.0], size=shape)
    lava[0, 0] = 0.0
    for goal in [(shape[0] - 1, shape[1] - 1), (1, 1)]:
        world = Gridworld(lava, horizon=5, goal=goal)
        best, cells = brute_force(world, theta)
        assert optimal_values(world, [theta])[0] == pytest.approx(best, abs=1e-9)
        assert optimal_trajectory(world, theta).cells == cells


def test_tie_rule_on_exact_ties_by_hand() -> None:
    # Zero reward everywhere: every action ties, so the first action (N) is always taken; from
    # (0, 0) N stays put, so the trajectory stays at the start for the whole horizon.
    world = Gridworld(np.zeros((3, 3)), horizon=4)
    traj = optimal_trajectory(world, [0.0, 0.0, 0.0])
    assert traj.cells == ((0, 0),) * 5
    assert traj.action_names == ("N",) * 4
    # Only the goal pays: the first actions tie (N keeps the goal reachable) until the last two
    # moves, which must be SE, SE.
    traj = optimal_trajectory(world, [0.0, 1.0, 0.0])
    assert traj.action_names == ("N", "N", "SE", "SE")
    assert traj.ends_at_goal


@given(gridworlds(min_rows=2, max_rows=6, min_cols=2, max_cols=6, min_horizon=1, max_horizon=12))
def test_shortest_path_oracle(world: Gridworld) -> None:
    """Lava 0 and θ = (0, 0, −1): the optimal return is −d, d the shortest-path length."""
    flat = Gridworld(
        np.zeros(world.shape), horizon=world.horizon, start=world.start, goal=world.goal
    )
    d = nx.shortest_path_length(flat.graph, flat.start, flat.goal)
    value = optimal_values(flat, [[0.0, 0.0, -1.0]])[0]
    traj = optimal_trajectory(flat, [0.0, 0.0, -1.0])
    # Reaching the goal costs d; missing it costs the whole horizon (no early stop).
    assert value == -min(d, flat.horizon)
    if d < flat.horizon:
        assert traj.ends_at_goal
        assert traj.length == d
    else:  # no better than living out the horizon: N-first ties or out of reach
        assert traj.return_under([0.0, 0.0, -1.0]) == -flat.horizon


def test_shortest_path_oracle_from_every_start() -> None:
    lava = np.zeros((5, 7))
    for start in itertools.product(range(5), range(7)):
        if start == (2, 5):
            continue
        world = Gridworld(lava, horizon=10, start=start, goal=(2, 5))
        d = nx.shortest_path_length(world.graph, start, (2, 5))
        assert optimal_values(world, [[0.0, 0.0, -1.0]])[0] == -d


def recount(world: Gridworld, cells: tuple) -> np.ndarray:
    total = np.zeros(3)
    for cell in cells[1:]:
        total = total + np.array([world.lava[cell], float(cell == world.goal), 1.0])
    return total


@given(
    gridworlds(max_rows=6, max_cols=6, max_horizon=9),
    st.lists(real_thetas, min_size=1, max_size=6),
)
def test_rollouts_are_graph_paths_that_stop_correctly(
    world: Gridworld, thetas: list[list[float]]
) -> None:
    for traj in optimal_trajectories(world, thetas):
        assert traj.cells[0] == world.start
        for a, b, act in zip(traj.cells, traj.cells[1:], traj.action_names, strict=False):
            assert world.graph.has_edge(a, b)
            assert act in world.graph.edges[a, b]["actions"]
        assert world.goal not in traj.cells[1:-1]  # the episode ends on entering the goal
        if traj.ends_at_goal:
            assert traj.cells[-1] == world.goal
            assert traj.length <= world.horizon
        else:
            assert traj.cells[-1] != world.goal
            assert traj.length == world.horizon
        np.testing.assert_allclose(traj.features, recount(world, traj.cells), atol=1e-12)
        assert rollout(world, traj.actions) == traj
        assert np.array_equal(rollout(world, traj.actions).features, traj.features)


@given(
    gridworlds(max_rows=5, max_cols=5, max_horizon=8),
    st.lists(real_thetas, min_size=1, max_size=12),
    st.integers(1, 5),
)
def test_batched_equals_single_and_chunking_is_invisible(
    world: Gridworld, thetas: list[list[float]], chunk: int
) -> None:
    batched = optimal_trajectories(world, thetas)
    chunked = optimal_trajectories(world, thetas, chunk_size=chunk)
    values = optimal_values(world, thetas)
    values_chunked = optimal_values(world, thetas, chunk_size=chunk)
    assert np.array_equal(values, values_chunked)
    for i, theta in enumerate(thetas):
        single = optimal_trajectory(world, theta)
        assert batched[i] == single == chunked[i]
        assert np.array_equal(batched[i].features, single.features)
        assert np.array_equal(chunked[i].features, single.features)
        assert values[i] == optimal_values(world, [theta])[0]


def test_value_and_return_agree_on_paper_world() -> None:
    from csmisspec_theory.worlds.gridworld import paper_gridworlds

    world = paper_gridworlds()[0]
    thetas = circle_prior(72).thetas
    values = optimal_values(world, thetas)
    returns = [
        t.return_under(th)
        for t, th in zip(optimal_trajectories(world, thetas), thetas, strict=True)
    ]
    np.testing.assert_allclose(values, returns, atol=1e-9, rtol=0)


# -- Trajectory ---------------------------------------------------------------------------


def test_trajectory_equality_and_hash_by_cells() -> None:
    world = Gridworld(np.zeros((2, 2)), horizon=2)
    a = rollout(world, ["SE"])
    b = Trajectory(((0, 0), (1, 1)), (3,), [9.0, 9.0, 9.0], False)  # same cells, other data
    assert a == b
    assert hash(a) == hash(b)
    assert len({a, b}) == 1
    assert a != rollout(world, ["E", "S"])
    assert a != "not a trajectory"
    with pytest.raises(AttributeError):
        a.cells = ()  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        a.features[0] = 1.0


def test_trajectory_features_by_hand() -> None:
    lava = np.array([[0.0, 0.5], [0.25, 0.0]])
    world = Gridworld(lava, horizon=3)
    # E to (0, 1) [lava .5], W back to the start (re-entering counts) [0], SE to the goal.
    traj = rollout(world, ["E", "W", "SE"])
    assert traj.cells == ((0, 0), (0, 1), (0, 0), (1, 1))
    assert traj.features.tolist() == [0.5, 1.0, 3.0]
    assert traj.ends_at_goal
    assert traj.length == 3
    assert traj.return_under([-2.0, 10.0, -1.0]) == -1.0 + 10.0 - 3.0


def test_trajectory_validation() -> None:
    with pytest.raises(InvalidArgumentError, match="one entry per move"):
        Trajectory(((0, 0), (0, 1)), (), [0.0, 0.0, 1.0], False)
    with pytest.raises(InvalidArgumentError, match="shape"):
        Trajectory(((0, 0),), (), [0.0, 0.0], False)
    with pytest.raises(InvalidArgumentError, match="at least the start"):
        Trajectory((), (), [0.0, 0.0, 0.0], False)
    world = Gridworld(np.zeros((2, 2)), horizon=2)
    with pytest.raises(InvalidArgumentError, match=r"shape \(3,\)"):
        rollout(world, ["SE"]).return_under([1.0, 2.0])


def test_rollout_validation() -> None:
    world = Gridworld(np.zeros((3, 3)), horizon=3)
    with pytest.raises(InvalidArgumentError, match="after the goal"):
        rollout(world, ["SE", "SE", "N"])
    with pytest.raises(InvalidArgumentError, match="more than the horizon"):
        rollout(world, ["N", "N", "N", "N"])
    with pytest.raises(InvalidArgumentError, match="exactly horizon"):
        rollout(world, ["N"])
    with pytest.raises(InvalidArgumentError, match="one of"):
        rollout(world, ["UP", "N", "N"])
    with pytest.raises(InvalidArgumentError, match=r"0\.\.7"):
        rollout(world, [8, 0, 0])
    with pytest.raises(InvalidTypeError):
        rollout(world, [1.5, 0, 0])


def test_planning_rejects_bad_arguments() -> None:
    world = Gridworld(np.zeros((2, 2)), horizon=2)
    with pytest.raises(InvalidTypeError, match="Gridworld"):
        optimal_trajectories("world", [[0.0, 0.0, 0.0]])  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match=r"\(M, 3\)"):
        optimal_trajectories(world, [0.0, 0.0, 0.0])
    with pytest.raises(InvalidArgumentError, match=r"\(3,\)"):
        optimal_trajectory(world, [[0.0, 0.0, 0.0]])
    with pytest.raises(InvalidArgumentError, match="finite"):
        optimal_trajectory(world, [np.nan, 0.0, 0.0])
    with pytest.raises(InvalidTypeError, match="real numbers"):
        optimal_trajectory(world, ["a", "b", "c"])
    with pytest.raises(InvalidArgumentError, match="chunk_size"):
        optimal_trajectories(world, [[0.0, 0.0, 0.0]], chunk_size=0)
    with pytest.raises(InvalidTypeError, match="chunk_size"):
        optimal_trajectories(world, [[0.0, 0.0, 0.0]], chunk_size=2.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidTypeError, match="Prior"):
        master_choice_set(world, [[0.0, 0.0, 0.0]])  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="dimension 3"):
        master_choice_set(world, Prior([[0.0, 1.0]]))
    assert optimal_trajectories(world, np.zeros((0, 3))) == []
    assert optimal_values(world, np.zeros((0, 3))).shape == (0,)


# -- master set -----------------------------------------------------------------------------


@given(gridworlds(max_rows=5, max_cols=5, max_horizon=8), st.integers(1, 40))
def test_master_set_is_prior_order_deduplicated(world: Gridworld, k: int) -> None:
    prior = circle_prior(k)
    master = master_choice_set(world, prior)
    plans = [optimal_trajectory(world, theta) for theta in prior.thetas]
    # Re-derive the rule: walk the plans in prior order, keep one unless its features are
    # within 1e-9 (max componentwise) of one already kept.
    expected: list[Trajectory] = []
    for plan in plans:
        if all(np.max(np.abs(plan.features - kept.features)) > MASTER_SET_TOL for kept in expected):
            expected.append(plan)
    assert master == expected
    assert len(set(master)) == len(master)
    for a, b in itertools.combinations(master, 2):
        assert np.max(np.abs(a.features - b.features)) > MASTER_SET_TOL


def test_master_set_merges_equal_features_keeps_first() -> None:
    # Lava-free 3 x 3, goal far: with θ = (0, 0, +1) and θ = (1, 0, +1) the robot lives the whole
    # horizon without entering the goal; both plans stay put and tie in features.
    world = Gridworld(np.zeros((3, 3)), horizon=3)
    prior = Prior([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 5.0, -1.0]])
    master = master_choice_set(world, prior)
    assert [m.features.tolist() for m in master] == [[0.0, 0.0, 3.0], [0.0, 1.0, 2.0]]
