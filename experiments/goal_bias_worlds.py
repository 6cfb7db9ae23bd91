"""How special is the goal-bias world? A scan of the lava generator's seeds (claim C8).

A thin script over the packaged experiment (csmisspec_theory/experiments/goal_bias_worlds.py);
the same as ``csmisspec experiment goal-bias-worlds [OPTIONS]``.

    python experiments/goal_bias_worlds.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.goal_bias_worlds import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("goal-bias-worlds")
