"""The study table: one row per case, its varied inputs and what the maneuver gave; Parquet and CSV."""

from __future__ import annotations

import io
import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from .._version import __version__
from ..core.errors import TetherVizError
from ..core.files import atomic_write
from ..core.params import FIELDS
from ..core.result import OUTCOMES, apoapsis_within, is_success
from ._spec import StudySpec

ERROR = "error"  # the outcome of a case that could not be flown; its `error` column says why
ENGINE_LOST = "engine lost"  # how `stopped` starts when the cluster failed (not a case): the rows it had are kept
# The errors of rows an older tetherviz wrote for the chunks of a lost cluster: not outcomes, dropped when read.
ENGINE_ERROR_PREFIXES = ("FutureCancelledError:", "CancelledError:", "CommClosedError:")
STUDY_OUTCOMES = (*OUTCOMES, ERROR)
# Output columns newer than the first study files: a file without them reads with them null (nothing was computed)
LATER_COLUMNS = ("peak_tether_temperature_K", "peak_probe_heat_rate_W_m2", "jettison_time_s")
RENAMED_COLUMNS = {"diameter_m": "flown_tether_diameter_m"}  # output columns as earlier versions named them
MEASURED_COLUMNS = ("compute_time_s",)  # measurements of this machine, not results: left out of equality
OUTPUT_COLUMNS = (
    ("outcome", pa.string()),
    ("captured", pa.bool_()),
    ("success", pa.bool_()),  # captured intact with the apoapsis within the limit (core.result.is_success)
    ("e_final", pa.float64()),
    ("apoapsis_radius_m", pa.float64()),  # null unless captured
    ("max_tension_N", pa.float64()),
    ("breaking_load_N", pa.float64()),
    ("max_tension_over_breaking_load", pa.float64()),
    ("min_tension_N", pa.float64()),
    ("clearance_m", pa.float64()),
    ("alpha_min_deg", pa.float64()),
    ("min_probe_altitude_m", pa.float64()),
    ("peak_dynamic_pressure_Pa", pa.float64()),
    ("peak_tether_temperature_K", pa.float64()),  # null with heating off
    ("peak_probe_heat_rate_W_m2", pa.float64()),  # null with heating off
    ("jettison_time_s", pa.float64()),  # null unless the guidance jettisoned (core.guidance)
    ("tether_mass_kg", pa.float64()),
    ("flown_tether_diameter_m", pa.float64()),  # as flown: sized when the study sizes
    ("flown_alpha0_deg", pa.float64()),  # as flown: trimmed when the study trims
    ("compute_time_s", pa.float64()),
    ("error", pa.string()),  # null unless the case failed
)
_META = "tetherviz."
# What metadata that is not as written raises on the way to a spec: malformed TOML or JSON, missing or bad fields.
DAMAGED_METADATA = (TetherVizError, ValueError, KeyError, TypeError, AttributeError, RecursionError)


def schema_for(spec: StudySpec) -> pa.Schema:
    inputs = [(k, pa.int64() if FIELDS[k].type in ("int", int) else pa.float64()) for k in spec.input_keys]
    return pa.schema([("case", pa.int64()), *inputs, *OUTPUT_COLUMNS])


def result_columns(result) -> dict:
    """The output columns of one flown maneuver."""
    s = result.summary
    return {
        "outcome": s.outcome,
        "captured": bool(s.captured),
        "success": s.success,
        "e_final": float(s.e_final),
        "apoapsis_radius_m": None if s.apoapsis_radius_m is None else float(s.apoapsis_radius_m),
        "max_tension_N": float(s.max_tension_N),
        "breaking_load_N": float(s.breaking_load_N),
        "max_tension_over_breaking_load": float(s.max_tension_N / s.breaking_load_N),
        "min_tension_N": float(s.min_tension_N),
        "clearance_m": float(s.clearance_m),
        "alpha_min_deg": float(s.alpha_min_deg),
        "min_probe_altitude_m": float(s.min_probe_altitude_m),
        "peak_dynamic_pressure_Pa": float(s.peak_dynamic_pressure_Pa),
        "peak_tether_temperature_K": s.peak_tether_temperature_K,
        "peak_probe_heat_rate_W_m2": s.peak_probe_heat_rate_W_m2,
        "jettison_time_s": s.jettison_time_s,
        "tether_mass_kg": float(s.tether_mass_kg),
        "flown_tether_diameter_m": float(s.tether_diameter_m),
        "flown_alpha0_deg": float(result.maneuver.alpha0_deg),
    }


