"""Heating from the command line: an overheat is a result (--check: status 3), a bad switch one line."""

import json


def test_an_overheat_is_a_result_and_its_json_says_how_hot(cli):
    args = ("simulate", "mars-matched", "--set", "heating=on", "--set", "strength_factor=1.1")
    done = cli(*args, "--check", "--json")
    data = json.loads(done.stdout)
    assert done.returncode == 3 and data["outcome"] == "overheat" and data["breaks"] is False
    assert data["peak_tether_temperature_K"] > data["tether_service_temperature_K"] == 673.0
    assert "--check: the outcome is overheat, not a capture" in done.stderr
    text = cli(*args).stdout
    assert "overheat: the tether gets hotter than its material can stand" in text and "tether temperature" in text
    cold = json.loads(cli("simulate", "mars-matched", "--set", "strength_factor=1.1", "--json").stdout)
    assert cold["outcome"] == "captured" and cold["peak_tether_temperature_K"] is None


def test_a_bad_heating_switch_is_one_line(cli):
    done = cli("simulate", "mars-matched", "--set", "heating=warm")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1].endswith("heating: 'warm' is not one of off, on")
