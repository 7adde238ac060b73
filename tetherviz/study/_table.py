"""The study table: one row per case, its varied inputs and what the maneuver gave; Parquet and CSV."""

from __future__ import annotations

import io
import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from .._version import __version__
from ..core.files import atomic_write
from ..core.params import FIELDS
from ..core.result import OUTCOMES
from ._spec import StudySpec

ERROR = "error"  # the outcome of a case that could not be flown; its `error` column says why
ENGINE_LOST = "engine lost"  # how `stopped` starts when the cluster failed (not a case): the rows it had are kept
STUDY_OUTCOMES = (*OUTCOMES, ERROR)
MEASURED_COLUMNS = ("compute_time_s",)  # measurements of this machine, not results: left out of equality
OUTPUT_COLUMNS = (
    ("outcome", pa.string()),
    ("captured", pa.bool_()),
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
    ("tether_mass_kg", pa.float64()),
    ("diameter_m", pa.float64()),  # as flown: sized when the study sizes
    ("flown_alpha0_deg", pa.float64()),  # as flown: trimmed when the study trims
    ("compute_time_s", pa.float64()),
    ("error", pa.string()),  # null unless the case failed
)
_META = "tetherviz."


def schema_for(spec: StudySpec) -> pa.Schema:
    inputs = [(k, pa.int64() if FIELDS[k].type in ("int", int) else pa.float64()) for k in spec.input_keys]
    return pa.schema([("case", pa.int64()), *inputs, *OUTPUT_COLUMNS])


def result_columns(result) -> dict:
    """The output columns of one flown maneuver."""
    s = result.summary
    return {
        "outcome": s.outcome,
        "captured": bool(s.captured),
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
        "tether_mass_kg": float(s.tether_mass_kg),
        "diameter_m": float(s.diameter_m),
        "flown_alpha0_deg": float(result.maneuver.alpha0_deg),
    }


def error_columns(exc: BaseException) -> dict:
    return {"outcome": ERROR, "error": f"{type(exc).__name__}: {exc}"}


def first_line(exc: BaseException) -> str:
    """An exception's message in one line (its type's name when it has none)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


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
    """A study written by `StudyTable.to_parquet`, with its spec and completeness."""
    table = pq.read_table(path)
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    spec = StudySpec.from_saved(meta[f"{_META}base_preset"], meta[f"{_META}spec"])
    complete = meta[f"{_META}complete"] == "true"
    return StudyTable(table.replace_schema_metadata(None), spec, complete, meta[f"{_META}stopped"])
