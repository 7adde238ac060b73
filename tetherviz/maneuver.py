"""Fly one maneuver: from a `Maneuver` to a `ManeuverResult` (time history, summary, outcome).

The result object is the single source of truth for everything downstream: the explorer's
scene and plots, recordings, CSV/JSON export. Nothing downstream recomputes physics.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from . import _dynamics as core
from ._version import __version__
from .dynamics import TetherSystem, build_system, gauss_legendre_01, initial_state
from .environment import G0
from .kepler import OrbitElements, orbit_elements
from .params import TIME_LIMIT_FACTOR, Maneuver, wrap_deg

ISP_S = 300.0
CHUNK_S = 40.0  # simulated seconds between progress reports (and streamed frames)
PROFILE_STATIONS = 16  # tension is evaluated at >= this many stations along the tether
OUTCOMES = ("captured", "escape", "surface impact", "compression")


class SimulationError(RuntimeError):
    """The integrator could not continue (step-size collapse, non-finite state)."""


class SimulationCancelled(RuntimeError):
    """A newer request or the user stopped the run."""


@dataclass
class History:
    """Time history of a maneuver, one row per output time. SI units; planar (x, y)."""

    time_s: np.ndarray
    states: np.ndarray  # generalised coordinates and rates (see tetherviz._dynamics)
    cm_position_m: np.ndarray
    cm_velocity_m_s: np.ndarray
    probe_position_m: np.ndarray
    orbiter_position_m: np.ndarray
    joint_positions_m: np.ndarray  # (frames, rods + 1, 2): probe end of rod 1 .. end of rod N
    tension_at_orbiter_N: np.ndarray
    normal_at_orbiter_N: np.ndarray
    tension_at_probe_N: np.ndarray
    normal_at_probe_N: np.ndarray
    hinge_tension_N: np.ndarray  # (frames, rods - 1)
    hinge_normal_N: np.ndarray
    tension_profile_N: np.ndarray  # (frames, stations) tension along the tether, probe -> orbiter
    station_arclength_m: np.ndarray
    force_on_orbiter_N: np.ndarray  # vector force of the tether on the orbiter
    force_on_probe_N: np.ndarray
    drag_on_orbiter_N: np.ndarray
    drag_on_probe_N: np.ndarray
    rod_angles_deg: np.ndarray  # (frames, rods) alpha_i from the local vertical through the CM
    tether_angle_deg: np.ndarray  # alpha of the chord probe -> orbiter
    altitude_orbiter_m: np.ndarray
    altitude_probe_m: np.ndarray
    altitude_cm_m: np.ndarray
    density_at_probe_kg_m3: np.ndarray
    dynamic_pressure_at_probe_Pa: np.ndarray
    deceleration_orbiter_g: np.ndarray
    deceleration_probe_g: np.ndarray
    spring_stretch_m: np.ndarray
    eccentricity: np.ndarray  # osculating eccentricity of the centre of mass

    @property
    def frames(self) -> int:
        return len(self.time_s)

    def rod_angle_spread_deg(self) -> np.ndarray:
        """Per frame, the spread of the rod angles (deg): how far the tether is from straight."""
        return np.ptp(np.degrees(np.unwrap(np.radians(self.rod_angles_deg), axis=1)), axis=1)

    def series(self) -> dict[str, np.ndarray]:
        """Every per-frame quantity as named 1-D columns (for plots and CSV)."""
        out = {}
        for name, value in vars(self).items():
            if name in ("states", "station_arclength_m", "joint_positions_m", "tension_profile_N"):
                continue
            if value.ndim == 1:
                out[name] = value
            elif name.startswith(("rod_angles", "hinge_")):
                for i in range(value.shape[1]):
                    out[f"{name}_{i + 1}"] = value[:, i]
            else:  # planar vectors
                out[f"{name}_x"], out[f"{name}_y"] = value[:, 0], value[:, 1]
        return out


@dataclass
class Summary:
    """Derived quantities of a maneuver (SPEC §1.5, §1.7)."""

    outcome: str
    captured: bool
    e_final: float
    apoapsis_radius_m: float | None
    final_periapsis_radius_m: float
    clearance_m: float
    alpha_min_deg: float
    time_of_closest_approach_s: float
    min_probe_altitude_m: float
    max_tension_N: float
    min_tension_N: float
    breaking_load_N: float
    tension_margin: float  # breaking load / F_max
    spin_tension_before_N: float
    spin_tension_after_N: float
    peak_dynamic_pressure_Pa: float
    peak_deceleration_probe_g: float
    peak_deceleration_orbiter_g: float
    max_normal_at_orbiter_N: float
    max_normal_at_probe_N: float
    max_rod_angle_spread_deg: float
    tether_mass_kg: float
    diameter_m: float
    delta_v_m_s: float
    propellant_mass_kg: float
    min_tension_ignores_first_s: float
    model: str
    rods: int
    spring_start: str
    duration_s: float
    frames: int
    quadrature_points: int
    compute_time_s: float
    message: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class ManeuverResult:
    maneuver: Maneuver
    history: History
    summary: Summary
    final_orbit: OrbitElements
    software_version: str = __version__
    extras: dict = field(default_factory=dict)

    @property
    def outcome(self) -> str:
        return self.summary.outcome

    def summary_json(self) -> str:
        return json.dumps(self.summary.as_dict(), indent=2)

    def to_csv(self) -> str:
        series = self.history.series()
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(series.keys())
        writer.writerows(zip(*(np.asarray(v).tolist() for v in series.values())))
        return buffer.getvalue()


def propellant_comparison(maneuver: Maneuver) -> tuple[float, float]:
    """Delta-v of an impulsive capture burn at the periapsis radius, and the orbiter's propellant."""
    mu = maneuver.body.mu_m3_s2
    rp = maneuver.periapsis_radius_m
    delta_v = math.sqrt(maneuver.v_inf**2 + 2 * mu / rp) - math.sqrt(mu * (1 + maneuver.target_eccentricity) / rp)
    return delta_v, maneuver.orbiter_mass_kg * (math.exp(delta_v / (G0 * ISP_S)) - 1)


