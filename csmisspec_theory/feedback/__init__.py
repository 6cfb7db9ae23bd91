"""Feedback types (SPEC §6.2): one module each, registered in :data:`FEEDBACK_TYPES`.

A new feedback type is one module in this folder that builds
:class:`~csmisspec_theory.core.pipeline.ChoiceProblem` values and calls
:func:`register_feedback`, plus its import line below.
"""

from csmisspec_theory.feedback import (
    comparison,  # noqa: F401  (registers "comparison")
    correction,  # noqa: F401  (registers "correction")
    estop,  # noqa: F401  (registers "estop")
    ranking,  # noqa: F401  (registers "ranking")
    world_state,  # noqa: F401  (registers "world_state")
)
from csmisspec_theory.feedback.demonstration import (  # registers "demonstration"
    DEMONSTRATION,
    EVALUATION_TOL,
    demonstration_problem,
    evaluate_masks,
    evaluate_pair,
    evaluate_pairs,
)
from csmisspec_theory.feedback.registry import FEEDBACK_TYPES, FeedbackType, register_feedback

__all__ = [
    "DEMONSTRATION",
    "EVALUATION_TOL",
    "FEEDBACK_TYPES",
    "FeedbackType",
    "demonstration_problem",
    "evaluate_masks",
    "evaluate_pair",
    "evaluate_pairs",
    "register_feedback",
]
