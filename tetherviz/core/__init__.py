"""The physics core: bodies, the parameters of a maneuver, the equations of motion, and `simulate`.

It imports nothing above it (no design, study, front end or command line).
"""

from .environment import Atmosphere, Body, Material, get_body, get_material
from .errors import (
    NotFinishedError,
    ParameterError,
    SimulationBudgetError,
    SimulationCancelled,
    SimulationError,
    TetherVizError,
)
from .maneuver import Budget, simulate
from .params import MODELS, Maneuver, with_model, with_rods
from .presets import load_preset, save_preset
from .result import OUTCOMES, History, ManeuverResult, Summary

__all__ = [
    "MODELS",
    "OUTCOMES",
    "Atmosphere",
    "Budget",
    "Body",
    "History",
    "Maneuver",
    "ManeuverResult",
    "Material",
    "NotFinishedError",
    "ParameterError",
    "SimulationBudgetError",
    "SimulationCancelled",
    "SimulationError",
    "Summary",
    "TetherVizError",
    "get_body",
    "get_material",
    "load_preset",
    "save_preset",
    "simulate",
    "with_model",
    "with_rods",
]
