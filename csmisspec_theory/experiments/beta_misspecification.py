"""β-misspecification: a Boltzmann human with β_H, a robot that assumes β_R (SPEC §6.3).

Draws the paper's randomised tuples (classes A1 A2 A3 B2 B3, classified with the optimal human)
in the four paper worlds and evaluates each with exact expectations over the noisy human's
choice (``expected_evaluation``: conditioned on c ∈ C_R, detection probability beside it), for
every (β_R, β_H) on a grid. The robot uses β_R on both sides (``B_H`` and ``B_R``), so the
measures isolate the choice-set misspecification under a misjudged rationality. β_R = β_H = 1 is
the baseline row/column on the same tuples; β_H = inf, β_R = 1 is the paper's setting.

    csmisspec experiment beta-misspecification [--beta-r 0.1 0.3 1 3 10]
        [--beta-h 0.1 0.3 1 3 10 inf] [--per-class 6] [--seed 0] [--worlds 0 1 2 3]
        [--out results/beta_misspecification] [--smoke]

Writes ``beta_grid.csv`` (one row per class, β_R and β_H), ``beta_grid.md`` (per class, the
β_R × β_H tables of mean ΔH, mean regret, and the detection probability) and
``beta_heatmap.png`` to ``--out``.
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
from csmisspec_theory.models import BoltzmannHuman, BoltzmannRobot
from csmisspec_theory.models.expectation import expected_evaluation
from csmisspec_theory.reproduction import (
    WorldSetup,
    nonnegative_int,
    pair_masks,
    script_parser,
    setup_world,
    write_table,
)
from csmisspec_theory.validation import check_beta
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

CLASSES = ("A1", "A2", "A3", "B2", "B3")
SMOKE = {"k": 24, "per_class": 1, "worlds": (0,), "beta_r": (1.0, 3.0), "beta_h": (1.0, math.inf)}


@dataclass(frozen=True)
class Config:
    """Typed configuration: seed, K, θ*, tuples per class and world, worlds, the β grids, out."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0  # the baseline β (both sides); always on both grids
    theta_star_index: int | None = None
    per_class: int = 6
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    beta_r: tuple[float, ...] = (0.1, 0.3, 1.0, 3.0, 10.0)
    beta_h: tuple[float, ...] = (0.1, 0.3, 1.0, 3.0, 10.0, math.inf)
    out: str = "results/beta_misspecification"

    def __post_init__(self) -> None:
        if not self.worlds:
            raise cs.InvalidArgumentError("no world chosen: give --worlds")
        for i in self.worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(f"world indices must be 0 to 3, got {i}")
        if not self.out.strip():
            raise cs.InvalidArgumentError("--out must not be empty")
        base = check_beta(self.beta)
        if math.isinf(base):
            raise cs.InvalidArgumentError("the baseline beta must be finite (the robot's β_R)")
        for name in ("beta_r", "beta_h"):
            grid = {check_beta(b, name) for b in getattr(self, name)} | {base}
            object.__setattr__(self, name, tuple(sorted(grid)))
        if any(math.isinf(b) for b in self.beta_r):
            raise cs.InvalidArgumentError("beta_r must be finite: the robot's likelihood needs it")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the sampler's seed (0)")
    p.add_argument("--per-class", type=nonnegative_int, help="tuples per class and world (6)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--beta-r", type=float, nargs="+", help="the robot's β grid")
    p.add_argument("--beta-h", type=float, nargs="+", help="the human's β grid (inf allowed)")
    p.add_argument("--out", help="output folder (results/beta_misspecification)")
    return p


def draw(config: Config) -> list[tuple[WorldSetup, list[str], np.ndarray, np.ndarray]]:
    """Per world: the setup, the class label of each tuple, and the (robot, human) masks."""
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    rng = np.random.default_rng(config.seed)
    paper = cs.paper_gridworlds()
    out = []
    for i in config.worlds:
        setup = setup_world(f"world {i}", paper[i], prior, theta_star)
        pairs = sample_class_tuples(setup.values, rng, per_class=config.per_class)
        labels = [str(c) for c, ps in pairs.items() for _ in ps]
        r, h = pair_masks([p for ps in pairs.values() for p in ps], setup.problem.size)
        out.append((setup, labels, r, h))
    return out