def _turned(directions):
    """Unit vectors turned +90 degrees: the positive normal direction."""
    return np.stack([-directions[:, 1], directions[:, 0]], axis=-1)


def split_along(force: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Planar forces (..., 2) split into their parts along and across `direction` (tension, normal)."""
    unit = direction / np.linalg.norm(direction, axis=-1, keepdims=True)
    along = np.sum(force * unit, axis=-1, keepdims=True) * unit
    return along, force - along


class _Recovery:
    """Turns integrator states into history columns, chunk by chunk."""

    def __init__(self, system: TetherSystem):
        self.system = system
        self.subdivisions = max(1, math.ceil(PROFILE_STATIONS / system.n_rods))
        self.sub_nodes, self.sub_weights = gauss_legendre_01(4)
        self.columns: dict[str, list[np.ndarray]] = {}

    def add(self, times: np.ndarray, states: np.ndarray):
        s = self.system
        m = s.maneuver
        frames = len(times)
        n_rods = s.n_rods
        joints = np.empty((frames, n_rods + 1, 2))
        ends = np.empty((frames, 9, 2))
        profile = np.empty((frames, n_rods * self.subdivisions + 1))
        hinge = np.empty((frames, n_rods - 1, 2))
        qdd = np.empty((frames, s.n_dof))
        core.recover_frames(
            states, s.par, n_rods, s.spring_free, s.nodes, s.weights, self.sub_nodes, self.sub_weights,
            self.subdivisions, joints, ends, profile, hinge, qdd,
        )
        cm_pos, cm_vel = ends[:, 7], ends[:, 8]
        phi = np.arctan2(cm_pos[:, 1], cm_pos[:, 0])
        n = s.n_dof
        probe = states[:, 0:2]
        orbiter = ends[:, 0]
        rod_dirs = np.stack([np.cos(states[:, 2 : 2 + n_rods]), np.sin(states[:, 2 : 2 + n_rods])], axis=-1)
        first, last = rod_dirs[:, 0], rod_dirs[:, -1]
        force_orbiter, force_probe = ends[:, 3], ends[:, 4]
        if n_rods > 1:
            bisector = rod_dirs[:, :-1] + rod_dirs[:, 1:]
            bisector /= np.linalg.norm(bisector, axis=-1, keepdims=True)
            hinge_tension = np.sum(hinge * bisector, axis=-1)
            hinge_normal = hinge[..., 1] * bisector[..., 0] - hinge[..., 0] * bisector[..., 1]
        else:
            hinge_tension = hinge_normal = np.empty((frames, 0))
        body = m.body
        atm = body.atmosphere
        r_probe = np.hypot(probe[:, 0], probe[:, 1])
        r_orbiter = np.hypot(orbiter[:, 0], orbiter[:, 1])
        density_probe = atm.density_ref_kg_m3 * np.exp(-(r_probe - atm.radius_ref_m) / atm.scale_height_m)
        speed_probe = np.hypot(ends[:, 2, 0], ends[:, 2, 1])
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
            tension_at_orbiter_N=-np.sum(force_orbiter * last, axis=1),
            normal_at_orbiter_N=np.sum(force_orbiter * _turned(last), axis=1),
            tension_at_probe_N=np.sum(force_probe * first, axis=1),
            normal_at_probe_N=np.sum(force_probe * _turned(first), axis=1),
            hinge_tension_N=hinge_tension,
            hinge_normal_N=hinge_normal,
            tension_profile_N=profile,
            force_on_orbiter_N=force_orbiter,
            force_on_probe_N=force_probe,
            drag_on_orbiter_N=ends[:, 5],
            drag_on_probe_N=ends[:, 6],
            rod_angles_deg=wrap_deg(np.degrees(states[:, 2 : 2 + n_rods] - phi[:, None])),
            tether_angle_deg=wrap_deg(np.degrees(np.arctan2(chord[:, 1], chord[:, 0]) - phi)),
            altitude_orbiter_m=r_orbiter - body.radius_m,
            altitude_probe_m=r_probe - body.radius_m,
            altitude_cm_m=r_cm - body.radius_m,
            density_at_probe_kg_m3=density_probe,
            dynamic_pressure_at_probe_Pa=0.5 * density_probe * speed_probe**2,
            deceleration_orbiter_g=np.hypot(*(force_orbiter + ends[:, 5]).T) / m.orbiter_mass_kg / G0,
            deceleration_probe_g=np.hypot(*(force_probe + ends[:, 6]).T) / m.probe_mass_kg / G0,
            spring_stretch_m=states[:, n - 1] if s.spring_free else np.zeros(frames),
            eccentricity=np.hypot(ex, ey),
        )
        for key, value in columns.items():
            self.columns.setdefault(key, []).append(value)

    def history(self) -> History:
        joined = {k: np.concatenate(v) for k, v in self.columns.items()}
        stations = self.system.n_rods * self.subdivisions + 1
        return History(station_arclength_m=np.linspace(0.0, self.system.maneuver.tether_length_m, stations), **joined)


def _peak(t: np.ndarray, values: np.ndarray, index: int) -> tuple[float, float]:
    """Refine a sampled extremum by the parabola through it and its neighbours."""
    if 0 < index < len(t) - 1:
        t0, t1, t2 = t[index - 1 : index + 2]
        v0, v1, v2 = values[index - 1 : index + 2]
        denom = (t0 - t1) * (t0 - t2) * (t1 - t2)
        a = (t2 * (v1 - v0) + t1 * (v0 - v2) + t0 * (v2 - v1)) / denom
        b = (t2 * t2 * (v0 - v1) + t1 * t1 * (v2 - v0) + t0 * t0 * (v1 - v2)) / denom
        if a != 0.0:
            tv = -b / (2 * a)
            if t0 <= tv <= t2:
                c = v1 - a * t1 * t1 - b * t1
                return float(tv), float(a * tv * tv + b * tv + c)
    return float(t[index]), float(values[index])


def _interp_quadratic(t: np.ndarray, values: np.ndarray, index: int, at: float) -> float:
    lo = min(max(index - 1, 0), len(t) - 3) if len(t) >= 3 else 0
    sl = slice(lo, lo + 3)
    if len(t) < 3:
        return float(np.interp(at, t, values))
    return float(np.polyval(np.polyfit(t[sl] - at, values[sl], 2), 0.0))


def summarise(system: TetherSystem, hist: History, status: int, compute_time: float) -> tuple[Summary, OrbitElements]:
    m = system.maneuver
    t = hist.time_s
    i_ca = int(np.argmin(hist.altitude_probe_m))
    t_ca, min_alt = _peak(t, hist.altitude_probe_m, i_ca)
    alpha_unwrapped = np.degrees(np.unwrap(np.radians(hist.tether_angle_deg)))
    alpha_min = float(wrap_deg(_interp_quadratic(t, alpha_unwrapped, i_ca, t_ca)))
    clearance = _interp_quadratic(t, hist.altitude_orbiter_m - hist.altitude_probe_m, i_ca, t_ca)

    profile = hist.tension_profile_N
    frame_max = profile.max(axis=1)
    i_max = int(np.argmax(frame_max))
    _, f_max = _peak(t, profile[:, int(np.argmax(profile[i_max]))], i_max)
    f_max = max(f_max, float(frame_max[i_max]))
    skip = 5.0 * system.spring_time_constant_s
    after = t >= t[0] + skip
    settled = after if after.any() else np.ones_like(after)  # a run shorter than the transient: use it all
    frame_min = profile.min(axis=1)
    if after.any():
        idx = np.flatnonzero(after)
        i_min = idx[int(np.argmin(frame_min[after]))]
        lo_station = int(np.argmin(profile[i_min]))
        _, t_min = _peak(t, profile[:, lo_station], i_min) if i_min > idx[0] else (0.0, frame_min[i_min])
        t_min = min(t_min, float(frame_min[i_min]))
        spin_before = float(hist.tension_at_orbiter_N[idx[0]])
    else:
        t_min = float(frame_min.min())
        spin_before = float(hist.tension_at_orbiter_N[0])

    mu = m.body.mu_m3_s2
    orbit = orbit_elements(mu, hist.cm_position_m[-1], hist.cm_velocity_m_s[-1])
    delta_v, prop = propellant_comparison(m)
    impact = status == core.IMPACT
    captured = (not impact) and orbit.eccentricity < 1.0
    if impact:
        outcome = "surface impact"
    elif t_min < 0.0:
        outcome = "compression"
    else:
        outcome = "captured" if captured else "escape"
    messages = {
        core.IMPACT: f"surface impact at t = {t[-1]:.1f} s: the run stopped there",
        core.TIME_LIMIT: "the centre of mass had not left the atmosphere by the time limit; final orbit read there",
    }
    breaking = m.breaking_load_N
    _, q_peak = _peak(t, hist.dynamic_pressure_at_probe_Pa, int(np.argmax(hist.dynamic_pressure_at_probe_Pa)))
    angle_spread = hist.rod_angle_spread_deg()
    summary = Summary(
        outcome=outcome,
        captured=captured,
        e_final=orbit.eccentricity,
        apoapsis_radius_m=orbit.apoapsis_radius_m,
        final_periapsis_radius_m=orbit.periapsis_radius_m,
        clearance_m=clearance,
        alpha_min_deg=alpha_min,
        time_of_closest_approach_s=t_ca,
        min_probe_altitude_m=min_alt,
        max_tension_N=f_max,
        min_tension_N=t_min,
        breaking_load_N=breaking,
        tension_margin=breaking / f_max if f_max > 0 else math.inf,
        spin_tension_before_N=spin_before,
        spin_tension_after_N=float(hist.tension_at_orbiter_N[-1]),
        peak_dynamic_pressure_Pa=q_peak,
        peak_deceleration_probe_g=float(hist.deceleration_probe_g.max()),
        peak_deceleration_orbiter_g=float(hist.deceleration_orbiter_g.max()),
        max_normal_at_orbiter_N=float(np.abs(hist.normal_at_orbiter_N[settled]).max()),
        max_normal_at_probe_N=float(np.abs(hist.normal_at_probe_N[settled]).max()),
        max_rod_angle_spread_deg=float(angle_spread.max()),
        tether_mass_kg=m.tether_mass_kg,
        diameter_m=m.tether_diameter_m,
        delta_v_m_s=delta_v,
        propellant_mass_kg=prop,
        min_tension_ignores_first_s=skip,
        model=m.model,
        rods=m.rods,
        spring_start="rigid" if not system.spring_free else m.spring,
        duration_s=float(t[-1] - t[0]),
        frames=len(t),
        quadrature_points=len(system.nodes),
        compute_time_s=compute_time,
        message=messages.get(status, ""),
    )
    return summary, orbit


def prestretch(system: TetherSystem) -> float:
    """Spring stretch that carries the spin tension of the straight tether at the start."""
    locked = build_system(system.maneuver, spring_free=False, quadrature_points=len(system.nodes))
    stretch = 0.0
    for _ in range(4):  # the stretch moves the centre of mass, which changes the tension a little
        y = initial_state(locked, stretch=0.0)
        # locked system flown with the tether lengthened by the stretch
        par = locked.par.copy()
        par[core.L_ROD] = (system.maneuver.tether_length_m + stretch) / system.n_rods
        recovery = _Recovery(TetherSystem(system.maneuver, par, locked.n_rods, 0, locked.nodes, locked.weights, 0.0, 0.0))
        recovery.add(np.zeros(1), y[None, :])
        stretch = float(recovery.columns["tension_at_orbiter_N"][0][0]) / system.spring_stiffness_N_m
    return stretch


def simulate(
    maneuver: Maneuver,
    on_frames: Callable[[History, float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    quadrature_points: int | None = None,
    tolerance: float | None = None,
    stream_after_s: float = 0.0,
) -> ManeuverResult:
    """Fly the maneuver from its start on the inbound hyperbola until the centre of mass is
    back at the start radius (or the surface is hit, or the time limit passes).

    `on_frames(history_so_far, fraction_done)` is called as frames are computed (streaming),
    once the run has lasted `stream_after_s` (a run done sooner skips the per-chunk recovery);
    `cancel()` returning True raises SimulationCancelled at the next chunk.
    """
    started = time.perf_counter()
    if maneuver.auto_size:
        from .sizing import size_tether

        maneuver = size_tether(maneuver).maneuver
    system = build_system(maneuver, quadrature_points=quadrature_points)
    stretch = prestretch(system) if system.spring_free and maneuver.spring == "prestretched" else 0.0
    y = initial_state(system, stretch=stretch)
    t_before = maneuver.start_before_periapsis_s
    t_limit = TIME_LIMIT_FACTOR * t_before
    step = maneuver.output_step_s
    out_times = np.arange(0.0, t_limit + 0.5 * step, step)
    if out_times[-1] < t_limit:
        out_times = np.append(out_times, t_limit)
    out_states = np.empty((len(out_times), len(y)))
    out_states[0] = y
    cm_pos, _ = system.centre_of_mass(y)
    exit_radius = float(np.hypot(*cm_pos))
    scale = system.state_scale()
    tol = tolerance or maneuver.tolerance
    recovery = _Recovery(system)
    recovery.add(out_times[:1].copy(), out_states[:1])
    done = recovered = 1
    t, h = 0.0, min(1.0, step)
    status = core.RUNNING
    while status == core.RUNNING and t < t_limit:
        if cancel is not None and cancel():
            raise SimulationCancelled("cancelled")
        t_stop = min(t + CHUNK_S, t_limit)
        status, t, h, new_done = core.integrate(
            t, y, h, t_stop, out_times, out_states, done, system.par, system.n_rods, system.spring_free,
            system.nodes, system.weights, tol, scale, exit_radius, t_before, 10_000_000, core._A, core._B, core._E,
        )
        if status == core.STEP_FAILURE:
            raise SimulationError(f"integration failed at t = {t:.3f} s (step size collapsed or state not finite)")
        if on_frames is not None and time.perf_counter() - started >= stream_after_s:  # recover now, else at the end
            recovery.add(out_times[recovered:new_done].copy(), out_states[recovered:new_done].copy())
            recovered = new_done
            on_frames(recovery.history(), min(1.0, t / (2.0 * t_before)) if status == core.RUNNING else 1.0)
        done = new_done
    if status == core.RUNNING:
        status = core.TIME_LIMIT
    if recovered < done:
        recovery.add(out_times[recovered:done].copy(), out_states[recovered:done].copy())
    hist = recovery.history()
    summary, orbit = summarise(system, hist, status, time.perf_counter() - started)
    return ManeuverResult(maneuver=maneuver, history=hist, summary=summary, final_orbit=orbit, extras={"initial_stretch_m": stretch})
