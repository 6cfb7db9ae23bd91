"""The world, its state graph, lava maps and files, and the environments (SPEC §3)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis.errors import InvalidArgument

from csmisspec_theory.errors import CsMisspecError, InvalidArgumentError, InvalidTypeError
from csmisspec_theory.strategies._grid import gridworlds, lava_grids
from csmisspec_theory.worlds.gridworld import (
    ACTION_NAMES,
    Gridworld,
    circle_prior,
    default_theta_star,
    generate_lava,
    goal_bias_gridworld,
    load_lava,
    master_choice_set,
    paper_gridworlds,
    save_lava,
    seeded_gridworld,
)

MOVES = {
    "N": (-1, 0),
    "NE": (-1, 1),
    "E": (0, 1),
    "SE": (1, 1),
    "S": (1, 0),
    "SW": (1, -1),
    "W": (0, -1),
    "NW": (-1, -1),
}


def test_defaults_and_features() -> None:
    lava = np.array([[0.0, 0.5, 1.0], [0.25, 0.0, 0.75]])
    world = Gridworld(lava)
    assert world.shape == (2, 3)
    assert world.start == (0, 0)
    assert world.goal == (1, 2)
    assert world.horizon == 35
    assert world.features.shape == (2, 3, 3)
    assert world.features[..., 0].tolist() == lava.tolist()
    assert world.features[..., 1].tolist() == [[0, 0, 0], [0, 0, 1]]
    assert world.features[..., 2].tolist() == [[1, 1, 1], [1, 1, 1]]
    assert not world.lava.flags.writeable
    assert not world.features.flags.writeable
    lava[0, 1] = 0.9  # the world holds its own copy
    assert world.lava[0, 1] == 0.5


@given(gridworlds(max_rows=5, max_cols=5))
def test_graph_matches_the_spec(world: Gridworld) -> None:
    n_rows, n_cols = world.shape
    graph = world.graph
    assert set(graph.nodes) == set(itertools.product(range(n_rows), range(n_cols)))
    for cell in graph.nodes:
        expected: dict[tuple[int, int], list[str]] = {}
        for name in ACTION_NAMES:
            dr, dc = MOVES[name]
            r, c = cell[0] + dr, cell[1] + dc
            target = (r, c) if 0 <= r < n_rows and 0 <= c < n_cols else cell
            expected.setdefault(target, []).append(name)
        got = {
            target: list(data["actions"]) for _, target, data in graph.out_edges(cell, data=True)
        }
        assert got == expected  # one edge per distinct successor, actions in action order
    # the goal keeps its out-edges
    assert graph.out_degree(world.goal) >= 1
    # successor table is read from the graph
    table = world.successor_table()
    for s, a in itertools.product(range(world.n_states), range(8)):
        cell = world.cell(s)
        target = world.cell(int(table[s, a]))
        assert ACTION_NAMES[a] in graph.edges[cell, target]["actions"]


def test_corner_self_loop_is_shared() -> None:
    world = Gridworld(np.zeros((3, 3)))
    assert world.graph.edges[(0, 0), (0, 0)]["actions"] == ("N", "NE", "SW", "W", "NW")
    assert world.graph.out_degree((1, 1)) == 8
    assert not world.graph.has_edge((1, 1), (1, 1))
    assert world.step((2, 2), "SE") == (2, 2)
    assert world.step((2, 2), 0) == (1, 2)


def test_graph_edits_drive_planning() -> None:
    # Planning reads the graph: removing an action from an edge is noticed.
    world = Gridworld(np.zeros((2, 2)))
    world.graph.edges[(0, 0), (0, 1)]["actions"] = ()
    with pytest.raises(InvalidArgumentError, match="no edge for action E"):
        world.successor_table()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"lava": np.zeros(3)}, InvalidArgumentError, "2-D"),
        ({"lava": np.zeros((0, 3))}, InvalidArgumentError, "at least one cell"),
        ({"lava": [[0.0, 1.5]]}, InvalidArgumentError, r"\[0, 1\].*1\.5.*\(0, 1\)"),
        ({"lava": [[0.0, -0.1]]}, InvalidArgumentError, r"\[0, 1\]"),
        ({"lava": [[0.0, np.nan]]}, InvalidArgumentError, "finite"),
        ({"lava": [[0.0, np.inf]]}, InvalidArgumentError, "finite"),
        ({"lava": [["a", "b"]]}, InvalidTypeError, "numeric"),
        ({"lava": [[True, False]]}, InvalidTypeError, "numeric"),
        ({"lava": [[0.0, 0.0], [0.0]]}, InvalidArgumentError, "rectangular"),
        ({"horizon": 0}, InvalidArgumentError, "horizon must be an integer >= 1, got 0"),
        ({"horizon": -3}, InvalidArgumentError, "horizon"),
        ({"horizon": 2.5}, InvalidTypeError, "horizon must be an integer"),
        ({"horizon": True}, InvalidTypeError, "horizon"),
        ({"start": (3, 0)}, InvalidArgumentError, r"start must lie inside the 3 x 3 grid"),
        ({"start": (0, -1)}, InvalidArgumentError, "start"),
        ({"goal": (0, 3)}, InvalidArgumentError, "goal must lie inside"),
        ({"goal": (1.0, 1)}, InvalidTypeError, "goal"),
        ({"start": "ab"}, InvalidTypeError, "start must be a"),
        ({"start": (0, 0, 0)}, InvalidTypeError, "start"),
        ({"start": (2, 2)}, InvalidArgumentError, "start and goal must be different"),
        ({"start": (1, 1), "goal": (1, 1)}, InvalidArgumentError, "different cells"),
        ({"lava": [[0.0]]}, InvalidArgumentError, "1 x 1"),
    ],
)
def test_validation(kwargs: dict, error: type, match: str) -> None:
    args = {"lava": np.zeros((3, 3)), **kwargs}
    lava = args.pop("lava")
    with pytest.raises(error, match=match) as info:
        Gridworld(lava, **args)
    assert isinstance(info.value, CsMisspecError)


def test_cell_and_index_conversions() -> None:
    world = Gridworld(np.zeros((3, 4)))
    assert world.state_index((2, 1)) == 9
    assert world.cell(9) == (2, 1)
    with pytest.raises(InvalidArgumentError, match=r"0\.\.11"):
        world.cell(12)
    with pytest.raises(InvalidArgumentError, match="inside"):
        world.state_index((3, 0))
    with pytest.raises(InvalidArgumentError, match="one of"):
        world.step((0, 0), "UP")


# -- lava maps ------------------------------------------------------------------------------


def test_generate_lava_is_seeded_bounded_and_blobby() -> None:
    a = generate_lava((20, 20), rng=np.random.default_rng(5), clear=[(0, 0), (19, 19)])
    b = generate_lava((20, 20), rng=np.random.default_rng(5), clear=[(0, 0), (19, 19)])
    c = generate_lava((20, 20), rng=np.random.default_rng(6))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == (20, 20)
    assert a.min() >= 0.0
    assert a.max() <= 1.0
    assert a[0, 0] == 0.0
    assert a[19, 19] == 0.0
    assert 0.05 < (a > 0).mean() < 0.95  # lava and lava-free ground both present
    # blob-like: neighbouring cells are far more alike than random cells
    neighbour = np.abs(np.diff(a, axis=1)).mean()
    shuffled = np.random.default_rng(0).permutation(a.ravel()).reshape(a.shape)
    assert neighbour < 0.5 * np.abs(np.diff(shuffled, axis=1)).mean()
    assert generate_lava((3, 4), rng=np.random.default_rng(0), n_blobs=0).max() == 0.0


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"rng": 3}, InvalidTypeError, "numpy.random.Generator"),
        ({"shape": (0, 3)}, InvalidArgumentError, "H >= 1"),
        ({"shape": (3,)}, InvalidTypeError, "pair"),
        ({"n_blobs": -1}, InvalidArgumentError, "n_blobs"),
        ({"radius": (0.0, 1.0)}, InvalidArgumentError, "radius"),
        ({"radius": (2.0, 1.0)}, InvalidArgumentError, "radius"),
        ({"peak": (-0.1, 1.0)}, InvalidArgumentError, "peak"),
        ({"floor": 1.0}, InvalidArgumentError, "floor"),
        ({"clear": [(5, 5)]}, InvalidArgumentError, "clear cell"),
    ],
)
def test_generate_lava_validation(kwargs: dict, error: type, match: str) -> None:
    args = {"shape": (4, 4), "rng": np.random.default_rng(0), **kwargs}
    shape = args.pop("shape")
    with pytest.raises(error, match=match):
        generate_lava(shape, **args)


@given(lava_grids(max_rows=5, max_cols=5))
def test_lava_round_trips_exactly(
    tmp_path_factory: pytest.TempPathFactory, grid: np.ndarray
) -> None:
    folder = tmp_path_factory.mktemp("lava")
    for name in ("grid.npy", "grid.csv", "grid.txt"):
        path = folder / name
        save_lava(path, grid)
        loaded = load_lava(path)
        assert loaded.tobytes() == grid.tobytes()
        assert not loaded.flags.writeable


def test_load_text_grid_by_hand(tmp_path: Path) -> None:
    path = tmp_path / "lava.txt"
    path.write_text("# a comment\n0 0.5 1\n\n0.25, 0.125 ,0\n")
    assert load_lava(path).tolist() == [[0.0, 0.5, 1.0], [0.25, 0.125, 0.0]]
    world = Gridworld(load_lava(path))
    assert world.shape == (2, 3)


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("bad.csv", "0,0.5\n0,abc\n", r"line 2: 'abc' is not a number"),
        ("ragged.csv", "0,0.5,0\n0,0\n", r"line 2: 2 values, but the first row has 3"),
        ("empty.txt", "# only a comment\n\n", "no grid rows"),
        ("range.csv", "0,1.5\n", r"\[0, 1\]"),
        ("nan.csv", "0,nan\n", "finite"),
        ("bad.npy", "not a numpy file", "not a readable .npy"),
    ],
)
def test_load_malformed_files(tmp_path: Path, name: str, content: str, match: str) -> None:
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(InvalidArgumentError, match=match) as info:
        load_lava(path)
    assert name in str(info.value)


def test_load_and_save_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        load_lava(tmp_path / "missing.npy")
    with pytest.raises(InvalidArgumentError, match=r"\.npy, \.csv or \.txt"):
        load_lava(tmp_path / "lava.json")
    with pytest.raises(InvalidArgumentError, match=r"\.npy, \.csv or \.txt"):
        save_lava(tmp_path / "lava.json", [[0.0]])
    np.save(tmp_path / "cube.npy", np.zeros((2, 2, 2)))
    with pytest.raises(InvalidArgumentError, match="2-D"):
        load_lava(tmp_path / "cube.npy")
    np.save(tmp_path / "obj.npy", np.array([[object()]]), allow_pickle=True)
    with pytest.raises(InvalidArgumentError, match="not a readable"):
        load_lava(tmp_path / "obj.npy")
    with pytest.raises(InvalidArgumentError, match=r"\[0, 1\]"):
        save_lava(tmp_path / "x.csv", [[2.0]])


# -- environments ---------------------------------------------------------------------------


def test_paper_gridworlds_are_fixed() -> None:
    first, second = paper_gridworlds(), paper_gridworlds()
    assert len(first) == 4
    for a, b in zip(first, second, strict=True):
        assert a.shape == (20, 20)
        assert (a.start, a.goal, a.horizon) == ((0, 0), (19, 19), 35)
        assert np.array_equal(a.lava, b.lava)
        assert a.lava[0, 0] == 0.0
        assert a.lava[19, 19] == 0.0
        assert a.lava.max() > 0.5
    assert len({w.lava.tobytes() for w in first}) == 4
    for world in first:  # a master set rich enough for the randomised experiments
        assert len(master_choice_set(world, circle_prior())) >= 6


def test_seeded_gridworld_is_the_recipe_of_the_builtin_worlds() -> None:
    from csmisspec_theory.worlds.gridworld import GOAL_BIAS_SEED, PAPER_SEEDS, generate_lava

    for seed, world in zip(PAPER_SEEDS, paper_gridworlds(), strict=True):
        assert np.array_equal(seeded_gridworld(seed).lava, world.lava)
    fifth = goal_bias_gridworld()
    own = seeded_gridworld(GOAL_BIAS_SEED, (10, 10), horizon=10)
    assert np.array_equal(own.lava, fifth.lava)
    assert (own.horizon, own.start, own.goal) == (fifth.horizon, fifth.start, fifth.goal)
    # the recipe, spelled out: the generator's defaults, the two corners cleared
    lava = generate_lava((6, 9), rng=np.random.default_rng(11), clear=[(0, 0), (5, 8)])
    world = seeded_gridworld(11, (6, 9), horizon=7)
    assert np.array_equal(world.lava, lava)
    assert (world.horizon, world.goal) == (7, (5, 8))
    for bad in (-1, 1.5, True, "3"):
        with pytest.raises(InvalidArgumentError, match="seed must be a non-negative integer"):
            seeded_gridworld(bad)  # type: ignore[arg-type]


def test_goal_bias_world_properties() -> None:
    world = goal_bias_gridworld()
    theta_star = default_theta_star()
    assert world.lava[world.start] == 0.0
    assert world.lava[world.goal] == 0.0
    # the goal is nearly a horizon away
    assert (
        world.horizon - 2
        <= max(abs(world.goal[0] - world.start[0]), abs(world.goal[1] - world.start[1]))
        <= world.horizon
    )
    master = master_choice_set(world, circle_prior())
    at_goal = [t for t in master if t.ends_at_goal]
    lava_free = [t for t in master if not t.ends_at_goal and t.features[0] == 0.0]
    assert at_goal
    assert lava_free
    for t in at_goal:
        assert t.features[0] >= 1.0  # substantial lava on every goal-ending trajectory
    worst_free = min(t.return_under(theta_star) for t in lava_free)
    best_goal = max(t.return_under(theta_star) for t in at_goal)
    assert worst_free > best_goal + 1e-9
    # by hand: lava-free for the whole horizon costs horizon · √½
    assert worst_free == pytest.approx(-world.horizon * np.sqrt(0.5), abs=1e-12)
    # and the goal-bias tuple is B2 under the package's classifier
    from csmisspec_theory.core.choices import MisspecificationClass, classify

    result = classify(master, at_goal, lambda t: t.return_under(theta_star), tol=1e-9)
    assert result.code is MisspecificationClass.B2


# -- strategies -----------------------------------------------------------------------------


@given(gridworlds(min_rows=1, max_rows=1, min_cols=1, max_cols=3, corners=True))
def test_strategy_builds_valid_one_row_worlds(world: Gridworld) -> None:
    assert world.shape[0] == 1
    assert world.shape[1] >= 2
    assert world.goal == (0, world.shape[1] - 1)


def test_strategy_rejects_impossible_requests() -> None:
    with pytest.raises(InvalidArgument, match="1 x 1"):
        gridworlds(max_rows=1, max_cols=1).validate()
    with pytest.raises(InvalidArgument, match="must not exceed"):
        gridworlds(min_rows=4, max_rows=2).validate()
    with pytest.raises(InvalidArgument, match="integer"):
        gridworlds(max_horizon=2.5).validate()  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match=">= 1"):
        lava_grids(min_cols=0).validate()
