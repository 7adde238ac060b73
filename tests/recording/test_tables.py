"""A recording flown on an atmosphere table holds the table whole: it replays where the file is not, and says
which table it was; recordings without a table, and those of earlier formats, load as before."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
from test_integrity import assert_one_line, recording_with
from test_roundtrip import assert_same_result

from tetherviz import load_preset, simulate
from tetherviz.core import atmosphere
from tetherviz.core.errors import ParameterError
from tetherviz.recording import RecordingError, _schema, _writer, load_recording, write_recording


@pytest.fixture
def table_file(tmp_path):
    """The shipped Mars table with a temperature column, in a file of the test's own."""
    shipped = atmosphere.read_table("mars-exponential")
    path = tmp_path / "tables" / "mars-warm.csv"
    path.parent.mkdir()
    temperature = np.linspace(180.0, 140.0, len(shipped.altitude_m))
    atmosphere.write_table(
        path, shipped.altitude_m, shipped.density_kg_m3, "a test table\nfrom the shipped one", temperature
    )
    return path


@pytest.fixture
def table_result(table_file):
    return simulate(load_preset("mars-matched").replace(atmosphere_table=str(table_file), heating="on"))


def test_a_recording_on_a_table_replays_after_the_file_is_deleted(table_file, table_result, tmp_path):
    """The table's name, rows, notes and SHA-256 come back from the recording, and the replayed maneuver flies again
    to the same numbers, with no file of the table anywhere."""
    content, written = table_file.read_bytes(), atmosphere.read_table(str(table_file))
    recording = write_recording(table_result, tmp_path / "on-a-table.rrd")
    table_file.unlink()
    with pytest.raises(ParameterError, match="no such file"):
        atmosphere.read_table(str(table_file))
    back = load_recording(recording)
    assert_same_result(back, table_result)
    assert back.maneuver.atmosphere_table == str(table_file)
    restored = atmosphere.read_table(back.maneuver.atmosphere_table)
    assert restored.sha256 == hashlib.sha256(content).hexdigest()
    assert restored.notes == "a test table\nfrom the shipped one"
    for column in ("altitude_m", "density_kg_m3", "temperature_K"):
        np.testing.assert_array_equal(getattr(restored, column), getattr(written, column))
    again = simulate(back.maneuver)
    np.testing.assert_array_equal(again.history.states, table_result.history.states)
    np.testing.assert_array_equal(again.history.tether_temperature_K, table_result.history.tether_temperature_K)
    overview = _writer.overview_markdown(back)
    assert f"atmosphere table `{table_file}`" in overview and restored.sha256 in overview


def test_the_recorded_table_comes_before_a_changed_file_of_its_name(table_file, table_result, tmp_path):
    recorded = atmosphere.read_table(str(table_file)).sha256
    recording = write_recording(table_result, tmp_path / "on-a-table.rrd")
    atmosphere.write_table(table_file, [0.0, 1e3, 2e3], [1e-2, 1e-3, 1e-4], "another table of the same name")
    back = load_recording(recording)
    assert atmosphere.read_table(back.maneuver.atmosphere_table).sha256 == recorded
    assert_same_result(back, table_result)


def test_a_recording_without_a_table_holds_none(rigid_result):
    document = json.loads(_writer.result_document(rigid_result))
    assert _schema.TABLE_KEY not in document and set(_schema.record_of(document)) == set(_schema.RECORD_KEYS)


def _format_3(document):
    """A recording as format 3 wrote it: the table's path only."""
    document["format_version"] = 3
    del document[_schema.TABLE_KEY]


def test_a_format_3_recording_on_a_table_still_loads(table_file, table_result, tmp_path, monkeypatch):
    """With its table file where it was, as before; without it, one line saying the file is missing."""
    recording = recording_with(table_result, tmp_path / "format-3.rrd", monkeypatch, _format_3)
    assert_same_result(load_recording(recording), table_result)
    table_file.unlink()
    with pytest.raises(RecordingError) as caught:
        load_recording(recording)
    assert_one_line(caught, "the recorded parameters are not valid here", "atmosphere_table", "no such file")


def _rows_reversed(document):
    document[_schema.TABLE_KEY]["altitude_m"].reverse()


def _table_dropped(document):
    del document[_schema.TABLE_KEY]


@pytest.mark.parametrize(
    ("edit", "said"),
    [
        (_table_dropped, "names the atmosphere table"),
        (_rows_reversed, "its atmosphere table is not valid (atmosphere_table:"),
        (lambda d: d[_schema.TABLE_KEY].update(sha256="0" * 63), "sha256 is not 64 hexadecimal digits"),
        (lambda d: d[_schema.TABLE_KEY].pop("notes"), "does not have the fields"),
        (lambda d: d[_schema.TABLE_KEY].update(density_kg_m3="1e-3"), "density_kg_m3 is str"),
    ],
)
def test_a_crafted_table_is_one_line(table_result, tmp_path, monkeypatch, edit, said):
    recording = recording_with(table_result, tmp_path / "crafted.rrd", monkeypatch, edit)
    with pytest.raises(RecordingError) as caught:
        load_recording(recording)
    assert_one_line(caught, f"recording {recording} is damaged", said)
