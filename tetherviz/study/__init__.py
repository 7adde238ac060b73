"""Studies of many maneuvers: sweeps, capture corridors and Monte Carlo dispersions, on Dask."""

from ._engine import EngineError, StudyProgress, open_engine, run_study
from ._spec import Axis, Dispersion, StudySpec, load_dispersions, parse_axis
from ._table import StudyTable, read_study
