"""The reproduction's tables: the paper's Tables 2–4 beside ours, per-class summaries, more."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES
from csmisspec_theory.core.formats import csv_table, markdown_table
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.statistics import summary_stats
from csmisspec_theory.reproduction.config import PAPER, ReproductionConfig
from csmisspec_theory.reproduction.distance import Distance, distance_to_paper
from csmisspec_theory.reproduction.exact import ExactSummary
from csmisspec_theory.reproduction.runs import RandomizedRun

__all__ = ["CLASS_NAMES", "per_sample_rows", "run_distance", "tables"]

CLASS_NAMES = [str(c) for c in PAPER_CLASSES]


def per_sample_rows(run_name: str, run: RandomizedRun) -> tuple[list[str], list[list[Any]]]:
    """The per-sample table of a run: one row per tuple (``samples.csv``)."""
    headers = [
        "run", "world", "tuple_id", "class", "size_r", "size_h", "entropy_change", "regret",
        "human_choice", "robot", "human",
        "mean_h_lava", "mean_h_goal", "mean_h_alive", "mean_r_lava", "mean_r_goal", "mean_r_alive",
    ]  # fmt: skip
    rows: list[list[Any]] = []
    for setup, res, labels in zip(run.setups, run.results, run.labels, strict=True):
        counter: dict[str, int] = {}
        columns = zip(
            res.robot.sum(axis=1).tolist(),
            res.human.sum(axis=1).tolist(),
            res.entropy_change.tolist(),
            res.regret.tolist(),
            res.human_choice.tolist(),
            _members_text(res.robot),
            _members_text(res.human),
            res.mean_h.tolist(),
            res.mean_r.tolist(),
            strict=True,
        )
        for lab, (size_r, size_h, dh, reg, choice, robot, human, mean_h, mean_r) in zip(
            labels, columns, strict=True
        ):
            name = str(lab)
            tid = counter.get(name, 0)
            counter[name] = tid + 1
            rows.append([run_name, setup.name, tid, name, size_r, size_h, dh, reg, choice,
                         robot, human, *mean_h, *mean_r])  # fmt: skip
    return headers, rows


def _members_text(masks: npt.NDArray[np.bool_]) -> list[str]:
    """Each row's members as space-separated master indices ("0 3 4"), one text per mask."""
    cache: dict[bytes, str] = {}
    out = []
    for row in masks:
        key = row.tobytes()
        text = cache.get(key)
        if text is None:
            text = cache[key] = " ".join(str(j) for j in np.flatnonzero(row).tolist())
        out.append(text)
    return out


TABLE_MEASURES = {
    "table2_entropy": "entropy_change",
    "table3_regret": "regret",
    "table4_regret": "regret",
}
"""The measure each of the paper's Tables 2–4 reports."""


def run_distance(paper: RandomizedRun, goal: EvaluationBatch) -> Distance:
    """The distance of the paper run's Tables 2–4 and the goal-bias row to the paper's."""
    ours = {
        key: {c: summary_stats(paper.pooled(attr, c)) for c in PAPER[key]}
        for key, attr in TABLE_MEASURES.items()
    }
    goal_row = {"entropy_change": float(goal.entropy_change[0]), "regret": float(goal.regret[0])}
    return distance_to_paper(ours, goal_row)


def tables(
    config: ReproductionConfig,
    paper: RandomizedRun,
    large: RandomizedRun | None,
    goal: EvaluationBatch,
    exact: Sequence[ExactSummary],
) -> dict[str, str]:
    """Every table file of the reproduction, name → text.

    Tables 2–4 beside the paper's, the per-class summaries, goal bias and the exact mode, each
    in CSV and Markdown.
    """
    files: dict[str, str] = {}

    def side_by_side(key: str, attr: str, codes: Sequence[str], stats: Sequence[str]) -> None:
        headers = ["class"] + [f"{s} (ours)" for s in stats] + [f"{s} (paper)" for s in stats]
        rows = []
        for c in codes:
            ours = summary_stats(paper.pooled(attr, c))
            rows.append([c, *[ours[s] for s in stats], *[PAPER[key][c][s] for s in stats]])
        files[f"{key}.csv"] = csv_table(headers, rows)
        files[f"{key}.md"] = markdown_table(headers, rows)

    side_by_side("table2_entropy", "entropy_change", ["A1", "A2"], ["mean", "std", "q1", "q3"])
    side_by_side("table3_regret", "regret", ["A1", "A2"], ["mean", "std", "q1", "q3"])
    side_by_side("table4_regret", "regret", ["A3", "B2", "B3"], ["mean", "std", "max", "min"])

    stat_names = ["n", "mean", "std", "median", "q1", "q3", "min", "max"]
    headers = ["run", "scope", "measure", "class", *stat_names]
    rows: list[list[Any]] = []
    for run_name, run in (("paper", paper), ("large", large)):
        if run is None:
            continue
        for attr in ("entropy_change", "regret"):
            for c in CLASS_NAMES:
                rows.append(
                    [run_name, "pooled", attr, c, *summary_stats(run.pooled(attr, c)).values()]
                )
                for setup, res in zip(run.setups, run.results, strict=True):
                    st = summary_stats(getattr(res, attr)[res.where(c)])
                    rows.append([run_name, setup.name, attr, c, *st.values()])
                # The paper's formula (Section 4.3): the j-th tuple of each world averaged over
                # the worlds (the j-th tuples of different worlds are unrelated draws).
                per_world = [getattr(r, attr)[r.where(c)] for r in run.results]
                m = min(len(p) for p in per_world)
                avg = np.mean(np.stack([p[:m] for p in per_world]), axis=0)
                rows.append(
                    [
                        run_name,
                        "world-averaged (paper's formula)",
                        attr,
                        c,
                        *summary_stats(avg).values(),
                    ]
                )
    files["classes.csv"] = csv_table(headers, rows)
    files["classes.md"] = markdown_table(headers, rows)

    g_headers = ["quantity", "ours", "paper"]
    g_rows = [
        ["class", str(goal.classification.classes()[0]), "B2"],
        ["entropy change", float(goal.entropy_change[0]), PAPER["goal_bias"]["entropy_change"]],
        ["regret", float(goal.regret[0]), PAPER["goal_bias"]["regret"]],
        ["|C_R|", int(goal.robot[0].sum()), "—"],
        ["|C_H|", int(goal.human[0].sum()), "—"],
    ]
    files["goal_bias.csv"] = csv_table(g_headers, g_rows)
    files["goal_bias.md"] = markdown_table(g_headers, g_rows)

    if exact:
        e_headers = [
            "world", "n", "pairs", "class", "count", "mean entropy change", "mean regret",
            "c_H worst in C_R",
        ]  # fmt: skip
        e_rows = []
        for ex in exact:
            for c in [*CLASS_NAMES, "EXACT"]:
                e_rows.append(
                    [ex.world, ex.n, ex.pairs, c, ex.counts[c], ex.mean_entropy_change[c],
                     ex.mean_regret[c], ex.worst_by_class[c]]
                )  # fmt: skip
        files["exact.csv"] = csv_table(e_headers, e_rows)
        files["exact.md"] = markdown_table(e_headers, e_rows)
    return files


# --------------------------------------------------------------------------------------------
# claims
