"""The experiments, one module per artefact, run by ``csmisspec experiment NAME [OPTIONS]``.

Each module has a typed ``Config`` (a frozen dataclass), its options (``parser()``), a
``--smoke`` preset (``SMOKE``) and ``main(config)``, which runs it over the public API. They
ship with the package, so they run from any install; the scripts in the repository's
``experiments/`` folder are thin wrappers over these modules (``python experiments/NAME.py``).

Examples:
    >>> "biases" in NAMES
    True
"""

from __future__ import annotations

import ast
import importlib
import importlib.resources
from collections.abc import Sequence
from types import ModuleType

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.reproduction.scripts import run_script

__all__ = ["NAMES", "describe", "experiment_module", "run_experiment"]

NAMES: tuple[str, ...] = (
    "beta-misspecification",
    "biases",
    "detection",
    "ecosystem-worlds",
    "exact-enumeration",
    "feedback-types",
    "goal-bias",
    "goal-bias-worlds",
    "randomized-classes",
    "repeated-feedback",
    "robust-inference",
)
"""The experiments' names, as ``csmisspec experiment`` takes them (``_`` may stand for ``-``)."""


def describe(name: str) -> str:
    """The first line of the experiment's docstring, read from its source (nothing imported).

    Examples:
        >>> describe("exact-enumeration").startswith("Exact mode")
        True
    """
    _check(name)
    source = importlib.resources.files(__name__) / f"{name.replace('-', '_')}.py"
    doc = ast.get_docstring(ast.parse(source.read_text(encoding="utf-8"))) or ""
    return doc.split("\n")[0]


def _check(name: str) -> None:
    if not isinstance(name, str) or name.replace("_", "-") not in NAMES:
        raise InvalidArgumentError(
            f"unknown experiment {name!r}; expected one of: {', '.join(NAMES)}"
        )


def experiment_module(name: str) -> ModuleType:
    """The module of the experiment ``name`` (one of :data:`NAMES`; ``_`` may stand for ``-``).

    Raises:
        InvalidArgumentError: If ``name`` is not an experiment.
    """
    _check(name)
    return importlib.import_module(f"{__name__}.{name.replace('-', '_')}")


def run_experiment(
    name: str, argv: Sequence[str] | None = None, *, prog: str | None = None
) -> None:
    """Run the experiment ``name`` with the command-line options ``argv`` (``sys.argv`` if None).

    Args:
        name: One of :data:`NAMES`.
        argv: Its options, e.g. ``["--smoke", "--out", "here"]``.
        prog: The program name its help and errors show.

    Raises:
        InvalidArgumentError: If ``name`` is not an experiment.
        SystemExit: Always at a user mistake, ``--help``, Ctrl-C or SIGTERM (see
            :func:`~csmisspec_theory.reproduction.scripts.run_script`).
    """
    module = experiment_module(name)
    parser = module.parser()
    if prog is not None:
        parser.prog = prog
    run_script(parser, module.Config, module.main, smoke=module.SMOKE, argv=argv)
