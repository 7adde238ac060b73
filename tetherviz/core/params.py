"""The parameters of one maneuver, their validation, and presets (flat TOML files)."""

from __future__ import annotations

import dataclasses
import math
import sys
import tomllib
from dataclasses import dataclass, field, fields

import numpy as np

from . import atmosphere
from .environment import bodies, get_body, get_material, materials
from .errors import LONGEST_NAME, ParameterError, did_you_mean, shown

SPRING_STATES = ("unstretched", "prestretched", "locked")
# The tether models, one choice: a rigid dumbbell (1 rod, no spring); N hinged rods joined to the
# orbiter by the axial spring of the tether's stiffness (flexible); N hinged rods pinned to the
# orbiter with no spring (pinned chain, an idealisation of an inextensible tether).
MODELS = ("rigid", "flexible", "pinned-chain")
# How the atmosphere turns: not at all (the paper's), or with the body's sidereal rate the same way as the
# orbit (prograde) or against it (retrograde); the body's own sense of rotation does not enter the planar model.
ATMOSPHERE_ROTATIONS = ("none", "prograde", "retrograde")
# Aerodynamic heating of the probe and the tether (core.heating), computed after the flight: off (the paper's) or on.
HEATING_MODES = ("off", "on")
# Guidance (core.guidance): none (the paper's unguided maneuver), or the probe jettisons a fraction of its drag area
# once, when an on-board predictor of the remaining flight says that this brings the final orbit to e_t.
GUIDANCE_MODES = ("off", "jettison")
# With heating on: the heat balance runs over the output frames, which resolve the pass to 0.05 % at 4 s
# (tests/test_heating.py); and a tether thinner than the finest fibres has no heat capacity worth the name.
HEATED_MAX_OUTPUT_STEP_S = 5.0
HEATED_MIN_DIAMETER_M = 1e-6
MAX_FRAMES = 200_000  # time-history rows; beyond this a run is a memory hazard, not a maneuver
TIME_LIMIT_FACTOR = 4.0  # a run stops at this many times the start-to-periapsis time at the latest
MAX_SEED = 2**31 - 1  # of a random density profile: any whole number a TOML file and a study table hold
MAX_TEXT_CHARS = 4000  # a name or description longer than this is a mistake (the longest preset's is 700)


def wrap_deg(angle_deg):
    """Angles (float or array) wrapped to (-180, 180] deg, the convention of every alpha."""
    wrapped = 180.0 - np.mod(180.0 - angle_deg, 360.0)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped  # plain floats stay plain (TOML, JSON)


