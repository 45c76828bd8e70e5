"""The plant: one description of a linear vehicle behind every analysis.

:class:`Plant` holds the parts (:mod:`.elements`) and gives the float and exact matrices;
:mod:`.modelfile` reads and writes model files; :mod:`.modes` gives natural frequencies,
damping ratios and mode shapes. The presets live in :mod:`tdsuspension.models`.
"""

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
    SensorTerm,
    Spring,
)
from .modelfile import FORMAT, model_to_toml, parse_model, read_model
from .modes import ModalAnalysis, Mode, modes
from .plant import GRAVITY, Contact, Objective, Plant, PlantMatrices, StaticEquilibrium, TravelLimit
from .coerce import as_plant

__all__ = [
    "ROAD", "OUTPUT_QUANTITIES", "GRAVITY", "FORMAT",
    "Mass", "RigidBody", "Point", "Spring", "Damper", "Actuator", "Sensor", "SensorTerm", "Output",
    "Channel", "Plant", "PlantMatrices", "Contact", "Objective", "TravelLimit", "StaticEquilibrium",
    "read_model", "parse_model", "model_to_toml", "modes", "ModalAnalysis", "Mode", "as_plant",
]
