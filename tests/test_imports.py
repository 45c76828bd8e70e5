"""The package's import graph: no circles (lazy imports inside functions included), the
paper's package read by the generic layer never (only by the command line and the
compatibility names), and every module imports on its own in a fresh interpreter, in any
order."""

from __future__ import annotations

import ast
import functools
import importlib
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import tdsuspension
from cli_helpers import HANG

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


#: What is specific to the paper; it reads the generic layer, never the other way round.
PAPER = "tdsuspension.paper"

#: The modules that keep names which moved into the paper's package under their earlier
#: import paths (and the comparison its ``paper_table`` key), and the paper modules they look
#: them up in (only inside functions: at first use, after both packages are initialised, so
#: these lookups close no circle).
COMPATIBILITY = {
    "tdsuspension.controllers": {"tdsuspension.paper.backstepping"},
    "tdsuspension.controllers.registry": {"tdsuspension.paper.backstepping"},
    "tdsuspension.report": {"tdsuspension.paper.report.reproduce"},
    "tdsuspension.comparison": {"tdsuspension.paper.tables"},
}


def _in_paper(module: str) -> bool:
    return module == PAPER or module.startswith(PAPER + ".")


def _reads_paper_freely(module: str) -> bool:
    """The paper's own modules and the command line (the top of the data flow)."""
    return _in_paper(module) or module == "tdsuspension.cli" or module.startswith("tdsuspension.cli.")


def _compatibility_edges() -> dict[str, set[str]]:
    """The edges :data:`COMPATIBILITY` declares, with the packages such a lookup initialises."""
    modules = _modules()
    return {m: {t for t in _with_packages(m, sorted(allowed), modules) if _in_paper(t)}
            for m, allowed in COMPATIBILITY.items()}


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
    graph = import_graph()
    deferred = _compatibility_edges()
    assert cycles({m: targets - deferred.get(m, set()) for m, targets in graph.items()}) == []


def test_the_paper_package_is_read_by_no_generic_module():
    graph = import_graph()
    readers = {m: sorted(t for t in targets if _in_paper(t)) for m, targets in graph.items()
               if not _reads_paper_freely(m) and m not in COMPATIBILITY}
    assert {m: t for m, t in readers.items() if t} == {}
    assert {m: sorted(t for t in graph[m] if t.startswith("tdsuspension.cli"))
            for m in graph if _in_paper(m) and any(t.startswith("tdsuspension.cli") for t in graph[m])} == {}


def test_the_compatibility_names_look_up_only_their_paper_module_and_only_when_used():
    graph = import_graph()
    modules = _modules()
    for module, expected in _compatibility_edges().items():
        assert {t for t in graph[module] if _in_paper(t)} == expected, module
        tree = ast.parse(modules[module].read_text(encoding="utf-8"))
        for node in tree.body:      # module level: what runs when the module initialises
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                targets = _imported(module, modules[module], node, modules)
                assert not any(_in_paper(t) for t in targets), (module, ast.unparse(node))


def test_the_cycle_check_sees_a_compatibility_lookup_that_is_not_declared():
    # the rule above is what removes those edges; without it they are a circle
    graph = import_graph()
    assert any(any(m in COMPATIBILITY for m in c) for c in cycles(graph))


def test_the_earlier_import_paths_give_the_paper_package_objects():
    import tdsuspension.controllers as controllers
    import tdsuspension.paper.backstepping as backstepping
    import tdsuspension.paper.charts as charts
    import tdsuspension.report as report
    import tdsuspension.stability as stability

    # the package's attribute `reproduce` is the function, so the module comes by name
    reproduce = importlib.import_module("tdsuspension.paper.report.reproduce")
    for name in ("DampingGainMap", "ClassBoundaries", "MAP_CLASSES", "map_class",
                 "class_boundaries", "gain_delay_chart", "damping_gain_map", "PAPER_OPTIMA"):
        # deprecated aliases: still the paper's objects, with a warning naming the new path
        assert name not in stability.__all__, name
        with pytest.warns(DeprecationWarning, match=f"use tdsuspension.paper.charts.{name}"):
            assert getattr(stability, name) is getattr(charts, name), name
    with pytest.warns(DeprecationWarning, match="use tdsuspension.stability.charts.GainDelayChart"):
        assert stability.GainDelayChart is charts.GainDelayChart
    assert tdsuspension.damping_gain_map is charts.damping_gain_map
    assert tdsuspension.gain_delay_chart is charts.gain_delay_chart
    assert "Backstepping" in controllers.__all__ and controllers.Backstepping is backstepping.Backstepping
    assert type(controllers.controller_for("backstepping", scenario="paper-harmonic")) is backstepping.Backstepping
    assert report.reproduce is reproduce.reproduce
    assert report.ReproductionResult is reproduce.ReproductionResult
    import tdsuspension.comparison as comparison
    import tdsuspension.paper.tables as tables

    assert "PAPER_TABLES" in comparison.__all__ and comparison.PAPER_TABLES is tables.PAPER_TABLES
    import tdsuspension.paper as paper

    assert paper.Backstepping is backstepping.Backstepping and paper.PAPER_OPTIMA is charts.PAPER_OPTIMA
    assert paper.reproduce is reproduce.reproduce and paper.charts is charts
    assert [region for region, _, _ in paper.PAPER_TABLE2] == ["I", "II", "III, IV"]
    assert paper.PAPER_TABLES is tables.PAPER_TABLES and paper.tables is tables
    for module in (stability, controllers, report, paper, comparison):
        try:
            getattr(module, "no_such_name")
        except AttributeError as exc:
            assert "no_such_name" in str(exc)
        else:
            raise AssertionError(f"{module.__name__}.no_such_name did not raise AttributeError")


def test_every_module_imports_in_a_fresh_interpreter_in_random_order():
    names = sorted(m for m in _modules() if not m.endswith("__main__"))   # __main__ runs the CLI
    order = list(np.random.default_rng(20240612).permutation(names))
    code = "import importlib, sys\nfor name in sys.argv[1:]:\n    importlib.import_module(name)\n"
    done = subprocess.run([sys.executable, "-c", code, *order], capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
