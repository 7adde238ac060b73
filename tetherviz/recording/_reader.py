"""Read a tetherviz recording back into a `ManeuverResult`, without re-simulating.

A recording is untrusted input: whatever is wrong with it (missing, foreign, truncated, damaged or
crafted) is one RecordingError naming the file and the problem, never a traceback.
"""

from __future__ import annotations

import json
import os
import re
import signal
import tempfile
import time
import typing
import warnings
from collections import defaultdict
from dataclasses import MISSING, fields
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

from ..core import atmosphere
from ..core.errors import ParameterError
from ..core.kepler import OrbitElements
from ..core.params import Maneuver, from_dict
from ..core.result import RENAMED_SUMMARY_FIELDS, History, ManeuverResult, Summary
from . import _schema as schema

T = typing.TypeVar("T")
SCALARS = "Scalars:scalars"
TEXT = "TextDocument:text"
DOCUMENT_TYPES = {  # what the result document holds, beside its format: the reader needs every one
    "format_version": int,
    "software_version": str,
    "maneuver": dict,
    "summary": dict,
    "final_orbit": dict,
    "extras": dict,
    "history_shapes": dict,
    "history_static": dict,
}
DECODE_CHECK_S = 30.0  # a child decoding a 10 MB recording takes about 0.2 s
ANSI_CODES = re.compile(r"\x1b\[[0-9;]*m")  # rerun colours its log
SHA256 = re.compile(r"[0-9a-f]{64}")
UNREADABLE = (KeyError, IndexError, TypeError, ValueError, pa.ArrowException)  # what damaged Arrow data raises


def _damaged(path: Path, problem: str) -> schema.RecordingError:
    return schema.RecordingError(f"recording {path} is damaged: {problem}")


