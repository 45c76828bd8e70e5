"""The package's layers: no circles in the import graph (lazy imports inside functions
included), the paper's package read by no generic module (only by the command line and
itself; the earlier import paths name it in strings), no preset recognised by its name
outside the model library, and every module importing on its own in a fresh interpreter, in
any order."""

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


def _modules(root: pathlib.Path = ROOT) -> dict[str, pathlib.Path]:
    modules = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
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

#: The deprecated modules that keep earlier import paths; nothing in the package imports them.
SHIMS = ("tdsuspension.model", "tdsuspension.parameters", "tdsuspension.report")


def _in_paper(module: str) -> bool:
    return module == PAPER or module.startswith(PAPER + ".")


def _reads_paper_freely(module: str) -> bool:
    """The paper's own modules and the command line (the top of the data flow)."""
    return _in_paper(module) or module == "tdsuspension.cli" or module.startswith("tdsuspension.cli.")


def _string_imports(module: str, path: pathlib.Path, node, modules) -> list[str]:
    """The package modules an ``importlib.import_module("...")`` or ``__import__("...")``
    call with a literal name imports (a relative name against the module's package)."""
    if not (isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)):
        return []
    func = node.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
    if name not in ("import_module", "__import__"):
        return []
    target = node.args[0].value
    if target.startswith("."):
        package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
        level = len(target) - len(target.lstrip("."))
        target = ".".join(package[:len(package) - level + 1] + [target.lstrip(".")])
    return [target] if target in modules else []


@functools.lru_cache(maxsize=4)
def import_graph(root: pathlib.Path = ROOT) -> dict[str, set[str]]:
    """Module -> the package modules it imports anywhere in its text (also inside functions,
    and by ``importlib.import_module`` of a literal name), with the packages whose
    ``__init__`` such an import runs first. Names that are only strings (the targets of a
    :func:`tdsuspension._deprecation.module_getattr` map) are not imports."""
    modules = _modules(root)
    graph = {m: set() for m in modules}
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                graph[module].update(_with_packages(module, _imported(module, path, node, modules), modules))
            else:
                graph[module].update(_with_packages(module, _string_imports(module, path, node, modules), modules))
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


def paper_readers(root: pathlib.Path = ROOT) -> dict[str, list[str]]:
    """Generic module -> the paper modules it imports (lazy imports included)."""
    graph = import_graph(root)
    readers = {m: sorted(t for t in targets if _in_paper(t)) for m, targets in graph.items()
               if not _reads_paper_freely(m)}
    return {m: t for m, t in readers.items() if t}


def modules_on_cycles(root: pathlib.Path = ROOT) -> set[str]:
    return {m for component in cycles(import_graph(root)) for m in component}


def test_no_module_imports_itself_through_others():
    assert modules_on_cycles() == set()


def test_the_paper_package_is_read_by_no_generic_module():
    assert sorted(paper_readers()) == []
    graph = import_graph()
    assert {m: sorted(t for t in graph[m] if t.startswith("tdsuspension.cli"))
            for m in graph if _in_paper(m) and any(t.startswith("tdsuspension.cli") for t in graph[m])} == {}


def test_no_module_imports_a_deprecated_path():
    graph = import_graph()
    assert {m: sorted(set(SHIMS) & targets) for m, targets in graph.items() if set(SHIMS) & targets} == {}


def _plant(root: pathlib.Path, files: dict[str, str]) -> pathlib.Path:
    for name, text in {"tdsuspension/__init__.py": "", "tdsuspension/paper/__init__.py": "",
                       "tdsuspension/paper/charts.py": "from .. import plant\n",
                       "tdsuspension/plant.py": "X = 1\n", "tdsuspension/cli/__init__.py": "",
                       "tdsuspension/cli/main.py": "from ..paper import charts\n", **files}.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root / "tdsuspension"


def test_the_layering_check_finds_a_planted_lazy_import_of_the_paper(tmp_path):
    clean = _plant(tmp_path / "clean", {
        "tdsuspension/old.py": "from ._deprecation import module_getattr\n"
                               "__getattr__ = module_getattr(__name__, {'f': 'tdsuspension.paper.charts:f'})\n",
        "tdsuspension/_deprecation.py": "def module_getattr(module, names):\n    return None\n"})
    assert paper_readers(clean) == {} and modules_on_cycles(clean) == set()
    lazy = _plant(tmp_path / "lazy", {"tdsuspension/plant.py": "def f():\n    from .paper.charts import g\n"})
    assert paper_readers(lazy) == {"tdsuspension.plant": ["tdsuspension.paper", "tdsuspension.paper.charts"]}
    assert modules_on_cycles(lazy) == {"tdsuspension.plant", "tdsuspension.paper.charts"}
    by_name = _plant(tmp_path / "by_name", {
        "tdsuspension/plant.py": "import importlib\n\ndef f():\n"
                                 "    return importlib.import_module('tdsuspension.paper.charts')\n"})
    assert paper_readers(by_name) == {"tdsuspension.plant": ["tdsuspension.paper", "tdsuspension.paper.charts"]}


