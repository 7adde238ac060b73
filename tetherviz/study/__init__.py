"""Studies of many maneuvers: sweeps, capture corridors and Monte Carlo dispersions, flown on Dask.

A study is a base maneuver and a description of what varies (`StudySpec`); `run_study` flies its
cases (serially, on an embedded LocalCluster, or on a cluster given by its scheduler address) and
returns a `StudyTable` with one row per case. `corridor` and `monte_carlo` answer the two
questions every aerocapture design is judged by.
"""

from ._corridor import CorridorResult, CorridorSweep, corridor, corridor_sweep
from ._engine import EngineError, StudyProgress, open_engine, run_study
from ._montecarlo import MonteCarloResult, OutcomeShare, monte_carlo, wilson_interval
from ._plots import OUTCOME_COLORS, plot_corridor, plot_corridor_sweep, plot_monte_carlo, plot_sweep
from ._spec import DEFAULT_DISPERSIONS, Axis, Dispersion, StudySpec, load_dispersions, parse_axis
from ._table import STUDY_OUTCOMES, StudyTable, read_study

__all__ = [
    "DEFAULT_DISPERSIONS",
    "OUTCOME_COLORS",
    "STUDY_OUTCOMES",
    "Axis",
    "CorridorResult",
    "CorridorSweep",
    "Dispersion",
    "EngineError",
    "MonteCarloResult",
    "OutcomeShare",
    "StudyProgress",
    "StudySpec",
    "StudyTable",
    "corridor",
    "corridor_sweep",
    "load_dispersions",
    "monte_carlo",
    "open_engine",
    "parse_axis",
    "plot_corridor",
    "plot_corridor_sweep",
    "plot_monte_carlo",
    "plot_sweep",
    "read_study",
    "run_study",
    "wilson_interval",
]
