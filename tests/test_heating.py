"""Aerodynamic heating (`heating = "on"`, core.heating): the probe's Sutton-Graves heat rate and load, the
tether's free-molecular heating and lumped heat balance, and the outcome "overheat"."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from tetherviz import load_preset, simulate
from tetherviz.core import atmosphere, heating
from tetherviz.core._heat_balance import integrate_balance
from tetherviz.core.dynamics import build_system
from tetherviz.core.params import field_rows
from tetherviz.core.result import HEATING_FIELDS, OUTCOMES, format_summary

SUMMARIES_BEFORE_HEATING = Path(__file__).parent / "data" / "summaries-before-heating.json"


@pytest.fixture(scope="module")
def mars(published):
    return published["mars-matched"].replace(heating="on")


@pytest.fixture(scope="module")
def mars_heated(mars):
    return simulate(mars)


def test_the_fields_are_listed_with_units_and_ranges():
    rows = {r["name"]: r for r in field_rows()}
    assert rows["heating"]["default"] == '"off"' and "off, on" in rows["heating"]["allowed"]
    assert rows["nose_radius_m"]["unit"] == "m" and rows["nose_radius_m"]["allowed"] == "(0, 100]"
    assert rows["tether_accommodation"]["allowed"] == "[0, 1]"
    assert rows["tether_initial_temperature_K"]["unit"] == "K"


def test_overheat_ranks_right_after_break():
    assert OUTCOMES.index("overheat") == OUTCOMES.index("break") + 1


def test_the_probe_heat_rate_by_hand():
    """k sqrt(rho / R_n) v^3 with Mars's CO2 constant: 1.898e-4 sqrt(1e-6 / 2) 5000^3 = 16,776.1 W/m^2."""
    assert heating.probe_heat_rate_W_m2(1.898e-4, 1e-6, 2.0, 5000.0) == pytest.approx(16776.1, rel=1e-6)


def test_the_probe_heat_rate_from_the_samples_matches_the_frames(mars_heated):
    """The summary's peak (from the integrator's fine samples) against the same formula on the output frames."""
    h, m = mars_heated.history, mars_heated.maneuver
    speed = np.sqrt(2.0 * h.dynamic_pressure_at_probe_Pa / h.density_at_probe_kg_m3)
    frames = heating.probe_heat_rate_W_m2(m.body.sutton_graves_k, h.density_at_probe_kg_m3, m.nose_radius_m, speed)
    s = mars_heated.summary
    assert s.peak_probe_heat_rate_W_m2 == pytest.approx(frames.max(), rel=1e-3)
    assert s.probe_heat_load_J_m2 == pytest.approx(np.trapezoid(frames, h.time_s), rel=1e-3)


# Jupiter's gas by hand (bodies.toml): H2-He of mean molar mass 2.22 g/mol and gamma 1.422; the exponential's
# isothermal temperature g(r_ref) H / R with g = mu / r_ref^2 = 126686534e9 / 71858.8e3^2 = 24.5341 m/s^2
JUPITER_GAMMA, JUPITER_R = 1.422, 8.314462618 / 2.22e-3
JUPITER_ISOTHERMAL_K = 126686534e9 / 71858.8e3**2 * 19.2e3 / JUPITER_R  # 125.774 K


def test_the_tether_heating_at_one_instant_by_hand(published):
    """A rigid Jupiter tether at 30 deg, spinning, in the prograde wind, at 700 K: at every point
    alpha rho |u_n| (|u|^2 / 2 + gamma/(gamma-1) R T_inf - (gamma+1)/(2(gamma-1)) R T_wall) d, with the point's
    velocity, the wind omega x r, the density and the exponential's isothermal temperature worked out here."""
    m = published["jupiter-matched"].replace(heating="on", atmosphere_rotation="prograde", tether_accommodation=0.7)
    system = build_system(m)
    theta, rate, speed, wall = math.radians(30.0), -0.02, 60e3, 700.0
    r_p = m.periapsis_radius_m - 10e3
    state = np.array([r_p, 0.0, theta, -200.0, speed, rate])
    along, normal = np.array([math.cos(theta), math.sin(theta)]), np.array([-math.sin(theta), math.cos(theta)])
    omega, atm = m.atmosphere_rate_rad_s, m.atmosphere
    gamma, gas = JUPITER_GAMMA, JUPITER_R
    assert atmosphere.isothermal_temperature_K(m.body, 19.2e3) == pytest.approx(JUPITER_ISOTHERMAL_K, rel=1e-12)
    expected = []
    for s in system.nodes * m.tether_length_m:
        position = np.array([r_p, 0.0]) + s * along
        wind = np.array([-200.0, speed]) + s * rate * normal - omega * np.array([-position[1], position[0]])
        rho = atm.density(float(np.hypot(*position)))
        energy = (wind @ wind) / 2 + gamma / (gamma - 1) * gas * JUPITER_ISOTHERMAL_K
        energy -= (gamma + 1) / (2 * (gamma - 1)) * gas * wall
        expected.append(0.7 * rho * abs(wind @ normal) * energy * m.tether_diameter_m)
    got = heating.absorbed_per_length_W_m(system, state[None, :], wall)[0]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    assert heating.point_arclength_m(system) == pytest.approx(system.nodes * m.tether_length_m)


