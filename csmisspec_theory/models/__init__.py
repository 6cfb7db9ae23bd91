"""Human and robot models that plug into the evaluation pipeline (SPEC §6.1, §6.3, §6.4)."""

from csmisspec_theory.models.boltzmann_human import BoltzmannHuman, SampledHuman
from csmisspec_theory.models.cvar import CVaRPlanner
from csmisspec_theory.models.detection import auc, log_bayes_factor, log_evidence, rank_check
from csmisspec_theory.models.humans import GivenChoices, OptimalHuman, optimal_human_choices
from csmisspec_theory.models.robots import BoltzmannRobot
from csmisspec_theory.models.robust import (
    AvailabilityRobot,
    CandidateSetsRobot,
    MarginalAvailabilityRobot,
)

__all__ = [
    "AvailabilityRobot",
    "BoltzmannHuman",
    "BoltzmannRobot",
    "CVaRPlanner",
    "CandidateSetsRobot",
    "GivenChoices",
    "MarginalAvailabilityRobot",
    "OptimalHuman",
    "SampledHuman",
    "auc",
    "log_bayes_factor",
    "log_evidence",
    "optimal_human_choices",
    "rank_check",
]
