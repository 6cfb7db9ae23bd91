"""How special is the goal-bias world? A scan of the lava generator's seeds (claim C8).

For each seed, the world is ``generate_lava`` on a square grid with its default options, start
and goal lava-free (as ``goal_bias_gridworld``, whose seed this scan chose). The scan counts the
worlds that meet SPEC §3's goal-bias requirements (``check_goal_bias_world``) and, among them,
those that show the paper's outcome: ``ΔH < 0`` and regret ``> 0`` (claim C8). It prints every
such seed and the one with the most negative ``ΔH``.

    python experiments/goal_bias_worlds.py [--seeds 1000] [--size 10] [--horizon 10] [--smoke]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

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
    """Typed configuration of this experiment (seeds, world size, horizon, K, β, θ*)."""

    first_seed: int = 0
    seeds: int = 1000
    size: int = 10
    horizon: int = 10
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)


@dataclass(frozen=True)
class Scan:
    """The scan's counts and the seeds that show the paper's outcome."""

    scanned: int
    valid: int
    regret_positive: int
    entropy_negative: int
    c8: list[tuple[int, float, float]]  # (seed, ΔH, regret), in seed order

    @property
    def most_negative(self) -> int | None:
        """The C8 seed with the most negative ΔH (first on ties), or None."""
        return min(self.c8, key=lambda row: row[1])[0] if self.c8 else None


def world_at(seed: int, size: int, horizon: int) -> cs.Gridworld:
    """The scanned world of one seed."""
    corner = (size - 1, size - 1)
    lava = cs.generate_lava((size, size), rng=np.random.default_rng(seed), clear=[(0, 0), corner])
    return cs.Gridworld(lava, horizon=horizon)


def main(config: Config) -> Scan:
    if config.size < 2:
        raise cs.InvalidArgumentError(f"size must be at least 2, got {config.size}")
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    valid = regret_positive = entropy_negative = 0
    c8: list[tuple[int, float, float]] = []
    for seed in range(config.first_seed, config.first_seed + config.seeds):
        world = world_at(seed, config.size, config.horizon)
        setup = setup_world(f"seed {seed}", world, prior, theta_star)
        if not check_goal_bias_world(setup).ok:
            continue
        valid += 1
        robot, human = goal_bias_tuple(setup)
        res = evaluate_setup(setup, robot, human, prior, config.beta, keep_probs=False)
        dh, rg = float(res.entropy_change[0]), float(res.regret[0])
        regret_positive += rg > 0
        entropy_negative += dh < 0
        if dh < 0 and rg > 0:
            c8.append((seed, dh, rg))
    scan = Scan(config.seeds, valid, regret_positive, entropy_negative, c8)
    last = config.first_seed + config.seeds - 1
    print(f"seeds {config.first_seed}-{last}: {scan.valid} worlds meet SPEC §3's requirements")
    print(f"  regret > 0 in {scan.regret_positive}, ΔH < 0 in {scan.entropy_negative}")
    print(f"  both (claim C8) in {len(scan.c8)}:")
    for seed, dh, rg in scan.c8:
        print(f"    seed {seed:>6}  ΔH {dh:+.4f}  regret {rg:+.4f}")
    print(f"most negative ΔH: seed {scan.most_negative}")
    return scan


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--first-seed", type=nonnegative_int, default=0)
    parser.add_argument("--seeds", type=nonnegative_int, default=1000, help="how many seeds")
    parser.add_argument("--size", type=nonnegative_int, default=10, help="grid side")
    parser.add_argument("--horizon", type=nonnegative_int, default=10)
    parser.add_argument("--k", type=nonnegative_int, default=72, help="points of the prior circle")
    parser.add_argument("--beta", type=float, default=1.0, help="rationality")
    parser.add_argument("--theta-star-index", type=nonnegative_int, default=None)
    parser.add_argument("--smoke", action="store_true", help="a seconds-long run (seeds 270-279)")
    args = parser.parse_args()
    try:
        cfg = Config(
            first_seed=270 if args.smoke else args.first_seed,
            seeds=10 if args.smoke else args.seeds,
            size=args.size,
            horizon=args.horizon,
            k=args.k,
            beta=args.beta,
            theta_star_index=args.theta_star_index,
        )
        main(cfg)
    except cs.CsMisspecError as exc:  # a user mistake: one line, no traceback
        parser.exit(2, f"error: {exc}\n")
