"""The paper's setting over a world's set-up: evaluate tuples given as masks.

The set-up itself (master set, prior, θ*, the pipeline's problem) belongs to the world, in
:mod:`csmisspec_theory.worlds.setup`; its names are re-exported here for the reproduction's
clients.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.feedback.demonstration import evaluate_paper_setting
from csmisspec_theory.worlds.setup import WorldSetup, pair_masks, setup_from_master, setup_world

__all__ = ["WorldSetup", "evaluate_setup", "pair_masks", "setup_from_master", "setup_world"]

BoolArray = npt.NDArray[np.bool_]


def evaluate_setup(
    setup: WorldSetup,
    robot: BoolArray,
    human: BoolArray,
    beta: float,
    *,
    keep_probs: bool = True,
) -> EvaluationBatch:
    """Evaluate tuples given as masks over the setup's master set, in the paper's setting.

    The optimal human and the Boltzmann robot with ``beta`` on both sides, ``tol = 1e-9``
    (:func:`~csmisspec_theory.feedback.demonstration.evaluate_paper_setting`).
    """
    return evaluate_paper_setting(setup.problem, robot, human, beta, keep_probs=keep_probs)
