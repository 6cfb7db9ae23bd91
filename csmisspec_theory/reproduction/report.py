"""The reproduction's reports: ``claims.md``/``claims.json``, ``summary.md``, metadata."""

from __future__ import annotations

import json
import math
import platform
from collections.abc import Sequence
from dataclasses import asdict, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.formats import (
    csv_table,
    format_value,
    markdown_table,
    table_cell,
)
from csmisspec_theory.reproduction.claims import Claim
from csmisspec_theory.reproduction.config import PAPER, ReproductionConfig
from csmisspec_theory.reproduction.distance import TABLE_TITLES, Distance
from csmisspec_theory.reproduction.setup import WorldSetup
from csmisspec_theory.version import __version__

__all__ = [
    "claims_json",
    "claims_markdown",
    "distance_csv",
    "distance_markdown",
    "json_safe",
    "metadata",
    "summary_markdown",
    "with_distance",
]


def json_safe(x: Any) -> Any:
    """Plain JSON values: NaN and infinities become null (strict JSON has no NaN)."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def claims_json(claims: Sequence[Claim]) -> str:
    """``claims.json``: each claim's record by id, strict JSON (NaN and infinities as null)."""
    records = {c.id: c.record() for c in claims}
    return json.dumps(json_safe(records), indent=2, sort_keys=True, allow_nan=False) + "\n"


def _rounded(x: Any) -> Any:
    """Floats to 6 significant digits, for reading (``claims.json`` keeps the exact values)."""
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_rounded(v) for v in x]
    if isinstance(x, float | np.floating) and math.isfinite(x):
        return float(f"{float(x):.6g}")
    return x


def claims_markdown(claims: Sequence[Claim]) -> str:
    """``claims.md``: a status table of every claim, then each claim's statistic and value.

    The values are shown to 6 significant digits (an exact 0.0 stays 0.0); ``claims.json``
    holds them exactly.
    """
    lines = [
        "# Claims C1–C9: status\n",
        "| id | claim | kind | holds | n |",
        "| --- | --- | --- | --- | --- |",
    ]
    for c in claims:
        n = c.n if not isinstance(c.n, dict) else ", ".join(f"{k}: {v}" for k, v in c.n.items())
        lines.append(
            f"| {c.id} | {table_cell(c.statement)} | {c.kind} | {format_value(c.holds)} | "
            f"{table_cell(n)} |"
        )
    lines.append("")
    for c in claims:
        lines.append(f"## {c.id}: {c.statement}\n")
        lines.append(f"*Statistic:* {c.statistic}.\n")
        why = "" if c.holds else f" ({c.why})"
        lines.append(f"*Holds:* {format_value(c.holds)}{why}.\n")
        shown = json.dumps(json_safe(_rounded(c.value)), indent=2, ensure_ascii=False)
        lines.append("*Value* (6 significant digits; exact in `claims.json`):\n")
        lines.append("```json\n" + shown + "\n```\n")
        if c.parts is not None:
            parts = "; ".join(f"{k}: {format_value(v)}" for k, v in c.parts.items())
            lines.append(f"*Parts:* {parts}\n")
        if c.note is not None:
            lines.append(f"*Note:* {c.note}.\n")
        if c.diagnostic is not None:
            # Plain words, never the verdicts' bold **no**: a diagnostic is not the claim.
            flipped = "; ".join(
                f"{k}: {'would hold' if v else 'would not hold'}" for k, v in c.diagnostic.items()
            )
            lines.append(
                "*Diagnostic (not the claim):* with the opposite sign convention "
                f"ΔH = H(B_R) − H(B_H): {flipped}\n"
            )
    return "\n".join(lines)


REPRODUCTION_PAGE = "../docs/reproduction/index.md"
"""The documentation's Reproduction page, relative to the default output folder ``results/``
(the docs hook rewrites these links into anchors when it embeds the summary)."""

