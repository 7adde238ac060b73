"""What a tetherviz recording holds and where: the contract shared by the writer and the reader.

Positions for display are float32 km in a frame that follows the centre of mass; every column of
the `History` is also stored as float64 `Scalars` at the entity below, so a recording replays the
maneuver exactly. Angles are plotted unwrapped in time under plots/ and kept raw under history/.
The result document carries a SHA-256 of everything the reader rebuilds, so damage is found, not replayed, and
the atmosphere table the maneuver flew on, whole, so that it replays where the table's file is not.
Rerun itself requires none of this to open the file.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import fields

import numpy as np

from ..core.atmosphere import AtmosphereTable
from ..core.errors import TetherVizError
from ..core.result import History
from ..display import PLOTS

APPLICATION_ID = "tetherviz"
FORMAT_NAME = "tetherviz-recording"
FORMAT_VERSION = 4
UNWRAPPED_FROM_VERSION = 2  # format 1 kept the angles, as simulated, under plots/
CHECKSUM_FROM_VERSION = 3  # formats 1 and 2 carry no checksum: they load unchecked
TABLE_FROM_VERSION = 4  # formats 1 to 3 name an atmosphere table by its path only: it must be there to replay
CHECKSUM_KEY = "data_sha256"
RECORD_KEYS = (
    "software_version",
    "maneuver",
    "summary",
    "final_orbit",
    "extras",
)  # the result's fields beside its history
# The atmosphere table flown on, whole, beside the RECORD_KEYS when the maneuver names one (`table_record`)
TABLE_KEY = "atmosphere_table"
TABLE_TYPES: dict[str, type | tuple[type, ...]] = {
    "sha256": str,
    "altitude_m": list,
    "density_kg_m3": list,
    "temperature_K": (list, type(None)),
    "notes": str,
}
TIMELINE = "sim_time"

OVERVIEW_ENTITY = "info/overview"
PARAMETERS_ENTITY = "info/parameters"
RESULT_ENTITY = "info/result"
EVENTS_ENTITY = "info/events"  # what happens at one moment: the guidance's jettison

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
HISTORY_FIELDS = tuple(f.name for f in fields(History))
PER_FRAME_FIELDS = tuple(name for name in HISTORY_FIELDS if name not in STATIC_FIELDS)
# Per-frame columns newer than the format: a recording written before them lacks them (nothing was computed)
# and loads with none, (frames, 0), or the probe's area as given (no guidance: no jettison); its checksum covers
# what it holds.
LATER_FIELDS = ("tether_temperature_K", "probe_area_m2")
# Plotted series that are not History columns but derived from them (the hottest point of each rod)
DERIVED_FIELDS = frozenset(series.field for group in PLOTS for series in group.series) - set(HISTORY_FIELDS)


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


def json_default(value):
    """numpy values as JSON: arrays as lists, scalars as Python numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot store {type(value).__name__} in a recording")


def table_record(table: AtmosphereTable) -> dict:
    """What a recording holds of the table its maneuver flew on: its rows, notes and the SHA-256 of its file."""
    return {
        "sha256": table.sha256,
        "altitude_m": table.altitude_m,
        "density_kg_m3": table.density_kg_m3,
        "temperature_K": table.temperature_K,
        "notes": table.notes,
    }


def record_of(document: Mapping) -> dict:
    """What the checksum covers of a result document beside the history: the RECORD_KEYS, and the table when held."""
    return {key: document[key] for key in (*RECORD_KEYS, TABLE_KEY) if key in document}


def data_checksum(record: Mapping, history: Mapping[str, np.ndarray]) -> str:
    """SHA-256 of what a recording replays: its record (the RECORD_KEYS, as JSON) and every History column
    (float64, with its shape). The writer computes it from the result, the reader from what it read back."""
    digest = hashlib.sha256(json.dumps(record, sort_keys=True, default=json_default).encode())
    for name in HISTORY_FIELDS:
        if name in LATER_FIELDS and name not in history:
            continue  # a recording older than the column
        column = np.ascontiguousarray(history[name], dtype=np.float64)
        digest.update(f"{name}{column.shape}".encode())
        digest.update(column.tobytes())
    return digest.hexdigest()
