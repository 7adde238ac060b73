"""The summary's peaks are read from the integrator's own steps: the output step does not move them."""

import numpy as np
import pytest

from tetherviz import load_preset, simulate, with_model

PUBLISHED = ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")
OUTPUT_STEPS_S = (0.5, 1.0, 10.0, 25.0)


@pytest.mark.parametrize("model", ["rigid", "flexible"])
@pytest.mark.parametrize("preset", PUBLISHED)
def test_peaks_do_not_depend_on_the_output_step(preset, model):
    maneuver = with_model(load_preset(preset), model, rods=3)
    summaries = [simulate(maneuver.replace(output_step_s=step)).summary for step in OUTPUT_STEPS_S]
    for name in ("max_tension_N", "min_tension_N", "peak_dynamic_pressure_Pa", "min_probe_altitude_m"):
        values = [getattr(s, name) for s in summaries]
        spread = (max(values) - min(values)) / abs(values[1])
        assert spread < 1e-3, f"{name} over output steps {OUTPUT_STEPS_S}: {values}"
    alphas = [s.alpha_min_deg for s in summaries]
    assert max(alphas) - min(alphas) < 1e-2, alphas


def test_integrator_counts_its_work():
    result = simulate(load_preset("mars-matched"))
    counts = result.extras["integrator"]
    assert counts["accepted"] > 10  # DOP853 steps follow the accuracy demand, not the 1 s output grid
    assert counts["rhs"] >= 6 * (counts["accepted"] + counts["rejected"])


def test_dense_output_between_steps_matches_a_tight_integration():
    """The samples inside a long step come from the step's dense output: check it against the truth."""
    from tetherviz.core import _kernels as kernels
    from tetherviz.core.dynamics import build_system, initial_state

    system = build_system(load_preset("mars-matched"))
    y0 = initial_state(system)
    h = 20.0
    n = len(y0)
    chain, rhs, step = system.chain, kernels.rhs_scratch(system.n_rods), kernels.step_scratch(n)
    k, _, ynew, coefficients = step
    kernels.derivative(y0, chain, rhs, k[0])
    kernels.dop853_step(y0, h, chain, rhs, step)
    kernels.prepare_dense_output(y0, h, chain, rhs, step)
    dense = np.empty(n)
    kernels.dense_output(y0, coefficients, 1.0, dense)
    np.testing.assert_allclose(dense, ynew, rtol=1e-12, atol=1e-9)
    kernels.dense_output(y0, coefficients, 0.5, dense)
    truth = system.integrate(y0, np.array([0.0, h / 2]), 1e-12)[-1]
    position_error = np.abs(dense[:2] - truth[:2]).max()
    assert position_error < 1e-3 * system.maneuver.tether_length_m * 1e-3, position_error


@pytest.mark.parametrize(("model", "rods"), [("rigid", 1), ("flexible", 3)])
def test_the_summary_carries_the_settings_it_was_flown_with(model, rods):
    """The quadrature points and the spring's time constant come with the summary: no one rebuilds the system."""
    from tetherviz.core.dynamics import build_system
    from tetherviz.core.summary import TRANSIENT_TIME_CONSTANTS

    maneuver = with_model(load_preset("mars-matched"), model, rods=rods).replace(output_step_s=10.0)
    system = build_system(maneuver)
    summary = simulate(maneuver).summary
    assert summary.quadrature_points == len(system.nodes)
    assert summary.spring_time_constant_s == system.spring_time_constant_s
    assert (summary.spring_time_constant_s > 0.0) == (model == "flexible")  # locked: no spring, no transient
    assert summary.min_tension_ignores_first_s == TRANSIENT_TIME_CONSTANTS * summary.spring_time_constant_s


def _orbit_with_apoapsis(body, periapsis_m: float, apoapsis_m: float):
    """The orbit of a centre of mass at periapsis, its speed set for the given apoapsis (vis-viva)."""
    from tetherviz.core.kepler import orbit_elements

    speed = np.sqrt(2 * body.mu_m3_s2 * apoapsis_m / (periapsis_m * (periapsis_m + apoapsis_m)))
    return orbit_elements(body.mu_m3_s2, np.array([periapsis_m, 0.0]), np.array([0.0, speed]))


@pytest.mark.parametrize("planet", ["Mars", "Jupiter"])
def test_success_needs_an_orbit_inside_the_sphere_of_influence(planet):
    from tetherviz import get_body
    from tetherviz.core.result import apoapsis_within, is_success

    body = get_body(planet)
    soi = body.sphere_of_influence_m
    for fraction, held in ((0.9, True), (1.1, False)):
        orbit = _orbit_with_apoapsis(body, 1.05 * body.radius_m, fraction * soi)
        assert orbit.eccentricity < 1 and orbit.apoapsis_radius_m == pytest.approx(fraction * soi)
        within = apoapsis_within(orbit.apoapsis_radius_m, soi)
        assert within is held
        assert is_success("captured", within) is held
        assert not is_success("break", within) and not is_success("compression", within)
    assert not apoapsis_within(None, soi)  # an escape: no apoapsis


def test_summary_says_whether_the_planet_holds_the_orbit():
    """The published e_t = 0.9999 at Mars reaches 7e10 m, beyond the 5.8e8 m sphere: captured, not a success."""
    from tetherviz.core.result import format_summary

    strong = load_preset("mars-matched").replace(strength_factor=2.0, output_step_s=10.0)
    summary = simulate(strong).summary
    assert summary.outcome == "captured" and summary.apoapsis_radius_m > 1e10
    assert summary.apoapsis_limit_m == pytest.approx(5.77e8, rel=2e-3)
    assert summary.apoapsis_within_limit is False and not summary.success
    assert "beyond the sphere of influence (577,270 km from the centre): not a success" in format_summary(
        simulate(strong)
    )
    wide = simulate(strong.replace(apoapsis_limit_m=1e11)).summary
    assert wide.apoapsis_limit_m == 1e11 and wide.apoapsis_within_limit and wide.success
    assert wide.outcome == summary.outcome and wide.e_final == summary.e_final  # the outcome stays the paper's


def test_a_summary_without_the_success_fields_still_loads():
    """Recordings written before success rebuild their Summary from a dict without its fields."""
    from tetherviz.core.result import Summary

    fields = simulate(load_preset("mars-matched").replace(output_step_s=10.0)).summary.as_dict()
    for name in ("apoapsis_limit_m", "apoapsis_within_limit"):
        fields.pop(name)
    old = Summary(**fields)
    assert old.apoapsis_within_limit is None and not old.success
