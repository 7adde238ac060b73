"""The command line run as a user runs it: `python -m tetherviz.cli ...` in a subprocess."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

COMMAND = [sys.executable, "-m", "tetherviz.cli"]
FAST = ["--set", "output_step_s=10"]  # short time histories: the commands' behaviour, not the physics, is tested


def run(*args, cwd=None, timeout=120):
    return subprocess.run([*COMMAND, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=cwd)


def interrupt_after(first_line_has: str, *args, cwd=None, timeout=60):
    """Start a command, press Ctrl-C once its first progress line containing `first_line_has` is on
    stderr; returns (returncode, stdout, stderr, seconds from Ctrl-C to exit)."""
    process = subprocess.Popen(
        [*COMMAND, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd
    )
    seen = []
    for line in process.stderr:
        seen.append(line)
        if first_line_has in line:
            break
    else:
        out, err = process.communicate(timeout=timeout)
        pytest.fail(f"no progress line with {first_line_has!r}; stderr: {''.join(seen) + err}")
    pressed = time.monotonic()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out, "".join(seen) + err, time.monotonic() - pressed


@pytest.fixture
def cli():
    """`cli(*args, cwd=None)`: run a command to its end."""
    return run


@pytest.fixture
def interrupt():
    """`interrupt(first_line_has, *args)`: run a command and press Ctrl-C at its first progress line."""
    return interrupt_after


def pytest_collection_modifyitems(config, items):
    """Every test here runs the command in a subprocess: the `cli` lane, after the fast one."""
    here = str(__file__).rsplit("/", 1)[0]
    for item in items:
        if str(item.fspath).startswith(here):
            item.add_marker(pytest.mark.cli)
