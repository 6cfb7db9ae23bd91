"""The tabular world: its DP against brute-force enumeration, and against the gridworld's DP."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.worlds.tabular import (
    TabularPlanner,
    TabularTrajectory,
    TabularWorld,
    tabular_from_gridworld,
    tabular_master_choice_set,
    tabular_optimal_trajectories,
    tabular_optimal_values,
    tabular_rollout,
)


@st.composite
def small_mdps(draw: st.DrawFn, *, per_move: bool) -> TabularWorld:
    """A random deterministic MDP: 2–5 states, 1–3 actions, integer features, 1–4 moves."""
    n_states = draw(st.integers(2, 5))
    n_actions = draw(st.integers(1, 3))
    d = draw(st.integers(1, 3))
    nxt = draw(st.lists(st.integers(0, n_states - 1), min_size=n_states * n_actions,
                        max_size=n_states * n_actions))  # fmt: skip
    shape = (n_states, n_actions, d) if per_move else (n_states, d)
    size = int(np.prod(shape))
    feats = draw(st.lists(st.integers(-2, 2), min_size=size, max_size=size))
    start = draw(st.integers(0, n_states - 1))
    others = [s for s in range(n_states) if s != start]
    terminal = draw(st.lists(st.sampled_from(others), unique=True, max_size=len(others)))
    return TabularWorld(
        np.array(nxt).reshape(n_states, n_actions),
        np.array(feats, dtype=float).reshape(shape),
        sorted(terminal),
        start,
        draw(st.integers(1, 4)),
    )


def brute_force(world: TabularWorld, theta: list[float]) -> tuple[float, tuple[int, ...]]:
    """Every action sequence, in lexicographic order: the best return and the first optimal
    episode's states (with integer data the tie rule picks exactly that one).

    Re-implements the episode rule from its definition with Python numbers only.
    """
    nxt = world.next_state.tolist()
    terminal = set(np.flatnonzero(world.terminal).tolist())
    feats = world.features.tolist()
    best, best_states = -np.inf, ()
    for seq in itertools.product(range(world.n_actions), repeat=world.horizon):
        s, states, ret = world.start, [world.start], 0.0
        for a in seq:
            phi = feats[s][a] if world.features.ndim == 3 else feats[nxt[s][a]]
            ret += sum(t * f for t, f in zip(theta, phi, strict=True))
            s = nxt[s][a]
            states.append(s)
            if s in terminal:
                break
        if ret > best:
            best, best_states = ret, tuple(states)
    return best, best_states


integer_thetas = st.integers(1, 3).flatmap(
    lambda d: st.lists(st.integers(-2, 2).map(float), min_size=d, max_size=d)
)


@given(st.data(), st.booleans())
def test_dp_equals_brute_force_enumeration(data: st.DataObject, per_move: bool) -> None:
    world = data.draw(small_mdps(per_move=per_move))
    theta = data.draw(st.lists(st.integers(-2, 2).map(float), min_size=world.dim,
                               max_size=world.dim))  # fmt: skip
    best, states = brute_force(world, theta)
    traj = tabular_optimal_trajectories(world, [theta])[0]
    assert tabular_optimal_values(world, [theta])[0] == best
    assert traj.return_under(theta) == best
    assert traj.states == states


@given(st.data())
def test_batched_dp_equals_one_theta_at_a_time(data: st.DataObject) -> None:
    world = data.draw(small_mdps(per_move=True))
    thetas = data.draw(st.lists(st.lists(st.floats(-3, 3, allow_subnormal=False),
                                         min_size=world.dim, max_size=world.dim),
                                min_size=1, max_size=6))  # fmt: skip
    together = TabularPlanner(world, chunk_size=4).trajectories(thetas)
    alone = [TabularPlanner(world).trajectories([t])[0] for t in thetas]
    assert together == alone


@given(st.data())
def test_a_trajectory_replays_to_itself(data: st.DataObject) -> None:
    world = data.draw(small_mdps(per_move=True))
    theta = data.draw(st.lists(st.floats(-3, 3, allow_subnormal=False), min_size=world.dim,
                               max_size=world.dim))  # fmt: skip
    traj = tabular_optimal_trajectories(world, [theta])[0]
    again = tabular_rollout(world, list(traj.actions))
    assert again == traj
    assert hash(again) == hash(traj)
    np.testing.assert_array_equal(again.features, traj.features)


def test_gridworld_made_tabular_gives_the_gridworlds_trajectories() -> None:
    world = cs.paper_gridworlds()[0]
    table = tabular_from_gridworld(world)
    prior = cs.circle_prior(72)
    grid = cs.optimal_trajectories(world, prior.thetas)
    tab = tabular_optimal_trajectories(table, prior.thetas)
    n_cols = world.shape[1]
    assert [tuple(r * n_cols + c for r, c in g.cells) for g in grid] == [t.states for t in tab]
    assert all(np.array_equal(g.features, t.features) for g, t in zip(grid, tab, strict=True))
    master = tabular_master_choice_set(table, prior)
    assert [t.states for t in master] == [
        tuple(r * n_cols + c for r, c in g.cells) for g in cs.master_choice_set(world, prior)
    ]


def test_per_move_features_tell_apart_moves_with_the_same_states() -> None:
    # From state 0, action 0 stays (cost 0), action 1 "falls" back to 0 (cost 5): same states.
    world = TabularWorld([[0, 0, 1], [1, 1, 1]], [[[0.0], [5.0], [0.0]], [[0.0], [0.0], [0.0]]],
                         terminal=[1], start=0, horizon=1)  # fmt: skip
    stay, fall = tabular_rollout(world, [0]), tabular_rollout(world, [1])
    assert stay.states == fall.states == (0, 0)
    assert stay != fall
    assert fall.features.tolist() == [5.0]
    assert tabular_rollout(world, ["a2"]).terminated


def test_actions_with_the_same_move_are_one_choice() -> None:
    world = TabularWorld([[1, 1], [1, 1]], [[0.0], [1.0]], terminal=[1], start=0, horizon=2)
    assert tabular_rollout(world, [0]) == tabular_rollout(world, [1])
    assert tabular_rollout(world, [1]).actions == (0,)


def test_master_set_keeps_first_of_equal_feature_counts() -> None:
    # Two routes to the terminal state with equal features: the first is kept.
    world = TabularWorld([[1, 2], [3, 3], [3, 3], [3, 3]], [[0.0], [0.0], [0.0], [1.0]],
                         terminal=[3], start=0, horizon=2)  # fmt: skip
    master = tabular_master_choice_set(world, Prior([[1.0], [2.0], [-1.0]]))
    assert [t.states for t in master] == [(0, 1, 3)]


def test_rollout_refuses_an_incomplete_or_overlong_episode() -> None:
    world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.0], [1.0]], terminal=[2],
                         start=0, horizon=3)  # fmt: skip
    with pytest.raises(InvalidArgumentError, match="exactly horizon"):
        tabular_rollout(world, [1])
    with pytest.raises(InvalidArgumentError, match="after a terminal"):
        tabular_rollout(world, [0, 0, 0])
    with pytest.raises(InvalidArgumentError, match="unknown action"):
        tabular_rollout(world, ["left"])
    with pytest.raises(InvalidArgumentError, match=r"not in 0\.\.1"):
        tabular_rollout(world, [2])


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"next_state": [[3]]}, InvalidArgumentError, r"next_state\[0, 0\] = 3"),
        ({"next_state": [["a"]]}, InvalidTypeError, "integers"),
        ({"features": [[0.0]]}, InvalidArgumentError, "features must be"),
        ({"features": [[np.nan], [0.0]]}, InvalidArgumentError, "finite"),
        ({"terminal": [0]}, InvalidArgumentError, "start 0 is a terminal"),
        ({"terminal": [5]}, InvalidArgumentError, "outside"),
        ({"start": 2}, InvalidArgumentError, "start must be a state"),
        ({"horizon": 0}, InvalidArgumentError, "horizon must be >= 1"),
    ],
)
def test_bad_tables_are_refused(kwargs: dict[str, object], error: type, match: str) -> None:
    args: dict[str, object] = {"next_state": [[1], [1]], "features": [[0.0], [1.0]],
                               "terminal": [1], "start": 0, "horizon": 2}  # fmt: skip
    args.update(kwargs)
    with pytest.raises(error, match=match):
        TabularWorld(**args)  # type: ignore[arg-type]


def test_bad_parameters_and_worlds_are_refused() -> None:
    world = TabularWorld([[1], [1]], [[0.0], [1.0]], terminal=[1], start=0, horizon=2)
    with pytest.raises(InvalidArgumentError, match=r"shape \(M, 1\)"):
        tabular_optimal_trajectories(world, [[1.0, 2.0]])
    with pytest.raises(InvalidArgumentError, match="dimension 1"):
        tabular_master_choice_set(world, cs.circle_prior(8))
    with pytest.raises(InvalidTypeError, match="TabularWorld"):
        tabular_optimal_values(cs.paper_gridworlds()[0], [[1.0]])  # type: ignore[arg-type]
    with pytest.raises(InvalidTypeError, match="Gridworld"):
        tabular_from_gridworld(world)


def test_trajectory_is_a_frozen_value() -> None:
    traj = TabularTrajectory((0, 1), (0,), [1.0, 2.0], True)
    assert traj == TabularTrajectory((0, 1), (0,), [1.0, 2.0], True)
    with pytest.raises(ValueError, match="read-only"):
        traj.features[0] = 3.0
    with pytest.raises(InvalidArgumentError, match="one entry per move"):
        TabularTrajectory((0, 1), (), [1.0], False)


def test_a_tabular_world_sets_up_and_runs_through_the_pipeline() -> None:
    from csmisspec_theory.feedback.demonstration import evaluate_paper_setting
    from csmisspec_theory.worlds.setup import pair_masks, setup_world

    world = tabular_from_gridworld(cs.paper_gridworlds()[1])
    grid = setup_world(
        "g", cs.paper_gridworlds()[1], cs.circle_prior(24), cs.default_theta_star(24)
    )
    tab = setup_world("t", world, cs.circle_prior(24), cs.default_theta_star(24))
    np.testing.assert_array_equal(tab.problem.values, grid.problem.values)
    n = len(tab.master)
    robot, human = pair_masks([(tuple(range(n)), (0, 1))], n)
    a = evaluate_paper_setting(tab.problem, robot, human, 1.0)
    b = evaluate_paper_setting(grid.problem, robot, human, 1.0)
    np.testing.assert_array_equal(a.regret, b.regret)
    np.testing.assert_array_equal(a.entropy_change, b.entropy_change)
    with pytest.raises(InvalidArgumentError, match="dimension 3"):
        setup_world("t", world, Prior([[1.0]]), [1.0])
    with pytest.raises(InvalidTypeError, match="Gridworld or a TabularWorld"):
        setup_world("t", object(), cs.circle_prior(8), [1.0, 1.0, 1.0])  # type: ignore[arg-type]


def test_a_sweep_task_names_exactly_one_world() -> None:
    from csmisspec_theory.sweeps.tasks import TaskSpec

    args = {"key": "0" * 16, "world": "w", "paper_world": None, "lava": None, "cls": "A1",
            "beta": 1.0, "beta_h": float("inf"), "arm": "paper", "k": 8, "seed": 0, "chunk": 0,
            "start": 0, "count": 1}  # fmt: skip
    spec = TaskSpec(**{**args, "ecosystem": "minigrid:LavaGapS7"})  # type: ignore[arg-type]
    other = TaskSpec(**{**args, "ecosystem": "minigrid:LavaGapS6"})  # type: ignore[arg-type]
    assert spec.entropy() != other.entropy()  # the world enters the task's seed
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        TaskSpec(**{**args, "paper_world": 0, "ecosystem": "minigrid:X"})  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        TaskSpec(**args)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="not a world name"):
        TaskSpec(**{**args, "ecosystem": "atari:Pong"})  # type: ignore[arg-type]
