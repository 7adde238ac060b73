"""A recording is checked when it loads: damaged, crafted or newer ones are one line, older ones still load."""

from __future__ import annotations

import json
import os
import random
import signal
import time

import pytest
from test_roundtrip import assert_same_result

from tetherviz import cli, load_preset, simulate
from tetherviz.recording import RecordingError, _reader, _schema, _writer, load_recording, write_recording

FLIPS = 30


@pytest.fixture(scope="module")
def small_result():
    """A few rods, a short maneuver: a real recording, small enough to load thirty times."""
    return simulate(load_preset("mars-matched").replace(rods=3, spring="unstretched", output_step_s=10.0))


def recording_with(result, path, monkeypatch, edit, sign=True):
    """A recording whose result document went through `edit(document)` before it was written, its checksum
    made to agree (`sign`) as a crafted file's would."""
    written = _writer.result_document

    def edited(result):
        document = json.loads(written(result))
        edit(document)
        if sign and _schema.CHECKSUM_KEY in document and all(key in document for key in _schema.RECORD_KEYS):
            document[_schema.CHECKSUM_KEY] = _schema.data_checksum(_schema.record_of(document), vars(result.history))
        return json.dumps(document)

    monkeypatch.setattr(_writer, "result_document", edited)
    return write_recording(result, path)


def assert_one_line(caught, *words):
    message = str(caught.value)
    assert "\n" not in message and all(word in message for word in words), message


