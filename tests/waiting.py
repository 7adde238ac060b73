"""One way for a test to wait for something to happen: `wait_until`, never a bare sleep."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")
POLL_INTERVAL_S = 0.02


def wait_until(
    predicate: Callable[[], T],
    timeout: float,
    message: str,
    interval: float = POLL_INTERVAL_S,
    pause: Callable[[float], object] = time.sleep,
) -> T:
    """Call `predicate` until it returns something truthy, and return that; fail with `message` after
    `timeout` seconds. The predicate is called once more at the deadline, so a slow machine that
    got there just in time still passes. `pause(seconds)` waits between calls (a playwright page's
    wait keeps its events flowing)."""
    deadline = time.monotonic() + timeout
    while True:
        found = predicate()
        if found:
            return found
        if time.monotonic() >= deadline:
            found = predicate()
            if found:
                return found
            raise AssertionError(f"{message} (waited {timeout:g} s)")
        pause(interval)
