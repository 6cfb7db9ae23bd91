"""Scaffolding shared by the experiments (``csmisspec experiment NAME``): options, config, errors.

:func:`run_script` runs one: it parses the options, builds the typed configuration, writes an
experiment's ``out`` folder through
:func:`~csmisspec_theory.reproduction.staging.staged_output` (staged, one writer at a time),
and turns a user mistake, Ctrl-C or SIGTERM into one line and a non-zero exit status.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from types import FrameType
from typing import Any, TypeVar

from csmisspec_theory.errors import CsMisspecError, click_user_errors, describe_os_error
from csmisspec_theory.reproduction.staging import staged_output
from csmisspec_theory.validation import check_beta

__all__ = [
    "click_user_errors",
    "nonnegative_int",
    "run_script",
    "script_config",
    "script_parser",
    "write_table",
]

_C = TypeVar("_C")
_F = TypeVar("_F", bound=Callable[..., Any])


def nonnegative_int(text: str) -> int:
    """An ``argparse`` type for the experiment scripts: a non-negative integer."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def script_parser(description: str) -> argparse.ArgumentParser:
    """An argument parser with the options every experiment script has, all unset by default.

    ``--k``, ``--beta``, ``--theta-star-index`` (SPEC §2.4: they are parameters of every
    experiment) and ``--smoke``. Unset options are ``None``, so that :func:`script_config` can
    tell an option given on the command line from a default.
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--k", type=nonnegative_int, help="points of the prior circle (72)")
    parser.add_argument("--beta", type=float, help="rationality β (1.0)")
    parser.add_argument(
        "--theta-star-index",
        type=nonnegative_int,
        help="index of θ* in the prior (default: the point nearest 225°)",
    )
    parser.add_argument(
        "--smoke", action="store_true", help="a seconds-long preset; explicit options still apply"
    )
    return parser


def script_config(cls: Callable[..., _C], args: argparse.Namespace, smoke: Mapping[str, Any]) -> _C:
    """An experiment script's typed configuration from its parsed options.

    For each field of the dataclass ``cls``: the option given on the command line wins (a list
    becomes a tuple); an option left unset takes the ``smoke`` preset's value under ``--smoke``,
    and the configuration's default otherwise. A given ``beta`` is checked at once.
    """
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):  # type: ignore[arg-type]
        given = getattr(args, field.name, None)
        if given is not None:
            values[field.name] = tuple(given) if isinstance(given, list) else given
        elif getattr(args, "smoke", False) and field.name in smoke:
            values[field.name] = smoke[field.name]
    if "beta" in values:  # checked before any work, as the posterior would check it
        check_beta(values["beta"])
    return cls(**values)


class _Terminated(BaseException):
    """SIGTERM, unwinding the stack as Ctrl-C does (so the staging folder is removed)."""


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise _Terminated


@contextlib.contextmanager
def _interruptible(parser: argparse.ArgumentParser) -> Iterator[None]:
    """Ctrl-C and SIGTERM in the body: one line on stderr and exit status 130 or 143."""
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        yield
    except KeyboardInterrupt:
        parser.exit(128 + signal.SIGINT, f"{parser.prog}: interrupted (SIGINT); nothing written\n")
    except _Terminated:
        parser.exit(128 + signal.SIGTERM, f"{parser.prog}: terminated (SIGTERM); nothing written\n")
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


def _run(main: Callable[[_C], object], config: _C) -> None:
    """Run ``main``; a configuration with an ``out`` folder writes it through a staging folder."""
    out = getattr(config, "out", None)
    if not isinstance(out, str):
        main(config)
        return
    with staged_output(out) as tmp:
        main(dataclasses.replace(config, out=str(tmp)))  # type: ignore[type-var]
        written = sorted(p.name for p in tmp.iterdir())
    if written:
        print(f"wrote {', '.join(written)} to {out}")


def run_script(
    parser: argparse.ArgumentParser,
    cls: Callable[..., _C],
    main: Callable[[_C], object],
    *,
    smoke: Mapping[str, Any],
    argv: Sequence[str] | None = None,
) -> None:
    """Parse, configure and run an experiment; a user mistake exits 2 with one line.

    A :class:`~csmisspec_theory.errors.CsMisspecError` or an ``OSError`` (a missing file, say)
    is printed as ``error: …`` on stderr without a traceback. A configuration with an ``out``
    field has its folder written through a staging folder, moved into place only when ``main``
    returns; another run writing into the same folder at the same time is refused. Ctrl-C or
    SIGTERM prints one line and exits with status 130 or 143, leaving no partial folder.
    """
    with _interruptible(parser):
        args = parser.parse_args(argv)
        try:
            _run(main, script_config(cls, args, smoke))
        except CsMisspecError as exc:
            parser.exit(2, f"error: {exc}\n")
        except BrokenPipeError:  # the reader went away (e.g. `| head`): nothing to report
            sys.stderr.close()
            raise SystemExit(0) from None
        except OSError as exc:
            parser.exit(2, f"error: {describe_os_error(exc)}\n")


def write_table(
    out: str | Path, stem: str, rows: Sequence[Mapping[str, Any]], markdown: str
) -> tuple[Path, Path]:
    """Write an experiment's table as ``OUT/STEM.csv`` (one row a mapping) and ``OUT/STEM.md``.

    The folder is created; the CSV's columns are the first row's keys.

    Returns:
        The two paths written.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = folder / f"{stem}.csv", folder / f"{stem}.md"
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    md_path.write_text(markdown)
    return csv_path, md_path
