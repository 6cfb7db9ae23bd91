"""A sweep's configuration: the grid of factors, tuples per cell, task size, output folder.

A sweep is read from a TOML file (:func:`load_config`) into a frozen, validated
:class:`SweepConfig`. Every bad field gives one line naming the field, the bad value and what is
expected. The factors are a registry (:data:`FACTORS`), which parses, validates and documents
them. A factor that joins the sweep (feedback type, human model, robust arm, β_H …) is an entry
there, a field of :class:`~csmisspec_theory.sweeps.tasks.TaskSpec` with its loop and task key in
:func:`~csmisspec_theory.sweeps.tasks.plan_tasks`, and its use in
:func:`~csmisspec_theory.sweeps.tasks.compute_task`. :data:`PLANNED_FACTORS` names those
announced but not yet available, so a config naming them gets a clear error instead of a silent
ignore.

An example file (``docs/examples/sweep.toml``)::

    [sweep]
    tuples = 400            # tuples per cell (a cell = one value of every factor)
    tuples_per_task = 200   # tuples evaluated by one task (about a second of work)
    output = "sweep-results"

    [grid]
    world = [0, 1, 2, 3]    # paper world indices, or lava files (paths relative to this file)
    class = ["A1", "A2", "A3", "B2", "B3"]
    beta = [0.5, 1.0, 2.0]
    k = [72]
    seed = [0]
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csmisspec_theory.core.choices import PAPER_CLASSES
from csmisspec_theory.errors import CsMisspecError, InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_path, check_beta, check_instance, check_size
from csmisspec_theory.worlds.ecosystem.names import is_ecosystem_name
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS
from csmisspec_theory.worlds.gridworld.prior import MAX_PRIOR_POINTS

__all__ = [
    "ARMS",
    "FACTORS",
    "MAX_SWEEP_K",
    "MAX_TASKS",
    "PLANNED_FACTORS",
    "SweepConfig",
    "load_config",
    "parse_config",
]

World = int | str
"""A world factor's value: a paper world index (``0`` … ``3``), a lava file's path, or an
ecosystem world's name (``minigrid:LavaGapS7``, ``gymnasium:CliffWalking-v1``, optionally with
``@SEED`` for the environment's layout seed: :mod:`csmisspec_theory.worlds.ecosystem.names`)."""

_MAX_TUPLES_PER_TASK = 1_000_000

MAX_TASKS = 100_000
"""The most tasks a sweep may hold (planning them is a Python loop; use larger tasks)."""


