"""multibody/ imports, of the continuum side, only the shared layer (continuum.shared), and nothing
of comparisons/ — checked on the AST import graph (function-level imports included)."""
import ast
import pathlib

import multibody


def _imported_modules(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module
            if node.module == "continuum":
                yield from (f"continuum.{a.name}" for a in node.names)


def test_multibody_imports_only_the_shared_layer_of_the_continuum_side():
    bad = []
    for f in sorted(pathlib.Path(multibody.__file__).parent.glob("*.py")):
        for mod in _imported_modules(f):
            top = mod.split(".")[0]
            if top == "comparisons" or (top == "continuum" and not mod.startswith("continuum.shared")):
                bad.append((f.name, mod))
    assert not bad, bad


def test_the_walker_sees_function_level_and_from_imports(tmp_path):
    p = tmp_path / "m.py"
    p.write_text("def f():\n    from continuum import forcing\n    import comparisons.cases\n")
    assert set(_imported_modules(p)) >= {"continuum.forcing", "comparisons.cases"}
