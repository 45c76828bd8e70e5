"""The frequency response of a plant on a grid: one result for every plant, with its peaks."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError
from ..limits import MAX_FREQUENCY_POINTS, OMEGA_RANGE
from ..plant import as_plant
from .inputs import _check_omega, response_points
from .peaks import Peak, peak_search
from .transfer import closed_loop_responses, point_accelerations, transfer_function

__all__ = ["FrequencyResponse", "frequency_response", "find_peaks", "default_omega", "PAPER_RESPONSES"]

#: The paper's Figure 2 quantities: name -> (output, description). A plant with these
#: outputs gets them as aliases of :func:`frequency_response` by default.
PAPER_RESPONSES = {
    "H1": ("passenger_acceleration", "passenger acceleration per unit road velocity"),
    "H2": ("body_acceleration", "body acceleration per unit road velocity"),
}


def _paper_aliases(outputs) -> dict[str, str]:
    """The paper's ``H1`` and ``H2`` (:data:`PAPER_RESPONSES`) where there are both outputs."""
    aliases = {alias: output for alias, (output, _) in PAPER_RESPONSES.items()}
    return aliases if all(output in outputs for output in aliases.values()) else {}


def default_omega(omega_min: float = 0.1, omega_max: float = 200.0, points: int = 4000) -> np.ndarray:
    """A logarithmic grid of `points` angular frequencies from `omega_min` to `omega_max`, rad/s.

    The three numbers are the grid itself, so they stay positional. Frequencies must lie
    in [1e-6, 1e7] rad/s and there are at most 200 000 points
    (:data:`~tdsuspension.limits.OMEGA_RANGE`, :data:`~tdsuspension.limits.MAX_FREQUENCY_POINTS`).
    """
    low, high = OMEGA_RANGE
    omega_min = check_real("omega_min", omega_min, positive=True)
    omega_max = check_real("omega_max", omega_max, positive=True)
    for name, value in (("omega_min", omega_min), ("omega_max", omega_max)):
        if not low <= value <= high:
            raise ParameterError(f"{name} = {value!r} is not allowed: must be within [{low:g}, {high:g}] "
                                 "rad/s (see tdsuspension.limits)", parameter=name, value=value)
    points = check_real("points", points, integer=True, low=3, high=MAX_FREQUENCY_POINTS)
    if omega_max <= omega_min:
        raise ParameterError(
            f"omega_max = {omega_max!r} is not allowed: must be > omega_min = {omega_min!r}",
            parameter="omega_max", value=omega_max)
    return np.geomspace(omega_min, omega_max, points)


def _curve(plant, kind: str, target: str, *, speed, track):
    """The exact magnitude of a response as a function of omega (see :meth:`FrequencyResponse.magnitude`)."""

    def curve(omega) -> np.ndarray:
        omega = np.asarray(omega, dtype=float)
        if omega.size == 0:
            return np.empty(0)
        if kind == "point":
            h = point_accelerations(plant, omega, points=[target], speed=speed, track=track)[target]
            return np.abs(h) / omega
        h = np.abs(transfer_function(plant, omega, outputs=[target], speed=speed, track=track)[target])
        return h / omega if kind == "output_rate" else h

    return curve