def test_cold_gas_on_a_cold_wall_gives_the_hyperthermal_flux(published):
    """T_inf, T_wall -> 0: alpha 1/2 rho |u|^2 |u_n|, the flux before the gas's temperature was counted, exactly
    (numbers whose products are exact in binary)."""
    alpha, rho, speed_squared, normal = 0.5, 2.0**-20, 4096.0**2, 1024.0
    incident, per_kelvin = heating.free_molecular_terms(
        alpha, rho, speed_squared, normal, published["mars-matched"].body, 0.0
    )
    assert incident - per_kelvin * 0.0 == alpha * 0.5 * rho * speed_squared * normal


@pytest.mark.parametrize("planet", ["mars-matched", "jupiter-matched"])
def test_a_wall_at_the_recovery_temperature_takes_no_heat(published, planet):
    """Net zero at T_r = (|u|^2 / 2 + gamma/(gamma-1) R T_inf) 2 (gamma-1) / ((gamma+1) R); heat leaves a hotter wall."""
    body = published[planet].body
    gamma, gas, free_stream, speed_squared = body.heat_capacity_ratio, body.gas_constant_J_kg_K, 150.0, 1500.0**2
    recovery = (speed_squared / 2 + gamma / (gamma - 1) * gas * free_stream) * 2 * (gamma - 1) / ((gamma + 1) * gas)
    incident, per_kelvin = heating.free_molecular_terms(1.0, 1e-6, speed_squared, 800.0, body, free_stream)
    assert abs(incident - per_kelvin * recovery) < 1e-14 * incident
    assert incident - per_kelvin * 1.01 * recovery < 0.0 < incident - per_kelvin * 0.99 * recovery


def _balance(times, heating_K_s, cooling, ambient, step, wall_cooling=None):
    temperatures = np.empty((len(times), np.shape(heating_K_s)[1]))
    wall = np.zeros(np.shape(heating_K_s)) if wall_cooling is None else np.asarray(wall_cooling, float)
    peak = integrate_balance(
        np.asarray(times, float), np.asarray(heating_K_s, float), wall, cooling, ambient, step, temperatures
    )
    return temperatures, peak


def test_constant_heating_settles_where_absorbed_equals_radiated(mars):
    """dT/dt = a - b (T^4 - T0^4) settles at (a / b + T0^4)^(1/4), from below and never beyond it, whatever the step."""
    b, t0 = heating.cooling_per_length(mars), 300.0
    a = b * (900.0**4 - t0**4)  # the equilibrium is 900 K
    tau = heating.radiative_time_constant_s(mars, 900.0)
    assert 1.0 < tau < 10.0  # a millimetre graphite tether near its service limit: seconds
    times = np.linspace(0.0, 40 * tau, 201)
    for step in (tau / 100, 10 * tau, 1e6):  # one substep per frame at the longest: no overshoot
        temperatures, (peak, _, _) = _balance(times, np.full((201, 1), a), b, t0, step)
        assert np.all(np.diff(temperatures[:, 0]) >= 0.0) and peak <= 900.0
        assert temperatures[-1, 0] == pytest.approx(900.0, rel=1e-9)


def test_the_wall_term_settles_where_incident_equals_reemitted_and_radiated(mars):
    """dT/dt = a - c T - b (T^4 - T0^4), the absorbed flux falling as the wall warms: monotone to its root, never
    beyond it, whatever the step."""
    b, t0, hot = heating.cooling_per_length(mars), 300.0, 900.0
    c = 0.2 * 4 * b * hot**3  # the wall term a fifth of the radiation's stiffness at 900 K
    a = c * hot + b * (hot**4 - t0**4)
    times = np.linspace(0.0, 200.0, 201)
    for step in (0.01, 10.0, 1e6):
        temperatures, (peak, _, _) = _balance(times, np.full((201, 1), a), b, t0, step, np.full((201, 1), c))
        assert np.all(np.diff(temperatures[:, 0]) >= 0.0) and peak <= hot
        assert temperatures[-1, 0] == pytest.approx(hot, rel=1e-9)


