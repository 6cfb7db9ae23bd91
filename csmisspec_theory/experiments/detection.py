"""Can the robot tell that its choice set is wrong? ROC AUC per class and n (SPEC §6.4).

In each paper world, a pool of tuples of each class is drawn (``sample_class_tuples``, the
reproduction's sampler). A *trial* is ``n`` observations of one human: ``n`` tuples of one class
drawn from the pool, each answered by the optimal human (``OptimalHuman``, the pipeline's human
model) from its ``C_H``. Its *correct twin* keeps the same ``C_R``'s with ``C_H = C_R``. The robot
sees only ``(C_R, c)`` and scores each trial two ways:

* ``log BF``: the Bayes factor of "independent availability within ``C_R``, p = p_alt" against
  "exactly ``C_R``" (the paper's assumption), from the evidence ``Σ_k p_k Π_i P(c_i | θ_k)``;
* ``PPC``: ``1 − p`` of the posterior-predictive rank check under ``C_R`` (``rank_check``).

The AUC of "misspecified vs correct" is ``P(score_mis > score_correct)`` (ties count ½) over the
trials of all worlds, for ``n`` in ``--ns``.

    csmisspec experiment detection [--ns 1 2 4 8 16] [--trials 40] [--pool 12] [--p-alt 0.5]
        [--seed 0] [--worlds 0 1 2 3] [--out results/detection] [--no-figures] [--smoke]

Writes ``detection.csv``, ``detection.md`` and ``detection_auc.png`` to ``--out``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.core.sampling import sample_class_tuples
from csmisspec_theory.errors import require
from csmisspec_theory.feedback.demonstration import EVALUATION_TOL
from csmisspec_theory.models import OptimalHuman, log_bayes_factor, rank_check
from csmisspec_theory.models.detection import auc
from csmisspec_theory.models.robust import availability_log_likelihoods
from csmisspec_theory.reproduction import (
    WorldSetup,
    nonnegative_int,
    pair_masks,
    script_parser,
    setup_world,
    write_table,
)
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

CLASSES = ("A1", "A2", "A3", "B2", "B3")
SCORES = ("log BF", "PPC")
SMOKE = {"k": 24, "trials": 6, "pool": 4, "ns": (1, 4), "worlds": (0,), "figures": False}


@dataclass(frozen=True)
class Config:
    """Typed configuration: seed, K, β, θ*, worlds, pool and trial sizes, n, the alternative."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    ns: tuple[int, ...] = (1, 2, 4, 8, 16)
    trials: int = 40
    pool: int = 12
    p_alt: float = 0.5
    out: str = "results/detection"
    figures: bool = True

    def __post_init__(self) -> None:
        if not self.worlds or any(not 0 <= i < len(PAPER_SEEDS) for i in self.worlds):
            raise cs.InvalidArgumentError("--worlds must name paper worlds 0 to 3")
        if not self.ns or min(self.ns) < 1 or self.trials < 1 or self.pool < 1:
            raise cs.InvalidArgumentError("--ns, --trials and --pool must be at least 1")
        if not 0.0 < self.p_alt < 1.0:
            raise cs.InvalidArgumentError(f"--p-alt must lie in (0, 1), got {self.p_alt}")
        if not self.out.strip():
            raise cs.InvalidArgumentError("--out must not be empty")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the sampler's seed (0)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--ns", type=nonnegative_int, nargs="+", help="observations (1 2 4 8 16)")
    p.add_argument("--trials", type=nonnegative_int, help="trials per world, class and n (40)")
    p.add_argument("--pool", type=nonnegative_int, help="tuples per class and world (12)")
    p.add_argument("--p-alt", type=float, help="availability of the alternative (0.5)")
    p.add_argument("--out", help="output folder (results/detection)")
    p.add_argument("--no-figures", dest="figures", action="store_const", const=False)
    return p


def scores(
    config: Config, setup: WorldSetup, robot: np.ndarray, human: np.ndarray
) -> tuple[float, float]:
    """``(log BF, 1 − p)`` of one trial's observations ``(C_R, c)``."""
    u, prior = setup.problem.values, setup.problem.prior
    chosen = OptimalHuman(EVALUATION_TOL).choose(setup.values, robot, human)
    exact = availability_log_likelihoods(u, robot, chosen, 1.0, config.beta)  # the paper's
    robust = availability_log_likelihoods(u, robot, chosen, config.p_alt, config.beta)
    bf = log_bayes_factor(robust, exact, prior)
    return bf, 1.0 - rank_check(u, robot, chosen, prior, config.beta)


