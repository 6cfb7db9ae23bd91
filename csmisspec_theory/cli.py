"""The ``csmisspec`` command line.

Every user mistake (a bad option value, an unreadable file, an impossible request) prints one
line ``Error: …`` and exits with a non-zero status; no traceback.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import click

from csmisspec_theory import __version__
from csmisspec_theory.errors import CsMisspecError

F = TypeVar("F", bound=Callable[..., Any])


def _user_errors(func: F) -> F:
    """Turn the package's own errors (user mistakes) into one-line click errors."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except CsMisspecError as exc:
            raise click.ClickException(str(exc)) from None
        except OSError as exc:
            raise click.ClickException(
                f"{exc.strerror or exc}: {exc.filename or ''}".strip()
            ) from None

    return wrapper  # type: ignore[return-value]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="csmisspec")
def main() -> None:
    """Choice-set misspecification in reward inference: classify, infer, reproduce, verify."""


@main.command()
@_user_errors
def demo() -> None:
    """Classify the paper's supermarket example and infer a reward from one choice."""
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    import csmisspec_theory as cs

    console = Console()
    # Features: (tastiness, flashiness); the human values taste, not packaging.
    options = {"cheap, extra peanuts": (1.0, 0.0), "flashy, expensive": (0.3, 1.0)}
    v = {name: 1.0 * f[0] for name, f in options.items()}
    robot = list(options)
    human = ["flashy, expensive"]
    result = cs.classify(robot, human, v)
    console.print(
        f"The human only noticed {human}; the robot assumes {robot}.\n"
        f"Class: [bold]{result.code}[/bold] (relation {result.relation}, optimum "
        f"{result.optimum}); the human chose {result.human_choice!r}."
    )
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    prior = cs.Prior(np.stack([np.cos(angles), np.sin(angles)], axis=1))
    feats = np.array([options[c] for c in robot])
    b_r = cs.posterior(feats, robot.index(result.human_choice), prior, beta=3.0)
    b_h = cs.posterior(feats[[1]], 0, prior, beta=3.0)
    table = Table(title="Beliefs over (w_taste, w_flashy) on the unit circle")
    table.add_column("θ")
    table.add_column("B_H (correct)", justify="right")
    table.add_column("B_R (misspecified)", justify="right")
    for theta, ph, pr in zip(prior.thetas, b_h.probs, b_r.probs, strict=True):
        table.add_row(f"({theta[0]:+.2f}, {theta[1]:+.2f})", f"{ph:.3f}", f"{pr:.3f}")
    console.print(table)
    console.print(
        f"Misspecified mean θ̄_R = {np.round(b_r.mean(), 3).tolist()}: the robot concludes the "
        "human likes flashy packaging.\n"
        f"Entropy change ΔH = H(B_H) − H(B_R) = {cs.entropy_change(b_h, b_r):+.3f} nats."
    )


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
