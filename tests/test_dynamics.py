"""The equations of motion checked against physics: conservation, Kepler, analytic drag,
an independent rigid model, and convergence in tolerance, quadrature and N."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tetherviz import simulate
from tetherviz.core import _bundles
from tetherviz.core import _kernels as core
from tetherviz.core.dynamics import build_system, initial_state
from tetherviz.core.kepler import hyperbola_state
from tetherviz.core.reference import fly_rigid_reference


def _vacuum(system):
    system.par[core.RHO_REF] = 0.0
    return system


@pytest.fixture(scope="module")
def mars(published):
    return published["mars-matched"]


@pytest.mark.parametrize("rods", [1, 3, 10])
def test_vacuum_conserves_energy_and_angular_momentum(mars, rods):
    m = mars.replace(rods=rods, spring="locked" if rods == 1 else "unstretched", damper=False)
    system = _vacuum(build_system(m))
    states = system.integrate(initial_state(system), np.linspace(0.0, 500.0, 101), tolerance=1e-11)
    energy = np.array([system.energy(s) for s in states])
    momentum = np.array([system.angular_momentum(s) for s in states])
    assert np.abs(energy - energy[0]).max() <= 1e-8 * abs(energy[0])
    assert np.abs(momentum - momentum[0]).max() <= 1e-8 * abs(momentum[0])
    if rods > 1:  # the free spring really oscillates: energy moves between the modes
        assert np.ptp(states[:, system.n_dof - 1]) > 1.0


def test_damper_dissipates_in_vacuum(mars):
    m = mars.replace(rods=3, spring="unstretched", damper=True)
    system = _vacuum(build_system(m))
    states = system.integrate(initial_state(system), np.linspace(0.0, 200.0, 41), tolerance=1e-11)
    energy = np.array([system.energy(s) for s in states])
    assert np.all(np.diff(energy) <= 1e-9 * abs(energy[0]))
    assert energy[-1] < energy[0] - 1.0


def test_near_point_mass_follows_kepler_hyperbola(mars):
    m = mars.replace(tether_length_m=1.0, tether_diameter_m=1e-4, probe_area_m2=0.0)
    system = _vacuum(build_system(m))
    times = np.linspace(0.0, 2 * m.start_before_periapsis_s, 201)
    states = system.integrate(initial_state(system), times, tolerance=1e-12)
    mu = m.body.mu_m3_s2
    worst = 0.0
    for t, state in zip(times, states, strict=False):
        position, _ = system.centre_of_mass(state)
        expected, _ = hyperbola_state(mu, m.periapsis_radius_m, m.effective_v_inf_m_s, t - m.start_before_periapsis_s)
        worst = max(worst, np.linalg.norm(position - expected))
    assert worst < 1e-3  # metres, over 500 s at 5 km/s
    radii = [np.hypot(*system.centre_of_mass(s)[0]) for s in states]
    i = int(np.argmin(radii))
    assert times[i] == pytest.approx(m.start_before_periapsis_s)
    assert radii[i] == pytest.approx(m.periapsis_radius_m, rel=1e-10)


def _drag_on_rod(system, state):
    force = np.empty((1, 2))
    moment = np.empty((1, 2))
    core.rod_loads(state, system.chain._replace(n_rods=1, spring_free=0), force, moment, np.empty(2), np.empty(2))
    return force[0]


@pytest.mark.parametrize("points, rel", [(None, 1e-8), (16, 1e-13)])
def test_uniform_density_drag_equals_analytic(mars, points, rel):
    """A rod moving along itself while it spins: speed sqrt(v^2 + (w s)^2), not a polynomial."""
    rho, v, w = 1e-6, 5000.0, 0.3
    m = mars.replace(probe_area_m2=0.0)
    system = build_system(m, quadrature_points=points)
    system.par[core.MU] = 0.0
    system.par[core.SCALE_HEIGHT] = 1e30
    system.par[core.RHO_REF] = rho
    length, d = m.tether_length_m, m.tether_diameter_m
    state = np.array([4e6, 0.0, 0.0, v, 0.0, w])  # rod along +x, moving along +x
    # int_0^l |u| u ds with u = (v, w s): closed forms of int sqrt(v^2 + w^2 s^2) and s * that
    b = w * length
    along = v * (0.5 * length * math.hypot(v, b) + v * v / (2 * w) * math.asinh(b / v))
    across = ((v * v + b * b) ** 1.5 - v**3) / (3 * w * w) * w
    expected = -0.5 * m.drag_coefficient * d * rho * np.array([along, across])
    assert _drag_on_rod(system, state) == pytest.approx(expected, rel=rel)


def test_quadrature_refinement_changes_forces_below_1e6(mars):
    for m in (mars, mars.replace(rods=3, spring="unstretched")):
        base = simulate(m).history
        fine = simulate(m, quadrature_points=2 * len(build_system(m).nodes)).history
        for name in ("tension_at_orbiter_N", "tension_at_probe_N", "normal_at_orbiter_N"):
            scale = np.abs(getattr(fine, name)).max()
            assert np.abs(getattr(base, name) - getattr(fine, name)).max() <= 1e-6 * scale, name


@pytest.mark.parametrize(
    "case, rotation", [("mars-matched", "none"), ("jupiter-matched", "none"), ("jupiter-matched", "retrograde")]
)
def test_single_locked_rod_is_the_rigid_model(published, case, rotation):
    """The N-rod core with N = 1 and the spring locked against an independent rigid dumbbell (in a
    rotating atmosphere too)."""
    m = published[case].replace(atmosphere_rotation=rotation)
    core_run = simulate(m.replace(tolerance=1e-11))
    reference = fly_rigid_reference(m, rtol=1e-11)
    h = core_run.history
    frames = len(h.time_s) - 1  # both end on the exit event; compare the common output grid
    assert reference.time_s[:frames] == pytest.approx(h.time_s[:frames])
    scale = np.abs(reference.tension_at_orbiter_N).max()
    assert np.abs(h.tension_at_orbiter_N[:frames] - reference.tension_at_orbiter_N[:frames]).max() < 1e-7 * scale
    assert np.abs(h.tension_at_probe_N[:frames] - reference.tension_at_probe_N[:frames]).max() < 1e-7 * scale
    assert np.abs(h.tether_angle_deg[:frames] - reference.tether_angle_deg[:frames]).max() < 1e-5
    assert core_run.summary.e_final == pytest.approx(reference.e_final, abs=1e-9)


def test_stiff_spring_tends_to_the_locked_attachment(mars, monkeypatch):
    """With a hundredfold stiffer material the free spring barely stretches: rigid answers."""
    from tetherviz.core.environment import materials

    graphite = materials()["graphite"]
    stiff = dataclasses.replace(graphite, name="stiff", tensile_modulus_Pa=100 * graphite.tensile_modulus_Pa)
    monkeypatch.setitem(materials(), "stiff", stiff)
    rigid = simulate(mars).summary
    shifts = [
        abs(simulate(mars.replace(spring="prestretched", material=name)).summary.e_final - rigid.e_final)
        for name in ("graphite", "stiff")
    ]
    assert shifts[1] < 0.05 * shifts[0]


def test_forces_balance_across_the_spring(mars):
    """Massless spring: the tether's pull on the orbiter is the spring force K s + C s'."""
    result = simulate(mars.replace(rods=3, spring="unstretched"))
    system = build_system(result.maneuver)
    n = system.n_dof
    h = result.history
    spring_force = (
        system.spring_stiffness_N_m * h.states[:, n - 1] + system.spring_damping_N_s_m * h.states[:, 2 * n - 1]
    )
    assert h.tension_at_orbiter_N == pytest.approx(spring_force, rel=1e-8, abs=1e-6)
    # and the last tether station carries the same force from the other side
    assert h.tension_profile_N[:, -1] == pytest.approx(h.tension_at_orbiter_N, rel=1e-6, abs=1e-6)


def test_convergence_as_tolerance_tightens(mars):
    m = mars.replace(rods=3, spring="unstretched")
    reference = simulate(m, tolerance=1e-13)
    errors = []
    for tol in (1e-6, 1e-8, 1e-10):
        run = simulate(m, tolerance=tol)
        scale = np.abs(reference.history.tension_at_orbiter_N).max()
        errors.append(
            np.abs(run.history.tension_at_orbiter_N[:-1] - reference.history.tension_at_orbiter_N[:-1]).max() / scale
        )
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-7


def test_convergence_in_the_number_of_rods(mars):
    """Cauchy convergence of F_max, e_f and the orbiter tension history: 3 -> 6 -> 12 rods."""
    runs = {n: simulate(mars.replace(rods=n, spring="unstretched")) for n in (3, 6, 12)}
    f = {n: r.summary.max_tension_N for n, r in runs.items()}
    e = {n: r.summary.e_final for n, r in runs.items()}
    assert abs(f[12] - f[6]) < abs(f[6] - f[3])
    assert abs(e[12] - e[6]) < abs(e[6] - e[3])
    assert abs(f[12] - f[6]) < 1e-3 * f[12]


def test_a_step_attempt_says_whether_it_is_accepted_and_what_step_to_try_next(mars):
    """The integrator's step attempt (scipy's `rk_step`): accepted or not, its error norm, the next step
    within [MIN_FACTOR, MAX_FACTOR] of this one."""
    system = build_system(mars)
    y = initial_state(system)
    chain, rhs, step = system.chain, core.rhs_scratch(system.n_rods), core.step_scratch(len(y))
    core.derivative(y, chain, rhs, step[0][0])
    control = _bundles.Control(1e-8, system.state_scale(), math.inf, math.inf, 10)
    accepted, norm, h_next = core.attempt_step(y, 1.0, chain, rhs, control, step)
    assert accepted and norm < 1e-6 and h_next == core.MAX_FACTOR * 1.0  # far inside the tolerance: grows at most 5x
    for h in (100.0, 1000.0):  # too long: shortened, by at most MIN_FACTOR
        accepted, norm, h_next = core.attempt_step(y, h, chain, rhs, control, step)
        assert not accepted and norm > 1.0
        assert core.MIN_FACTOR * h <= h_next < core.SAFETY * h
