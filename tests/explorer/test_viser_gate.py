"""The message gate: what a browser may send, checked on the wire (raw websockets, no browser)."""

from __future__ import annotations

import inspect
import time

import pytest
from explorer_page import free_port
from raw_tab import RawTab
from waiting import wait_until

from tetherviz.explorer._viser_gate import uuid_of

ANSWER_S = 5.0  # a refused value is sent back at once; this is only the bound of the wait
WAIT_S = 30.0  # what a server on a loaded 2-core machine may take to answer


@pytest.fixture(scope="module")
def shared():
    """A shared explorer, a raw driving tab and a raw watch tab."""
    from tetherviz.explorer import Explorer

    explorer = Explorer(preset="mars-matched", port=free_port(), shared=True)
    assert explorer.wait_until_idle(120)
    driver, watcher = RawTab(explorer.url), RawTab(explorer.url, "/watch")
    wait_until(
        lambda: len(explorer.server.get_clients()) == 2 and explorer.watchers,
        WAIT_S,
        "never came: len(explorer.server.get_clients()) == 2 and explorer.watchers",
    )
    yield explorer, driver, watcher
    driver.close()
    watcher.close()
    explorer.stop()


def settled(session, *tabs) -> None:
    """The session idle, and what the server sent the tabs so far read, so a test sees only its own answers."""
    assert session.wait_until_idle(60)
    for tab in tabs:
        tab.received(0.3)


def test_the_viser_internals_the_gate_relies_on_are_there():
    """Fails loudly when a viser upgrade moves what the gate hooks into (pinned: >=1.1,<1.2)."""
    import viser
    from viser import _gui_api, _gui_handles, _messages
    from viser.infra import _infra

    assert viser.__version__.startswith("1.1."), viser.__version__
    dispatch = inspect.getsource(_infra.WebsockServer._background_worker)
    # every message goes through these two attribute look-ups, made at call time (so an instance's own wins)
    assert "self._handle_incoming_message(client_id, message)" in dispatch
    assert "client_connection._handle_incoming_message(client_id, message)" in dispatch
    # connect callbacks run before the consumer reads the first message; the request is known by then
    assert dispatch.index("self._live_connections[client_id] = connection") < dispatch.index("self._client_connect_cb")
    assert dispatch.index("self._client_connect_cb") < dispatch.index("_message_consumer(connection")
    assert inspect.iscoroutinefunction(_infra.WebsockMessageHandler._handle_incoming_message)
    updates = inspect.getsource(_gui_api.GuiApi._handle_gui_updates)
    assert "self._gui_input_handle_from_uuid.get(message.uuid" in updates and "setattr(handle_state" in updates
    assert "_container_handle_from_uuid" in inspect.getsource(_gui_api.GuiApi.__init__)
    assert {"uuid", "parent_container_id", "gui_api"} <= set(_gui_handles._GuiHandleState.__dataclass_fields__)
    assert list(_messages.GuiUpdateMessage.__dataclass_fields__)[:2] == ["uuid", "updates"]


def test_a_watch_tab_changes_nothing_for_the_driver(shared):
    explorer, driver, watcher = shared
    session, controls = explorer.session, explorer.session.controls
    settled(session, watcher)
    spin, text = uuid_of(controls.spin), uuid_of(controls.override)
    watcher.update(spin, update_cb=[])  # would leave the Spin slider without its callback, for every tab
    watcher.update(spin, removed=True)  # would remove it
    watcher.update(spin, value=30.0)
    driver.update(text, value="tether_length_m=20000")
    wait_until(
        lambda: controls.override.value == "tether_length_m=20000",
        WAIT_S,
        "never came: controls.override.value == 'tether_length_m=20000'",
    )
    watcher.update(text, value="v_inf_m_s=9999")  # what the driver's next Apply would fly
    assert watcher.updates_of(text, ANSWER_S)[-1:] == [{"value": "tether_length_m=20000"}]  # shown back as it is
    v_inf = session.maneuver.v_inf_m_s
    driver.update(uuid_of(controls.apply_override), value=True)
    wait_until(
        lambda: session.maneuver.tether_length_m == 20000,
        WAIT_S,
        "never came: session.maneuver.tether_length_m == 20000",
    )
    assert session.maneuver.v_inf_m_s == v_inf
    driver.update(spin, value=21.5)  # the slider still works for the driver
    wait_until(
        lambda: session.maneuver.spin_rate_rad_s == pytest.approx(0.0215),
        WAIT_S,
        "never came: session.maneuver.spin_rate_rad_s == pytest.approx(0.0215)",
    )
    assert controls.spin.value == 21.5
    settled(session)


def test_a_preset_that_is_not_offered_reads_no_file(shared, tmp_path, monkeypatch):
    from tetherviz.explorer import _app

    explorer, driver, _ = shared
    session, controls = explorer.session, explorer.session.controls
    settled(session, driver)
    secret = tmp_path / "secret.toml"
    secret.write_text('first_key_is_secret = "x"\n')
    reads = []
    monkeypatch.setattr(_app, "read_preset", lambda name: reads.append(name))
    preset, shown = uuid_of(controls.preset), controls.preset.value
    answers = []
    for path in ("/etc/passwd", "/etc/shadow", str(tmp_path / "missing.toml"), str(secret)):
        driver.update(preset, value=path)
        answers.append(driver.updates_of(preset, ANSWER_S))
    assert answers == [[{"value": shown}]] * 4  # the same answer for each: no oracle
    assert reads == [] and controls.preset.value == shown and not session.view.error.visible


