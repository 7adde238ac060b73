"""An atmosphere turning with the planet (`atmosphere_rotation`): drag on the velocity relative to
the wind, v - omega x r, at every point of the tether and on both end masses; orbits stay inertial."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherviz import simulate
from tetherviz.core import _kernels as core
from tetherviz.core.dynamics import build_system, gauss_legendre_01, initial_state
from tetherviz.core.params import ATMOSPHERE_ROTATIONS, field_rows
from tetherviz.core.result import format_summary


@pytest.fixture(scope="module")
def jupiter(published):
    return published["jupiter-matched"]


def _wind(rate, position):
    """omega x r for omega = rate z."""
    return rate * np.stack([-position[..., 1], position[..., 0]], axis=-1)


def _drag(factor, rho, velocity, position, rate):
    """-1/2 rho C_D S |u| u with u = v - omega x r (factor = 1/2 C_D S)."""
    airspeed = velocity - _wind(rate, position)
    return -factor * rho * np.linalg.norm(airspeed, axis=-1, keepdims=True) * airspeed


def test_the_rates_are_the_sidereal_ones_and_signed_by_the_orbit(jupiter, published):
    """Equatorial speeds from the fact sheets' periods (9.925 h, 24.6229 h); +z is the orbit's sense."""
    mars = published["mars-matched"]
    assert jupiter.atmosphere_rotation == "none" and jupiter.atmosphere_rate_rad_s == 0.0
    prograde = jupiter.replace(atmosphere_rotation="prograde").atmosphere_rate_rad_s
    assert prograde * jupiter.body.radius_m == pytest.approx(12.57e3, rel=1e-3)
    assert mars.replace(atmosphere_rotation="prograde").atmosphere_rate_rad_s * mars.body.radius_m == pytest.approx(
        240.7, rel=1e-3
    )
    assert jupiter.replace(atmosphere_rotation="retrograde").atmosphere_rate_rad_s == -prograde
    system = build_system(jupiter)
    r, v = system.centre_of_mass(initial_state(system))
    assert r[0] * v[1] - r[1] * v[0] > 0  # the hyperbola turns about +z, the way a prograde wind blows


def test_the_field_listing_names_the_choices():
    row = next(r for r in field_rows() if r["name"] == "atmosphere_rotation")
    assert row["default"] == '"none"' and "none, prograde, retrograde" in row["allowed"]


@pytest.mark.parametrize("rotation", ["prograde", "retrograde"])
def test_a_flight_in_vacuum_is_unchanged(published, rotation):
    """Far above the atmosphere the density underflows to 0: the wind changes nothing, bit for bit."""
    mars = published["mars-matched"]
    m = mars.replace(rods=3, spring="unstretched", periapsis_radius_m=6 * mars.body.radius_m)
    still, turning = simulate(m).history, simulate(m.replace(atmosphere_rotation=rotation)).history
    assert np.array_equal(turning.states, still.states)
    assert np.array_equal(turning.tension_profile_N, still.tension_profile_N)


def _instant(jupiter, rotation):
    """A rigid Jupiter tether at periapsis altitude, 30 deg from the vertical, spinning, and its system."""
    system = build_system(jupiter.replace(atmosphere_rotation=rotation))
    r_p = jupiter.periapsis_radius_m
    speed = math.sqrt(jupiter.effective_v_inf_m_s**2 + 2 * jupiter.body.mu_m3_s2 / r_p)
    state = np.array([r_p, 0.0, math.radians(30.0), -200.0, speed, -0.02])
    return system, state


@pytest.mark.parametrize("rotation", ATMOSPHERE_ROTATIONS)
def test_drag_at_one_instant_is_along_the_relative_wind(jupiter, rotation):
    """The probe's drag (recovered) and load (right-hand side), and the rod's total load (gravity plus drag
    by a 64-point rule along it), against 1/2 rho C_D S |v - omega x r|^2 along -(v - omega x r)."""
    system, state = _instant(jupiter, rotation)
    par, rate = system.par, jupiter.replace(atmosphere_rotation=rotation).atmosphere_rate_rad_s
    atm = jupiter.atmosphere
    position, velocity = state[0:2], state[3:5]
    rho = atm.density(math.hypot(*position))
    expected = _drag(par[core.DRAG_PROBE], rho, velocity, position, rate)
    nodes, weights = gauss_legendre_01(4)
    recovered = system.recover(state[None], 1, nodes, weights)["ends"][0, core.END_DRAG_ON_PROBE]
    assert recovered == pytest.approx(expected, rel=1e-12)

    force, moment, orbiter_load, probe_load = np.empty((1, 2)), np.empty((1, 2)), np.empty(2), np.empty(2)
    core.rod_loads(state, system.chain._replace(n_rods=1, spring_free=0), force, moment, orbiter_load, probe_load)
    gravity = -par[core.MU] * jupiter.probe_mass_kg * position / math.hypot(*position) ** 3
    assert probe_load == pytest.approx(gravity + expected, rel=1e-12)

    nodes, weights = gauss_legendre_01(64)
    length = jupiter.tether_length_m
    e, n = np.array([math.cos(state[2]), math.sin(state[2])]), np.array([-math.sin(state[2]), math.cos(state[2])])
    points = position + (nodes * length)[:, None] * e
    speeds = velocity + (nodes * length * state[5])[:, None] * n
    radii = np.hypot(points[:, 0], points[:, 1])[:, None]
    per_length = -par[core.MU] * par[core.LINEAR_DENSITY] * points / radii**3 + _drag(
        par[core.DRAG_PER_LENGTH], np.vectorize(atm.density)(radii), speeds, points, rate
    )
    assert force[0] == pytest.approx(length * weights @ per_length, rel=1e-10)


def test_a_tether_turning_with_the_atmosphere_feels_no_drag(jupiter):
    """Every point moving at omega x r (the tether rigidly co-rotating): the loads are gravity alone."""
    system, state = _instant(jupiter, "prograde")
    rate = system.par[core.ATMOSPHERE_RATE]
    state[3:5] = _wind(rate, state[0:2])
    state[5] = rate
    still = build_system(jupiter)
    still.par[core.RHO_REF] = 0.0  # the same loads with no air at all
    loads = []
    for s in (system, still):
        force, moment, orbiter_load, probe_load = np.empty((1, 2)), np.empty((1, 2)), np.empty(2), np.empty(2)
        core.rod_loads(state, s.chain._replace(n_rods=1, spring_free=0), force, moment, orbiter_load, probe_load)
        loads.append(np.concatenate([force[0], moment[0], orbiter_load, probe_load]))
    assert loads[0] == pytest.approx(loads[1], rel=1e-12)


def _energy_lost(result):
    """Specific orbital energy of the centre of mass lost over the pass (start on the hyperbola, end at exit)."""
    mu = result.maneuver.body.mu_m3_s2
    h = result.history
    energy = 0.5 * np.sum(h.cm_velocity_m_s**2, axis=1) - mu / np.hypot(*h.cm_position_m.T)
    return energy[0] - energy[-1]


def test_the_dissipation_scales_as_the_square_of_the_airspeed_at_periapsis(jupiter):
    """A point mass on a short pass: drag power k rho |u| u.v with u = v - omega r at periapsis, v _|_ r, so
    the energy lost scales as ((v_p - omega r_p) / v_p)^2 (Jupiter: 0.62 prograde, 1.47 retrograde)."""
    point = jupiter.replace(tether_length_m=1.0, tether_diameter_m=1e-4)
    lost = {
        rotation: _energy_lost(simulate(point.replace(atmosphere_rotation=rotation)))
        for rotation in ATMOSPHERE_ROTATIONS
    }
    r_p = point.periapsis_radius_m
    v_p = math.sqrt(point.effective_v_inf_m_s**2 + 2 * point.body.mu_m3_s2 / r_p)
    for rotation in ("prograde", "retrograde"):
        wind = point.replace(atmosphere_rotation=rotation).atmosphere_rate_rad_s * r_p
        assert lost[rotation] / lost["none"] == pytest.approx(((v_p - wind) / v_p) ** 2, rel=2e-3)
    assert lost["prograde"] < lost["none"] < lost["retrograde"]


def test_the_dynamic_pressure_is_that_of_the_relative_wind(jupiter):
    """q = 1/2 rho |v - omega x r|^2 at the probe, in the history and at its peak in the summary."""
    still = simulate(jupiter)
    result = simulate(jupiter.replace(atmosphere_rotation="prograde"))
    h, n, rate = result.history, build_system(result.maneuver).n_dof, result.maneuver.atmosphere_rate_rad_s
    airspeed = h.states[:, n : n + 2] - _wind(rate, h.probe_position_m)
    expected = 0.5 * h.density_at_probe_kg_m3 * np.sum(airspeed**2, axis=1)
    assert h.dynamic_pressure_at_probe_Pa == pytest.approx(expected, rel=1e-12)
    assert result.summary.peak_dynamic_pressure_Pa == pytest.approx(expected.max(), rel=1e-3)
    assert result.summary.peak_dynamic_pressure_Pa < 0.7 * still.summary.peak_dynamic_pressure_Pa


def test_the_summary_says_the_atmosphere_turns(jupiter):
    still, turning = simulate(jupiter), simulate(jupiter.replace(atmosphere_rotation="retrograde"))
    assert "turns" not in format_summary(still)
    assert "note: the atmosphere turns retrograde with Jupiter's sidereal rate (12.64 km/s" in format_summary(turning)


def test_prograde_converges_in_tolerance(jupiter):
    m = jupiter.replace(rods=3, spring="unstretched", atmosphere_rotation="prograde")
    loose, tight = simulate(m, tolerance=1e-9).summary, simulate(m, tolerance=1e-11).summary
    assert loose.e_final == pytest.approx(tight.e_final, abs=1e-8)
    assert loose.max_tension_N == pytest.approx(tight.max_tension_N, rel=1e-6)


def test_prograde_converges_in_the_number_of_rods(published):
    """Cauchy convergence of F_max and e_f, 3 -> 6 -> 12 rods, with the wind (at Jupiter F_max is within
    1e-5 already at 3 rods, below the integrator's own noise)."""
    m = published["mars-matched"].replace(atmosphere_rotation="prograde")
    runs = {n: simulate(m.replace(rods=n, spring="unstretched")).summary for n in (3, 6, 12)}
    f = {n: s.max_tension_N for n, s in runs.items()}
    e = {n: s.e_final for n, s in runs.items()}
    assert abs(f[12] - f[6]) < abs(f[6] - f[3])
    assert abs(e[12] - e[6]) < abs(e[6] - e[3])
    assert abs(f[12] - f[6]) < 1e-3 * f[12]
