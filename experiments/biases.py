"""Bias models as choice-set generators in the paper's four worlds (SPEC §6.3).

A thin script over the packaged experiment (csmisspec_theory/experiments/biases.py);
the same as ``csmisspec experiment biases [OPTIONS]``.

    python experiments/biases.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.biases import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("biases")
