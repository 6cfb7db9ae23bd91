"""csmisspec-theory: choice-set misspecification in reward inference, made executable.

The public API is flat: everything below is importable as ``csmisspec_theory.NAME``.
Plotting, the command line and the hypothesis strategies (``csmisspec_theory.strategies``) are
separate modules, imported only when used.
"""

from __future__ import annotations

from csmisspec_theory.choices import (
    PAPER_CLASSES,
    Classification,
    Location,
    MisspecificationClass,
    Relation,
    as_choice_set,
    classify,
    optimal_choice,
    relation,
)
from csmisspec_theory.errors import (
    CsMisspecError,
    ImpossibleObservationError,
    ImpossibleRequestError,
    InvalidArgumentError,
    InvalidTypeError,
    MissingRewardError,
    UndefinedMeasureError,
)
from csmisspec_theory.inference import (
    ARGMAX_TOL,
    Belief,
    BeliefBatch,
    Prior,
    circle_prior,
    default_theta_star,
    default_theta_star_index,
    linear_rewards,
    posterior,
    posterior_batch,
)
from csmisspec_theory.measures import (
    choice_planner,
    entropy_change,
    regret,
    true_return,
)
from csmisspec_theory.symmetry import SymmetricDistribution, symmetrized

__version__ = "0.1.0"

__all__ = [
    "ARGMAX_TOL",
    "PAPER_CLASSES",
    "Belief",
    "BeliefBatch",
    "Classification",
    "CsMisspecError",
    "ImpossibleObservationError",
    "ImpossibleRequestError",
    "InvalidArgumentError",
    "InvalidTypeError",
    "Location",
    "MissingRewardError",
    "MisspecificationClass",
    "Prior",
    "Relation",
    "SymmetricDistribution",
    "UndefinedMeasureError",
    "__version__",
    "as_choice_set",
    "choice_planner",
    "circle_prior",
    "classify",
    "default_theta_star",
    "default_theta_star_index",
    "entropy_change",
    "linear_rewards",
    "optimal_choice",
    "posterior",
    "posterior_batch",
    "regret",
    "relation",
    "symmetrized",
    "true_return",
]
