"""The paper reproduction: CLI smoke run, outputs, exact claims, determinism, interruption."""

from __future__ import annotations

import csv
import dataclasses
import json
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import csmisspec_theory as cs
from csmisspec_theory.cli import main
from csmisspec_theory.plotting import FIGURES
from csmisspec_theory.reproduction import (
    GoalBiasWorldCheck,
    ReproductionConfig,
    WorldSetup,
    check_goal_bias_world,
    evaluate_setup,
    exact_enumeration,
    goal_bias_tuple,
    reproduce,
    setup_world,
)
from csmisspec_theory.reproduction.config import PAPER

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"
TEXT_OUTPUTS = [
    "samples.csv",
    "samples_large.csv",
    "summary.md",
    "claims.md",
    "classes.csv",
    "classes.md",
    "exact.csv",
    "exact.md",
    "goal_bias.csv",
    "goal_bias.md",
    "table2_entropy.csv",
    "table2_entropy.md",
    "table3_regret.csv",
    "table3_regret.md",
    "table4_regret.csv",
    "table4_regret.md",
    "distance.csv",
    "distance.md",
]


@pytest.fixture(scope="module")
def smoke_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("smoke") / "results"
    result = CliRunner().invoke(main, ["reproduce", "--smoke", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "Open" in result.output
    return out


def test_every_output_exists(smoke_dir: Path) -> None:
    names = {p.name for p in smoke_dir.iterdir()}
    expected = {*TEXT_OUTPUTS, "claims.json", "metadata.json", *FIGURES}
    assert expected <= names
    assert not [p for p in smoke_dir.parent.iterdir() if "partial" in p.name]


def test_per_sample_csv_is_well_formed(smoke_dir: Path) -> None:
    with (smoke_dir / "samples.csv").open() as f:
        rows = list(csv.DictReader(f))
    cfg = ReproductionConfig.smoke()
    assert len(rows) == 4 * 5 * cfg.tuples_per_class
    for row in rows:
        assert row["class"] in {"A1", "A2", "A3", "B2", "B3"}
        assert np.isfinite(float(row["entropy_change"]))
        assert np.isfinite(float(row["regret"]))
        robot = {int(x) for x in row["robot"].split()}
        assert int(row["human_choice"]) in robot
        assert int(row["size_r"]) == len(robot)
    assert {"mean_h_lava", "mean_r_alive", "tuple_id", "world"} <= set(rows[0])


def test_pngs_open(smoke_dir: Path) -> None:
    import matplotlib.image as mpimg

    for name in FIGURES:
        img = mpimg.imread(smoke_dir / name)
        assert img.ndim == 3
        assert img.shape[0] > 100
        assert img.shape[1] > 100


def test_exact_claims_hold_and_every_claim_is_decided(smoke_dir: Path) -> None:
    claims = json.loads((smoke_dir / "claims.json").read_text())
    assert set(claims) == {f"C{i}" for i in range(1, 10)}
    for cid in ("C1", "C2", "C3", "C7", "C8", "C9"):
        assert claims[cid]["holds"] is True, (cid, claims[cid]["value"])
    # C8 also reports the paper's sign reading that explains C4 (ΔH negated), and it fails there
    c8 = claims["C8"]
    assert c8["with_opposite_sign_convention"] == {
        "class B2, ΔH < 0, regret > 0": c8["value"]["entropy_change"] > 0
    }
    assert "selected for this outcome" in c8["note"]
    for c in claims.values():
        assert c["holds"] in (True, False)
        assert c["statistic"]
    md = (smoke_dir / "claims.md").read_text()
    assert all(f"| C{i} |" in md for i in range(1, 10))


def test_summary_explains_itself_to_a_reader_alone(smoke_dir: Path) -> None:
    """Issue 24: summary.md defines ΔH and regret, names both deviations, shows the distance."""
    summary = (smoke_dir / "summary.md").read_text(encoding="utf-8")
    assert "ΔH = H(B_H) − H(B_R)" in summary
    assert "negative regret: the misspecified robot did better than the reference" in summary
    assert summary.count("(../docs/reproduction/index.md#the-sensitivity-study)") == 3
    assert "**Deviation: the signs.**" in summary
    assert "**Deviation: the size.**" in summary
    assert "## Distance to the paper" in summary
    assert "RMS z =" in summary
    claims_md = (smoke_dir / "claims.md").read_text(encoding="utf-8")
    assert "\\u2212" not in claims_md
    assert '"B3 − A3"' in claims_md
    # C8 holds; its diagnostic (another sign convention, not the claim) is not a bold **no**
    c8 = claims_md.split("## C8:")[1].split("\n## ")[0]
    assert "*Holds:* yes" in c8
    diagnostic = next(line for line in c8.splitlines() if line.startswith("*Diagnostic"))
    assert "**no**" not in diagnostic
    assert "would" in diagnostic


def test_distance_rows_match_the_tables_and_the_paper(smoke_dir: Path) -> None:
    """distance.csv recomputed from table2–4 and goal_bias CSVs and the paper's figures."""
    with (smoke_dir / "distance.csv").open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8 + 8 + 12 + 2
    for key in ("table2_entropy", "table3_regret", "table4_regret"):
        with (smoke_dir / f"{key}.csv").open(newline="", encoding="utf-8") as f:
            ours = {r["class"]: r for r in csv.DictReader(f)}
        for row in (r for r in rows if r["table"] == key):
            x = float(ours[row["row"]][f"{row['statistic']} (ours)"])
            p = PAPER[key][row["row"]][row["statistic"]]
            s = PAPER[key][row["row"]]["std"]
            assert float(row["ours"]) == x
            assert float(row["paper"]) == p
            assert float(row["z"]) == pytest.approx((x - p) / s, rel=1e-12)
            assert (row["signs_agree"] == "True") == (np.sign(x) == np.sign(p))
    claims = json.loads((smoke_dir / "claims.json").read_text())
    z = [float(r["z"]) for r in rows]
    overall = claims["C1"]["paper"]["distance"]["all_tables"]
    assert overall["rms_z"] == pytest.approx(float(np.sqrt(np.mean(np.square(z)))), rel=1e-12)
    assert claims["C8"]["paper"]["reported"] == PAPER["goal_bias"]
    goal = [r for r in rows if r["table"] == "goal_bias"]
    assert float(goal[1]["z"]) == pytest.approx(
        (claims["C8"]["value"]["regret"] - 0.666) / 0.6395, rel=1e-12
    )


def test_piped_progress_names_the_claims_step(tmp_path: Path) -> None:
    lines: list[str] = []
    reproduce(dataclasses.replace(ReproductionConfig.smoke(), figures=False), tmp_path,
              progress=lines.append)  # fmt: skip
    during = [line for line in lines if "tables and claims: deciding" in line]
    assert [line.split("deciding ")[1].split(" ")[0] for line in during] == [
        f"C{i}" for i in range(1, 10)
    ]
    assert lines[-1].startswith("[6/6] tables and claims done")


def test_same_seed_same_bytes(tmp_path: Path, smoke_dir: Path) -> None:
    out = tmp_path / "again"
    reproduce(ReproductionConfig.smoke(), out)
    for name in [*TEXT_OUTPUTS, "claims.json"]:
        assert (out / name).read_bytes() == (smoke_dir / name).read_bytes(), name


def test_other_seed_other_samples(tmp_path: Path, smoke_dir: Path) -> None:
    cfg = ReproductionConfig(**{**ReproductionConfig.smoke().__dict__, "seed": 1, "figures": False})
    reproduce(cfg, tmp_path)
    assert (tmp_path / "samples.csv").read_bytes() != (smoke_dir / "samples.csv").read_bytes()


def test_interrupted_run_leaves_no_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from csmisspec_theory import plotting

    def interrupt(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(plotting, "write_figures", interrupt)
    out = tmp_path / "results"
    with pytest.raises(KeyboardInterrupt):
        reproduce(ReproductionConfig.smoke(), out)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--beta", "-1"], "beta"),
        (["--tuples-per-class", "3", "--a3-mode", "symmetric"], "even"),
        (["--theta-star-index", "72"], "theta_star_index"),
        (["--exact-n", "13"], "exact-n"),
    ],
)
def test_cli_user_errors_are_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    result = CliRunner().invoke(main, ["reproduce", "--out", str(tmp_path / "o"), *args])
    assert result.exit_code != 0
    assert message in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "o").exists()


