"""Fly one maneuver: from a `Maneuver` to a `ManeuverResult`, exactly as given.

Designing the maneuver (sizing, trim, auto-size) is the design layer's job (`tetherviz.design`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import _layout as layout
from .dynamics import StepSamples, TetherSystem, build_system, initial_state
from .errors import ParameterError, SimulationBudgetError, SimulationCancelled, SimulationError
from .params import TIME_LIMIT_FACTOR, Maneuver
from .recovery import Recovery
from .result import History, ManeuverResult
from .summary import summarise

CHUNK_S = 40.0  # simulated seconds between streamed frames (an unstreamed run goes by SLICE_S alone)
SLICE_S = 0.2  # wall seconds between checks of the budget and of cancellation
# Set once an integrator slice has run in this process: until then a slice's time is mostly loading
# the kernels (on a first run, compiling them), which no run's budget counts.
KERNELS_LOADED = threading.Event()


@dataclass(frozen=True)
class Budget:
    """What one run may take before it is stopped with an error that says what made it slow.

    The wall clock counts the flight, not loading (or, on a first run, compiling) the kernels.
    A run whose pace so far says it would need more than `give_up_factor` times the budget is
    stopped as soon as that is clear (after `judge_after_s`), not when the budget runs out.
    """

    wall_s: float = 60.0
    steps: int = 2_000_000  # accepted and rejected
    judge_after_s: float = 1.0
    give_up_factor: float = 5.0


def _fastest_motions(system: TetherSystem) -> str:
    """The tether's shortest time scales, which the integrator's steps have to follow."""
    m = system.maneuver
    scales = []
    if system.spring_free:
        scales.append(f"the attachment spring's period, {2.0 * math.pi * system.spring_time_constant_s:.3g} s")
    if system.n_rods > 1:
        rod = m.tether_length_m / system.n_rods
        spin_tension = system.reduced_mass_kg * m.spin_rate_rad_s**2 * m.tether_length_m
        crossing = rod * math.sqrt(m.tether_mass_kg / m.tether_length_m / max(spin_tension, 1e-300))
        scales.append(f"a bending wave crossing one {rod:.3g} m rod at the spin tension, {crossing:.3g} s")
    return "; ".join(scales) or "the drag pass at this tolerance"


def _over_budget(system: TetherSystem, budget: Budget, elapsed: float, steps: int, t: float, t_expected: float):
    """The SimulationBudgetError to raise, or None while the run is within its budget."""
    pace = t_expected / max(t, 1e-9)  # whole run / so far
    spent = elapsed > budget.wall_s or steps > budget.steps
    hopeless = elapsed > budget.judge_after_s and (
        elapsed * pace > budget.give_up_factor * budget.wall_s or steps * pace > budget.give_up_factor * budget.steps
    )
    if not (spent or hopeless):
        return None
    forecast = f"; at this pace the whole run would take about {elapsed * pace:.3g} s" if hopeless else ""
    return SimulationBudgetError(
        f"stopped after {elapsed:.1f} s and {steps:,} steps at t = {t:.3g} s of about {t_expected:.0f} s "
        f"(budget {budget.wall_s:g} s, {budget.steps:,} steps){forecast}. The steps averaged {t / max(steps, 1):.3g} s; "
        f"the fastest motions they follow: {_fastest_motions(system)}. Fewer rods, a longer or thicker tether, "
        "or a looser tolerance make a run faster."
    )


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


def _initial_stretch(system: TetherSystem) -> float:
    """The spring's stretch at the start: the prestretch when asked for, if the tether can carry it."""
    m = system.maneuver
    stretch = prestretch(system) if system.spring_free and m.spring == "prestretched" else 0.0
    if stretch > m.tether_length_m:
        raise ParameterError(
            "spring",
            f'"prestretched": the spin tension alone would stretch this tether by {stretch:.3g} m, more than its '
            f"length ({m.tether_length_m:.3g} m); it is far too thin to carry it (tether_diameter_m "
            f"{m.tether_diameter_m:.3g} m)",
        )
    return stretch


