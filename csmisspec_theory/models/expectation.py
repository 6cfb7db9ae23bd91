r"""Exact expectations over a random human's choice, through the one pipeline (SPEC §6.3).

A noisy human's choice ``c`` is random, with a distribution ``P(c | θ*, C_H)`` over ``C_H`` (a
*choice distribution*, e.g. :class:`~csmisspec_theory.models.boltzmann_human.BoltzmannHuman`).
When ``c ∉ C_R`` the robot sees an impossible choice (the tuple is detected); otherwise it
infers as usual. So a tuple's measures are reported as

.. math::

    \Pr[\text{detect}] = \sum_{c \in C_H \setminus C_R} P(c \mid \theta^*, C_H), \qquad
    \mathbb{E}[m \mid c \in C_R] = \sum_{c \in C_R \cap C_H}
        \frac{P(c \mid \theta^*, C_H)}{P(C_R \mid \theta^*, C_H)}\; m(c; C_R, C_H),

where ``m(c; C_R, C_H)`` is the pipeline's measure (ΔH, regret, …) when the human chose ``c``.
:func:`expected_evaluation` expands each tuple into one row per possible choice in
``C_R ∩ C_H``, evaluates all rows in **one** :func:`~csmisspec_theory.core.pipeline.evaluate`
call with :class:`~csmisspec_theory.models.humans.GivenChoices`, and weights them: an exact sum,
never a sample. :func:`monte_carlo_evaluation` is the sampled estimate (same pipeline), for
checking and for choice distributions too large to enumerate.

Symmetry (the open question of SPEC §6.3). For a swap ``⟨C_y, C_x⟩`` the per-choice measures
negate each other (same ``c``, the two sets exchanged), so the conditional expectations of a tuple
and its swap cancel exactly when the human's choice distribution, conditioned on
``C_x ∩ C_y``, is the same whichever of the two sets the human holds. A Boltzmann human satisfies
this for every ``β_H`` (Luce's choice axiom: conditioned on a subset, the choice is the Boltzmann
choice from that subset), so zero expected regret under a symmetric ``D`` *survives* a noisy
Boltzmann human, for the conditional measures of this module. It fails (exact counterexamples in
``tests/test_humans_expectation.py``) for (i) a human without Luce's axiom, such as an
ε-greedy human, and (ii) the *joint* expectation conditioned on non-detection over ``D``,
``E_D[P(c ∈ C_R)·m] / E_D[P(c ∈ C_R)]``, unless the two orientations of every pair are
undetected with equal probability.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.core.pipeline import ChoiceProblem, HumanModel, RobotModel, evaluate
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, UndefinedMeasureError
from csmisspec_theory.models.humans import GivenChoices
from csmisspec_theory.validation import (
    TIE_TOL,
    check_flag,
    check_method,
    check_pair_masks,
    check_rng,
    check_size,
    check_tol,
    float_array,
    log_array,
)

__all__ = [
    "MAX_SAMPLES",
    "MEASURES",
    "ChoiceDistribution",
    "ExpectedEvaluation",
    "MonteCarloEvaluation",
    "detection_probability",
    "expected_evaluation",
    "monte_carlo_evaluation",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

MAX_SAMPLES = 10**6
"""The most draws per tuple :func:`monte_carlo_evaluation` takes (its time is ``P · s · log n``)."""

MEASURES = ("entropy_change", "regret", "entropy_h", "entropy_r", "return_h", "return_r")
"""The per-row measures of an :class:`~csmisspec_theory.core.pipeline.EvaluationBatch` whose
expectations :class:`ExpectedEvaluation` reports."""


class ChoiceDistribution(Protocol):
    """A random human: the distribution of its choice from ``C_H`` in each tuple."""

    def log_probabilities(
        self, values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike
    ) -> FloatArray:
        """``log P(c | θ*, C_H)`` ``(P, n)`` over the master elements, ``-inf`` outside ``C_H``."""
        ...


def _check(
    problem: object, robot: npt.ArrayLike, human: npt.ArrayLike, *models: tuple[str, object]
) -> tuple[ChoiceProblem, BoolArray, BoolArray]:
    """The problem and the masks; each ``(name, model)`` must have its protocol's method."""
    if not isinstance(problem, ChoiceProblem):
        raise InvalidTypeError(f"problem must be a ChoiceProblem, got {type(problem).__name__}")
    r, h = check_pair_masks(robot, human, problem.size)
    methods = {"human_model": "log_probabilities", "robot_model": "beliefs"}
    for name, model in models:
        if model is not None or name != "reference_model":  # only the reference is optional
            check_method(model, name, methods.get(name, "beliefs"))
    return problem, r, h


