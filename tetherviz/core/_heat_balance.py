"""The tether's lumped heat balance, numba-compiled: loaded only when a maneuver flies with heating on, so
that a command without it starts without numba (the kernels built ahead of time leave this out)."""

from __future__ import annotations

import math

from numba import njit

NEWTON_ITERATIONS = 60  # far more than the Newton iterations below ever take (a few)
NEWTON_RTOL = 1e-14


@njit(cache=True, nogil=True)
def equilibrium_temperature(heating, wall_cooling, cooling, ambient_K):
    """The T where heating = wall_cooling T + cooling (T^4 - ambient^4).

    Without the wall term, the fourth root; with it, Newton's method from that root, which lies above this one:
    the left side is increasing and convex in T, so Newton's iterates fall to the root from above.
    """
    if heating <= 0.0 and wall_cooling == 0.0:
        return ambient_K
    ambient4 = ambient_K * ambient_K * ambient_K * ambient_K
    t = math.sqrt(math.sqrt(max(heating / cooling + ambient4, 0.0)))
    if wall_cooling == 0.0:
        return t
    for _ in range(NEWTON_ITERATIONS):
        cube = t * t * t
        change = (cooling * (cube * t - ambient4) + wall_cooling * t - heating) / (4.0 * cooling * cube + wall_cooling)
        t -= change
        if abs(change) <= NEWTON_RTOL * t:
            break
    return t


@njit(cache=True, nogil=True)
def implicit_euler_step(temperature, heating, wall_cooling, cooling, ambient_K, step):
    """T_new from T + step * (heating - wall_cooling T - cooling (T^4 - ambient^4)), implicit in T.

    g(T) = T + step (wall_cooling T + cooling T^4) - rhs is increasing and convex, and its root lies between the
    old temperature and the equilibrium one, so the step never overshoots the equilibrium, however long it is.
    Newton's method from the old temperature, every iterate kept between the two (so that rounding cannot
    overshoot either: with no heating at the ambient it stays there exactly).
    """
    ambient4 = ambient_K * ambient_K * ambient_K * ambient_K
    equilibrium = equilibrium_temperature(heating, wall_cooling, cooling, ambient_K)
    low, high = min(temperature, equilibrium), max(temperature, equilibrium)
    rhs = temperature + step * (heating + cooling * ambient4)
    t = temperature
    for _ in range(NEWTON_ITERATIONS):
        cube = t * t * t
        change = (t + step * (wall_cooling * t + cooling * cube * t) - rhs) / (
            1.0 + step * (wall_cooling + 4.0 * cooling * cube)
        )
        t = min(max(t - change, low), high)
        if abs(change) <= NEWTON_RTOL * t:
            break
    return t


@njit(cache=True, nogil=True)
def integrate_balance(times, heating, wall_cooling, cooling, ambient_K, step_s, temperatures):
    """dT/dt = heating - wall_cooling T - cooling (T^4 - ambient^4) at every point (columns), from T = ambient at
    times[0].

    `heating` (K/s) and `wall_cooling` (1/s), (frames, points), at the frames, linear in time between them:
    the absorbed flux's incident part and its loss per kelvin of the wall (the molecules it re-emits); substeps
    of at most `step_s`. Fills `temperatures` (frames, points) and returns the peak: (T, its point, its time).
    """
    frames, points = heating.shape
    for p in range(points):
        temperatures[0, p] = ambient_K
    peak, peak_point, peak_time = ambient_K, 0, times[0]
    for j in range(1, frames):
        interval = times[j] - times[j - 1]
        substeps = max(1, int(math.ceil(interval / step_s - 1e-9)))
        h = interval / substeps
        for p in range(points):
            t = temperatures[j - 1, p]
            for s in range(1, substeps + 1):
                w = s / substeps
                incident = (1.0 - w) * heating[j - 1, p] + w * heating[j, p]
                loss = (1.0 - w) * wall_cooling[j - 1, p] + w * wall_cooling[j, p]
                t = implicit_euler_step(t, incident, loss, cooling, ambient_K, h)
                if t > peak:
                    peak, peak_point, peak_time = t, p, times[j - 1] + s * h
            temperatures[j, p] = t
    return peak, peak_point, peak_time