def test_array_evaluation_equals_pair_evaluation() -> None:
    """Two implementations: the experiments' array path and the public evaluate_pairs."""
    prior = cs.circle_prior(24)
    ts = cs.default_theta_star(24)
    setup = setup_world("w", cs.paper_gridworlds()[1], prior, ts)
    rng = np.random.default_rng(7)
    pairs = [
        p for code in ("A1", "A3", "B2", "B3") for p in cs.sample_tuples(setup.values, code, 3, rng)
    ]
    r = np.zeros((len(pairs), len(setup.master)), dtype=bool)
    h = np.zeros_like(r)
    for i, (a, b) in enumerate(pairs):
        r[i, list(a)] = True
        h[i, list(b)] = True
    arrays = evaluate_setup(setup, r, h, 1.0)
    objects = cs.evaluate_pairs(setup.world, setup.master, pairs, ts, prior, 1.0)
    for i, ev in enumerate(objects):
        assert ev.entropy_change == arrays.entropy_change[i]
        assert ev.regret == arrays.regret[i]
        assert ev.human_choice_index == arrays.human_choice[i]
        assert ev.classification.code is arrays.classification.classes()[i]


def test_exact_enumeration_matches_brute_force() -> None:
    """Exact mode's cached lookups agree with evaluating every pair directly (n = 4)."""
    prior = cs.circle_prior(24)
    ts = cs.default_theta_star(24)
    setup = setup_world("w", cs.paper_gridworlds()[0], prior, ts)
    ex = exact_enumeration(setup, 1.0, 4)
    sub = setup.master[:4]
    total: dict[str, list[float]] = {}
    for rmask in range(1, 16):
        for hmask in range(1, 16):
            robot = [i for i in range(4) if rmask >> i & 1]
            human = [i for i in range(4) if hmask >> i & 1]
            c = cs.classify(robot, human, dict(enumerate(setup.values[:4])), tol=1e-9)
            if c.detectable:
                continue
            ev = cs.evaluate_pairs(setup.world, sub, [(robot, human)], ts, prior, 1.0)[0]
            total.setdefault(str(c.code), []).append(ev.regret)
    assert ex.pairs == 225
    for code, values in total.items():
        assert ex.counts[code] == len(values)
        assert ex.mean_regret[code] == pytest.approx(float(np.mean(values)), abs=1e-12)
    assert ex.a1a2_expected_regret == 0.0
    assert ex.condition_violations == 0