def _log_probs(
    model: ChoiceDistribution, problem: ChoiceProblem, r: BoolArray, h: BoolArray
) -> FloatArray:
    logp = log_array(model.log_probabilities(problem.true_values, r, h), "log_probabilities", 2)
    if logp.shape != h.shape:
        raise InvalidArgumentError(
            f"the choice distribution returned shape {logp.shape}, expected {h.shape}"
        )
    if bool(np.any(np.isfinite(logp) & ~h)):
        raise InvalidArgumentError("the choice distribution puts mass outside C_H")
    return logp


def detection_probability(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    human_model: ChoiceDistribution,
) -> FloatArray:
    r"""``P(c ∉ C_R)`` of each tuple, ``(P,)``: the chance the robot sees an impossible choice.

    Examples:
        >>> import math
        >>> from csmisspec_theory import Prior
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> from csmisspec_theory.models import BoltzmannHuman
        >>> opts = [[0.0], [1.0]]
        >>> problem = ChoiceProblem.linear(opts, Prior([[1.0]]), [1.0], ChoicePlanner(opts))
        >>> r, h = np.array([[True, False]]), np.array([[True, True]])
        >>> float(detection_probability(problem, r, h, BoltzmannHuman(0.0))[0])
        0.5
        >>> round(float(detection_probability(problem, r, h, BoltzmannHuman(1.0))[0]), 6)
        0.731059
    """
    p, r, h = _check(problem, robot, human, ("human_model", human_model))
    with np.errstate(under="ignore"):
        probs = np.exp(_log_probs(human_model, p, r, h))
    return _detection(probs, r, h)


def _detection(probs: FloatArray, r: BoolArray, h: BoolArray) -> FloatArray:
    r"""``P(C_H \\ C_R) / (P(C_H \\ C_R) + P(C_R ∩ C_H))``: exactly 0 or 1 at the extremes."""
    outside = np.where(h & ~r, probs, 0.0).sum(axis=1)
    inside = np.where(h & r, probs, 0.0).sum(axis=1)
    out: FloatArray = outside / (outside + inside)
    return out


