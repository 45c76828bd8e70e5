"""Conversion of results to JSON-compatible values."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping

import numpy as np

__all__ = ["to_jsonable", "dumps"]


def to_jsonable(value):
    """Recursively convert numpy scalars/arrays, tuples and non-finite floats (-> None)."""
    if hasattr(value, "to_dict") and not isinstance(value, type):
        return to_jsonable(value.to_dict())
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, complex):
        return {"real": to_jsonable(value.real), "imag": to_jsonable(value.imag)}
    return value


def dumps(value, *, indent: int | None = 2) -> str:
    """JSON text of `value` after :func:`to_jsonable` (strict: no NaN literals)."""
    return json.dumps(to_jsonable(value), indent=indent, allow_nan=False)
