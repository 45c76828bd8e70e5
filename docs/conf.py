"""Sphinx configuration of the tdsuspension documentation (``bash scripts/docs.sh``)."""

from __future__ import annotations

import os
from pathlib import Path

import tdsuspension

# The tutorials run matplotlib without a display, and numba's cache stays out of the tree.
os.environ.setdefault("MPLBACKEND", "Agg")

HERE = Path(__file__).resolve().parent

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
exclude_patterns = ["_build", "**/GALLERY_HEADER.rst", "tutorials/*.py"]
templates_path = ["_templates"]

# Pages that other parts of the project add when they land (globbed in the toctrees);
# until then their patterns match nothing, which is not an error.
suppress_warnings = ["toc.empty_glob"]

# API reference: one page per public module, one per public name defined in it.
# Re-exports are not documented twice: a name is documented where it is defined.
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = True
autodoc_default_options = {"members": False}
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
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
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
