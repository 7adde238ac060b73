"""A recording and the explorer show one maneuver alike: the same words and the same colours.

Both draw from `tetherviz.display` and `tetherviz.core.result`; these tests read what each
actually shows (the recording through rerun's own reader, the explorer's scene nodes, readouts
and plot series) and compare them, so a colour or a wording changed on one side only fails here.
"""

from __future__ import annotations

import numpy as np
import pytest
from rrd_contents import read_rrd, static, temporal
from test_web_viewer import free_port

from tetherviz import display
from tetherviz.core.result import format_summary, summary_rows
from tetherviz.display import outcome_sentence
from tetherviz.explorer._plots import plot_definitions
from tetherviz.explorer._readouts import _explained as explained
from tetherviz.explorer._scene import vertex_colours


@pytest.fixture(scope="module")
def shown(flexible_recording):
    from tetherviz.explorer import Explorer

    server = Explorer(replay=str(flexible_recording), port=free_port(), shared=True)
    try:
        app = server.session
        assert app.wait_until_idle(60)
        app.playback.seek(app.result.summary.time_of_closest_approach_s)  # every arrow drawn (drag is zero far out)
        yield app
    finally:
        server.stop()


@pytest.fixture(scope="module")
def entities(flexible_recording):
    return read_rrd(flexible_recording)


def _rgb(colour) -> tuple[int, int, int]:
    """A rerun colour (packed 0xRRGGBBAA) or an RGB triple, as an RGB triple."""
    if isinstance(colour, int):
        return (colour >> 24) & 255, (colour >> 16) & 255, (colour >> 8) & 255
    return tuple(int(c) for c in colour[:3])


def test_the_summary_reads_the_same_in_the_recording_and_the_explorer(shown, entities, flexible_result):
    (overview,) = static(entities["/info/overview"], "TextDocument:text")
    assert format_summary(flexible_result) in overview
    sentence = outcome_sentence(flexible_result)  # what happened, in plain words: the same in both
    assert sentence in overview
    readouts = shown.view.readouts.content
    (_, outcome), *rows = summary_rows(flexible_result)
    assert readouts.startswith(sentence) and f"Outcome: {outcome} " in readouts
    for label, value in rows:
        assert f"| {explained(label)} | {value.replace('|', chr(92) + '|')} |" in readouts  # hover text aside


def test_end_masses_and_their_plot_lines_have_one_colour_each(shown, entities):
    recorded = {
        end: _rgb(static(entities[f"/world/tether_frame/{end}"], "Points3D:colors")[0]) for end in ("orbiter", "probe")
    }
    probe, orbiter = (_as_sent(c) for c in np.asarray(shown.view.scene._nodes["/masses"].colors)[:, 0])
    assert recorded == {"orbiter": _rgb(orbiter), "probe": _rgb(probe)}
    definitions = plot_definitions(shown.result.history, shown.result.summary.breaking_load_N)
    plots = {tab: series for tab, _, series in definitions}
    for end in ("orbiter", "probe"):
        recorded_line = _rgb(static(entities[f"/plots/tension/{end}"], "SeriesLines:colors")[0])
        explorer_line = next(colour for label, colour, _, _ in plots["Tension"] if label == end)
        assert display.hex_colour(recorded_line) == explorer_line == display.hex_colour(recorded[end])
    assert recorded["orbiter"] != recorded["probe"]


@pytest.mark.parametrize(
    "arrow", ["tension_on_orbiter", "normal_on_orbiter", "tension_on_probe", "normal_on_probe", "drag_on_probe"]
)
def test_force_arrows_have_the_same_colour(shown, entities, arrow):
    recorded = _rgb(static(entities[f"/world/tether_frame/forces/{arrow}"], "Arrows3D:colors")[0])
    drawn = shown.view.scene._nodes[f"/forces/{arrow}"].colors
    assert {tuple(int(c) for c in row) for row in np.asarray(drawn).reshape(-1, 3)} == {
        tuple(int(c) for c in vertex_colours(recorded))  # sent decoded, so that the browser shows `recorded`
    }


def _as_sent(sent) -> np.ndarray:
    """The colour a sent (decoded) vertex colour shows as: the inverse of `vertex_colours`."""
    linear = np.asarray(sent, float) / 255.0
    encoded = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)
    return np.round(255.0 * encoded).astype(int)


def test_the_tether_is_coloured_by_one_tension_map(shown, entities, flexible_result):
    """The same tension gets the same colour: compare the recording's rod colours at closest
    approach with the explorer's tether segments over each rod's middle."""
    times, colours = temporal(entities["/world/tether_frame/tether"], "LineStrips3D:colors")
    frame = int(np.argmin(np.abs(times - flexible_result.summary.time_of_closest_approach_s)))
    recorded = [_rgb(c) for c in colours[frame]]
    drawn = np.asarray(shown.view.scene._nodes["/tether"].colors)[:, 0]
    drawn = np.array([_as_sent(c) for c in drawn])
    rods = flexible_result.maneuver.rods
    breaking = flexible_result.maneuver.breaking_load_N
    for rod, colour in enumerate(recorded):
        middle = drawn[int((rod + 0.5) / rods * (len(drawn) - 1))]
        # within one rod the tension varies; both sides must map it to nearby colours on one map
        assert np.max(np.abs(np.array(colour, int) - middle.astype(int))) <= 40, (rod, colour, middle)
    assert tuple(display.tension_colours(np.array([2.0 * breaking]), breaking)[0]) == display.OVERLOAD_COLOUR
