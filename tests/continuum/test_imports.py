"""The import graph of the continuum package: no cycles, and every layer imports only downward.

Read with :mod:`ast` (nothing is imported), so lazy imports inside functions count like
module-level ones.  Layers, bottom up: ``continuum.shared`` (errors, tables, layout, params,
geometry, sweep, ...) -> the continuum model modules; ``multibody`` and ``comparisons`` sit above
and must never be imported from here.
"""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("continuum", "continuum/shared")
UPPER = ("multibody", "comparisons")


def module_name(path: Path) -> str:
    """Dotted module name of a file under ROOT (``continuum/shared/__init__.py`` -> ``continuum.shared``)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_files() -> dict:
    """``{module name: path}`` of every ``continuum/*.py`` and ``continuum/shared/*.py``."""
    return {module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).glob("*.py"))}


def imported_names(tree: ast.AST, module: str, is_package: bool, known: set) -> set:
    """Dotted names a module imports (anywhere in its body, functions included).

    ``from X import a`` counts as an import of ``X.a`` when that is a known module, else of ``X``;
    relative imports are resolved against ``module`` (a package resolves against itself).
    """
    package = module if is_package else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                names.add(sub if sub in known else target)
    return names


def import_graph() -> dict:
    """``{module: set of imported modules}`` for the continuum package, all imported names kept."""
    files = project_files()
    known = set(files)
    graph = {}
    for name, path in files.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        graph[name] = imported_names(tree, name, path.name == "__init__.py", known)
    return graph


def project_edges(graph: dict) -> dict:
    """The graph restricted to the continuum modules."""
    return {m: {t for t in targets if t in graph and t != m} for m, targets in graph.items()}


def find_cycle(edges: dict):
    """One import cycle as a list of modules (first == last), or None."""
    state = {}

    def visit(m, stack):
        state[m] = "open"
        stack.append(m)
        for t in sorted(edges[m]):
            if state.get(t) == "open":
                return stack[stack.index(t):] + [t]
            if t not in state:
                found = visit(t, stack)
                if found:
                    return found
        state[m] = "done"
        stack.pop()
        return None

    for m in sorted(edges):
        if m not in state:
            found = visit(m, [])
            if found:
                return found
    return None


def _imports_any(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_walker_resolves_relative_absolute_and_function_level_imports():
    source = ("from .shared.errors import TrackvibError\nfrom . import modal\nimport multibody.chain\n"
              "def f():\n    from .timeresponse import simulate\n    from .shared import layout\n")
    known = {"continuum.modal", "continuum.shared.layout", "continuum.shared.errors"}
    names = imported_names(ast.parse(source), "continuum.forcing", False, known)
    assert names == {"continuum.shared.errors", "continuum.modal", "multibody.chain", "continuum.timeresponse",
                     "continuum.shared.layout"}
    assert imported_names(ast.parse("from .errors import x\n"), "continuum.shared", True, known) \
        == {"continuum.shared.errors"}


def test_graph_sees_the_package(graph):
    assert {"continuum.forcing", "continuum.inputs", "continuum.lifting", "continuum.modal",
            "continuum.shared.params", "continuum.shared.layout"} <= set(graph)
    assert "continuum.shared.layout" in graph["continuum.inputs"]


def test_no_import_cycle_among_continuum_modules(graph):
    cycle = find_cycle(project_edges(graph))
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_shared_layer_imports_no_model_module(graph):
    bad = {m: sorted(t for t in targets
                     if _imports_any(t, UPPER) or (_imports_any(t, ("continuum",))
                                                   and not _imports_any(t, ("continuum.shared",))))
           for m, targets in graph.items() if _imports_any(m, ("continuum.shared",))}
    assert not {m: t for m, t in bad.items() if t}, bad


def test_continuum_imports_neither_multibody_nor_comparisons(graph):
    bad = {m: sorted(t for t in targets if _imports_any(t, UPPER)) for m, targets in graph.items()}
    assert not {m: t for m, t in bad.items() if t}, bad


@pytest.mark.parametrize("module", ["continuum.timeresponse", "continuum.statespace", "continuum.direct",
                                    "continuum.massless", "continuum.modal", "continuum.lifting",
                                    "continuum.inputs", "continuum.responses"])
def test_forced_response_pieces_import_downward(graph, module):
    """The pieces below the user API never import :mod:`continuum.forcing`."""
    assert "continuum.forcing" not in graph[module]
