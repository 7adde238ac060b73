"""One way for a test to wait for something to happen: `wait_until`, never a bare sleep."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")
POLL_INTERVAL_S = 0.02


def wait_until(predicate: Callable[[], T], timeout: float, message: str, interval: float = POLL_INTERVAL_S) -> T:
    """Call `predicate` until it returns something truthy, and return that; fail with `message` after
    `timeout` seconds. The predicate is called once more at the deadline, so a slow machine that
    got there just in time still passes."""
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
        time.sleep(interval)