DEFINITIONS = (
    "**How to read these tables.** For a tuple ⟨C_R, C_H⟩ the human picks its best choice c_H "
    "from C_H; the robot infers the correct belief B_H from c_H and C_H and the misspecified "
    "belief B_R from c_H and C_R. **Entropy change** ΔH = H(B_H) − H(B_R), in nats: positive "
    "when the misspecified robot is *more* confident than it should be, negative when less. "
    "**Regret** = r_θ*(ξ*(θ̄_H)) − r_θ*(ξ*(θ̄_R)): the true return of the plan for the correct "
    "belief's mean parameters minus that of the plan for the misspecified one's. Positive "
    "regret: misspecification cost reward; **negative regret: the misspecified robot did "
    "better than the reference** (both plan for a mean θ, and neither is the true optimum). "
    "Zero: the two beliefs plan the same trajectory."
)


def _deviation_notes(distance: Distance) -> dict[str, str]:
    """One or two generated sentences per table on where ours departs from the paper's."""
    by = {(s.table, s.row, s.statistic): s for s in distance.statistics}
    link = f"[Reproduction page]({REPRODUCTION_PAGE}#the-sensitivity-study)"
    notes: dict[str, str] = {}
    located = [s for s in distance.of_table("table2_entropy") if s.statistic != "std"]
    agree = sum(s.signs_agree for s in located)
    a1 = by[("table2_entropy", "A1", "mean")]
    notes["table2_entropy"] = (
        f"**Deviation: the signs.** {agree} of the {len(located)} means and quartiles have the "
        f"paper's sign (A1 mean ΔH {a1.ours:+.3f} here, {a1.paper:+.3f} in the paper). The "
        "paper's signs are those of the opposite difference H(B_R) − H(B_H): read that way, "
        f"this table is {distance.opposite_sign_rms_z:.2f} of the paper's std from the paper's "
        f"(RMS z; {distance.table_rms_z('table2_entropy'):.2f} as measured). We keep SPEC's "
        f"definition; the {link} tests that reading in every setting studied."
    )
    for table in ("table3_regret", "table4_regret"):
        stds = [s for s in distance.of_table(table) if s.statistic == "std"]
        ratios = ", ".join(f"{s.row} {s.ours / s.paper:.1f}×" for s in stds)
        mean = max(distance.of_table(table), key=lambda s: abs(s.z) if s.statistic == "mean"
                   else -1.0)  # fmt: skip
        notes[table] = (
            "**Deviation: the size.** The std of our regret is "
            f"{ratios} the paper's; {mean.row}'s mean regret is {mean.ours:.3f} against "
            f"{mean.paper:.3f} ({mean.z:+.1f} of the paper's std). Why (our lava maps, master "
            f"sets, θ*, horizon …) is measured on the {link}."
        )
    return notes


def distance_markdown(distance: Distance) -> str:
    """The distance table (``distance.md``): per statistic, then the summary per table."""
    headers = ["table", "row", "statistic", "ours", "paper", "ours − paper", "ours / paper",
               "same sign", "z"]  # fmt: skip
    rows = [
        [TABLE_TITLES[s.table], s.row, s.statistic, s.ours, s.paper, s.difference, s.ratio,
         "yes" if s.signs_agree else "no", s.z]
        for s in distance.statistics
    ]  # fmt: skip
    summary = distance.summary()
    s_rows = [
        [TABLE_TITLES.get(k, "all of them"), v["statistics"], v["signs_agree"], v["rms_z"],
         v["max_abs_z"]]
        for k, v in summary.items()
    ]  # fmt: skip
    return (
        markdown_table(headers, rows)
        + "\n"
        + markdown_table(["tables", "statistics", "same sign", "RMS z", "max |z|"], s_rows)
    )


def distance_csv(distance: Distance) -> str:
    """The distance table as CSV (exact floats; ``ratio`` is ``nan`` where the paper's is 0)."""
    headers = ["table", "row", "statistic", "ours", "paper", "difference", "ratio",
               "signs_agree", "paper_std", "z"]  # fmt: skip
    return csv_table(headers, [list(s.record().values()) for s in distance.statistics])


