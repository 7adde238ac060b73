"""Tabulated atmospheres (`atmosphere_table`) and the density perturbation correlated in altitude
(`density_perturbation`): the spline of ln rho, its continuation, the kernels' density, drag at one instant,
flights on tables, the random profile's statistics, and one-line refusals of bad tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherviz import simulate
from tetherviz.core import _kernels as core
from tetherviz.core import atmosphere
from tetherviz.core.dynamics import build_system, gauss_legendre_01
from tetherviz.core.errors import ParameterError
from tetherviz.core.params import field_rows
from tetherviz.core.presets import load_preset

TABLE_TOLERANCE = 1e-10  # the shipped exponential tables hold 13 digits: the exponential to this


@pytest.fixture(scope="module")
def mars(published):
    return published["mars-matched"]


def _two_scale_heights(mars, altitude_m):
    """A density that is no exponential: two of them, with scale heights 8.3 and 20 km, crossing near 150 km."""
    return 1e-2 * np.exp(-altitude_m / 8.3e3) + 4e-6 * np.exp(-altitude_m / 20e3)


def _write(path, altitude_m, density):
    atmosphere.write_table(path, altitude_m, density, "test table")
    return str(path)


def _par(maneuver):
    return build_system(maneuver).par


def test_the_spline_passes_through_every_row(mars, tmp_path):
    """Uneven rows of a density that is no exponential: the density at every node is the row's, to rounding."""
    altitude = np.cumsum(np.random.default_rng(3).uniform(1e3, 6e3, 60))
    density = _two_scale_heights(mars, altitude)
    par = _par(mars.replace(atmosphere_table=_write(tmp_path / "t.csv", altitude, density)))
    at_nodes = atmosphere.density(mars.body.radius_m + altitude, par)
    assert at_nodes == pytest.approx(density, rel=1e-12)


def test_the_shipped_exponential_table_is_the_exponential_everywhere(mars):
    """Between its rows and beyond them (continued at the end's scale height), to TABLE_TOLERANCE."""
    table = atmosphere.read_table("mars-exponential")
    radius = mars.body.radius_m + np.linspace(table.altitude_m[0] - 20e3, table.altitude_m[-1] + 50e3, 5001)
    tabulated = atmosphere.density(radius, _par(mars.replace(atmosphere_table="mars-exponential")))
    assert tabulated == pytest.approx(atmosphere.density(radius, _par(mars)), rel=TABLE_TOLERANCE)


def test_the_spline_converges_at_fourth_order(mars, tmp_path):
    """Halving the spacing of a two-scale-height table divides the error between nodes by about 16."""
    fine = np.linspace(20e3, 300e3, 2801)
    errors = []
    for rows in (15, 29, 57):  # spacings 20, 10 and 5 km
        altitude = np.linspace(0.0, 320e3, rows)
        path = _write(tmp_path / f"t{rows}.csv", altitude, _two_scale_heights(mars, altitude))
        par = _par(mars.replace(atmosphere_table=path))
        exact = _two_scale_heights(mars, fine)
        errors.append(np.max(np.abs(atmosphere.density(mars.body.radius_m + fine, par) / exact - 1.0)))
    assert errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10
    assert errors[2] < 1e-5


def test_beyond_the_table_the_density_goes_on_at_the_end_scale_height(mars, tmp_path):
    altitude = np.linspace(50e3, 150e3, 21)
    par = _par(mars.replace(atmosphere_table=_write(tmp_path / "t.csv", altitude, _two_scale_heights(mars, altitude))))
    top = mars.body.radius_m + altitude[-1]
    end_scale_height = float(atmosphere.local_scale_height_m(top, par))
    above = atmosphere.density(top + 30e3, par) / atmosphere.density(top, par)
    assert above == pytest.approx(math.exp(-30e3 / end_scale_height), rel=1e-12)
    assert 8.3e3 < end_scale_height < 20e3


def test_the_kernels_density_is_the_arrays_density(mars, tmp_path):
    """`_kernels.density` (compiled) and `atmosphere.density` (numpy), the one definition, on a table, a
    perturbed exponential and the exponential itself, inside and outside the table."""
    altitude = np.linspace(40e3, 200e3, 33)
    table = _write(tmp_path / "t.csv", altitude, _two_scale_heights(mars, altitude))
    radius = mars.body.radius_m + np.linspace(0.0, 400e3, 997)
    for m in (mars, mars.replace(atmosphere_table=table), mars.replace(density_perturbation=0.2)):
        par = _par(m)
        compiled = np.array([core.density(r, par, core.air_of(par)) for r in radius])
        assert compiled == pytest.approx(atmosphere.density(radius, par), rel=1e-13)


