"""The explorer's Study panel: a corridor or a Monte Carlo of the maneuver on screen, in the background."""

from __future__ import annotations

import re
from types import SimpleNamespace

import pytest
from explorer_page import dismiss_notifications, free_port, open_explorer, pause
from waiting import wait_until

from tetherviz.core.presets import load_preset
from tetherviz.explorer._study import ROBUST, design_outcome, outcome_markdown
from tetherviz.study import StudySpec, StudyTable, read_study, run_study

distributed = pytest.mark.distributed  # the panel's studies run on an embedded Dask cluster


@pytest.fixture(scope="module")
def app():
    from tetherviz.explorer import Explorer

    explorer = Explorer(preset="mars-unmatched", port=free_port(), shared=True)
    assert explorer.wait_until_idle(120)
    session = explorer.session
    pause(session)  # the studies are of the design on screen, not of its motion
    session.playback.seek(session.result.summary.time_of_closest_approach_s)  # the moment its screenshots show
    yield session
    explorer.stop()


class RecordingClient:
    """Stands in for a browser client: keeps what would have been downloaded."""

    def __init__(self):
        self.files = {}

    def send_file_download(self, name, data, save_immediately=False):
        self.files[name] = data


@distributed
def test_corridor_of_the_maneuver_on_screen_is_shown_with_its_figure_and_table(app, tmp_path):
    app.study.start("corridor")
    assert app.study.wait(300)
    result = app.study.result
    assert result.maneuver.periapsis_radius_m == app.maneuver.periapsis_radius_m  # the maneuver on screen
    text = app.study.summary.content
    if result.lower_edge_m is None:
        assert "No corridor" in text
    else:
        assert (
            f"{result.width_m / 1e3:.3f} km wide" in text and result.lower_cause in text and result.upper_cause in text
        )
    assert app.study.figure.visible and app.study.figure.image.shape[0] > 200
    client = RecordingClient()
    app.study.download(client)
    (path := tmp_path / "study.parquet").write_bytes(client.files["tetherviz-study.parquet"])
    assert len(read_study(path)) == len(result.table) > 20


@distributed
def test_a_running_study_leaves_the_explorer_responsive(app):
    app.study.start("monte carlo")
    wait_until(lambda: app.study.progress.value > 0, 120, "no case landed")  # the engine is up, cases are landing
    app.change(alpha0_deg=app.maneuver.alpha0_deg + 0.25)  # the explorer's own run does not queue behind the study
    assert app.wait_until_idle(30)
    assert app.study.running  # it was done while the study was still flying its cases
    assert app.study.wait(120) and app.study.result.complete and app.study.result.cases == 500


@distributed
def test_a_study_can_be_cancelled_and_keeps_what_it_flew(app):
    app.study.start("monte carlo")
    wait_until(lambda: app.study.progress.value > 0, 120, "no case landed")  # the engine is up, cases are landing
    app.study.cancel()
    assert app.study.wait(60)
    result = app.study.result
    assert result.complete is False and 0 < result.cases < 500
    assert "cancelled" in app.study.status.content
    assert app.study.cancel_button.disabled and not app.study.corridor_button.disabled  # idle again


@distributed
@pytest.mark.browser
def test_study_tab_in_the_browser_shows_the_odds(app, page, screenshot_dir):
    open_explorer(page, app)
    page.get_by_role("tab", name="Study").click()
    page.get_by_role("button", name="Monte Carlo (500 cases)").click()
    page.wait_for_selector("text=/500 dispersed maneuvers/", timeout=180_000)
    assert page.locator("text=/95 % interval/").count() >= 1
    page.wait_for_function("() => [...document.images].some(i => i.naturalWidth > 200)", timeout=30_000)
    page.wait_for_timeout(2000)  # software WebGL: let the scene behind the panel paint
    dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "explorer-study.png"))


@distributed
def test_a_study_that_fails_says_so_and_the_panel_stays_usable(app, monkeypatch):
    from tetherviz import study

    def lost_cluster(*args, **kwargs):
        raise OSError("connection to the scheduler lost")

    monkeypatch.setattr(study, "corridor", lost_cluster)
    app.study.start("corridor")
    assert app.study.wait(60)
    assert (
        "corridor failed" in app.study.status.content and "connection to the scheduler lost" in app.study.status.content
    )
    monkeypatch.undo()
    app.study.start("corridor")
    assert app.study.wait(120) and "done" in app.study.status.content