@dataclass(frozen=True)
class FrequencyResponse:
    """The closed-loop response of a plant to the road on a frequency grid.

    Attributes
    ----------
    plant : Plant
    omega : ndarray, shape (n,)
        Angular frequencies, rad/s.
    responses : dict of str -> complex ndarray, shape (n,)
        Each named output per unit road displacement (e.g. (m/s^2)/m, N/m).
    accelerations : dict of str -> complex ndarray, shape (n,)
        The vertical acceleration of masses, bodies and points per unit road displacement,
        (m/s^2)/m, by node name.
    track : str or None
        The excited track (None: every track with the same profile).
    speed : float or None
        m/s, for the wheelbase delays (None: :data:`~tdsuspension.frequency.DEFAULT_SPEED`).
    aliases : dict of str -> str
        Other names of responses per unit road *velocity*: an alias of an output (the
        paper's ``H1`` -> ``passenger_acceleration``) or of a node (``H1`` -> ``passenger``).
    """

    plant: object
    omega: np.ndarray
    responses: dict = field(repr=False)
    accelerations: dict = field(repr=False, default_factory=dict)
    track: str | None = None
    speed: float | None = None
    aliases: dict = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """Every name :meth:`magnitude` and :meth:`peaks` take."""
        return (*self.aliases, *self.responses, *self.accelerations)

    @property
    def headline(self) -> tuple[str, ...]:
        """The responses a summary shows: the aliases where there are any (the paper's ``H1``,
        ``H2``), else every node's acceleration, else every output."""
        return tuple(self.aliases) or tuple(self.accelerations) or tuple(self.responses)

    def _resolve(self, name: str) -> tuple[str, str]:
        """(kind, target): ``output`` (per road displacement), ``output_rate`` (an output per
        road velocity, through an alias) or ``point`` (a node's acceleration per road velocity)."""
        check_choice("response", name, list(self.names))
        target = self.aliases.get(name)
        if target is not None:
            return ("output_rate", target) if target in self.responses else ("point", target)
        return ("output", name) if name in self.responses else ("point", name)

    def magnitude(self, name: str) -> np.ndarray:
        """``|H|`` on the grid: an output's per unit road displacement; a node's acceleration and
        an alias per unit road velocity (1/s for an acceleration)."""
        kind, target = self._resolve(name)
        if kind == "point":
            return np.abs(self.accelerations[target]) / self.omega
        if kind == "output_rate":
            return np.abs(self.responses[target] / (1j * self.omega))
        return np.abs(self.responses[target])

    def peaks(self, name: str, *, min_prominence: float = 0.02) -> list[Peak]:
        """Interior local maxima of :meth:`magnitude`, refined on the exact response.

        See :func:`find_peaks` for `min_prominence` (a fraction of the largest value).
        """
        min_prominence = check_real("min_prominence", min_prominence, nonnegative=True)
        kind, target = self._resolve(name)
        curve = _curve(self.plant, kind, target, speed=self.speed, track=self.track)
        return peak_search(curve, self.omega, self.magnitude(name), min_prominence)

    def to_dict(self, *, peaks=None, curves: bool = False) -> dict[str, object]:
        """The grid, the peaks of `peaks` (names; default :attr:`headline`) and, with
        `curves`, every magnitude on the grid."""
        names = self.headline if peaks is None else tuple(peaks)
        found: dict = {}
        out_peaks = {}
        for name in names:
            key = self._resolve(name)
            if key not in found:
                found[key] = [p.to_dict() for p in self.peaks(name)]
            out_peaks[name] = found[key]
        out: dict[str, object] = {
            "model": self.plant.name,
            "omega_range_rad_s": [float(self.omega[0]), float(self.omega[-1])],
            "points": int(self.omega.size),
            "track": self.track or "all",
            "peaks": out_peaks,
        }
        if curves:
            out["omega_rad_s"] = self.omega.tolist()
            out["magnitude"] = {name: self.magnitude(name).tolist() for name in self.names}
        return out

    def plot(self, names=None, *, path=None, label: str = "", mark_peaks=True):
        """Plot :meth:`magnitude` of `names` (default :attr:`headline`), one panel each
        (:func:`tdsuspension.plotting.plot_frequency_response`); returns (Figure, Axes)."""
        from ..plotting.frequency import plot_frequency_response

        return plot_frequency_response([(label or self.plant.name, self)], path=path,
                                       names=self.headline if names is None else tuple(names),
                                       mark_peaks=mark_peaks)


def _check_grid(omega) -> np.ndarray:
    omega = _check_omega(omega, positive=True)
    if omega.size < 3:
        raise ParameterError(f"omega has {omega.size} values, which is not allowed: at least 3 frequencies "
                             "> 0 rad/s", parameter="omega", value=omega)
    if omega.size > MAX_FREQUENCY_POINTS or np.any((omega < OMEGA_RANGE[0]) | (omega > OMEGA_RANGE[1])):
        raise ParameterError(
            f"omega is not allowed: at most {MAX_FREQUENCY_POINTS} frequencies within "
            f"[{OMEGA_RANGE[0]:g}, {OMEGA_RANGE[1]:g}] rad/s (see tdsuspension.limits)",
            parameter="omega", value=omega)
    return np.sort(omega)