@pytest.mark.parametrize(
    "script",
    ["randomized_classes.py", "goal_bias.py", "goal_bias_worlds.py", "exact_enumeration.py"],
)
def test_experiment_scripts_smoke(script: str, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    monkeypatch.setattr(sys, "argv", [script, "--smoke"])
    runpy.run_path(str(EXPERIMENTS / script), run_name="__main__")
    assert capsys.readouterr().out.strip()


def test_cli_empty_out_is_a_usage_error() -> None:
    result = CliRunner().invoke(main, ["reproduce", "--out", "  "])
    assert result.exit_code == 2
    assert "must not be empty" in result.output


def test_smoke_preset_keeps_explicit_options(tmp_path: Path) -> None:
    out = tmp_path / "o"
    args = ["reproduce", "--smoke", "--beta", "2.5", "--no-figures", "--out", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    config = json.loads((out / "metadata.json").read_text())["config"]
    assert config["beta"] == 2.5
    assert config["figures"] is False
    assert config["k"] == ReproductionConfig.smoke().k  # from the preset


def _strict_json(text: str) -> object:
    def reject(name: str) -> None:
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=reject)


def test_claims_without_exact_pairs_are_decided_from_the_data_there_is(tmp_path: Path) -> None:
    """With exact_n = 1 the exact mode has no A1, A2 or A3 pairs (one element): C3 and C9 are
    decided by the sampled mixtures alone, not failed by an empty class, and the JSON stays
    strict (no NaN)."""
    base = ReproductionConfig.smoke().__dict__
    reproduce(ReproductionConfig(**{**base, "exact_n": 1, "figures": False}), tmp_path)
    claims = _strict_json((tmp_path / "claims.json").read_text())
    assert isinstance(claims, dict)
    assert claims["C3"]["value"]["exact"] == []
    assert claims["C3"]["holds"] is True
    assert claims["C9"]["value"]["exact"] == []
    assert claims["C9"]["holds"] is True


def test_c9_uses_its_own_swap_closed_a3_tuples(smoke_dir: Path) -> None:
    claims = json.loads((smoke_dir / "claims.json").read_text())
    n = claims["C9"]["n"]
    assert n["sampled_a3_tuples"] == 4 * ReproductionConfig.smoke().tuples_per_class
    assert claims["C9"]["value"]["sampled"] == [0.0, 0.0, 0.0, 0.0]
    assert (
        claims["C3"]["n"]["sampled_a1_tuples_and_swaps"]
        == 8 * ReproductionConfig.smoke().tuples_per_class
    )


@pytest.mark.parametrize(
    ("script", "args", "message"),
    [
        ("exact_enumeration.py", ["--n", "0"], "n must be between 1 and 12"),
        ("exact_enumeration.py", ["--n", "13"], "n must be between 1 and 12"),
        ("goal_bias.py", ["--beta", "-1"], "beta"),
        ("goal_bias_worlds.py", ["--size", "1"], "size must be 2 to 40, got 1"),
        ("goal_bias_worlds.py", ["--size", "100000"], "size must be 2 to 40"),
        ("goal_bias_worlds.py", ["--seeds", "0"], "seeds must be at least 1, got 0"),
        ("goal_bias_worlds.py", ["--horizon", "0"], "horizon must be an integer >= 1"),
        # β is checked before any work, even when no world would reach the posterior
        ("goal_bias_worlds.py", ["--beta", "-1", "--size", "20", "--horizon", "35"], "beta"),
        ("randomized_classes.py", ["--worlds", "7"], "world indices must be 0 to 3, got 7"),
        ("randomized_classes.py", ["--worlds"], "no world chosen"),
        ("randomized_classes.py", ["--worlds", "0", "0"], "a world is chosen twice"),
        ("randomized_classes.py", ["--lava", "missing.npy"], "No such file"),
        ("goal_bias.py", ["--lava", "missing.txt"], "No such file"),
        ("goal_bias.py", ["--horizon", "12"], "horizon applies to a world of your own"),
        ("goal_bias.py", ["--sweep", "--theta-star-index", "3"], "drop --theta-star-index"),
    ],
)
def test_experiment_scripts_reject_bad_input_in_one_line(
    script: str, args: list[str], message: str, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setattr(sys, "argv", [script, *args])
    with pytest.raises(SystemExit) as exit_info:
        runpy.run_path(str(EXPERIMENTS / script), run_name="__main__")
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def test_goal_bias_world_scan_finds_the_packaged_world(
    monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """Scanning the seeds around GOAL_BIAS_SEED finds the packaged world showing C8."""
    module = runpy.run_path(str(EXPERIMENTS / "goal_bias_worlds.py"))
    seed = cs.worlds.gridworld.GOAL_BIAS_SEED
    scan = module["main"](module["Config"](first_seed=seed - 2, seeds=5))
    assert [row[0] for row in scan.c8] == [seed]
    assert scan.most_negative == seed
    assert 0 < len(scan.c8) <= scan.regret_positive <= scan.valid <= scan.scanned == 5
    assert f"most negative ΔH: {seed}" in capsys.readouterr().out


def _setup(world: cs.Gridworld) -> WorldSetup:
    prior = cs.circle_prior()
    return setup_world("w", world, prior, cs.default_theta_star())


def _corridor(lava: list[float]) -> cs.Gridworld:
    """A 1 × n corridor from the left end to the right end with horizon n − 1."""
    return cs.Gridworld(np.array([lava]), horizon=len(lava) - 1)


ROOT_HALF = np.sqrt(0.5)


def test_check_goal_bias_world_measures_hand_built_corridors() -> None:
    # 1 × 5, lava 1 on the three middle cells, horizon 4. The only goal-ending trajectory is
    # E E E E (lava 3, 4 moves): 2 − 7√½ under θ*. Staying put (lava-free, 4 moves, optimal for
    # w_lava = −1, w_alive = 0) earns −4√½, which beats it by 3√½ − 2 ≈ 0.12.
    passing = check_goal_bias_world(_setup(_corridor([0, 1, 1, 1, 0])))
    assert passing.ends_clear
    assert (passing.goal_ending, passing.lava_free) == (1, 1)
    assert passing.min_goal_lava == 3.0
    assert passing.margin == pytest.approx(3 * ROOT_HALF - 2, abs=1e-12)
    assert passing.ok
    # The same with lava 0.8: the lava-free stay exists but loses, by 2.4√½ − 2 ≈ −0.30 (the
    # SPEC §3 failure on the paper's 20 × 20 worlds).
    losing = check_goal_bias_world(_setup(_corridor([0, 0.8, 0.8, 0.8, 0])))
    assert (losing.goal_ending, losing.lava_free) == (1, 1)
    assert losing.min_goal_lava == pytest.approx(2.4, abs=1e-12)
    assert losing.margin == pytest.approx(2.4 * ROOT_HALF - 2, abs=1e-12)
    assert not losing.ok
    hot_start = check_goal_bias_world(_setup(_corridor([0.5, 1, 1, 1, 0])))
    assert not hot_start.ends_clear
    # The goal out of reach within the horizon: no goal-ending trajectory at all.
    far = check_goal_bias_world(_setup(cs.Gridworld(np.zeros((4, 4)), horizon=2)))
    assert far.goal_ending == 0
    assert far.min_goal_lava == np.inf
    assert far.margin == np.inf
    assert not far.ok
    with pytest.raises(cs.InvalidArgumentError, match="no master-set trajectory ends at the goal"):
        goal_bias_tuple(_setup(cs.Gridworld(np.zeros((4, 4)), horizon=2)))


def test_goal_bias_check_ok_needs_every_requirement() -> None:
    base = GoalBiasWorldCheck(
        ends_clear=True, goal_ending=1, min_goal_lava=1.0, lava_free=1, margin=0.5
    )
    assert base.ok  # a lava count of exactly 1 is enough
    for broken in (
        {"ends_clear": False},
        {"goal_ending": 0},
        {"min_goal_lava": 0.999},
        {"lava_free": 0},
        {"margin": 1e-9},  # within the tie tolerance: not beaten
        {"margin": -1.0},
    ):
        assert not dataclasses.replace(base, **broken).ok, broken


def test_check_goal_bias_world_on_the_fifth_and_a_paper_world() -> None:
    fifth = check_goal_bias_world(_setup(cs.goal_bias_gridworld()))
    assert fifth.ok
    # SPEC §3: impossible on a 20 × 20 paper world with horizon 35
    assert not check_goal_bias_world(_setup(cs.paper_gridworlds()[0])).ok


def test_experiment_scripts_take_worlds_of_your_own(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """A lava file of the packaged fifth world gives the packaged numbers; one paper world too."""
    fifth = tmp_path / "fifth.npy"
    cs.save_lava(fifth, cs.goal_bias_gridworld().lava)
    module = runpy.run_path(str(EXPERIMENTS / "goal_bias.py"))
    own = module["main"](module["Config"](lava=str(fifth), horizon=10))
    packaged = module["main"](module["Config"]())
    assert own == packaged
    assert capsys.readouterr().out.count("SPEC §3 requirements met") == 2

    paper = tmp_path / "w2.txt"
    cs.save_lava(paper, cs.paper_gridworlds()[2].lava)
    module = runpy.run_path(str(EXPERIMENTS / "randomized_classes.py"))
    config = module["Config"]
    by_file = module["main"](config(k=24, per_class=2, worlds=(), lava=(str(paper),)))
    by_index = module["main"](config(k=24, per_class=2, worlds=(2,)))
    assert by_file == by_index


def _script(name: str) -> dict:
    return runpy.run_path(str(EXPERIMENTS / name))


def _config(module: dict, argv: list[str]) -> object:
    from csmisspec_theory.reproduction import script_config

    return script_config(module["Config"], module["parser"]().parse_args(argv), module["SMOKE"])


def test_script_options_reach_the_configuration() -> None:
    rc = _script("randomized_classes.py")
    cfg = _config(
        rc,
        [
            "--seed", "3", "--per-class", "4", "--k", "36", "--beta", "0.5",
            "--theta-star-index", "2", "--worlds", "1", "3", "--lava", "a.npy", "b.txt",
            "--a2-mode", "independent", "--a3-mode", "symmetric",
        ],
    )  # fmt: skip
    assert cfg == rc["Config"](
        seed=3, per_class=4, k=36, beta=0.5, theta_star_index=2, worlds=(1, 3),
        lava=("a.npy", "b.txt"), a2_mode="independent", a3_mode="symmetric",
    )  # fmt: skip
    assert _config(rc, []) == rc["Config"]()
    gb = _script("goal_bias.py")
    assert _config(gb, ["--lava", "w.npy", "--horizon", "12", "--sweep"]) == gb["Config"](
        lava="w.npy", horizon=12, sweep=True
    )
    assert _config(gb, []) == gb["Config"]()
    scan = _script("goal_bias_worlds.py")
    assert _config(
        scan, ["--first-seed", "5", "--seeds", "7", "--size", "8", "--horizon", "9"]
    ) == (scan["Config"](first_seed=5, seeds=7, size=8, horizon=9))
    ex = _script("exact_enumeration.py")
    assert _config(ex, ["--n", "4"]) == ex["Config"](n=4)


@pytest.mark.parametrize(
    "script",
    ["randomized_classes.py", "goal_bias.py", "goal_bias_worlds.py", "exact_enumeration.py"],
)
def test_smoke_preset_fills_only_what_is_not_given(script: str) -> None:
    module = _script(script)
    smoke = module["SMOKE"]
    assert _config(module, ["--smoke"]) == module["Config"](**smoke)
    # an explicit option wins over the preset
    name = next(iter(smoke))
    flag = "--" + name.replace("_", "-")
    explicit = smoke[name] + 1
    cfg = _config(module, ["--smoke", flag, str(explicit)])
    assert getattr(cfg, name) == explicit
    assert cfg == module["Config"](**{**smoke, name: explicit})


def test_randomized_script_symmetric_a3_has_zero_mean_regret(
    monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """--a3-mode symmetric reaches the sampler: a swap-closed A3 draw has mean regret 0 (C9)."""
    argv = ["randomized_classes.py", "--smoke", "--a3-mode", "symmetric", "--worlds", "0"]
    monkeypatch.setattr(sys, "argv", argv)
    runpy.run_path(str(EXPERIMENTS / "randomized_classes.py"), run_name="__main__")
    rows = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines()[1:]}
    assert float(rows["A3"][4]) == 0.0
    assert float(rows["A1"][4]) == -float(rows["A2"][4])  # mirror mode: A2 = swaps of A1
