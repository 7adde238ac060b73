"""The design map: the lightest design at every spin and length of a grid, the check of an optimum.

Every point of a spin x length grid is trimmed, sized and flown with its periapsis on the clearance
target (`design.optimize.designs_on_clearance`: alpha0, the diameter and R_p solved together from
every alpha0 root found near the base periapsis), on the study engine (`open_engine`), a chunk of
points per task. A point's design is its lightest feasible one (captured, no compression, no impact),
else its lightest of any. No feasible point lighter than an optimum (beyond a tolerance) says that
the optimiser found the minimum of its problem, at least to the grid's resolution. A cluster lost
mid-map stops it: the points gathered are kept, the map marked incomplete ("engine lost: ...").
"""

from __future__ import annotations

import io
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..core.errors import ParameterError
from ..core.files import atomic_write
from ..core.params import Maneuver
from ..core.result import rods_text
from ..design.acceptance import acceptable
from ..design.optimize import designs_on_clearance
from ._engine import CASE_ERRORS, ENGINE_FAILURES, StudyProgress, default_chunk_size, engine_lost, open_engine

DEFAULT_SPAN = 0.25  # the grid covers the centre's spin and length +- 25 %
DEFAULT_POINTS = 9  # per axis
DPI = 110


@dataclass
class DesignPoint:
    """The lightest design at one spin and length (mass NaN when nothing there could be trimmed on the target)."""

    spin_rate_rad_s: float
    tether_length_m: float
    mass_kg: float = math.nan
    feasible: bool = False
    periapsis_radius_m: float = math.nan
    alpha0_deg: float = math.nan
    alpha_min_deg: float = math.nan
    min_tension_N: float = math.nan
    designs: int = 0  # alpha0 branches solved on the clearance target there
    error: str = ""


@dataclass
class DesignMap:
    centre: Maneuver  # the design the grid is laid around (an optimum, marked on the figure)
    spins_rad_s: np.ndarray
    lengths_m: np.ndarray
    points: list[DesignPoint]  # every (spin, length) gathered, lengths varying fastest
    elapsed_s: float
    complete: bool = True  # every point of the grid is in `points`
    stopped: str = ""  # why an incomplete map stopped: "engine lost: ..."

    def grid(self, name: str) -> np.ndarray:
        """A field of the points as a (lengths, spins) array, ready for an image of the map (NaN where no point)."""
        at = {(p.spin_rate_rad_s, p.tether_length_m): float(getattr(p, name)) for p in self.points}
        return np.array([[at.get((spin, length), np.nan) for spin in self.spins_rad_s] for length in self.lengths_m])

    def lightest_feasible(self) -> DesignPoint | None:
        return min((p for p in self.points if p.feasible), key=lambda p: p.mass_kg, default=None)

    def lighter_than(self, mass_kg: float, tolerance: float = 0.005) -> list[DesignPoint]:
        """Feasible points lighter than `mass_kg` by more than `tolerance` (a fraction): what an optimum must not have."""
        return [p for p in self.points if p.feasible and p.mass_kg < mass_kg * (1.0 - tolerance)]

    def to_dict(self) -> dict:
        lightest = self.lightest_feasible()
        return {
            "centre": {
                "spin_rate_rad_s": self.centre.spin_rate_rad_s,
                "tether_length_m": self.centre.tether_length_m,
                "tether_mass_kg": self.centre.tether_mass_kg,
            },
            "lightest_feasible": asdict(lightest) if lightest else None,
            "points": [asdict(p) for p in self.points],
            "elapsed_s": self.elapsed_s,
            "complete": self.complete,
            "stopped": self.stopped,
        }


def design_point(base: Maneuver, spin_rate_rad_s: float, tether_length_m: float) -> DesignPoint:
    """The lightest design of `base` at this spin and length, periapsis on the clearance target."""
    point = DesignPoint(spin_rate_rad_s, tether_length_m)
    try:
        designs = designs_on_clearance(base.replace(spin_rate_rad_s=spin_rate_rad_s, tether_length_m=tether_length_m))
    except CASE_ERRORS as exc:
        point.error = str(exc) or type(exc).__name__
        return point
    if not designs:
        point.error = "no alpha0 root could be put on the clearance target"
        return point
    feasible = [d for d in designs if acceptable(d, trimmed=True)]
    best = (feasible or designs)[0]
    s, m = best.summary, best.maneuver
    point.mass_kg, point.feasible, point.designs = m.tether_mass_kg, bool(feasible), len(designs)
    point.periapsis_radius_m, point.alpha0_deg = m.periapsis_radius_m, m.alpha0_deg
    point.alpha_min_deg, point.min_tension_N = s.alpha_min_deg, s.min_tension_N
    return point


def design_points(base: Maneuver, grid: list[tuple[float, float]]) -> list[DesignPoint]:
    """The task a worker runs: one chunk of (spin, length) points."""
    return [design_point(base, spin, length) for spin, length in grid]