def _decode(path: Path) -> dict[str, list[pa.RecordBatch]]:
    batches = defaultdict(list)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a damaged file also warns of a missing footer; the error says enough
        for chunk in RrdReader(str(path)).stream():
            batches[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
    return batches


def _wait(child: int) -> int | None:
    """The child's exit status, or None when it is stuck (a fork of a busy process): then it is ended."""
    deadline, status = time.monotonic() + DECODE_CHECK_S, None
    try:
        while status is None and time.monotonic() < deadline:
            done, code = os.waitpid(child, os.WNOHANG)
            if done:
                status = code
            else:
                time.sleep(0.01)
    finally:
        if status is None:  # stuck, or Ctrl-C here: the child goes too
            os.kill(child, signal.SIGKILL)
            os.waitpid(child, 0)
    return status


def _trial_decode(path: Path) -> str | None:
    """What rerun's decoder finds wrong with the file, or None. On some damage it aborts the process (a Rust
    panic, not an exception) or logs to stderr, so it first runs in a forked child that dies or talks instead."""
    if not hasattr(os, "fork"):
        return None
    with tempfile.TemporaryFile() as said:
        child = os.fork()
        if child == 0:
            code = 1
            try:
                os.dup2(said.fileno(), 2)  # rerun's log and backtrace are for this function, not the user
                _decode(path)
                code = 0
            except BaseException as exc:
                os.write(2, f"\n{exc}".encode())
            finally:
                os._exit(code)  # whatever happened: never carry on as a copy of the caller
        status = _wait(child)
        said.seek(0)
        lines = ANSI_CODES.sub("", said.read().decode(errors="replace")).strip().splitlines()
    if status is None:
        return None  # stuck, not damaged: read here as ever
    if os.WIFSIGNALED(status):
        return "rerun's reader crashes on it"
    return lines[-1] if lines else None


def _read_chunks(path: Path) -> dict[str, list[pa.RecordBatch]]:
    """The recording's chunks as Arrow batches, by entity path (without the leading slash)."""
    if not path.exists():
        raise schema.RecordingError(f"{path}: no such file")
    if not path.is_file():
        raise schema.RecordingError(f"{path} is not a file")
    problem = _trial_decode(path)
    if problem is None:
        try:
            return _decode(path)
        except (RuntimeError, *UNREADABLE) as exc:  # no fork here, or the child was stuck
            problem = str(exc)
    raise schema.RecordingError(f"{path} cannot be read as a rerun recording (.rrd): {problem}")


def _text(batches: list[pa.RecordBatch]) -> str | None:
    for batch in batches:
        if TEXT in batch.schema.names:
            texts = pc.list_flatten(batch.column(TEXT))
            return texts[0].as_py() if len(texts) else None
    return None


def _is_a(value: object, kind: type[T]) -> typing.TypeGuard[T]:
    """JSON's types: a bool is no number here, and an int is a float."""
    if isinstance(value, bool):
        return kind is bool
    return isinstance(value, kind) or (kind is float and isinstance(value, int))


def _result_document(path: Path, chunks: dict[str, list[pa.RecordBatch]]) -> dict:
    text = _text(chunks.get(schema.RESULT_ENTITY, []))
    if text is None:
        raise schema.RecordingError(
            f"{path} is a rerun recording but not one made by tetherviz (no /{schema.RESULT_ENTITY})"
        )
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _damaged(path, f"its result document is not valid JSON ({exc})") from None
    if not isinstance(document, dict) or document.get("format") != schema.FORMAT_NAME:
        raise schema.RecordingError(f"{path} is a rerun recording but not one made by tetherviz")
    version = document.get("format_version")
    if _is_a(version, int) and version > schema.FORMAT_VERSION:
        raise schema.RecordingError(
            f"{path} was made by tetherviz {document.get('software_version')}, whose recording format "
            f"{version} is newer than this version reads ({schema.FORMAT_VERSION})"
        )
    for key, kind in DOCUMENT_TYPES.items():
        if key not in document:
            raise _damaged(path, f"its result document has no {key!r}")
        if not _is_a(document[key], kind):
            raise _damaged(
                path, f"its result document's {key!r} is {type(document[key]).__name__}, not {kind.__name__}"
            )
    return document


def _shape(path: Path, document: dict, name: str) -> tuple[int, ...]:
    shape = document["history_shapes"].get(name)
    if not isinstance(shape, list) or not shape or not all(_is_a(n, int) and n >= 0 for n in shape):
        raise _damaged(path, f"its result document has no valid shape for the history column {name}")
    return tuple(shape)


def _column(path: Path, batches: list[pa.RecordBatch], name: str, shape: tuple[int, ...]) -> np.ndarray:
    """One history column: the float64 scalars of every frame, in time order, in its original shape."""
    size = int(np.prod(shape))
    if size == 0:
        return np.empty(shape)
    batches = [batch for batch in batches if SCALARS in batch.schema.names]
    if not batches:
        raise _damaged(path, f"it holds no values of {name}")
    try:
        table = pa.Table.from_batches([batch.select([schema.TIMELINE, SCALARS]) for batch in batches])
        order = pc.sort_indices(table.column(schema.TIMELINE)).to_numpy()
        values = np.asarray(pc.list_flatten(table.column(SCALARS).take(order)), dtype=np.float64)
    except UNREADABLE as exc:
        raise _damaged(path, f"its history column {name} cannot be read ({exc})") from None
    if values.size != size:
        raise _damaged(path, f"{values.size} values of {name} where {size} were recorded")
    return values.reshape(shape)


def _history(path: Path, document: dict, chunks: dict[str, list[pa.RecordBatch]]) -> dict[str, np.ndarray]:
    """Every History column by name, as the recording holds it."""
    version = document["format_version"]
    history = {}
    for name in schema.PER_FRAME_FIELDS:
        if name in schema.LATER_FIELDS and name not in document["history_shapes"]:
            continue  # written before the column existed: `with_later_fields` gives it none
        batches = chunks.get(schema.history_entity(name, version), [])
        history[name] = _column(path, batches, name, _shape(path, document, name))
    for name in schema.STATIC_FIELDS:
        try:
            history[name] = np.asarray(document["history_static"][name], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            raise _damaged(path, f"its result document has no valid {name}") from None
    frames = {len(column) for name, column in history.items() if name in schema.PER_FRAME_FIELDS}
    if len(frames) != 1:
        raise _damaged(path, f"its history columns disagree on the number of frames ({sorted(frames)})")
    return history


def with_later_fields(history: dict[str, np.ndarray], maneuver: Maneuver) -> dict[str, np.ndarray]:
    """The columns newer than a recording beside those it holds: empty ((frames, 0)), and the probe's area as given
    (a recording older than guidance never jettisoned)."""
    frames = len(history["time_s"])
    later = {name: np.empty((frames, 0)) for name in schema.LATER_FIELDS}
    return later | {"probe_area_m2": np.full(frames, maneuver.probe_area_m2)} | history


def _check_data(path: Path, document: dict, history: dict[str, np.ndarray]) -> None:
    """Compare the checksum written with the data to the data read back (formats before it have none)."""
    stored = document.get(schema.CHECKSUM_KEY)
    if stored is None:
        if document["format_version"] < schema.CHECKSUM_FROM_VERSION:
            return
        raise _damaged(path, f"its result document has no checksum ({schema.CHECKSUM_KEY!r})")
    if stored != schema.data_checksum(schema.record_of(document), history):
        raise _damaged(path, "its data does not match its checksum")


def _restore_table(path: Path, document: dict) -> None:
    """The atmosphere table the recording holds, restored under the name its maneuver gives it (formats before
    TABLE_FROM_VERSION hold none: their table is read from its file, as they were)."""
    name, stored = document["maneuver"].get("atmosphere_table"), document.get(schema.TABLE_KEY)
    if stored is None:
        if name and document["format_version"] >= schema.TABLE_FROM_VERSION:
            raise _damaged(path, f"it names the atmosphere table {name!r} but does not hold it")
        return
    if not (isinstance(name, str) and name and isinstance(stored, dict) and set(stored) == set(schema.TABLE_TYPES)):
        raise _damaged(path, f"its atmosphere table does not have the fields {', '.join(schema.TABLE_TYPES)}")
    for key, kind in schema.TABLE_TYPES.items():
        if not isinstance(stored[key], kind):
            raise _damaged(path, f"its atmosphere table's {key} is {type(stored[key]).__name__}")
    if not SHA256.fullmatch(stored["sha256"]):
        raise _damaged(path, "its atmosphere table's sha256 is not 64 hexadecimal digits")
    try:
        atmosphere.restore_table(name, **stored)
    except ParameterError as exc:
        raise _damaged(path, f"its atmosphere table is not valid ({exc})") from None


def _dataclass(path: Path, cls: type, values: dict, what: str):
    """`cls(**values)`, when the values are its fields (those with a default may be missing: an older
    recording's), each of its type (None where the type allows)."""
    hints = typing.get_type_hints(cls)
    names = [f.name for f in fields(cls)]
    required = {f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING}
    if not required <= set(values) <= set(names):
        raise _damaged(path, f"its {what} does not have the fields of this version's ({', '.join(names)})")
    for name in values:
        kinds = typing.get_args(hints[name]) or (hints[name],)
        if not any(_is_a(values[name], kind) for kind in kinds):
            expected = " or ".join(kind.__name__ for kind in kinds)
            raise _damaged(path, f"its {what}'s {name} is {values[name]!r}, not {expected}")
    return cls(**values)


def _renamed(values: dict, renames: dict[str, str]) -> dict:
    """`values` with the names of earlier versions replaced by today's."""
    return {renames.get(name, name): value for name, value in values.items()}


def load_recording(path: str | os.PathLike) -> ManeuverResult:
    """The maneuver in a tetherviz `.rrd`: parameters, summary, final orbit and the full history.

    Raises RecordingError when the file is missing, not an .rrd, not made by tetherviz, of a newer
    format, or damaged (its data no longer matches the checksum written with it). The atmosphere table it was
    flown on is restored (`atmosphere.restore_table`): the replay needs no file of it.
    """
    path = Path(path)
    chunks = _read_chunks(path)
    document = _result_document(path, chunks)
    history = _history(path, document, chunks)
    _check_data(path, document, history)
    _restore_table(path, document)
    try:
        maneuver = from_dict(document["maneuver"])
    except (ParameterError, TypeError) as exc:
        raise schema.RecordingError(f"{path}: the recorded parameters are not valid here: {exc}") from None
    return ManeuverResult(
        maneuver=maneuver,
        history=History(**with_later_fields(history, maneuver)),
        summary=_dataclass(path, Summary, _renamed(document["summary"], RENAMED_SUMMARY_FIELDS), "summary"),
        final_orbit=_dataclass(path, OrbitElements, document["final_orbit"], "final orbit"),
        software_version=document["software_version"],
        extras=document["extras"],
    )
