"""The ``csmisspec`` command line.

Every user mistake (a bad option value, an unreadable file, an impossible request) prints one
line ``Error: …`` and exits with a non-zero status; no traceback.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import sys
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from csmisspec_theory.errors import click_user_errors
from csmisspec_theory.reproduction.config import ReproductionConfig
from csmisspec_theory.version import __version__

F = TypeVar("F", bound=Callable[..., Any])


def _console(**kwargs: Any) -> Any:
    """A rich console whose closed pipe (``| head``) ends the command quietly with status 0.

    Rich's own handler exits with status 1; a reader that stopped reading is not an error.
    """
    from rich.console import Console

    class _Console(Console):
        def on_broken_pipe(self) -> None:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            raise SystemExit(0)

    return _Console(**kwargs)


def _print_version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    """``--version``: the package's version and the backend its compiled kernels use."""
    if not value or ctx.resilient_parsing:
        return
    from csmisspec_theory.core.inference import BACKENDS, default_backend

    backend = default_backend()
    if os.environ.get("CSMISSPEC_DP_BACKEND"):
        how = "set by CSMISSPEC_DP_BACKEND"
        if backend not in BACKENDS:
            how = f"unknown: CSMISSPEC_DP_BACKEND must be one of {', '.join(BACKENDS)}"
    elif backend == "numba":
        how = "compiled; CSMISSPEC_DP_BACKEND=numpy selects the numpy reference"
    else:
        how = "the reference; the compiled extra adds numba"
    click.echo(f"csmisspec, version {__version__}\nbackend: {backend} ({how})")
    ctx.exit()


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--version",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_print_version,
    help="Show the version and the kernel backend, and exit.",
)
def main() -> None:
    """Choice-set misspecification in reward inference: classify, infer, reproduce, verify."""


@main.command(short_help="A 30-second tour: the supermarket example classified and inferred.")
@click_user_errors
def demo() -> None:
    """Classify the paper's supermarket example and infer a reward from one choice."""
    import numpy as np
    from rich.table import Table

    import csmisspec_theory as cs

    console = _console()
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


class _Real(click.ParamType):  # type: ignore[type-arg]
    """A real number option (``inf`` allowed, as for β)."""

    name = "number"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        try:
            return float(value)
        except (TypeError, ValueError):
            self.fail(f"must be a real number, got {value!r}", param, ctx)


def config_options(cls: type[Any]) -> Callable[[F], F]:
    """Click options derived from a configuration dataclass's fields (one home for defaults).

    Each field becomes ``--name-with-dashes``, typed from its annotation (an integer range from
    the field's ``min``/``max`` metadata, a choice for a ``Literal``, a flag pair for a boolean),
    with the field's default and its ``help`` metadata; unset options are ``None``, so a caller
    can tell an option given on the command line from a default.
    """
    hints = typing.get_type_hints(cls)

    def decorate(func: F) -> F:
        for f in reversed(dataclasses.fields(cls)):
            hint = hints[f.name]
            args = typing.get_args(hint)
            name = "--" + f.name.replace("_", "-")
            shown = "inf" if isinstance(f.default, float) and math.isinf(f.default) else f.default
            text = f.metadata.get("help", "")
            if f.default is not None:
                text += f" [default: {str(shown).lower() if isinstance(shown, bool) else shown}]"
            kind: Any
            if hint is bool:
                func = click.option(f"{name}/--no-{name[2:]}", f.name, default=None, help=text)(
                    func
                )
                continue
            if typing.get_origin(hint) is typing.Literal:
                kind = click.Choice([str(a) for a in args])
            elif hint is float:
                kind = _Real()
            else:  # int or int | None
                kind = click.IntRange(f.metadata.get("min"), f.metadata.get("max"))
            func = click.option(name, f.name, type=kind, default=None, help=text)(func)
        return func

    return decorate


@main.command(short_help="Reproduce the paper's tables, figures and claims C1-C9.")
@click.option(
    "--out",
    "out",
    type=click.Path(file_okay=False),
    default="results",
    show_default=True,
    help="Output folder (created; files of the same names are replaced).",
)
@config_options(ReproductionConfig)
@click.option(
    "--smoke",
    is_flag=True,
    help="A seconds-long preset (K = 24, 40 samples, n = 6); options given explicitly still apply.",
)
@click_user_errors
def reproduce(out: str, smoke: bool, **options: Any) -> None:
    """Reproduce every table, figure and claim of the paper into the --out folder.

    Open summary.md there first.
    """
    from rich.console import Console

    from csmisspec_theory.reproduction import reproduce as run

    if not out.strip():
        raise click.BadParameter("the output folder must not be empty", param_hint="--out")
    base = ReproductionConfig.smoke() if smoke else ReproductionConfig()
    given = {name: value for name, value in options.items() if value is not None}
    config = dataclasses.replace(base, **given)
    console = Console(stderr=True)
    piped = functools.partial(click.echo, err=True)
    result = run(config, out, progress=True if console.is_terminal else piped)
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


