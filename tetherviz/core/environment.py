"""Planets, their exponential atmospheres and tether materials, loaded from the data files."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cache
from importlib import resources

from .errors import ParameterError

G0 = 9.80665  # standard gravity, m/s^2 (propellant and deceleration in g)
MU_SUN = 1.32712440018e20  # m^3/s^2, for Hohmann excess speeds and the planets' spheres of influence
SPHERE_OF_INFLUENCE_EXPONENT = 0.4  # r_SOI = a (m / M)^(2/5) (Laplace)
SECONDS_PER_HOUR = 3600.0
MOLAR_GAS_CONSTANT = 8.314462618  # J/(mol K), CODATA 2018 (exact in the SI)


@dataclass(frozen=True)
class Atmosphere:
    """Exponential atmosphere: rho(r) = density_ref * exp(-(r - radius_ref) / H)."""

    scale_height_m: float
    density_ref_kg_m3: float
    radius_ref_m: float
    source: str  # "calibrated" (to the published rigid optima) or "illustrative"

    def density(self, radius_m):
        return self.density_ref_kg_m3 * math.exp(-(radius_m - self.radius_ref_m) / self.scale_height_m)

    def radius_at_density(self, density_kg_m3: float) -> float:
        return self.radius_ref_m - self.scale_height_m * math.log(density_kg_m3 / self.density_ref_kg_m3)

    @property
    def calibrated(self) -> bool:
        return self.source == "calibrated"


@dataclass(frozen=True)
class Body:
    name: str
    radius_m: float
    mu_m3_s2: float
    atmosphere: Atmosphere
    semi_major_axis_m: float  # of its orbit about its primary
    primary_mu_m3_s2: float  # the Sun's, or the planet's a moon orbits
    sidereal_rotation_period_h: float  # negative for a body turning retrograde (Venus, Uranus)
    sutton_graves_k: float  # kg^0.5/m: the probe's stagnation-point heat rate k sqrt(rho / R_n) v^3, W/m^2
    mean_molar_mass_g_mol: float  # of the atmosphere's gas
    heat_capacity_ratio: float  # gamma = cp / cv of the atmosphere's gas
    hohmann_v_inf_m_s: float | None = None

    @property
    def rotation_rate_rad_s(self) -> float:
        """The body's sidereal spin rate, 2 pi / |period|, whichever way it turns."""
        return 2.0 * math.pi / (abs(self.sidereal_rotation_period_h) * SECONDS_PER_HOUR)

    @property
    def gas_constant_J_kg_K(self) -> float:
        """The atmosphere's specific gas constant R = R_molar / M."""
        return MOLAR_GAS_CONSTANT / (self.mean_molar_mass_g_mol * 1e-3)

    @property
    def sphere_of_influence_m(self) -> float:
        """r_SOI = a (m / M)^(2/5): beyond it the primary's pull dominates, so no orbit of this body reaches past it."""
        return self.semi_major_axis_m * (self.mu_m3_s2 / self.primary_mu_m3_s2) ** SPHERE_OF_INFLUENCE_EXPONENT


@dataclass(frozen=True)
class Material:
    name: str
    ultimate_strength_Pa: float
    density_kg_m3: float
    tensile_modulus_Pa: float
    emissivity: float  # of the tether's surface, total hemispherical
    specific_heat_J_kg_K: float
    max_service_temperature_K: float  # above it the tether loses its strength: the outcome "overheat"


def _read(name: str) -> dict:
    return tomllib.loads(resources.files("tetherviz.data").joinpath(name).read_text())


@cache
def bodies() -> dict[str, Body]:
    out = {}
    rows = _read("bodies.toml")
    for name, row in rows.items():
        atm = dict(row["atmosphere"])
        radius_ref = atm.pop("radius_ref_m", None)
        if radius_ref is None:
            radius_ref = row["radius_m"] + atm.pop("altitude_ref_m")
        out[name] = Body(
            name=name,
            radius_m=row["radius_m"],
            mu_m3_s2=row["mu_m3_s2"],
            atmosphere=Atmosphere(radius_ref_m=radius_ref, **atm),
            semi_major_axis_m=row["semi_major_axis_m"],
            primary_mu_m3_s2=rows[row["primary"]]["mu_m3_s2"] if "primary" in row else MU_SUN,
            sidereal_rotation_period_h=row["sidereal_rotation_period_h"],
            sutton_graves_k=row["sutton_graves_k"],
            mean_molar_mass_g_mol=row["mean_molar_mass_g_mol"],
            heat_capacity_ratio=row["heat_capacity_ratio"],
            hohmann_v_inf_m_s=row.get("hohmann_v_inf_m_s"),
        )
    return out


@cache
def materials() -> dict[str, Material]:
    return {name: Material(name=name, **row) for name, row in _read("materials.toml").items()}


def get_body(name: str) -> Body:
    for key, body in bodies().items():
        if key.lower() == str(name).lower():
            return body
    raise ParameterError("planet", f"unknown body {name!r}; allowed: {', '.join(bodies())}")


def get_material(name: str) -> Material:
    try:
        return materials()[str(name).lower()]
    except KeyError:
        raise ParameterError("material", f"unknown material {name!r}; allowed: {', '.join(materials())}") from None
