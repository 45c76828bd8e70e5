"""Study files (TOML, ``format = 1``): what a study ranges over, validated when read.

The format is documented in ``docs/studies.md``. Every refusal names the entry as it is
written in the file (``factors.m_x``, ``controller[2].g``) and what is allowed.
"""

from __future__ import annotations

import math
import os
import sys
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from .._io import read_text
from .._validation import check_real
from ..errors import ParameterError
from ..limits import MAX_DELAY, MAX_GAIN
from ..scenarios import STATIONARY_ROADS

__all__ = ["FORMAT", "Study", "Factor", "ControllerSpec", "read_study", "parse_study", "check_study", "EVALUATORS",
           "SAMPLINGS", "ROADS", "ROAD_KEYS", "DISTRIBUTIONS", "ROAD_FACTORS", "CONTROLLER_KINDS"]

#: The study-file format this version reads.
FORMAT = 1
#: ``evaluator = ...``: the exact stationary response, or the time simulator.
EVALUATORS = ("spectral", "time")
#: ``sampling = ...``: how the distributed factors are drawn (``scipy.stats.qmc``).
SAMPLINGS = ("sobol", "lhs", "random", "saltelli")
#: ``road = ...``, as the command line's ``simulate --road`` (:func:`tdsuspension.scenarios.road_from_options`).
ROADS = ("random", "harmonic", "bump", "file")
#: Road options of the study file (top-level keys), as ``simulate``'s road options; ``speed``
#: is also the wheelbase-delay speed of every road.
ROAD_KEYS = ("amplitude", "omega", "road_class", "band", "intervals", "height", "length", "start", "file")
#: Factor distributions.
DISTRIBUTIONS = ("uniform", "normal", "lognormal", "discrete")
#: Factors of the road rather than of the vehicle.
ROAD_FACTORS = ("speed", "road_class", "amplitude", "omega", "height", "length", "start")
#: ``margins = [...]``: stability margins added as columns (``docs/studies.md``).
MARGINS = ("delay", "gain")
#: Controller kinds and their parameters.
CONTROLLER_KINDS = {"passive": (), "delay": ("g", "tau"),
                    "optimised": ("g_low", "g_high", "tau_low", "tau_high", "particles", "iterations")}
#: Defaults of the parameters a controller kind need not be given: the search box (N/m, s)
#: and budget of ``optimised``, (g, tau) chosen per case by the paper's adaptive PSO.
CONTROLLER_DEFAULTS = {"optimised": {"g_low": -2.0e5, "g_high": 2.0e5, "tau_low": 0.0, "tau_high": 2.0,
                                     "particles": 16.0, "iterations": 20.0}}

_TOP = {"format", "name", "model", "road", "evaluator", "spectrum", "seed", "samples", "sampling", "chunk", "factors",
        "controller", "parameters", "speed", "duration", "settle", "dt", "description", "margins", *ROAD_KEYS}
_FACTOR_KEYS = {"distribution", "low", "high", "mean", "std", "values", "weights", "relative"}
_REQUIRED = {"uniform": ("low", "high"), "normal": ("mean", "std"), "lognormal": ("mean", "std"),
             "discrete": ("values",)}
#: Largest number of cases a study may have.
MAX_CASES = 10_000_000
#: The files a study reads besides itself, by key (:meth:`Study.input_files`), as messages name them.
INPUT_NAMES = {"model": "model file", "file": "road file"}


@dataclass(frozen=True)
class Factor:
    """One factor: a grid (``values``, every draw at every value) or a distribution.

    ``relative`` multiplies the base value (controller parameters and model parameters).
    """

    name: str
    distribution: str | None = None          # None: a grid
    values: tuple = ()
    weights: tuple[float, ...] = ()
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    std: float = math.nan
    relative: bool = False

    @property
    def is_grid(self) -> bool:
        return self.distribution is None

    def ppf(self, u):
        """The factor's values at the unit-cube coordinates `u` (inverse CDF), array."""
        import numpy as np
        from scipy import stats

        u = np.asarray(u, dtype=float)
        if self.distribution == "uniform":
            return self.low + (self.high - self.low) * u
        if self.distribution == "normal":
            return stats.norm.ppf(u, loc=self.mean, scale=self.std)
        if self.distribution == "lognormal":
            # mean and std of the variable itself
            s2 = math.log1p((self.std / self.mean) ** 2)
            return stats.lognorm.ppf(u, s=math.sqrt(s2), scale=self.mean * math.exp(-s2 / 2))
        weights = np.asarray(self.weights or [1.0] * len(self.values), dtype=float)
        weights = weights / weights.max()        # weights near the float limit: their sum stays finite
        edges = np.cumsum(weights) / weights.sum()
        index = np.minimum(np.searchsorted(edges, u, side="right"), len(self.values) - 1)
        return np.asarray(self.values, dtype=object)[index]

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"name": self.name, "relative": self.relative}
        if self.is_grid:
            out["values"] = list(self.values)
        else:
            out["distribution"] = self.distribution
            for key in ("low", "high", "mean", "std"):
                if not math.isnan(getattr(self, key)):
                    out[key] = getattr(self, key)
            if self.values:
                out["values"] = list(self.values)
            if self.weights:
                out["weights"] = list(self.weights)
        return out


