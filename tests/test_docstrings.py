"""Every example in the package's docstrings runs and prints what it shows."""

import doctest
import importlib
import pkgutil

import pytest

import tdsuspension

MODULES = sorted(info.name for info in pkgutil.walk_packages(tdsuspension.__path__, "tdsuspension.")
                 if not info.name.endswith("__main__"))


def test_modules_are_found():
    assert "tdsuspension.paper.charts" in MODULES and len(MODULES) > 30


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0, name
