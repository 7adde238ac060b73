"""Aerodynamic heating of the probe and the tether (docs/model.md: Heating), with `heating = "on"`.

The heat does not act on the motion (one-way coupling), so it is computed from the flight once it is
flown: the probe's stagnation-point heat rate from the integrator's samples (a fixed fine grid, as every
peak), the tether's temperature by a lumped heat balance at the quadrature points of every rod, over
the output frames.

- Probe (Sutton & Graves 1971): q = k sqrt(rho / R_n) |u|^3, W/m^2, u the velocity relative to the
  (possibly turning) atmosphere, k by the atmosphere's composition (bodies.toml), R_n the nose radius.
- Tether, free-molecular and hyperthermal (Schaaf & Chambre; Bird, "Molecular Gas Dynamics": the flat plate at
  speed ratio S sin(theta) >> 1): a rod element intercepts the molecules that cross its projected width
  d |sin(angle between rod and wind)|, the mass flux rho |u_n| per unit width (u_n the wind's component normal to
  the rod), each bringing its kinetic energy 1/2 |u|^2 and the free stream's enthalpy gamma/(gamma-1) R T_inf, and
  leaving, re-emitted at the wall's temperature, with (gamma+1)/(2(gamma-1)) R T_wall: it absorbs per unit length
  q' = alpha rho |u_n| (1/2 |u|^2 + gamma/(gamma-1) R T_inf - (gamma+1)/(2(gamma-1)) R T_wall) d. With alpha = 1
  and the flow taken as free-molecular even where it is transitional (which heats less), this is an upper bound.
- Balance per unit length: rho_t c (pi d^2 / 4) dT/dt = q'(T) - eps sigma (T^4 - T_0^4) pi d, T_0 the start
  temperature, which is also the surroundings' (the tether starts in balance with them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _layout as layout
from . import atmosphere
from .dynamics import build_system

STEFAN_BOLTZMANN = 5.670374419e-8  # W/(m^2 K^4), CODATA 2018 (exact in the SI)
# Longest substep of the heat balance (s): the same for every design, so that the peak temperature is a
# smooth function of the design (the optimiser differentiates it); far below the radiative time constant
# of a millimetre tether near its service limit (seconds: `radiative_time_constant_s`).
THERMAL_STEP_S = 0.05


@dataclass(frozen=True)
class TetherHeating:
    """The tether's temperature at its points over the frames, and its peak."""

    temperature_K: np.ndarray  # (frames, points): rods probe -> orbiter, each rod's quadrature points in order
    peak_K: float
    peak_at_m: float  # along the tether from the probe
    peak_time_s: float


def probe_heat_rate_W_m2(k: float, density_kg_m3, nose_radius_m: float, airspeed_m_s):
    """Sutton-Graves stagnation-point convective heat rate, W/m^2."""
    return k * np.sqrt(np.asarray(density_kg_m3) / nose_radius_m) * np.asarray(airspeed_m_s) ** 3


def probe_heat_rates_from_samples(system, samples) -> tuple[np.ndarray, np.ndarray]:
    """(times, heat rates in W/m^2) at the integrator's samples, from the probe's altitude and dynamic pressure."""
    m, par = system.maneuver, system.par
    t = samples.column(layout.SAMPLE_TIME)
    radius = samples.column(layout.SAMPLE_ALTITUDE_PROBE) + par[layout.R_PLANET]
    density = atmosphere.density(radius, par)
    pressure = samples.column(layout.SAMPLE_DYNAMIC_PRESSURE_AT_PROBE)
    speed = np.sqrt(np.divide(2.0 * pressure, density, out=np.zeros_like(density), where=density > 0.0))
    return t, probe_heat_rate_W_m2(m.body.sutton_graves_k, density, m.nose_radius_m, speed)


def heat_load_J_m2(times: np.ndarray, rates: np.ndarray) -> float:
    """The time integral of a heat rate, by the trapezoidal rule on its samples."""
    return float(np.sum(0.5 * (rates[1:] + rates[:-1]) * np.diff(times)))


def point_arclength_m(system) -> np.ndarray:
    """Where along the tether (from the probe, m) every point of the heat balance lies."""
    rod = system.par[layout.L_ROD]
    return ((np.arange(system.n_rods)[:, None] + system.nodes[None, :]) * rod).ravel()


def temperature_arclength_m(maneuver, temperature_K: np.ndarray) -> np.ndarray:
    """`point_arclength_m` of a flown maneuver's temperature columns (History.tether_temperature_K)."""
    points = temperature_K.shape[1] // maneuver.rods
    return point_arclength_m(build_system(maneuver, quadrature_points=points))


