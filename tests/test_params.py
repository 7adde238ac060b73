"""Parameters and presets: validation names the field and the allowed range."""

from __future__ import annotations

import pytest

from tetherviz import Maneuver, ParameterError, load_preset, save_preset
from tetherviz.core.params import apply_overrides
from tetherviz.core.presets import PRESET_DIR, list_presets, to_toml
from tetherviz.study.published import PUBLISHED_RIGID

REQUIRED_KEYS = [
    "name",
    "description",
    "planet",
    "orbiter_mass_kg",
    "probe_mass_kg",
    "probe_area_m2",
    "orbiter_area_m2",
    "tether_length_m",
    "tether_diameter_m",
    "material",
    "rods",
    "spring",
    "alpha0_deg",
    "spin_rate_rad_s",
    "periapsis_radius_m",
    "start_before_periapsis_s",
    "target_eccentricity",
    "clearance_target_m",
    "drag_coefficient",
]


@pytest.mark.parametrize(
    "changes, field, words",
    [
        ({"tether_length_m": -5.0}, "tether_length_m", "(0, 1e+06] m"),
        ({"rods": 0}, "rods", "[1, 100]"),
        ({"planet": "Vulcan"}, "planet", "Mars"),
        ({"periapsis_radius_m": 3000e3}, "periapsis_radius_m", "above the surface of Mars"),
        ({"spring": "bouncy"}, "spring", "unstretched"),
        ({"material": "cheese"}, "material", "graphite"),
        ({"alpha0_deg": 270.0}, "alpha0_deg", "(-180, 180] deg"),
        ({"rods": 2.5}, "rods", "whole number"),
        ({"spin_rate_rad_s": "fast"}, "spin_rate_rad_s", "number"),
        ({"damper": "yes"}, "damper", "true or false"),
        ({"target_eccentricity": 1.0}, "target_eccentricity", "(0, 1)"),
        ({"tether_diameter_m": float("nan")}, "tether_diameter_m", "outside"),
        ({"planet": "Earth", "periapsis_radius_m": 6478e3}, "v_inf_m_s", "no Hohmann excess speed"),
        ({"start_before_periapsis_s": 1e5, "output_step_s": 0.01}, "output_step_s", "use at least 2 s"),
    ],
)
def test_bad_values_name_field_and_range(changes, field, words):
    with pytest.raises(ParameterError) as info:
        Maneuver(**changes)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ") and words in str(info.value)


def test_every_preset_loads_and_has_the_documented_keys():
    presets = list_presets()
    assert len(presets) >= 4
    for path in PRESET_DIR.glob("*.toml"):
        text = path.read_text()
        for key in REQUIRED_KEYS:
            assert f"\n{key} = " in f"\n{text}", (path.name, key)


def test_preset_round_trip(tmp_path):
    m = load_preset("jupiter-matched").replace(rods=7, spring="prestretched", description='say "hi"\nthere')
    path = save_preset(m, tmp_path / "x.toml")
    assert load_preset(path) == m
    assert not list(tmp_path.glob(".*tmp"))  # the temporary file was renamed away


def test_malformed_preset_files(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text("planet = Mars\n")  # unquoted string
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_preset(broken)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(to_toml(Maneuver()) + "warp_factor = 9\n")
    with pytest.raises(ParameterError, match="warp_factor: unknown parameter"):
        load_preset(unknown)
    bad_range = tmp_path / "range.toml"
    bad_range.write_text(to_toml(Maneuver()).replace("rods = 1", "rods = 0"))
    with pytest.raises(ParameterError, match=r"rods: .*\[1, 100\].*range.toml"):
        load_preset(bad_range)
    with pytest.raises(ParameterError, match="available: .*mars-matched"):
        load_preset("no-such-preset")


def test_overrides_parse_toml_values():
    m = apply_overrides(
        Maneuver(), ["rods=3", 'spring="unstretched"', "damper=false", "planet=Jupiter", "periapsis_radius_m=71877e3"]
    )
    assert (m.rods, m.spring, m.damper, m.planet) == (3, "unstretched", False, "Jupiter")
    with pytest.raises(ParameterError, match="nonsense: unknown parameter"):
        apply_overrides(Maneuver(), ["nonsense=1"])
    with pytest.raises(ParameterError, match="expected KEY=VALUE"):
        apply_overrides(Maneuver(), ["rods"])


def test_derived_quantities():
    m = load_preset("mars-matched")
    assert m.model == "rigid" and m.replace(rods=3, spring="unstretched").model == "flexible"
    assert m.replace(rods=3).model == "pinned-chain"
    published = PUBLISHED_RIGID["mars-matched"]
    assert m.tether_mass_kg == pytest.approx(published.mass_kg, abs=0.2)
    assert m.breaking_load_N == pytest.approx(3.6e9 * 3.14159265 * published.tether_diameter_m**2 / 4)


def test_saved_files_are_readable_like_any_other(tmp_path):
    import os
    import stat

    path = save_preset(Maneuver(), tmp_path / "shared.toml")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask
