"""The browser explorer in headless Chromium: connect, slide, switch, fail, share."""

from __future__ import annotations

import pytest
from explorer_page import (
    PLOT_TABS,
    choose,
    control,
    fill,
    nudge_slider,
    open_advanced,
    open_explorer,
    plot_titles,
    readouts_text,
    scene_pixels,
    settle,
    wait_for_run,
)
from waiting import wait_until

from tetherviz.explorer._plots import AXIS_FONT

pytestmark = pytest.mark.browser


def test_page_connects_and_shows_a_complete_maneuver(fresh, page):
    fresh.playback.toggle_playing()  # the explorer opens playing
    open_explorer(page, fresh)
    page.get_by_role("button", name="Pause").click()
    assert len(fresh.server.get_clients()) >= 1
    text = readouts_text(page)
    assert "captured" in text and "e_f" in text and "breaking" in text and "propellant" in text
    assert page.locator("canvas").count() >= 1
    assert plot_titles(page) == ["Tension (kN)", "Normal force (N)", "Rod angles alpha (deg)", "Altitude (km)"]
    assert page.get_by_text("Tether colour = tension").count() == 1  # the colour legend


AXIS_LABELS_JS = """() => Object.values(window.__viserTestpoints.uplots).map(
    tp => tp.chart.axes.map(axis => (axis._values || []).length))"""  # uPlot's tick labels, per axis


def test_plots_keep_their_axes_while_playing(fresh, page):
    fresh.playback.toggle_playing()  # the cursor moves while the charts are first drawn
    open_explorer(page, fresh)
    page.locator(".uplot").first.scroll_into_view_if_needed()  # a chart out of view is not drawn
    page.wait_for_timeout(3000)
    labels_per_axis = page.evaluate(AXIS_LABELS_JS)
    assert all(labels > 0 for chart in labels_per_axis for labels in chart), labels_per_axis


# Per drawn chart, by title: how far below the top of its plot area its highest y tick is (CSS px),
# and the top of its y scale.
TOP_TICK_JS = """() => Object.values(window.__viserTestpoints.uplots).map(tp => tp.chart)
    .filter(u => (u.axes[1]._splits || []).length > 0)
    .map(u => [u.root.querySelector('.u-title')?.innerText,
               [u.valToPos(Math.max(...u.axes[1]._splits), 'y'), u.scales.y.max]])"""


# mars-unmatched has the same charts as mars-matched (rigid): its new y ranges are sent to them in place
@pytest.mark.parametrize("preset", ["teach-jupiter-bending", "mars-unmatched"])
def test_every_charts_top_tick_label_is_drawn_whole(fresh, page, preset):
    open_explorer(page, fresh)
    fresh.load_preset(preset)
    assert fresh.wait_until_idle(60)
    wait_for_run(page, fresh.runs.run_number)
    half_label_px = int(AXIS_FONT.split("px")[0]) / 2  # a label is centred on its tick
    seen: dict = {}

    def charts_drawn(count: int):
        """Whether `count` charts have been drawn so far, reading those on screen now."""
        return lambda: seen.update(dict(page.evaluate(TOP_TICK_JS))) or len(seen) >= count

    for count, tab in enumerate(PLOT_TABS, start=1):  # a tab draws its chart once shown: wait, however slow
        page.get_by_role("tab", name=tab, exact=True).click()
        wait_until(
            charts_drawn(count), 20, f"the {tab} tab drew no chart", pause=lambda s: page.wait_for_timeout(s * 1000)
        )
    assert set(seen) == set(fresh.view.plots.y_ranges()), seen
    for title, (offset, top) in seen.items():
        assert offset >= half_label_px, (title, offset)
        assert top == pytest.approx(fresh.view.plots.y_ranges()[title][1]), title  # the range the server sent


