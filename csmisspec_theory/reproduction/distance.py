r"""How far our Tables 2–4 and goal-bias row are from the paper's: one documented measure.

For every statistic the paper reports (SPEC §4: Tables 2–4 and the goal-bias row), with ours
``x`` beside the paper's ``p``:

* the **difference** ``x − p``;
* the **ratio** ``x / p`` (undefined, ``NaN``, when ``p = 0``);
* **sign agreement**: ``sign(x) == sign(p)``, with 0 a sign of its own;
* the **standardized difference** ``z = (x − p) / s``, where ``s`` is *the paper's own* standard
  deviation of that class and measure (Table 2's for entropy change, Tables 3–4's for regret).
  The goal-bias row has no spread in the paper: its ΔH is scaled by Table 2's A1 std (0.2265,
  the only ΔH spread the paper reports) and its regret by Table 4's B2 std (0.6395; the
  goal-bias tuple is B2).

The **summary number** is the root mean square of ``z`` over the statistics of a table, and
over all of them: the distance in units of the paper's own spread. ``|z| < 1`` means within one
of the paper's standard deviations. A standard deviation is also compared by its ``z`` (how far
our spread is from the paper's, in the paper's spread).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from csmisspec_theory.reproduction.config import PAPER

__all__ = ["TABLE_TITLES", "Distance", "StatisticDistance", "distance_to_paper"]

TABLE_TITLES: dict[str, str] = {
    "table2_entropy": "Table 2 (ΔH, A1 A2)",
    "table3_regret": "Table 3 (regret, A1 A2)",
    "table4_regret": "Table 4 (regret, A3 B2 B3)",
    "goal_bias": "goal bias (ΔH, regret)",
}
"""The tables the distance covers, with their titles, in report order."""

GOAL_BIAS_SCALE: dict[str, tuple[str, str, str]] = {
    "entropy_change": ("table2_entropy", "A1", "std"),
    "regret": ("table4_regret", "B2", "std"),
}
"""Which of the paper's standard deviations scales each goal-bias quantity."""


@dataclass(frozen=True)
class StatisticDistance:
    """One statistic, ours beside the paper's.

    Attributes:
        table: The table key (:data:`TABLE_TITLES`).
        row: The class (``"A1"`` …) or, for goal bias, the quantity.
        statistic: ``"mean"``, ``"std"``, ``"q1"``, ``"q3"``, ``"max"``, ``"min"`` or
            ``"value"`` (goal bias).
        ours: Our value.
        paper: The paper's value.
        scale: The paper's standard deviation that scales the difference.
    """

    table: str
    row: str
    statistic: str
    ours: float
    paper: float
    scale: float

    @property
    def difference(self) -> float:
        """``ours − paper``."""
        return self.ours - self.paper

    @property
    def ratio(self) -> float:
        """``ours / paper``; ``NaN`` when the paper's value is 0."""
        return self.ours / self.paper if self.paper != 0 else math.nan

    @property
    def signs_agree(self) -> bool:
        """Whether ours and the paper's have the same sign (0 is a sign of its own)."""
        return bool(np.sign(self.ours) == np.sign(self.paper))

    @property
    def z(self) -> float:
        """The standardized difference ``(ours − paper) / scale``."""
        return self.difference / self.scale

    def record(self) -> dict[str, Any]:
        """The statistic as a JSON-able record (``NaN`` stays a float; writers map it)."""
        return {
            "table": self.table,
            "row": self.row,
            "statistic": self.statistic,
            "ours": self.ours,
            "paper": self.paper,
            "difference": self.difference,
            "ratio": self.ratio,
            "signs_agree": self.signs_agree,
            "paper_std": self.scale,
            "z": self.z,
        }


