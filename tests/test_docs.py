"""The documentation cannot rot: its examples run, and the reference covers the public API.

* Every ``docs/examples/*.py`` (embedded in the tutorial and how-to pages with snippets) runs as
  a user would run it: a fresh interpreter, warnings as errors, in a scratch directory. An
  example that uses a public name ``cs.NAME`` not (yet) exported by ``csmisspec_theory`` is
  skipped, naming what is missing; nothing else skips it.
* Every name in ``csmisspec_theory.__all__`` is documented by a ``::: module`` directive of the
  reference pages (the module's ``__all__`` lists it), and every snippet the pages include
  exists.
"""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

import csmisspec_theory as cs

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXAMPLES = sorted((DOCS / "examples").glob("*.py"))
# Arguments that keep an example within seconds.
ARGS = {"large_experiment.py": ["200", "2"]}


def _missing_names(source: str) -> list[str]:
    used = sorted(set(re.findall(r"\bcs\.([A-Za-z_]\w*)", source)))
    return [name for name in used if not hasattr(cs, name)]


def _printed_in_pages(example: Path) -> list[str]:
    """The ``text`` blocks that pages mark as output of ``example``."""
    marker = f"<!-- output of docs/examples/{example.name} -->"
    blocks = []
    for page in DOCS.rglob("*.md"):
        text = page.read_text(encoding="utf-8")
        for match in re.finditer(re.escape(marker) + r"\n```text\n(.*?)```", text, flags=re.S):
            blocks.append(match.group(1))
    return blocks


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(example: Path, tmp_path: Path) -> None:
    missing = _missing_names(example.read_text(encoding="utf-8"))
    if missing:
        pytest.skip(f"csmisspec_theory does not export {missing} yet")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONWARNINGS="error")
    done = subprocess.run(
        [sys.executable, str(example), *ARGS.get(example.name, [])],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, f"{example.name} failed:\n{done.stdout}\n{done.stderr}"
    assert done.stdout.strip(), f"{example.name} printed nothing"
    # Output shown in the pages is what the example prints (each line, in order).
    printed = done.stdout.splitlines()
    for block in _printed_in_pages(example):
        lines = iter(printed)
        for shown in block.splitlines():
            assert any(line == shown for line in lines), (
                f"the docs show {shown!r} as output of {example.name}, which printed:\n"
                + done.stdout
            )


def test_examples_exist() -> None:
    assert len(EXAMPLES) >= 5


def _reference_modules() -> list[str]:
    text = "\n".join(p.read_text(encoding="utf-8") for p in (DOCS / "reference").glob("*.md"))
    return re.findall(r"^::: ([\w.]+)", text, flags=re.MULTILINE)


def test_every_public_name_is_in_the_reference() -> None:
    documented: set[str] = set()
    for target in _reference_modules():
        try:
            module = importlib.import_module(target)
        except ModuleNotFoundError:  # an object: ``::: package.module.NAME``
            documented.add(target.rsplit(".", 1)[-1])
            continue
        documented.update(getattr(module, "__all__", ()))
        # mkdocstrings also renders the module's own public attributes (e.g. constants that are
        # not in its __all__); objects imported from elsewhere are not rendered there.
        documented.update(
            name
            for name, value in vars(module).items()
            if not name.startswith("_")
            and not isinstance(value, types.ModuleType)
            and getattr(value, "__module__", target) == target
        )
    missing = sorted(set(cs.__all__) - documented - {"__version__"})
    assert not missing, f"public names without a reference entry: {missing}"


def test_every_snippet_exists() -> None:
    pages = [p for p in DOCS.rglob("*.md") if "generated" not in p.parts]
    for page in pages:
        for target in re.findall(
            r'^\s*--8<-- "([^"]+)"', page.read_text(encoding="utf-8"), flags=re.M
        ):
            if "/generated/" in target:
                continue  # written at build time by docs/hooks/reproduction.py
            path = target.split(":", 1)[0]  # "file.py:section" includes a section
            assert (ROOT / path).is_file(), f"{page.relative_to(ROOT)} includes {target}"


def test_goal_bias_figures_quoted_in_the_prose_are_current(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The C8 figures the README, the pages and the docstring quote are what the code computes."""
    import runpy

    from csmisspec_theory.reproduction import (
        check_goal_bias_world,
        evaluate_setup,
        goal_bias_tuple,
        setup_world,
    )

    prior = cs.circle_prior()
    setup = setup_world("g", cs.goal_bias_gridworld(), prior, cs.default_theta_star())
    robot, human = goal_bias_tuple(setup)
    res = evaluate_setup(setup, robot, human, 1.0)
    at_two = evaluate_setup(setup, robot, human, 2.0)
    experiments = ROOT / "experiments"
    scan_module = runpy.run_path(str(experiments / "goal_bias_worlds.py"))
    scan = scan_module["main"](scan_module["Config"]())
    goal_module = runpy.run_path(str(experiments / "goal_bias.py"))
    sweep = goal_module["sweep"](goal_module["Config"]())
    capsys.readouterr()
    assert scan.most_negative == cs.worlds.gridworld.GOAL_BIAS_SEED
    assert len(scan.opposite_sign) == 1  # "only one world of the 979"

    def minus(text: str) -> str:
        return text.replace("-", "−")

    k_gaps = [k for k in range(sweep.ks[0], sweep.ks[-1] + 1) if k not in sweep.ks]
    figures = {
        "ΔH": minus(f"{res.entropy_change[0]:.3f}"),
        "regret": f"{res.regret[0]:.3f}",
        "mean lava R": minus(f"{res.mean_r[0, 0]:.2f}"),
        "mean lava H": minus(f"{res.mean_h[0, 0]:.2f}"),
        "ΔH at β = 2": f"+{at_two.entropy_change[0]:.3f} at",
        "valid": f"{scan.valid} worlds meet",
        "both": f"both hold in {len(scan.c8)};",
        "regret > 0": f"positive in {scan.regret_positive}",
        "ΔH < 0": f"negative in {scan.entropy_negative},",
        "ΔH > 0": f"{scan.valid - scan.entropy_negative} of the {scan.valid} worlds give",
        "opposite seed": f"(seed {scan.opposite_sign[0][0]})",
        "β range": f"from {sweep.betas[0]} to {sweep.betas[-1]} (steps of 0.01",
        "K range": f"from {sweep.ks[0]} to {sweep.ks[-1]} except "
        + ", ".join(map(str, k_gaps[:-1]))
        + f" and {k_gaps[-1]}.",
    }
    page = " ".join((DOCS / "reproduction" / "index.md").read_text(encoding="utf-8").split())
    for name, text in figures.items():
        assert " ".join(text.split()) in page, (name, text)
    assert len(sweep.betas) == round((sweep.betas[-1] - sweep.betas[0]) / 0.01) + 1  # no gaps
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    assert f"of {scan.valid} random 10 × 10 worlds" in readme
    assert f"requirements, {len(scan.c8)} show it" in readme
    assert f"{figures['ΔH']} and {figures['regret']} against" in readme
    conventions = (DOCS / "explanation" / "conventions.md").read_text(encoding="utf-8")
    assert f"{len(scan.c8)} of the {scan.valid} show it" in " ".join(conventions.split())
    docstring = " ".join((cs.goal_bias_gridworld.__doc__ or "").split())
    check = check_goal_bias_world(setup)
    assert f"{scan.valid} of the seeds" in docstring
    assert f"{len(scan.c8)} of those show C8" in docstring
    assert f"{scan.valid - scan.entropy_negative} of the {scan.valid} worlds" in docstring
    assert f"the least lava count is {check.min_goal_lava:.2f}" in docstring
    best_goal = float(setup.values[human[0]].max())
    assert minus(f"2 − √½ (10 + {check.min_goal_lava:.2f}) ≈ {best_goal:.2f}") in docstring
