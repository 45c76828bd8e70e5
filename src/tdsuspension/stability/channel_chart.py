"""Stability charts over any two channel parameters (``tau_front`` vs ``tau_rear``,
``g_front`` vs ``g_rear`` at fixed delays, or a gain against a delay).

Each grid point's spectral abscissa comes from one collocation of the generator (the N of
the chart's largest delays, no convergence loop) with Newton refinement on ``det Z(s)``:
a display quantity, checked at the chart's own design point by the full analysis.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from .delays import _initial_n, channel_roots, channel_system

__all__ = ["ChannelChart", "channel_chart", "chart_parameters"]

_PARAMETER = re.compile(r"^(g|tau)_(.+)$")


def chart_parameters(plant) -> tuple[str, ...]:
    """The chart's parameter names: ``g_NAME`` and ``tau_NAME`` for every channel."""
    return tuple(f"{kind}_{c.name}" for c in plant.channels for kind in ("g", "tau"))


def _parse(plant, name: str, label: str) -> tuple[str, int]:
    match = _PARAMETER.match(name) if isinstance(name, str) else None
    if not match or match.group(2) not in plant.channel_names:
        raise ParameterError(f"{label} = {name!r} is not allowed: must be one of "
                             f"{', '.join(chart_parameters(plant))}", parameter=label, value=name)
    return match.group(1), plant.channel_names.index(match.group(2))


@dataclass(frozen=True)
class ChannelChart:
    """The spectral abscissa over a grid of two channel parameters.

    Attributes
    ----------
    x_name, y_name : str
        ``g_NAME`` (N/m, or N s/m) or ``tau_NAME`` (s).
    x, y : ndarray
        The axes.
    abscissa : ndarray, shape (len(x), len(y))
        ``max Re s`` (1/s); < 0 where the loop is stable.
    point : dict
        The plant's own values and its verdict there.
    seconds : float
    """

    x_name: str
    y_name: str
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    abscissa: np.ndarray = field(repr=False)
    point: dict
    seconds: float
    model: str = ""

    @property
    def stable(self) -> np.ndarray:
        return self.abscissa < 0

    @property
    def stable_fraction(self) -> float:
        return float(np.mean(self.stable))

    def to_dict(self, *, grids: bool = False) -> dict[str, object]:
        out = {"model": self.model, "x": self.x_name, "y": self.y_name,
               "x_range": [float(self.x[0]), float(self.x[-1])], "y_range": [float(self.y[0]), float(self.y[-1])],
               "resolution": [int(self.x.size), int(self.y.size)], "stable_fraction": self.stable_fraction,
               "point": self.point, "seconds": self.seconds}
        if grids:
            out.update({"x_values": self.x.tolist(), "y_values": self.y.tolist(),
                        "spectral_abscissa": self.abscissa.tolist()})
        return out

    def plot(self, **kwargs):
        """Draw with :func:`tdsuspension.plotting.plot_channel_chart`."""
        from ..plotting.stability import plot_channel_chart

        return plot_channel_chart(self, **kwargs)


def channel_chart(plant, *, x: str, y: str, x_values, y_values) -> ChannelChart:
    """Spectral abscissa of `plant`'s loop over a grid of two channel parameters.

    Parameters
    ----------
    plant : Plant
    x, y : str
        Parameter names, ``g_NAME`` or ``tau_NAME`` (:func:`chart_parameters`); distinct.
    x_values, y_values : array_like
        The grid (N/m or N s/m for gains, s >= 0 for delays).

    Returns
    -------
    ChannelChart
    """
    from ..plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    kx, jx = _parse(plant, x, "x")
    ky, jy = _parse(plant, y, "y")
    if (kx, jx) == (ky, jy):
        raise ParameterError(f"y = {y!r} is not allowed: it is the same parameter as x")
    xs = np.asarray(x_values, dtype=float).ravel()
    ys = np.asarray(y_values, dtype=float).ravel()
    for kind, values, label in ((kx, xs, x), (ky, ys, y)):
        if kind == "tau" and np.any(values < 0):
            raise ParameterError(f"{label} values are not allowed below 0 (delays, s)")
    start = time.perf_counter()
    base = channel_system(plant)
    gains0, delays0 = base.gains.copy(), base.delays.copy()
    # one discretisation for the whole chart: the N its largest delays and gains need
    top = base.with_values(
        gains=_with(gains0, (kx, jx, xs), (ky, jy, ys), "g", np.max, abs_=True),
        delays=_with(delays0, (kx, jx, xs), (ky, jy, ys), "tau", np.max))
    n = _initial_n(top) if top.tau_max > 0 else None
    out = np.empty((xs.size, ys.size))
    for a, xv in enumerate(xs):
        for b, yv in enumerate(ys):
            gains, delays = gains0.copy(), delays0.copy()
            for kind, j, value in ((kx, jx, xv), (ky, jy, yv)):
                (gains if kind == "g" else delays)[j] = value
            system = base.with_values(gains=gains, delays=delays)
            r = channel_roots(system, count=2, n_initial=n, n_max=n) if n else channel_roots(system, count=2)
            out[a, b] = r.abscissa
    from .screen import screen_loops

    own = channel_roots(base)
    # the plant's own loop gets the one verdict of the stability screen; the grid is a map
    # of the spectral abscissa
    verdict = screen_loops(plant, [[c.gain for c in plant.channels]], [[c.delay for c in plant.channels]])
    point = {"x": float((gains0 if kx == "g" else delays0)[jx]), "y": float((gains0 if ky == "g" else delays0)[jy]),
             "spectral_abscissa": own.abscissa, "stable": bool(verdict.stable[0])}
    return ChannelChart(x_name=x, y_name=y, x=xs, y=ys, abscissa=out, point=point,
                        seconds=time.perf_counter() - start, model=plant.name)


def _with(values, first, second, kind, reduce, abs_=False):
    out = np.abs(values) if abs_ else values.copy()
    for k, j, grid in (first, second):
        if k == kind:
            out[j] = reduce(np.abs(grid) if abs_ else grid)
    return out
