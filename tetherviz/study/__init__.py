"""Studies of many maneuvers: sweeps, capture corridors and Monte Carlo dispersions, flown on Dask.

A study is a base maneuver and a description of what varies (`StudySpec`); `run_study` flies its
cases (serially, on an embedded LocalCluster, or on a cluster given by its scheduler address) and
returns a `StudyTable` with one row per case. `corridor` and `monte_carlo` answer the two
questions every aerocapture design is judged by; `sensitivity` says which dispersed input drives failure;
`robust` finds the lightest design that succeeds with an asked probability.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ._corridor import CorridorResult, CorridorSweep, corridor, corridor_sweep
    from ._design_map import DesignMap, DesignPoint, design_map, plot_design_map
    from ._engine import EngineError, EngineLost, StudyProgress, open_engine, run_study
    from ._montecarlo import MonteCarloResult, OutcomeShare, monte_carlo, wilson_interval
    from ._plots import (
        OUTCOME_COLORS,
        check_sweep_plot,
        plot_corridor,
        plot_corridor_sweep,
        plot_monte_carlo,
        plot_sensitivity,
        plot_sweep,
    )
    from ._robust import (
        ILLUSTRATIVE,
        RobustProgress,
        RobustResult,
        check_fraction,
        check_request,
        default_cases,
        minimum_cases,
        plot_robust_curve,
        robust,
        robust_curve,
        write_curve,
    )
    from ._sensitivity import OUTPUT_LABELS, SensitivityResult, SobolIndices, check_samples, sensitivity
    from ._spec import DEFAULT_DISPERSIONS, Axis, Dispersion, StudySpec, load_dispersions, parse_axis
    from ._table import STUDY_OUTCOMES, StudyFileError, StudyTable, read_study

__all__ = [
    "Axis",
    "CorridorResult",
    "CorridorSweep",
    "DEFAULT_DISPERSIONS",
    "DesignMap",
    "DesignPoint",
    "Dispersion",
    "EngineError",
    "EngineLost",
    "MonteCarloResult",
    "OUTCOME_COLORS",
    "OUTPUT_LABELS",
    "OutcomeShare",
    "ILLUSTRATIVE",
    "DEFAULT_MAX_CANDIDATES",
    "check_fraction",
    "check_request",
    "default_cases",
    "RobustProgress",
    "RobustResult",
    "STUDY_OUTCOMES",
    "SensitivityResult",
    "SobolIndices",
    "StudyProgress",
    "StudySpec",
    "StudyFileError",
    "StudyTable",
    "check_samples",
    "check_sweep_plot",
    "corridor",
    "corridor_sweep",
    "design_map",
    "load_dispersions",
    "minimum_cases",
    "monte_carlo",
    "open_engine",
    "parse_axis",
    "plot_corridor",
    "plot_corridor_sweep",
    "plot_design_map",
    "plot_monte_carlo",
    "plot_robust_curve",
    "plot_sensitivity",
    "plot_sweep",
    "read_study",
    "robust",
    "robust_curve",
    "run_study",
    "sensitivity",
    "wilson_interval",
    "write_curve",
]

# robust: geometries flown at most per search, about 60 Monte Carlo studies of the common cases; here, not in
# `_robust`, so that the command line's help reads it without loading dask
DEFAULT_MAX_CANDIDATES = 40

# matplotlib and dask take a second to import: load each part on first use, not with every command
_LAZY = {
    "Axis": "_spec",
    "CorridorResult": "_corridor",
    "CorridorSweep": "_corridor",
    "DEFAULT_DISPERSIONS": "_spec",
    "DesignMap": "_design_map",
    "DesignPoint": "_design_map",
    "Dispersion": "_spec",
    "EngineError": "_engine",
    "EngineLost": "_engine",
    "MonteCarloResult": "_montecarlo",
    "OUTCOME_COLORS": "_plots",
    "OUTPUT_LABELS": "_sensitivity",
    "OutcomeShare": "_montecarlo",
    "ILLUSTRATIVE": "_robust",
    "check_fraction": "_robust",
    "check_request": "_robust",
    "default_cases": "_robust",
    "RobustProgress": "_robust",
    "RobustResult": "_robust",
    "STUDY_OUTCOMES": "_table",
    "SensitivityResult": "_sensitivity",
    "SobolIndices": "_sensitivity",
    "StudyProgress": "_engine",
    "StudySpec": "_spec",
    "StudyFileError": "_table",
    "StudyTable": "_table",
    "check_samples": "_sensitivity",
    "check_sweep_plot": "_plots",
    "corridor": "_corridor",
    "corridor_sweep": "_corridor",
    "design_map": "_design_map",
    "load_dispersions": "_spec",
    "minimum_cases": "_robust",
    "monte_carlo": "_montecarlo",
    "open_engine": "_engine",
    "parse_axis": "_spec",
    "plot_corridor": "_plots",
    "plot_corridor_sweep": "_plots",
    "plot_design_map": "_design_map",
    "plot_monte_carlo": "_plots",
    "plot_robust_curve": "_robust",
    "plot_sensitivity": "_plots",
    "plot_sweep": "_plots",
    "read_study": "_table",
    "robust": "_robust",
    "robust_curve": "_robust",
    "run_study": "_engine",
    "sensitivity": "_sensitivity",
    "wilson_interval": "_montecarlo",
    "write_curve": "_robust",
}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})  # the names loaded on first use too
