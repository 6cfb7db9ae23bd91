"""The gridworld layer: lava worlds, their state graph, exact planning and pair evaluation.

The gridworld is one client of the formal layer (SPEC §3): a choice is a
:class:`Trajectory`, its features are the lava, goal and alive counts, and the master choice
set holds every trajectory that is optimal for some parameter of the prior.
"""

from __future__ import annotations

from csmisspec_theory.gridworld.environments import (
    GOAL_BIAS_SEED,
    PAPER_SEEDS,
    goal_bias_gridworld,
    paper_gridworlds,
    seeded_gridworld,
)
from csmisspec_theory.gridworld.evaluation import (
    EVALUATION_TOL,
    EvaluationBatch,
    PairEvaluation,
    evaluate_masks,
    evaluate_pair,
    evaluate_pairs,
)
from csmisspec_theory.gridworld.lava import generate_lava, load_lava, save_lava
from csmisspec_theory.gridworld.planning import (
    MASTER_SET_TOL,
    Trajectory,
    master_choice_set,
    optimal_trajectories,
    optimal_trajectory,
    optimal_values,
    rollout,
)
from csmisspec_theory.gridworld.world import (
    ACTION_NAMES,
    ACTIONS,
    FEATURE_NAMES,
    Cell,
    Gridworld,
)

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "EVALUATION_TOL",
    "FEATURE_NAMES",
    "GOAL_BIAS_SEED",
    "MASTER_SET_TOL",
    "PAPER_SEEDS",
    "Cell",
    "EvaluationBatch",
    "Gridworld",
    "PairEvaluation",
    "Trajectory",
    "evaluate_masks",
    "evaluate_pair",
    "evaluate_pairs",
    "generate_lava",
    "goal_bias_gridworld",
    "load_lava",
    "master_choice_set",
    "optimal_trajectories",
    "optimal_trajectory",
    "optimal_values",
    "paper_gridworlds",
    "rollout",
    "save_lava",
    "seeded_gridworld",
]
