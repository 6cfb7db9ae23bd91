"""The reproduction's configuration, the paper's reported numbers and the run's result record.

:class:`ReproductionConfig` is the one home of every option's default and help text: the
command line (``csmisspec reproduce``) derives its options from the fields' metadata.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Literal

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.validation import check_beta, is_real
from csmisspec_theory.worlds.gridworld.prior import DEFAULT_K, DEFAULT_W_GOAL

__all__ = ["MAX_REPRODUCE_K", "PAPER", "ReproductionConfig", "ReproductionResult", "option"]

MAX_REPRODUCE_K = 20_000
"""The largest prior size K the reproduction accepts (the sweeps' ``MAX_SWEEP_K`` too): its
master sets and posteriors grow with K, and K = 10**6 ran for many minutes (issue 25)."""


def option(
    default: Any, help: str, *, minimum: int | None = None, maximum: int | None = None
) -> Any:
    """A configuration field with its command-line help and integer bounds (field metadata)."""
    return field(default=default, metadata={"help": help, "min": minimum, "max": maximum})


PAPER: dict[str, Any] = {
    "table2_entropy": {
        "A1": {"mean": 0.256, "std": 0.2265, "q1": 0.1153, "q3": 0.4153},
        "A2": {"mean": -0.256, "std": 0.2265, "q1": -0.4153, "q3": -0.1153},
    },
    # Printed with Q1 and Q3 swapped (Q1 > Q3 is impossible); shown here in the right order.
    "table3_regret": {
        "A1": {"mean": 0.04, "std": 0.4906, "q1": 0.0, "q3": 0.1664},
        "A2": {"mean": -0.04, "std": 0.4906, "q1": -0.1664, "q3": 0.0},
    },
    "table4_regret": {
        "A3": {"mean": -0.001, "std": 0.5964, "max": 1.1689, "min": -1.1058},
        "B2": {"mean": 0.228, "std": 0.6395, "max": 1.6358, "min": -0.9973},
        "B3": {"mean": 2.059, "std": 6.3767, "max": 24.7252, "min": -0.9973},
    },
    "goal_bias": {"entropy_change": -0.614, "regret": 0.666},
}
"""The paper's reported numbers (SPEC §4)."""


@dataclass(frozen=True)
class ReproductionConfig:
    """Configuration of a reproduction run.

    Attributes:
        seed: Seed of the one random generator of the run.
        k: Prior grid size ``K`` (points on the circle).
        w_goal: The prior's fixed goal weight.
        theta_star_index: Index of ``θ*`` in the prior; ``None``: nearest 225° (SPEC §2.4).
        beta: Rationality ``β``.
        tuples_per_class: Tuples of each class per world in the paper run (paper: 6).
        samples: Tuples of each class in the large run, spread evenly over the worlds (the
            default 10,000 decides C4–C6; at 1,000, C6's bootstrap interval still straddles
            0); 0 skips the large run.
        a2_mode: ``"mirror"``: A2 tuples are the swaps of the A1 tuples (the paper's
            setting); ``"independent"``: drawn on their own.
        a3_mode: How the A3 tuples of the tables and of C4–C6 are drawn: ``"independent"``
            (default) or ``"symmetric"`` (swap-closed halves, which forces a zero median
            ΔH and mean regret). Claim C9 always uses its own swap-closed A3 draw.
        exact_n: Master elements enumerated in the exact mode (≤ 12; capped by each master
            set's size); 0 skips it.
        bootstrap: Bootstrap resamples for confidence intervals.
        figures: Whether to draw the figures.
    """

    seed: int = option(0, "Seed of the run's one random generator.", minimum=0)
    k: int = option(DEFAULT_K, "Points of the prior circle K.", minimum=2, maximum=MAX_REPRODUCE_K)
    w_goal: float = option(DEFAULT_W_GOAL, "The prior's fixed goal weight.")
    theta_star_index: int | None = option(
        None, "Index of θ* in the prior circle (default: the point nearest 225°).", minimum=0
    )
    beta: float = option(1.0, "Rationality β (inf: the argmax limit).")
    tuples_per_class: int = option(
        6,
        "Tuples of each class per world in the paper run (the paper: 6).",
        minimum=1,
        maximum=10**4,
    )
    samples: int = option(
        10000,
        "Tuples of each class in the large run that decides C4–C6 (0: skip).",
        minimum=0,
        maximum=10**6,
    )
    a2_mode: Literal["mirror", "independent"] = option(
        "mirror", "A2 tuples as the swaps of the A1 tuples (the paper) or drawn apart."
    )
    a3_mode: Literal["independent", "symmetric"] = option(
        "independent",
        "A3 tuples of the tables drawn freely, or in swap-closed halves (C9 always is).",
    )
    exact_n: int = option(
        8, "Master elements enumerated exhaustively per world (0: skip).", minimum=0, maximum=12
    )
    bootstrap: int = option(
        2000, "Bootstrap resamples for confidence intervals.", minimum=100, maximum=10**6
    )
    figures: bool = option(True, "Draw the figures (--no-figures skips them).")

    def __post_init__(self) -> None:
        def whole(name: str, lo: int, hi: int | None = None) -> None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise InvalidArgumentError(f"{name} must be an integer, got {value!r}")
            if value < lo or (hi is not None and value > hi):
                bound = f"between {lo} and {hi}" if hi is not None else f"at least {lo}"
                raise InvalidArgumentError(f"{name} must be {bound}, got {value}")

        if isinstance(self.k, int) and not isinstance(self.k, bool) and self.k > MAX_REPRODUCE_K:
            raise InvalidArgumentError(
                f"K = {self.k:,} prior points: the reproduction plans every world's master set "
                f"over K parameters and computes every tuple's posterior over K points (tens of "
                f"thousands of tuples), minutes per thousand points; the limit is "
                f"K = {MAX_REPRODUCE_K:,} (MAX_REPRODUCE_K, as a sweep's)"
            )
        for f in dataclasses.fields(self):
            if f.metadata.get("min") is not None and getattr(self, f.name) is not None:
                whole(f.name, f.metadata["min"], f.metadata["max"])
        if self.theta_star_index is not None:
            whole("theta_star_index", 0, self.k - 1)
        check_beta(self.beta)
        if not is_real(self.w_goal) or not math.isfinite(float(self.w_goal)):
            raise InvalidArgumentError(f"w_goal must be a finite number, got {self.w_goal!r}")
        if self.a2_mode not in ("mirror", "independent"):
            raise InvalidArgumentError(
                f"a2_mode must be 'mirror' or 'independent', got {self.a2_mode!r}"
            )
        if self.a3_mode not in ("independent", "symmetric"):
            raise InvalidArgumentError(
                f"a3_mode must be 'independent' or 'symmetric', got {self.a3_mode!r}"
            )
        if self.a3_mode == "symmetric" and self.tuples_per_class % 2:
            raise InvalidArgumentError(
                "a3_mode='symmetric' draws A3 tuples with their swaps, so tuples_per_class "
                f"must be even, got {self.tuples_per_class}"
            )

    @classmethod
    def smoke(cls, seed: int = 0) -> ReproductionConfig:
        """A seconds-long configuration that exercises every output (for tests and CI)."""
        return cls(seed=seed, k=24, samples=40, exact_n=6, bootstrap=200)


@dataclass
class ReproductionResult:
    """What :func:`reproduce` computed (the files hold the same numbers).

    Attributes:
        config: The configuration.
        claims: Claim id → decision record (``holds``, ``statistic``, ``n``, ``value`` …), as
            written to ``claims.json``.
        files: Names of the files written, relative to the output folder.
        timings: Seconds per stage.
    """

    config: ReproductionConfig
    claims: dict[str, dict[str, Any]]
    files: list[str]
    timings: dict[str, float] = field(default_factory=dict)
