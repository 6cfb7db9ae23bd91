"""csmisspec-theory: choice-set misspecification in reward inference, made executable.

The public API is flat: everything below is importable as ``csmisspec_theory.NAME``.
Plotting, the command line and the hypothesis strategies (``csmisspec_theory.strategies``) are
separate modules, imported only when used.
"""

from __future__ import annotations

__version__ = "0.1.0"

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
from csmisspec_theory.gridworld import (
    ACTION_NAMES,
    ACTIONS,
    FEATURE_NAMES,
    Gridworld,
    PairEvaluation,
    Trajectory,
    evaluate_pair,
    evaluate_pairs,
    generate_lava,
    goal_bias_gridworld,
    load_lava,
    master_choice_set,
    optimal_trajectories,
    optimal_trajectory,
    optimal_values,
    paper_gridworlds,
    rollout,
    save_lava,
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
from csmisspec_theory.reproduce import ReproductionConfig, ReproductionResult, reproduce
from csmisspec_theory.sampling import (
    classify_masks,
    enumerate_pairs,
    sample_class_tuples,
    sample_tuples,
    swap,
)
from csmisspec_theory.symmetry import SymmetricDistribution, symmetrized

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "ARGMAX_TOL",
    "FEATURE_NAMES",
    "PAPER_CLASSES",
    "Belief",
    "BeliefBatch",
    "Classification",
    "CsMisspecError",
    "Gridworld",
    "ImpossibleObservationError",
    "ImpossibleRequestError",
    "InvalidArgumentError",
    "InvalidTypeError",
    "Location",
    "MissingRewardError",
    "MisspecificationClass",
    "PairEvaluation",
    "Prior",
    "Relation",
    "ReproductionConfig",
    "ReproductionResult",
    "SymmetricDistribution",
    "Trajectory",
    "UndefinedMeasureError",
    "__version__",
    "as_choice_set",
    "choice_planner",
    "circle_prior",
    "classify",
    "classify_masks",
    "default_theta_star",
    "default_theta_star_index",
    "entropy_change",
    "enumerate_pairs",
    "evaluate_pair",
    "evaluate_pairs",
    "generate_lava",
    "goal_bias_gridworld",
    "linear_rewards",
    "load_lava",
    "master_choice_set",
    "optimal_choice",
    "optimal_trajectories",
    "optimal_trajectory",
    "optimal_values",
    "paper_gridworlds",
    "posterior",
    "posterior_batch",
    "regret",
    "relation",
    "reproduce",
    "rollout",
    "sample_class_tuples",
    "sample_tuples",
    "save_lava",
    "swap",
    "symmetrized",
    "true_return",
]
