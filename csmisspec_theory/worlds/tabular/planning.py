r"""Exact finite-horizon planning in a tabular world, batched over parameters (SPEC §3).

With ``h`` moves left, ``V_0 = 0`` and

.. math::

    Q_h(s, a) = \theta\cdot\phi(s, a) + (0 \text{ if } s' \text{ is terminal else }
    V_{h-1}(s')), \qquad V_h(s) = \max_a Q_h(s, a), \qquad s' = T(s, a),

solved for many parameter vectors at once (numpy, vectorised over states, actions and
parameters). The optimal trajectory rolls out from the start taking, at each step, the first
action whose value is within ``1e-9`` of the best, and stops on entering a terminal state or
after ``horizon`` moves: the gridworld's rule, on any table.

The gridworld keeps its own DP (:mod:`~csmisspec_theory.worlds.gridworld.planning`): its backup
is eight maxima over shifted contiguous slices (and a compiled backend), several times faster
than this gather over a general table; on a gridworld made tabular
(:func:`~csmisspec_theory.worlds.tabular.world.tabular_from_gridworld`) the two planners give
the same trajectories, which the tests check.
"""

from __future__ import annotations

import weakref

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior, linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import TIE_TOL
from csmisspec_theory.worlds.tabular.trajectories import TabularTrajectory, trajectory_from_moves
from csmisspec_theory.worlds.tabular.world import TabularWorld, check_tabular_thetas