@main.command(short_help="Run the machine-checked proofs and label their evidence.")
@click.option(
    "--require-all", is_flag=True, help="Treat skipped checks (coqc or z3 missing) as failures."
)
@click_user_errors
def verify(require_all: bool) -> None:
    """Run every machine-checked proof in proofs/; print each check with its evidence."""
    import importlib

    from rich.table import Table

    from csmisspec_theory.errors import require

    require("sympy", "proofs", "the proofs")
    # proofs/ ships as csmisspec_theory.proofs (pyproject maps the folder), outside the
    # package's source tree, hence the dynamic import.
    proofs = importlib.import_module("csmisspec_theory.proofs")
    rep = proofs.report()
    console = _console()
    modules = Table(title="Machine-checked results (proofs/)")
    for col in ("module", "result", "method", "status"):
        modules.add_column(col)
    for m in rep.modules:
        evidence = [ev for _, ev, s in m.checks if s == "PASSED"]
        modules.add_row(m.module, m.result, m.method, _verify_status(m.status, evidence))
    console.print(modules)
    checks = Table(title="Checks and how far each goes")
    for col in ("module", "check", "evidence", "status"):
        checks.add_column(col)
    for m in rep.modules:
        for name, evidence, status in m.checks:
            checks.add_row(m.module, name, evidence, _verify_status(status, [evidence]))
    console.print(checks)
    kinds = Table(title="Evidence")
    kinds.add_column("kind")
    for s in ("PASSED", "FAILED", "SKIPPED"):
        kinds.add_column(s.lower(), justify="right")
    for kind, counts in rep.by_evidence.items():
        kinds.add_row(kind, *(str(counts.get(s, 0)) for s in ("PASSED", "FAILED", "SKIPPED")))
    console.print(kinds)
    total = sum(len(m.checks) for m in rep.modules)
    bad = [
        f"{m.module}: {n}"
        for m in rep.modules
        for n, _, s in m.checks
        if s == "FAILED" or (require_all and s == "SKIPPED")
    ]
    unchecked = _not_checked(rep.modules)
    if bad:
        message = f"{len(bad)} of {total} checks failed or were skipped: " + "; ".join(bad)
        if unchecked:
            message += f" (not checked: {unchecked})"
        raise click.ClickException(message)
    note = f"; not checked: {unchecked}" if unchecked else ""
    click.echo(f"{total - rep.skipped} of {total} checks passed, none failed{note}.")


_VERIFY_STATUS = {
    "proved for all sizes": "[green]proved for all sizes[/green]",
    "checked exhaustively within": "[green]checked within the stated bounds[/green]",
    "instance certificate": "[cyan]instance certificate[/cyan]",
}


def _verify_status(status: str, evidence: list[str]) -> str:
    """The status cell: FAILED, skipped, or (passed) the weakest kind of evidence behind it."""
    if status == "FAILED":
        return "[red]FAILED[/red]"
    if status == "SKIPPED":
        return "[yellow]skipped (not checked)[/yellow]"
    # _VERIFY_STATUS lists the kinds strongest first (proofs.EVIDENCE_KINDS' order)
    ranked = [k for k in _VERIFY_STATUS if any(e.startswith(k) for e in evidence)]
    return _VERIFY_STATUS[ranked[-1]] if ranked else "passed (unlabelled evidence)"


def _not_checked(modules: Any) -> str:
    """Which results were skipped, by module, with the reason (``""`` if none was)."""
    parts = []
    for m in modules:
        skipped = [ev for _, ev, s in m.checks if s == "SKIPPED"]
        if skipped:
            why = skipped[0].removeprefix("skipped (").removesuffix(")")
            parts.append(f"{m.module} ({len(skipped)} checks: {m.result}; {why})")
    return "; ".join(parts)


@main.command(
    context_settings={"ignore_unknown_options": True, "allow_interspersed_args": False},
    add_help_option=False,
    short_help="Run an experiment (without NAME: list them).",
)
@click.argument("name", required=False)
@click.argument("args", nargs=-1, type=click.UNPROCESSED)
@click_user_errors
def experiment(name: str | None, args: tuple[str, ...]) -> None:
    """Run an experiment with its own options; without NAME, list them.

    `csmisspec experiment NAME --help` shows an experiment's options, `--smoke` runs its
    seconds-long preset. Its output folder (`--out`) is written through a staging folder and
    moved into place when the run finishes; Ctrl-C leaves nothing behind.
    """
    from csmisspec_theory.experiments import NAMES, describe, run_experiment

    if name is None or name in ("-h", "--help"):
        click.echo(
            "Experiments (csmisspec experiment NAME [OPTIONS]; NAME --help for its options):"
        )
        width = max(map(len, NAMES))
        for script in NAMES:
            click.echo(f"  {script:<{width}}  {describe(script)}")
        return
    run_experiment(name, list(args), prog=f"csmisspec experiment {name}")


def _register_sweeps() -> None:
    """Add ``sweep`` and ``sweep-report`` (their module imports dask only when a sweep runs)."""
    from csmisspec_theory.sweeps.cli import sweep, sweep_report_command

    sweep.short_help = "Run or resume a sweep (TOML config) on dask.distributed."
    sweep_report_command.short_help = "Tables and box plots of a sweep's results."
    main.add_command(sweep)
    main.add_command(sweep_report_command)


_register_sweeps()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
