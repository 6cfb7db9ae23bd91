r"""Tabular worlds from gymnasium environments that expose a transition table ``P``.

Gymnasium's toy-text environments (FrozenLake, CliffWalking, Taxi, and any environment of
the same shape) publish their dynamics as ``env.unwrapped.P[s][a] = [(prob, s', reward,
terminated), …]``. :func:`from_toy_text` reads that table into a
:class:`~csmisspec_theory.worlds.tabular.TabularWorld` with a documented feature map, three
features in the order of the paper's prior ``(hazard, goal, alive)``:

| environment | hazard | goal | env reward θ |
| --- | --- | --- | --- |
| FrozenLake | the move enters a hole ``H`` | it enters the goal G | ``(0, 1, 0)`` |
| CliffWalking | the move falls off the cliff (−100) | it enters the goal | ``(−99, 0, −1)`` |
| Taxi | an illegal pick-up or drop-off (−10) | the passenger arrives | ``(−9, 21, −1)`` |
| other | the environment's own reward | the move terminates | ``(1, 0, 0)`` |

``alive`` is 1 for every move. Features belong to the move (CliffWalking's cliff sends the agent
back to the start, Taxi's illegal action leaves it in place), and the last column's θ gives back
the environment's own reward exactly (tested by replaying episodes through ``env.step``).

Only deterministic tables are accepted: an entry with several outcomes (``is_slippery=True``,
``is_rainy=True``) or a probability other than 1 is refused, and so is Taxi's
``fickle_passenger`` (its randomness is not in ``P``). A state is terminal when a move from a
state the start reaches enters it with ``terminated`` set; a state entered both ways is refused.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_int
from csmisspec_theory.worlds.tabular import TabularWorld

__all__ = ["FeatureMap", "default_horizon", "feature_map_for", "from_toy_text"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

Move = Callable[[Any, int, int, int, float, bool], tuple[float, ...]]


@dataclass(frozen=True)
class FeatureMap:
    """How a toy-text move becomes features.

    Attributes:
        names: The three feature names.
        features: ``(env, s, a, s', reward, terminated) -> (hazard, goal, alive)``.
        env_theta: The parameters under which ``θ·φ`` is the environment's own reward.
    """

    names: tuple[str, str, str]
    features: Move
    env_theta: tuple[float, float, float]


def _frozen_lake(env: Any, s: int, a: int, nxt: int, r: float, done: bool) -> tuple[float, ...]:
    cell = env.desc.flat[nxt]
    return (float(cell == b"H"), float(cell == b"G"), 1.0)


def _cliff(env: Any, s: int, a: int, nxt: int, r: float, done: bool) -> tuple[float, ...]:
    return (float(r == -100), float(done), 1.0)


def _taxi(env: Any, s: int, a: int, nxt: int, r: float, done: bool) -> tuple[float, ...]:
    return (float(r == -10), float(r == 20), 1.0)


def _generic(env: Any, s: int, a: int, nxt: int, r: float, done: bool) -> tuple[float, ...]:
    return (float(r), float(done), 1.0)


FEATURE_MAPS: dict[str, FeatureMap] = {
    "FrozenLakeEnv": FeatureMap(("hole", "goal", "alive"), _frozen_lake, (0.0, 1.0, 0.0)),
    "CliffWalkingEnv": FeatureMap(("cliff", "goal", "alive"), _cliff, (-99.0, 0.0, -1.0)),
    "TaxiEnv": FeatureMap(("illegal", "delivered", "alive"), _taxi, (-9.0, 21.0, -1.0)),
}
"""The documented feature maps, by the environment's class name."""

GENERIC_MAP = FeatureMap(("reward", "terminates", "alive"), _generic, (1.0, 0.0, 0.0))
"""The map of any other environment with a table ``P``: its reward, termination and alive."""


def feature_map_for(env: Any) -> FeatureMap:
    """The feature map of ``env`` (by its unwrapped class name; :data:`GENERIC_MAP` otherwise)."""
    return FEATURE_MAPS.get(type(getattr(env, "unwrapped", env)).__name__, GENERIC_MAP)


def _table(env: Any) -> tuple[Any, Any]:
    raw = getattr(env, "unwrapped", env)
    table = getattr(raw, "P", None)
    if not isinstance(table, dict) or not table:
        raise InvalidTypeError(
            f"env must expose a transition table P (gymnasium toy text), got {type(raw).__name__}"
        )
    if getattr(raw, "fickle_passenger", False):
        raise InvalidArgumentError(
            "env has fickle_passenger=True: its random change of destination is not in P; "
            "make it with fickle_passenger=False"
        )
    return raw, table


def _outcome(table: Any, s: int, a: int) -> tuple[int, float, bool]:
    outcomes = [o for o in table[s][a] if o[0] > 0]
    if len(outcomes) != 1 or outcomes[0][0] != 1.0:
        raise InvalidArgumentError(
            f"env is stochastic: P[{s}][{a}] = {table[s][a]!r}; only deterministic tables are "
            "accepted (make FrozenLake with is_slippery=False, Taxi with is_rainy=False)"
        )
    _, nxt, reward, done = outcomes[0]
    return int(nxt), float(reward), bool(done)


def _reach_terminal(
    nxt: IntArray, done: npt.NDArray[np.bool_], start: int
) -> npt.NDArray[np.bool_]:
    """Terminal states: entered with ``terminated`` by a move from a state the start reaches."""
    n_states = nxt.shape[0]
    terminal = np.zeros(n_states, dtype=bool)
    entered_on = np.zeros(n_states, dtype=bool)
    seen, stack = {start}, [start]
    while stack:
        s = stack.pop()
        for a in range(nxt.shape[1]):
            t = int(nxt[s, a])
            if done[s, a]:
                terminal[t] = True
            else:
                entered_on[t] = True
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
    both = np.flatnonzero(terminal & entered_on)
    if both.size:
        raise InvalidArgumentError(
            f"state {int(both[0])} is entered both with and without termination; termination "
            "must belong to the state entered"
        )
    return terminal


def default_horizon(
    next_state: IntArray, goal: FloatArray, terminal: npt.NDArray[np.bool_], start: int
) -> int:
    """Twice the fewest moves from ``start`` to a move with a positive goal feature.

    ``goal`` is ``(S, A)``: each move's goal feature; episodes stop in ``terminal`` states.

    The paper's 20 × 20 worlds give a horizon of 35 for a goal 19 diagonal moves away; twice
    the distance keeps the goal "nearly a horizon away" with room for detours.

    Raises:
        InvalidArgumentError: When no goal move is reachable (pass a horizon).
    """
    frontier, seen, depth = [start], {start}, 1
    while frontier and depth <= next_state.shape[0]:
        if any(goal[s].max() > 0 for s in frontier):
            return 2 * depth
        frontier = [
            t
            for s in frontier
            for t in map(int, next_state[s])
            if t not in seen and not terminal[t]
        ]
        seen.update(frontier)
        frontier = list(dict.fromkeys(frontier))
        depth += 1
    raise InvalidArgumentError("no move with a goal feature is reachable: pass horizon=")


def from_toy_text(
    env: Any,
    *,
    horizon: int | None = None,
    seed: int = 0,
    feature_map: FeatureMap | None = None,
    name: str | None = None,
) -> TabularWorld:
    """The tabular world of a gymnasium environment with a deterministic table ``P``.

    Args:
        env: The environment (wrapped or not), e.g.
            ``gymnasium.make("FrozenLake8x8-v1", is_slippery=False)``.
        horizon: Most moves of an episode; ``None``: :func:`default_horizon`.
        seed: Seeds ``env.reset``, which gives the start state (Taxi's start is random).
        feature_map: How moves become features; ``None``: :func:`feature_map_for`.
        name: A label; ``None``: the environment's id and seed.

    Returns:
        The :class:`~csmisspec_theory.worlds.tabular.TabularWorld` (states are the
        environment's own state numbers, actions its action numbers).

    Raises:
        InvalidTypeError: For an environment without a table ``P``.
        InvalidArgumentError: For a stochastic table, a termination that is not a state's, or
            no reachable goal when ``horizon`` is ``None``.
    """
    raw, table = _table(env)
    fmap = feature_map_for(env) if feature_map is None else feature_map
    n_states, n_actions = len(table), len(table[0])
    nxt = np.zeros((n_states, n_actions), dtype=np.intp)
    done = np.zeros((n_states, n_actions), dtype=bool)
    feats = np.zeros((n_states, n_actions, 3), dtype=np.float64)
    for s in range(n_states):
        for a in range(n_actions):
            t, reward, term = _outcome(table, s, a)
            nxt[s, a], done[s, a] = t, term
            feats[s, a] = fmap.features(raw, s, a, t, reward, term)
    start = as_int(env.reset(seed=as_int(seed, "seed"))[0], "the reset state")
    terminal = _reach_terminal(nxt, done, start)
    if horizon is None:
        horizon = default_horizon(nxt, feats[:, :, 1], terminal, start)
    spec = getattr(env, "spec", None)
    label = name or f"{getattr(spec, 'id', type(raw).__name__)} (seed {seed})"
    return TabularWorld(nxt, feats, terminal, start, horizon, fmap.names, (), label)
