"""Trajectories of a tabular world: the choices of demonstrations in any deterministic MDP."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_sequence
from csmisspec_theory.worlds.tabular.world import TabularWorld

__all__ = ["TabularTrajectory", "tabular_rollout", "trajectory_from_moves"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False, repr=False)
class TabularTrajectory:
    r"""A trajectory ``ξ = (s_0, a_1, s_1, …, a_T, s_T)`` of a tabular world, usable as a choice.

    Two trajectories are equal, and hash equal, exactly when their states and their canonical
    actions are equal (:attr:`TabularWorld.canonical`: actions with the same successor and
    features are one move). In a world with state features the states alone decide, as for the
    gridworld's :class:`~csmisspec_theory.worlds.gridworld.Trajectory` (SPEC §3).

    Attributes:
        states: ``(s_0, …, s_T)``; ``s_0`` is the start.
        actions: The ``T`` canonical action indices taken.
        features: ``φ(ξ) = Σ_{t=1..T} φ(s_{t−1}, a_t)``, ``(d,)``, read-only.
        terminated: Whether ``s_T`` is a terminal state.

    Raises:
        InvalidArgumentError: When ``actions`` does not have one entry per move or ``features``
            is not a finite vector.
    """

    states: tuple[int, ...]
    actions: tuple[int, ...]
    features: FloatArray
    terminated: bool
    _key: tuple[tuple[int, ...], tuple[int, ...]] = field(init=False, compare=False)
    _hash: int = field(init=False, compare=False)

    def __post_init__(self) -> None:
        states = tuple(int(s) for s in self.states)
        actions = tuple(int(a) for a in self.actions)
        if not states:
            raise InvalidArgumentError("states must hold at least the start state")
        if len(actions) != len(states) - 1:
            raise InvalidArgumentError(
                f"actions must have one entry per move: {len(states) - 1} moves, "
                f"got {len(actions)} actions"
            )
        feats = np.array(self.features, dtype=np.float64)
        if feats.ndim != 1 or not np.all(np.isfinite(feats)):
            raise InvalidArgumentError(f"features must be a finite vector, got {self.features!r}")
        feats.setflags(write=False)
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "actions", actions)
        object.__setattr__(self, "features", feats)
        object.__setattr__(self, "terminated", bool(self.terminated))
        object.__setattr__(self, "_key", (states, actions))
        object.__setattr__(self, "_hash", hash((states, actions)))

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, TabularTrajectory):
            return NotImplemented
        return self._hash == other._hash and self._key == other._key

    def __hash__(self) -> int:
        return self._hash

    @property
    def length(self) -> int:
        """Number of moves ``T``."""
        return len(self.states) - 1

    def return_under(self, theta: npt.ArrayLike) -> float:
        """The return ``θ·φ(ξ)`` (computed like every other return of the package).

        Raises:
            InvalidArgumentError: When ``theta`` is not a finite vector of the features' size.
        """
        t = np.asarray(theta, dtype=np.float64)
        if t.shape != self.features.shape or not np.all(np.isfinite(t)):
            raise InvalidArgumentError(
                f"theta must be a finite vector of shape {self.features.shape}, got {theta!r}"
            )
        with np.errstate(under="ignore"):
            return float(linear_rewards(t[None, :], self.features[None, :])[0, 0])

    def __repr__(self) -> str:
        f = ", ".join(f"{x:.4g}" for x in self.features)
        return (
            f"TabularTrajectory(T={self.length}, end={self.states[-1]}, "
            f"terminated={self.terminated}, features=({f}))"
        )


def trajectory_from_moves(
    world: TabularWorld, states: Sequence[int], actions: Sequence[int]
) -> TabularTrajectory:
    """The trajectory of ``states`` reached by ``actions`` (canonicalised), features summed.

    The feature count is summed sequentially (the same moves give the same bits). The caller
    guarantees ``states[t + 1] == T(states[t], actions[t])``.
    """
    acc = np.zeros(world.dim, dtype=np.float64)
    canon = []
    moves = world.move_features
    for s, a in zip(states[:-1], actions, strict=True):
        acc = acc + moves[s, a]
        canon.append(int(world.canonical[s, a]))
    return TabularTrajectory(tuple(states), tuple(canon), acc, bool(world.terminal[states[-1]]))


def tabular_rollout(world: TabularWorld, actions: Iterable[int | str]) -> TabularTrajectory:
    """The trajectory produced by playing ``actions`` from the start: one complete episode.

    It must stop exactly when a terminal state is entered, and otherwise have exactly
    ``horizon`` moves (SPEC §3's episode rule).

    Args:
        world: The tabular world.
        actions: Action indices ``0..A−1`` or names from ``world.action_names``.

    Returns:
        The :class:`TabularTrajectory`.

    Raises:
        InvalidTypeError: For a world that is not a :class:`TabularWorld` or actions that are
            not a sequence.
        InvalidArgumentError: For an unknown action, moves after a terminal state, more than
            ``horizon`` moves, or fewer without reaching a terminal state.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.0], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> tabular_rollout(world, ["a0", "a0"]).states
        (0, 1, 2)
    """
    if not isinstance(world, TabularWorld):
        raise InvalidTypeError(f"world must be a TabularWorld, got {type(world).__name__}")
    acts = [_action(world, a) for a in as_sequence(actions, "actions")]
    states = [world.start]
    for i, a in enumerate(acts):
        if world.terminal[states[-1]]:
            raise InvalidArgumentError(
                f"actions continue after a terminal state was entered at move {i}"
            )
        if i >= world.horizon:
            raise InvalidArgumentError(
                f"got {len(acts)} actions, more than the horizon of {world.horizon} moves"
            )
        states.append(int(world.next_state[states[-1], a]))
    if not world.terminal[states[-1]] and len(acts) != world.horizon:
        raise InvalidArgumentError(
            f"an episode that does not end in a terminal state has exactly horizon = "
            f"{world.horizon} moves; got {len(acts)} actions ending at state {states[-1]}"
        )
    return trajectory_from_moves(world, states, acts)


def _action(world: TabularWorld, a: object) -> int:
    if isinstance(a, str):
        if a not in world.action_names:
            raise InvalidArgumentError(
                f"unknown action {a!r}; expected one of {world.action_names}"
            )
        return world.action_names.index(a)
    if isinstance(a, bool) or not isinstance(a, int | np.integer):
        raise InvalidTypeError(f"an action must be an index or a name, got {a!r}")
    if not 0 <= int(a) < world.n_actions:
        raise InvalidArgumentError(f"action {a} is not in 0..{world.n_actions - 1}")
    return int(a)
