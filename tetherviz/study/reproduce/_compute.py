"""Computing: every flight and optimisation of the reproduction, into one `Reproduction`."""

from __future__ import annotations

import hashlib
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from ..._version import __version__
from ...core.maneuver import simulate
from ...core.params import Maneuver, with_model
from ...core.presets import load_preset
from ...core.result import ManeuverResult, Summary
from ...design.optimize import OptimizationResult, optimize
from ...design.trim import TrimError
from .._corridor import CorridorResult, corridor
from .._design_map import DesignMap, design_map, plot_design_map
from .._engine import open_engine, require_whole
from .._measures import bending
from ..published import CASES

MARS_MATCHED, MARS_UNMATCHED, JUPITER_MATCHED, JUPITER_UNMATCHED = CASES
MARS = (MARS_MATCHED, MARS_UNMATCHED)
JUPITER = (JUPITER_MATCHED, JUPITER_UNMATCHED)

FLEXIBLE_VARIANTS = ((3, "unstretched"), (3, "prestretched"), (10, "unstretched"), (20, "unstretched"))
STUDY_RODS = 3  # the flexible study's rods, spring unstretched (as published); the other variants beside it
RODS_COMPARED = (3, 10, 20)  # the unstretched variants, by number of rods

SETTINGS = "Model settings"
RIGID_FLIGHTS = "1. Published rigid optima, flown"
RIGID_OPTIMISATION = "2. Rigid minimum-mass optimisation"
FLEXIBLE_STUDY = "3. Flexible study: the rigid optima flown with hinged rods"
FLEXIBLE_OPTIMISATION = "4. Flexible minimum-mass optimisation"
CORRIDORS = "5. Capture corridors of the published designs"
DESIGN_MAPS = "6. Design maps: a coarse global scan around the rigid optima"
PARTS = (SETTINGS, RIGID_FLIGHTS, RIGID_OPTIMISATION, FLEXIBLE_STUDY, FLEXIBLE_OPTIMISATION, CORRIDORS, DESIGN_MAPS)
DESIGN_MAP_SPAN = 0.2  # spin and length each scanned over the optimum's times 1 +- this
DESIGN_MAP_POINTS = 5  # per axis
PUBLISHED_DESIGN, RIGID_OPTIMUM_DESIGN, FLEXIBLE_OPTIMUM_DESIGN = CORRIDOR_DESIGNS = (
    "published rigid optimum",
    "rigid optimum (part 2)",
    "3-rod flexible optimum (part 4)",
)

# What decides the report's numbers: a change to any of these makes the committed report stale.
FINGERPRINTED = ("core/*.py", "design/*.py", "study/**/*.py", "data/*.toml", "data/atmospheres/*.csv", "presets/*.toml")


def away_from_optimum(m: Maneuver) -> Maneuver:
    """Issue 3's start: length -15 %, spin +15 %, periapsis +5 km (alpha0 is trimmed by optimize)."""
    return m.replace(
        tether_length_m=0.85 * m.tether_length_m,
        spin_rate_rad_s=1.15 * m.spin_rate_rad_s,
        periapsis_radius_m=m.periapsis_radius_m + 5e3,
    )


def flight_row(rigid: ManeuverResult, flexible: ManeuverResult) -> dict:
    """A flexible flight against the rigid flight of the same maneuver."""
    r, f = rigid.summary, flexible.summary
    bend = bending(flexible)
    return {
        "f_max_change_pct": 100.0 * (f.max_tension_N / r.max_tension_N - 1.0),
        "e_rigid": r.e_final,
        "e_flexible": f.e_final,
        "bending_during_deg": bend["during_deg"],
        "bending_after_deg": bend["after_deg"],
        "normal_orbiter_N": f.max_normal_at_orbiter_N,
        "normal_probe_N": f.max_normal_at_probe_N,
        "t_min_N": f.min_tension_N,
        "spin_before_N": f.spin_tension_before_N,
        "spin_after_N": f.spin_tension_after_N,
        "outcome": f.outcome,
        "captured": f.captured,
    }


def _flexible(m: Maneuver, rods: int, spring: str = "unstretched") -> Maneuver:
    return with_model(m.replace(spring=spring), "flexible", rods)


