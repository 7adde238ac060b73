"""Shared by the study tests: quick rigid maneuvers, a CLI runner, and a real Dask cluster of separate processes."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

import pytest
from waiting import wait_until

from tetherviz.core.presets import load_preset

# 10 s output steps: a rigid Mars maneuver in ~2 ms, so studies of a few hundred cases take a second.
QUICK = {"output_step_s": 10.0}


@pytest.fixture(scope="session")
def rigid():
    """The published Mars matched optimum, rigid, coarse output (flown as tabulated it breaks: 101 %)."""
    return load_preset("mars-matched").replace(**QUICK)


@pytest.fixture(scope="session")
def margin_design(rigid):
    """The same design sized with a safety factor of 1.5: a corridor a few km wide."""
    from tetherviz.design import size_tether

    return size_tether(rigid.replace(safety_factor=1.5)).maneuver


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# Without a dashboard, dask still serves health checks over HTTP, on all interfaces unless told otherwise.
LOOPBACK_HTTP = ["--no-dashboard", "--dashboard-address", "127.0.0.1:0"]
CLI = [sys.executable, "-m", "tetherviz.cli"]


@pytest.fixture(scope="session")
def cli():
    """`cli(*args)`: `tetherviz ARGS` in a subprocess (the real entry point: exit status, stdout, stderr)."""

    def run(*args, timeout=120) -> subprocess.CompletedProcess:
        return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout)

    return run


@pytest.fixture(scope="session")
def cli_command():
    """The argv prefix that runs the command line (for tests that drive the process themselves)."""
    return list(CLI)


class ExternalCluster:
    """`dask scheduler` and `dask worker` processes on 127.0.0.1, each in its own process group."""

    def __init__(self, workers: int = 2):
        self.port = free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.scheduler = self._start(["scheduler", "--host", "127.0.0.1", "--port", str(self.port), *LOOPBACK_HTTP])
        self.workers = [
            self._start(
                ["worker", self.address, "--host", "127.0.0.1", "--nworkers", "1", "--nthreads", "1", *LOOPBACK_HTTP]
            )
            for _ in range(workers)
        ]
        self.wait_for_workers(workers)

    @staticmethod
    def _start(args):
        dask = os.path.join(os.path.dirname(sys.executable), "dask")
        return subprocess.Popen(
            [dask, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )

    def wait_for_workers(self, count: int, timeout: float = 60.0):
        from distributed import Client

        deadline = time.monotonic() + timeout

        def joined() -> bool:
            try:
                with Client(self.address, timeout=5) as client:
                    client.wait_for_workers(count, timeout=max(1.0, deadline - time.monotonic()))
                    return True
            except OSError:  # the scheduler is not listening yet, or the workers are late (TimeoutError)
                return False

        wait_until(joined, timeout, f"{count} workers did not join the scheduler at {self.address}", interval=0.5)

    def kill_worker(self, index: int):
        """SIGKILL the worker's whole process group (its nanny and the worker process)."""
        os.killpg(self.workers[index].pid, signal.SIGKILL)
        self.workers[index].wait()

    def kill_scheduler(self):
        """SIGKILL the scheduler: its clients lose their connection at once (the workers wait for it)."""
        os.killpg(self.scheduler.pid, signal.SIGKILL)
        self.scheduler.wait()

    def close(self):
        for process in [*self.workers, self.scheduler]:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for process in [*self.workers, self.scheduler]:
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


@pytest.fixture
def external_cluster():
    cluster = ExternalCluster(workers=2)
    yield cluster
    cluster.close()
