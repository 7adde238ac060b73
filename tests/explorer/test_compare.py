"""Two maneuvers at once: a pinned reference, drawn pale beside the one on screen, and the teaching
pairs opened as such a comparison."""

from __future__ import annotations

import pytest
from explorer_page import choose, dismiss_notifications, open_explorer, readouts_text, settle, wait_for_run

from tetherviz.core.presets import load_preset
from tetherviz.explorer._controls import TEACHING_PAIRS

pytestmark = pytest.mark.browser


def _reference_series(app) -> list[str]:
    return [label for chart in app.view.plots.series_labels() for label in chart if "reference" in label]


def test_pin_a_maneuver_change_it_and_compare_then_clear(fresh, page):
    open_explorer(page, fresh)
    pinned = fresh.result
    page.get_by_role("button", name="Pin as reference").click()
    settle(page, fresh, lambda app: app.view.reference is pinned)
    fresh.change(spin_rate_rad_s=pinned.maneuver.spin_rate_rad_s * 1.2)
    settle(page, fresh, lambda app: app.result is not pinned and app.view.reference is pinned)
    page.wait_for_selector("text=/Compared with the reference/", timeout=20_000)
    text = readouts_text(page)
    now, ref = fresh.result.summary, pinned.summary
    difference = (now.max_tension_N - ref.max_tension_N) / 1e3
    assert f"{now.max_tension_N / 1e3:.3f} kN" in text and f"{ref.max_tension_N / 1e3:.3f} kN" in text
    assert f"{difference:+.3f} kN" in text  # the difference, computed from the two results
    assert len([line for line in text.splitlines() if " kN" in line or " deg" in line]) >= 4
    assert "/reference/tether" in fresh.view.scene._nodes and fresh.view.scene._nodes["/reference/tether"].visible
    assert len(_reference_series(fresh)) >= 4  # every plot draws the reference's curves too
    assert "Pale thin tether" in fresh.view.legend.content
    fresh.playback.seek(fresh.result.summary.time_of_closest_approach_s)  # one time cursor moves both tethers
    before = fresh.view.scene._nodes["/reference/tether"].points.copy()
    fresh.playback.seek(fresh.result.summary.time_of_closest_approach_s + 60.0)
    assert (fresh.view.scene._nodes["/reference/tether"].points != before).any()

    page.get_by_role("button", name="Clear reference").click()
    settle(page, fresh, lambda app: app.view.reference is None)
    page.wait_for_function("() => !document.body.innerText.includes('Compared with the reference')", timeout=20_000)
    assert "/reference/tether" not in fresh.view.scene._nodes and not _reference_series(fresh)


@pytest.mark.parametrize("title", list(TEACHING_PAIRS))
def test_a_teaching_pair_opens_as_a_comparison_that_says_what_to_watch(fresh, page, title):
    reference_name, shown_name = TEACHING_PAIRS[title]
    open_explorer(page, fresh)
    choose(page, "Preset", title)
    reference, shown = load_preset(reference_name), load_preset(shown_name)
    settle(page, fresh, lambda app: app.view.reference is not None and app.result.maneuver == shown, timeout_s=120)
    assert fresh.view.reference.maneuver == reference and fresh.maneuver == shown
    description = fresh.controls.description.content
    assert reference.name in description and shown.name in description and description.count("Watch") == 2
    page.wait_for_selector("text=/Compared with the reference/", timeout=20_000)
    choose(page, "Preset", "mars-matched")  # the pair's reference goes with the pair
    settle(
        page,
        fresh,
        lambda app: app.view.reference is None and app.result.maneuver.name == load_preset("mars-matched").name,
    )


def test_every_pair_names_two_presets_that_say_they_pair():
    for reference_name, shown_name in TEACHING_PAIRS.values():
        assert shown_name in load_preset(reference_name).description
        assert reference_name in load_preset(shown_name).description


def test_screenshot_of_a_comparison(fresh, page, screenshot_dir):
    fresh.load_preset("compare: rigid vs flexible")
    assert fresh.wait_until_idle(120) and fresh.view.reference is not None
    fresh.controls.exaggeration.value = "10"
    fresh.view.set_exaggeration(10.0)
    open_explorer(page, fresh)
    fresh.playback.seek(fresh.result.summary.time_of_closest_approach_s + 120.0)
    wait_for_run(page, fresh.runs.run_number)
    page.wait_for_timeout(5000)  # software WebGL: let the last frame paint
    dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "explorer-compare.png"))
    assert (screenshot_dir / "explorer-compare.png").stat().st_size > 10_000