@pytest.mark.parametrize("wall_share", [0.0, 1.0])
def test_the_exponential_approach_has_the_radiative_time_constant(mars, wall_share):
    """A small net heating a - c T0 about T0: T - T0 = (a - c T0) tau (1 - exp(-t / tau)), tau = 1 / (4 b T0^3 + c),
    without the wall term (c = 0) and with one as stiff as the radiation."""
    b, t0 = heating.cooling_per_length(mars), 300.0
    c = wall_share * 4 * b * t0**3
    tau = 1.0 / (4 * b * t0**3 + c)
    assert tau == pytest.approx(heating.radiative_time_constant_s(mars, t0) / (1.0 + wall_share), rel=1e-12)
    net = 1e-5 * t0 / tau  # a rise of 1e-5 T0: the linearisation holds to about that
    times = np.linspace(0.0, 3 * tau, 301)
    incident, wall = np.full((301, 1), net + c * t0), np.full((301, 1), c)
    temperatures, _ = _balance(times, incident, b, t0, tau / 2000, wall)
    rise = net * tau * (1.0 - np.exp(-times / tau))
    np.testing.assert_allclose(temperatures[1:, 0] - t0, rise[1:], rtol=2e-3)


def test_in_vacuum_the_tether_stays_at_its_start_temperature(mars):
    m = mars.replace(periapsis_radius_m=6 * mars.body.radius_m, tether_initial_temperature_K=250.0)
    result = simulate(m)
    assert np.all(result.history.tether_temperature_K == 250.0)
    s = result.summary
    assert s.peak_tether_temperature_K == 250.0 and s.peak_probe_heat_rate_W_m2 == 0.0 and s.outcome == "escape"


def test_a_temperature_column_heats_the_tether_as_the_formula_says(mars, tmp_path):
    """The shipped Mars table with a temperature column: at the exponential's own isothermal temperature the
    tether's temperatures are those without the column; a hotter gas brings more enthalpy, so a hotter tether
    (and a colder one a cooler tether); the flight itself is the same to the bit."""
    table = atmosphere.read_table("mars-exponential")
    plain = simulate(mars.replace(atmosphere_table="mars-exponential"))

    def flown_at(temperature_K):
        path = tmp_path / f"mars-{temperature_K:g}K.csv"
        atmosphere.write_table(
            path, table.altitude_m, table.density_kg_m3, "test", np.full(table.altitude_m.shape, temperature_K)
        )
        return simulate(mars.replace(atmosphere_table=str(path)))

    isothermal = atmosphere.isothermal_temperature_K(mars.body, mars.atmosphere.scale_height_m)
    same = flown_at(round(isothermal, 6))
    assert np.array_equal(same.history.states, plain.history.states)
    np.testing.assert_allclose(same.history.tether_temperature_K, plain.history.tether_temperature_K, rtol=1e-8)
    hot, cold = flown_at(600.0), flown_at(50.0)
    assert np.array_equal(hot.history.states, plain.history.states)
    assert cold.summary.peak_tether_temperature_K < plain.summary.peak_tether_temperature_K
    assert plain.summary.peak_tether_temperature_K < hot.summary.peak_tether_temperature_K
    heated = plain.history.tether_temperature_K > mars.tether_initial_temperature_K + 1.0
    assert np.all(hot.history.tether_temperature_K[heated] > plain.history.tether_temperature_K[heated])


def test_the_peak_temperature_converges_in_the_output_step(mars):
    """Second order in the frame interval (the heating is linear between frames): 0.26, 0.07, 0.02 K."""
    peaks = [simulate(mars.replace(output_step_s=step)).summary.peak_tether_temperature_K for step in (2, 1, 0.5)]
    finest = simulate(mars.replace(output_step_s=0.25)).summary.peak_tether_temperature_K
    errors = [abs(p - finest) for p in peaks]
    assert errors[0] > errors[1] > errors[2] and errors[1] < 0.1
    assert errors[1] / errors[2] > 3.0


def test_the_peak_temperature_converges_in_the_substep(mars, mars_heated):
    system = build_system(mars)
    h = mars_heated.history
    fine = heating.tether_heating(system, h.time_s, h.states, step_s=heating.THERMAL_STEP_S / 4)
    assert fine.peak_K == pytest.approx(mars_heated.summary.peak_tether_temperature_K, rel=1e-4)