# ---------------------------------------------------------------- no preset recognised by name
def _preset_names() -> set[str]:
    from tdsuspension.models import PRESETS

    return set(PRESETS)


def _names_a_preset(node, names: set[str]) -> bool:
    """True for a literal preset name, a tuple/list/set of literals holding one, or the
    constant ``DEFAULT_MODEL`` (a preset's name under another name)."""
    if isinstance(node, ast.Constant):
        return node.value in names
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return any(_names_a_preset(e, names) for e in node.elts)
    if isinstance(node, ast.Name):
        return node.id == "DEFAULT_MODEL"
    if isinstance(node, ast.Attribute):
        return node.attr == "DEFAULT_MODEL"
    return False


def preset_name_comparisons(text: str, names: set[str]) -> list[str]:
    """The comparisons (``==``, ``!=``, ``in``, ``not in``, ``match`` cases) with a preset's name in `text`."""
    found = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Compare) and any(isinstance(op, (ast.Eq, ast.NotEq, ast.In, ast.NotIn))
                                                 for op in node.ops):
            if any(_names_a_preset(side, names) for side in [node.left, *node.comparators]):
                found.append(f"line {node.lineno}: {ast.unparse(node)}")
        elif isinstance(node, ast.MatchValue) and _names_a_preset(node.value, names):
            found.append(f"line {node.lineno}: case {ast.unparse(node.value)}")
    return found


def _name_comparisons() -> dict[str, list[str]]:
    names = _preset_names()
    out = {}
    for module, path in _modules().items():
        if module == "tdsuspension.models" or module.startswith("tdsuspension.models."):
            continue
        found = preset_name_comparisons(path.read_text(encoding="utf-8"), names)
        if found:
            out[module] = found
    return out


def test_no_preset_is_recognised_by_its_name_outside_the_model_library():
    assert _name_comparisons() == {}


def test_the_name_check_finds_planted_comparisons():
    names = {"seat-quarter-car", "half-car"}
    text = ("def f(plant, args, DEFAULT_MODEL='x'):\n"
            "    if plant.name == 'seat-quarter-car':\n        pass\n"
            "    if args.model in ('half-car', 'other'):\n        pass\n"
            "    if 'seat-quarter-car' != plant.name or args.model == DEFAULT_MODEL:\n        pass\n"
            "    match plant.name:\n        case 'half-car':\n            pass\n"
            "    return plant.name == 'my-car' or load('seat-quarter-car')\n")
    assert [f.partition(":")[0] for f in preset_name_comparisons(text, names)] == [
        "line 2", "line 4", "line 6", "line 6", "line 9"]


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
    with pytest.warns(DeprecationWarning, match="use tdsuspension.paper.charts.damping_gain_map"):
        assert tdsuspension.damping_gain_map is charts.damping_gain_map
    with pytest.warns(DeprecationWarning, match="use tdsuspension.paper.charts.gain_delay_chart"):
        assert tdsuspension.gain_delay_chart is charts.gain_delay_chart
    assert "Backstepping" not in controllers.__all__
    with pytest.warns(DeprecationWarning, match="tdsuspension.paper.backstepping.Backstepping"):
        assert controllers.Backstepping is backstepping.Backstepping
    assert type(controllers.controller_for("backstepping", scenario="paper-harmonic")) is backstepping.Backstepping
    with pytest.warns(DeprecationWarning, match="use tdsuspension.paper.report.reproduce"):
        assert report.reproduce is reproduce.reproduce
    with pytest.warns(DeprecationWarning, match="use tdsuspension.paper.report.ReproductionResult"):
        assert report.ReproductionResult is reproduce.ReproductionResult
    import tdsuspension.comparison as comparison
    import tdsuspension.paper.tables as tables

    assert "PAPER_TABLES" not in comparison.__all__       # a deprecated name, served on use
    with pytest.warns(DeprecationWarning, match="use tdsuspension.paper.tables.PAPER_TABLES"):
        assert comparison.PAPER_TABLES is tables.PAPER_TABLES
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
