"""One bounded pool of threads for the runs of every session, newest change wins within a session.

Each session submits through its own `Lane`: a lane holds at most one queued job (a newer one
replaces it, and cancels the one running) and runs at most one job at a time, so one session's
callbacks never interleave. Lanes with a queued job wait in one first-come queue, so thirty tabs
share the machine's cores in turn and no tab can starve the others.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field


class JobCancelled(Exception):
    """Raised inside a job when a newer job has superseded it, its tab closed, or its time ran out."""


@dataclass
class Job:
    """One unit of background work: `run(job)` returns the job's result or raises."""

    kind: str  # "simulate", "trim", "optimise": what the interface says is running
    run: Callable[[Job], object]
    generation: int = 0
    keeps_best_on_cancel: bool = False  # a cancelled optimisation still returns its best point
    time_budget_s: float | None = None  # wall seconds from its start; then it is stopped as cancelled
    _cancelled: threading.Event = field(default_factory=threading.Event, repr=False)
    _started: float | None = field(default=None, repr=False)

    def cancel(self) -> None:
        self._cancelled.set()

    @property
    def over_time(self) -> bool:
        return (
            self.time_budget_s is not None
            and self._started is not None
            and time.perf_counter() - self._started > self.time_budget_s
        )

    @property
    def cancelled(self) -> bool:
        return self._cancelled.is_set() or self.over_time

    def check(self) -> None:
        """Call often from inside `run`: stops the job as soon as it is superseded."""
        if self.cancelled:
            raise JobCancelled(self.kind)


def default_threads() -> int:
    return max(1, os.cpu_count() or 1)


class RunPool:
    """`threads` daemon threads that run the lanes' jobs, first queued first served."""

    def __init__(self, threads: int | None = None):
        self.threads = threads or default_threads()
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._ready: deque[Lane] = deque()  # lanes with a queued job and none running
        self._stopped = False
        self._threads = [
            threading.Thread(target=self._loop, name=f"tetherviz-run-{i}", daemon=True) for i in range(self.threads)
        ]
        for thread in self._threads:
            thread.start()

    def lane(self, on_done, on_error, on_cancelled=None) -> Lane:
        return Lane(self, on_done, on_error, on_cancelled)

    @property
    def queued(self) -> int:
        """Lanes waiting for a thread (what a new run waits behind)."""
        with self._lock:
            return len(self._ready)

    def stop(self) -> None:
        with self._lock:
            self._stopped = True
            for lane in self._ready:
                lane._cancel_locked()
            self._ready.clear()
            self._wake.notify_all()
        for thread in self._threads:
            thread.join(timeout=5)

    def _loop(self) -> None:
        while True:
            with self._lock:
                while not self._ready and not self._stopped:
                    self._wake.wait()
                if self._stopped:
                    return
                lane = self._ready.popleft()
                job, lane._pending = lane._pending, None
                assert job is not None  # a lane is ready only while it holds a pending job
                lane._current = job
            lane._run(job)
            with self._lock:
                lane._current = None
                if lane._pending is not None and not lane._closed:
                    self._ready.append(lane)
                    self._wake.notify()
                lane._idle_changed.notify_all()


class Lane:
    """One session's way into the pool.

    `on_done(job, value)`, `on_error(job, exc)` and `on_cancelled(job)` are called on a pool
    thread, never two at once for one lane. A job replaced before it started is dropped silently.
    """

    def __init__(self, pool: RunPool, on_done, on_error, on_cancelled=None):
        self._pool = pool
        self._on_done, self._on_error = on_done, on_error
        self._on_cancelled = on_cancelled or (lambda job: None)
        self._pending: Job | None = None
        self._current: Job | None = None
        self._generation = 0
        self._closed = False
        self._idle_changed = threading.Condition(pool._lock)

    def submit(self, job: Job) -> Job:
        with self._pool._lock:
            self._generation += 1
            job.generation = self._generation
            if self._closed:
                job.cancel()
                return job
            self._cancel_locked()
            queued = self._pending is not None
            self._pending = job
            if not queued and self._current is None:
                self._pool._ready.append(self)
                self._pool._wake.notify()
        return job

    def cancel(self) -> None:
        with self._pool._lock:
            self._cancel_locked()

    def close(self) -> None:
        """The tab closed: cancel what runs, drop what waits, take no more."""
        with self._pool._lock:
            self._closed = True
            self._cancel_locked()
            self._pending = None
            if self in self._pool._ready:
                self._pool._ready.remove(self)

    def _cancel_locked(self) -> None:
        for job in (self._pending, self._current):
            if job is not None:
                job.cancel()

    @property
    def busy(self) -> bool:
        with self._pool._lock:
            return self._pending is not None or self._current is not None

    def wait_until_done(self, timeout: float | None = None) -> bool:
        with self._pool._lock:
            return self._idle_changed.wait_for(lambda: self._pending is None and self._current is None, timeout)

    def is_latest(self, job: Job) -> bool:
        return (
            not self._closed and job.generation == self._generation and (job.keeps_best_on_cancel or not job.cancelled)
        )

    def _run(self, job: Job) -> None:
        job._started = time.perf_counter()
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
