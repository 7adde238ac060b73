"""`tetherviz sweep`, `corridor`, `montecarlo` and `sensitivity`: outputs, figures, bad input, Ctrl-C."""

import json
import os
import signal
import subprocess
import time

import pytest

from tetherviz.cli import main
from tetherviz.study import read_study

QUICK = ["--set", "output_step_s=10", "--workers", "0"]


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    return data


def test_sweep_writes_table_csv_figure_and_json(capsys, tmp_path):
    out, csv, figure = tmp_path / "s.parquet", tmp_path / "s.csv", tmp_path / "s.png"
    code, stdout, _ = run(
        capsys,
        "sweep",
        "mars-matched",
        *QUICK,
        "--vary",
        "spin_rate_rad_s=0.016:0.019:3",
        "--vary",
        "density_factor=0.5:1.5:3",
        "-o",
        str(out),
        "--csv",
        str(csv),
        "--plot",
        str(figure),
        "--json",
    )
    assert code == 0
    data = json.loads(stdout)
    assert data["cases"] == 9 and data["complete"] and data["keys"] == ["spin_rate_rad_s", "density_factor"]
    assert sum(data["outcomes"].values()) == 9 and len(data["rows"]) == 9
    table = read_study(out)
    assert table.complete and [r["density_factor"] for r in table.rows()[:3]] == [0.5, 1.0, 1.5]
    assert csv.read_text().count("\n") == 10
    png(figure)


def test_sweep_trimmed_and_sized_text(capsys):
    code, stdout, _ = run(
        capsys, "sweep", "mars-matched", *QUICK, "--vary", "tether_length_m=18000:20000:2", "--trim", "--size"
    )
    assert code == 0
    assert "each trimmed, each sized" in stdout and "outcomes:" in stdout


def test_corridor_json_and_figures(capsys, tmp_path):
    code, stdout, _ = run(
        capsys,
        "corridor",
        "mars-matched",
        *QUICK,
        "--set",
        "auto_size=true",
        "--set",
        "safety_factor=1.5",
        "--plot",
        str(tmp_path / "c.png"),
        "--json",
    )
    assert code == 0
    data = json.loads(stdout)
    assert data.keys() >= {"lower_edge_m", "upper_edge_m", "width_m", "lower_cause", "upper_cause"}
    assert data["width_m"] == pytest.approx(data["upper_edge_m"] - data["lower_edge_m"]) and data["width_m"] > 1e3
    png(tmp_path / "c.png")
    code, stdout, _ = run(
        capsys,
        "corridor",
        "mars-matched",
        *QUICK,
        "--set",
        "auto_size=true",
        "--set",
        "safety_factor=1.5",
        "--vary",
        "density_factor=0.8:1.2:2",
        "--scan-points",
        "21",
        "--plot",
        str(tmp_path / "cv.png"),
    )
    assert code == 0 and stdout.count("lower edge") == 2
    png(tmp_path / "cv.png")


def test_montecarlo_json_with_default_dispersions(capsys, tmp_path):
    code, stdout, _ = run(
        capsys,
        "montecarlo",
        "mars-matched",
        *QUICK,
        "--cases",
        "60",
        "--seed",
        "4",
        "--plot",
        str(tmp_path / "m.png"),
        "--json",
    )
    assert code == 0
    data = json.loads(stdout)
    assert data["cases"] == 60
    assert set(data["outcomes"]) >= {"captured", "escape", "break", "surface impact", "compression"}
    for share in [*data["outcomes"].values(), data["success"]]:
        assert share.keys() == {"count", "p", "ci95"} and len(share["ci95"]) == 2
    assert data["success"]["count"] <= data["outcomes"]["captured"]["count"]  # success: captured, and held
    png(tmp_path / "m.png")


def test_montecarlo_text_reports_success_beside_the_outcomes(capsys):
    code, stdout, _ = run(capsys, "montecarlo", "mars-matched", *QUICK, "--cases", "10")
    assert code == 0
    assert "  success " in stdout and "within 577,270 km (Mars's sphere of influence)" in stdout


def test_sensitivity_table_json_figure(capsys, tmp_path):
    out, figure = tmp_path / "s.parquet", tmp_path / "s.png"
    args = ["sensitivity", "mars-matched", *QUICK, "--samples", "8", "-o", str(out), "--plot", str(figure)]
    code, stdout, _ = run(capsys, *args, "--json")
    assert code == 0
    data = json.loads(stdout)
    assert data["cases"] == 8 * (7 + 2) and data["complete"] and data["success"].keys() == {"count", "p", "ci95"}
    for output, reason in data["missing"].items():  # the published design never succeeds: success has no variance
        assert output == "success" and reason == "every flight gives 0: no variance to attribute"
    assert data["indices"]["e_final"]["density_factor"].keys() == {"S1", "S1_ci95", "ST", "ST_ci95"}
    assert len(read_study(out)) == 72
    png(figure)
    code, stdout, _ = run(capsys, *args[:8])  # no files this time
    assert code == 0 and "first-order (S1) and total (ST) indices" in stdout
    assert stdout.count("density_factor") == 1 and "success: no indices: every flight gives 0" in stdout


