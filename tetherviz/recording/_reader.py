"""Read a tetherviz recording back into a `ManeuverResult`, without re-simulating."""

from __future__ import annotations

import json
import os
import warnings
from collections import defaultdict
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

from ..core.errors import ParameterError
from ..core.kepler import OrbitElements
from ..core.params import from_dict
from ..core.result import History, ManeuverResult, Summary
from . import _schema as schema

SCALARS = "Scalars:scalars"
TEXT = "TextDocument:text"


def _read_chunks(path: Path) -> dict[str, list[pa.RecordBatch]]:
    """The recording's chunks as Arrow batches, by entity path (without the leading slash)."""
    if not path.exists():
        raise schema.RecordingError(f"{path}: no such file")
    if not path.is_file():
        raise schema.RecordingError(f"{path} is not a file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a damaged file also warns of a missing footer; the error says enough
            chunks = list(RrdReader(str(path)).stream())
    except (RuntimeError, ValueError) as exc:
        raise schema.RecordingError(f"{path} cannot be read as a rerun recording (.rrd): {exc}") from None
    batches = defaultdict(list)
    for chunk in chunks:
        batches[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
    return batches


def _text(batches: list[pa.RecordBatch]) -> str | None:
    for batch in batches:
        if TEXT in batch.schema.names:
            return pc.list_flatten(batch.column(TEXT))[0].as_py()
    return None


def _result_document(path: Path, chunks: dict[str, list[pa.RecordBatch]]) -> dict:
    text = _text(chunks.get(schema.RESULT_ENTITY, []))
    try:
        document = json.loads(text) if text is not None else None
    except json.JSONDecodeError:
        document = None
    if not isinstance(document, dict) or document.get("format") != schema.FORMAT_NAME:
        raise schema.RecordingError(
            f"{path} is a rerun recording but not one made by tetherviz (no /{schema.RESULT_ENTITY})"
        )
    if document.get("format_version", 0) > schema.FORMAT_VERSION:
        raise schema.RecordingError(
            f"{path} was made by tetherviz {document.get('software_version')}, whose recording format "
            f"{document['format_version']} is newer than this version reads ({schema.FORMAT_VERSION})"
        )
    return document


def _column(path: Path, batches: list[pa.RecordBatch], shape: list[int]) -> np.ndarray:
    """One history column: the float64 scalars of every frame, in time order, in its original shape."""
    if int(np.prod(shape)) == 0:
        return np.empty(shape)
    table = pa.Table.from_batches([b.select([schema.TIMELINE, SCALARS]) for b in batches if SCALARS in b.schema.names])
    order = pc.sort_indices(table.column(schema.TIMELINE)).to_numpy()
    values = pc.list_flatten(table.column(SCALARS).take(order)).to_numpy()
    if values.size != int(np.prod(shape)):
        raise schema.RecordingError(
            f"{path}: {values.size} values where {int(np.prod(shape))} were recorded (a damaged file?)"
        )
    return values.reshape(shape)


def load_recording(path: str | os.PathLike) -> ManeuverResult:
    """The maneuver in a tetherviz `.rrd`: parameters, summary, final orbit and the full history.

    Raises RecordingError when the file is missing, not an .rrd, or not made by tetherviz.
    """
    path = Path(path)
    chunks = _read_chunks(path)
    document = _result_document(path, chunks)
    try:
        maneuver = from_dict(document["maneuver"])
    except (ParameterError, TypeError) as exc:
        raise schema.RecordingError(f"{path}: the recorded parameters are not valid here: {exc}") from None
    shapes = document["history_shapes"]
    columns = {
        name: _column(
            path, chunks.get(schema.history_entity(name, document.get("format_version", 0)), []), shapes[name]
        )
        for name in schema.PER_FRAME_FIELDS
    }
    static = {name: np.asarray(document["history_static"][name], dtype=float) for name in schema.STATIC_FIELDS}
    return ManeuverResult(
        maneuver=maneuver,
        history=History(**columns, **static),
        summary=Summary(**document["summary"]),
        final_orbit=OrbitElements(**document["final_orbit"]),
        software_version=document["software_version"],
        extras=document["extras"],
    )
