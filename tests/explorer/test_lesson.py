"""The Lesson screen: a guided lesson walked step by step in a browser at 1280x720, its controls gated as the
Lab's are, and watch tabs following the teacher's steps."""

from __future__ import annotations

import pytest
from explorer_page import dismiss_notifications, free_port, wait_for_run
from raw_tab import CAMERA as CAMERA_REPORT
from raw_tab import RawTab
from waiting import wait_until

from tetherviz.core.presets import load_preset
from tetherviz.explorer._lesson import LESSON_SLIDERS, MIN_TEXT_PX, STEPPING
from tetherviz.explorer._viser_gate import added_at_top, split_offline_page, uuid_of
from tetherviz.study.lessons import load_lesson

LESSON = load_lesson("bending")
PROJECTOR = {"width": 1280, "height": 720}
WAIT_S = 60.0  # a loaded 2-core machine renders WebGL in software
# Every element with text of its own that is on screen, and its font size as drawn (computed size times the
# element's drawn scale): the ones smaller than the least the Lesson allows.
SMALL_TEXT = """(least) => [...document.querySelectorAll('body *')].flatMap(el => {
  if (![...el.childNodes].some(n => n.nodeType === 3 && n.textContent.trim())) return [];
  const box = el.getBoundingClientRect(), style = getComputedStyle(el);
  if (!box.width || !box.height || style.visibility === 'hidden' || box.bottom < 0 || box.top > innerHeight) return [];
  const drawn = parseFloat(style.fontSize) * (el.offsetHeight ? box.height / el.offsetHeight : 1);
  return drawn < least ? [`${drawn.toFixed(1)} px: ${el.textContent.trim().slice(0, 40)}`] : [];
})"""


@pytest.fixture(scope="module")
def lesson():
    """A shared explorer on the bending lesson: one session, driven from the page or from here."""
    from tetherviz.explorer import Explorer

    explorer = Explorer(port=free_port(), shared=True, lesson=LESSON)
    assert explorer.wait_until_idle(120), "the first step did not finish"
    yield explorer
    explorer.stop()


def on_step(session, index: int) -> bool:
    """The session shows step `index`, its run done and the step's time set."""
    return session.lesson.step == index and not session.runs.lane.busy and session.result is not None


def open_step(session, index: int) -> None:
    session.lesson.open_step(index)
    wait_until(lambda: on_step(session, index), WAIT_S, f"step {index + 1} never opened")


def visible_sliders(page) -> int:
    return sum(1 for slider in page.get_by_role("slider").all() if slider.is_visible())


@pytest.mark.browser
def test_the_lesson_walks_step_by_step_at_projector_size(browser, lesson, screenshot_dir):
    session = lesson.session
    open_step(session, 0)
    context = browser.new_context(viewport=PROJECTOR)
    context.set_default_timeout(WAIT_S * 1000)  # a click waits for a page busy drawing WebGL in software
    page = context.new_page()
    page.goto(lesson.url)
    wait_for_run(page, session.runs.run_number)
    dismiss_notifications(page)
    for index, step in enumerate(LESSON.steps):
        heading = f"Step {index + 1} of {len(LESSON.steps)}: {step.title}"
        page.get_by_text(heading).wait_for(timeout=WAIT_S * 1000)
        wait_until(lambda i=index: on_step(session, i), WAIT_S, f"step {index + 1} did not settle")
        wait_for_run(page, session.runs.run_number)
        result = session.result
        assert result.maneuver == load_preset(step.preset), f"step {index + 1} shows another maneuver"
        assert session.playback.time_s == pytest.approx(step.opening_time_s(result)), (
            f"step {index + 1} opens elsewhere"
        )
        page.get_by_text(f"Time: {session.playback.time_s:.0f} s").wait_for(timeout=WAIT_S * 1000)
        assert page.get_by_text(f"Opens on the preset {step.preset}").is_visible()
        assert page.evaluate(SMALL_TEXT, MIN_TEXT_PX) == []
        assert visible_sliders(page) == len(LESSON_SLIDERS)
        assert min(track.bounding_box()["width"] for track in page.locator(".mantine-Slider-track").all()) >= 150
        dismiss_notifications(page)  # headless Chromium's software-WebGL notice may come late
        page.mouse.move(640, 700)  # no button's hint over the panel
        page.screenshot(path=str(screenshot_dir / f"lesson-step-{index + 1}.png"))
        page.get_by_role("button", name=STEPPING[1]).click()  # past the last step: stays there
    page.get_by_role("button", name=STEPPING[0]).click()
    page.get_by_text(f"Step {len(LESSON.steps) - 1} of").wait_for(timeout=WAIT_S * 1000)
    wait_until(lambda: on_step(session, len(LESSON.steps) - 2), WAIT_S, "Back did not open the step before")
    context.close()