@pytest.fixture
def bad_dispersions(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[density_factor]\ndistribution = "gaussian"\nsigma = 0.3\n')
    return str(path)


@pytest.mark.cli
def test_ctrl_c_stops_a_sensitivity_study_and_says_it_has_no_indices(cli_command, tmp_path):
    target = tmp_path / "s.parquet"
    process = subprocess.Popen(
        [*cli_command, "sensitivity", "mars-matched", *QUICK, "--samples", "4096", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in process.stderr:  # a progress line past 0: rows are finished
        if "cases" in line and not line.startswith("sensitivity: 0/"):
            break
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "marked incomplete" in stderr
    assert "e_f: no indices: the study is incomplete" in stdout
    table = read_study(target)
    assert not table.complete and 0 < len(table) < 4096 * 9


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["sweep", "mars-matched", "--vary", "spin=0:1:3"], "spin: unknown parameter; allowed: orbiter_mass_kg"),
        (["sweep", "mars-matched", "--vary", "spin_rate_rad_s=0.01:3:3"], "outside the allowed range [-1, 1] rad/s"),
        (["sweep", "mars-matched", "--vary", "spin_rate_rad_s=0.01:0.02"], "expected KEY=START:STOP:COUNT"),
        (["corridor", "mars-matched", "--vary", "densty_factor=1:2:2"], "densty_factor: unknown parameter"),
        (["montecarlo", "mars-matched", "--dispersions", "BAD"], "'gaussian' is not one of normal, uniform, lognormal"),
        (["montecarlo", "mars-matched", "--cases", "0"], "cases: expected at least 1 case"),
        (["sensitivity", "mars-matched", "--samples", "100"], "samples: expected a power of 2, at least 8"),
        (["sensitivity", "mars-matched", "--seed", "-1"], "seed: expected a whole number >= 0"),
        (["sweep", "mars-matched", "--vary", "rods=1:3:2", "--plot", "x.jpg"], "--plot: expected a file name"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_file(capsys, tmp_path, bad_dispersions, args, expected):
    args = [bad_dispersions if a == "BAD" else a for a in args]
    target = tmp_path / "out.parquet"
    code, stdout, stderr = run(capsys, *args, "--workers", "0", "-o", str(target))
    assert code == 2
    assert stderr.startswith(f"tetherviz {args[0]}: error: ") and stderr.count("\n") == 1, stderr
    assert expected in stderr
    assert [p.name for p in tmp_path.iterdir()] == ["bad.toml"]  # no table, partial or whole, under -o


@pytest.mark.distributed
def test_unreachable_scheduler(cli, tmp_path):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    target = tmp_path / "out.parquet"
    done = cli("sweep", "mars-matched", "--vary", "density_factor=1:2:2", "--scheduler", address, "-o", str(target))
    assert done.returncode == 2
    assert done.stderr.startswith(f"tetherviz sweep: error: scheduler: cannot reach '{address}'")
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert "expected the address of a running Dask scheduler" in done.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.distributed
def test_ctrl_c_writes_the_finished_rows_marked_incomplete(cli_command, tmp_path):
    target = tmp_path / "mc.parquet"
    process = subprocess.Popen(
        [*cli_command, "montecarlo", "mars-matched", "--cases", "50000", "--workers", "1", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    for line in process.stderr:  # the first progress line: the cluster is up and cases are flying
        if "cases" in line:
            break
    for line in process.stderr:
        if "cases" in line and not line.startswith("montecarlo: 0/"):
            break
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C does: to the whole process group, workers too
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted:" in stderr and "marked incomplete" in stderr
    table = read_study(target)
    assert not table.complete and table.stopped == "interrupted"
    assert 0 < len(table) < 50000 and table.column("case").tolist() == sorted(set(table.column("case").tolist()))


@pytest.mark.cli
def test_a_second_ctrl_c_waits_for_the_finished_rows(cli_command, tmp_path):
    target = tmp_path / "mc.parquet"
    process = subprocess.Popen(
        [*cli_command, "montecarlo", "mars-matched", "--cases", "20000", "--workers", "1", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in process.stderr:  # a progress line past 0/20000: rows are finished
        if "cases" in line and not line.startswith("montecarlo: 0/"):
            break
    for gap_s in (0.0, 0.05, 0.2):  # Ctrl-C pressed again while the study stops, the rows are written, the cluster ends
        time.sleep(gap_s)
        process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "nothing written" not in stderr, stderr
    table = read_study(target)
    assert stderr.strip().splitlines()[-1] == (
        f"tetherviz montecarlo: interrupted: {len(table)} of 20000 cases written to {target}, marked incomplete"
    )
    assert not table.complete and table.stopped == "interrupted" and len(table) > 0


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["-o", "out.csv"], "-o: expected a file name ending in .parquet, got '{dir}/out.csv'"),
        (["--csv", "out.parquet"], "--csv: expected a file name ending in .csv, got '{dir}/out.parquet'"),
        (["--dispersions", "wide.toml"], "density_factor.sigma_log: 300 is outside the allowed range"),
    ],
)
def test_a_wrong_table_suffix_or_absurd_dispersion_is_one_line(capsys, tmp_path, args, expected):
    (tmp_path / "wide.toml").write_text('[density_factor]\ndistribution = "lognormal"\nsigma_log = 300\n')
    args = [str(tmp_path / a) if "." in a else a for a in args]
    code, stdout, stderr = run(capsys, "montecarlo", "mars-matched", *QUICK, "--cases", "5", *args)
    assert code == 2 and stderr.count("\n") == 1, stderr
    assert stderr.startswith("tetherviz montecarlo: error: ") and expected.format(dir=tmp_path) in stderr
    assert [p.name for p in tmp_path.iterdir()] == ["wide.toml"]
