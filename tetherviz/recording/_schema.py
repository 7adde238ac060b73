"""What a tetherviz recording holds and where: the contract shared by the writer and the reader.

Positions for display are float32 km in a frame that follows the centre of mass; every column of
the `History` is also stored as float64 `Scalars` at the entity below, so a recording replays the
maneuver exactly. Rerun itself requires none of this to open the file.
"""

from __future__ import annotations

from dataclasses import fields

from ..core.errors import TetherVizError
from ..core.result import History
from ..display import PLOTS

APPLICATION_ID = "tetherviz"
FORMAT_NAME = "tetherviz-recording"
FORMAT_VERSION = 1
TIMELINE = "sim_time"

OVERVIEW_ENTITY = "info/overview"
PARAMETERS_ENTITY = "info/parameters"
RESULT_ENTITY = "info/result"

WORLD = "world"
PLANET_ENTITY = "world/planet"
ATMOSPHERE_ENTITY = "world/atmosphere"
TRAJECTORY_ENTITY = "world/cm_trajectory"
LOCAL_FRAME = "world/tether_frame"  # origin on the centre of mass, +y along the local vertical
TETHER_ENTITY = f"{LOCAL_FRAME}/tether"
JOINTS_ENTITY = f"{LOCAL_FRAME}/joints"
SPRING_ENTITY = f"{LOCAL_FRAME}/spring"
ORBITER_ENTITY = f"{LOCAL_FRAME}/orbiter"
PROBE_ENTITY = f"{LOCAL_FRAME}/probe"
FORCES = f"{LOCAL_FRAME}/forces"

PLOTS_ENTITY = "plots"
PLOTTED_FIELDS = {
    series.field: f"{PLOTS_ENTITY}/{group.key}/{series.key}" for group in PLOTS for series in group.series
}
STATIC_FIELDS = ("station_arclength_m",)  # not per frame: kept in the result document
PER_FRAME_FIELDS = tuple(f.name for f in fields(History) if f.name not in STATIC_FIELDS)


class RecordingError(TetherVizError):
    """A recording cannot be written or read; the message names the file and the problem.

    A TetherVizError, so that every command (record, serve --replay) prints it as one line, exit 2.
    """


def history_entity(field_name: str) -> str:
    """The entity holding one per-frame `History` column (plotted ones live under plots/)."""
    return PLOTTED_FIELDS.get(field_name, f"history/{field_name}")
