"""The integrators know no model, and their modules import one another without circles.

A model reaches the compiled integrators only through the contract of
integrate/problem.py; nothing in tethersim/integrate imports from the rest of
tethersim (the models least of all). Every import statement counts, those
inside functions too (the compiled side is imported on first use).
"""
import ast
from pathlib import Path

import tethersim.integrate

PACKAGE = Path(tethersim.integrate.__file__).parent


def imports(path):
    """(level, module) of every import in the file: level 0 absolute, 1 `.x`, 2 `..x`."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(0, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 1 and node.module is None:  # from . import x
                out += [(1, alias.name) for alias in node.names]
            else:
                out.append((node.level, node.module or ""))
    return out


def test_integrate_imports_nothing_else_of_tethersim():
    for path in sorted(PACKAGE.glob("*.py")):
        for level, module in imports(path):
            assert level <= 1, f"{path.name} imports ..{module}"
            assert not (level == 0 and module.split(".")[0] == "tethersim"), \
                f"{path.name} imports {module}"


def test_no_import_circles_inside_integrate():
    names = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    graph = {name: {m.split(".")[0] for level, m in imports(PACKAGE / f"{name}.py")
                    if level == 1 and m.split(".")[0] in names}
             for name in names}
    done, path = set(), []

    def visit(name):
        assert name not in path, " -> ".join(path[path.index(name):] + [name])
        if name in done:
            return
        path.append(name)
        for dep in sorted(graph[name]):
            visit(dep)
        path.pop()
        done.add(name)

    for name in sorted(names):
        visit(name)
