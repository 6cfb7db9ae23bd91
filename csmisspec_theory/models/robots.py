"""Robot models: how a belief is inferred from a choice (step 3 of the pipeline).

Each is a value with a ``beliefs(values, members, chosen, prior)`` method
(:class:`~csmisspec_theory.core.pipeline.RobotModel`). Today: the paper's Boltzmann (RRiC) robot.
A choice-set-robust belief goes here as another model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior
from csmisspec_theory.core.inference import BACKENDS, posterior_values_batch
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.validation import check_beta

__all__ = ["BoltzmannRobot"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True)
class BoltzmannRobot:
    """The paper's robot: RRiC inference with rationality ``β`` (paper, Eq. 2; SPEC §2.3).

    Attributes:
        beta: Rationality ``β ≥ 0`` (``math.inf``: the argmax limit).
        backend: The posterior kernel's backend, a name in
            :data:`~csmisspec_theory.core.inference.BACKENDS` (``"numba"``: compiled, the
            ``compiled`` extra); ``None``: :func:`~csmisspec_theory.core.inference.default_backend`
            (numba when it imports). It changes the speed, never a bit of a belief, so it
            takes no part in equality.

    Raises:
        InvalidArgumentError: For a bad ``beta`` or an unknown backend.

    Examples:
        >>> BoltzmannRobot(2.0, backend="numpy") == BoltzmannRobot(2.0)
        True
    """

    beta: float = 1.0
    backend: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "beta", check_beta(self.beta))
        if self.backend is not None and self.backend not in BACKENDS:
            raise InvalidArgumentError(
                f"backend must be one of {list(BACKENDS)} or None, got {self.backend!r}"
            )

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """The Boltzmann posteriors of the cases (``posterior_values_batch``)."""
        return posterior_values_batch(
            values, members, chosen, prior, self.beta, backend=self.backend
        )
