"""``plot_belief`` for any prior: the circle as before, a heat-map of a 2-D slice otherwise."""

from __future__ import annotations

import numpy as np
import pytest

import csmisspec_theory as cs

pytest.importorskip("matplotlib")

from matplotlib.collections import PathCollection, QuadMesh

from csmisspec_theory.plotting import plot_belief, plt


@pytest.fixture
def ax():  # type: ignore[no-untyped-def]
    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


def test_a_2d_grid_prior_is_a_heat_map_of_the_belief(ax) -> None:  # type: ignore[no-untyped-def]
    """A 2 × 3 product grid: the mesh holds each point's probability in its (row, col) cell."""
    thetas = [[x, y] for x in (0.0, 1.0, 2.0) for y in (-1.0, 1.0)]
    probs = np.array([0.1, 0.2, 0.3, 0.15, 0.05, 0.2])
    plot_belief(ax, probs, cs.Prior(thetas), [1.0, 1.0])
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    # rows are θ_1 in (-1, 1), columns θ_0 in (0, 1, 2): by hand from the list above
    expected = np.array([[0.1, 0.3, 0.05], [0.2, 0.15, 0.2]])
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(2, 3), expected, rtol=0, atol=0)
    assert ax.get_xlabel() == "θ_0"


def test_the_heat_map_marginalises_the_other_dimensions(ax) -> None:  # type: ignore[no-untyped-def]
    """Four points in 3-d off the circle, two sharing (θ_0, θ_2): their cell holds the sum."""
    thetas = [[0.0, 5.0, 0.0], [0.0, 7.0, 0.0], [2.0, 5.0, 0.0], [0.0, 5.0, 3.0]]
    probs = [0.25, 0.25, 0.125, 0.375]
    plot_belief(ax, probs, cs.Prior(thetas), [0.0, 5.0, 0.0])
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    cells = np.ma.asarray(mesh.get_array()).reshape(2, 2)  # rows θ_2 ∈ (0, 3), cols θ_0 ∈ (0, 2)
    assert cells[0, 0] == 0.5
    assert cells[0, 1] == 0.125
    assert cells[1, 0] == 0.375
    assert np.ma.is_masked(cells[1, 1])  # no grid point at (2, 3): blank, not zero


def test_the_circle_prior_keeps_the_papers_drawing(ax) -> None:  # type: ignore[no-untyped-def]
    prior = cs.circle_prior(8)
    probs = np.full(8, 1 / 8)
    plot_belief(ax, probs, prior, cs.default_theta_star(8))
    assert not [c for c in ax.collections if isinstance(c, QuadMesh)]
    points = next(c for c in ax.collections if isinstance(c, PathCollection))
    np.testing.assert_array_equal(points.get_offsets(), prior.thetas[:, [0, 2]])


def test_a_1d_prior_is_a_stem_plot(ax) -> None:  # type: ignore[no-untyped-def]
    plot_belief(ax, [0.25, 0.75], cs.Prior([[-1.0], [1.0]]), [1.0])
    assert ax.get_ylabel() == "probability"


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"probs": [1.0]}, cs.InvalidArgumentError),
        ({"theta_star": [1.0, 2.0, 3.0]}, cs.InvalidArgumentError),
        ({"prior": [[0.0, 1.0]]}, cs.InvalidTypeError),
        ({"dims": (0, 0)}, cs.InvalidArgumentError),
        ({"dims": (0, 5)}, cs.InvalidArgumentError),
        ({"probs": ["a", "b"]}, cs.InvalidTypeError),
    ],
)
def test_bad_input_is_a_package_error(ax, kwargs: dict, error: type) -> None:  # type: ignore[no-untyped-def,type-arg]
    args = {
        "probs": [0.5, 0.5],
        "prior": cs.Prior([[0.0, 1.0], [1.0, 0.0]]),
        "theta_star": [0.0, 1.0],
    }
    args.update(kwargs)
    with pytest.raises(error):
        plot_belief(ax, args.pop("probs"), args.pop("prior"), args.pop("theta_star"), **args)
