"""`rerun --serve-web` replays a recording in rerun's bundled web viewer, offline, in headless Chromium."""

from __future__ import annotations

import contextlib
import io
import signal
import socket
import subprocess
from pathlib import Path

import numpy as np
import pytest
from waiting import wait_until

from tetherviz.display import ORBITER_COLOUR, PROBE_COLOUR

pytestmark = pytest.mark.browser

VIEWER_TIMEOUT_S = 90.0  # rerun's wasm viewer in software WebGL, beside the other lanes
SCREENSHOT_TIMEOUT_MS = 120_000  # a screenshot waits for the viewer's next frame
BACKGROUND_3D = np.array([12, 14, 22])  # set by the recording's blueprint
ORBITER_LINE = np.array(ORBITER_COLOUR)  # the explorer's colours: one meaning in browser and rerun
PROBE_LINE = np.array(PROBE_COLOUR)
TIME_BAR = (0.21, 0.853, 0.984)  # left and right end (fractions of the width), height of the collapsed time panel's bar


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rerun_binary() -> str:
    import rerun_cli

    return str(Path(rerun_cli.__file__).parent / "rerun")


def wait_for_port(port: int, process: subprocess.Popen, timeout_s: float = 20.0) -> None:
    def listening() -> bool:
        if process.poll() is not None:
            pytest.fail(f"rerun exited with {process.returncode}: {process.stderr.read().decode()[-2000:]}")
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", port)) == 0

    wait_until(listening, timeout_s, f"rerun did not listen on port {port}", interval=0.2)


@pytest.fixture
def web_viewer_url(flexible_recording):
    """The recording served as README says: `rerun FILE.rrd --serve-web`, on free local ports."""
    web_port, grpc_port = free_port(), free_port()
    process = subprocess.Popen(
        [
            rerun_binary(),
            str(flexible_recording),
            "--serve-web",
            "--bind",
            "127.0.0.1",
            "--web-viewer-port",
            str(web_port),
            "--port",
            str(grpc_port),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        wait_for_port(web_port, process)
        wait_for_port(grpc_port, process)
        yield f"http://127.0.0.1:{web_port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc_port}%2Fproxy"
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot(timeout=SCREENSHOT_TIMEOUT_MS))).convert("RGB")).astype(int)


def _share_near(region: np.ndarray, color: np.ndarray, tolerance: int = 30) -> float:
    return float(np.mean(np.all(np.abs(region - color) <= tolerance, axis=-1)))


def what_is_drawn(pixels: np.ndarray) -> dict[str, bool]:
    """Which parts of the recording's layout are on screen (columns: 3-D views | plots | document)."""
    height, width, _ = pixels.shape
    views_3d = pixels[int(0.06 * height) : int(0.95 * height), : int(0.37 * width)]
    plots = pixels[int(0.06 * height) : int(0.95 * height), int(0.40 * width) : int(0.75 * width)]
    red, green, blue = views_3d[..., 0], views_3d[..., 1], views_3d[..., 2]
    planet = (red > 120) & (red > green + 30) & (green > blue)  # the lit, rust-coloured Mars
    return {
        "3-D views (blueprint background)": _share_near(views_3d, BACKGROUND_3D, 12) > 0.3,
        "planet": float(np.mean(planet)) > 0.02,
        "orbiter tension line": _share_near(plots, ORBITER_LINE) > 5e-4,
        "probe tension line": _share_near(plots, PROBE_LINE) > 5e-4,
    }


def wait_until_drawn(page, timeout_s: float) -> dict[str, bool]:
    """What the viewer draws, once it draws everything (else what it drew last, for the failure to name)."""
    seen: dict[str, bool] = {}

    def everything_drawn() -> bool:
        seen.update(what_is_drawn(_pixels(page)))
        return all(seen.values())

    with contextlib.suppress(AssertionError):
        wait_until(everything_drawn, timeout_s, "the web viewer did not draw everything", interval=1.5)
    return seen


def test_web_viewer_shows_the_3d_view_and_the_plots(page, web_viewer_url, flexible_result, screenshot_dir):
    # Offline: anything not served by the local rerun (web fonts, analytics) is refused at once.
    page.route(
        "**/*", lambda route: route.continue_() if route.request.url.startswith("http://127.0.0.1") else route.abort()
    )
    page.goto(web_viewer_url)
    drawn = wait_until_drawn(page, VIEWER_TIMEOUT_S)
    assert all(drawn.values()), f"not drawn within {VIEWER_TIMEOUT_S} s: {[k for k, v in drawn.items() if not v]}"

    # Scrub to closest approach, where the tether is most loaded, for the documentation screenshot.
    summary = flexible_result.summary
    left, right, bar_y = TIME_BAR
    fraction = summary.time_of_closest_approach_s / summary.duration_s
    viewport = page.viewport_size
    page.mouse.click(viewport["width"] * (left + fraction * (right - left)), viewport["height"] * bar_y)
    page.keyboard.press("Space")  # pause there
    page.wait_for_timeout(1500)
    drawn = wait_until_drawn(page, 10.0)
    assert all(drawn.values()), f"lost after scrubbing: {[k for k, v in drawn.items() if not v]}"
    page.screenshot(path=str(screenshot_dir / "rerun-web-viewer.png"), timeout=SCREENSHOT_TIMEOUT_MS)
