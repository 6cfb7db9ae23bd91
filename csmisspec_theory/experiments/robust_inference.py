"""Choice-set-robust inference and CVaR planning on the reproduction's tuples (SPEC §6.4).

Draws the paper run's tuples exactly as ``csmisspec reproduce`` does (``run_randomized`` with
``default_rng(seed)``, the paper's first draw, so the same seed gives the same tuples) and
evaluates every tuple through the pipeline (``evaluate``) in four arms:

* ``paper``: the robot assumes ``C_R`` (``BoltzmannRobot``), the world's planner;
* ``robust p``: independent availability with a fixed ``p`` (``AvailabilityRobot``);
* ``robust marginal``: a grid prior over ``p``, marginalised (``MarginalAvailabilityRobot``);
* ``robust + CVaR``: the marginal robot planning with ``CVaRPlanner`` over the master set;
* ``paper + CVaR``: the paper's robot with the CVaR planner (the planner's effect alone).

``B_H`` is always the paper's correct belief (``reference_model=BoltzmannRobot(β)``). Regret is
``θ*·φ(ξ*(θ̄_H)) − θ*·φ(plan_R)`` with the *paper's* ``ξ*(θ̄_H)`` in every arm (the world
planner on ``B_H``), so the arms are compared against one reference; for the mean-planner arms
it is the pipeline's own ``regret``.

    csmisspec experiment robust-inference [--p 0.9] [--p-grid 0.5 0.7 0.9 1]
        [--alpha 0.25] [--lam 0.5] [--per-class 6] [--seed 0] [--worlds 0 1 2 3]
        [--out results/robust_inference] [--no-figures] [--smoke]

Writes ``robust_inference.csv`` and ``robust_inference.md`` (per class and arm: N, mean, max,
P(regret > 1)) and ``robust_regret_cdf.png`` (the regret CDF per class) to ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.core.measures import BeliefPlanner
from csmisspec_theory.core.pipeline import RobotModel, evaluate
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.errors import require
from csmisspec_theory.feedback.demonstration import EVALUATION_TOL
from csmisspec_theory.models import (
    AvailabilityRobot,
    BoltzmannRobot,
    CVaRPlanner,
    MarginalAvailabilityRobot,
    OptimalHuman,
)
from csmisspec_theory.reproduction import (
    WorldSetup,
    nonnegative_int,
    pair_masks,
    run_randomized,
    script_parser,
    setup_world,
    write_table,
)
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

CLASSES = ("A1", "A2", "A3", "B2", "B3")
ARMS = ("paper", "robust p", "robust marginal", "robust + CVaR", "paper + CVaR")
SMOKE = {"k": 24, "per_class": 2, "worlds": (0, 1), "figures": False}


@dataclass(frozen=True)
class Config:
    """Typed configuration: the reproduction's seed, K, β, θ*, tuples; the arms' parameters."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None
    per_class: int = 6  # the reproduction's tuples_per_class
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    p: float = 0.9
    p_grid: tuple[float, ...] = (0.5, 0.7, 0.9, 1.0)
    alpha: float = 0.25
    lam: float = 0.5
    out: str = "results/robust_inference"
    figures: bool = True

    def __post_init__(self) -> None:
        if not self.worlds:
            raise cs.InvalidArgumentError("no world chosen: give --worlds")
        for i in self.worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(f"world indices must be 0 to 3, got {i}")
        if not self.out.strip():
            raise cs.InvalidArgumentError("--out must not be empty")
        if self.per_class < 1:
            raise cs.InvalidArgumentError(f"--per-class must be at least 1, got {self.per_class}")
        # The models and the planner check p, the grid, α and λ when built.
        _arms(self, None)


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the reproduction's seed (0)")
    p.add_argument("--per-class", type=nonnegative_int, help="tuples per class and world (6)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--p", type=float, help="availability of the fixed-p arm (0.9)")
    p.add_argument("--p-grid", type=float, nargs="+", help="the p prior's grid (0.5 0.7 0.9 1)")
    p.add_argument("--alpha", type=float, help="CVaR tail fraction α (0.25)")
    p.add_argument("--lam", type=float, help="weight λ of the mean in the CVaR arm (0.5)")
    p.add_argument("--out", help="output folder (results/robust_inference)")
    p.add_argument("--no-figures", dest="figures", action="store_const", const=False)
    return p


def _arms(
    config: Config, setup: WorldSetup | None
) -> dict[str, tuple[RobotModel, BeliefPlanner | None]]:
    """Each arm's robot model and planner (``None``: the world's planner)."""
    fixed = AvailabilityRobot(config.p, config.beta)
    marginal = MarginalAvailabilityRobot(config.p_grid, beta=config.beta)
    cvar = None
    if setup is None:
        CVaRPlanner([[0.0]], alpha=config.alpha, lam=config.lam)  # validates α and λ
    else:
        cvar = CVaRPlanner(setup.features, alpha=config.alpha, lam=config.lam, plans=setup.master)
    return {
        "paper": (BoltzmannRobot(config.beta), None),
        "robust p": (fixed, None),
        "robust marginal": (marginal, None),
        "robust + CVaR": (marginal, cvar),
        "paper + CVaR": (BoltzmannRobot(config.beta), cvar),
    }


