"""The ecosystem adapters against the environments' own ``step``, and our worlds as gym envs."""

from __future__ import annotations

import itertools
import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the gym extra (gymnasium) is not installed")

import csmisspec_theory as cs  # noqa: E402
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError  # noqa: E402
from csmisspec_theory.worlds.ecosystem import (  # noqa: E402
    ECOSYSTEM_WORLDS,
    ecosystem_world,
    feature_map_for,
    from_toy_text,
)
from csmisspec_theory.worlds.tabular import (  # noqa: E402
    TabularWorld,
    tabular_optimal_trajectories,
    tabular_rollout,
)


def _episodes(world: TabularWorld):  # type: ignore[no-untyped-def]
    """Every action sequence of the horizon, cut where the world says the episode ends."""
    seen = set()
    for seq in itertools.product(range(world.n_actions), repeat=world.horizon):
        s, cut = world.start, []
        for a in seq:
            cut.append(a)
            s = int(world.next_state[s, a])
            if world.terminal[s]:
                break
        if tuple(cut) not in seen:
            seen.add(tuple(cut))
            yield cut


@pytest.mark.parametrize(
    ("env_id", "kwargs", "horizon"),
    [
        ("FrozenLake-v1", {"is_slippery": False}, 4),
        ("CliffWalking-v1", {}, 3),
        ("Taxi-v4", {}, 3),
    ],
)
def test_toy_text_replays_through_the_environments_own_step(
    env_id: str, kwargs: dict[str, object], horizon: int
) -> None:
    env = gymnasium.make(env_id, **kwargs)
    world = from_toy_text(env, horizon=horizon, seed=3)
    theta_env = np.array(feature_map_for(env).env_theta)
    count = 0
    for actions in _episodes(world):
        state, _ = env.reset(seed=3)
        states, total, terminated = [int(state)], 0.0, False
        for a in actions:
            state, reward, terminated, _, _ = env.step(a)
            states.append(int(state))
            total += float(reward)
        traj = tabular_rollout(world, actions)
        assert traj.states == tuple(states)
        assert traj.terminated == terminated
        assert traj.return_under(theta_env) == total
        count += 1
    assert count > world.n_actions  # the enumeration ran (cut episodes included)
    env.close()


@pytest.mark.parametrize(
    ("name", "horizon"),
    [("LavaGapS5", 6), ("DistShift1", 5), ("LavaCrossingS9N1", 5)],
)
def test_minigrid_replays_through_the_environments_own_step(name: str, horizon: int) -> None:
    pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    env = gymnasium.make(f"MiniGrid-{name}-v0")
    world = ecosystem_world(f"minigrid:{name}", seed=5, horizon=horizon)
    raw = env.unwrapped
    terminations = 0
    for actions in _episodes(world):
        env.reset(seed=5)
        labels, total, terminated = [(*map(int, raw.agent_pos), int(raw.agent_dir))], 0.0, False
        for a in actions:
            _, reward, terminated, _, _ = env.step(a)
            labels.append((*map(int, raw.agent_pos), int(raw.agent_dir)))
            total += float(reward)
        traj = tabular_rollout(world, actions)
        assert [world.state_labels[s] for s in traj.states] == labels
        assert traj.terminated == terminated
        _, goal, alive = traj.features
        assert total == pytest.approx(goal * (1 - 0.9 * alive / raw.max_steps), abs=1e-12)
        terminations += terminated
    assert terminations > 0  # some sequence ran into lava or the goal
    env.close()


def test_minigrid_layout_follows_the_seed() -> None:
    pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    worlds = {ecosystem_world("minigrid:LavaGapS7", seed=s).features.tobytes() for s in range(6)}
    assert len(worlds) > 1
    assert ecosystem_world("minigrid:LavaGapS7", seed=1) is ecosystem_world(
        "minigrid:LavaGapS7", seed=1
    )


def test_stochastic_and_tableless_environments_are_refused() -> None:
    with pytest.raises(InvalidArgumentError, match="stochastic"):
        from_toy_text(gymnasium.make("FrozenLake-v1"))
    with pytest.raises(InvalidArgumentError, match="fickle_passenger"):
        from_toy_text(gymnasium.make("Taxi-v4", fickle_passenger=True))
    with pytest.raises(InvalidTypeError, match="transition table P"):
        from_toy_text(gymnasium.make("CartPole-v1"))
    with pytest.raises(InvalidArgumentError, match="'gymnasium:' or 'minigrid:'"):
        ecosystem_world("atari:Pong")
    with pytest.raises(InvalidArgumentError, match="cannot make"):
        ecosystem_world("gymnasium:NoSuchEnv-v0")


def test_frozen_lake_optimum_walks_around_the_holes_when_the_goal_pays() -> None:
    world = ecosystem_world("gymnasium:FrozenLake8x8-v1")
    walk, dive = tabular_optimal_trajectories(world, [[-1.0, 10.0, -0.1], cs.default_theta_star()])
    assert walk.features.tolist() == [0.0, 1.0, 14.0]  # 14 moves: corner to corner, no hole
    # Under the paper's θ* the goal (worth 2) does not pay for 14 moves at −√½: end in a hole.
    assert dive.features[0] == 1.0
    assert dive.length < 14