def _rng(lo=None, hi=None, lo_open=False, hi_open=False, unit=""):
    return {"lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open, "unit": unit}


@dataclass(frozen=True)
class Maneuver:
    """Everything that defines one aerobraking maneuver. SI units; names carry them."""

    name: str = "custom"
    description: str = ""
    planet: str = "Mars"
    orbiter_mass_kg: float = field(default=1000.0, metadata=_rng(0, 1e6, lo_open=True, unit="kg"))
    probe_mass_kg: float = field(default=1000.0, metadata=_rng(0, 1e6, lo_open=True, unit="kg"))
    probe_area_m2: float = field(default=560.0, metadata=_rng(0, 1e5, unit="m^2"))
    orbiter_area_m2: float = field(default=0.0, metadata=_rng(0, 1e5, unit="m^2"))
    tether_length_m: float = field(default=19.0e3, metadata=_rng(0, 1e6, lo_open=True, unit="m"))
    tether_diameter_m: float = field(default=1.52e-3, metadata=_rng(0, 0.1, lo_open=True, unit="m"))
    auto_size: bool = False  # size the diameter so that F_max = sigma_u A / safety_factor before flying
    material: str = "graphite"
    rods: int = field(default=1, metadata=_rng(1, 100))
    spring: str = "locked"  # one of SPRING_STATES; "locked" is the rigid model (1 rod) or a pinned chain
    damper: bool = True
    alpha0_deg: float = field(default=0.0, metadata=_rng(-180, 180, lo_open=True, unit="deg"))
    spin_rate_rad_s: float = field(default=1.74e-2, metadata=_rng(-1, 1, unit="rad/s"))
    periapsis_radius_m: float = 3484e3
    v_inf_m_s: float = field(default=0.0, metadata=_rng(0, 1e5, unit="m/s"))  # 0: Hohmann value
    start_before_periapsis_s: float = field(default=250.0, metadata=_rng(1, 1e5, unit="s"))
    target_eccentricity: float = field(default=0.9999, metadata=_rng(0, 1, lo_open=True, hi_open=True))
    # A capture succeeds only into an orbit the planet holds: apoapsis radius at most this; 0: its sphere of influence
    apoapsis_limit_m: float = field(default=0.0, metadata=_rng(0, 1e14, unit="m"))
    clearance_target_m: float = field(default=12.4e3, metadata=_rng(0, 1e6, unit="m"))
    drag_coefficient: float = field(default=2.0, metadata=_rng(0, 10, unit=""))
    atmosphere_rotation: str = "none"  # one of ATMOSPHERE_ROTATIONS; drag acts on the velocity relative to the wind
    # A tabulated atmosphere (core.atmosphere): a shipped table's name or a CSV file; "" is the body's exponential
    atmosphere_table: str = ""
    heating: str = "off"  # one of HEATING_MODES; "on" adds the heat rates, the tether's temperature and "overheat"
    nose_radius_m: float = field(default=1.0, metadata=_rng(0, 100, lo_open=True, unit="m"))  # the probe's, heating
    # Fraction of the free-molecular flow's energy the tether keeps (1: all of it, the upper bound)
    tether_accommodation: float = field(default=1.0, metadata=_rng(0, 1, unit=""))
    # The tether's temperature at the start, and that of its radiative surroundings (it starts in balance with them)
    tether_initial_temperature_K: float = field(default=300.0, metadata=_rng(0, 3000, lo_open=True, unit="K"))
    output_step_s: float = field(default=1.0, metadata=_rng(0.01, 100, unit="s"))
    tolerance: float = field(default=1e-8, metadata=_rng(1e-14, 1e-4))
    # What a dispersion study varies; 1 everywhere is the nominal model.
    density_factor: float = field(default=1.0, metadata=_rng(0.01, 100, unit=""))  # multiplies rho everywhere
    scale_height_factor: float = field(default=1.0, metadata=_rng(0.1, 10, unit=""))  # multiplies H
    # A random profile added to ln rho, correlated in altitude (core.atmosphere): its 1 sigma (0: none), its
    # correlation length (the correlation is e^-1 at it) and the seed that draws it
    density_perturbation: float = field(default=0.0, metadata=_rng(0, 1, unit=""))
    density_perturbation_length_m: float = field(default=8e3, metadata=_rng(1e3, 1e6, unit="m"))
    density_perturbation_seed: int = field(default=0, metadata=_rng(0, MAX_SEED))
    strength_factor: float = field(default=1.0, metadata=_rng(0.01, 10, unit=""))  # actual / nominal sigma_u
    safety_factor: float = field(default=1.0, metadata=_rng(1, 10, unit=""))  # sizing: F_max = sigma_u A / k
    guidance: str = "off"  # one of GUIDANCE_MODES
    # With guidance "jettison": the share of the probe's drag area it drops (0.75: a factor 4 in drag, the default
    # dispersions' density at +-2.6 sigma), and the longest wait between decisions
    jettison_area_fraction: float = field(default=0.75, metadata=_rng(0, 1, lo_open=True, hi_open=True, unit=""))
    guidance_interval_s: float = field(default=5.0, metadata=_rng(0.1, 100, unit="s"))

    def __post_init__(self):
        validate(self)

    # Derived, read-only views ---------------------------------------------------
    @property
    def body(self):
        return get_body(self.planet)

    @property
    def material_data(self):
        return get_material(self.material)

    @property
    def model(self) -> str:
        """One of MODELS, from the rods and the spring."""
        if self.spring != "locked":
            return "flexible"
        return "rigid" if self.rods == 1 else "pinned-chain"

    @property
    def effective_v_inf_m_s(self) -> float:
        """The hyperbolic excess speed flown: `v_inf_m_s`, or the Hohmann value from Earth when that is 0."""
        return self.v_inf_m_s if self.v_inf_m_s > 0 else self.body.hohmann_v_inf_m_s

    @property
    def effective_apoapsis_limit_m(self) -> float:
        """The largest apoapsis radius of a success: `apoapsis_limit_m`, or the body's sphere of influence when 0."""
        return self.apoapsis_limit_m if self.apoapsis_limit_m > 0 else self.body.sphere_of_influence_m

    @property
    def atmosphere_rate_rad_s(self) -> float:
        """The atmosphere's angular velocity about +z, the sense of every orbit flown (the hyperbola of
        `kepler.hyperbola_state` turns counter-clockwise): +Omega prograde, -Omega retrograde, 0 for none."""
        rate = self.body.rotation_rate_rad_s
        return {"none": 0.0, "prograde": rate, "retrograde": -rate}[self.atmosphere_rotation]

    @property
    def tether_area_m2(self) -> float:
        return math.pi * self.tether_diameter_m**2 / 4.0

    @property
    def tether_mass_kg(self) -> float:
        return self.material_data.density_kg_m3 * self.tether_area_m2 * self.tether_length_m

    @property
    def breaking_load_N(self) -> float:
        """sigma_u A with the material's actual strength (nominal times `strength_factor`)."""
        return self.strength_factor * self.material_data.ultimate_strength_Pa * self.tether_area_m2

    @property
    def atmosphere(self):
        """The body's atmosphere with this maneuver's density and scale-height factors applied."""
        nominal = self.body.atmosphere
        if self.density_factor == 1.0 and self.scale_height_factor == 1.0:
            return nominal
        return dataclasses.replace(
            nominal,
            density_ref_kg_m3=self.density_factor * nominal.density_ref_kg_m3,
            scale_height_m=self.scale_height_factor * nominal.scale_height_m,
        )

    def replace(self, **changes) -> Maneuver:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


FIELDS = {f.name: f for f in fields(Maneuver)}

# What a preset file must name itself (or inherit with `extends = "other-preset"`): the fields whose
# defaults above describe one particular maneuver at Mars, not a neutral choice.
REQUIRED_FIELDS = (
    "planet",
    "orbiter_mass_kg",
    "probe_mass_kg",
    "probe_area_m2",
    "tether_length_m",
    "tether_diameter_m",
    "alpha0_deg",
    "spin_rate_rad_s",
    "periapsis_radius_m",
    "clearance_target_m",
)


def field_rows() -> list[dict]:
    """Every field as {name, unit, default, allowed}: what `tetherviz fields` prints."""
    rows = []
    for f in fields(Maneuver):
        meta = f.metadata
        unit = meta.get("unit", "") if meta else ""
        if meta:
            allowed = _describe_range({**meta, "unit": ""})
        elif f.name == "planet":
            allowed = "one of " + ", ".join(bodies())
        elif f.name == "material":
            allowed = "one of " + ", ".join(materials())
        elif f.name == "spring":
            allowed = "one of " + ", ".join(SPRING_STATES)
        elif f.name == "atmosphere_rotation":
            allowed = "one of " + ", ".join(ATMOSPHERE_ROTATIONS) + " (co-rotating at the planet's sidereal rate)"
        elif f.name == "atmosphere_table":
            allowed = f'"" (the exponential) or {atmosphere.FORM}; shipped: {", ".join(atmosphere.shipped_tables())}'
        elif f.name == "heating":
            allowed = (
                "one of "
                + ", ".join(HEATING_MODES)
                + f" (probe and tether heating, the outcome overheat; on needs output_step_s <= {HEATED_MAX_OUTPUT_STEP_S:g} s)"
            )
        elif f.name == "guidance":
            allowed = (
                "one of "
                + ", ".join(GUIDANCE_MODES)
                + " (jettison: the probe drops jettison_area_fraction of its drag area once, when its predictor says so)"
            )
        elif f.name == "periapsis_radius_m":
            unit, allowed = "m", "(planet radius, 20 planet radii]"
        elif f.type in ("bool", bool):
            allowed = "true or false"
        else:
            allowed = "text"
        if f.name == "v_inf_m_s":
            allowed += " (0: the Hohmann value from Earth)"
        if f.name == "apoapsis_limit_m":
            allowed += " (0: the planet's sphere of influence)"
        default = "required" if f.name in REQUIRED_FIELDS else _default_text(f.default)
        rows.append({"name": f.name, "unit": unit, "default": default, "allowed": allowed})
    return rows


def _default_text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return f"{value:g}"


def _describe_range(meta) -> str:
    lo = "(" if meta["lo_open"] else "["
    hi = ")" if meta["hi_open"] else "]"
    unit = f" {meta['unit']}" if meta["unit"] else ""
    return f"{lo}{meta['lo']:g}, {meta['hi']:g}{hi}{unit}"


def _finite(value) -> bool:
    """Whether a number is finite; a whole number always is, however many digits (no float conversion)."""
    return isinstance(value, int) or math.isfinite(value)


def _check_number(name: str, value, meta):
    lo, hi = meta["lo"], meta["hi"]
    bad = not _finite(value)
    bad = bad or value < lo or (meta["lo_open"] and value == lo)
    bad = bad or value > hi or (meta["hi_open"] and value == hi)
    if bad:
        allowed = _describe_range({**meta, "unit": ""})
        raise ParameterError(
            name,
            f"{shown(value)} is outside the allowed range {_describe_range(meta)}",
            allowed=allowed,
            unit=meta["unit"],
        )


def validate(m: Maneuver) -> None:
    """Raise ParameterError naming the first bad field and what is allowed."""
    for f in fields(m):
        value = getattr(m, f.name)
        if f.type in ("float", float):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f.name, f"expected a number, got {shown(value)}")
        elif f.type in ("int", int):
            if (
                isinstance(value, bool)
                or not isinstance(value, int)
                and not (isinstance(value, float) and value.is_integer())
            ):
                raise ParameterError(f.name, f"expected a whole number, got {shown(value)}")
            object.__setattr__(m, f.name, int(value))
        elif f.type in ("bool", bool):
            if not isinstance(value, bool):
                raise ParameterError(f.name, f"expected true or false, got {shown(value)}")
        elif f.type in ("str", str) and not isinstance(value, str):
            raise ParameterError(f.name, f"expected text, got {shown(value)}")
        elif f.name in ("name", "description") and len(value) > MAX_TEXT_CHARS:
            raise ParameterError(f.name, f"{len(value)} characters of text; at most {MAX_TEXT_CHARS} are allowed")
        if f.metadata:
            _check_number(f.name, getattr(m, f.name), f.metadata)  # whole numbers stay whole in the message
    canonical = {b.lower(): b for b in bodies()}
    if m.planet.lower() not in canonical:
        allowed = ", ".join(bodies())
        raise ParameterError("planet", f"unknown body {shown(m.planet)}; allowed: {allowed}", allowed=allowed)
    object.__setattr__(m, "planet", canonical[m.planet.lower()])  # "mars" is Mars, and is echoed so
    if m.material.lower() not in materials():
        allowed = ", ".join(materials())
        raise ParameterError("material", f"unknown material {shown(m.material)}; allowed: {allowed}", allowed=allowed)
    if m.spring not in SPRING_STATES:
        allowed = ", ".join(SPRING_STATES)
        raise ParameterError("spring", f"{shown(m.spring)} is not one of {allowed}", allowed=allowed)
    if m.atmosphere_rotation not in ATMOSPHERE_ROTATIONS:
        allowed = ", ".join(ATMOSPHERE_ROTATIONS)
        raise ParameterError(
            "atmosphere_rotation", f"{shown(m.atmosphere_rotation)} is not one of {allowed}", allowed=allowed
        )
    if m.heating not in HEATING_MODES:
        allowed = ", ".join(HEATING_MODES)
        raise ParameterError("heating", f"{shown(m.heating)} is not one of {allowed}", allowed=allowed)
    if m.heating == "on":
        _check_heated(m)
    if m.atmosphere_table:
        atmosphere.read_table(m.atmosphere_table)
    if m.guidance not in GUIDANCE_MODES:
        allowed = ", ".join(GUIDANCE_MODES)
        raise ParameterError("guidance", f"{shown(m.guidance)} is not one of {allowed}", allowed=allowed)
    body = get_body(m.planet)
    if m.v_inf_m_s == 0 and body.hohmann_v_inf_m_s is None:
        raise ParameterError(
            "v_inf_m_s", f"{body.name} has no Hohmann excess speed from Earth: set v_inf_m_s in (0, 1e5] m/s"
        )
    frames = TIME_LIMIT_FACTOR * m.start_before_periapsis_s / m.output_step_s
    if frames > MAX_FRAMES:
        shortest = TIME_LIMIT_FACTOR * m.start_before_periapsis_s / MAX_FRAMES
        raise ParameterError(
            "output_step_s",
            f"{m.output_step_s:g} s gives up to {frames:.0f} frames (at most {MAX_FRAMES}); use at least {shortest:.3g} s",
        )
    lo, hi = body.radius_m, 20.0 * body.radius_m
    if not (_finite(m.periapsis_radius_m) and lo < m.periapsis_radius_m <= hi):
        raise ParameterError(
            "periapsis_radius_m",
            f"{shown(m.periapsis_radius_m)} m is outside the allowed range ({lo:.0f}, {hi:.0f}] m "
            f"(above the surface of {body.name}, radius {lo / 1e3:.1f} km)",
            allowed=f"({lo:.0f}, {hi:.0f}]",
            unit="m",
        )


