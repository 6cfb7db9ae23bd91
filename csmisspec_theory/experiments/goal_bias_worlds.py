"""How special is the goal-bias world? A scan of the lava generator's seeds (claim C8).

For each seed, the world is ``cs.seeded_gridworld(seed, (size, size), horizon=horizon)``, the
recipe of ``goal_bias_gridworld``, whose seed a search like this one chose. The scan counts the
worlds that meet SPEC §3's goal-bias requirements (``check_goal_bias_world``) and, among them,
those that show claim C8 as SPEC states it (``ΔH < 0`` and regret ``> 0``), and those that
show it with the opposite sign of ``ΔH`` (``ΔH > 0`` and regret ``> 0``: the paper's outcome
under the sign reading that explains claim C4). It prints the seeds of both kinds and the C8
seed with the most negative ``ΔH``.

    csmisspec experiment goal-bias-worlds [--seeds 1000] [--size 10] [--horizon 10] [--smoke]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import csmisspec_theory as cs
from csmisspec_theory.reproduction import (
    check_goal_bias_world,
    evaluate_setup,
    goal_bias_tuple,
    nonnegative_int,
    script_parser,
    setup_world,
)
from csmisspec_theory.worlds.gridworld import theta_star_at

SMOKE = {"first_seed": 270, "seeds": 10}  # the --smoke preset: around the packaged world's seed
MAX_SIZE = 40  # the scan solves one master set per seed; larger grids belong to a cluster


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

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise cs.InvalidArgumentError(f"seeds must be at least 1, got {self.seeds}")
        if not 2 <= self.size <= MAX_SIZE:
            raise cs.InvalidArgumentError(f"size must be 2 to {MAX_SIZE}, got {self.size}")


@dataclass(frozen=True)
class Scan:
    """The scan's counts and the seeds whose goal-bias tuple has regret > 0."""

    scanned: int
    valid: int
    regret_positive: int
    entropy_negative: int
    c8: tuple[tuple[int, float, float], ...]  # (seed, ΔH, regret) with ΔH < 0, in seed order
    opposite_sign: tuple[tuple[int, float, float], ...]  # the same with ΔH > 0

    @property
    def most_negative(self) -> int | None:
        """The C8 seed with the most negative ΔH (first on ties), or None."""
        return min(self.c8, key=lambda row: row[1])[0] if self.c8 else None


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--first-seed", type=nonnegative_int, help="the first seed scanned (0)")
    p.add_argument("--seeds", type=nonnegative_int, help="how many seeds (1000)")
    p.add_argument("--size", type=nonnegative_int, help=f"grid side, 2 to {MAX_SIZE} (10)")
    p.add_argument("--horizon", type=nonnegative_int, help="(10)")
    return p


def main(config: Config) -> Scan:
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    valid = regret_positive = entropy_negative = 0
    c8: list[tuple[int, float, float]] = []
    opposite: list[tuple[int, float, float]] = []
    for seed in range(config.first_seed, config.first_seed + config.seeds):
        world = cs.seeded_gridworld(seed, (config.size, config.size), horizon=config.horizon)
        setup = setup_world(f"seed {seed}", world, prior, theta_star)
        if not check_goal_bias_world(setup).ok:
            continue
        valid += 1
        robot, human = goal_bias_tuple(setup)
        res = evaluate_setup(setup, robot, human, config.beta, keep_probs=False)
        dh, rg = float(res.entropy_change[0]), float(res.regret[0])
        regret_positive += rg > 0
        entropy_negative += dh < 0
        if rg > 0 and dh != 0:
            (c8 if dh < 0 else opposite).append((seed, dh, rg))
    scan = Scan(config.seeds, valid, regret_positive, entropy_negative, tuple(c8), tuple(opposite))
    last = config.first_seed + config.seeds - 1
    print(f"seeds {config.first_seed}-{last}: {scan.valid} worlds meet SPEC §3's requirements")
    print(f"  regret > 0 in {scan.regret_positive}, ΔH < 0 in {scan.entropy_negative}")
    for label, rows in (("ΔH < 0 (claim C8)", scan.c8), ("ΔH > 0", scan.opposite_sign)):
        print(f"  regret > 0 and {label}: {len(rows)}")
        for seed, dh, rg in rows:
            print(f"    seed {seed:>6}  ΔH {dh:+.4f}  regret {rg:+.4f}")
    print(f"the C8 seed with the most negative ΔH: {scan.most_negative}")
    return scan