def _int(value: Any, where: str, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidTypeError(f"{where} must be an integer, got {value!r}")
    if value < minimum:
        raise InvalidArgumentError(f"{where} must be at least {minimum}, got {value}")
    return value


def _world(value: Any, where: str) -> World:
    if isinstance(value, bool) or not isinstance(value, int | str):
        raise InvalidTypeError(
            f"{where} must be a paper world index or a lava file path, got {value!r}"
        )
    if isinstance(value, int) and not 0 <= value < len(PAPER_SEEDS):
        raise InvalidArgumentError(
            f"{where} must be a paper world index 0 to {len(PAPER_SEEDS) - 1}, got {value}"
        )
    if isinstance(value, str) and not is_ecosystem_name(value):
        as_path(value.strip(), where)  # non-empty, no NUL
    world: World = value
    return world


def _class(value: Any, where: str) -> str:
    names = [str(c) for c in PAPER_CLASSES]
    if value not in names:
        raise InvalidArgumentError(f"{where} must be one of {' '.join(names)}, got {value!r}")
    return str(value)


def _beta(value: Any, where: str) -> float:
    return check_beta(value, where)


ARMS = ("paper", "availability", "marginal", "paper+cvar", "availability+cvar", "marginal+cvar")
"""The robot arms a sweep can compare (SPEC §6.4), with the robust-inference experiment's
parameters: ``paper``, the Boltzmann robot on ``C_R``; ``availability``, independent
availability with ``p = 0.9``; ``marginal``, ``p`` marginalised over ``0.5 0.7 0.9 1``;
``+cvar``, planning with CVaR over the master set (``α = 0.25``, ``λ = 0.5``)."""


def _arm(value: Any, where: str) -> str:
    if value not in ARMS:
        raise InvalidArgumentError(f"{where} must be one of {' '.join(ARMS)}, got {value!r}")
    return str(value)


MAX_SWEEP_K = 20_000
"""The largest prior size K a sweep accepts: a world's set-up (its master set, one optimal plan
per θ) costs about 0.2–0.7 ms per θ on a paper world (2 cores), paid once per world and K in
every worker process, and holds no progress bar; larger K is refused up front."""

_MS_PER_THETA = 0.2


def _k(value: Any, where: str) -> int:
    _int(value, where, minimum=3)
    k = check_size(value, where, low=3, limit=MAX_PRIOR_POINTS)
    if k > MAX_SWEEP_K:
        seconds = k * _MS_PER_THETA / 1000
        raise InvalidArgumentError(
            f"{where} = {k:,}: a world's set-up with K = {k:,} needs ~{seconds:,.0f} s or more "
            f"in every worker (one plan per θ, ~{_MS_PER_THETA} ms each); the limit is "
            f"K = {MAX_SWEEP_K:,} (MAX_SWEEP_K)"
        )
    return k


def _seed(value: Any, where: str) -> int:
    return _int(value, where, minimum=0)


def _setting(value: Any, where: str) -> str:
    from csmisspec_theory.sweeps.sensitivity import parse_setting

    parse_setting(value, where)
    return str(value).strip()


@dataclass(frozen=True)
class Factor:
    """One factor of the grid.

    Attributes:
        name: Its key under ``[grid]`` and its column in the results.
        attribute: The :class:`SweepConfig` field holding its values.
        parse: Checks and normalises one value (``parse(value, "grid.NAME[i]")``).
        default: The values used when the config omits the factor.
        help: One line for the docs.
    """

    name: str
    attribute: str
    parse: Callable[[Any, str], Any]
    default: tuple[Any, ...]
    help: str


FACTORS: dict[str, Factor] = {
    f.name: f
    for f in (
        Factor("world", "worlds", _world, (0, 1, 2, 3),
               "paper world indices 0–3, lava files (horizon 35), or ecosystem worlds"),
        Factor("class", "classes", _class, tuple(str(c) for c in PAPER_CLASSES),
               "misspecification classes A1 A2 A3 B2 B3"),
        Factor("beta", "betas", _beta, (1.0,),
               "the rationality β_R the robot's inference assumes (for B_H and B_R)"),
        Factor("beta_h", "betas_h", _beta, (math.inf,),
               "the human's own β_H: inf, the paper's optimal human; finite, a Boltzmann human "
               "(exact expectations over its choice, given c ∈ C_R)"),
        Factor("arm", "arms", _arm, ("paper",),
               "the robot's inference and planner: " + " ".join(ARMS) + " (see ARMS)"),
        Factor("k", "ks", _k, (72,), "size K of the circle prior"),
        Factor("seed", "seeds", _seed, (0,), "replicate seeds"),
        Factor("setting", "settings", _setting, ("paper",),
               "the world generator and conventions (see sweeps.sensitivity): paper, or "
               "'blobs=16;levels=binary' …"),
    )
}  # fmt: skip
"""The factors a sweep's grid can vary, by their ``[grid]`` key, in column order."""

PLANNED_FACTORS: dict[str, str] = {
    "feedback": "sweeps evaluate demonstrations only; `csmisspec experiment feedback-types` "
    "compares the feedback types",
    "human": "sweeps vary the human through beta_h only; `csmisspec experiment biases` runs the "
    "bias models",
}
"""Factors named in SPEC §6.5 that a sweep cannot vary yet, with where to go instead."""

_SWEEP_KEYS = ("tuples", "tuples_per_task", "output")


@dataclass(frozen=True)
class SweepConfig:
    """A sweep: the grid of factors, tuples per cell, task size and output folder.

    A *cell* is one value of every factor; each cell gets ``tuples`` tuples of its class, split
    into tasks of at most ``tuples_per_task`` tuples. Build it with :func:`load_config` (from a
    TOML file) or directly; ``__post_init__`` validates and normalises every field.

    Attributes:
        worlds: Paper world indices or lava file paths (absolute, or relative to ``base``).
        classes: Class codes, e.g. ``("A1", "B3")``.
        betas: Rationalities ``β_R`` the robot's inference assumes (for ``B_H`` and ``B_R``).
        betas_h: The human's rationalities ``β_H``: ``inf`` (the default) is the paper's
            optimal human; a finite one is a Boltzmann human, whose rows hold exact
            expectations over its choice given ``c ∈ C_R`` and the chance it is detected.
        arms: The robot arms (:data:`ARMS`); ``paper`` is the paper's robot and planner.
        ks: Circle-prior sizes ``K``.
        seeds: Replicate seeds.
        settings: World generator and convention settings
            (:mod:`~csmisspec_theory.sweeps.sensitivity`); ``("paper",)`` by default.
        tuples: Tuples per cell (at least 1).
        tuples_per_task: Tuples per task (at least 1).
        output: The results folder (absolute, or relative to ``base``).
        base: The folder relative paths are resolved against (the config file's folder).

    Raises:
        InvalidArgumentError: For an empty or duplicated factor, or a value out of range.
        InvalidTypeError: For a value of the wrong type.

    Examples:
        >>> c = SweepConfig(worlds=(0,), classes=("A1", "B2"), betas=(1.0, 2.0), tuples=10,
        ...                 output="out")
        >>> c.cells, c.tasks_per_cell, len(c.config_hash)
        (4, 1, 64)
    """

    worlds: tuple[World, ...] = FACTORS["world"].default
    classes: tuple[str, ...] = FACTORS["class"].default
    betas: tuple[float, ...] = FACTORS["beta"].default
    betas_h: tuple[float, ...] = FACTORS["beta_h"].default
    arms: tuple[str, ...] = FACTORS["arm"].default
    ks: tuple[int, ...] = FACTORS["k"].default
    seeds: tuple[int, ...] = FACTORS["seed"].default
    settings: tuple[str, ...] = FACTORS["setting"].default
    tuples: int = 200
    tuples_per_task: int = 200
    output: str | Path = "sweep-results"
    base: Path = field(default=Path("."), compare=False)

    def __post_init__(self) -> None:
        for factor in FACTORS.values():
            raw = getattr(self, factor.attribute)
            values = _factor_values(factor, raw)
            object.__setattr__(self, factor.attribute, values)
        if any(a.partition("+")[0] != "paper" for a in self.arms) and any(
            math.isinf(b) for b in self.betas
        ):
            raise InvalidArgumentError(
                "grid.arm: the robust arms (availability, marginal) need a finite grid.beta; "
                "drop inf from grid.beta or keep those arms out"
            )
        _int(self.tuples, "sweep.tuples", minimum=1)
        _int(self.tuples_per_task, "sweep.tuples_per_task", minimum=1)
        if self.tuples_per_task > _MAX_TUPLES_PER_TASK:
            raise InvalidArgumentError(
                f"sweep.tuples_per_task must be at most {_MAX_TUPLES_PER_TASK}, "
                f"got {self.tuples_per_task}"
            )
        if not isinstance(self.output, str | Path) or not str(self.output).strip():
            raise InvalidTypeError(f"sweep.output must be a folder path, got {self.output!r}")
        as_path(self.output, "sweep.output")
        object.__setattr__(self, "base", as_path(self.base, "base"))
        tasks = self.cells * self.tasks_per_cell
        if tasks > MAX_TASKS:
            raise InvalidArgumentError(
                f"the sweep has {tasks:,} tasks, over the limit of {MAX_TASKS:,}; raise "
                "sweep.tuples_per_task or shrink the grid"
            )

    @property
    def folder(self) -> Path:
        """The results folder, resolved against :attr:`base`."""
        return self.base / Path(self.output)

    def world_path(self, world: World) -> Path:
        """A lava world's file, resolved against :attr:`base`."""
        return self.base / Path(str(world))

    @property
    def cells(self) -> int:
        """The number of cells of the grid (the product of the factors' sizes)."""
        return math.prod(len(getattr(self, f.attribute)) for f in FACTORS.values())

    @property
    def tasks_per_cell(self) -> int:
        """Tasks per cell: ``ceil(tuples / tuples_per_task)``."""
        return -(-self.tuples // self.tuples_per_task)

    def identity(self) -> dict[str, Any]:
        """What determines the results (JSON-able): the grid, tuples, task size, lava digests.

        The output folder is not part of it (moving a sweep does not change it); a lava file is
        represented by its path and the SHA-256 of its bytes, so editing the file changes the
        sweep.
        """
        grid: dict[str, Any] = {
            name: [_json_value(v) for v in getattr(self, f.attribute)]
            for name, f in FACTORS.items()
            # the paper setting alone leaves the fingerprint of earlier sweeps unchanged
            if not (name == "setting" and self.settings == FACTORS["setting"].default)
        }
        lava = {}
        for w in self.worlds:
            if isinstance(w, str) and not is_ecosystem_name(w):
                path = self.world_path(w)
                try:
                    lava[w] = hashlib.sha256(path.read_bytes()).hexdigest()
                except OSError as exc:
                    raise InvalidArgumentError(
                        f"grid.world: cannot read lava file {str(path)!r}: {exc.strerror or exc}"
                    ) from None
        return {
            "grid": grid,
            "tuples": self.tuples,
            "tuples_per_task": self.tuples_per_task,
            "lava_sha256": lava,
            "format": 2,
        }

    @property
    def config_hash(self) -> str:
        """SHA-256 of :meth:`identity` as canonical JSON: a sweep's fingerprint."""
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def _json_value(value: Any) -> Any:
    """A factor value for strict JSON: ``β = inf`` as the string ``"inf"``."""
    return "inf" if isinstance(value, float) and math.isinf(value) else value


def _factor_values(factor: Factor, raw: Any) -> tuple[Any, ...]:
    where = f"grid.{factor.name}"
    if isinstance(raw, str | bytes) or not isinstance(raw, Sequence):
        raise InvalidTypeError(f"{where} must be a list of values, got {raw!r}")
    if len(raw) == 0:
        raise InvalidArgumentError(f"{where} is empty; give at least one value")
    values = tuple(factor.parse(v, f"{where}[{i}]") for i, v in enumerate(raw))
    if len(set(values)) < len(values):
        dup = next(v for v in values if values.count(v) > 1)
        raise InvalidArgumentError(f"{where} names {dup!r} twice; give each value once")
    return values


def parse_config(data: Mapping[str, Any], *, base: Path = Path(".")) -> SweepConfig:
    """Build a :class:`SweepConfig` from parsed TOML (``{"sweep": {...}, "grid": {...}}``).

    Args:
        data: The parsed document.
        base: The folder relative paths are resolved against.

    Returns:
        The validated configuration.

    Raises:
        InvalidArgumentError: For an empty document (no factor, no key: an error rather than
            the whole default sweep), an unknown table, key or factor, a bad value, or a lava
            world that is not a file.
        InvalidTypeError: For a value of the wrong type.

    Examples:
        >>> parse_config({"grid": {"world": [1], "beta": [0.5]}, "sweep": {"tuples": 4}}).betas
        (0.5,)
        >>> parse_config({"grid": {"colour": [1]}})
        Traceback (most recent call last):
        ...
        csmisspec_theory.errors.InvalidArgumentError: grid: unknown factor 'colour'; known factors: world class beta beta_h arm k seed setting
    """  # noqa: E501
    check_instance(data, Mapping, "data (the parsed TOML)")
    unknown = sorted(set(data) - {"sweep", "grid"})
    if unknown:
        raise InvalidArgumentError(
            f"unknown table [{unknown[0]}]; a sweep config has [sweep] and [grid]"
        )
    sweep = data.get("sweep", {})
    grid = data.get("grid", {})
    for name, table in (("sweep", sweep), ("grid", grid)):
        if not isinstance(table, Mapping):
            raise InvalidTypeError(f"[{name}] must be a table, got {table!r}")
    for key in grid:
        if key in PLANNED_FACTORS:
            raise InvalidArgumentError(
                f"grid: factor {key!r} is not available yet ({PLANNED_FACTORS[key]}); "
                f"known factors: {' '.join(FACTORS)}"
            )
        if key not in FACTORS:
            raise InvalidArgumentError(
                f"grid: unknown factor {key!r}; known factors: {' '.join(FACTORS)}"
            )
    for key in sweep:
        if key not in _SWEEP_KEYS:
            raise InvalidArgumentError(
                f"sweep: unknown key {key!r}; known keys: {' '.join(_SWEEP_KEYS)}"
            )
    if not grid and not sweep:
        raise InvalidArgumentError(
            "the config is empty (no [grid] factor, no [sweep] key); name the sweep's factors "
            "under [grid], e.g. world = [0] (an empty file does not run the default sweep)"
        )
    kwargs: dict[str, Any] = {FACTORS[k].attribute: v for k, v in grid.items()}
    kwargs.update(sweep)
    config = SweepConfig(**kwargs, base=base)
    for i, w in enumerate(config.worlds):
        if isinstance(w, str) and not is_ecosystem_name(w) and not config.world_path(w).is_file():
            raise InvalidArgumentError(
                f"grid.world[{i}]: cannot read lava file {str(config.world_path(w))!r}: "
                "no such file (paths are relative to the config's folder)"
            )
    return config


def load_config(path: str | Path) -> SweepConfig:
    """Read a sweep's TOML file; relative paths in it are relative to the file's folder.

    A UTF-8 byte-order mark at the start is accepted (as in lava files); an empty file is an
    error (see :func:`parse_config`); so is a value nested deeper than the parser can follow.

    Raises:
        InvalidArgumentError: For an unreadable, empty or malformed file or a bad field (the
            message starts with the file's name).
        InvalidTypeError: For a field of the wrong type (likewise).
    """
    p = as_path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InvalidArgumentError(f"cannot read {str(p)!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InvalidArgumentError(f"{p}: not a UTF-8 text file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidArgumentError(f"{p}: not valid TOML: {exc}") from None
    except RecursionError:
        raise InvalidArgumentError(
            f"{p}: not a sweep config: arrays nested too deeply to parse (a factor is a flat "
            "list of values)"
        ) from None
    try:
        return parse_config(data, base=p.parent)
    except CsMisspecError as exc:
        raise type(exc)(f"{p}: {exc}") from None
