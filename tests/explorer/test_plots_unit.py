"""The explorer's time plots as sent to uPlot, without a browser: the cursor and the angles."""

from __future__ import annotations

import numpy as np
import pytest

from tetherviz import load_preset, simulate
from tetherviz.display import shown_angle_deg
from tetherviz.explorer._plots import (
    AXES,
    CURSOR_RANGE,
    DOTTED_TABS,
    TICKS,
    TOP_HEADROOM,
    _series,
    plot_definitions,
    tension_range_kN,
    with_cursor,
    y_axis,
)


def test_plot_cursor_is_a_vertical_line_whose_baseline_is_out_of_sight():
    t = np.arange(5.0)
    x, y, cursor = with_cursor(t, [t**2], 2)
    assert np.all(np.diff(x) >= 0) and np.all(np.isfinite(cursor))  # float64 to viser: no gaps
    assert list(x[2:5]) == [2.0, 2.0, 2.0] and list(y[2:5]) == [4.0, 4.0, 4.0]
    low, high = CURSOR_RANGE
    assert cursor[3] == high
    assert np.all(np.delete(cursor, 3) < low)  # below the cursor's fixed scale: clipped, no line along the bottom


@pytest.fixture(scope="module")
def turning_result():
    """Twenty rods at Mars: the tether turns past -180 deg, where the simulated angles wrap."""
    return simulate(load_preset("mars-matched").replace(rods=20, spring="unstretched"))


def test_angles_that_wrap_are_drawn_as_dots_not_lines_across_the_chart(turning_result):
    history = turning_result.history
    (angles,) = [series for tab, _, series in plot_definitions(history, 1.0) if tab == "Rod angles"]
    assert max(np.max(np.abs(np.diff(values))) for _, _, values, _ in angles) > 180.0  # jumps at +-180 deg
    assert "Rod angles" in DOTTED_TABS
    for label, colour, _, dash in angles:
        drawn = _series(label, colour, dash, dotted=True)
        assert drawn["width"] == 0 and drawn["points"]["show"], label  # no line joins the two edges


@pytest.mark.parametrize(
    "low, high", [(-9.5, 0.9), (0.0, 13.2), (-180.0, 30.0), (85.0, 1140.0), (0.0, 0.0), (3.2, 3.2), (-2e-4, 1e-4)]
)
def test_a_y_axis_has_nice_ticks_and_room_above_the_top_one(low, high):
    (bottom, top), step = y_axis(low, high)
    mantissa = step / 10 ** np.floor(np.log10(step))
    assert any(np.isclose(mantissa, m) for m in (1, 2, 2.5, 5))
    assert bottom <= low and high <= top
    ticks = np.arange(np.ceil(bottom / step - 1e-9), np.floor(top / step + 1e-9) + 1) * step
    assert 2 <= len(ticks) <= TICKS + 3
    assert top - ticks[-1] == pytest.approx(TOP_HEADROOM * step)  # the top tick's label has room above it


def test_every_angle_is_shown_in_one_convention_the_alpha0_box_and_readouts_use():
    """teach-inclined-vs-dumbbell-mars at t = 0 read -73.76 in the alpha0 box, 74 in the scene, 286 in the plot."""
    result = simulate(load_preset("teach-inclined-vs-dumbbell-mars"))
    (angles,) = [series for tab, _, series in plot_definitions(result.history, 1.0) if tab == "Rod angles"]
    chord = dict((label, values) for label, _, values, _ in angles)["chord"]
    assert np.all((chord > -180.0) & (chord <= 180.0))
    assert chord[0] == pytest.approx(result.maneuver.alpha0_deg, abs=0.05)  # the alpha0 box: -73.76
    closest = int(np.argmin(result.history.altitude_cm_m))
    assert chord[closest] == pytest.approx(result.summary.alpha_min_deg, abs=0.5)  # the readouts' alpha_min
    assert shown_angle_deg(result.history.tether_angle_deg[0]) == pytest.approx(result.maneuver.alpha0_deg, abs=0.05)


# Deuteranopia (Machado et al. 2009, severity 1), on linear RGB.
DEUTERANOPIA = np.array(
    [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]]
)


def _seen_with_deuteranopia(hex_colour: str) -> np.ndarray:
    srgb = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)]) / 255.0
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    return np.clip(DEUTERANOPIA @ linear, 0.0, 1.0)


def test_the_breaking_load_line_looks_like_neither_end_even_under_deuteranopia():
    result = simulate(load_preset("mars-unmatched"))
    (tension,) = [series for tab, _, series in plot_definitions(result.history, 1.0) if tab == "Tension"]
    colours = {label: colour for label, colour, _, _ in tension}
    limit = _seen_with_deuteranopia(colours["breaking load"])
    for end in ("orbiter", "probe"):
        assert np.linalg.norm(limit - _seen_with_deuteranopia(colours[end])) > 0.6, (
            end
        )  # vermillion was 0.32 off orange


def test_the_orbiters_curve_is_wider_than_the_probes_drawn_over_it():
    labels = [label for label, *_ in plot_definitions(simulate(load_preset("mars-unmatched")).history, 1.0)[0][2]]
    assert labels.index("orbiter") < labels.index("probe")  # drawn first, so below
    assert _series("orbiter", "#000000")["width"] >= 2 * _series("probe", "#000000")["width"]


def test_the_time_axis_says_what_it_counts_and_in_what_unit():
    assert AXES[0]["label"] == "time since the start (s)"


def test_the_tension_axis_ends_near_the_larger_of_the_peak_and_the_breaking_load():
    result = simulate(load_preset("mars-unmatched"))  # F_max 6.19 kN, breaking load 6.28 kN
    low, high = tension_range_kN(result.history, result.maneuver.breaking_load_N)
    (bottom, top), _ = y_axis(low, high)
    largest = max(result.summary.max_tension_N, result.maneuver.breaking_load_N) / 1e3
    assert high == pytest.approx(largest) and top <= 1.25 * largest  # it ran to 10.7 kN, 1.7 times


def test_new_charts_are_sent_once_with_the_cursor_in_place(turning_result, monkeypatch):
    """A tab's first frame carries every chart's data once: made at the cursor, not made and then moved."""
    import viser
    from explorer_page import free_port
    from viser.infra._async_message_buffer import AsyncMessageBuffer

    from tetherviz.explorer._plots import Plots

    pushed = []
    push = AsyncMessageBuffer.push
    monkeypatch.setattr(
        AsyncMessageBuffer, "push", lambda buffer, message: (pushed.append(message), push(buffer, message))
    )
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        plots = Plots(server.gui)
        pushed.clear()
        frame = turning_result.history.frames // 2
        plots.set_history(turning_result.history, turning_result.summary.breaking_load_N, frame)
    finally:
        server.stop()
    charts = [m for m in pushed if type(m).__name__ == "GuiUplotMessage"]
    data_updates = [m for m in pushed if type(m).__name__ == "GuiUpdateMessage" and "data" in m.updates]
    assert len(charts) == 4 and not data_updates
    cursor = [np.asarray(chart.props.data[-1]) for chart in charts]
    assert all(c.argmax() == frame // plots._stride + 1 for c in cursor)  # the cursor's top is at the frame shown
