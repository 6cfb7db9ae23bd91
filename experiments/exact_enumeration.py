"""Exact mode: every ordered pair of subsets of the first n master elements (claims C3, C7, C9).

For each of the paper's worlds, enumerates all (2^n - 1)^2 ordered pairs, classifies them, and
computes the exact symmetric-mixture expectations of regret over A1 ∪ A2 and over A3.

    python experiments/exact_enumeration.py [--n 10] [--smoke]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import csmisspec_theory as cs
from csmisspec_theory.experiment import (
    ExactSummary,
    exact_enumeration,
    nonnegative_int,
    setup_world,
    theta_star_at,
)


@dataclass(frozen=True)
class Config:
    """Typed configuration of this experiment (the seed, prior size K, rationality β, …)."""

    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    n: int = 10

    def __post_init__(self) -> None:
        if not 1 <= self.n <= 12:
            raise cs.InvalidArgumentError(f"n must be between 1 and 12, got {self.n}")


def main(config: Config) -> list[ExactSummary]:
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    out = []
    for i, world in enumerate(cs.paper_gridworlds()):
        setup = setup_world(f"world {i}", world, prior, theta_star)
        ex = exact_enumeration(setup, prior, config.beta, min(config.n, len(setup.master)))
        out.append(ex)
        print(
            f"{ex.world}: n = {ex.n}, {ex.pairs} pairs in {ex.seconds:.2f} s; "
            f"E[regret | A1∪A2] = {ex.a1a2_expected_regret!r}, "
            f"E[regret | A3] = {ex.a3_expected_regret!r}, "
            f"condition violations = {ex.condition_violations}"
        )
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=nonnegative_int, default=10, help="master elements (1-12)")
    parser.add_argument("--k", type=nonnegative_int, default=72, help="points of the prior circle")
    parser.add_argument("--beta", type=float, default=1.0, help="rationality")
    parser.add_argument("--theta-star-index", type=nonnegative_int, default=None)
    parser.add_argument("--smoke", action="store_true", help="a seconds-long run")
    args = parser.parse_args()
    try:
        cfg = Config(k=args.k, beta=args.beta, theta_star_index=args.theta_star_index, n=args.n)
        main(Config(k=24, n=5) if args.smoke else cfg)
    except cs.CsMisspecError as exc:  # a user mistake: one line, no traceback
        parser.exit(2, f"error: {exc}\n")
