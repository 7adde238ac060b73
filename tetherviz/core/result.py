"""What one maneuver gives: its time history, its summary, its outcome, and their text.

The result object is the single source of truth for everything downstream: the explorer's
scene and plots, recordings, CSV/JSON export and studies. Nothing downstream recomputes physics.
"""

from __future__ import annotations

import csv
import importlib
import io
import json
import threading
from collections.abc import Callable
from dataclasses import asdict, dataclass
from decimal import Decimal

import numpy as np

from .._version import __version__
from .errors import TetherVizError
from .kepler import OrbitElements
from .params import Maneuver

# Outcomes, in their order of precedence (a run that hits the surface is an impact, whatever else).
# "overheat" (the tether above its material's service temperature) arises only with heating on.
OUTCOMES = ("surface impact", "break", "overheat", "compression", "captured", "escape")
BREAK_TOLERANCE = 1e-3  # F_max may exceed sigma_u A by this fraction: a tether sized to its load is intact
# T_min may fall below zero by this fraction of sigma_u A: a design trimmed to the edge (T_min = 0) is taut
COMPRESSION_TOLERANCE = 1e-4


def in_compression(min_tension_N: float, breaking_load_N: float) -> bool:
    """Whether the tether is pushed, not pulled, beyond the rounding of a design at the edge."""
    return min_tension_N < -COMPRESSION_TOLERANCE * breaking_load_N


def apoapsis_within(apoapsis_radius_m: float | None, apoapsis_limit_m: float) -> bool:
    """Whether an orbit's apoapsis (None: not bound) is within the limit, so that the planet holds the orbit."""
    return apoapsis_radius_m is not None and bool(apoapsis_radius_m <= apoapsis_limit_m)


def is_success(outcome: str, apoapsis_within_limit: bool | None) -> bool:
    """Success, the one definition: captured intact (no break, overheat, compression or impact) into an orbit the
    planet holds (apoapsis within the limit, by default the sphere of influence)."""
    return outcome == "captured" and bool(apoapsis_within_limit)


@dataclass
class History:
    """Time history of a maneuver, one row per output time. SI units; planar (x, y)."""

    time_s: np.ndarray
    states: np.ndarray  # generalised coordinates, then their rates (`dynamics.initial_state` lays them out)
    cm_position_m: np.ndarray
    cm_velocity_m_s: np.ndarray
    probe_position_m: np.ndarray
    orbiter_position_m: np.ndarray
    joint_positions_m: np.ndarray  # (frames, rods + 1, 2): probe end of rod 1 .. end of rod N
    tension_at_orbiter_N: np.ndarray
    normal_at_orbiter_N: np.ndarray
    tension_at_probe_N: np.ndarray
    normal_at_probe_N: np.ndarray
    hinge_tension_N: np.ndarray  # (frames, rods - 1)
    hinge_normal_N: np.ndarray
    tension_profile_N: np.ndarray  # (frames, stations) tension along the tether, probe -> orbiter
    station_arclength_m: np.ndarray
    force_on_orbiter_N: np.ndarray  # vector force of the tether on the orbiter
    force_on_probe_N: np.ndarray
    drag_on_orbiter_N: np.ndarray
    drag_on_probe_N: np.ndarray
    rod_angles_deg: np.ndarray  # (frames, rods) alpha_i from the local vertical through the CM
    tether_angle_deg: np.ndarray  # alpha of the chord probe -> orbiter
    altitude_orbiter_m: np.ndarray
    altitude_probe_m: np.ndarray
    altitude_cm_m: np.ndarray
    density_at_probe_kg_m3: np.ndarray
    dynamic_pressure_at_probe_Pa: np.ndarray
    deceleration_orbiter_g: np.ndarray
    deceleration_probe_g: np.ndarray
    spring_stretch_m: np.ndarray
    eccentricity: np.ndarray  # osculating eccentricity of the centre of mass
    # (frames, points) at the heat balance's points (core.heating.point_arclength_m); (frames, 0) with heating off
    tether_temperature_K: np.ndarray
    probe_area_m2: np.ndarray  # the probe's drag area as flown (less after a jettison, core.guidance)

    @property
    def frames(self) -> int:
        return len(self.time_s)

    def rod_angle_spread_deg(self) -> np.ndarray:
        """Per frame, the spread of the rod angles (deg): how far the tether is from straight."""
        return np.ptp(np.degrees(np.unwrap(np.radians(self.rod_angles_deg), axis=1)), axis=1)

    def series(self) -> dict[str, np.ndarray]:
        """Every per-frame quantity as named 1-D columns (for plots and CSV)."""
        out = {}
        for name, value in vars(self).items():
            if name in (
                "states",
                "station_arclength_m",
                "joint_positions_m",
                "tension_profile_N",
                "tether_temperature_K",
            ):
                continue
            if value.ndim == 1:
                out[name] = value
            elif name.startswith(("rod_angles", "hinge_")):
                for i in range(value.shape[1]):
                    out[f"{name}_{i + 1}"] = value[:, i]
            else:  # planar vectors
                out[f"{name}_x"], out[f"{name}_y"] = value[:, 0], value[:, 1]
        rods = self.rod_temperature_K
        for i in range(rods.shape[1]):
            out[f"rod_temperature_K_{i + 1}"] = rods[:, i]
        return out

    @property
    def rod_temperature_K(self) -> np.ndarray:
        """(frames, rods) the hottest point of every rod; (frames, 0) with heating off."""
        temperature = self.tether_temperature_K
        rods = self.rod_angles_deg.shape[1]
        if temperature.shape[1] == 0:
            return temperature
        return temperature.reshape(len(temperature), rods, -1).max(axis=2)


