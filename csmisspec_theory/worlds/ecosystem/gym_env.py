"""The package's worlds as gymnasium environments, so users' RL code runs on them.

:func:`as_gymnasium_env` wraps a :class:`~csmisspec_theory.worlds.tabular.TabularWorld` (a
:class:`~csmisspec_theory.worlds.gridworld.Gridworld` is converted with
:func:`~csmisspec_theory.worlds.tabular.tabular_from_gridworld`) in a ``gymnasium.Env``:
observations are state indices, actions the world's actions, the reward of a move is
``θ*·φ(s, a)``, entering a terminal state terminates the episode and the horizon truncates it.
It passes ``gymnasium.utils.env_checker.check_env`` (tested). gymnasium is imported on the
first call (the ``gym`` extra).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, require
from csmisspec_theory.worlds.tabular import (
    TabularWorld,
    check_tabular_thetas,
    tabular_from_gridworld,
)

if TYPE_CHECKING:
    import gymnasium

__all__ = ["as_gymnasium_env"]

FloatArray = npt.NDArray[np.float64]

_CLASSES: dict[str, Any] = {}


def _check(world: Any, theta_star: npt.ArrayLike) -> tuple[TabularWorld, FloatArray]:
    if not isinstance(world, TabularWorld):
        from csmisspec_theory.worlds.gridworld import Gridworld

        if not isinstance(world, Gridworld):
            raise InvalidTypeError(
                f"world must be a TabularWorld or a Gridworld, got {type(world).__name__}"
            )
        world = tabular_from_gridworld(world)
    if np.ndim(theta_star) != 1:
        raise InvalidArgumentError(
            f"theta_star must have shape ({world.dim},), got shape {np.shape(theta_star)}"
        )
    return world, check_tabular_thetas(world, theta_star, "theta_star")[0]


def _env_class() -> Any:
    """The ``gymnasium.Env`` subclass, defined once gymnasium is imported."""
    if "env" in _CLASSES:
        return _CLASSES["env"]
    import gymnasium
    from gymnasium import spaces

    class TabularEnv(gymnasium.Env[np.int64, np.int64]):
        """A tabular world as a ``gymnasium.Env`` with reward ``θ*·φ`` (see the module)."""

        metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 (gymnasium's attribute)

        def __init__(self, world: TabularWorld, theta_star: FloatArray) -> None:
            self.world, self.theta_star = world, theta_star
            feats = world.move_features.reshape(-1, world.dim)
            flat = linear_rewards(theta_star[None, :], feats)
            self.rewards = flat[0].reshape(world.n_states, world.n_actions)
            self.observation_space = spaces.Discrete(world.n_states)
            self.action_space = spaces.Discrete(world.n_actions)
            self._state, self._t = world.start, 0

        def reset(
            self, *, seed: int | None = None, options: dict[str, Any] | None = None
        ) -> tuple[np.int64, dict[str, Any]]:
            super().reset(seed=seed)
            self._state, self._t = self.world.start, 0
            return np.int64(self._state), {}

        def step(self, action: np.int64) -> tuple[np.int64, float, bool, bool, dict[str, Any]]:
            a = int(action)
            if not 0 <= a < self.world.n_actions:
                raise InvalidArgumentError(
                    f"action must be in 0..{self.world.n_actions - 1}, got {a}"
                )
            reward = float(self.rewards[self._state, a])
            self._state = int(self.world.next_state[self._state, a])
            self._t += 1
            terminated = bool(self.world.terminal[self._state])
            truncated = not terminated and self._t >= self.world.horizon
            return np.int64(self._state), reward, terminated, truncated, {}

    _CLASSES["env"] = TabularEnv
    return TabularEnv


def as_gymnasium_env(world: Any, theta_star: npt.ArrayLike) -> gymnasium.Env[np.int64, np.int64]:
    """A ``gymnasium.Env`` over ``world`` whose reward is ``θ*·φ`` and horizon truncates.

    Args:
        world: A :class:`~csmisspec_theory.worlds.tabular.TabularWorld` or a
            :class:`~csmisspec_theory.worlds.gridworld.Gridworld`.
        theta_star: The true parameters ``(d,)`` that make the reward.

    Returns:
        The environment; ``env.unwrapped.world`` is the tabular world it steps.

    Raises:
        InvalidTypeError: For a world of another type.
        InvalidArgumentError: For parameters of the wrong shape.
        MissingExtraError: When gymnasium is not installed (the ``gym`` extra).

    Examples:
        With the ``gym`` extra installed (not run as a doctest, so the suite runs without it)::

            env = as_gymnasium_env(cs.paper_gridworlds()[0], cs.default_theta_star())
            state, _ = env.reset(seed=0)                  # 0: the start cell (0, 0)
            state, reward, terminated, truncated, _ = env.step(3)   # SE
    """
    table, theta = _check(world, theta_star)
    require("gymnasium", "gym", "gymnasium environments")
    env: gymnasium.Env[np.int64, np.int64] = _env_class()(table, theta)
    return env
