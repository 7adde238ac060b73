"""The explorer's time plots as sent to uPlot, without a browser: the cursor and the angles."""

from __future__ import annotations

import numpy as np
import pytest

from tetherviz import load_preset, simulate
from tetherviz.explorer._plots import CURSOR_RANGE, TICKS, TOP_HEADROOM, plot_definitions, with_cursor, y_axis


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


def test_rod_angles_are_plotted_without_jumps(turning_result):
    history = turning_result.history
    assert np.max(np.abs(np.diff(history.rod_angles_deg, axis=0))) > 180.0
    (angles,) = [series for tab, _, series in plot_definitions(history, 1.0) if tab == "Rod angles"]
    for label, _, values, _ in angles:
        assert np.max(np.abs(np.diff(values))) < 90.0, label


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


def test_angles_read_at_closest_approach_as_the_readouts_do():
    result = simulate(load_preset("mars-matched"))  # the tether turns through -180 deg before closest approach
    (angles,) = [series for tab, _, series in plot_definitions(result.history, 1.0) if tab == "Rod angles"]
    closest = int(np.argmin(result.history.altitude_cm_m))
    chord = dict((label, values) for label, _, values, _ in angles)["chord"]
    assert abs(chord[closest]) <= 180.0
    assert np.isclose((chord[closest] - result.history.tether_angle_deg[closest] + 180.0) % 360.0, 180.0)  # whole turns
    assert np.max(np.abs(np.diff(chord))) < 90.0  # and still unwrapped
