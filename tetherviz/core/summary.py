"""The derived quantities of a flown maneuver: outcome, peaks, closest approach, propellant."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import _layout as layout
from .dynamics import StepSamples, TetherSystem
from .environment import G0
from .heating import TetherHeating, heat_load_J_m2, probe_heat_rates_from_samples
from .kepler import OrbitElements, orbit_elements
from .params import Maneuver, wrap_deg
from .recovery import SpinAndOrbit
from .result import BREAK_TOLERANCE, Summary, apoapsis_within, in_compression

ISP_S = 300.0
TRANSIENT_TIME_CONSTANTS = 5.0  # T_min and the normal forces skip this many spring time constants of start-up


def propellant_comparison(maneuver: Maneuver) -> tuple[float, float]:
    """Delta-v of an impulsive capture burn at the periapsis radius, and the orbiter's propellant."""
    mu = maneuver.body.mu_m3_s2
    rp = maneuver.periapsis_radius_m
    delta_v = math.sqrt(maneuver.effective_v_inf_m_s**2 + 2 * mu / rp) - math.sqrt(
        mu * (1 + maneuver.target_eccentricity) / rp
    )
    return delta_v, maneuver.orbiter_mass_kg * (math.exp(delta_v / (G0 * ISP_S)) - 1)


def _parabola(t: np.ndarray, values: np.ndarray, i: int) -> tuple[float, float, float, float]:
    """The parabola through samples i-1, i, i+1, in time from t[i]: value(x) = (curvature x + slope) x
    + values[i]; returns (slope, curvature, x of sample i-1, x of sample i+1)."""
    x0, x2 = float(t[i - 1] - t[i]), float(t[i + 1] - t[i])
    v0, value, v2 = (float(v) for v in values[i - 1 : i + 2])
    left, right = (value - v0) / -x0, (v2 - value) / x2
    curvature = (right - left) / (x2 - x0)
    return left - curvature * x0, curvature, x0, x2


def _peak(t: np.ndarray, values: np.ndarray, index: int) -> tuple[float, float]:
    """Refine a sampled extremum (time, value) by the parabola through it and its neighbours."""
    if 0 < index < len(t) - 1:
        slope, curvature, x0, x2 = _parabola(t, values, index)
        if curvature != 0.0 and x0 <= (at := -slope / (2.0 * curvature)) <= x2:
            return float(t[index]) + at, (curvature * at + slope) * at + float(values[index])
    return float(t[index]), float(values[index])


def _side_peak(t: np.ndarray, values: np.ndarray, side: np.ndarray, clamp, split: float) -> float:
    """The largest value on one side of `split`: the parabola through its sample and the two beside it,
    at its vertex or at `split` when the vertex lies across it (`clamp` is min before, max after).

    Each side's peak is a smooth function of the design where their maximum, F_max, is not: the
    optimiser constrains both.
    """
    indices = np.flatnonzero(side)
    if len(indices) == 0:  # a run that stopped at closest approach: its last sample
        return float(values[-1])
    i = int(indices[np.argmax(values[indices])])
    if not 0 < i < len(t) - 1:
        return float(values[i])
    slope, curvature, x0, x2 = _parabola(t, values, i)
    if curvature >= 0.0:
        return float(values[i])
    at = min(max(clamp(-slope / (2.0 * curvature), split - t[i]), x0), x2)
    return (curvature * at + slope) * at + float(values[i])


def _interp_quadratic(t: np.ndarray, values: np.ndarray, index: int, at: float) -> float:
    """The parabola through three samples around `index`, at time `at`."""
    if len(t) < 3:
        return float(np.interp(at, t, values))
    middle = min(max(index, 1), len(t) - 2)
    slope, curvature, _, _ = _parabola(t, values, middle)
    x = at - float(t[middle])
    return (curvature * x + slope) * x + float(values[middle])


def _closest_approach(t: np.ndarray, samples: StepSamples) -> tuple[float, float, float, float]:
    """The probe's closest approach: (its time, the probe's altitude, alpha_min in deg, the clearance)."""
    altitude = samples.column(layout.SAMPLE_ALTITUDE_PROBE)
    i_ca = int(np.argmin(altitude))
    t_ca, min_alt = _peak(t, altitude, i_ca)
    alpha_unwrapped = np.unwrap(samples.column(layout.SAMPLE_TETHER_ANGLE))
    alpha_min = float(wrap_deg(math.degrees(_interp_quadratic(t, alpha_unwrapped, i_ca, t_ca))))
    clearance = _interp_quadratic(t, samples.column(layout.SAMPLE_CLEARANCE), i_ca, t_ca)
    return t_ca, min_alt, alpha_min, clearance


