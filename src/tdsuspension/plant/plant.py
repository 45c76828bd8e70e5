"""One description of a linear vehicle, and the matrices every analysis reads from it.

A :class:`Plant` lists its parts (:mod:`.elements`); its generalised coordinates ``q`` are
the heave of each mass and the heave, pitch and roll of each rigid body, in the order the
parts are listed. The equations of motion are

``M q'' + C q' + K q = B f + K_r r(t) + C_r r'(t)``

with ``f`` the actuator forces and ``r`` the road displacement under each road contact.
The state is ``X = [q'; q]`` (velocities first, the paper's Eq. 5 order). Float matrices
(:attr:`Plant.matrices`) and exact rational ones (:meth:`Plant.exact_matrices`, for the
exact stability analysis) come from the same assembly.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import numpy as np

from .._rational import exact
from .._validation import check_real
from ..errors import ParameterError
from .elements import (
    OUTPUT_QUANTITIES,
    ROAD,
    Actuator,
    Channel,
    Damper,
    Mass,
    Output,
    Point,
    RigidBody,
    Sensor,
    Spring,
)

__all__ = [
    "GRAVITY",
    "Plant",
    "PlantMatrices",
    "Contact",
    "Objective",
    "TravelLimit",
    "StaticEquilibrium",
]

#: Standard gravity, m/s^2 (the value of the paper's Eq. 18).
GRAVITY = 9.81

#: How a value's provenance begins: taken from the cited ``source``, ``derived`` from
#: other values, ``assumed`` (no source gives it), or ``given`` by the user (``--set``).
PROVENANCE_KINDS = ("source", "derived", "assumed", "given")


@dataclass(frozen=True)
class Contact:
    """A road contact: the node on the road, its position and its track.

    ``track`` is ``"left"`` (y > 0), ``"right"`` (y < 0) or ``"centre"`` (y = 0).
    """

    node: str
    x: float
    y: float

    @property
    def track(self) -> str:
        return "left" if self.y > 0 else ("right" if self.y < 0 else "centre")

    def to_dict(self) -> dict[str, object]:
        return {"node": self.node, "x": self.x, "y": self.y, "track": self.track}


@dataclass(frozen=True)
class Objective:
    """The weights of an Eq. (15)-like fitness ``J = sum w_i sigma_i / sigma_i,passive``."""

    weights: tuple[tuple[str, float], ...]

    def to_dict(self) -> dict[str, float]:
        return dict(self.weights)


@dataclass(frozen=True)
class TravelLimit:
    """A limit on an element's deflection ``|z_a - z_b| <= limit`` (m), e.g. the
    suspension working space of the paper's Eq. (17)."""

    element: str
    limit: float

    def to_dict(self) -> dict[str, object]:
        return {"element": self.element, "limit": self.limit}


