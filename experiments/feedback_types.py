"""Choice-set misspecification across feedback types in the paper's four worlds (SPEC §6.2).

A thin script over the packaged experiment (csmisspec_theory/experiments/feedback_types.py);
the same as ``csmisspec experiment feedback-types [OPTIONS]``.

    python experiments/feedback_types.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.feedback_types import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("feedback-types")