def _check_heated(m: Maneuver) -> None:
    """What heating on asks of the other fields: frames fine enough for the heat balance, a tether with mass."""
    if m.output_step_s > HEATED_MAX_OUTPUT_STEP_S:
        raise ParameterError(
            "output_step_s",
            f"{m.output_step_s:g} s is too coarse with heating on (the tether's heat balance runs over the output "
            f"frames); allowed: (0.01, {HEATED_MAX_OUTPUT_STEP_S:g}] s",
            allowed=f"(0.01, {HEATED_MAX_OUTPUT_STEP_S:g}]",
            unit="s",
        )
    if m.tether_diameter_m < HEATED_MIN_DIAMETER_M:
        raise ParameterError(
            "tether_diameter_m",
            f"{m.tether_diameter_m:g} m is thinner than any fibre, too thin for the heat balance with heating on; "
            f"allowed: [{HEATED_MIN_DIAMETER_M:g}, 0.1] m",
            allowed=f"[{HEATED_MIN_DIAMETER_M:g}, 0.1]",
            unit="m",
        )


def _refused(name: str, message: str) -> ParameterError:
    """`message` about field `name` followed by what the field allows, as `tetherviz fields` says it."""
    row = next(r for r in field_rows() if r["name"] == name)
    allowed = f"{row['allowed']} {row['unit']}".strip()
    return ParameterError(name, f"{message} {allowed}", allowed=row["allowed"], unit=row["unit"])