@dataclass(frozen=True)
class ControllerSpec:
    """A controller of the study: its kind, label and base parameters.

    A ``delay`` controller sets one channel (``g``, ``tau`` and ``channel``) or, with
    ``channels``, each named channel's ``g_NAME`` (N/m or N s/m) and ``tau_NAME`` (s); the
    channels it does not name keep gain 0.
    """

    kind: str
    label: str
    parameters: tuple[tuple[str, float], ...] = ()
    channel: str | None = None
    #: The channels of a several-channel ``delay`` controller (``g_NAME`` / ``tau_NAME``).
    channels: tuple[str, ...] = ()

    def value(self, name: str) -> float:
        return dict(self.parameters)[name]

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The parameters a factor ``LABEL.PARAM`` may address."""
        return tuple(k for k, _ in self.parameters) if self.channels else CONTROLLER_KINDS[self.kind]

    def to_dict(self) -> dict[str, object]:
        return {"name": self.kind, "label": self.label, **dict(self.parameters),
                **({} if self.channel is None else {"channel": self.channel})}


@dataclass(frozen=True)
class Study:
    """A validated study: model, road, evaluator, factors, controllers, sampling, seed.

    Build one with :func:`read_study` or :func:`parse_study`; ``text`` keeps the file.
    """

    name: str
    model: str
    road: str
    evaluator: str
    seed: int
    samples: int
    sampling: str
    factors: tuple[Factor, ...]
    controllers: tuple[ControllerSpec, ...]
    parameters: tuple[tuple[str, float], ...] = ()
    road_class: str | None = None
    speed: float | None = None
    road_options: tuple[tuple[str, object], ...] = ()
    duration: float | None = None
    settle: float | None = None
    dt: float | None = None
    chunk: int | None = None
    description: str = ""
    margins: tuple[str, ...] = ()
    #: ``spectrum = ...`` of the spectral evaluator on a random road (``"continuous"`` or
    #: ``"lines"``, :data:`tdsuspension.optimize.measurement.SPECTRA`); None for the time evaluator.
    spectrum: str | None = None
    text: str = field(default="", repr=False, compare=False)
    base_dir: str = field(default=".", repr=False, compare=False)

    @property
    def grid_factors(self) -> tuple[Factor, ...]:
        return tuple(f for f in self.factors if f.is_grid)

    @property
    def distributed_factors(self) -> tuple[Factor, ...]:
        return tuple(f for f in self.factors if not f.is_grid)

    @property
    def model_file(self) -> Path | None:
        """The model file the study names (relative to the study file), or None for a preset."""
        if not self.model.lower().endswith(".toml"):
            return None
        path = Path(self.model)
        return path if path.is_absolute() else Path(self.base_dir) / path

    @property
    def road_file(self) -> Path | None:
        """The road profile the study names (``file = ...``, relative to the study file), or None."""
        file = dict(self.road_options).get("file")
        if file is None:
            return None
        path = Path(file)
        return path if path.is_absolute() else Path(self.base_dir) / path

    def input_files(self) -> dict[str, Path]:
        """The files the study reads besides its study file, by the key that names them
        (``model``, ``file``): what a run hashes into its manifest and no output may be."""
        return {key: path for key, path in (("model", self.model_file), ("file", self.road_file))
                if path is not None}

    def plant(self):
        """The study's base plant (its model with ``[parameters]`` applied)."""
        from ..models import load_model

        file = self.model_file
        plant = load_model(self.model if file is None else str(file), option="model")
        return plant.with_values(dict(self.parameters), source="parameters") if self.parameters else plant

    def road_choice(self, *, values=(), seed: int = 0):
        """The road of a member (:func:`tdsuspension.scenarios.road_from_options`): the study's
        road options, with the member's road factors `values` ((name, value) pairs) and the
        random road's `seed`. Raises ParameterError naming the entry for a value the road refuses."""
        options = dict(self.road_options)
        given = dict(values)
        options.update({k: v for k, v in given.items() if k in ROAD_FACTORS and k != "speed"})
        road_class = options.pop("road_class", self.road_class)
        speed = given.get("speed", self.speed)
        if "file" in options and not Path(options["file"]).is_absolute():
            options["file"] = str(Path(self.base_dir) / options["file"])
        if self.road == "random":
            options.update(road_class=road_class, seed=seed)
            if road_class is None:
                speed = None    # the paper's road: speed is the wheelbase's alone
        elif self.road == "harmonic":
            speed = None
        return _road_choice(self.road, tuple(sorted(options.items())), speed, _file_signature(options.get("file")))

    def to_dict(self) -> dict[str, object]:
        return {"format": FORMAT, "name": self.name, "model": self.model, "road": self.road,
                "evaluator": self.evaluator, "seed": self.seed, "samples": self.samples,
                "sampling": self.sampling, "factors": [f.to_dict() for f in self.factors],
                "controllers": [c.to_dict() for c in self.controllers], "parameters": dict(self.parameters),
                "road_class": self.road_class, "speed": self.speed, "road_options": dict(self.road_options),
                "margins": list(self.margins), "spectrum": self.spectrum}


