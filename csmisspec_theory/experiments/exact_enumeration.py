"""Exact mode: every ordered pair of subsets of the first n master elements (claims C3, C7, C9).

For each of the paper's worlds, enumerates all (2^n - 1)^2 ordered pairs, classifies them, and
computes the exact symmetric-mixture expectations of regret over A1 ∪ A2 and over A3.

    csmisspec experiment exact-enumeration [--n 10] [--smoke]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import csmisspec_theory as cs
from csmisspec_theory.reproduction import (
    ExactSummary,
    exact_enumeration,
    nonnegative_int,
    script_parser,
    setup_world,
)
from csmisspec_theory.worlds.gridworld import theta_star_at

SMOKE = {"k": 24, "n": 5}  # the --smoke preset


@dataclass(frozen=True)
class Config:
    """Typed configuration of this experiment (prior size K, rationality β, θ*, n)."""

    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    n: int = 10

    def __post_init__(self) -> None:
        if not 1 <= self.n <= 12:
            raise cs.InvalidArgumentError(f"n must be between 1 and 12, got {self.n}")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--n", type=nonnegative_int, help="master elements, 1-12 (10)")
    return p


def main(config: Config) -> list[ExactSummary]:
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    out = []
    for i, world in enumerate(cs.paper_gridworlds()):
        setup = setup_world(f"world {i}", world, prior, theta_star)
        ex = exact_enumeration(setup, config.beta, min(config.n, len(setup.master)))
        out.append(ex)
        print(
            f"{ex.world}: n = {ex.n}, {ex.pairs} pairs in {ex.seconds:.2f} s; "
            f"E[regret | A1∪A2] = {ex.a1a2_expected_regret!r}, "
            f"E[regret | A3] = {ex.a3_expected_regret!r}, "
            f"condition violations = {ex.condition_violations}"
        )
    return out
