"""Demonstrations to and from imitation's trajectory types (issue 26).

``from_imitation`` is duck-typed (imitation's ``Trajectory`` holds ``obs``, ``acts``, ``infos``,
``terminal``; ``TrajectoryWithRew`` adds ``rews``), so it is tested on plain records shaped like
them, recorded from the gymnasium environment's own ``step``; ``to_imitation`` builds
imitation's classes and is tested where imitation installs (it pins gymnasium 0.29, so not
beside the ``gym`` extra).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, MissingExtraError
from csmisspec_theory.worlds.tabular import (
    TabularWorld,
    from_imitation,
    move_rewards,
    tabular_master_choice_set,
    tabular_rollout,
    to_imitation,
)

WORLD = TabularWorld(
    [[1, 3], [2, 0], [2, 2], [2, 1]],
    [[0.0, 0.0, 1.0], [0.5, 0.0, 1.0], [0.0, 1.0, 1.0], [0.25, 0.0, 1.0]],
    terminal=[2],
    start=0,
    horizon=4,
)


def test_every_master_trajectory_round_trips_through_the_record_of_its_arrays() -> None:
    for traj in tabular_master_choice_set(WORLD, cs.circle_prior(24)):
        record = SimpleNamespace(obs=np.array(traj.states), acts=np.array(traj.actions))
        back = from_imitation(WORLD, record)
        assert back == traj
        np.testing.assert_array_equal(back.features, traj.features)


def test_move_rewards_sum_to_the_return_and_are_theta_dot_phi_per_move() -> None:
    traj = tabular_rollout(WORLD, [1, 1, 0])  # 0 -> 3 -> 1 -> 2
    theta = np.array([-2.0, 3.0, -0.5])
    expected = [0.25 * -2.0 - 0.5, 0.5 * -2.0 - 0.5, 3.0 - 0.5]  # states 3, 1, 2 entered
    np.testing.assert_allclose(move_rewards(WORLD, traj, theta), expected, rtol=0, atol=1e-15)
    assert move_rewards(WORLD, traj, theta).sum() == pytest.approx(traj.return_under(theta))


def test_a_record_of_another_world_is_refused_naming_the_step() -> None:
    with pytest.raises(InvalidArgumentError, match=r"obs\[2\] = 3"):
        from_imitation(WORLD, SimpleNamespace(obs=[0, 1, 3], acts=[0, 0]))
    with pytest.raises(InvalidArgumentError, match="start"):
        from_imitation(WORLD, SimpleNamespace(obs=[1, 2], acts=[0]))
    with pytest.raises(InvalidArgumentError, match="one more entry"):
        from_imitation(WORLD, SimpleNamespace(obs=[0, 1], acts=[0, 0]))
    with pytest.raises(InvalidTypeError, match="obs and acts"):
        from_imitation(WORLD, [0, 1, 2])
    with pytest.raises(InvalidTypeError, match="integer"):
        from_imitation(WORLD, SimpleNamespace(obs=np.zeros((3, 2)), acts=[0, 0]))


def test_a_frozen_lake_demonstration_recorded_by_the_environment_converts_exactly() -> None:
    gymnasium = pytest.importorskip("gymnasium", reason="the gym extra is not installed")
    from csmisspec_theory.worlds.ecosystem.toy_text import feature_map_for, from_toy_text

    env = gymnasium.make("FrozenLake-v1", is_slippery=False)
    world = from_toy_text(env, seed=0)
    theta_env = np.array(feature_map_for(env).env_theta)
    for traj in tabular_master_choice_set(world, cs.circle_prior(12))[:4]:
        obs, _ = env.reset(seed=0)
        record = {"obs": [int(obs)], "acts": [], "rews": []}
        for a in traj.actions:
            obs, reward, *_ = env.step(a)
            record["obs"].append(int(obs))
            record["acts"].append(a)
            record["rews"].append(float(reward))
        demo = SimpleNamespace(**{k: np.array(v) for k, v in record.items()})
        assert from_imitation(world, demo) == traj
        np.testing.assert_array_equal(move_rewards(world, traj, theta_env), demo.rews)
    env.close()


def test_to_imitation_builds_imitations_own_types() -> None:
    types = pytest.importorskip("imitation.data.types", reason="imitation is not installed")
    traj = tabular_rollout(WORLD, [0, 0])
    plain = to_imitation(WORLD, traj)
    assert isinstance(plain, types.Trajectory)
    with_rews = to_imitation(WORLD, traj, [1.0, 2.0, -1.0])
    assert isinstance(with_rews, types.TrajectoryWithRew)
    assert from_imitation(WORLD, with_rews) == traj


def test_to_imitation_without_imitation_is_one_clear_error() -> None:
    try:
        import imitation  # noqa: F401
    except ImportError:
        with pytest.raises(MissingExtraError, match="imitation"):
            to_imitation(WORLD, tabular_rollout(WORLD, [0, 0]))
    else:
        pytest.skip("imitation is installed")
