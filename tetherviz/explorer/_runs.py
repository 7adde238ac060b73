"""Background runs of one session: simulate, trim and optimise on the explorer's pool, and their results shown.

A session's runs go through its `Lane` of the pool, newest change wins: a run superseded by a
newer one shows nothing. A long simulation streams in (repainted at most every STREAM_INTERVAL_S),
the optimiser shows its lightest design so far, and a finished job's result, its maneuver to adopt
(trim, optimise) and its message go on screen together.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from ..core.errors import SimulationBudgetError
from ..core.params import Maneuver
from ..core.result import ManeuverResult
from ..design import fly, optimize, trim_alpha0
from ._pool import Job

STREAM_AFTER_S = 0.1  # a run done sooner appears whole: one browser frame, not a partial one and then the rest
STREAM_INTERVAL_S = 0.05  # at most this often does a streaming run repaint
TRIM_BUDGET_S = 60.0
OPTIMISE_BUDGET_S = 300.0  # then the lightest design so far is kept, as on Cancel


@dataclass
class Outcome:
    """What a finished job hands back: the result to show and, for actions, the maneuver to adopt."""

    result: ManeuverResult
    adopt: Maneuver | None = None
    message: str = ""
    reused: bool = False  # flown before (by this tab or another) and taken from the explorer's results
    reference: ManeuverResult | None = None  # a teaching pair's reference result, pinned with it


class Runs:
    """The background runs of `session`, one lane of the explorer's pool."""

    def __init__(self, session):
        self.session = session
        self.run_number = 0
        self._last_paint = 0.0
        self._idle = threading.Event()
        self.lane = session.explorer.pool.lane(self._on_done, self._on_error, self._on_cancelled)

    def wait_until_idle(self, timeout: float = 120.0) -> bool:
        return self._idle.wait(timeout)

    def close(self) -> None:
        self.lane.close()
        self._idle.set()

    def _submit(self, kind: str, run, keeps_best_on_cancel: bool = False, time_budget_s: float | None = None) -> Job:
        self._idle.clear()
        job = self.lane.submit(Job(kind, run, keeps_best_on_cancel=keeps_best_on_cancel, time_budget_s=time_budget_s))
        self.run_number = job.generation
        self.session.controls.set_busy(True)
        self.session.view.clear_error()
        return job

    def simulate(self, maneuver: Maneuver, reference: Maneuver | None = None) -> None:
        """Fly `maneuver` (and first a teaching pair's `reference`, to pin beside it)."""
        explorer = self.session.explorer

        def run(job):
            cancel = lambda: job.cancelled  # noqa: E731
            pinned = explorer.fly_cached(reference, cancel)[0] if reference is not None else None
            result, reused = explorer.fly_cached(
                maneuver,
                cancel,
                on_frames=lambda history, fraction: self._on_frames(job, maneuver, history, fraction),
                stream_after_s=STREAM_AFTER_S,
            )
            return Outcome(result, reused=reused, reference=pinned)

        ahead = explorer.pool.queued  # other tabs' runs waiting for a thread
        job = self._submit("simulate", run)
        self.session.view.set_status(
            f"Run {job.generation}: computing…" + (f" (after {ahead} other runs)" if ahead else ""), 0.0
        )

    def trim(self) -> None:
        with self.session.lock:
            maneuver, budget = self.session.maneuver, self.session.explorer.run_budget

            def run(job):
                def fly_cancellable(m):
                    return fly(m, cancel=lambda: job.cancelled, budget=budget)  # scans: not kept

                def progress(done, total):
                    job.check()
                    self.session.view.set_status(
                        f"Run {job.generation}: trimming alpha0, scan {done}/{total}", 100.0 * done / total
                    )

                trimmed = trim_alpha0(maneuver, simulate_fn=fly_cancellable, progress=progress)
                choices = len(trimmed.roots)
                return Outcome(
                    trimmed.result,
                    trimmed.maneuver,
                    f"Trim: alpha0 = {trimmed.alpha0_deg:.2f}°, the starting angle that ends in the target orbit"
                    + (f" (one of {choices} that do)" if choices > 1 else ""),
                )

            job = self._submit("trim", run, time_budget_s=TRIM_BUDGET_S)
            self.session.view.set_status(f"Run {job.generation}: trimming alpha0…", 0.0)

    def optimise(self) -> None:
        with self.session.lock:
            maneuver = self.session.maneuver

            def run(job):
                shown = None

                def progress(info):
                    nonlocal shown
                    best = f"{info.best_mass_kg:.2f} kg" if info.best_mass_kg is not None else "none feasible yet"
                    status = (
                        f"Run {job.generation}: optimising, start {info.start}/{info.starts}, "
                        f"{info.evaluations} designs tried, lightest {best} ({info.elapsed_s:.0f} s)"
                    )
                    if info.best_result is not None and info.best_result is not shown:
                        shown = info.best_result
                        self.show_best_so_far(job, info.best_result, status)
                    else:
                        self.session.view.set_status(status, None)

                rods = maneuver.rods if maneuver.model == "flexible" else 3
                optimum = optimize(
                    maneuver, model=maneuver.model, rods=rods, progress=progress, cancel=lambda: job.cancelled
                )
                return Outcome(optimum.result, optimum.maneuver, optimise_message(optimum, job.over_time))

            job = self._submit("optimise", run, keeps_best_on_cancel=True, time_budget_s=OPTIMISE_BUDGET_S)
            self.session.view.set_status(f"Run {job.generation}: optimising…", None)

    def cancel(self) -> None:
        self.lane.cancel()

    def show_best_so_far(self, job: Job, result, status: str) -> None:
        """The optimiser's lightest design so far, on screen while it searches on (adopted when it ends)."""
        with self.session.lock:
            if self.lane.is_latest(job):
                self.session.controls.feedback.content = (
                    f"**Lightest so far: {result.summary.tether_mass_kg:.2f} kg** (shown; Cancel keeps it)"
                )
                self.session.view.show_result(result, status, finished=False)

    def _on_frames(self, job: Job, maneuver, history, fraction: float) -> None:
        now = time.perf_counter()
        if fraction >= 1.0:  # the complete result is painted next
            return
        session = self.session
        with session.lock:
            view = session.view
            if not self.lane.is_latest(job) or job.kind != "simulate":
                return
            if view.streaming and now - self._last_paint < STREAM_INTERVAL_S:
                return
            view.streaming = True
            self._last_paint = now
            with session.target.atomic():
                view.paint(maneuver, history, history.frames - 1, complete=False)
                view.set_status(f"Run {job.generation}: streaming {100 * fraction:.0f} %", 100.0 * fraction)
            session.target.flush()

    def _on_done(self, job: Job, outcome: Outcome) -> None:
        session = self.session
        with session.lock:
            if not self.lane.is_latest(job):
                return
            if outcome.adopt is not None:
                session.adopt(outcome.adopt)
            if outcome.reference is not None:  # drawn with the result just below, not before it
                session.set_reference(outcome.reference, from_pair=True, redraw=False)
            session.controls.feedback.content = f"**{outcome.message}**" if outcome.message else ""
            note = f" · {outcome.message}" if outcome.message else ""
            took = f"{1e3 * outcome.result.summary.compute_time_s:.0f} ms"
            done = f"complete (flown before, in {took})" if outcome.reused else f"complete in {took}"
            session.view.show_result(outcome.result, f"Run {job.generation}: {done}{note}")
            self.finish_job()

    def _on_error(self, job: Job, exc: Exception) -> None:
        with self.session.lock:
            if not self.lane.is_latest(job):
                return
            view = self.session.view
            view.streaming = False
            kept = " (showing the last good maneuver)" if view.result is not None else ""
            if isinstance(exc, SimulationBudgetError):
                budget = self.session.explorer.run_budget.wall_s
                view.show_error(f"this maneuver is too slow for the explorer's {budget:g} s per run: {exc}{kept}")
            else:
                view.show_error(f"{type(exc).__name__}: {exc}{kept}")
            view.set_status(f"Run {job.generation}: failed", 0.0)
            view.repaint()
            self.finish_job()

    def _on_cancelled(self, job: Job) -> None:
        session = self.session
        with session.lock:
            if job.generation != self.run_number or session.closed:  # superseded, not stopped by Cancel or budget
                return
            view = session.view
            view.streaming = False
            if job.over_time:
                why = f"stopped after its {job.time_budget_s:g} s budget"
                view.set_status(f"Run {job.generation}: {job.kind} {why}", 0.0)
                session.controls.feedback.content = (
                    f"**{job.kind.capitalize()} {why}**: the maneuver on screen is unchanged"
                )
            else:
                view.set_status(f"Run {job.generation}: cancelled", 0.0)
                session.controls.feedback.content = "**Cancelled**: the maneuver on screen is unchanged"
            view.repaint()
            self.finish_job()

    def finish_job(self) -> None:
        self.session.controls.set_busy(False)
        self._idle.set()


def optimise_message(optimum, over_time: bool = False) -> str:
    """What Optimise did, in plain words (a cancelled search shows its lightest design so far)."""
    tried = f"{optimum.evaluations} designs tried"
    mass = f"{optimum.result.summary.tether_mass_kg:.1f} kg"
    if optimum.message == "interrupted" and over_time:
        return (
            f"Optimise stopped after its {OPTIMISE_BUDGET_S:g} s budget: "
            f"showing the lightest tether found so far, {mass} ({tried})"
        )
    if optimum.message == "interrupted":
        return f"Optimise cancelled: showing the lightest tether found so far, {mass} ({tried})"
    if optimum.converged:
        return f"Optimise: the lightest tether that captures, {mass} ({tried})"
    return f"Optimise stopped before it converged: the lightest tether found, {mass} ({tried})"
