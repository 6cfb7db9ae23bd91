"""Text formats of result tables (reproduction, sweeps): Markdown and CSV, exact numbers."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["csv_table", "format_value", "markdown_table", "number_text", "table_cell"]


def number_text(x: float | np.floating[Any]) -> str:
    """Exact, deterministic text for a float in CSV files (``repr``; ``nan`` for NaN)."""
    if isinstance(x, float) and math.isnan(x):
        return "nan"
    return repr(float(x)) if isinstance(x, float | np.floating) else str(x)


def format_value(x: Any, digits: int = 4) -> str:
    """A value as Markdown text: 4 decimals (or scientific when tiny), yes/**no**/n/a, — for NaN."""
    if isinstance(x, bool) or x is None:
        return {True: "yes", False: "**no**", None: "n/a"}[x]
    if isinstance(x, int | np.integer):
        return str(int(x))
    if isinstance(x, float | np.floating):
        if math.isnan(x):
            return "—"
        if x == 0:
            return "0"
        return f"{x:.{digits}f}" if abs(x) >= 10 ** (-digits) else f"{x:.2e}"
    return str(x)


def table_cell(x: Any) -> str:
    """A Markdown table cell: formatted, with ``|`` escaped."""
    return format_value(x).replace("|", "\\|")


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A Markdown table (cells formatted by :func:`format_value`)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join(" --- " for _ in headers) + "|"]
    lines += ["| " + " | ".join(table_cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def csv_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """CSV text, floats exact (:func:`number_text`)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(headers)
    # The csv module writes a Python float as its repr, which is number_text's text; numpy
    # scalars are converted (their str is not always their repr).
    for row in rows:
        writer.writerow([number_text(v) if isinstance(v, np.floating) else v for v in row])
    return buf.getvalue()