# Summary fields as earlier versions named them, for reading their recordings
RENAMED_SUMMARY_FIELDS = {"diameter_m": "tether_diameter_m", "spring_start": "spring"}


@dataclass
class Summary:
    """Derived quantities of a maneuver (docs/model.md: outcomes, peaks, sizing, propellant)."""

    outcome: str
    captured: bool
    e_final: float
    apoapsis_radius_m: float | None
    final_periapsis_radius_m: float
    clearance_m: float
    alpha_min_deg: float
    time_of_closest_approach_s: float
    min_probe_altitude_m: float
    max_tension_N: float
    max_tension_before_closest_approach_N: float  # F_max is the larger of these two peaks
    max_tension_after_closest_approach_N: float
    min_tension_N: float
    breaking_load_N: float
    tension_margin: float  # breaking load / F_max
    spin_tension_before_N: float
    spin_tension_after_N: float
    peak_dynamic_pressure_Pa: float
    peak_deceleration_probe_g: float
    peak_deceleration_orbiter_g: float
    max_normal_at_orbiter_N: float
    max_normal_at_probe_N: float
    max_rod_angle_spread_deg: float
    tether_mass_kg: float
    tether_diameter_m: float
    delta_v_m_s: float
    propellant_mass_kg: float
    min_tension_ignores_first_s: float
    model: str
    rods: int
    spring: str
    duration_s: float
    frames: int
    quadrature_points: int
    compute_time_s: float
    message: str = ""
    spring_time_constant_s: float = float("nan")  # sqrt(m_red / K_s), 0 when locked; nan in older recordings
    apoapsis_limit_m: float = float("nan")  # the largest apoapsis of a success; nan in older recordings
    apoapsis_within_limit: bool | None = None  # None in older recordings: their success is unknown
    # Heating (core.heating): None with heating off and in older recordings
    peak_probe_heat_rate_W_m2: float | None = None  # Sutton-Graves, at the stagnation point
    probe_heat_load_J_m2: float | None = None
    peak_tether_temperature_K: float | None = None
    peak_tether_temperature_at_m: float | None = None  # along the tether from the probe
    peak_tether_temperature_time_s: float | None = None
    tether_service_temperature_K: float | None = None  # the material's maximum service temperature
    # Guidance (core.guidance): None unguided and in older recordings; jettison_time_s None when it never jettisoned
    jettison_time_s: float | None = None
    probe_area_before_m2: float | None = None
    probe_area_after_m2: float | None = None  # the probe's drag area at the end of the flight
    estimated_density_factor: float | None = None  # the guidance's flown / nominal density, at its last reading
    guidance_predictions: int | None = None  # flights of the remainder the predictor flew

    @property
    def heated(self) -> bool:
        """Whether the flight was flown with heating on."""
        return self.peak_tether_temperature_K is not None

    @property
    def guided(self) -> bool:
        """Whether the flight was flown with guidance."""
        return self.guidance_predictions is not None

    @property
    def success(self) -> bool:
        return is_success(self.outcome, self.apoapsis_within_limit)

    @property
    def compressed(self) -> bool:
        return in_compression(self.min_tension_N, self.breaking_load_N)

    def as_dict(self) -> dict:
        return asdict(self)


