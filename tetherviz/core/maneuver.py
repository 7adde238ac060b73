"""Fly one maneuver: from a `Maneuver` to a `ManeuverResult`, exactly as given.

Designing the maneuver (sizing, trim, auto-size) is the design layer's job (`tetherviz.design`).
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import _layout as layout
from .dynamics import StepSamples, TetherSystem, build_system, initial_state
from .errors import ParameterError, SimulationBudgetError, SimulationCancelled, SimulationError
from .guidance import JettisonGuidance
from .heating import tether_heating
from .params import TIME_LIMIT_FACTOR, Maneuver
from .recovery import Recovery, SpinAndOrbit, spin_and_orbit
from .result import History, ManeuverResult
from .summary import FlownFrames, summarise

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


class _SliceClock:
    """Times the integrator's slices: sizes each to last about SLICE_S, and keeps the budget's clock,
    which leaves out the slices that loaded (or compiled) the kernels."""

    def __init__(self):
        self.since = time.perf_counter()
        self.loading_s = 0.0
        self.slice_steps = 200
        self._sliced, self._loading, self._steps_before = self.since, False, 0

    def begin(self, samples: StepSamples) -> None:
        """Call before an integrator call of `slice_steps` steps."""
        self._sliced, self._loading = time.perf_counter(), not KERNELS_LOADED.is_set()
        self._steps_before = samples.steps

    def end(self, samples: StepSamples) -> None:
        """Call after it: sizes the next slice and leaves out this one's time if it loaded the kernels."""
        slice_s = time.perf_counter() - self._sliced
        self.slice_steps = _next_slice(self.slice_steps, samples.steps - self._steps_before, slice_s)
        if self._loading:
            self.loading_s += slice_s
            KERNELS_LOADED.set()

    @property
    def flown_s(self) -> float:
        return time.perf_counter() - self.since - self.loading_s


def _next_slice(steps: int, taken: int, seconds: float) -> int:
    """Steps for the next integrator call so that it lasts about SLICE_S."""
    if taken < steps or seconds <= 0.0:  # the call ended early: its pace says nothing
        return steps
    return int(min(max(steps * SLICE_S / seconds, 100), 1_000_000))


class _Frames:
    """A run's output frames: their times to the time limit `t_limit` (s), their states as the integrator fills
    them (the first is the start), and the frames recovered so far."""

    def __init__(self, system: TetherSystem, y: np.ndarray, t_limit: float):
        self.t_limit = t_limit
        step = system.maneuver.output_step_s
        times = np.arange(0.0, t_limit + 0.5 * step, step)
        self.times = times if times[-1] >= t_limit else np.append(times, t_limit)
        self.states = np.empty((len(self.times), len(y)))
        self.states[0] = y
        self.recovery = Recovery(system)
        self.done, self.recovered = 1, 0  # frames the integrator has filled, and those recovered from them

    def recover(self) -> None:
        """Recover the frames filled so far (from the system as it flew them)."""
        if self.recovered < self.done:
            start, stop = self.recovered, self.done
            self.recovery.add(self.times[start:stop].copy(), self.states[start:stop].copy())
            self.recovered = stop

    def history(self) -> History:
        """The history of the frames filled so far."""
        self.recover()
        return self.recovery.history()

    def spin_and_orbit(self, rows: list[int]) -> SpinAndOrbit:
        """`SpinAndOrbit` at the frames `rows` of those filled, as `history()` gives them: recovering only those
        frames, unless some are recovered already (a streamed or a guided flight, whose frames before the jettison
        were recovered with the area they flew)."""
        if self.recovered:
            hist = self.history()
            return SpinAndOrbit(hist.tension_at_orbiter_N[rows], hist.cm_position_m[rows], hist.cm_velocity_m_s[rows])
        return spin_and_orbit(self.recovery.system, self.states[rows])

    def land(self, system: TetherSystem, run: tuple, t_land: float) -> tuple[int, float, float]:
        """`system.advance` from run = (t, y, h, tolerance, samples, exit radius, exit after, max steps) to exactly
        t_land (the kernels land on their last output time), filling the frames before it: (status, t, h)."""
        t, y, h, tolerance, samples, exit_radius, exit_after, max_steps = run
        before = int(np.searchsorted(self.times, t_land, side="left"))
        times = np.append(self.times[self.done : before], t_land)
        states = np.empty((len(times), len(y)))
        status, t, h, written = system.advance(
            t, y, h, t_land, times, states, 0, tolerance, samples, exit_radius, exit_after, max_steps
        )
        kept = written - 1 if written == len(times) and status == layout.RUNNING else written  # t_land is no frame
        self.times[self.done : self.done + kept] = times[:kept]  # an exit's own time, the grid's otherwise
        self.states[self.done : self.done + kept] = states[:kept]
        self.done += kept
        return status, t, h