def error_columns(exc: BaseException) -> dict:
    return {"outcome": ERROR, "success": False, "error": f"{type(exc).__name__}: {exc}"}


def first_line(exc: BaseException) -> str:
    """An exception's message in one line (its type's name when it has none)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


class StudyFileError(TetherVizError):
    """A file that is not a study table as tetherviz writes it: empty, truncated, foreign or altered."""


@dataclass
class StudyTable:
    """The rows of a study (sorted by case), its spec, and whether every case was flown."""

    table: pa.Table
    spec: StudySpec
    complete: bool = True
    stopped: str = ""  # why an incomplete study stopped: "cancelled", "interrupted" or "engine lost: ..."

    def __len__(self) -> int:
        return self.table.num_rows

    @property
    def cases_total(self) -> int:
        return self.spec.cases

    @property
    def engine_lost(self) -> bool:
        return self.stopped.startswith(ENGINE_LOST)

    def column(self, name: str) -> np.ndarray:
        """A column as a numpy array (nulls as nan for numbers, None for text)."""
        col = self.table.column(name)
        if pa.types.is_floating(col.type):
            return col.to_numpy(zero_copy_only=False)
        return np.asarray(col.to_pylist(), dtype=object if pa.types.is_string(col.type) else None)

    def rows(self) -> list[dict]:
        return self.table.to_pylist()

    @property
    def successes(self) -> int:
        """Cases that succeeded (captured intact into an orbit the planet holds)."""
        return int(pc.sum(self.table.column("success")).as_py() or 0)

    def outcome_counts(self) -> dict[str, int]:
        counts = Counter(self.table.column("outcome").to_pylist())
        return {name: counts.get(name, 0) for name in STUDY_OUTCOMES}

    def results_equal(self, other: StudyTable) -> bool:
        """Same cases and results, bit for bit (measured times aside)."""
        return self.table.drop_columns(list(MEASURED_COLUMNS)).equals(other.table.drop_columns(list(MEASURED_COLUMNS)))

    def with_metadata(self) -> pa.Table:
        meta = {
            f"{_META}version": __version__,
            f"{_META}base_preset": self.spec.base_toml(),
            f"{_META}spec": self.spec.to_json(),
            f"{_META}seed": str(self.spec.seed),
            f"{_META}complete": "true" if self.complete else "false",
            f"{_META}stopped": self.stopped,
            f"{_META}cases_total": str(self.spec.cases),
        }
        return self.table.replace_schema_metadata({k.encode(): v.encode() for k, v in meta.items()})

    def to_parquet(self, path: str | os.PathLike) -> Path:
        """Written whole or not at all, with the base preset, spec, seed and version in its metadata."""
        sink = pa.BufferOutputStream()
        pq.write_table(self.with_metadata(), sink)
        return atomic_write(path, sink.getvalue().to_pybytes())

    def to_csv(self, path: str | os.PathLike) -> Path:
        sink = io.BytesIO()
        pa_csv.write_csv(self.table, sink)
        return atomic_write(path, sink.getvalue())


def read_study(path: str | os.PathLike) -> StudyTable:
    """A study written by `StudyTable.to_parquet`, with its spec. Complete only when its metadata says so and
    it holds each case exactly once; rows of an older version's lost cluster are dropped (it is not complete).
    StudyFileError, naming the file and what is wrong, for anything else."""
    table, spec, meta = _read_parts(path)
    engine_rows = np.array([_is_engine_error(error) for error in table.column("error").to_pylist()], dtype=bool)
    stopped = meta[f"{_META}stopped"]
    if engine_rows.any():
        table = table.filter(pa.array(~engine_rows))
        stopped = f"{ENGINE_LOST}: {int(engine_rows.sum())} rows of the cluster's errors dropped, {table.num_rows} kept"
    every_case = np.array_equal(table.column("case").to_numpy(zero_copy_only=False), np.arange(spec.cases))
    complete = meta[f"{_META}complete"] == "true" and every_case and not engine_rows.any()
    if not complete and not stopped:  # marked complete, but cases are missing or repeated
        stopped = f"{table.num_rows} rows for {spec.cases} cases"
    return StudyTable(table, spec, complete, stopped)


def _with_success(table: pa.Table, spec: StudySpec) -> pa.Table:
    """A table written before the `success` column, with it: from each row's outcome and apoapsis, against
    the base maneuver's limit (such a file cannot vary the limit: the field did not exist)."""
    if not {"outcome", "apoapsis_radius_m", "captured"} <= set(table.column_names):
        return table  # not a study's columns: the schema check says so
    limit = spec.base.effective_apoapsis_limit_m
    outcomes, apoapses = table.column("outcome").to_pylist(), table.column("apoapsis_radius_m").to_pylist()
    success = [is_success(o, apoapsis_within(a, limit)) for o, a in zip(outcomes, apoapses, strict=True)]
    return table.add_column(table.column_names.index("captured") + 1, "success", pa.array(success, pa.bool_()))


