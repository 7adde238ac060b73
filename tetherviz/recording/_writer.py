"""Write a `ManeuverResult` as a rerun recording: columnar logs on the simulation-time timeline.

Each `_log_*` function logs one thing. Nothing here recomputes physics: everything shown is read
from the result (the display frame and colours are only geometry and styling).
"""

from __future__ import annotations

import json
import math
import os
import uuid
from pathlib import Path
from typing import cast

import numpy as np
import rerun as rr

from ..core import files
from ..core.atmosphere import read_table
from ..core.errors import OutputError
from ..core.files import atomic_write
from ..core.presets import to_toml
from ..core.result import ManeuverResult, format_summary, model_label
from ..display import (
    ARROW_COLOURS,
    ARROW_SCALE_GROUP,
    JOINT_COLOUR,
    ORBITER_COLOUR,
    PLANET_COLOUR,
    PLOTS,
    PROBE_COLOUR,
    SPRING_COLOUR,
    TENSION_MEANING,
    TRAJECTORY_AHEAD,
    arrow_kind,
    arrow_scales_m_per_N,
    arrow_vectors_m,
    atmosphere_shells,
    end_forces,
    local_vertical_basis,
    outcome_sentence,
    plotted_values,
    series_colours,
    shell_colour,
    tension_colours,
    tension_widths,
)
from . import _schema as schema
from ._blueprint import build_blueprint

KM = 1e-3
CIRCLE_POINTS = 6_000  # chord error < 10 m on Jupiter: under a pixel in the close-up view
TETHER_POINTS = 3.0  # the tether's line radius, in UI points, before tension_widths
LOWEST_SHELL = -1  # shells from r_ref - H up: a whole planet's worth would hide it


class LocalFrame:
    """The display frame of the tether: origin on the centre of mass, +y up the local vertical.

    Positions near a planet are millions of metres; relative to the centre of mass they stay
    precise in float32, and with the local vertical up the tether angle alpha reads directly.
    """

    def __init__(self, cm_position_m: np.ndarray):
        self.centre_m = cm_position_m
        # rerun's transforms are rotations: up the local vertical is +y, so flight runs to -x
        flight, up = np.moveaxis(local_vertical_basis(cm_position_m), -2, 0)
        self.to_local = np.stack([-flight, up], axis=-2)  # (F, 2, 2)
        self.rotation_rad = np.arctan2(up[:, 1], up[:, 0]) - math.pi / 2

    def vectors_km(self, vectors: np.ndarray) -> np.ndarray:
        """World vectors (F, 2) or (F, K, 2) in metres or newtons -> local (.., 3), scaled to km."""
        local = np.einsum("fij,f...j->f...i", self.to_local, vectors)
        return _planar_to_3d(local * KM)

    def points_km(self, points_m: np.ndarray) -> np.ndarray:
        offset = points_m - (self.centre_m[:, None] if points_m.ndim == 3 else self.centre_m)
        return self.vectors_km(offset)

    def quaternions_xyzw(self) -> np.ndarray:
        half = 0.5 * self.rotation_rad
        zeros = np.zeros_like(half)
        return np.stack([zeros, zeros, np.sin(half), np.cos(half)], -1)


def _planar_to_3d(xy: np.ndarray) -> np.ndarray:
    return np.concatenate([xy, np.zeros(xy.shape[:-1] + (1,))], axis=-1).astype(np.float32)


def _circle_km(radius_m: float) -> np.ndarray:
    angle = np.linspace(0.0, 2 * math.pi, CIRCLE_POINTS + 1)
    return _planar_to_3d(radius_m * KM * np.stack([np.cos(angle), np.sin(angle)], -1))


# Documents -------------------------------------------------------------------------------------


def result_document(result: ManeuverResult) -> str:
    """Everything `load_recording` needs beside the per-frame columns, as JSON.

    Python's JSON keeps inf and nan (a tension margin can be infinite), so values round-trip.
    """
    history = {name: getattr(result.history, name) for name in schema.HISTORY_FIELDS}
    record = {
        "software_version": result.software_version,
        "maneuver": result.maneuver.to_dict(),
        "summary": result.summary.as_dict(),
        "final_orbit": vars(result.final_orbit),
        "extras": result.extras,
    }
    if result.maneuver.atmosphere_table:
        record[schema.TABLE_KEY] = schema.table_record(read_table(result.maneuver.atmosphere_table))
    return json.dumps(
        {
            "format": schema.FORMAT_NAME,
            "format_version": schema.FORMAT_VERSION,
            **record,
            "history_shapes": {name: history[name].shape for name in schema.PER_FRAME_FIELDS},
            "history_static": {name: history[name] for name in schema.STATIC_FIELDS},
            schema.CHECKSUM_KEY: schema.data_checksum(record, history),
        },
        default=schema.json_default,
        indent=1,
    )


