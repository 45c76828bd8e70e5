"""Reading user files and checking output paths (one-line errors, no tracebacks)."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import ParameterError

__all__ = ["read_text", "check_output_path", "FIGURE_FORMATS"]

#: File formats a figure may be written in (from the path's suffix).
FIGURE_FORMATS = ("png", "pdf", "svg")


def read_text(name: str, path: str | Path) -> str:
    """The UTF-8 text of a user's file, or a ParameterError naming the option and the file.

    Parameters
    ----------
    name : str
        The option the path came from (e.g. ``"--params"``).
    path : str or Path
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ParameterError(
            f"{name} = {str(path)!r} is not allowed: cannot read the file ({exc.strerror})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(
            f"{name} = {str(path)!r} is not allowed: not a UTF-8 text file (byte {exc.start}: "
            f"{data[exc.start:exc.start + 1]!r})") from None


def check_output_path(name: str, path: str | Path, *, formats: tuple[str, ...] | None = None) -> Path:
    """Check, before anything is computed, that a file can be written at `path`.

    The parent directory must exist (it is never created for a user's path) and be a
    directory, `path` must not be a directory, and with `formats` its suffix must be one of
    them (case-insensitive).

    Returns
    -------
    Path
        The absolute path that will be written (what the CLI reports).

    Raises
    ------
    ParameterError
        Naming the option, the path and what is wrong.
    """
    path = Path(path)
    if formats is not None:
        suffix = path.suffix.lower().lstrip(".")
        if suffix not in formats:
            got = f"suffix {path.suffix!r}" if path.suffix else "no suffix"
            raise ParameterError(
                f"{name} = {str(path)!r} is not allowed ({got}): the file name must end in "
                + ", ".join("." + f for f in formats))
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise ParameterError(
            f"{name} = {str(path)!r} is not allowed: the directory {str(parent)!r} does not exist "
            "(create it first)")
    if not parent.is_dir():
        raise ParameterError(f"{name} = {str(path)!r} is not allowed: {str(parent)!r} is not a directory")
    if path.is_dir():
        raise ParameterError(f"{name} = {str(path)!r} is not allowed: it is a directory, give a file name")
    return Path(os.path.abspath(path))
