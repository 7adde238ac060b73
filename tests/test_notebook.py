"""The notebook path: `result.plot()` draws the explorer's plots, `result.show()` its scene inline."""

from __future__ import annotations

import html
import warnings

import numpy as np
import pytest

from tetherviz import load_preset, simulate


@pytest.fixture(scope="module")
def bending():
    return simulate(load_preset("teach-jupiter-bending"))


def test_plot_draws_tension_normal_force_rod_angles_and_altitude(bending):
    figure = bending.plot()
    assert [ax.get_ylabel() for ax in figure.axes] == [
        "Tension (kN)",
        "Normal force (N)",
        "Rod angles alpha (deg)",
        "Altitude (km)",
    ]
    tension, _, angles, _ = figure.axes
    peak_kN = max(np.max(line.get_ydata()) for line in tension.get_lines() if line.get_label() != "breaking load")
    assert peak_kN == pytest.approx(bending.history.tension_profile_N.max() / 1e3, rel=0.02)
    rod_lines = [line for line in angles.get_lines() if line.get_label().startswith("rod ")]
    assert len(rod_lines) == bending.maneuver.rods


@pytest.mark.slow
def test_show_puts_the_offline_scene_inline_in_a_notebook(bending):
    from IPython.core.interactiveshell import InteractiveShell
    from IPython.utils.capture import capture_output

    InteractiveShell.instance()
    try:
        with capture_output() as captured, warnings.catch_warnings():
            warnings.simplefilter("error")  # nothing for the notebook's user to read but the scene
            assert bending.show(height=400) is None
    finally:
        InteractiveShell.clear_instance()
    frame = captured.outputs[0].data["text/html"]
    assert frame.startswith("<div><iframe srcdoc=") and 'height="400"' in frame
    assert "window.__VISER_EMBED_DATA__" in html.unescape(frame)
