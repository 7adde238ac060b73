"""The design layer: a maneuver made to work — sized, trimmed, optimised — over the core's `simulate`."""

from ..core.params import MODELS, with_model, with_rods
from .acceptance import acceptable, shortfalls
from .optimize import OptimizationInterrupted, OptimizationResult, optimize
from .sizing import SizingError, SizingResult, fly, size_tether, sized_diameter
from .trim import TrimError, TrimResult, trim_alpha0

__all__ = [
    "MODELS",
    "OptimizationInterrupted",
    "OptimizationResult",
    "SizingError",
    "SizingResult",
    "TrimError",
    "TrimResult",
    "acceptable",
    "fly",
    "optimize",
    "shortfalls",
    "size_tether",
    "sized_diameter",
    "trim_alpha0",
    "with_model",
    "with_rods",
]
