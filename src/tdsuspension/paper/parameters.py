"""Vehicle parameters of the paper's 3-DOF seat-body-wheel model (its Table 1).

The parameters are an immutable, validated dataclass: the seat-quarter-car preset's record
:class:`~tdsuspension.models.paper.SeatQuarterCarParameters` with the paper's derived
quantities. Variants are made with :func:`dataclasses.replace`,
:meth:`VehicleParameters.with_overrides` (the CLI's ``--set NAME=VALUE``) or read from a
TOML file with :meth:`VehicleParameters.from_toml`; :meth:`VehicleParameters.to_plant`
builds the preset from the values.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from .._io import read_text
from .._validation import _parse_assignments, check_real, parse_assignments
from ..errors import ParameterError
from ..limits import MAX_DELAY, MAX_GAIN
from ..models.paper import SeatQuarterCarParameters, seat_quarter_car
from ..plant import GRAVITY

__all__ = ["VehicleParameters", "NondimensionalGroups", "PAPER_TABLE1", "GRAVITY", "parse_assignments",
           "c2_from_zeta2"]

@dataclass(frozen=True, kw_only=True)
class VehicleParameters(SeatQuarterCarParameters):
    """Masses, stiffnesses and dampings of the quarter-car-with-seat model (Table 1).

    All values are SI; the fields, their defaults (the paper's Table 1) and their checks
    are those of :class:`~tdsuspension.models.paper.SeatQuarterCarParameters`.

    Raises
    ------
    ParameterError
        If a value is not a finite real number, a mass or stiffness is not positive, a
        damping is negative, or a value lies outside the generous physical ranges of
        :mod:`tdsuspension.limits` (masses 1e-3 to 1e7 kg, stiffnesses 1 to 1e10 N/m,
        dampings up to 1e8 N s/m).

    Examples
    --------
    >>> from tdsuspension.paper import VehicleParameters
    >>> p = VehicleParameters()
    >>> p.k3
    190000.0
    >>> p.with_overrides({"c2": 500}).c2
    500.0
    >>> p.to_plant().name
    'seat-quarter-car'
    """

    # ------------------------------------------------------------------ construction
    @classmethod
    def describe(cls) -> dict[str, dict[str, str]]:
        """Description and unit of each parameter (for reports and help texts)."""
        return {
            f.name: {"description": f.metadata["description"], "unit": f.metadata["unit"]}
            for f in dataclasses.fields(cls)
        }

    @classmethod
    def from_mapping(cls, values: Mapping[str, object], *, source: str = "parameters"):
        """Build from a mapping of parameter names to values; unknown names are errors."""
        base = cls()
        return base.with_overrides(values, source=source)

    @classmethod
    def from_toml(cls, path: str | Path) -> "VehicleParameters":
        """Read parameters from a TOML file.

        The file holds parameter names at the top level or in a ``[vehicle]`` table, e.g.::

            [vehicle]
            m_p = 80.0
            c2 = 1200.0

        Names not given keep their Table 1 value. Unknown keys are errors. A UTF-8
        byte-order mark at the start (written by some Windows editors) is accepted.

        Raises
        ------
        ParameterError
            If the file cannot be read, is not a regular file (a directory, a FIFO, a
            device) or is larger than 1 MiB (both checked before reading), is not valid
            TOML, holds unknown keys or invalid values.
        """
        path = Path(path)
        text = read_text("--params", path)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(
                f"--params = {str(path)!r} is not allowed: not valid TOML ({exc})"
            ) from None
        if "vehicle" not in data and any(isinstance(data.get(k), list) and data[k]
                                         and all(isinstance(e, dict) for e in data[k])
                                         for k in ("mass", "body", "spring")):
            # a model file (docs/model-files.md) given where Table 1's names are expected
            raise ParameterError(
                f"--params = {str(path)!r} is not allowed: it is a model file ([[mass]], [[spring]]...), "
                "not a parameter file naming m_p, m_s, m_u, k1, k2, k3, c1, c2: give it as --model "
                f"{str(path)!r} instead ('tdsuspension models --model {path}' lists its parameters)"
            )
        if "vehicle" in data:
            extra = sorted(set(data) - {"vehicle"})
            if extra:
                raise ParameterError(
                    f"{path.name}: key {extra[0]!r} is not allowed: "
                    "with a [vehicle] table the file may hold nothing else"
                )
            data = data["vehicle"]
            if not isinstance(data, dict):
                raise ParameterError(
                    f"{path.name}: key 'vehicle' is not allowed as a value: must be a table"
                )
        return cls.from_mapping(data, source=path.name)

    def with_overrides(
        self, values: Mapping[str, object] | Iterable[str], *, source: str = "--set"
    ) -> "VehicleParameters":
        """Return a copy with some parameters changed.

        Parameters
        ----------
        values : mapping or iterable of str
            ``{"c2": 500.0}`` or strings ``"NAME=VALUE"`` as given to ``--set``.
        source : str
            Where the values come from, used in error messages.

        Raises
        ------
        ParameterError
            For an unknown name, a malformed assignment or an invalid value; the message
            names `source` and the value as it was written.
        """
        if isinstance(values, (str, bytes)) or not isinstance(values, (Mapping, Iterable)):
            raise ParameterError(
                f"values = {values!r} is not allowed: must be a mapping of names to values or "
                "a list of 'NAME=VALUE' strings (one string is not a list)",
                parameter="values", value=values)
        if isinstance(values, Mapping):
            texts = {}
        else:
            values, texts = _parse_assignments(values, source=source)
        allowed = self.names()
        changes = {}
        for name, value in values.items():
            if name not in allowed:
                raise ParameterError(
                    f"{source}: parameter {name!r} is not allowed: "
                    f"must be one of {', '.join(allowed)}"
                )
            changes[name] = value
        try:
            return dataclasses.replace(self, **changes)
        except ParameterError as exc:
            name = exc.parameter
            if name not in changes:
                raise
            shown = texts[name] if name in texts else repr(changes[name])
            where = f"{source} " if source.startswith("-") else f"{source}: "
            restated = exc.restated(f"{where}{name} = {shown}", parameter=name, value=changes[name])
            if restated is None:
                raise
            raise restated from None

    # ------------------------------------------------------------------ derived quantities
    @property
    def total_mass(self) -> float:
        """m_p + m_s + m_u, kg."""
        return self.m_p + self.m_s + self.m_u

    @property
    def static_tire_load(self) -> float:
        """Static tyre load F = (m_p + m_s + m_u) g of the paper's Eq. (18), N."""
        return self.total_mass * GRAVITY

    def g1_from_gain(self, g: float) -> float:
        """Dimensionless feedback gain ``g1 = g / k1`` of Eq. (7)-(8)."""
        return g / self.k1

    def gain_from_g1(self, g1: float) -> float:
        """Feedback gain ``g = g1 * k1`` in N/m."""
        return g1 * self.k1

    def nondimensional(self, *, g: float = 0.0, tau: float = 0.0) -> "NondimensionalGroups":
        """The dimensionless groups of the paper's Eq. (6)-(8), with the feedback's
        ``g1 = g / k1`` and ``tau* = tau / T`` for a gain `g` (N/m) and delay `tau` (s)."""
        return NondimensionalGroups.from_parameters(self, g=g, tau=tau)

    def to_plant(self, *, channel=None):
        """The seat-quarter-car preset (:func:`~tdsuspension.models.paper.seat_quarter_car`)
        with these values and `channel` (default: the paper's, passive)."""
        return seat_quarter_car(self, channel=channel)


@dataclass(frozen=True)
class NondimensionalGroups:
    """Dimensionless groups of the paper's Section 3 (Eq. 6-8).

    With the time scale ``T = sqrt(m_p / k1)`` (dimensionless time ``t* = t / T``,
    ``tau* = tau / T``):

    ``zeta1 = c1 / sqrt(m_p k1)``, ``zeta2 = c2 / sqrt(m_p k2)``,
    ``gamma1 = m_p / m_s``, ``gamma2 = m_p / m_u``, ``kappa1 = k2 / k1``,
    ``kappa2 = k3 / k1`` and, for a feedback gain g (N/m) and delay tau (s), ``g1 = g / k1``
    and ``tau* = tau / T`` (both 0 when no feedback is given).

    Notes
    -----
    The paper prints ``dt* = sqrt(m_p/k1) dt``; the scaling that turns Eq. (1) into
    Eq. (6) is ``t = T t*`` (so ``d/dt = (1/T) d/dt*``), which is what is used here.

    With ``zeta2`` defined as printed (``c2 / sqrt(m_p k2)``, also the axis of
    Figure 3), dividing Eq. (2) by ``m_s k1 / m_p`` gives the suspension damping term
    ``gamma1 * zeta2 * sqrt(kappa1) * (x_s' - x_u')``; the printed Eq. (7)-(8) omit the
    factor ``sqrt(kappa1)`` (they would hold for ``zeta2 = c2 / sqrt(m_p k1)``).
    :attr:`suspension_damping` is the coefficient that actually multiplies the
    relative velocity in the dimensionless equations.
    """

    zeta1: float
    zeta2: float
    gamma1: float
    gamma2: float
    kappa1: float
    kappa2: float
    time_scale: float
    g1: float = 0.0
    tau_star: float = 0.0

    @classmethod
    def from_parameters(cls, p: VehicleParameters, *, g: float = 0.0,
                        tau: float = 0.0) -> "NondimensionalGroups":
        g = check_real("g", g, low=-MAX_GAIN, high=MAX_GAIN)
        tau = check_real("tau", tau, nonnegative=True, high=MAX_DELAY)
        time_scale = math.sqrt(p.m_p / p.k1)
        return cls(
            zeta1=p.c1 / math.sqrt(p.m_p * p.k1),
            zeta2=p.c2 / math.sqrt(p.m_p * p.k2),
            gamma1=p.m_p / p.m_s,
            gamma2=p.m_p / p.m_u,
            kappa1=p.k2 / p.k1,
            kappa2=p.k3 / p.k1,
            time_scale=time_scale,
            g1=g / p.k1,
            tau_star=tau / time_scale,
        )

    @property
    def suspension_damping(self) -> float:
        """``zeta2 * sqrt(kappa1) = c2 / sqrt(m_p k1)``: the damping group of Eq. (7)-(8)."""
        return self.zeta2 * math.sqrt(self.kappa1)

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


def c2_from_zeta2(parameters: VehicleParameters, zeta2: float) -> float:
    """Suspension damping c2 (N s/m) that gives the dimensionless ``zeta2``."""
    return zeta2 * math.sqrt(parameters.m_p * parameters.k2)


#: The paper's Table 1 (its default vehicle).
PAPER_TABLE1 = VehicleParameters()
