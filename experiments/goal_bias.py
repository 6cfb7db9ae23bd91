"""Goal bias in the fifth world (paper Sections 4.4 and 6.1; claim C8).

The human only considers demonstrations that end at the goal (C_H); the robot considers the
whole master set (C_R). Prints the class, the entropy change and the regret beside the paper's.

    python experiments/goal_bias.py [--beta 1.0] [--lava FILE --horizon N] [--smoke]

``--lava`` runs it in a fifth world of your own (``cs.load_lava``; start at the upper left, goal
at the lower right) and says whether that world meets SPEC §3's requirements
(``check_goal_bias_world``).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import csmisspec_theory as cs
from csmisspec_theory.experiment import (
    check_goal_bias_world,
    evaluate_setup,
    goal_bias_tuple,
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
    lava_file: str | None = None  # None: the package's fifth world, cs.goal_bias_gridworld()
    horizon: int = 10  # of a world from lava_file


def world(config: Config) -> cs.Gridworld:
    """The configuration's fifth world."""
    if config.lava_file is None:
        return cs.goal_bias_gridworld()
    return cs.Gridworld(cs.load_lava(config.lava_file), horizon=config.horizon)


def main(config: Config) -> dict[str, float | str]:
    prior = cs.circle_prior(config.k)
    setup = setup_world(
        "goal bias", world(config), prior, theta_star_at(prior, config.theta_star_index)
    )
    check = check_goal_bias_world(setup)
    print(f"SPEC §3 requirements {'met' if check.ok else 'NOT met'}: {check}")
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


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--k", type=nonnegative_int, default=72, help="points of the prior circle")
    parser.add_argument("--beta", type=float, default=1.0, help="rationality")
    parser.add_argument("--theta-star-index", type=nonnegative_int, default=None)
    parser.add_argument("--lava", default=None, help="a lava grid file: a fifth world of your own")
    parser.add_argument("--horizon", type=nonnegative_int, default=10, help="with --lava")
    parser.add_argument("--smoke", action="store_true", help="a seconds-long run (K = 24)")
    args = parser.parse_args()
    try:
        cfg = Config(
            k=24 if args.smoke else args.k,
            beta=args.beta,
            theta_star_index=args.theta_star_index,
            lava_file=args.lava,
            horizon=args.horizon,
        )
        main(cfg)
    except (cs.CsMisspecError, OSError) as exc:  # a user mistake: one line, no traceback
        parser.exit(2, f"error: {exc}\n")