@dataclass(frozen=True, eq=False)
class ExpectedEvaluation:
    r"""Exact expectations of a batch of tuples over a random human's choice (SPEC §6.3).

    Attributes:
        rows: The pipeline's evaluation of every (tuple, possible choice ``c ∈ C_R ∩ C_H``)
            row, tuples in order and choices in master order; ``R`` rows.
        tuple_of_row: The tuple of each row, ``(R,)``.
        choice_of_row: The master index of each row's choice, ``(R,)``.
        probability: ``P(c | θ*, C_H)`` of each row, ``(R,)``.
        weight: ``P(c | θ*, C_H, c ∈ C_R)`` of each row, ``(R,)``; a tuple's weights sum to 1.
        detection: ``P(c ∉ C_R)`` of each tuple, ``(P,)``.
        entropy_change: ``E[ΔH | c ∈ C_R]``, ``(P,)``.
        regret: ``E[regret | c ∈ C_R]``, ``(P,)``.
        entropy_h: ``E[H(B_H) | c ∈ C_R]``, ``(P,)``.
        entropy_r: ``E[H(B_R) | c ∈ C_R]``, ``(P,)``.
        return_h: ``E[θ*·φ(ξ*(θ̄_H)) | c ∈ C_R]``, ``(P,)``.
        return_r: ``E[θ*·φ(ξ*(θ̄_R)) | c ∈ C_R]``, ``(P,)``.
    """

    rows: EvaluationBatch
    tuple_of_row: IntArray
    choice_of_row: IntArray
    probability: FloatArray
    weight: FloatArray
    detection: FloatArray
    entropy_change: FloatArray
    regret: FloatArray
    entropy_h: FloatArray
    entropy_r: FloatArray
    return_h: FloatArray
    return_r: FloatArray

    def __len__(self) -> int:
        return int(self.detection.shape[0])

    def expect(self, row_values: npt.ArrayLike) -> FloatArray:
        """``E[x | c ∈ C_R]`` per tuple of any per-row quantity ``x`` ``(R,)``."""
        x = float_array(row_values, "row_values", 1)
        if x.shape != self.weight.shape:
            raise InvalidArgumentError(
                f"row_values must have shape {self.weight.shape}, got {x.shape}"
            )
        out = np.bincount(self.tuple_of_row, self.weight * x, minlength=len(self))
        return out.astype(np.float64)

    def class_probability(self, cls: MisspecificationClass | str) -> FloatArray:
        """``P(class = cls | c ∈ C_R)`` per tuple ``(P,)``: rows are classified with their ``c``.

        Raises:
            InvalidArgumentError: For ``cls`` that is not a
                :class:`~csmisspec_theory.core.choices.MisspecificationClass` code.
        """
        codes = {str(c) for c in MisspecificationClass}
        if not isinstance(cls, str) or str(cls) not in codes:
            raise InvalidArgumentError(f"cls must be one of {sorted(codes)}, got {cls!r:.40}")
        return self.expect(self.rows.where(cls).astype(np.float64))