def test_moving_a_slider_updates_readouts_and_scene(fresh, page):
    open_explorer(page, fresh)
    before_text, before_pixels = readouts_text(page), scene_pixels(page)
    expected = fresh.maneuver.spin_rate_rad_s + 10 * 1e-5  # ten steps of 0.01 mrad/s
    nudge_slider(page, "Spin (mrad/s)", steps=10)
    settle(page, fresh, lambda app: app.maneuver.spin_rate_rad_s == pytest.approx(expected))
    assert readouts_text(page) != before_text
    assert scene_pixels(page) != before_pixels


def test_switching_presets(fresh, page):
    open_explorer(page, fresh)
    choose(page, "Preset", "jupiter-unmatched")
    page.wait_for_selector("text=Jupiter, unmatched probe", timeout=20_000)
    wait_for_run(page, fresh.runs.run_number)
    assert fresh.maneuver.planet == "Jupiter"
    assert page.locator("text=/apoapsis/").count() >= 1
    open_advanced(page)
    assert control(page, "Planet").input_value() == "Jupiter"


def test_flexible_model_with_rods(fresh, page):
    open_explorer(page, fresh)
    open_advanced(page)
    choose(page, "Model", "flexible")
    settle(page, fresh, lambda app: app.maneuver.rods == 3)
    page.wait_for_selector("text=/flexible, 3 rods, spring unstretched/", timeout=20_000)
    assert fresh.result.summary.rods == 3


STATUS_LOG_JS = """() => {
  window.__statuses = [];
  new MutationObserver(() => {
    const status = document.body.innerText.match(/Run \\d+: [^\\n]*/);
    const log = window.__statuses;
    if (status && log[log.length - 1] !== status[0]) log.push(status[0]);
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}"""


def test_a_long_run_streams_into_the_page(fresh, page):
    open_explorer(page, fresh)
    open_advanced(page)
    page.evaluate(STATUS_LOG_JS)
    fill(page, "Set field", "rods=80", submit=False)
    settle(page, fresh, lambda app: app.controls.override.value == "rods=80")
    page.get_by_role("button", name="Apply").click()
    settle(page, fresh, lambda app: app.result.summary.rods == 80)
    statuses = page.evaluate("() => window.__statuses")
    run = f"Run {fresh.runs.run_number}: "
    streamed = [i for i, s in enumerate(statuses) if s.startswith(run + "streaming")]
    completed = [i for i, s in enumerate(statuses) if s.startswith(run + "complete")]
    assert streamed and completed and streamed[0] < completed[0], statuses  # partial maneuvers shown first


def test_invalid_value_shows_error_and_keeps_last_good(fresh, page):
    open_explorer(page, fresh)
    good = fresh.result
    open_advanced(page)
    fill(page, "Diameter (mm)", "0")
    page.wait_for_selector("text=/Diameter: 0 mm is not allowed/", timeout=10_000)  # the control's words and unit
    assert fresh.result is good  # nothing re-simulated, last good maneuver still on screen
    assert "captured" in readouts_text(page)
    fill(page, "Set field", "rods=500", submit=False)
    settle(page, fresh, lambda app: app.controls.override.value == "rods=500")
    page.get_by_role("button", name="Apply").click()
    page.wait_for_selector("text=/rods: 500(\\.0)? is outside the allowed range/", timeout=10_000)
    assert fresh.result is good


def test_two_tabs_see_the_same_state(fresh, browser):
    pages = [browser.new_context(viewport={"width": 1400, "height": 900}).new_page() for _ in range(2)]
    try:
        for pg in pages:
            open_explorer(pg, fresh)
        assert len(fresh.server.get_clients()) >= 2
        nudge_slider(pages[0], "Length (km)", steps=5)
        settle(pages[0], fresh, lambda app: app.maneuver.tether_length_m == pytest.approx(19_500.0))
        wait_for_run(pages[1], fresh.runs.run_number)
        assert readouts_text(pages[0]) == readouts_text(pages[1])
        assert control(pages[1], "Length (km)").input_value() == "19.5"
    finally:
        for pg in pages:
            pg.context.close()