def grid(config: Config) -> list[dict[str, float | str]]:
    """One summary row per (class, β_R, β_H), pooled over worlds (tuple means of expectations)."""
    drawn = draw(config)
    rows: list[dict[str, float | str]] = []
    for beta_r in config.beta_r:
        for beta_h in config.beta_h:
            parts: dict[str, list[np.ndarray]] = {c: [] for c in CLASSES}
            for setup, labels, r, h in drawn:
                e = expected_evaluation(setup.problem, r, h, human_model=BoltzmannHuman(beta_h),
                                        robot_model=BoltzmannRobot(beta_r))  # fmt: skip
                lab = np.array(labels)
                for c in CLASSES:
                    m = lab == c
                    parts[c].append(np.stack([e.entropy_change[m], e.regret[m], e.detection[m]]))
            for c in CLASSES:
                x = np.concatenate(parts[c], axis=1)
                rows.append(
                    {
                        "class": c,
                        "beta_r": beta_r,
                        "beta_h": beta_h,
                        "n": float(x.shape[1]),
                        "mean_entropy_change": float(x[0].mean()),
                        "median_entropy_change": float(np.median(x[0])),
                        "mean_regret": float(x[1].mean()),
                        "max_regret": float(x[1].max()),
                        "mean_detection": float(x[2].mean()),
                    }
                )
    return rows


def _fmt(b: float) -> str:
    return "∞" if math.isinf(b) else f"{b:g}"


def markdown(config: Config, rows: list[dict[str, float | str]]) -> str:
    """Per class: β_R × β_H tables of mean ΔH and mean regret, and the detection row."""
    at = {(r["class"], r["beta_r"], r["beta_h"]): r for r in rows}
    head = "| β_R \\ β_H | " + " | ".join(_fmt(b) for b in config.beta_h) + " |"
    rule = "|---" * (len(config.beta_h) + 1) + "|"
    lines = [
        "# β-misspecification (exact expectations over the human's choice)",
        "",
        f"Tuples per class and world: {config.per_class}; worlds {list(config.worlds)}; "
        f"K = {config.k}; seed {config.seed}. Baseline β_R = β_H = {_fmt(config.beta)}; "
        "β_H = ∞ with β_R = 1 is the paper's setting.",
    ]
    for c in CLASSES:
        for key, title in (("mean_entropy_change", "mean E[ΔH | c ∈ C_R]"),
                           ("mean_regret", "mean E[regret | c ∈ C_R]")):  # fmt: skip
            lines += ["", f"## {c}: {title}", "", head, rule]
            for br in config.beta_r:
                cells = " | ".join(f"{at[(c, br, bh)][key]:.4f}" for bh in config.beta_h)
                lines.append(f"| {_fmt(br)} | {cells} |")
        det = " | ".join(
            f"{at[(c, config.beta_r[0], bh)]['mean_detection']:.4f}" for bh in config.beta_h
        )
        lines += ["", f"{c}: mean detection probability P(c ∉ C_R) by β_H: {det}"]
    return "\n".join(lines) + "\n"


def heatmap(config: Config, rows: list[dict[str, float | str]], path: Path) -> None:
    """Classes × {mean ΔH, mean regret} heat-maps over β_R (rows) × β_H (columns)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    at = {(r["class"], r["beta_r"], r["beta_h"]): r for r in rows}
    fig, axes = plt.subplots(2, len(CLASSES), figsize=(3.2 * len(CLASSES), 6.0), squeeze=False)
    for j, c in enumerate(CLASSES):
        for i, (key, title) in enumerate(
            (("mean_entropy_change", "ΔH"), ("mean_regret", "regret"))
        ):
            z = np.array([[float(at[(c, br, bh)][key]) for bh in config.beta_h]
                          for br in config.beta_r])  # fmt: skip
            ax = axes[i, j]
            lim = max(float(np.abs(z).max()), 1e-12)
            ax.imshow(z, cmap="RdBu_r", vmin=-lim, vmax=lim, origin="lower", aspect="auto")
            for (a, b), val in np.ndenumerate(z):
                ax.text(b, a, f"{val:.2f}", ha="center", va="center", fontsize=7)
            ax.set_xticks(range(len(config.beta_h)), [_fmt(b) for b in config.beta_h])
            ax.set_yticks(range(len(config.beta_r)), [_fmt(b) for b in config.beta_r])
            ax.set_title(f"{c}: mean {title}")
            ax.set_xlabel("β_H")
            ax.set_ylabel("β_R")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(config: Config) -> list[dict[str, float | str]]:
    require("matplotlib", "figures", "the heat-map")  # before any work
    rows = grid(config)
    out = Path(config.out)
    text = markdown(config, rows)
    write_table(out, "beta_grid", rows, text)
    heatmap(config, rows, out / "beta_heatmap.png")
    print(text)
    return rows
