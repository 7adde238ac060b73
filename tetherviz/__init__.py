"""tetherviz: flexible tethers in aerobraking maneuvers, simulated, sized, explored, recorded.

Layers, each importing only those below it: `core` (physics) -> `design` (sizing, trim,
optimisation) -> `study` (many maneuvers, the published study) -> front ends (`explorer`,
`recording`, shared `display`) -> `cli`.
"""

from ._version import __version__
from .core import (
    OUTCOMES,
    Atmosphere,
    Body,
    History,
    Maneuver,
    ManeuverResult,
    Material,
    ParameterError,
    SimulationCancelled,
    SimulationError,
    Summary,
    TetherVizError,
    get_body,
    get_material,
    load_preset,
    save_preset,
    simulate,
)
from .design import fly, optimize, size_tether, trim_alpha0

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
    "__version__",
    "fly",
    "get_body",
    "get_material",
    "load_preset",
    "optimize",
    "simulate",
    "save_preset",
    "size_tether",
    "trim_alpha0",
]
