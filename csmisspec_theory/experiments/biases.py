"""Bias models as choice-set generators in the paper's four worlds (SPEC §6.3).

For each bias, the human's set C_H comes from the bias and the robot assumes the whole master
set C_R = C_M (the paper's goal-bias setting, Section 4.4, applied to every bias). The human is
the paper's optimal human; tuples go through the pipeline (``evaluate``). Per bias: the class
frequencies it induces (DETECTABLE and EXACT included) and the mean/max ΔH and regret of the
non-detectable tuples.

Biases: goal termination (the paper's); myopia with planning horizons h (receding horizon;
C_R is then the master set and C_H the myopic trajectories, on a master list extended by them);
limited attention (the m options with the least lava, and the m shortest); satisficing in a
uniformly random order with the threshold at the median master value; independent availability
with p_i = p. The random biases are sampled ``--draws`` times per world (an empty draw of
availability is no observation and is skipped).

    csmisspec experiment biases [--draws 40] [--seed 0] [--worlds 0 1 2 3] [--horizons 5 10 20]
        [--attention 3] [--availability 0.5] [--out results/biases] [--smoke]

Writes ``biases.csv``, ``biases.md`` and ``biases.png`` (stacked class frequencies) to ``--out``.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.core.pipeline import ChoiceProblem
from csmisspec_theory.errors import require
from csmisspec_theory.feedback.demonstration import (
    EVALUATION_TOL,
    demonstration_problem,
    evaluate_paper_setting,
)
from csmisspec_theory.models.biases import (
    IndependentAvailability,
    RandomOrderSatisficing,
    goal_termination,
    limited_attention,
    myopia,
)
from csmisspec_theory.reproduction import (
    nonnegative_int,
    script_parser,
    setup_world,
    write_table,
)
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS, theta_star_at

CLASSES = ("A1", "A2", "A3", "B2", "B3", "EXACT", "DETECTABLE")
SMOKE = {"k": 24, "draws": 3, "worlds": (0,), "horizons": (5,)}


@dataclass(frozen=True)
class Config:
    """Typed configuration of the bias experiment."""

    seed: int = 0
    k: int = 72
    beta: float = 1.0
    theta_star_index: int | None = None
    worlds: tuple[int, ...] = (0, 1, 2, 3)
    draws: int = 40
    horizons: tuple[int, ...] = (5, 10, 20)
    attention: int = 3
    availability: float = 0.5
    out: str = "results/biases"

    def __post_init__(self) -> None:
        if not self.worlds:
            raise cs.InvalidArgumentError("no world chosen: give --worlds")
        for i in self.worlds:
            if not 0 <= i < len(PAPER_SEEDS):
                raise cs.InvalidArgumentError(f"world indices must be 0 to 3, got {i}")
        if self.draws < 1 or self.attention < 1 or any(h < 1 for h in self.horizons):
            raise cs.InvalidArgumentError("draws, attention and horizons must be at least 1")
        if not 0.0 < self.availability <= 1.0:
            raise cs.InvalidArgumentError(
                f"availability must be in (0, 1], got {self.availability}"
            )
        if not self.out.strip():
            raise cs.InvalidArgumentError("--out must not be empty")


def parser() -> argparse.ArgumentParser:
    """The script's options."""
    p = script_parser(__doc__.split("\n")[0])
    p.add_argument("--seed", type=nonnegative_int, help="the sampler's seed (0)")
    p.add_argument("--worlds", type=nonnegative_int, nargs="*", help="paper worlds (0 1 2 3)")
    p.add_argument("--draws", type=nonnegative_int, help="draws of each random bias (40)")
    p.add_argument("--horizons", type=nonnegative_int, nargs="+", help="myopic horizons")
    p.add_argument("--attention", type=nonnegative_int, help="options attended to (3)")
    p.add_argument("--availability", type=float, help="availability p_i (0.5)")
    p.add_argument("--out", help="output folder (results/biases)")
    return p


Batch = tuple[str, ChoiceProblem, np.ndarray, np.ndarray]


