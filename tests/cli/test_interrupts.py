"""Ctrl-C stops every command: exit 130, one line saying what was kept, partial output marked."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from tetherviz import load_preset


def test_optimize_keeps_its_best_point_marked_partial(interrupt, tmp_path):
    target = tmp_path / "best.toml"
    code, out, err, took = interrupt(
        "evaluation", "optimize", "mars-matched", "--rods", "3", "--max-evaluations", "400", "-o", target
    )
    assert code == 130, err
    assert "Traceback" not in err and "interrupted: after" in err and "marked PARTIAL" in err
    assert "PARTIAL" in load_preset(target).name and "not an optimum" in load_preset(target).description
    assert took < 15


def test_simulate_stops_and_writes_nothing(interrupt, tmp_path):
    target = tmp_path / "h.csv"
    code, out, err, took = interrupt(
        "flying",
        "simulate",
        "mars-matched",
        "--rods",
        "100",
        "--set",
        "tolerance=1e-13",
        "--set",
        "start_before_periapsis_s=1000",  # a run of several seconds: long enough to interrupt
        "--csv",
        target,
    )
    assert code == 130, err
    assert err.strip().splitlines()[-1] == "tetherviz simulate: interrupted: stopped; nothing written"
    assert not target.exists() and not list(tmp_path.iterdir()) and took < 15


def test_reproduce_stops_at_the_first_ctrl_c(interrupt, tmp_path):
    target = tmp_path / "r.md"
    code, out, err, took = interrupt("2. Rigid minimum-mass optimisation", "reproduce", "-o", target)
    assert code == 130, err
    assert "Traceback" not in err and "no report written" in err
    assert "reproduce: 3." not in err  # it did not carry on with the next part
    assert not list(tmp_path.iterdir()) and took < 15


RECORD = ["record", "mars-matched", "--rods", "2", "--set", "output_step_s=10"]
EXIT_LINE = "tetherviz record: interrupted: while exiting; the command had finished, and what it wrote is complete"


def test_ctrl_c_just_after_the_recording_is_written_is_one_line(tmp_path):
    """Pressed as "recording written" appears: the command ends at once (0) or says so (130), never dies
    silently; the recording is whole either way."""
    from tetherviz.recording import load_recording

    target = tmp_path / "flyby.rrd"
    process = subprocess.Popen(
        [sys.executable, "-m", "tetherviz.cli", *RECORD, "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},  # each line as it is printed, to press Ctrl-C after this one
    )
    for line in process.stdout:
        if "recording written" in line:
            process.send_signal(signal.SIGINT)
            break
    out, err = process.communicate(timeout=60)
    assert process.returncode in (0, 130), err
    assert "Traceback" not in err and "Exception ignored" not in err
    if process.returncode == 130:  # pressed before the command returned, or while the process exits
        kept = f"tetherviz record: interrupted: the recording {target} is complete"
        assert err.strip().splitlines()[-1] in (kept, EXIT_LINE), err
    assert load_recording(target).maneuver.rods == 2


SLOW_EXIT = """
import atexit, sys, time
from tetherviz.cli import main
atexit.register(lambda: (print("exiting", file=sys.stderr, flush=True), time.sleep(30)))  # as a slow flush
sys.argv = ["tetherviz", *sys.argv[1:]]
sys.exit(main())
"""


def test_ctrl_c_while_the_process_exits_is_one_line_and_130(tmp_path):
    """Whatever runs at exit after the recording is written (rerun's shutdown), Ctrl-C there says so."""
    from tetherviz.recording import load_recording

    target = tmp_path / "flyby.rrd"
    process = subprocess.Popen(
        [sys.executable, "-c", SLOW_EXIT, *RECORD, "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    seen = []
    for line in process.stderr:
        seen.append(line)
        if line == "exiting\n":
            process.send_signal(signal.SIGINT)
            break
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, "".join(seen) + err
    assert err.strip().splitlines()[-1] == EXIT_LINE and "Traceback" not in err
    assert "recording written" in out and load_recording(target).maneuver.rods == 2


@pytest.mark.parametrize(
    "command, kept", [("record", "the recording {} is complete"), ("export", "the scene {} is complete")]
)
def test_ctrl_c_while_reporting_a_written_file_says_it_is_complete(tmp_path, monkeypatch, capsys, command, kept):
    from tetherviz.cli import main

    target = tmp_path / "out.file"
    monkeypatch.setattr(f"tetherviz.cli.{command}.print_result", _pressed_ctrl_c)
    assert main([command, "mars-matched", "--rods", "2", "--set", "output_step_s=10", "-o", str(target)]) == 130
    assert capsys.readouterr().err.splitlines()[-1] == f"tetherviz {command}: interrupted: {kept.format(target)}"
    assert target.stat().st_size > 0


def _pressed_ctrl_c(*args, **kwargs):
    raise KeyboardInterrupt


def test_ctrl_c_after_the_command_returned_says_its_file_is_complete(tmp_path, monkeypatch, capsys):
    """The window between a command's return and the exit (the fast start, then the exit's own Ctrl-C
    handler): its file is written, and the one line says so."""
    import tetherviz.cli

    def pressed(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(tetherviz.cli, "prepare_fast_start", pressed)
    target = tmp_path / "flyby.rrd"
    assert tetherviz.cli.main([*RECORD, "-o", str(target)]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        f"tetherviz record: interrupted: the recording {target} is complete"
    )
