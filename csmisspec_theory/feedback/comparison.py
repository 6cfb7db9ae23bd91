r"""Comparisons (best-of-K): the human picks the best of the K trajectories shown (SPEC §6.2).

The choice set is the query ``Q`` shown and the grounding the identity, so comparisons over a
pool of trajectories are a :class:`~csmisspec_theory.core.pipeline.ChoiceProblem` with
``U = Φ θᵀ``, as for demonstrations (a best-of-2 comparison *is* one from a two-element set).
Misspecification, as mask pairs the classifier handles unchanged: **inattention**
(:func:`inattention_masks`, ``C_H = A ⊊ Q = C_R``) and an **unshown option**
(:func:`unshown_masks`, ``C_H = Q ∪ E``, e.g. :func:`stay_put`). Each is the other's swap.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence, Set

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.pipeline import ChoiceProblem, HumanModel, evaluate
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback.demonstration import EVALUATION_TOL, demonstration_problem
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.models import BoltzmannRobot, OptimalHuman
from csmisspec_theory.validation import (
    as_indices,
    as_sequence,
    check_flag,
    check_method,
    check_size,
)
from csmisspec_theory.worlds.gridworld import Gridworld, Trajectory

__all__ = [
    "COMPARISON",
    "MAX_POOL",
    "comparison_problem",
    "evaluate_comparisons",
    "inattention_masks",
    "stay_put",
    "unshown_masks",
]

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

MAX_POOL = 10**7
"""The largest pool a comparison's masks are built over (each mask holds ``n`` booleans)."""


def stay_put(world: Gridworld) -> Trajectory:
    """The option of declining every trajectory shown: zero moves, zero features.

    Raises:
        InvalidTypeError: When ``world`` is not a :class:`Gridworld`.

    Examples:
        >>> import numpy as np
        >>> t = stay_put(Gridworld(np.zeros((2, 2))))
        >>> t.cells, t.features.tolist()
        (((0, 0),), [0.0, 0.0, 0.0])
    """
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    return Trajectory(cells=(world.start,), actions=(), features=np.zeros(3), ends_at_goal=False)


def comparison_problem(
    world: Gridworld, pool: Sequence[Trajectory], prior: Prior, theta_star: npt.ArrayLike
) -> ChoiceProblem:
    """The problem of comparisons among ``pool``, distinct trajectories a query may show.

    The human may also weigh pool elements not shown; the world's exact DP plans.

    Raises:
        InvalidArgumentError: For an empty pool, one holding a trajectory twice, or a bad
            prior or ``theta_star``.
        InvalidTypeError: For a wrong type of world, prior or pool element.
    """
    items = list(as_sequence(pool, "pool"))
    for i, t in enumerate(items):
        if not isinstance(t, Trajectory):
            raise InvalidTypeError(f"pool[{i}] must be a Trajectory, got {type(t).__name__}")
    if len(set(items)) != len(items):
        raise InvalidArgumentError("pool holds a trajectory more than once")
    return demonstration_problem(world, items, prior, theta_star)


def _indices(n: int, indices: Iterable[int], name: str) -> IntArray:
    """Distinct pool indices ``0..n-1``, sorted (pool order breaks ties)."""
    raw = as_indices(list(indices) if isinstance(indices, Set) else indices, name)  # any order
    if not raw:
        raise InvalidArgumentError(f"{name} is empty; a query needs at least one trajectory")
    if min(raw) < 0 or max(raw) >= n:
        raise InvalidArgumentError(f"{name}: indices must lie in 0..{n - 1}, got {raw}")
    rows = np.array(sorted(raw), dtype=np.intp)
    if np.any(np.diff(rows) == 0):
        raise InvalidArgumentError(f"{name}: an index appears more than once in {raw}")
    return rows


def _mask(n: int, rows: IntArray) -> BoolArray:
    out = np.zeros((1, n), dtype=bool)
    out[0, rows] = True
    return out


