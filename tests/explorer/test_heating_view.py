"""The explorer with heating: the tether coloured by temperature (its key in the legend) and a temperature tab."""

import numpy as np
import pytest
import viser

from tetherviz import load_preset, simulate
from tetherviz.display import TEMPERATURE_COLOURS, temperature_colours
from tetherviz.explorer._controls import CONTROL_OF_FIELD
from tetherviz.explorer._plots import plot_definitions
from tetherviz.explorer._scene import SceneView, legend_html


@pytest.fixture(scope="module")
def heated():
    return simulate(load_preset("mars-matched").replace(heating="on", rods=3, spring="unstretched"))


def test_the_temperature_tab_has_a_line_per_rod_only_with_heating(heated):
    tabs = {tab: series for tab, _, series in plot_definitions(heated.history, heated.maneuver.breaking_load_N)}
    rods = heated.history.rod_temperature_K
    assert [label for label, *_ in tabs["Temperature"]] == ["rod 1", "rod 2", "rod 3"]
    np.testing.assert_array_equal(tabs["Temperature"][0][2], rods[:, 0])
    assert rods.max() == pytest.approx(heated.summary.peak_tether_temperature_K, abs=1.0)  # frames vs substeps
    cold = simulate(heated.maneuver.replace(heating="off"))
    assert "Temperature" not in {tab for tab, _, _ in plot_definitions(cold.history, 1.0)}


def test_the_tether_is_coloured_by_its_temperature(heated):
    m, h = heated.maneuver, heated.history
    hottest = int(np.argmax(h.tether_temperature_K.max(axis=1)))
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        scene = SceneView(server.scene)
        scene.set_result(m, h)
        scene.show(h, hottest)
        by_tension = np.array(scene._nodes["/tether"].colors)
        assert scene.temperature_range_K is None
        scene.colour_by = "temperature"
        scene.show(h, hottest)
        by_temperature = np.array(scene._nodes["/tether"].colors)
        assert scene.temperature_range_K == (300.0, 673.0)
        assert not np.array_equal(by_tension, by_temperature)
        probe_end = temperature_colours(h.tether_temperature_K[hottest, :1], 300.0, 673.0)[0]
        assert tuple(by_temperature[0, 0]) == tuple(probe_end)  # above graphite's limit there: white
        legend = legend_html(m.breaking_load_N, 1.0, 1.0, "follow", temperature_range_K=(300.0, 673.0))
        assert "Tether colour = temperature" in legend and "673 K (service limit)" in legend
        assert "Tether colour = tension" not in legend
        r, g, b = TEMPERATURE_COLOURS[0]
        assert f"rgb({r:.0f},{g:.0f},{b:.0f}) 0%" in legend
    finally:
        server.stop()


def test_the_nose_radius_has_a_control_in_metres():
    control = CONTROL_OF_FIELD["nose_radius_m"]
    assert control.unit == "m" and control.field_value(2.5) == 2.5 and control.folder == "More design"