@dataclass(frozen=True)
class Distance:
    """The distance of a run's tables to the paper's.

    Attributes:
        statistics: Every compared statistic, in table order.
        opposite_sign: Table 2's statistics under the opposite convention
            ``ΔH = H(B_R) − H(B_H)`` (the reading that would explain the paper's signs): ours
            negated, so Q1 and Q3 trade places (``q1 → −q3``, ``q3 → −q1``; std unchanged).
    """

    statistics: tuple[StatisticDistance, ...]
    opposite_sign: tuple[StatisticDistance, ...] = ()

    def of_table(self, table: str) -> tuple[StatisticDistance, ...]:
        """The statistics of one table."""
        return tuple(s for s in self.statistics if s.table == table)

    @staticmethod
    def _rms(stats: tuple[StatisticDistance, ...]) -> float:
        return float(np.sqrt(np.mean([s.z**2 for s in stats]))) if stats else math.nan

    @property
    def rms_z(self) -> float:
        """The summary number: the root mean square of ``z`` over every statistic."""
        return self._rms(self.statistics)

    def table_rms_z(self, table: str) -> float:
        """The root mean square of ``z`` over one table's statistics."""
        return self._rms(self.of_table(table))

    @property
    def opposite_sign_rms_z(self) -> float:
        """Table 2's RMS ``z`` under the opposite sign convention (:attr:`opposite_sign`)."""
        return self._rms(self.opposite_sign)

    def summary(self) -> dict[str, Any]:
        """Per table and overall: the RMS of ``z``, the largest ``|z|``, signs that agree."""
        out: dict[str, Any] = {}
        for key in [*TABLE_TITLES, "all"]:
            stats = self.statistics if key == "all" else self.of_table(key)
            if not stats:
                continue
            out[key] = {
                "rms_z": self._rms(stats),
                "max_abs_z": max(abs(s.z) for s in stats),
                "signs_agree": sum(s.signs_agree for s in stats),
                "statistics": len(stats),
            }
        return out

    def record(self, table: str | None = None) -> dict[str, Any]:
        """A JSON-able record: the statistics (of one table, or all) and the summary."""
        stats = self.statistics if table is None else self.of_table(table)
        summary = self.summary()
        return {
            "measure": "z = (ours − paper) / the paper's std of that class and measure; "
            "rms_z: root mean square of z",
            "statistics": [s.record() for s in stats],
            "summary": summary if table is None else summary[table],
            **(
                {"opposite_sign_convention_rms_z": self.opposite_sign_rms_z}
                if table in (None, "table2_entropy") and self.opposite_sign
                else {}
            ),
        }


def distance_to_paper(
    ours: Mapping[str, Mapping[str, Mapping[str, float]]], goal: Mapping[str, float] | None
) -> Distance:
    """Compare our Tables 2–4 and goal-bias row with the paper's (:data:`~.config.PAPER`).

    Args:
        ours: Table key → class → statistic → our value, for ``table2_entropy``,
            ``table3_regret`` and ``table4_regret`` (the statistics the paper reports).
        goal: ``{"entropy_change": …, "regret": …}`` of our goal-bias tuple, or ``None`` to
            compare Tables 2–4 only.

    Returns:
        The :class:`Distance`, statistics in the paper's table order.

    Examples:
        >>> import copy
        >>> tables = copy.deepcopy({k: PAPER[k] for k in list(TABLE_TITLES)[:3]})
        >>> tables["table3_regret"]["A1"]["mean"] = 0.04 + 0.4906
        >>> d = distance_to_paper(tables, PAPER["goal_bias"])
        >>> [round(s.z, 12) for s in d.statistics if s.z != 0]
        [1.0]
        >>> round(d.table_rms_z("table3_regret"), 6)  # one z of 1 among 8 statistics
        0.353553
    """
    stats: list[StatisticDistance] = []
    for table in list(TABLE_TITLES)[:3]:
        for cls, reported in PAPER[table].items():
            scale = float(reported["std"])
            for stat, p in reported.items():
                x = float(ours[table][cls][stat])
                stats.append(StatisticDistance(table, cls, stat, x, float(p), scale))
    for quantity, (table, cls, stat) in GOAL_BIAS_SCALE.items():
        if goal is None:
            break
        scale = float(PAPER[table][cls][stat])
        p = float(PAPER["goal_bias"][quantity])
        stats.append(StatisticDistance("goal_bias", quantity, "value", float(goal[quantity]), p,
                                       scale))  # fmt: skip
    flipped = []
    for cls, reported in PAPER["table2_entropy"].items():
        mine = ours["table2_entropy"][cls]
        negated = {"mean": -mine["mean"], "std": mine["std"], "q1": -mine["q3"],
                   "q3": -mine["q1"]}  # fmt: skip
        for stat, p in reported.items():
            flipped.append(StatisticDistance("table2_entropy", cls, stat, float(negated[stat]),
                                             float(p), float(reported["std"])))  # fmt: skip
    return Distance(tuple(stats), tuple(flipped))