def overview_markdown(result: ManeuverResult) -> str:
    m = result.maneuver
    atmosphere = m.atmosphere
    shells = _shells(result)
    scales = ", ".join(
        f"{group} {scale:.3g} m per N"
        for group, scale in arrow_scales_m_per_N(m.breaking_load_N, m.tether_length_m).items()
    )
    rows = "\n".join(f"| `{key}` | {value!r} |" for key, value in m.to_dict().items())
    return (
        f"# {m.name}\n\n{m.description}\n\n"
        f"## Outcome: {result.summary.outcome}\n\n{outcome_sentence(result)}\n\n```\n{format_summary(result)}\n```\n\n"
        f"## Parameters\n\n| parameter | value |\n|---|---|\n{rows}\n\n{_table_markdown(m)}"
        f"Recorded by tetherviz {result.software_version} with rerun {rr.__version__}. "
        "The tether close-up follows the centre of mass with the local vertical up (km); "
        f"rods are coloured by tension ({TENSION_MEANING}). "
        f"Atmosphere shells every scale height H = {atmosphere.scale_height_m * KM:g} km, from "
        f"ρ = {atmosphere.density(shells[0][0]):.2e} down to {atmosphere.density(shells[-1][0]):.2e} kg/m³. "
        f"Force arrows, length per force: {scales}.\n"
    )


def _table_markdown(maneuver) -> str:
    """Which atmosphere table the maneuver flew on, which the recording holds whole: nothing for the exponential."""
    if not maneuver.atmosphere_table:
        return ""
    table = read_table(maneuver.atmosphere_table)
    notes = "".join(f"> {line}\n" for line in table.notes.splitlines())
    return (
        f"Flown on the atmosphere table `{maneuver.atmosphere_table}` ({len(table.altitude_m)} rows, SHA-256 "
        f"`{table.sha256}`), held whole in this recording, so it replays without the file. Its notes:\n\n{notes}\n"
    )


