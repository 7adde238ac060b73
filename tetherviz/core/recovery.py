"""From integrator states to the columns of a `History`: kinematics and forces, chunk by chunk."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _layout as layout
from . import atmosphere
from .dynamics import PROFILE_RULE, TetherSystem
from .environment import G0
from .params import wrap_deg
from .result import History


def _turned(directions):
    """Unit vectors turned +90 degrees: the positive normal direction."""
    return np.stack([-directions[:, 1], directions[:, 0]], axis=-1)


class SpinAndOrbit(NamedTuple):
    """What a summary reads of a few frames: the tension at the orbiter, the centre of mass's position and velocity."""

    tension_at_orbiter_N: np.ndarray
    cm_position_m: np.ndarray
    cm_velocity_m_s: np.ndarray


def spin_and_orbit(system: TetherSystem, states: np.ndarray) -> SpinAndOrbit:
    """`SpinAndOrbit` at the frames `states`, recovered alone (as `Recovery.add` recovers them among the others)."""
    ends = system.recover(states, system.profile_subdivisions, *PROFILE_RULE)["ends"]
    return SpinAndOrbit(
        tension_at_orbiter(ends, states, system.n_rods),
        ends[:, layout.END_CM_POSITION],
        ends[:, layout.END_CM_VELOCITY],
    )


def tension_at_orbiter(ends: np.ndarray, states: np.ndarray, n_rods: int) -> np.ndarray:
    """The tether's tension at the orbiter: its force on the orbiter against the last rod's direction."""
    last = states[:, 2 + n_rods - 1]
    force = ends[:, layout.END_FORCE_ON_ORBITER]
    return -(force[:, 0] * np.cos(last) + force[:, 1] * np.sin(last))


class Recovery:
    """Turns integrator states into history columns, chunk by chunk."""

    def __init__(self, system: TetherSystem):
        self.system = system
        self.subdivisions = system.profile_subdivisions
        self.sub_nodes, self.sub_weights = PROFILE_RULE
        self.columns: dict[str, list[np.ndarray]] = {}

    def add(self, times: np.ndarray, states: np.ndarray):
        s = self.system
        m = s.maneuver
        frames = len(times)
        n_rods = s.n_rods
        recovered = s.recover(states, self.subdivisions, self.sub_nodes, self.sub_weights)
        joints, ends, profile, hinge = (recovered[k] for k in ("joints", "ends", "tension_profile", "hinge_force"))
        cm_pos, cm_vel = ends[:, layout.END_CM_POSITION], ends[:, layout.END_CM_VELOCITY]
        phi = np.arctan2(cm_pos[:, 1], cm_pos[:, 0])
        n = s.n_dof
        probe = states[:, 0:2]
        orbiter = ends[:, layout.END_ORBITER_POSITION]
        rod_dirs = np.stack([np.cos(states[:, 2 : 2 + n_rods]), np.sin(states[:, 2 : 2 + n_rods])], axis=-1)
        first, last = rod_dirs[:, 0], rod_dirs[:, -1]
        force_orbiter, force_probe = ends[:, layout.END_FORCE_ON_ORBITER], ends[:, layout.END_FORCE_ON_PROBE]
        drag_orbiter, drag_probe = ends[:, layout.END_DRAG_ON_ORBITER], ends[:, layout.END_DRAG_ON_PROBE]
        if n_rods > 1:
            bisector = rod_dirs[:, :-1] + rod_dirs[:, 1:]
            bisector /= np.linalg.norm(bisector, axis=-1, keepdims=True)
            hinge_tension = np.sum(hinge * bisector, axis=-1)
            hinge_normal = hinge[..., 1] * bisector[..., 0] - hinge[..., 0] * bisector[..., 1]
        else:
            hinge_tension = hinge_normal = np.empty((frames, 0))
        body = m.body
        r_probe = np.hypot(probe[:, 0], probe[:, 1])
        r_orbiter = np.hypot(orbiter[:, 0], orbiter[:, 1])
        density_probe = atmosphere.density(r_probe, s.par)
        # the probe's speed through the air: v - omega x r, omega the atmosphere's rate about +z
        airspeed = ends[:, layout.END_PROBE_VELOCITY] - m.atmosphere_rate_rad_s * np.stack(
            [-probe[:, 1], probe[:, 0]], 1
        )
        speed_probe = np.linalg.norm(airspeed, axis=1)
        chord = orbiter - probe
        mu = body.mu_m3_s2
        # eccentricity vector of the CM osculating orbit
        h = cm_pos[:, 0] * cm_vel[:, 1] - cm_pos[:, 1] * cm_vel[:, 0]
        r_cm = np.hypot(cm_pos[:, 0], cm_pos[:, 1])
        ex = cm_vel[:, 1] * h / mu - cm_pos[:, 0] / r_cm
        ey = -cm_vel[:, 0] * h / mu - cm_pos[:, 1] / r_cm
        columns = dict(
            time_s=times,
            states=states,
            cm_position_m=cm_pos,
            cm_velocity_m_s=cm_vel,
            probe_position_m=probe,
            orbiter_position_m=orbiter,
            joint_positions_m=joints,
            tension_at_orbiter_N=tension_at_orbiter(ends, states, n_rods),
            normal_at_orbiter_N=np.sum(force_orbiter * _turned(last), axis=1),
            tension_at_probe_N=np.sum(force_probe * first, axis=1),
            normal_at_probe_N=np.sum(force_probe * _turned(first), axis=1),
            hinge_tension_N=hinge_tension,
            hinge_normal_N=hinge_normal,
            tension_profile_N=profile,
            force_on_orbiter_N=force_orbiter,
            force_on_probe_N=force_probe,
            drag_on_orbiter_N=drag_orbiter,
            drag_on_probe_N=drag_probe,
            rod_angles_deg=wrap_deg(np.degrees(states[:, 2 : 2 + n_rods] - phi[:, None])),
            tether_angle_deg=wrap_deg(np.degrees(np.arctan2(chord[:, 1], chord[:, 0]) - phi)),
            altitude_orbiter_m=r_orbiter - body.radius_m,
            altitude_probe_m=r_probe - body.radius_m,
            altitude_cm_m=r_cm - body.radius_m,
            density_at_probe_kg_m3=density_probe,
            dynamic_pressure_at_probe_Pa=0.5 * density_probe * speed_probe**2,
            deceleration_orbiter_g=np.hypot(*(force_orbiter + drag_orbiter).T) / m.orbiter_mass_kg / G0,
            deceleration_probe_g=np.hypot(*(force_probe + drag_probe).T) / m.probe_mass_kg / G0,
            spring_stretch_m=states[:, n - 1] if s.spring_free else np.zeros(frames),
            eccentricity=np.hypot(ex, ey),
            tether_temperature_K=np.empty((frames, 0)),  # computed after the flight, with heating on (core.heating)
            probe_area_m2=np.full(frames, s.probe_area_m2),  # as flown: less after a jettison (core.guidance)
        )
        for key, value in columns.items():
            self.columns.setdefault(key, []).append(value)

    def history(self) -> History:
        joined = {k: np.concatenate(v) for k, v in self.columns.items()}
        stations = self.system.n_rods * self.subdivisions + 1
        return History(station_arclength_m=np.linspace(0.0, self.system.maneuver.tether_length_m, stations), **joined)
