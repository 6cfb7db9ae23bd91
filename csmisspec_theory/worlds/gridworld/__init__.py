"""The gridworld world: lava worlds, their state graph, exact planning and the paper's prior.

The gridworld is one client of the formal layer (SPEC §3): a choice is a
:class:`Trajectory`, its features are the lava, goal and alive counts, and the master choice
set holds every trajectory that is optimal for some parameter of the prior.
"""

from __future__ import annotations

from csmisspec_theory.worlds.gridworld.environments import (
    GOAL_BIAS_SEED,
    PAPER_SEEDS,
    goal_bias_gridworld,
    paper_gridworlds,
    seeded_gridworld,
)
from csmisspec_theory.worlds.gridworld.lava import generate_lava, load_lava, save_lava
from csmisspec_theory.worlds.gridworld.planning import (
    DP_BACKENDS,
    MASTER_SET_TOL,
    GridworldPlanner,
    master_choice_set,
    optimal_trajectories,
    optimal_trajectory,
    optimal_values,
    planner_for,
)
from csmisspec_theory.worlds.gridworld.prior import (
    DEFAULT_K,
    DEFAULT_W_GOAL,
    circle_prior,
    default_theta_star,
    default_theta_star_index,
    theta_star_at,
)
from csmisspec_theory.worlds.gridworld.trajectories import Trajectory, rollout
from csmisspec_theory.worlds.gridworld.world import (
    ACTION_NAMES,
    ACTIONS,
    FEATURE_NAMES,
    Cell,
    Gridworld,
)

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "DEFAULT_K",
    "DEFAULT_W_GOAL",
    "DP_BACKENDS",
    "FEATURE_NAMES",
    "GOAL_BIAS_SEED",
    "MASTER_SET_TOL",
    "PAPER_SEEDS",
    "Cell",
    "Gridworld",
    "GridworldPlanner",
    "Trajectory",
    "circle_prior",
    "default_theta_star",
    "default_theta_star_index",
    "generate_lava",
    "goal_bias_gridworld",
    "load_lava",
    "master_choice_set",
    "optimal_trajectories",
    "optimal_trajectory",
    "optimal_values",
    "paper_gridworlds",
    "planner_for",
    "rollout",
    "save_lava",
    "seeded_gridworld",
    "theta_star_at",
]
