"""Worlds: environments that ground choices and supply a planner to the evaluation pipeline.

Each world is a subpackage: :mod:`csmisspec_theory.worlds.gridworld` (the paper's lava
gridworld) and :mod:`csmisspec_theory.worlds.tabular` (any deterministic finite MDP). A world
provides a planner (:class:`csmisspec_theory.core.pipeline.Planner`) and its set-up (master
set, prior, θ*, the pipeline's problem) in :mod:`csmisspec_theory.worlds.setup`.
"""
