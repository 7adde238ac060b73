"""Maneuvers flown once for the recording tests, and their recordings read back by rerun's own reader."""

from __future__ import annotations

import pytest

from tetherviz import load_preset, simulate


@pytest.fixture(scope="session")
def flexible_result():
    """The 20-rod Mars maneuver of the benchmark (matched probe: the published study finds no visible bending)."""
    return simulate(load_preset("mars-matched").replace(rods=20, spring="unstretched"))


@pytest.fixture(scope="session")
def rigid_result():
    """One rigid rod: no hinges, so the hinge columns are empty."""
    return simulate(load_preset("jupiter-matched"))


@pytest.fixture(scope="session")
def flexible_recording(flexible_result, tmp_path_factory):
    from tetherviz.recording import write_recording

    return write_recording(flexible_result, tmp_path_factory.mktemp("recordings") / "mars-20-rods.rrd")
