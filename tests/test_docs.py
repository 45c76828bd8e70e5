"""The documentation site builds with warnings as errors, its tutorials run and show their
figures, every public name has its entry, and no page loads anything from the network."""

import importlib
import inspect
import os
import pkgutil
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import tdsuspension

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
# what a build writes into its source directory (the API stubs, the executed tutorials)
GENERATED = ("_build", "api", "auto_tutorials", "sg_execution_times.rst")
TUTORIALS = sorted(p.stem for p in (DOCS / "tutorials").glob("plot_*.py"))
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built from a copy of docs/ (the build writes into its source tree)."""
    tmp = tmp_path_factory.mktemp("docs")
    source = tmp / "docs"
    shutil.copytree(DOCS, source, ignore=shutil.ignore_patterns(*GENERATED, "__pycache__"))
    out = tmp / "html"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q",
                          str(source), str(out)], capture_output=True, text=True, env=env, cwd=tmp)
    assert run.returncode == 0, run.stderr[-5000:]
    return out


def _pages(site: Path) -> dict[Path, str]:
    return {path: path.read_text(encoding="utf-8") for path in site.rglob("*.html")}


def test_the_tutorials_are_found():
    assert len(TUTORIALS) >= 4


@pytest.mark.parametrize("name", TUTORIALS)
def test_each_tutorial_ran_and_its_figures_are_in_its_page(site, name):
    page = (site / "auto_tutorials" / f"{name}.html").read_text(encoding="utf-8")
    # the printed output of the executed script
    assert "sphx-glr-script-out" in page
    images = re.findall(r'<img[^>]+src="([^"]+)"', page)
    figures = [src for src in images if re.search(rf"sphx_glr_{name}_\d{{3}}\.png$", src)]
    assert figures, f"{name}: no executed figure in the page"
    for src in figures:
        data = (site / "auto_tutorials" / src).resolve().read_bytes()
        assert data[:8] == PNG and len(data) > 5000, src


def test_every_figure_a_tutorial_draws_is_shown(site):
    # each figure-making call of a script adds one image, in the order drawn
    for name in TUTORIALS:
        script = (DOCS / "tutorials" / f"{name}.py").read_text()
        calls = len(re.findall(r"^fig, \w+ = ", script, flags=re.M))
        shown = sorted(p.name for p in (site / "_images").glob(f"sphx_glr_{name}_[0-9][0-9][0-9].png"))
        assert len(shown) == calls, (name, shown)


_SOURCE = re.compile(r"<(script|link|img|iframe|source|embed|object)\b[^>]*\b(src|href|data)\s*=\s*"
                     r"[\"']?\s*(https?:)?//", re.I)


def test_no_page_loads_anything_from_the_network(site):
    pages = _pages(site)
    assert len(pages) > 20
    for path, text in pages.items():
        match = _SOURCE.search(text)
        assert match is None, f"{path.relative_to(site)} loads {text[match.start():match.start() + 120]}"
    for sheet in site.rglob("*.css"):
        assert not re.search(r"(url\(\s*[\"']?|@import\s+[\"']?)\s*(https?:)?//", sheet.read_text(errors="replace"),
                             flags=re.I), sheet.relative_to(site)


def test_mathematics_is_rendered_by_the_vendored_mathjax(site):
    page = (site / "root-counting.html").read_text(encoding="utf-8")
    assert 'class="math' in page
    scripts = re.findall(r'<script[^>]+src="([^"]+)"', page)
    mathjax = [src for src in scripts if "mathjax" in src.lower()]
    assert mathjax and all(not src.startswith(("http:", "https:", "//")) for src in mathjax)
    local = (site / mathjax[0].split("?")[0]).resolve()
    assert local.stat().st_size > 1_000_000     # the whole of tex-svg-full.js
    assert "Apache License" in (DOCS / "_static" / "mathjax" / "LICENSE").read_text()


def _public_modules() -> list[str]:
    return sorted(info.name for info in pkgutil.walk_packages(tdsuspension.__path__, "tdsuspension.")
                  if not any(part.startswith("_") for part in info.name.split(".")))


def _hidden_by_a_package_attribute(module_name: str) -> bool:
    # ``tdsuspension.plant.modes`` is also the function ``modes``: the name finds that first
    parent, _, last = module_name.rpartition(".")
    return getattr(sys.modules[parent], last, None) is not sys.modules[module_name]


def test_every_public_module_and_name_has_its_api_entry(site):
    api = "".join(text for path, text in _pages(site).items() if path.parent.name == "api")
    anchors = set(re.findall(r'id="(tdsuspension[\w.]*)"', api))
    modules = ["tdsuspension", *_public_modules()]
    missing = []
    for module_name in modules:
        module = importlib.import_module(module_name)
        if module_name != "tdsuspension" and not _hidden_by_a_package_attribute(module_name):
            if not (site / "api" / f"{module_name}.html").exists():
                missing.append(module_name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            # documented where it is defined, or where a public module exports it
            places = {f"{obj.__module__}.{obj.__qualname__}", *(f"{m}.{name}" for m in modules)}
            if not places & anchors:
                missing.append(f"{module_name}.{name}")
    assert not missing, missing


def test_the_readme_names_the_docs_command():
    readme = (ROOT / "README.md").read_text()
    assert "bash scripts/docs.sh" in readme
    assert "docs/_build/html" in readme
    script = (ROOT / "scripts" / "docs.sh").read_text()
    assert '".[docs]"' in script and "-W" in script and "docs/_build/html" in script


def _summary(doc: str) -> str:
    # what autosummary shows in a table: the first paragraph up to its first ". "
    first = " ".join(inspect.cleandoc(doc).split("\n\n")[0].split())
    return re.split(r"\.\s", first, maxsplit=1)[0]


def _outside_literals(text: str) -> str:
    return re.sub(r"``.*?``", "", text)


def test_docstring_summaries_are_valid_restructuredtext():
    # the two mistakes the -W build reports most, found here in a second instead of minutes:
    # a summary cut inside an inline literal, and |x| read as a substitution
    from sphinx.pycode import ModuleAnalyzer

    problems = []
    for module_name in ["tdsuspension", *_public_modules()]:
        module = importlib.import_module(module_name)
        docs = {module_name: module.__doc__ or ""}
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and obj.__module__ == module_name:
                docs[f"{module_name}.{name}"] = obj.__doc__ or ""
        for name, doc in docs.items():
            summary = _summary(doc)
            if summary.count("``") % 2:
                problems.append(f"{name}: the summary {summary!r} ends inside a literal (a '. ' in ``...``)")
            if re.search(r"\|\w[^|\n]*\|", _outside_literals(summary)):
                problems.append(f"{name}: {summary!r} has |...| outside a literal (a substitution)")
        for (_, attr), lines in ModuleAnalyzer.for_module(module_name).find_attr_docs().items():
            text = _outside_literals(" ".join(lines))
            if re.search(r"\|\w[^|\n]*\|", text):
                problems.append(f"{module_name}.{attr}: {text.strip()!r} has |...| outside a literal")
    assert not problems, "\n".join(problems)
