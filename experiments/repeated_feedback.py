"""Repeated feedback: how the posterior's mass on θ* evolves with n observations (SPEC §6.3).

A thin script over the packaged experiment (csmisspec_theory/experiments/repeated_feedback.py);
the same as ``csmisspec experiment repeated-feedback [OPTIONS]``.

    python experiments/repeated_feedback.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.repeated_feedback import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("repeated-feedback")
