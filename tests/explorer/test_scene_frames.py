"""What the scene sends: every playback frame whole, in one of viser's message windows; arrows over lines."""

from __future__ import annotations

import numpy as np
import pytest
from viser.infra._async_message_buffer import AsyncMessageBuffer

from tetherviz.display import BACKGROUND_COLOUR
from tetherviz.explorer._scene import vertex_colours


@pytest.mark.parametrize("preset", ["mars-matched", "compare: rigid vs flexible"])
def test_a_playback_frame_fits_in_one_message_window(fresh, monkeypatch, preset):
    """viser sends at most `max_window_size` messages at a time: a frame of more is split, and the
    browser may draw its first part (the balls moved, the tether not yet) as a frame of its own."""
    fresh.load_preset(preset)
    assert fresh.wait_until_idle(60)
    pushed = []
    push = AsyncMessageBuffer.push
    monkeypatch.setattr(
        AsyncMessageBuffer, "push", lambda buffer, message: (pushed.append(message), push(buffer, message))
    )
    counts = []
    for time_s in np.linspace(0.0, float(fresh.view.history.time_s[-1]), 40):
        pushed.clear()
        fresh.playback.seek(float(time_s))
        counts.append(len(pushed))
    assert 0 < max(counts) < AsyncMessageBuffer.max_window_size, counts


def _z(node) -> float:
    return float(np.asarray(node.points)[..., 2].max())


def test_every_arrow_is_drawn_above_every_line_and_across_the_tether_on_a_dark_band(fresh):
    """An arrow reads over the tether in any colour (thick white when overloaded) and over an air line:
    it lies above them all. One across the tether (normal force, drag) lies on a band of the background's
    colour a little wider than itself; a tension arrow lies along the tether, with no band to hide it."""
    fresh.load_preset("compare: rigid vs flexible")  # overloaded, with a reference
    assert fresh.wait_until_idle(60)
    fresh.playback.seek(fresh.result.summary.time_of_closest_approach_s)
    nodes = fresh.view.scene._nodes
    arrows = [
        name for name in nodes if name.startswith("/forces/") and name != "/forces/casing" and nodes[name].visible
    ]
    assert len(arrows) == 5
    casing = nodes["/forces/casing"]
    assert casing.visible and casing.thickness > max(nodes[name].thickness for name in arrows)
    assert {tuple(c) for c in np.asarray(casing.colors).reshape(-1, 3)} == {tuple(vertex_colours(BACKGROUND_COLOUR))}
    banded = {tuple(p) for p in np.round(np.asarray(casing.points)[..., :2], 4).reshape(-1, 2)}
    lines = [name for name in nodes if name.split("/")[1] not in ("forces", "guides", "masses")]  # masses: on top
    assert {"/tether", "/tether_overload", "/reference/tether", "/backdrop/atmosphere"} <= set(lines)
    across: set = set()
    for name in arrows:
        points = np.asarray(nodes[name].points)
        if not name.startswith("/forces/tension"):
            drawn = {tuple(p) for p in np.round(points[..., :2], 4).reshape(-1, 2)}
            assert drawn <= banded, name
            across |= drawn
        assert points[..., 2].min() > _z(casing) > max(_z(nodes[line]) for line in lines), name
    assert banded <= across  # no band under a tension arrow: the tether stays in sight beneath it


def test_the_reference_is_drawn_over_the_tether(fresh):
    """Where the pinned reference and the tether coincide (rigid vs flexible), the reference's thin line
    is on top, not hidden under the thicker tether."""
    fresh.load_preset("compare: rigid vs flexible")
    assert fresh.wait_until_idle(60)
    nodes = fresh.view.scene._nodes
    assert _z(nodes["/reference/tether"]) > _z(nodes["/tether_overload"]) >= _z(nodes["/tether"])
    assert nodes["/reference/tether"].thickness < nodes["/tether"].thickness


def _drawn_length(session) -> float:
    """Scene units from the probe's ball to the orbiter's (the rigid tether as drawn)."""
    probe, orbiter = np.asarray(session.view.scene._nodes["/masses"].points)[:, 0, :2]
    return float(np.hypot(*(orbiter - probe)))


