"""`presets`, `fields`, `extends`, required fields, and the words of a result."""

from __future__ import annotations

import json

FAST = ["--set", "output_step_s=10"]


def test_presets_lists_every_preset_with_its_description(cli):
    done = cli("presets")
    assert done.returncode == 0
    assert "mars-matched" in done.stdout and "Published rigid-model optimum at Mars" in done.stdout
    data = json.loads(cli("presets", "--json").stdout)
    assert len(data["presets"]) >= 11 and {"preset", "description", "planet"} <= set(data["presets"][0])


def test_fields_lists_unit_default_and_range(cli):
    done = cli("fields")
    assert done.returncode == 0
    line = next(x for x in done.stdout.splitlines() if x.startswith("tether_length_m "))
    assert "m" in line.split() and "required" in line and "(0, 1e+06]" in line
    rows = {r["name"]: r for r in json.loads(cli("fields", "--json").stdout)["fields"]}
    assert rows["output_step_s"] == {"name": "output_step_s", "unit": "s", "default": "1", "allowed": "[0.01, 100]"}


def test_a_preset_missing_a_physical_field_names_it(cli, tmp_path):
    (tmp_path / "j.toml").write_text('planet = "Jupiter"\nrods = 3\n')
    done = cli("simulate", "j.toml", cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "orbiter_mass_kg: missing from j.toml" in done.stderr and "extends" in done.stderr


def test_extends_gives_only_the_differences(cli, tmp_path):
    (tmp_path / "j.toml").write_text('extends = "jupiter-matched"\nrods = 3\nspring = "locked"\n')
    done = cli("simulate", "j.toml", *FAST, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("j: Jupiter, model: pinned chain, 3 rods, no spring")  # named as what it is
    assert "36.40 km" in done.stdout  # the tether of jupiter-matched, not 19 km of Mars


def test_names_and_words(cli, tmp_path):
    done = cli(
        "simulate", "MARS-MATCHED", *FAST, "--set", "planet=mars", "--rods", "1", "--set", 'spring="prestretched"'
    )
    assert done.returncode == 0, done.stderr
    assert ": Mars, model: flexible, 1 rod, spring prestretched" in done.stdout.splitlines()[0]