def expected_evaluation(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    *,
    human_model: ChoiceDistribution,
    robot_model: RobotModel,
    reference_model: RobotModel | None = None,
    tol: float = TIE_TOL,
    keep_probs: bool = False,
) -> ExpectedEvaluation:
    r"""Exact expectations of the pipeline's measures over the human's random choice.

    Expands each tuple into one row per choice ``c ∈ C_R ∩ C_H`` with ``P(c | θ*, C_H) > 0``,
    evaluates all rows in one :func:`~csmisspec_theory.core.pipeline.evaluate` call (the human
    model is :class:`~csmisspec_theory.models.humans.GivenChoices`), and weights each row by
    ``P(c | θ*, C_H) / P(C_R | θ*, C_H)`` (computed in log space). The detection probability
    ``P(c ∉ C_R)`` is reported beside the measures.

    Args:
        problem: The master set's values, prior, ``θ*`` and planner.
        robot: ``C_R`` masks ``(P, n)``.
        human: ``C_H`` masks ``(P, n)``.
        human_model: The choice distribution (e.g. ``BoltzmannHuman(beta_h)``).
        robot_model: Infers ``B_R`` (e.g. ``BoltzmannRobot(beta_r)``).
        reference_model: Infers ``B_H``; the robot model by default.
        tol: Tie tolerance of the classification.
        keep_probs: Keep the beliefs of every row.

    Returns:
        The :class:`ExpectedEvaluation`.

    Raises:
        InvalidTypeError: For a problem that is not a ``ChoiceProblem`` or non-boolean masks.
        InvalidArgumentError: For masks of the wrong shape or a choice distribution that
            returns the wrong shape or puts mass outside ``C_H``.
        UndefinedMeasureError: When a tuple is detected with certainty (``P(c ∈ C_R) = 0``):
            its conditional measures are undefined (filter with :func:`detection_probability`).

    Examples:
        Three options valued 0, 1, 2 under the single parameter; the human holds all three, the
        robot assumes the first two. A uniform human (``β_H = 0``) is detected a third of the
        time; otherwise it chose 0 or 1 with equal chance.

        >>> import math
        >>> from csmisspec_theory import Prior
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> from csmisspec_theory.models import BoltzmannHuman, BoltzmannRobot
        >>> opts = [[0.0], [1.0], [2.0]]
        >>> problem = ChoiceProblem.linear(opts, Prior([[1.0], [-1.0]]), [1.0], ChoicePlanner(opts))
        >>> r, h = np.array([[True, True, False]]), np.array([[True, True, True]])
        >>> e = expected_evaluation(problem, r, h, human_model=BoltzmannHuman(0.0),
        ...                         robot_model=BoltzmannRobot())
        >>> round(float(e.detection[0]), 6), e.weight.tolist()
        (0.333333, [0.5, 0.5])
    """
    models = (("human_model", human_model), ("robot_model", robot_model),
              ("reference_model", reference_model))  # fmt: skip
    p, r, h = _check(problem, robot, human, *models)
    t = check_tol(tol)
    logp = _log_probs(human_model, p, r, h)
    inside = r & h & np.isfinite(logp)
    with np.errstate(under="ignore"):
        probs = np.exp(logp)
        detection = _detection(probs, r, h)
    none = ~inside.any(axis=1)
    if bool(none.any()):
        bad = int(np.flatnonzero(none)[0])
        raise UndefinedMeasureError(
            f"pairs[{bad}] is detected with certainty: the human never chooses inside C_R, so "
            "the robot's belief and the conditional measures are undefined"
        )
    tuple_of_row, choice_of_row = (a.astype(np.intp) for a in np.nonzero(inside))
    lr = logp[tuple_of_row, choice_of_row]
    masked = np.where(inside, logp, -np.inf)
    top = masked.max(axis=1)
    with np.errstate(under="ignore"):
        log_in = top + np.log(np.exp(masked - top[:, None]).sum(axis=1))  # log P(C_R), (P,)
        weight: FloatArray = np.exp(lr - log_in[tuple_of_row])

    given: HumanModel = GivenChoices(tuple(int(c) for c in choice_of_row))
    rows = evaluate(
        p,
        r[tuple_of_row],
        h[tuple_of_row],
        human_model=given,
        robot_model=robot_model,
        reference_model=reference_model,
        tol=t,
        keep_probs=check_flag(keep_probs, "keep_probs"),
    )
    count = r.shape[0]
    sums = {
        name: np.bincount(tuple_of_row, weight * getattr(rows, name), minlength=count).astype(
            np.float64
        )
        for name in MEASURES
    }
    return ExpectedEvaluation(
        rows=rows,
        tuple_of_row=tuple_of_row,
        choice_of_row=choice_of_row,
        probability=probs[tuple_of_row, choice_of_row],
        weight=weight,
        detection=detection,
        **sums,
    )


@dataclass(frozen=True, eq=False)
class MonteCarloEvaluation:
    """A sampled estimate of :class:`ExpectedEvaluation` (for checks and huge choice sets).

    Attributes:
        samples: Choices drawn per tuple.
        detection: Fraction of draws outside ``C_R``, ``(P,)``.
        mean: ``mean[name]``: the mean of the measure over the undetected draws, ``(P,)``.
        stderr: ``stderr[name]``: its standard error (sample std / √undetected), ``(P,)``.
        accepted: Undetected draws per tuple, ``(P,)``.
    """

    samples: int
    detection: FloatArray
    mean: dict[str, FloatArray]
    stderr: dict[str, FloatArray]
    accepted: IntArray


_DRAW_BLOCK = 2**20
"""Uniform numbers drawn at once by :func:`monte_carlo_evaluation` (8 MiB)."""


