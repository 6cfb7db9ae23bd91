"""Randomised choice sets per class in the paper's four worlds (paper Sections 4.2, 5.1, 6).

Draws tuples of each class A1 A2 A3 B2 B3 in each world, evaluates entropy change and regret,
and prints the per-class summary (the paper's Tables 2-4 and Figs. 4-5 come from this run;
``csmisspec reproduce`` writes them all to files).

    csmisspec experiment randomized-classes [--per-class 6] [--seed 0] [--worlds 0 1 2 3]
        [--lava FILE ...] [--a2-mode mirror|independent] [--a3-mode independent|symmetric]
        [--smoke]

``--worlds`` picks among the four paper worlds; ``--lava`` adds worlds of your own from lava
grid files (``cs.load_lava``: ``.npy`` or whitespace-separated text), 20 × 20 or any size, with
the paper's horizon 35, start at the upper left and goal at the lower right.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Literal

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.reproduction import (
    nonnegative_int,
    run_randomized,
    script_parser,
    setup_world,
)
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

SMOKE = {"k": 24, "per_class": 2}  # the --smoke preset


@dataclass(frozen=True)
class Config:
    """Typed configuration of this experiment (seed, K, β, θ*, tuples, worlds, A2/A3 modes)."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    per_class: int = 6
    a2_mode: Literal["mirror", "independent"] = "mirror"
    a3_mode: Literal["independent", "symmetric"] = "independent"
    worlds: tuple[int, ...] = (0, 1, 2, 3)  # indices into cs.paper_gridworlds()
    lava: tuple[str, ...] = ()  # lava files: worlds of your own, horizon 35

    def __post_init__(self) -> None:
        if not self.worlds and not self.lava:
            raise cs.InvalidArgumentError("no world chosen: give --worlds and/or --lava")
        for i in self.worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(
                    f"world indices must be 0 to {len(PAPER_SEEDS) - 1}, got {i}"
                )
        if len(set(self.worlds)) < len(self.worlds) or len(set(self.lava)) < len(self.lava):
            raise cs.InvalidArgumentError("a world is chosen twice; name each world once")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the sampler's seed (0)")
    p.add_argument("--per-class", type=nonnegative_int, help="tuples per class and world (6)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--lava", nargs="*", help="lava grid files: worlds of your own")
    p.add_argument("--a2-mode", choices=["mirror", "independent"], help="(mirror)")
    p.add_argument("--a3-mode", choices=["independent", "symmetric"], help="(independent)")
    return p


def environments(config: Config) -> list[tuple[str, cs.Gridworld]]:
    """The named worlds of a configuration: the chosen paper worlds, then the lava files."""
    paper = cs.paper_gridworlds()
    named = [(f"world {i}", paper[i]) for i in config.worlds]
    named += [(path, cs.Gridworld(cs.load_lava(path), horizon=35)) for path in config.lava]
    return named


def main(config: Config) -> dict[str, dict[str, float]]:
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    setups = [setup_world(name, w, prior, theta_star) for name, w in environments(config)]
    run = run_randomized(
        setups,
        config.beta,
        np.random.default_rng(config.seed),
        per_class=config.per_class,
        a2=config.a2_mode,
        a3=config.a3_mode,
    )
    summary: dict[str, dict[str, float]] = {}
    print(f"{'class':6} {'N':>4} {'mean ΔH':>9} {'median ΔH':>10} {'mean regret':>12}")
    for code in ("A1", "A2", "A3", "B2", "B3"):
        dh = run.pooled("entropy_change", code)
        rg = run.pooled("regret", code)
        summary[code] = {
            "n": float(dh.size),
            "mean_entropy_change": float(dh.mean()),
            "median_entropy_change": float(np.median(dh)),
            "mean_regret": float(rg.mean()),
        }
        print(f"{code:6} {dh.size:4d} {dh.mean():9.4f} {np.median(dh):10.4f} {rg.mean():12.4f}")
    return summary
