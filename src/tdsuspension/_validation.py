"""Input checks shared by the whole package.

Each check raises :class:`~tdsuspension.errors.ParameterError` with a message of the form
``"<name> = <value> is not allowed: <what is allowed>"``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

import numpy as np

from .errors import ParameterError

__all__ = ["check_real", "check_choice", "check_array"]


def _describe(value: object) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return repr(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_real(
    name: str,
    value: object,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    low: float | None = None,
    high: float | None = None,
    integer: bool = False,
) -> float:
    """Return `value` as a finite float (or int), or raise a ParameterError naming it.

    Parameters
    ----------
    name : str
        The parameter's name as the user knows it (e.g. ``"m_p"`` or ``"--tau"``).
    value : object
        What the user gave.
    positive, nonnegative : bool
        Require ``value > 0`` or ``value >= 0``.
    low, high : float, optional
        Inclusive bounds.
    integer : bool
        Require a whole number; the result is then an ``int``. Integers
        (:class:`numbers.Integral`, e.g. a seed above ``2**53``) are kept exact, never
        passed through a float.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(
            f"{name} = {_describe(value)} is not allowed: must be a real number"
        )
    if integer and isinstance(value, numbers.Integral):
        # exact: a seed above 2**53 must not pass through a float
        number = int(value)
    else:
        try:
            number = float(value)
        except OverflowError:     # an int too large for a float
            raise ParameterError(f"{name} = {_describe(value)} is not allowed: must be finite") from None
        if not math.isfinite(number):
            raise ParameterError(f"{name} = {_describe(value)} is not allowed: must be finite")
        if integer:
            if number != round(number):
                raise ParameterError(
                    f"{name} = {_describe(value)} is not allowed: must be a whole number"
                )
            number = int(number)       # exact for a whole float
    requirement = None
    if positive and not number > 0:
        requirement = "must be > 0"
    elif nonnegative and not number >= 0:
        requirement = "must be >= 0"
    elif low is not None and number < low:
        requirement = f"must be >= {low:g}"
    elif high is not None and number > high:
        requirement = f"must be <= {high:g}"
    if requirement is not None:
        raise ParameterError(f"{name} = {_describe(value)} is not allowed: {requirement}")
    return number


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return `value` if it is one of `choices`, else raise a ParameterError listing them."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise ParameterError(
            f"{name} = {_describe(value)} is not allowed: must be one of {', '.join(options)}"
        )
    return value


def check_array(name: str, value: object, *, ndim: int | None = None) -> np.ndarray:
    """Return `value` as a finite float array, or raise a ParameterError naming it."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} = {_describe(value)} is not allowed: must be an array of real numbers"
        ) from None
    if ndim is not None and array.ndim != ndim:
        raise ParameterError(
            f"{name} has {array.ndim} dimension(s), which is not allowed: must have {ndim}"
        )
    if not np.all(np.isfinite(array)):
        bad = float(array[~np.isfinite(array)].ravel()[0])
        raise ParameterError(
            f"{name} contains {bad!r}, which is not allowed: all values must be finite"
        )
    return array
