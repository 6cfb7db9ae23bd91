"""Can the robot tell that its choice set is wrong? ROC AUC per class and n (SPEC §6.4).

A thin script over the packaged experiment (csmisspec_theory/experiments/detection.py);
the same as ``csmisspec experiment detection [OPTIONS]``.

    python experiments/detection.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.detection import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("detection")