def _file_signature(path) -> tuple | None:
    """What identifies a road profile's content for the cache: inode, size and times (a
    profile rewritten between two runs in one process gives the new road)."""
    if path is None:
        return None
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns


@lru_cache(maxsize=64)
def _road_choice(road: str, options: tuple, speed, signature=None):
    from ..scenarios import road_from_options

    return road_from_options(road, speed=speed, **dict(options))


def check_study(name: str, value) -> Study:
    """Return `value` if it is a :class:`Study`, else raise a ParameterError naming `name`."""
    if not isinstance(value, Study):
        raise ParameterError(f"{name} = {_shown(value)} is not allowed: must be a Study (read_study or parse_study)",
                             parameter=name, value=value)
    return value


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def read_study(path: str | Path, *, option: str = "STUDY") -> Study:
    """Read and validate a study file (`option`: how refusals to read it name it).

    Raises
    ------
    ParameterError
        One line naming the entry, its value and what is allowed.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise ParameterError(f"{option} = {_shown(path)} is not allowed: must be the path of a study file (.toml)",
                             parameter=option, value=path)
    path = Path(path)
    text = read_text(option, path)
    return parse_study(text, label=path.name, base_dir=str(path.parent))


def _refuse(label: str, entry: str, value, requirement: str) -> ParameterError:
    return ParameterError(f"{label}: {entry} = {value!r} is not allowed: {requirement}",
                          parameter=entry, value=value)


def _number(label: str, entry: str, value, **bounds) -> float:
    try:
        return check_real(entry, value, **bounds)
    except ParameterError as exc:
        raise exc.restated(f"{label}: {entry} = {value!r}", parameter=entry, value=value) from None


def _choice(label: str, entry: str, value, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise _refuse(label, entry, value, f"must be one of {', '.join(choices)}")
    return value


def parse_study(text: str, *, label: str = "study", base_dir: str = ".") -> Study:
    """A study from the text of a study file (see :func:`read_study`).

    Raises
    ------
    ParameterError
        If `text` is not a string, and as :func:`read_study`.
    """
    if not isinstance(text, str):
        raise ParameterError(f"text = {_shown(text)} is not allowed: must be the text of a study file (a str)",
                             parameter="text", value=text)
    for key, value in (("label", label), ("base_dir", base_dir)):
        if not isinstance(value, (str, os.PathLike)):
            raise ParameterError(f"{key} = {_shown(value)} is not allowed: must be a str", parameter=key, value=value)
    label, base_dir = str(label), str(base_dir)
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label} is not allowed: not valid TOML ({exc})") from None
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise ParameterError(f"{label}: key {unknown[0]!r} is not allowed: must be one of {', '.join(sorted(_TOP))}")
    if "format" not in data:
        raise ParameterError(f"{label}: format is missing: write format = {FORMAT} at the top")
    if data["format"] != FORMAT or isinstance(data["format"], bool):
        raise _refuse(label, "format", data["format"], f"this version reads format = {FORMAT}")
    name = data.get("name", Path(label).stem)
    if not isinstance(name, str) or not name:
        raise _refuse(label, "name", name, "must be a non-empty string")
    from ..models import DEFAULT_MODEL

    model = data.get("model", DEFAULT_MODEL)
    if not isinstance(model, str) or not model:
        raise _refuse(label, "model", model, "must be a preset's name or a model file (.toml)")
    road = _choice(label, "road", data.get("road", "random"), ROADS)
    evaluator = _choice(label, "evaluator", data.get("evaluator", "spectral"), EVALUATORS)
    seed = _number(label, "seed", data.get("seed", 0), integer=True, nonnegative=True)
    samples = _number(label, "samples", data.get("samples", 1), integer=True, low=1, high=MAX_CASES)
    sampling = _choice(label, "sampling", data.get("sampling", "sobol"), SAMPLINGS)
    chunk = data.get("chunk")
    if chunk is not None:
        chunk = _number(label, "chunk", chunk, integer=True, low=1, high=1_000_000)
    options = {}
    for key, bounds in (("speed", {"positive": True}), ("duration", {"positive": True}),
                        ("settle", {"nonnegative": True}), ("dt", {"positive": True})):
        if key in data:
            options[key] = float(_number(label, key, data[key], **bounds))
    road_options = _road_options(label, road, data)
    road_class = dict(road_options).get("road_class")
    if evaluator == "spectral" and road not in STATIONARY_ROADS:
        raise _refuse(label, "road", road, "has no steady state for evaluator = 'spectral' (a transient): use "
                                           "evaluator = 'time'")
    if evaluator != "time":
        for key in ("duration", "settle", "dt"):
            if key in options:
                raise _refuse(label, key, data[key], "belongs to evaluator = 'time'")
    spectrum = _spectrum(label, evaluator, data)

    parameters = data.get("parameters", {})
    if not isinstance(parameters, dict):
        raise _refuse(label, "parameters", parameters, "must be a table of NAME = VALUE")
    margins = data.get("margins", [])
    if not isinstance(margins, list) or len(set(map(str, margins))) != len(margins) or any(
            m not in MARGINS for m in margins):
        raise _refuse(label, "margins", margins, f"must be a list of distinct names among {', '.join(MARGINS)}")
    controllers = _controllers(label, data.get("controller", [{"name": "passive"}]))
    factors = _factors(label, data.get("factors", {}))
    study = Study(name=name, model=model, road=road, evaluator=evaluator, seed=seed, samples=samples,
                  sampling=sampling, factors=factors, controllers=controllers,
                  parameters=tuple((str(k), v) for k, v in parameters.items()), road_class=road_class,
                  road_options=tuple((k, v) for k, v in road_options if k != "road_class"),
                  chunk=chunk, description=str(data.get("description", "")), margins=tuple(margins),
                  spectrum=spectrum, text=text,
                  base_dir=base_dir,
                  **options)
    _check_against_model(label, study)
    return study


def _spectrum(label: str, evaluator: str, data: dict) -> str | None:
    """``spectrum = "continuous" | "lines"`` of the spectral evaluator (default
    :data:`tdsuspension.optimize.measurement.DEFAULT_SPECTRUM`); None for the time evaluator."""
    from ..optimize.measurement import DEFAULT_SPECTRUM, SPECTRA

    if evaluator != "spectral":
        if "spectrum" in data:
            raise _refuse(label, "spectrum", data["spectrum"], "belongs to evaluator = 'spectral' (the time "
                                                               "evaluator simulates the road's lines)")
        return None
    return _choice(label, "spectrum", data.get("spectrum", DEFAULT_SPECTRUM), SPECTRA)


def _road_options(label: str, road: str, data: dict) -> tuple[tuple[str, object], ...]:
    """The road's options as written, checked against the road they belong to and its values
    (:func:`tdsuspension.scenarios.road_from_options`, the parser of ``simulate --road``)."""
    from ..road import ISO8608_CLASSES
    from ..scenarios import ROAD_OPTIONS

    out = []
    for key in ROAD_KEYS:
        if key not in data:
            continue
        value = data[key]
        if road not in ROAD_OPTIONS[key]:
            raise _refuse(label, key, value, f"belongs to road = {' or '.join(map(repr, ROAD_OPTIONS[key]))}")
        if key == "road_class":
            value = _choice(label, key, value, ("paper", *ISO8608_CLASSES))
            value = None if value == "paper" else value
        elif key == "file":
            if not isinstance(value, str) or not value:
                raise _refuse(label, key, value, "must be the path of a CSV profile (relative to the study file)")
        elif key == "band":
            if not isinstance(value, list) or len(value) != 2:
                raise _refuse(label, key, value, "must be [F1, F2] in Hz")
            value = tuple(float(_number(label, key, v, positive=True)) for v in value)
            if not value[1] > value[0]:
                raise _refuse(label, key, data[key], "must be [F1, F2] in Hz with F2 > F1")
        elif key == "intervals":
            value = int(_number(label, key, value, integer=True, low=1, high=1_000_000))
        else:
            bounds = {"positive": True} if key in ("omega", "length") else \
                {"nonnegative": True} if key in ("amplitude", "start") else {}
            value = float(_number(label, key, value, **bounds))
        out.append((key, value))
    return tuple(out)


#: A controller's gains and delays as written in the study file, within the limits every
#: command applies (tdsuspension.limits): a constant beyond them is refused when read.
_FEEDBACK_BOUNDS = {"g": {"low": -MAX_GAIN, "high": MAX_GAIN}, "tau": {"nonnegative": True, "high": MAX_DELAY},
                    "": {}}


def _controllers(label: str, entries) -> tuple[ControllerSpec, ...]:
    if not isinstance(entries, list) or not entries:
        raise _refuse(label, "controller", entries, "must be one or more [[controller]] tables")
    out, labels = [], set()
    for i, entry in enumerate(entries, start=1):
        where = f"controller[{i}]"
        if not isinstance(entry, dict):
            raise _refuse(label, where, entry, "must be a table")
        kind = _choice(label, f"{where}.name", entry.get("name"), tuple(CONTROLLER_KINDS))
        allowed = {"name", "label", "channel", *CONTROLLER_KINDS[kind]}
        per_channel = sorted(k for k in entry if kind == "delay" and k not in allowed
                             and (k.startswith("g_") or k.startswith("tau_")))
        extra = sorted(set(entry) - allowed - set(per_channel))
        if extra:
            raise ParameterError(f"{label}: {where}.{extra[0]} is not allowed: a {kind!r} controller takes "
                                 f"{', '.join(sorted(allowed))}"
                                 + (", or g_NAME and tau_NAME for each channel NAME" if kind == "delay" else ""))
        tag = entry.get("label", kind)
        if not isinstance(tag, str) or not tag or "." in tag:
            raise _refuse(label, f"{where}.label", tag, "must be a non-empty string without '.'")
        if tag in labels:
            raise _refuse(label, f"{where}.label", tag, "is another controller's label: give each its own "
                                                         "label = \"...\"")
        labels.add(tag)
        if per_channel:
            out.append(_channel_controller(label, tag, entry, per_channel))
            continue
        values = []
        defaults = CONTROLLER_DEFAULTS.get(kind, {})
        for key in CONTROLLER_KINDS[kind]:
            if key not in entry and key not in defaults:
                raise ParameterError(f"{label}: {where}.{key} is missing: a {kind!r} controller needs "
                                     f"{', '.join(CONTROLLER_KINDS[kind])}")
            bounds = _FEEDBACK_BOUNDS["tau" if key.startswith("tau") else "g" if key.startswith("g") else ""]
            if key == "particles":
                bounds = {"integer": True, "low": 5, "high": 1000}
            elif key == "iterations":
                bounds = {"integer": True, "low": 1, "high": 10_000}
            values.append((key, float(_number(label, f"{where}.{key}", entry.get(key, defaults.get(key)), **bounds))))
        if kind == "optimised":
            box = dict(values)
            for low, high in (("g_low", "g_high"), ("tau_low", "tau_high")):
                if not box[high] > box[low]:
                    raise _refuse(label, f"{where}.{high}", box[high], f"must be > {low} = {box[low]!r}")
        channel = entry.get("channel")
        if channel is not None and not isinstance(channel, str):
            raise _refuse(label, f"{where}.channel", channel, "must be a channel's name")
        out.append(ControllerSpec(kind=kind, label=tag, parameters=tuple(values), channel=channel))
    return tuple(out)


def _channel_controller(label: str, tag: str, entry: dict, keys: list[str]) -> ControllerSpec:
    """A ``delay`` controller given as ``g_NAME`` / ``tau_NAME`` per channel (the channel
    names are checked against the model in :func:`_check_against_model`)."""
    where = f"{label}: controller {tag!r}"
    mixed = sorted({"g", "tau", "channel"} & set(entry))
    if mixed:
        raise ParameterError(f"{where}: {mixed[0]} is not allowed with {keys[0]}: give either g, tau (and "
                             "channel) for one channel or g_NAME and tau_NAME for each channel NAME",
                             parameter=mixed[0], value=entry[mixed[0]])
    channels: list[str] = []
    for key in keys:
        name = key.partition("_")[2]
        if not name:
            raise ParameterError(f"{where}: {key} is not allowed: write g_NAME or tau_NAME with NAME a channel "
                                 "of the model", parameter=key, value=entry[key])
        if name not in channels:
            channels.append(name)
    values = []
    for name in channels:
        for key, other, bounds in ((f"g_{name}", f"tau_{name}", _FEEDBACK_BOUNDS["g"]),
                                   (f"tau_{name}", f"g_{name}", _FEEDBACK_BOUNDS["tau"])):
            if key not in entry:
                raise ParameterError(f"{where}: {other} is not allowed without {key}: each channel it sets "
                                     "needs both its gain g_NAME and its delay tau_NAME", parameter=other,
                                     value=entry[other])
            values.append((key, float(_number(label, f"controller {tag!r} {key}", entry[key], **bounds))))
    return ControllerSpec(kind="delay", label=tag, parameters=tuple(values), channels=tuple(channels))


def _factors(label: str, table) -> tuple[Factor, ...]:
    if not isinstance(table, dict):
        raise _refuse(label, "factors", table, "must be a table of NAME = { ... }")
    out = []
    for name, entry in table.items():
        where = f"factors.{name}"
        if not isinstance(entry, dict):
            raise _refuse(label, where, entry, "must be a table: { values = [...] } or { distribution = ... }")
        extra = sorted(set(entry) - _FACTOR_KEYS)
        if extra:
            raise ParameterError(f"{label}: {where}.{extra[0]} is not allowed: must be one of "
                                 f"{', '.join(sorted(_FACTOR_KEYS))}")
        relative = entry.get("relative", False)
        if not isinstance(relative, bool):
            raise _refuse(label, f"{where}.relative", relative, "must be true or false")
        distribution = entry.get("distribution")
        if distribution is None:
            if "values" not in entry:
                raise ParameterError(f"{label}: {where} is not allowed without values or distribution: give "
                                     "values = [...] (a grid) or distribution = 'uniform', 'normal', "
                                     "'lognormal', 'discrete'")
            other = sorted(set(entry) - {"values", "relative"})
            if other:
                raise ParameterError(f"{label}: {where}.{other[0]} is not allowed for a grid: it takes values "
                                     "(and relative)")
            values = _values(label, f"{where}.values", entry["values"], categorical=name == "road_class")
            out.append(Factor(name=name, values=values, relative=relative))
            continue
        distribution = _choice(label, f"{where}.distribution", distribution, DISTRIBUTIONS)
        needed = _REQUIRED[distribution]
        allowed = {"distribution", "relative", *needed, *(("weights",) if distribution == "discrete" else ())}
        other = sorted(set(entry) - allowed)
        if other:
            raise ParameterError(f"{label}: {where}.{other[0]} is not allowed for distribution = "
                                 f"{distribution!r}: it takes {', '.join(needed)}")
        missing = [k for k in needed if k not in entry]
        if missing:
            raise ParameterError(f"{label}: {where}.{missing[0]} is missing: distribution = {distribution!r} "
                                 f"needs {', '.join(needed)}")
        if name == "road_class" and distribution != "discrete":
            raise _refuse(label, f"{where}.distribution", distribution, "road_class takes values or 'discrete'")
        kwargs: dict[str, object] = {}
        if distribution == "discrete":
            values = _values(label, f"{where}.values", entry["values"], categorical=name == "road_class")
            kwargs["values"] = values
            if "weights" in entry:
                weights = entry["weights"]
                if not isinstance(weights, list) or len(weights) != len(values):
                    raise _refuse(label, f"{where}.weights", weights, f"must be a list of {len(values)} numbers")
                kwargs["weights"] = tuple(float(_number(label, f"{where}.weights", w, nonnegative=True))
                                          for w in weights)
                if sum(kwargs["weights"]) <= 0:
                    raise _refuse(label, f"{where}.weights", weights, "must not all be 0")
        else:
            for key in needed:
                kwargs[key] = float(_number(label, f"{where}.{key}", entry[key]))
            constant = "; for a constant factor write values = [VALUE] (a grid of one value)"
            if distribution == "uniform":
                if not kwargs["high"] > kwargs["low"]:
                    raise _refuse(label, f"{where}.high", entry["high"], f"must be > low = {entry['low']!r}"
                                  + (constant if kwargs["high"] == kwargs["low"] else ""))
                if not math.isfinite(kwargs["high"] - kwargs["low"]):
                    raise _refuse(label, f"{where}.high", entry["high"], f"must lie within {sys.float_info.max:.3g} "
                                  f"of low = {entry['low']!r} (the width high - low overflows)")
            if distribution in ("normal", "lognormal") and not kwargs["std"] > 0:
                raise _refuse(label, f"{where}.std", entry["std"], "must be > 0 (a standard deviation; 0 draws no "
                                                                   "spread)" + constant)
            if distribution == "lognormal":
                if not kwargs["mean"] > 0:
                    raise _refuse(label, f"{where}.mean", entry["mean"], "must be > 0 (a lognormal variable is "
                                                                         "positive)")
                ratio = kwargs["std"] / kwargs["mean"]
                if not 1e-150 < ratio < 1e150:
                    raise _refuse(label, f"{where}.std", entry["std"], f"must lie within 1e-150 and 1e150 times "
                                  f"mean = {entry['mean']!r} (the lognormal's shape log(1 + (std/mean)^2) is not "
                                  "representable otherwise)")
        out.append(Factor(name=name, distribution=distribution, relative=relative, **kwargs))
    return tuple(out)


def _values(label: str, entry: str, values, *, categorical: bool) -> tuple:
    if not isinstance(values, list) or not values:
        raise _refuse(label, entry, values, "must be a non-empty list")
    if categorical:
        from ..road import ISO8608_CLASSES

        return tuple(_choice(label, entry, v, tuple(ISO8608_CLASSES)) for v in values)
    return tuple(float(_number(label, entry, v)) for v in values)


def _check_against_model(label: str, study: Study) -> None:
    """Every factor and controller must exist in the study's model and road."""
    from ..models.paper import paper_parameters

    try:
        plant = study.plant()
    except ParameterError as exc:
        raise ParameterError(f"{label}: {exc}") from None
    known = {**plant.parameters(), **{a: None for a, _ in plant.aliases}}
    labels = {c.label: c for c in study.controllers}
    for c in study.controllers:
        if c.kind in ("delay", "optimised"):
            if not plant.channels:
                raise ParameterError(f"{label}: controller {c.label!r} is not allowed: model {plant.name!r} has no "
                                     "delayed feedback channel")
            unknown = [n for n in c.channels if n not in plant.channel_names]
            if unknown:
                key = next(k for k, _ in c.parameters if k.partition("_")[2] == unknown[0])
                raise ParameterError(f"{label}: controller {c.label!r}: {key} is not allowed: model {plant.name!r} "
                                     f"has no channel {unknown[0]!r}; its channels are "
                                     f"{', '.join(plant.channel_names)}", parameter=key, value=c.value(key))
            if c.channels:
                continue
            if c.channel is None and len(plant.channels) > 1:
                raise ParameterError(f"{label}: controller {c.label!r} needs channel = one of "
                                     f"{', '.join(plant.channel_names)} (the model has several)")
            if c.channel is not None and c.channel not in plant.channel_names:
                raise _refuse(label, f"controller {c.label!r} channel", c.channel,
                              f"must be one of {', '.join(plant.channel_names)}")
    for f in study.factors:
        where = f"factors.{f.name}"
        if f.name in ROAD_FACTORS:
            from ..scenarios import ROAD_OPTIONS

            owners = ROAD_OPTIONS[f.name]
            if f.name != "speed" and study.road not in owners:
                raise ParameterError(f"{label}: {where} is not allowed with road = {study.road!r}: {f.name} "
                                     f"belongs to road = {' or '.join(map(repr, owners))}")
            if f.relative:
                raise _refuse(label, f"{where}.relative", True, f"{f.name} takes absolute values")
            continue
        owner, dot, parameter = f.name.partition(".")
        if dot and owner in labels:
            kind = labels[owner].kind
            if parameter not in labels[owner].parameter_names:
                has = labels[owner].parameter_names
                raise ParameterError(f"{label}: {where} is not allowed: controller {owner!r} ({kind}) has "
                                     + (f"parameters {', '.join(has)}" if has else "no parameters"))
            continue
        if f.name not in known:
            controllers = [f"{c.label}.{p}" for c in study.controllers for p in c.parameter_names]
            raise ParameterError(f"{label}: {where} is not allowed: model {plant.name!r} has no parameter of "
                                 f"that name; factors are its parameters ({', '.join(known)}), "
                                 f"{', '.join(ROAD_FACTORS)}"
                                 f"{', ' + ', '.join(controllers) if controllers else ''}")
    if study.road == "file" and study.evaluator == "time" and paper_parameters(plant) is None:
        raise ParameterError(f"{label}: road = 'file' is not allowed with model {plant.name!r}: a model other "
                             "than the paper's starts at rest, not in equilibrium on a measured profile's first "
                             "sample", parameter="road", value="file")
    try:
        study.road_choice()
    except ParameterError as exc:
        raise ParameterError(f"{label}: {exc}") from None
    cases = study.samples * math.prod(len(f.values) for f in study.grid_factors) * len(study.controllers)
    if study.sampling == "saltelli":
        cases *= len(study.distributed_factors) + 2
    if cases > MAX_CASES:
        raise _refuse(label, "samples", study.samples, f"the study would have {cases} cases, more than {MAX_CASES}")
    if study.sampling == "saltelli" and not study.distributed_factors:
        raise _refuse(label, "sampling", "saltelli", "needs at least one distributed factor")
    _check_work(label, study, cases)
    _check_flat(label, study)
    if study.evaluator == "time":
        _check_step(label, study)