def inattention_masks(
    n: int, shown: Iterable[int], attended: Iterable[int]
) -> tuple[BoolArray, BoolArray]:
    """``(1, n)`` masks ``(C_R, C_H) = (Q, A)``: the human attended only to ``A ⊊ Q``.

    Raises:
        InvalidArgumentError: For ``|Q| < 2``, ``A`` not a non-empty proper subset of ``Q``, or
            pool indices out of range, repeated or missing.
        InvalidTypeError: For a non-integer index.

    Examples:
        >>> r, h = inattention_masks(3, [0, 1, 2], [2])
        >>> r.tolist(), h.tolist()
        ([[True, True, True]], [[False, False, True]])
    """
    size = check_size(n, "n", limit=MAX_POOL)
    q = _indices(size, shown, "shown")
    a = _indices(size, attended, "attended")
    if q.size < 2:
        raise InvalidArgumentError(f"a comparison shows at least 2 trajectories, got {q.size}")
    if not np.isin(a, q).all() or a.size == q.size:
        raise InvalidArgumentError(
            f"attended {a.tolist()} must be a proper subset of shown {q.tolist()}"
        )
    return _mask(size, q), _mask(size, a)


def unshown_masks(
    n: int, shown: Iterable[int], extra: Iterable[int]
) -> tuple[BoolArray, BoolArray]:
    """``(1, n)`` masks ``(C_R, C_H) = (Q, Q ∪ E)``: the human also weighs ``E``, not shown.

    ``Q`` may be a single trajectory (accept or decline, with ``E`` the :func:`stay_put` option).

    Raises:
        InvalidArgumentError: When ``E`` meets ``Q``, or for bad indices (as
            :func:`inattention_masks`).
        InvalidTypeError: For a non-integer index.

    Examples:
        >>> r, h = unshown_masks(3, [0, 1], [2])
        >>> r.tolist(), h.tolist()
        ([[True, True, False]], [[True, True, True]])
    """
    size = check_size(n, "n", limit=MAX_POOL)
    q = _indices(size, shown, "shown")
    e = _indices(size, extra, "extra")
    if np.isin(e, q).any():
        raise InvalidArgumentError(f"extra {e.tolist()} must not meet shown {q.tolist()}")
    return _mask(size, q), _mask(size, np.union1d(q, e))


def evaluate_comparisons(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    beta: float = 1.0,
    *,
    human_model: HumanModel | None = None,
    keep_probs: bool = True,
) -> EvaluationBatch:
    r"""Evaluate ``(P, n)`` mask tuples ``⟨C_R, C_H⟩`` over the pool by the pipeline.

    ``human_model`` chooses (the optimal human, ``tol = 1e-9``, by default); a Boltzmann robot
    with ``beta`` infers ``B_R`` and ``B_H``.

    Raises:
        UndefinedMeasureError: When a tuple is DETECTABLE (the human picked an unshown option).
        InvalidArgumentError: For masks of the wrong shape, empty sets or a bad ``beta``.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> from csmisspec_theory.worlds.gridworld import master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior, ts = circle_prior(36), default_theta_star(36)
        >>> pool = master_choice_set(world, prior)
        >>> problem = comparison_problem(world, pool, prior, ts)
        >>> r, h = inattention_masks(len(pool), [0, 1], [0])  # missed the better one
        >>> str(evaluate_comparisons(problem, r, h).classification.classes()[0])
        'B2'
    """
    if human_model is not None:
        check_method(human_model, "human_model", "choose")
    return evaluate(
        problem,
        robot,
        human,
        human_model=OptimalHuman(EVALUATION_TOL) if human_model is None else human_model,
        robot_model=BoltzmannRobot(beta),
        tol=EVALUATION_TOL,
        keep_probs=check_flag(keep_probs, "keep_probs"),
    )


COMPARISON = register_feedback(
    FeedbackType(
        name="comparison",
        choice_set="the K trajectories shown in a query (best-of-K; K = 2 is a pairwise "
        "comparison)",
        grounding="the identity: a trajectory's value is θ·φ(ξ)",
        misspecification="the human did not attend to some shown options (C_H ⊊ C_R), or also "
        "weighs an option not shown, such as staying put (C_H ⊋ C_R)",
        module=__name__,
    )
)
"""Comparisons, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
