"""What the browser benchmarks share: an explorer in a process of its own, answering over a pipe,
and headless Chromium to open it.

The explorer runs in a spawned process, as `tetherviz serve` would run it, so that the browser and
the benchmark's own work do not share its interpreter. `answer` and `prepare` are sent to that
process, so they must be module-level functions of the benchmark (picklable under spawn).
"""

from __future__ import annotations

import multiprocessing
import shutil
import socket
import sys
from pathlib import Path

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def chromium() -> str:
    """The Chromium executable; without one, exits with code 2."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        print(f"{Path(sys.argv[0]).stem}: chromium is not installed (apt-get install -y chromium)", file=sys.stderr)
        raise SystemExit(2)
    return found


def control(page, label: str, inner: str = "input"):
    """The element `inner` (an XPath step) of the explorer's control labelled `label`."""
    return page.locator(f"xpath=//label[normalize-space(.)='{label}']/ancestor::p/../..//{inner}").first


def _serve(connection, answer, prepare, port: int, explorer_options: dict) -> None:
    """The explorer's process: `prepare()` (before the explorer is made), then answers commands until "stop"."""
    state = (prepare() if prepare is not None else None) or {}
    from tetherviz.explorer import Explorer

    app = Explorer(port=port, **explorer_options)
    app.wait_until_idle(120)
    connection.send(app.url)
    while True:
        command, *args = connection.recv()
        if command == "stop":
            app.stop()
            connection.send(None)
            return
        connection.send(answer(app, state, command, *args))


class ExplorerProcess:
    """An explorer on a free port in a spawned process; `ask(command, *args)` returns
    `answer(app, state, command, *args)` from that process, where `state` is what `prepare()` returned."""

    def __init__(self, answer, prepare=None, **explorer_options):
        self._connection, child = multiprocessing.Pipe()
        self._process = multiprocessing.get_context("spawn").Process(
            target=_serve, args=(child, answer, prepare, free_port(), explorer_options), daemon=True
        )
        self._process.start()
        child.close()  # held by the child alone: if it dies, recv raises EOFError instead of hanging
        self.url = self._connection.recv()

    def ask(self, *command):
        self._connection.send(command)
        return self._connection.recv()

    def stop(self) -> None:
        self.ask("stop")
        self._process.join(timeout=10)