def _check_work(label: str, study: Study, cases: int) -> None:
    """Refuse, with the estimate, a study whose work exceeds the limits of
    :mod:`tdsuspension.limits` (``optimised`` controllers' searches, time-evaluator steps)."""
    from ..limits import MAX_EVALUATIONS, MAX_SIMULATION_STEPS, MAX_STUDY_EVALUATIONS, MAX_STUDY_STEPS

    members = cases // len(study.controllers)
    total = 0
    for i, c in enumerate(study.controllers, start=1):
        if c.kind != "optimised":
            continue
        particles, iterations = int(c.value("particles")), int(c.value("iterations"))
        per_case = particles * iterations
        if per_case > MAX_EVALUATIONS:
            raise ParameterError(
                f"{label}: controller[{i}].particles x controller[{i}].iterations = {particles} x {iterations} is not "
                f"allowed: at most {MAX_EVALUATIONS:g} evaluations per case (tdsuspension.limits.MAX_EVALUATIONS)",
                parameter=f"controller[{i}].particles", value=particles)
        total += per_case * members
        if total > MAX_STUDY_EVALUATIONS:
            raise ParameterError(
                f"{label}: controller[{i}].particles x controller[{i}].iterations = {particles} x {iterations} is not "
                f"allowed for {members} members: the optimised controllers would evaluate {total:.3g} designs, more "
                f"than the {MAX_STUDY_EVALUATIONS:g} a study may (tdsuspension.limits.MAX_STUDY_EVALUATIONS); lower "
                "particles, iterations or samples", parameter=f"controller[{i}].particles", value=particles)
    if study.evaluator == "time":
        try:
            duration, dt, _ = _time_settings(study)
        except ParameterError as exc:
            raise ParameterError(f"{label}: {exc}") from None
        steps = duration / dt
        given = "dt" if study.dt is not None else "duration" if study.duration is not None else "dt"
        value = study.dt if given == "dt" else study.duration
        if steps > MAX_SIMULATION_STEPS:
            raise ParameterError(
                f"{label}: duration / dt = {duration:g} / {dt:g} s is not allowed: {steps:.3g} steps per run, at most "
                f"{MAX_SIMULATION_STEPS:g} (tdsuspension.limits.MAX_SIMULATION_STEPS)", parameter=given, value=value)
        if steps * cases > MAX_STUDY_STEPS:
            raise ParameterError(
                f"{label}: samples = {study.samples} is not allowed with duration / dt = {duration:g} / {dt:g} s: "
                f"{cases} cases x {steps:.3g} steps = {steps * cases:.3g} steps, more than the {MAX_STUDY_STEPS:g} a "
                "study may (tdsuspension.limits.MAX_STUDY_STEPS); lower samples, the grids or duration, or raise dt",
                parameter="samples", value=study.samples)


