"""The ``csmisspec`` command line.

Every user mistake (a bad option value, an unreadable file, an impossible request) prints one
line ``Error: …`` and exits with a non-zero status; no traceback.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from csmisspec_theory import __version__
from csmisspec_theory.errors import CsMisspecError, describe_os_error

F = TypeVar("F", bound=Callable[..., Any])


def _user_errors(func: F) -> F:
    """Turn the package's own errors (user mistakes) into one-line click errors."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except CsMisspecError as exc:
            raise click.ClickException(str(exc)) from None
        except BrokenPipeError:  # the reader went away (e.g. `| head`): nothing to report
            sys.stderr.close()
            raise SystemExit(0) from None
        except OSError as exc:
            raise click.ClickException(describe_os_error(exc)) from None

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


@main.command()
@click.option(
    "--out",
    "out",
    type=click.Path(file_okay=False),
    default="results",
    show_default=True,
    help="Output folder (created; files of the same names are replaced).",
)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.option(
    "--tuples-per-class",
    type=click.IntRange(min=1),
    default=6,
    show_default=True,
    help="Tuples of each class per world in the paper run (the paper: 6).",
)
@click.option(
    "--samples",
    type=click.IntRange(min=0),
    default=1000,
    show_default=True,
    help="Tuples of each class in the large run that decides C4-C6 (0: skip).",
)
@click.option("--beta", type=float, default=1.0, show_default=True, help="Rationality β.")
@click.option(
    "--k",
    "k",
    type=click.IntRange(min=2),
    default=72,
    show_default=True,
    help="Points of the prior circle.",
)
@click.option(
    "--w-goal", type=float, default=2.0, show_default=True, help="The prior's goal weight."
)
@click.option(
    "--theta-star-index",
    type=click.IntRange(min=0),
    default=None,
    help="Index of θ* in the prior circle (default: the point nearest 225°).",
)
@click.option(
    "--a2-mode",
    type=click.Choice(["mirror", "independent"]),
    default="mirror",
    show_default=True,
    help="A2 tuples as swaps of A1 (the paper) or drawn apart.",
)
@click.option(
    "--a3-mode",
    type=click.Choice(["independent", "symmetric"]),
    default="independent",
    show_default=True,
    help="A3 tuples of the tables drawn freely, or in swap-closed halves (C9 always is).",
)
@click.option(
    "--exact-n",
    type=click.IntRange(0, 12),
    default=8,
    show_default=True,
    help="Master elements enumerated exhaustively per world (0: skip).",
)
@click.option("--no-figures", is_flag=True, help="Skip the figures.")
@click.option(
    "--smoke",
    is_flag=True,
    help="A seconds-long preset (K = 24, 40 samples, n = 6); options given explicitly still apply.",
)
@click.pass_context
@_user_errors
def reproduce(ctx: click.Context, /, out: str, smoke: bool, **options: Any) -> None:
    """Reproduce every table, figure and claim of the paper into OUT (open summary.md first)."""
    from dataclasses import asdict

    from rich.console import Console

    from csmisspec_theory.reproduction import ReproductionConfig
    from csmisspec_theory.reproduction import reproduce as run

    if not out.strip():
        raise click.BadParameter("the output folder must not be empty", param_hint="--out")
    base = asdict(ReproductionConfig.smoke() if smoke else ReproductionConfig())
    renamed = {"no_figures": "figures"}
    for name, value in options.items():
        source = ctx.get_parameter_source(name)
        if smoke and source is not click.core.ParameterSource.COMMANDLINE:
            continue  # the smoke preset's value
        key = renamed.get(name, name)
        base[key] = (not value) if name == "no_figures" else value
    config = ReproductionConfig(**base)
    console = Console(stderr=True)
    result = run(config, out, progress=console.is_terminal)
    held = [cid for cid, c in result.claims.items() if c["holds"] is True]
    failed = [cid for cid, c in result.claims.items() if c["holds"] is False]
    undecided = [cid for cid, c in result.claims.items() if c["holds"] is None]
    click.echo(f"Wrote {len(result.files)} files to {out} in {result.timings['total']:.1f} s.")
    click.echo(f"Claims that hold: {', '.join(held) or 'none'}")
    if failed:
        click.echo(f"Claims that do not hold here: {', '.join(failed)} (see claims.md)")
    if undecided:
        click.echo(f"Undecided: {', '.join(undecided)}")
    click.echo(f"Open {Path(out) / 'summary.md'} first.")


@main.command()
@_user_errors
def verify() -> None:
    """Run every machine-checked proof in proofs/ and print a summary table."""
    import importlib

    from rich.console import Console
    from rich.table import Table

    # proofs/ ships as csmisspec_theory.proofs (pyproject maps the folder), outside the
    # package's source tree, hence the dynamic import.
    proofs = importlib.import_module("csmisspec_theory.proofs")
    checks = proofs.run_all()
    table = Table(title="Machine-checked results (proofs/)")
    table.add_column("result")
    table.add_column("method")
    table.add_column("status")
    for c in checks:
        table.add_row(
            c.name, c.method, "[green]proved[/green]" if c.passed else "[red]FAILED[/red]"
        )
    Console().print(table)
    bad = [c for c in checks if not c.passed]
    if bad:
        raise click.ClickException(
            f"{len(bad)} of {len(checks)} checks failed: " + "; ".join(c.name for c in bad)
        )
    click.echo(f"All {len(checks)} checks passed.")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
