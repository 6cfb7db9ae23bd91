r"""Demonstrations, the paper's feedback type: evaluate tuples of trajectory sets (SPEC §2.5, §6.2).

The choice is a trajectory and its grounding is the identity, so the value matrix of a master
set of trajectories is ``U = Φ θᵀ`` with ``Φ`` their feature counts (:func:`demonstration_problem`).

For a tuple of trajectory sets, the optimal human picks ``c_H`` (true reward ``θ*·φ(ξ)``), the
robot infers ``B_H = B(· | c_H, C_H)`` and ``B_R = B(· | c_H, C_R)``, plans with each belief's
mean parameters and is scored by the true reward:

* entropy change ``ΔH = H(B_H) − H(B_R)``;
* regret ``θ*·φ(ξ*(θ̄_H)) − θ*·φ(ξ*(θ̄_R))``.

:func:`evaluate_masks` and :func:`evaluate_pairs` evaluate many tuples over one master set in one
call of the pipeline (:func:`~csmisspec_theory.core.pipeline.evaluate`): one batched posterior
for all the beliefs and one batched DP for all the distinct mean parameters.
:func:`evaluate_pair` is a batch of one over the union of its two sets.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior, linear_rewards
from csmisspec_theory.core.choices import classify
from csmisspec_theory.core.masks import index_set_masks
from csmisspec_theory.core.pipeline import ChoiceProblem, evaluate
from csmisspec_theory.core.results import EvaluationBatch, PairEvaluation
from csmisspec_theory.errors import CsMisspecError, InvalidArgumentError, InvalidTypeError
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.models import BoltzmannRobot, GivenChoices, OptimalHuman
from csmisspec_theory.validation import TIE_TOL, as_sequence, check_pair_masks
from csmisspec_theory.worlds.gridworld import Trajectory
from csmisspec_theory.worlds.gridworld.planning import planner_for
from csmisspec_theory.worlds.gridworld.world import Gridworld, check_thetas

__all__ = [
    "DEMONSTRATION",
    "EVALUATION_TOL",
    "demonstration_problem",
    "evaluate_masks",
    "evaluate_pair",
    "evaluate_pairs",
    "evaluate_paper_setting",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

EVALUATION_TOL = TIE_TOL
"""Tolerance of the classification in pair evaluation (feature counts are float sums)."""


def _rows(spec: object, n: int, where: str) -> IntArray:
    """Parse one choice set of a pair: a boolean mask of length ``n`` or distinct row indices.

    Returns the rows in increasing (master) order.
    """
    if isinstance(spec, np.ndarray) and spec.dtype == np.bool_:
        if spec.shape != (n,):
            raise InvalidArgumentError(
                f"{where}: a membership mask must have shape ({n},), got {spec.shape}"
            )
        rows: IntArray = np.flatnonzero(spec).astype(np.intp)
    else:
        if isinstance(spec, str | bytes) or not isinstance(spec, Iterable):
            raise InvalidTypeError(
                f"{where} must be a boolean mask or a sequence of master indices, got {spec!r}"
            )
        items = list(spec)
        for i in items:
            if isinstance(i, bool | np.bool_) or not isinstance(i, numbers.Integral):
                raise InvalidTypeError(
                    f"{where} must hold integer master indices, got {i!r} ({type(i).__name__})"
                )
        rows = np.array(items, dtype=np.intp)
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            bad = int(rows[(rows < 0) | (rows >= n)][0])
            raise InvalidArgumentError(f"{where}: index {bad} is outside the master set 0..{n - 1}")
        rows = np.sort(rows)
        if rows.size > 1 and bool((np.diff(rows) == 0).any()):
            dup = int(rows[1:][np.diff(rows) == 0][0])
            raise InvalidArgumentError(f"{where}: master index {dup} appears more than once")
    if rows.size == 0:
        raise InvalidArgumentError(f"{where} is empty; a choice set needs at least one element")
    return rows


def _check_common(
    world: object, theta_star: npt.ArrayLike, prior: object
) -> tuple[Gridworld, FloatArray, Prior]:
    if not isinstance(world, Gridworld):
        raise InvalidTypeError(f"world must be a Gridworld, got {type(world).__name__}")
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    if prior.dim != 3:
        raise InvalidArgumentError(
            f"prior parameters must have dimension 3 (w_lava, w_goal, w_alive), got {prior.dim}"
        )
    return world, check_thetas(theta_star, "theta_star", single=True)[0], prior


def evaluate_pairs(
    world: Gridworld,
    master: Sequence[Trajectory],
    pairs: Iterable[tuple[Any, Any]],
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
    *,
    chunk_size: int | None = None,
) -> Sequence[PairEvaluation]:
    r"""Evaluate many tuples ``⟨C_R, C_H⟩`` drawn from one master set (SPEC §2.5).

    Each pair is ``(robot, human)``; each side is a boolean membership mask of length
    ``len(master)`` or a collection of distinct master indices. Either way the set is taken
    **in master order** (SPEC §3: choice sets are kept in master-set order, so ties break the
    same way in a tuple and in its swap).

    Args:
        world: The gridworld the trajectories belong to.
        master: The master list of trajectories (usually :func:`master_choice_set`); the
            feature matrix of the posteriors is built from it.
        pairs: The tuples, ``(robot, human)`` each.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior over parameters (dimension 3).
        beta: Rationality ``β`` of the Boltzmann model.
        chunk_size: Passed to the batched DP; never changes the results.

    Returns:
        One :class:`PairEvaluation` per pair, in order, as a read-only sequence
        (:class:`~csmisspec_theory.core.results.PairEvaluations`, whose ``.batch`` holds the
        arrays) that builds each object when it is first indexed. Row ``p`` is exactly what
        :func:`evaluate_pair` returns for the same sets (up to ``human_choice_index``), whatever
        the other pairs are.

    Raises:
        InvalidTypeError: For a wrong type of world, prior, master element or set spec.
        InvalidArgumentError: For an empty master or set, an index out of range or repeated, a
            mask of the wrong length, bad ``theta_star`` or ``beta``.
        UndefinedMeasureError: When a tuple is DETECTABLE (``c_H ∉ C_R``): ``B_R`` is
            undefined. The message names the pair.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> from csmisspec_theory.worlds.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior = circle_prior(36)
        >>> master, ts = master_choice_set(world, prior), default_theta_star(36)
        >>> best = max(range(len(master)), key=lambda i: master[i].return_under(ts))
        >>> everything = range(len(master))
        >>> a1, a2 = evaluate_pairs(world, master, [([best], everything), (everything, [best])],
        ...                         ts, prior)
        >>> str(a1.classification.code), str(a2.classification.code)
        ('A1', 'A2')
        >>> a1.regret == -a2.regret
        True

    Notes:
        Cost: one vectorised classification, one :func:`posterior_batch` over the distinct
        (set, chosen) cases, and one batched DP over the distinct mean parameters
        (:func:`evaluate_masks` is the same computation without the per-pair objects).
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    items = _master_items(master)
    robot, human = _pair_masks(as_sequence(pairs, "pairs"), len(items))
    if robot.shape[0] == 0:
        return []
    problem = demonstration_problem(w, items, pr, t_star, chunk_size=chunk_size)
    return evaluate_paper_setting(problem, robot, human, beta, keep_probs=True).objects(items)


