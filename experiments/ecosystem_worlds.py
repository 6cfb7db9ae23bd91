"""The paper's findings on the ecosystem's worlds: FrozenLake, CliffWalking, MiniGrid (issue 26).

A thin script over the packaged experiment (csmisspec_theory/experiments/ecosystem_worlds.py);
the same as ``csmisspec experiment ecosystem-worlds [OPTIONS]`` (needs the ``gym`` extra).

    python experiments/ecosystem_worlds.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.ecosystem_worlds import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("ecosystem-worlds")