def test_a_stopped_study_says_what_stopped_it():
    spec = StudySpec.explicit(
        load_preset("mars-matched").replace(output_step_s=10.0), [{"alpha0_deg": a} for a in (0, 1, 2)]
    )
    whole = run_study(spec, workers=0)
    assert outcome_markdown("monte carlo", whole) == "**monte carlo** done: 3 maneuvers flown"
    cancelled = run_study(spec, workers=0, cancel=lambda: True)
    assert (
        outcome_markdown("corridor", cancelled) == "**corridor** stopped (cancelled): the 0 maneuvers finished so far"
    )
    lost = "engine lost: scheduler connection lost after 2 of 3 cases"
    text = outcome_markdown("monte carlo", StudyTable(whole.table.slice(0, 2), spec, complete=False, stopped=lost))
    assert text == f"**monte carlo** stopped ({lost}): the 2 maneuvers finished so far" and "cancelled" not in text


@distributed
def test_study_figures_read_at_panel_size_and_go_stale_with_the_design(app):
    from matplotlib.text import Text

    from tetherviz.explorer._study import PANEL_DPI, panel_figure

    app.load_preset("mars-unmatched")
    assert app.wait_until_idle(60)
    app.study.start("monte carlo")
    assert app.study.wait(600)
    result = app.study.result
    height, width, _ = app.study.figure.image.shape
    assert width <= 460 and app.study.figure.visible  # shown unscaled in the 460 px panel (it was 1210 px wide)
    figure = panel_figure("monte carlo", result)
    sizes = [t.get_fontsize() * PANEL_DPI / 72 for t in figure.findobj(Text) if t.get_text() and t.get_visible()]
    assert min(sizes) >= 15.0  # px; the command line's figure shrunk to the panel had 5 px text
    if result.outcomes["captured"].p < 0.5:
        assert app.study.summary.content.startswith("**On a knife edge**: only ")
    app.change(spin_rate_rad_s=app.maneuver.spin_rate_rad_s * 1.01)  # the design on screen changes
    assert not app.study.figure.visible
    assert "The last study was of an earlier design" in app.study.summary.content
    assert app.wait_until_idle(60)


def test_a_stopped_design_search_never_says_complete():
    stopped = design_outcome(SimpleNamespace(stopped="cancelled", message="stopped: cancelled"))
    assert stopped == f"**{ROBUST}** stopped (cancelled): not complete, the best design so far is kept"
    assert "complete:" not in stopped
    converged = design_outcome(SimpleNamespace(stopped="", message="converged: no lighter design one step away"))
    assert converged == f"**{ROBUST}** complete: converged: no lighter design one step away"


@distributed
@pytest.mark.browser
def test_design_for_99_in_the_browser_shows_the_best_so_far_keeps_it_when_stopped_and_loads_it(
    app, page, screenshot_dir
):
    page.set_viewport_size({"width": 1280, "height": 720})
    open_explorer(page, app)
    page.get_by_role("tab", name="Study").click()
    page.get_by_role("button", name="Design for 99 %").click()
    best = page.wait_for_selector("p:text-matches('^Best so far: ')", timeout=300_000)  # the first candidate has flown
    odds = re.compile(r"[\d.]+ kg, success (\d+) of 400 \([\d.]+ %\), lower Wilson bound (0\.\d{4}|1\.0000)")
    assert odds.search(best.inner_text()), best.inner_text()
    page.get_by_role("button", name="Cancel study").click()
    page.wait_for_selector("text=/stopped \\(cancelled\\): not complete/", timeout=60_000)
    result = app.study.designed
    assert result.stopped == "cancelled" and not result.final  # the search's own word: not complete
    summary = page.wait_for_selector(
        "p:text-matches('^Best so far \\\\(search stopped, not complete\\\\): ')", timeout=10_000
    )
    successes = int(odds.search(summary.inner_text()).group(1))
    assert successes == result.best.successes and f"{result.best.lower_bound:.4f}" in summary.inner_text()
    dismiss_notifications(page)
    page.get_by_role("button", name="Load the design found").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_dir / "explorer-design-for-99.png"))
    page.get_by_role("button", name="Load the design found").click()
    wait_until(lambda: app.maneuver == result.maneuver, 30, "the design found was not loaded")
    page.wait_for_selector("text=/Of an earlier design/", timeout=10_000)  # the search was of the design before it
    assert app.wait_until_idle(60)