@pytest.mark.browser
def test_play_pause_jump_reset_and_the_switch_to_the_lab_and_back(browser, lesson):
    session = lesson.session
    open_step(session, 1)  # opens at the peak tension, after closest approach
    context = browser.new_context(viewport=PROJECTOR)
    context.set_default_timeout(WAIT_S * 1000)  # a click waits for a page busy drawing WebGL in software
    page = context.new_page()
    page.goto(lesson.url)
    wait_for_run(page, session.runs.run_number)
    dismiss_notifications(page)
    opened = session.playback.time_s
    page.get_by_role("button", name="Play", exact=True).click()
    page.get_by_role("button", name="Pause", exact=True).wait_for(timeout=WAIT_S * 1000)
    wait_until(lambda: session.playback.time_s != opened, WAIT_S, "Play did not move the time")
    page.get_by_role("button", name="Pause", exact=True).click()
    wait_until(lambda: not session.playback.playing, WAIT_S, "Pause did not stop playback")
    page.get_by_role("button", name="Jump to closest approach").click()
    closest = session.result.summary.time_of_closest_approach_s
    wait_until(lambda: session.playback.time_s == closest, WAIT_S, "Jump did not go to closest approach")
    length = page.get_by_role("slider").nth(2)
    length.focus()
    length.press("ArrowRight")
    wait_until(
        lambda: session.maneuver.tether_length_m != load_preset(LESSON.steps[1].preset).tether_length_m,
        WAIT_S,
        "the Length slider changed nothing",
    )
    page.get_by_role("button", name="Reset").click()
    wait_until(lambda: on_step(session, 1) and session.maneuver == load_preset(LESSON.steps[1].preset), WAIT_S, "Reset")
    assert session.playback.time_s == pytest.approx(opened)

    page.get_by_role("button", name="Lab", exact=True).click()
    page.get_by_text("Rod angles", exact=True).first.wait_for(timeout=WAIT_S * 1000)  # the Lab's plots
    assert page.get_by_text("Preset", exact=True).first.is_visible() and visible_sliders(page) > len(LESSON_SLIDERS)
    assert not page.get_by_role("button", name=STEPPING[1]).is_visible()
    assert session.controls.preset.value == LESSON.steps[1].preset  # the Lab opens on the step's maneuver
    page.get_by_role("button", name="Lesson", exact=True).click()
    page.get_by_role("button", name=STEPPING[1]).wait_for(timeout=WAIT_S * 1000)
    assert (
        visible_sliders(page) == len(LESSON_SLIDERS) and not page.get_by_text("Preset", exact=True).first.is_visible()
    )
    context.close()


def admitted(explorer, handle, value) -> bool:
    """Whether the gate lets a driving tab's new `value` of `handle` through."""
    from viser import _messages

    return explorer.gate.admits(-1, _messages.GuiUpdateMessage(uuid_of(handle), {"value": value}))


