"""The registry of feedback types (SPEC §6.2): one entry per module of this folder.

A feedback type says what the choice set is, how a choice is grounded and how misspecification
arises. Its module builds :class:`~csmisspec_theory.core.pipeline.ChoiceProblem` values for the
evaluation pipeline and registers itself here with :func:`register_feedback`; experiments and the
docs iterate :data:`FEEDBACK_TYPES` instead of naming each type.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import check_instance

__all__ = ["FEEDBACK_TYPES", "FeedbackType", "register_feedback"]


@dataclass(frozen=True)
class FeedbackType:
    """A registered feedback type.

    Attributes:
        name: Short name (``"demonstration"``, ``"comparison"``, …).
        choice_set: What the human chooses from.
        grounding: How a choice becomes trajectories (and so values).
        misspecification: How the robot's assumed set goes wrong for this type.
        module: The module that implements it.

    Raises:
        InvalidTypeError: For a field that is not a non-empty string.
    """

    name: str
    choice_set: str
    grounding: str
    misspecification: str
    module: str

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, str) or not value.strip():
                raise InvalidTypeError(f"FeedbackType.{f.name} must be a non-empty string, "
                                       f"got {value!r:.60}")  # fmt: skip


FEEDBACK_TYPES: dict[str, FeedbackType] = {}
"""Every registered feedback type, by name, in registration order."""


def register_feedback(feedback: FeedbackType) -> FeedbackType:
    """Add a feedback type to :data:`FEEDBACK_TYPES` (once per name) and return it.

    Raises:
        InvalidTypeError: For a ``feedback`` that is not a :class:`FeedbackType`.
        InvalidArgumentError: For another type registered under the same name.
    """
    check_instance(feedback, FeedbackType, "feedback")
    if feedback.name in FEEDBACK_TYPES and FEEDBACK_TYPES[feedback.name] != feedback:
        raise InvalidArgumentError(f"a feedback type named {feedback.name!r} is already registered")
    FEEDBACK_TYPES[feedback.name] = feedback
    return feedback
