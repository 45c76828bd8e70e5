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
from .limits import MAX_DELAY, MAX_GAIN

__all__ = ["check_real", "check_choice", "check_array", "check_instance", "check_callable", "check_flag",
           "check_names", "refuse"]


def _describe(value: object) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return repr(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def refuse(name: str, value: object, requirement: str) -> ParameterError:
    """The ParameterError ``"<name> = <value> is not allowed: <requirement>"`` (to raise).

    It carries `name` and `value` as ``parameter`` and ``value``, which is how the
    command-line interface finds the option to name.
    """
    return ParameterError(f"{name} = {_describe(value)} is not allowed: {requirement}",
                          parameter=name, value=value)


def check_instance(name: str, value: object, kind: type, description: str | None = None):
    """Return `value` if it is an instance of `kind`, else raise a ParameterError naming it."""
    if not isinstance(value, kind):
        raise refuse(name, value, f"must be a {description or kind.__name__}")
    return value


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
        raise refuse(name, value, "must be a real number")
    if integer and isinstance(value, numbers.Integral):
        # exact: a seed above 2**53 must not pass through a float
        number = int(value)
    else:
        try:
            number = float(value)
        except OverflowError:     # an int too large for a float
            raise refuse(name, value, "must be finite") from None
        if not math.isfinite(number):
            raise refuse(name, value, "must be finite")
        if integer:
            if number != round(number):
                raise refuse(name, value, "must be a whole number")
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
        raise refuse(name, value, requirement)
    return number


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return `value` if it is one of `choices`, else raise a ParameterError listing them."""
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise refuse(name, value, f"must be one of {', '.join(options)}")
    return value


def check_array(name: str, value: object, *, ndim: int | None = None) -> np.ndarray:
    """Return `value` as a finite float array, or raise a ParameterError naming it.

    Only real numbers are accepted: None, strings, booleans, complex numbers and objects
    are refused rather than converted (``np.asarray(None, float)`` is NaN,
    ``np.asarray("1", float)`` is 1.0 and True is 1.0).
    """
    if value is None or isinstance(value, (str, bytes)):
        raise refuse(name, value, "must be an array of real numbers")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):     # ragged nested sequences
        raw = None
    if raw is not None and raw.dtype.kind == "O" and all(
            isinstance(x, numbers.Real) and not isinstance(x, bool) for x in raw.ravel()):
        try:        # e.g. integers beyond int64, Fractions
            raw = raw.astype(float)
        except OverflowError:
            raise refuse(name, value, "must be finite") from None
    if raw is None or raw.dtype.kind not in "iuf":
        raise refuse(name, value, "must be an array of real numbers")
    array = raw.astype(float)
    if ndim is not None and array.ndim != ndim:
        raise ParameterError(
            f"{name} has {array.ndim} dimension(s), which is not allowed: must have {ndim}",
            parameter=name, value=value)
    if not np.all(np.isfinite(array)):
        bad = float(array[~np.isfinite(array)].ravel()[0])
        raise ParameterError(
            f"{name} contains {bad!r}, which is not allowed: all values must be finite",
            parameter=name, value=value)
    return array


def check_callable(name: str, value: object, *, optional: bool = False):
    """Return `value` if it is callable (or None when `optional`), else raise a ParameterError."""
    if (value is None and optional) or callable(value):
        return value
    raise refuse(name, value, "must be a callable" + (" or None" if optional else ""))


def check_flag(name: str, value: object) -> bool:
    """Return `value` as a bool if it is one (Python or numpy), else raise a ParameterError."""
    if not isinstance(value, (bool, np.bool_)):
        raise refuse(name, value, "must be True or False")
    return bool(value)


def check_names(name: str, values: object, choices: Iterable[str]) -> tuple[str, ...]:
    """Return `values` as a tuple if it is a list of names from `choices`.

    A single string is refused rather than read as a list of its characters.
    """
    options = tuple(choices)
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise refuse(name, values, f"must be a list of names from {', '.join(options)}")
    names = tuple(values)
    for item in names:
        if not isinstance(item, str) or item not in options:
            raise ParameterError(
                f"{name} entry {_describe(item)} is not allowed: must be one of {', '.join(options)}",
                parameter=name, value=values)
    return names


def check_gain(name: str, g):
    """`g` (a float or an array of gains) if finite with ``|g| <= MAX_GAIN``, else a ParameterError.

    :data:`~tdsuspension.limits.MAX_GAIN` = 1e8 N/m (N s/m for a velocity sensor): 500
    times the paper's tyre stiffness.
    """
    if np.ndim(g) == 0 and not isinstance(g, np.ndarray):
        g = float(check_real(name, g))
        bad = g if abs(g) > MAX_GAIN else None
    else:
        g = check_array(name, g)
        big = np.abs(g) > MAX_GAIN
        bad = float(g[big].ravel()[0]) if big.any() else None
    if bad is not None:
        raise ParameterError(f"{name} = {bad!r} is not allowed: |{name}| must be <= {MAX_GAIN:g} "
                             "(N/m, or N s/m for a velocity sensor; see tdsuspension.limits)",
                             parameter=name, value=bad)
    return g


def check_delay(name: str, tau):
    """`tau` (a float or an array of delays, s) if finite with ``0 <= tau <= MAX_DELAY``."""
    if np.ndim(tau) == 0 and not isinstance(tau, np.ndarray):
        tau = float(check_real(name, tau, nonnegative=True))
        bad = tau if tau > MAX_DELAY else None
    else:
        tau = check_array(name, tau)
        if np.any(tau < 0):
            bad = float(tau[tau < 0].ravel()[0])
            raise ParameterError(f"{name} = {bad!r} is not allowed: must be >= 0", parameter=name, value=bad)
        big = tau > MAX_DELAY
        bad = float(tau[big].ravel()[0]) if big.any() else None
    if bad is not None:
        raise ParameterError(f"{name} = {bad!r} is not allowed: must be <= {MAX_DELAY:g} s "
                             "(see tdsuspension.limits)", parameter=name, value=bad)
    return tau