def test_the_peak_temperature_converges_in_rods(mars):
    """The points close on the probe's end, the hottest: 2, 4, 8 rods ever nearer 16, within 0.1 % at 8."""
    peaks = [
        simulate(mars.replace(rods=rods, spring="unstretched")).summary.peak_tether_temperature_K
        for rods in (2, 4, 8, 16)
    ]
    errors = [abs(p - peaks[-1]) for p in peaks[:-1]]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3 * peaks[-1]


def test_heating_does_not_move_the_tether(published):
    """One-way coupling: heated, every published flight is the same to the bit, and so is every Summary number
    beside the heating's own (and the outcome, where the tether overheats)."""
    heating_fields = {*HEATING_FIELDS, "outcome", "compute_time_s"}
    for maneuver in published.values():
        cold, hot = simulate(maneuver), simulate(maneuver.replace(heating="on"))
        assert np.array_equal(cold.history.states, hot.history.states)
        assert cold.history.tether_temperature_K.shape == (cold.history.frames, 0)
        cold_numbers, hot_numbers = cold.summary.as_dict(), hot.summary.as_dict()
        for name, value in cold_numbers.items():
            if name not in heating_fields:
                assert hot_numbers[name] == value, name
        assert all(cold_numbers[name] is None for name in HEATING_FIELDS)


# Numbers that amplify rounding (the kernels' split moved them, as moving alpha0 by one ulp does): the apoapsis
# of an e = 0.9999 orbit (a / (1 - e); 3e-9 for one ulp), the smallest tension (a difference of large forces;
# 1.2e-8) and the tension of rods still swinging at the end of a long flight (1.6e-10 after the split).
ROUNDING_AMPLIFIED = {"apoapsis_radius_m": 1e-7, "min_tension_N": 1e-7, "spin_tension_after_N": 1e-8}


def test_heating_off_gives_the_numbers_of_before(published):
    """Every shipped preset: the outcome and every Summary number as tetherviz gave them before heating existed
    (main at c0a1148; bit for bit on the same kernels, measured; here to 1e-10, as the kernels built ahead of
    time and numba's JIT may contract a multiply-add differently, and the kernels' split rounds differently)."""
    before = json.loads(SUMMARIES_BEFORE_HEATING.read_text())
    for name, numbers in before.items():
        now = simulate(load_preset(name)).summary.as_dict()
        assert now["outcome"] == numbers.pop("outcome"), name
        for key, value in numbers.items():
            if isinstance(value, float):
                rel = ROUNDING_AMPLIFIED.get(key, 1e-10)
                assert now[key] == pytest.approx(value, rel=rel, abs=1e-9), (name, key)
            else:
                assert now[key] == value, (name, key)


def test_a_tether_above_its_service_limit_overheats(mars):
    """The published Mars design, strong enough not to break: its graphite reaches about 739 K, above 673 K."""
    result = simulate(mars.replace(strength_factor=1.1))
    s = result.summary
    assert s.outcome == "overheat" and s.captured and not s.success
    assert s.peak_tether_temperature_K > s.tether_service_temperature_K == 673.0
    assert s.peak_tether_temperature_at_m < 0.05 * mars.tether_length_m  # at the probe's end, the deepest
    assert abs(s.peak_tether_temperature_time_s - s.time_of_closest_approach_s) < 20.0
    text = format_summary(result)
    assert "overheat: the tether gets hotter than its material can stand" in text
    assert "tether temperature peak 739 K" in text and "graphite service limit 673 K" in text
    cool = simulate(mars.replace(strength_factor=1.1, heating="off")).summary
    assert cool.outcome == "captured" and "tether temperature" not in format_summary(
        simulate(mars.replace(heating="off"))
    )


@pytest.mark.parametrize(
    "change, line",
    [
        ({"output_step_s": 10.0}, "output_step_s: 10 s is too coarse with heating on"),
        ({"tether_diameter_m": 1e-300}, "tether_diameter_m: 1e-300 m is thinner than any fibre"),
        ({"heating": "warm"}, "heating: 'warm' is not one of off, on"),
    ],
)
def test_what_heating_cannot_work_with_is_one_line(mars, change, line):
    """The heat balance runs over the output frames (at 4 s within 0.05 %, at 100 s the peak is missed by 40 %)."""
    from tetherviz.core.errors import ParameterError

    with pytest.raises(ParameterError) as caught:
        mars.replace(**change)
    assert str(caught.value).startswith(line) and "\n" not in str(caught.value)
    if "heating" not in change:
        mars.replace(heating="off", **change)  # only with heating on
