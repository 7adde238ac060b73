"""Computing: every flight of the report beyond the paper, its plain numbers, and who stays feasible."""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime

from ..._version import __version__
from ...core.environment import materials
from ...core.maneuver import simulate
from ...core.params import Maneuver
from ...core.presets import load_preset
from ...core.result import ManeuverResult
from ..published import CASES
from ..reproduce import code_fingerprint

HEATED = "heating on"  # the variant flown once per material
HEATED_OUTPUT_STEP_S = 1.0  # the heat balance's frames (heating on allows at most 5 s)
# The perturbed profile: 10 % (1 sigma) in density, correlated over 8 km, seed 1, on the tabulated exponential
PERTURBATION = {"density_perturbation": 0.1, "density_perturbation_length_m": 8e3, "density_perturbation_seed": 1}
PUBLISHED_MATERIAL = "graphite"
CAPTURED = "captured"  # the outcome of a bound orbit with the tether intact (core.result.OUTCOMES)
FEASIBLE = (
    "feasible when its flight captures with the tether intact: the outcome is `captured` (no break, overheat, "
    "compression, surface impact or escape); success asks more, an apoapsis within the planet's sphere of influence"
)


def _table(m: Maneuver) -> str:
    return f"{m.planet.lower()}-exponential"


# Every variant but heating: its name and the fields it changes in a published optimum
VARIANTS: dict[str, Callable[[Maneuver], dict]] = {
    "as published": lambda m: {},
    "rotating prograde": lambda m: {"atmosphere_rotation": "prograde"},
    "rotating retrograde": lambda m: {"atmosphere_rotation": "retrograde"},
    "tabulated exponential": lambda m: {"atmosphere_table": _table(m)},
    "tabulated, perturbed": lambda m: {"atmosphere_table": _table(m), **PERTURBATION},
}


@dataclass(frozen=True)
class Flight:
    """The plain numbers of one flight of the report."""

    case: str
    variant: str
    material: str
    outcome: str
    success: bool
    e_final: float
    apoapsis_radius_m: float | None
    tension_over_breaking: float
    peak_tether_temperature_K: float | None
    service_temperature_K: float
    peak_probe_heat_rate_W_m2: float | None

    @property
    def feasible(self) -> bool:
        """`FEASIBLE`, the one criterion of the report."""
        return self.outcome == CAPTURED

    @property
    def below_service_limit(self) -> bool:
        """Heated, and the tether's peak temperature below its material's maximum service temperature."""
        return (
            self.peak_tether_temperature_K is not None and self.peak_tether_temperature_K < self.service_temperature_K
        )


def flight_numbers(case: str, variant: str, result: ManeuverResult) -> Flight:
    s, m = result.summary, result.maneuver
    return Flight(
        case=case,
        variant=variant,
        material=m.material,
        outcome=s.outcome,
        success=s.success,
        e_final=float(s.e_final),
        apoapsis_radius_m=None if s.apoapsis_radius_m is None else float(s.apoapsis_radius_m),
        tension_over_breaking=float(s.max_tension_N / s.breaking_load_N),
        peak_tether_temperature_K=s.peak_tether_temperature_K,
        service_temperature_K=m.material_data.max_service_temperature_K,
        peak_probe_heat_rate_W_m2=s.peak_probe_heat_rate_W_m2,
    )


@dataclass
class Beyond:
    """Everything `beyond()` computes; `report_markdown()` formats it without flying anything."""

    published: dict[str, Maneuver]
    flights: list[Flight]
    elapsed_s: float
    version: str = __version__
    code_fingerprint: str = field(default_factory=lambda: code_fingerprint())
    python_version: str = field(default_factory=platform.python_version)
    generated_utc: datetime = field(default_factory=lambda: datetime.now(UTC))

    @property
    def cases(self) -> list[str]:
        return list(self.published)

    @property
    def materials(self) -> list[str]:
        return list(dict.fromkeys(f.material for f in self.flights if f.variant == HEATED))

    def flight(self, case: str, variant: str, material: str = PUBLISHED_MATERIAL) -> Flight:
        return next(f for f in self.flights if (f.case, f.variant, f.material) == (case, variant, material))


def _flights_of(case: str, m: Maneuver, heated_materials: list[str], log: Callable[[str], None]) -> list[Flight]:
    flights = []
    for variant, changes in VARIANTS.items():
        log(f"beyond: {case}, {variant} ...")
        flights.append(flight_numbers(case, variant, simulate(m.replace(**changes(m)))))
    for material in heated_materials:
        log(f"beyond: {case}, heating on, {material} ...")
        heated = m.replace(heating="on", material=material, output_step_s=HEATED_OUTPUT_STEP_S)
        flights.append(flight_numbers(case, HEATED, simulate(heated)))
    return flights


def beyond(cases: tuple[str, ...] = CASES, heated_materials: tuple[str, ...] | None = None, log=None) -> Beyond:
    """Fly the published optima of `cases` in every variant, and heated with every material of
    `heated_materials` (default: all of tetherviz/data/materials.toml) at the published geometry."""
    log = log or (lambda text: None)
    started = time.perf_counter()
    chosen = list(heated_materials or materials())
    published = {case: load_preset(case) for case in cases}
    flights = [f for case, m in published.items() for f in _flights_of(case, m, chosen, log)]
    return Beyond(published, flights, time.perf_counter() - started)


def feasibility(b: Beyond) -> dict[str, dict[str, bool]]:
    """Per case, per column (every variant, then heating with each material): feasible by `FEASIBLE`."""
    return {
        case: {
            **{variant: b.flight(case, variant).feasible for variant in VARIANTS},
            **{f"{HEATED}, {mat}": b.flight(case, HEATED, mat).feasible for mat in b.materials},
        }
        for case in b.cases
    }


def survivors(b: Beyond) -> dict[str, list[str]]:
    """Per case, the materials whose heated flight is feasible (the design survives heating with them)."""
    return {case: [mat for mat in b.materials if b.flight(case, HEATED, mat).feasible] for case in b.cases}


def below_service_limit(b: Beyond) -> dict[str, list[str]]:
    """Per case, the materials whose heated tether peaks below its maximum service temperature (break or not)."""
    return {case: [mat for mat in b.materials if b.flight(case, HEATED, mat).below_service_limit] for case in b.cases}
