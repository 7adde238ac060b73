"""Writes are atomic, and bad paths or foreign files give one clear line, not a traceback."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
import rerun as rr

from tetherviz import TetherVizError, cli
from tetherviz.recording import RecordingError, _writer, load_recording, write_recording


class Interrupted(KeyboardInterrupt):
    """Stands in for Ctrl-C (or a crash) in the middle of a recording."""


def _interrupt(*args, **kwargs):
    raise Interrupted


def test_interrupted_while_logging_leaves_no_file(rigid_result, tmp_path, monkeypatch):
    monkeypatch.setattr(_writer, "_log_force_arrows", _interrupt)  # half the maneuver is logged by then
    target = tmp_path / "flyby.rrd"
    with pytest.raises(Interrupted):
        write_recording(rigid_result, target)
    assert list(tmp_path.iterdir()) == []


def test_interrupted_while_writing_leaves_no_file_and_keeps_the_old_one(rigid_result, tmp_path, monkeypatch):
    target = tmp_path / "flyby.rrd"
    target.write_bytes(b"the previous recording")
    monkeypatch.setattr(os, "fsync", _interrupt)  # the bytes are in the temporary file, not yet renamed
    with pytest.raises(Interrupted):
        write_recording(rigid_result, target, force=True)
    assert target.read_bytes() == b"the previous recording"
    assert [p.name for p in tmp_path.iterdir()] == ["flyby.rrd"]


def test_existing_file_is_kept_without_force_and_replaced_with_it(rigid_result, tmp_path):
    target = tmp_path / "flyby.rrd"
    target.write_bytes(b"keep me")
    with pytest.raises(RecordingError, match="already exists.*--force"):
        write_recording(rigid_result, target)
    assert target.read_bytes() == b"keep me"
    write_recording(rigid_result, target, force=True)
    assert load_recording(target).summary == rigid_result.summary


@pytest.mark.parametrize("where", ["missing-directory/flyby.rrd", "a-file/flyby.rrd", "."])
def test_unwritable_paths_are_refused(rigid_result, tmp_path, where):
    (tmp_path / "a-file").write_text("not a directory")
    with pytest.raises(RecordingError, match="cannot write"):
        write_recording(rigid_result, tmp_path / where, force=True)


def test_read_only_directory_is_refused(rigid_result, tmp_path, monkeypatch):
    monkeypatch.setattr(os, "access", lambda path, mode: False)  # the tests may run as root, who can write anywhere
    with pytest.raises(RecordingError, match="is not writable"):
        write_recording(rigid_result, tmp_path / "flyby.rrd")


def test_missing_file_is_named(tmp_path):
    with pytest.raises(RecordingError, match="no such file"):
        load_recording(tmp_path / "nothing.rrd")


def test_a_file_that_is_not_an_rrd_is_named(tmp_path):
    path = tmp_path / "notes.rrd"
    path.write_text("these are not the bytes you are looking for\n")
    with pytest.raises(RecordingError, match="notes.rrd cannot be read as a rerun recording"):
        load_recording(path)


def test_a_truncated_recording_is_named(flexible_recording, tmp_path):
    path = tmp_path / "cut-short.rrd"
    path.write_bytes(flexible_recording.read_bytes()[: flexible_recording.stat().st_size // 2])
    with pytest.raises(RecordingError, match="cut-short.rrd cannot be read as a rerun recording"):
        load_recording(path)


def test_a_directory_is_not_a_recording(tmp_path):
    with pytest.raises(RecordingError, match="is not a file"):
        load_recording(tmp_path)


def test_a_rerun_recording_from_elsewhere_is_named(tmp_path):
    path = tmp_path / "other.rrd"
    rec = rr.RecordingStream("someone-else")
    memory = rec.memory_recording()
    rec.log("points", rr.Points3D([[0, 0, 0]]))
    rec.flush()
    path.write_bytes(memory.drain_as_bytes())
    with pytest.raises(RecordingError, match="not one made by tetherviz"):
        load_recording(path)


def test_record_command_writes_a_recording(tmp_path, capsys):
    target = tmp_path / "flyby.rrd"
    assert (
        cli.main(["record", "mars-matched", "--rods", "2", "--set", "start_before_periapsis_s=60", "-o", str(target)])
        == 0
    )
    assert f"recording written to {target}" in capsys.readouterr().out
    back = load_recording(target)
    assert back.maneuver.rods == 2 and back.maneuver.spring == "unstretched"


def _existing_file(directory):
    (directory / "flyby.rrd").write_bytes(b"old")
    return directory / "flyby.rrd"


@pytest.mark.parametrize(
    "make_target, message",
    [
        (lambda directory: directory / "missing" / "flyby.rrd", "directory .*missing does not exist"),
        (_existing_file, "flyby.rrd already exists \\(use --force"),
    ],
    ids=["unwritable", "exists"],
)
def test_record_command_reports_bad_targets_in_one_line_before_simulating(
    tmp_path, capsys, monkeypatch, make_target, message
):
    monkeypatch.setattr("tetherviz.core.maneuver.simulate", _interrupt)  # it must fail before flying anything
    assert cli.main(["record", "mars-matched", "-o", str(make_target(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("tetherviz record: error: ")
    assert re.search(message, err)


def test_replaying_a_file_that_is_not_a_tetherviz_recording_is_one_line(tmp_path, capsys):
    path = tmp_path / "notes.rrd"
    path.write_text("not a recording\n")
    with pytest.raises(RecordingError) as caught:
        load_recording(path)
    assert isinstance(caught.value, TetherVizError)  # so `tetherviz serve --replay` reports it like `record` does


def _dead_pid() -> int:
    """The id of a process that has ended (and is not reused this soon)."""
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    return int(done.stdout)


def test_a_write_removes_temporaries_left_by_dead_writers_and_keeps_the_rest(rigid_result, tmp_path):
    dead, alive = _dead_pid(), os.getpid()
    stale = tmp_path / f".flyby.rrd.{dead}.k2j4x9q_.tmp"
    kept = [
        tmp_path / f".flyby.rrd.{alive}.a1b2c3d4.tmp",  # a writer still at work
        tmp_path / f".flyby.rrd.5.{dead}.a1b2c3d4.tmp",  # the temporary of flyby.rrd.5, not of flyby.rrd
        tmp_path / f".other.rrd.{dead}.a1b2c3d4.tmp",
    ]
    for path in (stale, *kept):
        path.write_bytes(b"half a recording")
    write_recording(rigid_result, tmp_path / "flyby.rrd")
    assert sorted(tmp_path.iterdir()) == sorted([tmp_path / "flyby.rrd", *kept])


KILLED_WHILE_WRITING = """
import os, sys, time
from tetherviz.core import files
os.fsync = lambda fd: (print("writing", flush=True), time.sleep(60))  # the bytes are in the temporary file
files.atomic_write(sys.argv[1], b"x" * 10_000_000)
"""


def test_kill_9_while_writing_leaves_a_temporary_the_next_write_removes(rigid_result, tmp_path):
    target = tmp_path / "flyby.rrd"
    writer = subprocess.Popen(
        [sys.executable, "-c", KILLED_WHILE_WRITING, str(target)], stdout=subprocess.PIPE, text=True
    )
    assert writer.stdout.readline() == "writing\n"
    writer.kill()
    writer.wait()
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(f".flyby.rrd.{writer.pid}.") and left.stat().st_size == 10_000_000
    write_recording(rigid_result, target)
    assert [p.name for p in tmp_path.iterdir()] == ["flyby.rrd"]
