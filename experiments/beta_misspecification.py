"""β-misspecification: a Boltzmann human with β_H, a robot that assumes β_R (SPEC §6.3).

A thin script over the packaged experiment (csmisspec_theory/experiments/beta_misspecification.py);
the same as ``csmisspec experiment beta-misspecification [OPTIONS]``.

    python experiments/beta_misspecification.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.beta_misspecification import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("beta-misspecification")
