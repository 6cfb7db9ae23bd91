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
