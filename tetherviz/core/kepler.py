"""Two-body (Keplerian) relations used to start a maneuver and to read its final orbit."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def hyperbola_state(mu: float, periapsis_radius: float, v_inf: float, time_from_periapsis: float):
    """Position and velocity on a counter-clockwise hyperbola with periapsis on +x.

    `time_from_periapsis` is negative on the inbound leg.
    """
    a = -mu / v_inf**2
    e = 1.0 + periapsis_radius * v_inf**2 / mu
    mean_motion = math.sqrt(mu / (-a) ** 3)
    mean_anomaly = mean_motion * time_from_periapsis

    F = hyperbolic_anomaly(e, mean_anomaly)
    r = a * (1.0 - e * math.cosh(F))
    nu = 2.0 * math.atan(math.sqrt((e + 1.0) / (e - 1.0)) * math.tanh(F / 2.0))
    p = a * (1.0 - e * e)
    position = np.array([r * math.cos(nu), r * math.sin(nu)])
    velocity = math.sqrt(mu / p) * np.array([-math.sin(nu), e + math.cos(nu)])
    return position, velocity


def hyperbolic_anomaly(e: float, mean_anomaly: float) -> float:
    """F with e sinh F - F = M (e > 1), by Newton's method from above the root.

    e sinh F - F is odd and convex for F > 0, so Newton from any point above the root decreases
    monotonically onto it; asinh(|M| / e) + 1 is such a point, and sinh never overflows there.
    """
    target = abs(mean_anomaly)
    F = math.asinh(target / e) + 1.0
    for _ in range(100):
        step = (e * math.sinh(F) - F - target) / (e * math.cosh(F) - 1.0)
        F -= step
        if abs(step) <= 1e-15 * max(1.0, F):
            break
    return math.copysign(F, mean_anomaly)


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
