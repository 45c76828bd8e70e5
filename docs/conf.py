"""Sphinx configuration of the tdsuspension documentation (``bash scripts/docs.sh``)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import tdsuspension

# The tutorials run matplotlib without a display.
os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

from gallery_figures import ProjectFigureScraper  # noqa: E402  (needs the path above)


project = "tdsuspension"
author = "tdsuspension developers"
copyright = "tdsuspension developers"
version = release = tdsuspension.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

# The repository's pages are Markdown; reStructuredText is what autosummary writes.
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "**/GALLERY_HEADER.rst", "tutorials/*.py", "sg_execution_times.rst"]
templates_path = ["_templates"]


# API reference: one page per public module, one per public name defined in it.
# Re-exports are not documented twice: a name is documented where it is defined.
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = True
autodoc_default_options = {"members": False}


def _is_private(module_name: str) -> bool:
    return any(part.startswith("_") for part in module_name.split("."))


def _has_own_page(module_name: str) -> bool:
    """Public, and reachable by name: a package attribute of the same name (``plant.modes``
    the function hiding ``plant/modes.py``) makes autosummary document that instead."""
    import importlib
    import sys

    if _is_private(module_name):
        return False
    importlib.import_module(module_name)
    parent, _, last = module_name.rpartition(".")
    return not parent or getattr(sys.modules[parent], last, None) is sys.modules[module_name]


def _all_modules() -> list[str]:
    import pkgutil

    names = [info.name for info in pkgutil.walk_packages(tdsuspension.__path__, "tdsuspension.")]
    return sorted(["tdsuspension", *names], key=lambda name: (name.count("."), name))


def _homeless_names() -> dict[str, dict[str, list[str]]]:
    """Public classes and functions whose defining module has no page of its own (a private
    or a hidden module), by the page where they are documented: the first module with a
    page (the shortest name first) that lists them in ``__all__``, else the nearest package
    above their module. ``{module: {"classes": [...], "functions": [...]}}``."""
    import importlib
    import inspect

    with_page = [name for name in _all_modules() if _has_own_page(name)]
    homes = {}
    for module_name in (name for name in _all_modules() if not _is_private(name)):
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or _has_own_page(obj.__module__):
                continue
            if id(obj) in homes and homes[id(obj)][0] in with_page:
                continue
            home = module_name
            while home not in with_page:
                home = home.rpartition(".")[0]
            # a home that does not export the name documents it by its full path
            if home != module_name:
                name = f"{obj.__module__}.{obj.__qualname__}"
            homes[id(obj)] = (home, name, "classes" if inspect.isclass(obj) else "functions")
    pages = {}
    for home, name, kind in homes.values():
        entry = pages.setdefault(home, {"classes": [], "functions": []})
        if name not in entry[kind]:
            entry[kind].append(name)
    return pages


autosummary_context = {
    "reexported": _homeless_names(),
    "hidden": [name for name in _all_modules() if not _has_own_page(name)],
}
autodoc_typehints = "none"
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Mathematics rendered offline: MathJax 3 (tex-svg-full, Apache-2.0, LICENSE beside it) is
# served from _static, and its menu (whose speech tools would load from a CDN) is off.
mathjax_path = "mathjax/tex-svg-full.js"
mathjax3_config = {"options": {"enableMenu": False}}

# Tutorials: plain Python scripts, executed by every build, output and figures in the page.
sphinx_gallery_conf = {
    "examples_dirs": ["tutorials"],
    "gallery_dirs": ["auto_tutorials"],
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib", ProjectFigureScraper()),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    # the timing page loads its table scripts from CDNs: the site must read offline
    "write_computation_times": False,
    "show_signature": False,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "plot_gallery": "True",
}

html_theme = "pydata_sphinx_theme"
html_title = f"tdsuspension {release}"
html_static_path = ["_static"]
html_theme_options = {
    "navigation_with_keys": False,
    "collapse_navigation": True,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_show_sourcelink = False
html_copy_source = False
