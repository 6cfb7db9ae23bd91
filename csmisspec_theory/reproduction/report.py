"""The reproduction's reports: ``claims.md``/``claims.json``, ``summary.md``, metadata."""

from __future__ import annotations

import json
import math
import platform
from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.reproduction.claims import Claim
from csmisspec_theory.reproduction.config import ReproductionConfig
from csmisspec_theory.reproduction.formats import format_value, table_cell
from csmisspec_theory.reproduction.setup import WorldSetup
from csmisspec_theory.version import __version__

__all__ = ["claims_json", "claims_markdown", "json_safe", "metadata", "summary_markdown"]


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
        shown = json.dumps(json_safe(_rounded(c.value)), indent=2)
        lines.append("*Value* (6 significant digits; exact in `claims.json`):\n")
        lines.append("```json\n" + shown + "\n```\n")
        if c.parts is not None:
            parts = "; ".join(f"{k}: {format_value(v)}" for k, v in c.parts.items())
            lines.append(f"*Parts:* {parts}\n")
        if c.note is not None:
            lines.append(f"*Note:* {c.note}.\n")
        if c.diagnostic is not None:
            flipped = "; ".join(f"{k}: {format_value(v)}" for k, v in c.diagnostic.items())
            lines.append(
                "*Diagnostic (not the claim):* with the opposite sign convention "
                f"ΔH = H(B_R) − H(B_H): {flipped}\n"
            )
    return "\n".join(lines)


def summary_markdown(
    config: ReproductionConfig, files: dict[str, str], claims: Sequence[Claim]
) -> str:
    """``summary.md``: the configuration, Tables 2–4, goal bias, the exact mode and the claims."""
    held = sum(1 for c in claims if c.holds is True)
    parts = [
        "# Reproduction of *Choice Set Misspecification in Reward Inference*\n",
        f"Configuration: seed {config.seed}, K = {config.k}, β = {config.beta}, "
        f"{config.tuples_per_class} tuples per class and world (paper run), "
        f"{config.samples} tuples per class (large run), A2 mode {config.a2_mode}, "
        f"A3 mode {config.a3_mode}, exact mode n = {config.exact_n}.\n",
        f"Claims that hold: {held} of {len(claims)} (see `claims.md`).\n",
        "## Table 2: entropy change, A1 and A2 (paper run, pooled over worlds)\n",
        files["table2_entropy.md"],
        "## Table 3: regret, A1 and A2 (paper run; the paper's Q1/Q3, printed swapped, are "
        "shown in order)\n",
        files["table3_regret.md"],
        "## Table 4: regret, A3, B2 and B3 (paper run)\n",
        files["table4_regret.md"],
        "## Goal bias (fifth world)\n",
        files["goal_bias.md"],
    ]
    if "exact.md" in files:
        parts += ["## Exact mode: every pair of subsets of the first n master elements\n"]
        parts += [files["exact.md"]]
    parts += ["## Claims\n", files["claims.md"].split("\n\n## ")[0].split("\n", 1)[1]]
    return "\n".join(parts)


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