def _with_later_columns(table: pa.Table, spec: StudySpec) -> pa.Table:
    """A table of an earlier version as today's: RENAMED_COLUMNS renamed, LATER_COLUMNS added null (not computed)."""
    expected = schema_for(spec)
    table = table.rename_columns([RENAMED_COLUMNS.get(name, name) for name in table.column_names])
    for name in LATER_COLUMNS:
        if name not in table.column_names and name in expected.names:
            field = expected.field(name)
            table = table.add_column(expected.get_field_index(name), field, pa.nulls(table.num_rows, field.type))
    return table


def _is_engine_error(error: str | None) -> bool:
    return error is not None and error.startswith(ENGINE_ERROR_PREFIXES)


def _read_parts(path: str | os.PathLike) -> tuple[pa.Table, StudySpec, dict[str, str]]:
    """The rows (without metadata), the spec and the metadata of a study file, or StudyFileError."""
    try:
        table = pq.ParquetFile(path).read()  # one file, never a folder read as a dataset
    except FileNotFoundError:
        raise StudyFileError(f"{path}: no such file") from None
    except (OSError, pa.ArrowException) as exc:
        raise StudyFileError(f"{path}: not a readable Parquet file ({first_line(exc)})") from None
    meta = {k.decode(errors="replace"): v.decode(errors="replace") for k, v in (table.schema.metadata or {}).items()}
    keys = ("base_preset", "spec", "complete", "stopped")
    missing = [key for key in keys if f"{_META}{key}" not in meta]
    if missing:
        raise StudyFileError(f"{path}: not a tetherviz study table (no {_META}{missing[0]} in its metadata)")
    try:
        spec = StudySpec.from_saved(meta[f"{_META}base_preset"], meta[f"{_META}spec"])
    except DAMAGED_METADATA as exc:
        raise StudyFileError(f"{path}: its study metadata is damaged ({first_line(exc)})") from None
    table = table.replace_schema_metadata(None)
    if "success" not in table.column_names:
        table = _with_success(table, spec)
    table = _with_later_columns(table, spec)
    if not table.schema.equals(schema_for(spec)):
        raise StudyFileError(f"{path}: its columns are not those of the study its metadata describes")
    return table, spec, meta
