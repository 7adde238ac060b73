"""The run pool shared by every session: bounded, first come first served, newest change wins."""

from __future__ import annotations

import threading
import time

from tetherviz.explorer._pool import Job, RunPool


class Recorder:
    """A lane's callbacks, kept."""

    def __init__(self):
        self.done, self.errors, self.cancelled = [], [], []

    def lane(self, pool):
        return pool.lane(
            lambda job, value: self.done.append(value),
            lambda job, exc: self.errors.append(exc),
            lambda job: self.cancelled.append(job.generation),
        )


def sleeper(seconds: float, value, running: list, peak: list, lock: threading.Lock, started=None):
    """A job that holds a thread for `seconds`, checking for cancellation, and notes how many run at once;
    `started` (an Event) is set once it runs."""

    def run(job):
        with lock:
            running.append(1)
            peak.append(len(running))
        if started is not None:
            started.set()
        try:
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                job.check()
                time.sleep(0.005)
            return value
        finally:
            with lock:
                running.pop()

    return run


def test_runs_of_many_lanes_never_use_more_threads_than_the_pool_has():
    pool = RunPool(threads=2)
    running, peak, lock = [], [], threading.Lock()
    recorders = [Recorder() for _ in range(6)]
    lanes = [r.lane(pool) for r in recorders]
    for i, lane in enumerate(lanes):
        lane.submit(Job("simulate", sleeper(0.1, i, running, peak, lock)))
    assert all(lane.wait_until_done(10) for lane in lanes)
    pool.stop()
    assert max(peak) == 2
    assert [r.done for r in recorders] == [[i] for i in range(6)]  # every lane got its own run done


def test_the_newest_change_replaces_a_queued_one_and_cancels_the_running_one():
    pool = RunPool(threads=1)
    running, peak, lock = [], [], threading.Lock()
    recorder = Recorder()
    lane = recorder.lane(pool)
    first_runs = threading.Event()
    first = lane.submit(Job("simulate", sleeper(5.0, "first", running, peak, lock, first_runs)))
    assert first_runs.wait(5)
    lane.submit(Job("simulate", sleeper(0.01, "second", running, peak, lock)))
    lane.submit(Job("simulate", sleeper(0.01, "third", running, peak, lock)))
    assert lane.wait_until_done(5)
    pool.stop()
    assert first.cancelled and recorder.cancelled == [first.generation]
    assert recorder.done == ["third"]  # "second" was replaced before it started: dropped silently


def test_a_closed_lane_cancels_its_run_and_takes_no_more():
    pool = RunPool(threads=1)
    running, peak, lock = [], [], threading.Lock()
    recorder = Recorder()
    lane = recorder.lane(pool)
    runs = threading.Event()
    job = lane.submit(Job("simulate", sleeper(5.0, "long", running, peak, lock, runs)))
    assert runs.wait(5)
    lane.close()
    assert lane.wait_until_done(2)
    late = lane.submit(Job("simulate", sleeper(0.01, "late", running, peak, lock)))  # refused at once
    pool.stop()
    assert job.cancelled and late.cancelled and recorder.done == [] and not lane.busy


def test_a_job_over_its_time_budget_is_stopped_as_cancelled():
    pool = RunPool(threads=1)
    recorder = Recorder()
    lane = recorder.lane(pool)
    job = lane.submit(Job("trim", sleeper(5.0, "slow", [], [], threading.Lock()), time_budget_s=0.1))
    assert lane.wait_until_done(3)
    pool.stop()
    assert job.over_time and recorder.cancelled == [job.generation] and recorder.done == []


def test_a_lane_waits_its_turn_behind_lanes_that_asked_first():
    pool = RunPool(threads=1)
    order, lock = [], threading.Lock()

    def note(name):
        def run(job):
            with lock:
                order.append(name)
            time.sleep(0.02)

        return run

    lanes = [Recorder().lane(pool) for _ in range(3)]
    blocking = threading.Event()
    blocker = lanes[0].submit(
        Job("simulate", sleeper(5.0, None, [], [], threading.Lock(), blocking))
    )  # until a replaces it
    assert blocking.wait(5)  # the blocker holds the one thread
    lanes[1].submit(Job("simulate", note("b")))
    lanes[2].submit(Job("simulate", note("c")))
    lanes[0].submit(Job("simulate", note("a")))  # replaces nothing queued; waits behind b and c
    assert all(lane.wait_until_done(5) for lane in lanes)
    pool.stop()
    assert blocker.cancelled and order == ["b", "c", "a"]