def _log_documents(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    rec.log(
        schema.OVERVIEW_ENTITY,
        rr.TextDocument(overview_markdown(result), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )
    rec.log(
        schema.PARAMETERS_ENTITY, rr.TextDocument(to_toml(result.maneuver), media_type=rr.MediaType.TEXT), static=True
    )
    rec.log(schema.RESULT_ENTITY, rr.TextDocument(result_document(result), media_type=rr.MediaType.TEXT), static=True)


# Static scene ----------------------------------------------------------------------------------


def _log_planet(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    body = result.maneuver.body
    radius_km = body.radius_m * KM
    rec.log(
        schema.PLANET_ENTITY,
        rr.Ellipsoids3D(half_sizes=[[radius_km] * 3], colors=[PLANET_COLOUR], fill_mode="solid", labels=[body.name]),
        static=True,
    )


def _shells(result: ManeuverResult) -> list[tuple[float, int]]:
    m = result.maneuver
    return [(r, k) for r, k in atmosphere_shells(m.atmosphere, m.body.radius_m, lowest=LOWEST_SHELL) if k <= 4]


def _log_atmosphere(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    shells = _shells(result)
    rec.log(
        schema.ATMOSPHERE_ENTITY,
        rr.LineStrips3D(
            [_circle_km(r) for r, _ in shells],
            colors=[shell_colour(k) for _, k in shells],
            radii=rr.Radius.ui_points(1.0),
        ),
        static=True,
    )


def _log_trajectory(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    track = _planar_to_3d(result.history.cm_position_m * KM)
    rec.log(
        schema.TRAJECTORY_ENTITY,
        rr.LineStrips3D([track], colors=[TRAJECTORY_AHEAD], radii=rr.Radius.ui_points(1.0)),
        static=True,
    )


def _log_series_styles(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    """Names and colours of the plotted lines (one per end, hinge and rod), as in the explorer."""
    history = result.history
    for group in PLOTS:
        for series in group.series:
            columns = getattr(history, series.field).reshape(history.frames, -1).shape[1]
            if columns == 0:
                continue  # no hinges in a one-rod tether
            if series.colour is None:
                names, colors = [f"{series.label} {i}" for i in range(1, columns + 1)], series_colours(columns)
            else:
                names, colors = [series.label], [series.colour]
            rec.log(
                schema.PLOTTED_FIELDS[series.field], rr.SeriesLines(names=names, colors=colors, widths=1.5), static=True
            )


# Time-varying scene ----------------------------------------------------------------------------


def _log_local_frame(rec: rr.RecordingStream, time_column: rr.TimeColumn, frame: LocalFrame) -> None:
    rec.send_columns(
        schema.LOCAL_FRAME,
        indexes=[time_column],
        columns=rr.Transform3D.columns(
            translation=_planar_to_3d(frame.centre_m * KM), quaternion=frame.quaternions_xyzw()
        ),
    )


def _rod_tensions(result: ManeuverResult) -> np.ndarray:
    """Mean tension of every rod (frames, rods), from the tension profile along the tether."""
    profile = result.history.tension_profile_N
    rods = result.maneuver.rods
    per_rod = (profile.shape[1] - 1) // rods
    return np.stack([profile[:, i * per_rod : (i + 1) * per_rod + 1].mean(axis=1) for i in range(rods)], axis=1)


def _log_tether(rec: rr.RecordingStream, time_column: rr.TimeColumn, frame: LocalFrame, result: ManeuverResult) -> None:
    """The tether as a polyline through every joint, one segment per rod coloured by its tension."""
    joints = frame.points_km(result.history.joint_positions_m)  # (F, rods + 1, 3)
    frames, rods = joints.shape[0], joints.shape[1] - 1
    segments = np.stack([joints[:, :-1], joints[:, 1:]], axis=2).reshape(frames * rods, 2, 3)
    tensions, breaking = _rod_tensions(result), result.maneuver.breaking_load_N
    colors = tension_colours(tensions, breaking).reshape(frames * rods, 3)
    # cast: rerun annotates ui_points as returning any ArrayLike; it returns a float32 array
    radii = cast(np.ndarray, rr.Radius.ui_points(TETHER_POINTS * tension_widths(tensions, breaking).reshape(-1)))
    rec.send_columns(
        schema.TETHER_ENTITY,
        indexes=[time_column],
        columns=rr.LineStrips3D.columns(strips=segments, colors=colors, radii=radii).partition([rods] * frames),
    )
    rec.send_columns(
        schema.JOINTS_ENTITY,
        indexes=[time_column],
        columns=rr.Points3D.columns(positions=joints.reshape(-1, 3)).partition([rods + 1] * frames),
    )
    rec.log(
        schema.JOINTS_ENTITY,
        rr.Points3D.from_fields(radii=rr.Radius.ui_points(3.0), colors=[JOINT_COLOUR]),
        static=True,
    )


def _log_spring(rec: rr.RecordingStream, time_column: rr.TimeColumn, frame: LocalFrame, result: ManeuverResult) -> None:
    """The attachment spring: from the end of the last rod, along it, to the orbiter."""
    h = result.history
    if not np.any(h.spring_stretch_m):
        return  # locked attachment: the orbiter sits on the last joint
    ends = np.stack([frame.points_km(h.joint_positions_m[:, -1]), frame.points_km(h.orbiter_position_m)], axis=1)
    rec.send_columns(schema.SPRING_ENTITY, indexes=[time_column], columns=rr.LineStrips3D.columns(strips=ends))
    rec.log(
        schema.SPRING_ENTITY,
        rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(1.5), colors=[SPRING_COLOUR]),
        static=True,
    )


def _log_end_masses(
    rec: rr.RecordingStream, time_column: rr.TimeColumn, frame: LocalFrame, result: ManeuverResult
) -> None:
    h = result.history
    for entity, positions_m, label, color in (
        (schema.ORBITER_ENTITY, h.orbiter_position_m, "orbiter", ORBITER_COLOUR),
        (schema.PROBE_ENTITY, h.probe_position_m, "probe", PROBE_COLOUR),
    ):
        rec.send_columns(
            entity, indexes=[time_column], columns=rr.Points3D.columns(positions=frame.points_km(positions_m))
        )
        rec.log(
            entity, rr.Points3D.from_fields(radii=rr.Radius.ui_points(8.0), colors=[color], labels=[label]), static=True
        )


def _log_force_arrows(
    rec: rr.RecordingStream, time_column: rr.TimeColumn, frame: LocalFrame, result: ManeuverResult
) -> None:
    """Tension, normal and drag forces on both end masses, drawn from the mass they act on."""
    h = result.history
    length_m = result.maneuver.tether_length_m
    scales = arrow_scales_m_per_N(result.maneuver.breaking_load_N, length_m)
    origins = {"orbiter": frame.points_km(h.orbiter_position_m), "probe": frame.points_km(h.probe_position_m)}
    for name, (end, force) in end_forces(h).items():
        if not np.any(force):
            continue  # e.g. no orbiter drag when its area is zero
        kind = arrow_kind(name)
        entity = f"{schema.FORCES}/{name}"
        rec.send_columns(
            entity,
            indexes=[time_column],
            columns=rr.Arrows3D.columns(
                vectors=frame.vectors_km(arrow_vectors_m(force, scales[ARROW_SCALE_GROUP[kind]], length_m)),
                origins=origins[end],
            ),
        )
        rec.log(
            entity, rr.Arrows3D.from_fields(colors=[ARROW_COLOURS[kind]], radii=rr.Radius.ui_points(2.0)), static=True
        )


def _send_scalars(rec: rr.RecordingStream, time_column: rr.TimeColumn, entity: str, values: np.ndarray) -> None:
    """One float64 column (frames, ...) as `Scalars`, every frame's values together."""
    frames = len(values)
    values = values.reshape(frames, -1)
    if values.shape[1] == 0:
        return  # no hinges in a one-rod tether; the shape is in the result document
    rec.send_columns(
        entity,
        indexes=[time_column],
        columns=rr.Scalars.columns(scalars=values.ravel()).partition([values.shape[1]] * frames),
    )


def _log_history(rec: rr.RecordingStream, time_column: rr.TimeColumn, result: ManeuverResult) -> None:
    """Every per-frame column of the history, float64, so the recording replays exactly."""
    for name in schema.PER_FRAME_FIELDS:
        _send_scalars(rec, time_column, schema.history_entity(name), getattr(result.history, name))


def _log_plotted_views(rec: rr.RecordingStream, time_column: rr.TimeColumn, result: ManeuverResult) -> None:
    """The series the plots show other than as stored: the angles in the explorer's convention
    (`display.shown_angle_deg`), and those derived from the history (the hottest point of each rod)."""
    for group in PLOTS:
        for series in group.series:
            if series.field in schema.UNWRAPPED_FIELDS | schema.DERIVED_FIELDS:
                values = plotted_values(result.history, group, series)
                _send_scalars(rec, time_column, schema.PLOTTED_FIELDS[series.field], values)


# Assembly --------------------------------------------------------------------------------------


def _log_jettison(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    """The guidance's jettison as a text event at its time."""
    s = result.summary
    if s.jettison_time_s is None or s.probe_area_before_m2 is None or s.probe_area_after_m2 is None:
        return
    rec.set_time(schema.TIMELINE, duration=s.jettison_time_s)
    text = f"jettison: probe drag area {s.probe_area_before_m2:g} -> {s.probe_area_after_m2:g} m^2"
    rec.log(schema.EVENTS_ENTITY, rr.TextLog(text, level=rr.TextLogLevel.INFO))
    rec.reset_time()


def _log_maneuver(rec: rr.RecordingStream, result: ManeuverResult) -> None:
    time_column = rr.TimeColumn(schema.TIMELINE, duration=result.history.time_s)
    frame = LocalFrame(result.history.cm_position_m)
    rec.send_recording_name(f"{result.maneuver.name} ({model_label(result.summary)})")
    _log_documents(rec, result)
    _log_planet(rec, result)
    _log_atmosphere(rec, result)
    _log_trajectory(rec, result)
    _log_series_styles(rec, result)
    _log_local_frame(rec, time_column, frame)
    _log_tether(rec, time_column, frame, result)
    _log_spring(rec, time_column, frame, result)
    _log_end_masses(rec, time_column, frame, result)
    _log_jettison(rec, result)
    _log_force_arrows(rec, time_column, frame, result)
    _log_history(rec, time_column, result)
    _log_plotted_views(rec, time_column, result)


def recording_bytes(result: ManeuverResult) -> bytes:
    """The whole maneuver as the bytes of an .rrd file (for a browser download or a file)."""
    rec = rr.RecordingStream(schema.APPLICATION_ID, recording_id=uuid.uuid4())
    memory = rec.memory_recording()
    _log_maneuver(rec, result)
    rec.send_blueprint(build_blueprint(result), make_active=True, make_default=True)
    rec.flush()
    return memory.drain_as_bytes()


def check_target(path: str | os.PathLike, force: bool = False) -> Path:
    """Fail early, with a clear message, if a recording cannot be written to `path` (the wording of every
    command's outputs: `tetherviz.core.files.check_target`)."""
    try:
        return files.check_target(path, force)
    except OutputError as exc:
        raise schema.RecordingError(str(exc)) from None


def write_recording(result: ManeuverResult, path: str | os.PathLike, force: bool = False) -> Path:
    """Record the maneuver to `path` atomically: a failed or interrupted write leaves no file there."""
    path = check_target(path, force)
    data = recording_bytes(result)
    try:
        return atomic_write(path, data)
    except OSError as exc:
        raise schema.RecordingError(f"cannot write {path}: {exc.strerror or exc}") from None
