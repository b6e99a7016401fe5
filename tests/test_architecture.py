"""The code's shape, enforced beside import-linter's layers (pyproject.toml).

- A name with a leading underscore is private to its file: no module of
  ``antifragile_pddl`` imports one from another module.
- No file-level import circles: the modules of the package, with an edge for every
  import of one by another (at the top of a file or inside a function alike), form no
  cycle -- not even inside one package, where import-linter's layers do not look.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

from conftest import ROOT

PACKAGE = ROOT / "antifragile_pddl"


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _resolve(module: str, node: ast.ImportFrom) -> str:
    """The absolute module an ``import from`` names, from within ``module``."""
    if node.level == 0:
        return node.module or ""
    is_package = MODULES[module].name == "__init__.py"
    base = module.split(".")[: len(module.split(".")) - node.level + (1 if is_package else 0)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str):
    """(imported module, imported names) for every import in ``module``'s file."""
    tree = ast.parse(MODULES[module].read_text(), str(MODULES[module]))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            names = tuple(a.name for a in node.names)
            yield target, names
            for n in names:  # ``from . import x``: x may be a module
                if f"{target}.{n}" in MODULES:
                    yield f"{target}.{n}", ()


def test_no_private_name_is_imported_from_another_file():
    found = []
    for module in MODULES:
        for target, names in _imports(module):
            if target in MODULES and target != module:
                found += [f"{module} imports {n} from {target}" for n in names
                          if n.startswith("_") and not n.startswith("__")]
    assert not found, "\n".join(found)


def test_no_file_level_import_circles():
    graph = nx.DiGraph()
    graph.add_nodes_from(MODULES)
    for module in MODULES:
        for target, _ in _imports(module):
            if target in MODULES and target != module and not _is_parent(target, module):
                graph.add_edge(module, target)
    cycles = sorted(sorted(c) for c in nx.simple_cycles(graph))
    assert not cycles, "import circles:\n" + "\n".join(" <-> ".join(c) for c in cycles[:20])


def _is_parent(package: str, module: str) -> bool:
    """Importing one's own package (its ``__init__``) is not an edge between files that matter."""
    return module.startswith(package + ".")
