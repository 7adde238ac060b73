"""Fly one maneuver: from a `Maneuver` to a `ManeuverResult`, exactly as given.

Designing the maneuver (sizing, trim, auto-size) is the design layer's job (`tetherviz.design`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from . import _kernels as kernels
from .dynamics import TetherSystem, build_system, initial_state
from .errors import SimulationCancelled, SimulationError
from .params import TIME_LIMIT_FACTOR, Maneuver
from .recovery import Recovery
from .result import History, ManeuverResult
from .summary import summarise

CHUNK_S = 40.0  # simulated seconds between progress reports (and streamed frames)


def prestretch(system: TetherSystem) -> float:
    """Spring stretch that carries the spin tension of the straight tether at the start."""
    locked = build_system(system.maneuver, spring_free=False, quadrature_points=len(system.nodes))
    stretch = 0.0
    for _ in range(4):  # the stretch moves the centre of mass, which changes the tension a little
        y = initial_state(locked, stretch=0.0)
        recovery = Recovery(locked.lengthened(stretch))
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
    tol = tolerance or maneuver.tolerance
    recovery = Recovery(system)
    recovery.add(out_times[:1].copy(), out_states[:1])
    done = recovered = 1
    t, h = 0.0, min(1.0, step)
    status = kernels.RUNNING
    while status == kernels.RUNNING and t < t_limit:
        if cancel is not None and cancel():
            raise SimulationCancelled("cancelled")
        t_stop = min(t + CHUNK_S, t_limit)
        status, t, h, new_done = system.advance(
            t, y, h, t_stop, out_times, out_states, done, tol, exit_radius, t_before
        )
        if status == kernels.STEP_FAILURE:
            raise SimulationError(f"integration failed at t = {t:.3f} s (step size collapsed or state not finite)")
        if on_frames is not None and time.perf_counter() - started >= stream_after_s:  # recover now, else at the end
            recovery.add(out_times[recovered:new_done].copy(), out_states[recovered:new_done].copy())
            recovered = new_done
            on_frames(recovery.history(), min(1.0, t / (2.0 * t_before)) if status == kernels.RUNNING else 1.0)
        done = new_done
    if status == kernels.RUNNING:
        status = kernels.TIME_LIMIT
    if recovered < done:
        recovery.add(out_times[recovered:done].copy(), out_states[recovered:done].copy())
    hist = recovery.history()
    summary, orbit = summarise(system, hist, status, time.perf_counter() - started)
    return ManeuverResult(
        maneuver=maneuver, history=hist, summary=summary, final_orbit=orbit, extras={"initial_stretch_m": stretch}
    )
