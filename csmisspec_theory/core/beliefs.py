"""Priors and beliefs over a finite parameter grid, and linear rewards (SPEC §2.3–2.4).

A :class:`Prior` is a ``(K, d)`` grid of parameters with weights; a :class:`Belief` is a
distribution over it, with its entropy in nats and its mean parameters. Sums run in a fixed
sequential order (:func:`row_sum`), so a value never depends on the shape of the batch around it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.validation import float_array, readonly

__all__ = ["Belief", "BeliefBatch", "Prior", "linear_rewards", "row_sum"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


def row_sum(a: FloatArray) -> FloatArray:
    """Sum over the last axis in a fixed sequential order (bitwise reproducible per row).

    Examples:
        >>> row_sum(np.array([[1.0, 2.0, 3.0]])).tolist()
        [6.0]
    """
    total = np.zeros(a.shape[:-1], dtype=np.float64)
    for j in range(a.shape[-1]):
        total = total + a[..., j]
    return total


class Prior:
    """A finite prior over reward parameters.

    Args:
        thetas: Parameter grid, shape ``(K, d)``; row ``k`` is ``θ_k``.
        weights: Non-negative prior weights, shape ``(K,)``; uniform when ``None``. They are
            normalised to sum to one; zero weights are allowed.

    Attributes:
        thetas: The grid, a read-only ``(K, d)`` float array.
        weights: The normalised weights, a read-only ``(K,)`` float array.

    Raises:
        InvalidArgumentError: For a grid that is not ``(K, d)`` with ``K, d ≥ 1``, non-finite
            values, weights of the wrong shape, negative weights or weights summing to zero.

    Examples:
        >>> p = Prior([[1.0, 0.0], [0.0, 1.0]], weights=[1, 3])
        >>> p.weights.tolist()
        [0.25, 0.75]
    """

    __slots__ = ("_thetas", "_weights")

    def __init__(self, thetas: npt.ArrayLike, weights: npt.ArrayLike | None = None) -> None:
        grid = float_array(thetas, "thetas", 2)
        if grid.shape[0] < 1 or grid.shape[1] < 1:
            raise InvalidArgumentError(
                f"thetas must have shape (K, d) with K, d >= 1, got {grid.shape}"
            )
        k = grid.shape[0]
        if weights is None:
            w = np.full(k, 1.0 / k)
        else:
            raw = float_array(weights, "weights", 1)
            if raw.shape != (k,):
                raise InvalidArgumentError(
                    f"weights must have shape ({k},) to match thetas, got {raw.shape}"
                )
            if np.any(raw < 0):
                raise InvalidArgumentError("weights must be non-negative")
            top = float(raw.max())
            if top <= 0:
                raise InvalidArgumentError("weights must have a positive sum")
            with np.errstate(under="ignore"):
                scaled = raw / top  # scale first: the sum of weights near 1e308 overflows
                w = scaled / math.fsum(scaled.tolist())
        self._thetas: FloatArray = readonly(grid)
        self._weights: FloatArray = readonly(w)

    @property
    def thetas(self) -> FloatArray:
        """The parameter grid, shape ``(K, d)`` (read-only)."""
        return self._thetas

    @property
    def weights(self) -> FloatArray:
        """The normalised prior weights, shape ``(K,)`` (read-only)."""
        return self._weights

    @property
    def k(self) -> int:
        """The number of grid points ``K``."""
        return int(self.thetas.shape[0])

    @property
    def dim(self) -> int:
        """The parameter dimension ``d``."""
        return int(self.thetas.shape[1])

    def __len__(self) -> int:
        return self.k

    def __repr__(self) -> str:
        return f"Prior(K={self.k}, d={self.dim})"


def linear_rewards(thetas: npt.ArrayLike, features: npt.ArrayLike) -> FloatArray:
    """Linear rewards ``θ_k · φ_j`` for every parameter row and feature row.

    The dot product is summed in a fixed order over the feature dimension, so the value for a
    given ``(θ, φ)`` never depends on the shapes of the surrounding arrays.

    Args:
        thetas: Parameters, shape ``(K, d)``.
        features: Feature rows, shape ``(n, d)``.

    Returns:
        Rewards, shape ``(K, n)``.

    Examples:
        >>> linear_rewards([[1.0, 2.0]], [[1.0, 1.0], [0.0, 3.0]]).tolist()
        [[3.0, 6.0]]
    """
    t = float_array(thetas, "thetas", 2)
    f = float_array(features, "features", 2)
    if t.shape[1] != f.shape[1]:
        raise InvalidArgumentError(
            f"thetas (K, d) and features (n, d) must share d; got {t.shape} and {f.shape}"
        )
    out = np.zeros((t.shape[0], f.shape[0]), dtype=np.float64)
    try:
        with np.errstate(over="raise", invalid="raise", under="ignore"):
            for j in range(t.shape[1]):
                out = out + t[:, j, None] * f[None, :, j]
    except FloatingPointError:
        raise InvalidArgumentError(
            "θ·φ overflows float64 (or is inf − inf); rescale the parameters or features"
        ) from None
    return out


def _entropies(probs: FloatArray) -> FloatArray:
    with np.errstate(divide="ignore", invalid="ignore", under="ignore"):
        terms = np.where(probs > 0, probs * np.log(np.where(probs > 0, probs, 1.0)), 0.0)
    return -row_sum(terms)


def _means(probs: FloatArray, thetas: FloatArray) -> FloatArray:
    out = np.zeros((probs.shape[0], thetas.shape[1]), dtype=np.float64)
    with np.errstate(under="ignore"):  # a subnormal probability times θ may underflow to 0
        for k in range(thetas.shape[0]):
            out = out + probs[:, k, None] * thetas[None, k, :]
    return out


@dataclass(frozen=True, eq=False)
class Belief:
    """A belief (posterior) over a finite parameter grid.

    Attributes:
        probs: Probabilities, shape ``(K,)``, summing to one.
        thetas: The parameter grid it is over, shape ``(K, d)``.
    """

    probs: FloatArray
    thetas: FloatArray

    def __post_init__(self) -> None:
        probs = float_array(self.probs, "probs", 1)
        thetas = float_array(self.thetas, "thetas", 2)
        if thetas.shape[0] != probs.shape[0]:
            raise InvalidArgumentError(
                f"probs has {probs.shape[0]} entries but thetas has {thetas.shape[0]} rows"
            )
        if np.any(probs < 0) or not math.isclose(math.fsum(probs.tolist()), 1.0, rel_tol=1e-9):
            raise InvalidArgumentError("probs must be non-negative and sum to one")
        object.__setattr__(self, "probs", probs)
        object.__setattr__(self, "thetas", thetas)

    @classmethod
    def _trusted(cls, probs: FloatArray, thetas: FloatArray) -> Belief:
        """A belief from arrays the package has already validated (no checks: hot paths)."""
        belief = object.__new__(cls)
        object.__setattr__(belief, "probs", probs)
        object.__setattr__(belief, "thetas", thetas)
        return belief

    def entropy(self) -> float:
        """Shannon entropy ``−Σ_k B_k ln B_k`` in nats, with ``0 ln 0 = 0``."""
        return float(_entropies(self.probs[None, :])[0])

    def mean(self) -> FloatArray:
        """Mean parameters ``θ̄ = Σ_k B_k θ_k``, shape ``(d,)``.

        Rewards are linear in θ, so the expected reward under the belief is the reward of
        ``θ̄``: the robot plans with it (paper, Section 4.1).
        """
        mean: FloatArray = _means(self.probs[None, :], self.thetas)[0]
        return mean

    def __repr__(self) -> str:
        return f"Belief(K={self.probs.shape[0]}, entropy={self.entropy():.4g} nats)"


@dataclass(frozen=True, eq=False)
class BeliefBatch:
    """Many beliefs over one parameter grid, computed by :func:`posterior_batch`.

    Attributes:
        probs: Probabilities, shape ``(P, K)``; each row sums to one.
        thetas: The parameter grid, shape ``(K, d)``.
    """

    probs: FloatArray
    thetas: FloatArray

    def __post_init__(self) -> None:
        probs = float_array(self.probs, "probs", 2)
        thetas = float_array(self.thetas, "thetas", 2)
        if thetas.shape[0] != probs.shape[1]:
            raise InvalidArgumentError(
                f"probs has {probs.shape[1]} columns but thetas has {thetas.shape[0]} rows"
            )
        object.__setattr__(self, "probs", probs)
        object.__setattr__(self, "thetas", thetas)

    def __len__(self) -> int:
        return int(self.probs.shape[0])

    def __getitem__(self, i: int) -> Belief:
        return Belief._trusted(self.probs[i], self.thetas)

    def __iter__(self) -> Iterator[Belief]:
        return (self[i] for i in range(len(self)))

    def entropies(self) -> FloatArray:
        """Entropies in nats, shape ``(P,)``; row ``p`` equals ``self[p].entropy()``."""
        return _entropies(self.probs)

    def means(self) -> FloatArray:
        """Mean parameters, shape ``(P, d)``; row ``p`` equals ``self[p].mean()``."""
        return _means(self.probs, self.thetas)
