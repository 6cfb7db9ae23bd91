"""Goal bias in the fifth world (paper Sections 4.4 and 6.1; claim C8).

The human only considers demonstrations that end at the goal (C_H); the robot considers the
whole master set (C_R). Prints the class, the entropy change and the regret beside the paper's.

    csmisspec experiment goal-bias [--beta 1.0] [--lava FILE --horizon N] [--sweep] [--smoke]

``--sweep`` also says for which β (0.01 to 3.00 in steps of 0.01, at the configured K) and
which K (3 to 200, at the configured β) the outcome of claim C8 holds.

``--lava`` runs it in a fifth world of your own (``cs.load_lava``; start at the upper left, goal
at the lower right) and says whether that world meets SPEC §3's requirements
(``check_goal_bias_world``).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

import csmisspec_theory as cs
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.reproduction import (
    WorldSetup,
    check_goal_bias_world,
    evaluate_setup,
    goal_bias_tuple,
    nonnegative_int,
    script_parser,
    setup_world,
)
from csmisspec_theory.worlds.gridworld import theta_star_at

BoolArray = npt.NDArray[np.bool_]

SMOKE = {"k": 24}  # the --smoke preset


@dataclass(frozen=True)
class Config:
    """Typed configuration of this experiment (prior size K, rationality β, θ*, the world)."""

    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    lava: str | None = None  # a lava file; None: the package's fifth world
    horizon: int | None = None  # of the world from the lava file (default 10)
    sweep: bool = False  # also sweep β and K

    def __post_init__(self) -> None:
        if self.sweep and self.theta_star_index is not None:
            raise cs.InvalidArgumentError(
                "sweep varies K with its default θ*: drop --theta-star-index"
            )
        if self.horizon is not None and self.lava is None:
            raise cs.InvalidArgumentError(
                "horizon applies to a world of your own: give --lava FILE with it"
            )


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--lava", help="a lava grid file: a fifth world of your own")
    p.add_argument("--horizon", type=nonnegative_int, help="the horizon of that world (10)")
    p.add_argument("--sweep", action="store_true", default=None, help="sweep β and K too")
    return p


def world(config: Config) -> cs.Gridworld:
    """The configuration's fifth world."""
    if config.lava is None:
        return cs.goal_bias_gridworld()
    horizon = 10 if config.horizon is None else config.horizon
    return cs.Gridworld(cs.load_lava(config.lava), horizon=horizon)


SWEEP_BETAS = tuple(round(0.01 * i, 2) for i in range(1, 301))
SWEEP_KS = tuple(range(3, 201))


@dataclass(frozen=True)
class Sweep:
    """Where the outcome of claim C8 (class B2, ΔH < 0, regret > 0) holds."""

    betas: tuple[float, ...]  # the swept β at which it holds
    ks: tuple[int, ...]  # the swept K at which it holds

    def summary(self) -> str:
        """One line per parameter: the range where it holds, and the exceptions inside it."""
        lines = []
        for name, held, swept in (("β", self.betas, SWEEP_BETAS), ("K", self.ks, SWEEP_KS)):
            if not held:
                lines.append(f"{name}: C8 holds nowhere in {swept[0]}..{swept[-1]}")
                continue
            inside = [x for x in swept if held[0] <= x <= held[-1] and x not in held]
            gaps = f", except {', '.join(map(str, inside))}" if inside else ""
            lines.append(f"{name}: C8 holds from {held[0]} to {held[-1]}{gaps}")
        return "\n".join(lines)


def _holds(res: EvaluationBatch) -> bool:
    return bool(
        res.classification.classes()[0] == "B2" and res.entropy_change[0] < 0 and res.regret[0] > 0
    )


def _goal_setup(w: cs.Gridworld, k: int) -> tuple[WorldSetup, cs.Prior, BoolArray, BoolArray]:
    """The goal-bias tuple of ``w`` under the K-point circle prior and its default θ*."""
    prior = cs.circle_prior(k)
    setup = setup_world("goal bias", w, prior, cs.default_theta_star(k))
    return setup, prior, *goal_bias_tuple(setup)


def sweep(config: Config) -> Sweep:
    """Sweep β at the configured K, and K (with its default θ*) at the configured β."""
    if config.theta_star_index is not None:
        raise cs.InvalidArgumentError(
            "--sweep varies K with its default θ*: drop --theta-star-index"
        )
    w = world(config)
    setup, _, robot, human = _goal_setup(w, config.k)
    betas = tuple(
        beta
        for beta in SWEEP_BETAS
        if _holds(evaluate_setup(setup, robot, human, beta, keep_probs=False))
    )
    ks = []
    for k in SWEEP_KS:
        setup, _prior, robot, human = _goal_setup(w, k)
        if _holds(evaluate_setup(setup, robot, human, config.beta, keep_probs=False)):
            ks.append(k)
    return Sweep(betas, tuple(ks))


def main(config: Config) -> dict[str, float | str]:
    prior = cs.circle_prior(config.k)
    setup = setup_world(
        "goal bias", world(config), prior, theta_star_at(prior, config.theta_star_index)
    )
    check = check_goal_bias_world(setup)
    print(
        f"SPEC §3 requirements {'met' if check.ok else 'NOT met'}: start and goal lava-free "
        f"{check.ends_clear}; {check.goal_ending} goal-ending master trajectories, least lava "
        f"{check.min_goal_lava:.3f} (needs ≥ 1); {check.lava_free} lava-free ones elsewhere; "
        f"the best of those beats every goal-ending one by {check.margin:+.4f} (needs > 0)"
    )
    robot, human = goal_bias_tuple(setup)
    res = evaluate_setup(setup, robot, human, config.beta)
    out: dict[str, float | str] = {
        "class": str(res.classification.classes()[0]),
        "entropy_change": float(res.entropy_change[0]),
        "regret": float(res.regret[0]),
    }
    print(f"|C_R| = {int(robot.sum())}, |C_H| = {int(human.sum())}, class {out['class']}")
    print(f"entropy change {out['entropy_change']:+.4f} (paper -0.614)")
    print(f"regret         {out['regret']:+.4f} (paper  0.666)")
    if config.sweep:
        print(sweep(config).summary())
    return out