def _tally_draws(probs: FloatArray, rng: np.random.Generator, samples: int) -> IntArray:
    """``(P, n)`` counts of ``samples`` inverse-CDF draws per tuple from ``probs`` ``(P, n)``.

    The uniforms are those of ``rng.random((P, samples))``, drawn a block of rows at a time
    (the same stream in ``O(samples)`` memory); a draw is the number of CDF entries at or
    below its uniform, capped at the last choice with positive probability.
    """
    count, n = probs.shape
    cdf = np.cumsum(probs, axis=1)
    last = n - 1 - np.argmax(probs[:, ::-1] > 0, axis=1)
    tally = np.zeros((count, n), dtype=np.int64)
    block = max(1, _DRAW_BLOCK // samples)
    for lo in range(0, count, block):
        u = rng.random((min(block, count - lo), samples)) * cdf[lo : lo + block, -1:]
        for j, row in enumerate(u, start=lo):
            draws = np.minimum(np.searchsorted(cdf[j], row, side="right"), last[j])
            tally[j] = np.bincount(draws, minlength=n)
    return tally


def monte_carlo_evaluation(
    problem: ChoiceProblem,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    *,
    human_model: ChoiceDistribution,
    robot_model: RobotModel,
    rng: np.random.Generator,
    samples: int,
    reference_model: RobotModel | None = None,
    tol: float = TIE_TOL,
) -> MonteCarloEvaluation:
    """Estimate :func:`expected_evaluation` by sampling the human's choice ``samples`` times.

    Each draw is an inverse-CDF sample from the choice distribution with ``rng``; the distinct
    undetected (tuple, choice) cases of all tuples go through one
    :func:`~csmisspec_theory.core.pipeline.evaluate` call, each weighted by its number of draws.
    Time ``O(P · s · log n)``, memory ``O(P · n + s)``: 200 tuples × 10⁶ samples take seconds.

    Raises:
        InvalidArgumentError: For fewer than 2 samples, or a tuple with fewer than 2 undetected
            draws (no standard error).
        InvalidTypeError: For an ``rng`` that is not a ``numpy.random.Generator``.
    """
    models = (("human_model", human_model), ("robot_model", robot_model),
              ("reference_model", reference_model))  # fmt: skip
    p, r, h = _check(problem, robot, human, *models)
    g = check_rng(rng)
    s = check_size(samples, "samples", low=2, limit=MAX_SAMPLES)
    with np.errstate(under="ignore"):
        probs = np.exp(_log_probs(human_model, p, r, h))
    count = h.shape[0]
    tally = np.where(r, _tally_draws(probs, g, s), 0)  # (P, n) undetected draws of each choice
    accepted = tally.sum(axis=1).astype(np.intp)
    if bool((accepted < 2).any()):
        bad = int(np.flatnonzero(accepted < 2)[0])
        raise InvalidArgumentError(
            f"pairs[{bad}] has {int(accepted[bad])} undetected draws of {s}; draw more samples"
        )
    # A draw's measures depend only on its (tuple, choice) case: evaluate each drawn case once
    # and weight it by how often it was drawn (at most P · n rows, however many samples).
    idx, chosen = np.nonzero(tally)
    weight = tally[idx, chosen].astype(np.float64)
    rows = evaluate(
        p,
        r[idx],
        h[idx],
        human_model=GivenChoices(tuple(chosen.tolist())),
        robot_model=robot_model,
        reference_model=reference_model,
        tol=check_tol(tol),
        keep_probs=False,
    )
    mean: dict[str, FloatArray] = {}
    stderr: dict[str, FloatArray] = {}
    for name in MEASURES:
        x = np.asarray(getattr(rows, name), dtype=np.float64)
        m = np.bincount(idx, weight * x, minlength=count) / accepted
        var = np.bincount(idx, weight * (x - m[idx]) ** 2, minlength=count) / (accepted - 1)
        mean[name], stderr[name] = m, np.sqrt(var / accepted)
    detection: FloatArray = 1.0 - accepted / s
    return MonteCarloEvaluation(s, detection, mean, stderr, accepted)
