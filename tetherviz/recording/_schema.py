"""What a tetherviz recording holds and where: the contract shared by the writer and the reader.

Positions for display are float32 km in a frame that follows the centre of mass; every column of
the `History` is also stored as float64 `Scalars` at the entity below, so a recording replays the
maneuver exactly. Angles are plotted unwrapped in time under plots/ and kept raw under history/.
Rerun itself requires none of this to open the file.
"""

from __future__ import annotations

from dataclasses import fields

from ..core.errors import TetherVizError
from ..core.result import History
from ..display import PLOTS

APPLICATION_ID = "tetherviz"
FORMAT_NAME = "tetherviz-recording"
FORMAT_VERSION = 2
UNWRAPPED_FROM_VERSION = 2  # format 1 kept the angles, as simulated, under plots/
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
UNWRAPPED_FIELDS = frozenset(series.field for group in PLOTS for series in group.series if series.angle)
STATIC_FIELDS = ("station_arclength_m",)  # not per frame: kept in the result document
PER_FRAME_FIELDS = tuple(f.name for f in fields(History) if f.name not in STATIC_FIELDS)


class RecordingError(TetherVizError):
    """A recording cannot be written or read; the message names the file and the problem.

    A TetherVizError, so that every command (record, serve --replay) prints it as one line, exit 2.
    """


def history_entity(field_name: str, format_version: int = FORMAT_VERSION) -> str:
    """The entity holding one per-frame `History` column as simulated: under plots/ for a series plotted
    as it is, under history/ for the rest (angles too: plots/ holds them unwrapped)."""
    if field_name in PLOTTED_FIELDS and (field_name not in UNWRAPPED_FIELDS or format_version < UNWRAPPED_FROM_VERSION):
        return PLOTTED_FIELDS[field_name]
    return f"history/{field_name}"
