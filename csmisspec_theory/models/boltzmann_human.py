r"""The Boltzmann (noisily rational) human: a random choice from ``C_H`` (SPEC §6.3).

The human picks ``c ∈ C_H`` with probability

.. math::

    P(c \mid \theta^*, C_H) = \frac{\exp(\beta_H\, v_c)}{\sum_{c' \in C_H} \exp(\beta_H\, v_{c'})},

with ``v = θ*·φ`` the true values: the paper's Eq. 1 with the human's own rationality ``β_H``.
``β_H = 0`` is a uniform choice; ``β_H = ∞`` is the paper's optimal human, with SPEC §2.2's tie
rule (a maximiser, preferring one in ``C_R``, then the first in master order), so the limit is a
point mass, never a split among tied maximisers.

The choice is random, so a :class:`BoltzmannHuman` is a *choice distribution*: it gives the
probabilities (:meth:`BoltzmannHuman.log_probabilities`), samples with an explicit generator
(:meth:`BoltzmannHuman.sample`, or the pipeline human :meth:`BoltzmannHuman.sampler`), and
:func:`~csmisspec_theory.models.expectation.expected_evaluation` turns it into exact expectations
over the choice. As a pipeline :class:`~csmisspec_theory.core.pipeline.HumanModel` directly it
only makes sense at ``β_H = ∞``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.models.humans import optimal_human_choices
from csmisspec_theory.validation import (
    TIE_TOL,
    check_beta,
    check_pair_masks,
    check_rng,
    check_tol,
    float_array,
)

__all__ = ["BoltzmannHuman", "SampledHuman"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


def _masks(values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike) -> tuple[
    FloatArray, BoolArray, BoolArray
]:  # fmt: skip
    v = float_array(values, "values", 1)
    r, h = check_pair_masks(robot, human, v.size)
    if h.shape[0] and not bool(h.any(axis=1).all()):
        bad = int(np.flatnonzero(~h.any(axis=1))[0])
        raise InvalidArgumentError(f"human[{bad}] is an empty choice set")
    return v, r, h


@dataclass(frozen=True)
class BoltzmannHuman:
    r"""A human who chooses from ``C_H`` with Boltzmann rationality ``β_H`` (SPEC §6.3).

    Attributes:
        beta: ``β_H ≥ 0``; ``0`` is uniform, ``math.inf`` the optimal human of SPEC §2.2.
        tol: The tie tolerance of the optimal human (``β_H = ∞`` only; ``1e-9``).

    Raises:
        InvalidTypeError: For a ``beta`` or ``tol`` that is not a real number.
        InvalidArgumentError: For a negative or NaN ``beta`` or ``tol``.

    Examples:
        >>> import numpy as np
        >>> human = BoltzmannHuman(beta=0.0)
        >>> m = np.array([[True, True, False]])
        >>> human.probabilities([0.0, 5.0, 9.0], m, m).tolist()
        [[0.5, 0.5, 0.0]]
        >>> BoltzmannHuman(math.inf).probabilities([0.0, 5.0, 9.0], m, m).tolist()
        [[0.0, 1.0, 0.0]]
    """

    beta: float = 1.0
    tol: float = TIE_TOL

    def __post_init__(self) -> None:
        object.__setattr__(self, "beta", check_beta(self.beta, "beta"))
        object.__setattr__(self, "tol", check_tol(self.tol))

    def log_probabilities(
        self, values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike
    ) -> FloatArray:
        r"""``log P(c | θ*, C_H)`` of every master element in every tuple, ``(P, n)``.

        ``-inf`` outside ``C_H`` (and, at ``β_H = ∞``, off the optimal choice). Computed by
        log-sum-exp, so a large ``β_H`` never overflows.

        Args:
            values: True values ``v`` of the master elements, ``(n,)``.
            robot: ``C_R`` masks ``(P, n)`` (they matter only for the tie rule at ``β_H = ∞``).
            human: ``C_H`` masks ``(P, n)``, each non-empty.

        Raises:
            InvalidTypeError: For masks that are not boolean.
            InvalidArgumentError: For shapes that do not match, an empty ``C_H``, non-finite
                values, or ``β_H · v`` beyond the float range.
        """
        v, r, h = _masks(values, robot, human)
        if math.isinf(self.beta):
            choice = optimal_human_choices(v, r, h, tol=self.tol)
            out = np.full(h.shape, -np.inf)
            out[np.arange(h.shape[0]), choice] = 0.0
            return out
        with np.errstate(over="raise", invalid="raise", under="ignore"):
            try:
                x = self.beta * v
            except FloatingPointError:
                raise InvalidArgumentError(
                    f"beta * value overflows float64 (beta={self.beta})"
                ) from None
        masked = np.where(h, x[None, :], -np.inf)  # (P, n)
        top = masked.max(axis=1, keepdims=True)
        with np.errstate(under="ignore"):
            lse = top + np.log(np.exp(masked - top).sum(axis=1, keepdims=True))
        logp: FloatArray = np.where(h, masked - lse, -np.inf)
        return logp

    def probabilities(
        self, values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike
    ) -> FloatArray:
        """``P(c | θ*, C_H)``, ``(P, n)``: :meth:`log_probabilities` exponentiated."""
        with np.errstate(under="ignore"):
            out: FloatArray = np.exp(self.log_probabilities(values, robot, human))
        return out

    def sample(
        self,
        values: npt.ArrayLike,
        robot: npt.ArrayLike,
        human: npt.ArrayLike,
        rng: np.random.Generator,
    ) -> IntArray:
        """One random choice per tuple (master indices ``(P,)``), by inverse-CDF sampling.

        Args:
            values: True values ``(n,)``.
            robot: ``C_R`` masks ``(P, n)``.
            human: ``C_H`` masks ``(P, n)``.
            rng: The only source of randomness (one uniform draw per tuple).

        Raises:
            InvalidTypeError: For an ``rng`` that is not a ``numpy.random.Generator``.

        Examples:
            >>> m = np.ones((1, 3), bool)
            >>> BoltzmannHuman(math.inf).sample([1.0, 3.0, 2.0], m, m, np.random.default_rng(0))
            array([1])
        """
        g = check_rng(rng)
        p = self.probabilities(values, robot, human)
        cdf = np.cumsum(p, axis=1)
        u = g.random(p.shape[0]) * cdf[:, -1]
        # The first element whose CDF exceeds u: always one of positive probability (a flat
        # stretch of the CDF is skipped); clamp to the last such element against rounding.
        pick = (cdf <= u[:, None]).sum(axis=1)
        last = p.shape[1] - 1 - np.argmax(p[:, ::-1] > 0, axis=1)
        chosen: IntArray = np.minimum(pick, last).astype(np.intp)
        return chosen

    def sampler(self, rng: np.random.Generator) -> SampledHuman:
        """A pipeline human model whose every ``choose`` call draws fresh choices from ``rng``."""
        return SampledHuman(self, check_rng(rng))

    def choose(self, values: FloatArray, robot: BoolArray, human: BoolArray) -> IntArray:
        """The pipeline's deterministic choice: defined only for ``β_H = ∞`` (the optimal human).

        Raises:
            InvalidArgumentError: For a finite ``β_H``: the choice is random; use
                :func:`~csmisspec_theory.models.expectation.expected_evaluation` (exact) or
                :meth:`sampler` (a sample).
        """
        if not math.isinf(self.beta):
            raise InvalidArgumentError(
                f"a Boltzmann human with beta={self.beta} chooses at random: use "
                "expected_evaluation(...) for exact expectations or .sampler(rng) for samples"
            )
        v, r, h = _masks(values, robot, human)
        out: IntArray = optimal_human_choices(v, r, h, tol=self.tol)
        return out


@dataclass(frozen=True, eq=False)
class SampledHuman:
    """A pipeline human model that samples a :class:`BoltzmannHuman`'s choice with a generator.

    Each ``choose`` call consumes one uniform draw per tuple from ``rng`` (the generator's state
    advances), so the same seed gives the same sequence of choices.

    Attributes:
        human: The choice distribution.
        rng: The generator.
    """

    human: BoltzmannHuman
    rng: np.random.Generator

    def choose(self, values: FloatArray, robot: BoolArray, human: BoolArray) -> IntArray:
        """Random choices, one per tuple (:meth:`BoltzmannHuman.sample`)."""
        return self.human.sample(values, robot, human, self.rng)