def test_drag_at_one_instant_on_a_table_row(mars, tmp_path):
    """The probe at a row's altitude feels -1/2 C_D S rho_row |v| v, rho_row the row's density as written; the
    rod's load is the integral of gravity and drag on the tabulated density."""
    altitude = np.linspace(60e3, 120e3, 13)
    density = _two_scale_heights(mars, altitude)
    system = build_system(mars.replace(atmosphere_table=_write(tmp_path / "t.csv", altitude, density)))
    par = system.par
    row = 5
    position = np.array([mars.body.radius_m + altitude[row], 0.0])
    velocity = np.array([-300.0, 5200.0])
    state = np.array([*position, math.radians(30.0), *velocity, -0.02])
    force, moment, orbiter_load, probe_load = np.empty((1, 2)), np.empty((1, 2)), np.empty(2), np.empty(2)
    core.rod_loads(state, system.chain._replace(n_rods=1, spring_free=0), force, moment, orbiter_load, probe_load)
    rho_row = float(f"{density[row]:.12e}")  # as the file holds it
    gravity = -par[core.MU] * mars.probe_mass_kg * position / np.hypot(*position) ** 3
    drag = -par[core.DRAG_PROBE] * rho_row * np.hypot(*velocity) * velocity
    assert probe_load == pytest.approx(gravity + drag, rel=1e-12)

    # the rod's own rule to rounding; 64 points to 1e-6 (a spline is C2 only: the rule converges algebraically)
    for (nodes, weights), tolerance in (((system.nodes, system.weights), 1e-12), (gauss_legendre_01(64), 1e-6)):
        assert force[0] == pytest.approx(_rod_load(mars, par, state, nodes, weights), rel=tolerance)


def _rod_load(mars, par, state, nodes, weights):
    """Gravity and drag on the tabulated density, integrated along a rigid rod at `state` by the rule given."""
    length = mars.tether_length_m
    e, n = np.array([math.cos(state[2]), math.sin(state[2])]), np.array([-math.sin(state[2]), math.cos(state[2])])
    points = state[0:2] + (nodes * length)[:, None] * e
    speeds = state[3:5] + (nodes * length * state[5])[:, None] * n
    radii = np.hypot(points[:, 0], points[:, 1])[:, None]
    per_length = -par[core.MU] * par[core.LINEAR_DENSITY] * points / radii**3
    drag = par[core.DRAG_PER_LENGTH] * atmosphere.density(radii, par) * np.linalg.norm(speeds, axis=1, keepdims=True)
    return length * weights @ (per_length - drag * speeds)


def test_a_flight_in_vacuum_is_unchanged_by_a_table(mars, tmp_path):
    """Far above any table the density underflows to 0, as the exponential's does: the same flight, bit for bit."""
    m = mars.replace(periapsis_radius_m=6 * mars.body.radius_m)
    altitude = np.linspace(0.0, 300e3, 31)
    tabulated = m.replace(atmosphere_table=_write(tmp_path / "t.csv", altitude, _two_scale_heights(mars, altitude)))
    assert np.array_equal(simulate(tabulated).history.states, simulate(m).history.states)


def test_the_exponential_table_flies_the_exponential_flight(mars):
    """The shipped table of the Mars exponential: e_f, F_max and the pass's extremes to 1e-9 relative."""
    still, tabulated = simulate(mars).summary, simulate(mars.replace(atmosphere_table="mars-exponential")).summary
    for name in ("e_final", "max_tension_N", "peak_dynamic_pressure_Pa", "min_probe_altitude_m", "clearance_m"):
        assert getattr(tabulated, name) == pytest.approx(getattr(still, name), rel=1e-9), name