@dataclass(frozen=True)
class PlantMatrices:
    """The matrices of a plant (float or exact rational entries, lists of rows).

    ``M q'' + C q' + K q = B f + K_road r + C_road r'``; the state space
    ``X' = A X + B_x f + E r + E_dot r'`` with ``X = [q'; q]``; outputs
    ``Y = C_y X + D_y f + F_y r + G_y r'``; ``sensors[j]`` is channel j's row
    (``y_j = sensors[j] . X``).
    """

    M: object
    C: object
    K: object
    B: object
    K_road: object
    C_road: object
    A: object
    B_x: object
    E: object
    E_dot: object
    C_y: object
    D_y: object
    F_y: object
    G_y: object
    sensors: object


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static deflection under gravity and the static load of each road contact."""

    displacement: dict[str, float]
    contact_loads: dict[str, float]
    total_weight: float

    def to_dict(self) -> dict[str, object]:
        return {"displacement_m": dict(self.displacement), "contact_load_N": dict(self.contact_loads),
                "total_weight_N": self.total_weight}


def _tuple_of(kind, items, label: str) -> tuple:
    if isinstance(items, (str, bytes)) or not isinstance(items, Iterable):
        raise ParameterError(f"{label} = {items!r} is not allowed: must be a sequence of {kind.__name__}")
    items = tuple(items)
    for item in items:
        if not isinstance(item, kind):
            raise ParameterError(f"{label} = {item!r} is not allowed: must be a {kind.__name__}")
    return items


@dataclass(frozen=True, kw_only=True)
class Plant:
    """A linear vehicle: the single source of its physics.

    Parameters
    ----------
    name : str
    masses : sequence of Mass
    bodies : sequence of RigidBody
    points : sequence of Point
        Points on the rigid bodies.
    springs, dampers : sequence of Spring, Damper
    actuators : sequence of Actuator
    channels : sequence of Channel
        Delayed feedback channels ``f_j = g_j y_j(t - tau_j)``; an actuator without a
        channel applies no force.
    outputs : sequence of Output, optional
        Named outputs; default: every mass's and point's acceleration, every suspension
        element's deflection, every contact's dynamic load and every actuator's force.
    objective : mapping of output name to weight, optional
        The fitness of the optimiser (Eq. 15); default: equal weights on the first
        acceleration output and on every deflection and dynamic load.
    travel_limits : mapping of element name to limit (m), optional
    aliases : mapping of str to str, optional
        Other names of parameters for :meth:`with_values` (the paper's ``m_p`` for the
        passenger's mass).
    provenance : mapping of str to str, optional
        Where each value comes from, by parameter name (:meth:`parameters`) or position
        (``NODE.x``, ``NODE.y`` of a mass, body or point, m); each text begins with one of
        :data:`PROVENANCE_KINDS` and a colon (``"source: Table 1"``, ``"derived: ..."``,
        ``"assumed: ..."``). :meth:`with_values` marks what it changes as ``given``.
    source : str
        Where the numbers come from.
    description : str

    Raises
    ------
    ParameterError
        Naming the part and what is wrong: a duplicate name, an unknown end, a mass with no
        spring path to the road, a free rotation, a channel on an unknown actuator.
    """

    name: str
    masses: tuple[Mass, ...] = ()
    bodies: tuple[RigidBody, ...] = ()
    points: tuple[Point, ...] = ()
    springs: tuple[Spring, ...] = ()
    dampers: tuple[Damper, ...] = ()
    actuators: tuple[Actuator, ...] = ()
    channels: tuple[Channel, ...] = ()
    outputs: tuple[Output, ...] | None = None
    objective: Objective | Mapping[str, float] | None = None
    travel_limits: tuple[TravelLimit, ...] | Mapping[str, float] = ()
    aliases: Mapping[str, str] | tuple[tuple[str, str], ...] = ()
    # documentation of the values, like `source`, but left out of equality: the same vehicle
    # built through another path (a constructor argument, --set) is the same plant
    provenance: Mapping[str, str] | tuple[tuple[str, str], ...] = field(default=(), compare=False)
    source: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ParameterError(f"model name = {self.name!r} is not allowed: must be a non-empty string")
        for attr, kind in (("masses", Mass), ("bodies", RigidBody), ("points", Point), ("springs", Spring),
                           ("dampers", Damper), ("actuators", Actuator), ("channels", Channel)):
            object.__setattr__(self, attr, _tuple_of(kind, getattr(self, attr), attr))
        if not self.masses and not self.bodies:
            raise ParameterError(f"model {self.name!r} is not allowed: it has no mass or body")
        self._check_names()
        nodes = self._node_names()
        for p in self.points:
            if p.body not in {b.name for b in self.bodies}:
                raise ParameterError(f"point {p.name!r}: body = {p.body!r} is not allowed: no such rigid body")
        for e in (*self.springs, *self.dampers):
            for end in e.between:
                if end != ROAD and end not in nodes:
                    raise ParameterError(f"{e.name}.between: {end!r} is not allowed: no mass, body or point "
                                         f"of that name (known: {', '.join(sorted(nodes))}, road)")
        for a in self.actuators:
            for end in (a.on, a.reaction):
                if end is not None and end != ROAD and end not in nodes:
                    raise ParameterError(f"actuator {a.name!r}: {end!r} is not allowed: no mass, body or point "
                                         "of that name")
        actuators = {a.name for a in self.actuators}
        for ch in self.channels:
            if ch.actuator not in actuators:
                raise ParameterError(f"feedback {ch.name!r}: actuator = {ch.actuator!r} is not allowed: "
                                     f"must be one of {', '.join(sorted(actuators)) or '(no actuators)'}")
            for term in ch.sensor.terms:
                if term.node not in nodes:
                    raise ParameterError(f"feedback {ch.name!r}: sensor = {str(ch.sensor)!r} is not allowed: "
                                         f"{term.node!r} is no mass, body or point")
        if not self.contacts:
            raise ParameterError(f"model {self.name!r} is not allowed: no spring or damper reaches the road")
        if self.outputs is None:
            object.__setattr__(self, "outputs", self._default_outputs())
        else:
            object.__setattr__(self, "outputs", _tuple_of(Output, self.outputs, "outputs"))
        self._check_outputs()
        self._check_restrained()
        object.__setattr__(self, "objective", self._checked_objective(self.objective))
        object.__setattr__(self, "travel_limits", self._checked_travel(self.travel_limits))
        object.__setattr__(self, "aliases", self._checked_aliases(self.aliases))
        object.__setattr__(self, "provenance", self._checked_provenance(self.provenance))

    # ------------------------------------------------------------------ validation
    def _check_names(self) -> None:
        seen: dict[str, str] = {}
        for kind, parts in (("mass", self.masses), ("body", self.bodies), ("point", self.points),
                            ("spring", self.springs), ("damper", self.dampers),
                            ("actuator", self.actuators)):
            for part in parts:
                if part.name in seen:
                    raise ParameterError(f"{kind} name = {part.name!r} is not allowed: the name is already "
                                         f"used by a {seen[part.name]}")
                seen[part.name] = kind
        for body in self.bodies:
            for dof in body.dof_names[1:]:
                if dof in seen:
                    raise ParameterError(f"{seen[dof]} name = {dof!r} is not allowed: it names the "
                                         f"rotation of body {body.name!r}")
        names = [c.name for c in self.channels]
        for n in names:
            if names.count(n) > 1:
                raise ParameterError(f"feedback name = {n!r} is not allowed: two channels have it")

    def _node_names(self) -> set[str]:
        return ({m.name for m in self.masses} | {b.name for b in self.bodies} | {p.name for p in self.points}
                | {d for b in self.bodies for d in b.dof_names[1:]})

    def _default_outputs(self) -> tuple[Output, ...]:
        out = [Output(name=f"{m.name}_acceleration", quantity="acceleration", of=m.name) for m in self.masses]
        for b in self.bodies:
            out += [Output(name=f"{d}_acceleration", quantity="acceleration", of=d) for d in b.dof_names]
        out += [Output(name=f"{p.name}_acceleration", quantity="acceleration", of=p.name) for p in self.points]
        out += [Output(name=f"{s.name}_deflection", quantity="deflection", of=s.name)
                for s in self.springs if not s.to_road]
        out += [Output(name=f"{c.node}_dynamic_load", quantity="dynamic_load", of=c.node) for c in self.contacts]
        out += [Output(name=f"{a.name}_force", quantity="actuator_force", of=a.name) for a in self.actuators]
        return tuple(out)

    def _check_outputs(self) -> None:
        nodes = self._node_names()
        elements = {e.name for e in (*self.springs, *self.dampers)}
        known = {"node": nodes, "element": elements, "contact": {c.node for c in self.contacts},
                 "actuator": {a.name for a in self.actuators}}
        names = set()
        for o in self.outputs:
            if o.name in names:
                raise ParameterError(f"output name = {o.name!r} is not allowed: two outputs have it")
            names.add(o.name)
            kind = OUTPUT_QUANTITIES[o.quantity]
            if o.of not in known[kind]:
                raise ParameterError(f"output {o.name!r}: of = {o.of!r} is not allowed: {o.quantity} needs a "
                                     f"{kind} ({', '.join(sorted(known[kind])) or 'none'})")

    def _check_restrained(self) -> None:
        # every mass and body must reach the road through springs (else a free rigid-body mode)
        graph: dict[str, set[str]] = {}
        owner = {p.name: p.body for p in self.points}
        for s in self.springs:
            a, b = (owner.get(e, e) for e in s.between)
            graph.setdefault(a, set()).add(b)
            graph.setdefault(b, set()).add(a)
        reached, todo = {ROAD}, [ROAD]
        while todo:
            for nxt in graph.get(todo.pop(), ()):
                if nxt not in reached:
                    reached.add(nxt)
                    todo.append(nxt)
        for part in (*self.masses, *self.bodies):
            if part.name not in reached:
                raise ParameterError(f"{part.name!r} is not allowed: no spring path connects it to the road "
                                     "(it would float freely)")
        stiffness = np.asarray(self.matrices.K, dtype=float)
        scale = np.abs(np.diag(stiffness)).max()
        values, vectors = np.linalg.eigh(stiffness)
        if values[0] <= 1e-12 * scale:
            dof = self.dof_names[int(np.argmax(np.abs(vectors[:, 0])))]
            raise ParameterError(f"{dof!r} is not allowed: the springs do not restrain it (a free rigid-body "
                                 "mode; a rotation needs springs at two points)")

    def _checked_objective(self, objective) -> Objective:
        if objective is None:
            accel = [o.name for o in self.outputs if o.quantity == "acceleration"][:1]
            rest = [o.name for o in self.outputs if o.quantity in ("deflection", "dynamic_load")]
            names = accel + rest
            return Objective(tuple((n, 1.0 / len(names)) for n in names))
        items = objective.weights if isinstance(objective, Objective) else tuple(dict(objective).items())
        if not items:
            raise ParameterError("objective = {} is not allowed: name at least one output and its weight")
        outputs = self.output_names
        checked = []
        for name, weight in items:
            if name not in outputs:
                raise ParameterError(f"objective: output {name!r} is not allowed: must be one of "
                                     f"{', '.join(outputs)}")
            checked.append((name, float(check_real(f"objective.{name}", weight, nonnegative=True))))
        if sum(w for _, w in checked) <= 0:
            raise ParameterError("objective weights are not allowed: at least one must be > 0")
        return Objective(tuple(checked))

    def _checked_travel(self, travel) -> tuple[TravelLimit, ...]:
        items = (tuple((t.element, t.limit) for t in travel) if not isinstance(travel, Mapping)
                 else tuple(travel.items()))
        elements = {e.name for e in (*self.springs, *self.dampers)}
        out = []
        for element, limit in items:
            if element not in elements:
                raise ParameterError(f"travel limit: element {element!r} is not allowed: no spring or damper "
                                     "of that name")
            out.append(TravelLimit(element, float(check_real(f"travel.{element}", limit, positive=True))))
        return tuple(out)

    def _checked_aliases(self, aliases) -> tuple[tuple[str, str], ...]:
        try:
            aliases = dict(aliases)
        except (TypeError, ValueError):
            raise ParameterError(f"aliases = {aliases!r} is not allowed: must be a mapping ALIAS -> NAME") from None
        known = self.parameters()
        out = {}
        for alias, target in aliases.items():
            if target not in known:
                raise ParameterError(f"alias {alias!r} = {target!r} is not allowed: no parameter of that name")
            if alias in known:
                raise ParameterError(f"alias {alias!r} is not allowed: it is already a parameter's name")
            out[str(alias)] = target
        return tuple(out.items())

    def positions(self) -> dict[str, float]:
        """Every position a provenance entry may name: ``NODE.x`` and ``NODE.y`` of each mass,
        body and point, m."""
        return {f"{part.name}.{axis}": float(getattr(part, axis))
                for part in (*self.masses, *self.bodies, *self.points) for axis in ("x", "y")}

    def position_names(self) -> tuple[str, ...]:
        """The names of :meth:`positions`."""
        return tuple(self.positions())

    def _checked_provenance(self, provenance) -> tuple[tuple[str, str], ...]:
        try:
            provenance = dict(provenance)
        except (TypeError, ValueError):
            raise ParameterError(f"provenance = {provenance!r} is not allowed: must be a mapping NAME -> "
                                 "text") from None
        known = set(self.parameters()) | set(self.position_names())
        out = {}
        for name, text in provenance.items():
            if name not in known:
                raise ParameterError(f"provenance {name!r} is not allowed: no parameter or position (NODE.x, "
                                     "NODE.y) of that name")
            kind = text.partition(":")[0] if isinstance(text, str) else None
            if kind not in PROVENANCE_KINDS or not text.partition(":")[2].strip():
                raise ParameterError(f"provenance {name!r} = {text!r} is not allowed: must begin with one of "
                                     f"{', '.join(k + ':' for k in PROVENANCE_KINDS)} and say more")
            out[str(name)] = text
        return tuple(out.items())

    # ------------------------------------------------------------------ structure
    @cached_property
    def dof_names(self) -> tuple[str, ...]:
        """Generalised coordinates: each mass's heave, each body's heave, pitch, roll (rad)."""
        return tuple(d for part in (*self.masses, *self.bodies) for d in part.dof_names)

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @cached_property
    def state_names(self) -> tuple[str, ...]:
        """The state ``X = [q'; q]``: ``NAME_velocity`` then ``NAME_displacement``
        (``NAME_pitch_rate``, ``NAME_pitch_angle`` for a rotation)."""
        rates, positions = [], []
        for part in (*self.masses, *self.bodies):
            for k, dof in enumerate(part.dof_names):
                rotation = k > 0
                rates.append(f"{dof}_rate" if rotation else f"{dof}_velocity")
                positions.append(f"{dof}_angle" if rotation else f"{dof}_displacement")
        return tuple(rates) + tuple(positions)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    @property
    def actuator_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.actuators)

    @property
    def channel_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    @cached_property
    def contacts(self) -> tuple[Contact, ...]:
        """The road contacts, in the order of the first element reaching each."""
        seen: list[str] = []
        for e in (*self.springs, *self.dampers):
            if e.to_road and e.between[0] not in seen:
                seen.append(e.between[0])
        return tuple(Contact(node, *self._position(node)) for node in seen)

    def _position(self, node: str) -> tuple[float, float]:
        for part in (*self.masses, *self.bodies, *self.points):
            if part.name == node:
                return part.x, part.y
        for b in self.bodies:
            if node in b.dof_names:
                return b.x, b.y
        raise ParameterError(f"node = {node!r} is not allowed: no mass, body or point of that name")

    def contact_delays(self, speed: float) -> np.ndarray:
        """Delay of each contact's road behind the front-most contact of its track, s.

        A contact at ``x`` sees the road of the front contact ``(x_front - x) / speed``
        later (exact: the road is known ahead).
        """
        speed = float(check_real("speed", speed, positive=True))
        front = {}
        for c in self.contacts:
            front[c.track] = max(front.get(c.track, c.x), c.x)
        return np.array([(front[c.track] - c.x) / speed for c in self.contacts])

    # ------------------------------------------------------------------ parameters
    def parameters(self) -> dict[str, float]:
        """Every named value: masses (kg), inertias (``BODY.pitch_inertia``, kg m^2),
        stiffnesses (N/m), dampings (N s/m)."""
        out: dict[str, float] = {}
        for m in self.masses:
            out[m.name] = m.mass
        for b in self.bodies:
            out[b.name] = b.mass
            if b.pitch_inertia is not None:
                out[f"{b.name}.pitch_inertia"] = b.pitch_inertia
            if b.roll_inertia is not None:
                out[f"{b.name}.roll_inertia"] = b.roll_inertia
        for e in (*self.springs, *self.dampers):
            out[e.name] = e.value
        return out

    def with_values(self, values: Mapping[str, object] | Iterable[str], *, source: str = "--set") -> "Plant":
        """A copy with named values changed (``{"k2": 20000}`` or ``["k2=20000"]``).

        Raises
        ------
        ParameterError
            For an unknown name or an invalid value.
        """
        from .._validation import _parse_assignments

        if isinstance(values, str):
            raise ParameterError(f"{source} = {values!r} is not allowed: give a list of NAME=VALUE strings "
                                 "or a mapping")
        texts: dict[str, str] = {}
        if not isinstance(values, Mapping):
            values, texts = _parse_assignments(values, source=source)
        known = self.parameters()
        parts = {p.name: p for p in (*self.masses, *self.bodies, *self.springs, *self.dampers)}
        replaced = dict(parts)
        for given, value in values.items():
            name = dict(self.aliases).get(given, given)
            if name not in known:
                raise ParameterError(f"{source}: parameter {name!r} is not allowed: must be one of "
                                     f"{', '.join([*known, *dict(self.aliases)])}")
            base, _, attr = name.partition(".")
            part = replaced[base]
            attr = attr or {Mass: "mass", RigidBody: "mass", Spring: "stiffness", Damper: "damping"}[type(part)]
            try:
                replaced[base] = dataclasses.replace(part, **{attr: value})
            except ParameterError as exc:
                # the element names itself ("k2.stiffness = inf"); the user typed "--set k2=1e999"
                where = f"{source} " if source.startswith("-") else f"{source}: "
                restated = exc.restated(f"{where}{given} = {texts.get(given, repr(value))}",
                                        parameter=given, value=value)
                if restated is None:
                    raise
                raise restated from None
        provenance = dict(self.provenance)
        for given, value in values.items():
            shown = texts.get(given, repr(value))
            provenance[dict(self.aliases).get(given, given)] = (
                f"given: {source} {given}={shown}" if source.startswith("-") else f"given: {source}: {given} = {shown}")
        return self._with_part_values(
            masses=tuple(replaced[m.name] for m in self.masses),
            bodies=tuple(replaced[b.name] for b in self.bodies),
            springs=tuple(replaced[s.name] for s in self.springs),
            dampers=tuple(replaced[d.name] for d in self.dampers),
            provenance=tuple(provenance.items()))

    def _with_part_values(self, **parts) -> "Plant":
        # Each part checks its own value; the description's checks (names, ends, the spring
        # graph to the road, outputs, objective, aliases) depend on its structure only -- a
        # sum of positive stiffnesses is singular only where the structure is -- so the copy
        # keeps them and drops what was assembled from the old values.
        new = self._with_channel_values(self.channels)
        for name, value in parts.items():
            object.__setattr__(new, name, value)
        new.__dict__.pop("matrices", None)
        return new

    def with_channel(self, name: str, *, gain: float | None = None, delay: float | None = None) -> "Plant":
        """A copy with one channel's gain and/or delay changed."""
        if not isinstance(name, str) or name not in self.channel_names:
            raise ParameterError(f"channel = {name!r} is not allowed: must be one of "
                                 f"{', '.join(self.channel_names) or '(the model has no channel)'}")
        changes = {k: v for k, v in (("gain", gain), ("delay", delay)) if v is not None}
        return self._with_channel_values(tuple(
            dataclasses.replace(c, **changes) if c.name == name else c for c in self.channels))

    def with_channels(self, *, gains=None, delays=None) -> "Plant":
        """A copy with every channel's gain and/or delay changed (sequences in the order of
        :attr:`channels`; gains in N/m or N s/m, delays in s)."""
        k = len(self.channels)
        values = {}
        for key, given in (("gain", gains), ("delay", delays)):
            if given is None:
                continue
            given = np.asarray(given, dtype=float).ravel()
            if given.size != k:
                raise ParameterError(f"{key}s of length {given.size} are not allowed: model {self.name!r} has "
                                     f"{k} channel(s) ({', '.join(self.channel_names)})")
            values[key] = given
        return self._with_channel_values(tuple(
            dataclasses.replace(c, **{key: float(v[j]) for key, v in values.items()})
            for j, c in enumerate(self.channels)))

    def _with_channel_values(self, channels: tuple) -> "Plant":
        # A channel's gain and delay enter no check of the description and no matrix: the
        # copy keeps the validated parts and the assembled matrices (each Channel checks
        # its own values).
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        object.__setattr__(new, "channels", channels)
        return new

    # ------------------------------------------------------------------ matrices
    def _node_row(self, node: str | None, convert: Callable) -> list:
        """The row T with ``z_node = T . q`` (zeros for the road or an inertial reaction)."""
        row = [convert(0)] * self.n_dof
        if node is None or node == ROAD:
            return row
        index = {d: i for i, d in enumerate(self.dof_names)}
        if node in index:
            row[index[node]] = convert(1)
            return row
        point = next(p for p in self.points if p.name == node)
        body = next(b for b in self.bodies if b.name == point.body)
        row[index[body.name]] = convert(1)
        if body.pitch_inertia is not None:
            row[index[f"{body.name}_pitch"]] = -(convert(point.x) - convert(body.x))
        if body.roll_inertia is not None:
            row[index[f"{body.name}_roll"]] = convert(point.y) - convert(body.y)
        return row

    def _assemble(self, convert: Callable, *, outputs: bool = True) -> PlantMatrices:
        n = self.n_dof
        zero = convert(0)
        contacts = [c.node for c in self.contacts]

        def zeros(rows, cols):
            return [[zero] * cols for _ in range(rows)]

        mass = zeros(n, n)
        i = 0
        for part in (*self.masses, *self.bodies):
            values = [part.mass]
            if isinstance(part, RigidBody):
                values += [v for v in (part.pitch_inertia, part.roll_inertia) if v is not None]
            for v in values:
                mass[i][i] = convert(v)
                i += 1
        stiffness, damping = zeros(n, n), zeros(n, n)
        k_road, c_road = zeros(n, len(contacts)), zeros(n, len(contacts))
        for elements, matrix, road in ((self.springs, stiffness, k_road), (self.dampers, damping, c_road)):
            for e in elements:
                value = convert(e.value)
                ta = self._node_row(e.between[0], convert)
                tb = self._node_row(e.between[1], convert)
                diff = [a - b for a, b in zip(ta, tb)]
                for r in range(n):
                    if diff[r] == 0:
                        continue
                    for c in range(n):
                        matrix[r][c] += value * diff[r] * diff[c]
                if e.to_road:
                    j = contacts.index(e.between[0])
                    for r in range(n):
                        road[r][j] += value * ta[r]
        actuators = zeros(n, len(self.actuators))
        for j, a in enumerate(self.actuators):
            on, reaction = self._node_row(a.on, convert), self._node_row(a.reaction, convert)
            for r in range(n):
                actuators[r][j] = on[r] - reaction[r]
        inverse = [convert(1) / mass[r][r] for r in range(n)]

        def scaled(matrix):  # M^-1 @ matrix (M diagonal)
            return [[inverse[r] * v for v in matrix[r]] for r in range(n)]

        mc, mk = scaled(damping), scaled(stiffness)
        a_matrix = [[-v for v in mc[r]] + [-v for v in mk[r]] for r in range(n)]
        a_matrix += [[convert(1) if c == r else zero for c in range(n)] + [zero] * n for r in range(n)]
        b_x = scaled(actuators) + zeros(n, len(self.actuators))
        e = scaled(k_road) + zeros(n, len(contacts))
        e_dot = scaled(c_road) + zeros(n, len(contacts))
        sensors = [self._sensor_row(ch.sensor, convert) for ch in self.channels]
        rows = [self._output_row(o, convert, a_matrix, b_x, e, e_dot, contacts) for o in self.outputs] \
            if outputs else []
        return PlantMatrices(
            M=mass, C=damping, K=stiffness, B=actuators, K_road=k_road, C_road=c_road,
            A=a_matrix, B_x=b_x, E=e, E_dot=e_dot,
            C_y=[r[0] for r in rows], D_y=[r[1] for r in rows], F_y=[r[2] for r in rows],
            G_y=[r[3] for r in rows], sensors=sensors)

    def _sensor_row(self, sensor: Sensor, convert: Callable) -> list:
        n = self.n_dof
        row = [convert(0)] * (2 * n)
        for term in sensor.terms:
            t = self._node_row(term.node, convert)
            offset = 0 if term.signal == "velocity" else n
            for r in range(n):
                row[offset + r] += convert(term.coefficient) * t[r]
        return row

    def _output_row(self, output: Output, convert, a_matrix, b_x, e, e_dot, contacts):
        n = self.n_dof
        zero = convert(0)
        c_row = [zero] * (2 * n)
        d_row = [zero] * len(self.actuators)
        f_row = [zero] * len(contacts)
        g_row = [zero] * len(contacts)

        def add_node(node, offset, factor):
            t = self._node_row(node, convert)
            for r in range(n):
                c_row[offset + r] += factor * t[r]

        one = convert(1)
        q = output.quantity
        if q == "acceleration":
            t = self._node_row(output.of, convert)
            for r in range(n):
                if t[r] == 0:
                    continue
                for c in range(2 * n):
                    c_row[c] += t[r] * a_matrix[r][c]
                for c in range(len(d_row)):
                    d_row[c] += t[r] * b_x[r][c]
                for c in range(len(contacts)):
                    f_row[c] += t[r] * e[r][c]
                    g_row[c] += t[r] * e_dot[r][c]
        elif q in ("velocity", "displacement"):
            add_node(output.of, 0 if q == "velocity" else n, one)
        elif q in ("deflection", "force"):
            element = next(x for x in (*self.springs, *self.dampers) if x.name == output.of)
            rate = q == "force" and isinstance(element, Damper)
            factor = convert(element.value) if q == "force" else one
            offset = 0 if rate else n
            add_node(element.between[0], offset, factor)
            add_node(element.between[1], offset, -factor)
            if element.to_road:
                (g_row if rate else f_row)[contacts.index(element.between[0])] -= factor
        elif q == "dynamic_load":
            j = contacts.index(output.of)
            for element in (*self.springs, *self.dampers):
                if element.to_road and element.between[0] == output.of:
                    value = convert(element.value)
                    rate = isinstance(element, Damper)
                    add_node(output.of, 0 if rate else n, value)
                    (g_row if rate else f_row)[j] -= value
        else:  # actuator_force
            d_row[self.actuator_names.index(output.of)] = one
        return c_row, d_row, f_row, g_row

    @cached_property
    def matrices(self) -> PlantMatrices:
        """Float matrices (numpy arrays)."""
        m = self._assemble(float)
        n_act, n_con = len(self.actuators), len(self.contacts)
        n, n_out = self.n_dof, len(self.outputs)
        shapes = {"M": (n, n), "C": (n, n), "K": (n, n), "B": (n, n_act), "K_road": (n, n_con),
                  "C_road": (n, n_con), "A": (2 * n, 2 * n), "B_x": (2 * n, n_act), "E": (2 * n, n_con),
                  "E_dot": (2 * n, n_con), "C_y": (n_out, 2 * n), "D_y": (n_out, n_act),
                  "F_y": (n_out, n_con), "G_y": (n_out, n_con), "sensors": (len(self.channels), 2 * n)}
        arrays = {k: np.array(getattr(m, k), dtype=float).reshape(shape) for k, shape in shapes.items()}
        for a in arrays.values():
            a.setflags(write=False)
        return PlantMatrices(**arrays)

    def exact_matrices(self, *, outputs: bool = True) -> PlantMatrices:
        """The same matrices in exact rational arithmetic (lists of rows of int/Fraction);
        a float is read as the shortest decimal that rounds to it. ``outputs=False`` leaves
        the output rows (``C_y``, ``D_y``, ``F_y``, ``G_y``) empty, for the analyses of the
        loop alone."""
        known: dict = {}

        def convert(value):
            # the same few values (0, 1, each parameter) are converted again and again
            hit = known.get(value)
            if hit is None:
                hit = known[value] = Fraction(exact(value))
            return hit

        return self._assemble(convert, outputs=outputs)

    def delayed_matrices(self) -> tuple[np.ndarray, ...]:
        """``A_j = g_j B_x[:, a_j] c_j^T`` for each channel: ``X' = A X + sum_j A_j X(t - tau_j)``."""
        m = self.matrices
        out = []
        for j, ch in enumerate(self.channels):
            column = m.B_x[:, self.actuator_names.index(ch.actuator)]
            out.append(ch.gain * np.outer(column, m.sensors[j]))
        return tuple(out)

    # ------------------------------------------------------------------ static equilibrium
    def static_equilibrium(self, *, gravity: float = GRAVITY) -> StaticEquilibrium:
        """Static deflection under gravity and the static load of each road contact (N).

        Gravity acts at each mass and at each body's centre of mass; the contact loads sum
        to the total weight.
        """
        m = self.matrices
        force = np.zeros(self.n_dof)
        i = 0
        for part in (*self.masses, *self.bodies):
            force[i] = -gravity * part.mass
            i += len(part.dof_names)
        q = np.linalg.solve(m.K, force)
        loads = {}
        for c in self.contacts:
            t = np.array(self._node_row(c.node, float))
            stiffness = sum(s.stiffness for s in self.springs if s.to_road and s.between[0] == c.node)
            loads[c.node] = float(-stiffness * (t @ q))
        weight = gravity * (sum(p.mass for p in self.masses) + sum(b.mass for b in self.bodies))
        return StaticEquilibrium(displacement=dict(zip(self.dof_names, map(float, q))),
                                 contact_loads=loads, total_weight=weight)

    # ------------------------------------------------------------------ description
    def to_dict(self) -> dict[str, object]:
        """What the model is: parts, parameters by name, outputs, objective, source."""
        return {
            "name": self.name,
            "description": self.description,
            "source": self.source,
            "degrees_of_freedom": list(self.dof_names),
            "parameters": self.parameters(),
            "aliases": dict(self.aliases),
            "provenance": dict(self.provenance),
            "contacts": [c.to_dict() for c in self.contacts],
            "actuators": [{"name": a.name, "on": a.on, "reaction": a.reaction} for a in self.actuators],
            "channels": [{"name": c.name, "actuator": c.actuator, "sensor": str(c.sensor), "gain": c.gain,
                          "delay": c.delay, "gain_unit": c.gain_unit} for c in self.channels],
            "outputs": [{"name": o.name, "quantity": o.quantity, "of": o.of} for o in self.outputs],
            "objective": self.objective.to_dict(),
            "travel_limits": [t.to_dict() for t in self.travel_limits],
            "static": self.static_equilibrium().to_dict(),
        }