__all__ = [
    "TabularPlanner",
    "tabular_master_choice_set",
    "tabular_optimal_trajectories",
    "tabular_optimal_values",
    "tabular_planner_for",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

CHUNK_BYTES = 64 * 2**20
"""Bytes of value tables kept per chunk of parameters (``horizon × S`` and ``S × A`` per θ)."""


def _check_world(world: object) -> TabularWorld:
    if not isinstance(world, TabularWorld):
        raise InvalidTypeError(f"world must be a TabularWorld, got {type(world).__name__}")
    return world


class TabularPlanner:
    """The exact planner of a tabular world: batched DP, then the rollout (SPEC §3's tie rule).

    It is the :class:`~csmisspec_theory.core.pipeline.Planner` the evaluation pipeline calls;
    :func:`tabular_planner_for` keeps one per world.

    Args:
        world: The tabular world.
        chunk_size: Parameters solved together; ``None`` keeps the tables near
            :data:`CHUNK_BYTES`. It changes memory and speed, never the result.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0, 1.0], [0.0, 1.0], [1.0, 1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> plans, features = TabularPlanner(world).plan(np.array([[1.0, -0.5]]))
        >>> plans[0].states, features.tolist()
        ((0, 1, 2), [[1.0, 2.0]])
    """

    def __init__(self, world: TabularWorld, *, chunk_size: int | None = None) -> None:
        self.world = _check_world(world)
        per_theta = 8 * world.n_states * max(world.horizon + 1, world.n_actions)
        if chunk_size is None:
            self.chunk = max(1, CHUNK_BYTES // per_theta)
        elif isinstance(chunk_size, bool) or not isinstance(chunk_size, int | np.integer):
            raise InvalidTypeError(f"chunk_size must be an integer or None, got {chunk_size!r}")
        elif chunk_size < 1:
            raise InvalidArgumentError(f"chunk_size must be >= 1, got {chunk_size}")
        else:
            self.chunk = int(chunk_size)
        self._cont = ~world.terminal[world.next_state]  # (S, A): the episode goes on after (s, a)

    def solve(self, thetas: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The DP for checked ``(m, d)`` parameters.

        Returns:
            ``(rewards, values)``: ``θ·φ(s, a)`` ``(S, A, m)`` and ``V_0 … V_horizon``
            ``(horizon + 1, S, m)``.
        """
        w = self.world
        m = thetas.shape[0]
        with np.errstate(under="ignore"):  # tiny θ·φ products may flush to zero: harmless
            flat = linear_rewards(thetas, w.move_features.reshape(-1, w.dim))
        rewards = np.ascontiguousarray(flat.T.reshape(w.n_states, w.n_actions, m))
        values = np.zeros((w.horizon + 1, w.n_states, m), dtype=np.float64)
        cont = self._cont[:, :, None]
        for h in range(1, w.horizon + 1):
            q = rewards + np.where(cont, values[h - 1][w.next_state], 0.0)
            values[h] = q.max(axis=1)
            if np.array_equal(values[h], values[h - 1]):
                values[h + 1 :] = values[h]  # stationary: V_j = V_h for every j > h, exactly
                break
        return rewards, values

    def _rollout(
        self, rewards: FloatArray, values: FloatArray
    ) -> tuple[IntArray, IntArray, IntArray]:
        """States ``(m, horizon + 1)``, actions ``(m, horizon)`` and move counts ``(m,)``."""
        w = self.world
        horizon, m = w.horizon, rewards.shape[2]
        rows = np.arange(m)[:, None]
        acts = np.arange(w.n_actions)[None, :]
        states = np.empty((m, horizon + 1), dtype=np.intp)
        actions = np.zeros((m, horizon), dtype=np.intp)
        current = np.full(m, w.start, dtype=np.intp)
        states[:, 0] = current
        lengths = np.full(m, horizon, dtype=np.intp)
        done = np.zeros(m, dtype=bool)
        for t in range(1, horizon + 1):
            nxt = w.next_state[current]  # (m, A)
            later = np.where(self._cont[current], values[horizon - t][nxt, rows], 0.0)
            q = rewards[current[:, None], acts, rows] + later
            best = q.max(axis=1)
            action = np.argmax(q >= (best - TIE_TOL)[:, None], axis=1)
            moved = nxt[rows[:, 0], action]
            actions[:, t - 1] = np.where(done, 0, action)
            current = np.where(done, current, moved)
            states[:, t] = current
            arrived = ~done & w.terminal[current]
            lengths[arrived] = t
            done |= arrived
            if done.all():
                states[:, t + 1 :] = current[:, None]
                break
        return states, actions, lengths

    def values(self, thetas: npt.ArrayLike) -> FloatArray:
        """``V_horizon(start)`` of each parameter row ``(M, d)``."""
        t = check_tabular_thetas(self.world, thetas, "thetas")
        parts = [
            self.solve(t[lo : lo + self.chunk])[1][-1, self.world.start].copy()
            for lo in range(0, t.shape[0], self.chunk)
        ]
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.float64)

    def trajectories(self, thetas: npt.ArrayLike) -> list[TabularTrajectory]:
        """The optimal trajectory of each parameter row ``(M, d)`` (shared objects when equal)."""
        t = check_tabular_thetas(self.world, thetas, "thetas")
        cache: dict[bytes, TabularTrajectory] = {}
        out: list[TabularTrajectory] = []
        for lo in range(0, t.shape[0], self.chunk):
            states, actions, lengths = self._rollout(*self.solve(t[lo : lo + self.chunk]))
            for path, acts, n in zip(states, actions, lengths, strict=True):
                key = path[: n + 1].tobytes() + acts[:n].tobytes()
                traj = cache.get(key)
                if traj is None:
                    traj = trajectory_from_moves(
                        self.world, path[: n + 1].tolist(), acts[:n].tolist()
                    )
                    cache[key] = traj
                out.append(traj)
        return out

    def plan(self, thetas: FloatArray) -> tuple[list[TabularTrajectory], FloatArray]:
        """The pipeline's planner interface: trajectories and their feature counts ``(M, d)``."""
        plans = self.trajectories(thetas)
        d = self.world.dim
        feats = np.stack([p.features for p in plans]) if plans else np.zeros((0, d))
        return plans, feats

    def __repr__(self) -> str:
        return f"TabularPlanner({self.world!r})"


_PLANNERS: weakref.WeakKeyDictionary[TabularWorld, TabularPlanner] = weakref.WeakKeyDictionary()


def tabular_planner_for(world: TabularWorld) -> TabularPlanner:
    """The world's planner (one per world, kept while the world lives)."""
    w = _check_world(world)
    planner = _PLANNERS.get(w)
    if planner is None:
        planner = _PLANNERS[w] = TabularPlanner(w)
    return planner


def tabular_optimal_trajectories(
    world: TabularWorld, thetas: npt.ArrayLike
) -> list[TabularTrajectory]:
    """The optimal trajectory of each parameter vector ``(M, d)``, by one batched exact DP.

    Raises:
        InvalidTypeError: For a world that is not a :class:`TabularWorld`.
        InvalidArgumentError: For parameters that are not a finite ``(M, d)`` array.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.0], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> [t.states for t in tabular_optimal_trajectories(world, [[1.0], [-1.0]])]
        [(0, 1, 2), (0, 1, 0, 1)]

    Notes:
        Time ``O(M · horizon · S · A)``, memory ``O(chunk · S · (horizon + A))``.
    """
    return tabular_planner_for(world).trajectories(thetas)


def tabular_optimal_values(world: TabularWorld, thetas: npt.ArrayLike) -> FloatArray:
    """``V_horizon(start)`` of each parameter vector ``(M, d)``: the best return.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.0], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> tabular_optimal_values(world, [[1.0], [-1.0]]).tolist()
        [1.0, 0.0]
    """
    return tabular_planner_for(world).values(thetas)


def tabular_master_choice_set(world: TabularWorld, prior: Prior) -> list[TabularTrajectory]:
    """The master choice set ``C_M``: the optimal trajectories of the prior's parameters.

    In prior order, de-duplicated by feature count (largest componentwise difference at most
    ``1e-9`` from an element already kept: the same choice; the first is kept), SPEC §3.

    Raises:
        InvalidTypeError: For a world that is not a :class:`TabularWorld` or a prior that is
            not a :class:`~csmisspec_theory.core.beliefs.Prior`.
        InvalidArgumentError: For a prior whose dimension is not the world's feature count.

    Examples:
        >>> world = TabularWorld([[1, 0], [2, 0], [2, 2]], [[0.0], [0.0], [1.0]],
        ...                      terminal=[2], start=0, horizon=3)
        >>> [t.states for t in tabular_master_choice_set(world, Prior([[1.0], [-1.0], [2.0]]))]
        [(0, 1, 2), (0, 1, 0, 1)]
    """
    w = _check_world(world)
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    if prior.dim != w.dim:
        raise InvalidArgumentError(
            f"prior parameters must have dimension {w.dim} {w.feature_names}, got {prior.dim}"
        )
    kept: list[TabularTrajectory] = []
    kept_feats = np.empty((0, w.dim), dtype=np.float64)
    for traj in tabular_optimal_trajectories(w, prior.thetas):
        if kept_feats.shape[0] and bool(
            (np.abs(kept_feats - traj.features).max(axis=1) <= TIE_TOL).any()
        ):
            continue
        kept.append(traj)
        kept_feats = np.vstack([kept_feats, traj.features])
    return kept
