"""The physics core: bodies, the parameters of a maneuver, the equations of motion, and `simulate`.

It imports nothing above it (no design, study, front end or command line).
"""

from .environment import Atmosphere, Body, Material, get_body, get_material
from .errors import ParameterError, SimulationCancelled, SimulationError, TetherVizError
from .maneuver import simulate
from .params import Maneuver
from .presets import load_preset, save_preset
from .result import OUTCOMES, History, ManeuverResult, Summary

__all__ = [
    "OUTCOMES",
    "Atmosphere",
    "Body",
    "History",
    "Maneuver",
    "ManeuverResult",
    "Material",
    "ParameterError",
    "SimulationCancelled",
    "SimulationError",
    "Summary",
    "TetherVizError",
    "get_body",
    "get_material",
    "load_preset",
    "save_preset",
    "simulate",
]