def _road_values(study: Study) -> list[tuple[tuple[str, object], ...]]:
    """The road factors' values the step must resolve: the base road, and each road factor
    alone at each of its grid or discrete values, or a uniform's ends (a normal factor is
    unbounded: its draws are checked case by case)."""
    out: list[tuple[tuple[str, object], ...]] = [()]
    for f in study.factors:
        if f.name not in ROAD_FACTORS or f.name == "road_class":
            continue
        if f.is_grid or f.distribution == "discrete":
            values = f.values
        elif f.distribution == "uniform":
            values = (f.low, f.high)
        else:
            continue
        out += [((f.name, v),) for v in values]
    return out


def _check_flat(label: str, study: Study) -> None:
    """A flat road (a harmonic amplitude or a bump height of 0, as written or as a grid or
    discrete value of a factor) is refused when the file is read: the vehicle stands still,
    every passive RMS is 0 and the objective, an RMS over the passive RMS, is 0 / 0."""
    from ..road import BumpRoad

    varied = {f.name for f in study.factors}
    for values in _road_values(study):
        if not values and varied & {"amplitude", "height"}:
            continue        # every member takes the factor's value, not the base one
        if values and (values[0][0] not in ("amplitude", "height")
                       or not any(f.name == values[0][0] and (f.is_grid or f.distribution == "discrete")
                                  for f in study.factors)):
            continue
        try:
            road = study.road_choice(values=values).road
        except ParameterError:
            continue        # a value the road refuses: that member is invalid, named in its row
        flat = (isinstance(road, BumpRoad) and road.height == 0) or (
            road.has_spectrum and not (road.sinusoids().amplitude > 0).any())
        if flat:
            key, value = values[0] if values else next(
                ((k, v) for k, v in study.road_options if k in ("amplitude", "height")), ("road", study.road))
            entry = f"factors.{key}" if values else key
            raise ParameterError(f"{label}: {entry} = {value!r} is not allowed: the road is flat, so the vehicle "
                                 "stands still, every passive RMS is 0 and the objective (RMS over the passive "
                                 "RMS) is 0 / 0; give a road that excites the vehicle", parameter=entry,
                                 value=value)


