"""Old import paths kept for one release: each warns once per use and names the new path."""

from __future__ import annotations

import importlib
import warnings


def moved(old: str, new: str, *, stacklevel: int = 3) -> None:
    """Warn that ``old`` is deprecated and ``new`` is where the thing lives now."""
    warnings.warn(f"{old} is deprecated and will be removed in the next release: use {new}",
                  DeprecationWarning, stacklevel=stacklevel)


def call_moved(old: str, target: str, *args, **kwargs):
    """Warn that ``old`` is deprecated and call its replacement ``"package.module:name"``
    (a string target, as in :func:`module_getattr`: the caller does not import it)."""
    module, _, name = target.partition(":")
    moved(old, f"{module}.{name}", stacklevel=4)
    return getattr(importlib.import_module(module), name)(*args, **kwargs)


def module_getattr(module: str, names: dict[str, str], *, fallback=None):
    """A module ``__getattr__`` serving deprecated names.

    ``names`` maps an old name to ``"package.module:attribute"``; a use warns with
    :func:`moved` (attributed to the line that used it) and returns the attribute from its
    new home. ``fallback(name)``, if given, serves every other name (e.g. public names
    imported on first use) or raises AttributeError.
    """

    def __getattr__(name: str):
        if name in names:
            target, _, attribute = names[name].partition(":")
            moved(f"{module}.{name}", f"{target}.{attribute or name}")
            return getattr(importlib.import_module(target), attribute or name)
        if fallback is not None:
            return fallback(name)
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__
