"""csmisspec-theory: choice-set misspecification in reward inference, made executable.

The public API is flat: everything below is importable as ``csmisspec_theory.NAME``. The
layers, from the bottom: ``errors``, ``validation`` and ``version``; ``core`` (choices,
beliefs, inference, measures, symmetry, sampling, the evaluation pipeline: domain-free);
``worlds`` (the gridworld); ``models`` (humans and robots); ``feedback`` (feedback types);
``reproduction`` (and ``plotting``, which draws what a run computed); on top ``strategies`` and
the command line. No module imports a layer above its own (``tests/test_architecture.py``).

The reproduction (``reproduce``, ``ReproductionConfig``, ``ReproductionResult``) is loaded on
first use, and plotting, the command line and the hypothesis strategies
(``csmisspec_theory.strategies``) are separate modules, so ``import csmisspec_theory`` pays for
numpy alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from csmisspec_theory.core.beliefs import Belief, BeliefBatch, Prior, linear_rewards
from csmisspec_theory.core.choices import (
    PAPER_CLASSES,
    Classification,
    Location,
    MisspecificationClass,
    Relation,
    as_choice_set,
    classify,
    optimal_choice,
    relation,
    tie_classes,
)
from csmisspec_theory.core.inference import (
    ARGMAX_TOL,
    Observation,
    posterior,
    posterior_batch,
    posterior_values,
    posterior_values_batch,
)
from csmisspec_theory.core.masks import MaskClassification, classify_masks
from csmisspec_theory.core.measures import (
    ChoicePlanner,
    Planner,
    choice_planner,
    entropy_change,
    plan_returns,
    regret,
    true_return,
)
from csmisspec_theory.core.pipeline import ChoiceProblem, HumanModel, RobotModel, evaluate, measure
from csmisspec_theory.core.results import EvaluationBatch, PairEvaluation, PairEvaluations
from csmisspec_theory.core.sampling import (
    enumerate_pairs,
    sample_class_tuples,
    sample_tuples,
    swap,
)
from csmisspec_theory.core.sequential import posterior_prefixes, posterior_sequence
from csmisspec_theory.core.symmetry import SymmetricDistribution, symmetrized
from csmisspec_theory.errors import (
    CsMisspecError,
    ImpossibleObservationError,
    ImpossibleRequestError,
    InvalidArgumentError,
    InvalidTypeError,
    MissingFileError,
    MissingRewardError,
    UndefinedMeasureError,
)
from csmisspec_theory.feedback import (
    FEEDBACK_TYPES,
    FeedbackType,
    demonstration_problem,
    evaluate_masks,
    evaluate_pair,
    evaluate_pairs,
)
from csmisspec_theory.feedback.comparison import (
    comparison_problem,
    evaluate_comparisons,
    inattention_masks,
    stay_put,
    unshown_masks,
)
from csmisspec_theory.feedback.correction import Tube, evaluate_corrections, log_partition
from csmisspec_theory.feedback.estop import delay_masks, estop_masks, estop_problem
from csmisspec_theory.feedback.ranking import evaluate_rankings
from csmisspec_theory.feedback.world_state import evaluate_world_state
from csmisspec_theory.models import (
    AvailabilityRobot,
    BoltzmannHuman,
    BoltzmannRobot,
    CandidateSetsRobot,
    CVaRPlanner,
    GivenChoices,
    MarginalAvailabilityRobot,
    OptimalHuman,
    SampledHuman,
    log_bayes_factor,
    log_evidence,
    rank_check,
)
from csmisspec_theory.models.expectation import (
    ExpectedEvaluation,
    detection_probability,
    expected_evaluation,
    monte_carlo_evaluation,
)
from csmisspec_theory.models.repeated import FeedbackStep, sequence_beliefs, sequence_measures
from csmisspec_theory.validation import TIE_TOL
from csmisspec_theory.worlds.gridworld import (
    ACTION_NAMES,
    ACTIONS,
    DEFAULT_K,
    FEATURE_NAMES,
    Gridworld,
    GridworldPlanner,
    Trajectory,
    circle_prior,
    default_theta_star,
    default_theta_star_index,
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
    seeded_gridworld,
)

if TYPE_CHECKING:
    from csmisspec_theory.reproduction import (
        LoadedResults,
        ReproductionConfig,
        ReproductionResult,
        load_results,
        reproduce,
    )
    from csmisspec_theory.version import __version__

_LAZY = {
    "__version__": "csmisspec_theory.version",  # reading package metadata costs ~20 ms
    "ReproductionConfig": "csmisspec_theory.reproduction",
    "ReproductionResult": "csmisspec_theory.reproduction",
    "reproduce": "csmisspec_theory.reproduction",
    "LoadedResults": "csmisspec_theory.reproduction",
    "load_results": "csmisspec_theory.reproduction",
}


def __getattr__(name: str) -> Any:
    """Load the version and the reproduction's names on first use (they cost import time)."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'csmisspec_theory' has no attribute {name!r}")


