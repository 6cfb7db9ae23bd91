"""The ``setting`` factor of a sweep: worlds and conventions the paper leaves open (issue 27).

A *setting* is a short text naming how a task's world and its set-up depart from the paper
defaults (SPEC §2.4, §3): ``"paper"`` is the defaults; otherwise ``;``-separated ``key=value``
items, each one of

* ``blobs=N``: the lava generator's number of bumps (density; default 8);
* ``radius=LO-HI``: the bumps' radii in cells (blob scale; default ``1-2.5``);
* ``floor=F``: lava below ``F`` is cleared (smoothness of the edges; default 0.1, 0 keeps
  the Gaussian tails);
* ``levels=binary``: every lava cell set to 1 (default ``continuous``);
* ``theta=DEG``: ``θ*`` is the prior grid point nearest ``DEG`` degrees on the circle
  (default 225, SPEC §2.4);
* ``horizon=T``: the episode length (default 35);
* ``master=dense``: the master set is computed from a circle of ``4 K`` points instead of the
  prior's ``K`` (inference still uses the prior of ``K``; default ``prior``).

Example: ``"blobs=16;levels=binary"``. A setting other than ``paper`` builds its maps from the
generator with the task's world index and seed: map seed ``world + 4 · seed``, so seed 0 with
default generator options gives the paper's four maps, and more seeds give more maps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError

__all__ = ["PAPER_SETTING", "Setting", "parse_setting", "setting_setup"]

PAPER_SETTING = "paper"
"""The setting of the paper's defaults (the ``setting`` factor's default)."""


@dataclass(frozen=True)
class Setting:
    """A parsed setting (see the module's docstring); every field at its paper default.

    Attributes:
        blobs: The lava generator's number of bumps.
        radius: Bump radii ``(lo, hi)`` in cells.
        floor: Lava below this is cleared.
        binary: Whether every lava cell is set to 1.
        theta_deg: The angle of ``θ*`` on the prior circle, in degrees.
        horizon: The episode length.
        dense_master: Whether the master set comes from a circle of ``4 K`` points.
    """

    blobs: int = 8
    radius: tuple[float, float] = (1.0, 2.5)
    floor: float = 0.1
    binary: bool = False
    theta_deg: float = 225.0
    horizon: int = 35
    dense_master: bool = False


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InvalidArgumentError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InvalidArgumentError(f"{where}: {text!r} must be finite")
    return value


def parse_setting(value: Any, where: str = "setting") -> Setting:
    """Parse a setting's text (the module's docstring gives the grammar).

    Raises:
        InvalidTypeError: For a value that is not a string.
        InvalidArgumentError: For an unknown key, a bad value or a repeated key.

    Examples:
        >>> parse_setting("blobs=16;levels=binary").blobs, parse_setting("paper") == Setting()
        (16, True)
        >>> parse_setting("colour=red")
        Traceback (most recent call last):
        ...
        csmisspec_theory.errors.InvalidArgumentError: setting: unknown key 'colour'; known: blobs radius floor levels theta horizon master
    """  # noqa: E501
    if not isinstance(value, str):
        raise InvalidTypeError(f"{where} must be a setting text such as 'blobs=16', got {value!r}")
    if value.strip() == PAPER_SETTING:
        return Setting()
    fields: dict[str, Any] = {}
    keys = ("blobs", "radius", "floor", "levels", "theta", "horizon", "master")
    for item in value.split(";"):
        key, sep, text = (part.strip() for part in item.partition("="))
        if not sep or not text:
            raise InvalidArgumentError(f"{where}: {item!r} is not key=value (or 'paper')")
        if key not in keys:
            raise InvalidArgumentError(f"{where}: unknown key {key!r}; known: {' '.join(keys)}")
        at = f"{where}: {key}"
        if key == "blobs":
            n = _number(text, at)
            if n != int(n) or not 0 <= n <= 200:
                raise InvalidArgumentError(f"{at} must be a whole number 0-200, got {text!r}")
            fields["blobs"] = int(n)
        elif key == "radius":
            lo, dash, hi = text.partition("-")
            r = (_number(lo, at), _number(hi, at)) if dash else (_number(text, at),) * 2
            if not 0.001 <= r[0] <= r[1] <= 50:
                raise InvalidArgumentError(f"{at} must be LO-HI with 0.001 ≤ LO ≤ HI ≤ 50")
            fields["radius"] = r
        elif key == "floor":
            f = _number(text, at)
            if not 0 <= f < 1:
                raise InvalidArgumentError(f"{at} must be in [0, 1), got {text!r}")
            fields["floor"] = f
        elif key == "levels":
            if text not in ("binary", "continuous"):
                raise InvalidArgumentError(f"{at} must be binary or continuous, got {text!r}")
            fields["binary"] = text == "binary"
        elif key == "theta":
            fields["theta_deg"] = _number(text, at) % 360.0
        elif key == "horizon":
            h = _number(text, at)
            if h != int(h) or not 1 <= h <= 200:
                raise InvalidArgumentError(f"{at} must be a whole number 1-200, got {text!r}")
            fields["horizon"] = int(h)
        else:
            if text not in ("prior", "dense"):
                raise InvalidArgumentError(f"{at} must be prior or dense, got {text!r}")
            fields["dense_master"] = text == "dense"
        if sum(1 for part in value.split(";") if part.partition("=")[0].strip() == key) > 1:
            raise InvalidArgumentError(f"{where}: key {key!r} is given twice")
    return Setting(**fields)


def setting_setup(setting: str, world_index: int, seed: int, k: int, label: str) -> Any:
    """The world set-up (master set, problem) of a task of a non-paper setting.

    The map is the generator's with the setting's options and seed ``world_index + 4 · seed``,
    20 × 20, start and goal cleared; ``θ*`` the prior point nearest the setting's angle.
    """
    from csmisspec_theory.worlds.gridworld import Gridworld, circle_prior, master_choice_set
    from csmisspec_theory.worlds.gridworld.lava import generate_lava
    from csmisspec_theory.worlds.gridworld.prior import theta_star_at
    from csmisspec_theory.worlds.setup import setup_from_master

    s = parse_setting(setting)
    lava = generate_lava(
        (20, 20),
        rng=np.random.default_rng(world_index + 4 * seed),
        n_blobs=s.blobs,
        radius=s.radius,
        floor=s.floor,
        clear=[(0, 0), (19, 19)],
    )
    if s.binary:
        lava = (lava > 0).astype(np.float64)
    world = Gridworld(lava, horizon=s.horizon)
    prior = circle_prior(k)
    index = math.floor(s.theta_deg / 360.0 * k + 0.5) % k  # halves up, as SPEC §2.4
    theta_star = theta_star_at(prior, index)
    master = master_choice_set(world, circle_prior(4 * k) if s.dense_master else prior)
    return setup_from_master(label, world, master, prior, theta_star)
