"""The exception family of tdsuspension.

Every error a user can cause is one of these. Messages name the parameter, the value that
was given and what is allowed, so that the command-line interface can print them as a
single line (see :mod:`tdsuspension.cli`).
"""

from __future__ import annotations

__all__ = [
    "TdsuspensionError",
    "ParameterError",
    "StabilityError",
    "SimulationError",
]


class TdsuspensionError(Exception):
    """Base class of every error raised on purpose by tdsuspension."""


class ParameterError(TdsuspensionError, ValueError):
    """An input (parameter, option, file) is invalid."""


class StabilityError(TdsuspensionError):
    """A requested operation needs a stable closed loop and the loop is unstable."""


class SimulationError(TdsuspensionError, RuntimeError):
    """A time simulation could not be carried out (e.g. it diverged)."""