def _pair_masks(pairs: Sequence[Any], n: int) -> tuple[BoolArray, BoolArray]:
    """``(P, n)`` robot and human masks of :func:`evaluate_pairs`' pairs.

    A side given as a boolean mask of shape ``(n,)`` is taken as is (no Python work per
    element) and checked for emptiness afterwards, for all pairs at once; index lists are
    parsed all at once too (:func:`~csmisspec_theory.core.masks.index_set_masks`). Only when
    some side is invalid or of another kind is every side parsed by :func:`_rows`, in order.
    The error raised is the one met first when checking every side in order, robot before
    human, as if each were parsed alone.
    """
    stacked = _stacked_masks(pairs, n)
    if stacked is not None:
        return _refuse_empty(stacked[:, 0], stacked[:, 1], n)
    if all(type(pair) in (tuple, list) and len(pair) == 2 for pair in pairs):
        # Every index of every side at once; None: some side is not valid, parse one by one.
        masks = index_set_masks([side for pair in pairs for side in pair], n)
        if masks is not None:
            return _refuse_empty(masks[0::2], masks[1::2], n)
    robot: list[BoolArray] = []
    human: list[BoolArray] = []
    try:
        for p, pair in enumerate(pairs):
            ordered = type(pair) is tuple or (
                isinstance(pair, Sequence) and not isinstance(pair, str | bytes)
            )
            if not ordered or len(pair) != 2:
                raise InvalidTypeError(f"pairs[{p}] must be a (robot, human) pair, got {pair!r}")
            robot.append(_side_mask(pair[0], n, f"pairs[{p}] robot set"))
            human.append(_side_mask(pair[1], n, f"pairs[{p}] human set"))
    except CsMisspecError:
        _refuse_empty(robot, human, n)  # an empty mask met before the error comes first
        raise
    return _refuse_empty(robot, human, n)


