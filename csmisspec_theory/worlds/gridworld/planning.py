r"""Exact finite-horizon planning in a gridworld, trajectories and the master choice set.

The dynamic programme of SPEC §3: with ``h`` steps left, ``V_0 = 0`` and

.. math::

    V_h(s) = \max_a \bigl[\theta\cdot\phi(s') + (0 \text{ if } s' \text{ is the goal else }
    V_{h-1}(s'))\bigr], \qquad s' = T(s, a),

solved for many parameter vectors at once. The optimal trajectory rolls out from the start,
taking at each step the first action (order N, NE, E, SE, S, SW, W, NW) whose value is within
``1e-9`` of the best, and stops on entering the goal or after ``horizon`` moves.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior, linear_rewards
from csmisspec_theory.core.inference import default_backend
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import TIE_TOL
from csmisspec_theory.worlds.gridworld._kernel import Kernel, backup, kernel_of
from csmisspec_theory.worlds.gridworld.trajectories import Trajectory, trajectory_from_states
from csmisspec_theory.worlds.gridworld.world import (
    Gridworld,
    check_thetas,
)

__all__ = [
    "DEFAULT_CHUNK_BYTES",
    "DP_BACKENDS",
    "MASTER_SET_TOL",
    "MAX_MASTER_SET_SECONDS",
    "GridworldPlanner",
    "default_backend",
    "master_choice_set",
    "optimal_trajectories",
    "optimal_trajectory",
    "optimal_values",
    "planner_for",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

DEFAULT_CHUNK_BYTES = 64 * 2**20
"""Bytes of value tables kept per chunk of parameters (``horizon × S × chunk`` floats)."""

MASTER_SET_TOL = TIE_TOL
"""Feature counts whose largest componentwise difference is at most this are the same choice."""


def _check_world(world: object) -> Gridworld:
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    return world


def _chunk_rows(world: Gridworld, chunk_size: int | None) -> int:
    if chunk_size is None:
        # Keep the four (S, chunk) tables a DP step touches (the previous step's, the next
        # one's, the maxima and the rewards) within a core's L2 cache, and all the horizon's
        # tables within DEFAULT_CHUNK_BYTES.
        by_cache = _CACHE_BYTES // (8 * world.n_states)
        by_memory = DEFAULT_CHUNK_BYTES // (8 * world.n_states * (world.horizon + 2))
        return max(1, min(by_cache, by_memory))
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int | np.integer):
        raise InvalidTypeError(f"chunk_size must be an integer or None, got {chunk_size!r}")
    if chunk_size < 1:
        raise InvalidArgumentError(f"chunk_size must be >= 1, got {chunk_size}")
    return int(chunk_size)


_CACHE_BYTES = 384 * 2**10
"""Bytes of one ``(S, chunk)`` table: four of them fill three quarters of a 2 MiB L2 cache.

Measured on the development machine (20 × 20 world, 2 MiB L2 a core): 122 parameters a chunk
against 163 (a 512 KiB table) is about 15 % faster with the numba DP and 25 % with numpy."""


def _numpy_dp(
    kernel: Kernel,
    thetas: FloatArray,
    goal: int,
    entry: FloatArray,
    value: FloatArray,
    reach: bool = False,
) -> None:
    """The reference DP backend: fill ``entry`` and ``value`` in place (numpy, exact).

    ``reach=True`` lets a backend compute only what a rollout from the start reads:
    ``entry[k]`` where ``kernel.depth ≤ horizon − k`` (the cells the start reaches in the
    ``horizon − k`` moves before that table is read) and ``value`` at the start; the rest of the
    tables may then hold anything. This reference ignores it and fills everything.

    ``thetas`` is ``(m, 3)``; ``entry[0]`` becomes the ``(S, m)`` rewards of entering each state,
    :func:`~csmisspec_theory.core.beliefs.linear_rewards` (a backend computes the same
    operations in the same order). On return, for
    ``k = 0 … horizon − 1``, ``entry[k][s'] = θ·φ(s') + (0 if s' is the goal else V_k(s'))``,
    and ``value`` holds ``V_horizon``. States are on the first axis, so every shifted slice of
    the backup is a contiguous block.

    Early stop, exact: when ``entry[k]`` equals ``entry[k − 1]`` in every entry, the backup of
    the one is the backup of the other, so ``V_{k+1} = V_k`` and every later table is the same
    numbers; the remaining tables are filled by copying and ``value`` already holds
    ``V_horizon``. The tables are those of the full recursion bit for bit (no ``-0.0`` arises:
    rewards start from ``+0.0``), so the shared rollout and its tie rule see the same values.
    """
    horizon = entry.shape[0]
    with np.errstate(under="ignore"):  # tiny θ·φ products may flush to zero: harmless
        entry[0] = linear_rewards(thetas, kernel.features).T
    reward = entry[0]
    for k in range(1, horizon + 1):
        backup(kernel, entry[k - 1], value)  # V_k
        if k < horizon:
            np.add(reward, value, out=entry[k])
            entry[k, goal] = reward[goal]
            if np.array_equal(entry[k], entry[k - 1]):
                entry[k + 1 :] = entry[k]  # stationary: V_j = V_k for every j > k
                return


DPBackend = Callable[[Kernel, FloatArray, int, FloatArray, FloatArray, bool], None]

DP_BACKENDS: dict[str, DPBackend] = {"numpy": _numpy_dp}
"""The DP backends a :class:`GridworldPlanner` can use, by name.

