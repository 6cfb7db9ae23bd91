r"""A deterministic finite MDP given as tables: the tabular world (SPEC §3, any state space).

A :class:`TabularWorld` is the lava gridworld's episode rule on any deterministic finite MDP:
``S`` states, ``A`` actions, a next-state table ``T`` ``(S, A)``, the features ``φ`` of each move,
a set of terminal (absorbing) states, a start state and a horizon. An episode starts at the
start; at each step ``t = 1, 2, …`` it takes an action ``a_t``, enters ``s_t = T(s_{t−1}, a_t)``
and receives ``θ·φ(s_{t−1}, a_t)``; it ends when ``s_t`` is terminal or ``t`` reaches the horizon.

Features are given per state, ``φ(s)`` ``(S, d)`` (the move's features are those of the state it
enters, as in the gridworld), or per move, ``φ(s, a)`` ``(S, A, d)`` (for environments whose
reward belongs to the transition: CliffWalking's cliff sends the agent back to the start, Taxi's
illegal pick-up leaves it where it is).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import MAX_MAGNITUDE, as_int, float_array

__all__ = ["TabularWorld", "check_tabular_thetas", "tabular_from_gridworld"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

MAX_STATES = 1_000_000
"""Largest state count accepted (the DP keeps ``horizon × S`` values per parameter)."""


@dataclass(frozen=True, eq=False, repr=False)
class TabularWorld:
    r"""A deterministic finite MDP with linear rewards ``θ·φ`` and the SPEC §3 episode rule.

    Two worlds are the same world only when they are the same object (planners are cached per
    world); build one once and reuse it.

    Args:
        next_state: ``T`` ``(S, A)`` integer next states, each in ``0..S−1``.
        features: ``φ(s)`` ``(S, d)`` of the state entered, or ``φ(s, a)`` ``(S, A, d)`` of the
            move; finite.
        terminal: ``(S,)`` booleans, or the indices of the terminal states: entering one ends
            the episode.
        start: The start state; it must not be terminal.
        horizon: The most moves an episode takes (``≥ 1``).
        feature_names: ``d`` names of the features (default ``f0``, ``f1``, …).
        action_names: ``A`` names of the actions (default ``a0``, ``a1``, …).
        name: A label for tables and reprs.
        state_labels: ``S`` hashable labels of the states (an adapter's own state, e.g.
            MiniGrid's ``(x, y, direction)``); default ``0 … S−1``.

    Attributes:
        move_features: ``φ(s, a)`` ``(S, A, d)``, read-only (``φ(T(s, a))`` for state features).
        canonical: ``(S, A)``: the first action from ``s`` with the same successor and the same
            features as ``a`` (two such actions are the same move; a trajectory stores these).
        state_features: Whether the features were given per state.

    Raises:
        InvalidTypeError: For tables that are not numeric arrays.
        InvalidArgumentError: For mismatched shapes, next states out of range, non-finite
            features, a terminal start, or a horizon below 1.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0, 1.0], [0.0, 1.0], [1.0, 1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> world.n_states, world.n_actions, world.dim
        (3, 2, 2)
    """

    next_state: IntArray
    features: FloatArray
    terminal: BoolArray
    start: int
    horizon: int
    feature_names: tuple[str, ...] = ()
    action_names: tuple[str, ...] = ()
    name: str = "tabular"
    state_labels: tuple[Hashable, ...] = ()
    move_features: FloatArray = field(init=False)
    canonical: IntArray = field(init=False)

    def __post_init__(self) -> None:
        nxt = _int_table(self.next_state)
        n_states, n_actions = nxt.shape
        feats = float_array(self.features, "features", max(np.ndim(self.features), 2))
        if feats.ndim == 2 and feats.shape[0] == n_states:
            moves = feats[nxt]
        elif feats.ndim == 3 and feats.shape[:2] == (n_states, n_actions):
            moves = feats
        else:
            raise InvalidArgumentError(
                f"features must be (S, d) = ({n_states}, d) per state or (S, A, d) = "
                f"({n_states}, {n_actions}, d) per move, got shape {feats.shape}"
            )
        if moves.shape[-1] < 1:
            raise InvalidArgumentError("features must have at least one column (d >= 1)")
        if moves.size and float(np.max(np.abs(moves))) > MAX_MAGNITUDE:
            raise InvalidArgumentError(f"features hold a magnitude over {MAX_MAGNITUDE:g}")
        term = _terminal_mask(self.terminal, n_states)
        start = as_int(self.start, "start")
        if not 0 <= start < n_states:
            raise InvalidArgumentError(f"start must be a state in 0..{n_states - 1}, got {start}")
        if term[start]:
            raise InvalidArgumentError(f"start {start} is a terminal state; an episode needs moves")
        horizon = as_int(self.horizon, "horizon")
        if horizon < 1:
            raise InvalidArgumentError(f"horizon must be >= 1, got {horizon}")
        d = moves.shape[-1]
        object.__setattr__(self, "next_state", _frozen(nxt))
        object.__setattr__(self, "features", _frozen(feats))
        object.__setattr__(self, "move_features", _frozen(np.ascontiguousarray(moves)))
        object.__setattr__(self, "terminal", _frozen(term))
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "horizon", horizon)
        object.__setattr__(self, "feature_names", _names(self.feature_names, d, "f", "feature"))
        object.__setattr__(
            self, "action_names", _names(self.action_names, n_actions, "a", "action")
        )
        object.__setattr__(self, "name", str(self.name))
        labels = tuple(self.state_labels) or tuple(range(n_states))
        if len(labels) != n_states:
            raise InvalidArgumentError(
                f"state_labels must have {n_states} entries, got {len(labels)}"
            )
        object.__setattr__(self, "state_labels", labels)
        object.__setattr__(self, "canonical", _frozen(_canonical(nxt, moves)))

    @property
    def n_states(self) -> int:
        """``S``."""
        return int(self.next_state.shape[0])

    @property
    def n_actions(self) -> int:
        """``A``."""
        return int(self.next_state.shape[1])

    @property
    def dim(self) -> int:
        """``d``, the number of features (the prior's dimension)."""
        return int(self.move_features.shape[-1])

    @property
    def state_features(self) -> bool:
        """Whether ``features`` was given per state ``(S, d)``."""
        return bool(self.features.ndim == 2)

    def with_horizon(self, horizon: int) -> TabularWorld:
        """The same MDP with another horizon (a new world)."""
        return TabularWorld(self.next_state, self.features, self.terminal, self.start, horizon,
                            self.feature_names, self.action_names, self.name,
                            self.state_labels)  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"TabularWorld({self.name!r}, S={self.n_states}, A={self.n_actions}, d={self.dim}, "
            f"start={self.start}, horizon={self.horizon})"
        )


def _int_table(value: object) -> IntArray:
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise InvalidTypeError("next_state must be an (S, A) array of integers") from None
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        if arr.size == 0 or not np.issubdtype(arr.dtype, np.number) or arr.dtype == bool:
            raise InvalidTypeError(f"next_state must hold integers, got dtype {arr.dtype}")
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
            raise InvalidArgumentError("next_state must hold whole numbers (state indices)")
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise InvalidArgumentError(
            f"next_state must have shape (S, A) with S, A >= 1, got {arr.shape}"
        )
    if arr.shape[0] > MAX_STATES:
        raise InvalidArgumentError(f"next_state has {arr.shape[0]} states, more than {MAX_STATES}")
    out = arr.astype(np.intp)
    bad = (out < 0) | (out >= out.shape[0])
    if bad.any():
        s, a = (int(i) for i in np.argwhere(bad)[0])
        raise InvalidArgumentError(
            f"next_state[{s}, {a}] = {out[s, a]} is not a state in 0..{out.shape[0] - 1}"
        )
    return np.ascontiguousarray(out)


def _terminal_mask(value: object, n_states: int) -> BoolArray:
    arr = np.asarray(value)
    if arr.dtype == bool:
        if arr.shape != (n_states,):
            raise InvalidArgumentError(
                f"terminal as a mask must have shape ({n_states},), got {arr.shape}"
            )
        return arr.copy()
    if arr.size == 0:
        return np.zeros(n_states, dtype=bool)
    if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidTypeError(
            f"terminal must be a boolean mask (S,) or a list of state indices, got {value!r}"
        )
    if ((arr < 0) | (arr >= n_states)).any():
        raise InvalidArgumentError(f"terminal holds an index outside 0..{n_states - 1}: {value!r}")
    mask = np.zeros(n_states, dtype=bool)
    mask[arr] = True
    return mask


def _names(value: Sequence[str], n: int, prefix: str, what: str) -> tuple[str, ...]:
    names = tuple(str(v) for v in value)
    if not names:
        return tuple(f"{prefix}{i}" for i in range(n))
    if len(names) != n:
        raise InvalidArgumentError(f"{what}_names must have {n} entries, got {len(names)}")
    return names


def _canonical(nxt: IntArray, moves: FloatArray) -> IntArray:
    """The first action with the same successor and bit-identical features, per ``(s, a)``."""
    n_states, n_actions = nxt.shape
    out = np.tile(np.arange(n_actions, dtype=np.intp), (n_states, 1))
    for a in range(1, n_actions):
        for b in range(a):
            same = (nxt[:, a] == nxt[:, b]) & np.all(moves[:, a] == moves[:, b], axis=-1)
            same &= out[:, a] == a
            out[same, a] = b
    return out


def check_tabular_thetas(world: TabularWorld, theta: npt.ArrayLike, name: str) -> FloatArray:
    """Parameters ``(M, d)`` (or one ``(d,)`` row) for ``world``, finite; returns ``(M, d)``.

    Raises:
        InvalidArgumentError: For the wrong width, non-finite values or magnitudes over
            :data:`~csmisspec_theory.validation.MAX_MAGNITUDE`.
    """
    arr = float_array(theta, name, 1 if np.ndim(theta) == 1 else 2)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != world.dim:
        raise InvalidArgumentError(
            f"{name} must have shape (M, {world.dim}) or ({world.dim},) for the features "
            f"{world.feature_names}, got shape {np.shape(theta)}"
        )
    if arr.size and float(np.max(np.abs(arr))) > MAX_MAGNITUDE:
        raise InvalidArgumentError(
            f"{name} holds a magnitude over {MAX_MAGNITUDE:g}; rescale the parameters"
        )
    return arr


def _frozen(arr: npt.NDArray[Any]) -> npt.NDArray[Any]:
    """A read-only copy of ``arr`` (its dtype kept)."""
    out = np.array(arr, copy=True)
    out.setflags(write=False)
    return out


def tabular_from_gridworld(world: object) -> TabularWorld:
    """The gridworld as a tabular world: its successor table, state features and goal.

    The gridworld's goal is the one terminal state, its actions the eight compass moves; the
    planner of the result gives the gridworld's own optimal trajectories (tested).

    Raises:
        InvalidTypeError: For a world that is not a
            :class:`~csmisspec_theory.worlds.gridworld.Gridworld`.

    Examples:
        >>> import csmisspec_theory as cs
        >>> t = tabular_from_gridworld(cs.Gridworld(np.zeros((2, 3)), horizon=4))
        >>> t.n_states, t.n_actions, t.feature_names
        (6, 8, ('lava', 'goal', 'alive'))
    """
    from csmisspec_theory.worlds.gridworld import ACTION_NAMES, FEATURE_NAMES, Gridworld

    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    n_states = world.n_states
    terminal = np.zeros(n_states, dtype=bool)
    terminal[world.state_index(world.goal)] = True
    return TabularWorld(
        world.successor_table(),
        world.features.reshape(n_states, 3),
        terminal,
        world.state_index(world.start),
        world.horizon,
        tuple(FEATURE_NAMES),
        tuple(ACTION_NAMES),
        name="gridworld",
    )
