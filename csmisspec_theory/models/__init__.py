"""Human and robot models that plug into the evaluation pipeline (SPEC §6.1, §6.3, §6.4)."""

from csmisspec_theory.models.humans import GivenChoices, OptimalHuman, optimal_human_choices
from csmisspec_theory.models.robots import BoltzmannRobot

__all__ = ["BoltzmannRobot", "GivenChoices", "OptimalHuman", "optimal_human_choices"]