A backend fills the value tables in place (see ``_numpy_dp``); the rollout and its tie rule
stay shared, so every backend gives the same trajectories. ``"numpy"`` is the reference;
``"numba"`` (the ``compiled`` extra, :mod:`~csmisspec_theory.worlds.gridworld.compiled`)
registers itself on first use. The default of :func:`planner_for` is :func:`default_backend`:
the environment variable ``CSMISSPEC_DP_BACKEND`` when set, else numba when it imports, else
numpy (the one choice of every compiled kernel: this DP, the correction tube's DP and the
posterior kernel).
"""


RolloutBackend = Callable[[Kernel, FloatArray, int, int, float], tuple[IntArray, IntArray]]


def _backend(name: str) -> tuple[DPBackend, RolloutBackend]:
    """The DP and rollout of the backend called ``name``, loading the compiled one on first use."""
    if name == "numba" and name not in DP_BACKENDS:
        from csmisspec_theory.worlds.gridworld.compiled import numba_dp, numba_rollout

        DP_BACKENDS["numba"] = numba_dp
        _ROLLOUTS["numba"] = numba_rollout
    if name not in DP_BACKENDS:
        raise InvalidArgumentError(
            f"backend must be one of {sorted({*DP_BACKENDS, 'numba'})}, got {name!r}"
        )
    return DP_BACKENDS[name], _ROLLOUTS.get(name, _rollout)


def _rollout(
    kernel: Kernel, entry: FloatArray, start: int, goal: int, tol: float = TIE_TOL
) -> tuple[IntArray, IntArray]:
    """Roll the optimal policy out of the value tables, SPEC §3's tie rule.

    At each step take the first action whose value is within ``1e-9`` of the best; stop on
    entering the goal or after ``horizon`` moves.

    Returns:
        ``(states, lengths)``: ``(m, horizon + 1)`` state indices (padded with the final state)
        and ``(m,)`` numbers of moves.
    """
    succ = kernel.succ
    horizon, _, m = entry.shape
    rows = np.arange(m)
    states = np.empty((m, horizon + 1), dtype=np.intp)
    states[:, 0] = start
    current = np.full(m, start, dtype=np.intp)
    lengths = np.full(m, horizon, dtype=np.intp)
    done = np.zeros(m, dtype=bool)
    for t in range(1, horizon + 1):
        nxt = succ[current]  # (m, 8)
        q = entry[horizon - t][nxt, rows[:, None]]  # (m, 8)
        best = q.max(axis=1)
        action = np.argmax(q >= (best - tol)[:, None], axis=1)
        moved = nxt[rows, action]
        current = np.where(done, current, moved)
        states[:, t] = current
        arrived = ~done & (current == goal)
        lengths[arrived] = t
        done |= arrived
        if done.all():
            states[:, t + 1 :] = current[:, None]
            break
    return states, lengths


_ROLLOUTS: dict[str, RolloutBackend] = {"numpy": _rollout}


class GridworldPlanner:
    """The gridworld's exact planner: batched finite-horizon DP, then the rollout (SPEC §3).

    It owns the world's successor kernel and its value-table workspace (reused across calls:
    fresh memory costs page faults) and is the :class:`~csmisspec_theory.core.pipeline.Planner`
    the evaluation pipeline calls. :func:`planner_for` keeps one per world.

    Args:
        world: The gridworld.
        backend: A name in :data:`DP_BACKENDS` (``"numpy"``, the reference, or ``"numba"``);
            ``None``: :func:`default_backend`.
        chunk_size: Parameters solved together; ``None`` keeps the tables near
            :data:`DEFAULT_CHUNK_BYTES`. It changes memory and speed, never the result.

    Examples:
        >>> planner = GridworldPlanner(Gridworld(np.zeros((2, 2)), horizon=3))
        >>> plans, features = planner.plan(np.array([[0.0, 1.0, -1.0]]))
        >>> plans[0].cells, features.tolist()
        (((0, 0), (1, 1)), [[0.0, 1.0, 1.0]])
    """

    def __init__(
        self, world: Gridworld, *, backend: str | None = None, chunk_size: int | None = None
    ) -> None:
        self.world = _check_world(world)
        self.backend = default_backend() if backend is None else backend
        self._dp, self._rollout = _backend(self.backend)
        self.chunk = _chunk_rows(self.world, chunk_size)
        self._kernel = kernel_of(self.world)
        self._workspace = np.empty(0, dtype=np.float64)

    def _tables(self, m: int) -> tuple[FloatArray, FloatArray]:
        """``entry`` ``(horizon, S, m)`` and ``value`` ``(S, m)`` views of the workspace."""
        horizon, n_states = self.world.horizon, self.world.n_states
        size = (horizon + 1) * n_states * m
        if self._workspace.size < size:
            self._workspace = _workspace(self.world, m)
        entry = self._workspace[: horizon * n_states * m].reshape(horizon, n_states, m)
        value = self._workspace[horizon * n_states * m : size].reshape(n_states, m)
        return entry, value

    def solve(self, thetas: FloatArray, *, reach: bool = False) -> tuple[FloatArray, FloatArray]:
        """Run the DP for a chunk of ``(m, 3)`` parameters; the tables live in the workspace.

        Args:
            thetas: ``(m, 3)`` parameters.
            reach: Only what a rollout from the start reads must be right (see ``_numpy_dp``):
                the backend may skip the cells the start cannot reach in time.

        Returns:
            ``(entry, value)``: the tables of the chosen backend (valid until the next call).
        """
        world = self.world
        entry, value = self._tables(thetas.shape[0])
        goal = world.state_index(world.goal)
        DP_BACKENDS[self.backend](self._kernel, thetas, goal, entry, value, reach)
        return entry, value

    def values(self, thetas: npt.ArrayLike) -> FloatArray:
        """``V_horizon(start)`` of each parameter row ``(M, 3)``."""
        t = check_thetas(thetas, "thetas")
        start = self.world.state_index(self.world.start)
        parts = [
            self.solve(t[lo : lo + self.chunk], reach=True)[1][start].copy()
            for lo in range(0, t.shape[0], self.chunk)
        ]
        self._release()
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.float64)

    def trajectories(self, thetas: npt.ArrayLike) -> list[Trajectory]:
        """The optimal trajectory of each parameter row ``(M, 3)`` (shared objects when equal)."""
        t = check_thetas(thetas, "thetas")
        world = self.world
        start, goal = world.state_index(world.start), world.state_index(world.goal)
        cache: dict[bytes, Trajectory] = {}
        out: list[Trajectory] = []
        for lo in range(0, t.shape[0], self.chunk):
            entry, _ = self.solve(t[lo : lo + self.chunk], reach=True)
            states, lengths = self._rollout(self._kernel, entry, start, goal, TIE_TOL)
            for row, length in zip(states, lengths, strict=True):
                path = row[: length + 1]
                key = path.tobytes()
                traj = cache.get(key)
                if traj is None:
                    traj = cache[key] = trajectory_from_states(world, path.tolist())
                out.append(traj)
        self._release()
        return out

    def _release(self) -> None:
        """Free the value tables between calls (a world's planner lives as long as the world)."""
        self._workspace = np.empty(0, dtype=np.float64)

    def plan(self, thetas: FloatArray) -> tuple[list[Trajectory], FloatArray]:
        """The pipeline's planner interface: trajectories and their feature counts ``(M, 3)``."""
        plans = self.trajectories(thetas)
        feats = np.stack([p.features for p in plans]) if plans else np.zeros((0, 3))
        return plans, feats

    def __repr__(self) -> str:
        return f"GridworldPlanner({self.world!r}, backend={self.backend!r})"


_PLANNERS: weakref.WeakKeyDictionary[Gridworld, GridworldPlanner] = weakref.WeakKeyDictionary()


def planner_for(world: Gridworld, *, chunk_size: int | None = None) -> GridworldPlanner:
    """The world's planner (one per world and chunk size, kept while the world lives)."""
    w = _check_world(world)
    if chunk_size is not None:
        return GridworldPlanner(w, chunk_size=chunk_size)
    planner = _PLANNERS.get(w)
    if planner is None or planner.backend != default_backend():
        planner = _PLANNERS[w] = GridworldPlanner(w)
    return planner


MAX_DP_BYTES = 4 * 2**30
"""Largest value-table workspace the exact DP allocates (4 GiB): it keeps ``horizon + 1`` tables
of ``H·W`` values per parameter of a chunk for the rollout."""


def _workspace(world: Gridworld, chunk: int) -> FloatArray:
    size = (world.horizon + 1) * world.n_states * max(chunk, 1)
    if 8 * size > MAX_DP_BYTES:
        raise InvalidArgumentError(
            f"the exact DP needs (horizon + 1) × cells × chunk = {world.horizon + 1} × "
            f"{world.n_states} × {max(chunk, 1)} float64 values ({8 * size / 2**30:.1f} GiB), "
            f"more than {MAX_DP_BYTES / 2**30:.0f} GiB; use a shorter horizon, a smaller grid "
            "or a smaller chunk_size"
        )
    return np.empty(size, dtype=np.float64)


def optimal_trajectories(
    world: Gridworld, thetas: npt.ArrayLike, *, chunk_size: int | None = None
) -> list[Trajectory]:
    r"""The optimal trajectory of each parameter vector, by one batched exact DP.

    Args:
        world: The gridworld.
        thetas: Parameters, shape ``(M, 3)`` in the order ``(w_lava, w_goal, w_alive)``.
        chunk_size: Parameters solved together; ``None`` picks one that keeps the value tables
            near :data:`DEFAULT_CHUNK_BYTES`. It changes memory and speed, never the result.

    Returns:
        ``M`` trajectories, in the order of ``thetas``. Parameters with the same optimal
        trajectory share one :class:`Trajectory` object.

    Raises:
        InvalidTypeError: For a world that is not a :class:`Gridworld` or a bad ``chunk_size``.
        InvalidArgumentError: For parameters that are not a finite ``(M, 3)`` array.

    Examples:
        >>> world = Gridworld(np.zeros((3, 3)), horizon=5)
        >>> a, b = optimal_trajectories(world, [[0.0, 2.0, -1.0], [0.0, 0.0, 1.0]])
        >>> a.cells, a.ends_at_goal
        (((0, 0), (1, 1), (2, 2)), True)
        >>> b.length, b.ends_at_goal
        (5, False)

    Notes:
        Time ``O(M · horizon · S · 8)`` for ``S = H·W`` cells, vectorised over parameters
        and cells; memory ``O(chunk · horizon · S)``. Ties between actions are broken by
        taking the first action whose value is within ``1e-9`` of the best (SPEC §3).
    """
    return planner_for(world, chunk_size=chunk_size).trajectories(thetas)


def optimal_trajectory(world: Gridworld, theta: npt.ArrayLike) -> Trajectory:
    """The optimal trajectory for parameters ``theta`` (shape ``(3,)``), SPEC §3.

    Exactly ``optimal_trajectories(world, [theta])[0]``.

    Raises:
        InvalidTypeError: For a world that is not a :class:`Gridworld`.
        InvalidArgumentError: For parameters that are not a finite ``(3,)`` vector.

    Examples:
        >>> world = Gridworld(np.zeros((2, 2)), horizon=3)
        >>> optimal_trajectory(world, [0.0, 1.0, -1.0]).cells
        ((0, 0), (1, 1))
    """
    return optimal_trajectories(world, check_thetas(theta, "theta", single=True))[0]


def optimal_values(
    world: Gridworld, thetas: npt.ArrayLike, *, chunk_size: int | None = None
) -> FloatArray:
    """The optimal value ``V_horizon(start)`` of each parameter vector.

    It equals the return of the optimal trajectory up to floating-point rounding (the DP sums
    rewards backwards, a trajectory's return sums features forwards).

    Args:
        world: The gridworld.
        thetas: Parameters, shape ``(M, 3)``.
        chunk_size: As in :func:`optimal_trajectories`.

    Returns:
        Values, shape ``(M,)``.

    Raises:
        InvalidTypeError: For a world that is not a :class:`Gridworld` or a bad ``chunk_size``.
        InvalidArgumentError: For parameters that are not a finite ``(M, 3)`` array.

    Examples:
        >>> world = Gridworld(np.zeros((2, 2)), horizon=3)
        >>> optimal_values(world, [[0.0, 1.0, -1.0], [0.0, 1.0, 1.0]]).tolist()
        [0.0, 4.0]
    """
    return planner_for(world, chunk_size=chunk_size).values(thetas)


MAX_MASTER_SET_SECONDS = 12.0
"""The longest :func:`master_choice_set` is allowed to plan, by its estimate (seconds).

The estimate is ``K × horizon × H·W`` DP cell-updates at the backend's measured rate
(:data:`_SECONDS_PER_UPDATE`: about 80 µs a parameter on a 20 × 20 world of horizon 35 with
numpy, 10 µs with numba, 2 cores). It is an upper bound: the DP may stop early when its values
become stationary. ``K = 200,000`` on a paper world (about 16 s with numpy) is refused before
any planning, with the limit and the way out named."""

_SECONDS_PER_UPDATE = {"numpy": 5.7e-9, "numba": 7e-10}


def _check_master_work(world: Gridworld, k: int, backend: str) -> None:
    updates = k * world.horizon * world.n_states
    seconds = updates * _SECONDS_PER_UPDATE.get(backend, _SECONDS_PER_UPDATE["numpy"])
    if seconds > MAX_MASTER_SET_SECONDS:
        faster = " or the numba backend (CSMISSPEC_DP_BACKEND=numba)" if backend != "numba" else ""
        raise InvalidArgumentError(
            f"the master set of K = {k:,} parameters plans K × horizon × cells = {k:,} × "
            f"{world.horizon} × {world.n_states:,} = {updates:.2g} DP cell-updates, about "
            f"{seconds:,.0f} s with the {backend} backend; the limit is "
            f"{MAX_MASTER_SET_SECONDS:g} s (MAX_MASTER_SET_SECONDS): use a smaller K, a "
            f"shorter horizon or a smaller grid{faster}"
        )


def master_choice_set(
    world: Gridworld, prior: Prior, *, chunk_size: int | None = None
) -> list[Trajectory]:
    """The master choice set ``C_M(x)``: every trajectory optimal for some prior parameter.

    The optimal trajectories of the prior's parameters, in prior order, de-duplicated by feature
    count: a trajectory whose features are within :data:`MASTER_SET_TOL` (largest componentwise
    difference) of an element already kept is the same choice and is dropped; the first is kept
    (SPEC §3).

    Args:
        world: The gridworld.
        prior: The prior; its parameters must have dimension 3.
        chunk_size: As in :func:`optimal_trajectories`.

    Returns:
        The master set, a list of distinct trajectories in prior order.

    Raises:
        InvalidTypeError: For a world that is not a :class:`Gridworld` or a prior that is
            not a :class:`~csmisspec_theory.core.inference.Prior`.
        InvalidArgumentError: For a prior whose dimension is not 3, or one so large that the
            planning would take more than :data:`MAX_MASTER_SET_SECONDS` by its estimate
            (refused before any planning; the message names K, the estimate and the limit).

    Examples:
        >>> from csmisspec_theory.worlds.gridworld import circle_prior
        >>> world = Gridworld(np.zeros((3, 3)), horizon=4)
        >>> [(t.length, t.ends_at_goal) for t in master_choice_set(world, circle_prior(8))]
        [(4, True), (2, True)]
    """
    w = _check_world(world)
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    if prior.dim != 3:
        raise InvalidArgumentError(
            f"prior parameters must have dimension 3 (w_lava, w_goal, w_alive), got {prior.dim}"
        )
    _check_master_work(w, prior.k, planner_for(w, chunk_size=chunk_size).backend)
    kept: list[Trajectory] = []
    kept_feats = np.empty((0, 3), dtype=np.float64)
    for traj in optimal_trajectories(w, prior.thetas, chunk_size=chunk_size):
        if kept_feats.shape[0] and bool(
            (np.abs(kept_feats - traj.features).max(axis=1) <= MASTER_SET_TOL).any()
        ):
            continue
        kept.append(traj)
        kept_feats = np.vstack([kept_feats, traj.features])
    return kept