def test_a_flight_converges_as_its_table_is_refined(mars, tmp_path):
    """The two-scale-height atmosphere tabulated every 8, 4 and 2 km: e_f's changes shrink by more than 8 each
    halving (the spline's fourth order), and the finest table flies within 1e-6 of the next."""
    e_final = []
    for rows in (41, 81, 161):
        altitude = np.linspace(0.0, 320e3, rows)
        path = _write(tmp_path / f"t{rows}.csv", altitude, _two_scale_heights(mars, altitude))
        e_final.append(simulate(mars.replace(atmosphere_table=path, tolerance=1e-11)).summary.e_final)
    coarse, fine = abs(e_final[0] - e_final[1]), abs(e_final[1] - e_final[2])
    assert coarse / fine > 8 and fine < 1e-6 * abs(e_final[2])


def test_a_preset_names_a_table_beside_it(mars, tmp_path):
    altitude = np.linspace(0.0, 300e3, 31)
    _write(tmp_path / "profile.csv", altitude, _two_scale_heights(mars, altitude))
    (tmp_path / "p.toml").write_text('extends = "mars-matched"\natmosphere_table = "profile.csv"\n')
    assert load_preset(tmp_path / "p.toml").atmosphere_table == str((tmp_path / "profile.csv").resolve())


@pytest.mark.parametrize(
    ("text", "said"),
    [
        (None, "no such file"),
        ("altitude_m,density_kg_m3\n0,1e-2\n1000,1e-3\n", "has 2 rows"),
        ("0,1e-2\n2000,1e-3\n1000,1e-4\n", "altitudes do not increase at row 3"),
        ("0,1e-2\n1000,0\n2000,1e-4\n", "density 0 kg/m^3 is not positive"),
        ("0,1e-2\n1000,abc\n2000,1e-4\n", "line 2"),
        ("0,1e-2,200\n1000,1e-3\n2000,1e-4\n", "line 2"),
        ("0,1e-2\n1000,nan\n2000,1e-4\n", "finite"),
        ("0,1e-2,200\n1000,1e-3,0\n2000,1e-4,180\n", "temperature 0 K is not positive"),
    ],
)
def test_a_bad_table_is_one_line_naming_the_field_and_the_form(mars, tmp_path, text, said):
    path = tmp_path / "bad.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ParameterError) as caught:
        mars.replace(atmosphere_table=str(path))
    message = str(caught.value)
    assert caught.value.field == "atmosphere_table" and said in message and "\n" not in message
    assert "altitude_m, density_kg_m3[, temperature_K]" in message


def test_the_exponential_has_the_temperature_its_scale_height_implies(mars):
    """Mars by hand: g(r_ref) = 42828.37e9 / 3477.8e3^2 = 3.54097 m/s^2, R = 8.314462618 / 43.34e-3 = 191.843
    J/(kg K), so T = g H / R = 3.54097 * 8300 / 191.843 = 153.199 K; a scale height 10 % larger, 10 % hotter."""
    assert atmosphere.isothermal_temperature_K(mars.body, 8300.0) == pytest.approx(153.199, rel=1e-5)
    radius = mars.body.radius_m + np.array([60e3, 100e3, 200e3])
    assert atmosphere.free_stream_temperature_K(mars, radius) == pytest.approx(153.199, rel=1e-5)
    warmer = atmosphere.free_stream_temperature_K(mars.replace(scale_height_factor=1.1), radius)
    assert warmer == pytest.approx(1.1 * 153.199, rel=1e-5)
    table = mars.replace(atmosphere_table="mars-exponential")  # no temperature column: the exponential's
    assert atmosphere.free_stream_temperature_K(table, radius) == pytest.approx(153.199, rel=1e-5)


def test_the_temperature_column_is_splined_and_held_beyond_the_rows(mars, tmp_path):
    """ln T through every row (at the rows' radii), the end rows' temperatures beyond them."""
    altitude = np.linspace(50e3, 150e3, 11)
    temperature = np.round(140.0 + 60.0 * np.sin(altitude / 30e3) ** 2, 6)  # as the file holds them
    path = tmp_path / "t.csv"
    atmosphere.write_table(path, altitude, _two_scale_heights(mars, altitude), "test table", temperature)
    m = mars.replace(atmosphere_table=str(path))
    at_rows = atmosphere.free_stream_temperature_K(m, mars.body.radius_m + altitude)
    assert at_rows == pytest.approx(temperature, rel=1e-12)
    beyond = atmosphere.free_stream_temperature_K(m, mars.body.radius_m + np.array([0.0, 40e3, 160e3, 400e3]))
    assert beyond == pytest.approx(temperature[[0, 0, -1, -1]], rel=1e-12)
    between = atmosphere.free_stream_temperature_K(m, mars.body.radius_m + altitude[:-1] + 5e3)
    assert np.all((between > 130.0) & (between < 210.0))