def _max_tensions(t: np.ndarray, samples: StepSamples, t_ca: float) -> tuple[float, float, float]:
    """F_max, and the largest tension before and after the closest approach at `t_ca`."""
    tension_max = samples.column(layout.SAMPLE_TENSION_MAX)
    i_max = int(np.argmax(tension_max))
    f_max = max(_peak(t, tension_max, i_max)[1], float(tension_max[i_max]))
    peak_before = _side_peak(t, tension_max, t <= t_ca, min, t_ca)
    peak_after = _side_peak(t, tension_max, t > t_ca, max, t_ca)
    return f_max, peak_before, peak_after


def _min_tension(t: np.ndarray, samples: StepSamples, settled: np.ndarray) -> float:
    """T_min over the samples past the start-up transient (`settled`)."""
    tension_min = samples.column(layout.SAMPLE_TENSION_MIN)
    idx = np.flatnonzero(settled)
    i_min = idx[int(np.argmin(tension_min[idx]))]
    t_min = float(tension_min[i_min])
    if i_min > idx[0]:
        t_min = min(t_min, _peak(t, tension_min, i_min)[1])
    return t_min


def _outcome(status: int, captured: bool, f_max: float, t_min: float, breaking_load_N: float, overheated: bool) -> str:
    """One of OUTCOMES, the first that applies in their order of precedence."""
    if status == layout.IMPACT:
        return "surface impact"
    if f_max > breaking_load_N * (1.0 + BREAK_TOLERANCE):
        return "break"
    if overheated:
        return "overheat"
    if in_compression(t_min, breaking_load_N):
        return "compression"
    return "captured" if captured else "escape"


def _message(status: int, t: np.ndarray, frame_times: np.ndarray) -> str:
    """Why the run ended where it did, when that is not the exit from the atmosphere."""
    if status == layout.IMPACT:
        return f"surface impact at t = {t[-1]:.1f} s: the run stopped there"
    if status == layout.TIME_LIMIT:
        return "the centre of mass had not left the atmosphere by the time limit; final orbit read there"
    if status == layout.OVERSTRETCHED:
        return (
            f"the spring stretched past the tether's length at t = {frame_times[-1]:.1f} s "
            "(no material survives such a strain): the run stopped there"
        )
    return ""  # formatted only when said: a study's every case reaches here


def _largest(samples: StepSamples, column: int, where: np.ndarray) -> float:
    """The largest magnitude of one sampled quantity over the samples `where`."""
    return float(np.abs(samples.column(column)[where]).max())


def _heating_fields(system: TetherSystem, samples: StepSamples, tether: TetherHeating | None) -> dict:
    """The Summary's heating fields (none given, their defaults None, when the flight was not heated): the probe's
    peak heat rate and heat load from the integrator's samples, the tether's peak from its heat balance."""
    if tether is None:
        return {}
    t, rates = probe_heat_rates_from_samples(system, samples)
    return {
        "peak_probe_heat_rate_W_m2": _peak(t, rates, int(np.argmax(rates)))[1],
        "probe_heat_load_J_m2": heat_load_J_m2(t, rates),
        "peak_tether_temperature_K": tether.peak_K,
        "peak_tether_temperature_at_m": tether.peak_at_m,
        "peak_tether_temperature_time_s": tether.peak_time_s,
        "tether_service_temperature_K": system.maneuver.material_data.max_service_temperature_K,
    }


@dataclass(frozen=True)
class FlownFrames:
    """What a summary reads of a flight's output frames: their times, and `spin_and_orbit(rows)` at two of them
    (recovering those, not all)."""

    time_s: np.ndarray
    spin_and_orbit: Callable[[list[int]], SpinAndOrbit]


def _settled_and_last(flown: FlownFrames, skip: float) -> SpinAndOrbit:
    """`SpinAndOrbit` at the first output frame once the transient (`skip` s) has passed and at the last one: the spin
    tensions before and after, and the final orbit."""
    times = flown.time_s
    frames_after = np.flatnonzero(times >= times[0] + skip)
    return flown.spin_and_orbit([int(frames_after[0]) if len(frames_after) else 0, len(times) - 1])


