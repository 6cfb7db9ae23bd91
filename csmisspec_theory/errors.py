"""The package's exception hierarchy.

Every error raised for bad input derives from :class:`CsMisspecError` and also from the
builtin exception a Python user would expect (``ValueError``, ``TypeError``, ``KeyError``), so
``except ValueError`` keeps working while ``except cs.CsMisspecError`` catches everything the
package raises on purpose.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any, TypeVar

_F = TypeVar("_F", bound=Callable[..., Any])

__all__ = [
    "CsMisspecError",
    "ImpossibleObservationError",
    "ImpossibleRequestError",
    "InvalidArgumentError",
    "InvalidTypeError",
    "MissingExtraError",
    "MissingFileError",
    "MissingRewardError",
    "UndefinedMeasureError",
    "click_user_errors",
    "describe_os_error",
    "require",
]


class CsMisspecError(Exception):
    """Root of every error the package raises on purpose."""


class InvalidArgumentError(CsMisspecError, ValueError):
    """An argument has the right type but a value outside what is accepted.

    Raised, for example, for an empty or duplicated choice set, a NaN reward, a negative
    tolerance or rationality, mismatched array shapes, or lava outside ``[0, 1]``.
    """


class InvalidTypeError(CsMisspecError, TypeError):
    """An argument has a type the function cannot use.

    Raised, for example, for an unhashable choice, a reward that is neither a mapping nor a
    callable, or a non-numeric array.
    """


class MissingRewardError(CsMisspecError, KeyError):
    """A reward mapping has no value for a choice that appears in a choice set."""

    def __str__(self) -> str:
        # KeyError quotes its argument; keep the message readable.
        return str(self.args[0]) if self.args else ""


class ImpossibleObservationError(CsMisspecError, ValueError):
    """The observed choice has probability zero under every parameter with prior mass.

    Raised by ``β = +inf`` inference when the chosen element maximises the reward of no
    parameter that the prior supports.
    """


class UndefinedMeasureError(CsMisspecError, ValueError):
    """A measure is undefined for the given tuple.

    Raised when evaluating a DETECTABLE tuple: the human's choice is not in the robot's set, so
    the robot's belief ``B_R`` does not exist.
    """


class MissingFileError(CsMisspecError, FileNotFoundError):
    """A file the caller named does not exist (also a :class:`FileNotFoundError`)."""


class MissingExtraError(CsMisspecError, ImportError):
    """A feature needs an optional dependency that is not installed.

    The message names the extra to install, e.g. ``pip install 'csmisspec-theory[figures]'``.
    """


def require(module: str, extra: str, feature: str) -> None:
    """Import ``module`` or raise :class:`MissingExtraError` naming the ``extra`` to install.

    Examples:
        >>> require("numpy", "core", "arrays")
    """
    import importlib

    try:
        importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(
            f"{module} is needed for {feature} and is not installed: "
            f"pip install 'csmisspec-theory[{extra}]'"
        ) from None


class ImpossibleRequestError(CsMisspecError, ValueError):
    """A request cannot be met.

    Raised, for example, when more distinct tuples of a class are asked for than a master set
    can supply; the message says why.
    """


def describe_os_error(exc: OSError) -> str:
    """One line for an ``OSError`` met at a command line: the reason, then the file if known."""
    reason = exc.strerror or str(exc)
    return f"{reason}: {exc.filename}" if exc.filename else reason


def click_user_errors(func: _F) -> _F:
    """A click command's user mistakes as one line: the package's errors and OS errors.

    The command-line counterpart of
    :func:`~csmisspec_theory.reproduction.scripts.run_script`: a
    :class:`~csmisspec_theory.errors.CsMisspecError` or an ``OSError`` becomes a
    ``click.ClickException`` (``Error: …``, status 1, no traceback); a reader that went away
    (``| head``) ends the command quietly. Used by every ``csmisspec`` command.
    """
    import functools

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        import click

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