def summary_markdown(
    config: ReproductionConfig,
    files: dict[str, str],
    claims: Sequence[Claim],
    distance: Distance | None = None,
) -> str:
    """``summary.md``: definitions, Tables 2–4, goal bias, the distance, exact mode, claims.

    With ``distance``, each of Tables 2–4 is followed by a generated note on how ours departs
    from the paper's, and a section gives the distance (:mod:`~.distance`).
    """
    held = sum(1 for c in claims if c.holds is True)
    notes = _deviation_notes(distance) if distance is not None else {}

    def table(key: str) -> list[str]:
        return [files[f"{key}.md"]] + ([notes[key] + "\n"] if key in notes else [])

    parts = [
        "# Reproduction of *Choice Set Misspecification in Reward Inference*\n",
        f"Configuration: seed {config.seed}, K = {config.k}, β = {config.beta}, "
        f"{config.tuples_per_class} tuples per class and world (paper run), "
        f"{config.samples} tuples per class (large run), A2 mode {config.a2_mode}, "
        f"A3 mode {config.a3_mode}, exact mode n = {config.exact_n}.\n",
        f"Claims that hold: {held} of {len(claims)} (see `claims.md`).\n",
        DEFINITIONS + "\n",
        "## Table 2: entropy change, A1 and A2 (paper run, pooled over worlds)\n",
        *table("table2_entropy"),
        "## Table 3: regret, A1 and A2 (paper run; the paper's Q1/Q3, printed swapped, are "
        "shown in order)\n",
        *table("table3_regret"),
        "## Table 4: regret, A3, B2 and B3 (paper run)\n",
        *table("table4_regret"),
        "## Goal bias (fifth world)\n",
        files["goal_bias.md"],
    ]
    if distance is not None:
        overall = distance.summary()["all"]
        parts += [
            "## Distance to the paper\n",
            "Per statistic: ours − paper, ours / paper, whether the signs agree, and "
            "z = (ours − paper) / s, s the paper's own std of that class and measure (Table 2's "
            "A1 std for the goal-bias ΔH, Table 4's B2 std for its regret). Summary: the root "
            f"mean square of z. Over all {overall['statistics']} statistics RMS z = "
            f"{overall['rms_z']:.2f} (max |z| {overall['max_abs_z']:.2f}); "
            f"{overall['signs_agree']} signs agree.\n",
            distance_markdown(distance),
        ]
    if "exact.md" in files:
        parts += ["## Exact mode: every pair of subsets of the first n master elements\n"]
        parts += [files["exact.md"]]
    parts += ["## Claims\n", files["claims.md"].split("\n\n## ")[0].split("\n", 1)[1]]
    return "\n".join(parts)


def with_distance(claims: Sequence[Claim], distance: Distance) -> list[Claim]:
    """The claims, those that quote a paper table carrying that table's distance in ``paper``.

    C1 quotes Table 2, C2 Table 3, C6 Table 4 and C8 the goal-bias row; their ``paper`` record
    becomes ``{"reported": …, "distance": …}`` (the statistics, the table's summary and the
    overall RMS z). The verdicts are unchanged.
    """
    tables = {"C1": "table2_entropy", "C2": "table3_regret", "C6": "table4_regret",
              "C8": "goal_bias"}  # fmt: skip
    overall = distance.summary()["all"]
    out = []
    for c in claims:
        if c.id in tables:
            record = distance.record(tables[c.id])
            record["all_tables"] = overall
            c = replace(c, paper={"reported": PAPER[tables[c.id]], "distance": record})
        out.append(c)
    return out


def metadata(
    config: ReproductionConfig,
    theta_star: npt.NDArray[np.float64],
    setups: Sequence[WorldSetup],
    goal_setup: WorldSetup,
    timings: dict[str, float],
) -> dict[str, Any]:
    """``metadata.json``: package and library versions, configuration, worlds, timings.

    Strict JSON: a non-finite number (``beta = inf``) is written as its string, ``"inf"``.
    """
    return {
        "package": "csmisspec-theory",
        "version": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "config": {
            k: (v if not isinstance(v, float) or math.isfinite(v) else str(v))
            for k, v in asdict(config).items()
        },
        "theta_star": theta_star.tolist(),
        "worlds": [
            {
                "name": s.name,
                "shape": list(s.world.shape),
                "horizon": s.world.horizon,
                "start": list(s.world.start),
                "goal": list(s.world.goal),
                "master_set_size": len(s.master),
            }
            for s in [*setups, goal_setup]
        ],
        "timings_seconds": {k: round(v, 4) for k, v in timings.items()},
    }
