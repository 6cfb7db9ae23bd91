"""The paper's findings on the ecosystem's worlds: MiniGrid and gymnasium beside the paper's.

For FrozenLake 8 × 8, CliffWalking, MiniGrid LavaGapS7 and LavaCrossingS9N1 (made tabular by
``csmisspec_theory.worlds.ecosystem``; the ``gym`` extra) and the paper's four worlds, on the
same prior, θ* and seed: the exact mode (every pair of subsets of the first ``--exact-n``
master elements), the randomized classes (up to ``--per-class`` distinct tuples a class) and
claims C1–C9 per world. Writes ``classes.md/csv``, ``claims.md/csv`` and a figure to ``--out``.

    csmisspec experiment ecosystem-worlds [--worlds NAME ...] [--paper-worlds 0 1 2 3]
        [--per-class 6] [--exact-n 8] [--seed 0] [--out results/ecosystem_worlds]
        [--no-figure] [--smoke]

World names are ``gymnasium:ID`` or ``minigrid:NAME``, optionally ``@SEED`` for the layout.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.core.formats import markdown_table
from csmisspec_theory.errors import require
from csmisspec_theory.reproduction import nonnegative_int, script_parser, write_table
from csmisspec_theory.reproduction.ecosystem import (
    CLASSES,
    WorldFindings,
    claim_rows,
    class_rows,
    world_findings,
)
from csmisspec_theory.worlds.ecosystem import ecosystem_world
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at
from csmisspec_theory.worlds.setup import setup_world

WORLDS = (
    "gymnasium:FrozenLake8x8-v1",
    "gymnasium:CliffWalking-v1",
    "minigrid:LavaGapS7",
    "minigrid:LavaCrossingS9N1",
)
SMOKE = {"k": 24, "per_class": 2, "exact_n": 4, "paper_worlds": (0,), "figure": False}


@dataclass(frozen=True)
class Config:
    """Typed configuration (seed, K, β, θ*, tuples, exact n, worlds, output)."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None  # None: the prior point nearest 225° (SPEC §2.4)
    per_class: int = 6
    exact_n: int = 8
    worlds: tuple[str, ...] = WORLDS
    paper_worlds: tuple[int, ...] = (0, 1, 2, 3)
    out: str = "results/ecosystem_worlds"
    figure: bool = True

    def __post_init__(self) -> None:
        if not 1 <= self.exact_n <= 12:
            raise cs.InvalidArgumentError(f"exact_n must be between 1 and 12, got {self.exact_n}")
        for i in self.paper_worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(f"paper world indices are 0 to 3, got {i}")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the sampler's seed, every world (0)")
    p.add_argument("--per-class", type=nonnegative_int, help="random tuples per class (6)")
    p.add_argument("--exact-n", type=nonnegative_int, help="master elements enumerated (8)")
    p.add_argument("--worlds", nargs="*", help="ecosystem world names")
    p.add_argument("--paper-worlds", type=nonnegative_int, nargs="*", help="(0 1 2 3)")
    p.add_argument("--out", help="output folder (results/ecosystem_worlds)")
    p.add_argument("--no-figure", dest="figure", action="store_const", const=False)
    return p


def figure(findings: Sequence[WorldFindings], path: Path) -> None:
    """ΔH and regret of every exact-mode pair, per class, one column of dots a world."""
    require("matplotlib", "figures", "the figure (or pass --no-figure)")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(CLASSES), figsize=(3 * len(CLASSES), 6), sharey="row")
    for col, c in enumerate(CLASSES):
        for row, attr in enumerate(("entropy_change", "regret")):
            ax = axes[row, col]
            for x, w in enumerate(findings):
                y = getattr(w.classes[c], attr)
                ax.plot(np.full(y.size, x), y, ".", alpha=0.4,
                        color="tab:red" if w.kind == "ecosystem" else "tab:blue")  # fmt: skip
            ax.axhline(0.0, color="grey", lw=0.5)
            ax.set_xticks(range(len(findings)), [w.name.split(" (")[0] for w in findings],
                          rotation=90, fontsize=6)  # fmt: skip
            ax.set_title(f"{c}: {'ΔH' if row == 0 else 'regret'}", fontsize=9)
    fig.suptitle("exact mode per world (red: ecosystem, blue: the paper's)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(config: Config) -> list[dict[str, object]]:
    if config.figure:
        require("matplotlib", "figures", "the figure (or pass --no-figure)")  # before any work
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    named: list[tuple[str, str, Any]] = [
        (name, "ecosystem", ecosystem_world(name)) for name in config.worlds
    ]
    paper = cs.paper_gridworlds()
    named += [(f"world {i}", "paper", paper[i]) for i in config.paper_worlds]
    findings = [
        world_findings(
            setup_world(name, world, prior, theta_star),
            kind,
            beta=config.beta,
            exact_n=config.exact_n,
            per_class=config.per_class,
            rng=np.random.default_rng(config.seed),
        )
        for name, kind, world in named
    ]
    out = Path(config.out)
    classes, claims = class_rows(findings), claim_rows(findings)
    write_table(out, "classes", classes, markdown_table(list(classes[0]),
                [list(r.values()) for r in classes]))  # fmt: skip
    text = markdown_table(list(claims[0]), [list(r.values()) for r in claims])
    write_table(out, "claims", claims, text)
    if config.figure:
        figure(findings, out / "ecosystem_worlds.png")
    verdicts = {w.name: "".join(str(r["verdict"])[0] for r in claims if r["world"] == w.name)
                for w in findings}  # fmt: skip
    for name, v in verdicts.items():
        print(f"{name:45} C1–C9: {v}   (h holds, f fails, n n/a)")
    return claims
