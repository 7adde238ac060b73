"""Every output path is checked before the work starts, in one wording, with one overwrite rule."""

from __future__ import annotations

import pytest

FAST = ["--set", "output_step_s=10"]

WRITERS = [
    ("simulate", "mars-matched", *FAST, "--csv"),
    ("trim", "mars-matched", *FAST, "-o"),
    ("size", "mars-matched", *FAST, "-o"),
    ("optimize", "mars-matched", "--max-evaluations", "3", "-o"),
    ("reproduce", "-o"),
    ("record", "mars-matched", *FAST, "-o"),
    ("sweep", "mars-matched", "--vary", "density_factor=1:2:2", "--workers", "0", "-o"),
]


@pytest.mark.parametrize("command", WRITERS, ids=lambda c: c[0])
def test_a_missing_folder_is_one_line_before_any_work(cli, tmp_path, command):
    done = cli(*command, "nodir/out.file", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert (
        done.stderr == f"tetherviz {command[0]}: error: cannot write nodir/out.file: directory nodir does not exist\n"
    )
    assert "tmp" not in done.stderr and not list(tmp_path.iterdir())


@pytest.mark.parametrize("command", WRITERS[:4], ids=lambda c: c[0])
def test_an_existing_file_is_kept_without_force_and_replaced_with_it(cli, tmp_path, command):
    target = tmp_path / "out.file"
    target.write_text("keep me")
    done = cli(*command, target)
    assert done.returncode == 2 and "already exists (use --force to replace it)" in done.stderr
    assert target.read_text() == "keep me"
    done = cli(*command, target, "--force")
    assert done.returncode == 0, done.stderr
    assert target.read_text() != "keep me"


def test_csv_dash_is_standard_output(cli, tmp_path):
    done = cli("simulate", "mars-matched", *FAST, "--csv", "-", cwd=tmp_path)
    assert done.returncode == 0 and not list(tmp_path.iterdir())
    assert done.stdout.startswith("time_s,") and "outcome" in done.stderr  # the summary moves to stderr
    assert "written to standard output" in done.stderr