def summarise(
    system: TetherSystem,
    flown: FlownFrames,
    samples: StepSamples,
    status: int,
    compute_time: float,
    tether_heating: TetherHeating | None = None,
    guidance: dict | None = None,
) -> tuple[Summary, OrbitElements]:
    """The summary of a flown maneuver; `status` says how the run ended (exit, impact, time limit, overstretch);
    `tether_heating` is the tether's heat balance of a flight with heating on, `guidance` the Summary's guidance
    fields of a guided flight (`JettisonGuidance.summary_fields`).

    Peaks and the closest approach are read from the integrator's samples (a fixed grid, a sixtieth
    of the pass time scale apart, read from its dense output), so they do not depend on the output
    step; the spin tensions and the final orbit from the output frames.
    """
    m = system.maneuver
    t = samples.column(layout.SAMPLE_TIME)
    t_ca, min_alt, alpha_min, clearance = _closest_approach(t, samples)
    f_max, peak_before, peak_after = _max_tensions(t, samples, t_ca)
    skip = TRANSIENT_TIME_CONSTANTS * system.spring_time_constant_s
    after = t >= t[0] + skip
    settled = after if after.any() else np.ones_like(after)  # a run shorter than the transient: use it all
    t_min = _min_tension(t, samples, settled)
    times = flown.time_s
    spin = _settled_and_last(flown, skip)
    pressure = samples.column(layout.SAMPLE_DYNAMIC_PRESSURE_AT_PROBE)
    orbit = orbit_elements(m.body.mu_m3_s2, spin.cm_position_m[1], spin.cm_velocity_m_s[1])
    delta_v, prop = propellant_comparison(m)
    captured = status != layout.IMPACT and orbit.eccentricity < 1.0
    breaking = m.breaking_load_N
    heating = _heating_fields(system, samples, tether_heating)
    overheated = bool(heating) and heating["peak_tether_temperature_K"] > heating["tether_service_temperature_K"]
    summary = Summary(
        outcome=_outcome(status, captured, f_max, t_min, breaking, overheated),
        captured=captured,
        e_final=orbit.eccentricity,
        apoapsis_radius_m=orbit.apoapsis_radius_m,
        final_periapsis_radius_m=orbit.periapsis_radius_m,
        clearance_m=clearance,
        alpha_min_deg=alpha_min,
        time_of_closest_approach_s=t_ca,
        min_probe_altitude_m=min_alt,
        max_tension_N=f_max,
        max_tension_before_closest_approach_N=peak_before,
        max_tension_after_closest_approach_N=peak_after,
        min_tension_N=t_min,
        breaking_load_N=breaking,
        tension_margin=breaking / f_max if f_max > 0 else math.inf,
        spin_tension_before_N=float(spin.tension_at_orbiter_N[0]),
        spin_tension_after_N=float(spin.tension_at_orbiter_N[1]),
        peak_dynamic_pressure_Pa=_peak(t, pressure, int(np.argmax(pressure)))[1],
        peak_deceleration_probe_g=float(samples.column(layout.SAMPLE_ACCELERATION_PROBE).max()) / G0,
        peak_deceleration_orbiter_g=float(samples.column(layout.SAMPLE_ACCELERATION_ORBITER).max()) / G0,
        max_normal_at_orbiter_N=_largest(samples, layout.SAMPLE_NORMAL_AT_ORBITER, settled),
        max_normal_at_probe_N=_largest(samples, layout.SAMPLE_NORMAL_AT_PROBE, settled),
        max_rod_angle_spread_deg=math.degrees(float(samples.column(layout.SAMPLE_ROD_ANGLE_SPREAD).max())),
        tether_mass_kg=m.tether_mass_kg,
        tether_diameter_m=m.tether_diameter_m,
        delta_v_m_s=delta_v,
        propellant_mass_kg=prop,
        min_tension_ignores_first_s=skip,
        model=m.model,
        rods=m.rods,
        spring=m.spring,
        duration_s=float(times[-1] - times[0]),
        frames=len(times),
        quadrature_points=len(system.nodes),
        spring_time_constant_s=system.spring_time_constant_s,
        compute_time_s=compute_time,
        message=_message(status, t, times),
        apoapsis_limit_m=m.effective_apoapsis_limit_m,
        apoapsis_within_limit=captured and apoapsis_within(orbit.apoapsis_radius_m, m.effective_apoapsis_limit_m),
        **heating,
        **(guidance or {}),
    )
    return summary, orbit
