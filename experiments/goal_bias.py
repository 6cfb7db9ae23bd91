"""Goal bias in the fifth world (paper Sections 4.4 and 6.1; claim C8).

The human only considers demonstrations that end at the goal (C_H); the robot considers the
whole master set (C_R). Prints the class, the entropy change and the regret beside the paper's.

    python experiments/goal_bias.py [--beta 1.0] [--smoke]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.experiment import evaluate_setup, goal_bias_tuple, setup_world


@dataclass(frozen=True)
class Config:
    """Typed configuration of this experiment (the seed, prior size K, rationality β, …)."""

    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)


def _theta_star(prior: cs.Prior, config: Config) -> np.ndarray:
    k = config.theta_star_index
    index = cs.default_theta_star_index(config.k) if k is None else k
    if not 0 <= index < prior.k:
        raise cs.InvalidArgumentError(f"theta_star_index must be in 0..{prior.k - 1}, got {k}")
    return np.array(prior.thetas[index])


def main(config: Config) -> dict[str, float | str]:
    prior = cs.circle_prior(config.k)
    setup = setup_world("goal bias", cs.goal_bias_gridworld(), prior, _theta_star(prior, config))
    robot, human = goal_bias_tuple(setup)
    res = evaluate_setup(setup, robot, human, prior, config.beta)
    out: dict[str, float | str] = {
        "class": str(res.codes[0]),
        "entropy_change": float(res.entropy_change[0]),
        "regret": float(res.regret[0]),
    }
    print(f"|C_R| = {int(robot.sum())}, |C_H| = {int(human.sum())}, class {out['class']}")
    print(f"entropy change {out['entropy_change']:+.4f} (paper -0.614)")
    print(f"regret         {out['regret']:+.4f} (paper  0.666)")
    return out


def _nonnegative(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--k", type=_nonnegative, default=72, help="points of the prior circle")
    parser.add_argument("--beta", type=float, default=1.0, help="rationality")
    parser.add_argument("--theta-star-index", type=_nonnegative, default=None)
    parser.add_argument("--smoke", action="store_true", help="a seconds-long run")
    args = parser.parse_args()
    try:
        cfg = Config(k=args.k, beta=args.beta, theta_star_index=args.theta_star_index)
        main(Config(k=24) if args.smoke else cfg)
    except cs.CsMisspecError as exc:  # a user mistake: one line, no traceback
        parser.exit(2, f"error: {exc}\n")