@pytest.mark.parametrize("make", ["gridworld", "cliff", "lava"])
def test_our_worlds_pass_gymnasiums_env_checker_and_replay(make: str) -> None:
    from gymnasium.utils.env_checker import check_env

    from csmisspec_theory.worlds.ecosystem.gym_env import as_gymnasium_env

    theta = cs.default_theta_star()
    if make == "gridworld":
        world = cs.Gridworld(np.array([[0.0, 0.5], [0.3, 0.0]]), horizon=3)
        env = as_gymnasium_env(world, theta)
    elif make == "cliff":
        env = as_gymnasium_env(ecosystem_world("gymnasium:CliffWalking-v1", horizon=3), theta)
    else:
        pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
        env = as_gymnasium_env(ecosystem_world("minigrid:LavaGapS5", horizon=4), theta)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    table = env.unwrapped.world
    for actions in _episodes(table):
        env.reset(seed=0)
        total, states, end = 0.0, [int(table.start)], (False, False)
        for a in actions:
            state, reward, *flags, _ = env.step(np.int64(a))
            total += reward
            states.append(int(state))
            end = (flags[0], flags[1])
        traj = tabular_rollout(table, actions)
        assert tuple(states) == traj.states
        assert end == (traj.terminated, not traj.terminated)
        assert total == pytest.approx(traj.return_under(theta), rel=1e-12, abs=1e-12)


def test_gym_env_refuses_bad_arguments() -> None:
    from csmisspec_theory.worlds.ecosystem.gym_env import as_gymnasium_env

    with pytest.raises(InvalidTypeError, match="TabularWorld or a Gridworld"):
        as_gymnasium_env("CliffWalking", [1.0, 1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match=r"shape \(3,\)"):
        as_gymnasium_env(cs.paper_gridworlds()[0], [[1.0, 1.0, 1.0]])
    env = as_gymnasium_env(cs.paper_gridworlds()[0], cs.default_theta_star())
    env.reset()
    with pytest.raises(InvalidArgumentError, match=r"0\.\.7"):
        env.step(np.int64(8))


def test_a_sweep_runs_over_minigrid_and_gymnasium_worlds(tmp_path: Path) -> None:
    pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    pytest.importorskip("dask", reason="the sweep extra is not installed")
    import shutil

    from csmisspec_theory.sweeps import load_config, load_results, run_sweep
    from csmisspec_theory.sweeps.config import parse_config
    from csmisspec_theory.sweeps.tasks import plan_tasks

    example = Path(__file__).resolve().parent.parent / "docs/examples/sweep_minigrid.toml"
    path = tmp_path / "sweep.toml"
    shutil.copy(example, path)
    run_sweep(load_config(path), workers=0, progress="none")
    rows = load_results(tmp_path / "sweep-minigrid")
    assert set(rows["world"]) == {
        "minigrid:LavaGapS7", "minigrid:LavaCrossingS9N3", "gymnasium:CliffWalking-v1"
    }  # fmt: skip
    assert len(rows) == 3 * 5 * 2 * 2 * 4
    assert (rows["class"].value_counts() == 48).all()
    bad = parse_config({"grid": {"world": ["gymnasium:NoSuchEnv-v0"]}, "sweep": {"tuples": 2}})
    with pytest.raises(InvalidArgumentError, match="cannot make"):
        plan_tasks(bad)


def test_world_names_take_a_layout_seed() -> None:
    pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    assert ecosystem_world("minigrid:LavaGapS7@3") is ecosystem_world("minigrid:LavaGapS7", seed=3)
    with pytest.raises(InvalidArgumentError, match="@SEED"):
        ecosystem_world("minigrid:LavaGapS7@x")


def test_the_how_to_example_runs_and_prints_what_the_page_shows(tmp_path: Path) -> None:
    import os
    import re
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    example = root / "docs/examples/gym/own_gymnasium_env.py"
    done = subprocess.run([sys.executable, str(example)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, check=False,
                          env=dict(os.environ, PYTHONWARNINGS="error"))  # fmt: skip
    assert done.returncode == 0, done.stderr
    page = (root / "docs/how-to/gymnasium-env.md").read_text(encoding="utf-8")
    shown = re.search(r"<!-- output of own_gymnasium_env.py -->\n```text\n(.*?)```", page, re.S)
    assert shown is not None
    assert done.stdout.splitlines() == shown.group(1).splitlines()


@pytest.mark.parametrize("name", ECOSYSTEM_WORLDS)
def test_every_named_world_builds_and_sets_up(name: str) -> None:
    if name.startswith("minigrid:"):
        pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    from csmisspec_theory.worlds.setup import setup_world

    world = ecosystem_world(name)
    setup = setup_world(name, world, cs.circle_prior(24), cs.default_theta_star(24))
    assert world.feature_names[2] == "alive"
    assert len(setup.master) >= 2
    # Every master trajectory is a complete episode of the world.
    assert all(tabular_rollout(world, list(t.actions)) == t for t in setup.master)