def test_a_longer_tether_is_drawn_longer(fresh):
    """Length changes within KEPT_SCALE_RANGE keep the follow view's scale: the tether grows on screen and
    the scale bar stays; far beyond it, the view is scaled for the new length."""
    from tetherviz.explorer._scene import TETHER_UNITS

    length_m = fresh.maneuver.tether_length_m
    before, bar = _drawn_length(fresh), fresh.view.scene._scale_label.text
    assert before == pytest.approx(TETHER_UNITS, rel=1e-3)
    for factor in (1.25, 0.8):
        fresh.change(tether_length_m=factor * length_m)
        assert fresh.wait_until_idle(60)
        assert _drawn_length(fresh) == pytest.approx(factor * before, rel=1e-3)
        assert fresh.view.scene._scale_label.text == bar
    fresh.change(tether_length_m=3.0 * length_m)
    assert fresh.wait_until_idle(60)
    assert _drawn_length(fresh) == pytest.approx(TETHER_UNITS, rel=1e-3)


def _first_screen_calls(monkeypatch, method: str, reference: bool = False) -> list:
    """What the scene's `method` (add_label, add_line_segments) made for the first screen of mars-matched at
    closest approach, in the follow view and then the orbit view (with a pinned `reference`, drawn beside it)."""
    import viser
    from explorer_page import free_port

    from tetherviz import load_preset
    from tetherviz.design import fly
    from tetherviz.explorer._scene import SceneView

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    made: list = []
    try:
        add = getattr(type(server.scene), method)
        monkeypatch.setattr(
            type(server.scene), method, lambda scene, *a, **k: made.append((add(scene, *a, **k), k)) or made[-1][0]
        )
        result = fly(load_preset("mars-matched"))
        view = SceneView(server.scene)
        if reference:
            view.set_reference(result.maneuver, result.history)
        view.set_result(result.maneuver, result.history)
        closest = int(np.argmin(result.history.altitude_cm_m))
        view.show(result.history, closest)
        if method != "add_label":  # the orbit view's labels are not the first screen's
            view.view = "orbit"
            view.show(result.history, closest)
    finally:
        server.stop()
    return made


def test_the_first_screens_labels_are_one_size_and_their_glyphs_primed(monkeypatch):
    """viser's client draws a group of labels (one size, one depth test) once it has rasterized all their glyphs, a
    few per drawn frame: the first screen's labels are one size, every one but the ground label (a group of its own,
    depth-tested) made of the glyphs a new tab is sent first, and those are few."""
    from tetherviz.explorer._scene import LABEL_GLYPHS

    labels = [handle for handle, _ in _first_screen_calls(monkeypatch, "add_label")]
    assert len(labels) > 5 and len({label.font_screen_scale for label in labels}) == 1
    assert [label.name for label in labels if label.depth_test] == ["/guides/surface"]
    assert set("".join(label.text for label in labels if not label.depth_test)) <= set(LABEL_GLYPHS)
    assert len(set(LABEL_GLYPHS) - {" "}) <= 16


def test_every_line_is_drawn_in_screen_pixels(monkeypatch):
    """A line in scene units costs the browser two more shaders (and a second, blended pass each frame) than lines
    in screen pixels, compiled in software while the first screen waits: every line, end masses too, is in pixels."""
    lines = _first_screen_calls(monkeypatch, "add_line_segments", reference=True)
    assert {"/masses", "/reference/masses", "/tether"} <= {handle.name for handle, _ in lines}
    assert {kwargs.get("thickness_units") for _, kwargs in lines} == {"screen"}


def test_the_scenes_alpha_reads_as_the_alpha0_box_and_the_plots_do(fresh):
    """One convention: at t = 0 of the inclined tether, the scene's α is the alpha0 box's, sign and all."""
    fresh.load_preset("teach-inclined-vs-dumbbell-mars")
    assert fresh.wait_until_idle(60)
    fresh.playback.seek(0.0)
    alpha0 = fresh.maneuver.alpha0_deg
    assert alpha0 < 0  # the case the issue saw: -73.76 in the box, "74" in the scene
    assert fresh.view.scene._alpha_label.text == f"α = {alpha0:.0f}°"


def test_the_scenes_alpha_never_reads_minus_zero():
    from tetherviz.explorer._scene import alpha_text

    assert alpha_text(-0.3) == "α = 0°" and alpha_text(-73.76) == "α = -74°" and alpha_text(48.6) == "α = 49°"