def _check_step(label: str, study: Study) -> None:
    """The time evaluator's step must resolve the road (``omega * dt <= 1`` for its fastest
    content, :func:`tdsuspension.simulation.check_step`), checked when the file is read."""
    from ..simulation import check_step

    duration, dt, _ = _time_settings(study)
    for values in _road_values(study):
        try:
            choice = study.road_choice(values=values)
        except ParameterError:
            continue        # a value the road refuses: that member is invalid, named in its row
        try:
            check_step(choice.road, dt, duration=duration, name="dt")
        except ParameterError as exc:
            at = ", ".join(f"factors.{n} = {v!r}" for n, v in values)
            where = f" at {at}" if at else ""
            default = "" if study.dt is not None else "; it is the road's default step: set dt in the study file"
            raise ParameterError(f"{label}: {exc}{where}{default}", parameter="dt", value=dt) from None


def _time_settings(study: Study) -> tuple[float, float, float]:
    """(duration, dt, settle) of the time evaluator: the study's, else its road's defaults
    (the paper's scenarios, ISO 8608 at a 0.5 ms step, a bump's or a profile's length)."""
    from ..scenarios import get_scenario

    if study.road in ("harmonic", "random"):
        base = get_scenario("paper-harmonic" if study.road == "harmonic" else "paper-random")
        if study.road == "random" and (study.road_class is not None
                                       or any(f.name == "road_class" for f in study.factors)):
            base = get_scenario("iso8608-C-20mps")
        duration, settle, dt = base.duration, base.settle, base.dt
    else:
        choice = study.road_choice()
        duration, settle, dt = choice.duration, choice.settle, get_scenario("bump").dt
    duration = study.duration or duration
    settle = settle if study.settle is None else study.settle
    dt = study.dt or dt
    if settle >= duration:
        if study.settle is None:
            raise ParameterError(f"duration = {duration!r} is not allowed: must be > settle = {settle!r}, the road's "
                                 "default start of the metrics window (set settle too)", parameter="duration",
                                 value=duration)
        raise ParameterError(f"settle = {settle!r} is not allowed: must be < duration = {duration!r}"
                             + ("" if study.duration is not None else " (the road's default run length)"),
                             parameter="settle", value=settle)
    return duration, dt, settle
