"""`load_recording` gives back the result that was recorded, exactly, without re-simulating."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from tetherviz import History
from tetherviz.recording import load_recording, recording_bytes, write_recording
from tetherviz.recording._schema import history_entity


def assert_same_result(back, result):
    assert back.maneuver == result.maneuver
    assert back.summary == result.summary
    assert back.final_orbit == result.final_orbit
    assert back.software_version == result.software_version
    assert back.extras == result.extras
    for f in fields(History):
        recorded, replayed = getattr(result.history, f.name), getattr(back.history, f.name)
        assert replayed.shape == recorded.shape, f.name
        np.testing.assert_array_equal(replayed, recorded, err_msg=f.name)


def test_flexible_maneuver_round_trips(flexible_recording, flexible_result):
    assert_same_result(load_recording(flexible_recording), flexible_result)


def test_rigid_maneuver_round_trips_with_its_empty_hinge_columns(rigid_result, tmp_path):
    back = load_recording(write_recording(rigid_result, tmp_path / "rigid.rrd"))
    assert back.history.hinge_tension_N.shape == (rigid_result.history.frames, 0)
    assert_same_result(back, rigid_result)


def test_bytes_are_a_complete_recording(flexible_result, tmp_path):
    """What the explorer's "Save recording" download holds is a file `load_recording` reads."""
    path = tmp_path / "download.rrd"
    path.write_bytes(recording_bytes(flexible_result))
    assert_same_result(load_recording(path), flexible_result)


def test_replayed_result_feeds_what_the_simulation_feeds(flexible_recording, flexible_result):
    back = load_recording(flexible_recording)
    assert back.to_csv() == flexible_result.to_csv()
    assert back.summary_json() == flexible_result.summary_json()
    assert back.outcome == flexible_result.outcome


def test_output_times_that_are_not_whole_nanoseconds_survive(tmp_path):
    from tetherviz import load_preset, simulate

    result = simulate(load_preset("mars-matched").replace(output_step_s=0.37, start_before_periapsis_s=20.0))
    back = load_recording(write_recording(result, tmp_path / "odd-step.rrd"))
    np.testing.assert_array_equal(back.history.time_s, result.history.time_s)


def test_format_1_recordings_are_read_where_they_kept_the_angles():
    """Format 1 stored the angles as simulated under plots/; format 2 plots them unwrapped there."""
    assert history_entity("rod_angles_deg", format_version=1) == "plots/angles/rods"
    assert history_entity("rod_angles_deg") == "history/rod_angles_deg"
    assert history_entity("tension_at_probe_N") == history_entity("tension_at_probe_N", format_version=1)
