"""An in-process explorer on a free port, shared by the module's browser tests."""

from __future__ import annotations

import pytest
from explorer_page import free_port, pause


@pytest.fixture(scope="module")
def explorer():
    from tetherviz.explorer import Explorer

    server = Explorer(preset="mars-matched", port=free_port(), shared=True)  # one session, driven from here
    app = server.session
    assert app.wait_until_idle(120), "the first maneuver did not finish"
    yield app
    server.stop()


@pytest.fixture
def fresh(explorer):
    """The explorer back on the default preset, follow view, 3 rods for a flexible model, paused (`pause`)."""
    explorer.load_preset("mars-matched")
    explorer.view.set_view("follow")
    explorer.view.set_exaggeration(1.0)
    explorer.controls.view.value = "follow"
    explorer.controls.exaggeration.value = "1"
    explorer.controls.rods.value = 3  # a rigid preset keeps the slider's last count for the next flexible model
    pause(explorer)
    assert explorer.wait_until_idle(30)
    return explorer
