r"""Rankings (Plackett–Luce, top-m): the human lists its m best options in order (SPEC §6.2).

A top-m ranking ``(l_1, …, l_m)`` of ``C_H`` is read as m successive choices: stage ``j``
chooses ``l_j`` from what is left, ``C_H \ {l_1…l_{j−1}}`` for the human and
``C_R \ {l_1…l_{j−1}}`` for the robot. The likelihood is the product over stages (Plackett–Luce),
so the belief after a ranking is :func:`~csmisspec_theory.core.sequential.posterior_sequence` of
the m stage observations; with ``m = 1`` a ranking is a comparison, exactly.

Each stage is classified unchanged (Table 1) with the listed element as the human's choice; a
stage whose listed element is not in the robot's remaining set is DETECTABLE, and so is the
ranking. The ranking's own class is that of its first stage (the tuple ``⟨C_R, C_H⟩`` with
``c_H = l_1``); the beliefs go through :func:`~csmisspec_theory.core.pipeline.measure`, so
planning, ΔH and regret are the pipeline's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch
from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.inference import Observation
from csmisspec_theory.core.masks import MaskClassification, classify_masks
from csmisspec_theory.core.pipeline import ChoiceProblem, HumanModel, measure
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sequential import posterior_sequence
from csmisspec_theory.errors import InvalidArgumentError, UndefinedMeasureError
from csmisspec_theory.feedback.demonstration import EVALUATION_TOL
from csmisspec_theory.feedback.registry import FeedbackType, register_feedback
from csmisspec_theory.models import OptimalHuman
from csmisspec_theory.validation import (
    as_array,
    as_int,
    check_beta,
    check_flag,
    check_instance,
    check_method,
    check_pair_masks,
    index_array,
)

__all__ = ["RANKING", "RankingEvaluation", "evaluate_rankings", "optimal_rankings"]

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

_DETECTABLE = MisspecificationClass.DETECTABLE.int_code


@dataclass(frozen=True, eq=False)
class RankingEvaluation:
    """The evaluation of many top-m ranking tuples.

    Attributes:
        batch: The pipeline's measures; its classification is each ranking's first stage.
        rankings: The listed master indices, ``(P, m)``.
        stage_codes: Integer class codes of every stage, ``(P, m)`` (none DETECTABLE).
    """

    batch: EvaluationBatch
    rankings: IntArray
    stage_codes: npt.NDArray[np.int8]


def _masks(
    problem: ChoiceProblem, robot: npt.ArrayLike, human: npt.ArrayLike
) -> tuple[BoolArray, BoolArray]:
    check_instance(problem, ChoiceProblem, "problem")
    return check_pair_masks(robot, human, problem.size)


def _check_m(m: object, human: BoolArray) -> int:
    mm = as_int(m, "m")
    smallest = int(human.sum(axis=1).min()) if human.size else 0
    if mm < 1 or mm > smallest:
        raise InvalidArgumentError(
            f"m must be in 1..|C_H| = 1..{smallest} (the smallest human set), got {mm}"
        )
    return mm


def optimal_rankings(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    m: int,
    *,
    human_model: HumanModel | None = None,
) -> IntArray:
    """The human's top-m rankings: ``human_model`` choosing stage by stage from what is left.

    Args:
        problem: The master set (for instance :func:`~.comparison.comparison_problem`).
        robot: ``C_R`` masks ``(P, n)`` (the optimal human prefers, among ties, an option in
            the robot's remaining set, SPEC §2.2).
        human: ``C_H`` masks ``(P, n)``.
        m: The ranking's length, ``1 ≤ m ≤ |C_H|``.
        human_model: The stage-wise chooser; the optimal human (``tol = 1e-9``) by default.

    Returns:
        ``(P, m)`` master indices, distinct in each row.

    Raises:
        InvalidArgumentError: For ``m`` outside ``1..|C_H|`` or masks of the wrong shape.
    """
    r, h = _masks(problem, robot, human)
    mm = _check_m(m, h)
    model = OptimalHuman(EVALUATION_TOL) if human_model is None else human_model
    check_method(model, "human_model", "choose")
    left_r, left_h = r.copy(), h.copy()
    rows = np.arange(r.shape[0])
    out = np.empty((r.shape[0], mm), dtype=np.intp)
    for j in range(mm):
        # An exhausted robot set cannot break ties; then every option left counts as "in it".
        r_eff = np.where(np.asarray(left_r.any(axis=1), dtype=bool)[:, None], left_r, left_h)
        pick = index_array(model.choose(problem.true_values, r_eff, left_h),
                           "human_model.choose(...)", problem.size)  # fmt: skip
        if pick.shape != rows.shape or not left_h[rows, pick].all():
            raise InvalidArgumentError(
                f"human_model chose {pick.tolist()} at stage {j + 1}: one option per tuple, "
                "from the options left in C_H"
            )
        out[:, j] = pick
        left_r[rows, out[:, j]] = False
        left_h[rows, out[:, j]] = False
    return out


def evaluate_rankings(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    m: int,
    beta: float = 1.0,
    *,
    rankings: npt.ArrayLike | None = None,
    keep_probs: bool = True,
) -> RankingEvaluation:
    r"""Evaluate top-m ranking tuples ``⟨C_R, C_H⟩``: stage-wise classes, Plackett–Luce beliefs.

    Args:
        problem: The master set.
        robot: ``C_R`` masks ``(P, n)``, sets in master order.
        human: ``C_H`` masks, likewise.
        m: The ranking's length, ``1 ≤ m ≤ |C_H|``.
        beta: Rationality ``β`` of the Boltzmann model (shared by the stages).
        rankings: Given rankings, ``(P, m)`` master indices, distinct and inside ``C_H``;
            :func:`optimal_rankings` when ``None``.
        keep_probs: Keep the beliefs.

    Returns:
        The :class:`RankingEvaluation`.

    Raises:
        InvalidArgumentError: For ``m`` outside ``1..|C_H|``, a ranking with repeats or an
            element outside ``C_H``, masks of the wrong shape or a bad ``beta``.
        UndefinedMeasureError: When a stage is DETECTABLE (its listed element is not in the
            robot's remaining set).

    Examples:
        >>> from csmisspec_theory.core.beliefs import Prior
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> prior = Prior([[1.0], [-1.0]])
        >>> options = [[0.0], [1.0], [2.0]]
        >>> problem = ChoiceProblem.linear(options, prior, [1.0], ChoicePlanner(options))
        >>> out = evaluate_rankings(problem, [[True] * 3], [[True] * 3], 2)
        >>> out.rankings.tolist(), [round(p, 4) for p in out.batch.probs_h[0].tolist()]
        ([[2, 1]], [0.9526, 0.0474])
    """
    r, h = _masks(problem, robot, human)
    mm = _check_m(m, h)
    b = check_beta(beta)
    if rankings is None:
        ranks = optimal_rankings(problem, r, h, mm)
    else:
        ranks = as_array(rankings, "rankings")
        if ranks.shape != (r.shape[0], mm) or ranks.dtype.kind not in "iu":
            raise InvalidArgumentError(
                f"rankings must be ({r.shape[0]}, {mm}) integer master indices, got {ranks!r:.80}"
            )
        ranks = ranks.astype(np.intp)
        for p, row in enumerate(ranks.tolist()):
            if len(set(row)) != len(row):
                raise InvalidArgumentError(f"rankings[{p}] = {row} lists an option twice")
            if min(row) < 0 or max(row) >= problem.size or not h[p, row].all():
                raise InvalidArgumentError(f"rankings[{p}] = {row} lists an option not in C_H")
    stages = _stage_classes(problem, r, h, ranks)
    bad = np.argwhere(stages == _DETECTABLE)
    if bad.size:
        p, j = (int(x) for x in bad[0])
        raise UndefinedMeasureError(
            f"pairs[{p}] stage {j + 1} is DETECTABLE: its listed option {int(ranks[p, j])} is "
            "not in the robot's remaining set, so B_R and the measures are undefined"
        )
    first = classify_masks(problem.true_values, r, h, tol=EVALUATION_TOL, human_choice=ranks[:, 0])
    beliefs_h = _plackett_luce(problem, h, ranks, b)
    beliefs_r = _plackett_luce(problem, r, ranks, b)
    batch = measure(
        first,
        r,
        h,
        beliefs_h,
        beliefs_r,
        problem.planner,
        problem.theta_star,
        keep_probs=check_flag(keep_probs, "keep_probs"),
    )
    return RankingEvaluation(batch=batch, rankings=ranks, stage_codes=stages)


def _stage_classes(
    problem: ChoiceProblem, r: BoolArray, h: BoolArray, ranks: IntArray
) -> npt.NDArray[np.int8]:
    """Codes ``(P, m)`` of every stage; a stage with no robot options left is DETECTABLE."""
    left_r, left_h = r.copy(), h.copy()
    rows = np.arange(r.shape[0])
    codes = np.empty(ranks.shape, dtype=np.int8)
    for j in range(ranks.shape[1]):
        alive = left_r.any(axis=1)
        codes[:, j] = _DETECTABLE
        if alive.any():
            cls: MaskClassification = classify_masks(
                problem.true_values,
                left_r[alive],
                left_h[alive],
                tol=EVALUATION_TOL,
                human_choice=ranks[alive, j],
            )
            codes[alive, j] = cls.code
        left_r[rows, ranks[:, j]] = False
        left_h[rows, ranks[:, j]] = False
    return codes


def _plackett_luce(
    problem: ChoiceProblem, members: BoolArray, ranks: IntArray, beta: float
) -> BeliefBatch:
    """The product of the stage likelihoods, one posterior per tuple (log space)."""
    probs = np.empty((members.shape[0], problem.prior.k))
    for p in range(members.shape[0]):
        left = members[p].copy()
        observations = []
        for listed in ranks[p].tolist():
            cols = np.flatnonzero(left)
            observations.append(
                Observation(problem.values[:, cols], int(np.searchsorted(cols, listed)))
            )
            left[listed] = False
        probs[p] = posterior_sequence(observations, problem.prior, beta).probs
    return BeliefBatch(probs, problem.prior.thetas)


RANKING = register_feedback(
    FeedbackType(
        name="ranking",
        choice_set="the options the human ranks; its top m are read as m successive choices "
        "(Plackett–Luce)",
        grounding="the identity at every stage: a trajectory's value is θ·φ(ξ)",
        misspecification="the robot's set differs from the human's, stage by stage: a listed "
        "option outside the robot's remaining set is DETECTABLE",
        module=__name__,
    )
)
"""Top-m rankings, registered in :data:`~csmisspec_theory.feedback.FEEDBACK_TYPES`."""