def _stacked_masks(pairs: Sequence[Any], n: int) -> BoolArray | None:
    """Every pair as one ``(P, 2, n)`` boolean array, or None.

    Only when every pair is a tuple of two ``(n,)`` boolean arrays: one C-level stack instead
    of a Python step per pair, the same masks the per-pair parse gives.
    """
    if not all(type(p) is tuple and len(p) == 2 for p in pairs) or not all(
        type(a) is np.ndarray and type(b) is np.ndarray for a, b in pairs
    ):
        return None
    try:
        stacked = np.array(pairs)
    except ValueError:  # sides of different shapes
        return None
    if stacked.dtype != np.bool_ or stacked.shape != (len(pairs), 2, n):
        return None
    return stacked


def _side_mask(spec: object, n: int, where: str) -> BoolArray:
    """One side of a pair as a mask: a ``(n,)`` boolean array as is, else through :func:`_rows`."""
    if type(spec) is np.ndarray and spec.dtype == np.bool_ and spec.shape == (n,):
        return spec
    mask = np.zeros(n, dtype=bool)
    mask[_rows(spec, n, where)] = True
    return mask


def _refuse_empty(
    robot: list[BoolArray] | BoolArray, human: list[BoolArray] | BoolArray, n: int
) -> tuple[BoolArray, BoolArray]:
    """The stacked masks, refusing the first empty set (robot before human, pair by pair)."""
    masks = (
        np.array(robot, dtype=bool).reshape(len(robot), n),
        np.array(human, dtype=bool).reshape(len(human), n),
    )
    empty = [np.flatnonzero(~m.any(axis=1)) for m in masks]
    # Order of the checks: pair p's robot side is check 2p, its human side check 2p + 1.
    order = [2 * int(e[0]) + side for side, e in enumerate(empty) if e.size]
    if order:
        p, side = divmod(min(order), 2)
        raise InvalidArgumentError(
            f"pairs[{p}] {('robot', 'human')[side]} set is empty; a choice set needs at least "
            "one element"
        )
    return masks


def _listed(value: object, name: str) -> list[Any]:
    """``value`` as a list, refusing a non-iterable (a float, ``None``) or a string by name."""
    if not isinstance(value, Iterable) or isinstance(value, str | bytes):
        raise InvalidTypeError(
            f"{name} must be a list of Trajectory objects, got {type(value).__name__}"
        )
    return list(value)


def _master_items(master: Sequence[Trajectory]) -> list[Trajectory]:
    items = _listed(master, "master")
    if not items:
        raise InvalidArgumentError("master is empty; it must hold at least one trajectory")
    for i, traj in enumerate(items):
        if not isinstance(traj, Trajectory):
            raise InvalidTypeError(f"master[{i}] must be a Trajectory, got {type(traj).__name__}")
    return items