REFUSED = [  # (control, value): none of them is offered by the control
    ("view", "sideways"),
    ("exaggeration", "1e9"),
    ("spin", 1e9),
    ("spin", -1.0),
    ("spin", "fast"),
    ("spin", float("nan")),
    ("spin", True),
    ("rods", [3]),
    ("diameter", float("inf")),
    ("forces", "yes"),
    ("forces", 1),
    ("override", "x" * 10_000),
]


@pytest.mark.parametrize(("control", "value"), REFUSED, ids=[f"{c}={str(v)[:12]}" for c, v in REFUSED])
def test_a_value_the_control_does_not_offer_is_refused(shared, control, value):
    explorer, driver, _ = shared
    session = explorer.session
    settled(session, driver)
    handle = getattr(session.controls, control)
    before, view, maneuver = handle.value, session.view.scene.view, session.maneuver
    driver.update(uuid_of(handle), value=value)
    assert driver.updates_of(uuid_of(handle), ANSWER_S) == [{"value": before}]
    assert handle.value == before and session.view.scene.view == view and session.maneuver == maneuver


def test_only_a_value_is_taken_and_only_from_a_shown_enabled_control(shared):
    explorer, driver, _ = shared
    session, controls = explorer.session, explorer.session.controls
    settled(session, driver)
    driver.update(uuid_of(controls.spin), value=20.0, visible=False)  # a value with something else
    assert driver.updates_of(uuid_of(controls.spin), ANSWER_S) == [{"value": controls.spin.value}]
    assert controls.spin.visible and controls.cancel.disabled
    generation = session.runs.run_number
    driver.update(uuid_of(controls.cancel), value=True)  # a disabled button
    driver.update(uuid_of(controls.trim), value=False)  # a button's only value is its click
    driver.update(uuid_of(controls.speed), value="50x")  # then a change that lands, after both
    wait_until(lambda: session.playback.speed == 50.0, WAIT_S, "never came: session.playback.speed == 50.0")
    assert session.runs.run_number == generation


def test_a_message_the_explorer_never_offers_is_dropped(shared, monkeypatch):
    explorer, driver, watcher = shared
    asked = []
    monkeypatch.setattr(explorer.server, "request_share_url", lambda *a, **k: asked.append(a))
    for tab in (driver, watcher):
        tab.send({"type": "ShareUrlRequest"})  # would open a public tunnel to this server
        tab.send({"type": "GuiFormDirtyMessage", "uuid": "x"})  # would be sent on to every tab
    driver.update(uuid_of(explorer.session.controls.speed), value="10x")
    wait_until(
        lambda: explorer.session.playback.speed == 10.0, WAIT_S, "never came: explorer.session.playback.speed == 10.0"
    )
    time.sleep(0.5)  # the request would go to viser's thread pool
    assert asked == []


def test_only_the_offered_presets_load_and_the_teachers_file_is_one(tmp_path, monkeypatch):
    from tetherviz.core.presets import load_preset, to_toml
    from tetherviz.explorer import Explorer, _app

    lesson = tmp_path / "lesson.toml"
    lesson.write_text(to_toml(load_preset("jupiter-matched").replace(name="lesson")))
    explorer = Explorer(preset=str(lesson), port=free_port(), shared=True)
    try:
        session, preset = explorer.session, explorer.session.controls.preset
        settled(session)
        assert preset.value == str(lesson) and session.maneuver.name == "lesson"  # Reset reloads it, too
        reads = []
        monkeypatch.setattr(_app, "read_preset", lambda name: reads.append(name) or load_preset(name))
        session.load_preset("/etc/passwd")  # however a name gets here, only an offered one is read
        assert reads == [] and "is not one of the presets offered" in session.view.error.content
        driver = RawTab(explorer.url)
        driver.update(uuid_of(preset), value="mars-matched")
        wait_until(lambda: session.maneuver.planet == "Mars", WAIT_S, "never came: session.maneuver.planet == 'Mars'")
        driver.update(uuid_of(preset), value=str(lesson))
        wait_until(lambda: session.maneuver.name == "lesson", WAIT_S, "never came: session.maneuver.name == 'lesson'")
        assert reads == ["mars-matched", str(lesson)]
        driver.close()
    finally:
        explorer.stop()


def test_a_started_explorer_has_loaded_what_a_tabs_session_uses():
    """viser reads a button's icon from an archive of thousands the first time it is shown, and loads its image
    encoder on the first image (some 0.3 s in all, which the first tab's session waited for): loaded at start."""
    import sys

    from viser import _icons

    from tetherviz.explorer import Explorer
    from tetherviz.explorer._controls import ICONS

    _icons.svg_from_icon.cache_clear()
    explorer = Explorer(port=free_port())
    try:
        assert explorer.wait_until_idle(120)
        assert _icons.svg_from_icon.cache_info().currsize == len(ICONS)
        assert "imageio.v3" in sys.modules or "cv2" in sys.modules  # the encoder viser found
    finally:
        explorer.stop()
