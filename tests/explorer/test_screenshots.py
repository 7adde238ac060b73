"""Screenshots of the explorer for the README, taken in the browser (`python tools/make_screenshots.py`
writes them to docs/screenshots/; a plain test run to test-artifacts/)."""

from __future__ import annotations

import pytest
from explorer_page import dismiss_notifications, open_explorer, pause, wait_for_run

pytestmark = pytest.mark.browser

SHOTS = [
    # file name, preset, view, bending exaggeration, seconds after closest approach
    ("explorer-mars-follow.png", "mars-matched", "follow", 1.0, 0.0),  # the first screen
    ("explorer-jupiter-bending.png", "teach-jupiter-bending", "follow", 10.0, 0.0),
    ("explorer-bending-closeup.png", "teach-matched-vs-unmatched-unmatched", "follow", 100.0, 60.0),  # capped
    ("explorer-orbit-view.png", "mars-unmatched", "orbit", 1.0, 60.0),
]


@pytest.mark.parametrize("filename, preset, view, exaggeration, after_closest_s", SHOTS)
def test_screenshot(explorer, page, screenshot_dir, filename, preset, view, exaggeration, after_closest_s):
    pause(explorer)
    explorer.load_preset(preset)
    assert explorer.wait_until_idle(60)
    explorer.controls.view.value = view
    explorer.controls.exaggeration.value = f"{exaggeration:g}"
    explorer.view.set_view(view)
    explorer.view.set_exaggeration(exaggeration)
    open_explorer(page, explorer)
    explorer.playback.seek(explorer.result.summary.time_of_closest_approach_s + after_closest_s)
    wait_for_run(page, explorer.runs.run_number)
    page.wait_for_timeout(5000)  # software WebGL: let the last frame paint
    dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / filename))
    assert (screenshot_dir / filename).stat().st_size > 10_000
