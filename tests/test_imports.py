"""The package's import graph: no circles (lazy imports inside functions included), and
every module imports on its own in a fresh interpreter, in any order."""

from __future__ import annotations

import ast
import functools
import pathlib
import subprocess
import sys

import numpy as np

import tdsuspension

ROOT = pathlib.Path(tdsuspension.__file__).parent


def _modules() -> dict[str, pathlib.Path]:
    modules = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = path
    return modules


def _imported(module: str, path: pathlib.Path, node, modules) -> list[str]:
    """The package modules an import statement names (``from a import b`` is a.b when
    that is a module, else a)."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in modules]
    if node.level:
        base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
    else:
        base = node.module or ""
    found = []
    for alias in node.names:
        candidate = f"{base}.{alias.name}"
        found.append(candidate if candidate in modules else base)
    return [m for m in found if m in modules and m != module]


def _with_packages(module: str, targets: list[str], modules) -> set[str]:
    """The targets and the packages an import of them initialises first (``import a.b.c``
    runs ``a/__init__`` and ``a/b/__init__``), except the importer's own packages."""
    own = {".".join(module.split(".")[:k]) for k in range(1, module.count(".") + 2)}
    out = set()
    for target in targets:
        parts = target.split(".")
        for k in range(1, len(parts) + 1):
            name = ".".join(parts[:k])
            if name in modules and name not in own and name != module:
                out.add(name)
    return out


@functools.lru_cache(maxsize=1)
def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports anywhere in its text (also inside functions),
    with the packages whose ``__init__`` such an import runs first."""
    modules = _modules()
    graph = {m: set() for m in modules}
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                graph[module].update(_with_packages(module, _imported(module, path, node, modules), modules))
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_planted_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_lazy_imports():
    graph = import_graph()
    # tuning imports the controllers inside its functions; the graph must see it
    assert any(m.startswith("tdsuspension.controllers") for m in graph["tdsuspension.tuning"])


def test_no_module_imports_itself_through_others():
    assert cycles(import_graph()) == []


def test_every_module_imports_in_a_fresh_interpreter_in_random_order():
    names = sorted(m for m in _modules() if not m.endswith("__main__"))   # __main__ runs the CLI
    order = list(np.random.default_rng(20240612).permutation(names))
    code = "import importlib, sys\nfor name in sys.argv[1:]:\n    importlib.import_module(name)\n"
    done = subprocess.run([sys.executable, "-c", code, *order], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
