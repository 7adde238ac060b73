"""The command line as a user meets it: summaries, JSON, CSV, and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tetherviz.cli import main

SUMMARY_KEYS = [
    "outcome",
    "captured",
    "e_final",
    "max_tension_N",
    "min_tension_N",
    "clearance_m",
    "alpha_min_deg",
    "min_probe_altitude_m",
    "tether_mass_kg",
    "tether_diameter_m",
    "delta_v_m_s",
    "propellant_mass_kg",
]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "tetherviz.cli", *args], capture_output=True, text=True, timeout=300)


def test_simulate_summary_and_json(capsys):
    assert main(["simulate", "mars-matched"]) == 0
    text = capsys.readouterr().out
    for words in ("captured", "F_max", "breaking load", "T_min", "clearance", "alpha_min", "propellant"):
        assert words in text
    assert main(["simulate", "jupiter-matched", "--rods", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(SUMMARY_KEYS) <= set(data) and data["rods"] == 3 and data["model"] == "flexible"


def test_simulate_csv(tmp_path, capsys):
    out = tmp_path / "h.csv"
    assert main(["simulate", "presets/mars-unmatched.toml", "--set", "output_step_s=5", "--csv", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("time_s,") and 100 < len(lines) < 130


def test_trim_and_size_json(capsys):
    assert main(["trim", "mars-matched", "--set", "alpha0_deg=0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["alpha0_deg"] == pytest.approx(-73.616, abs=1e-3) and len(data["roots"]) >= 2
    assert data["e_final"] == pytest.approx(0.9999, abs=1e-7)
    assert main(["size", "jupiter-matched", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["converged"] and data["max_tension_N"] == pytest.approx(data["breaking_load_N"], rel=1e-5)


@pytest.mark.parametrize(
    "args, words",
    [
        (["simulate", "mars-matched", "--set", "tether_length_m=-1"], "tether_length_m:"),
        (["simulate", "mars-matched", "--set", "periapsis_radius_m=3.0e6"], "periapsis_radius_m:"),
        (["simulate", "mars-matched", "--set", "planet=Vulcan"], "planet: unknown body"),
        (["simulate", "mars-matched", "--rods", "0"], "rods:"),
        (["simulate", "nowhere"], "preset: no preset file or name"),
    ],
)
def test_bad_input_is_one_clear_line(args, words):
    done = run_cli(*args)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert words in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_malformed_preset_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("rods = [\n")
    done = run_cli("simulate", str(bad))
    assert done.returncode == 2 and "not valid TOML" in done.stderr and "Traceback" not in done.stderr


def test_console_script_is_installed():
    done = subprocess.run(["tetherviz", "--version"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("tetherviz ")
