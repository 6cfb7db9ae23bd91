"""Repeated feedback: how the posterior's mass on θ* evolves with n observations (SPEC §6.3).

For each class (A1 A2 A3 B2 B3), a pool of tuples of that class is drawn in the paper's four
worlds; a *sequence* is n tuples drawn from the pool (several worlds, several comparisons) with
the human's choice in each. The robot updates on its assumed sets C_R (misspecified), the
reference on the human's sets C_H (correct), both by ``posterior_sequence``; planning and
regret go through the pipeline's ``measure`` in the first tuple's world. The human is the
optimal human (``--beta-h inf``, the paper's) or a Boltzmann human sampled with the seed
(a detected choice, c ∉ C_R, is redrawn: the robot learns only from choices it can explain).

    csmisspec experiment repeated-feedback [--n 16] [--sequences 20] [--per-class 6]
        [--beta-h inf] [--seed 0] [--worlds 0 1 2 3] [--out results/repeated_feedback] [--smoke]

Writes ``repeated.csv`` (per class and n: mean mass on θ*, correct and misspecified, mean
regret), ``repeated.md`` and ``repeated.png`` (mass on θ* against n per class) to ``--out``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.core.sampling import sample_class_tuples
from csmisspec_theory.errors import require
from csmisspec_theory.models import BoltzmannHuman
from csmisspec_theory.models.repeated import FeedbackStep, sequence_measures
from csmisspec_theory.reproduction import (
    nonnegative_int,
    pair_masks,
    script_parser,
    setup_world,
    write_table,
)
from csmisspec_theory.validation import check_beta
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

CLASSES = ("A1", "A2", "A3", "B2", "B3")
SMOKE = {"k": 24, "n": 4, "sequences": 2, "per_class": 1, "worlds": (0,)}


@dataclass(frozen=True)
class Config:
    """Typed configuration of the repeated-feedback experiment."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None
    n: int = 16
    sequences: int = 20
    per_class: int = 6
    beta_h: float = math.inf
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    out: str = "results/repeated_feedback"

    def __post_init__(self) -> None:
        if not self.worlds:
            raise cs.InvalidArgumentError("no world chosen: give --worlds")
        for i in self.worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(f"world indices must be 0 to 3, got {i}")
        if self.n < 1 or self.sequences < 1 or self.per_class < 1:
            raise cs.InvalidArgumentError("n, sequences and per_class must be at least 1")
        check_beta(self.beta_h, "beta_h")
        if not self.out.strip():
            raise cs.InvalidArgumentError("--out must not be empty")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the seed (0)")
    p.add_argument("--n", type=nonnegative_int, help="observations per sequence (16)")
    p.add_argument("--sequences", type=nonnegative_int, help="sequences per class (20)")
    p.add_argument("--per-class", type=nonnegative_int, help="pool tuples per class, world (6)")
    p.add_argument("--beta-h", type=float, help="the human's β (inf: the optimal human)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--out", help="output folder (results/repeated_feedback)")
    return p


def run(config: Config) -> list[dict[str, float | str]]:
    """Per class and n: mean mass on θ* (correct, misspecified) and mean regret."""
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    star = int(np.flatnonzero((prior.thetas == theta_star).all(axis=1))[0])
    rng = np.random.default_rng(config.seed)
    human = BoltzmannHuman(config.beta_h)
    paper = cs.paper_gridworlds()
    pool: dict[str, list[tuple[cs.ChoiceProblem, np.ndarray, np.ndarray]]] = {}
    for i in config.worlds:
        s = setup_world(f"world {i}", paper[i], prior, theta_star)
        for code, pairs in sample_class_tuples(s.values, rng, per_class=config.per_class).items():
            r, h = pair_masks(pairs, s.problem.size)
            pool.setdefault(str(code), []).extend((s.problem, r[j], h[j]) for j in range(len(r)))
    rows: list[dict[str, float | str]] = []
    for c in CLASSES:
        mass_h = np.zeros((config.sequences, config.n))
        mass_r = np.zeros_like(mass_h)
        regret = np.zeros_like(mass_h)
        for q in range(config.sequences):
            steps = []
            for j in rng.integers(0, len(pool[c]), config.n):
                problem, r, h = pool[c][int(j)]
                while True:  # a detected choice teaches the robot nothing: draw again
                    choice = int(human.sample(problem.true_values, r[None], h[None], rng)[0])
                    if r[choice]:
                        break
                steps.append(FeedbackStep(problem, r, h, choice))
            batch = sequence_measures(steps, prior, config.beta)
            mass_h[q] = batch.probs_h[:, star]
            mass_r[q] = batch.probs_r[:, star]
            regret[q] = batch.regret
        for n in range(config.n):
            rows.append(
                {
                    "class": c,
                    "n": float(n + 1),
                    "mass_correct": float(mass_h[:, n].mean()),
                    "mass_misspecified": float(mass_r[:, n].mean()),
                    "mean_regret": float(regret[:, n].mean()),
                    "max_regret": float(regret[:, n].max()),
                }
            )
    return rows


def markdown(config: Config, rows: list[dict[str, float | str]]) -> str:
    shown = sorted({1, 2, 4, 8, 16, config.n} & set(range(1, config.n + 1)))
    lines = [
        "# Repeated feedback: mass on θ* against n",
        "",
        f"Worlds {list(config.worlds)}, K = {config.k}, β_R = {config.beta:g}, β_H = "
        f"{config.beta_h:g}, {config.sequences} sequences per class, seed {config.seed}.",
        "",
        "| class | n | mass on θ* (correct C_H) | mass on θ* (assumed C_R) | mean regret |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        if int(float(r["n"])) in shown:
            lines.append(
                f"| {r['class']} | {int(float(r['n']))} | {float(r['mass_correct']):.4f} | "
                f"{float(r['mass_misspecified']):.4f} | {float(r['mean_regret']):.4f} |"
            )
    return "\n".join(lines) + "\n"


def figure(config: Config, rows: list[dict[str, float | str]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(CLASSES), figsize=(3.2 * len(CLASSES), 3.4), sharey=True)
    for ax, c in zip(axes, CLASSES, strict=True):
        sel = [r for r in rows if r["class"] == c]
        n = [float(r["n"]) for r in sel]
        ax.plot(n, [float(r["mass_correct"]) for r in sel], "o-", label="correct C_H")
        ax.plot(n, [float(r["mass_misspecified"]) for r in sel], "s--", label="assumed C_R")
        ax.set_title(c)
        ax.set_xlabel("observations n")
        ax.set_xscale("log", base=2)
    axes[0].set_ylabel("posterior mass on θ*")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(config: Config) -> list[dict[str, float | str]]:
    require("matplotlib", "figures", "the figure")  # before any work
    rows = run(config)
    out = Path(config.out)
    text = markdown(config, rows)
    write_table(out, "repeated", rows, text)
    figure(config, rows, out / "repeated.png")
    print(text)
    return rows
