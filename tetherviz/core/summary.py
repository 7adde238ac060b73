"""The derived quantities of a flown maneuver: outcome, peaks, closest approach, propellant."""

from __future__ import annotations

import math

import numpy as np

from . import _kernels as kernels
from .dynamics import TetherSystem
from .environment import G0
from .kepler import OrbitElements, orbit_elements
from .params import Maneuver, wrap_deg
from .result import BREAK_TOLERANCE, History, Summary

ISP_S = 300.0


def propellant_comparison(maneuver: Maneuver) -> tuple[float, float]:
    """Delta-v of an impulsive capture burn at the periapsis radius, and the orbiter's propellant."""
    mu = maneuver.body.mu_m3_s2
    rp = maneuver.periapsis_radius_m
    delta_v = math.sqrt(maneuver.v_inf**2 + 2 * mu / rp) - math.sqrt(mu * (1 + maneuver.target_eccentricity) / rp)
    return delta_v, maneuver.orbiter_mass_kg * (math.exp(delta_v / (G0 * ISP_S)) - 1)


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
    """The summary of a flown history; `status` is the integrator's (impact, exit, time limit)."""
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
    impact = status == kernels.IMPACT
    captured = (not impact) and orbit.eccentricity < 1.0
    breaking = m.breaking_load_N
    if impact:
        outcome = "surface impact"
    elif f_max > breaking * (1.0 + BREAK_TOLERANCE):
        outcome = "break"
    elif t_min < 0.0:
        outcome = "compression"
    else:
        outcome = "captured" if captured else "escape"
    messages = {
        kernels.IMPACT: f"surface impact at t = {t[-1]:.1f} s: the run stopped there",
        kernels.TIME_LIMIT: "the centre of mass had not left the atmosphere by the time limit; final orbit read there",
    }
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
