"""A class in the explorer: a session per tab, a shared mode with read-only tabs, and a budget per run."""

from __future__ import annotations

import contextlib
import time

import pytest
from explorer_page import choose, dismiss_notifications, free_port, pause, readouts_text, wait_for_run
from waiting import wait_until

pytestmark = pytest.mark.browser


@contextlib.contextmanager
def running_explorer(**options):
    from tetherviz.explorer import Explorer

    explorer = Explorer(port=free_port(), **options)
    try:
        assert explorer.wait_until_idle(120)
        if explorer.shared:  # a shared maneuver opens playing; these tests look at its design, not its motion
            pause(explorer.session)
        yield explorer
    finally:
        explorer.stop()


def new_tab(browser, explorer, url=None):
    """A tab of its own (own browser context) and, per tab, the session the explorer made for it."""
    known = set(explorer.sessions)
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    page = context.new_page()
    page.goto(url or explorer.url)
    session = None
    if not explorer.shared:
        wait_until(lambda: set(explorer.sessions) - known, 30, "no session for the new tab")
        (client_id,) = set(explorer.sessions) - known
        session = explorer.sessions[client_id]
        assert session.wait_until_idle(60)
    if url is None:  # a watch tab shows no status line
        wait_for_run(page, (session or explorer.session).runs.run_number)
    else:
        page.locator(".uplot").first.wait_for(timeout=60_000)
    dismiss_notifications(page)
    return page, session


LABEL_PIXELS = 3000  # nine labels on light boxes, each some 1,000 pixels; arrows and guides far fewer


def _label_pixels(page) -> int:
    """Pixels of the scene in the near-white, unsaturated grey of the labels' boxes."""
    import io

    import numpy as np
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(page.locator("canvas").first.screenshot())).convert("RGB")).astype(int)
    grey = (rgb.min(axis=2) > 215) & (rgb.max(axis=2) - rgb.min(axis=2) < 12)
    return int(grey.sum())


def test_each_tab_has_its_own_maneuver(browser):
    with running_explorer() as explorer:
        first, mine = new_tab(browser, explorer)
        # a tab opens paused at closest approach, its scene drawn whole (labels are lost when sent too early)
        assert not mine.playback.playing and mine.playback.time_s == mine.result.summary.time_of_closest_approach_s
        assert (
            mine.view.history.time_s[mine.playback.frame_index()] >= mine.playback.time_s - mine.maneuver.output_step_s
        )
        # software WebGL rasterises a glyph a frame: the labels come seconds after the scene, later on a busy machine
        wait_until(
            lambda: _label_pixels(first) > LABEL_PIXELS,
            60,
            "the scene's labels (shells, alpha, ground, scale) are missing",
            pause=lambda seconds: first.wait_for_timeout(seconds * 1000),
        )
        second, theirs = new_tab(browser, explorer)
        assert mine is not theirs
        choose(first, "Preset", "jupiter-matched")  # a person's change in the first tab only
        wait_until(
            lambda: mine.result and mine.result.maneuver.planet == "Jupiter" and not mine.runs.lane.busy,
            30,
            "the first tab did not fly its new preset",
        )
        wait_for_run(first, mine.runs.run_number)
        assert mine.maneuver.planet == "Jupiter" and theirs.maneuver.planet == "Mars"
        assert f"{mine.result.summary.e_final:.6f}" in readouts_text(first)
        assert f"{theirs.result.summary.e_final:.6f}" in readouts_text(second)
        assert readouts_text(first) != readouts_text(second)
        first.context.close()
        second.context.close()


def test_a_closed_tab_ends_its_session_and_its_run(browser):
    with running_explorer() as explorer:
        page, session = new_tab(browser, explorer)
        session.change(rods=100, spring="unstretched", tolerance=1e-12)  # a run of several seconds
        time.sleep(0.2)
        page.context.close()
        wait_until(lambda: not (session.runs.lane.busy or explorer.sessions), 10, "the closed tab's run went on")
        assert session.closed and explorer.known_result(session.maneuver) is None  # the half-run left nothing


