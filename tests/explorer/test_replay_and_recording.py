"""Recordings in the explorer: `serve --replay FILE.rrd` and the Save recording button."""

from __future__ import annotations

import pytest
from explorer_page import free_port, open_advanced, open_explorer, pause, plot_titles, readouts_text

from tetherviz import load_preset, simulate

pytestmark = pytest.mark.browser


def test_replay_shows_the_recorded_maneuver_without_simulating(tmp_path, page):
    from tetherviz.explorer import Explorer
    from tetherviz.recording import write_recording

    result = simulate(load_preset("mars-unmatched"))
    path = write_recording(result, tmp_path / "flyby.rrd")
    server = Explorer(port=free_port(), replay=path, shared=True)
    app = server.session
    try:
        assert app.wait_until_idle(30)
        assert app.runs.run_number == 1 and not app.runs.lane.busy  # nothing was re-simulated
        pause(app)  # what the replay shows, not its motion, is looked at here
        open_explorer(page, app)
        page.wait_for_selector("text=/Replaying/")
        text = readouts_text(page)
        assert f"{result.summary.e_final:.6f}" in text
        assert plot_titles(page) == ["Tension (kN)", "Normal force (N)", "Rod angles alpha (deg)", "Altitude (km)"]
        assert page.get_by_role("button", name="Trim alpha0").count() == 0  # design controls hidden
        open_advanced(page)
        with page.expect_download() as download:
            page.get_by_role("button", name="Save recording (.rrd)").click()
        assert download.value.suggested_filename.endswith(".rrd")
    finally:
        server.stop()
