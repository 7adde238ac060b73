"""Two-body (Keplerian) relations used to start a maneuver and to read its final orbit."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


def hyperbola_state(mu: float, periapsis_radius: float, v_inf: float, time_from_periapsis: float):
    """Position and velocity on a counter-clockwise hyperbola with periapsis on +x.

    `time_from_periapsis` is negative on the inbound leg.
    """
    a = -mu / v_inf**2
    e = 1.0 + periapsis_radius * v_inf**2 / mu
    mean_motion = math.sqrt(mu / (-a) ** 3)
    mean_anomaly = mean_motion * time_from_periapsis

    def kepler(F):
        return e * math.sinh(F) - F - mean_anomaly

    bound = math.asinh(abs(mean_anomaly) / e) + 1.0 + abs(mean_anomaly)
    F = brentq(kepler, -bound, bound, xtol=1e-15, rtol=1e-15, maxiter=200)
    r = a * (1.0 - e * math.cosh(F))
    nu = 2.0 * math.atan(math.sqrt((e + 1.0) / (e - 1.0)) * math.tanh(F / 2.0))
    p = a * (1.0 - e * e)
    position = np.array([r * math.cos(nu), r * math.sin(nu)])
    velocity = math.sqrt(mu / p) * np.array([-math.sin(nu), e + math.cos(nu)])
    return position, velocity


@dataclass(frozen=True)
class OrbitElements:
    """Osculating planar orbit of a point: eccentricity, semi-major axis and apsides."""

    eccentricity: float
    semi_major_axis_m: float  # negative for a hyperbola
    periapsis_radius_m: float
    apoapsis_radius_m: float | None  # None unless bound
    specific_energy_J_kg: float
    specific_angular_momentum_m2_s: float

    @property
    def bound(self) -> bool:
        return self.eccentricity < 1.0


def orbit_elements(mu: float, position, velocity) -> OrbitElements:
    x, y = position
    vx, vy = velocity
    r = math.hypot(x, y)
    energy = 0.5 * (vx * vx + vy * vy) - mu / r
    h = x * vy - y * vx
    # Eccentricity vector, robust near e = 1 where 1 + 2 E h^2 / mu^2 loses digits.
    ex = (vy * h) / mu - x / r
    ey = (-vx * h) / mu - y / r
    e = math.hypot(ex, ey)
    p = h * h / mu
    a = -mu / (2.0 * energy) if energy != 0.0 else math.inf
    return OrbitElements(
        eccentricity=e,
        semi_major_axis_m=a,
        periapsis_radius_m=p / (1.0 + e),
        apoapsis_radius_m=p / (1.0 - e) if e < 1.0 else None,
        specific_energy_J_kg=energy,
        specific_angular_momentum_m2_s=h,
    )
