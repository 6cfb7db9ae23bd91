"""Goal bias in the fifth world (paper Sections 4.4 and 6.1; claim C8).

A thin script over the packaged experiment (csmisspec_theory/experiments/goal_bias.py);
the same as ``csmisspec experiment goal-bias [OPTIONS]``.

    python experiments/goal_bias.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.goal_bias import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("goal-bias")