def test_single_bit_flips_load_the_original_or_say_it_is_damaged(small_result, tmp_path, capfd):
    data = write_recording(small_result, tmp_path / "flyby.rrd").read_bytes()
    rng = random.Random(23)
    damaged = tmp_path / "damaged.rrd"
    outcomes = {"original": 0, "refused": 0}
    for bit in rng.sample(range(len(data) * 8), FLIPS):
        flipped = bytearray(data)
        flipped[bit // 8] ^= 1 << (bit % 8)
        damaged.write_bytes(flipped)
        try:
            back = load_recording(damaged)
        except RecordingError as exc:
            assert "\n" not in str(exc) and str(damaged) in str(exc), f"bit {bit}: {exc}"
            outcomes["refused"] += 1
            continue
        assert_same_result(back, small_result)  # a flip outside what loads (the drawing) changes nothing loaded
        outcomes["original"] += 1
    assert outcomes["refused"] > 0, outcomes
    assert capfd.readouterr().err == ""  # nor a line of rerun's own log: the one line is the error


def test_changed_data_is_found_by_its_checksum(rigid_result, tmp_path, monkeypatch):
    def edit(document):
        document["summary"]["max_tension_N"] *= 1.01

    path = recording_with(rigid_result, tmp_path / "edited.rrd", monkeypatch, edit, sign=False)
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert_one_line(caught, f"recording {path} is damaged: its data does not match its checksum")


def test_a_missing_history_column_is_one_line(rigid_result, tmp_path, monkeypatch):
    send = _writer._send_scalars

    def all_but_eccentricity(rec, time_column, entity, values):
        if entity != "history/eccentricity":
            send(rec, time_column, entity, values)

    monkeypatch.setattr(_writer, "_send_scalars", all_but_eccentricity)
    path = write_recording(rigid_result, tmp_path / "short.rrd")
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert_one_line(caught, f"recording {path} is damaged: it holds no values of eccentricity")


def test_a_crash_of_rerun_on_a_damaged_file_is_one_line(rigid_result, tmp_path, monkeypatch):
    """rerun's decoder aborts the process on some damaged files: that happens in a child, not here."""
    path = write_recording(rigid_result, tmp_path / "flyby.rrd")
    monkeypatch.setattr(_reader, "_decode", lambda path: os.kill(os.getpid(), signal.SIGKILL))  # as an abort does
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert_one_line(caught, f"{path} cannot be read as a rerun recording (.rrd): rerun's reader crashes on it")


def test_a_format_2_recording_without_checksum_still_loads(rigid_result, tmp_path, monkeypatch):
    """What this version wrote before recordings carried a checksum (format 2)."""

    def format_2(document):
        del document[_schema.CHECKSUM_KEY]
        document["format_version"] = 2

    path = recording_with(rigid_result, tmp_path / "format-2.rrd", monkeypatch, format_2)
    assert_same_result(load_recording(path), rigid_result)


def test_a_newer_format_says_so(rigid_result, tmp_path, monkeypatch):
    def newer(document):
        document["format_version"] = _schema.FORMAT_VERSION + 1
        document["software_version"] = "99.0"
        del document["summary"]  # what a newer format holds is not this version's business

    path = recording_with(rigid_result, tmp_path / "newer.rrd", monkeypatch, newer)
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert_one_line(caught, "made by tetherviz 99.0", f"format {_schema.FORMAT_VERSION + 1} is newer")


def _drop(*keys):
    def edit(document):
        inner = document
        for key in keys[:-1]:
            inner = inner[key]
        del inner[keys[-1]]

    return edit


def _set(key, value):
    def edit(document):
        document[key] = value

    return edit


def _set_summary(key, value):
    def edit(document):
        document["summary"][key] = value

    return edit


CRAFTED = {
    "no summary": (_drop("summary"), "its result document has no 'summary'"),
    "no shapes": (_drop("history_shapes"), "its result document has no 'history_shapes'"),
    "no checksum": (_drop(_schema.CHECKSUM_KEY), "has no checksum"),
    "a shape missing": (_drop("history_shapes", "time_s"), "no valid shape for the history column time_s"),
    "a static column missing": (_drop("history_static", "station_arclength_m"), "no valid station_arclength_m"),
    "version as text": (_set("format_version", "3"), "'format_version' is str, not int"),
    "summary as a list": (_set("summary", [1, 2]), "'summary' is list, not dict"),
    "a summary field missing": (_drop("summary", "outcome"), "its summary does not have the fields"),
    "a summary field of the wrong type": (
        _set_summary("e_final", "high"),
        "its summary's e_final is 'high', not float",
    ),
    "a flag that is not one": (_set_summary("captured", "yes"), "its summary's captured is 'yes', not bool"),
}


@pytest.mark.parametrize("name", CRAFTED)
def test_a_crafted_recording_is_one_line(rigid_result, tmp_path, monkeypatch, name):
    """Its checksum agrees, as a crafted one can: what it holds is checked too, key by key and type by type."""
    edit, problem = CRAFTED[name]
    path = recording_with(rigid_result, tmp_path / "crafted.rrd", monkeypatch, edit)
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert_one_line(caught, f"recording {path} is damaged: ", problem)


def test_replaying_a_damaged_recording_is_one_line_before_the_server_starts(
    rigid_result, tmp_path, monkeypatch, capsys
):
    def edit(document):
        document["final_orbit"]["eccentricity"] = 0.5

    path = recording_with(rigid_result, tmp_path / "edited.rrd", monkeypatch, edit, sign=False)
    assert cli.main(["serve", "--replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert err == f"tetherviz serve: error: recording {path} is damaged: its data does not match its checksum\n"


def test_a_stuck_trial_decode_is_ended_at_its_deadline(rigid_result, tmp_path, monkeypatch):
    """A fork of a busy process can hang: the child is killed at the deadline, and the file is read here."""
    path = write_recording(rigid_result, tmp_path / "flyby.rrd")
    monkeypatch.setattr(_reader, "DECODE_CHECK_S", 0.5)
    with monkeypatch.context() as stuck:
        stuck.setattr(_reader, "_decode", lambda path: time.sleep(60))
        started = time.monotonic()
        assert _reader._trial_decode(path) is None  # stuck is not damaged
        assert time.monotonic() - started < 5
    assert_same_result(load_recording(path), rigid_result)


def test_the_explorer_refuses_a_damaged_replay_before_it_serves(rigid_result, tmp_path, monkeypatch):
    from tetherviz.explorer import Explorer

    def edit(document):
        document["history_static"]["station_arclength_m"][0] += 1.0

    path = recording_with(rigid_result, tmp_path / "edited.rrd", monkeypatch, edit, sign=False)
    with pytest.raises(RecordingError) as caught:
        Explorer(replay=path, port=0)
    assert_one_line(caught, f"recording {path} is damaged: its data does not match its checksum")


def test_a_heated_flight_round_trips_with_its_temperatures(tmp_path):
    result = simulate(load_preset("mars-matched").replace(heating="on", rods=2, spring="unstretched"))
    back = load_recording(write_recording(result, tmp_path / "heated.rrd"))
    assert back.summary.heated and back.history.tether_temperature_K.shape[1] == 2 * result.summary.quadrature_points
    assert_same_result(back, result)


def test_a_recording_with_the_summary_names_of_earlier_versions_still_loads(rigid_result, tmp_path, monkeypatch):
    """Summary.tether_diameter_m and Summary.spring were diameter_m and spring_start; such files read as today's."""
    from tetherviz.core.result import RENAMED_SUMMARY_FIELDS

    def earlier_names(document):
        summary = document["summary"]
        for old, new in RENAMED_SUMMARY_FIELDS.items():
            summary[old] = summary.pop(new)

    back = load_recording(recording_with(rigid_result, tmp_path / "earlier-names.rrd", monkeypatch, earlier_names))
    assert_same_result(back, rigid_result)
    assert back.summary.tether_diameter_m == rigid_result.maneuver.tether_diameter_m


def test_a_recording_from_before_heating_still_loads(rigid_result, tmp_path, monkeypatch):
    """Written before the heating's Summary fields and temperature column existed: its checksum covers neither."""
    from tetherviz.core.result import HEATING_FIELDS

    def before_heating(document):
        for name in HEATING_FIELDS:
            del document["summary"][name]
        del document["history_shapes"]["tether_temperature_K"]
        history = {k: v for k, v in vars(rigid_result.history).items() if k != "tether_temperature_K"}
        record = {key: document[key] for key in _schema.RECORD_KEYS}
        document[_schema.CHECKSUM_KEY] = _schema.data_checksum(record, history)

    path = recording_with(rigid_result, tmp_path / "before-heating.rrd", monkeypatch, before_heating, sign=False)
    back = load_recording(path)
    assert_same_result(back, rigid_result)
    assert not back.summary.heated and back.history.tether_temperature_K.shape == (rigid_result.history.frames, 0)