def evaluate_masks(
    world: Gridworld,
    master: Sequence[Trajectory],
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
    *,
    chunk_size: int | None = None,
    keep_probs: bool = True,
) -> EvaluationBatch:
    r"""Evaluate tuples given as membership masks over a master set, as aligned arrays.

    The fast path behind :func:`evaluate_pairs` and the experiments: one vectorised
    classification (:func:`~csmisspec_theory.core.choices.classify_masks`, ``tol = 1e-9``), one
    :func:`~csmisspec_theory.core.inference.posterior_batch` over the distinct (set, chosen)
    cases, and one batched DP over the distinct mean parameters. Sets are in master order.

    Args:
        world: The gridworld.
        master: The master list of trajectories.
        robot: ``C_R`` masks, boolean, shape ``(P, len(master))``.
        human: ``C_H`` masks, likewise.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior (dimension 3).
        beta: Rationality ``β``.
        chunk_size: Passed to the batched DP; never changes the results.
        keep_probs: Keep the ``(P, K)`` beliefs (set ``False`` to save memory in large runs).

    Returns:
        The :class:`EvaluationBatch`.

    Raises:
        UndefinedMeasureError: When a tuple is DETECTABLE (the message names the first).
        InvalidArgumentError: For masks of the wrong shape or empty sets.
        InvalidTypeError: For a wrong type of world, prior or master element.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> from csmisspec_theory.worlds.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior, ts = circle_prior(36), default_theta_star(36)
        >>> master = master_choice_set(world, prior)
        >>> everything = np.ones((1, len(master)), dtype=bool)
        >>> batch = evaluate_masks(world, master, everything, everything, ts, prior)
        >>> str(batch.classification.classes()[0]), float(batch.regret[0])
        ('EXACT', 0.0)
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    items = _master_items(master)
    n = len(items)
    r, h = check_pair_masks(robot, human, n)
    problem = demonstration_problem(w, items, pr, t_star, chunk_size=chunk_size)
    return evaluate_paper_setting(problem, r, h, beta, keep_probs=keep_probs)


def demonstration_problem(
    world: Gridworld,
    master: Sequence[Trajectory],
    prior: Prior,
    theta_star: npt.ArrayLike,
    *,
    chunk_size: int | None = None,
) -> ChoiceProblem:
    """The pipeline's problem for demonstrations: a master list of trajectories of ``world``.

    The grounding is the identity, so ``U = Φ θᵀ`` over the prior's grid, the true values are
    ``θ*·φ``, and the planner is the world's exact DP.

    Args:
        world: The gridworld.
        master: The master list of trajectories (usually its master choice set).
        prior: The prior (dimension 3).
        theta_star: The true parameters ``(3,)``.
        chunk_size: Passed to the planner; never changes a result.

    Returns:
        The :class:`~csmisspec_theory.core.pipeline.ChoiceProblem`.
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    items = _master_items(master)
    features = np.stack([traj.features for traj in items])
    return ChoiceProblem.linear(
        features, pr, t_star, planner_for(w, chunk_size=chunk_size), elements=items
    )


def evaluate_paper_setting(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    beta: float,
    *,
    keep_probs: bool = True,
) -> EvaluationBatch:
    """The pipeline (:func:`~csmisspec_theory.core.pipeline.evaluate`) in the paper's setting.

    An optimal human, a Boltzmann robot with ``beta`` on both sides, ``tol = 1e-9``.
    """
    return evaluate(
        problem,
        robot,
        human,
        human_model=OptimalHuman(EVALUATION_TOL),
        robot_model=BoltzmannRobot(beta),
        tol=EVALUATION_TOL,
        keep_probs=keep_probs,
    )


