"""The tabular world: any deterministic finite MDP as tables, with the gridworld's exact DP.

A :class:`TabularWorld` is a next-state table, move (or state) features, terminal states, a
start and a horizon; its choices are :class:`TabularTrajectory` values and its planner is the
batched exact DP of SPEC §3 (first action within ``1e-9`` of the best). The adapters of
:mod:`csmisspec_theory.worlds.ecosystem` build tabular worlds from gymnasium and MiniGrid.
"""

from __future__ import annotations

from csmisspec_theory.worlds.tabular.imitation import from_imitation, move_rewards, to_imitation
from csmisspec_theory.worlds.tabular.planning import (
    TabularPlanner,
    tabular_master_choice_set,
    tabular_optimal_trajectories,
    tabular_optimal_values,
    tabular_planner_for,
)
from csmisspec_theory.worlds.tabular.trajectories import (
    TabularTrajectory,
    tabular_rollout,
    trajectory_from_moves,
)
from csmisspec_theory.worlds.tabular.world import (
    TabularWorld,
    check_tabular_thetas,
    tabular_from_gridworld,
)

__all__ = [
    "TabularPlanner",
    "TabularTrajectory",
    "TabularWorld",
    "check_tabular_thetas",
    "from_imitation",
    "move_rewards",
    "tabular_from_gridworld",
    "tabular_master_choice_set",
    "tabular_optimal_trajectories",
    "tabular_optimal_values",
    "tabular_planner_for",
    "tabular_rollout",
    "to_imitation",
    "trajectory_from_moves",
]
