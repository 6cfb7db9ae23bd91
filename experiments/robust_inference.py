"""Choice-set-robust inference and CVaR planning on the reproduction's tuples (SPEC §6.4).

A thin script over the packaged experiment (csmisspec_theory/experiments/robust_inference.py);
the same as ``csmisspec experiment robust-inference [OPTIONS]``.

    python experiments/robust_inference.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.robust_inference import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("robust-inference")
