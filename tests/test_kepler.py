"""Kepler relations: the inbound hyperbola and osculating elements."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherviz.core.kepler import hyperbola_state, orbit_elements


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
