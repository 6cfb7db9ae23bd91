"""Exact mode: every ordered pair of subsets of the first n master elements (claims C3, C7, C9).

A thin script over the packaged experiment (csmisspec_theory/experiments/exact_enumeration.py);
the same as ``csmisspec experiment exact-enumeration [OPTIONS]``.

    python experiments/exact_enumeration.py [OPTIONS]   (--help lists them)
"""

from csmisspec_theory.experiments import run_experiment
from csmisspec_theory.experiments.exact_enumeration import *  # noqa: F403

if __name__ == "__main__":
    run_experiment("exact-enumeration")
