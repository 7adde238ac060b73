"""Bodies, atmospheres, materials and Kepler relations against the reference values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherviz import get_body, get_material
from tetherviz.environment import MU_SUN, bodies
from tetherviz.kepler import hyperbola_state, orbit_elements


def test_bodies_of_the_spec():
    assert set(bodies()) == {"Venus", "Earth", "Mars", "Jupiter", "Saturn", "Titan", "Uranus", "Neptune"}
    mars = get_body("mars")
    assert mars.radius_m == 3396.2e3 and mars.mu_m3_s2 == pytest.approx(42828.37e9)
    assert get_body("Jupiter").atmosphere.calibrated and mars.atmosphere.calibrated
    assert not get_body("Venus").atmosphere.calibrated
    with pytest.raises(ValueError, match="planet: unknown body"):
        get_body("Pluto")


def test_calibrated_atmospheres():
    atm = get_body("Mars").atmosphere
    assert atm.density(3477.8e3) == pytest.approx(1.03e-6)
    assert atm.density(3477.8e3 + 8.3e3) == pytest.approx(1.03e-6 / math.e)
    assert atm.radius_at_density(1.03e-7) == pytest.approx(3477.8e3 + 8.3e3 * math.log(10))


@pytest.mark.parametrize("planet, au", [("Mars", 1.523679), ("Jupiter", 5.2044), ("Venus", 0.723332)])
def test_hohmann_excess_speeds(planet, au):
    """v_inf of a Hohmann transfer from Earth (circular coplanar orbits) as tabulated."""
    earth, target = 1.495978707e11, au * 1.495978707e11
    a = 0.5 * (earth + target)
    v_arrive = math.sqrt(MU_SUN * (2 / target - 1 / a))
    v_inf = abs(math.sqrt(MU_SUN / target) - v_arrive)
    assert get_body(planet).hohmann_v_inf_m_s == pytest.approx(v_inf, rel=0.01)


def test_graphite():
    g = get_material("Graphite")
    assert (g.ultimate_strength_Pa, g.density_kg_m3, g.tensile_modulus_Pa) == (3.6e9, 1800.0, 240e9)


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