def _alpha0_equivalent_deg(m: Maneuver, e_shift: float) -> float:
    """The change of alpha0 that shifts the rigid e_f by as much (d e_f / d alpha0 by +-0.01 deg)."""
    up = simulate(m.replace(alpha0_deg=m.alpha0_deg + 0.01)).summary.e_final
    down = simulate(m.replace(alpha0_deg=m.alpha0_deg - 0.01)).summary.e_final
    return abs(e_shift) / abs((up - down) / 0.02)


def code_fingerprint() -> str:
    """A short hash of the code and data the report is computed from (`FINGERPRINTED`)."""
    package = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for path in sorted({p for pattern in FINGERPRINTED for p in package.glob(pattern)}):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


@dataclass
class Reproduction:
    """Everything `reproduce()` computes; `report_markdown()` formats it without flying anything."""

    published: dict[str, Maneuver]  # the published rigid optima as presets (alpha0 trimmed), by case
    rigid_flights: dict[str, ManeuverResult]  # part 1: the published rigid optima flown as given
    rigid_optima: dict[str, OptimizationResult]  # part 2: rigid optimisation from away_from_optimum
    rigid_optima_from_published: dict[str, OptimizationResult]  # part 2: the same from the published optimum
    flexible_flights: dict[tuple[str, int, str], ManeuverResult]  # part 3: by (case, rods, spring start)
    alpha0_equivalent_deg: float  # part 3: alpha0 change giving the rigid Mars matched tether its flexible e_f shift
    flexible_optima: dict[tuple[str, int], OptimizationResult]  # part 4: by (case, rods 3 or 10)
    corridors: dict[tuple[str, str], CorridorResult] = field(default_factory=dict)  # part 5: by (case, design)
    design_maps: dict[str, DesignMap] = field(default_factory=dict)  # part 6: around each rigid optimum of part 2
    failures: dict[str, str] = field(default_factory=dict)  # part 4: case -> why its flexible optimisation failed
    part_times_s: dict[str, float] = field(default_factory=dict)  # by part title (PARTS)
    elapsed_s: float = 0.0
    version: str = __version__
    code_fingerprint: str = field(default_factory=lambda: code_fingerprint())
    python_version: str = field(default_factory=platform.python_version)
    generated_utc: datetime = field(default_factory=lambda: datetime.now(UTC))

    def flight(self, case: str, rods: int = STUDY_RODS, spring: str = "unstretched") -> dict:
        """`flight_row` of a part-3 flight against the rigid flight of the same case."""
        return flight_row(self.rigid_flights[case], self.flexible_flights[case, rods, spring])

    @property
    def flexible_settings(self) -> Summary:
        """The summary of the flexible flight whose settings the report states (Mars matched, 3 rods)."""
        return self.flexible_flights[MARS_MATCHED, STUDY_RODS, "unstretched"].summary


def _optimize(maneuver: Maneuver, **options) -> OptimizationResult:
    """optimize(), except that Ctrl-C, which one optimisation takes as "stop with the best point",
    stops the whole reproduction."""
    found = optimize(maneuver, **options)
    if found.message.startswith("interrupted"):
        raise KeyboardInterrupt
    return found


def _rigid_optimisation(published: dict[str, Maneuver]) -> tuple[dict, dict]:
    """Each rigid optimum from away from the published one, and from the published one itself."""
    away = {name: _optimize(away_from_optimum(m), model="rigid") for name, m in published.items()}
    return away, {name: _optimize(m, model="rigid") for name, m in published.items()}


def _flexible_study(published: dict[str, Maneuver], rigid: dict[str, ManeuverResult]) -> tuple[dict, float]:
    """Every flexible variant of every published design, and the alpha0 change that shifts the rigid Mars
    matched e_f as much as its flexible flight does."""
    flights = {
        (name, rods, spring): simulate(_flexible(m, rods, spring))
        for name, m in published.items()
        for rods, spring in FLEXIBLE_VARIANTS
    }
    row = flight_row(rigid[MARS_MATCHED], flights[MARS_MATCHED, STUDY_RODS, "unstretched"])
    return flights, _alpha0_equivalent_deg(published[MARS_MATCHED], row["e_flexible"] - row["e_rigid"])


