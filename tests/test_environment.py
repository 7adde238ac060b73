"""Bodies, atmospheres, materials and Kepler relations against the reference values."""

from __future__ import annotations

import math

import pytest

from tetherviz import get_body, get_material
from tetherviz.core.environment import MU_SUN, bodies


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


@pytest.mark.parametrize("planet, soi_m", [("Mars", 5.77e8), ("Jupiter", 4.82e10)])
def test_sphere_of_influence_from_the_formula(planet, soi_m):
    """r_SOI = a (m / M)^(2/5) with the data's semi-major axis, against the textbook values."""
    body = get_body(planet)
    assert body.sphere_of_influence_m == pytest.approx(body.semi_major_axis_m * (body.mu_m3_s2 / MU_SUN) ** 0.4)
    assert body.sphere_of_influence_m == pytest.approx(soi_m, rel=2e-3)


def test_every_body_has_a_sphere_of_influence():
    for body in bodies().values():
        assert 10 * body.radius_m < body.sphere_of_influence_m < body.semi_major_axis_m, body.name
    titan, saturn = get_body("Titan"), get_body("Saturn")  # a moon's sphere is measured against its planet
    assert titan.sphere_of_influence_m == pytest.approx(
        titan.semi_major_axis_m * (titan.mu_m3_s2 / saturn.mu_m3_s2) ** 0.4
    )
    assert titan.sphere_of_influence_m == pytest.approx(4.33e7, rel=1e-2)


@pytest.mark.parametrize(
    "planet, equator_m_s", [("Mars", 240.7), ("Jupiter", 12.57e3), ("Earth", 465.1), ("Venus", 1.81), ("Uranus", 2588)]
)
def test_equatorial_speeds_from_the_sidereal_periods(planet, equator_m_s):
    """omega R from the fact sheets' sidereal periods; Venus and Uranus turn retrograde, at the same rate."""
    body = get_body(planet)
    assert body.rotation_rate_rad_s * body.radius_m == pytest.approx(equator_m_s, rel=1e-3)
    assert (body.sidereal_rotation_period_h < 0) == (planet in ("Venus", "Uranus"))


def test_every_body_turns():
    assert all(body.rotation_rate_rad_s > 0 for body in bodies().values())


@pytest.mark.parametrize("planet, gas_constant, gamma", [("Mars", 191.84, 1.294), ("Jupiter", 3745.3, 1.422)])
def test_the_gas_of_each_atmosphere(planet, gas_constant, gamma):
    """R = 8.314462618 / M (M from the fact sheets: 43.34, 2.22 g/mol), gamma of CO2-N2 and of H2-He at 298 K."""
    body = get_body(planet)
    assert body.gas_constant_J_kg_K == pytest.approx(gas_constant, rel=1e-4) and body.heat_capacity_ratio == gamma


def test_every_gas_lies_between_monatomic_and_polyatomic():
    assert all(1.0 < body.heat_capacity_ratio < 5 / 3 and body.gas_constant_J_kg_K > 0 for body in bodies().values())
