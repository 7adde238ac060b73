"""A background thread that runs one job at a time; a newer job cancels the one in flight."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field


class JobCancelled(Exception):
    """Raised inside a job when a newer job has superseded it."""


@dataclass
class Job:
    """One unit of background work: `run(job)` returns the job's result or raises."""

    kind: str  # "simulate", "trim", "optimise": what the interface says is running
    run: Callable[[Job], object]
    generation: int = 0
    keeps_best_on_cancel: bool = False  # a cancelled optimisation still returns its best point
    _cancelled: threading.Event = field(default_factory=threading.Event, repr=False)

    def cancel(self) -> None:
        self._cancelled.set()

    @property
    def cancelled(self) -> bool:
        return self._cancelled.is_set()

    def check(self) -> None:
        """Call often from inside `run`: stops the job as soon as it is superseded."""
        if self.cancelled:
            raise JobCancelled(self.kind)


class Worker:
    """Runs submitted jobs on one daemon thread, newest wins.

    `on_done(job, value)`, `on_error(job, exc)` and `on_cancelled(job)` are called on the
    worker thread; jobs never overlap, so one job's callbacks never interleave with another's.
    A job replaced before it started is dropped silently.
    """

    def __init__(self, on_done, on_error, on_cancelled=None):
        self._on_done, self._on_error = on_done, on_error
        self._on_cancelled = on_cancelled or (lambda job: None)
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._pending: Job | None = None
        self._current: Job | None = None
        self._generation = 0
        self._stopped = False
        self._thread = threading.Thread(target=self._loop, name="tetherviz-worker", daemon=True)
        self._thread.start()

    def submit(self, job: Job) -> Job:
        with self._lock:
            self._generation += 1
            job.generation = self._generation
            self._cancel_locked()
            self._pending = job
            self._wake.notify()
        return job

    def cancel(self) -> None:
        with self._lock:
            self._cancel_locked()

    def _cancel_locked(self) -> None:
        for job in (self._pending, self._current):
            if job is not None:
                job.cancel()

    @property
    def busy(self) -> bool:
        with self._lock:
            return self._pending is not None or self._current is not None

    def is_latest(self, job: Job) -> bool:
        return job.generation == self._generation and (job.keeps_best_on_cancel or not job.cancelled)

    def stop(self) -> None:
        with self._lock:
            self._stopped = True
            self._cancel_locked()
            self._wake.notify()
        self._thread.join(timeout=5)

    def _loop(self) -> None:
        while True:
            with self._lock:
                while self._pending is None and not self._stopped:
                    self._wake.wait()
                if self._stopped:
                    return
                job, self._pending = self._pending, None
                self._current = job
            try:
                job.check()
                value = job.run(job)
                if not (job.keeps_best_on_cancel and job.generation == self._generation):
                    job.check()
            except JobCancelled:
                self._on_cancelled(job)
            except Exception as exc:  # noqa: BLE001  any failure of a run is shown in the interface
                if job.cancelled:
                    self._on_cancelled(job)
                else:
                    self._on_error(job, exc)
            else:
                self._on_done(job, value)
            finally:
                with self._lock:
                    self._current = None