def _next_slice(steps: int, taken: int, seconds: float) -> int:
    """Steps for the next integrator call so that it lasts about SLICE_S."""
    if taken < steps or seconds <= 0.0:  # the call ended early: its pace says nothing
        return steps
    return int(min(max(steps * SLICE_S / seconds, 100), 1_000_000))


def simulate(
    maneuver: Maneuver,
    on_frames: Callable[[History, float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    quadrature_points: int | None = None,
    tolerance: float | None = None,
    stream_after_s: float = 0.0,
    budget: Budget = Budget(),
    on_progress: Callable[[float], None] | None = None,
) -> ManeuverResult:
    """Fly the maneuver from its start on the inbound hyperbola until the centre of mass is
    back at the start radius (or the surface is hit, or the time limit passes).

    `on_frames(history_so_far, fraction_done)` is called as frames are computed (streaming),
    once the run has lasted `stream_after_s` (a run done sooner skips the per-chunk recovery);
    `on_progress(fraction_done)` is called every SLICE_S or so (cheap: no frames recovered);
    `cancel()` returning True raises SimulationCancelled within SLICE_S; a run beyond its `budget`
    raises SimulationBudgetError saying what made it slow. A spring stretched past the tether's own
    length (a strain no material survives) ends the run as a break.
    """
    started = time.perf_counter()
    system = build_system(maneuver, quadrature_points=quadrature_points)
    stretch = _initial_stretch(system)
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
    samples = StepSamples()
    done = recovered = 1
    t, h = 0.0, min(1.0, step)
    status = layout.RUNNING
    slice_steps = 200
    flying_since, loading_s = time.perf_counter(), 0.0  # the budget's clock; the kernels' loading is not on it
    while status == layout.RUNNING and t < t_limit:
        if cancel is not None and cancel():
            raise SimulationCancelled("cancelled")
        t_stop = t_limit if on_frames is None else min(t + CHUNK_S, t_limit)  # unstreamed: slices only
        sliced, loading = time.perf_counter(), not KERNELS_LOADED.is_set()
        steps_before = samples.steps
        status, t, h, new_done = system.advance(
            t, y, h, t_stop, out_times, out_states, done, tol, samples, exit_radius, t_before, slice_steps
        )
        if status == layout.STEP_FAILURE:
            raise SimulationError(f"integration failed at t = {t:.3f} s (step size collapsed or state not finite)")
        slice_s = time.perf_counter() - sliced
        slice_steps = _next_slice(slice_steps, samples.steps - steps_before, slice_s)
        if loading:
            loading_s += slice_s
            KERNELS_LOADED.set()
        if status == layout.PAUSED:
            status = layout.RUNNING
        elapsed = time.perf_counter() - started
        flown_s = time.perf_counter() - flying_since - loading_s
        error = _over_budget(system, budget, flown_s, samples.steps, t, 2.0 * t_before)
        if error is not None:
            raise error
        if on_progress is not None:
            on_progress(min(1.0, t / (2.0 * t_before)))
        if system.spring_free and y[system.n_dof - 1] > maneuver.tether_length_m:
            status = layout.OVERSTRETCHED
        if on_frames is not None and elapsed >= stream_after_s:  # recover now, else at the end
            recovery.add(out_times[recovered:new_done].copy(), out_states[recovered:new_done].copy())
            recovered = new_done
            on_frames(recovery.history(), min(1.0, t / (2.0 * t_before)) if status == layout.RUNNING else 1.0)
        done = new_done
    if status == layout.RUNNING:
        status = layout.TIME_LIMIT
    if recovered < done:
        recovery.add(out_times[recovered:done].copy(), out_states[recovered:done].copy())
    hist = recovery.history()
    summary, orbit = summarise(system, hist, samples, status, time.perf_counter() - started)
    extras = {"initial_stretch_m": stretch, "integrator": samples.counters()}
    return ManeuverResult(maneuver=maneuver, history=hist, summary=summary, final_orbit=orbit, extras=extras)