def test_trim_action_reports_its_root(fresh, page):
    open_explorer(page, fresh)
    page.get_by_role("button", name="Trim alpha0").click()
    page.wait_for_selector("text=/Trim: alpha0 = /", timeout=30_000)
    assert abs(fresh.result.summary.e_final - 0.9999) < 1e-6


def test_the_maneuver_on_screen_downloads_as_preset_time_history_and_scene(fresh, page, tmp_path):
    from tetherviz import load_preset

    open_explorer(page, fresh)
    nudge_slider(page, "Length (km)", steps=3)  # a design that is in no preset file
    settle(page, fresh, lambda app: app.maneuver.tether_length_m == pytest.approx(19_300.0))
    open_advanced(page)
    with page.expect_download() as preset_download:
        page.get_by_role("button", name="Save preset (.toml)").click()
    assert preset_download.value.suggested_filename == "Mars-matched-probe-published-rigid-optimum.toml"
    preset_download.value.save_as(tmp_path / "design.toml")
    assert load_preset(tmp_path / "design.toml") == fresh.result.maneuver  # reopens as the same maneuver
    with page.expect_download() as history_download:
        page.get_by_role("button", name="Save time history (.csv)").click()
    history_download.value.save_as(tmp_path / "history.csv")
    rows = (tmp_path / "history.csv").read_text().splitlines()
    assert rows[0].startswith("time_s,") and len(rows) == fresh.result.history.frames + 1
    with page.expect_download(timeout=60_000) as scene_download:
        page.get_by_role("button", name="Save scene (.html)").click()
    assert scene_download.value.suggested_filename.endswith(".html")
    scene_download.value.save_as(tmp_path / "scene.html")
    assert "window.__VISER_EMBED_DATA__" in (tmp_path / "scene.html").read_text()  # plays offline: test_offline.py


def test_the_time_box_follows_a_preset_load(fresh, page):
    open_explorer(page, fresh)
    page.get_by_role("button", name="Jump to closest approach").click()
    closest = fresh.result.summary.time_of_closest_approach_s
    page.wait_for_function(
        f"() => [...document.querySelectorAll('input')].some(i => i.value === '{int(closest)}')", timeout=10_000
    )
    assert fresh.playback.time_s == pytest.approx(closest)
    choose(page, "Preset", "mars-unmatched")
    settle(page, fresh, lambda app: app.maneuver.name.startswith("Mars, unmatched"))
    time_box = control(page, "Time (s)", "input[not(@role)]")
    page.wait_for_function("(box) => box.value === '0'", arg=time_box.element_handle(), timeout=10_000)
    assert fresh.playback.time_s == 0.0


def test_every_listed_planet_flies(fresh, page):
    open_explorer(page, fresh)
    open_advanced(page)
    planets = fresh.controls.planet.options
    for planet in planets:
        if planet == fresh.maneuver.planet:
            continue
        choose(page, "Planet", planet)
        settle(page, fresh, lambda app, planet=planet: app.result.maneuver.planet == planet, timeout_s=60.0)
        assert not fresh.view.error.visible, (planet, fresh.view.error.content)
        assert control(page, "Planet").input_value() == planet


def test_an_edited_preset_is_marked_modified_and_reset_restores_it(fresh, page):
    open_explorer(page, fresh)
    edited_m = fresh.maneuver.tether_length_m + 200.0  # two steps of 0.1 km
    nudge_slider(page, "Length (km)", steps=2)
    settle(page, fresh, lambda app: app.maneuver.tether_length_m == pytest.approx(edited_m))  # both steps arrived
    page.wait_for_selector("text=/Modified: the text above describes the preset/", timeout=10_000)
    page.get_by_role("button", name="Reset").click()
    settle(page, fresh, lambda app: app.maneuver == app.preset_maneuver)
    page.wait_for_function("() => !document.body.innerText.includes('Modified:')", timeout=10_000)
    assert fresh.maneuver == fresh.preset_maneuver