def evaluate_pair(
    world: Gridworld,
    robot: Sequence[Trajectory],
    human: Sequence[Trajectory],
    theta_star: npt.ArrayLike,
    prior: Prior,
    beta: float = 1.0,
) -> PairEvaluation:
    r"""Evaluate one tuple ``⟨C_R, C_H⟩`` of trajectory sets (SPEC §2.5).

    The sets are used in the order given (it breaks ties: the human's choice is
    :func:`~csmisspec_theory.core.choices.classify`'s). The tuple goes through the same
    pipeline as :func:`evaluate_pairs`, over a master list that holds ``C_R ∪ C_H`` once, in an
    order that keeps each set's own order whenever the shared trajectories come in the same
    order in both (otherwise the robot's order first). So for sets listed in master order it
    equals :func:`evaluate_pairs` on those index sets, to the last bit.

    Args:
        world: The gridworld.
        robot: The robot's assumed set ``C_R``, distinct trajectories.
        human: The human's real set ``C_H``, distinct trajectories.
        theta_star: The true parameters ``θ*``, shape ``(3,)``.
        prior: The prior over parameters (dimension 3).
        beta: Rationality ``β``.

    Returns:
        The :class:`PairEvaluation`.

    Raises:
        InvalidArgumentError: For an empty set or one holding a trajectory twice, bad
            ``theta_star`` or ``beta``.
        InvalidTypeError: For a wrong type of world, prior or set element.
        UndefinedMeasureError: When the tuple is DETECTABLE.

    Examples:
        >>> import numpy as np
        >>> from csmisspec_theory.worlds.gridworld import circle_prior, default_theta_star
        >>> from csmisspec_theory.worlds.gridworld import Gridworld, master_choice_set
        >>> world = Gridworld(np.array([[0, .5, 0], [0, 1, 0], [0, 0, 0]]), horizon=4)
        >>> prior = circle_prior(36)
        >>> m, ts = master_choice_set(world, prior), default_theta_star(36)
        >>> best = max(m, key=lambda t: t.return_under(ts))
        >>> a1 = evaluate_pair(world, [best], m, ts, prior)
        >>> a2 = evaluate_pair(world, m, [best], ts, prior)
        >>> (str(a1.classification.code), str(a2.classification.code))
        ('A1', 'A2')
        >>> a1.regret == -a2.regret, a1.entropy_change == -a2.entropy_change
        (True, True)
    """
    w, t_star, pr = _check_common(world, theta_star, prior)
    r = _listed(robot, "robot")
    h = _listed(human, "human")
    for name, items in (("robot", r), ("human", h)):
        if not items:
            raise InvalidArgumentError(f"{name} is empty; a choice set needs at least one element")
        for i, traj in enumerate(items):
            if not isinstance(traj, Trajectory):
                raise InvalidTypeError(
                    f"{name}[{i}] must be a Trajectory, got {type(traj).__name__}"
                )
    # The master list is the union in an order that keeps each set's own order (so each
    # posterior sums in the order given); the human's choice is the object classifier's,
    # passed to the pipeline as is.
    r_set = set(r)
    for name, items in (("robot", r), ("human", h)):
        if len(set(items)) != len(items):
            raise InvalidArgumentError(f"{name} holds a trajectory more than once")
    union = _merged(r, h)
    values = linear_rewards(t_star[None, :], np.stack([t.features for t in union]))[0]
    reward = {traj: float(v) for traj, v in zip(union, values.tolist(), strict=True)}
    c_h = classify(r, h, reward, tol=EVALUATION_TOL).human_choice
    robot_mask = np.array([[t in r_set for t in union]])
    human_set = set(h)
    human_mask = np.array([[t in human_set for t in union]])
    problem = demonstration_problem(w, union, pr, t_star)
    batch = evaluate(
        problem,
        robot_mask,
        human_mask,
        human_model=GivenChoices(union.index(c_h)),
        robot_model=BoltzmannRobot(beta),
        tol=EVALUATION_TOL,
    )
    return batch.objects(union)[0]


def _merged(robot: list[Trajectory], human: list[Trajectory]) -> list[Trajectory]:
    """``C_R ∪ C_H`` in an order that restricts to the order of each set.

    Possible when the shared elements appear in the same relative order in both; otherwise the
    robot's order comes first and the human's other elements follow.
    """
    r_set, h_set = set(robot), set(human)
    out: list[Trajectory] = []
    i = j = 0
    while i < len(robot) and j < len(human):
        if robot[i] == human[j]:
            out.append(robot[i])
            i, j = i + 1, j + 1
        elif robot[i] not in h_set:
            out.append(robot[i])
            i += 1
        elif human[j] not in r_set:
            out.append(human[j])
            j += 1
        else:  # the shared elements come in different orders: no common order exists
            return robot + [t for t in human if t not in r_set]
    return out + robot[i:] + human[j:]


DEMONSTRATION = register_feedback(
    FeedbackType(
        name="demonstration",
        choice_set="trajectories the human could have demonstrated (the master set: every "
        "trajectory optimal for some prior parameter)",
        grounding="the identity: a trajectory's value is θ·φ(ξ)",
        misspecification="the robot assumes the human could have demonstrated trajectories "
        "the human did not consider, or misses ones the human did (classes A1–B3)",
        module=__name__,
    )
)
"""The paper's feedback type, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