def free_molecular_terms(accommodation, density, speed_squared, normal_speed, body, free_stream_K):
    """(incident, per wall kelvin) of the free-molecular heat flux per unit projected area, W/m^2 and W/(m^2 K):
    q = alpha rho |u_n| (1/2 |u|^2 + gamma/(gamma-1) R T_inf) - alpha rho |u_n| (gamma+1)/(2(gamma-1)) R T_wall."""
    gamma, gas_constant = body.heat_capacity_ratio, body.gas_constant_J_kg_K
    flow = accommodation * np.asarray(density) * np.asarray(normal_speed)
    incident = flow * (0.5 * np.asarray(speed_squared) + gamma / (gamma - 1.0) * gas_constant * free_stream_K)
    return incident, flow * ((gamma + 1.0) / (2.0 * (gamma - 1.0)) * gas_constant)


def absorbed_per_length_W_m(system, states: np.ndarray, wall_K) -> np.ndarray:
    """q' at every point (frames, points), W/m, of a tether at the temperatures `wall_K` (a number or per point)."""
    incident, per_kelvin = flux_per_diameter(system, states)
    return (incident - per_kelvin * wall_K) * system.maneuver.tether_diameter_m


def flux_per_diameter(system, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`free_molecular_terms` at every point (frames, points): the wind relative to the (turning) atmosphere,
    its density and temperature at the point."""
    m, par = system.maneuver, system.par
    n, rods, rod = system.n_dof, system.n_rods, par[layout.L_ROD]
    angle, rate = states[:, 2 : 2 + rods], states[:, n + 2 : n + 2 + rods]
    along = np.stack([np.cos(angle), np.sin(angle)], axis=-1)  # (frames, rods, 2)
    normal = np.stack([-along[..., 1], along[..., 0]], axis=-1)
    turning = rate[..., None] * normal  # d(along)/dt
    # every rod's probe end: the probe plus the whole rods before it
    base = states[:, None, 0:2] + rod * (np.cumsum(along, axis=1) - along)
    base_velocity = states[:, None, n : n + 2] + rod * (np.cumsum(turning, axis=1) - turning)
    s = (system.nodes * rod)[None, None, :, None]
    position = base[:, :, None] + s * along[:, :, None]  # (frames, rods, nodes, 2)
    velocity = base_velocity[:, :, None] + s * turning[:, :, None]
    omega = par[layout.ATMOSPHERE_RATE]
    wind = velocity - omega * np.stack([-position[..., 1], position[..., 0]], axis=-1)  # v - omega x r
    radius = np.hypot(position[..., 0], position[..., 1]).reshape(len(states), -1)
    speed_squared = np.sum(wind**2, axis=-1).reshape(len(states), -1)
    normal_wind = np.abs(np.sum(wind * normal[:, :, None], axis=-1)).reshape(len(states), -1)
    return free_molecular_terms(
        m.tether_accommodation,
        atmosphere.density(radius, par),
        speed_squared,
        normal_wind,
        m.body,
        atmosphere.free_stream_temperature_K(m, radius),
    )


def heating_per_flux(maneuver) -> float:
    """d / (rho_t c pi d^2 / 4) = 4 / (pi rho_t c d): the rate of temperature (K/s) per W/m^2 absorbed per unit
    diameter (written with d cancelled, so that a thin tether's heat capacity does not underflow)."""
    material = maneuver.material_data
    return 4.0 / (math.pi * material.density_kg_m3 * material.specific_heat_J_kg_K * maneuver.tether_diameter_m)


def cooling_per_length(maneuver) -> float:
    """eps sigma pi d / (rho_t c pi d^2 / 4): the radiative loss per unit length per K^4, as a rate of temperature."""
    return math.pi * maneuver.material_data.emissivity * STEFAN_BOLTZMANN * heating_per_flux(maneuver)


def radiative_time_constant_s(maneuver, temperature_K: float) -> float:
    """1 / (4 cooling T^3): how fast the tether settles to its equilibrium near `temperature_K`."""
    return 1.0 / (4.0 * cooling_per_length(maneuver) * temperature_K**3)


def tether_heating(system, times: np.ndarray, states: np.ndarray, step_s: float = THERMAL_STEP_S) -> TetherHeating:
    """The tether's temperature at its points over the frames `times`, `states`, from its start temperature."""
    from ._heat_balance import integrate_balance  # numba loads with the first heated flight, not with the CLI

    m = system.maneuver
    incident, per_kelvin = flux_per_diameter(system, states)
    temperature = np.empty_like(incident)
    peak, point, when = integrate_balance(
        np.ascontiguousarray(times, dtype=float),
        np.ascontiguousarray(incident * heating_per_flux(m)),
        np.ascontiguousarray(per_kelvin * heating_per_flux(m)),
        cooling_per_length(m),
        m.tether_initial_temperature_K,
        step_s,
        temperature,
    )
    return TetherHeating(temperature, float(peak), float(point_arclength_m(system)[point]), float(when))