HEATING_FIELDS = (  # the Summary's fields that only a flight with heating on fills
    "peak_probe_heat_rate_W_m2",
    "probe_heat_load_J_m2",
    "peak_tether_temperature_K",
    "peak_tether_temperature_at_m",
    "peak_tether_temperature_time_s",
    "tether_service_temperature_K",
)


# Views of a result that front ends provide, as "module:function". The package facade fills this in,
# so the core names no front end, and `result.show()` loads one only when asked.
RESULT_VIEWS: dict[str, str] = {}


def _view(name: str):
    target = RESULT_VIEWS.get(name)
    if target is None:
        raise TetherVizError(f"result.{name}() needs tetherviz's front ends: `import tetherviz` first")
    module, _, function = target.partition(":")
    return getattr(importlib.import_module(module), function)


@dataclass(init=False)
class ManeuverResult:
    """A flown maneuver: its history, summary and final orbit. `history` may be given as a function that recovers
    it: it is then recovered once, on first use, so a flight only summarised (a trim, a study) never pays for it."""

    maneuver: Maneuver
    summary: Summary
    final_orbit: OrbitElements
    software_version: str
    extras: dict

    def __init__(
        self,
        maneuver: Maneuver,
        history: History | Callable[[], History],
        summary: Summary,
        final_orbit: OrbitElements,
        software_version: str = __version__,
        extras: dict | None = None,
    ):
        self.maneuver, self.summary, self.final_orbit = maneuver, summary, final_orbit
        self.software_version, self.extras = software_version, {} if extras is None else extras
        self._history = history
        self._recovering = threading.Lock()  # two threads reading it at once recover it once

    @property
    def history(self) -> History:
        with self._recovering:
            if not isinstance(self._history, History):
                self._history = self._history()
            return self._history

    def __getstate__(self) -> dict:
        """Pickled with its history recovered (a recovering function holds the flight's kernels' system)."""
        return {**vars(self), "_history": self.history, "_recovering": None}

    def __setstate__(self, state: dict) -> None:
        vars(self).update(state, _recovering=threading.Lock())

    @property
    def outcome(self) -> str:
        return self.summary.outcome

    def summary_json(self) -> str:
        return json.dumps(self.summary.as_dict(), indent=2)

    def show(self, **options):
        """The explorer's scene of this maneuver, playing inline in a notebook (`tetherviz.notebook.show`)."""
        return _view("show")(self, **options)

    def plot(self, **options):
        """Tension, normal force, rod angles and altitude against time, a matplotlib figure (`tetherviz.notebook.plot`)."""
        return _view("plot")(self, **options)

    def to_csv(self) -> str:
        series = self.history.series()
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(series.keys())
        writer.writerows(zip(*(np.asarray(v).tolist() for v in series.values()), strict=False))
        return buffer.getvalue()


def _km(metres: float, decimals: int = 2) -> str:
    return f"{metres / 1e3:,.{decimals}f} km"


def model_label(summary: Summary) -> str:
    """The model of a flown maneuver in words (see `describe_model`)."""
    return describe_model(summary.model, summary.rods, summary.spring)


def describe_model(model: str, rods: int, spring: str) -> str:
    """The model in words: rigid; flexible, 3 rods, spring unstretched; pinned chain, 3 rods, no spring."""
    if model == "rigid":
        return "rigid"
    if model == "pinned-chain":
        return f"pinned chain, {rods_text(rods)}, no spring"
    return f"flexible, {rods_text(rods)}, spring {spring}"


def rods_text(rods: int) -> str:
    return f"{rods} rod" if rods == 1 else f"{rods} rods"


# Why a maneuver did not capture intact, and the first thing to try, said beside the outcome.
WHAT_TO_CHANGE = {
    "escape": "too little drag: trim alpha0 or lower the periapsis",
    "break": "make the tether thicker (size it to its peak tension)",
    "compression": "trim alpha0 (or spin faster, which also moves e_f)",
    "surface impact": "raise the periapsis",
    "overheat": "raise the periapsis or choose a material with a higher service temperature",
}


