"""The tether's lumped heat balance, numba-compiled: loaded only when a maneuver flies with heating on, so
that a command without it starts without numba (the kernels built ahead of time leave this out)."""

from __future__ import annotations

import math

from numba import njit

NEWTON_ITERATIONS = 60  # far more than the Newton iteration below ever takes (a few, from the old temperature)
NEWTON_RTOL = 1e-14


@njit(cache=True, nogil=True)
def implicit_euler_step(temperature, heating, cooling, ambient_K, step):
    """T_new from T + step * (heating - cooling (T^4 - ambient^4)), implicit in the radiation.

    g(T) = T + step cooling T^4 - rhs is increasing and convex, and its root lies between the old
    temperature and the equilibrium one, so the step never overshoots the equilibrium, however long
    it is. Newton's method from the old temperature, every iterate kept between the two (so that
    rounding cannot overshoot either: with no heating at the ambient it stays there exactly).
    """
    ambient4 = ambient_K * ambient_K * ambient_K * ambient_K
    equilibrium = math.sqrt(math.sqrt(heating / cooling + ambient4)) if heating > 0.0 else ambient_K
    low, high = min(temperature, equilibrium), max(temperature, equilibrium)
    rhs = temperature + step * (heating + cooling * ambient4)
    t = temperature
    for _ in range(NEWTON_ITERATIONS):
        cube = t * t * t
        change = (t + step * cooling * cube * t - rhs) / (1.0 + 4.0 * step * cooling * cube)
        t = min(max(t - change, low), high)
        if abs(change) <= NEWTON_RTOL * t:
            break
    return t


@njit(cache=True, nogil=True)
def integrate_balance(times, heating, cooling, ambient_K, step_s, temperatures):
    """dT/dt = heating - cooling (T^4 - ambient^4) at every point (columns), from T = ambient at times[0].

    `heating` (frames, points) in K/s at the frames, linear in time between them; substeps of at most
    `step_s`. Fills `temperatures` (frames, points) and returns the peak: (T, its point, its time).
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
                t = implicit_euler_step(t, (1.0 - w) * heating[j - 1, p] + w * heating[j, p], cooling, ambient_K, h)
                if t > peak:
                    peak, peak_point, peak_time = t, p, times[j - 1] + s * h
            temperatures[j, p] = t
    return peak, peak_point, peak_time