def _status_after_slice(status: int, t: float, system: TetherSystem, y: np.ndarray) -> int:
    """The run's status after an integrator call: a pause goes on running, a failed step raises
    SimulationError, and a spring stretched past the tether's length ends the run."""
    if status == layout.STEP_FAILURE:
        raise SimulationError(f"integration failed at t = {t:.3f} s (step size collapsed or state not finite)")
    if status == layout.PAUSED:
        status = layout.RUNNING
    if system.spring_free and y[system.n_dof - 1] > system.maneuver.tether_length_m:
        status = layout.OVERSTRETCHED
    return status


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
    """Fly the maneuver exactly as given (no sizing: see `design.fly`) from its start on the inbound
    hyperbola until the centre of mass is back at the start radius, the surface is hit, the spring
    stretches past the tether's length, or TIME_LIMIT_FACTOR * `start_before_periapsis_s` passes.

    Parameters
    ----------
    maneuver : Maneuver
    on_frames : callable, optional
        ``on_frames(history_so_far, fraction_done)``, called every CHUNK_S simulated seconds once the
        run has lasted `stream_after_s` wall seconds (a run done sooner recovers its frames once).
    cancel : callable, optional
        ``cancel()`` returning True stops the run within about SLICE_S wall seconds.
    quadrature_points : int, optional
        Gauss-Legendre points per rod for drag and gravity; default: chosen from the rod and scale height.
    tolerance : float, optional
        The integrator's relative tolerance; default ``maneuver.tolerance``.
    stream_after_s : float
    budget : Budget
        Wall seconds (not counting the kernels' loading) and integrator steps the run may take.
    on_progress : callable, optional
        ``on_progress(fraction_done)``, every SLICE_S or so (cheap: no frames recovered).

    Returns
    -------
    ManeuverResult
        The history every `output_step_s` seconds, the summary (peaks from the integrator's fine samples) and the
        final orbit.

    Raises
    ------
    ParameterError
        ``spring = "prestretched"`` on a tether too thin to carry its spin tension.
    SimulationCancelled
        `cancel()` returned True.
    SimulationBudgetError
        The run went, or at its pace would go, beyond its `budget`; the message says what made it slow.
    SimulationError
        The integrator's step size collapsed or the state stopped being finite.
    """
    started = time.perf_counter()
    system = build_system(maneuver, quadrature_points=quadrature_points)
    stretch = _initial_stretch(system)
    y = initial_state(system, stretch=stretch)
    frames = _Frames(system, y, TIME_LIMIT_FACTOR * maneuver.start_before_periapsis_s)
    watch = _Watchers(on_frames, cancel, on_progress, started + stream_after_s, budget)
    status, samples, guide = _integrate(system, y, frames, tolerance or maneuver.tolerance, watch)
    times, states = frames.times[: frames.done], frames.states[: frames.done]
    tether = tether_heating(system, times, states) if maneuver.heating == "on" else None
    guided = guide.summary_fields() if guide is not None else None
    flown = FlownFrames(times, frames.spin_and_orbit)
    summary, orbit = summarise(system, flown, samples, status, time.perf_counter() - started, tether, guided)
    extras = {"initial_stretch_m": stretch, "integrator": samples.counters()}

    def history() -> History:  # recovered when first read: a flight only summarised never recovers its frames
        hist = frames.history()
        # the heat does not act on the motion: its balance ran over the flight's frames
        return hist if tether is None else dataclasses.replace(hist, tether_temperature_K=tether.temperature_K)

    return ManeuverResult(maneuver=maneuver, history=history, summary=summary, final_orbit=orbit, extras=extras)


@dataclass(frozen=True)
class _Watchers:
    """What watches a run from outside: its callbacks, when streaming starts (perf_counter s), its budget."""

    on_frames: Callable[[History, float], None] | None
    cancel: Callable[[], bool] | None
    on_progress: Callable[[float], None] | None
    stream_from: float
    budget: Budget


def _integrate(
    system: TetherSystem, y: np.ndarray, frames: _Frames, tol: float, watch: _Watchers
) -> tuple[int, StepSamples, JettisonGuidance | None]:
    """Integrate from `y` in slices of about SLICE_S, filling `frames`, the guidance (if the maneuver has it)
    deciding between them; returns the final status, the integrator's samples and the guidance."""
    t_before = system.maneuver.start_before_periapsis_s
    t_limit = frames.t_limit
    exit_radius = float(np.hypot(*system.centre_of_mass(y)[0]))
    guide = JettisonGuidance(system, tol, t_limit, exit_radius, t_before) if system.maneuver.guidance != "off" else None
    samples = StepSamples()
    t, h, status = 0.0, min(1.0, system.maneuver.output_step_s), layout.RUNNING
    clock = _SliceClock()
    while status == layout.RUNNING and t < t_limit:
        if watch.cancel is not None and watch.cancel():
            raise SimulationCancelled("cancelled")
        t_stop = t_limit if watch.on_frames is None else min(t + CHUNK_S, t_limit)  # unstreamed: slices only
        clock.begin(samples)
        landing = None if guide is None else guide.land_at(t, h)
        if landing is not None:
            status, t, h = frames.land(
                system, (t, y, h, tol, samples, exit_radius, t_before, clock.slice_steps), landing
            )
        else:
            status, t, h, frames.done = system.advance(
                t, y, h, t_stop if guide is None else min(t_stop, guide.watch_until(t)), frames.times, frames.states,
                frames.done, tol, samples, exit_radius, t_before, clock.slice_steps,
            )  # fmt: skip
        clock.end(samples)
        status = _status_after_slice(status, t, system, y)
        if guide is not None and status == layout.RUNNING and guide.observe(t, y, h, samples):
            frames.recover()  # the frames before the jettison, with the area they flew
            system.jettison(system.maneuver.jettison_area_fraction)
            guide.jettisoned(t)
        error = _over_budget(system, watch.budget, clock.flown_s, samples.steps, t, 2.0 * t_before)
        if error is not None:
            raise error
        fraction = min(1.0, t / (2.0 * t_before))
        if watch.on_progress is not None:
            watch.on_progress(fraction)
        if watch.on_frames is not None and time.perf_counter() >= watch.stream_from:  # recover now, else at the end
            watch.on_frames(frames.history(), fraction if status == layout.RUNNING else 1.0)
    return (layout.TIME_LIMIT if status == layout.RUNNING else status), samples, guide