def tuples(config: Config) -> Iterator[Batch]:
    """``(bias, problem, robot masks, human masks)`` for every bias and world."""
    prior = cs.circle_prior(config.k)
    theta_star = theta_star_at(prior, config.theta_star_index)
    paper = cs.paper_gridworlds()
    rng = np.random.default_rng(config.seed)
    for i in config.worlds:
        s = setup_world(f"world {i}", paper[i], prior, theta_star)
        n = s.problem.size
        full = np.ones((1, n), dtype=bool)

        def one(mask: np.ndarray, full: np.ndarray = full) -> tuple[np.ndarray, np.ndarray]:
            return full, mask[None, :]

        yield ("goal termination", s.problem, *one(goal_termination(s.master)))
        for h in config.horizons:
            elements, r, hm = myopia(s.world, s.master, prior, h)
            problem = demonstration_problem(s.world, elements, prior, theta_star)
            yield (f"myopia h={h}", problem, r[None, :], hm[None, :])
        m = config.attention
        yield (f"attention: {m} least lava", s.problem,
               *one(limited_attention(s.master, m, "lava", most=False)))  # fmt: skip
        yield (f"attention: {m} shortest", s.problem,
               *one(limited_attention(s.master, m, "alive", most=False)))  # fmt: skip
        sat = RandomOrderSatisficing(s.values, float(np.median(s.values)))
        hs = np.array([sat.sample(rng) for _ in range(config.draws)])
        yield ("satisficing (random order)", s.problem, np.ones_like(hs), hs)
        avail = IndependentAvailability(np.full(n, config.availability))
        hs = np.array([avail.sample(rng) for _ in range(config.draws)])
        hs = hs[hs.any(axis=1)]  # an empty set is no observation
        if len(hs):
            yield (f"availability p={config.availability:g}", s.problem, np.ones_like(hs), hs)


def summarise(config: Config) -> list[dict[str, float | str]]:
    """Per bias (pooled over worlds): class frequencies and ΔH / regret of evaluable tuples."""
    pooled: dict[str, dict[str, list[np.ndarray]]] = {}
    for bias, problem, r, h in tuples(config):
        cls = cs.classify_masks(problem.true_values, r, h, tol=EVALUATION_TOL)
        codes = np.array([str(c) for c in cls.classes()])
        ok = codes != "DETECTABLE"
        dh = rg = np.zeros(0)
        if ok.any():
            batch = evaluate_paper_setting(problem, r[ok], h[ok], config.beta, keep_probs=False)
            dh, rg = batch.entropy_change, batch.regret
        slot = pooled.setdefault(bias, {"codes": [], "dh": [], "rg": []})
        slot["codes"].append(codes)
        slot["dh"].append(dh)
        slot["rg"].append(rg)
    rows: list[dict[str, float | str]] = []
    for bias, slot in pooled.items():
        codes = np.concatenate(slot["codes"])
        dh, rg = np.concatenate(slot["dh"]), np.concatenate(slot["rg"])
        row: dict[str, float | str] = {"bias": bias, "tuples": float(codes.size)}
        for c in CLASSES:
            row[f"share_{c}"] = float((codes == c).mean())
        row["evaluable"] = float(dh.size)
        row["mean_entropy_change"] = float(dh.mean()) if dh.size else float("nan")
        row["mean_regret"] = float(rg.mean()) if rg.size else float("nan")
        row["max_regret"] = float(rg.max()) if rg.size else float("nan")
        rows.append(row)
    return rows


def markdown(config: Config, rows: list[dict[str, float | str]]) -> str:
    head = "| bias | N | " + " | ".join(CLASSES) + " | mean ΔH | mean regret | max regret |"
    lines = [
        "# Bias models: class frequencies and measures",
        "",
        f"Worlds {list(config.worlds)}, K = {config.k}, β = {config.beta:g}, seed {config.seed}, "
        f"{config.draws} draws per random bias and world. C_R = the master set; the optimal "
        "human; ΔH and regret over the non-DETECTABLE tuples.",
        "",
        head,
        "|---" * (len(CLASSES) + 5) + "|",
    ]
    for r in rows:
        shares = " | ".join(f"{float(r[f'share_{c}']):.2f}" for c in CLASSES)
        lines.append(
            f"| {r['bias']} | {int(float(r['tuples']))} | {shares} | "
            f"{float(r['mean_entropy_change']):.4f} | {float(r['mean_regret']):.4f} | "
            f"{float(r['max_regret']):.4f} |"
        )
    return "\n".join(lines) + "\n"


def figure(rows: list[dict[str, float | str]], path: Path) -> None:
    """Stacked bars of the class frequencies per bias."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.5))
    names = [str(r["bias"]) for r in rows]
    bottom = np.zeros(len(rows))
    for c in CLASSES:
        share = np.array([float(r[f"share_{c}"]) for r in rows])
        ax.bar(names, share, bottom=bottom, label=c)
        bottom += share
    ax.set_ylabel("share of tuples")
    ax.set_title("Class frequencies induced by each bias (C_R = master set)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.tick_params(axis="x", labelrotation=30)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(config: Config) -> list[dict[str, float | str]]:
    require("matplotlib", "figures", "the class-frequency figure")  # before any work
    rows = summarise(config)
    out = Path(config.out)
    text = markdown(config, rows)
    write_table(out, "biases", rows, text)
    figure(rows, out / "biases.png")
    print(text)
    return rows