def unreadable_number(name: str) -> ParameterError:
    """A whole number with more digits than Python reads from text, given for field `name`."""
    return _refused(
        name, f"a whole number of more than {sys.get_int_max_str_digits()} digits is outside the allowed range"
    )


def nested_too_deeply(name: str, text: str) -> ParameterError:
    """A value (`text`) of arrays or tables nested deeper than Python parses, given for field `name`."""
    return _refused(name, f"{shown(text)} is nested too deeply; allowed:")


def _parse_value(name: str, text: str):
    """A --set value: TOML syntax when it parses (numbers, true/false, "text"), else text."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:  # brackets nested thousands deep
        raise nested_too_deeply(name, text) from None
    except ValueError:  # Python reads at most 4300 digits of a whole number from text
        raise unreadable_number(name) from None


def with_model(maneuver: Maneuver, model: str, rods: int | None = None) -> Maneuver:
    """The maneuver flown with `model` (one of MODELS): rigid is 1 rod with the spring locked; the
    flexible model keeps its spring start ("unstretched" when it was locked); a pinned chain locks
    the spring. `rods` defaults to the maneuver's own when it has several, else 3."""
    if model == "rigid":
        return maneuver.replace(rods=1, spring="locked")
    if model not in MODELS:
        raise ParameterError("model", f"{model!r} is not one of {', '.join(MODELS)}")
    rods = rods if rods is not None else (maneuver.rods if maneuver.rods > 1 else 3)
    if model == "pinned-chain":
        if rods < 2:
            raise ParameterError("rods", f"a pinned chain has 2 to 100 rods, got {rods}")
        return maneuver.replace(rods=rods, spring="locked")
    spring = maneuver.spring if maneuver.spring != "locked" else "unstretched"
    return maneuver.replace(rods=rods, spring=spring)