def test_a_table_knows_its_file_by_sha256_and_a_restored_one_is_checked_as_a_file(mars, tmp_path):
    """`sha256sum FILE`; a table restored whole is found under its name where no file is, refused as a file is."""
    import hashlib

    altitude = np.linspace(50e3, 150e3, 11)
    path = _write(tmp_path / "t.csv", altitude, _two_scale_heights(mars, altitude))
    table = atmosphere.read_table(path)
    assert table.sha256 == hashlib.sha256((tmp_path / "t.csv").read_bytes()).hexdigest()
    name = str(tmp_path / "elsewhere.csv")
    rows = {"altitude_m": list(table.altitude_m), "density_kg_m3": list(table.density_kg_m3), "temperature_K": None}
    atmosphere.restore_table(name, **rows, notes=table.notes, sha256=table.sha256)
    assert atmosphere.read_table(name).sha256 == table.sha256
    assert atmosphere.density(
        mars.body.radius_m + altitude, _par(mars.replace(atmosphere_table=name))
    ) == pytest.approx(_two_scale_heights(mars, altitude), rel=1e-12)
    with pytest.raises(ParameterError, match="altitudes do not increase"):
        atmosphere.restore_table(name, **{**rows, "altitude_m": rows["altitude_m"][::-1]}, notes="", sha256="0")
    with pytest.raises(ParameterError, match="not columns of numbers of one length"):
        atmosphere.restore_table(name, **{**rows, "altitude_m": rows["altitude_m"][1:]}, notes="", sha256="0")


def test_the_field_listing_names_the_new_fields():
    rows = {r["name"]: r for r in field_rows()}
    assert "mars-exponential" in rows["atmosphere_table"]["allowed"] and rows["atmosphere_table"]["default"] == '""'
    assert rows["density_perturbation"]["allowed"] == "[0, 1]" and rows["density_perturbation"]["default"] == "0"
    assert rows["density_perturbation_length_m"]["unit"] == "m"
    assert rows["density_perturbation_length_m"]["allowed"] == "[1000, 1e+06]"
    assert rows["density_perturbation_seed"]["default"] == "0"


def test_the_perturbation_has_its_stated_statistics():
    """Over 4000 seeds: mean 0 and standard deviation the amplitude at any altitude, correlation e^-1 at one
    correlation length (and e^-4 at two), each within its sampling error."""
    amplitude, length = 0.2, 8e3
    altitude = np.array([100e3, 100e3 + length, 100e3 + 2 * length])
    draws = np.array([atmosphere.perturbation(altitude, amplitude, length, seed) for seed in range(4000)])
    assert np.abs(draws.mean(axis=0)).max() < 4 * amplitude / math.sqrt(4000)
    assert draws.std(axis=0) == pytest.approx(amplitude, rel=0.05)
    correlation = np.corrcoef(draws.T)
    assert correlation[0, 1] == pytest.approx(math.exp(-1.0), abs=0.05)
    assert correlation[0, 2] == pytest.approx(math.exp(-4.0), abs=0.05)


def test_the_same_seed_gives_the_same_profile_and_another_seed_another(mars):
    one, same, other = (_par(mars.replace(density_perturbation=0.1, density_perturbation_seed=s)) for s in (7, 7, 8))
    assert np.array_equal(one, same) and not np.array_equal(one, other)


def test_the_perturbed_density_is_the_exponential_times_exp_of_the_profile(mars):
    m = mars.replace(density_perturbation=0.1, density_perturbation_seed=3, density_perturbation_length_m=5e3)
    par = _par(m)
    radius = par[core.N_PAR : core.N_PAR + int(par[core.TABLE_NODES])]
    profile = atmosphere.perturbation(radius - mars.body.radius_m, 0.1, 5e3, 3)
    assert atmosphere.density(radius, par) == pytest.approx(
        atmosphere.density(radius, _par(mars)) * np.exp(profile), rel=1e-12
    )
