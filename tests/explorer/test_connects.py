"""Many tabs connecting at once (raw websockets, no browser): none holds another's change, none leaves memory."""

from __future__ import annotations

import gc
import re
import time
import tracemalloc

import pytest
from explorer_page import free_port
from raw_tab import CAMERA, RawTab
from waiting import wait_until

from tetherviz.explorer._viser_gate import uuid_of

IDLE_TABS = 40  # more than viser's 32 callback threads: each blocked one delayed every tab's change
CHANGE_LANDS_S = 2.0  # a Spin change on an idle server lands in some 0.05 s
WAIT_S = 30.0  # what a server on a loaded 2-core machine may take to answer
COMPLETE = re.compile(r"Run \d+: complete")


@pytest.fixture(scope="module")
def explorer():
    from tetherviz.explorer import Explorer

    explorer = Explorer(port=free_port())
    assert explorer.wait_until_idle(120)
    yield explorer
    explorer.stop()


def test_tabs_connecting_hold_no_other_tabs_change(explorer):
    driver = RawTab(explorer.url)
    driver.send(CAMERA)  # its viewer mounted: its session is built
    wait_until(lambda: len(explorer.sessions) == 1, WAIT_S, "never came: len(explorer.sessions) == 1")
    (session,) = explorer.sessions.values()
    assert session.wait_until_idle(60)
    idle = [RawTab(explorer.url) for _ in range(IDLE_TABS)]  # connected, their viewers never report again
    wait_until(
        lambda: len(explorer.server.get_clients()) == IDLE_TABS + 1,
        WAIT_S,
        "never came: len(explorer.server.get_clients()) == IDLE_TABS + 1",
    )
    driver.update(uuid_of(session.controls.spin), value=21.0)
    started = time.monotonic()
    wait_until(
        lambda: session.maneuver.spin_rate_rad_s == pytest.approx(0.021),
        WAIT_S,
        "never came: session.maneuver.spin_rate_rad_s == pytest.approx(0.021)",
    )
    took = time.monotonic() - started
    for tab in idle:
        tab.close()
    driver.close()
    assert took < CHANGE_LANDS_S, f"the change took {took:.1f} s"
    wait_until(
        lambda: not explorer.sessions and not explorer.server.get_clients(),
        WAIT_S,
        "never came: not explorer.sessions and not explorer.server.get_clients()",
    )


def test_a_tab_closed_before_its_session_was_built_leaves_nothing(explorer):
    from tetherviz.explorer._app import VIEWER_MOUNT_TIMEOUT_S

    gc.collect()
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(10):
        RawTab(explorer.url).close()  # connected (its first camera), gone before its viewer reported again
    time.sleep(VIEWER_MOUNT_TIMEOUT_S + 2)  # when its session would be built
    wait_until(lambda: not explorer.server.get_clients(), WAIT_S, "never came: not explorer.server.get_clients()")
    gc.collect()
    held = (tracemalloc.get_traced_memory()[0] - before) / 10
    tracemalloc.stop()
    assert not explorer.sessions  # none built for a tab that is gone
    assert held < 200e3, f"{held / 1e6:.2f} MB held per closed tab"


@pytest.mark.parametrize("preset", ["mars-unmatched", "mars-matched"])
def test_a_tabs_first_maneuver_comes_in_one_message_window(preset):
    """A frame of more than viser's window of messages is split, and the browser draws each part in a frame
    of its own (a slow one, on a software-rendered page): the first maneuver's scene, its air lines' labels
    and the status that says it is complete come in one message window."""
    from tetherviz.explorer import Explorer

    explorer = Explorer(preset=preset, port=free_port())
    assert explorer.wait_until_idle(120)
    try:
        windows = _first_windows(explorer)
    finally:
        explorer.stop()
    (last,) = [window for window in windows if any(_says(m, COMPLETE) for m in window)]
    names = {m.get("name") for m in last}
    assert "/tether" in names and any(str(name).startswith("/air_labels/") for name in names), sorted(map(str, names))


def test_a_new_tab_is_sent_its_labels_glyphs_before_its_session(explorer):
    """The frames after a tab's first maneuver are a software-rendered page's slowest, and viser's client draws a
    group of labels only once it has rasterized all their glyphs: a tab is sent them as soon as it connects, in a
    hidden label, while its page still sets up and before its session is built."""
    from tetherviz.explorer._scene import LABEL_GLYPHS

    sessions = len(explorer.sessions)
    tab = RawTab(explorer.url)  # connected (its first camera); its viewer has not reported again
    try:
        sent = tab.received(WAIT_S, until=lambda m: m.get("type") == "LabelMessage")
        assert len(explorer.sessions) == sessions  # no session yet
    finally:
        tab.close()
    labels = [m for m in sent if m.get("type") == "LabelMessage"]
    assert [(m["name"], m["props"]["text"]) for m in labels] == [("/glyph_primer", LABEL_GLYPHS)]


def _first_windows(explorer) -> list[list[dict]]:
    """The message windows a new tab receives, up to the one that says its first run is complete."""
    tab = RawTab(explorer.url)
    tab.send(CAMERA)  # its viewer mounted: its session is built
    windows: list[list[dict]] = []
    deadline = time.monotonic() + WAIT_S
    while time.monotonic() < deadline and not any(_says(m, COMPLETE) for window in windows for m in window):
        windows += tab.received_windows(1.0)
    tab.close()
    return windows


def _says(message: dict, pattern: re.Pattern) -> bool:
    """Whether a GUI message sets a markdown text that `pattern` finds."""
    return message.get("type") == "GuiUpdateMessage" and bool(
        pattern.search(str(message.get("updates", {}).get("_markdown", "")))
    )
