"""tetherviz: flexible tethers in aerobraking maneuvers, simulated, sized, explored, recorded."""

from ._version import __version__
from .environment import Atmosphere, Body, Material, get_body, get_material
from .maneuver import History, ManeuverResult, SimulationCancelled, SimulationError, Summary, simulate
from .params import Maneuver, ParameterError, load_preset, save_preset

__all__ = [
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
    "__version__",
    "get_body",
    "get_material",
    "load_preset",
    "save_preset",
    "simulate",
]
