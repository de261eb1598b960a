"""The package's layers (docs/architecture.md): each folder imports only its own layer and the
ones below it, no module imports another inside a function, and the import graph has no
cycle. Read from the source with ``ast``, so a new cycle fails here before it fails at import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "uavsb3"

#: Layer of each top-level folder, lowest first (docs/architecture.md).
LAYERS = {"core": 0, "envs": 1, "policies": 2, "algorithms": 3, "schedulers": 4,
          "evaluation": 5, "training": 6, "experiments": 7, "integrations": 7, "cli": 8}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, ast.Module]:
    return {_module_name(p): ast.parse(p.read_text(), str(p)) for p in PACKAGE.rglob("*.py")}


MODULES = _modules()


def _resolve(name: str) -> str | None:
    """The project module an import names (a package, a module, or a name in one)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(tree: ast.AST) -> list[tuple[ast.stmt, str]]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                target = _resolve(f"{node.module}.{alias.name}") or _resolve(node.module)
                if target:
                    out.append((node, target))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                target = _resolve(alias.name)
                if target:
                    out.append((node, target))
    return out


def _type_checking_nodes(tree: ast.Module) -> set[int]:
    """ids of import nodes under ``if TYPE_CHECKING:`` (annotations only, never run)."""
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            ids |= {id(n) for n in ast.walk(node)}
    return ids


def _runtime_graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for name, tree in MODULES.items():
        skip = _type_checking_nodes(tree)
        graph[name] = {t for node, t in _imports(tree) if id(node) not in skip and t != name}
    return graph


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_every_module_lives_in_a_layer_folder():
    # __main__.py is `python -m uavsb3`: it only calls uavsb3.cli.main
    flat = sorted(p.name for p in PACKAGE.glob("*.py")
                  if p.name not in ("__init__.py", "__main__.py"))
    assert flat == [], f"modules outside the layer folders: {flat}"
    folders = sorted(p.name for p in PACKAGE.iterdir()
                     if p.is_dir() and (p / "__init__.py").exists())
    assert folders == sorted(LAYERS), folders


def test_no_project_import_inside_a_function():
    found = []
    for name, tree in MODULES.items():
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node, target in _imports(fn):
                    found.append(f"{name}:{node.lineno} imports {target} inside {fn.name}()")
    assert found == [], "\n".join(found)


def test_layers_import_only_downwards():
    found = []
    for name, targets in _runtime_graph().items():
        mine = _layer(name)
        if mine is None:  # uavsb3/__init__.py: the public facade, lazy by name
            continue
        for target in targets:
            theirs = _layer(target)
            if theirs is None:
                found.append(f"{name} imports the top-level package {target}")
            elif theirs > mine:
                found.append(f"{name} (layer {mine}) imports {target} (layer {theirs})")
    assert found == [], "\n".join(sorted(found))


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    colour: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        colour[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if colour.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in colour and (cycle := visit(nxt)):
                return cycle
        colour[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in colour and (cycle := visit(node)):
            return cycle
    return None


def test_import_graph_has_no_cycle():
    graph = _runtime_graph()
    # A package's __init__ importing its own submodules is how packages re-export; a
    # submodule importing its parent package back is the cycle we forbid.
    cycle = _find_cycle(graph)
    assert cycle is None, " -> ".join(cycle)


def test_cycle_finder_finds_a_planted_cycle():
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


@pytest.mark.parametrize("name", ["ScenarioConfig", "RewardConfig", "PRESETS", "parallel_env",
                                  "make_vec_env", "A2CLSTM", "DRQN", "MaskableRecurrentPPO",
                                  "DualEnergyCnnLstmPolicy", "evaluate",
                                  "coverage_upper_bound", "load_policy"])
def test_public_names_import(name):
    import uavsb3

    assert getattr(uavsb3, name) is not None
    assert name in uavsb3.__all__
