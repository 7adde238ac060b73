"""Reading a recording back with rerun's own reader (rerun.chunk.RrdReader), for the tests."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pyarrow as pa

TIMELINE = "sim_time"


def read_rrd(path) -> dict[str, list[pa.RecordBatch]]:
    """Every chunk of the recording as Arrow, by entity path, read by rerun's own reader."""
    from rerun.chunk import RrdReader

    batches = defaultdict(list)
    for chunk in RrdReader(str(path)).stream():
        batches[chunk.entity_path].append(chunk.to_record_batch())
    return dict(batches)


def temporal(batches: list[pa.RecordBatch], component: str) -> tuple[np.ndarray, list]:
    """(times in s, per-frame values) of one component logged on the simulation timeline, in time order."""
    rows = [
        b.select([TIMELINE, component]) for b in batches if TIMELINE in b.schema.names and component in b.schema.names
    ]
    table = pa.Table.from_batches(rows).sort_by(TIMELINE)
    seconds = table.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9
    return seconds, table.column(component).to_pylist()


def static(batches: list[pa.RecordBatch], component: str) -> list:
    """The instances of a component logged as static (no timeline)."""
    rows = [
        row
        for b in batches
        if TIMELINE not in b.schema.names and component in b.schema.names
        for row in b.column(component).to_pylist()
    ]
    return [instance for row in rows for instance in row]