def _what_to_change(summary: Summary) -> str:
    hints = [WHAT_TO_CHANGE[summary.outcome]] if summary.outcome in WHAT_TO_CHANGE else []
    if summary.outcome in ("break", "overheat", "compression") and not summary.captured:
        hints.append(WHAT_TO_CHANGE["escape"])
    return f"; to fix: {' and '.join(hints)}" if hints else ""


def summary_rows(result: ManeuverResult) -> list[tuple[str, str]]:
    """(label, value) pairs that describe a result: one wording for the CLI, explorer and recording."""
    s, m = result.summary, result.maneuver
    load = s.max_tension_N / s.breaking_load_N
    apoapsis = ""
    if s.apoapsis_radius_m:
        altitude = s.apoapsis_radius_m - m.body.radius_m
        far = "; a long, barely bound orbit" if altitude > 100 * m.body.radius_m else ""
        if s.apoapsis_within_limit is False:  # None: a recording older than the limit
            limit = "the sphere of influence" if m.apoapsis_limit_m == 0 else "apoapsis_limit_m"
            far = f"; beyond {limit} ({_km(s.apoapsis_limit_m, 0)} from the centre): not a success"
        apoapsis = f", apoapsis altitude {_km(altitude, 0)}{far}"
    slack = "   SLACK: the tether is in compression" if s.compressed else ""
    strength = "   above the breaking load: the tether would fail" if load > 1.0 + BREAK_TOLERANCE else ""
    orbit = (
        ""
        if s.outcome in ("captured", "escape", "surface impact")
        else (f" (the orbit itself is {'captured' if s.captured else 'not captured'})")
    )
    final_orbit = (
        "none: the flight ended at the surface"
        if s.outcome == "surface impact"
        else f"{s.e_final:.7f}   (target {m.target_eccentricity}){apoapsis}"
    )
    clearance_decimals = 3 if abs(s.clearance_m - m.clearance_target_m) < 10.0 else 2  # show the difference
    # What each outcome means, said beside it in plain words.
    meanings = {
        "captured": "captured: the planet's gravity keeps it in orbit (e_f < 1)",
        "escape": "escape: not captured, it flies away from the planet (e_f >= 1)",
        "break": "break: the tension goes above the breaking load, so this tether would fail",
        "overheat": "overheat: the tether gets hotter than its material can stand, so it would fail",
        "compression": "compression: the tether is pushed, not pulled, so it would go slack",
        "surface impact": "surface impact: part of the tether reached the ground",
    }
    meaning = meanings.get(s.outcome, s.outcome)
    return [
        ("outcome", meaning + orbit + _what_to_change(s) + (f"  ({s.message})" if s.message else "")),
        ("final e_f", final_orbit),
        (
            "F_max",
            f"{s.max_tension_N / 1e3:.3f} kN   vs breaking load {s.breaking_load_N / 1e3:.3f} kN"
            f"  ({100 * load:.1f} %){strength}",
        ),
        ("T_min", f"{s.min_tension_N / 1e3:.3f} kN{slack}"),
        (
            "clearance",
            f"{_km(s.clearance_m, clearance_decimals)}   (target {_km(m.clearance_target_m, clearance_decimals)})",
        ),
        ("alpha_min", f"{s.alpha_min_deg:.2f} deg at closest approach"),
        (
            "min probe altitude",
            f"{_km(s.min_probe_altitude_m)}, peak dynamic pressure {s.peak_dynamic_pressure_Pa:.2f} Pa",
        ),
        (
            "tether",
            f"{m.tether_length_m / 1e3:.2f} km x {m.tether_diameter_m * 1e3:.3f} mm {m.material}: "
            f"{s.tether_mass_kg:.1f} kg   vs propellant {s.propellant_mass_kg:.0f} kg "
            f"(dV {s.delta_v_m_s / 1e3:.3f} km/s)",
        ),
        *_heating_rows(s, m),
        *_guidance_rows(s),
        ("simulated", f"{s.duration_s:.1f} s in {s.frames} frames, computed in {1e3 * s.compute_time_s:.0f} ms"),
    ]