def test_a_run_over_budget_is_stopped_with_a_message_and_other_tabs_go_on(browser):
    with running_explorer(run_budget_s=0.3) as explorer:
        heavy_page, heavy = new_tab(browser, explorer)
        light_page, light = new_tab(browser, explorer)
        heavy.change(rods=100, spring="unstretched", output_step_s=0.5)
        light.change(spin_rate_rad_s=light.maneuver.spin_rate_rad_s * 1.01)
        assert heavy.wait_until_idle(30) and light.wait_until_idle(30)
        heavy_page.wait_for_selector("text=/too slow for the explorer's 0.3 s per run/", timeout=20_000)
        assert heavy.result.maneuver.rods == 1  # the last good maneuver stays on screen
        wait_for_run(light_page, light.runs.run_number)
        assert light.result.maneuver.spin_rate_rad_s == light.maneuver.spin_rate_rad_s
        heavy_page.context.close()
        light_page.context.close()


def test_shared_mode_shows_one_maneuver_everywhere_and_watch_tabs_have_no_controls(browser):
    with running_explorer(shared=True) as explorer:
        presenter, _ = new_tab(browser, explorer)
        audience, _ = new_tab(browser, explorer, explorer.watch_url)
        assert explorer.watchers and not explorer.sessions  # one session, the server's
        assert presenter.get_by_role("button", name="Trim alpha0").is_visible()
        assert not audience.get_by_role("button", name="Trim alpha0").is_visible()
        assert audience.locator(".uplot").first.is_visible()  # plots and readouts stay
        choose(presenter, "Preset", "jupiter-matched")
        session = explorer.session
        wait_until(
            lambda: session.result.maneuver.planet == "Jupiter" and not session.runs.lane.busy,
            30,
            "the shared maneuver did not fly the presenter's preset",
        )
        wait_for_run(presenter, session.runs.run_number)
        shown = f"{session.result.summary.e_final:.6f}"
        for page in (presenter, audience):  # the audience has no status line: it follows the readouts
            page.wait_for_function(f"() => document.body.innerText.includes('{shown}')", timeout=20_000)
            assert shown in readouts_text(page)
        presenter.context.close()
        audience.context.close()


def test_a_change_from_a_watch_tab_is_ignored():
    from tetherviz.explorer._app import WATCH_PATH

    with running_explorer(shared=True) as explorer:

        class Watcher:
            client_id = 12345

        explorer.watchers.add(Watcher.client_id)
        assert not explorer.accepts(Watcher()) and not explorer.accepts(None)
        assert WATCH_PATH in explorer.watch_url


_BEST_SHOWN_IN_READOUTS = """() => {
    const text = document.body.innerText;
    const best = text.match(/Lightest so far: ([\\d.]+) kg/), shown = text.match(/: ([\\d.]+) kg vs propellant/);
    if (!shown) return null;
    if (!best) return /Optimise (cancelled|stopped|: the lightest)/.test(text) ? parseFloat(shown[1]) : null;  // ended
    return Math.abs(parseFloat(best[1]) - parseFloat(shown[1])) < 0.06 ? parseFloat(best[1]) : null;
}"""  # the scene's readouts follow the best point, not the start


def _shown_mass_kg(page) -> float:
    import re

    return float(re.search(r": ([\d.]+) kg vs propellant", readouts_text(page)).group(1))


def test_the_optimiser_shows_its_best_design_as_it_improves_and_keeps_it(browser):
    with running_explorer(preset="jupiter-matched", shared=True) as explorer:
        page, _ = new_tab(browser, explorer)
        start_mass = _shown_mass_kg(page)
        page.get_by_role("button", name="Optimise").click()
        page.wait_for_selector("text=/Lightest so far: [\\d.]+ kg/", timeout=120_000)
        # The search moves on while we look: read both numbers in one evaluation and compare them there.
        live = page.wait_for_function(_BEST_SHOWN_IN_READOUTS, timeout=30_000).json_value()
        assert live != start_mass
        # The search may have ended meanwhile (Cancel then disabled): both ways keep the best, so press it only if live.
        page.evaluate(
            """() => { const cancel = [...document.querySelectorAll('button')].find(b => b.innerText.trim() === 'Cancel');
                       if (cancel && !cancel.disabled) cancel.click(); }"""
        )
        page.wait_for_selector("text=/Optimise cancelled|Optimise: the lightest|Optimise stopped/", timeout=60_000)
        session = explorer.session
        assert session.wait_until_idle(30)
        assert session.maneuver.tether_mass_kg <= live + 0.005  # kept: the best so far, or a lighter one
        assert abs(_shown_mass_kg(page) - session.maneuver.tether_mass_kg) < 0.06
        page.context.close()