def run(config: Config) -> dict[str, dict[str, np.ndarray]]:
    """Regret of every tuple per arm and class, pooled over the worlds in order."""
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    paper = cs.paper_gridworlds()
    setups = [setup_world(f"world {i}", paper[i], prior, theta_star) for i in config.worlds]
    drawn = run_randomized(setups, config.beta, np.random.default_rng(config.seed),
                           per_class=config.per_class, keep_probs=False)  # fmt: skip
    regrets: dict[str, dict[str, list[np.ndarray]]] = {a: {c: [] for c in CLASSES} for a in ARMS}
    for setup, pairs, reference in zip(setups, drawn.pairs, drawn.results, strict=True):
        r, h = pair_masks([p for m in pairs for p in pairs[m]], setup.problem.size)
        batches: dict[str, EvaluationBatch] = {}
        for arm, (model, planner) in _arms(config, setup).items():
            problem = setup.problem if planner is None else dataclasses.replace(
                setup.problem, planner=planner)  # fmt: skip
            batches[arm] = evaluate(problem, r, h, human_model=OptimalHuman(EVALUATION_TOL),
                                    robot_model=model,
                                    reference_model=BoltzmannRobot(config.beta),
                                    tol=EVALUATION_TOL, keep_probs=False)  # fmt: skip
        base = batches["paper"]
        if not np.array_equal(base.regret, reference.regret):  # the same pipeline, two routes
            raise AssertionError("the paper arm differs from run_randomized's evaluation")
        for arm, batch in batches.items():
            regret = base.return_h - batch.return_r  # one reference: the paper's ξ*(θ̄_H)
            for c in CLASSES:
                regrets[arm][c].append(regret[batch.where(c)])
    return {a: {c: np.concatenate(v) for c, v in per.items()} for a, per in regrets.items()}


def summary(regrets: dict[str, dict[str, np.ndarray]]) -> list[dict[str, float | str]]:
    """Per class and arm: N, mean, max and P(regret > 1)."""
    rows: list[dict[str, float | str]] = []
    for c in CLASSES:
        for arm in ARMS:
            x = regrets[arm][c]
            rows.append({"class": c, "arm": arm, "n": float(x.size),
                         "mean_regret": float(x.mean()), "max_regret": float(x.max()),
                         "p_regret_gt_1": float(np.mean(x > 1.0))})  # fmt: skip
    return rows


def markdown(config: Config, rows: list[dict[str, float | str]]) -> str:
    """The table, one block per class."""
    lines = [
        f"# Robust inference (seed {config.seed}, K = {config.k}, β = {config.beta}, "
        f"{config.per_class} tuples per class and world, worlds {list(config.worlds)})",
        "",
        f"Arms: p = {config.p}; p grid {list(config.p_grid)} (uniform); CVaR α = "
        f"{config.alpha}, λ = {config.lam} over the master set. Regret against the paper's "
        "ξ*(θ̄_H).",
        "",
        "| class | arm | N | mean regret | max regret | P(regret > 1) |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        lines.append(f"| {r['class']} | {r['arm']} | {int(float(r['n']))} | "
                     f"{float(r['mean_regret']):.4f} | {float(r['max_regret']):.4f} | "
                     f"{float(r['p_regret_gt_1']):.3f} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def cdf_figure(regrets: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    """The empirical regret CDF per class, one line per arm."""
    require("matplotlib", "figures", "the regret CDF figure")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(CLASSES), figsize=(3.4 * len(CLASSES), 3.2), squeeze=False)
    for ax, c in zip(axes[0], CLASSES, strict=True):
        for arm in ARMS:
            x = np.sort(regrets[arm][c])
            ax.step(x, np.arange(1, x.size + 1) / x.size, where="post", label=arm)
        ax.set_title(c)
        ax.set_xlabel("regret")
    axes[0, 0].set_ylabel("fraction of tuples ≤ regret")
    axes[0, -1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(config: Config) -> list[dict[str, float | str]]:
    if config.figures:  # before any work
        require("matplotlib", "figures", "the regret CDF figure (or --no-figures)")
    regrets = run(config)
    rows = summary(regrets)
    out = Path(config.out)
    text = markdown(config, rows)
    write_table(out, "robust_inference", rows, text)
    if config.figures:
        cdf_figure(regrets, out / "robust_regret_cdf.png")
    print(text)
    return rows