def with_rods(maneuver: Maneuver, rods: int) -> Maneuver:
    """`rods` rods under the maneuver's model; more than one rod on the rigid model is the flexible model."""
    if maneuver.model == "rigid" and rods > 1:
        return with_model(maneuver, "flexible", rods)
    return maneuver.replace(rods=rods)


def apply_overrides(m: Maneuver, assignments: list[str]) -> Maneuver:
    """The maneuver with KEY=VALUE assignments applied; setting `rods` without `spring` keeps the model
    (more rods on a rigid maneuver are the flexible model, never a pinned chain by accident)."""
    changes = {}
    for item in assignments:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep:
            raise ParameterError(_name(key) or "--set", "expected KEY=VALUE")
        if key not in FIELDS:
            raise unknown_parameter(key)
        changes[key] = _parse_value(key, text.strip())
    rods = changes.pop("rods", None) if "spring" not in changes else None
    changed = from_dict({**m.to_dict(), **changes})
    if rods is None:
        return changed
    from_dict({**changed.to_dict(), "rods": rods})  # the value checked as the field, with its range
    return with_rods(changed, int(rods))


def _name(key: str) -> str:
    """A key as an error names it: quoted and shortened when it is too long to be a field's."""
    return key if len(key) <= LONGEST_NAME else shown(key)


def unknown_parameter(key: str) -> ParameterError:
    return ParameterError(_name(key), f"unknown parameter{did_you_mean(key, FIELDS)}; allowed: {', '.join(FIELDS)}")


def from_dict(data: dict) -> Maneuver:
    unknown = [k for k in data if k not in FIELDS]
    if unknown:
        raise unknown_parameter(str(unknown[0]))
    values = dict(data)
    for key, value in values.items():
        # TOML integers where floats are meant (e.g. probe_area_m2 = 560) are fine; one too large for a
        # float stays whole, for validation to refuse with the field's range.
        if FIELDS[key].type in ("float", float) and isinstance(value, int) and not isinstance(value, bool):
            values[key] = float(value) if value.bit_length() <= 1023 else value
    return Maneuver(**values)
