"""`tetherviz serve` as a teacher runs it: says what it does, listens at once, stops at once, restarts on its port."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from waiting import wait_until

from tetherviz.core._compiled import COMPILING

COMMAND = [sys.executable, "-m", "tetherviz.cli"]
STOP_S = 5.0  # Ctrl-C to exit, at any moment; the server's own teardown is about 1 s


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def open_tab(url: str):
    """A websocket as a tab opens it: one the server closes first when it stops (TIME-WAIT on its port)."""
    import viser
    from websockets.sync.client import connect

    return connect(url.replace("http", "ws", 1), subprotocols=[f"viser-v{viser.__version__}"], max_queue=None)


class Serving:
    """`tetherviz serve ARGS` in a subprocess: its address once it listens, then Ctrl-C."""

    def __init__(self, *args, env=None, timeout: float = 60.0):
        self.started = time.monotonic()
        self.process = subprocess.Popen(
            [*COMMAND, "serve", *map(str, args)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, **(env or {})},
        )
        for line in self.process.stdout:  # after viser's own banner
            if line.startswith("tetherviz explorer: http://"):
                break
        else:
            pytest.fail(f"no address printed; stderr: {self.process.communicate(timeout=60)[1]}")
        self.listening_after_s = time.monotonic() - self.started
        self.url = line.split(": ", 1)[1].strip()
        self.said: list[str] = []  # its stderr, as it comes
        self.reader = threading.Thread(target=lambda: self.said.extend(self.process.stderr), daemon=True)
        self.reader.start()

    def wait_to_say(self, text: str, timeout: float = 60.0) -> None:
        wait_until(lambda: text in "".join(self.said), timeout, f"serve did not say {text!r}")

    def interrupt(self) -> tuple[int, str, float]:
        """Ctrl-C: (exit code, stderr, seconds it took to exit)."""
        pressed = time.monotonic()
        self.process.send_signal(signal.SIGINT)
        self.process.wait(timeout=60)  # stderr is the reader thread's; stdout says nothing more after the address
        took = time.monotonic() - pressed
        self.reader.join(timeout=10)
        return self.process.returncode, "".join(self.said), took


def test_a_port_whose_last_connections_are_closing_is_free():
    from tetherviz.cli.serve import port_free

    with socket.socket() as server:
        server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        server.bind(("127.0.0.1", 0))
        server.listen()
        port = server.getsockname()[1]
        client = socket.create_connection(("127.0.0.1", port))
        accepted, _ = server.accept()
        assert not port_free("127.0.0.1", port)  # listening: in use
        accepted.close()  # the server's side closes first, as a stopped server does: TIME-WAIT
        client.close()
    assert port_free("127.0.0.1", port)


def test_serve_restarts_on_its_port_at_once():
    port = free_port()
    first = Serving("--port", port)
    with open_tab(first.url):
        code, err, took = first.interrupt()
    assert code == 0 and took < STOP_S, err
    again = Serving("--port", port)
    assert again.url == first.url
    code, err, _ = again.interrupt()
    assert code == 0 and "in use" not in err, err


def test_serve_says_it_compiles_listens_at_once_and_stops_at_once_while_compiling(tmp_path):
    # a first run after an install: no fast start built, nothing in numba's cache
    cold = {"TETHERVIZ_CACHE_DIR": str(tmp_path / "built"), "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    serving = Serving("--port", free_port(), env=cold)
    assert serving.listening_after_s < 15  # the first maneuver's compilation alone takes longer
    serving.wait_to_say(COMPILING)  # the first maneuver compiles, behind the server
    code, err, took = serving.interrupt()
    assert code == 0 and took < STOP_S, err  # nor is a fast start built on the way out
    assert err.count(COMPILING) == 1 and "fast start" not in err and "Traceback" not in err, err


@pytest.mark.parametrize("shared", [False, True])
def test_serve_stops_at_once_after_its_first_maneuver(shared):
    serving = Serving("--port", free_port(), *(["--shared"] if shared else []))
    with open_tab(serving.url):
        time.sleep(3.0)  # the first maneuver flown, or flying
        code, err, took = serving.interrupt()
    assert code == 0 and took < STOP_S and "fast start" not in err, err


def test_serve_lesson_refuses_a_bad_lesson_in_one_line_before_it_listens(cli, tmp_path):
    bad = tmp_path / "mine.toml"
    bad.write_text('title = "Mine"\n[[steps]]\ntitle = "One"\npreset = "mars-matchd"\n')
    done = cli("serve", "--lesson", bad, "--port", "1", timeout=60)  # port 1: it would fail later, if it got there
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert "step 1: preset: 'mars-matchd' is not a shipped preset (did you mean 'mars-matched'?)" in done.stderr
    done = cli("serve", "--lesson", "--preset", "mars-matched", timeout=60)
    assert done.returncode == 2 and "give --lesson alone" in done.stderr