def test_the_lesson_and_the_lab_take_only_the_shown_screens_controls(lesson):
    """Hidden controls are refused on the wire: the Lab's behind the Lesson (its panel of results and studies
    too), the Lesson's behind the Lab."""
    session = lesson.session
    open_step(session, 2)
    study, step = session.study.corridor_button, session.lesson.stepping
    assert not admitted(lesson, study, True) and admitted(lesson, step, STEPPING[1])
    session.lesson.show_screen("Lab")
    assert admitted(lesson, study, True) and not admitted(lesson, step, STEPPING[1])
    session.lesson.show_screen("Lesson")
    tab = RawTab(lesson.url)
    try:
        time_before, speed = session.controls.time.value, session.playback.speed
        tab.update(uuid_of(session.controls.speed), value="100x")  # a Lab control, hidden behind the Lesson
        tab.update(uuid_of(session.lesson.stepping), value="Skip ▶▶")  # not one of the offered steps
        tab.update(uuid_of(session.lesson.switch), value="Lab")  # lands, after both
        wait_until(lambda: session.lesson.screen == "Lab", WAIT_S, "the switch to the Lab did not land")
        assert (
            session.playback.speed == speed and session.lesson.step == 2 and session.controls.time.value == time_before
        )
        tab.update(uuid_of(session.lesson.stepping), value=STEPPING[1])  # the Lesson's, hidden behind the Lab
        tab.update(uuid_of(session.lesson.switch), value="Lesson")
        wait_until(lambda: session.lesson.screen == "Lesson", WAIT_S, "the switch back did not land")
        assert session.lesson.step == 2
        tab.update(uuid_of(session.lesson.stepping), value=STEPPING[1])
        wait_until(lambda: session.lesson.step == 3, WAIT_S, "Next did not land")
    finally:
        tab.close()


def test_a_watch_tab_follows_the_teachers_steps_and_steps_nothing(lesson):
    session = lesson.session
    open_step(session, 0)
    teacher, watcher = RawTab(lesson.url), RawTab(lesson.url, "/watch")
    try:
        wait_until(lambda: lesson.watchers, WAIT_S, "the watch tab never connected")
        watcher.received(1.0)
        watcher.update(uuid_of(session.lesson.stepping), value=STEPPING[1])  # refused: a watcher steps nothing
        teacher.update(uuid_of(session.lesson.stepping), value=STEPPING[1])
        wait_until(lambda: on_step(session, 1), WAIT_S, "the teacher's Next did not land")
        assert session.lesson.step == 1  # once: the watcher's Next was refused
        assert any("### Step 2 of" in str(m.get("updates", {})) for m in watcher.received(5.0))
    finally:
        teacher.close()
        watcher.close()


def test_the_viser_internals_the_lesson_relies_on_are_there(lesson):
    """Fails loudly when a viser upgrade moves what the Lesson screen and its offline page use (pinned: 1.1)."""
    gui = lesson.server.gui
    with added_at_top(gui) as added:
        note = gui.add_markdown("a note")
        with gui.add_folder("a folder"):
            gui.add_markdown("inside")
    assert added[0] is note and len(added) == 2  # the folder, not what is inside it
    for handle in added:
        handle.remove()
    from viser import _gui_handles, _messages

    assert callable(_gui_handles.MainPanelHandle._queue_placement)  # default_width sends a width of None through it
    assert _messages.GuiSetPanelWidthMessage("viser-control-panel", None, counter=0, run_id="").width is None
    page = lesson.server.get_scene_serializer().as_html()
    player, scene = split_offline_page(page)
    assert "__VISER_EMBED_DATA__" not in player and player.replace("</head>", scene + "</head>", 1) == page


def test_each_tab_opens_on_the_lesson_and_every_steps_flight_is_ready():
    """Per tab (serve --lesson's default): a tab's own session opens step 1 paused at its moment, and the server
    flew every step before any tab asked, so Next finds its flight done."""
    from tetherviz.explorer import Explorer

    explorer = Explorer(port=free_port(), lesson=LESSON)
    tab = None
    try:
        assert explorer.wait_until_idle(120)
        assert all(explorer.known_result(load_preset(step.preset)) is not None for step in LESSON.steps)
        tab = RawTab(explorer.url)
        tab.send(CAMERA_REPORT)  # the second camera report: the page's viewer has mounted
        wait_until(lambda: explorer.sessions, WAIT_S, "no session for the tab")
        (session,) = explorer.sessions.values()
        wait_until(lambda: on_step(session, 0), WAIT_S, "the tab did not open step 1")
        assert not session.playback.playing and session.lesson.screen == "Lesson"
        assert session.playback.time_s == pytest.approx(LESSON.steps[0].opening_time_s(session.result))
    finally:
        if tab is not None:
            tab.close()
        explorer.stop()
