"""One way in for every analysis: a :class:`~tdsuspension.plant.Plant`, or an adapter
that carries one (an object whose ``plant`` attribute is a Plant, as the paper's
``VehicleModel``)."""

from __future__ import annotations

from ..errors import ParameterError
from .plant import Plant


def as_plant(obj, *, argument: str = "plant") -> Plant:
    """The :class:`Plant` behind ``obj``.

    Parameters
    ----------
    obj : Plant or adapter
        A plant, or an object with a ``plant`` attribute holding one.
    argument : str
        The argument's name, for the error message.

    Raises
    ------
    ParameterError
        ``obj`` is neither.
    """
    if isinstance(obj, Plant):
        return obj
    inner = getattr(type(obj), "plant", None) is not None and getattr(obj, "plant", None)
    if isinstance(inner, Plant):
        return inner
    shown = repr(obj) if obj is None or isinstance(obj, (str, int, float)) else type(obj).__name__
    hint = (f"; for the preset, tdsuspension.load_model({obj!r})" if isinstance(obj, str)
            else " (tdsuspension.Plant, tdsuspension.load_model(NAME) or a model file)")
    raise ParameterError(f"{argument} = {shown:.80} is not allowed: must be a Plant{hint}",
                         parameter=argument, value=obj)
