"""The capture corridor: the band of periapsis radii in which a fixed design captures intact.

With the design fixed (alpha0, spin, length, diameter), a scan of the periapsis radius finds the
band of "captured" cases (no impact, no break, no compression, e_f < 1), then bisection narrows
each edge to `tolerance_m`. The upper edge is usually escape; the lower edge the first failure
below (break for a tether sized without margin). A published optimum, sized to F_max = sigma_u A
and trimmed to e_t, sits at both edges at once: its corridor is (nearly) zero wide.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pyarrow as pa

from ..core.errors import ParameterError
from ..core.params import Maneuver
from ..design import size_tether
from ._engine import StudyProgress, open_engine
from ._spec import Axis, StudySpec, numeric_fields
from ._table import ERROR, StudyTable, schema_for

KEY = "periapsis_radius_m"
GOOD = "captured"
SCAN_LIMIT = "scan limit"  # the cause of an edge not found: the band reaches past everything scanned
MAX_EXTENSIONS = 3  # a band that reaches the end of the scan is scanned this many spans further at most
SPAN_SCALE_HEIGHTS = 5.0  # default half-width of the scan, in scale heights of the atmosphere
# What the environment does, not the design: varying these never re-sizes the tether.
ENVIRONMENT_KEYS = ("density_factor", "scale_height_factor", "strength_factor")


@dataclass
class CorridorResult:
    """The corridor of one design. Edges are the outermost captured radii found, each within `tolerance_m`
    of the first failure beyond it; None (and width 0) when no scanned radius captures."""

    maneuver: Maneuver  # the design flown (sized when the preset asked for auto_size)
    lower_edge_m: float | None
    upper_edge_m: float | None
    lower_cause: str  # the outcome just below the lower edge ("break", "surface impact", ...) or "scan limit"
    upper_cause: str  # the outcome just above the upper edge (usually "escape") or "scan limit"
    tolerance_m: float
    table: StudyTable  # every radius flown, in order of radius
    complete: bool = True

    @property
    def width_m(self) -> float:
        if self.lower_edge_m is None or self.upper_edge_m is None:  # no corridor: both edges are None
            return 0.0
        return self.upper_edge_m - self.lower_edge_m

    def to_dict(self) -> dict:
        return {
            "lower_edge_m": self.lower_edge_m,
            "upper_edge_m": self.upper_edge_m,
            "width_m": self.width_m,
            "lower_cause": self.lower_cause,
            "upper_cause": self.upper_cause,
            "tolerance_m": self.tolerance_m,
            "base_periapsis_radius_m": self.maneuver.periapsis_radius_m,
            "maneuvers_flown": len(self.table),
            "complete": self.complete,
        }


@dataclass
class CorridorSweep:
    """Corridors of one design against a second varied key."""

    axis: Axis
    values: list
    corridors: list[CorridorResult]
    table: StudyTable  # every (value, radius) flown

    @property
    def complete(self) -> bool:
        return self.table.complete

    def to_dict(self) -> dict:
        corridors = [{self.axis.key: v, **c.to_dict()} for v, c in zip(self.values, self.corridors, strict=True)]
        return {"key": self.axis.key, "complete": self.complete, "corridors": corridors}


def fixed_design(maneuver: Maneuver, reference: Maneuver | None = None) -> Maneuver:
    """The maneuver with its diameter fixed: sized once (at its periapsis, in the `reference` environment)
    when it asks for auto_size, as given otherwise."""
    if not maneuver.auto_size:
        return maneuver
    reference = reference or maneuver
    environment = {k: getattr(maneuver, k) for k in ENVIRONMENT_KEYS}
    sized = size_tether(maneuver.replace(**{k: getattr(reference, k) for k in ENVIRONMENT_KEYS})).maneuver
    return sized.replace(auto_size=False, **environment)


class _Search:
    """The state of one corridor search: every radius flown so far and its outcome."""

    def __init__(self, design: Maneuver, span_m: float, scan_points: int, tolerance_m: float):
        self.design = design
        self.span_m = span_m
        self.scan_points = scan_points
        self.tolerance_m = tolerance_m
        self.lowest = design.body.radius_m + 1.0  # periapsis radii must lie above the surface
        self.highest = 20.0 * design.body.radius_m
        self.outcomes: dict[float, str] = {}
        self.extensions = {"lower": 0, "upper": 0}
        base = design.periapsis_radius_m
        scan = np.linspace(max(self.lowest, base - span_m), min(self.highest, base + span_m), scan_points)
        self.first = sorted({*scan.tolist(), base})  # the base radius is always flown: a band may be that narrow

    def estimated_cases(self) -> int:
        step = 2.0 * self.span_m / max(1, self.scan_points - 1)
        return len(self.first) + 2 * max(0, math.ceil(math.log2(max(step / self.tolerance_m, 1.0))))

    def _band(self):
        """Indices (first, last) into the sorted radii of the captured run chosen, or None."""
        xs = sorted(self.outcomes)
        good = [self.outcomes[x] == GOOD for x in xs]
        runs, start = [], None
        for i, ok in enumerate([*good, False]):
            if ok and start is None:
                start = i
            elif not ok and start is not None:
                runs.append((start, i - 1))
                start = None
        if not runs:
            return xs, None
        base = self.design.periapsis_radius_m
        with_base = [r for r in runs if xs[r[0]] <= base <= xs[r[1]]]
        if with_base:
            return xs, with_base[0]
        # the widest run, the one nearest the base radius among equals
        return xs, max(runs, key=lambda r: (xs[r[1]] - xs[r[0]], -min(abs(xs[r[0]] - base), abs(xs[r[1]] - base))))

    def propose(self) -> list[float]:
        """The radii to fly next; empty when the search is done."""
        if not self.outcomes:
            return self.first
        xs, band = self._band()
        if band is None:
            return []
        proposals = []
        lo, hi = band
        for side, end, outer, inner in (("lower", 0, lo - 1, lo), ("upper", len(xs) - 1, hi + 1, hi)):
            if (lo if side == "lower" else hi) == end:
                limit = self.lowest if side == "lower" else self.highest
                if xs[end] != limit and self.extensions[side] < MAX_EXTENSIONS:
                    self.extensions[side] += 1
                    target = max(limit, xs[end] - self.span_m) if side == "lower" else min(limit, xs[end] + self.span_m)
                    proposals += np.linspace(xs[end], target, self.scan_points // 2 + 1)[1:].tolist()
            elif abs(xs[outer] - xs[inner]) > self.tolerance_m:
                proposals.append(0.5 * (xs[outer] + xs[inner]))
        return [x for x in dict.fromkeys(proposals) if x not in self.outcomes]

    def record(self, radius: float, outcome: str) -> None:
        self.outcomes[radius] = outcome

    def result(self, table: StudyTable, complete: bool) -> CorridorResult:
        xs, band = self._band()
        if band is None:
            cause = self.outcomes.get(self.design.periapsis_radius_m, ERROR)
            return CorridorResult(self.design, None, None, cause, cause, self.tolerance_m, table, complete)
        lo, hi = band
        lower_cause = self.outcomes[xs[lo - 1]] if lo > 0 else SCAN_LIMIT
        upper_cause = self.outcomes[xs[hi + 1]] if hi < len(xs) - 1 else SCAN_LIMIT
        return CorridorResult(self.design, xs[lo], xs[hi], lower_cause, upper_cause, self.tolerance_m, table, complete)


def _design_inputs(designs: list[Maneuver], base: Maneuver) -> list[dict]:
    """For each design, the fields in which it differs from the base (the same keys for all designs)."""
    keys = [k for k in numeric_fields() if k != KEY and any(getattr(d, k) != getattr(base, k) for d in designs)]
    return [{k: getattr(d, k) for k in keys} for d in designs]


def _search_all(searches, base, engine, progress, cancel) -> StudyTable:
    """Fly the searches' proposals round by round, all searches together; every case flown, as one table
    in order of (design, radius)."""
    inputs = _design_inputs([s.design for s in searches], base)
    flown: list[tuple[int, float, dict]] = []  # (search, radius, the case's inputs), in the order flown
    tables: list[pa.Table] = []
    stopped = ""
    total = sum(s.estimated_cases() for s in searches)
    started = time.perf_counter()
    while not stopped:
        proposals = [(i, x) for i, s in enumerate(searches) for x in s.propose()]
        if not proposals:
            break
        offset, total = len(flown), max(total, len(flown) + len(proposals))

        def report(p, offset=offset, total=total):
            progress(StudyProgress(offset + p.done, max(total, offset + p.done), time.perf_counter() - started))

        points = [{KEY: x, **inputs[i]} for i, x in proposals]
        study = engine.run(StudySpec.explicit(base, points), progress=report if progress else None, cancel=cancel)
        for case, outcome in zip(study.column("case"), study.column("outcome"), strict=True):
            i, x = proposals[int(case)]
            searches[i].record(x, outcome)
            flown.append((i, x, points[int(case)]))
        tables.append(study.table.drop_columns(["case"]))
        stopped = study.stopped or ("" if study.complete else "stopped")
    order = sorted(range(len(flown)), key=lambda j: flown[j][:2])
    spec = StudySpec.explicit(base, [flown[j][2] for j in order])
    if not tables:
        empty = pa.Table.from_pylist([], schema=schema_for(spec))
        return StudyTable(empty, spec, complete=not stopped, stopped=stopped)
    joined = pa.concat_tables(tables).take(pa.array(order, type=pa.int64()))
    table = joined.add_column(0, "case", pa.array(range(len(order)), type=pa.int64())).select(schema_for(spec).names)
    return StudyTable(table.combine_chunks(), spec, complete=not stopped, stopped=stopped)


def _corridors(
    base: Maneuver,
    designs: list[Maneuver],
    span_m,
    scan_points,
    tolerance_m,
    scheduler,
    workers,
    progress,
    cancel,
    engine,
) -> tuple[list[CorridorResult], StudyTable]:
    if not tolerance_m > 0:
        raise ParameterError("tolerance_m", f"expected a length > 0 m, got {tolerance_m!r}")
    if span_m is not None and not span_m > 0:
        raise ParameterError("span_m", f"expected a half-width > 0 m, got {span_m!r}")
    if scan_points < 2:
        raise ParameterError("scan_points", f"expected at least 2, got {scan_points!r}")
    if engine is None:
        with open_engine(scheduler, workers) as opened:
            return _corridors(base, designs, span_m, scan_points, tolerance_m, None, None, progress, cancel, opened)
    spans = [span_m or SPAN_SCALE_HEIGHTS * d.atmosphere.scale_height_m for d in designs]
    searches = [_Search(d, span, scan_points, tolerance_m) for d, span in zip(designs, spans, strict=True)]
    table = _search_all(searches, base, engine, progress, cancel)
    design_of_case = sorted(i for i, s in enumerate(searches) for _ in s.outcomes)
    results = []
    for i, search in enumerate(searches):
        rows = [j for j, d in enumerate(design_of_case) if d == i]
        part = table.table.slice(rows[0], len(rows)) if rows else table.table.slice(0, 0)
        results.append(search.result(StudyTable(part, table.spec, table.complete, table.stopped), table.complete))
    return results, table


def corridor(
    maneuver: Maneuver,
    *,
    span_m: float | None = None,
    scan_points: int = 41,
    tolerance_m: float = 10.0,
    scheduler: str | None = None,
    workers: int | None = None,
    progress=None,
    cancel=None,
    engine=None,
) -> CorridorResult:
    """The band of periapsis radii in which `maneuver`'s design captures without impact, break or
    compression.

    Everything but the periapsis radius is flown as given (alpha0 is not re-trimmed); a preset with
    auto_size is sized once, at its own periapsis radius, first. The scan covers the base radius
    +- `span_m` with `scan_points` radii plus the base radius itself, reaching further when the band
    touches an end; each edge is then bisected to `tolerance_m`.

    Parameters
    ----------
    maneuver : Maneuver
        The design; its `periapsis_radius_m` is the centre of the scan.
    span_m : float, optional
        Half-width of the first scan (m, > 0); default 5 scale heights.
    scan_points : int
        Radii of the first scan, at least 2.
    tolerance_m : float
        How close (m, > 0) each edge is bisected to the first failure beyond it.
    scheduler, workers
        Where to fly (see `open_engine`); workers=0 flies serially in this process, the quickest
        for a single corridor.
    progress : callable, optional
        ``progress(StudyProgress)`` as radii are flown (the total grows while edges are bisected).
    cancel : callable, optional
        ``cancel()`` returning True, or Ctrl-C, stops the search; the result is then marked incomplete.
    engine : optional
        An engine from `open_engine` to run on, instead of one opened for this call.

    Returns
    -------
    CorridorResult
        The lower and upper edges (m; None when no scanned radius captures), the outcome just beyond
        each ("scan limit" at the end of the scan), and every radius flown.

    Raises
    ------
    ParameterError
        `tolerance_m` <= 0, `span_m` <= 0 or `scan_points` < 2.
    SizingError, SimulationError
        Sizing the design (auto_size) failed.
    EngineError
        As `run_study`: the cluster cannot be started or reached, or has no workers.
    """
    design = fixed_design(maneuver)
    results, _ = _corridors(
        design, [design], span_m, scan_points, tolerance_m, scheduler, workers, progress, cancel, engine
    )
    return results[0]


def corridor_sweep(
    maneuver: Maneuver,
    axis: Axis,
    *,
    span_m: float | None = None,
    scan_points: int = 41,
    tolerance_m: float = 10.0,
    scheduler: str | None = None,
    workers: int | None = None,
    progress=None,
    cancel=None,
    engine=None,
) -> CorridorSweep:
    """The corridor of `maneuver` for every value of `axis` (e.g. density_factor 0.5 to 2), all searched
    together; see `corridor`. With auto_size the tether is sized for each value, except for the
    environment keys (density, scale-height and strength factors): one tether, sized once, flies
    through every atmosphere."""
    if axis.key == KEY:
        raise ParameterError(axis.key, "the corridor is the band of periapsis radii: vary another key against it")
    axis.check(maneuver)
    values = axis.values()
    designs = [fixed_design(maneuver.replace(**{axis.key: v}), maneuver) for v in values]
    results, table = _corridors(
        maneuver.replace(auto_size=False),
        designs,
        span_m,
        scan_points,
        tolerance_m,
        scheduler,
        workers,
        progress,
        cancel,
        engine,
    )
    return CorridorSweep(axis, values, results, table)
