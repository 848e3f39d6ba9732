"""The layers import only downwards: derivation < codegen < simulate < design < validation <
the ``onboard`` facade and its commands.

Oracle: the import statements themselves (``ast``, module-level and inside functions alike)
of every module of each layer's folder; a relative import is resolved against the module's
installed name (``onboard.<layer>....``). A layer may import itself and any layer below it.
The root package's metadata (``from onboard import __version__``, which every ``import
onboard.<layer>`` runs anyway) and its shared module ``onboard.errors`` belong to no layer; every other name of the root package and
its submodules (onboard.cli, onboard.commands) are the facade.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: installed name -> (folder in the repository, rank); the facade ``onboard`` ranks last
LAYERS = {"derivation": ("derivation", 0), "codegen": ("codegen", 1),
          "simulate": ("simulate", 2), "design": ("design", 3),
          "validation": ("validation", 4)}
FACADE_RANK = 5
#: modules of the root package that every layer may import (no layer of their own)
SHARED = ("errors",)
NAMES = ["derivation", "codegen", "simulate", "design", "validation", "onboard"]


def _module_name(layer: str, path: Path) -> str:
    """Installed dotted name of ``path`` (a file of ``layer``'s folder, or of onboard/)."""
    folder = ROOT / (LAYERS[layer][0] if layer in LAYERS else "onboard")
    parts = list(path.relative_to(folder).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["onboard"] + ([layer] if layer in LAYERS else []) + parts)


def _rank(dotted: str) -> int | None:
    """Rank of an imported onboard module (None: not part of onboard)."""
    parts = dotted.split(".")
    if parts[0] != "onboard":
        return None
    if len(parts) > 1 and parts[1] in LAYERS:
        return LAYERS[parts[1]][1]
    if len(parts) == 1 or (len(parts) == 2 and (parts[1].startswith("__")
                                                or parts[1] in SHARED)):
        return None                   # the root package, its metadata, the shared modules
    return FACADE_RANK


def _imported(tree: ast.AST, module: str, is_package: bool):
    """(line, dotted name) of every onboard module or name imported by the tree."""
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source == "onboard":       # from onboard import design: the named submodule
                for alias in node.names:
                    yield node.lineno, f"onboard.{alias.name}"
            else:
                yield node.lineno, source


def _modules(layer: str):
    folder = ROOT / (LAYERS[layer][0] if layer in LAYERS else "onboard")
    return sorted(folder.rglob("*.py"))


def upward_imports(layer: str) -> list[str]:
    """``file:line imports name`` of each import of ``layer`` from a layer above it."""
    rank = LAYERS[layer][1] if layer in LAYERS else FACADE_RANK
    found = []
    for path in _modules(layer):
        module = _module_name(layer, path)
        tree = ast.parse(path.read_text(), filename=str(path))
        for line, name in _imported(tree, module, path.name == "__init__.py"):
            other = _rank(name)
            if other is not None and other > rank:
                found.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    return found


def test_the_scan_sees_every_layer_and_resolves_relative_imports():
    for layer in NAMES:
        assert _modules(layer), layer
    tree = ast.parse("from ..codegen import rhs\nfrom . import sweep\n")
    assert list(_imported(tree, "onboard.design.study", False)) == [
        (1, "onboard.codegen"), (2, "onboard.design")]
    assert _rank("onboard.validation.plans") == 4 and _rank("onboard.cli") == FACADE_RANK
    assert _rank("numpy") is None and _rank("onboard.__version__") is None
    assert _rank("onboard.prepare") == FACADE_RANK and _rank("onboard.errors") is None


@pytest.mark.parametrize("layer", NAMES)
def test_no_layer_imports_a_layer_above_it(layer):
    assert upward_imports(layer) == []
