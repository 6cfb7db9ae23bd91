r"""Repeated feedback: many observations of one human, correct and misspecified (SPEC §6.3).

A *feedback sequence* is a list of tuples ``⟨C_R, C_H⟩`` (over any master sets: several
worlds, several comparisons) with the human's choice in each. The robot multiplies the
likelihoods of the choices under its assumed sets ``C_R``; the correctly specified posterior
under the human's sets ``C_H``:

.. math::

    B_R^{(n)}(θ) ∝ p(θ) \prod_{i \le n} P(c_i \mid θ, C_{R,i}), \qquad
    B_H^{(n)}(θ) ∝ p(θ) \prod_{i \le n} P(c_i \mid θ, C_{H,i}),

each computed by :func:`~csmisspec_theory.core.sequential.posterior_sequence` (the product of
likelihoods, equal to ``n`` sequential updates). :func:`sequence_beliefs` gives both for every
prefix ``n = 1..N``; :func:`sequence_measures` plans with them through the pipeline's
:func:`~csmisspec_theory.core.pipeline.measure` (planning world: the first observation's).

With a Boltzmann human whose ``β_H`` equals the robot's ``β`` and a correct choice set, the mass
on ``θ*`` is a submartingale: ``E[B^{(n+1)}(θ*) | history] ≥ B^{(n)}(θ*)`` (Cauchy–Schwarz:
``Σ_c L*(c)² / M(c) ≥ 1`` for the predictive ``M``), which
:func:`expected_next_mass` computes exactly and the tests check.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior
from csmisspec_theory.core.inference import Observation, scaled_values
from csmisspec_theory.core.masks import classify_masks
from csmisspec_theory.core.pipeline import ChoiceProblem, measure
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sequential import posterior_prefixes, posterior_sequence
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import (
    TIE_TOL,
    as_sequence,
    bool_mask,
    check_beta,
    check_index,
    check_instance,
)

__all__ = [
    "FeedbackStep",
    "expected_next_mass",
    "sequence_beliefs",
    "sequence_measures",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class FeedbackStep:
    """One observation of a sequence: a tuple over a master set and the human's choice.

    Attributes:
        problem: The master set's problem (values over the shared prior grid).
        robot: ``C_R`` mask ``(n,)``.
        human: ``C_H`` mask ``(n,)``.
        choice: Master index of the human's choice, inside ``C_H`` and ``C_R``.

    Raises:
        InvalidArgumentError: For masks of the wrong shape or a choice outside ``C_R ∩ C_H``.
    """

    problem: ChoiceProblem
    robot: BoolArray
    human: BoolArray
    choice: int

    def __post_init__(self) -> None:
        if not isinstance(self.problem, ChoiceProblem):
            raise InvalidTypeError(f"problem must be a ChoiceProblem, got {self.problem!r}")
        n = self.problem.size
        for name in ("robot", "human"):
            object.__setattr__(self, name, bool_mask(getattr(self, name), name, (n,)))
        c = check_index(self.choice, n, "choice")
        if not (self.robot[c] and self.human[c]):
            raise InvalidArgumentError(
                f"choice {c} must be in both C_R and C_H (a detected choice is no update)"
            )
        object.__setattr__(self, "choice", c)

    def observation(self, side: str) -> Observation:
        """The observation the robot (``"robot"``) or the correct model (``"human"``) sees."""
        mask = self.robot if side == "robot" else self.human
        cols = np.flatnonzero(mask)
        return Observation(self.problem.values[:, cols], int(np.searchsorted(cols, self.choice)))


def _check_steps(
    steps: Sequence[FeedbackStep], prior: Prior, name: str = "steps", *, allow_empty: bool = False
) -> list[FeedbackStep]:
    check_instance(prior, Prior, "prior")
    items = list(as_sequence(steps, name))
    if not items and not allow_empty:
        raise InvalidArgumentError(f"{name} is empty; give at least one observation")
    for i, s in enumerate(items):
        if not isinstance(s, FeedbackStep):
            raise InvalidTypeError(f"{name}[{i}] must be a FeedbackStep, got {s!r:.80}")
        if s.problem.prior.k != prior.k:
            raise InvalidArgumentError(f"{name}[{i}] is over a prior of another size")
    return items


def sequence_beliefs(
    steps: Sequence[FeedbackStep], prior: Prior, beta: float = 1.0
) -> tuple[BeliefBatch, BeliefBatch]:
    """``(B_H, B_R)`` after each prefix ``n = 1..N`` of the sequence, ``N`` rows each.

    One pass over the sequence (:func:`~csmisspec_theory.core.sequential.posterior_prefixes`):
    time ``O(N·K·n)``, so thousands of steps take well under a second.

    Examples:
        >>> import csmisspec_theory as cs
        >>> from csmisspec_theory.core.measures import ChoicePlanner
        >>> prior = cs.Prior([[1.0], [-1.0]])
        >>> opts = [[0.0], [1.0], [2.0]]
        >>> p = ChoiceProblem.linear(opts, prior, [1.0], ChoicePlanner(opts))
        >>> step = FeedbackStep(p, np.array([True, True, False]), np.array([True, True, True]), 1)
        >>> h, r = sequence_beliefs([step, step], prior)
        >>> r.probs.round(4).tolist()
        [[0.7311, 0.2689], [0.8808, 0.1192]]
    """
    items = _check_steps(steps, prior)
    b = check_beta(beta)
    out = []
    for side in ("human", "robot"):
        out.append(posterior_prefixes([s.observation(side) for s in items], prior, b))
    return out[0], out[1]


def sequence_measures(
    steps: Sequence[FeedbackStep], prior: Prior, beta: float = 1.0
) -> EvaluationBatch:
    """Plan with ``B_H^{(n)}`` and ``B_R^{(n)}`` for every prefix: one row per ``n``.

    Planning and scoring are the pipeline's :func:`~csmisspec_theory.core.pipeline.measure` with
    the first step's planner and ``θ*``; each row carries the first step's classification.
    """
    items = _check_steps(steps, prior)
    bh, br = sequence_beliefs(items, prior, beta)
    first = items[0]

    rep = len(items)
    r = np.tile(first.robot, (rep, 1))
    h = np.tile(first.human, (rep, 1))
    cls = classify_masks(first.problem.true_values, r, h, tol=TIE_TOL,
                         human_choice=np.full(rep, first.choice))  # fmt: skip
    return measure(cls, r, h, bh, br, first.problem.planner, first.problem.theta_star)


def expected_next_mass(
    history: Sequence[FeedbackStep],
    problem: ChoiceProblem,
    human: npt.ArrayLike,
    prior: Prior,
    theta_index: int,
    beta: float = 1.0,
) -> tuple[float, float]:
    """``(B^{(n)}(θ), E[B^{(n+1)}(θ)])`` of the correctly specified posterior, exactly.

    The next choice is drawn from the Boltzmann human with the model's ``β`` under the true
    parameter ``θ = θ_k`` (``theta_index``) from ``human`` (``C_H``, a mask ``(n,)`` of
    ``problem``); the expectation enumerates it. An empty ``history`` starts from the prior.
    """
    b = check_beta(beta)
    if math.isinf(b):
        raise InvalidArgumentError("expected_next_mass needs a finite beta, got inf")
    steps = _check_steps(history, prior, "history", allow_empty=True)
    check_instance(problem, ChoiceProblem, "problem")
    if problem.prior.k != prior.k:
        raise InvalidArgumentError("problem is over a prior of another size")
    k = check_index(theta_index, prior.k, "theta_index")
    h = bool_mask(human, "human", (problem.size,))
    if not h.any():
        raise InvalidArgumentError("human is an empty choice set")
    obs = [s.observation("human") for s in steps]
    now = posterior_sequence(obs, prior, b).probs if obs else prior.weights
    cols = np.flatnonzero(h)
    u = scaled_values(problem.values[k, cols], b)
    lik = np.exp(u - u.max())
    lik = lik / lik.sum()
    total = 0.0
    for j in range(cols.size):
        nxt = posterior_sequence([*obs, Observation(problem.values[:, cols], j)], prior, b)
        total += float(lik[j]) * float(nxt.probs[k])
    return float(now[k]), total
