"""The house's shape (issue 10): layers import only downwards; modules stay small.

Layers, from the bottom: ``errors``/``validation``/``version``/``simd``; ``core`` (the formal layer,
domain-free); ``worlds``; ``models`` (humans and robots); ``feedback``; ``reproduction`` and
``sweeps`` and ``plotting`` (it draws what a run computed); then ``strategies`` and the command
line. A module may import its own
layer and the layers below, never one above (the package's ``__init__`` re-exports from all).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "csmisspec_theory"

LAYERS: dict[str, int] = {
    "errors": 0,
    "validation": 0,
    "version": 0,
    "simd": 0,
    "core": 1,
    "worlds": 2,
    "models": 3,
    "feedback": 4,
    "reproduction": 5,
    "sweeps": 5,
    "plotting": 5,
    "experiments": 6,
    "strategies": 6,
    "cli": 7,
    "__main__": 8,
}

LONG_MODULE_REASONS: dict[str, str] = {}
"""Modules allowed past ~500 lines, each with its reason (none today)."""


def _modules() -> list[Path]:
    return sorted(
        p for p in PACKAGE.rglob("*.py") if p.name != "__init__.py" or p.parent != PACKAGE
    )


def _layer(path: Path) -> int:
    top = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
    return LAYERS[top]


def _imported_tops(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "csmisspec_theory" and len(parts) > 1:
                out.append((node.lineno, parts[1]))
            elif parts[0] == "csmisspec_theory" and isinstance(node, ast.ImportFrom):
                out.append((node.lineno, "__init__"))
    return out


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_import_from_a_higher_layer(path: Path) -> None:
    here = _layer(path)
    for line, top in _imported_tops(path):
        assert top != "__init__", f"{path.name}:{line} imports the package root"
        assert top in LAYERS, f"{path.name}:{line} imports an unknown top-level module {top}"
        assert LAYERS[top] <= here, (
            f"{path.relative_to(PACKAGE)}:{line} imports {top} (layer {LAYERS[top]}) from "
            f"layer {here}"
        )


def test_every_top_level_module_has_a_layer() -> None:
    tops = {
        p.name.removesuffix(".py") for p in PACKAGE.iterdir() if p.suffix == ".py" or p.is_dir()
    }
    tops -= {"__init__", "__pycache__", "py.typed"}
    assert tops <= set(LAYERS), tops - set(LAYERS)


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_modules_and_functions_stay_small(path: Path) -> None:
    rel = str(path.relative_to(PACKAGE))
    lines = path.read_text(encoding="utf-8").count("\n")
    assert lines <= 520 or rel in LONG_MODULE_REASONS, f"{rel} has {lines} lines"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            # the docstring does not count: long Examples sections are welcome
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                body = body[1:]
            if not body:
                continue
            size = (body[-1].end_lineno or 0) - body[0].lineno + 1
            source = path.read_text(encoding="utf-8").splitlines()[
                node.lineno - 1 : node.lineno + 2
            ]
            reason = any("# long:" in s for s in source)
            assert size <= 80 or reason, f"{rel}:{node.lineno} {node.name} has {size} lines"


def test_no_private_name_crosses_a_module() -> None:
    for path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.ImportFrom)
                and node.module
                and node.module.startswith("csmisspec_theory")
            ):
                private = [
                    a.name
                    for a in node.names
                    if a.name.startswith("_") and not a.name.endswith("__")
                ]
                assert not private, f"{path.relative_to(PACKAGE)} imports {private}"


def test_sweeps_take_world_setup_from_the_worlds_not_the_reproduction() -> None:
    for path in sorted((PACKAGE / "sweeps").rglob("*.py")):
        for line, top in _imported_tops(path):
            assert top != "reproduction", (
                f"sweeps/{path.name}:{line} imports csmisspec_theory.reproduction: the sweeps are "
                "a client of the worlds (set-up: csmisspec_theory.worlds.setup) and of core "
                "(tables, statistics), never of the paper's reproduction"
            )


HEAVY_IMPORTS = (
    "networkx",
    "matplotlib",
    "sympy",
    "hypothesis",
    "click",
    "rich",
    "pandas",
    "dask",
    "numba",
)
"""Libraries ``import csmisspec_theory`` must not load: each is paid for on first use only."""


def test_importing_the_package_loads_none_of_the_heavy_libraries() -> None:
    """A fresh interpreter's ``import csmisspec_theory`` leaves them out of ``sys.modules``."""
    code = (
        "import sys, csmisspec_theory; "
        f"print(' '.join(m for m in {HEAVY_IMPORTS!r} if m in sys.modules))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=PACKAGE.parent
    )
    assert done.stdout.split() == []
