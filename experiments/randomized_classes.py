"""Randomised choice sets per class in the paper's four worlds (paper Sections 4.2, 5.1, 6).

A thin script over the packaged experiment (csmisspec_theory/experiments/randomized_classes.py);
the same as ``csmisspec experiment randomized-classes [OPTIONS]``.

    python experiments/randomized_classes.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.randomized_classes import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("randomized-classes")
