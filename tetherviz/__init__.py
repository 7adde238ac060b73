"""tetherviz: flexible tethers in aerobraking maneuvers, simulated, sized, explored, recorded.

Layers, each importing only those below it: `core` (physics) -> `design` (sizing, trim,
optimisation) -> `study` (many maneuvers, the published study) -> front ends (`explorer`,
`recording`, shared `display`) -> `cli`.
"""

from . import core as _core
from ._version import __version__
from .core import *  # noqa: F403  (the facade is the core's public names and the design's verbs)
from .design import fly, optimize, size_tether, trim_alpha0

__all__ = [*_core.__all__, "__version__", "fly", "optimize", "size_tether", "trim_alpha0"]