def _flexible_optimisation(published: dict[str, Maneuver], rigid_optima: dict) -> tuple[dict, dict]:
    found, failures = {}, {}
    for name in published:
        try:
            found[name, 3] = _optimize(rigid_optima[name].maneuver, model="flexible", rods=3)
            found[name, 10] = _optimize(found[name, 3].maneuver, model="flexible", rods=10, max_starts=1)
        except TrimError as exc:
            failures[name] = str(exc)
            found.pop((name, 3), None)
    return found, failures


def _corridors(published: dict[str, Maneuver], rigid_optima: dict, flexible_optima: dict) -> dict:
    """The corridor of every design of the study, all flown on one embedded Dask cluster."""
    designs = {}
    for name, m in published.items():
        designs[name, PUBLISHED_DESIGN] = m
        designs[name, RIGID_OPTIMUM_DESIGN] = rigid_optima[name].maneuver
        if (name, 3) in flexible_optima:
            designs[name, FLEXIBLE_OPTIMUM_DESIGN] = flexible_optima[name, 3].maneuver
    with open_engine() as engine:
        found = {}
        for key, m in designs.items():
            found[key] = corridor(m, engine=engine)
            require_whole(f"the corridor of {key[0]}, {key[1]}", found[key].complete, found[key].table.stopped)
        return found


def _design_maps(rigid_optima: dict) -> dict[str, DesignMap]:
    """The lightest trimmed, sized design on the clearance target at every spin x length around each optimum."""
    found = {}
    with open_engine() as engine:
        for name, opt in rigid_optima.items():
            found[name] = design_map(opt.maneuver, span=DESIGN_MAP_SPAN, points=DESIGN_MAP_POINTS, engine=engine)
            require_whole(f"the design map of {name}", found[name].complete, found[name].stopped)
    return found


def design_map_figure_name(case: str) -> str:
    """The file (beside the report, under figures/) of a case's design map."""
    return f"figures/design-map-{case}.png"


def design_map_figure_paths(folder: str | Path) -> list[Path]:
    """Every figure a report written to `folder` comes with (one design map per case)."""
    return [Path(folder) / design_map_figure_name(name) for name in CASES]


def write_design_map_figures(r: Reproduction, folder: str | Path) -> list[Path]:
    """Each case's design map as a PNG under `folder` (the report's own folder)."""
    (Path(folder) / design_map_figure_name("x")).parent.mkdir(exist_ok=True)
    return [
        plot_design_map(
            found, Path(folder) / design_map_figure_name(name), r.rigid_optima[name].result.summary.tether_mass_kg
        )
        for name, found in r.design_maps.items()
    ]


def reproduce(log: Callable[[str], None] | None = None) -> Reproduction:
    """Rerun the published study (its time is measured: `elapsed_s`, in the report's header); `log` gets one
    line as each part starts and ends."""
    log = log or (lambda text: None)
    times: dict[str, float] = {}

    def part(title: str, fn):
        log(f"reproduce: {title} ...")
        started = time.perf_counter()
        value = fn()
        times[title] = elapsed = time.perf_counter() - started
        log(f"reproduce: {title} done in {elapsed:.1f} s")
        return value

    published = {name: load_preset(name) for name in CASES}
    started = time.perf_counter()
    rigid = part(RIGID_FLIGHTS, lambda: {name: simulate(m) for name, m in published.items()})
    optima, from_published = part(RIGID_OPTIMISATION, lambda: _rigid_optimisation(published))
    flights, alpha0_equivalent = part(FLEXIBLE_STUDY, lambda: _flexible_study(published, rigid))
    found, failures = part(FLEXIBLE_OPTIMISATION, lambda: _flexible_optimisation(published, optima))
    corridors = part(CORRIDORS, lambda: _corridors(published, optima, found))
    maps = part(DESIGN_MAPS, lambda: _design_maps(optima))
    return Reproduction(
        published=published,
        rigid_flights=rigid,
        rigid_optima=optima,
        rigid_optima_from_published=from_published,
        flexible_flights=flights,
        alpha0_equivalent_deg=alpha0_equivalent,
        flexible_optima=found,
        corridors=corridors,
        design_maps=maps,
        failures=failures,
        part_times_s=times,
        elapsed_s=time.perf_counter() - started,
    )
