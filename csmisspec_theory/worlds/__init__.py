"""Worlds: environments that ground choices and supply a planner to the evaluation pipeline.

Each world is a subpackage (today :mod:`csmisspec_theory.worlds.gridworld`); a new world goes
beside it and provides a planner (:class:`csmisspec_theory.core.pipeline.Planner`).
"""
