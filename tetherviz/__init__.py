"""tetherviz: flexible tethers in aerobraking maneuvers, simulated, sized, explored, recorded.

Layers, each importing only those below it: `core` (physics) -> `design` (sizing, trim,
optimisation) -> `study` (many maneuvers, the published study) -> front ends (`explorer`,
`recording`, `notebook`, shared `display`) -> `cli`.
"""

from . import core as _core
from ._version import __version__
from .core import *  # noqa: F403  (the facade is the core's public names and the design's verbs)
from .core.result import RESULT_VIEWS

RESULT_VIEWS.update(show="tetherviz.notebook:show", plot="tetherviz.notebook:plot")  # loaded when first asked for

# The design's verbs, each beside its result type and its error
_DESIGN_NAMES = (
    "fly",
    "optimize",
    "OptimizationResult",
    "OptimizationInterrupted",
    "size_tether",
    "SizingResult",
    "SizingError",
    "trim_alpha0",
    "TrimResult",
    "TrimError",
)
__all__ = [*_core.__all__, "__version__", *_DESIGN_NAMES]


def __getattr__(name: str):
    """The design layer loads on first use: simulating needs neither the optimiser nor scipy."""
    if name in _DESIGN_NAMES:
        from . import design

        return getattr(design, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
