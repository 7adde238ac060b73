"""The offline scene: one HTML file, opened from disk with no server, draws the tether and plays it."""

from __future__ import annotations

import io

import numpy as np
import pytest

from tetherviz import load_preset, simulate

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def bending():
    return simulate(load_preset("teach-jupiter-bending"))


def drawn_pixels(png: bytes) -> np.ndarray:
    """Mask of the coloured pixels of the scene's middle (the tether, its masses and arrows), leaving out
    the white page, the grey guides and labels, and the player's bar at the bottom."""
    from PIL import Image

    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    height, width, _ = image.shape
    vivid = image.max(axis=-1) - image.min(axis=-1) > 40
    middle = np.zeros_like(vivid)
    middle[height // 5 : 4 * height // 5, width // 4 : 3 * width // 4] = True
    return vivid & middle


def test_the_saved_scene_plays_from_disk(page, tmp_path, bending, screenshot_dir):
    from tetherviz.explorer._offline import save_scene_html

    path = save_scene_html(bending, tmp_path / "bending.html")
    errors, requests = [], []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("request", lambda request: requests.append(request.url))
    page.goto(f"file://{path}")
    page.wait_for_selector("canvas", timeout=60_000)
    page.wait_for_timeout(3000)
    first = drawn_pixels(page.screenshot())
    assert first.sum() > 200, "no tether drawn"
    moved = None
    for _ in range(20):  # the playback runs on: within 20 s the tether has turned
        page.wait_for_timeout(1000)
        later = drawn_pixels(page.screenshot(path=str(screenshot_dir / "offline-scene.png")))
        changed = (first ^ later).sum() / max(first.sum(), later.sum())
        if changed > 0.5:
            moved = changed
            break
    assert moved is not None, "the tether did not move during playback"
    assert errors == []
    assert all(url.startswith(("file:", "data:", "blob:")) for url in requests), requests  # no network