def run(config: Config) -> dict[tuple[str, int, str], tuple[list[float], list[float]]]:
    """Scores of misspecified and correct trials per (class, n, score)."""
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    rng = np.random.default_rng(config.seed)
    paper = cs.paper_gridworlds()
    out: dict[tuple[str, int, str], tuple[list[float], list[float]]] = {
        (c, n, s): ([], []) for c in CLASSES for n in config.ns for s in SCORES
    }
    for i in config.worlds:
        setup = setup_world(f"world {i}", paper[i], prior, theta_star)
        pools = sample_class_tuples(setup.values, rng, per_class=config.pool)
        for c in CLASSES:
            r_all, h_all = pair_masks(pools[cs.MisspecificationClass(c)], setup.problem.size)
            for n in config.ns:
                for _ in range(config.trials):
                    pick = rng.integers(r_all.shape[0], size=n)
                    r, h = r_all[pick], h_all[pick]
                    for s, mis, ok in zip(
                        SCORES, scores(config, setup, r, h), scores(config, setup, r, r),
                        strict=True,
                    ):  # fmt: skip
                        out[(c, n, s)][0].append(mis)
                        out[(c, n, s)][1].append(ok)
    return out


def summary(
    config: Config, raw: dict[tuple[str, int, str], tuple[list[float], list[float]]]
) -> list[dict[str, float | str]]:
    """One row per class and n: the AUC of each score, and the share of tied trial pairs.

    A tie (equal log BF of a misspecified trial and its correct twin) comes from identical
    observations (every A-class trial: the optimal human picks the best of ``C_R``) or from the
    prior's symmetry (a two-element ``C_R`` has evidence ½ for either choice).
    """
    rows: list[dict[str, float | str]] = []
    for c in CLASSES:
        for n in config.ns:
            row: dict[str, float | str] = {"class": c, "n": float(n)}
            for s in SCORES:
                mis, ok = raw[(c, n, s)]
                row[f"auc {s}"] = auc(mis, ok)
            mis, ok = raw[(c, n, "log BF")]
            row["tied"] = float(np.mean(np.array(mis) == np.array(ok)))
            rows.append(row)
    return rows


def markdown(config: Config, rows: list[dict[str, float | str]]) -> str:
    """The AUC table."""
    lines = [
        f"# Detection (seed {config.seed}, K = {config.k}, β = {config.beta}, worlds "
        f"{list(config.worlds)}, {config.trials} trials per world, class and n, p_alt = "
        f"{config.p_alt})",
        "",
        "| class | n | AUC log BF | AUC PPC | share of tied twins (log BF) |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        lines.append(f"| {r['class']} | {int(float(r['n']))} | {float(r['auc log BF']):.3f} | "
                     f"{float(r['auc PPC']):.3f} | {float(r['tied']):.3f} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def figure(config: Config, rows: list[dict[str, float | str]], path: Path) -> None:
    """AUC against n per class, one panel per score."""
    require("matplotlib", "figures", "the detection figure")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(SCORES), figsize=(9.0, 3.4), squeeze=False)
    for ax, s in zip(axes[0], SCORES, strict=True):
        for c in CLASSES:
            ys = [float(r[f"auc {s}"]) for r in rows if r["class"] == c]
            ax.plot(list(config.ns), ys, marker="o", label=c)
        ax.axhline(0.5, color="grey", lw=0.8, ls="--")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("observations n")
        ax.set_title(f"AUC ({s})")
        ax.set_ylim(0.0, 1.02)
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(config: Config) -> list[dict[str, float | str]]:
    if config.figures:  # before any work
        require("matplotlib", "figures", "the detection figure (or --no-figures)")
    rows = summary(config, run(config))
    out = Path(config.out)
    text = markdown(config, rows)
    write_table(out, "detection", rows, text)
    if config.figures:
        figure(config, rows, out / "detection_auc.png")
    print(text)
    return rows
