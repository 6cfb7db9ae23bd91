"""Trajectories of a gridworld: the choices of demonstrations (SPEC §3)."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_sequence
from csmisspec_theory.worlds.gridworld.world import (
    ACTION_NAMES,
    Cell,
    Gridworld,
    action_index,
    check_thetas,
)

__all__ = ["Trajectory", "rollout", "trajectory_from_states"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False, repr=False)
class Trajectory:
    r"""A trajectory ``ξ = (s_0, …, s_T)`` of a gridworld, a frozen value usable as a choice.

    Two trajectories are equal, and hash equal, exactly when their cell sequences are equal
    (SPEC §3); the other attributes are derived from the cells and the world. Build them with
    :func:`optimal_trajectory`, :func:`optimal_trajectories` or :func:`rollout` rather than by
    hand.

    Attributes:
        cells: ``(s_0, …, s_T)``, each ``(row, col)``; ``s_0`` is the start cell.
        actions: The ``T`` action indices taken (see :data:`~.world.ACTION_NAMES`).
        features: ``φ(ξ) = Σ_{t=1..T} φ(s_t)``, shape ``(3,)`` ``(lava, goal, alive)``,
            read-only. The start cell is not counted at ``t = 0``.
        ends_at_goal: Whether ``s_T`` is the goal.

    Raises:
        InvalidArgumentError: When ``actions`` does not have one entry per move or
            ``features`` is not a finite ``(3,)`` vector.
    """

    cells: tuple[Cell, ...]
    actions: tuple[int, ...]
    features: FloatArray
    ends_at_goal: bool
    _hash: int = field(init=False, compare=False)

    def __post_init__(self) -> None:
        cells = tuple((int(r), int(c)) for r, c in self.cells)
        if not cells:
            raise InvalidArgumentError("cells must hold at least the start cell")
        if len(self.actions) != len(cells) - 1:
            raise InvalidArgumentError(
                f"actions must have one entry per move: {len(cells) - 1} moves, "
                f"got {len(self.actions)} actions"
            )
        feats = np.array(self.features, dtype=np.float64)
        if feats.shape != (3,) or not np.all(np.isfinite(feats)):
            raise InvalidArgumentError(
                f"features must be a finite vector of shape (3,), got {self.features!r}"
            )
        feats.setflags(write=False)
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "actions", tuple(int(a) for a in self.actions))
        object.__setattr__(self, "features", feats)
        object.__setattr__(self, "ends_at_goal", bool(self.ends_at_goal))
        object.__setattr__(self, "_hash", hash(cells))

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, Trajectory):
            return NotImplemented
        return self._hash == other._hash and self.cells == other.cells

    def __hash__(self) -> int:
        return self._hash

    @property
    def length(self) -> int:
        """Number of moves ``T``."""
        return len(self.cells) - 1

    @property
    def action_names(self) -> tuple[str, ...]:
        """The actions as names (``"N"``, ``"NE"``, …)."""
        return tuple(ACTION_NAMES[a] for a in self.actions)

    def return_under(self, theta: npt.ArrayLike) -> float:
        """The return ``θ·φ(ξ)`` under parameters ``theta`` (shape ``(3,)``).

        Computed with :func:`~csmisspec_theory.core.inference.linear_rewards`, so it agrees to the
        last bit with every other return the package computes.

        Raises:
            InvalidArgumentError: When ``theta`` is not a finite vector of shape ``(3,)``.
        """
        t = check_thetas(theta, "theta", single=True)
        with np.errstate(under="ignore"):
            return float(linear_rewards(t, self.features[None, :])[0, 0])

    def __repr__(self) -> str:
        f = self.features
        return (
            f"Trajectory(T={self.length}, end={self.cells[-1]}, goal={self.ends_at_goal}, "
            f"features=({f[0]:.4g}, {f[1]:.4g}, {f[2]:.4g}))"
        )


def _check_world(world: object) -> Gridworld:
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    return world


def trajectory_from_states(world: Gridworld, states: Sequence[int]) -> Trajectory:
    """The trajectory visiting the flat state indices ``states`` (start first).

    Its actions are the first action leading from each state to the next, and its feature count
    is summed in a fixed order (the same cells give the same bits).

    Examples:
        >>> trajectory_from_states(Gridworld(np.zeros((2, 2)), horizon=3), [0, 3]).cells
        ((0, 0), (1, 1))
    """
    n_cols = world.shape[1]
    succ = world.successor_table()
    feats = world.features.reshape(-1, 3)
    acc = np.zeros(3, dtype=np.float64)
    actions = []
    for prev, s in itertools.pairwise(states):
        actions.append(int(np.flatnonzero(succ[prev] == s)[0]))
        acc = acc + feats[s]  # fixed sequential order: the same cells give the same bits
    cells = tuple((int(s) // n_cols, int(s) % n_cols) for s in states)
    return Trajectory(cells, tuple(actions), acc, states[-1] == world.state_index(world.goal))


def rollout(world: Gridworld, actions: Iterable[int | str]) -> Trajectory:
    """The trajectory produced by playing ``actions`` from the start.

    The sequence must form a complete episode (SPEC §3): it stops exactly when the goal is
    entered, and otherwise has exactly ``horizon`` moves.

    Args:
        world: The gridworld.
        actions: A sequence of action indices ``0..7`` or names (``"N"``, ``"NE"``, …); a
            single string is refused (``"SE"`` is one action name, not two actions).

    Returns:
        The :class:`Trajectory`.

    Raises:
        InvalidTypeError: If ``actions`` is not a sequence (``None``, a string, a set).
        InvalidArgumentError: For an unknown action, actions after the goal is reached, more
            than ``horizon`` actions, or fewer than ``horizon`` without reaching the goal.

    Examples:
        >>> world = Gridworld(np.zeros((2, 2)), horizon=3)
        >>> rollout(world, ["SE"]).cells
        ((0, 0), (1, 1))
    """
    w = _check_world(world)
    succ = w.successor_table()
    goal = w.state_index(w.goal)
    states = [w.state_index(w.start)]
    acts = [action_index(a) for a in as_sequence(actions, "actions")]
    for i, a in enumerate(acts):
        if states[-1] == goal and len(states) > 1:
            raise InvalidArgumentError(
                f"actions continue after the goal was entered at move {i}; an episode ends there"
            )
        if i >= w.horizon:
            raise InvalidArgumentError(
                f"got {len(acts)} actions, more than the horizon of {w.horizon} moves"
            )
        states.append(int(succ[states[-1], a]))
    if states[-1] != goal and len(acts) != w.horizon:
        raise InvalidArgumentError(
            f"an episode that does not reach the goal has exactly horizon = {w.horizon} moves; "
            f"got {len(acts)} actions ending at {w.cell(states[-1])}"
        )
    return trajectory_from_states(w, states)
