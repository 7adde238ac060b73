"""An independent, straightforward rigid-dumbbell model on scipy's `solve_ivp`.

Centre-of-mass coordinates and one tether angle (the rigid model of docs/model.md), plain numpy, written apart
from the fast N-rod core: it is the baseline of the speed benchmark and the independent
check that the core's N = 1, spring-locked path is the rigid model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .dynamics import build_system, gauss_legendre_01, initial_state
from .kepler import orbit_elements
from .params import TIME_LIMIT_FACTOR, Maneuver, wrap_deg


@dataclass
class RigidReference:
    time_s: np.ndarray
    tension_at_orbiter_N: np.ndarray
    tension_at_probe_N: np.ndarray
    tether_angle_deg: np.ndarray
    e_final: float
    evaluations: int


class RigidDumbbell:
    """Massive uniform bar of length l between two point masses, planar."""

    def __init__(self, m: Maneuver, quadrature_points: int = 16):
        body = m.body
        self.mu = body.mu_m3_s2
        self.atm = body.atmosphere
        self.wind_rate = m.atmosphere_rate_rad_s
        self.m_o, self.m_p, self.m_t = m.orbiter_mass_kg, m.probe_mass_kg, m.tether_mass_kg
        self.length = m.tether_length_m
        self.m_total = self.m_o + self.m_p + self.m_t
        # probe at -d_p, orbiter at +d_o along the tether from the centre of mass
        self.d_o = (self.m_p * self.length + 0.5 * self.m_t * self.length) / self.m_total
        self.d_p = self.length - self.d_o
        nodes, weights = gauss_legendre_01(quadrature_points)
        self.drag_p = 0.5 * m.drag_coefficient * m.probe_area_m2
        self.drag_o = 0.5 * m.drag_coefficient * m.orbiter_area_m2
        # probe, the bar's quadrature points, orbiter: offsets from the centre of mass along the tether
        self.offsets = np.concatenate([[-self.d_p], -self.d_p + nodes * self.length, [self.d_o]])
        self.mass = np.concatenate([[self.m_p], weights * self.m_t, [self.m_o]])
        self.drag = np.concatenate(
            [[self.drag_p], weights * self.length * 0.5 * m.drag_coefficient * m.tether_diameter_m, [self.drag_o]]
        )
        # inertia about the centre of mass: end masses plus the bar
        bar_centre = 0.5 * self.length - self.d_p
        self.inertia = (
            self.m_o * self.d_o**2 + self.m_p * self.d_p**2 + self.m_t * (self.length**2 / 12 + bar_centre**2)
        )
        self.evaluations = 0

    def _loads(self, pos, vel, mass, drag):
        r = np.hypot(pos[..., 0], pos[..., 1])[..., None]
        rho = self.atm.density_ref_kg_m3 * np.exp(-(r - self.atm.radius_ref_m) / self.atm.scale_height_m)
        # drag acts on the velocity relative to the atmosphere turning at self.wind_rate about +z
        airspeed = vel - self.wind_rate * np.stack([-pos[..., 1], pos[..., 0]], axis=-1)
        speed = np.hypot(airspeed[..., 0], airspeed[..., 1])[..., None]
        return -self.mu * mass[..., None] * pos / r**3 - drag[..., None] * rho * speed * airspeed

    def _points(self, state):
        x, y, th, vx, vy, w = state
        e = np.array([math.cos(th), math.sin(th)])
        n = np.array([-math.sin(th), math.cos(th)])
        pos = np.array([x, y]) + self.offsets[:, None] * e
        vel = np.array([vx, vy]) + (self.offsets * w)[:, None] * n
        return pos, vel, e, n

    def _rates(self, state, points):
        pos, vel, _, n = points
        loads = self._loads(pos, vel, self.mass, self.drag)
        force = loads.sum(axis=0)
        torque = np.sum(self.offsets * (loads @ n))  # r x F with r = offset * e
        return np.array(
            [state[3], state[4], state[5], force[0] / self.m_total, force[1] / self.m_total, torque / self.inertia]
        )

    def derivative(self, t, state):
        self.evaluations += 1
        return self._rates(state, self._points(state))

    def end_tensions(self, state):
        """Tension of the bar on each end mass, from the end mass's own equation of motion."""
        points = self._points(state)
        pos, vel, e, n = points
        d = self._rates(state, points)
        offsets = self.offsets
        w, w_dot = state[5], d[5]
        mass = np.array([self.m_p, self.m_o])
        drag = np.array([self.drag_p, self.drag_o])
        ends = np.array([0, -1])
        loads = self._loads(pos[ends], vel[ends], mass, drag)
        acc = d[3:5][None, :] + offsets[ends][:, None] * (w_dot * n - w * w * e)[None, :]
        tether_force = mass[:, None] * acc - loads
        return -tether_force[1] @ e, tether_force[0] @ e


def fly_rigid_reference(m: Maneuver, rtol: float = 1e-10, method: str = "DOP853") -> RigidReference:
    """The rigid maneuver with solve_ivp, from the same start, to the same exit radius."""
    model = RigidDumbbell(m)
    system = build_system(m, spring_free=False)
    y_core = initial_state(system)
    r_cm, v_cm = system.centre_of_mass(y_core)
    theta, theta_rate = y_core[2], y_core[5]
    state0 = np.array([r_cm[0], r_cm[1], theta, v_cm[0], v_cm[1], theta_rate])
    exit_radius = float(np.hypot(*r_cm))

    def leaves(t, s):
        return math.hypot(s[0], s[1]) - exit_radius if t > m.start_before_periapsis_s else -1.0

    # solve_ivp reads an event function's attributes, which mypy does not know a function can have
    leaves.terminal, leaves.direction = True, 1.0  # type: ignore[attr-defined]
    t_end = TIME_LIMIT_FACTOR * m.start_before_periapsis_s
    times = np.arange(0.0, t_end, m.output_step_s)
    scale = np.array([m.tether_length_m, m.tether_length_m, 1.0, 1e3, 1e3, 1e-2])
    sol = solve_ivp(
        model.derivative,
        (0.0, t_end),
        state0,
        method=method,
        t_eval=times,
        events=leaves,
        rtol=rtol,
        atol=rtol * scale,
        dense_output=False,
    )
    states = np.vstack([sol.y.T, sol.y_events[0]]) if sol.t_events[0].size else sol.y.T
    t_all = np.append(sol.t, sol.t_events[0]) if sol.t_events[0].size else sol.t
    tensions = np.array([model.end_tensions(s) for s in states])
    phi = np.arctan2(states[:, 1], states[:, 0])
    alpha = np.degrees(states[:, 2] - phi)
    final = states[-1]
    return RigidReference(
        time_s=t_all,
        tension_at_orbiter_N=tensions[:, 0],
        tension_at_probe_N=tensions[:, 1],
        tether_angle_deg=wrap_deg(alpha),
        e_final=orbit_elements(model.mu, final[:2], final[3:5]).eccentricity,
        evaluations=model.evaluations,
    )
