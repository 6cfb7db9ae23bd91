r"""Corrections: the human pushes the robot's trajectory within a tube around it (SPEC §6.2).

The robot executes ``ξ_R``; the human's correction is any trajectory that stays within
Chebyshev distance ``k`` of ``ξ_R`` at every step. Conventions (SPEC §6.2):

* **members** are ordinary episodes (SPEC §3) from the start: one that enters the goal stops
  there, one that does not has exactly ``horizon`` moves; the tube condition
  ``max(|r_t − r^c_t|, |c_t − c^c_t|) ≤ k`` is checked at every step ``t`` a member runs;
* the **centre** at step ``t`` is ``ξ_R``'s cell ``s_{min(t, T_R)}``: a robot trajectory that
  reached the goal early is extended by its last cell;
* two trajectories with the same cells are the same member (distinct cell sequences count,
  not action sequences).

The set is implicit and exponentially large. Its log-partition
``log Σ_{ξ∈tube} exp(β θ·φ(ξ))`` is a log-sum-exp dynamic programme over the time-expanded
graph restricted to the tube (:func:`log_partition`, batched over θ), its optimum the same
programme with max (:func:`tube_max`, :func:`tube_optimum`), its size an exact integer count
(:meth:`Tube.count`). The human can push only within ``k_H``; the robot assumes ``k_R``. Tubes
around one centre are nested, so the relation comes from the radii and the exact counts
(EQUAL when both hold the same trajectories, e.g. both cover the grid).

The beliefs ``B(θ_k | c, tube) ∝ p_k exp(β θ_k·φ(c) − log Z_k)`` go to
:func:`~csmisspec_theory.core.pipeline.measure` with a classification from
:func:`~csmisspec_theory.core.masks.classification_from_parts`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior, linear_rewards
from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.inference import BACKENDS, default_backend, scaled_values
from csmisspec_theory.core.masks import MaskClassification, classification_from_parts
from csmisspec_theory.core.pipeline import measure
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.feedback.estop import check_episode
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.validation import (
    TIE_TOL,
    as_int,
    as_sequence,
    check_beta,
    check_instance,
    check_tol,
)
from csmisspec_theory.worlds.gridworld import Gridworld, Trajectory, planner_for, rollout
from csmisspec_theory.worlds.gridworld.world import check_thetas

__all__ = [
    "CORRECTION",
    "CorrectionEvaluation",
    "Tube",
    "classify_corrections",
    "evaluate_corrections",
    "log_partition",
    "pred_table",
    "tube_max",
    "tube_optimum",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class Tube:
    """The tube of radius ``k`` around a robot trajectory: an implicit choice set.

    Attributes:
        world: The gridworld.
        centre: The robot's trajectory ``ξ_R``, an episode of ``world``.
        radius: ``k ≥ 0`` (Chebyshev distance, in cells).
        allowed: ``(horizon + 1, S)`` read-only: may a member be at cell ``s`` at step ``t``.

    Raises:
        InvalidArgumentError: For a negative radius or a centre that is not an episode of
            ``world``.
        InvalidTypeError: For a wrong type of world, centre or radius.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import rollout
        >>> world = Gridworld(np.zeros((3, 3)), horizon=2)
        >>> xi = rollout(world, ["SE", "SE"])
        >>> Tube(world, xi, 0).count(), Tube(world, xi, 1).count()
        (1, 8)
    """

    world: Gridworld
    centre: Trajectory
    radius: int
    allowed: BoolArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_episode(self.world, self.centre, "centre")
        k = as_int(self.radius, "radius")
        if k < 0:
            raise InvalidArgumentError(f"radius must be an integer >= 0, got {k}")
        h, n_cols = self.world.horizon, self.world.shape[1]
        cells = self.centre.cells
        centre = np.array([cells[min(t, len(cells) - 1)] for t in range(h + 1)])
        s = np.arange(self.world.n_states)
        rows, cols = s // n_cols, s % n_cols
        dist = np.maximum(
            np.abs(rows[None, :] - centre[:, :1]), np.abs(cols[None, :] - centre[:, 1:])
        )
        allowed = dist <= k
        allowed.setflags(write=False)
        object.__setattr__(self, "radius", k)
        object.__setattr__(self, "allowed", allowed)

    def contains(self, trajectory: Trajectory) -> bool:
        """Whether ``trajectory`` (an episode of the world) is a member.

        Raises:
            InvalidArgumentError: When ``trajectory`` is not an episode of the world.
        """
        xi = check_episode(self.world, trajectory)
        return all(bool(self.allowed[t, self.world.state_index(c)]) for t, c in enumerate(xi.cells))

    def count(self) -> int:
        """The exact number of member trajectories (Python integers, never rounded)."""
        preds, goal, start = _structure(self.world)
        n = self.world.n_states
        alive = [0] * n
        alive[start] = 1
        total = 0
        for t in range(1, self.world.horizon + 1):
            alive[goal] = 0  # an episode that entered the goal has ended
            nxt = [sum(alive[p] for p in preds[s]) if self.allowed[t, s] else 0 for s in range(n)]
            total += nxt[goal]
            alive = nxt
        return total + sum(alive) - alive[goal]


def _structure(world: Gridworld) -> tuple[list[list[int]], int, int]:
    """Distinct predecessors of every cell, the goal's and the start's state indices."""
    succ = world.successor_table()
    preds: list[set[int]] = [set() for _ in range(world.n_states)]
    for s in range(world.n_states):
        for t in succ[s].tolist():
            preds[t].add(s)
    return [sorted(p) for p in preds], world.state_index(world.goal), world.state_index(world.start)


def pred_table(world: Gridworld) -> IntArray:
    """``(S, P_max)`` distinct predecessors of every cell, padded with ``S`` (an extra column).

    A DP keeps its values in ``(M, S + 1)`` arrays whose last column is ``−inf``, so
    ``values[:, table]`` gathers every cell's predecessors at once.
    """
    check_instance(world, Gridworld, "world")
    preds, _, _ = _structure(world)
    width = max(len(p) for p in preds)
    table = np.full((world.n_states, width), world.n_states, dtype=np.intp)
    for s, p in enumerate(preds):
        table[s, : len(p)] = p
    return table


def _logsumexp(x: FloatArray, axis: int) -> FloatArray:
    """``log Σ exp`` along ``axis``; ``−inf`` where every entry is ``−inf`` (no warnings)."""
    top = x.max(axis=axis)
    safe = np.where(np.isfinite(top), top, 0.0)
    total = np.exp(x - np.expand_dims(safe, axis)).sum(axis=axis)
    with np.errstate(divide="ignore"):
        return np.where(total > 0, safe + np.log(np.where(total > 0, total, 1.0)), -np.inf)


def _forward(
    tube: Tube, thetas: FloatArray, beta: float, *, use_max: bool, backend: str | None = None
) -> FloatArray:
    """The DP over the time-expanded graph: ``(M,)`` log-partitions (or max returns).

    ``backend`` (``None``: :func:`~csmisspec_theory.core.inference.default_backend`, numba when
    it imports): ``"numba"`` runs the compiled twin,
    :func:`~csmisspec_theory.worlds.gridworld.compiled.tube_forward`.
    """
    w = tube.world
    table = pred_table(w)
    goal, start = w.state_index(w.goal), w.state_index(w.start)
    reward = scaled_values(linear_rewards(thetas, w.features.reshape(-1, 3)), beta)  # (M, S)
    name = default_backend() if backend is None else backend
    if name not in BACKENDS:
        raise InvalidArgumentError(f"backend must be one of {list(BACKENDS)}, got {name!r}")
    if name == "numba":
        from csmisspec_theory.worlds.gridworld.compiled import tube_forward

        return tube_forward(table, tube.allowed, reward, goal, start, use_max=use_max)
    m = thetas.shape[0]
    alpha = np.full((m, w.n_states + 1), -np.inf)
    alpha[:, start] = 0.0
    ends = []
    for t in range(1, w.horizon + 1):
        alpha[:, goal] = -np.inf  # an episode that entered the goal has ended
        cells = np.flatnonzero(tube.allowed[t])  # only the tube's cells at step t
        gathered = alpha[:, table[cells]]  # (M, n_t, P_max)
        best = gathered.max(axis=2) if use_max else _logsumexp(gathered, axis=2)
        alpha = np.full((m, w.n_states + 1), -np.inf)
        alpha[:, cells] = best + reward[:, cells]
        ends.append(alpha[:, goal].copy())
    last = np.delete(alpha[:, : w.n_states], goal, axis=1)
    pool = np.concatenate([np.stack(ends, axis=1), last], axis=1)
    out: FloatArray = pool.max(axis=1) if use_max else _logsumexp(pool, axis=1)
    return out


def _thetas(tube: object, thetas: npt.ArrayLike) -> tuple[Tube, FloatArray]:
    if not isinstance(tube, Tube):
        raise InvalidTypeError(f"tube must be a Tube, got {type(tube).__name__}")
    return tube, check_thetas(thetas, "thetas")


def log_partition(
    tube: Tube, thetas: npt.ArrayLike, beta: float = 1.0, *, backend: str | None = None
) -> FloatArray:
    r"""``log Σ_{ξ∈tube} exp(β θ·φ(ξ))`` for every row of ``thetas`` ``(M, 3)``, exactly.

    A log-sum-exp DP over the time-expanded graph restricted to the tube: ``O(H · S · 9 · M)``,
    whatever the number of members (which grows exponentially with the horizon). With
    ``backend="numba"`` (the default when numba, the ``compiled`` extra, imports; see
    :func:`~csmisspec_theory.core.inference.default_backend`) the DP is compiled, equal to the
    numpy reference within a few units in the last place.

    Raises:
        InvalidArgumentError: For bad ``thetas`` or ``beta`` (``β = inf`` is the max DP:
            use :func:`tube_max`), or an unknown backend.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import rollout
        >>> world = Gridworld(np.zeros((3, 3)), horizon=2)
        >>> tube = Tube(world, rollout(world, ["SE", "SE"]), 1)
        >>> round(float(np.exp(log_partition(tube, [[0.0, 0.0, 0.0]])[0])), 9)  # θ = 0: the count
        8.0
    """
    tb, th = _thetas(tube, thetas)
    b = check_beta(beta)
    if math.isinf(b):
        raise InvalidArgumentError("beta = inf has no log-partition; use tube_max")
    return _forward(tb, th, b, use_max=False, backend=backend)


def tube_max(tube: Tube, thetas: npt.ArrayLike, *, backend: str | None = None) -> FloatArray:
    """The best return ``max_{ξ∈tube} θ·φ(ξ)`` for every row of ``thetas`` (the max DP).

    ``backend`` as in :func:`log_partition`; the compiled max DP gives the same numbers.
    """
    tb, th = _thetas(tube, thetas)
    return _forward(tb, th, 1.0, use_max=True, backend=backend)


def tube_optimum(tube: Tube, theta: npt.ArrayLike) -> Trajectory:
    """A best member under ``theta`` ``(3,)``: the max DP with traceback.

    Ties go to the first maximum in a fixed order: ending at the goal earliest, else the
    lowest final state index, then the lowest predecessor index at every step back.
    """
    if not isinstance(tube, Tube):
        raise InvalidTypeError(f"tube must be a Tube, got {type(tube).__name__}")
    tb, th = tube, check_thetas(theta, "theta", single=True)
    w = tb.world
    table = pred_table(w)
    goal, start = w.state_index(w.goal), w.state_index(w.start)
    reward = linear_rewards(th, w.features.reshape(-1, 3))[0]
    alpha = np.full(w.n_states + 1, -np.inf)
    alpha[start] = 0.0
    back = []
    candidates = []
    for t in range(1, w.horizon + 1):
        alpha[goal] = -np.inf
        gathered = alpha[table]
        arg = gathered.argmax(axis=1)
        best = gathered[np.arange(w.n_states), arg]
        nxt = np.where(tb.allowed[t], best + reward, -np.inf)
        back.append(table[np.arange(w.n_states), arg])
        candidates.append((float(nxt[goal]), t, goal))
        alpha = np.append(nxt, -np.inf)
    for s in range(w.n_states):
        if s != goal:
            candidates.append((float(alpha[s]), w.horizon, s))
    top = max(v for v, _, _ in candidates)
    _, t_end, s_end = next(c for c in candidates if c[0] == top)
    states = [s_end]
    for t in range(t_end, 0, -1):
        states.append(int(back[t - 1][states[-1]]))
    states.reverse()
    succ = w.successor_table()
    actions = [int(np.flatnonzero(succ[a] == b)[0]) for a, b in itertools.pairwise(states)]
    return rollout(w, actions)


@dataclass(frozen=True, eq=False)
class CorrectionEvaluation:
    """The evaluation of correction tuples ``⟨k_R, k_H⟩`` around one robot trajectory.

    Attributes:
        batch: The pipeline's measures; ``human_choice`` and ``best`` index ``elements``.
        elements: The trajectories the classification refers to (human choices, optima).
        counts: Exact member counts ``(|C_R|, |C_H|)`` per tuple.
    """

    batch: EvaluationBatch
    elements: list[Trajectory]
    counts: list[tuple[int, int]]


def _radii(pairs: Sequence[tuple[int, int]]) -> list[tuple[int, int]]:
    out = []
    for p, pair in enumerate(as_sequence(pairs, "pairs")):
        if isinstance(pair, str | bytes) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise InvalidTypeError(f"pairs[{p}] must be a (k_R, k_H) pair, got {pair!r}")
        k_r, k_h = as_int(pair[0], f"pairs[{p}] k_R"), as_int(pair[1], f"pairs[{p}] k_H")
        if min(k_r, k_h) < 0:
            raise InvalidArgumentError(f"pairs[{p}]: a radius must be >= 0, got {pair!r}")
        out.append((k_r, k_h))
    if not out:
        raise InvalidArgumentError("pairs is empty; give at least one (k_R, k_H) pair")
    return out


def classify_corrections(
    world: Gridworld,
    centre: Trajectory,
    pairs: Sequence[tuple[int, int]],
    theta_star: npt.ArrayLike,
    *,
    tol: float = TIE_TOL,
) -> tuple[MaskClassification, list[Trajectory], list[tuple[int, int]]]:
    """Classify tube tuples ``⟨C_R, C_H⟩ = ⟨tube(k_R), tube(k_H)⟩`` (Table 1, unchanged).

    The optimal human corrects to a best member of its tube under ``θ*``, preferring (within
    ``tol``) one of the robot's tube. The ingredients come from the max DP and exact counts:
    ``c_H ∈ C_R``, the relation (nested tubes: EQUAL when the counts agree, else SUBSET or
    SUPERSET by radius) and where ``v*`` lies ("attains" = within ``tol`` of ``v*``; over an
    implicit set the tie classes of SPEC §2.2 are not chained).

    Returns:
        ``(classification, elements, counts)``: ``human_choice`` and ``best`` index ``elements``.

    Raises:
        InvalidArgumentError: For a negative radius, an empty ``pairs``, a centre that is not
            an episode of ``world`` or bad ``theta_star``.
    """
    radii = _radii(pairs)
    tol = check_tol(tol)
    t_star = check_thetas(theta_star, "theta_star", single=True)
    tubes = {k: Tube(world, centre, k) for k in sorted({k for pair in radii for k in pair})}
    elements: list[Trajectory] = []
    index: dict[Trajectory, int] = {}
    best_of: dict[int, tuple[int, float]] = {}
    for k, tube in tubes.items():
        traj = tube_optimum(tube, t_star[0])
        if traj not in index:
            index[traj] = len(elements)
            elements.append(traj)
        best_of[k] = (index[traj], float(linear_rewards(t_star, traj.features[None, :])[0, 0]))
    counts = {k: tube.count() for k, tube in tubes.items()}
    parts: list[list[float]] = []
    for k_r, k_h in radii:
        small, big = min(k_r, k_h), max(k_r, k_h)
        (i_small, v_small), (i_big, v_big) = best_of[small], best_of[big]
        shared = v_small >= v_big - tol  # the optimum is attained inside the smaller tube
        choice = i_small if (k_h <= k_r or shared) else i_big
        relation = 0 if counts[k_r] == counts[k_h] else (1 if k_r < k_h else 2)
        optimum = 0 if shared else (1 if k_r > k_h else 2)
        inside = k_h <= k_r or choice == i_small
        parts.append([inside, relation, optimum, choice, i_small if shared else i_big, v_big])
    cols = list(zip(*parts, strict=True))
    cls = classification_from_parts(*(np.array(c) for c in cols))
    return cls, elements, [(counts[k_r], counts[k_h]) for k_r, k_h in radii]


def _tube_beliefs(zs: FloatArray, chosen: FloatArray, prior: Prior, beta: float) -> BeliefBatch:
    """``B ∝ p_k exp(β θ_k·φ(c) − log Z_k)``, rows ``(P, K)``, normalised in log space."""
    with np.errstate(divide="ignore"):
        logw = np.where(
            prior.weights > 0, np.log(np.where(prior.weights > 0, prior.weights, 1)), -np.inf
        )
    logp = logw[None, :] + scaled_values(chosen, beta) - zs
    probs = np.exp(logp - _logsumexp(logp, axis=1)[:, None])
    return BeliefBatch(probs, prior.thetas)


def evaluate_corrections(
    world: Gridworld,
    centre: Trajectory,
    pairs: Sequence[tuple[int, int]],
    prior: Prior,
    theta_star: npt.ArrayLike,
    beta: float = 1.0,
    *,
    keep_probs: bool = True,
) -> CorrectionEvaluation:
    r"""Evaluate tube tuples ``⟨k_R, k_H⟩`` around ``centre`` through the pipeline's measures.

    Args:
        world: The gridworld (its exact DP plans).
        centre: The robot's trajectory ``ξ_R``.
        pairs: ``(k_R, k_H)`` radii, the robot's assumed and the human's real tube.
        prior: The prior (dimension 3).
        theta_star: The true parameters ``(3,)``.
        beta: Rationality ``β``, finite.
        keep_probs: Keep the beliefs.

    Raises:
        InvalidArgumentError: For a negative radius, ``β = inf`` or any input
            :func:`classify_corrections` rejects.
        UndefinedMeasureError: When a tuple is DETECTABLE (the human's correction leaves the
            robot's tube).

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> from csmisspec_theory.worlds.gridworld import rollout
        >>> world = Gridworld(np.zeros((3, 3)), horizon=3)
        >>> xi = rollout(world, ["E", "S", "S"])
        >>> out = evaluate_corrections(world, xi, [(2, 1), (1, 2)], circle_prior(8),
        ...                            default_theta_star(8))
        >>> [str(c) for c in out.batch.classification.classes()], out.counts
        (['A2', 'A1'], [(129, 84), (84, 129)])
        >>> bool(out.batch.regret[0] == -out.batch.regret[1])
        True
    """
    b = check_beta(beta)
    if math.isinf(b):
        raise InvalidArgumentError("beta = inf is not supported for corrections (no log-partition)")
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    cls, elements, counts = classify_corrections(world, centre, pairs, theta_star)
    bad = np.flatnonzero(cls.code == MisspecificationClass.DETECTABLE.int_code)
    if bad.size:
        raise UndefinedMeasureError(
            f"pairs[{int(bad[0])}] is DETECTABLE: the human's correction leaves the robot's "
            "tube, so B_R and the measures are undefined"
        )
    radii = _radii(pairs)
    zs = {
        k: log_partition(Tube(world, centre, k), prior.thetas, b)
        for k in {x for p in radii for x in p}
    }
    u = linear_rewards(prior.thetas, np.stack([t.features for t in elements]))  # (K, n)
    chosen = u[:, cls.human_choice].T  # (P, K)
    b_h = _tube_beliefs(np.stack([zs[k_h] for _, k_h in radii]), chosen, prior, b)
    b_r = _tube_beliefs(np.stack([zs[k_r] for k_r, _ in radii]), chosen, prior, b)
    empty = np.zeros((len(radii), 0), dtype=bool)
    batch = measure(
        cls, empty, empty, b_h, b_r, planner_for(world), theta_star, keep_probs=keep_probs
    )
    return CorrectionEvaluation(batch=batch, elements=elements, counts=counts)


CORRECTION = register_feedback(
    FeedbackType(
        name="correction",
        choice_set="every episode that stays within Chebyshev distance k of the robot's "
        "trajectory at every step (a tube; implicit, exponentially large)",
        grounding="the identity: the corrected trajectory's value is θ·φ(ξ)",
        misspecification="the robot assumes a radius k_R different from the human's k_H (the "
        "human can push only within k_H)",
        module=__name__,
    )
)
"""Corrections, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