__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "ARGMAX_TOL",
    "DEFAULT_K",
    "FEATURE_NAMES",
    "FEEDBACK_TYPES",
    "PAPER_CLASSES",
    "TIE_TOL",
    "AvailabilityRobot",
    "Belief",
    "BeliefBatch",
    "BoltzmannHuman",
    "BoltzmannRobot",
    "CVaRPlanner",
    "CandidateSetsRobot",
    "ChoicePlanner",
    "ChoiceProblem",
    "Classification",
    "CsMisspecError",
    "EvaluationBatch",
    "ExpectedEvaluation",
    "FeedbackStep",
    "FeedbackType",
    "GivenChoices",
    "Gridworld",
    "GridworldPlanner",
    "HumanModel",
    "ImpossibleObservationError",
    "ImpossibleRequestError",
    "InvalidArgumentError",
    "InvalidTypeError",
    "LoadedResults",
    "Location",
    "MarginalAvailabilityRobot",
    "MaskClassification",
    "MissingFileError",
    "MissingRewardError",
    "MisspecificationClass",
    "Observation",
    "OptimalHuman",
    "PairEvaluation",
    "PairEvaluations",
    "Planner",
    "Prior",
    "Relation",
    "ReproductionConfig",
    "ReproductionResult",
    "RobotModel",
    "SampledHuman",
    "SymmetricDistribution",
    "Trajectory",
    "Tube",
    "UndefinedMeasureError",
    "__version__",
    "as_choice_set",
    "choice_planner",
    "circle_prior",
    "classify",
    "classify_masks",
    "comparison_problem",
    "default_theta_star",
    "default_theta_star_index",
    "delay_masks",
    "demonstration_problem",
    "detection_probability",
    "entropy_change",
    "enumerate_pairs",
    "estop_masks",
    "estop_problem",
    "evaluate",
    "evaluate_comparisons",
    "evaluate_corrections",
    "evaluate_masks",
    "evaluate_pair",
    "evaluate_pairs",
    "evaluate_rankings",
    "evaluate_world_state",
    "expected_evaluation",
    "generate_lava",
    "goal_bias_gridworld",
    "inattention_masks",
    "linear_rewards",
    "load_lava",
    "load_results",
    "log_bayes_factor",
    "log_evidence",
    "log_partition",
    "master_choice_set",
    "measure",
    "monte_carlo_evaluation",
    "optimal_choice",
    "optimal_trajectories",
    "optimal_trajectory",
    "optimal_values",
    "paper_gridworlds",
    "plan_returns",
    "posterior",
    "posterior_batch",
    "posterior_prefixes",
    "posterior_sequence",
    "posterior_values",
    "posterior_values_batch",
    "rank_check",
    "regret",
    "relation",
    "reproduce",
    "rollout",
    "sample_class_tuples",
    "sample_tuples",
    "save_lava",
    "seeded_gridworld",
    "sequence_beliefs",
    "sequence_measures",
    "stay_put",
    "swap",
    "symmetrized",
    "tie_classes",
    "true_return",
    "unshown_masks",
]
