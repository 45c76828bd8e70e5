"""The optional libraries a study needs (the ``studies`` extra)."""

from __future__ import annotations

import importlib.util

from ..errors import ParameterError

__all__ = ["require", "MISSING_MESSAGE"]

#: Import names of the libraries of the ``studies`` extra.
LIBRARIES = ("dask", "distributed", "pandas", "pyarrow", "tqdm")

MISSING_MESSAGE = ("study needs {missing}, which {verb} not installed: pip install 'tdsuspension[studies]' "
                   "(dask[distributed], pandas, pyarrow, tqdm)")


def require() -> None:
    """Raise a one-line ParameterError naming the missing libraries and the install line."""
    missing = [name for name in LIBRARIES if importlib.util.find_spec(name) is None]
    if missing:
        raise ParameterError(MISSING_MESSAGE.format(missing=", ".join(missing),
                                                    verb="is" if len(missing) == 1 else "are"))