def _heating_rows(s: Summary, m: Maneuver) -> list[tuple[str, str]]:
    """The heating's rows, with heating on: the probe's heat rate and load, the tether's hottest point."""
    rate, load, where = s.peak_probe_heat_rate_W_m2, s.probe_heat_load_J_m2, s.peak_tether_temperature_at_m
    peak, limit = s.peak_tether_temperature_K, s.tether_service_temperature_K
    if rate is None or load is None or where is None or peak is None or limit is None:
        return []
    hot = "   above its service limit: the tether would fail" if peak > limit else ""
    return [
        (
            "probe heating",
            f"peak {rate / 1e4:.3g} W/cm^2, heat load {load / 1e4:.3g} J/cm^2 (nose radius {m.nose_radius_m:g} m)",
        ),
        (
            "tether temperature",
            f"peak {peak:.0f} K at {_km(where)} from the probe, "
            f"t = {s.peak_tether_temperature_time_s:.1f} s   vs {m.material} service limit {limit:.0f} K{hot}",
        ),
    ]


def _guidance_rows(s: Summary) -> list[tuple[str, str]]:
    """The guidance's row, when guided: the jettison (or none), the density it estimated, its predictions."""
    if s.guidance_predictions is None or s.probe_area_before_m2 is None or s.probe_area_after_m2 is None:
        return []
    estimate = s.estimated_density_factor
    read = "no drag sensed" if estimate is None else f"density estimated at {estimate:.3g} x nominal"
    if s.jettison_time_s is None:
        done = f"no jettison (probe area {s.probe_area_before_m2:g} m^2 throughout)"
    else:
        done = (
            f"jettisoned at t = {s.jettison_time_s:.1f} s: probe area {s.probe_area_before_m2:g} -> "
            f"{s.probe_area_after_m2:g} m^2"
        )
    return [("guidance", f"{done}; {read}, {s.guidance_predictions} predictions")]


def within_diameter_rounding(diameter_m: float, load_fraction: float) -> bool:
    """Whether a tether at `load_fraction` of its breaking load would carry it with its diameter as
    written (shortest decimal) rounded up by half a unit of its last digit: sigma_u A grows as d^2."""
    half_unit = 0.5 * 10.0 ** int(Decimal(repr(diameter_m)).as_tuple().exponent)  # finite: a whole exponent
    return load_fraction <= (1.0 + half_unit / diameter_m) ** 2


def summary_notes(result: ManeuverResult) -> list[str]:
    """Caveats a reader of the numbers must see."""
    m = result.maneuver
    notes = []
    s = result.summary
    if s.outcome == "break":
        load = s.max_tension_N / s.breaking_load_N
        rounded = (
            "a published diameter is rounded, so a published design can sit just above its breaking load, and "
            if within_diameter_rounding(m.tether_diameter_m, load)
            else ""
        )
        notes.append(
            f"F_max is {100 * load:.1f} % of the breaking load: at this load the tether would fail. The flight "
            f"is still shown to the end; {rounded}sizing the tether (Auto-size) gives the diameter that carries it"
        )
    if s.heated:
        notes.append(
            f"heating: the tether's is free-molecular with accommodation {m.tether_accommodation:g}, an upper bound "
            "(the flow near the probe's depth is transitional, which heats less); the probe's is Sutton-Graves "
            "convective heating at its stagnation point only; neither acts on the motion"
        )
    if not m.body.atmosphere.calibrated:
        notes.append(f"the {m.planet} atmosphere is an illustrative exponential fit, not calibrated")
    if m.atmosphere_rotation != "none":
        wind = abs(m.atmosphere_rate_rad_s) * m.periapsis_radius_m
        notes.append(
            f"the atmosphere turns {m.atmosphere_rotation} with {m.planet}'s sidereal rate ({wind / 1e3:.2f} km/s at "
            "periapsis): the drag acts on the relative wind; the published optima assume it at rest"
        )
    return notes


def summary_title(result: ManeuverResult) -> str:
    return f"{result.maneuver.name}: {result.maneuver.planet}, model: {model_label(result.summary)}"


def format_summary(result: ManeuverResult) -> str:
    width = max(len(label) for label, _ in summary_rows(result))
    lines = [summary_title(result)]
    lines += [f"  {label.ljust(width)} {value}" for label, value in summary_rows(result)]
    lines += [f"  note: {note}" for note in summary_notes(result)]
    return "\n".join(lines)
