"""Kepler relations: the inbound hyperbola and osculating elements."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherviz.core.kepler import hyperbola_state, hyperbolic_anomaly, orbit_elements


def test_hyperbola_state_is_on_the_conic():
    mu, rp, v_inf = 42828.37e9, 3484e3, 2649.0
    for t in (-250.0, -10.0, 0.0, 100.0):
        r, v = hyperbola_state(mu, rp, v_inf, t)
        el = orbit_elements(mu, r, v)
        assert el.specific_energy_J_kg == pytest.approx(v_inf**2 / 2, rel=1e-10)
        assert el.periapsis_radius_m == pytest.approx(rp, rel=1e-12)
        assert el.eccentricity == pytest.approx(1 + rp * v_inf**2 / mu, rel=1e-12)
        assert el.specific_angular_momentum_m2_s > 0  # counter-clockwise
    r0, v0 = hyperbola_state(mu, rp, v_inf, 0.0)
    assert r0 == pytest.approx([rp, 0.0]) and v0[0] == pytest.approx(0.0, abs=1e-9)


def test_orbit_elements_of_an_ellipse():
    mu = 398600.4e9
    r, v = np.array([7000e3, 0.0]), np.array([0.0, math.sqrt(mu / 7000e3) * 1.1])
    el = orbit_elements(mu, r, v)
    assert el.bound and el.periapsis_radius_m == pytest.approx(7000e3)
    assert el.eccentricity == pytest.approx(1.1**2 - 1)
    assert el.apoapsis_radius_m == pytest.approx(7000e3 * (1 + el.eccentricity) / (1 - el.eccentricity))


@pytest.mark.parametrize("e", [1.0 + 1e-9, 1.001, 2.0, 1e4])
@pytest.mark.parametrize("mean_anomaly", [0.0, 1e-12, -0.3, 5.0, -1e3, 1e9, 1e15])
def test_hyperbolic_kepler_equation_is_solved_at_every_scale(e, mean_anomaly):
    F = hyperbolic_anomaly(e, mean_anomaly)
    assert math.isfinite(F)
    assert e * math.sinh(F) - F == pytest.approx(mean_anomaly, rel=1e-12, abs=1e-12)


def test_a_far_fast_start_does_not_overflow():
    """The largest allowed approach speed and start time (a bracket of sinh(|M|) once overflowed)."""
    mu, rp = 126.687e15, 71.5e6
    r, v = hyperbola_state(mu, rp, 1e5, -1e5)
    assert np.all(np.isfinite(r)) and np.all(np.isfinite(v))
    assert orbit_elements(mu, r, v).periapsis_radius_m == pytest.approx(rp, rel=1e-9)
