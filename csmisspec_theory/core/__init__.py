"""The formal layer: choices and the classifier, Boltzmann inference, measures, symmetry.

It knows nothing of gridworlds: a choice is any hashable value, a grounding is a value matrix
``U[k, c]`` over a prior grid, a planner is any object with the :class:`Planner` interface.
The evaluation pipeline (:mod:`csmisspec_theory.core.pipeline`) chains them.
"""
