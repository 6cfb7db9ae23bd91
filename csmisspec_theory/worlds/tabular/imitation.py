r"""Demonstrations to and from imitation's ``Trajectory`` / ``TrajectoryWithRew`` (issue 26).

imitation (``imitation.data.types``) stores a demonstration as arrays: ``obs`` ``(T + 1, …)``,
``acts`` ``(T, …)``, ``infos`` (or ``None``), ``terminal`` and, for ``TrajectoryWithRew``,
``rews`` ``(T,)`` float. For a tabular world (a gymnasium toy-text environment made tabular by
:mod:`csmisspec_theory.worlds.ecosystem`, whose observations *are* the state indices, or any
:class:`~csmisspec_theory.worlds.tabular.TabularWorld`) the correspondence is exact:
``obs`` are the states ``s_0 … s_T``, ``acts`` the actions, ``terminal`` whether ``s_T`` is
terminal, and ``rews[t] = θ·φ(s_t, a_{t+1})`` the reward of each move under a given ``θ`` (so
``Σ rews`` is the trajectory's return). MiniGrid's image observations are not state indices:
convert a MiniGrid demonstration through its agent's positions and directions first.

:func:`from_imitation` reads any object with ``obs`` and ``acts`` (duck-typed, so imitation
need not be installed to read its data) and checks it against the world's dynamics;
:func:`to_imitation` builds imitation's own classes and needs imitation (an optional install:
imitation 1.0 requires gymnasium 0.29 and torch, so it cannot share an environment with the
``gym`` extra's gymnasium 1.x and MiniGrid 3).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, require
from csmisspec_theory.worlds.tabular.trajectories import TabularTrajectory, tabular_rollout
from csmisspec_theory.worlds.tabular.world import TabularWorld, check_tabular_thetas

__all__ = ["from_imitation", "move_rewards", "to_imitation"]


def move_rewards(
    world: TabularWorld, trajectory: TabularTrajectory, theta: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """The reward ``θ·φ(s_{t−1}, a_t)`` of each move of ``trajectory``, ``(T,)``.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.5], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> move_rewards(world, tabular_rollout(world, [0, 0]), [2.0]).tolist()
        [1.0, 2.0]
    """
    t = check_tabular_thetas(world, np.atleast_2d(np.asarray(theta, dtype=np.float64)), "theta")
    if t.shape[0] != 1:
        raise InvalidArgumentError(f"theta must be one parameter vector, got shape {t.shape}")
    feats = world.move_features[list(trajectory.states[:-1]), list(trajectory.actions)]
    with np.errstate(under="ignore"):
        out: npt.NDArray[np.float64] = linear_rewards(t, feats.reshape(-1, world.dim))[0]
    return out


def to_imitation(
    world: TabularWorld, trajectory: TabularTrajectory, theta: npt.ArrayLike | None = None
) -> Any:
    """The demonstration as imitation's ``Trajectory`` (``TrajectoryWithRew`` with ``theta``).

    Args:
        world: The world ``trajectory`` belongs to.
        trajectory: A trajectory of ``world``.
        theta: Reward parameters for ``rews`` (``None``: a ``Trajectory`` without rewards).

    Raises:
        MissingExtraError: When imitation is not installed.
        InvalidTypeError: For a world or trajectory of the wrong type.
    """
    _check(world, trajectory)
    require("imitation", "imitation", "imitation's trajectory types")
    import importlib

    types = importlib.import_module("imitation.data.types")
    obs = np.asarray(trajectory.states, dtype=np.int64)
    acts = np.asarray(trajectory.actions, dtype=np.int64)
    if theta is None:
        return types.Trajectory(obs=obs, acts=acts, infos=None, terminal=trajectory.terminated)
    rews = move_rewards(world, trajectory, theta).astype(np.float32)
    return types.TrajectoryWithRew(
        obs=obs, acts=acts, infos=None, terminal=trajectory.terminated, rews=rews
    )


def from_imitation(world: TabularWorld, demonstration: Any) -> TabularTrajectory:
    """The trajectory of ``world`` an imitation-style demonstration records.

    Args:
        world: The tabular world the demonstration was made in.
        demonstration: Anything with ``obs`` (state indices ``(T + 1,)``) and ``acts``
            (action indices ``(T,)``): imitation's ``Trajectory`` or ``TrajectoryWithRew``.

    Returns:
        The :class:`~csmisspec_theory.worlds.tabular.TabularTrajectory` (one complete
        episode: it ends in a terminal state or has ``horizon`` moves).

    Raises:
        InvalidTypeError: When ``demonstration`` has no ``obs``/``acts`` arrays of integers.
        InvalidArgumentError: When ``obs`` does not start at the world's start, or a recorded
            state is not where the world's dynamics lead (the step is named), or the episode
            breaks SPEC §3's rule.

    Examples:
        >>> from types import SimpleNamespace
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.5], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> from_imitation(world, SimpleNamespace(obs=[0, 1, 2], acts=[0, 0])).states
        (0, 1, 2)
    """
    if not isinstance(world, TabularWorld):
        raise InvalidTypeError(f"world must be a TabularWorld, got {type(world).__name__}")
    try:
        obs = np.asarray(demonstration.obs)
        acts = np.asarray(demonstration.acts)
    except AttributeError:
        raise InvalidTypeError(
            "demonstration must have obs and acts arrays (imitation's Trajectory), got "
            f"{type(demonstration).__name__}"
        ) from None
    for name, arr in (("obs", obs), ("acts", acts)):
        if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.integer):
            raise InvalidTypeError(
                f"demonstration.{name} must be a 1-D array of integer indices (a tabular "
                f"world's states and actions), got dtype {arr.dtype} and shape {arr.shape}"
            )
    if obs.size != acts.size + 1:
        raise InvalidArgumentError(
            f"demonstration.obs must have one more entry than acts: {obs.size} and {acts.size}"
        )
    if np.any(acts < 0) or np.any(acts >= world.n_actions):
        raise InvalidArgumentError(f"demonstration.acts must lie in 0..{world.n_actions - 1}")
    if int(obs[0]) != world.start:
        raise InvalidArgumentError(
            f"demonstration.obs[0] = {int(obs[0])} is not the world's start {world.start}"
        )
    trajectory = tabular_rollout(world, acts.tolist())
    for t, (recorded, reached) in enumerate(zip(obs.tolist(), trajectory.states, strict=True)):
        if recorded != reached:
            raise InvalidArgumentError(
                f"demonstration.obs[{t}] = {recorded}, but the world's dynamics reach state "
                f"{reached} there: not a demonstration of this world"
            )
    return trajectory


def _check(world: object, trajectory: object) -> None:
    if not isinstance(world, TabularWorld):
        raise InvalidTypeError(f"world must be a TabularWorld, got {type(world).__name__}")
    if not isinstance(trajectory, TabularTrajectory):
        raise InvalidTypeError(
            f"trajectory must be a TabularTrajectory, got {type(trajectory).__name__}"
        )
