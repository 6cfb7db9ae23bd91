"""Human models: how the human picks feedback from ``C_H`` (step 1 of the pipeline).

Each is a value with a ``choose(values, robot, human)`` method
(:class:`~csmisspec_theory.core.pipeline.HumanModel`). Today: the paper's optimal human. Noisy
and biased humans go here, each in its own module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.masks import MaskClassification, classify_masks
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.validation import (
    TIE_TOL,
    as_array,
    as_indices,
    as_int,
    check_pair_masks,
    check_tol,
    is_real,
)

__all__ = ["GivenChoices", "OptimalHuman", "optimal_human_choices"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


def optimal_human_choices(
    values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike, *, tol: float = 0.0
) -> IntArray:
    """The optimal human's choice of every tuple (SPEC §2.2), as master indices ``(P,)``.

    A maximiser of ``v`` over ``C_H`` (tie classes over ``C_R ∪ C_H``), preferring one in
    ``C_R``, then the lowest master index.

    Examples:
        >>> optimal_human_choices([1.0, 2.0, 2.0], [[True, False, True]], [[True, True, True]])
        array([2])
    """
    return classify_masks(values, robot, human, tol=tol).human_choice


@dataclass(frozen=True)
class OptimalHuman:
    """The paper's human: picks the best element of ``C_H`` (SPEC §2.2's tie rule).

    Attributes:
        tol: The tie tolerance (``1e-9`` in pair evaluation: feature counts are float sums).
    """

    tol: float = TIE_TOL

    def __post_init__(self) -> None:
        object.__setattr__(self, "tol", check_tol(self.tol))

    def choose(self, values: FloatArray, robot: BoolArray, human: BoolArray) -> IntArray:
        """The optimal choice of each tuple (:func:`optimal_human_choices`)."""
        return optimal_human_choices(values, robot, human, tol=self.tol)

    def classification(
        self, values: FloatArray, robot: BoolArray, human: BoolArray
    ) -> MaskClassification:
        """The tuples' classification with this human's choices (one pass instead of two).

        The pipeline uses it when the classification's tolerance is this human's: the choice
        and the class come from the same :func:`~csmisspec_theory.core.masks.classify_masks`.
        """
        return classify_masks(values, robot, human, tol=self.tol)


_MAX_INDEX = int(np.iinfo(np.intp).max)


@dataclass(frozen=True)
class GivenChoices:
    """A human model that makes given choices: master indices, one per tuple (or one for all).

    For feedback whose choice is known (an object classifier's choice, a sampled noisy choice,
    each possible choice of a stochastic human in turn).

    Attributes:
        choices: One master index per tuple, or a single index used for every tuple.

    Examples:
        >>> GivenChoices((2, 0)).choose(np.zeros(3), np.ones((2, 3), bool), np.ones((2, 3), bool))
        array([2, 0])
    """

    choices: tuple[int, ...] | int

    def __post_init__(self) -> None:
        c: tuple[int, ...] | int
        if is_real(self.choices) or isinstance(self.choices, bool):
            c = low = high = as_int(self.choices, "choices")
        else:
            arr = as_array(self.choices, "choices")
            fast = arr.ndim == 1 and arr.dtype.kind in "iu"  # an integer vector: no loop
            c = tuple(arr.tolist()) if fast else tuple(as_indices(self.choices, "choices"))
            low, high = min(c, default=0), max(c, default=0)
        if low < 0:
            raise InvalidArgumentError(f"choices must be master indices >= 0, got {self.choices}")
        if high > _MAX_INDEX:
            raise InvalidArgumentError(
                f"choices must be master indices, got {high}: over the largest index "
                f"{_MAX_INDEX} (no master set is that large)"
            )
        object.__setattr__(self, "choices", c)

    def choose(self, values: FloatArray, robot: BoolArray, human: BoolArray) -> IntArray:
        """The given choices (broadcast to every tuple when a single index is given).

        Raises:
            InvalidArgumentError: For masks of different shapes, or choices that are not one
                per tuple or lie past the master set.
        """
        m = as_array(robot, "robot")
        r, _ = check_pair_masks(m, human, m.shape[-1] if m.ndim else 0)
        if isinstance(self.choices, int):
            out = np.full(r.shape[0], self.choices, dtype=np.intp)
        else:
            out = np.asarray(self.choices, dtype=np.intp)
        if out.shape != (r.shape[0],):
            raise InvalidArgumentError(
                f"GivenChoices holds {out.size} choices for {r.shape[0]} tuples"
            )
        if out.size and int(out.max()) >= r.shape[1]:
            raise InvalidArgumentError(
                f"choices must be master indices below n = {r.shape[1]}, got {int(out.max())}"
            )
        return out