def frequency_response(plant, omega=None, *, outputs=None, points=None, track: str | None = None,
                       speed: float | None = None, aliases=None) -> FrequencyResponse:
    """Frequency response of a plant's outputs and nodes to the road (:class:`FrequencyResponse`).

    One solve of the closed loop (every channel with its gain and delay,
    :func:`~tdsuspension.frequency.transfer_function`) gives both.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``).
    omega : array_like, optional
        Angular frequencies in rad/s, > 0, at least 3 (default :func:`default_omega`).
    outputs : sequence of str, optional
        Outputs to compute (default all of the plant's; ``()`` for none).
    points : sequence of str, optional
        Masses, bodies and points whose acceleration to compute (default
        :func:`~tdsuspension.frequency.response_points`; ``()`` for none).
    track : str, optional
        Excite only this track (default every track with the same profile).
    speed : float, optional
        m/s, for the wheelbase delays (default :data:`~tdsuspension.frequency.DEFAULT_SPEED`).
    aliases : mapping of str -> str, optional
        Other names of outputs or nodes, read per unit road velocity; default the paper's
        ``H1`` and ``H2`` (:data:`PAPER_RESPONSES`) where the plant has both outputs.

    Notes
    -----
    The transfer function is the steady state only if the closed loop is stable; check
    with :func:`tdsuspension.analyze_stability` where a channel has a gain.

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> fr = frequency_response(load_model("seat-quarter-car"))
    >>> [round(p.magnitude, 2) for p in fr.peaks("H2")]
    [12.46, 8.17]
    >>> [round(p.magnitude, 2) for p in fr.peaks("body")]
    [12.46, 8.17]
    """
    plant = as_plant(plant)
    omega = default_omega() if omega is None else _check_grid(omega)
    responses, accelerations = closed_loop_responses(plant, omega, outputs=outputs, points=points, speed=speed,
                                                     track=track)
    aliases = _paper_aliases(responses) if aliases is None else dict(aliases)
    for alias, target in aliases.items():
        check_choice(f"alias {alias}", target, [*responses, *accelerations])
    return FrequencyResponse(plant=plant, omega=omega, responses=responses, accelerations=accelerations,
                             track=track, speed=speed, aliases=aliases)


def find_peaks(plant, name: str, omega, magnitude, *, min_prominence: float = 0.02, speed: float | None = None,
               track: str | None = None) -> list[Peak]:
    """Interior local maxima of a sampled magnitude curve of a plant, refined by bounded search.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one; its exact response refines the peaks.
    name : str
        An output name (per unit road displacement), a node name or ``"H1"`` / ``"H2"``
        (per unit road velocity; see :meth:`FrequencyResponse.magnitude`).
    omega, magnitude : ndarray, shape (n,)
        The sampled curve (rad/s, ``|H|``).
    min_prominence : float
        Keep maxima whose topographic prominence is at least this fraction of the curve's
        largest value (drops the small ripples a delay adds at high frequency).
    speed, track
        As in :func:`frequency_response`.

    Notes
    -----
    A peak is a property of the transfer function, not of the window
    (:func:`~tdsuspension.frequency.peaks.peak_search`): the prominence is measured on the
    curve continued a factor :data:`~tdsuspension.frequency.peaks.PEAK_CONTEXT` beyond both
    ends of the grid, and each maximum is refined with Brent's bounded method on the exact
    transfer function, not on the sampled curve.
    """
    plant = as_plant(plant)
    min_prominence = check_real("min_prominence", min_prominence, nonnegative=True)
    outputs = plant.output_names
    aliases = _paper_aliases(outputs)
    names = [*aliases, *outputs, *response_points(plant)]
    check_choice("name", name, names)
    if name in aliases:
        kind, target = "output_rate", aliases[name]
    else:
        kind, target = ("output", name) if name in outputs else ("point", name)
    curve = _curve(plant, kind, target, speed=speed, track=track)
    return peak_search(curve, omega, magnitude, min_prominence)