def design_map(
    centre: Maneuver,
    *,
    spins_rad_s=None,
    lengths_m=None,
    span: float = DEFAULT_SPAN,
    points: int = DEFAULT_POINTS,
    scheduler: str | None = None,
    workers: int | None = None,
    engine=None,
    progress=None,
) -> DesignMap:
    """The lightest design at every spin x length of a grid around `centre` (its own spin and length
    times 1 +- `span` in `points` steps per axis, unless `spins_rad_s`/`lengths_m` are given), in
    `centre`'s model; see the module docstring. Runs on `engine` (from `open_engine`) when given, else
    on one opened with `scheduler`/`workers` (workers=0: serially in this process).
    `progress(StudyProgress)` is called after every chunk."""
    if not 0 < span < 1:
        raise ParameterError("span", f"expected a fraction in (0, 1), got {span!r}")
    if points < 2:
        raise ParameterError("points", f"expected at least 2 per axis, got {points!r}")
    factors = np.linspace(1.0 - span, 1.0 + span, points)
    spins = np.asarray(spins_rad_s if spins_rad_s is not None else centre.spin_rate_rad_s * factors, dtype=float)
    lengths = np.asarray(lengths_m if lengths_m is not None else centre.tether_length_m * factors, dtype=float)
    if engine is None:
        with open_engine(scheduler, workers) as opened:
            return design_map(centre, spins_rad_s=spins, lengths_m=lengths, engine=opened, progress=progress)
    started = time.perf_counter()
    grid = [(float(spin), float(length)) for spin in spins for length in lengths]
    base = centre.replace(auto_size=False)
    found, stopped = _run(engine, base, grid, progress, started)
    return DesignMap(centre, spins, lengths, found, time.perf_counter() - started, not stopped, stopped)


def _run(engine, base: Maneuver, grid: list, progress, started: float) -> tuple[list[DesignPoint], str]:
    """The points in chunks: as tasks on the engine's Dask cluster, or one after another on a serial engine;
    and why they stopped short of the whole grid ("" when they did not)."""
    size = default_chunk_size(len(grid), engine.workers)
    chunks = [grid[start : start + size] for start in range(0, len(grid), size)]
    results: dict[int, list[DesignPoint]] = {}

    def report():
        if progress is not None:
            done = sum(len(r) for r in results.values())
            progress(StudyProgress(done, len(grid), time.perf_counter() - started))

    client = getattr(engine, "client", None)
    stopped = ""
    if client is None:
        for index, chunk in enumerate(chunks):
            results[index] = design_points(base, chunk)
            report()
    else:
        stopped = _gather(client, base, chunks, results, report)
    return [p for index in sorted(results) for p in results[index]], stopped


def _gather(client, base: Maneuver, chunks: list, results: dict, report) -> str:
    """The chunks as tasks on the cluster, into `results` as they complete; "engine lost: ..." when the
    cluster failed (the chunks gathered before are kept), else ""."""
    from distributed import as_completed

    try:
        futures = client.map(design_points, [base] * len(chunks), chunks, pure=False)
        index_of = {f.key: i for i, f in enumerate(futures)}
        for future in as_completed(futures):
            results[index_of[future.key]] = future.result()
            report()
    except ENGINE_FAILURES as exc:
        return engine_lost(exc, sum(map(len, results.values())), sum(map(len, chunks)), "points")
    return ""


def plot_design_map(found: DesignMap, path: str | os.PathLike, optimum_mass_kg: float | None = None) -> Path:
    """The mass map: the lightest design's mass at every spin and length (infeasible points hatched),
    the feasible region's edge, the centre (the optimum) and the lightest feasible point of the grid."""
    mass, feasible = found.grid("mass_kg"), found.grid("feasible")
    spins, lengths = found.spins_rad_s, found.lengths_m / 1e3
    fig = Figure(figsize=(7.2, 5.4))
    ax = fig.subplots()
    shown = np.where(feasible > 0, mass, np.nan)
    image = ax.pcolormesh(spins, lengths, shown, shading="nearest", cmap="viridis")
    fig.colorbar(image, ax=ax, label="tether mass of the lightest feasible design (kg)")
    infeasible = np.ma.masked_invalid(np.where(feasible == 0, 1.0, np.nan))  # a point not flown is left blank
    ax.pcolormesh(spins, lengths, infeasible, shading="nearest", cmap="Greys", vmin=0.0, vmax=4.0)
    if 0 < np.nansum(feasible) < np.count_nonzero(np.isfinite(feasible)):
        ax.contour(spins, lengths, np.ma.masked_invalid(feasible), levels=[0.5], colors="black", linewidths=1.2)
    centre = found.centre
    label = f"optimum {optimum_mass_kg or centre.tether_mass_kg:.2f} kg"
    ax.plot(centre.spin_rate_rad_s, centre.tether_length_m / 1e3, marker="*", ms=16, color="red", mec="white", ls="")
    ax.annotate(
        label, (centre.spin_rate_rad_s, centre.tether_length_m / 1e3), xytext=(8, 8), textcoords="offset points"
    )
    lightest = found.lightest_feasible()
    if lightest is not None:
        ax.plot(
            lightest.spin_rate_rad_s, lightest.tether_length_m / 1e3, marker="o", ms=9, mfc="none", mec="red", ls=""
        )
        ax.annotate(
            f"lightest of the grid {lightest.mass_kg:.2f} kg",
            (lightest.spin_rate_rad_s, lightest.tether_length_m / 1e3),
            xytext=(8, -14),
            textcoords="offset points",
        )
    ax.set_xlabel("spin rate (rad/s)")
    ax.set_ylabel("tether length (km)")
    model = "rigid" if centre.model == "rigid" else f"{centre.model.replace('-', ' ')}, {rods_text(centre.rods)}"
    ax.set_title(
        f"{centre.name}\nlightest design per spin and length, {model} model: periapsis on the clearance target,\n"
        "trimmed and sized; grey: no feasible design there"
        + ("" if found.complete else f"\nINCOMPLETE: {len(found.points)} of {mass.size} points ({found.stopped})"),
        fontsize=8,
    )
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    return atomic_write(path, buffer.getvalue())
