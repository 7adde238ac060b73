"""The design layer: a maneuver made to work — sized, trimmed, optimised — over the core's `simulate`."""

from .acceptance import acceptable, shortfalls
from .model import MODELS, with_model, with_rods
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
