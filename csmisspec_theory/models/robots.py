"""Robot models: how a belief is inferred from a choice (step 3 of the pipeline).

Each is a value with a ``beliefs(values, members, chosen, prior)`` method
(:class:`~csmisspec_theory.core.pipeline.RobotModel`). Today: the paper's Boltzmann (RRiC) robot.
A choice-set-robust belief goes here as another model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import BeliefBatch, Prior
from csmisspec_theory.core.inference import posterior_values_batch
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
    """

    beta: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "beta", check_beta(self.beta))

    def beliefs(
        self, values: FloatArray, members: BoolArray, chosen: IntArray, prior: Prior
    ) -> BeliefBatch:
        """The Boltzmann posteriors of the cases (``posterior_values_batch``)."""
        return posterior_values_batch(values, members, chosen, prior, self.beta)
